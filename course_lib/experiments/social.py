r"""The uniqueness-versus-performance experiment of the talk's section 4, small and full scale.

Reference policies are trained by plain PPO; then new policies by PPO, WSR, TNB and IPD
(:func:`course_lib.ppo.train_ppo`), each from several independent seeds.  Each new policy
is scored on its own trajectories (so the state distribution is its :math:`\rho_\theta`,
Theorem 4.3):

* **performance** — mean task return of ``n_eval`` episodes;
* **uniqueness** — eq. (15) with the per-state distance of :func:`course_lib.ppo.intrinsic_reward`,
  averaged over each episode's own steps — the single-trajectory estimate of Theorem 4.3,
  :func:`trajectory_uniqueness` — and then over the ``n_eval`` episodes.

Episodes end at the goal, so they have different lengths.  Pooling all visited states
into one average (``estimator="pooled"`` in :func:`evaluate`) is a different estimator: a
ratio :math:`\sum_i\sum_{t<T_i} f(s^i_t) / \sum_i T_i`, which weights an episode by its
length and estimates the distance under the occupancy measure normalised by
:math:`\mathbb E[T]` (consistent, biased at finite sample size).  The default is the
theorem's per-trajectory estimator.

Relative uniqueness divides by the mean uniqueness of the PPO policies, as the talk does.

Full scale (not run in CI; needs ``pip install "gymnasium[mujoco]"``)::

    python -m course_lib.experiments.social --env Hopper-v5 --iters 500 --seeds 5 --refs 5 --steps 1000

runs the same code on a MuJoCo task through :class:`course_lib.envs.gym_vector.GymVectorBatch`, with a
``tqdm`` progress bar, and writes ``social_<env>.npz``.  (This PPO has no observation
normalisation or learning-rate schedule; expect weaker returns than tuned baselines.)

Chapter 12 runs :func:`uniqueness_experiment` at the default scale and uses
:func:`trajectory_uniqueness`; tested in ``tests/test_experiments_social.py``.
"""
from __future__ import annotations

import argparse
import dataclasses
import sys

import numpy as np

from .._checks import ArgumentTypeError, check_array, check_bool, check_choice, check_int, check_real
from ..envs.gym_vector import GymVectorBatch
from ..envs.point_routes import PointRoutesBatch
from ..ppo import GaussianPolicy, PPOConfig, collect, intrinsic_reward, train_ppo
from ..ppo.config import METHODS
from ..ppo.policy import check_references
from ..rng import spawn_seeds

__all__ = ["DEFAULT_METHODS", "trajectory_uniqueness", "evaluate", "uniqueness_experiment", "main"]

DEFAULT_METHODS = (("PPO", "ppo", {}), ("WSR", "wsr", {"alpha": 0.95}), ("TNB", "tnb", {}),
                   ("IPD", "ipd", {"r0": 0.5}))
"""(label, method, keyword arguments) of the compared learners."""


def trajectory_uniqueness(r_int, alive) -> np.ndarray:
    r"""Theorem 4.3's single-trajectory estimate for each episode, shape (N,).

    :math:`\hat U_i = \frac{1}{T_i}\sum_{t < T_i} r_{int}(s^i_t)`, the mean of the per-state
    distance over the :math:`T_i` steps episode ``i`` actually took.

    Parameters
    ----------
    r_int : ndarray (T, N)
        Per-state distance to the nearest reference at every step of ``N`` episodes (a total
        variation, in [0, 1]).
    alive : ndarray (T, N) of bool
        Whether episode ``i`` was still running at step ``t`` (True at ``t = 0``).
    """
    r_int, alive = check_array("r_int", r_int), np.asarray(alive)
    if r_int.ndim != 2 or r_int.shape != alive.shape or alive.dtype != bool:
        raise ValueError(f"r_int and alive must be (T, N) arrays, alive boolean; got shapes {r_int.shape}, "
                         f"{alive.shape} and dtype {alive.dtype}")
    if r_int.size and (r_int.min() < 0 or r_int.max() > 1):
        raise ValueError(f"r_int must hold distances in [0, 1]; got values in [{r_int.min():g}, "
                         f"{r_int.max():g}]")
    n_steps = alive.sum(axis=0)
    if np.any(n_steps == 0):
        raise ValueError("every episode must take at least one step (alive[0] must be True)")
    return np.where(alive, r_int, 0.0).sum(axis=0) / n_steps


