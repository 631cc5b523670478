"""ftquad.gym against Gymnasium itself: its env checker, its registry and its own vector
wrappers, with the C++ env's numbers coming through unchanged."""
import os

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")  # build/venv (requirements-python.txt)
from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector import AutoresetMode  # noqa: E402
from gymnasium.wrappers.vector import NormalizeReward, RecordEpisodeStatistics  # noqa: E402

import ftquad  # noqa: E402
import ftquad.gym  # noqa: E402  (registers the ids)

SOURCE = os.environ.get("FTQUAD_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
FLAT = os.path.join(SOURCE, "configs", "env", "failure_flat.yaml")


@pytest.mark.parametrize("env_id", [ftquad.gym.FAILURE_ENV, ftquad.gym.BASE_ENV])
def test_gymnasium_check_env_passes_on_the_registered_env(env_id):
    env = gymnasium.make(env_id)
    assert isinstance(env.unwrapped, ftquad.gym.FtquadEnv)
    check_env(env.unwrapped, skip_render_check=True)
    obs, _ = env.reset(seed=3)
    assert env.observation_space.contains(obs)
    env.close()


def test_the_registered_ids_build_the_failure_and_the_base_env():
    failure = gymnasium.make(ftquad.gym.FAILURE_ENV).unwrapped.env
    base = gymnasium.make(ftquad.gym.BASE_ENV).unwrapped.env
    assert failure.spec()["terrain_types"] == base.spec()["terrain_types"]
    failure.set_failures(0, locks=["FR_calf@0.02"])  # FailureEnv's pinned lock fires; BaseEnv has none
    failure.reset()
    failure.step(np.zeros((1, 12), np.float32))
    failure.step(np.zeros((1, 12), np.float32))
    assert [f["fired"] for f in failure.failures(0)] == [True]
    base.reset()
    assert base.failures(0) == []


def test_make_vec_gives_the_vector_env_with_its_spaces_and_autoreset_mode():
    envs = gymnasium.make_vec(ftquad.gym.FAILURE_ENV, num_envs=3, vectorization_mode="vector_entry_point",
                              overrides={"terrain.types": ["flat"]})
    assert isinstance(envs, ftquad.gym.FtquadVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert envs.single_observation_space.shape == (42,) and envs.observation_space.shape == (3, 42)
    assert envs.action_space.shape == (3, 12)
    obs, info = envs.reset(seed=2)
    assert envs.observation_space.contains(obs)
    obs, rewards, terminations, truncations, info = envs.step(envs.action_space.sample())
    assert rewards.shape == terminations.shape == truncations.shape == (3,)
    envs.close()


def test_copy_false_is_zero_copy_and_copy_true_is_not():
    views = ftquad.gym.FtquadVectorEnv(config=FLAT, num_envs=2, copy=False)
    copies = ftquad.gym.FtquadVectorEnv(config=FLAT, num_envs=2, copy=True)
    for envs, shared in ((views, True), (copies, False)):
        obs, _ = envs.reset(seed=1)
        stepped = envs.step(np.zeros((2, 12), np.float32))[0]
        assert np.shares_memory(obs, stepped) == shared


def test_gymnasiums_wrappers_see_the_cpp_envs_rewards_and_episodes():
    """RecordEpisodeStatistics and NormalizeReward over the vector env, stepped beside a bare
    ftquad.VecEnv of the same seed with the same actions: the same rewards, and the episode
    statistics Gymnasium counts (same-step autoreset) equal the C++ env's own."""
    # Rewards of both signs (unclipped), and episodes of 0.5 s so that many end, by falls or time-outs.
    n, seed, overrides = 4, 5, {"reward.clip_negative": False, "env.episode_length_s": 0.5}
    wrapped = NormalizeReward(RecordEpisodeStatistics(
        ftquad.gym.FtquadVectorEnv(config=FLAT, overrides=overrides, num_envs=n, seed=seed)))
    bare = ftquad.VecEnv(config=FLAT, overrides=overrides, num_envs=n, seed=seed)
    obs, _ = wrapped.reset(seed=seed)
    bare_obs, _ = bare.reset(seed=seed)
    np.testing.assert_array_equal(obs, bare_obs)
    rng = np.random.default_rng(0)
    episodes = 0
    for _ in range(150):
        actions = rng.uniform(-2, 2, (n, 12)).astype(np.float32)  # random flailing: robots fall
        obs, rewards, terminations, truncations, info = wrapped.step(actions)
        bare_obs, bare_rewards, bare_terminations, bare_truncations, bare_info = bare.step(actions)
        np.testing.assert_array_equal(obs, bare_obs)
        np.testing.assert_array_equal(terminations, bare_terminations)
        np.testing.assert_array_equal(truncations, bare_truncations)
        scale = np.sqrt(wrapped.return_rms.var + wrapped.epsilon)
        np.testing.assert_allclose(rewards * scale, bare_rewards, rtol=1e-6, atol=1e-9)
        assert np.all(bare_rewards != 0)
        if "episode" in info:
            ended = info["_episode"]
            np.testing.assert_allclose(info["episode"]["r"][ended], bare_info["episode_return"][ended], rtol=1e-5)
            np.testing.assert_array_equal(info["episode"]["l"][ended], bare_info["episode_length"][ended])
            episodes += int(ended.sum())
    assert episodes >= 5 * n
