"""course_lib.ou: the OU first-hitting-time formulas, their stability, and the simulator."""
import warnings

import numpy as np
import pytest
from scipy import integrate, special

from course_lib import ou

GRID_T = np.logspace(-6, 3, 200)
GRID_X = [1e-4, 1e-2, 0.3, 1.0, 3.0, 10.0, 100.0]


@pytest.mark.parametrize("x", GRID_X)
def test_density_integrates_to_one_and_has_mean_11(x):
    # integrate in u = log t: the mass sits near t ~ x^2 for small x and near log x for large x
    total = integrate.quad(lambda u: ou.fht_density(np.exp(u), x) * np.exp(u), -60, 12, limit=500)[0]
    mean = integrate.quad(lambda u: ou.fht_density(np.exp(u), x) * np.exp(2 * u), -60, 12, limit=500)[0]
    assert total == pytest.approx(1.0, abs=1e-6)
    assert mean == pytest.approx(float(ou.mean_fht(x)), rel=1e-6)


def test_no_overflow_warnings_over_a_wide_grid():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for x in GRID_X:
            p = ou.fht_density(GRID_T, x)
            c = ou.fht_cdf(GRID_T, x)
            assert np.all(np.isfinite(p)) and np.all(p >= 0)
            assert np.all(np.diff(c) >= -1e-15) and c[-1] == pytest.approx(1.0)
        assert np.isfinite(ou.mean_fht(1e4))


def test_cdf_is_the_integral_of_the_density():
    for x in (0.5, 2.0):
        for t in (0.1, 1.0, 3.0):
            assert ou.fht_cdf(t, x) == pytest.approx(integrate.quad(lambda u: ou.fht_density(u, x), 0, t)[0], abs=1e-9)


def test_mean_matches_the_talks_printed_integral():
    for x in (0.2, 1.0, 2.5):
        printed = np.sqrt(np.pi / 2) * integrate.quad(lambda u: (1 + special.erf(u / np.sqrt(2))) * np.exp(u ** 2 / 2), -x, 0)[0]
        assert float(ou.mean_fht(x)) == pytest.approx(printed, rel=1e-10)


def test_known_values():
    # small start: E[tau] ~ sqrt(pi/2) x;  Brownian limit of the density: x / sqrt(2 pi t^3) exp(-x^2 / 2t) scaled by 2
    assert float(ou.mean_fht(1e-6)) == pytest.approx(np.sqrt(np.pi / 2) * 1e-6, rel=1e-5)
    x, t = 0.05, 1e-3
    bm = x / np.sqrt(2 * np.pi * (2 * t) ** 3) * np.exp(-x ** 2 / (2 * 2 * t)) * 2  # BM with variance 2t
    assert float(ou.fht_density(t, x)) == pytest.approx(bm, rel=5e-3)


def test_original_units_scale():
    eps, sigma, s0, g = 0.5, 0.8, 3.0, 1.0
    x, scale = ou.normalise(s0, g, eps, sigma)
    assert x == pytest.approx(np.sqrt(2 * eps) * (s0 - g) / sigma) and scale == 2.0
    assert float(ou.mean_fht_original(s0, g, eps, sigma)) == pytest.approx(float(ou.mean_fht(x)) / eps)
    total = integrate.quad(lambda t: ou.fht_density_original(t, s0, g, eps, sigma), 0, np.inf, limit=500)[0]
    assert total == pytest.approx(1.0, abs=1e-6)


def test_simulator_mean_and_variance():
    eps, sigma, s0, g, dt, n = 1.0, 0.5, 2.0, 0.0, 1e-2, 100
    paths = ou.simulate_ou(s0, g, eps, sigma, dt=dt, n_steps=n, n_paths=20000, rng=1)
    t = n * dt
    mean = g + (s0 - g) * np.exp(-eps * t)
    var = sigma ** 2 / (2 * eps) * (1 - np.exp(-2 * eps * t))
    se = paths[:, -1].std(ddof=1) / np.sqrt(paths.shape[0])
    assert abs(paths[:, -1].mean() - mean) < 4 * se + 1e-2 * dt          # EM bias O(dt)
    assert paths[:, -1].var(ddof=1) == pytest.approx(var, rel=0.05)
    np.testing.assert_array_equal(paths, ou.simulate_ou(s0, g, eps, sigma, dt=dt, n_steps=n, n_paths=20000, rng=1))


def test_monitoring_bias_is_positive_and_shrinks():
    tau = ou.hitting_times_monitored(1.0, 0.0, 1.0, np.sqrt(2), dt=2e-3, n_steps=6000, n_paths=4000,
                                     strides=(1, 8, 64), rng=2)
    means = [tau[m][np.isfinite(tau[m])].mean() for m in (1, 8, 64)]
    assert means[0] < means[1] < means[2]
    assert np.all(tau[8] >= tau[1]) and np.all(tau[64] >= tau[8])     # coarser monitoring never hits earlier


