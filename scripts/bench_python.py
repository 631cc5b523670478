#!/usr/bin/env python3
"""Env steps/s through the Python module against `ftquad bench env` (the C++ VecEnv), in
the same run, alternating rounds so both see the same machine. Prints JSON.

  PYTHONPATH=build/python python3 scripts/bench_python.py [--envs 64] [--threads 2] [--seconds 4]
"""
import argparse
import json
import os
import statistics
import subprocess
import time

import numpy as np

import ftquad


def python_steps_per_s(envs, threads, seconds, terrain):
    env = ftquad.VecEnv(overrides={"terrain.types": [terrain]}, num_envs=envs, threads=threads, seed=1)
    env.reset()
    actions = np.random.default_rng(999).uniform(-1, 1, (64, envs, 12)).astype(np.float32)
    for k in range(50):  # warm-up: robots in motion, as bench env does
        env.step(actions[k % 64])
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        env.step(actions[steps % 64])
        steps += 1
    return steps * envs / (time.perf_counter() - start)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--envs", type=int, default=64)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--terrain", default="flat")
    p.add_argument("--binary", default=os.path.join(os.path.dirname(__file__), "..", "build", "ftquad"))
    a = p.parse_args()
    cpp, py = [], []
    for _ in range(a.rounds):
        out = subprocess.run([a.binary, "bench", "env", "--envs", str(a.envs), "--threads", str(a.threads), "--seconds",
                              str(2 * a.seconds), "--terrain", a.terrain, "--json"], check=True, capture_output=True, text=True)
        cpp.append(json.loads(out.stdout)["env_steps_per_s"])  # bench env steps the env for half its seconds
        py.append(python_steps_per_s(a.envs, a.threads, a.seconds, a.terrain))
    result = {"envs": a.envs, "threads": a.threads, "terrain": a.terrain, "rounds": a.rounds,
              "cpp_env_steps_per_s": statistics.median(cpp), "python_env_steps_per_s": statistics.median(py),
              "python_over_cpp": statistics.median(py) / statistics.median(cpp), "per_round": {"cpp": cpp, "python": py}}
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
