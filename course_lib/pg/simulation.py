r"""Sample paths under one fixed softmax policy: the start of every gradient estimator (chapters 3 and 4).

The estimators (:func:`~course_lib.pg.gpomdp.gpomdp_estimate`,
:func:`~course_lib.pg.kimura.kimura_estimate`, :func:`~course_lib.pg.reinforce.reinforce_estimate`)
hold :math:`\theta` fixed and step the one finite-MDP simulator,
:meth:`course_lib.mdp.FiniteMDP.simulator`, with actions drawn from the simulator's own
generator ``sim.rng`` -- the draw order of the module docstring of :mod:`course_lib.mdp`'s
``simulator``: start states, then per step the action uniforms and the transition uniforms.
"""
from __future__ import annotations

import numpy as np

from ..envs.batched import TabularBatchEnv
from .._checks import check_int
from ..rng import as_generator
from . import exact

__all__ = ["fixed_policy_simulator"]


def fixed_policy_simulator(mdp, policy, theta, n_runs: int, rng=None, mu0="stationary"):
    """A reset simulator of ``n_runs`` paths under one fixed ``theta`` (K, A), and ``theta`` per run.

    Parameters
    ----------
    mdp : FiniteMDP
    policy : SoftmaxPolicy
    theta : array_like, shape (K, A)
    n_runs : int
    rng : None, int or numpy.random.Generator
        Converted once; the simulator keeps it as ``sim.rng``, from which the caller draws
        the actions (``policy.sample(thetas, obs, sim.rng)``).
    mu0 : "stationary", None or array_like (S,)
        Start distribution: ``"stationary"`` starts every path from the stationary
        distribution of ``theta``'s policy; ``None`` is uniform.

    Returns
    -------
    sim : TabularBatchEnv
        Already reset: its states are ``sim.s`` (n_runs,).
    thetas : ndarray, shape (n_runs, K, A)
        ``theta`` broadcast over the runs (read-only).
    """
    exact.check_model(mdp, policy)
    n_runs = check_int("n_runs", n_runs)
    theta = policy.check_theta(theta)
    if theta.ndim != 2:
        raise ValueError(f"theta must have shape (K, A) = {policy.shape}; got shape {theta.shape}")
    if isinstance(mu0, str):
        if mu0 != "stationary":
            raise ValueError(f"mu0 must be 'stationary', None or a distribution over states; got {mu0!r}")
        mu0 = mdp.stationary_distribution(policy.state_matrix(theta))
    sim = mdp.simulator(n_runs, mu0, rng=as_generator(rng))
    sim.reset()
    return sim, np.broadcast_to(theta, (sim.num_envs, *policy.shape))
