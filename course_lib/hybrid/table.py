"""Table 3.1 of the thesis, regenerated from the course's implementations and the evidence for each cell.

Each row names the function that implements the method and, for every column, a
:class:`Cell`: the thesis's entry, the book's entry, a status and where the evidence is
(a chapter section label).  The status is one of

* ``"demonstrated"`` — the linked section shows the entry (computed and asserted there);
* ``"disputed"`` — the linked section's evidence contradicts or qualifies the thesis's
  entry, and the book's entry says how;
* ``"not demonstrated"`` — the thesis's claim, which this book does not test (no link).

:func:`table_markdown` renders it; :func:`disagreements` and :func:`not_demonstrated` list
the cells of the last two kinds.
"""
from __future__ import annotations

from typing import NamedTuple

from .._checks import check_bool

__all__ = ["COLUMNS", "STATUSES", "Cell", "ROWS", "table_markdown", "disagreements", "not_demonstrated"]

COLUMNS = ("Performance analysis", "Biased est.", "Use of a model", "Hybrid or pure", "On-line")
STATUSES = ("demonstrated", "disputed", "not demonstrated")


class Cell(NamedTuple):
    """One cell of Table 3.1: the thesis's entry, the book's, the status and the evidence label (or None)."""
    thesis: str
    book: str
    status: str
    label: str | None


def _ok(entry, label):
    return Cell(entry, entry, "demonstrated", label)


def _claim(entry, note=""):
    return Cell(entry, entry + (f" ({note})" if note else ""), "not demonstrated", None)


ROWS = {
    "REINFORCE": ("course_lib.pg.reinforce", {
        "Performance analysis": _ok("∇η(θ) + baseline", "ch04-unbiased"),
        "Biased est.": _ok("No", "ch04-unbiased"),
        "Use of a model": _ok("Model-free", "ch03-reinforce"),
        "Hybrid or pure": _ok("Pure", "ch03-reinforce"),
        "On-line": Cell("Yes", "Per episode only: updated on-line at each return to i* it is unbiased; "
                               "updated at every step by (3.5) it follows ∇₀η, wrong-signed on the chain",
                        "disputed", "ch04-beta-limit")}),
    "Kimura's": ("course_lib.pg.kimura", {
        "Performance analysis": _ok("∇_β η(θ) + baseline", "ch04-kimura"),
        "Biased est.": _ok("Yes", "ch04-kimura"),
        "Use of a model": _ok("Model-free", "ch03-kimura"),
        "Hybrid or pure": _ok("Pure", "ch03-kimura"),
        "On-line": _ok("Yes", "ch04-learning")}),
    "B&B": ("course_lib.pg.gpomdp", {
        "Performance analysis": _ok("∇_β η(θ)", "ch04-gpomdp"),
        "Biased est.": _ok("Yes", "ch04-gpomdp"),
        "Use of a model": _ok("Model-free", "ch03-gpomdp"),
        "Hybrid or pure": _ok("Pure", "ch03-gpomdp"),
        "On-line": _ok("Yes", "ch04-learning")}),
    "Marbach's": ("course_lib.pg.marbach", {
        "Performance analysis": _ok("Differential rewards", "ch03-marbach"),
        "Biased est.": Cell("Yes", "No at fixed θ (cycle estimate unbiased for E[T]∇η); yes on-line",
                            "disputed", "ch04-unbiased"),
        "Use of a model": Cell("Model-free", "Model-based: L of (3.15) needs P, as the thesis's own text says",
                               "disputed", "ch03-marbach"),
        "Hybrid or pure": _ok("Pure", "ch03-marbach"),
        "On-line": _ok("Yes", "ch04-learning")}),
    "Jaakkola's": ("course_lib.hybrid.jaakkola", {
        "Performance analysis": _ok("Q^π(s, a)", "ch05-jaakkola"),
        "Biased est.": _ok("Yes", "ch05-jaakkola-bias"),
        "Use of a model": _ok("Model-free", "ch05-jaakkola"),
        "Hybrid or pure": _ok("Hybrid", "ch05-jaakkola"),
        "On-line": _ok("Yes", "ch05-jaakkola-online")}),
    "VAPS": ("course_lib.hybrid.vaps", {
        "Performance analysis": _ok("Combination", "ch05-vaps-mix"),
        "Biased est.": Cell("Yes", "β = 1, b = 0: no; b ≠ 0 adds −b·E[T] to the objective; β < 1 descends "
                                   "a Bellman-error/return mixture", "disputed", "ch05-vaps"),
        "Use of a model": _ok("Model-free", "ch05-vaps"),
        "Hybrid or pure": _ok("Hybrid", "ch05-vaps"),
        "On-line": _ok("Yes", "ch05-vaps")}),
    "Sutton's": ("course_lib.hybrid.compatible", {
        "Performance analysis": _ok("General funct. approx.", "ch05-compatible"),
        "Biased est.": Cell("Yes", "No with the least-squares compatible fit (exact gradient); "
                                   "a non-compatible f is biased", "disputed", "ch05-compatible"),
        "Use of a model": _ok("Model-free", "ch05-compatible"),
        "Hybrid or pure": _ok("Hybrid", "ch05-compatible"),
        "On-line": _claim("Yes", "the book's version is batch, 200 episodes per step")}),
    "Kimura's A/C": ("course_lib.hybrid.actor_critic.kimura_actor_critic", {
        "Performance analysis": _ok("V^π(s)", "ch05-kimura-ac"),
        "Biased est.": _ok("Yes", "ch05-ac-bias"),
        "Use of a model": _ok("Model-free", "ch05-kimura-ac"),
        "Hybrid or pure": _ok("Hybrid", "ch05-kimura-ac"),
        "On-line": _ok("Yes", "ch05-kimura-ac")}),
    "Konda's": ("course_lib.hybrid.actor_critic.konda_actor_critic", {
        "Performance analysis": _ok("Q^π(s, a)", "ch05-konda"),
        "Biased est.": Cell("Yes", "Yes with TD(λ < 1); no with TD(1) at its fixed point", "disputed",
                            "ch05-ac-bias"),
        "Use of a model": _ok("Model-free", "ch05-konda"),
        "Hybrid or pure": _ok("Hybrid", "ch05-konda"),
        "On-line": _ok("Yes", "ch05-konda")}),
    "PEGASUS": ("course_lib.hybrid.pegasus", {
        "Performance analysis": _ok("V^π(s)", "ch06-pegasus"),
        "Biased est.": _ok("Yes", "ch06-overfit"),
        "Use of a model": _ok("Model-based", "ch06-pegasus"),
        "Hybrid or pure": _claim("Hybrid", "the book's remark: no value function is learnt, V̂ is evaluated "
                                           "by simulation, so 'hybrid' fits loosely"),
        "On-line": _claim("No", "the book runs it off-line; that it cannot run on-line is not tested")}),
}

