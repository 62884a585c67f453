"""Show the line of ``course_lib`` that implements an equation, so a chapter can print it."""
from __future__ import annotations

import inspect

__all__ = ["lines_citing"]


def lines_citing(func, equation: str) -> str:
    """The code lines of ``func`` whose comment cites ``equation`` (e.g. ``"(3.10)"``), joined by newlines.

    Raises
    ------
    LookupError
        If no code line of ``func`` cites ``equation``, so a chapter cannot silently show nothing.

    Examples
    --------
    >>> from course_lib.pg.gpomdp import olpomdp
    >>> print(lines_citing(olpomdp, "(3.11)"))
    theta = theta + alpha * r[:, None, None] * z   # (3.11)
    """
    hits = []
    for line in inspect.getsource(func).splitlines():
        code, sep, comment = line.partition("#")
        if sep and equation in comment and code.strip():
            hits.append(f"{code.strip()}   # {comment.strip()}")
    if not hits:
        raise LookupError(f"no code line of {func.__qualname__} cites {equation}")
    return "\n".join(hits)
