"""Exact MDP solvers: FiniteMDP.policy_iteration / value_iteration against a textbook loop.

Peer: value iteration written as the plain triple loop of Sutton & Barto's pseudocode
(the way most course code does it), on the same random MDP and tolerance.  Both give
the same V* (checked); the ratio is printed last.

    .venv/bin/python benchmarks/bench_mdp.py [--states 200] [--actions 4]
"""
import argparse
import time

import numpy as np

from course_lib.mdp import FiniteMDP


def loop_value_iteration(P, R, gamma, tol):
    S, A = len(P), len(P[0])
    v = [0.0] * S
    while True:
        delta, new = 0.0, [0.0] * S
        for s in range(S):
            best = -np.inf
            for a in range(A):
                q = R[s][a] + gamma * sum(P[s][a][t] * v[t] for t in range(S))
                best = max(best, q)
            new[s] = best
            delta = max(delta, abs(best - v[s]))
        v = new
        if delta <= tol * (1 - gamma) / gamma:
            return np.array(v)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=100)
    ap.add_argument("--actions", type=int, default=4)
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    P = rng.random((args.states, args.actions, args.states)) ** 8
    P /= P.sum(axis=2, keepdims=True)
    R = rng.normal(size=(args.states, args.actions))
    mdp = FiniteMDP(P, R, 0.9)

    t0 = time.perf_counter()
    v_ours = mdp.value_iteration(tol=1e-8).v
    t_ours = time.perf_counter() - t0
    t0 = time.perf_counter()
    v_pi = mdp.policy_iteration().v
    t_pi = time.perf_counter() - t0
    t0 = time.perf_counter()
    v_peer = loop_value_iteration(P.tolist(), R.tolist(), 0.9, 1e-8)
    t_peer = time.perf_counter() - t0
    assert np.max(np.abs(v_ours - v_peer)) < 1e-7 and np.max(np.abs(v_pi - v_peer)) < 1e-7

    print(f"ours  FiniteMDP.value_iteration : {t_ours * 1e3:9.2f} ms")
    print(f"ours  FiniteMDP.policy_iteration: {t_pi * 1e3:9.2f} ms")
    print(f"peer  pure-Python value iteration: {t_peer * 1e3:9.2f} ms")
    print(f"speed-up ours/peer (value iteration): {t_peer / t_ours:.0f}x")


if __name__ == "__main__":
    main()
