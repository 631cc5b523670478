#!/usr/bin/env python3
"""A flat-ground teacher trained from Python: a short PPO in torch on ftquad.gym's vector env.

It shows that the Python module is enough for research code of one's own: the env steps in
C++ (GIL released; ftquad.gym.FtquadVectorEnv with copy=False, arrays that view its
buffers), everything else is plain PyTorch. The
teacher acts on the observation o_t and the privileged input (info["privileged"]), as
[T] does, with rsl_rl's PPO (clipped surrogate and value loss, entropy bonus, GAE with
time-outs bootstrapped, adaptive learning rate on a KL target, running normalisation) and
RMA's penalty curriculum on the reward terms (info["reward_terms"]).

    PYTHONPATH=build/python build/venv/bin/python examples/python/train_ppo.py --frames 800000

prints one line per iteration and, at the end, `ftquad train`'s deterministic check
(ftquad.teacher.check: 16 fresh episodes of 20 s, failures off). It is not ftquad's
learner (`ftquad train` is): it is the proof that the binding carries everything a
learner needs.
"""
import argparse
import time

import numpy as np
import torch
from torch import nn

import ftquad.gym
from ftquad import teacher

FLAT = {"terrain.types": ["flat"]}


class Normalizer:
    """Running mean and variance of each input value (Chan's parallel update per rollout)."""

    def __init__(self, dim):
        self.mean, self.var, self.count = torch.zeros(dim), torch.ones(dim), 1e-4

    def update(self, x):
        b, m, v = x.shape[0], x.mean(0), x.var(0, unbiased=False)
        total, delta = self.count + b, m - self.mean
        self.mean = self.mean + delta * b / total
        self.var = (self.var * self.count + v * b + delta.square() * self.count * b / total) / total
        self.count = total

    def __call__(self, x):
        return ((x - self.mean) / (self.var.sqrt() + 1e-2)).clamp(-5, 5)


def mlp(n_in, hidden, n_out):
    layers, last = [], n_in
    for h in hidden:
        layers += [nn.Linear(last, h), nn.ELU()]
        last = h
    return nn.Sequential(*layers, nn.Linear(last, n_out))


class Teacher(nn.Module):
    def __init__(self, obs_dim, priv_dim, action_dim):
        super().__init__()
        self.pi = mlp(obs_dim + priv_dim, [256, 128], action_dim)
        self.critic = mlp(obs_dim + priv_dim, [256, 128], 1)
        self.log_std = nn.Parameter(torch.zeros(action_dim))

    def forward(self, x):
        return self.pi(x), self.critic(x).squeeze(-1)


def inputs(obs, info, norm_obs, norm_priv):
    return torch.cat([norm_obs(obs), norm_priv(info_priv(info))], -1)


def info_priv(info):
    return torch.from_numpy(np.array(info["privileged"]))  # a copy: the env's buffer changes at its next step


