r"""Policy continuation with hindsight inverse dynamics (PCHID) on deterministic grid worlds.

The talk's objects, for a deterministic system :math:`s_{t+1} = \mathcal T(s_t, a_t)` with
goal map :math:`m` (here :math:`m(s) = s`, a goal is a cell):

* a state–goal pair :math:`(s, g)` is *k-step solvable* (Definition 2) when the optimal
  policy needs exactly :math:`k` steps — its BFS distance is :math:`k`
  (:func:`shortest_path_lengths` gives the ground truth);
* *hindsight inverse dynamics* (eq. 3): any observed transition :math:`s_t \to s_{t+k}`
  is a demonstration that action :math:`a_t` starts a solution of the task
  :math:`(s_t, g = m(s_{t+k}))` — but of a :math:`k`-step task only if it cannot be done
  faster;
* ``TEST`` decides that from the policy learned so far: roll out the policy for
  :math:`k-1` steps towards :math:`s_{t+k}`; if it arrives, the pair is *not* k-step
  (:func:`k_step_test`);
* *policy continuation* (Definition 1): the sub-policy for :math:`k`-step pairs extends
  the one for fewer steps, which stays unchanged on its own domain.

Two learners implement HID as supervised learning: :class:`TabularHID`, one table per
:math:`k` (no generalisation: exact, so ``TEST`` can be checked against BFS), and
:class:`DisplacementHID`, a softmax over features of the displacement :math:`g - s`
shared by all cells plus a per-cell correction — the generalising model with which the
talk's claims about extrapolation can be tested.  Used by chapters 10 and 11 (the PointReach
counterpart is :mod:`course_lib.hindsight.pchid_reach`).

==================  =============  ==============================================
array               shape          meaning
==================  =============  ==============================================
``states``          (N, T+1)       random-walk episodes (cell indices)
``actions``         (N, T)         actions taken
``s, g``            (M,)           batches of state–goal pairs
``dist``            (S, S)         BFS distance ``dist[s, g]`` (-1: unreachable)
==================  =============  ==============================================
"""
from __future__ import annotations

from collections import deque
from collections.abc import Callable

import numpy as np

from .._checks import ArgumentTypeError, check_bool, check_choice, check_index, check_int, check_real
from ..envs.gridworld import GridWorld
from ..rng import as_generator
from ..sampling import softmax

__all__ = ["check_grid_env", "check_cell_pairs", "shortest_path_lengths", "random_walks", "rollout",
           "k_step_test", "hindsight_pairs", "TabularHID", "DisplacementHID", "train_pchid", "success_rate"]

Policy = Callable[[np.ndarray, np.ndarray], np.ndarray]


def check_grid_env(env, *, deterministic: bool = True) -> GridWorld:
    """``env`` if it is a :class:`~course_lib.envs.GridWorld` (with ``slip = 0`` if ``deterministic``)."""
    if not isinstance(env, GridWorld):
        raise ArgumentTypeError(f"env must be a GridWorld; got {type(env).__name__}")
    if check_bool("deterministic", deterministic) and env.slip != 0:
        raise ValueError(f"PCHID's k-step solvability needs deterministic dynamics; env.slip = {env.slip}")
    return env


def _cells(n_cells: int, s, g, *, names=("s", "g"), min_pairs: int = 0):
    """State and goal cells as int64 arrays of the same shape (M,), each an index in [0, n_cells)."""
    out = [np.atleast_1d(check_index(name, x, n_cells)) for name, x in zip(names, (s, g))]
    for name, x in zip(names, out):
        if x.ndim != 1:
            raise ValueError(f"{name} must have shape (M,); got shape {x.shape}")
    if out[0].shape != out[1].shape:
        raise ValueError(f"{names[1]} must have the shape of {names[0]} {out[0].shape}; got {out[1].shape}")
    if len(out[0]) < min_pairs:
        raise ValueError(f"{names[0]} must hold at least {min_pairs} pair(s); got {len(out[0])}")
    return out


