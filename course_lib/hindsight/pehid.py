r"""Policy evolution with hindsight inverse dynamics (PEHID).

PEHID (talk §3) learns the 1..K-step hindsight transitions *together*, from experience
gathered by the current policy itself, and decays the exploration noise linearly — the
recipe the OU first-hitting-time view suggests (large noise while goal awareness is low,
then hand over to the policy).  Each round:

1. act towards random goals with the current policy plus exploration noise
   (random actions with probability :math:`\epsilon_r` on the grid; Gaussian noise of
   scale :math:`\sigma_r` on PointReach), :math:`\epsilon_r, \sigma_r` decaying linearly;
2. turn every segment :math:`s_t \to s_{t+k}`, :math:`k \le K`, into a hindsight pair and
   keep those TEST accepts — the transitions "not yet mastered" by the policy that acted
   in that round;
3. refit the HID model on everything kept so far.

In the first round there is no fitted model yet.  By default (``first_round="test"``) its
pairs are TESTed like every later round's, against the policy that acted — uniformly
random actions on the grid (one fresh random roll-out per pair, not the walk that gathered
it), the zero-mean (standing) policy on PointReach — so only pairs that policy does not
already reach within :math:`k - 1` steps enter the data.  Episodes run all their steps: there
is no termination at the goal.
``first_round="keep"`` is the earlier behaviour on the grid: every non-trivial
first-round pair enters untested (and, like every kept pair, stays).  The chapter
compares the two at equal budgets.  (On PointReach the two coincide: the standing
policy reaches a goal within :math:`k - 1` steps exactly when the goal is already within
the radius.)

Success rate is recorded against the number of environment steps used, the measure of
sample efficiency used to compare with PCHID (which learns from random walks, one k after
another).  Used by chapter 11; PointReach episodes step through the environment's own
physics, :func:`~course_lib.envs.point_reach.point_reach_step`.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .._checks import ArgumentTypeError, check_choice, check_int, check_real
from ..envs.gridworld import GridWorld
from ..envs.point_reach import PointReach, point_reach_step
from ..rng import as_generator
from . import pchid
from . import pchid_reach as reach

__all__ = ["linear_schedule", "standing_policy", "pehid_grid", "pehid_reach"]


def linear_schedule(start: float, end: float, n: int) -> np.ndarray:
    """``n`` values decaying linearly from ``start`` to ``end``; shape (n,)."""
    start, end = check_real("start", start), check_real("end", end)
    n = check_int("n", n)
    return np.linspace(start, end, n) if n > 1 else np.array([start], float)


def _check_rounds(n_rounds, episodes_per_round, length, K):
    n = [check_int(name, v) for name, v in
         (("n_rounds", n_rounds), ("episodes_per_round", episodes_per_round), ("length", length))]
    return (*n, check_int("K", K, high=n[2]))


def _check_schedule(name: str, start, end, high=None):
    """``0 <= end <= start (<= high)``, each checked by name."""
    start = check_real(f"{name}_start", start, low=0.0, high=high)
    end = check_real(f"{name}_end", end, low=0.0)
    if end > start:
        raise ValueError(f"{name}_end must satisfy 0 <= {name}_end <= {name}_start = {start}; got {end}")
    return start, end


def pehid_grid(env: GridWorld, *, n_rounds: int, episodes_per_round: int, K: int, length: int = 30,
               eps_start: float = 1.0, eps_end: float = 0.1, eval_pairs=None, first_round: str = "test",
               callback: Callable | None = None, rng=None, **model_kw) -> tuple:
    r"""PEHID on a deterministic grid world with :class:`~course_lib.hindsight.pchid.DisplacementHID`.

    ``first_round`` is ``"test"`` (the first round's pairs are TESTed against the uniformly
    random policy that gathered them) or ``"keep"`` (every pair with :math:`s \ne g` enters
    untested); see the module docstring.  ``callback(r, states, actions, masks)``, if given,
    is called after each round's TEST with the round's episodes and, for k = 1..K, the
    boolean mask of :func:`~course_lib.hindsight.pchid.hindsight_pairs` ``(states, actions, k)``
    that entered the data.

    Ranges: ``n_rounds, episodes_per_round, length >= 1``; ``1 <= K <= length``;
    ``1 >= eps_start >= eps_end >= 0`` (0: purely greedy).  ``model_kw`` go to
    :class:`~course_lib.hindsight.pchid.DisplacementHID`.

    Returns
    -------
    model : DisplacementHID
    steps : ndarray (n_rounds,)
        Environment steps used after each round.
    success : ndarray (n_rounds,)
        Success rate on ``eval_pairs = (s, g)`` after each round (empty if not given).

    Notes
    -----
    Implements Algorithm ``ch11-alg-pehid`` (chapter 11): step *k* of the box is the code
    marked ``# step k``.
    """
    pchid.check_grid_env(env)
    n_rounds, episodes_per_round, length, K = _check_rounds(n_rounds, episodes_per_round, length, K)
    eps_start, eps_end = _check_schedule("eps", eps_start, eps_end, high=1.0)
    check_choice("first_round", first_round, ("test", "keep"))
    if eval_pairs is not None:
        eval_pairs = tuple(pchid.check_cell_pairs(env, eval_pairs, "eval_pairs"))
    if callback is not None and not callable(callback):
        raise ArgumentTypeError(f"callback must be callable or None; got {callback!r}")
    g_rng = as_generator(rng)

    def random_policy(s, g):                                       # the first round's acting policy
        return g_rng.integers(4, size=np.shape(s))

    model = pchid.DisplacementHID(env, **model_kw)                         # step 1
    kept, steps, success = [], [], []
    fitted = False
    for r, eps in enumerate(linear_schedule(eps_start, eps_end, n_rounds)):  # step 2
        n = episodes_per_round
        s = g_rng.integers(env.n_cells, size=n)                            # step 3
        goal = g_rng.integers(env.n_cells, size=n)
        states = np.empty((n, length + 1), dtype=np.int64)
        actions = np.empty((n, length), dtype=np.int64)
        states[:, 0] = s
        for t in range(length):
            greedy = model.policy(states[:, t], goal) if fitted else g_rng.integers(4, size=n)
            explore = g_rng.random(n) < eps
            actions[:, t] = np.where(explore, g_rng.integers(4, size=n), greedy)
            states[:, t + 1] = env.next_cell[states[:, t], actions[:, t]]
        masks = []
        for k in range(1, K + 1):                  # step 4: all k at once, TEST against the current policy
            ps, pg, pa = pchid.hindsight_pairs(states, actions, k)             # step 4.1
            if fitted:                                                         # step 4.2
                keep = pchid.k_step_test(env, model.policy, ps, pg, k)
            elif first_round == "test":
                keep = pchid.k_step_test(env, random_policy, ps, pg, k)
            else:
                keep = ps != pg
            kept.append((ps[keep], pg[keep], pa[keep]))                        # step 4.3
            masks.append(keep)
        if callback is not None:
            callback(r, states, actions, masks)
        model.fit(*(np.concatenate(c) for c in zip(*kept)))                # step 5
        fitted = True
        steps.append((r + 1) * n * length)                                 # step 6
        if eval_pairs is not None:
            success.append(pchid.success_rate(env, model.policy, eval_pairs))
    return model, np.array(steps), np.array(success)                       # step 7


def standing_policy(x, g) -> np.ndarray:
    """The first round's acting policy on PointReach without its noise: zero actions, shape (M, 2)."""
    x, _ = reach.check_pairs(x, g, arena=(False, False))
    return np.zeros(x.shape)


