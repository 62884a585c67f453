r"""URIS target following with NPGA (thesis section 6.1, Figures 6.3-6.6).

Each *episode* is 50 s (500 steps of 0.1 s) of :class:`course_lib.envs.URISBatch`; ``R``
independent runs learn at once.  One NPGA step per sample time, exactly as in
:mod:`course_lib.npga`:

.. math:: z_{t+1} = \beta z_t + \nabla\ln\Pr_{u_t}(y_t) \quad (5.2), \qquad
          \theta_{t+1} = \theta_t + \alpha\,r_{t+1} z_{t+1} \quad (5.7)

with the 4-3-4 soft-max network of section 6.1.3 and the raw observations of the
environment (distance, heading error and their derivatives).  The trace is *not* reset
between episodes (OLPOMDP is an on-line, continuing algorithm; the thesis says nothing
about resetting it).

Two implementations of one episode, tested against each other (``tests/test_experiments_uris.py``):

* :func:`episode_numpy` — the readable reference, built from ``URISBatch.step``,
  ``SoftmaxNetwork``'s methods and :func:`course_lib.sampling.categorical_from_uniforms`, one
  array operation per step over the run axis;
* :func:`course_lib.experiments._uris_kernel.episode_kernel` — the same arithmetic
  written out scalar by scalar for numba.  A profile shows why it exists: at 100 runs
  each NumPy step costs ~0.2 ms of per-call overhead on arrays of a few hundred numbers,
  and the paper's grid is 4.5e10 run-steps.

The random numbers both consume come from NumPy generators outside the kernel (reset
positions, and one uniform per run and step for the action draw), so both give the same
result for the same seed.

**The grid.** :func:`grid` runs the thesis's 3 x 3 :math:`\alpha \times \beta` grid through
:mod:`joblib`; one setting is one batched job.  To send the jobs to a cluster, wrap the call
in a joblib backend, e.g. ``with joblib.parallel_config(backend="dask"): grid(...)`` after
``from dask.distributed import Client; Client(address)`` (or ``backend="ray"`` after
``ray.util.joblib.register_ray()``).  :func:`setting_seed` gives the seed sequence of one
setting (and :func:`initial_network` the networks a run starts from), so a chapter can re-run
or inspect one setting without repeating the grid's seed arithmetic.

**Controllers and roll-outs** (chapter 8): :func:`run_controller` rolls out trained networks or
a function such as the hand-written :func:`turn_drive_brake`; :func:`policy_statistics` measures
one episode of each policy (entropy at the states visited, speed, closest approach);
:func:`near_target_setup` builds the episode on which the two kernels are compared.
"""
from __future__ import annotations

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_choice, check_finite_state, check_int, check_real
from ..envs.episode import NOT_RESET
from ..envs.uris import DT, EPISODE_STEPS, VARIANTS, URISBatch
from ..npga import NAMES, SoftmaxNetwork
from ..rng import as_generator, spawn, spawn_seeds

__all__ = ["ALPHAS", "BETAS", "BIN", "KERNELS", "npga_uris", "episode_numpy", "episode_function",
           "check_episode_args", "grid", "setting_seed", "initial_network", "run_controller", "turn_drive_brake", "policy_statistics",
           "near_target_setup", "bin_returns", "check_weights", "DIVERGED"]

ALPHAS = (1e-6, 1e-5, 1e-4)
BETAS = (0.97, 0.99, 0.999)
BIN = 50
"""Episodes per bin in Figures 6.3-6.5."""
KERNELS = ("numba", "numpy")
DIVERGED = ("reduce the step size alpha, the reward offset |offset| or the inputs' size (npga_uris's start "
            "geometry half): (5.7) steps by alpha * (r + offset) * z")
"""The cause a diverged URIS episode names."""
SHAPE = (4, 3, 4)
"""The thesis's network: 4 inputs, 3 tanh units, 4 actions (section 6.1.3)."""