@pytest.mark.parametrize("call, msg", [
    (lambda: ou.fht_density(1.0, -1.0), "normalised start s0 must be positive"),
    (lambda: ou.mean_fht(0.0), "normalised start s0 must be positive"),
    (lambda: ou.normalise(1.0, 0.0, 0.0, 1.0), "eps must be positive"),
    (lambda: ou.normalise(1.0, 0.0, 1.0, -2.0), "sigma must be positive"),
    (lambda: ou.simulate_ou(1.0, 0.0, -1.0, 1.0, dt=0.1, n_steps=5), "eps \\(goal awareness\\) must be >= 0"),
    (lambda: ou.simulate_ou(1.0, 0.0, 1.0, 1.0, dt=0.0, n_steps=5), "dt must be positive"),
    (lambda: ou.simulate_ou(1.0, 0.0, 1.0, 1.0, dt=0.1, n_steps=0), "n_steps must be an integer >= 1"),
    (lambda: ou.hitting_times_monitored(1.0, 0.0, 1.0, 1.0, dt=0.1, n_steps=5, n_paths=2, strides=(0,)), "strides must be an integer >= 1"),
    (lambda: ou.simulate_ou(1.0, 0.0, 30.0, 1.0, dt=0.1, n_steps=5), r"eps \* dt must be < 2"),
    (lambda: ou.hitting_times_monitored(1.0, 0.0, 30.0, 1.0, dt=0.1, n_steps=5, n_paths=2), r"eps \* dt must be < 2"),
    (lambda: ou.simulate_ou(np.nan, 0.0, 1.0, 1.0, dt=0.1, n_steps=5), "s0 must be a finite real"),
    (lambda: ou.simulate_ou(1.0, 0.0, 1.0, 1.0, dt=0.1, n_steps=5, n_paths=2.5), "n_paths must be an integer"),
    (lambda: ou.fht_density(np.nan, 1.0), "t must not be NaN"),
    (lambda: ou.first_hitting_times(np.zeros(3), 0.0, 0.1), r"paths must have shape"),
])
def test_bad_input(call, msg):
    with pytest.raises(ValueError, match=msg):
        call()


def test_first_hitting_times_on_a_hand_made_path():
    paths = np.array([[3.0, 2.0, 0.5, -1.0], [3.0, 2.5, 2.0, 1.5]])
    np.testing.assert_array_equal(ou.first_hitting_times(paths, 1.0, 0.1), [0.2, np.inf])


def test_quantile_inverts_the_cdf_and_the_integrated_density():
    from scipy.optimize import brentq
    q = np.array([0.01, 0.1, 0.5, 0.9, 0.99])
    for x in (0.05, 1.0, 4.0, 20.0):
        np.testing.assert_allclose(ou.fht_cdf(ou.fht_quantile(q, x), x), q, rtol=1e-10)
        # independently: invert the quadrature of the density (integrated in u = log t)
        mass = lambda t: integrate.quad(lambda u: ou.fht_density(np.exp(u), x) * np.exp(u), -40, np.log(t),
                                        limit=400)[0]
        for qi in (0.1, 0.5, 0.9):
            t_q = brentq(lambda t: mass(t) - qi, 1e-8, 50, xtol=1e-12)
            assert abs(float(ou.fht_quantile(qi, x)) - t_q) < 1e-7 * max(1.0, t_q)
    with pytest.raises(ValueError, match="q must"):
        ou.fht_quantile(1.0, 1.0)


def test_the_stability_bound_is_where_the_recursion_blows_up():
    # just below eps * dt = 2 the factor 1 - eps dt is -0.98: stable; the refused side grows like |1 - eps dt|^k
    paths = ou.simulate_ou(1.0, 0.0, 1.0, 0.0 + 1e-12, dt=1.98, n_steps=200, rng=0)
    assert abs(paths[0, -1]) < 0.1
    assert abs(1 - 2.02) ** 200 > 1e1                                   # what 2.02 would have given
    with pytest.raises(ValueError, match=r"reduce dt below 2"):
        ou.simulate_ou(1.0, 0.0, 1.0, 1.0, dt=2.02, n_steps=200, rng=0)


def test_process_parameters_are_scalars_and_huge_starts_stay_finite():
    with pytest.raises(TypeError, match="s0"):
        ou.normalise(np.ones(3), 0.0, 1.0, 1.0)                 # was: broadcast silently
    with pytest.raises(TypeError, match="s0"):
        ou.fht_density(np.array([0.5, 1.0]), np.ones(3))        # was: numpy's broadcasting error
    with pytest.raises(ValueError, match="g"):
        ou.mean_fht_original(1.0, 2.0, 1.0, 1.0)                 # start below the goal: names s0 and g
    assert np.all(np.isfinite(ou.fht_quantile(np.array([0.2, 0.5]), 1e300)))   # was inf (x ** 2 overflowed)
    with pytest.raises(ValueError, match="t must not be NaN"):
        ou.fht_cdf(np.array([np.nan]), 1.0)
