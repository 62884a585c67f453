"""One URIS learning episode (NPGA 4-3-4, 100 runs, 500 steps): the numba kernel against the NumPy reference.

Ours: ``course_lib.experiments._uris_kernel.episode_numba``.  Peer: the readable reference
``course_lib.experiments.uris.episode_numpy`` (``URISBatch.step`` plus the network's
methods, batched over runs) — the profile that justified the kernel.  Same episode, same
random numbers, in this process; the ratio is printed last.  The time per run-step sets
the paper-scale wall time: the thesis's grid is 4.5e10 run-steps.

    .venv/bin/python benchmarks/bench_uris.py [--runs 100]
"""
import argparse

import numpy as np

from _timing import best_of  # benchmarks/_timing.py (scripts run from benchmarks/)

from course_lib.envs.uris import EPISODE_STEPS, URISBatch
from course_lib.experiments import uris
from course_lib.experiments._uris_kernel import episode_numba
from course_lib.npga import SoftmaxNetwork


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    R = ap.parse_args().runs

    def timed(episode):
        def run():
            g = np.random.default_rng(0)
            net = SoftmaxNetwork(4, 3, 4, n_runs=R, rng=g)
            batch = URISBatch(R, rng=g)
            batch.reset()
            episode(net, net.zeros_like(), batch, g.random((EPISODE_STEPS, R)), alpha=1e-5, beta=0.999)
        run()                                                   # compile (numba) outside the timing
        return best_of(run)

    t_ours, t_peer = timed(episode_numba), timed(uris.episode_numpy)
    per_step = t_ours / (R * EPISODE_STEPS)
    print(f"ours  numba episode  : {t_ours * 1e3:8.1f} ms  ({per_step * 1e9:.0f} ns per run-step)")
    print(f"peer  NumPy episode  : {t_peer * 1e3:8.1f} ms")
    print(f"paper-scale URIS grid at this speed: {4.5e10 * per_step / 3600:.1f} CPU-hours")
    print(f"speed-up ours/peer: {t_peer / t_ours:.1f}x")


if __name__ == "__main__":
    main()