def _check_batch(batch, steps: int | None = None) -> URISBatch:
    """``batch`` is a URISBatch that has been reset and (optionally) has ``steps`` steps left."""
    if not isinstance(batch, URISBatch):
        raise TypeError(f"batch must be a URISBatch; got {type(batch).__name__}")
    if batch.previous is None:
        raise RuntimeError(NOT_RESET)
    left = None if batch.max_steps is None else batch.max_steps - batch.t
    if steps is not None and left is not None and left < steps:
        raise ValueError(f"batch must have {steps} steps left in its episode (reset() it, or build it with a "
                         f"larger max_steps); it has {left}")
    return batch


def _check_params(name: str, params, n_runs: int) -> dict:
    """A 4-3-4 network's weights for ``n_runs`` runs: a dict of finite arrays of the right shapes."""
    I, H, O = SHAPE
    shapes = {"W1": (n_runs, H, I), "b1": (n_runs, H), "W2": (n_runs, O, H), "b2": (n_runs, O)}
    if not isinstance(params, dict) or set(params) != set(NAMES):
        raise TypeError(f"{name} must be a dict with keys {NAMES}; got {type(params).__name__}")
    return {k: check_array(f"{name}[{k!r}]", params[k], shapes[k]) for k in NAMES}


def _network(params: dict, n_runs: int) -> SoftmaxNetwork:
    net = SoftmaxNetwork(*SHAPE, n_runs=n_runs, init_scale=0.0, rng=0)
    net.params = {k: np.array(v, dtype=float) for k, v in params.items()}
    return net


def check_episode_args(net, z, batch, uniforms, alpha, beta, offset):
    """Validate the arguments of one learning episode (both kernels); returns them, converted.

    ``net`` a 4-3-4 :class:`SoftmaxNetwork` of ``R = batch.num_envs`` runs with finite weights,
    ``z`` its traces (the weights' shapes), ``batch`` a reset :class:`URISBatch` with a whole
    episode left, ``uniforms`` (500, R) in [0, 1), ``alpha >= 0``, ``0 <= beta < 1``, finite ``offset``.
    """
    batch = _check_batch(batch, EPISODE_STEPS)
    if not isinstance(net, SoftmaxNetwork) or (net.n_in, net.n_hidden, net.n_out) != SHAPE:
        raise TypeError(f"net must be a 4-3-4 SoftmaxNetwork; got {type(net).__name__}")
    if net.n_runs != batch.num_envs:
        raise ValueError(f"net must have one network per vehicle ({batch.num_envs}); "
                         f"got n_runs = {net.n_runs}")
    _check_params("net.params", net.params, net.n_runs)
    if (not isinstance(z, dict) or set(z) != set(NAMES)
            or any(np.shape(z[k]) != net.params[k].shape for k in NAMES)):
        raise ValueError(f"z must be a dict of traces shaped like net.params (keys {NAMES})")
    for k in NAMES:
        if not isinstance(z[k], np.ndarray) or z[k].dtype != np.float64:
            raise TypeError(f"z[{k!r}] must be a float64 ndarray (it is updated in place)")
    uniforms = check_array("uniforms", uniforms, (EPISODE_STEPS, batch.num_envs))
    if uniforms.size and (uniforms.min() < 0 or uniforms.max() >= 1):
        raise ValueError(f"uniforms must lie in [0, 1); got values in [{uniforms.min()}, {uniforms.max()}]")
    alpha = check_real("alpha", alpha, low=0.0)
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    offset = check_real("offset", offset)
    return net, z, batch, uniforms, alpha, beta, offset


