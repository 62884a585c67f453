r"""The Ornstein–Uhlenbeck view of policy evolution (the talk's eqs. (4)–(11)).

A Gaussian policy whose mean moves the state a fraction :math:`\epsilon` of the way to
the goal each unit of time gives (talk eq. 5)

.. math::  ds_t = \epsilon (g - s_t)\,dt + \sigma\, dW_t ,

an OU process.  Its first hitting time :math:`\tau = \inf\{t > 0: s_t = g\}` (from
:math:`s_0 > g`) measures how fast the policy reaches the goal.  With the normalisation
of eq. (8), :math:`\tilde t = \epsilon t`, :math:`\tilde s = \sqrt{2\epsilon}\,(s-g)/\sigma`,
the process becomes

.. math::  d\tilde s = -\tilde s\, d\tilde t + \sqrt 2\, d\tilde W_{\tilde t}

(the talk's eq. 9 prints the noise coefficient as 2; it is :math:`\sqrt2`), whose hitting
time of 0 from :math:`x = \tilde s_0 > 0` has density and mean

.. math::

    p(\tilde t) = \sqrt{\frac{2}{\pi}}\, \frac{x\, e^{-\tilde t}}{(1 - e^{-2\tilde t})^{3/2}}
                  \exp\Big(-\frac{x^2 e^{-2\tilde t}}{2(1 - e^{-2\tilde t})}\Big)

    E[\tilde\tau] = \sqrt{\frac{\pi}{2}} \int_{-x}^{0} \Big(1 + \operatorname{erf}\frac{u}{\sqrt2}\Big)
                    e^{u^2/2}\, du = \sqrt{\frac{\pi}{2}} \int_0^x \operatorname{erfcx}\frac{y}{\sqrt2}\, dy

(the talk's eq. 10 prints the exponent without its minus sign; eq. 11 is right, and the
``erfcx`` form evaluates it without overflow).  The book's OU chapter (chapter 11) derives and
checks each of these; tests in ``tests/test_ou.py``.

The Euler–Maruyama recursion :math:`s_{k+1} = (1 - \epsilon\Delta t) s_k + \dots` is stable only
for :math:`\epsilon\Delta t < 2` (the factor's modulus below 1); :func:`simulate_ou` and
:func:`hitting_times_monitored` refuse larger steps.

**Arguments.** The process parameters ``s0``, ``g``, ``eps``, ``sigma``, ``dt`` are scalars
(finite reals; ``eps >= 0`` for a simulation -- 0 is Brownian motion -- and ``eps > 0`` where
the normalisation divides by it; ``sigma, dt > 0``); they do not broadcast.  Times ``t`` and
probabilities ``q`` are arrays of any shape (the functions are vectorised over them).
"""
from __future__ import annotations

import numpy as np
from scipy import integrate, special

from ._checks import check_array, check_int, check_real
from .rng import as_generator

__all__ = ["simulate_ou", "first_hitting_times", "hitting_times_monitored", "normalise", "fht_density",
           "fht_cdf", "fht_quantile", "mean_fht", "mean_fht_original", "fht_density_original"]


def _positive(name, x) -> float:
    """A positive finite real scalar, or an error naming it."""
    x = check_real(name, x)
    if not x > 0:
        raise ValueError(f"{name} must be positive and finite; got {x!r}")
    return x


def _euler_maruyama(s0, g, eps, sigma, dt, n_steps, n_paths):
    """The checked settings of an Euler–Maruyama simulation (floats and ints), stability included."""
    s0, g = check_real("s0", s0), check_real("g", g)
    eps = check_real("eps", eps)
    if eps < 0:
        raise ValueError(f"eps (goal awareness) must be >= 0; got {eps}")
    sigma, dt = _positive("sigma", sigma), _positive("dt", dt)
    if not eps * dt < 2:
        raise ValueError(f"eps * dt must be < 2 for the Euler-Maruyama recursion to be stable "
                         f"(|1 - eps dt| < 1); got eps * dt = {eps * dt:g}: reduce dt below {2 / eps:g}")
    return s0, g, eps, sigma, dt, check_int("n_steps", n_steps), check_int("n_paths", n_paths)


