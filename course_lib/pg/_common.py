"""Old names of the policy-gradient plumbing, kept for callers not yet moved (to be removed).

``LearningResult``, ``Recorder``, ``eval_eta`` now live in :mod:`course_lib.pg.results`;
``initial_theta`` is :meth:`course_lib.policies.SoftmaxPolicy.batch_theta`;
``fixed_policy_simulator`` is :func:`course_lib.pg.simulation.fixed_policy_simulator` (which
returns the simulator itself); ``Simulator`` is :meth:`course_lib.mdp.FiniteMDP.simulator`
stepped with a policy.  Still used by :mod:`course_lib.hybrid` and chapter 5.
"""
from __future__ import annotations

import numpy as np

from ..rng import as_generator
from . import exact, simulation
from .results import LearningResult, Recorder, eval_eta

__all__ = ["LearningResult", "Recorder", "Simulator", "eval_eta", "fixed_policy_simulator", "initial_theta"]


class Simulator:
    """``mdp.simulator(n_runs, mu0)`` stepped by ``policy`` on one generator (old interface: act, step, s)."""

    def __init__(self, mdp, policy, n_runs: int, rng=None, mu0=None, *, env=None):
        exact.check_model(mdp, policy)
        self.mdp, self.policy = mdp, policy
        if env is None:
            env = mdp.simulator(n_runs, mu0, rng=as_generator(rng))
            env.reset()
        self.env, self.rng, self.n_runs = env, env.rng, env.num_envs
        self.runs = np.arange(self.n_runs)

    @property
    def s(self) -> np.ndarray:
        """Current hidden states, shape (R,)."""
        return self.env.s

    def act(self, theta):
        """Observe, sample an action for each run; returns ``obs`` (R,), ``a`` (R,)."""
        obs = self.policy.obs_of[self.env.s]
        return obs, self.policy.sample(theta, obs, self.rng)

    def step(self, a):
        """Apply the actions: returns the rewards :math:`r_{t+1} = r(s_t, a_t)` (R,) and moves ``s``."""
        return self.env.step(a)[1]


def fixed_policy_simulator(mdp, policy, theta, n_runs: int, rng=None, mu0="stationary"):
    """Old interface of :func:`course_lib.pg.simulation.fixed_policy_simulator`: a :class:`Simulator`, thetas."""
    env, thetas = simulation.fixed_policy_simulator(mdp, policy, theta, n_runs, rng, mu0)
    return Simulator(mdp, policy, n_runs, env=env), thetas


def initial_theta(policy, theta0, n_runs):
    """Old name of :meth:`course_lib.policies.SoftmaxPolicy.batch_theta`."""
    return policy.batch_theta(theta0, n_runs)
