"""The teacher task of `ftquad train` (method teacher) for learners written in Python: its
input, its learner reward (RMA's penalty curriculum) and its deterministic check, each as
the C++ trainer computes it, so a Python learner is measured by the same rules."""
import numpy as np

from . import VecEnv

# train.eval of configs/defaults.yaml: 16 fresh episodes of 20 s, failures off; the check
# passes at >= 0.4 m/s forward with >= 90 % of the robots standing at the end.
CHECK_EPISODES, CHECK_SECONDS = 16, 20.0
PASS_VELOCITY, PASS_SURVIVAL = 0.4, 0.9


def teacher_input(obs, info):
    """[o_t, privileged input] as one float32 array (a copy: the env's buffers move on)."""
    return np.concatenate([obs, info["privileged"]], axis=1)


def penalty_weight(frames, budget_frames, initial=0.03, end_fraction=0.5):
    """k of RMA's penalty curriculum (rl/runner/penalty_curriculum.cpp): `initial` at frame 0,
    growing geometrically to 1 at end_fraction of the budget."""
    end = end_fraction * budget_frames
    return 1.0 if frames >= end else initial ** (1.0 - frames / end)


def learner_reward(info, spec, k):
    """The env's reward terms with the penalties (negative scales) times k, clipped at 0 where
    the env clips (env/reward.cpp's reward_total); k = 1 gives the env's reward."""
    terms = np.asarray(info["reward_terms"], np.float64)
    paid = np.asarray(spec["reward_scales"]) >= 0
    total = terms[:, paid].sum(1) + k * terms[:, ~paid].sum(1)
    return (np.maximum(total, 0.0) if spec["reward_clip_negative"] else total).astype(np.float32)


def check(act, config, seed, threads=1, overrides=None, episodes=CHECK_EPISODES, seconds=CHECK_SECONDS):
    """`ftquad train`'s deterministic check (Trainer::check, env/episodes.cpp's run_fixed_episodes;
    `ftquad eval` with the same seed): `act` maps (obs, info) of `episodes` fresh envs, failures off, to
    actions; each env runs one episode of `seconds`. -> {forward_velocity (mean over the
    steps alive), survival (fraction that did not fall), mean_return (the env's reward), passed}."""
    env = VecEnv(config=config, overrides={**(overrides or {}), "failure.enabled": False}, num_envs=episodes,
                 threads=threads, seed=seed)
    obs, info = env.reset()
    steps = int(round(seconds / env.spec()["control_dt"]))
    alive = np.ones(episodes, bool)
    fell = np.zeros(episodes, bool)
    returns = np.zeros(episodes)
    velocity, alive_steps = 0.0, 0
    for _ in range(steps):
        obs, reward, terminated, truncated, info = env.step(act(obs, info))
        velocity += float(np.sum(np.asarray(info["forward_velocity"])[alive]))
        alive_steps += int(alive.sum())
        returns += np.where(alive, reward, 0.0)
        fell |= alive & terminated
        alive &= ~(terminated | truncated)
        if not alive.any():
            break
    r = {"forward_velocity": velocity / max(alive_steps, 1), "survival": 1.0 - fell.mean(), "mean_return": returns.mean()}
    r["passed"] = bool(r["forward_velocity"] >= PASS_VELOCITY and r["survival"] >= PASS_SURVIVAL)
    return r
