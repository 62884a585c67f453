"""Throughput of the batched thesis mountain car against Gymnasium's single ``MountainCar-v0``.

Ours: ``MountainCarBatch`` steps N cars per call (the compiled kernel, and the NumPy
reference for comparison).  Peer: one ``gymnasium.make("MountainCar-v0")`` stepped in a
Python loop, resetting when an episode ends — how a single-environment user runs it.
Both use random actions, in this process; throughput is environment steps per second and
the ratio printed last is ours (compiled) / peer.

    .venv/bin/python benchmarks/bench_mountain_car.py [--envs 100] [--steps 2000]
"""
import argparse

import gymnasium as gym
import numpy as np

from _timing import best_of  # benchmarks/_timing.py (scripts run from benchmarks/)

from course_lib.envs import MountainCarBatch


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--envs", type=int, default=100)
    ap.add_argument("--steps", type=int, default=2000)
    args = ap.parse_args()
    n, T = args.envs, args.steps
    actions = np.random.default_rng(0).integers(3, size=(T, n))

    def batched(kernel):
        env = MountainCarBatch(n, actions=3, rng=0, kernel=kernel)
        env.reset()
        env.step(actions[0])                                   # compile (numba) outside the timing

        def run():
            env.reset()
            for t in range(T):
                env.step(actions[t])
        return run

    peer = gym.make("MountainCar-v0")
    flat = actions.ravel()[: 20 * T].tolist()

    def run_peer():
        peer.reset(seed=0)
        for a in flat:
            _, _, terminated, truncated, _ = peer.step(a)
            if terminated or truncated:
                peer.reset()

    rate_numba = n * T / best_of(batched("numba"))
    rate_numpy = n * T / best_of(batched("numpy"))
    rate_peer = len(flat) / best_of(run_peer)
    print(f"ours  MountainCarBatch({n}), numba kernel : {rate_numba / 1e6:8.3f} M env-steps/s")
    print(f"ours  MountainCarBatch({n}), NumPy        : {rate_numpy / 1e6:8.3f} M env-steps/s")
    print(f"peer  gymnasium MountainCar-v0, single    : {rate_peer / 1e6:8.3f} M env-steps/s")
    print(f"NumPy reference / peer: {rate_numpy / rate_peer:.1f}x")
    print(f"speed-up ours/peer: {rate_numba / rate_peer:.1f}x")


if __name__ == "__main__":
    main()
