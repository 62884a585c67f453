r"""Ng & Jordan's PEGASUS: policy search on scenarios with their randomness fixed, eq. (3.37) (chapter 6).

A stochastic simulator is a deterministic function of its state, action *and random
numbers*.  PEGASUS {cite}`ng2000` draws the random numbers once — ``n`` *scenarios*, each a
start state and a sequence of noise vectors — and evaluates every policy on the same ones:

.. math:: \hat V(\pi) = \frac1n\sum_{i=1}^n \big[R(s^i_0) + \gamma R(s^i_1) + \dots + \gamma^f R(s^i_f)\big] \qquad (3.37)

Now :math:`\hat V` is a deterministic function of the policy parameters (same
:math:`\theta`, same value, bit for bit), differences :math:`\hat V(\theta') - \hat V(\theta)` are
free of the simulator's noise (common random numbers), and any standard optimiser can
search it (:func:`pegasus_search`, Algorithm ``ch06-alg-pegasus`` of chapter 6).  The price
is that :math:`\hat V` is an estimate fitted to ``n`` scenarios: its maximum is biased upwards,
so the policy found is judged on fresh ones (:func:`fresh_value`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scipy.optimize import minimize

from .._checks import ArgumentTypeError, check_array, check_int, check_real
from ..rng import as_generator
from ..stats import mean_se

__all__ = ["Scenarios", "SearchResult", "draw_scenarios", "pegasus_value", "pegasus_search", "fresh_value",
           "NoisyCart"]


@dataclass(frozen=True)
class Scenarios:
    """Recorded randomness: start states (n, state_dim) and noise (n, horizon, noise_dim)."""
    starts: np.ndarray
    noise: np.ndarray

    def __post_init__(self):
        starts = check_array("starts", self.starts)
        noise = check_array("noise", self.noise)
        if starts.ndim != 2 or noise.ndim != 3 or len(starts) != len(noise) or len(starts) == 0:
            raise ValueError(f"starts and noise must have shapes (n, state_dim) and (n, horizon, noise_dim) with "
                             f"the same n >= 1; got shapes {starts.shape} and {noise.shape}")

    @property
    def n(self) -> int:
        """Number of scenarios."""
        return len(self.starts)


def _check_model(model) -> None:
    """A simulation model: ``sample_starts(n, rng)``, ``noise_dim`` and ``returns(theta, starts, noise, gamma)``."""
    missing = [k for k in ("sample_starts", "noise_dim", "returns") if not hasattr(model, k)]
    if missing:
        raise ArgumentTypeError(f"model must provide sample_starts, noise_dim and returns (e.g. NoisyCart); "
                                f"got {type(model).__name__} without {', '.join(missing)}")


def _check_gamma(gamma) -> float:
    return check_real("gamma", gamma, low=0.0, high=1.0)


def draw_scenarios(model, n: int, horizon: int, rng=None) -> Scenarios:
    """``n`` scenarios for ``model`` (which provides ``sample_starts(n, rng)`` and ``noise_dim``)."""
    _check_model(model)
    n, horizon = check_int("n", n), check_int("horizon", horizon)
    g = as_generator(rng)
    starts = model.sample_starts(n, g)
    noise = g.standard_normal((n, horizon, model.noise_dim))
    s = Scenarios(starts, noise)
    s.starts.setflags(write=False)
    s.noise.setflags(write=False)
    return s


def pegasus_value(model, theta, scenarios: Scenarios, gamma: float = 1.0) -> float:
    """:math:`\\hat V(\\theta)` of (3.37): the mean discounted return over the fixed scenarios."""
    _check_model(model)
    if not isinstance(scenarios, Scenarios):
        raise ArgumentTypeError(f"scenarios must be Scenarios (from draw_scenarios); got {type(scenarios).__name__}")
    theta = check_array("theta", theta, shape=(None,))
    return float(model.returns(theta, scenarios.starts, scenarios.noise, _check_gamma(gamma)).mean())


@dataclass(frozen=True)
class SearchResult:
    r"""What :func:`pegasus_search` found.

    Attributes
    ----------
    theta : ndarray
        The point :math:`\hat\theta` where the optimiser stopped: a local maximiser of
        :math:`\hat V_m` if ``success``, not necessarily the global one.
    value : float
        :math:`\hat V_m(\hat\theta)` on the search's own scenarios — optimistic (biased upwards).
    scenarios : Scenarios
        The ``m`` scenarios the search fixed.
    nfev : int
        Evaluations of :math:`\hat V_m` the optimiser made.
    success : bool
        Whether L-BFGS-B reported convergence (``scipy.optimize.OptimizeResult.success``).
    message : str
        The optimiser's own account of why it stopped.
    """
    theta: np.ndarray
    value: float
    scenarios: Scenarios
    nfev: int
    success: bool = True
    message: str = ""


def pegasus_search(model, n: int, horizon: int, x0, *, bounds=None, gamma: float = 1.0, rng=None) -> SearchResult:
    r"""PEGASUS: fix ``n`` scenarios, then maximise :math:`\hat V_n(\theta)` of (3.37) with L-BFGS-B.

    Parameters
    ----------
    model : object
        Provides ``sample_starts(n, rng)``, ``noise_dim`` and ``returns(theta, starts, noise, gamma)``
        (e.g. :class:`NoisyCart`).
    n, horizon : int
        Number of scenarios and steps per scenario.
    x0 : array_like
        Starting parameters :math:`\theta_0`.
    bounds : sequence of (low, high), optional
        Box constraints for L-BFGS-B.
    gamma : float
        Discount of (3.37).
    rng : None, int, SeedSequence or Generator
        Draws the scenarios (the only randomness of the search).

    Returns
    -------
    SearchResult

    Notes
    -----
    Implements Algorithm ``ch06-alg-pegasus`` (chapter 6): step *k* of the box is the code
    marked ``# step k``.  The optimiser is SciPy's L-BFGS-B with its own finite-difference
    gradients; on fixed scenarios :math:`\hat V_n` is a deterministic function, so those
    differences carry no simulation noise.  L-BFGS-B finds a *local* maximiser at best; whether
    it converged is recorded in ``success`` and ``message`` (check them: a search that stopped
    early returns wherever it stopped).  The returned ``value`` is optimistic: judge
    ``theta`` on fresh scenarios with :func:`fresh_value`.
    """
    x0 = check_array("x0", x0, shape=(getattr(model, "n_weights", None),))
    gamma = _check_gamma(gamma)
    if bounds is not None:
        bounds = _check_bounds(bounds, len(x0))
    scenarios = draw_scenarios(model, n, horizon, rng)                     # step 1

    def negative_value(theta):                                              # step 2
        return -pegasus_value(model, theta, scenarios, gamma)

    res = minimize(negative_value, x0=x0, method="L-BFGS-B", bounds=bounds)  # step 3
    return SearchResult(np.asarray(res.x), float(-res.fun), scenarios, int(res.nfev),  # step 4
                        bool(res.success), str(res.message))


def _check_bounds(bounds, dim):
    """``bounds``: ``dim`` pairs ``(low, high)`` with ``low <= high`` (``None`` for an open end)."""
    try:
        pairs = [tuple(b) for b in bounds]
    except TypeError:
        raise ArgumentTypeError(f"bounds must be a sequence of (low, high) pairs; got {bounds!r}") from None
    if len(pairs) != dim or any(len(p) != 2 for p in pairs):
        raise ValueError(f"bounds must hold {dim} pairs (low, high), one per parameter; got {bounds!r}")
    for k, (lo, hi) in enumerate(pairs):
        lo = None if lo is None else check_real(f"bounds[{k}][0]", lo)
        hi = None if hi is None else check_real(f"bounds[{k}][1]", hi)
        if lo is not None and hi is not None and lo > hi:
            raise ValueError(f"bounds[{k}] must satisfy low <= high; got ({lo}, {hi})")
    return bounds


def fresh_value(model, theta, n: int, horizon: int, gamma: float = 1.0, rng=None) -> tuple[float, float]:
    """Mean and standard error (:func:`course_lib.stats.mean_se`) of the return on ``n >= 2`` fresh scenarios.

    An honest evaluation of ``theta``, on scenarios no search has seen.
    """
    _check_model(model)
    theta = check_array("theta", theta, shape=(None,))
    n, gamma = check_int("n", n, low=2), _check_gamma(gamma)
    s = draw_scenarios(model, n, horizon, rng)
    m, se = mean_se(model.returns(theta, s.starts, s.noise, gamma))
    return float(m), float(se)


class NoisyCart:
    r"""A two-parameter test problem: push a noisy cart to the origin.

    :math:`x' = x + \Delta t\,v`, :math:`v' = v + \Delta t\,(u + \sigma\xi)`, :math:`\xi \sim N(0,1)` (the
    scenario noise), with the linear controller :math:`u = \operatorname{clip}(-k_1x - k_2v, \pm u_{\max})`,
    :math:`\theta = (k_1, k_2)`, reward :math:`-(x^2 + 0.1u^2)` per step; starts uniform in
    :math:`[-1, 1]^2`.  ``dt > 0``; ``sigma >= 0`` (``0``: a deterministic cart);
    ``u_max`` in :math:`(0, \infty]` (``np.inf``: no clip).

    :meth:`returns` also accepts a complex :math:`\theta` (the clip then acts on the real
    part), so that :math:`\partial\hat V/\partial\theta_k = \operatorname{Im}\hat V(\theta + ihe_k)/h`
    by complex-step differentiation, exact to round-off where no force is clipped.
    """

    state_dim, noise_dim, n_weights = 2, 1, 2

    def __init__(self, *, dt: float = 0.1, sigma: float = 2.0, u_max: float = 5.0):
        self.dt = check_real("dt", dt, low=0.0, low_open=True)
        self.sigma = check_real("sigma", sigma, low=0.0)
        if isinstance(u_max, (float, np.floating)) and u_max == np.inf:
            self.u_max = u_max                                   # no clip
        else:
            self.u_max = check_real("u_max", u_max, low=0.0, low_open=True)

    def sample_starts(self, n: int, rng=None) -> np.ndarray:
        """``n`` start states uniform in :math:`[-1, 1]^2`, shape (n, 2)."""
        return as_generator(rng).uniform(-1, 1, (check_int("n", n), 2))

    def returns(self, theta, starts, noise, gamma: float = 1.0) -> np.ndarray:
        """Discounted return of ``theta`` (2,) (real or complex) on each scenario: starts (n, 2), noise (n, H, 1); (n,)."""
        theta = check_array("theta", theta, shape=(2,), allow_complex=True)
        starts = check_array("starts", starts, shape=(None, 2))
        noise = check_array("noise", noise, shape=(len(starts), None, 1))
        gamma = _check_gamma(gamma)
        x, v = starts.T
        total = np.zeros(len(x), dtype=theta.dtype)
        for t in range(noise.shape[1]):
            raw = -theta[0] * x - theta[1] * v
            # clip(raw, -u_max, u_max), written so that a complex raw keeps its imaginary part inside
            u = np.where(np.abs(raw.real) <= self.u_max, raw, np.sign(raw.real) * self.u_max)
            x, v = x + self.dt * v, v + self.dt * (u + self.sigma * noise[:, t, 0])
            total += gamma ** t * -(x ** 2 + 0.1 * u ** 2)
        return total