def _check_policy(policy) -> Policy:
    if not callable(policy):
        raise ArgumentTypeError(f"policy must be a callable policy(s, g) -> actions (M,); got {policy!r}")
    return policy


def _check_callback(callback):
    if callback is not None and not callable(callback):
        raise ArgumentTypeError(f"callback must be callable or None; got {callback!r}")
    return callback


def shortest_path_lengths(env: GridWorld) -> np.ndarray:
    """BFS distances ``dist[s, g]`` between all cells (-1 where unreachable), shape (S, S)."""
    check_grid_env(env)
    S = env.n_cells
    dist = np.full((S, S), -1, dtype=np.int64)
    for s in range(S):
        dist[s, s] = 0
        queue = deque([s])
        while queue:
            u = queue.popleft()
            for v in set(env.next_cell[u].tolist()):
                if dist[s, v] < 0:
                    dist[s, v] = dist[s, u] + 1
                    queue.append(v)
    return dist


def random_walks(env: GridWorld, n_episodes: int, length: int, rng=None):
    """``n_episodes`` uniformly random walks of ``length`` steps from uniformly random cells, in one batch.

    Returns
    -------
    states : ndarray of int, shape (n_episodes, length + 1)
    actions : ndarray of int, shape (n_episodes, length)
    """
    check_grid_env(env)
    n_episodes, length = check_int("n_episodes", n_episodes), check_int("length", length)
    g = as_generator(rng)
    actions = g.integers(4, size=(n_episodes, length))
    states = np.empty((n_episodes, length + 1), dtype=np.int64)
    states[:, 0] = g.integers(env.n_cells, size=n_episodes)
    for t in range(length):
        states[:, t + 1] = env.next_cell[states[:, t], actions[:, t]]
    return states, actions


def rollout(env: GridWorld, policy: Policy, s, g, max_steps: int) -> np.ndarray:
    """Steps the greedy ``policy(s, g) -> a`` takes from ``s`` to ``g`` (``inf``: not in ``max_steps``).

    ``policy`` maps arrays of cells and goals (M,) to actions (M,) in {-1, 0, 1, 2, 3}; an
    action of -1 means "no idea" (the pair is outside the policy's domain) and counts as
    failure.  ``max_steps >= 0`` (with 0 only the pairs with ``s == g`` are solved, in 0 steps).
    Returns float (M,).
    """
    check_grid_env(env)
    _check_policy(policy)
    s, g = _cells(env.n_cells, s, g)
    max_steps = check_int("max_steps", max_steps, low=0)
    s = s.copy()
    steps = np.where(s == g, 0.0, np.inf)
    active = s != g
    for k in range(1, max_steps + 1):
        if not active.any():
            break
        a = _act(policy, s[active], g[active])
        known = a >= 0
        idx = np.flatnonzero(active)
        moved = env.next_cell[s[idx[known]], a[known]]
        s[idx[known]] = moved
        active[idx[~known]] = False                       # undefined: stop, failure
        arrived = idx[known][moved == g[idx[known]]]
        steps[arrived] = k
        active[arrived] = False
    return steps


def _act(policy: Policy, s: np.ndarray, g: np.ndarray) -> np.ndarray:
    """The policy's actions, checked: integers in {-1, ..., 3} of shape (M,)."""
    a = np.asarray(policy(s, g))
    bad_kind = a.shape != s.shape or not np.issubdtype(a.dtype, np.integer)
    if bad_kind or (a.size and (a.min() < -1 or a.max() > 3)):
        raise ValueError(f"policy must return integer actions in {{-1, 0, 1, 2, 3}} of shape {s.shape}; "
                         f"got {a.dtype} shape {a.shape}")
    return a


