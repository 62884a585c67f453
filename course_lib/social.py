r"""Three ways to stay unique while solving a task: WSR, TNB and IPD (talk section 4, eqs. 16-24).

The talk {cite}`sun2019social` casts "be different from the reference policies" as the
constraint of

.. math:: \max_\theta f(\theta) = \mathbb E[g_{task}] \quad\text{s.t.}\quad g(\theta) = g_{int} - g_0 \ge 0,

and reads three methods as three classical ways of handling it:

* **WSR** (weighted sum of rewards) as a penalty method, eq. (16): :func:`wsr_direction`
  is the direction WSR follows, :math:`\nabla f + \frac{1-\alpha}{\alpha}\nabla g` (always pushing
  away, feasible or not), :func:`penalty_direction` the exact gradient of (16);
* **TNB** (task-novelty bisector) as a feasible-direction method: :func:`feasible_direction_lp`
  solves the LP (22) with :func:`scipy.optimize.linprog`; :func:`tnb_direction` is the
  bisector rule (23), as printed and corrected (the printed rule violates (18) when the two
  gradients make an obtuse angle — see the chapter);
* **IPD** (interior policy differentiation) as an interior-point method: the barrier
  objective (24), :func:`barrier_direction`, and the realisation the talk proposes —
  never let the learner *experience* the infeasible region, which for a deterministic
  toy is :func:`interior_step`: a barrier-gradient step (24), halved until strictly feasible
  (the halving is the analogue of the talk's termination; the barrier gradient itself is the
  direct solution the talk sets aside).

:class:`BanditToy` is the two-parameter problem on which the chapter draws all of them
(chapter 12; tests in ``tests/test_social.py``).

The direction functions and :func:`interior_step` check their arguments unless called with
``check=False``: :func:`ascend` and PPO's TNB (:func:`tnb_direction`) pass it in their inner
loops, whose vectors are finite and of one length by construction.
"""
from __future__ import annotations

import numbers

import numpy as np
from scipy.optimize import linprog

from ._checks import (DIVERGENCE_LIMIT, ArgumentTypeError, check_array, check_bool, check_choice,
                      check_finite_state, check_int, check_real)
from .diversity import tv_distance
from .sampling import softmax

__all__ = ["wsr_direction", "penalty_direction", "tnb_direction", "feasible_direction_lp",
           "barrier_direction", "interior_step", "BanditToy", "ascend"]


def _grads(grad_f, grad_g):
    """The two gradients as finite vectors of one length, or an error naming them."""
    u, v = check_array("grad_f", grad_f), check_array("grad_g", grad_g)
    if u.ndim != 1 or u.shape != v.shape or u.size == 0:
        raise ValueError(f"grad_f and grad_g must be vectors of the same length; got shapes {u.shape} and "
                         f"{v.shape}")
    return u, v


def _check_alpha(alpha):
    """WSR's weight ``alpha`` in (0, 1]."""
    return check_real("alpha", alpha, low=0, high=1, low_open=True)


def wsr_direction(grad_f, grad_g, alpha: float, *, check: bool = True) -> np.ndarray:
    r"""WSR's update direction :math:`\nabla f + \frac{1-\alpha}{\alpha}\nabla g` (the approximation of (16)).

    Notes
    -----
    Implements Algorithm ``ch12-alg-wsr`` (chapter 12): step *k* of the box is the code
    marked ``# step k``.  The penalty method proper is :func:`penalty_direction`.
    """
    if check:
        grad_f, grad_g = _grads(grad_f, grad_g)
        alpha = _check_alpha(alpha)
    u, v = grad_f, grad_g
    c = (1.0 - alpha) / alpha                        # step 1
    p = u + c * v                                    # step 2
    return p                                         # step 3: ascend steps along p


def penalty_direction(grad_f, grad_g, g_value: float, alpha: float, *, check: bool = True) -> np.ndarray:
    r"""Gradient of the penalty objective (16), :math:`f + \frac{1-\alpha}{\alpha}\min\{g, 0\}`."""
    if check:
        grad_f, grad_g = _grads(grad_f, grad_g)
        g_value, alpha = check_real("g_value", g_value), _check_alpha(alpha)
    return grad_f + (1.0 - alpha) / alpha * grad_g * (g_value < 0)