def evaluate(policy, references, batch_env, max_steps: int, rng, metric_std: float = 0.3,
             estimator: str = "trajectory"):
    """(mean task return, uniqueness) of ``policy`` on its own stochastic episodes.

    ``estimator="trajectory"`` averages :func:`trajectory_uniqueness` over the episodes
    (Theorem 4.3); ``"pooled"`` averages the distance over all visited states of all
    episodes together (a ratio estimator; see the module docstring).
    """
    check_choice("estimator", estimator, ("trajectory", "pooled"))
    if not isinstance(policy, GaussianPolicy):
        raise ArgumentTypeError(f"policy must be a GaussianPolicy; got {type(policy).__name__}")
    references = check_references(references, policy.n_obs, policy.n_act)
    metric_std = check_real("metric_std", metric_std, low=0, low_open=True)
    ro = collect(policy, batch_env, max_steps, rng)
    r_int = intrinsic_reward(policy, references, ro.obs.reshape(-1, ro.obs.shape[-1]), metric_std)
    r_int = r_int.reshape(ro.alive.shape)
    if estimator == "trajectory":
        u = trajectory_uniqueness(r_int, ro.alive).mean()
    else:
        u = r_int[ro.alive].mean()
    return float(ro.episode_returns().mean()), float(u)


def uniqueness_experiment(*, n_refs: int = 1, n_seeds: int = 4, n_iters: int = 80, methods=DEFAULT_METHODS,
                          max_steps: int = 30, n_eval: int = 32, make_env=None, rng=None,
                          progress: bool = False, n_envs: int = 32, ppo_kw=None):
    """Run the comparison; returns a dict of arrays (methods x seeds) and the policies.

    Each PPO iteration collects ``n_envs`` episodes.  ``ppo_kw`` (a dict of
    :class:`~course_lib.ppo.PPOConfig` fields, e.g. ``{"epochs": 4, "minibatch": 480}``) is
    passed to every :func:`~course_lib.ppo.train_ppo` call, references included.

    ``methods`` is a sequence of ``(label, method, settings)``; the first is the baseline
    that relative uniqueness divides by (PPO in :data:`DEFAULT_METHODS`).
    ``make_env(n)`` builds a batched environment of ``n`` copies (default
    :class:`~course_lib.envs.point_routes.PointRoutesBatch`).  Seeds: references and every
    (method, seed) get their own stream from ``SeedSequence.spawn``; method ``m`` and seed
    ``i`` share the stream of seed ``i`` so that methods are compared on equal footing.
    """
    n_refs, n_seeds, n_iters = (check_int(k, v) for k, v in (("n_refs", n_refs), ("n_seeds", n_seeds),
                                                             ("n_iters", n_iters)))
    max_steps, n_eval, n_envs = (check_int(k, v) for k, v in (("max_steps", max_steps), ("n_eval", n_eval),
                                                              ("n_envs", n_envs)))
    methods = _check_methods(methods)
    progress = check_bool("progress", progress)
    if make_env is not None and not callable(make_env):
        raise ArgumentTypeError(f"make_env must be a callable n -> BatchEnv; got {make_env!r}")
    make_env = make_env or PointRoutesBatch
    ppo_kw = _check_settings("ppo_kw", ppo_kw or {})
    seeds = spawn_seeds(rng, n_refs + n_seeds + 1)
    bar = None
    if progress:
        from tqdm.auto import tqdm
        bar = tqdm(total=(n_refs + n_seeds * len(methods)) * n_iters, desc="PPO iterations")
    refs = [train_ppo(n_iters, max_steps=max_steps, batch_env=make_env(n_envs), rng=s, progress=bar,
                      **ppo_kw).policy
            for s in seeds[:n_refs]]
    eval_rng = np.random.default_rng(seeds[-1])
    perf = np.zeros((len(methods), n_seeds))
    uniq = np.zeros((len(methods), n_seeds))
    policies = {}
    for m, (label, method, kw) in enumerate(methods):
        for i, s in enumerate(seeds[n_refs:n_refs + n_seeds]):
            res = train_ppo(n_iters, method=method, references=refs, max_steps=max_steps,
                            batch_env=make_env(n_envs), rng=s, progress=bar, **ppo_kw, **kw)
            policies[label, i] = res.policy
            perf[m, i], uniq[m, i] = evaluate(res.policy, refs, make_env(n_eval), max_steps, eval_rng)
    if bar is not None:
        bar.close()
    if not uniq[0].mean() > 0:
        raise ValueError(f"relative uniqueness divides by the mean uniqueness of {methods[0][0]}, which "
                         "is 0; put a baseline that differs from the references first in methods")
    return {"labels": [lab for lab, _, _ in methods], "performance": perf, "uniqueness": uniq,
            "relative_uniqueness": uniq / uniq[0].mean(), "references": refs, "policies": policies}