def simulate_ou(s0, g, eps, sigma, *, dt: float, n_steps: int, n_paths: int = 1, rng=None) -> np.ndarray:
    """Euler–Maruyama paths of eq. (5), all paths in one array computation.

    :math:`s_{k+1} = s_k + \\epsilon(g - s_k)\\,\\Delta t + \\sigma\\sqrt{\\Delta t}\\,\\xi_k`,
    :math:`\\xi_k \\sim N(0,1)`.

    Returns
    -------
    ndarray, shape (n_paths, n_steps + 1)
        Column 0 is ``s0``.
    """
    s0, g, eps, sigma, dt, n_steps, n_paths = _euler_maruyama(s0, g, eps, sigma, dt, n_steps, n_paths)
    noise = as_generator(rng).standard_normal((int(n_paths), int(n_steps)))
    s = np.empty((int(n_paths), int(n_steps) + 1))
    s[:, 0] = s0
    a, b = 1.0 - eps * dt, sigma * np.sqrt(dt)
    for k in range(int(n_steps)):
        s[:, k + 1] = a * s[:, k] + eps * g * dt + b * noise[:, k]
    return s


def first_hitting_times(paths, g, dt: float) -> np.ndarray:
    """First time each path is at or below ``g`` (monitored at the grid times); shape (n_paths,).

    ``inf`` where a path never gets there.

    Monitoring only at multiples of ``dt`` misses crossings between grid points, so this
    overestimates :math:`\\tau`; the bias shrinks like :math:`\\sqrt{\\Delta t}`.
    """
    paths = check_array("paths", paths, shape=(None, None))
    g = check_real("g", g)
    dt = _positive("dt", dt)
    below = paths[:, 1:] <= g
    hit = below.any(axis=1)
    first = np.argmax(below, axis=1) + 1
    return np.where(hit, first * dt, np.inf)


def hitting_times_monitored(s0, g, eps, sigma, *, dt: float, n_steps: int, n_paths: int, strides=(1,),
                            rng=None):
    """First hitting times of one set of Euler–Maruyama paths, monitored every ``stride`` steps.

    The paths are simulated once at step ``dt`` and never stored; for each stride ``m`` the
    hit is looked for only at times ``m*dt, 2m*dt, ...``.  Comparing strides on the *same*
    paths isolates the discrete-monitoring bias from Monte Carlo noise.

    Returns
    -------
    dict
        ``{m: ndarray (n_paths,)}`` of hitting times (``inf`` where no hit by ``n_steps*dt``).
    """
    s0, g, eps, sigma, dt, n_steps, n_paths = _euler_maruyama(s0, g, eps, sigma, dt, n_steps, n_paths)
    try:
        strides = tuple(strides)
    except TypeError:
        raise ValueError(f"strides must be a sequence of positive integers; got {strides!r}") from None
    if not strides:
        raise ValueError("strides must be positive integers; got none")
    strides = tuple(check_int("strides", m) for m in strides)
    g_rng = as_generator(rng)
    s = np.full(int(n_paths), float(s0))
    tau = {m: np.full(int(n_paths), np.inf) for m in strides}
    a, c, b = 1.0 - eps * dt, eps * g * dt, sigma * np.sqrt(dt)
    for k in range(1, int(n_steps) + 1):
        s = a * s + c + b * g_rng.standard_normal(s.size)
        for m in strides:
            if k % m == 0:
                new = (s <= g) & np.isinf(tau[m])
                tau[m][new] = k * dt
    return tau


def normalise(s0, g, eps, sigma):
    """Eq. (8): the normalised start :math:`\\tilde s_0 = \\sqrt{2\\epsilon}(s_0 - g)/\\sigma` and time scale
    :math:`1/\\epsilon`.

    Scalars in, ``(x, scale)`` out (NumPy floats).
    """
    eps = _positive("eps", eps)
    sigma = _positive("sigma", sigma)
    s0, g = check_real("s0", s0), check_real("g", g)
    return np.sqrt(2 * eps) * np.float64(s0 - g) / sigma, np.float64(1.0) / eps


def _check_x(x) -> float:
    """The normalised start: a positive finite scalar."""
    x = np.float64(check_real("s0", x))        # NumPy semantics: x ** 2 overflows to inf, not OverflowError
    if not x > 0:
        raise ValueError(f"the normalised start s0 must be positive and finite (the process starts above "
                         f"the goal); got s0 = {x!r}")
    return x


def _start_above_goal(s0, g, eps, sigma):
    """:func:`normalise` for the ``*_original`` functions: ``s0 > g`` required, named in the message."""
    x, scale = normalise(s0, g, eps, sigma)
    if not (x > 0 and np.isfinite(x)):
        raise ValueError(f"s0 must lie above the goal g with a finite normalised start "
                         f"sqrt(2 eps) (s0 - g) / sigma; got s0 = {s0!r}, g = {g!r} (normalised start {x!r})")
    return x, scale