def tnb_direction(grad_f, grad_g, *, as_printed: bool = False, check: bool = True) -> np.ndarray:
    r"""The bisector rule (23).

    ``as_printed=True`` follows the talk: for :math:`\cos(\nabla f, \nabla g) \le 0` it returns
    :math:`\nabla f + \frac{|\nabla f|}{|\nabla g|}\cos(\nabla f,\nabla g)\,\nabla g`, whose inner
    product with :math:`\nabla g` is :math:`2|\nabla f||\nabla g|\cos \le 0` — it breaks (18).
    The default (corrected) rule uses the second branch for every angle,
    :math:`\nabla f + \frac{|\nabla f|}{|\nabla g|}\nabla g = |\nabla f|(\hat u + \hat v)`, the bisector
    proper, for which both inner products equal :math:`|\cdot||\nabla f|(1 + \cos) > 0` unless the
    gradients are exactly opposite.

    ``check=False`` skips the argument checks (PPO's minibatch loop, whose gradients are
    finite vectors of one length by construction).

    Notes
    -----
    Implements Algorithm ``ch12-alg-tnb`` (chapter 12): step *k* of the box is the code
    marked ``# step k``.
    """
    u, v = _grads(grad_f, grad_g) if check else (grad_f, grad_g)     # step 1
    as_printed = check_bool("as_printed", as_printed) if check else as_printed
    nu, nv = np.linalg.norm(u), np.linalg.norm(v)
    if nu == 0 or nv == 0:
        raise ValueError("the bisector needs two non-zero gradients")
    cos = u @ v / (nu * nv)                          # step 2
    if as_printed and cos <= 0:                      # step 3: the printed branch, which breaks (18)
        return u + nu / nv * cos * v
    return u + nu / nv * v                           # step 4


def feasible_direction_lp(grad_f, grad_g, active: bool = True):
    r"""Solve the LP (22): maximise :math:`\eta` s.t. :math:`\nabla f^T p \ge \eta`,
    (if ``active``) :math:`\nabla g^T p \ge \eta`, :math:`-1 \le p_j \le 1`, :math:`\eta \ge 0`.

    Returns ``(eta, p)``.  :math:`\eta^* > 0` certifies a direction satisfying (18) strictly
    (the LP states the strict inequalities of (21) as non-strict ones; they hold strictly
    exactly when the optimum is positive).
    """
    u, v = _grads(grad_f, grad_g)
    active = check_bool("active", active)
    n = len(u)
    rows = [np.append(-u, 1.0)] + ([np.append(-v, 1.0)] if active else [])
    res = linprog(c=np.append(np.zeros(n), -1.0), A_ub=np.array(rows), b_ub=np.zeros(len(rows)),
                  bounds=[(-1, 1)] * n + [(0, None)], method="highs")
    if res.status != 0:
        raise RuntimeError(f"linprog failed on (22): {res.message}")
    return float(res.x[-1]), res.x[:-1]


def barrier_direction(grad_f, grad_g, g_value: float, alpha: float, *, check: bool = True) -> np.ndarray:
    r"""Gradient of the barrier objective (24), simplified to :math:`f + \alpha\log g`; ``g_value > 0``."""
    if check:
        grad_f, grad_g = _grads(grad_f, grad_g)
        g_value = check_real("g_value", g_value)
        if not g_value > 0:
            raise ValueError(f"g_value must be > 0 (the log barrier is defined only inside the feasible "
                             f"region); got g_value = {g_value}")
        alpha = check_real("alpha", alpha, low=0, low_open=True)
    return grad_f + alpha / g_value * grad_g