def evaluate(model, norm_obs, norm_priv, args):
    """`ftquad train`'s deterministic check on flat ground: the policy's mean actions."""
    def act(obs, info):
        with torch.no_grad():
            return model(inputs(torch.from_numpy(np.array(obs)), info, norm_obs, norm_priv))[0].numpy()

    r = teacher.check(act, args.config, seed=args.seed + 1000, threads=args.threads, overrides=FLAT)
    return r["forward_velocity"], r["survival"]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--config", default="configs/env/base.yaml", help="env config (flat ground is forced)")
    p.add_argument("--frames", type=int, default=600_000)
    p.add_argument("--envs", type=int, default=128)
    p.add_argument("--steps", type=int, default=24, help="steps per env per iteration")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--save", default="", help="write the trained model's state_dict here")
    args = p.parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)

    env = ftquad.gym.FtquadVectorEnv(config=args.config, overrides=FLAT, num_envs=args.envs, threads=args.threads,
                                     seed=args.seed, copy=False)
    spec = env.env.spec()
    obs_dim, priv_dim, act_dim = spec["obs_dim"], spec["privileged_dim"], spec["action_dim"]
    model = Teacher(obs_dim, priv_dim, act_dim)
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    lr, gamma, lam, clip, epochs, minibatches, desired_kl = 1e-3, 0.99, 0.95, 0.2, 5, 4, 0.01
    norm_obs, norm_priv = Normalizer(obs_dim), Normalizer(priv_dim)
    T, N = args.steps, args.envs

    obs, info = env.reset()
    frames, iteration, start = 0, 0, time.time()
    returns_now, lengths_now = np.zeros(N), np.zeros(N)
    finished = []
    while frames < args.frames:
        raw_obs, raw_priv, x_buf, a_buf, logp_buf, v_buf, r_buf, d_buf = [], [], [], [], [], [], [], []
        k = teacher.penalty_weight(frames, args.frames)  # RMA's curriculum: 1 at half the budget
        with torch.no_grad():
            for _ in range(T):
                o, pr = torch.from_numpy(np.array(obs)), info_priv(info)
                raw_obs.append(o)
                raw_priv.append(pr)
                x = torch.cat([norm_obs(o), norm_priv(pr)], -1)
                mean, value = model(x)
                std = model.log_std.exp()
                action = mean + std * torch.randn_like(mean)
                logp = torch.distributions.Normal(mean, std).log_prob(action).sum(-1)
                obs, reward, terminated, truncated, info = env.step(action.numpy())
                returns_now += reward  # the env's own reward, for the log
                reward = torch.from_numpy(teacher.learner_reward(info, spec, k))
                # A time-out is not a fall: its value is the bootstrap of what would follow.
                reward = reward + gamma * value * torch.from_numpy(np.array(truncated)).float()
                done = torch.from_numpy(np.array(terminated) | np.array(truncated)).float()
                x_buf.append(x), a_buf.append(action), logp_buf.append(logp), v_buf.append(value)
                r_buf.append(reward), d_buf.append(done)
                lengths_now += 1
                for i in np.flatnonzero(done.numpy()):
                    finished.append((returns_now[i], lengths_now[i] * 0.02))
                    returns_now[i] = lengths_now[i] = 0
            _, last_value = model(inputs(torch.from_numpy(np.array(obs)), info, norm_obs, norm_priv))
        norm_obs.update(torch.cat(raw_obs))
        norm_priv.update(torch.cat(raw_priv))

        # GAE over the rollout.
        values, rewards, dones = torch.stack(v_buf), torch.stack(r_buf), torch.stack(d_buf)
        adv, gae = torch.zeros(T, N), torch.zeros(N)
        for t in reversed(range(T)):
            next_value = last_value if t == T - 1 else values[t + 1]
            delta = rewards[t] + gamma * next_value * (1 - dones[t]) - values[t]
            gae = delta + gamma * lam * (1 - dones[t]) * gae
            adv[t] = gae
        ret = (adv + values).flatten()
        X, A, LP, V = torch.cat(x_buf), torch.cat(a_buf), torch.cat(logp_buf), values.flatten()
        adv = adv.flatten()
        adv = (adv - adv.mean()) / (adv.std() + 1e-8)
        with torch.no_grad():
            old_mean, _ = model(X)
            old_std = model.log_std.exp().clone()

        for _ in range(epochs):
            for idx in torch.randperm(T * N).chunk(minibatches):
                mean, value = model(X[idx])
                std = model.log_std.exp()
                dist = torch.distributions.Normal(mean, std)
                ratio = (dist.log_prob(A[idx]).sum(-1) - LP[idx]).exp()
                surrogate = -torch.min(ratio * adv[idx], ratio.clamp(1 - clip, 1 + clip) * adv[idx]).mean()
                v_clipped = V[idx] + (value - V[idx]).clamp(-clip, clip)
                value_loss = torch.max((value - ret[idx]).square(), (v_clipped - ret[idx]).square()).mean()
                entropy = dist.entropy().sum(-1).mean()
                with torch.no_grad():
                    kl = (torch.log(std / old_std) + (old_std.square() + (old_mean[idx] - mean).square()) / (2 * std.square())
                          - 0.5).sum(-1).mean().item()
                    lr = max(1e-5, lr / 1.5) if kl > 2 * desired_kl else min(1e-2, lr * 1.5) if kl < desired_kl / 2 else lr
                    for g in opt.param_groups:
                        g["lr"] = lr
                loss = surrogate + value_loss - 0.0025 * entropy  # ftquad's ppo.entropy_coef: at 0.01 the check fails
                opt.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(model.parameters(), 1.0)
                opt.step()

        frames += T * N
        iteration += 1
        recent = finished[-200:]
        mean_return = np.mean([r for r, _ in recent]) if recent else 0.0
        mean_length = np.mean([s for _, s in recent]) if recent else 0.0
        print(f"it {iteration}  {frames / 1e6:.2f}M frames  {frames / (time.time() - start):.0f} fps  "
              f"return {mean_return:.2f}  len {mean_length:.1f}s  v {float(np.mean(info['forward_velocity'])):.2f} m/s  "
              f"lr {lr:.1e}", flush=True)

    velocity, survival = evaluate(model, norm_obs, norm_priv, args)
    print(f"deterministic check: forward velocity {velocity:.3f} m/s, survival {survival:.2f} "
          f"({frames} frames, {time.time() - start:.0f} s)")
    if args.save:
        torch.save({"model": model.state_dict(), "obs_mean": norm_obs.mean, "obs_var": norm_obs.var,
                    "priv_mean": norm_priv.mean, "priv_var": norm_priv.var}, args.save)


if __name__ == "__main__":
    main()
