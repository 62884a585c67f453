"""Run one of the thesis's experiments and record it under ``results/``.

    python -m course_lib.experiments fig6_8 --scale paper     # Q-learning on mountain car, 100 runs, 1e7 iterations
    python -m course_lib.experiments fig6_9 --scale paper     # NPGA on mountain car, 100 runs, 1e5 iterations
    python -m course_lib.experiments fig6_4 --scale paper     # NPGA on URIS, alpha = 1e-5, three betas, 100 runs, 1e5 episodes

Figures 6.3, 6.4 and 6.5 are the three rows (alpha = 1e-6, 1e-5, 1e-4) of the alpha x beta
grid; each runs its three betas as joblib jobs (``--jobs``).  Figure 6.6 is drawn from the
trained weights that ``fig6_4`` records.

Writes ``results/<figure>.npz`` (compressed arrays) and ``results/<figure>.json`` (command,
seed, commit, date, wall time, scale, parameters).  ``--scale default`` runs the notebook's
small version instead (and writes nothing unless ``--save`` is given).
"""
from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from datetime import datetime, timezone

import numpy as np

from . import mountain_car as mc
from . import uris
from .records import RESULTS

FIGURES = {
    "fig6_8": {
        "what": "Q-learning on mountain car (thesis Figure 6.8): greedy episode length vs learning iterations",
        "default": {"n_runs": 16, "checkpoints": [0, 10_000, 30_000, 100_000, 300_000]},
        "paper": {"n_runs": 100, "checkpoints": [0] + np.unique(np.geomspace(1e4, 1e7, 19).astype(int)).tolist()},
        "seed": 20261208,
    },
    "fig6_9": {
        "what": "NPGA 2-10-2 on mountain car (thesis Figure 6.9): episode length vs learning iterations",
        "default": {"n_runs": 10, "n_phases": 80, "alpha": 3e-4, "beta": 0.998},
        "paper": {"n_runs": 100, "n_phases": 200, "alpha": 3e-4, "beta": 0.998},
        "seed": 20261210,
    },
}
for _fig, _alpha, _seed in (("fig6_3", 1e-6, 20261213), ("fig6_4", 1e-5, 20261214), ("fig6_5", 1e-4, 20261215)):
    FIGURES[_fig] = {
        "what": f"NPGA 4-3-4 on URIS target following (thesis Figure {_fig[3:].replace('_', '.')}): total reward "
                f"per episode in bins of 50, alpha = {_alpha:g}, beta in {list(uris.BETAS)}",
        "default": {"n_runs": 10, "n_episodes": 400, "alpha": _alpha, "betas": list(uris.BETAS)},
        "paper": {"n_runs": 100, "n_episodes": 100_000, "alpha": _alpha, "betas": list(uris.BETAS)},
        "seed": _seed,
    }


def run_uris(cfg, seed, progress, n_jobs=-1):
    bins, params = uris.grid(cfg["n_runs"], cfg["n_episodes"], alphas=(cfg["alpha"],), betas=tuple(cfg["betas"]),
                             rng=seed, n_jobs=n_jobs, progress=progress)
    return {"bins": bins[0], "betas": np.asarray(cfg["betas"]), **{f"params_{k}": v[0] for k, v in params.items()}}


def run_fig6_9(cfg, seed, progress):
    lengths, _ = mc.npga(cfg["n_runs"], cfg["n_phases"], alpha=cfg["alpha"], beta=cfg["beta"], rng=seed,
                         progress=progress)
    return {"lengths": lengths, "iterations": 500 * np.arange(cfg["n_phases"] + 1)}


def run_fig6_8(cfg, seed, progress):
    lengths = mc.q_learning(cfg["n_runs"], cfg["checkpoints"], rng=seed, progress=progress)
    return {"lengths": lengths, "checkpoints": np.asarray(cfg["checkpoints"])}


RUNNERS = {"fig6_8": run_fig6_8, "fig6_9": run_fig6_9, "fig6_3": run_uris, "fig6_4": run_uris, "fig6_5": run_uris}


def _commit() -> str:
    try:
        return subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True,
                              cwd=RESULTS.parent).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Run a thesis experiment and record it under results/.")
    ap.add_argument("figure", choices=sorted(FIGURES))
    ap.add_argument("--scale", choices=("default", "paper"), default="paper")
    ap.add_argument("--save", action="store_true", help="also record a default-scale run")
    ap.add_argument("--jobs", type=int, default=-1, help="joblib workers for the URIS grid (default: all cores)")
    args = ap.parse_args(argv)
    spec = FIGURES[args.figure]
    cfg, seed = spec[args.scale], spec["seed"]
    from tqdm.auto import tqdm
    if "checkpoints" in cfg:
        total, unit, extra = cfg["checkpoints"][-1], "it", {}
    elif "betas" in cfg:
        total, unit, extra = len(cfg["betas"]), "setting", {"n_jobs": args.jobs}
    else:
        total, unit, extra = cfg["n_phases"], "phase", {}
    commit = _commit()                          # the code that runs: read before, not after, the run
    t0 = time.perf_counter()
    with tqdm(total=total, desc=f"{args.figure} ({args.scale})", unit=unit) as bar:
        arrays = RUNNERS[args.figure](cfg, seed, bar, **extra)
    wall = time.perf_counter() - t0
    if args.scale == "paper" or args.save:
        RESULTS.mkdir(exist_ok=True)
        np.savez_compressed(RESULTS / f"{args.figure}.npz", **arrays)
        record = {"figure": args.figure, "what": spec["what"], "scale": args.scale,
                  "command": "python -m course_lib.experiments " + " ".join(sys.argv[1:] if argv is None else argv),
                  "seed": seed, "config": cfg, "commit": commit,
                  "date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "wall_time_s": round(wall, 1)}
        (RESULTS / f"{args.figure}.json").write_text(json.dumps(record, indent=2) + "\n")
        print(f"wrote results/{args.figure}.npz and .json ({wall:.0f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
