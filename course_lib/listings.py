"""Show the line of ``course_lib`` that implements an equation, so a chapter can print it."""
from __future__ import annotations

import inspect
import re

__all__ = ["lines_citing"]


def lines_citing(func, equation: str) -> str:
    """The code lines of ``func`` whose comment cites ``equation`` (e.g. ``"(3.10)"``), joined by newlines.

    An algorithm-box marker at the start of the comment (``# step 2.2: (3.13)``, see
    ``book/CLAIMS.md`` §7) is left out of the shown line, which keeps the citation.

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
            comment = re.sub(r"^\s*step\s+\d+(?:\.\d+)*\s*:?", "", comment)
            hits.append(f"{code.strip()}   # {comment.strip()}")
    if not hits:
        raise LookupError(f"no code line of {func.__qualname__} cites {equation}")
    return "\n".join(hits)
