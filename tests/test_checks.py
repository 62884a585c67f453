"""course_lib._checks: the shared argument checks accept what they promise and name what they reject."""
import numpy as np
import pytest

from course_lib._checks import check_int, check_real


def test_check_real_ranges():
    assert check_real("alpha", 1, low=0) == 1.0 and isinstance(check_real("alpha", np.float32(0.5)), float)
    assert check_real("beta", 0.0, low=0, high=1, high_open=True) == 0.0
    for x, kw in [(0.0, {"low": 0, "low_open": True}), (1.0, {"high": 1, "high_open": True}), (-1e-9, {"low": 0})]:
        with pytest.raises(ValueError, match=r"beta must satisfy"):
            check_real("beta", x, **kw)
    for bad in (float("nan"), float("inf"), "0.1", True, None):
        with pytest.raises(ValueError, match="gamma must be a finite real number"):
            check_real("gamma", bad)


def test_check_int():
    assert check_int("n_runs", np.int64(3)) == 3 and type(check_int("n_runs", np.int64(3))) is int
    assert check_int("n_evals", 2, low=2) == 2
    for bad, kw in [(0, {}), (1, {"low": 2}), (1.0, {}), (True, {}), ("3", {})]:
        with pytest.raises(ValueError, match="n_runs must be an integer >= "):
            check_int("n_runs", bad, **kw)
