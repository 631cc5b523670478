"""ftquad's env as Gymnasium envs (needs gymnasium, from build/venv): FtquadVectorEnv, a
gymnasium.vector.VectorEnv over ftquad.VecEnv, and FtquadEnv, one env as a gymnasium.Env.
Importing this module registers them:

    import gymnasium, ftquad.gym
    env = gymnasium.make("ftquad/A1-FailureEnv-v0")                     # FtquadEnv
    envs = gymnasium.make_vec("ftquad/A1-FailureEnv-v0", num_envs=64,
                              vectorization_mode="vector_entry_point")  # FtquadVectorEnv

The C++ env resets an env inside the step that ended its episode (AutoresetMode.SAME_STEP):
the observation returned with terminated or truncated is the next episode's first, and the
ended episode's last observation is not kept (no info["final_obs"]).
"""
import os

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode

from . import VecEnv
from ._ftquad import config_dir

__all__ = ["FtquadVectorEnv", "FtquadEnv", "FAILURE_ENV", "BASE_ENV"]

FAILURE_ENV = "ftquad/A1-FailureEnv-v0"
BASE_ENV = "ftquad/A1-BaseEnv-v0"
# Raw policy outputs; the env clips them at env.action_clip (100) and scales them to joint targets.
ACTION_BOUND = 100.0


def _spaces(spec):
    obs = spaces.Box(-np.inf, np.inf, (spec["obs_dim"],), np.float32)
    action = spaces.Box(-ACTION_BOUND, ACTION_BOUND, (spec["action_dim"],), np.float32)
    return obs, action


class FtquadVectorEnv(gymnasium.vector.VectorEnv):
    """num_envs envs of `config` (ftquad.VecEnv's arguments). copy=True (Gymnasium's default
    for its own vector envs) returns copies; copy=False returns the views of the env's
    buffers that ftquad.VecEnv returns (zero-copy, overwritten by the next step)."""

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

    def __init__(self, config="", overrides=None, num_envs=1, threads=1, seed=1, copy=True):
        self.env = VecEnv(config=config, overrides=overrides, num_envs=num_envs, threads=threads, seed=seed)
        self.num_envs = num_envs
        self.copy = copy
        self.single_observation_space, self.single_action_space = _spaces(self.env.spec())
        self.observation_space = gymnasium.vector.utils.batch_space(self.single_observation_space, num_envs)
        self.action_space = gymnasium.vector.utils.batch_space(self.single_action_space, num_envs)

    def _out(self, arrays):
        return tuple(np.array(a) for a in arrays) if self.copy else arrays

    def _info(self, info):
        return {k: np.array(v) for k, v in info.items()} if self.copy else info

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs, info = self.env.reset(seed=seed, options=options)
        return self._out((obs,))[0], self._info(info)

    def step(self, actions):
        obs, rewards, terminations, truncations, info = self.env.step(actions)
        return (*self._out((obs, rewards, terminations, truncations)), self._info(info))

    def close_extras(self, **kwargs):
        self.env.close()


class FtquadEnv(gymnasium.Env):
    """One env of `config` as a gymnasium.Env. It resets itself when an episode ends (the
    C++ env's autoreset, see the module's note); reset() starts a fresh episode anyway."""

    metadata = {"render_modes": []}

    def __init__(self, config="", overrides=None, threads=1, seed=1):
        self.env = VecEnv(config=config, overrides=overrides, num_envs=1, threads=threads, seed=seed)
        self.observation_space, self.action_space = _spaces(self.env.spec())

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        obs, info = self.env.reset(seed=seed, options=options)
        return np.array(obs[0]), {k: np.array(v[0]) for k, v in info.items()}

    def step(self, action):
        obs, rewards, terminations, truncations, info = self.env.step(np.asarray(action, np.float32)[None])
        return (np.array(obs[0]), float(rewards[0]), bool(terminations[0]), bool(truncations[0]),
                {k: np.array(v[0]) for k, v in info.items()})


def _register(env_id, preset):
    kwargs = {"config": os.path.join(config_dir(), "env", preset)}
    gymnasium.register(env_id, entry_point="ftquad.gym:FtquadEnv", vector_entry_point="ftquad.gym:FtquadVectorEnv",
                       kwargs=kwargs)


if FAILURE_ENV not in gymnasium.registry:
    _register(FAILURE_ENV, "failure.yaml")  # FailureEnv: one joint locks per episode
    _register(BASE_ENV, "base.yaml")  # BaseEnv: no failures
