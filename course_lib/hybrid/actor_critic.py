r"""Two actor-critics of chapter 5: Kimura & Kobayashi's (3.26)-(3.30) and Konda & Tsitsiklis' (3.31)-(3.36).

**Kimura's traced actor.**  A TD(0) critic :math:`\tilde V` over observations supplies

.. math:: \delta_t = r_t + \gamma\tilde V(y_{t+1}) - \tilde V(y_t) \qquad (3.26)

to an actor with eligibility traces :math:`e(t) = \nabla\ln\pi(a_t|y_t)` (3.27),
:math:`D(t) = e(t) + \beta D(t-1)` (3.28), :math:`W \leftarrow W + \alpha_p\,\delta_t D(t)`
(3.29)-(3.30); the critic moves :math:`\tilde V(y_t) \mathrel{+}= \alpha_v\delta_t`.  The
thesis says that with :math:`\gamma = \beta` and the critic replaced by a fixed baseline
:math:`b` "the two algorithms are identical" to Kimura's policy gradient (3.8).  Exactly:
then :math:`\delta_t = r_t - (1-\gamma)b`, so the step is
:math:`\alpha_p(r_t - (1-\gamma)b)D(t)`, which is (3.8)'s :math:`\alpha(1-\gamma)(r_t - b')D(t)` with
:math:`\alpha = \alpha_p/(1-\gamma)` and :math:`b' = (1-\gamma)b` — identical up to that change of
constants (:func:`kimura_equivalent`).

**Konda & Tsitsiklis.**  An average-reward actor-critic whose critic is linear in the
actor's own features :math:`\phi_\theta = \psi_\theta = \nabla\ln\pi` (the compatible features
of (3.24)) — the "projection" the actor needs.  With rewards (to maximise) instead of
costs:

.. math::
    \hat\eta_{k+1} = \hat\eta_k + \gamma_k(r_k - \hat\eta_k)                      \qquad (3.31)

    d_k = r_k - \hat\eta_k + w_k^T\phi(X_{k+1}, U_{k+1}) - w_k^T\phi(X_k, U_k)      \qquad (3.33)

    w_{k+1} = w_k + \gamma_k d_k Z_k                                                \qquad (3.32)

with the trace :math:`Z_{k+1} = \lambda Z_k + \phi(X_{k+1}, U_{k+1})` (TD(λ), 3.35) or, for
TD(1), :math:`Z_{k+1} = Z_k + \phi` reset to :math:`\phi` on visiting a recurrent state
:math:`x^*` (3.34); and the actor

.. math:: \theta_{k+1} = \theta_k + \beta_k\,\Gamma(w_k)\, w_k^T\phi(X_{k+1}, U_{k+1})\,\psi(X_{k+1}, U_{k+1}) \qquad (3.36)

with :math:`\Gamma(w) = \min(1, C/\|w\|)` keeping the actor's steps bounded.  As (3.33)-(3.36)
are printed, every feature of step :math:`k` is taken at :math:`\theta_k` and both the TD
error and the actor's step use the critic weights :math:`w_k` from *before* their update;
:func:`konda_actor_critic` does exactly that.

**Expected steps.**  On the state-action chain :math:`P_{(s,a),(s',a')} = P(s'|s,a)\pi(a'|s')`
with stationary weights :math:`D = \operatorname{diag}(d(s)\pi(a|s))` and the compatible
features :math:`\Psi` (rows :math:`\psi(s,a)`), the mean actor steps at a fixed
:math:`\theta` have closed forms, used to say which estimates are biased:

* Kimura's actor with a critic :math:`\tilde V` (:func:`kimura_expected_step`):
  :math:`E[\delta_t D(t)] = \Psi^TD(I - \beta P)^{-1}\bar\delta` with
  :math:`\bar\delta(s,a) = r(s,a) + \gamma\sum_{s'}P(s'|s,a)\tilde V(y(s')) - \tilde V(y(s))`.  For
  :math:`\gamma = \beta` the critic's part is :math:`-\Psi^TD\tilde V = 0`
  (:math:`\sum_a\pi\psi = 0`): the mean is Baxter and Bartlett's :math:`\nabla_\beta\eta` whatever
  the critic.
* Konda's actor at the fixed point :math:`w_\lambda` of its TD(:math:`\lambda`) critic,
  :math:`\Psi^TD(I - \lambda P)^{-1}[(r - \eta) + (P - I)\Psi w] = 0` (Tsitsiklis and Van Roy's
  average-reward TD), moves along :math:`\Psi^TD\Psi w_\lambda` (:func:`konda_expected_step`);
  for TD(1) :math:`\Psi w_1` is the :math:`D`-projection of :math:`\tilde Q`, so the step is
  :math:`\Psi^TD\tilde Q = \nabla\eta` exactly.

=============  ============  ==========================================
array          shape         meaning
=============  ============  ==========================================
``theta``      (R, K, A)     actor parameters of each run
``V``          (R, n_obs)    Kimura's critic
``w``, ``Z``   (R, K*A)      Konda's critic weights and trace
=============  ============  ==========================================
"""
from __future__ import annotations

