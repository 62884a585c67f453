"""Plumbing shared by the policy-gradient learners: validation, sampling, divergence, results."""
from __future__ import annotations

import numbers
from dataclasses import dataclass, field

import numpy as np

from ..mdp import FiniteMDP, _inverse_cdf
from ..policies import SoftmaxPolicy
from .._checks import check_int, check_real
from ..rng import as_generator
from . import exact

__all__ = ["LearningResult", "Recorder", "Simulator", "fixed_policy_simulator", "check_state", "check_finite", "initial_theta"]


def check_state(mdp, s, name: str = "reset_state") -> int:
    """A state index of ``mdp``."""
    if isinstance(s, bool) or not isinstance(s, numbers.Integral) or not 0 <= s < mdp.n_states:
        raise ValueError(f"{name} must be a state index in [0, {mdp.n_states}); got {s!r}")
    return int(s)


@dataclass
class LearningResult:
    """What every on-line learner returns.

    Attributes
    ----------
    steps : ndarray of int, shape (C,)
        Time steps at which the policies were evaluated.
    eta : ndarray, shape (R, C)
        Exact average reward :math:`\\eta(\\theta_t)` of each run's current parameters.
    theta : ndarray, shape (R, K, A)
        Final parameters of each run.
    extra : dict
        Learner-specific final state (baseline, traces, ...).
    """

    steps: np.ndarray
    eta: np.ndarray
    theta: np.ndarray
    extra: dict = field(default_factory=dict)


class Simulator:
    """``n_runs`` independent copies of a finite (PO)MDP, driven by per-run softmax parameters."""

    def __init__(self, mdp: FiniteMDP, policy: SoftmaxPolicy, n_runs: int, rng=None, mu0=None):
        exact._check(mdp, policy)
        self.mdp, self.policy, self.n_runs = mdp, policy, check_int("n_runs", n_runs)
        self.rng = as_generator(rng)
        self.cum_P = np.cumsum(mdp.P, axis=2)
        mu0 = np.full(mdp.n_states, 1.0 / mdp.n_states) if mu0 is None else np.asarray(mu0, float)
        self.s = _inverse_cdf(np.repeat(np.cumsum(mu0)[None], self.n_runs, 0), self.rng.random(self.n_runs))
        self.runs = np.arange(self.n_runs)

    def act(self, theta):
        """Observe, sample an action for each run; returns ``obs`` (R,), ``a`` (R,)."""
        obs = self.policy.obs_of[self.s]
        a = self.policy.sample(theta, obs, self.rng)
        return obs, a

    def step(self, a):
        """Apply the actions: returns the rewards :math:`r_{t+1} = r(s_t, a_t)` (R,) and moves ``s``."""
        r = self.mdp.R[self.s, a]
        self.s = _inverse_cdf(self.cum_P[self.s, a], self.rng.random(self.n_runs))
        return r


def fixed_policy_simulator(mdp, policy, theta, n_runs: int, rng, mu0):
    """A :class:`Simulator` for ``n_runs`` paths under one fixed ``theta`` (K, A), for the gradient estimators.

    ``mu0="stationary"`` starts every path from the stationary distribution of ``theta``'s
    policy.  Returns the simulator and ``theta`` broadcast to (n_runs, K, A).
    """
    theta = np.asarray(theta, dtype=float)
    if theta.shape != policy.shape:
        raise ValueError(f"theta must have shape {policy.shape}; got {theta.shape}")
    if isinstance(mu0, str):
        if mu0 != "stationary":
            raise ValueError(f"mu0 must be 'stationary' or a distribution over states; got {mu0!r}")
        mu0 = mdp.stationary_distribution(policy.state_matrix(theta))
    sim = Simulator(mdp, policy, n_runs, rng, mu0)
    return sim, np.broadcast_to(theta, (sim.n_runs, *policy.shape))


def check_finite(theta, t: int, learner: str):
    """Stop a learner whose parameters blew up, naming the runs and the step."""
    bad = ~np.isfinite(theta).reshape(theta.shape[0], -1).all(axis=1)
    if bad.any():
        raise FloatingPointError(
            f"{learner} diverged at step {t}: parameters of runs {np.flatnonzero(bad)[:10].tolist()} are NaN/inf; "
            "reduce the learning rate alpha")


class Recorder:
    r"""Records the exact :math:`\eta(\theta_t)` of every run at ``n_evals`` checkpoints, and stops on NaN/inf.

    Call ``record(t, theta)`` at the top of every step ``t = 0..n_steps-1`` and once more
    after the loop with ``t = n_steps``; ``result`` builds the :class:`LearningResult`.
    """

    def __init__(self, mdp, policy, n_steps: int, n_evals: int, learner: str):
        self.mdp, self.policy, self.learner = mdp, policy, learner
        self.steps = np.unique(np.linspace(0, n_steps, check_int("n_evals", n_evals, low=2)).astype(int))
        self._due, self._eta = set(self.steps.tolist()), []

    def record(self, t: int, theta) -> None:
        if t in self._due:
            check_finite(theta, t, self.learner)
            self._eta.append(eval_eta(self.mdp, self.policy, theta))

    def result(self, theta, **extra) -> LearningResult:
        return LearningResult(self.steps, np.array(self._eta).T, theta, extra)


def eval_eta(mdp, policy, theta) -> np.ndarray:
    """Exact :math:`\\eta` of each run's parameters, shape (R,)."""
    return np.array([exact.average_reward(mdp, policy, th) for th in theta])


def initial_theta(policy, theta0, n_runs):
    if theta0 is None:
        return policy.zeros(n_runs)
    theta0 = np.asarray(theta0, dtype=float)
    if theta0.shape == policy.shape:
        return np.repeat(theta0[None], n_runs, axis=0)
    if theta0.shape == (n_runs, *policy.shape):
        return theta0.copy()
    raise ValueError(f"theta0 must have shape {policy.shape} or {(n_runs, *policy.shape)}; got {theta0.shape}")
