"""ftquad from Python: the vectorised quadruped env with joint failures (VecEnv, in C++),
and load_policy, which runs a trained policy through its TorchScript export."""
import os
import shutil
import subprocess
import tempfile

import numpy as np

from ._ftquad import VecEnv

__all__ = ["VecEnv", "load_policy", "Policy"]


def _binary():
    """The ftquad CLI: $FTQUAD_BINARY, else the build folder's (this package sits in build/python)."""
    path = os.environ.get("FTQUAD_BINARY") or os.path.join(os.path.dirname(__file__), "..", "..", "ftquad")
    if not os.path.exists(path):
        raise FileNotFoundError(f"the ftquad binary is not at '{path}': set FTQUAD_BINARY")
    return path


class Policy:
    """A student policy (phi + pi, normaliser included): raw observation histories in,
    actions out, as the deployed controller runs it. Its `meta` holds the export's
    constants (joint_names, default_pose, kp, kd, action_scale, control_dt, history, ...)."""

    _META = ("format", "joint_names", "default_pose", "kp", "kd", "torque_limits", "joint_lower", "joint_upper", "action_scale",
             "action_clip", "control_dt", "history", "obs_dim", "action_dim", "max_tilt_deg", "obs_layout", "obs_sizes",
             "obs_scales")

    def __init__(self, module):
        import torch

        self._torch = torch
        self._module = module.eval()
        self.meta = {k: getattr(module, k) for k in self._META if hasattr(module, k)}

    def __call__(self, history):
        """history [N, H, obs_dim] or [H, obs_dim] (oldest first, float) -> actions [N, 12] or [12]."""
        h = np.asarray(history, dtype=np.float32)
        single = h.ndim == 2
        if single:
            h = h[None]
        want = (self.meta.get("history"), self.meta.get("obs_dim"))
        if h.ndim != 3 or (want[0] is not None and h.shape[1:] != want):
            raise ValueError(f"history must be [N, {want[0]}, {want[1]}] or [{want[0]}, {want[1]}], got {list(np.shape(history))}")
        with self._torch.no_grad():
            a = self._module(self._torch.from_numpy(np.ascontiguousarray(h))).numpy()
        return a[0] if single else a


def load_policy(path):
    """A training checkpoint, a policy.pt or an exported policy.ts -> Policy. Checkpoints and
    policy.pt are exported to TorchScript first (`ftquad export`); needs python3-torch."""
    import torch

    if not os.path.exists(path):
        raise FileNotFoundError(f"no policy at '{path}'")
    if path.endswith(".ts"):
        return Policy(torch.jit.load(path))
    folder = tempfile.mkdtemp(prefix="ftquad-policy-")
    try:
        out = os.path.join(folder, "policy.ts")
        r = subprocess.run([_binary(), "export", "--checkpoint", path, "--out", out], capture_output=True, text=True)
        if r.returncode != 0:
            raise ValueError((r.stderr or r.stdout).strip().removeprefix("ftquad: error: "))
        return Policy(torch.jit.load(out))
    finally:
        shutil.rmtree(folder, ignore_errors=True)