def episode_numpy(net: SoftmaxNetwork, z: dict, batch: URISBatch, uniforms, *, alpha: float, beta: float,
                  offset: float = 0.0) -> np.ndarray:
    r"""One learning episode for every run (readable reference).  ``batch`` must have been reset.

    Parameters
    ----------
    net : SoftmaxNetwork
        ``R`` 4-3-4 networks; their weights change in place.
    z : dict of ndarray
        The traces, shaped like ``net.params``; changed in place.
    batch : URISBatch
        ``R`` vehicles, just reset.
    uniforms : ndarray, shape (500, R)
        The uniform numbers the action draws use (the CDF is normalised by its last entry,
        :func:`course_lib.sampling.categorical_from_uniforms`).
    offset : float
        Added to every reward in the update (5.7) only — a constant baseline of ``-offset``.
        The thesis: 0.

    Returns
    -------
    ndarray, shape (R,)
        Total reward of the episode per run (an integer in [-500, 0]).

    Notes
    -----
    Implements Algorithm ``ch08-alg-npga`` (chapter 8): step *k* of the box is the code
    marked ``# step k`` (sub-step 2.*j* is ``# step 2.j``).  Inside the loop: the forward
    pass (5.3), the inverse-CDF action draw, the score :math:`\nabla\ln\Pr_{u_t}` by
    back-propagation (5.4)-(5.6), the vehicle's step, then the trace (5.2) and the weight step
    (5.7) of OLPOMDP — all ``R`` runs at once.  At ``alpha = 0`` the weights stay as they are.
    """
    net, z, batch, uniforms, alpha, beta, offset = check_episode_args(net, z, batch, uniforms, alpha, beta,
                                                                      offset)
    obs = batch.observation()                                               # step 1
    total = np.zeros(batch.num_envs)                                        # step 1: G <- 0
    for t in range(EPISODE_STEPS):                                          # step 2
        # step 2.1 forward pass (5.3); # step 2.2 inverse-CDF draw; # step 2.3 score (5.4)-(5.6)
        u, grad = net.act(obs, uniforms=uniforms[t])
        obs, r, _, _, _ = batch.step(u)                                     # step 2.4
        new_z = net.olpomdp_step(z, grad, r + offset, alpha=alpha, beta=beta)   # step 2.5 (5.2), (5.7)
        for k in z:                                                         # step 2.5: z updated in place
            z[k][...] = new_z[k]
        total += r                                                          # step 2.6
    check_weights(net, EPISODE_STEPS)
    return total                                                            # step 3


def check_weights(net: SoftmaxNetwork, step: int, *, cause: str = DIVERGED) -> None:
    """Stop with ``FloatingPointError`` if a run's weights are NaN/inf or beyond 1e12 in magnitude.

    :func:`~course_lib._checks.check_finite_state` on ``net``'s weights (R, 31) after ``step``
    learning steps; the message ends with ``cause`` (default :data:`DIVERGED`: the step size
    ``alpha``, the reward ``offset`` and the inputs all scale the update (5.7)).  Both episode kernels call it
    once per episode, so a step size like 1e300 stops them rather than returning NaN weights.
    """
    if not isinstance(net, SoftmaxNetwork):
        raise ArgumentTypeError(f"net must be a SoftmaxNetwork; got {type(net).__name__}")
    step = check_int("step", step, low=0)
    flat = np.concatenate([v.reshape(net.n_runs, -1) for v in net.params.values()], axis=1)
    check_finite_state(flat, step=step, learner="NPGA", cause=cause)


def episode_function(kernel: str):
    """The episode of one kernel: :func:`episode_numpy` (``"numpy"``) or the compiled twin (``"numba"``).

    The numba kernel lives in the private module ``_uris_kernel``; this is its public door.
    Both take ``(net, z, batch, uniforms, *, alpha, beta, offset=0.0)`` and return the totals (R,).
    """
    check_choice("kernel", kernel, KERNELS)
    if kernel == "numpy":
        return episode_numpy
    from ._uris_kernel import episode_numba
    return episode_numba


def _check_progress(progress):
    if progress is not None and not callable(getattr(progress, "update", None)):
        raise TypeError(f"progress must be None or have an update(n) method (a tqdm bar); "
                        f"got {type(progress).__name__}")


def _initial(n_runs: int, init_scale: float, init_seed) -> SoftmaxNetwork:
    net = SoftmaxNetwork(*SHAPE, n_runs=n_runs, init_scale=init_scale, rng=np.random.default_rng(init_seed))
    flat = np.concatenate([v.reshape(n_runs, -1) for v in net.params.values()], axis=1)
    check_finite_state(flat, step=0, learner="npga_uris (initial weights)", cause="reduce init_scale")
    return net


