r"""REINFORCE on a continuing task, cut into renewal cycles, with the adaptive baseline (3.4).

Thesis eqs. (3.1), (3.4), (3.5), with :math:`e = \nabla_\theta \ln \mu_a(\theta, y)`:

.. math::

    \Delta\theta = \alpha (r - b)\, e                                             \qquad (3.1)

    \bar r(t) = \kappa\, r(t-1) + (1-\kappa)\,\bar r(t-1)                          \qquad (3.4)

    \theta(t+1) = \theta(t) + \alpha\,(r(t) - \bar r(t))\, e(t)                    \qquad (3.5)

(the thesis calls the averaging rate of (3.4) :math:`\gamma`; it is no discount factor,
so it is ``baseline_rate`` = :math:`\kappa` here).  Equation (3.5) is the
*immediate-reward* form: :math:`r(t)` is the consequence of :math:`e(t)` alone.  With
delayed rewards the sums must run over an episode.  Here an episode is a *renewal
cycle*: it ends each time the chain re-enters a recurrent ``reset_state`` :math:`i^*`
(regenerative cycles, as in Marbach's method).  Two episode-level forms differ in
where the baseline is subtracted:

* **renewal form, per-step baseline** (what :func:`reinforce` and, by default,
  :func:`reinforce_estimate` do): the baseline is subtracted at every step,

  .. math:: \Delta\theta = \alpha \sum_{t<T} (r(t) - \bar r(t)) \cdot \sum_{t<T} e(t),

  so an episode of length :math:`T` is charged :math:`\approx \bar r\,T`.  With
  :math:`\bar r = \eta` its expected step is :math:`\alpha E[T]\,\nabla\eta`: it follows the
  **average reward** :math:`\eta`, because :math:`E[(R - \eta T)\sum e] = \nabla E[R] -
  \eta\nabla E[T] = E[T]\nabla\eta` when :math:`\eta = E[R]/E[T]` (renewal theory).  It is
  the model-free counterpart of Marbach and Tsitsiklis's cycle estimator.
* **Williams' episodic form** (Williams 1992; ``form="williams"`` in
  :func:`reinforce_estimate`): one constant baseline :math:`b` per episode,

  .. math:: \Delta\theta = \alpha\,(R - b) \sum_{t<T} e(t), \qquad R = \sum_{t<T} r(t),

  whose expected step is :math:`\alpha\nabla E[R]` for every constant :math:`b`: it follows
  the **expected episode return** :math:`E[R] = \eta\,E[T]`, which also rewards longer
  episodes, :math:`\nabla E[R] = E[T]\nabla\eta + \eta\nabla E[T]`.

The adaptive :math:`\bar r` of (3.4) is not exactly :math:`\eta`, for two reasons.  It
starts at ``baseline0`` (0 by default) and needs about :math:`1/\kappa` steps to reach
:math:`\eta`: a start-up transient whose contribution to the mean step per time step falls
like :math:`\eta/(\kappa n)` over :math:`n` steps.  And inside a cycle it moves with that
cycle's own rewards, which correlate with the cycle's eligibilities: a within-cycle bias that
does not vanish with :math:`n`.  Chapter 3 measures the two apart on the lab chain at
:math:`\kappa = 0.01`, :math:`n = 3000` (``baseline0=0`` against ``baseline0=eta``, both
against ``fixed_baseline=eta``); the within-cycle part is a fraction of a percent of
:math:`\|\nabla\eta\|`.

Chapter 3 proves both expectations (Theorems ``ch03-thm-williams`` and
``ch03-thm-renewal``) and checks them exactly with first-passage linear systems.

=============  ===========  ===============================================
array          shape        meaning
=============  ===========  ===============================================
``theta``      (R, K, A)    parameters of each run
``e_sum``      (R, K, A)    :math:`\sum_t e(t)` over the current episode
``adv_sum``    (R,)         :math:`\sum_t (r(t) - \bar r(t))` over it
``r_bar``      (R,)         baseline (3.4)
=============  ===========  ===============================================
"""
from __future__ import annotations

import numpy as np

from .._checks import DIVERGENCE_LIMIT, check_choice, check_index, check_int, check_real
from ..rng import as_generator
from . import exact
from .results import LearningResult, Recorder
from .simulation import fixed_policy_simulator

__all__ = ["reinforce", "reinforce_estimate"]

FORMS = ("renewal", "williams")


