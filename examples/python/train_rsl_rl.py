#!/usr/bin/env python3
"""rsl_rl's own OnPolicyRunner (rsl-rl-lib, PPO) trains the [T] teacher on ftquad's env.

The task is `ftquad train --config configs/train/failure_teacher.yaml`'s: FailureEnv on flat
ground, 128 envs, 24 steps per env per iteration, the actor and critic on [o_t, privileged
input], the same learner reward (RMA's penalty curriculum over the frame budget), the same
PPO settings (configs/defaults.yaml's ppo: 5 epochs x 4 minibatches, adaptive learning rate
on KL 0.01, clip 0.2, entropy 0.0025, gamma 0.99, lambda 0.95) and networks of the same
widths, with rsl_rl's own normalisation, storage, GAE and update. Every --check-every
iterations it runs `ftquad train`'s deterministic check (16 fresh episodes of 20 s, failures
off) and writes one line to RUN_DIR/check.jsonl; rsl_rl's TensorBoard events go to RUN_DIR.

    PYTHONPATH=build/python build/venv/bin/python examples/python/train_rsl_rl.py \\
        --run-dir runs/rsl_rl_teacher --seed 1 --threads 1

Exit code 0 when the final policy passes the check, 1 when it does not, 2 for bad input.
"""
import argparse
import json
import os
import sys
import time

import numpy as np
import torch
from rsl_rl.runners import OnPolicyRunner

import ftquad
from ftquad import teacher
from ftquad.rsl_rl_env import RslRlEnv

STEPS_PER_ENV = 24


def train_cfg(args):
    """rsl_rl's runner configuration with configs/defaults.yaml's PPO settings."""
    return {
        "num_steps_per_env": STEPS_PER_ENV, "save_interval": 100, "empirical_normalization": True,
        "logger": "tensorboard", "seed": args.seed,
        "algorithm": {"class_name": "PPO", "num_learning_epochs": 5, "num_mini_batches": 4, "clip_param": 0.2,
                      "gamma": 0.99, "lam": 0.95, "value_loss_coef": 1.0, "entropy_coef": args.entropy_coef,
                      "learning_rate": 1e-3, "max_grad_norm": 1.0, "use_clipped_value_loss": True,
                      "schedule": "adaptive", "desired_kl": 0.01},
        # ftquad's teacher: mu [128, 64] -> z (8) and pi [128, 64]; rsl_rl's MLP actor sees the
        # privileged input directly, through layers of the same widths.
        "policy": {"class_name": "ActorCritic", "actor_hidden_dims": [128, 64], "critic_hidden_dims": [128, 64],
                   "activation": "elu", "init_noise_std": 1.0},
    }


class CheckedRunner(OnPolicyRunner):
    """rsl_rl's runner, unchanged, with `ftquad train`'s check after every check_every-th
    iteration (in its per-iteration log call); the check's time is not training time."""

    def setup_check(self, args, log):
        self.args, self.check_log, self.check_s, self.first_pass = args, log, 0.0, None
        self.start = time.perf_counter()

    def log(self, locs, *rest, **kw):
        super().log(locs, *rest, **kw)
        it = locs["it"] + 1  # iterations done
        if it % self.args.check_every and it != self.args.iterations:
            return
        start = time.perf_counter()
        policy = self.get_inference_policy()
        with torch.inference_mode():
            c = teacher.check(lambda obs, info: policy(torch.from_numpy(teacher.teacher_input(obs, info))).numpy(),
                              self.args.config, seed=self.args.seed + 104729 * (it + 1), threads=self.args.threads)
        self.train_mode()
        line = {"iteration": it, "frames": it * STEPS_PER_ENV * self.env.num_envs,
                "wall_s": start - self.start - self.check_s, "check": c}
        self.check_s += time.perf_counter() - start
        self.last_check = c
        if c["passed"] and self.first_pass is None:
            self.first_pass = line
        self.check_log.write(json.dumps(line) + "\n")
        self.check_log.flush()
        for key in ("forward_velocity", "survival", "mean_return"):
            self.writer.add_scalar(f"Check/{key}", c[key], it)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--config", default="configs/train/failure_teacher.yaml", help="ftquad config of the env")
    p.add_argument("--run-dir", required=True, help="rsl_rl's log folder (TensorBoard, model_*.pt) and check.jsonl")
    p.add_argument("--frames", type=int, default=1_536_000, help="frame budget (rounded down to whole iterations)")
    p.add_argument("--envs", type=int, default=128)
    p.add_argument("--threads", type=int, default=1, help="env and torch threads")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--check-every", type=int, default=10, help="iterations between deterministic checks")
    p.add_argument("--entropy-coef", type=float, default=0.0025, help="configs/defaults.yaml's (rsl_rl's own: 0.01)")
    args = p.parse_args()
    args.iterations = args.frames // (STEPS_PER_ENV * args.envs)
    if args.iterations < 1 or args.threads < 1 or args.check_every < 1:
        p.error("--frames must cover one iteration (24 x envs), --threads and --check-every at least 1")
    torch.manual_seed(args.seed)
    np.random.seed(args.seed)
    torch.set_num_threads(args.threads)
    try:
        vec = ftquad.VecEnv(config=args.config, num_envs=args.envs, threads=args.threads, seed=args.seed)
    except ValueError as e:
        print(f"train_rsl_rl.py: error: {e}", file=sys.stderr)
        return 2
    vec.stagger_episodes()  # as train.stagger_episodes
    env = RslRlEnv(vec, budget_frames=args.iterations * STEPS_PER_ENV * args.envs, steps_per_env=STEPS_PER_ENV)
    os.makedirs(args.run_dir, exist_ok=True)
    runner = CheckedRunner(env, train_cfg(args), log_dir=args.run_dir, device="cpu")
    with open(os.path.join(args.run_dir, "check.jsonl"), "w") as log:
        runner.setup_check(args, log)
        runner.learn(num_learning_iterations=args.iterations)
    first = runner.first_pass
    summary = {"first_pass": first and {k: first[k] for k in ("iteration", "frames", "wall_s")},
               "final": {"frames": args.iterations * STEPS_PER_ENV * args.envs, "check": runner.last_check}}
    print(json.dumps(summary))
    return 0 if runner.last_check["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