class BanditToy:
    r"""A two-parameter problem on which the feasible region and every method's path can be drawn.

    A three-armed bandit with rewards ``rewards`` and policy
    :math:`\pi_\theta = \operatorname{softmax}(\theta_1, \theta_2, 0)`.  The task is
    :math:`f(\theta) = \pi_\theta^T r - \tfrac{\lambda}{2}\|\theta\|^2` (the weight decay
    :math:`\lambda` keeps the optimum at finite :math:`\theta`; a linear objective on the simplex
    would put it at infinity); the reference policy is ``reference``
    (by default softmax(4, 0, 0): almost always arm 0, the best arm) and the constraint
    asks for distance at least ``r0`` from it, :math:`g(\theta) = D_{TV}(\pi_\theta, \pi_{ref}) - r_0`.
    Gradients are exact: :math:`\partial\pi/\partial\theta = (\operatorname{diag}\pi - \pi\pi^T)_{:, :2}` and
    :math:`\nabla D_{TV} = \tfrac12 J^T\operatorname{sign}(\pi - \pi_{ref})`.
    """

    def __init__(self, rewards=(1.0, 0.8, 0.0), reference_logits=(4.0, 0.0, 0.0), r0: float = 0.5,
                 weight_decay: float = 0.01):
        self.rewards = check_array("rewards", rewards, shape=(3,))
        self.reference = softmax(check_array("reference_logits", reference_logits, shape=(3,)))
        self.r0 = check_real("r0", r0, low=0, high=1, low_open=True, high_open=True)
        self.weight_decay = check_real("weight_decay", weight_decay, low=0)

    @staticmethod
    def _theta(theta, name: str = "theta", point: bool = False) -> np.ndarray:
        """``theta`` as a finite array of shape (..., 2) (exactly (2,) if ``point``)."""
        theta = check_array(name, theta)
        if (theta.shape != (2,)) if point else (theta.ndim < 1 or theta.shape[-1] != 2):
            raise ValueError(f"{name} must have shape {'(2,)' if point else '(..., 2)'}; "
                             f"got shape {theta.shape}")
        return theta

    def policy(self, theta) -> np.ndarray:
        """Action probabilities, shape (..., 3) for ``theta`` of shape (..., 2)."""
        theta = self._theta(theta)
        return softmax(np.concatenate([theta, np.zeros(theta.shape[:-1] + (1,))], axis=-1))

    def f(self, theta):
        """The task objective, shape (...) for ``theta`` (..., 2)."""
        theta = self._theta(theta)
        return self.policy(theta) @ self.rewards - 0.5 * self.weight_decay * (theta ** 2).sum(axis=-1)

    def g(self, theta):
        """The constraint :math:`D_{TV}(\\pi_\\theta, \\pi_{ref}) - r_0`, shape (...), ``theta`` (..., 2)."""
        return tv_distance(self.policy(theta), self.reference) - self.r0

    def _g(self, theta):
        """:meth:`g` at one point without argument checks (the halvings of :func:`interior_step`).

        The expression of :meth:`_state` (the same floats as :meth:`g`).
        """
        p = softmax(np.concatenate([theta, [0.0]]), check=False)
        return 0.5 * np.abs(p - self.reference).sum(axis=-1) - self.r0

    def _jacobian(self, theta):
        p = self.policy(theta)
        return (np.diag(p) - np.outer(p, p))[:, :2]

    def grad_f(self, theta) -> np.ndarray:
        """Exact gradient of :meth:`f` at one point ``theta`` (2,)."""
        theta = self._theta(theta, point=True)
        return self._jacobian(theta).T @ self.rewards - self.weight_decay * theta

    def grad_g(self, theta) -> np.ndarray:
        """Exact gradient of :meth:`g` at one point ``theta`` (2,)."""
        theta = self._theta(theta, point=True)
        return 0.5 * self._jacobian(theta).T @ np.sign(self.policy(theta) - self.reference)

    def _state(self, theta):
        """(grad_f, grad_g, g) at one point ``theta`` (2,) from a single softmax, without argument checks.

        The same expressions as :meth:`grad_f`, :meth:`grad_g` and :meth:`g` (so the same floats);
        :func:`ascend` calls it at every step.
        """
        p = softmax(np.concatenate([theta, [0.0]]), check=False)
        jac = (np.diag(p) - np.outer(p, p))[:, :2]
        return (jac.T @ self.rewards - self.weight_decay * theta, 0.5 * jac.T @ np.sign(p - self.reference),
                0.5 * np.abs(p - self.reference).sum(axis=-1) - self.r0)


def interior_step(problem: BanditToy, theta, lr: float, alpha: float, max_halvings: int = 40, *,
                  check: bool = True) -> np.ndarray:
    r"""One interior-point step on the toy: the barrier gradient (24), halved until the new point is feasible.

    This is the classical interior-point iteration — a barrier whose weight goes to 0, with
    steps that never cross the boundary — not the talk's IPD, which avoids the direct barrier
    gradient ("computationally challenging and numerically unstable") by terminating a new
    agent's episode where it leaves the feasible region.  Only the halving, which never lets
    a step land outside, is the analogue of that termination.  Raises if ``theta`` is not
    strictly feasible.  ``max_halvings >= 1`` is the number of step sizes tried (the full
    step, then halves); if none lands strictly inside, ``theta`` is returned unchanged.

    Notes
    -----
    Implements Algorithm ``ch12-alg-ipd`` (chapter 12): step *k* of the box is the code
    marked ``# step k``.  :func:`ascend` (``method="ipd"``) calls it with the barrier weight
    :math:`\alpha_k = \alpha\,\text{decay}^k`.
    """
    if check:
        if not isinstance(problem, BanditToy):
            raise ArgumentTypeError(f"problem must be a BanditToy; got {type(problem).__name__}")
        theta = problem._theta(theta, point=True)
        lr = check_real("lr", lr, low=0, low_open=True)
        alpha = check_real("alpha", alpha, low=0, low_open=True)
        max_halvings = check_int("max_halvings", max_halvings, low=1)
    u, v, gv = problem._state(theta)                 # step 1 (the floats of grad_f, grad_g and g)
    gv = float(gv)
    if not gv > 0:
        raise ValueError(f"theta must be strictly inside the feasible region (g > 0) for interior_step; "
                         f"got g = {gv}")
    step = lr * barrier_direction(u, v, gv, alpha, check=False)                 # step 2
    for _ in range(max_halvings):                    # step 3
        if problem._g(theta + step) > 0:
            return theta + step
        step = step / 2
    return theta                                     # step 4


