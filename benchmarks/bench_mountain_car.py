"""Throughput of the batched thesis mountain car against Gymnasium's vector API.

Ours: ``MountainCarBatch`` steps N cars as one NumPy computation.
Peer: ``gymnasium.vector.SyncVectorEnv`` of ``MountainCar-v0`` (the same physics,
the standard way to step N copies).  Both run the same random actions for the same
number of steps in this process; the ratio is printed last.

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

    ours = MountainCarBatch(n, actions=3, rng=0)

    def run_ours():
        ours.reset()
        for t in range(T):
            ours.step(actions[t])

    peer = gym.vector.SyncVectorEnv([lambda: gym.make("MountainCar-v0", max_episode_steps=200)] * n)

    def run_peer():
        peer.reset(seed=0)
        for t in range(T):
            peer.step(actions[t])

    t_ours, t_peer = best_of(run_ours), best_of(run_peer)
    steps = n * T
    print(f"ours  MountainCarBatch        : {steps / t_ours / 1e6:8.3f} M env-steps/s")
    print(f"peer  gymnasium SyncVectorEnv : {steps / t_peer / 1e6:8.3f} M env-steps/s")
    print(f"speed-up ours/peer: {t_peer / t_ours:.1f}x")


if __name__ == "__main__":
    main()
