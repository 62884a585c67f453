"""The episode rules every environment in ``course_lib.envs`` enforces, with their messages.

A single environment (a :class:`gymnasium.Env`) must be ``reset()`` before its first
``step`` and again after its episode ends; stepping it otherwise raises ``RuntimeError``
with :data:`NOT_RESET` or :data:`ENDED` -- the same messages the batches use.
"""
from __future__ import annotations

import numpy as np

from .._checks import check_bool, check_int

__all__ = ["NOT_RESET", "ENDED", "check_step", "check_continuous_action"]

#: Raised when ``step`` is called before the first ``reset``.
NOT_RESET = "call reset() before step()"
#: Raised when ``step`` is called after ``terminated`` or ``truncated`` without a ``reset``.
ENDED = "the episode has ended (terminated or truncated); call reset() before step()"


def check_step(started: bool, ended: bool) -> None:
    """Raise ``RuntimeError`` if the episode has not started or has ended (both flags are ``bool``)."""
    if not check_bool("started", started):
        raise RuntimeError(NOT_RESET)
    if check_bool("ended", ended):
        raise RuntimeError(ENDED)


def check_continuous_action(action, dim: int = 2) -> np.ndarray:
    """The action as a finite float array of shape ``(dim,)``, or a ValueError naming it."""
    dim = check_int("dim", dim)
    try:
        u = np.asarray(action, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"action must be a finite array of shape ({dim},); got {action!r}") from None
    if u.shape != (dim,) or not np.all(np.isfinite(u)):
        raise ValueError(f"action must be a finite array of shape ({dim},); got {action!r}")
    return u
