"""Small checks shared by the continuous environments."""
from __future__ import annotations

import numpy as np


def check_step(env, action, dim: int = 2) -> np.ndarray:
    """The action as a float array of shape ``(dim,)``; errors if ``reset`` was not called or the action is bad."""
    if env._x is None:
        raise RuntimeError("call reset() before step()")
    u = np.asarray(action, dtype=np.float64)
    if u.shape != (dim,) or not np.all(np.isfinite(u)):
        raise ValueError(f"action must be a finite array of shape ({dim},); got {action!r}")
    return u
