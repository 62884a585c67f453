r"""Mountain car (thesis section 6.2): Q-learning on a 180 x 150 grid, and NPGA with a 2-10-2 network.

**Q-learning** (section 6.2.2): position and velocity cut into 180 x 150 equal cells, actions
:math:`\{-1, 0, +1\}`, :math:`\epsilon`-greedy with :math:`\epsilon = 0.3`, :math:`\gamma = 0.95`,
:math:`\alpha = 0.5`, a random initial table (uniform on :math:`[-1, 0]` here — the thesis does
not say which distribution), and

.. math:: Q(s,a) \leftarrow Q(s,a) + \alpha\,[r + \gamma\max_{a'}Q(s',a')\,\mathbb 1[\text{not at the goal}] - Q(s,a)]

on every step (a time-limit truncation bootstraps as usual).  Learning alternates with
*evaluation phases*: 500 greedy episodes from random starts, scored by their mean length
(the thesis's "effectiveness"; 200 if the goal is not reached).

**NPGA** (section 6.2.3): the 2-10-2 soft-max network of :mod:`course_lib.npga` on the
two-action car, inputs scaled to :math:`[-1, 1]`, OLPOMDP on the per-step reward; learning
phases of 500 iterations alternate with evaluation phases of 200 episodes of the
(stochastic) learnt policy.  The thesis gives no :math:`\alpha`, :math:`\beta` for this
experiment; the defaults, :math:`\alpha = 3\times10^{-4}`, :math:`\beta = 0.998`, are the
values chapter 9 and the ``fig6_9`` record use.  They were chosen by hand, not tuned: no
search over :math:`\alpha, \beta` is recorded.

Everything is batched over independent runs, and the random streams are split
(``SeedSequence.spawn``) into one for learning and one for evaluation, so a longer run
reproduces a shorter one's prefix bit for bit.  The car, its episodes, restarts and
200-step clock are :class:`~course_lib.envs.mountain_car.MountainCarBatch` (NumPy step, the
arithmetic the records in ``results/`` were made with): the learners step it with
same-step auto-reset, the evaluations (:func:`policy_lengths`) without auto-reset, one
episode per copy.  Used by chapter 9 and by ``python -m course_lib.experiments fig6_8|fig6_9``.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from .._checks import DIVERGENCE_LIMIT, ArgumentTypeError, check_array, check_choice, check_finite_state, \
    check_int, check_real
from ..envs.mountain_car import MAX_STEPS, P_MAX, P_MIN, V_MAX, MountainCarBatch
from ..npga import SoftmaxNetwork
from ..rng import as_generator, spawn_seeds

__all__ = ["discretise", "greedy_lengths", "held_random_lengths", "policy_lengths", "q_learning", "npga",
           "reference_lengths", "scaled_inputs"]

N_P, N_V = 180, 150
#: The car's two action sets, as thrusts: index ``a`` of ``thrusts`` is action ``a``.
_ACTION_SETS = {(-1.0, 1.0): 2, (-1.0, 0.0, 1.0): 3}


def _states(p, v) -> tuple[np.ndarray, np.ndarray]:
    """Positions and velocities as finite float arrays of one shape."""
    p, v = check_array("p", p), check_array("v", v)
    if p.shape != v.shape:
        raise ValueError(f"p and v must have the same shape; got shapes {p.shape} and {v.shape}")
    return p, v


def _check_progress(progress):
    if progress is not None and not callable(getattr(progress, "update", None)):
        raise ArgumentTypeError("progress must be None or have an update(n) method (a tqdm bar); "
                                f"got {progress!r:.60}")
    return progress


def discretise(p, v) -> np.ndarray:
    """Cell index of each state on the 180 x 150 grid, shape like ``p`` (``p``, ``v`` finite, one shape)."""
    return _cells(*_states(p, v))


def _cells(p, v):
    """:func:`discretise` without the argument checks (the learner's inner loop)."""
    # np.minimum/np.maximum rather than np.clip: the same integers, without np.clip's per-call
    # overhead (a third of Q-learning's time at 16 runs)
    i = np.minimum(np.maximum(((p - P_MIN) / (P_MAX - P_MIN) * N_P).astype(np.int64), 0), N_P - 1)
    j = np.minimum(np.maximum(((v + V_MAX) / (2 * V_MAX) * N_V).astype(np.int64), 0), N_V - 1)
    return i * N_V + j


def policy_lengths(choose: Callable, n_episodes: int, rng, thrusts=(-1.0, 0.0, 1.0)) -> np.ndarray:
    """Episode lengths (n_episodes,) of ``n_episodes`` episodes run together, one per car.

    ``choose(p, v, alive)`` gives the action indices (n_episodes,) into ``thrusts`` --
    ``(-1, 0, +1)`` or the thesis's ``(-1, +1)`` -- for every car, ``alive`` marking those
    whose episode goes on.  The cars are a :class:`MountainCarBatch` without auto-reset
    (starts drawn from ``rng``, nothing drawn after them); an episode that times out has
    length 200.
    """
    if not callable(choose):
        raise ArgumentTypeError("choose must be a function choose(p, v, alive) -> actions; "
                                f"got {choose!r:.60}")
    n_episodes = check_int("n_episodes", n_episodes)
    key = tuple(float(x) for x in check_array("thrusts", thrusts, (None,)))
    if key not in _ACTION_SETS:
        raise ValueError(f"thrusts must be (-1, 0, 1) or (-1, 1); got {key}")
    cars = MountainCarBatch(n_episodes, _ACTION_SETS[key], rng=as_generator(rng), autoreset=False)
    obs, _ = cars.reset()
    length = np.full(n_episodes, MAX_STEPS)
    while not cars.ended.all():
        obs, _, terminated, truncated, info = cars.step(choose(obs[:, 0], obs[:, 1], ~cars.ended))
        done = terminated | truncated
        length[done] = info["episode_length"][done]
    return length


def held_random_lengths(holds, n_actions=(3, 2), n_episodes: int = 10_000, rng=None) -> dict:
    r"""Episode lengths of uniformly random actions, each drawn action held for ``hold`` steps.

    A family of "random" policies for the thesis's reference level (section 6.2.2: random
    actions give 110): ``hold = 1`` is the stated policy, larger holds give the car time to
    build momentum, and ``hold = MAX_STEPS`` is one random constant action per episode.
    ``n_actions`` 3 draws from :math:`\{-1, 0, +1\}`, 2 from :math:`\{-1, +1\}`.  All
    configurations run as one batch of ``len(holds) * len(n_actions) * n_episodes`` episodes.

    Returns
    -------
    dict
        ``{(n_actions, hold): lengths}``, each of shape (n_episodes,).
    """
    holds = [check_int(f"holds[{i}]", k) for i, k in enumerate(_sequence("holds", holds))]
    n_actions = _sequence("n_actions", n_actions)
    if any(isinstance(m, bool) or m not in (2, 3) for m in n_actions):
        raise ValueError(f"n_actions must hold 2 or 3 (actions -1, +1 or -1, 0, +1); got {n_actions}")
    n_actions = [int(m) for m in n_actions]
    n_episodes = check_int("n_episodes", n_episodes)
    g = as_generator(rng)
    configs = [(m, k) for m in n_actions for k in holds]
    m_ep = np.repeat([m for m, _ in configs], n_episodes)
    k_ep = np.repeat([k for _, k in configs], n_episodes)
    to_thrust = {3: np.array([0, 1, 2]), 2: np.array([0, 2])}       # indices into (-1, 0, +1)
    a = np.zeros(len(m_ep), dtype=np.int64)
    clock = [0]

    def choose(p, v, alive):
        redraw = clock[0] % k_ep == 0
        draw = g.integers(0, m_ep)                                   # one draw per episode per step
        a[redraw] = np.where(m_ep == 3, draw, to_thrust[2][np.minimum(draw, 1)])[redraw]
        clock[0] += 1
        return a

    lengths = policy_lengths(choose, len(m_ep), g)
    return {c: lengths[i * n_episodes:(i + 1) * n_episodes] for i, c in enumerate(configs)}


def _sequence(name: str, x) -> list:
    """A non-empty list from a sequence (not a string or a scalar)."""
    if isinstance(x, (str, bytes, dict, set)) or np.ndim(x) != 1 or len(x) == 0:
        raise ArgumentTypeError(f"{name} must be a non-empty sequence; got {x!r:.60}")
    return list(x)


def greedy_lengths(Q, n_episodes: int, rng) -> np.ndarray:
    """Mean greedy episode length of each run's table; Q (R, 27000, 3) -> (R,)."""
    Q = check_array("Q", Q, (None, N_P * N_V, 3))
    n_episodes = check_int("n_episodes", n_episodes)
    return _greedy_lengths(Q, n_episodes, as_generator(rng))


def _greedy_lengths(Q, n_episodes, rng):
    R = len(Q)
    run = np.repeat(np.arange(R), n_episodes)
    lengths = policy_lengths(lambda p, v, alive: Q[run, _cells(p, v)].argmax(axis=1), R * n_episodes, rng)
    return lengths.reshape(R, n_episodes).mean(axis=1)


def reference_lengths(n_episodes: int = 500, n_repeats: int = 100, rng=None) -> dict:
    """Mean episode length of always-forward and of uniformly random actions: ``{name: (n_repeats,)}``."""
    n_episodes, n_repeats = check_int("n_episodes", n_episodes), check_int("n_repeats", n_repeats)
    forward_rng, random_rng = (np.random.default_rng(s) for s in spawn_seeds(rng, 2))
    out = {}
    n = n_episodes * n_repeats
    out["forward"] = policy_lengths(lambda p, v, alive: np.full(len(p), 2), n,
                                    forward_rng).reshape(n_repeats, -1).mean(1)
    out["random"] = policy_lengths(lambda p, v, alive: random_rng.integers(3, size=len(p)), n,
                                   random_rng).reshape(n_repeats, -1).mean(1)
    return out


def q_learning(n_runs: int, checkpoints, *, epsilon: float = 0.3, gamma: float = 0.95, alpha: float = 0.5,
               n_eval: int = 500, rng=None, progress=None) -> np.ndarray:
    r"""Q-learning with evaluation phases at the learning iterations ``checkpoints``; returns lengths (R, C).

    Parameters
    ----------
    n_runs : int
        Independent runs, batched: every array below has a leading axis of length ``n_runs``.
    checkpoints : sequence of int
        Increasing, non-negative learning-iteration counts at which to evaluate (0: the
        initial table).
    epsilon, gamma, alpha : float
        Exploration probability in [0, 1], discount in [0, 1] and step size > 0 (thesis
        section 6.2.2: 0.3, 0.95, 0.5).
    n_eval : int
        Greedy episodes per evaluation phase (thesis: 500).
    rng : None, int or Generator
    progress : optional
        Anything with ``update(n)`` (a tqdm bar), advanced every 10 000 iterations.

    Returns
    -------
    ndarray, shape (n_runs, len(checkpoints))
        Mean greedy episode length of each run's table at each checkpoint.

    Raises
    ------
    FloatingPointError
        If an updated entry of a run's table becomes NaN/inf or exceeds
        :data:`~course_lib._checks.DIVERGENCE_LIMIT` in magnitude (a step size far too large).

    Notes
    -----
    Implements Algorithm ``ch09-alg-q-learning`` (chapter 9): step *k* of the box is the code
    marked ``# step k``.
    """
    R = check_int("n_runs", n_runs)
    checkpoints = _checkpoints(checkpoints)
    epsilon = check_real("epsilon", epsilon, low=0, high=1)
    gamma = check_real("gamma", gamma, low=0, high=1)
    alpha = check_real("alpha", alpha, low=0, low_open=True)
    n_eval = check_int("n_eval", n_eval)
    progress = _check_progress(progress)
    learn_seed, eval_seed, init_seed = spawn_seeds(rng, 3)
    g, g_eval = np.random.default_rng(learn_seed), np.random.default_rng(eval_seed)
    Q = -np.random.default_rng(init_seed).random((R, N_P * N_V, 3))          # step 1
    runs = np.arange(R)
    cars = MountainCarBatch(R, 3, rng=g, kernel="numpy")                      # restarts drawn from g too
    obs, _ = cars.reset()                                                     # step 1
    p, v = obs[:, 0], obs[:, 1]
    out, it = [], 0
    for c in checkpoints:                                                     # step 2
        while it < c:                                                         # step 2
            s = _cells(p, v)                                                  # step 3
            explore = g.random(R) < epsilon                                   # step 4
            a = np.where(explore, g.integers(3, size=R), Q[runs, s].argmax(axis=1))
            obs, r, reached, _, info = cars.step(a)                           # step 5
            s2 = _cells(info["final_obs"][:, 0], info["final_obs"][:, 1])
            target = r + gamma * Q[runs, s2].max(axis=1) * ~reached           # step 6
            q = Q[runs, s, a] + alpha * (target - Q[runs, s, a])
            Q[runs, s, a] = q
            if not np.abs(q).max() <= DIVERGENCE_LIMIT:                       # (NaN fails this too)
                check_finite_state(q[:, None], step=it + 1, learner="Q-learning")
            # step 7: cars.step restarted the episodes that reached the goal or 200 steps
            p, v = obs[:, 0], obs[:, 1]                                       # step 7
            it += 1
            if progress is not None and it % 10_000 == 0:
                progress.update(10_000)
        out.append(_greedy_lengths(Q, n_eval, g_eval))                        # step 8
    return np.array(out).T                                                    # step 9


def _checkpoints(checkpoints) -> np.ndarray:
    c = np.asarray(checkpoints) if not isinstance(checkpoints, (str, bytes, dict, set)) else np.array(None)
    if c.ndim != 1 or c.size == 0 or c.dtype.kind not in "iu":
        raise ArgumentTypeError("checkpoints must be a non-empty sequence of integers; "
                                f"got {checkpoints!r:.60}")
    c = c.astype(np.int64)
    if np.any(np.diff(c) <= 0) or c[0] < 0:
        raise ValueError("checkpoints must be increasing non-negative iteration counts; "
                         f"got {c.tolist()[:10]}")
    return c


def npga(n_runs: int, n_phases: int, *, alpha: float = 3e-4, beta: float = 0.998, phase_steps: int = 500,
         n_eval: int = 200, n_hidden: int = 10, rng=None, progress=None) -> tuple[np.ndarray, SoftmaxNetwork]:
    """NPGA (OLPOMDP, eq. 5.7) on the two-action car: evaluation before and after each learning phase.

    Parameters
    ----------
    n_runs, n_phases : int
        Independent runs (batched, ``>= 1``) and learning phases (``>= 0``) of ``phase_steps``
        iterations each.
    alpha, beta : float
        Step size (> 0) and trace decay (in [0, 1)) of eq. (5.7).  The thesis gives neither for
        this experiment; the defaults are the values of chapter 9 and of the ``fig6_9`` record,
        chosen by hand and not tuned.
    phase_steps, n_eval, n_hidden : int
        Iterations per phase, episodes of the stochastic learnt policy per evaluation phase
        (thesis: 200), hidden units.
    rng : None, int or Generator
    progress : optional
        Anything with ``update(n)``, advanced once per phase.

    Returns
    -------
    lengths : ndarray, shape (n_runs, n_phases + 1)
        Mean evaluation episode length before learning and after each phase.
    net : SoftmaxNetwork
        The trained networks (one per run).

    Raises
    ------
    FloatingPointError
        If a run's weights become NaN/inf or exceed the divergence limit (checked after each phase).
    """
    R, n_phases = check_int("n_runs", n_runs), check_int("n_phases", n_phases, low=0)
    alpha = check_real("alpha", alpha, low=0, low_open=True)
    beta = check_real("beta", beta, low=0, high=1, high_open=True)
    phase_steps, n_eval = check_int("phase_steps", phase_steps), check_int("n_eval", n_eval)
    n_hidden = check_int("n_hidden", n_hidden)
    progress = _check_progress(progress)
    learn_seed, eval_seed, init_seed = spawn_seeds(rng, 3)
    g, g_eval = np.random.default_rng(learn_seed), np.random.default_rng(eval_seed)
    net = SoftmaxNetwork(2, n_hidden, 2, n_runs=R, rng=np.random.default_rng(init_seed))
    cars = MountainCarBatch(R, 2, rng=g, kernel="numpy")                      # restarts drawn from g too
    obs, _ = cars.reset()
    z = net.zeros_like()

    def evaluate():
        eval_net = SoftmaxNetwork(2, n_hidden, 2, n_runs=R * n_eval)
        eval_net.params = {k: np.repeat(w, n_eval, axis=0) for k, w in net.params.items()}

        def choose(pp, vv, alive):
            return eval_net.act(_scaled(pp, vv), g_eval, score=False)[0]
        return policy_lengths(choose, R * n_eval, g_eval, (-1.0, 1.0)).reshape(R, n_eval).mean(axis=1)

    out = [evaluate()]
    for phase in range(n_phases):
        for _ in range(phase_steps):
            a, grad = net.act(_scaled(obs[:, 0], obs[:, 1]), g)            # forward, draw, score
            obs, r, *_ = cars.step(a)                                         # restarts ended episodes
            z = net.olpomdp_step(z, grad, r, alpha=alpha, beta=beta)
        net.check_finite((phase + 1) * phase_steps)
        out.append(evaluate())
        if progress is not None:
            progress.update(1)
    return np.array(out).T, net


def scaled_inputs(p, v) -> np.ndarray:
    """The network's inputs (N, 2): position and velocity (N,) mapped to [-1, 1]."""
    return _scaled(*_states(p, v))


def _scaled(p, v):
    return np.stack([(p - P_MIN) / (P_MAX - P_MIN) * 2 - 1, v / V_MAX], axis=1)