def pehid_reach(env: PointReach, *, n_rounds: int, episodes_per_round: int, K: int, length: int = 50,
                sigma_start: float = 1.0, sigma_end: float = 0.1, eval_tasks=None, rng=None) -> tuple:
    """PEHID on PointReach with :class:`~course_lib.hindsight.pchid_reach.LinearHID` and Gaussian exploration.

    ``eval_tasks = (x, g)``, two arrays (M, 2) with M >= 1, if given.  Ranges as in
    :func:`pehid_grid`, with ``sigma_start >= sigma_end >= 0`` (no upper bound: the actions are
    clipped to the box; 0 means no noise).  Returns ``(model, steps, success)`` as
    :func:`pehid_grid` does.
    """
    reach.check_reach_env(env)
    n_rounds, episodes_per_round, length, K = _check_rounds(n_rounds, episodes_per_round, length, K)
    sigma_start, sigma_end = _check_schedule("sigma", sigma_start, sigma_end)
    if eval_tasks is not None:
        if not isinstance(eval_tasks, (tuple, list)) or len(eval_tasks) != 2:
            raise ArgumentTypeError(f"eval_tasks must be a pair (x, g) of arrays; "
                                    f"got {type(eval_tasks).__name__}")
        eval_tasks = reach.check_pairs(*eval_tasks, names=("eval_tasks[0]", "eval_tasks[1]"), min_pairs=1)
    g_rng = as_generator(rng)
    model, kept, steps, success = reach.LinearHID(), [], [], []
    fitted = False
    for r, sigma in enumerate(linear_schedule(sigma_start, sigma_end, n_rounds)):
        n = episodes_per_round
        x = np.empty((n, length + 1, 2))
        u = np.empty((n, length, 2))
        x[:, 0] = g_rng.uniform(-1, 1, (n, 2))
        goal = g_rng.uniform(-1, 1, (n, 2))
        for t in range(length):
            mean = model.policy(x[:, t], goal) if fitted else np.zeros((n, 2))
            u[:, t] = np.clip(mean + sigma * g_rng.standard_normal((n, 2)), -1, 1)
            x[:, t + 1] = point_reach_step(x[:, t], u[:, t], env.max_speed)
        for k in range(1, K + 1):
            xs, gs = x[:, :-k].reshape(-1, 2), x[:, k:].reshape(-1, 2)
            us = u[:, : length - k + 1].reshape(-1, 2)
            # TEST against the policy that acted: the fitted model, or in the first round the standing one
            keep = reach.k_step_test(env, model.policy if fitted else standing_policy, xs, gs, k)
            kept.append((xs[keep], gs[keep], us[keep]))
        model.fit(*(np.concatenate(c) for c in zip(*kept)))
        fitted = True
        steps.append((r + 1) * n * length)
        if eval_tasks is not None:
            steps_to_goal = reach.rollout_steps(env, model.policy, *eval_tasks, length)
            success.append(float(np.isfinite(steps_to_goal).mean()))
    return model, np.array(steps), np.array(success)
