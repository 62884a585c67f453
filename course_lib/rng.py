"""Random-number plumbing shared by every stochastic function in ``course_lib``.

Two rules, taken from QuantEcon's ``random_state`` and NumPy's own advice:

* every stochastic function takes ``rng`` which may be ``None`` (fresh OS entropy),
  an ``int`` seed, or a :class:`numpy.random.Generator` (used as is);
* independent runs get independent streams from :meth:`numpy.random.SeedSequence.spawn`,
  never from seeds ``0, 1, 2, ...`` that a reader might reuse elsewhere.
"""
from __future__ import annotations

import numbers

import numpy as np

from ._checks import check_int

__all__ = ["as_generator", "spawn", "spawn_seeds"]


def as_generator(rng=None, *, name: str = "rng") -> np.random.Generator:
    """Normalise ``rng`` to a :class:`numpy.random.Generator`.

    Parameters
    ----------
    rng : None, int, numpy.random.SeedSequence or numpy.random.Generator
        ``None`` draws fresh entropy; an ``int`` (>= 0) or a ``SeedSequence`` seeds a
        new PCG64 generator; a ``Generator`` is returned unchanged (not copied), so
        the caller's stream advances.
    name : str
        The argument's name in error messages (``"seed"`` for an environment's ``reset``).

    Returns
    -------
    numpy.random.Generator

    Raises
    ------
    TypeError
        If ``rng`` is of any other type (a float, a legacy ``RandomState``, ...).
    ValueError
        If ``rng`` is a negative integer.
    """
    if rng is None or isinstance(rng, np.random.SeedSequence):
        return np.random.default_rng(rng)
    if isinstance(rng, np.random.Generator):
        return rng
    if isinstance(rng, numbers.Integral) and not isinstance(rng, bool):
        if rng < 0:
            label = "rng seed" if name == "rng" else name
            raise ValueError(f"{label} must be a non-negative integer, got {rng}")
        return np.random.default_rng(int(rng))
    raise TypeError(
        f"{name} must be None, a non-negative int, a numpy SeedSequence or a numpy Generator; "
        f"got {type(rng).__name__}"
    )


def spawn_seeds(rng, n: int) -> list[np.random.SeedSequence]:
    """``n`` independent :class:`~numpy.random.SeedSequence` children of ``rng``.

    ``rng`` may be ``None``, an ``int``, a ``SeedSequence`` or a ``Generator`` (whose
    own seed sequence is spawned from, advancing it).
    """
    n = check_int("n", n)
    if isinstance(rng, np.random.Generator):
        return rng.bit_generator.seed_seq.spawn(n)
    if isinstance(rng, np.random.SeedSequence):
        return rng.spawn(n)
    as_generator(rng)  # validates the type / sign with the same messages
    return np.random.SeedSequence(rng).spawn(n)


def spawn(rng, n: int) -> list[np.random.Generator]:
    """``n`` statistically independent generators derived from ``rng``.

    Examples
    --------
    >>> a, b = spawn(0, 2)
    >>> bool(a.random() != b.random())
    True
    >>> float(spawn(0, 2)[1].random()) == float(spawn(0, 2)[1].random())
    True
    """
    return [np.random.default_rng(s) for s in spawn_seeds(rng, n)]
