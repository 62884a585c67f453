r"""What the on-line policy-gradient learners return, and how they record it (chapters 3 and 4).

:class:`LearningResult` holds the exact average reward :math:`\eta(\theta_t)` of every run at a
few checkpoints; :class:`Recorder` builds it during a learner's loop and stops the learner
when its parameters diverge (:func:`course_lib._checks.check_finite_state`); :func:`eval_eta`
is the exact evaluation it uses.  Used by :mod:`course_lib.pg` and :mod:`course_lib.hybrid`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._checks import check_array, check_finite_state, check_int
from . import exact

__all__ = ["LearningResult", "Recorder", "eval_eta"]


@dataclass
class LearningResult:
    """What every on-line learner returns (a plain record, built by :meth:`Recorder.result`).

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


class Recorder:
    r"""Records the exact :math:`\eta(\theta_t)` of every run at ``n_evals`` checkpoints; stops on divergence.

    The parameters are checked at every step (:func:`course_lib._checks.check_finite_state`).

    Call ``record(t, theta)`` at the top of every step ``t = 0..n_steps-1`` and once more
    after the loop with ``t = n_steps``; ``result`` builds the :class:`LearningResult`.

    Parameters
    ----------
    mdp : FiniteMDP
    policy : SoftmaxPolicy
    n_steps : int
        Length of the learner's loop.
    n_evals : int, >= 2
        Number of checkpoints (evenly spaced in ``[0, n_steps]``, duplicates dropped).
    learner : str
        Name used in the divergence message.
    cause : str
        What to change when the parameters diverge (the step size, by default).
    """

    def __init__(self, mdp, policy, n_steps: int, n_evals: int, learner: str,
                 cause: str = "reduce the step size alpha"):
        exact.check_model(mdp, policy)
        n_steps = check_int("n_steps", n_steps)
        self.mdp, self.policy, self.learner, self.cause = mdp, policy, learner, cause
        self.steps = np.unique(np.linspace(0, n_steps, check_int("n_evals", n_evals, low=2)).astype(int))
        self._due, self._eta = set(self.steps.tolist()), []

    def _theta(self, theta, *, finite: bool) -> np.ndarray:
        """``theta`` as a real array (R, K, A); the learners' own float arrays pass at the cost of one test."""
        if (isinstance(theta, np.ndarray) and theta.dtype.kind == "f" and theta.ndim == 3
                and theta.shape[1:] == self.policy.shape and not finite):
            return theta
        return check_array("theta", theta, (None, *self.policy.shape), finite=finite)

    def check(self, t: int, theta) -> None:
        """Raise ``FloatingPointError`` if ``theta`` (R, K, A) is NaN/inf or beyond 1e12 in magnitude at step ``t``.

        A ``theta`` of the wrong kind or shape raises ``ValueError`` / ``TypeError`` naming it.
        """
        t = check_int("t", t, low=0)
        check_finite_state(self._theta(theta, finite=False), step=t, learner=self.learner, cause=self.cause,
                           name="theta")

    def record(self, t: int, theta) -> None:
        """Check ``theta`` (R, K, A) at step ``t`` (:meth:`check`); at a checkpoint, store its exact :math:`\\eta`."""
        self.check(t, theta)
        if int(t) in self._due:
            self._eta.append(eval_eta(self.mdp, self.policy, theta))

    def result(self, theta, **extra) -> LearningResult:
        """The :class:`LearningResult` of the recorded checkpoints, final ``theta`` (R, K, A) and ``extra`` state."""
        return LearningResult(self.steps, np.array(self._eta).T, self._theta(theta, finite=True), extra)


def eval_eta(mdp, policy, theta) -> np.ndarray:
    """Exact :math:`\\eta` of each run's parameters ``theta`` (R, K, A); shape (R,)."""
    exact.check_model(mdp, policy)
    theta = policy.check_theta(theta)
    if theta.ndim != 3:
        raise ValueError(f"theta must have a run axis, shape (R, K, A); got shape {theta.shape}")
    return np.array([exact.average_reward(mdp, policy, th) for th in theta])