_PAGE = {"ch03": "03_policy_search.html", "ch04": "04_exact_gradient_lab.html",
         "ch05": "05_hybrid_methods.html", "ch06": "06_pegasus_and_summary.html"}


def _link(label: str) -> str:
    return f"{_PAGE[label[:4]]}#{label}"


def disagreements() -> list[tuple[str, str, str, str]]:
    """(method, column, thesis, book) for every ``"disputed"`` cell."""
    return [(m, c, x.thesis, x.book) for m, (_, cells) in ROWS.items() for c, x in cells.items()
            if x.status == "disputed"]


def not_demonstrated() -> list[tuple[str, str, str]]:
    """(method, column, thesis) for every cell that is the thesis's claim, not tested in the book."""
    return [(m, c, x.thesis) for m, (_, cells) in ROWS.items() for c, x in cells.items()
            if x.status == "not demonstrated"]


def _render(x: Cell, show_thesis: bool) -> str:
    if x.status not in STATUSES:
        raise ValueError(f"status must be one of {STATUSES}; got {x.status!r}")
    if x.status == "not demonstrated":
        return f"{x.book} — *thesis's claim, not demonstrated here*"
    text = f"**{x.book}** (thesis: ~~{x.thesis}~~)" if x.status == "disputed" and show_thesis else x.book
    return f"[{text}]({_link(x.label)})"


def table_markdown(show_thesis: bool = True) -> str:
    """Markdown for the regenerated table: linked entries, disputed ones bold with the thesis's struck through."""
    show_thesis = check_bool("show_thesis", show_thesis)
    head = "| Method | " + " | ".join(COLUMNS) + " |\n|" + "---|" * (len(COLUMNS) + 1) + "\n"
    rows = [f"| `{method}` | " + " | ".join(_render(cells[c], show_thesis) for c in COLUMNS) + " |"
            for method, (_, cells) in ROWS.items()]
    return head + "\n".join(rows)
