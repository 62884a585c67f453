"""The hyper-parameters of :func:`course_lib.ppo.train_ppo`: one dataclass, one documented field each.

Modelled on CleanRL's ``Args``: every setting of a run is visible in one place, with its
default and its meaning.  :meth:`PPOConfig.__post_init__` validates them all, so a bad
setting fails before any training starts.
"""
from __future__ import annotations

from dataclasses import dataclass

from .._checks import check_choice, check_int, check_real
from .policy import LOG_STD_RANGE

__all__ = ["PPOConfig", "METHODS"]

#: The learners :func:`~course_lib.ppo.train_ppo` implements (see :mod:`course_lib.ppo`).
METHODS = ("ppo", "wsr", "tnb", "ipd")


@dataclass(frozen=True)
class PPOConfig:
    """Settings of one PPO run (chapter 12); the field docstrings give each one's meaning.

    >>> PPOConfig(n_iters=40).lr
    0.003
    >>> PPOConfig(gamma=1.5)
    Traceback (most recent call last):
    ...
    ValueError: gamma must satisfy 0 <= gamma <= 1; got 1.5
    """

    n_iters: int = 80
    """number of iterations; each collects ``n_envs`` episodes and updates on them"""
    method: str = "ppo"
    """``"ppo"``, ``"wsr"``, ``"tnb"`` or ``"ipd"`` (the module docstring of :mod:`course_lib.ppo`)"""
    alpha: float = 0.5
    """WSR's weight of the task reward, in (0, 1]: reward ``alpha * r_task + (1 - alpha) * r_int``"""
    r0: float = 0.3
    """IPD's threshold in (0, 1]: an episode is terminated where ``r_int < r0``"""
    n_envs: int = 32
    """episodes per iteration (copies of the default ``PointRoutesBatch``)"""
    max_steps: int = 30
    """steps per episode (the rollout's length)"""
    n_hidden: int = 32
    """hidden units of the policy's and the critics' tanh layer"""
    lr: float = 3e-3
    """Adam's step size for the policy and the critics"""
    epochs: int = 8
    """passes over each iteration's samples"""
    minibatch: int = 240
    """samples per gradient step"""
    gamma: float = 0.99
    """discount factor of the returns, in [0, 1]"""
    lam: float = 0.95
    """GAE's lambda, in [0, 1]"""
    clip: float = 0.2
    """the surrogate's clip range epsilon, in (0, 1): ratios outside [1 - clip, 1 + clip] are clipped"""
    metric_std: float = 0.3
    """common standard deviation under which the intrinsic reward compares mean actions (> 0)"""
    log_std: float = 0.0
    """initial log standard deviation of the Gaussian policy, in [-20, 20] (``policy.LOG_STD_RANGE``)"""
    min_log_std: float = -1.0
    """floor of the learned log standard deviation, in [-20, 20]"""

    def __post_init__(self):
        check_int("n_iters", self.n_iters)
        check_choice("method", self.method, METHODS)
        check_real("alpha", self.alpha, low=0, high=1, low_open=True)
        check_real("r0", self.r0, low=0, high=1, low_open=True)
        for name in ("n_envs", "max_steps", "n_hidden", "epochs", "minibatch"):
            check_int(name, getattr(self, name))
        check_real("lr", self.lr, low=0, low_open=True)
        check_real("gamma", self.gamma, low=0, high=1)
        check_real("lam", self.lam, low=0, high=1)
        check_real("clip", self.clip, low=0, high=1, low_open=True, high_open=True)
        check_real("metric_std", self.metric_std, low=0, low_open=True)
        check_real("log_std", self.log_std, low=LOG_STD_RANGE[0], high=LOG_STD_RANGE[1])
        check_real("min_log_std", self.min_log_std, low=LOG_STD_RANGE[0], high=LOG_STD_RANGE[1])