import numpy as np

from .._checks import DIVERGENCE_LIMIT, check_array, check_distribution, check_finite_state, check_int, check_real
from ..pg import exact
from ..pg.results import LearningResult, Recorder
from ..rng import as_generator

__all__ = ["kimura_actor_critic", "kimura_equivalent", "konda_actor_critic", "kimura_expected_step",
           "konda_expected_step"]


def kimura_actor_critic(mdp, policy, *, alpha_p: float, alpha_v: float, gamma: float, beta: float, n_steps: int,
                        n_runs: int = 1, V0=0.0, theta0=None, n_evals: int = 50, rng=None,
                        mu0=None) -> LearningResult:
    """Kimura's traced actor-critic (3.26)-(3.30), ``n_runs`` runs at once; ``alpha_v = 0`` freezes the critic at ``V0``.

    ``V0`` is the initial critic: a number, one value per observation (n_obs,) or per run
    (R, n_obs).  ``theta0``: (K, A), (R, K, A) or ``None`` (zeros).  ``mu0``: start
    distribution (S,), uniform by default.  The runs step :meth:`FiniteMDP.simulator`.
    Returns a :class:`~course_lib.pg.results.LearningResult` with ``extra`` ``V`` and ``D``.

    Notes
    -----
    Implements Algorithm ``ch05-alg-kimura-ac`` (chapter 5): step *k* of the box is the code
    marked ``# step k``.
    """
    alpha_p = check_real("alpha_p", alpha_p, low=0.0, low_open=True)
    alpha_v = check_real("alpha_v", alpha_v, low=0.0)
    gamma = check_real("gamma", gamma, low=0.0, high=1.0, high_open=True)
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    exact.check_model(mdp, policy)
    mu0 = _check_mu0(mdp, mu0)
    theta = policy.batch_theta(theta0, n_runs)
    V0 = check_array("V0", V0)
    if V0.shape not in ((), (policy.n_obs,), (n_runs, policy.n_obs)):
        raise ValueError(f"V0 must be a number or have shape ({policy.n_obs},) or ({n_runs}, {policy.n_obs}); "
                         f"got shape {V0.shape}")
    if np.abs(V0).max() > DIVERGENCE_LIMIT:
        raise ValueError(f"V0 must have entries of magnitude <= {DIVERGENCE_LIMIT:g}; got {np.abs(V0).max():g}")
    rec = Recorder(mdp, policy, n_steps, n_evals, "Kimura's actor-critic",
                   cause="reduce the actor's step size alpha_p")
    g = as_generator(rng)
    sim = mdp.simulator(n_runs, mu0, rng=g)
    s, _ = sim.reset()
    V = np.broadcast_to(V0, (n_runs, policy.n_obs)).copy()
    D = np.zeros_like(theta)                                               # step 1
    runs = np.arange(n_runs)
    for t in range(n_steps):                                               # step 2
        rec.record(t, theta)
        # step 2.1
        obs = policy.obs_of[s]
        a, score = policy.act(theta, obs, g, check=False)                             # sample, then grad ln pi
        D = score + beta * D                                               # (3.27)-(3.28)
        # step 2.2
        s, r, *_ = sim.step_unchecked(a)                                   # a is valid by construction
        y_next = policy.obs_of[s]
        # step 2.3
        td = r + gamma * V[runs, y_next] - V[runs, obs]                    # (3.26)
        # step 2.4
        theta = theta + alpha_p * td[:, None, None] * D                    # (3.29)-(3.30)
        # step 2.5
        V[runs, obs] += alpha_v * td                                       # TD(0) critic
        if not np.abs(V).max() <= DIVERGENCE_LIMIT:                        # NaN fails the comparison too
            check_finite_state(V, step=t, learner="Kimura's actor-critic (critic V)",
                               cause="reduce the critic's step size alpha_v")
    rec.record(n_steps, theta)
    return rec.result(theta, V=V, D=D)                                     # step 3