def reinforce_estimate(mdp, policy, theta, *, reset_state: int, baseline: float, n_steps: int, n_runs: int = 1,
                       form: str = "renewal", rng=None):
    """Per-episode REINFORCE terms at fixed ``theta``, in the renewal or in Williams' form.

    Episodes are the cycles between visits to ``reset_state``; every run starts there.

    Parameters
    ----------
    baseline : float
        :math:`b`.  Renewal form: subtracted at every step.  Williams' form: once per episode.
    form : {"renewal", "williams"}
        ``"renewal"``: terms :math:`(R - bT)\\sum_t e(t)`, with
        :math:`E = E[T]\\,\\nabla\\eta` when ``baseline`` is :math:`\\eta` (average-reward gradient).
        ``"williams"``: terms :math:`(R - b)\\sum_t e(t)`, with :math:`E = \\nabla E[R]` for every
        ``baseline`` (gradient of the expected return per episode).

    Returns
    -------
    terms : ndarray, shape (n_episodes, K, A)
    lengths : ndarray of int, shape (n_episodes,)
    """
    exact.check_model(mdp, policy)
    i_star = check_index("reset_state", reset_state, mdp.n_states)
    b = check_real("baseline", baseline)
    check_choice("form", form, FORMS)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    sim, thetas = fixed_policy_simulator(mdp, policy, theta, n_runs, rng, np.eye(mdp.n_states)[i_star])
    s = sim.s
    e_sum = np.zeros((n_runs, *policy.shape))
    ret, length = np.zeros(n_runs), np.zeros(n_runs, dtype=int)
    terms, lengths = [], []
    for _ in range(n_steps):
        obs = policy.obs_of[s]
        a, score = policy.act(thetas, obs, sim.rng, check=False)
        e_sum += score
        s, r, *_ = sim.step_unchecked(a)
        ret += r
        length += 1
        done = s == i_star
        if done.any():
            charge = b * length[done] if form == "renewal" else b      # b T, or b once
            terms.append((ret[done] - charge)[:, None, None] * e_sum[done])
            lengths.append(length[done])
            e_sum[done], ret[done], length[done] = 0.0, 0.0, 0
    return np.concatenate(terms), np.concatenate(lengths)


def reinforce(mdp, policy, *, alpha: float, reset_state: int, n_steps: int, n_runs: int = 1,
              baseline_rate: float = 0.01, fixed_baseline=None, baseline0: float = 0.0, theta0=None,
              n_evals: int = 50, rng=None) -> LearningResult:
    """REINFORCE over renewal cycles with the per-step adaptive baseline (3.4), updating at each cycle's end.

    The renewal form of the module docstring (not Williams' one-baseline-per-episode form):
    it follows the average reward :math:`\\eta`, up to the bias of the adaptive baseline.

    Parameters
    ----------
    alpha : float > 0
    reset_state : int
        Recurrent state :math:`i^*` whose visits end episodes; runs start there.
    baseline_rate : float in (0, 1)
        :math:`\\kappa` of eq. (3.4).
    fixed_baseline : float, optional
        If given, :math:`\\bar r` is held at this value instead of following (3.4)
        (``baseline_rate`` is then unused).  With the value :math:`\\eta` it isolates the
        bias of the adaptive baseline: the renewal argument makes that learner's expected
        step exactly :math:`E[T]\\nabla\\eta` per cycle.
    baseline0 : float
        Initial value :math:`\\bar r_0` of the adaptive baseline (default 0, as in the thesis).
        Starting it at :math:`\\eta` removes the start-up transient and leaves the within-cycle
        bias alone.  Not allowed together with ``fixed_baseline``.

    Notes
    -----
    Implements Algorithm ``ch03-alg-reinforce`` (chapter 3): step *k* of the box is the code marked
    ``# step k``. Runs are batched (one row of ``theta``
    per run); the exact :math:`\\eta` recorded at checkpoints is not part of the method.
    """
    alpha = check_real("alpha", alpha, low=0.0, low_open=True)
    kappa = check_real("baseline_rate", baseline_rate, low=0.0, high=1.0, low_open=True, high_open=True)
    exact.check_model(mdp, policy)
    i_star = check_index("reset_state", reset_state, mdp.n_states)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    if fixed_baseline is not None:
        fixed_baseline = check_real("fixed_baseline", fixed_baseline, low=-DIVERGENCE_LIMIT, high=DIVERGENCE_LIMIT)
    baseline0 = check_real("baseline0", baseline0, low=-DIVERGENCE_LIMIT, high=DIVERGENCE_LIMIT)
    if fixed_baseline is not None and baseline0 != 0.0:
        raise ValueError("baseline0 is the start of the adaptive baseline; it cannot be combined with "
                         f"fixed_baseline (got baseline0={baseline0!r}, fixed_baseline={fixed_baseline!r})")
    theta = policy.batch_theta(theta0, n_runs)                                    # step 1
    rec = Recorder(mdp, policy, n_steps, n_evals, "REINFORCE")
    g = as_generator(rng)
    sim = mdp.simulator(n_runs, np.eye(mdp.n_states)[i_star], rng=g)              # step 1
    s, _ = sim.reset()                                                            # step 1: s_0 = i*
    e_sum = np.zeros_like(theta)                                                  # step 1
    adv = np.zeros(n_runs)                                                        # step 1
    r_bar = np.full(n_runs, baseline0 if fixed_baseline is None else fixed_baseline)   # step 1
    for t in range(n_steps):                                      # step 2
        rec.record(t, theta)
        obs = policy.obs_of[s]                                    # step 2.1
        a, score = policy.act(theta, obs, g, check=False)                   # step 2.1
        e_sum += score                                            # step 2.1: e(t), summed over the episode
        s, r, *_ = sim.step_unchecked(a)                          # step 2.2
        adv += r - r_bar                                          # step 2.2: r(t) - r_bar(t), summed: per-step baseline
        if fixed_baseline is None:
            r_bar = kappa * r + (1 - kappa) * r_bar               # step 2.3: (3.4)
        done = s == i_star                                        # step 2.4
        if done.any():
            theta[done] += alpha * adv[done, None, None] * e_sum[done]   # step 2.4: (3.5), summed over a renewal cycle
            e_sum[done], adv[done] = 0.0, 0.0                     # step 2.4
    rec.record(n_steps, theta)
    return rec.result(theta, r_bar=r_bar)                         # step 3
