"""ftquad's env behind rsl_rl's VecEnv interface (rsl-rl-lib 2.3, from build/venv), for the
teacher task: the actor and the critic both see [o_t, privileged input] (given as "critic"
observations too), the reward is the learner reward of `ftquad train` (RMA's penalty
curriculum over the frame budget), and time-outs go into extras["time_outs"] so rsl_rl's
PPO bootstraps them.

    env = RslRlEnv(ftquad.VecEnv(config, num_envs=128), budget_frames=1_536_000)
    OnPolicyRunner(env, train_cfg, log_dir).learn(500)
"""
import numpy as np
import torch
from rsl_rl.env import VecEnv as RslRlVecEnv

from .teacher import learner_reward, penalty_weight, teacher_input


class RslRlEnv(RslRlVecEnv):
    """An ftquad.VecEnv as rsl_rl's VecEnv (CPU tensors)."""

    device = torch.device("cpu")

    def __init__(self, env, budget_frames, steps_per_env=24, penalty_initial=0.03, penalty_end_fraction=0.5):
        self.env = env
        self.spec = env.spec()
        self.num_envs = env.num_envs
        self.num_actions = self.spec["action_dim"]
        self.max_episode_length = round(self.spec["episode_length_s"] / self.spec["control_dt"])
        self.episode_length_buf = torch.zeros(self.num_envs, dtype=torch.long)
        self.cfg = self.spec
        self.budget_frames, self.frames = budget_frames, 0
        self.rollout_frames = steps_per_env * self.num_envs  # k holds for an iteration, as in the trainer
        self.penalty = (penalty_initial, penalty_end_fraction)
        self._observe(*env.reset())

    def _observe(self, obs, info):
        self._obs = torch.from_numpy(teacher_input(obs, info))
        self._extras = {"observations": {"critic": self._obs}}
        return self._obs, self._extras

    def get_observations(self):
        return self._obs, self._extras

    def reset(self):
        self.episode_length_buf.zero_()
        return self._observe(*self.env.reset())

    def step(self, actions):
        obs, rewards, terminations, truncations, info = self.env.step(actions.detach().numpy())
        k = penalty_weight(self.frames - self.frames % self.rollout_frames, self.budget_frames, *self.penalty)
        reward = torch.from_numpy(learner_reward(info, self.spec, k))
        dones = torch.from_numpy(terminations | truncations)
        self.frames += self.num_envs
        self.episode_length_buf += 1
        self.episode_length_buf[dones] = 0
        self._observe(obs, info)
        self._extras["time_outs"] = torch.from_numpy(np.array(truncations))
        self._extras["log"] = {"/penalty_weight": k, "/env_reward": float(np.mean(rewards)),
                               "/forward_velocity": float(np.mean(info["forward_velocity"]))}
        return self._obs, reward, dones.long(), self._extras
