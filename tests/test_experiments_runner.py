"""The experiment runner: default scale writes nothing unless asked; a saved record carries its provenance."""
import json

import numpy as np
import pytest

from course_lib.experiments import __main__ as runner
from course_lib.experiments import uris


def test_uris_figures_cover_the_alpha_rows():
    assert [runner.FIGURES[f]["paper"]["alpha"] for f in ("fig6_3", "fig6_4", "fig6_5")] == list(uris.ALPHAS)
    for f in ("fig6_3", "fig6_4", "fig6_5"):
        paper = runner.FIGURES[f]["paper"]
        assert paper["n_runs"] == 100 and paper["n_episodes"] == 100_000 and paper["betas"] == list(uris.BETAS)


def test_default_scale_writes_only_with_save(tmp_path, monkeypatch):
    monkeypatch.setattr(runner, "RESULTS", tmp_path)
    small = {"n_runs": 2, "n_episodes": 100, "alpha": 1e-4, "betas": [0.9, 0.99]}
    monkeypatch.setitem(runner.FIGURES["fig6_5"], "default", small)
    assert runner.main(["fig6_5", "--scale", "default", "--jobs", "1"]) == 0
    assert list(tmp_path.iterdir()) == []
    assert runner.main(["fig6_5", "--scale", "default", "--jobs", "1", "--save"]) == 0
    rec = json.loads((tmp_path / "fig6_5.json").read_text())
    for key in ("command", "seed", "commit", "date", "wall_time_s", "config", "scale"):
        assert key in rec
    assert rec["config"] == small and rec["scale"] == "default" and "--save" in rec["command"]
    data = np.load(tmp_path / "fig6_5.npz")
    assert data["bins"].shape == (2, 2, 2) and data["params_W1"].shape == (2, 2, 3, 4)
    again, _ = uris.grid(2, 100, alphas=(1e-4,), betas=(0.9, 0.99), rng=rec["seed"], n_jobs=1)
    np.testing.assert_array_equal(data["bins"], again[0])


def test_unknown_figure_is_refused():
    with pytest.raises(SystemExit):
        runner.main(["fig9_9"])
