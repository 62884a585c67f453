"""Throughput of the batched NPGA learner against the same learner stepping one run at a time.

Ours: ``course_lib.npga.SoftmaxNetwork`` with a leading run axis — R independent 2-10-2
networks learning on R mountain cars, one array computation per step.
Peer: the same code with R = 1, looped over the R runs (what a per-run implementation
does).  Both take the same number of learning steps per run in this process; the ratio
is printed last.

    .venv/bin/python benchmarks/bench_npga.py [--runs 100] [--steps 500]
"""
import argparse

import numpy as np

from _timing import best_of  # benchmarks/_timing.py (scripts run from benchmarks/)

from course_lib.envs.mountain_car import MountainCarBatch
from course_lib.experiments.mountain_car import scaled_inputs
from course_lib.npga import SoftmaxNetwork


def learn(n_runs, n_steps, seed):
    g = np.random.default_rng(seed)
    net = SoftmaxNetwork(2, 10, 2, n_runs=n_runs, rng=g)
    z = net.zeros_like()
    cars = MountainCarBatch(n_runs, 2, rng=g, kernel="numpy")   # as experiments.mountain_car.npga
    obs, _ = cars.reset()
    for _ in range(n_steps):
        y = scaled_inputs(obs[:, 0], obs[:, 1])
        h, _, probs = net.forward(y)
        a = net.sample(probs, g)
        grad = net.grad_log_prob(y, h, probs, a)
        obs, r, *_ = cars.step(a)
        z = net.olpomdp_step(z, grad, r, alpha=1e-3, beta=0.99)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--steps", type=int, default=500)
    args = ap.parse_args()
    R, T = args.runs, args.steps
    t_ours = best_of(lambda: learn(R, T, 0))
    t_peer = best_of(lambda: [learn(1, T, r) for r in range(R)], repeats=1)
    print(f"ours  batched, {R} runs      : {R * T / t_ours / 1e3:8.1f} k run-steps/s")
    print(f"peer  one run at a time      : {R * T / t_peer / 1e3:8.1f} k run-steps/s")
    print(f"speed-up ours/peer: {t_peer / t_ours:.1f}x")


if __name__ == "__main__":
    main()