def _check_mu0(mdp, mu0):
    """``None`` (uniform, the simulator's default) or a start distribution (S,)."""
    return None if mu0 is None else check_distribution("mu0", mu0, shape=(mdp.n_states,))


def kimura_equivalent(alpha_p: float, gamma: float, b: float) -> tuple[float, float]:
    """``(alpha, baseline)`` for :func:`course_lib.pg.kimura.kimura` that reproduce the frozen-critic actor-critic."""
    alpha_p = check_real("alpha_p", alpha_p, low=0.0, low_open=True)
    gamma = check_real("gamma", gamma, low=0.0, high=1.0, high_open=True)
    b = check_real("b", b)
    return alpha_p / (1.0 - gamma), (1.0 - gamma) * b


def konda_actor_critic(mdp, policy, *, critic_rate: float, actor_rate: float, n_steps: int, lam=None,
                       recurrent_state: int = 0, C: float = 10.0, n_runs: int = 1, theta0=None, n_evals: int = 50,
                       rng=None, mu0=None) -> LearningResult:
    """Konda & Tsitsiklis' actor-critic (3.31)-(3.36); ``lam=None`` is the TD(1) critic (3.34), else TD(lam) (3.35).

    ``recurrent_state`` is the state :math:`x^*` where the TD(1) trace restarts (an index in
    ``[0, S)``); ``C`` bounds the actor's step through :math:`\\Gamma`.  ``theta0``, ``mu0`` and
    the result as for :func:`kimura_actor_critic`; ``extra`` holds ``w`` and ``eta_hat``.

    Notes
    -----
    Implements Algorithm ``ch05-alg-konda-ac`` (chapter 5): step *k* of the box is the code
    marked ``# step k``.  The step sizes ``critic_rate`` and ``actor_rate`` are constants;
    Konda and Tsitsiklis's convergence theorem asks for decreasing ones with
    ``actor_rate / critic_rate -> 0``.
    """
    critic_rate = check_real("critic_rate", critic_rate, low=0.0, low_open=True)
    actor_rate = check_real("actor_rate", actor_rate, low=0.0, low_open=True)
    if lam is not None:
        lam = check_real("lam", lam, low=0.0, high=1.0, high_open=True)
    C = check_real("C", C, low=0.0, low_open=True)
    n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
    exact.check_model(mdp, policy)
    recurrent_state = check_int("recurrent_state", recurrent_state, low=0, high=mdp.n_states - 1)
    mu0 = _check_mu0(mdp, mu0)
    theta = policy.batch_theta(theta0, n_runs)
    rec = Recorder(mdp, policy, n_steps, n_evals, "Konda's actor-critic",
                   cause="reduce the actor's step size actor_rate")
    g = as_generator(rng)
    sim = mdp.simulator(n_runs, mu0, rng=g)
    s, _ = sim.reset()
    M = int(np.prod(policy.shape))
    w, eta_hat = np.zeros((n_runs, M)), np.zeros(n_runs)                  # r_0 and alpha_0 of the thesis
    obs = policy.obs_of[s]
    a, Z = policy.act(theta, obs, g, check=False)                                     # X_0, U_0 ~ pi_{theta_0}
    Z = Z.reshape(n_runs, M)                                               # step 1
    for t in range(n_steps):                                               # step 2
        rec.record(t, theta)
        # step 2.1
        s, r, *_ = sim.step_unchecked(a)                                   # reward of (X_k, U_k); X_{k+1}
        obs_next = policy.obs_of[s]
        a_next, phi_next = policy.act(theta, obs_next, g, check=False)                  # U_{k+1} ~ pi_{theta_k}
        # step 2.2
        # every feature of step k is taken at theta_k, and both updates use w_k = r_k
        phi = policy.grad_log_prob(theta, obs, a, check=False).reshape(n_runs, M)       # phi_{theta_k}(X_k, U_k)
        phi_next = phi_next.reshape(n_runs, M)                             # phi_{theta_k}(X_{k+1}, U_{k+1})
        q_hat = (w * phi_next).sum(1)                                      # r_k' phi_{theta_k}(X_{k+1}, U_{k+1})
        # step 2.3
        d = r - eta_hat + q_hat - (w * phi).sum(1)                                   # (3.33)
        # step 2.4
        gain = np.minimum(1.0, C / np.maximum(np.linalg.norm(w, axis=1), 1e-300))    # Gamma(r_k)
        theta_next = theta + actor_rate * (gain * q_hat)[:, None, None] * phi_next.reshape(theta.shape)  # (3.36)
        # step 2.5
        eta_hat = eta_hat + critic_rate * (r - eta_hat)                              # (3.31)
        # step 2.6
        w = w + critic_rate * d[:, None] * Z                                         # (3.32): r_k + gamma_k d_k Z_k
        if not np.abs(w).max() <= DIVERGENCE_LIMIT:                                  # NaN fails the comparison too
            check_finite_state(w, step=t, learner="Konda's actor-critic (critic w)",
                               cause="reduce the critic's step size critic_rate")
        # step 2.7
        if lam is None:                                                              # (3.34)
            Z = np.where((s == recurrent_state)[:, None], phi_next, Z + phi_next)
        else:                                                                        # (3.35)
            Z = lam * Z + phi_next
        theta, obs, a = theta_next, obs_next, a_next
    rec.record(n_steps, theta)
    return rec.result(theta, w=w, eta_hat=eta_hat)                         # step 3


