"""ftquad.load_policy: a trained policy from Python through its TorchScript export."""
import json
import os
import subprocess

import numpy as np
import pytest

import ftquad

torch = pytest.importorskip("torch")  # Debian's python3-torch
SOURCE = os.environ.get("FTQUAD_SOURCE_DIR", ".")
BINARY = os.environ.get("FTQUAD_BINARY", "build/ftquad")
SHIPPED = os.path.join(SOURCE, "results/failure_jt_cnn/policy.pt")


def test_actions_equal_ftquad_infer(tmp_path):
    policy = ftquad.load_policy(SHIPPED)
    histories = np.random.default_rng(3).normal(size=(4, 50, 42)).astype(np.float32)
    actions = policy(histories)
    assert actions.shape == (4, 12)
    exported = tmp_path / "policy.ts"
    subprocess.run([BINARY, "export", "--checkpoint", SHIPPED, "--out", str(exported)], check=True, capture_output=True)
    for k in range(2):
        (tmp_path / "h.json").write_text(json.dumps({"history": histories[k].tolist()}))
        out = subprocess.run([BINARY, "infer", "--policy", str(exported), "--history", str(tmp_path / "h.json"), "--json"],
                             check=True, capture_output=True, text=True).stdout
        np.testing.assert_allclose(actions[k], json.loads(out)["actions"], rtol=0, atol=1e-5)
    # one history: one action vector; float32 sums in another order than the batch's, so the
    # tolerance scales with the actions (about 5 here)
    np.testing.assert_allclose(policy(histories[0]), actions[0], rtol=1e-6, atol=1e-6)
    assert ftquad.load_policy(str(exported)).meta["joint_names"] == policy.meta["joint_names"]
    assert policy.meta["control_dt"] == pytest.approx(0.02)


def test_the_policy_walks_the_env_from_python():
    """The shipped student in ftquad.VecEnv, its history from info: it walks."""
    policy = ftquad.load_policy(SHIPPED)
    env = ftquad.VecEnv(config=os.path.join(SOURCE, "configs/env/failure_flat.yaml"),
                        overrides={"failure.enabled": False}, num_envs=4, threads=1, seed=5)
    obs, info = env.reset()
    velocity = 0.0
    for _ in range(150):
        obs, _, terminated, _, info = env.step(policy(info["history"]))
        velocity += float(np.mean(info["forward_velocity"]))
        assert not terminated.any()
    assert velocity / 150 > 0.4


def test_bad_input_is_a_clear_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no policy at"):
        ftquad.load_policy(str(tmp_path / "none.pt"))
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a checkpoint")
    with pytest.raises(ValueError, match="broken.pt"):
        ftquad.load_policy(str(broken))
    with pytest.raises(ValueError, match=r"history must be \[N, 50, 42\]"):
        ftquad.load_policy(SHIPPED)(np.zeros((3, 42), np.float32))
