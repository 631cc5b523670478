"""The Python module against the C++ env: views without copies, the same numbers, clear errors."""
import json
import math
import os
import subprocess
import tempfile

import numpy as np
import pytest

import ftquad

SOURCE = os.environ.get("FTQUAD_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
FAILURE = os.path.join(SOURCE, "configs", "env", "failure_flat.yaml")


def sine(t, joints=12):
    """`ftquad rollout --controller sine`'s actions at time t."""
    return np.array([0.5 * math.sin(2 * math.pi * 1.5 * t + j * math.pi / 6) for j in range(joints)], dtype=np.float32)


def test_reset_and_step_follow_gymnasium_vector_envs_tuples():
    env = ftquad.VecEnv(num_envs=3, threads=1, seed=4)
    obs, info = env.reset()
    assert obs.shape == (3, 42) and obs.dtype == np.float32
    assert info["history"].shape == (3, 50, 42)
    obs, rewards, terminations, truncations, info = env.step(np.zeros((3, 12), np.float32))
    assert rewards.shape == (3,) and rewards.dtype == np.float32
    assert terminations.dtype == np.bool_ and truncations.dtype == np.bool_
    assert info["privileged"].shape == (3, env.spec()["privileged_dim"])
    assert info["reward_terms"].shape == (3, len(env.spec()["reward_terms"]))


def test_arrays_view_the_envs_buffers_without_a_copy():
    env = ftquad.VecEnv(num_envs=2, threads=1, seed=2)
    obs, _ = env.reset()
    before = obs.copy()
    stepped, rewards, *_ = env.step(np.full((2, 12), 0.3, np.float32))
    assert np.shares_memory(obs, stepped), "every step returns the same buffer"
    assert not np.array_equal(obs, before), "the env's write shows through the array taken before it"
    assert np.array_equal(obs, env.observations)
    with pytest.raises(ValueError):
        obs[0, 0] = 1.0  # read-only: the env's memory is not Python's to write
    newest = env.step(np.zeros((2, 12), np.float32))[4]["history"][:, -1, :]
    assert np.array_equal(newest, env.observations), "the history's newest row is the observation"


def test_steps_equal_the_cpp_envs_bit_for_bit():
    seconds, seed = 1.0, 7
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "rollout.json")
        subprocess.run([os.environ["FTQUAD_BINARY"], "rollout", "--controller", "sine", "--seconds", str(seconds),
                        "--seed", str(seed), "--out", out], check=True, capture_output=True)
        with open(out) as f:
            records = json.load(f)["steps"]
    env = ftquad.VecEnv(num_envs=1, threads=1)
    env.reset(seed=seed)  # the env `ftquad rollout --seed` builds
    for record in records:
        _, rewards, _, _, info = env.step(sine(env.episode_time(0))[None, :])
        assert float(rewards[0]) == record["reward"]
        assert [float(x) for x in info["torques"][0]] == record["tau"]


def test_results_do_not_depend_on_the_thread_count():
    results = []
    for threads in (1, 2):
        env = ftquad.VecEnv(num_envs=4, threads=threads, seed=11)
        env.reset()
        rng = np.random.default_rng(0)
        trace = []
        for _ in range(30):
            obs, rewards, *_ = env.step(rng.uniform(-1, 1, (4, 12)).astype(np.float32))
            trace.append((obs.copy(), rewards.copy()))
        results.append(trace)
    for (o1, r1), (o2, r2) in zip(*results):
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2)


def test_a_failure_set_from_python_fires_at_its_time():
    env = ftquad.VecEnv(config=FAILURE, num_envs=2, threads=1, seed=3)
    env.set_failures(1, locks=["FR_thigh@0.5:0.05"])
    env.reset()
    dt = env.spec()["control_dt"]
    for _ in range(round(0.4 / dt)):
        info = env.step(np.zeros((2, 12), np.float32))[4]
    assert info["failure_flag"][1] == 0, "not before its time"
    for _ in range(round(0.2 / dt)):
        info = env.step(np.zeros((2, 12), np.float32))[4]
    joint = env.spec()["joints"].index("FR_thigh") + 1
    assert info["failure_flag"][1] == joint, "the flag is J_f once it fired"
    assert env.failures(1) == [{"joint": "FR_thigh", "kind": "lock", "time": 0.5, "tolerance": 0.05, "fired": True}]


def test_bad_arguments_raise_with_the_clis_messages():
    with pytest.raises(ValueError, match="config file 'none.yaml' does not exist"):
        ftquad.VecEnv(config="none.yaml")
    with pytest.raises(ValueError, match="no_such_key"):
        ftquad.VecEnv(overrides={"env.no_such_key": 1})
    with pytest.raises(ValueError, match="num_envs must be at least 1"):
        ftquad.VecEnv(num_envs=0)
    env = ftquad.VecEnv(num_envs=2)
    with pytest.raises(ValueError, match=r"actions must be \[2, 12\] \(envs x joints\), got \[3, 12\]"):
        env.step(np.zeros((3, 12), np.float32))
    with pytest.raises(ValueError, match="FR_knee"):
        env.set_failures(0, locks=["FR_knee@1"])
    with pytest.raises(ValueError, match="env index 5 out of range"):
        env.set_tile(5, 0, 0)
    with pytest.raises(TypeError):
        env.step("forward")
    with pytest.raises(TypeError):
        ftquad.VecEnv(overrides=["terrain.types=[flat]"])


def test_overrides_are_config_keys_set_as_with_dash_dash_set():
    env = ftquad.VecEnv(overrides={"terrain.types": ["stairs"], "env.history": 30}, num_envs=1)
    assert env.spec()["history"] == 30
    assert env.reset()[1]["history"].shape == (1, 30, 42)
