r"""Baxter & Bartlett: GPOMDP (gradient estimation) and OLPOMDP (on-line learning), eqs. (3.9)–(3.11).

Eligibility trace and update, thesis eqs. (3.10)–(3.11) and its Algorithm 1:

.. math::

    z_{t+1} = \beta z_t + \frac{\nabla\mu_{u_t}(\theta, y_t)}{\mu_{u_t}(\theta, y_t)}       \qquad (3.10)

    \theta_{t+1} = \theta_t + \alpha_t\, r(i_{t+1})\, z_{t+1}                                \qquad (3.11)

GPOMDP keeps :math:`\theta` fixed and averages, :math:`\Delta_T = \frac1T\sum_{t<T} r_{t+1} z_{t+1}`,
an estimate of :math:`\nabla_\beta\eta` (:func:`course_lib.pg.exact.beta_gradient`), which
tends to :math:`\nabla\eta` as :math:`\beta\to1` (3.9) at the price of variance; chapter 3
derives the limit (Theorem ``ch03-thm-gpomdp``).  OLPOMDP
applies (3.11) at every step.  Neither needs the transition probabilities: they work on
POMDPs.

=====================  ===============  ========================================
array                  shape            meaning
=====================  ===============  ========================================
``theta``              (R, K, A)        parameters, one set per independent run
``z``                  (R, K, A)        eligibility trace (3.10)
``r``                  (R,)             reward :math:`r_{t+1}` of each run
estimate (returned)    (R, K, A)        :math:`\Delta_T` of each run
=====================  ===============  ========================================
"""
from __future__ import annotations

import numpy as np

from .._checks import check_int, check_real
from ..rng import as_generator
from . import exact
from .results import LearningResult, Recorder
from .simulation import fixed_policy_simulator

__all__ = ["gpomdp_estimate", "olpomdp"]


def gpomdp_estimate(mdp, policy, theta, *, beta: float, T: int, n_runs: int = 1, rng=None, mu0="stationary"):
    """``n_runs`` independent GPOMDP estimates :math:`\\Delta_T` at fixed ``theta``.

    Parameters
    ----------
    theta : array_like, shape (K, A)
    beta : float, 0 <= beta < 1
    T : int
        Length of each sample path.
    mu0 : "stationary" or array_like (S,)
        Start distribution; ``"stationary"`` starts each path from :math:`d_\\pi`, so that
        :func:`course_lib.pg.exact.gpomdp_expectation` is the exact mean.

    Returns
    -------
    ndarray, shape (n_runs, K, A)

    Notes
    -----
    Implements Algorithm ``ch03-alg-gpomdp`` (chapter 3): step *k* of the box is the code marked
    ``# step k``. Runs are batched; the average is kept as a
    sum and divided by :math:`T` at the end.
    """
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    T, n_runs = check_int("T", T), check_int("n_runs", n_runs)
    sim, thetas = fixed_policy_simulator(mdp, policy, theta, n_runs, rng, mu0)   # step 1: s_0 ~ mu0
    s = sim.s                                                    # step 1
    z = np.zeros((n_runs, *policy.shape))                        # step 1
    delta = np.zeros_like(z)                                     # step 1
    for _ in range(T):                                           # step 2
        obs = policy.obs_of[s]                                   # step 2.1
        a, score = policy.act(thetas, obs, sim.rng, check=False)              # step 2.1
        z = beta * z + score                                     # step 2.1: (3.10)
        s, r, *_ = sim.step_unchecked(a)                         # step 2.2
        delta += r[:, None, None] * z                            # step 2.2
    return delta / T                                             # step 3


def olpomdp(mdp, policy, *, alpha: float, beta: float, n_steps: int, n_runs: int = 1, theta0=None,
            n_evals: int = 50, rng=None, mu0=None) -> LearningResult:
    """OLPOMDP, the on-line form of Baxter & Bartlett's algorithm (thesis Algorithm 1).

    Parameters
    ----------
    alpha : float > 0
        Constant step size :math:`\\alpha_t = \\alpha`.
    beta : float, 0 <= beta < 1
    n_steps, n_runs : int
    theta0 : array_like, shape (K, A) or (n_runs, K, A), optional
    n_evals : int
        Number of checkpoints at which the exact :math:`\\eta(\\theta_t)` is recorded.

    Raises
    ------
    ValueError
        Bad hyperparameters, a ``mu0`` that is not a distribution, a non-finite ``theta0``.
    FloatingPointError
        If a run's parameters become NaN/inf or exceed 1e12 in magnitude (step size too large).

    Notes
    -----
    Implements Algorithm ``ch03-alg-olpomdp`` (chapter 3): step *k* of the box is the code marked
    ``# step k``. Runs are batched; the step size is the
    constant :math:`\\alpha` where Algorithm 1 has :math:`\\alpha_t`.
    """
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    exact.check_model(mdp, policy)
    theta = policy.batch_theta(theta0, n_runs)                 # step 1
    rec = Recorder(mdp, policy, n_steps, n_evals, "OLPOMDP")
    g = as_generator(rng)
    sim = mdp.simulator(n_runs, mu0, rng=g)                    # step 1
    s, _ = sim.reset()                                         # step 1: s_0 ~ mu0
    z = np.zeros_like(theta)                                   # step 1
    for t in range(n_steps):                                   # step 2
        rec.record(t, theta)
        obs = policy.obs_of[s]                                 # step 2.1
        a, score = policy.act(theta, obs, g, check=False)                # step 2.1
        z = beta * z + score                                   # step 2.1: (3.10)
        s, r, *_ = sim.step_unchecked(a)                       # step 2.2
        theta = theta + alpha * r[:, None, None] * z           # step 2.2: (3.11)
    rec.record(n_steps, theta)
    return rec.result(theta, z=z)                              # step 3
