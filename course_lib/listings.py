"""Show the line of ``course_lib`` that implements an equation, so a chapter can print it."""
from __future__ import annotations

import inspect
import re

from ._checks import ArgumentTypeError

__all__ = ["lines_citing"]


def lines_citing(func, equation: str) -> str:
    """The code lines of ``func`` whose comment cites ``equation`` (e.g. ``"(3.10)"``), joined by newlines.

    An algorithm-box marker at the start of the comment (``# step 2.2: (3.13)``, see
    ``book/CLAIMS.md`` §7) is left out of the shown line, which keeps the citation.

    Parameters
    ----------
    func : function, method, class or module
    equation : str
        The citation to look for, as written in the comments: ``"(3.10)"``.

    Raises
    ------
    TypeError
        If ``func`` has no source to read or ``equation`` is not a string.
    LookupError
        If no code line of ``func`` cites ``equation``, so a chapter cannot silently show nothing.

    Examples
    --------
    >>> from course_lib.pg.gpomdp import olpomdp
    >>> print(lines_citing(olpomdp, "(3.11)"))
    theta = theta + alpha * r[:, None, None] * z   # (3.11)
    """
    if not (inspect.isfunction(func) or inspect.ismethod(func) or inspect.isclass(func)
            or inspect.ismodule(func)):
        raise ArgumentTypeError(f"func must be a function, method, class or module; got {type(func).__name__}")
    if not isinstance(equation, str):
        raise ArgumentTypeError(f"equation must be a string such as '(3.10)'; got {type(equation).__name__}")
    hits = []
    for line in inspect.getsource(func).splitlines():
        code, sep, comment = line.partition("#")
        if sep and equation in comment and code.strip():
            comment = re.sub(r"^\s*step\s+\d+(?:\.\d+)*\s*:?", "", comment)
            hits.append(f"{code.strip()}   # {comment.strip()}")
    if not hits:
        raise LookupError(f"no code line of {getattr(func, '__qualname__', func.__name__)} cites {equation}")
    return "\n".join(hits)