def _times(t):
    """Times as a float array; NaN refused (+inf is a time at which the density is 0 and the cdf 1)."""
    t = check_array("t", t, finite=False)
    if np.isnan(t).any():
        raise ValueError(f"t must not be NaN; got {int(np.isnan(t).sum())} NaN entries")
    return t


def fht_density(t, s0):
    """Density of the normalised first hitting time (eq. 10, with the minus sign), vectorised.

    Evaluated in log space with ``expm1`` so it neither overflows nor loses precision for
    small or large ``t`` and ``s0``; ``t`` any array (``t <= 0`` and ``+inf`` give 0), ``s0`` a scalar.
    """
    x = _check_x(s0)
    t = _times(t)
    tt = np.where(t > 0, t, 1.0)
    one_minus = -np.expm1(-2 * tt)                        # 1 - e^{-2t}
    ratio = np.exp(-2 * tt) / one_minus                   # e^{-2t}/(1 - e^{-2t}), no overflow for large t
    with np.errstate(over="ignore"):                      # x ** 2 = inf for a huge start: density 0
        log_p = 0.5 * np.log(2 / np.pi) + np.log(x) - tt - 1.5 * np.log(one_minus) - x ** 2 * ratio / 2
    return np.where(t > 0, np.exp(log_p), 0.0)


def fht_cdf(t, s0):
    """:math:`\\Pr\\{\\tilde\\tau \\le t\\} = \\operatorname{erfc}\\big(x / \\sqrt{2(e^{2t}-1)}\\big)`
    (a time-changed Brownian motion).

    ``t`` any array (``t <= 0`` gives 0, ``+inf`` gives 1); ``s0`` a scalar.
    """
    x = _check_x(s0)
    t = _times(t)
    tt = np.where(t > 0, t, 1.0)
    # e^{2t} - 1 = e^{2t}(1 - e^{-2t}); erfc(x e^{-t} / sqrt(2(1 - e^{-2t}))) avoids overflow for large t
    return np.where(t > 0, special.erfc(x * np.exp(-tt) / np.sqrt(2 * -np.expm1(-2 * tt))), 0.0)


def fht_quantile(q, s0):
    r"""The ``q``-quantile (array) of the normalised first hitting time, the inverse of :func:`fht_cdf`.

    Solving :math:`\operatorname{erfc}\big(x e^{-t}/\sqrt{2(1 - e^{-2t})}\big) = q` for :math:`t`:
    with :math:`z = \operatorname{erfc}^{-1}(q)`, :math:`t_q = \tfrac12\ln\big(1 + x^2/(2z^2)\big)`
    (the Lévy quantile :math:`x^2/2z^2` of the Brownian hitting time, through the time
    change :math:`\tilde\tau = \frac12\ln(1 + U)`).  ``q`` in (0, 1).
    """
    x = _check_x(s0)
    q = check_array("q", q, finite=False)
    if np.any(~(q > 0)) or np.any(~(q < 1)):
        raise ValueError("q must lie strictly between 0 and 1")
    z = special.erfcinv(q)
    with np.errstate(over="ignore"):
        y = x ** 2 / (2 * z ** 2)
    big = ~np.isfinite(y)                       # x^2 overflowed: ln(1 + y) = ln y to double precision
    small_branch = 0.5 * np.log1p(np.where(big, 0.0, y))
    return np.where(big, np.log(x) - np.log(z) - 0.5 * np.log(2.0), small_branch)[()]


def mean_fht(s0):
    """Eq. (11), :math:`E[\\tilde\\tau] = \\sqrt{\\pi/2}\\int_0^{x}\\operatorname{erfcx}(y/\\sqrt2)\\,dy`.

    ``s0`` (the normalised start ``x``) a scalar ``> 0``.
    """
    x = _check_x(s0)
    return np.sqrt(np.pi / 2) * np.float64(integrate.quad(lambda y: special.erfcx(y / np.sqrt(2)), 0.0, x,
                                                           limit=200)[0])


def mean_fht_original(s0, g, eps, sigma):
    """Mean hitting time of the goal in the units of eq. (5): :math:`E[\\tau] = E[\\tilde\\tau]/\\epsilon`."""
    x, scale = _start_above_goal(s0, g, eps, sigma)
    return mean_fht(x) * scale


def fht_density_original(t, s0, g, eps, sigma):
    """Density of :math:`\\tau` in original units: :math:`\\epsilon\\, p(\\epsilon t)`."""
    x, scale = _start_above_goal(s0, g, eps, sigma)
    return fht_density(_times(t) / scale, x) / scale