def initial_network(n_runs: int, rng=None, *, init_scale: float = 0.1) -> SoftmaxNetwork:
    """The ``n_runs`` networks that ``npga_uris(n_runs, ..., init_scale=init_scale, rng=rng)`` starts from.

    ``rng`` (None, int, SeedSequence or Generator, e.g. :func:`setting_seed`) is split as
    :func:`npga_uris` splits it (:func:`course_lib.rng.spawn_seeds`, three streams); the weights
    come from the first.  An int or a SeedSequence reproduces a run's start exactly.  A Generator
    is spawned from (its seed sequence advances), so the networks are those of ``npga_uris`` given
    that Generator *in the same state* -- a later call with the same Generator gives others.
    """
    n_runs = check_int("n_runs", n_runs)
    init_scale = check_real("init_scale", init_scale, low=0.0)
    return _initial(n_runs, init_scale, spawn_seeds(rng, 3)[0])


def npga_uris(n_runs: int, n_episodes: int, *, alpha: float, beta: float, variant: str = "fixed",
              half: float = 20.0, offset: float = 0.0, init_scale: float = 0.1, kernel: str = "numba", rng=None,
              progress=None) -> tuple[np.ndarray, SoftmaxNetwork]:
    """NPGA learning the target-following task: total reward of every episode of every run.

    Parameters
    ----------
    n_runs, n_episodes : int
        At least 1 each.
    alpha, beta : float
        Step size of (5.7) (``>= 0``) and trace decay of (5.2) (``0 <= beta < 1``).
    variant : {"fixed", "random"}
        Section 6.1.4's fixed target with four starts (Figures 6.3-6.5), or 6.1.1's random one.
    half : float
        Start geometry (m, > 0): corners at (+-half, +-half), or the box [-half, half]^2 (thesis: 20).
    offset : float
        Reward offset in the update only (see :func:`episode_numpy`); the thesis's algorithm is 0.
    init_scale : float
        Standard deviation of the initial weights (biases start at 0), ``>= 0``.
    kernel : {"numba", "numpy"}
        Which implementation of an episode to use (the same results to round-off; numba is
        about 10x faster at 100 runs, see ``benchmarks/bench_uris.py``).
    rng : None, int, SeedSequence or Generator
        Split into independent streams for initial weights, resets and action draws.
    progress : object with ``update(n)``, optional
        Called once per episode (a tqdm bar).

    Returns
    -------
    returns : ndarray of int16, shape (R, n_episodes)
    net : SoftmaxNetwork
        The trained networks.

    Raises
    ------
    FloatingPointError
        If the weights become NaN/inf or exceed 1e12 in magnitude (the step size ``alpha`` is
        too large); initial weights that large (``init_scale``) are reported as such.
    """
    R, n_episodes = check_int("n_runs", n_runs), check_int("n_episodes", n_episodes)
    alpha = check_real("alpha", alpha, low=0.0)
    beta = check_real("beta", beta, low=0.0, high=1.0, high_open=True)
    offset = check_real("offset", offset)
    init_scale = check_real("init_scale", init_scale, low=0.0)
    episode = episode_function(kernel)
    check_choice("variant", variant, VARIANTS)
    half = check_real("half", half, low=0.0, low_open=True)
    _check_progress(progress)
    init_seed, env_seed, act_seed = spawn_seeds(rng, 3)
    net = _initial(R, init_scale, init_seed)
    batch = URISBatch(R, variant=variant, half=half, rng=np.random.default_rng(env_seed))
    g_act = np.random.default_rng(act_seed)
    z = net.zeros_like()
    out = np.empty((R, n_episodes), dtype=np.int16)
    for ep in range(n_episodes):
        batch.reset()
        out[:, ep] = episode(net, z, batch, g_act.random((EPISODE_STEPS, R)), alpha=alpha, beta=beta,
                              offset=offset)
        check_weights(net, (ep + 1) * EPISODE_STEPS)
        if progress is not None:
            progress.update(1)
    return out, net