def _state_action_chain(mdp, policy, theta):
    """``(P, D, Psi, pi)``: the chain on pairs (SA, SA), stationary pair weights (SA,), features (SA, M)."""
    exact.check_model(mdp, policy)
    theta = check_array("theta", theta, shape=policy.shape)
    pi = policy.state_matrix(theta)
    S, A = pi.shape
    P = (mdp.P[:, :, :, None] * pi[None, None]).reshape(S * A, S * A)
    D = (mdp.stationary_distribution(pi)[:, None] * pi).reshape(-1)
    psi = (policy.state_grad(theta) / pi[:, :, None, None]).reshape(S * A, -1)
    return P, D, psi, pi


def kimura_expected_step(mdp, policy, theta, V, *, gamma: float, beta: float) -> np.ndarray:
    r"""Stationary mean of Kimura's actor step :math:`\delta_tD(t)` (3.26)-(3.29) at fixed ``theta`` and critic ``V``.

    :math:`\Psi^TD(I - \beta P)^{-1}\bar\delta`, shape (K, A) (per unit :math:`\alpha_p`); ``V`` has one
    value per observation.  With ``gamma == beta`` it equals :func:`course_lib.pg.exact.beta_gradient`
    for every ``V``.
    """
    gamma = check_real("gamma", gamma, low=0.0, high=1.0, high_open=True)
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    P, D, psi, pi = _state_action_chain(mdp, policy, theta)
    V = check_array("V", V, shape=(policy.n_obs,))
    v_s = V[policy.obs_of]                                                  # V(y(s)), (S,)
    delta = mdp.R + gamma * mdp.P @ v_s - v_s[:, None]                      # mean TD error (3.26) given (s, a)
    u = np.linalg.solve(np.eye(len(D)) - beta * P, delta.reshape(-1))       # sum_k beta^k E[delta_{t+k} | s_t, a_t]
    return (psi.T @ (D * u)).reshape(policy.shape)


def konda_expected_step(mdp, policy, theta, *, lam=None) -> tuple[np.ndarray, np.ndarray]:
    r"""Konda's critic fixed point and the actor's mean direction (3.36) at fixed ``theta``.

    ``lam=None`` is TD(1) (3.34): :math:`\Psi w` is the :math:`D`-weighted projection of the
    differential :math:`\tilde Q`.  Otherwise TD(``lam``) (3.35):
    :math:`\Psi^TD(I - \lambda P)^{-1}[(r - \eta) + (P - I)\Psi w] = 0`.  Returns
    ``(direction, w)``: :math:`\Psi^TD\Psi w` of shape (K, A) (the mean of
    :math:`w^T\phi\,\psi`, before the factor :math:`\Gamma`) and ``w`` (K*A,), minimum norm.
    """
    if lam is not None:
        lam = check_real("lam", lam, low=0.0, high=1.0, high_open=True)
    P, D, psi, pi = _state_action_chain(mdp, policy, theta)
    q, eta, _ = exact.differential_q(mdp, policy, theta)
    DPsi = D[:, None] * psi
    if lam is None:
        w, *_ = np.linalg.lstsq(psi.T @ DPsi, DPsi.T @ q.reshape(-1), rcond=None)
    else:
        I = np.eye(len(D))
        M = np.linalg.solve(I - lam * P, np.column_stack([mdp.R.reshape(-1) - eta, (P - I) @ psi]))
        w, *_ = np.linalg.lstsq(-(DPsi.T @ M[:, 1:]), DPsi.T @ M[:, 0], rcond=None)   # A w = b
    return (psi.T @ DPsi @ w).reshape(policy.shape), w
