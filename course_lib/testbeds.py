"""The problems of the exact-gradient laboratory: a delayed-reward chain, fully and partially observed.

``chain_mdp`` has states 0..n-1.  Action 0 (*advance*) moves one state on with
probability ``p`` (else stays); from the last state it returns to 0 paying ``big``.
Action 1 (*rest*) returns to state 0 at once, paying ``small``.  Resting is the
myopic choice; advancing is optimal (average reward ``big / (n/p)`` against ``small``).
State 0 is visited under every policy, so it serves as the recurrent state :math:`i^*`
of REINFORCE's episodes and Marbach's trace reset.
"""
from __future__ import annotations

import numpy as np

from ._checks import check_array, check_int, check_real
from .mdp import FiniteMDP
from .policies import SoftmaxPolicy

__all__ = ["chain_mdp", "corridor_mdp", "lab_problems", "ADVANCE", "REST"]

ADVANCE, REST = 0, 1


def chain_mdp(n: int = 4, *, p: float = 0.9, big: float = 2.0, small: float = 0.1, gamma: float = 0.9,
              rest_reward=None) -> FiniteMDP:
    """The delayed-reward chain (see the module docstring); ``R`` is the expected reward (S, A).

    Parameters
    ----------
    n : int, >= 2
        Number of states.
    p : float, 0 < p <= 1
        Probability that *advance* moves on.
    big, small : float
        Reward for completing the chain; reward for resting.
    gamma : float, 0 <= gamma < 1
    rest_reward : array_like, shape (n,), optional
        Reward for resting in each state; default ``small`` everywhere.  Chapter 4's
        aliasing exercise raises it in one state to make resting there optimal.
    """
    n = check_int("n", n, low=2)
    p = check_real("p", p, low=0, high=1, low_open=True)
    big, small = check_real("big", big), check_real("small", small)
    rest = np.full(n, small) if rest_reward is None else check_array("rest_reward", rest_reward, (n,))
    P, R = np.zeros((n, 2, n)), np.zeros((n, 2))
    for s in range(n):
        P[s, ADVANCE, (s + 1) % n] += p
        P[s, ADVANCE, s] += 1 - p
        P[s, REST, 0] += 1.0
        R[s, REST] = rest[s]
    R[n - 1, ADVANCE] = big * p
    return FiniteMDP(P, R, gamma, state_names=[f"s{s}" for s in range(n)], action_names=["advance", "rest"])


def lab_problems():
    """``(mdp, tabular policy, aliased policy)``: the chain seen fully, and with states 1 and 2 aliased."""
    mdp = chain_mdp()
    full = SoftmaxPolicy(np.eye(4), 2)
    aliased = SoftmaxPolicy(np.eye(3), 2, obs_of=np.array([0, 1, 1, 2]))
    return mdp, full, aliased


def corridor_mdp(n: int = 5, *, step_cost: float = 0.0, goal_reward: float = 1.0, gamma: float = 0.9) -> FiniteMDP:
    """A deterministic episodic corridor: cells 0..n-2, actions left/right, and an absorbing goal n-1.

    Moving right from cell n-2 reaches the goal and pays ``goal_reward``; every other move
    pays ``-step_cost``; left from cell 0 stays put.  The goal absorbs with reward 0, so the
    discounted value of the MDP is the episodic return.  Used by VAPS, whose trace needs
    episodes.

    Parameters
    ----------
    n : int, >= 2
    step_cost, goal_reward : float
    gamma : float, 0 <= gamma < 1
    """
    n = check_int("n", n, low=2)
    step_cost, goal_reward = check_real("step_cost", step_cost), check_real("goal_reward", goal_reward)
    P, R = np.zeros((n, 2, n)), np.full((n, 2), -step_cost)
    for s in range(n - 1):
        P[s, 0, max(s - 1, 0)] = 1.0
        P[s, 1, s + 1] = 1.0
    R[n - 2, 1] = goal_reward
    P[n - 1, :, n - 1] = 1.0
    R[n - 1] = 0.0
    return FiniteMDP(P, R, gamma, state_names=[f"c{s}" for s in range(n - 1)] + ["goal"],
                     action_names=["left", "right"])