def bin_returns(returns, size: int = BIN) -> np.ndarray:
    """Per-run sums over consecutive bins of ``size`` episodes: (R, E) -> (R, E // size), exact integers.

    ``returns`` is an integer array (R, E) with ``E >= size``; a last, incomplete bin is dropped.
    """
    size = check_int("size", size)
    returns = np.asarray(returns)
    if returns.ndim != 2 or not np.issubdtype(returns.dtype, np.integer):
        raise ValueError(f"returns must be an integer array of shape (R, E); "
                         f"got {returns.dtype} {returns.shape}")
    if returns.shape[1] < size:
        raise ValueError(f"returns must have at least size = {size} episodes; got {returns.shape[1]}")
    n_bins = returns.shape[1] // size
    return returns[:, :n_bins * size].reshape(returns.shape[0], n_bins, size).sum(axis=2, dtype=np.int32)


def _one_setting(n_runs, n_episodes, alpha, beta, seed, kernel):
    returns, net = npga_uris(n_runs, n_episodes, alpha=alpha, beta=beta, rng=seed, kernel=kernel)
    return bin_returns(returns), {k: v.copy() for k, v in net.params.items()}


def _check_values(name: str, values, **bounds) -> tuple:
    """A non-empty sequence of distinct reals, each checked with ``check_real(**bounds)``."""
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        raise ArgumentTypeError(f"{name} must be a non-empty sequence of numbers; got {values!r}")
    if len(values) == 0:
        raise ValueError(f"{name} must be a non-empty sequence of numbers; got {values!r}")
    out = tuple(check_real(f"{name}[{i}]", v, **bounds) for i, v in enumerate(values))
    if len(set(out)) != len(out):
        raise ValueError(f"{name} must not repeat a value; got {values!r}")
    return out


def _grid_seeds(rng, alphas, betas) -> list:
    """One seed sequence per setting, in the order ``(a, b) for a in alphas for b in betas``."""
    return spawn_seeds(rng, len(alphas) * len(betas))


def setting_seed(seed: int, alpha: float, beta: float, *, alphas=ALPHAS, betas=BETAS
                 ) -> np.random.SeedSequence:
    """The seed sequence :func:`grid` ``(..., alphas, betas, rng=seed)`` gives the setting ``(alpha, beta)``.

    >>> s = setting_seed(0, 1e-4, 0.999)
    >>> s.spawn_key == np.random.SeedSequence(0).spawn(9)[2 * 3 + 2].spawn_key
    True

    ``npga_uris(..., rng=setting_seed(seed, alpha, beta))`` repeats that setting of the grid
    bit for bit, and ``initial_network(R, setting_seed(seed, alpha, beta))`` gives its start.
    """
    seed = check_int("seed", seed, low=0)
    alphas = _check_values("alphas", alphas, low=0.0)
    betas = _check_values("betas", betas, low=0.0, high=1.0, high_open=True)
    alpha, beta = check_real("alpha", alpha), check_real("beta", beta)
    if alpha not in alphas:
        raise ValueError(f"alpha must be one of alphas {alphas}; got {alpha!r}")
    if beta not in betas:
        raise ValueError(f"beta must be one of betas {betas}; got {beta!r}")
    return _grid_seeds(seed, alphas, betas)[alphas.index(alpha) * len(betas) + betas.index(beta)]


