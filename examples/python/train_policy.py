#!/usr/bin/env python3
"""Your own PyTorch policy on autowpt's physics: a small attention policy trained by REINFORCE
on autowpt.Env at N = 20, then compared with `nearest` and `savings` on fresh scenarios, every
plan checked by the verifier.

    make python && PYTHONPATH=build/python python3 examples/python/train_policy.py [--short] [--minutes M]

The environment steps in C++; the policy sees its NumPy arrays through torch.from_numpy.
"""

import argparse
import time

import numpy as np
import torch

import autowpt

N = 20


class Policy(torch.nn.Module):
    """Embeds each node's features, then scores every node against the current node and what
    the UAV has left (one attention head, as the pointer of the Attention Model)."""

    def __init__(self, dim=64):
        super().__init__()
        self.embed = torch.nn.Sequential(torch.nn.Linear(4, dim), torch.nn.ReLU(), torch.nn.Linear(dim, dim))
        self.encoder = torch.nn.TransformerEncoder(
            torch.nn.TransformerEncoderLayer(dim, 4, 2 * dim, dropout=0.0, batch_first=True), num_layers=2)
        self.query = torch.nn.Linear(dim + 2, dim)
        self.key = torch.nn.Linear(dim, dim)

    def encode(self, features):                      # (B, N+1, 4) → (B, N+1, d)
        return self.encoder(self.embed(features))

    def logits(self, nodes, obs):                    # → (B, N+1), masked
        batch = torch.arange(nodes.shape[0])
        here = nodes[batch, torch.from_numpy(obs["current_node"])]
        state = torch.stack([torch.from_numpy(obs["storage_left"]), torch.from_numpy(obs["battery_left"])], 1).float()
        q = self.query(torch.cat([here, state], 1))
        u = 10 * torch.tanh(torch.einsum("bd,bnd->bn", q, self.key(nodes)) / nodes.shape[-1] ** 0.5)
        return u.masked_fill(~torch.from_numpy(obs["action_mask"]), float("-inf"))


def rollout(policy, env, greedy=False, seed=None):
    """One episode per row; returns (energies in J, summed log-probabilities)."""
    obs = env.reset(seed)
    nodes = policy.encode(torch.from_numpy(obs["node_features"].copy()).float())
    log_prob = torch.zeros(env.batch_size)
    total = np.zeros(env.batch_size)
    while not obs["done"].all():
        dist = torch.distributions.Categorical(logits=policy.logits(nodes, obs))
        action = dist.probs.argmax(1) if greedy else dist.sample()
        active = torch.from_numpy(~obs["done"])
        log_prob = log_prob + torch.where(active, dist.log_prob(action), torch.zeros(()))
        obs, reward, _ = env.step(action.numpy())
        total -= reward
    return total, log_prob


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--short", action="store_true", help="a few iterations (the test suite's mode)")
    parser.add_argument("--minutes", type=float, default=3.0, help="training time")
    parser.add_argument("--out", default=None, help="(unused; for the test runner)")
    args = parser.parse_args()
    torch.manual_seed(1)
    torch.set_num_threads(1)
    policy = Policy()
    optimiser = torch.optim.Adam(policy.parameters(), lr=1e-3)
    env = autowpt.Env(preset="paper", n=N, batch_size=64, seed=1)
    budget = 5.0 if args.short else 60 * args.minutes
    start, step = time.perf_counter(), 0
    while time.perf_counter() - start < budget:
        energy, log_prob = rollout(policy, env)
        advantage = torch.from_numpy((energy - energy.mean()) / (energy.std() + 1e-9)).float()
        loss = (advantage * log_prob).mean()          # REINFORCE, the batch mean as baseline
        optimiser.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(policy.parameters(), 1.0)
        optimiser.step()
        step += 1
        if step % 20 == 0:
            print(f"step {step:4d}  mean energy {energy.mean():9.1f} J  ({time.perf_counter() - start:.0f} s)", flush=True)

    # Fresh scenarios (seeds the training never drew), greedy, against the classical planners.
    test = autowpt.Env(preset="paper", n=N, batch_size=32 if args.short else 128, seed=10**6)
    with torch.no_grad():
        learned, _ = rollout(policy, test, greedy=True, seed=10**6)
    plans = test.plans()
    for scenario, plan in zip(test.scenarios, plans):
        assert autowpt.verify(scenario, plan).ok
    rows = {"policy (greedy)": learned}
    for solver in ("nearest", "savings"):
        planner = autowpt.Planner(solver=solver)
        rows[solver] = np.array([planner.plan(s).total_energy_j for s in test.scenarios])
    print(f"\n{step} REINFORCE steps; {len(plans)} fresh scenarios of N = {N}:")
    for name, e in rows.items():
        print(f"  {name:16} mean {e.mean():9.1f} J   vs savings {100 * (e.mean() / rows['savings'].mean() - 1):+6.1f} %")
    print(f"all {len(plans)} policy plans verified")


if __name__ == "__main__":
    main()
