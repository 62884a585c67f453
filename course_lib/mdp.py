r"""Finite Markov decision processes and their Bellman equations.

A finite MDP is the tuple :math:`(\mathcal S, \mathcal A, P, R, \gamma)` of the thesis's
section 2.2, with

.. math::

    P^a_{ss'} = \Pr\{s_{t+1}=s' \mid s_t=s, a_t=a\}                      \qquad (2.3)

    R^a_{ss'} = E\{r_{t+1} \mid s_t=s, a_t=a, s_{t+1}=s'\}               \qquad (2.4)

Only the expected one-step reward :math:`r(s,a) = \sum_{s'} P^a_{ss'} R^a_{ss'}`
enters any value function, so :class:`FiniteMDP` stores ``R`` as an ``(S, A)`` array
(an ``(S, A, S)`` array is accepted and reduced by that sum).

For a stochastic policy :math:`\pi(s,a)` (an ``(S, A)`` row-stochastic matrix) write
:math:`P_\pi(s,s') = \sum_a \pi(s,a) P^a_{ss'}` and :math:`r_\pi(s) = \sum_a \pi(s,a) r(s,a)`.
The Bellman *expectation* equation for :math:`V^\pi` of (2.7) is the linear system

.. math::  V^\pi = r_\pi + \gamma P_\pi V^\pi \iff (I - \gamma P_\pi) V^\pi = r_\pi,

and :math:`Q^\pi(s,a) = r(s,a) + \gamma \sum_{s'} P^a_{ss'} V^\pi(s')` is (2.8).
The Bellman *optimality* operator of (2.11),

.. math::  (T v)(s) = \max_a \sum_{s'} P^a_{ss'} [R^a_{ss'} + \gamma v(s')],

is a :math:`\gamma`-contraction in the sup-norm, so value iteration
:math:`v_{k+1} = T v_k` converges to :math:`V^*` with
:math:`\|v_k - V^*\|_\infty \le \gamma^k \|v_0 - V^*\|_\infty`.  A greedy policy
(2.13) with respect to :math:`Q^*` of (2.12) is optimal.

Array shapes used throughout (``S`` states, ``A`` actions):

=========  ============  =====================================================
name       shape         meaning
=========  ============  =====================================================
``P``      (S, A, S)     transition probabilities :math:`P^a_{ss'}`, eq. (2.3)
``R``      (S, A)        expected reward :math:`r(s,a)`, from eq. (2.4)
``pi``     (S, A)        stochastic policy :math:`\pi(s,a)`, rows sum to 1
``v``      (S,)          state values :math:`V(s)`, eq. (2.7)
``q``      (S, A)        action values :math:`Q(s,a)`, eq. (2.8)
``mu0``    (S,)          start-state distribution
=========  ============  =====================================================
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ._checks import check_array, check_distribution, check_int, check_real
from .rng import as_generator
from .sampling import categorical_from_uniforms

__all__ = ["FiniteMDP", "MDPSolution"]

@dataclass(frozen=True)
class MDPSolution:
    """What a solver returns.

    Attributes
    ----------
    v : ndarray, shape (S,)
        State values, :math:`V^*` up to the solver's tolerance.
    q : ndarray, shape (S, A)
        Action values :math:`Q(s,a) = r(s,a) + \\gamma \\sum_{s'} P^a_{ss'} v(s')`.
    policy : ndarray, shape (S, A)
        A deterministic greedy policy (one-hot rows), eq. (2.13).
    n_iter : int
        Iterations the solver took.
    method : str
        ``"value_iteration"``, ``"policy_iteration"`` or ``"linear_programming"``.
    history : ndarray, shape (n_iter,)
        Value iteration: :math:`\\|v_{k+1} - v_k\\|_\\infty` per sweep.  Policy iteration:
        the number of states whose action changed in each improvement step.
    """

    v: np.ndarray
    q: np.ndarray
    policy: np.ndarray
    n_iter: int
    method: str
    history: np.ndarray = field(repr=False)


class FiniteMDP:
    """A finite, discounted MDP with exact solvers.

    Parameters
    ----------
    P : array_like, shape (S, A, S)
        Transition probabilities :math:`P^a_{ss'}` of eq. (2.3); ``P[s, a]`` sums to 1.
    R : array_like, shape (S, A) or (S, A, S)
        Expected reward.  ``(S, A)``: :math:`r(s,a)`.  ``(S, A, S)``: :math:`R^a_{ss'}` of
        eq. (2.4), reduced to :math:`r(s,a)=\\sum_{s'}P^a_{ss'}R^a_{ss'}`.
    gamma : float
        Discount factor of eq. (2.6), ``0 <= gamma < 1``.
    state_names, action_names : sequence of str, optional
        Labels for printing and plotting.

    Raises
    ------
    ValueError
        Wrong shapes, NaN/inf entries, negative probabilities, a row ``P[s, a]`` that
        does not sum to 1 (the message names ``(s, a)`` and its sum), ``gamma`` outside
        ``[0, 1)``.
    TypeError
        ``gamma`` not a real number, or arrays that are not numeric.

    Examples
    --------
    A two-state chain: action 0 stays, action 1 switches; reward 1 for being in state 1.

    >>> P = [[[1, 0], [0, 1]], [[0, 1], [1, 0]]]
    >>> R = [[0, 0], [1, 1]]
    >>> mdp = FiniteMDP(P, R, gamma=0.9)
    >>> mdp.value_iteration().v.round(6)
    array([ 9., 10.])
    """

    def __init__(self, P, R, gamma, *, state_names=None, action_names=None):
        P = check_array("P", P)
        if P.ndim != 3 or P.shape[0] != P.shape[2] or P.shape[0] == 0 or P.shape[1] == 0:
            raise ValueError(f"P must have shape (S, A, S) with S, A >= 1; got shape {P.shape}")
        S, A, _ = P.shape
        check_distribution("P", P)
        R = check_array("R", R)
        if R.shape == (S, A, S):
            R = np.einsum("ijk,ijk->ij", P, R)
        elif R.shape != (S, A):
            raise ValueError(f"R must have shape (S, A) = {(S, A)} or (S, A, S) = {(S, A, S)}; "
                             f"got shape {R.shape}")
        gamma = check_real("gamma", gamma, low=0, high=1, high_open=True)
        self.P = P
        self.P.setflags(write=False)
        self.R = R
        self.R.setflags(write=False)
        self.gamma = gamma
        self.n_states, self.n_actions = S, A
        self.state_names = list(state_names) if state_names is not None else [str(s) for s in range(S)]
        self.action_names = list(action_names) if action_names is not None else [str(a) for a in range(A)]
        if len(self.state_names) != S or len(self.action_names) != A:
            raise ValueError(
                f"need {S} state names and {A} action names; got {len(self.state_names)} and {len(self.action_names)}"
            )

    def __repr__(self) -> str:
        return f"FiniteMDP(S={self.n_states}, A={self.n_actions}, gamma={self.gamma})"

    # ------------------------------------------------------------------ checks
    def check_policy(self, pi, name: str = "pi") -> np.ndarray:
        """Validate a stochastic policy (rows sum to 1) and return it as a float array of shape (S, A).

        ``name`` is the argument's name in error messages.
        """
        pi = check_array(name, pi)
        if pi.shape != (self.n_states, self.n_actions):
            raise ValueError(f"{name} must have shape (S, A) = {(self.n_states, self.n_actions)}; "
                             f"got shape {pi.shape}")
        return check_distribution(name, pi)

    def _check_v(self, v, name: str = "v") -> np.ndarray:
        v = check_array(name, v)
        if v.shape != (self.n_states,):
            raise ValueError(f"{name} must have shape (S,) = ({self.n_states},); got shape {v.shape}")
        return v

    def check_distribution(self, mu, name: str = "mu0") -> np.ndarray:
        """Validate a distribution over states (non-negative, sums to 1) and return it as a float array (S,).

        ``name`` is the argument's name in error messages.
        """
        return check_distribution(name, self._check_v(mu, name))

    # --------------------------------------------------------- policy-induced
    def transition_matrix(self, pi) -> np.ndarray:
        """:math:`P_\\pi(s, s') = \\sum_a \\pi(s,a) P^a_{ss'}`, shape (S, S)."""
        pi = self.check_policy(pi)
        return np.einsum("sa,sat->st", pi, self.P)

    def reward_vector(self, pi) -> np.ndarray:
        """:math:`r_\\pi(s) = \\sum_a \\pi(s,a) r(s,a)`, shape (S,)."""
        pi = self.check_policy(pi)
        return np.einsum("sa,sa->s", pi, self.R)

    def policy_evaluation(self, pi) -> np.ndarray:
        """Exact :math:`V^\\pi` of eq. (2.7) by solving :math:`(I-\\gamma P_\\pi)V = r_\\pi`.

        Parameters
        ----------
        pi : array_like, shape (S, A)

        Returns
        -------
        v : ndarray, shape (S,)
        """
        P_pi, r_pi = self.transition_matrix(pi), self.reward_vector(pi)
        return np.linalg.solve(np.eye(self.n_states) - self.gamma * P_pi, r_pi)

    def bellman_expectation(self, v, pi) -> np.ndarray:
        """:math:`(T^\\pi v)(s) = \\sum_a \\pi(s,a) [r(s,a) + \\gamma \\sum_{s'} P^a_{ss'} v(s')]`, shape (S,)."""
        pi = self.check_policy(pi)
        return np.einsum("sa,sa->s", pi, self.q_from_v(v))

    def q_from_v(self, v) -> np.ndarray:
        """One-step look-ahead :math:`q(s,a) = r(s,a) + \\gamma \\sum_{s'} P^a_{ss'} v(s')`, shape (S, A).

        With ``v`` = :math:`V^\\pi` this is :math:`Q^\\pi` of eq. (2.8); with :math:`V^*`, :math:`Q^*`.
        """
        v = self._check_v(v)
        return self.R + self.gamma * self.P @ v

    # ------------------------------------------------------------- optimality
    def bellman_optimality(self, v) -> np.ndarray:
        """The optimality operator of eq. (2.11): :math:`(Tv)(s) = \\max_a q(s,a)`, shape (S,)."""
        return self.q_from_v(v).max(axis=1)

    def bellman_optimality_q(self, q) -> np.ndarray:
        """Eq. (2.12): :math:`(Tq)(s,a) = r(s,a) + \\gamma \\sum_{s'} P^a_{ss'} \\max_{a'} q(s',a')`, shape (S, A)."""
        q = check_array("q", q)
        if q.shape != (self.n_states, self.n_actions):
            raise ValueError(f"q must have shape (S, A) = {(self.n_states, self.n_actions)}; got shape {q.shape}")
        return self.q_from_v(q.max(axis=1))

    def greedy_policy(self, q, *, tol: float = 1e-12) -> np.ndarray:
        """Deterministic greedy policy of eq. (2.13) as one-hot rows, shape (S, A).

        Ties (actions within ``tol`` >= 0 of the maximum) go to the lowest action index,
        so the result is reproducible.
        """
        tol = check_real("tol", tol, low=0)
        q = check_array("q", q)
        if q.shape != (self.n_states, self.n_actions):
            raise ValueError(f"q must have shape (S, A) = {(self.n_states, self.n_actions)}; got shape {q.shape}")
        best = np.argmax(q >= q.max(axis=1, keepdims=True) - tol, axis=1)
        return np.eye(self.n_actions)[best]

    def value_iteration(self, tol: float = 1e-10, *, v0=None, max_iter: int = 100_000) -> MDPSolution:
        """Iterate :math:`v_{k+1} = T v_k` (eq. 2.11) until :math:`\\|v_{k+1}-v_k\\|_\\infty \\le \\text{tol}\\,(1-\\gamma)/\\gamma`.

        The stopping rule guarantees :math:`\\|v_{k+1} - V^*\\|_\\infty \\le \\text{tol}`, because
        :math:`\\|v_{k+1}-V^*\\| \\le \\frac{\\gamma}{1-\\gamma}\\|v_{k+1}-v_k\\|` for a
        :math:`\\gamma`-contraction.

        Parameters
        ----------
        tol : float
            Target sup-norm error of the returned ``v``; must be > 0.
        v0 : array_like, shape (S,), optional
            Start point; zeros by default.
        max_iter : int
            Raise ``RuntimeError`` if not converged by then.
        """
        tol = check_real("tol", tol, low=0, low_open=True)
        max_iter = check_int("max_iter", max_iter)
        v = np.zeros(self.n_states) if v0 is None else self._check_v(v0, "v0").copy()
        threshold = tol * (1 - self.gamma) / self.gamma if self.gamma > 0 else tol
        history = []
        for k in range(1, max_iter + 1):
            v_new = self.bellman_optimality(v)
            delta = float(np.max(np.abs(v_new - v)))
            history.append(delta)
            v = v_new
            if delta <= threshold:
                q = self.q_from_v(v)
                return MDPSolution(v, q, self.greedy_policy(q), k, "value_iteration", np.array(history))
        raise RuntimeError(f"value iteration did not reach tol={tol} in {max_iter} sweeps (last change {delta:.3g})")

    def policy_iteration(self, pi0=None, *, max_iter: int = 10_000) -> MDPSolution:
        """Howard's policy iteration: exact evaluation, then greedy improvement (2.13).

        Stops when the greedy policy no longer changes; at that point
        :math:`V^{\\pi}` satisfies the optimality equation (2.11) exactly (to
        round-off), so it is :math:`V^*`.  Ties keep the current action, so the loop
        cannot cycle between equally good policies.

        Parameters
        ----------
        pi0 : array_like, shape (S, A), optional
            Initial policy; uniform by default.
        """
        max_iter = check_int("max_iter", max_iter)
        pi = np.full((self.n_states, self.n_actions), 1.0 / self.n_actions) if pi0 is None else self.check_policy(pi0, "pi0")
        history = []
        current = None
        for k in range(1, max_iter + 1):
            v = self.policy_evaluation(pi)
            q = self.q_from_v(v)
            best = q.max(axis=1, keepdims=True)
            is_best = q >= best - 1e-12 * max(1.0, float(np.abs(best).max()))
            if current is not None and is_best[np.arange(self.n_states), current].all():
                new = current  # keep ties: no state can still improve
            else:
                new = np.argmax(is_best, axis=1)
            changed = self.n_states if current is None else int((new != current).sum())
            history.append(changed)
            if current is not None and changed == 0:
                return MDPSolution(v, q, np.eye(self.n_actions)[new], k, "policy_iteration", np.array(history))
            current = new
            pi = np.eye(self.n_actions)[current]
        raise RuntimeError(f"policy iteration did not converge in {max_iter} steps")

    def linear_programming(self) -> MDPSolution:
        """:math:`V^*` as the solution of a linear programme (solved by ``scipy.optimize.linprog``).

        The optimality equation (2.11) is non-linear (a max), but :math:`V^*` is the
        *smallest* :math:`v` with :math:`v(s) \\ge r(s,a) + \\gamma\\sum_{s'}P^a_{ss'}v(s')` for all
        :math:`(s,a)`, so

        .. math::  V^* = \\arg\\min_v \\textstyle\\sum_s v(s) \\quad\\text{s.t.}\\quad
                   (\\gamma P^a - I)\\, v \\le -r(\\cdot, a)\\ \\ \\forall a.

        ``n_iter`` is the solver's iteration count.
        """
        from scipy.optimize import linprog

        S, A = self.n_states, self.n_actions
        A_ub = (self.gamma * self.P - np.eye(S)[:, None, :]).reshape(S * A, S)
        res = linprog(np.ones(S), A_ub=A_ub, b_ub=-self.R.reshape(S * A), bounds=[(None, None)] * S,
                      method="highs", options={"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10})
        if not res.success:
            raise RuntimeError(f"linprog failed: {res.message}")
        q = self.q_from_v(res.x)
        return MDPSolution(res.x, q, self.greedy_policy(q), int(res.nit), "linear_programming", np.array([res.fun]))

    # ---------------------------------------------------------- distributions
    def stationary_distribution(self, pi) -> np.ndarray:
        """The stationary distribution :math:`d_\\pi` with :math:`d_\\pi^T P_\\pi = d_\\pi^T`, shape (S,).

        Solves the stacked system :math:`[P_\\pi^T - I;\\ \\mathbf 1^T] d = [0; 1]`.

        Raises
        ------
        ValueError
            If the chain under ``pi`` has more than one recurrent class, so the
            stationary distribution is not unique.
        """
        P_pi = self.transition_matrix(pi)
        S = self.n_states
        M = P_pi.T - np.eye(S)
        rank = np.linalg.matrix_rank(M, tol=1e-10)
        if rank < S - 1:
            raise ValueError(
                f"the stationary distribution under this policy is not unique: the chain has "
                f"{S - rank} closed recurrent classes (need exactly 1)"
            )
        A = np.vstack([M, np.ones((1, S))])
        b = np.zeros(S + 1)
        b[-1] = 1.0
        d, *_ = np.linalg.lstsq(A, b, rcond=None)
        d = np.clip(d, 0.0, None)
        return d / d.sum()

    def discounted_state_distribution(self, pi, mu0) -> np.ndarray:
        """Normalised discounted visitation :math:`d^\\pi_\\gamma = (1-\\gamma)\\sum_t \\gamma^t \\Pr\\{s_t = s\\}`, shape (S,).

        Equivalently :math:`d^T = (1-\\gamma)\\,\\mu_0^T (I - \\gamma P_\\pi)^{-1}`.  It sums to 1
        and gives the start-state value as an average reward,
        :math:`\\mu_0^T V^\\pi = \\frac{1}{1-\\gamma}\\, d^T r_\\pi` (checked in the tests).

        Parameters
        ----------
        pi : array_like, shape (S, A)
        mu0 : array_like, shape (S,)
            Start-state distribution.
        """
        mu0 = self.check_distribution(mu0, "mu0")
        P_pi = self.transition_matrix(pi)
        d = np.linalg.solve((np.eye(self.n_states) - self.gamma * P_pi).T, mu0)
        return (1.0 - self.gamma) * d

    # ------------------------------------------------------------- simulation
    def simulator(self, n_envs: int, mu0=None, *, rng=None, max_steps=None, terminal=None):
        """``n_envs`` independent copies of this MDP as a batch: THE finite-MDP simulator.

        A :class:`~course_lib.envs.batched.TabularBatchEnv` whose reward on ``s --a--> s'``
        is ``R[s, a]`` (``np.broadcast_to``, so bit-identical to reading ``R[s, a]``).

        Parameters
        ----------
        n_envs : int
            Number of copies (runs).
        mu0 : array_like, shape (S,), optional
            Start-state distribution; uniform by default.
        rng : None, int or numpy.random.Generator
        max_steps : int, optional
            Truncate episodes after this many steps (restarting from ``mu0``); ``None``:
            a continuing task.
        terminal : array_like of bool, shape (S,), optional
            Entering one of these states ends the episode (restarting from ``mu0``).

        Returns
        -------
        TabularBatchEnv

        Notes
        -----
        A learner steps it with a policy that draws from the *same* generator: pass one
        ``Generator`` ``g`` both here and to the policy's ``sample``.  The random numbers are
        then drawn in the order start states; then, per step, the action uniforms and the
        transition uniforms -- the order every learner in :mod:`course_lib.pg` uses::

            g = as_generator(rng)
            sim = mdp.simulator(n_runs, mu0, rng=g)
            s, _ = sim.reset()                                  # n_runs uniforms
            for t in range(n_steps):
                a = policy.sample(theta, policy.obs_of[s], g)   # n_runs uniforms
                s, r, *_ = sim.step(a)                          # n_runs uniforms; r = R[s_t, a_t]

        Examples
        --------
        >>> mdp = FiniteMDP([[[1, 0], [0, 1]], [[0, 1], [1, 0]]], [[0, 0], [1, 1]], gamma=0.9)
        >>> sim = mdp.simulator(3, [1.0, 0.0], rng=0)
        >>> sim.reset()[0].tolist()
        [0, 0, 0]
        >>> s, r, terminated, truncated, info = sim.step([1, 1, 0])
        >>> s.tolist(), r.tolist()
        ([1, 1, 0], [0.0, 0.0, 0.0])
        """
        from .envs.batched import TabularBatchEnv

        S, A = self.n_states, self.n_actions
        mu0 = np.full(S, 1.0 / S) if mu0 is None else self.check_distribution(mu0, "mu0")
        reward = np.broadcast_to(self.R[:, :, None], (S, A, S))
        return TabularBatchEnv(self.P, reward, mu0, n_envs, terminal=terminal, max_steps=max_steps, rng=rng)

    def sample_trajectories(self, pi, mu0, n_steps: int, *, n_runs: int = 1, rng=None):
        """Simulate ``n_runs`` independent trajectories of ``n_steps`` steps at once, on :meth:`simulator`.

        Parameters
        ----------
        pi : array_like, shape (S, A)
        mu0 : array_like, shape (S,)
        n_steps : int
        n_runs : int
        rng : None, int or numpy.random.Generator

        Returns
        -------
        states : ndarray of int, shape (n_runs, n_steps + 1)
        actions : ndarray of int, shape (n_runs, n_steps)
        rewards : ndarray of float, shape (n_runs, n_steps)
            ``rewards[:, t]`` is the expected reward :math:`r(s_t, a_t)`.
        """
        pi = self.check_policy(pi)
        mu0 = self.check_distribution(mu0, "mu0")
        n_steps, n_runs = check_int("n_steps", n_steps), check_int("n_runs", n_runs)
        g = as_generator(rng)
        sim = self.simulator(n_runs, mu0, rng=g)
        states = np.empty((n_runs, n_steps + 1), dtype=np.int64)
        actions = np.empty((n_runs, n_steps), dtype=np.int64)
        rewards = np.empty((n_runs, n_steps))
        states[:, 0], _ = sim.reset()
        for t in range(n_steps):
            actions[:, t] = categorical_from_uniforms(pi[states[:, t]], g.random(n_runs), check=False)
            states[:, t + 1], rewards[:, t], *_ = sim.step(actions[:, t])
        return states, actions, rewards