def grid(n_runs: int, n_episodes: int, *, alphas=ALPHAS, betas=BETAS, rng=None, kernel: str = "numba",
         n_jobs: int = -1, progress=None) -> tuple[np.ndarray, dict]:
    """The :math:`\\alpha \\times \\beta` grid of Figures 6.3-6.5 through joblib, one job per setting.

    Every setting gets its own spawned seed (:func:`setting_seed`), so a setting's result does not
    depend on which others run or in which order (or on which machine of a cluster).

    Parameters
    ----------
    n_runs : int
    n_episodes : int
        At least one bin (``BIN`` = 50 episodes).
    alphas, betas : sequences of distinct floats
        ``alpha >= 0``, ``0 <= beta < 1``.
    rng : None, int, SeedSequence or Generator
    kernel : {"numba", "numpy"}
    n_jobs : int
        joblib's: -1 for every core, or a positive number of workers.
    progress : object with ``update(n)``, optional
        Called once per finished setting.

    Returns
    -------
    bins : ndarray of int32, shape (len(alphas), len(betas), R, n_episodes // 50)
        Per-run sums of the total episode reward over bins of 50 episodes.
    params : dict of ndarray
        The trained weights, each with leading axes (len(alphas), len(betas), R).
    """
    from joblib import Parallel, delayed

    n_runs = check_int("n_runs", n_runs)
    n_episodes = check_int("n_episodes", n_episodes, low=BIN)
    alphas = _check_values("alphas", alphas, low=0.0)
    betas = _check_values("betas", betas, low=0.0, high=1.0, high_open=True)
    check_choice("kernel", kernel, KERNELS)
    n_jobs = check_int("n_jobs", n_jobs, low=-1)
    if n_jobs == 0:
        raise ValueError("n_jobs must be -1 (every core) or a positive integer; got 0")
    _check_progress(progress)
    settings = [(a, b) for a in alphas for b in betas]
    seeds = _grid_seeds(rng, alphas, betas)
    jobs = (delayed(_one_setting)(n_runs, n_episodes, a, b, s, kernel) for (a, b), s in zip(settings, seeds))
    results = []
    for res in Parallel(n_jobs=n_jobs, return_as="generator")(jobs):
        results.append(res)
        if progress is not None:
            progress.update(1)
    shape = (len(alphas), len(betas))
    bins = np.stack([b for b, _ in results]).reshape(shape + results[0][0].shape)
    params = {k: np.stack([p[k] for _, p in results]).reshape(shape + results[0][1][k].shape) for k in results[0][1]}
    return bins, params