def ascend(problem: BanditToy, method: str, theta0, n_steps: int = 400, lr: float = 2.0, alpha: float = 0.5,
           decay: float = 0.98, active_tol: float = 0.02):
    r"""The path of one method on ``problem``, shape (n_steps + 1, 2).

    ``method`` is one of ``"task"`` (plain gradient ascent on f), ``"wsr"`` (fixed ``alpha``),
    ``"penalty"`` (the exact (16)), ``"tnb"`` (corrected bisector) or ``"lp"`` (the direction of
    (22), scaled by the task gradient's norm) — both used when the constraint is
    :math:`\epsilon`-active, :math:`g <` ``active_tol``, the usual reading of "if g = 0" in
    feasible-direction methods, and the task gradient otherwise (so ``"tnb"`` is a
    feasible-direction method with the TNB bisector as its direction, not the talk's TNB,
    which applies the bisector at every step as :func:`course_lib.ppo.train_ppo` does) —
    ``"barrier"`` (eq. 24 with a fixed ``alpha``) or ``"ipd"`` (:func:`interior_step`, the barrier with
    :math:`\alpha_k = \alpha\,\text{decay}^k \to 0`, never leaving the feasible region).
    ``active_tol`` is any real number or ``±inf`` (``inf``: the constraint is always treated
    as active, ``-inf``: never -- plain task ascent); ``n_steps = 0`` returns ``[theta0]``.
    """
    if not isinstance(problem, BanditToy):
        raise ArgumentTypeError(f"problem must be a BanditToy; got {type(problem).__name__}")
    check_choice("method", method, ("task", "wsr", "penalty", "tnb", "lp", "barrier", "ipd"))
    theta = problem._theta(theta0, "theta0", point=True).copy()    # the initial point, checked on its own
    n_steps = check_int("n_steps", n_steps, low=0)
    lr = check_real("lr", lr, low=0, low_open=True)
    alpha = check_real("alpha", alpha, low=0, high=1 if method in ("wsr", "penalty") else None, low_open=True)
    decay = check_real("decay", decay, low=0, high=1, low_open=True)
    if (isinstance(active_tol, (bool, np.bool_)) or not isinstance(active_tol, numbers.Real)
            or np.isnan(active_tol)):
        raise ArgumentTypeError(f"active_tol must be a real number (inf allowed); got {active_tol!r}")
    path = [theta.copy()]
    for k in range(n_steps):                         # arguments checked above: the loop runs unchecked
        u, v, gv = problem._state(theta)
        gv = float(gv)
        if method == "ipd":
            theta = interior_step(problem, theta, lr, alpha=alpha * decay ** k, check=False)
        else:
            if method == "task":
                d = u
            elif method == "wsr":
                d = wsr_direction(u, v, alpha, check=False)
            elif method == "penalty":
                d = penalty_direction(u, v, gv, alpha, check=False)
            elif method == "tnb":
                d = tnb_direction(u, v, check=False) if gv < active_tol else u
            elif method == "lp":
                d = feasible_direction_lp(u, v)[1] * np.linalg.norm(u) if gv < active_tol else u
            else:
                d = barrier_direction(u, v, max(gv, 1e-12), alpha, check=False)
            theta = theta + lr * d
        if not theta @ theta <= DIVERGENCE_LIMIT ** 2:        # cheap; False for NaN and inf too
            check_finite_state(theta[None], step=k, learner=f"ascend ({method})",
                               cause="reduce the step size lr")
        path.append(theta.copy())
    return np.array(path)