def k_step_test(env: GridWorld, policy: Policy | None, s, g, k: int) -> np.ndarray:
    """The talk's TEST: True where the current policy does *not* reach ``g`` from ``s`` in ``k - 1`` steps.

    With a policy that solves every pair of fewer than ``k`` steps optimally, TEST is exact:
    True exactly when the pair needs ``k`` steps or more.  ``policy`` is not called (and may be
    ``None``) when ``k = 1``.  Returns bool (M,).
    """
    check_grid_env(env)
    k = check_int("k", k)
    if k == 1:
        s, g = _cells(env.n_cells, s, g)
        return s != g
    return ~np.isfinite(rollout(env, policy, s, g, k - 1))


def _episodes(states, actions, n_cells: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Integer episodes: states (N, T+1) in [0, n_cells) (>= 0 if ``n_cells`` is None), actions (N, T)."""
    states = check_index("states", states, np.iinfo(np.int64).max if n_cells is None else n_cells)
    actions = check_index("actions", actions, 4)
    if np.ndim(states) != 2 or np.shape(actions) != (len(states), states.shape[1] - 1):
        raise ValueError(f"states and actions must have shapes (N, T+1) and (N, T); got {np.shape(states)} "
                         f"and {np.shape(actions)}")
    return states, actions


def hindsight_pairs(states, actions, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eq. (3)'s data for step ``k``: ``(s_t, g = s_{t+k}, a_t)`` for every t, flattened to shape (M,).

    ``states`` (N, T+1) are non-negative cell indices, ``actions`` (N, T) in {0, 1, 2, 3}.
    """
    states, actions = _episodes(states, actions)
    k = check_int("k", k)
    if not 1 <= k <= actions.shape[1]:
        raise ValueError(f"k must be in [1, {actions.shape[1]}] (the episode length); got {k}")
    return states[:, :-k].ravel(), states[:, k:].ravel(), actions[:, : actions.shape[1] - k + 1].ravel()


class TabularHID:
    """One table of action counts per sub-space :math:`(\\mathcal S\\times\\mathcal G)_k` (Definition 4)."""

    def __init__(self, n_cells: int, K: int) -> None:
        self.n_cells, self.K = check_int("n_cells", n_cells), check_int("K", K)
        self.counts = np.zeros((self.K + 1, self.n_cells, self.n_cells, 4))

    def fit(self, k: int, s, g, a) -> TabularHID:
        """Count the demonstrations ``(s, g, a)`` (each (M,)) in table ``k`` (1 <= k <= K)."""
        k = check_int("k", k, high=self.K)
        (s, g), a = _cells(self.n_cells, s, g), check_index("a", a, 4)
        if np.shape(a) != s.shape:
            raise ValueError(f"a must have the shape of s {s.shape}; got {np.shape(a)}")
        np.add.at(self.counts[k], (s, g, a), 1.0)
        return self

    def policy(self, s, g) -> np.ndarray:
        """Policy continuation: the smallest k whose table knows (s, g) decides; -1 if none does."""
        s, g = _cells(self.n_cells, s, g)
        out = np.full(s.shape, -1, dtype=np.int64)
        for k in range(self.K, 0, -1):                 # later overwritten by smaller k: restriction property
            c = self.counts[k, s, g]
            known = c.sum(axis=-1) > 0
            out[known] = c[known].argmax(axis=-1)
        return out


class DisplacementHID:
    """Softmax HID model over features of the displacement :math:`g - s`.

    Logits are :math:`W^T\\psi(g - s) + V[s, \\text{pattern}(g - s)]`: a part shared by all
    cells, :math:`\\psi = (1, \\Delta r/n, \\Delta c/n, \\operatorname{sign}\\Delta r,
    \\operatorname{sign}\\Delta c)`,
    which generalises ("move towards the goal") to pairs never seen; and a per-cell term
    indexed by the 9 sign patterns of the displacement, which can learn detours.  Fitted
    by full-batch gradient descent on the cross-entropy with L2 penalty ``l2``: each call to
    :meth:`fit` continues from the current weights (a warm start, never a reset) for ``n_iter``
    steps of size ``lr``, the step of each per-cell entry scaled by the number of examples over
    the number that entry sees.

    Ranges: ``l2 >= 0``, ``lr > 0``, ``n_iter >= 0`` (0 makes :meth:`fit` a no-op: the model
    stays as it is, untrained if new).
    """

    def __init__(self, env: GridWorld, *, l2: float = 1e-3, n_iter: int = 300, lr: float = 1.0) -> None:
        self.env = check_grid_env(env, deterministic=False)
        self.l2 = check_real("l2", l2, low=0.0)
        self.n_iter = check_int("n_iter", n_iter, low=0)
        self.lr = check_real("lr", lr, low=0.0, low_open=True)
        self.rc = np.array(env.cells, dtype=float)
        self.scale = float(max(env.chars.shape))
        self.W = np.zeros((5, 4))
        self.V = np.zeros((env.n_cells, 9, 4))

    def _features(self, s, g):
        d = self.rc[g] - self.rc[s]
        psi = np.column_stack([np.ones(len(s)), d / self.scale, np.sign(d)])
        pattern = ((np.sign(d[:, 0]) + 1) * 3 + np.sign(d[:, 1]) + 1).astype(np.int64)
        return psi, pattern

    def logits(self, s, g) -> np.ndarray:
        """Logits of the 4 moves, shape (M, 4), for cells and goals (M,)."""
        s, g = _cells(self.env.n_cells, s, g)
        psi, pattern = self._features(s, g)
        return psi @ self.W + self.V[s, pattern]

    def fit(self, s, g, a) -> DisplacementHID:
        """``n_iter`` more gradient steps on the demonstrations ``(s, g, a)``, each (M,).

        With M = 0 only the L2 penalty acts."""
        s, g = _cells(self.env.n_cells, s, g)
        a = check_index("a", a, 4)
        if np.shape(a) != s.shape:
            raise ValueError(f"a must have the shape of s {s.shape}; got {np.shape(a)}")
        n = len(a)
        # the loss depends on the data only through the action counts of each distinct (s, g) pair
        pair, where = np.unique(s * self.env.n_cells + g, return_inverse=True)
        # (pairs, 4) action counts (bincount adds the same ones in the same order as np.add.at)
        Y = np.bincount(where * 4 + a, minlength=len(pair) * 4).astype(float).reshape(len(pair), 4)
        s, g = pair // self.env.n_cells, pair % self.env.n_cells
        psi, pattern = self._features(s, g)
        n_pair = Y.sum(axis=1, keepdims=True)
        cell = s * 9 + pattern                                 # flat index of V[s, pattern]
        count = np.bincount(cell, weights=n_pair[:, 0],
                            minlength=self.V.shape[0] * 9).reshape(self.V.shape[:2])
        per_entry = n / np.maximum(count, 1.0)[:, :, None]     # each V[s, pattern] sees only its own examples
        entry = (cell[:, None] * 4 + np.arange(4)).ravel()    # flat index of V[s, pattern, a], row by row
        for _ in range(self.n_iter):
            z = psi @ self.W + self.V[s, pattern]
            p = softmax(z)
            err = (n_pair * p - Y) / n                 # gradient of the mean cross-entropy w.r.t. logits
            # sum of err over the pairs sharing V[s, pattern]: np.add.at's sums, in its order, but faster
            gV = np.bincount(entry, weights=err.ravel(), minlength=self.V.size).reshape(self.V.shape)
            self.W -= self.lr * (psi.T @ err + self.l2 * self.W)
            # a step per entry scaled to its own examples (a diagonal preconditioner): rare detours are learnt
            self.V -= self.lr * (per_entry * gV + self.l2 * self.V)
        return self

    def policy(self, s, g) -> np.ndarray:
        """The most likely move, int (M,)."""
        return self.logits(s, g).argmax(axis=1)


def train_pchid(env: GridWorld, states, actions, K: int, *, model: str = "tabular",
                callback: Callable | None = None, **model_kw) -> tuple[TabularHID | DisplacementHID, dict]:
    """PCHID: for k = 1..K, keep the k-step hindsight pairs that TEST accepts, then extend the policy.

    Parameters
    ----------
    env : GridWorld
        Deterministic (``slip = 0``).
    states, actions : ndarray of int, shapes (N, T+1) and (N, T)
        The experience, e.g. from :func:`random_walks`; used for every k.  It must follow
        ``env``'s moves, ``states[:, t + 1] == env.next_cell[states[:, t], actions[:, t]]``.
    K : int
        Largest number of steps of a hindsight pair, ``1 <= K <= T``.
    model : {"tabular", "displacement"}
        :class:`TabularHID` (one table per k, a policy continuation) or
        :class:`DisplacementHID` (refitted on all pairs kept so far).
    callback : callable, optional
        ``callback(k, model)``, called after each k: one run to ``K`` also yields the
        policies for every smaller K (the method is sequential in k).
    **model_kw
        Passed to :class:`DisplacementHID` (none allowed with ``model="tabular"``).

    Returns
    -------
    model : TabularHID or DisplacementHID
    accepted : dict
        ``{k: (s, g, a)}``, the pairs TEST accepted at each k.

    Notes
    -----
    Implements Algorithm ``ch10-alg-pchid`` (chapter 10): step *k* of the box is the code
    marked ``# step k``.
    """
    check_grid_env(env)
    states, actions = _episodes(states, actions, env.n_cells)
    if not np.array_equal(states[:, 1:], env.next_cell[states[:, :-1], actions]):
        raise ValueError("states must follow env's moves: states[:, t + 1] == env.next_cell[states[:, t], "
                         "actions[:, t]]")
    K = check_int("K", K, high=actions.shape[1])
    check_choice("model", model, ("tabular", "displacement"))
    _check_callback(callback)
    if model == "tabular" and model_kw:
        raise ValueError(f"model_kw are DisplacementHID's; model='tabular' takes none; "
                         f"got {sorted(model_kw)}")
    if model == "tabular":
        hid = TabularHID(env.n_cells, K)                                   # step 1
    elif model == "displacement":
        hid = DisplacementHID(env, **model_kw)                             # step 1
    accepted, data = {}, []
    for k in range(1, K + 1):                                              # step 2
        s, g, a = hindsight_pairs(states, actions, k)                      # step 3
        keep = k_step_test(env, hid.policy, s, g, k)                       # step 4
        accepted[k] = (s[keep], g[keep], a[keep])
        if model == "tabular":
            hid.fit(k, *accepted[k])                                       # step 5
        else:
            data.append(accepted[k])
            hid.fit(*(np.concatenate(x) for x in zip(*data)))              # step 5
        if callback is not None:
            callback(k, hid)
    return hid, accepted                                                   # step 6


def success_rate(env: GridWorld, policy: Policy, pairs, max_steps: int = 50) -> float:
    """Fraction of ``pairs = (s, g)`` (two int arrays (M,), M >= 1) the policy solves in ``max_steps``.

    ``max_steps >= 0``; with 0 only the pairs with ``s == g`` count as solved (see :func:`rollout`).
    """
    check_grid_env(env, deterministic=False)
    s, g = check_cell_pairs(env, pairs, "pairs")
    return float(np.isfinite(rollout(env, policy, s, g, max_steps)).mean())


def check_cell_pairs(env: GridWorld, pairs, name: str = "pairs") -> list[np.ndarray]:
    """``pairs = (s, g)``: two arrays of ``env``'s cells of one shape (M,), M >= 1, as int64 arrays."""
    check_grid_env(env, deterministic=False)
    if not isinstance(name, str):
        raise ArgumentTypeError(f"name must be a string; got {name!r}")
    if not isinstance(pairs, (tuple, list)) or len(pairs) != 2:
        raise ArgumentTypeError(f"{name} must be a pair (s, g) of cell arrays; got {type(pairs).__name__}")
    return _cells(env.n_cells, *pairs, names=(f"{name}[0]", f"{name}[1]"), min_pairs=1)