def _check_settings(name: str, kw) -> dict:
    """A dict of :class:`~course_lib.ppo.PPOConfig` fields (settings for :func:`train_ppo`)."""
    if not isinstance(kw, dict):
        raise ArgumentTypeError(f"{name} must be a dict of PPOConfig fields; got {kw!r}")
    fields = {f.name for f in dataclasses.fields(PPOConfig)}
    unknown = sorted(set(kw) - fields)
    if unknown:
        raise ValueError(f"{name} must hold PPOConfig fields {sorted(fields)}; got unknown key(s) {unknown}")
    return dict(kw)


def _check_methods(methods) -> tuple:
    """``methods`` as a non-empty tuple of ``(label, method, settings)``."""
    try:
        methods = tuple(tuple(m) for m in methods)
    except TypeError:
        raise ArgumentTypeError(f"methods must be a sequence of (label, method, settings); "
                                f"got {methods!r}") from None
    if not methods:
        raise ValueError("methods must hold at least one (label, method, settings) triple; got none")
    for i, m in enumerate(methods):
        if len(m) != 3 or not isinstance(m[0], str):
            raise ValueError(f"methods[{i}] must be a (label, method, settings) triple; got {m!r}")
        check_choice(f"methods[{i}] method", m[1], METHODS)
        _check_settings(f"methods[{i}] settings", m[2])
    return methods


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--env", default="PointRoutes",
                        help="PointRoutes, or a Gymnasium id such as Hopper-v5")
    parser.add_argument("--iters", type=int, default=80)
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--refs", type=int, default=1)
    parser.add_argument("--steps", type=int, default=30, help="episode length")
    parser.add_argument("--seed", type=int, default=20261212)
    args = parser.parse_args(argv)
    if args.env == "PointRoutes":
        make_env = PointRoutesBatch
    else:
        try:
            make_env = lambda n: GymVectorBatch(args.env, min(n, 8))          # noqa: E731
            make_env(1)
        except Exception as exc:                                             # missing mujoco, unknown id, ...
            print(f"cannot make {args.env!r}: {exc}\n(for MuJoCo tasks: pip install 'gymnasium[mujoco]')",
                  file=sys.stderr)
            return 2
    out = uniqueness_experiment(n_refs=args.refs, n_seeds=args.seeds, n_iters=args.iters,
                                max_steps=args.steps, make_env=make_env, rng=args.seed, progress=True)
    path = f"social_{args.env}.npz"
    np.savez_compressed(path, labels=out["labels"], performance=out["performance"],
                        uniqueness=out["uniqueness"])
    for lab, p, u in zip(out["labels"], out["performance"], out["relative_uniqueness"]):
        print(f"{lab:>4}: return {p.mean():8.2f}   relative uniqueness {u.mean():.2f}")
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
