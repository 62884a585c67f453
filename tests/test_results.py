"""Every cached paper-scale result must be reproducible from its recorded seed: recompute a prefix, bit for bit."""
import json
from pathlib import Path

import numpy as np
import pytest

from course_lib.experiments import mountain_car as mc

RESULTS = Path(__file__).resolve().parents[1] / "results"
RECORDS = sorted(RESULTS.glob("*.json"))


def test_records_have_provenance():
    for path in RECORDS:
        rec = json.loads(path.read_text())
        for key in ("command", "seed", "commit", "date", "wall_time_s", "config", "scale"):
            assert key in rec, f"{path.name} lacks {key}"
        assert (RESULTS / f"{rec['figure']}.npz").exists()


@pytest.mark.parametrize("path", [p for p in RECORDS if p.stem == "fig6_8"], ids=lambda p: p.stem)
def test_fig6_8_prefix_recomputes_bit_identically(path):
    rec = json.loads(path.read_text())
    cached = np.load(RESULTS / "fig6_8.npz")
    prefix = rec["config"]["checkpoints"][:2]
    again = mc.q_learning(rec["config"]["n_runs"], prefix, rng=rec["seed"])
    np.testing.assert_array_equal(cached["checkpoints"][:2], prefix)
    np.testing.assert_array_equal(cached["lengths"][:, :2], again)


@pytest.mark.parametrize("path", [p for p in RECORDS if p.stem == "fig6_9"], ids=lambda p: p.stem)
def test_fig6_9_prefix_recomputes_bit_identically(path):
    rec = json.loads(path.read_text())
    cfg = rec["config"]
    cached = np.load(RESULTS / "fig6_9.npz")
    again, _ = mc.npga(cfg["n_runs"], 2, alpha=cfg["alpha"], beta=cfg["beta"], rng=rec["seed"])
    np.testing.assert_array_equal(cached["lengths"][:, :3], again)


@pytest.mark.parametrize("path", [p for p in RECORDS if p.stem in ("fig6_3", "fig6_4", "fig6_5")], ids=lambda p: p.stem)
def test_uris_prefix_recomputes_bit_identically(path):
    from course_lib.experiments import uris

    rec = json.loads(path.read_text())
    cfg = rec["config"]
    cached = np.load(RESULTS / f"{rec['figure']}.npz")
    again, _ = uris.grid(cfg["n_runs"], uris.BIN, alphas=(cfg["alpha"],), betas=tuple(cfg["betas"]), rng=rec["seed"])
    assert cached["bins"].shape == (len(cfg["betas"]), cfg["n_runs"], cfg["n_episodes"] // uris.BIN)
    np.testing.assert_array_equal(cached["bins"][:, :, :1], again[0])
