"""Train a small PyTorch policy on units 1-6 with eqbench.EqualizerEnv, score it on units 7-8.

Every episode is one raw window and one action (the harness's one-step episodes), so the policy
is a contextual bandit: a Gaussian over the pre-sigmoid DFE taps, conditioned on the window's 22
features, trained with the score-function gradient (REINFORCE) and a batch-mean baseline:

    z ~ N(mu_theta(s), sigma_theta^2),  a = sigmoid(z) in [0, 1]^d,  r = improvement of the window (%)
    loss = -mean_b[(r_b - mean(r)) / std(r) * log N(z_b; mu_theta(s_b), sigma_theta^2)]

The answer on a held-out window is the mean action sigmoid(mu_theta(s)), scored by the true eye as
the harness scores every method (improvement over the raw window, %; windows below the raw-area
floor left out). Hyperparameters are the flags below; with the defaults this takes well under a
minute on one core (docs/python.md). It needs python3-torch (scripts/setup.sh installs it) and the
eqbench package:

    PYTHONPATH=build/python python3 docs/examples/python/train_policy.py --data results/data/ddr5-6400
"""
import argparse
import json
import os
import time

import numpy as np
import torch

import eqbench


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--data", default="results/data/ddr5-6400", help="dataset folder (generated when missing)")
    p.add_argument("--samples-per-unit", type=int, default=310000, help="when the dataset is generated")
    p.add_argument("--eq", default="dfe4", choices=["dfe4", "ctle-dfe4"])
    p.add_argument("--train-units", default="1,2,3,4,5,6")
    p.add_argument("--test-units", default="7,8")
    p.add_argument("--epochs", type=int, default=150, help="policy updates")
    p.add_argument("--batch", type=int, default=64, help="episodes (windows) per update")
    p.add_argument("--hidden", type=int, default=64, help="units of each of the two hidden layers")
    p.add_argument("--lr", type=float, default=3e-3, help="Adam's learning rate")
    p.add_argument("--train-stride", type=int, default=1000, help="training windows start on this grid")
    p.add_argument("--test-stride", type=int, default=25000, help="scored windows of each test unit: this grid")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument("--out", help="write the scores as JSON here")
    return p.parse_args()


class Policy(torch.nn.Module):
    """state -> mean of the pre-sigmoid action; one learned log standard deviation per parameter."""

    def __init__(self, states, actions, hidden):
        super().__init__()
        self.net = torch.nn.Sequential(torch.nn.Linear(states, hidden), torch.nn.Tanh(),
                                       torch.nn.Linear(hidden, hidden), torch.nn.Tanh(),
                                       torch.nn.Linear(hidden, actions))
        self.log_std = torch.nn.Parameter(torch.full((actions,), -0.5))

    def forward(self, states):
        return torch.distributions.Normal(self.net(states), self.log_std.exp())


def units(text):
    return [int(u) for u in text.split(",") if u]


def scores(env, policy, standardize, unit_list, stride):
    """The policy's mean action on every window of `unit_list` on the `stride` grid, scored by the true eye."""
    improvements = []
    for unit in unit_list:
        for offset in env.dataset.offsets(unit, length=env.length, stride=stride):
            state, _ = env.reset(options={"unit": unit, "offset": offset})
            with torch.no_grad():
                action = torch.sigmoid(policy(standardize(state)).mean).numpy()
            _, _, _, _, info = env.step(action)
            if info["improvement_percent"] is not None:
                improvements.append(info["improvement_percent"])
    x = np.sort(np.asarray(improvements))
    tail = x[: max(1, int(np.ceil(0.1 * len(x))))]
    return {"windows": len(x), "mean_pct": float(x.mean()), "worst10_pct": float(tail.mean()), "std_pct": float(x.std())}


def main():
    args = parse_args()
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    if not os.path.exists(os.path.join(args.data, "manifest.toml")):
        print(f"generating {args.data} (8 units of {args.samples_per_unit} samples)", flush=True)
        eqbench.generate(args.data, units=8, samples_per_unit=args.samples_per_unit, seed=1)
    dataset = eqbench.Dataset(args.data)
    env = eqbench.EqualizerEnv(dataset, units(args.train_units), args.eq, state="features", reward="improvement",
                               stride=args.train_stride)
    env.reset(seed=args.seed)
    env.action_space.seed(args.seed)

    # States are standardized with the statistics of a first batch of training windows (fixed).
    first = np.stack([env.reset()[0] for _ in range(4 * args.batch)])
    mean, scale = first.mean(axis=0), np.where(first.std(axis=0) > 1e-8, first.std(axis=0), 1.0)

    def standardize(states):
        return torch.as_tensor((np.asarray(states) - mean) / scale, dtype=torch.float32)

    policy = Policy(env.observation_space.shape[0], env.action_space.shape[0], args.hidden)
    optimizer = torch.optim.Adam(policy.parameters(), lr=args.lr)
    start = time.time()
    for epoch in range(1, args.epochs + 1):
        states, actions, rewards = [], [], []
        for _ in range(args.batch):  # one episode: a window, an action, its reward
            state, _ = env.reset()
            with torch.no_grad():
                z = policy(standardize(state)).sample()
            rewards.append(env.step(torch.sigmoid(z).numpy())[1])
            states.append(state)
            actions.append(z)
        r = torch.as_tensor(rewards, dtype=torch.float32)
        advantage = (r - r.mean()) / (r.std() + 1e-8)
        log_prob = policy(standardize(np.stack(states))).log_prob(torch.stack(actions)).sum(dim=1)
        loss = -(advantage * log_prob).mean()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        if epoch % max(1, args.epochs // 10) == 0 or epoch == args.epochs:
            print(f"epoch {epoch}/{args.epochs}: mean training improvement {r.mean():.1f} %, "
                  f"sigma {policy.log_std.exp().mean():.3f}, {time.time() - start:.0f} s", flush=True)

    result = {
        "train_units": units(args.train_units),
        "test_units": units(args.test_units),
        "epochs": args.epochs,
        "episodes": args.epochs * args.batch,
        "train_seconds": time.time() - start,
        "held_out": scores(env, policy, standardize, units(args.test_units), args.test_stride),
        "in_sample": scores(env, policy, standardize, units(args.train_units), args.test_stride),
    }
    print(json.dumps(result, indent=2))
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result, f, indent=2)


if __name__ == "__main__":
    main()
