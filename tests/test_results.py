"""Every cached paper-scale result must be reproducible from its recorded seed: recompute a prefix, bit for bit."""
import numpy as np
import pytest

from course_lib.experiments import mountain_car as mc
from course_lib.experiments.records import RESULTS, load_record

NAMES = sorted(p.stem for p in RESULTS.glob("*.json"))


def _records(*names):
    return [n for n in NAMES if n in names]


@pytest.mark.parametrize("name", NAMES)
def test_records_have_provenance(name):
    rec = load_record(name)                                  # the .json and its .npz both exist
    for key in ("command", "seed", "commit", "date", "wall_time_s", "config", "scale"):
        assert key in rec.meta, f"{name}.json lacks {key}"
    assert rec.meta["figure"] == name


@pytest.mark.parametrize("name", _records("fig6_8"))
def test_fig6_8_prefix_recomputes_bit_identically(name):
    rec = load_record(name)
    prefix = rec.meta["config"]["checkpoints"][:2]
    again = mc.q_learning(rec.meta["config"]["n_runs"], prefix, rng=rec.meta["seed"])
    np.testing.assert_array_equal(rec["checkpoints"][:2], prefix)
    np.testing.assert_array_equal(rec["lengths"][:, :2], again)


@pytest.mark.parametrize("name", _records("fig6_9"))
def test_fig6_9_prefix_recomputes_bit_identically(name):
    rec = load_record(name)
    cfg = rec.meta["config"]
    again, _ = mc.npga(cfg["n_runs"], 2, alpha=cfg["alpha"], beta=cfg["beta"], rng=rec.meta["seed"])
    np.testing.assert_array_equal(rec["lengths"][:, :3], again)


@pytest.mark.parametrize("name", _records("fig6_3", "fig6_4", "fig6_5"))
def test_uris_prefix_recomputes_bit_identically(name):
    from course_lib.experiments import uris

    rec = load_record(name)
    cfg = rec.meta["config"]
    again, _ = uris.grid(cfg["n_runs"], uris.BIN, alphas=(cfg["alpha"],), betas=tuple(cfg["betas"]),
                         rng=rec.meta["seed"])
    assert rec["bins"].shape == (len(cfg["betas"]), cfg["n_runs"], cfg["n_episodes"] // uris.BIN)
    np.testing.assert_array_equal(rec["bins"][:, :, :1], again[0])
