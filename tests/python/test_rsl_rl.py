"""rsl_rl's VecEnv interface over ftquad's env, and rsl_rl's own runner training on it."""
import os

import numpy as np
import pytest

torch = pytest.importorskip("torch")
pytest.importorskip("rsl_rl")  # build/venv (requirements-python.txt)
from rsl_rl.env import VecEnv as RslRlVecEnv  # noqa: E402
from rsl_rl.runners import OnPolicyRunner  # noqa: E402

import ftquad  # noqa: E402
from ftquad.rsl_rl_env import RslRlEnv  # noqa: E402
from ftquad.teacher import penalty_weight  # noqa: E402

SOURCE = os.environ.get("FTQUAD_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
FLAT = os.path.join(SOURCE, "configs", "env", "failure_flat.yaml")


def test_the_adapter_gives_rsl_rls_observations_rewards_dones_and_time_outs():
    n = 4
    env = RslRlEnv(ftquad.VecEnv(config=FLAT, overrides={"env.episode_length_s": 0.2}, num_envs=n, seed=3),
                   budget_frames=10 ** 9, steps_per_env=10)
    twin = ftquad.VecEnv(config=FLAT, overrides={"env.episode_length_s": 0.2}, num_envs=n, seed=3)
    assert isinstance(env, RslRlVecEnv) and env.num_actions == 12 and env.max_episode_length == 10
    obs, extras = env.get_observations()
    assert obs.shape == (n, 42 + 163) and torch.equal(extras["observations"]["critic"], obs)
    twin_obs, twin_info = twin.reset()
    assert np.array_equal(obs.numpy(), np.concatenate([twin_obs, twin_info["privileged"]], 1))
    spec, k = twin.spec(), penalty_weight(0, 10 ** 9)
    paid = np.array(spec["reward_scales"]) >= 0
    for step in range(1, 13):
        actions = torch.zeros(n, 12)
        obs, rewards, dones, extras = env.step(actions)
        _, _, terminated, truncated, info = twin.step(actions.numpy())
        terms = np.array(info["reward_terms"], np.float64)
        learner = np.maximum(terms[:, paid].sum(1) + k * terms[:, ~paid].sum(1), 0)
        np.testing.assert_allclose(rewards.numpy(), learner, rtol=1e-6, atol=1e-9)
        assert torch.equal(dones.bool(), torch.from_numpy(terminated | truncated))
        assert torch.equal(extras["time_outs"], torch.from_numpy(np.array(truncated)))
        assert extras["time_outs"].any() == (step == 10)  # standing still: only the 0.2 s time limit ends episodes
    assert torch.equal(env.episode_length_buf, torch.full((n,), 2))


def test_with_no_curriculum_left_the_learner_reward_is_the_envs():
    env = RslRlEnv(ftquad.VecEnv(config=FLAT, overrides={"reward.clip_negative": False}, num_envs=3, seed=1), budget_frames=0)
    twin = ftquad.VecEnv(config=FLAT, overrides={"reward.clip_negative": False}, num_envs=3, seed=1)
    twin.reset()
    rng = np.random.default_rng(1)
    for _ in range(20):
        actions = rng.uniform(-1, 1, (3, 12)).astype(np.float32)
        rewards = env.step(torch.from_numpy(actions))[1]
        np.testing.assert_allclose(rewards.numpy(), twin.step(actions)[1], rtol=1e-5, atol=1e-7)


def test_rsl_rls_own_runner_trains_on_the_env(tmp_path):
    env = RslRlEnv(ftquad.VecEnv(config=FLAT, num_envs=8, seed=2), budget_frames=2 * 8 * 8, steps_per_env=8)
    cfg = {"num_steps_per_env": 8, "save_interval": 1, "empirical_normalization": True, "logger": "tensorboard",
           "algorithm": {"class_name": "PPO", "num_learning_epochs": 1, "num_mini_batches": 2, "schedule": "adaptive"},
           "policy": {"class_name": "ActorCritic", "actor_hidden_dims": [16], "critic_hidden_dims": [16]}}
    runner = OnPolicyRunner(env, cfg, log_dir=str(tmp_path), device="cpu")
    before = [p.clone() for p in runner.alg.policy.parameters()]
    runner.learn(num_learning_iterations=2)
    assert env.frames == 2 * 8 * 8
    assert any(not torch.equal(a, b) for a, b in zip(before, runner.alg.policy.parameters())), "PPO updated the policy"
    assert os.path.exists(tmp_path / "model_1.pt")