def run_controller(policy, batch: URISBatch, n_steps: int, rng=None, *, retarget_every: int | None = None
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Roll out a controller (no learning); the pose of every vehicle at every step.

    Parameters
    ----------
    policy : dict or callable
        Either the weights of ``R`` trained networks (``W1`` (R, 3, 4), ...), whose actions are
        drawn from their soft-max (5.3), or a function ``policy(obs, batch) -> actions`` with
        ``obs`` (R, 4) and integer ``actions`` (R,) in 0..3 (e.g. :func:`turn_drive_brake`).
        ``R = batch.num_envs``.
    batch : URISBatch
        Reset before the call, with at least ``n_steps`` steps left in its episode (build it
        with ``max_steps=None`` for long runs).
    n_steps : int
    rng : None, int or Generator
        The target's jumps and the network's action draws use two streams spawned from it, so
        two controllers given the same ``rng`` (and the same reset batch) chase the same targets.
    retarget_every : int, optional
        Move the target to a new uniform position in [-20, 20]^2 every so many steps
        (Figure 6.6's moving target), through :meth:`URISBatch.set_target`.

    Returns
    -------
    poses : ndarray, shape (n_steps + 1, R, 3)
    targets : ndarray, shape (n_steps + 1, R, 2)
        ``targets[0]`` is the initial target and ``targets[t + 1]`` the one during step ``t``
        (a jump before step ``t`` shows first in ``targets[t + 1]``).
    rewards : ndarray, shape (n_steps, R)
    """
    n_steps = check_int("n_steps", n_steps, low=1)
    if retarget_every is not None:
        check_int("retarget_every", retarget_every, low=1)
    if not (callable(policy) or isinstance(policy, dict)):
        raise TypeError(f"policy must be a dict of network weights or a function (obs, batch) -> actions; "
                        f"got {type(policy).__name__}")
    batch = _check_batch(batch, n_steps)
    target_rng, action_rng = spawn(rng, 2)
    if callable(policy):
        act = policy
    else:
        net = _network(_check_params("policy", policy, batch.num_envs), batch.num_envs)
        def act(obs, _batch):
            return net.sample(net.forward(obs)[2], action_rng)
    poses, targets, rewards = [batch.pose.copy()], [batch.target.copy()], []
    obs = batch.observation()
    for t in range(n_steps):
        if retarget_every and t > 0 and t % retarget_every == 0:
            obs = batch.set_target(target_rng.uniform(-20.0, 20.0, (batch.num_envs, 2)))
        obs, r, _, _, _ = batch.step(act(obs, batch))
        poses.append(batch.pose.copy())
        targets.append(batch.target.copy())
        rewards.append(r)
    return np.array(poses), np.array(targets), np.array(rewards)


def turn_drive_brake(obs, vel, k: float = 1.5) -> np.ndarray:
    """The hand-written reference controller of chapter 8: turn to the target, drive, brake.

    Turn (action 2 or 3) while the heading error exceeds 0.25 rad; otherwise drive forward
    (action 0) while the distance exceeds ``k`` times the surge speed plus 0.5 m, and brake
    (action 1) while still moving faster than 0.05 m/s.

    Parameters
    ----------
    obs : array_like, shape (N, 4)
        URIS observations (distance, heading error, their rates).
    vel : array_like, shape (N, 2)
        The vehicles' velocities ``(v_x, v_psi)`` (``URISBatch.vel``).
    k : float
        Braking horizon (s), ``>= 0``.

    Returns
    -------
    ndarray of int, shape (N,)
    """
    obs = check_array("obs", obs, (None, 4))
    vel = check_array("vel", vel, (len(obs), 2))
    k = check_real("k", k, low=0.0)
    d, err, v = obs[:, 0], obs[:, 1], vel[:, 0]
    drive = np.where(d > k * v + 0.5, 0, np.where(v > 0.05, 1, 0))
    return np.where(np.abs(err) > 0.25, np.where(err > 0, 2, 3), drive)


def policy_statistics(params, batch: URISBatch, rng=None, *, n_steps: int = EPISODE_STEPS) -> dict:
    """One roll-out of each of ``R`` networks (no learning) from ``batch``'s reset state.

    Parameters
    ----------
    params : dict of ndarray
        Weights of ``R = batch.num_envs`` 4-3-4 networks.
    batch : URISBatch
        Reset before the call.
    rng : None, int or Generator
        The action draws.
    n_steps : int

    Returns
    -------
    dict of ndarray, each of shape (R,)
        ``entropy``: mean soft-max entropy (nats) over the states visited; ``speed``: mean speed
        over the ground (m/s); ``closest``: closest approach to the target (m).
    """
    n_steps = check_int("n_steps", n_steps)
    R = _check_batch(batch).num_envs
    net = _network(_check_params("params", params, R), R)
    _check_batch(batch, n_steps)
    g, ent = as_generator(rng), np.zeros(R)

    def policy(obs, _batch):
        pr = net.forward(obs)[2]
        ent[:] += -(pr * np.log(np.maximum(pr, 1e-300))).sum(1) / n_steps
        return net.sample(pr, g)

    poses, targets, _ = run_controller(policy, batch, n_steps, rng=0)
    speed = np.linalg.norm(np.diff(poses[:, :, :2], axis=0), axis=-1).mean(0) / DT
    closest = np.linalg.norm(poses[:, :, :2] - targets, axis=-1).min(0)
    return {"entropy": ent, "speed": speed, "closest": closest}


def near_target_setup(seed: int, n_runs: int = 64, *, variant: str = "random", init_scale: float = 1.0
                      ) -> tuple[SoftmaxNetwork, dict, URISBatch, np.ndarray]:
    """An episode on which the two kernels are compared: half the vehicles start near their target.

    From one generator ``default_rng(seed)``: ``n_runs`` networks (``init_scale``), a reset batch
    whose even-numbered vehicles get a target within 1.5 m (per axis), and the episode's uniforms.
    Returns ``(net, z, batch, uniforms)``, the arguments of :func:`episode_numpy`.
    """
    seed = check_int("seed", seed, low=0)
    n_runs = check_int("n_runs", n_runs)
    g = np.random.default_rng(seed)
    net = SoftmaxNetwork(*SHAPE, n_runs=n_runs, init_scale=init_scale, rng=g)
    batch = URISBatch(n_runs, variant=variant, rng=g)
    batch.reset()
    target = batch.target.copy()
    target[::2] = batch.pose[::2, :2] + g.uniform(-1.5, 1.5, (len(target[::2]), 2))
    batch.set_target(target)
    return net, net.zeros_like(), batch, g.random((EPISODE_STEPS, n_runs))
