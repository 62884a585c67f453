"""Table 3.1 of the thesis, regenerated from the course's implementations and the evidence for each cell.

Each row names the function that implements the method and, for every column, the
thesis's entry, the book's entry and where the book's evidence is (a chapter section
label).  :func:`table_markdown` renders it; cells where the book disagrees are marked.
"""
from __future__ import annotations

__all__ = ["COLUMNS", "ROWS", "table_markdown", "disagreements"]

COLUMNS = ("Performance analysis", "Biased est.", "Use of a model", "Hybrid or pure", "On-line")

# method: (implementation, {column: (thesis, book, evidence label)})
ROWS = {
    "REINFORCE": ("course_lib.pg.reinforce", {
        "Performance analysis": ("∇η(θ) + baseline", "∇η(θ) + baseline", "ch03-reinforce"),
        "Biased est.": ("No", "No", "ch04-unbiased"),
        "Use of a model": ("Model-free", "Model-free", "ch03-reinforce"),
        "Hybrid or pure": ("Pure", "Pure", "ch03-reinforce"),
        "On-line": ("Yes", "Yes", "ch04-learning")}),
    "Kimura's": ("course_lib.pg.kimura", {
        "Performance analysis": ("∇_β η(θ) + baseline", "∇_β η(θ) + baseline", "ch03-kimura"),
        "Biased est.": ("Yes", "Yes", "ch04-kimura"),
        "Use of a model": ("Model-free", "Model-free", "ch03-kimura"),
        "Hybrid or pure": ("Pure", "Pure", "ch03-kimura"),
        "On-line": ("Yes", "Yes", "ch04-learning")}),
    "B&B": ("course_lib.pg.gpomdp", {
        "Performance analysis": ("∇_β η(θ)", "∇_β η(θ)", "ch04-gpomdp"),
        "Biased est.": ("Yes", "Yes", "ch04-gpomdp"),
        "Use of a model": ("Model-free", "Model-free", "ch03-gpomdp"),
        "Hybrid or pure": ("Pure", "Pure", "ch03-gpomdp"),
        "On-line": ("Yes", "Yes", "ch04-learning")}),
    "Marbach's": ("course_lib.pg.marbach", {
        "Performance analysis": ("Differential rewards", "Differential rewards", "ch03-marbach"),
        "Biased est.": ("Yes", "No at fixed θ (cycle estimate unbiased for E[T]∇η); yes on-line", "ch04-unbiased"),
        "Use of a model": ("Model-free", "Model-based: L of (3.15) needs P, as the thesis's own text says", "ch03-marbach"),
        "Hybrid or pure": ("Pure", "Pure", "ch03-marbach"),
        "On-line": ("Yes", "Yes", "ch04-learning")}),
    "Jaakkola's": ("course_lib.hybrid.jaakkola", {
        "Performance analysis": ("Q^π(s, a)", "Q^π(s, a)", "ch05-jaakkola"),
        "Biased est.": ("Yes", "Yes", "ch05-jaakkola"),
        "Use of a model": ("Model-free", "Model-free", "ch05-jaakkola"),
        "Hybrid or pure": ("Hybrid", "Hybrid", "ch05-jaakkola"),
        "On-line": ("Yes", "Yes", "ch05-jaakkola")}),
    "VAPS": ("course_lib.hybrid.vaps", {
        "Performance analysis": ("Combination", "Combination", "ch05-vaps"),
        "Biased est.": ("Yes", "β = 1, b = 0: no; b ≠ 0 adds −b·E[T] to the objective", "ch05-vaps"),
        "Use of a model": ("Model-free", "Model-free", "ch05-vaps"),
        "Hybrid or pure": ("Hybrid", "Hybrid", "ch05-vaps"),
        "On-line": ("Yes", "Yes", "ch05-vaps")}),
    "Sutton's": ("course_lib.hybrid.compatible", {
        "Performance analysis": ("General funct. approx.", "General funct. approx.", "ch05-compatible"),
        "Biased est.": ("Yes", "No with the least-squares compatible fit (exact gradient); a non-compatible f is biased", "ch05-compatible"),
        "Use of a model": ("Model-free", "Model-free", "ch05-compatible"),
        "Hybrid or pure": ("Hybrid", "Hybrid", "ch05-compatible"),
        "On-line": ("Yes", "Yes", "ch05-compatible")}),
    "Kimura's A/C": ("course_lib.hybrid.actor_critic.kimura_actor_critic", {
        "Performance analysis": ("V^π(s)", "V^π(s)", "ch05-kimura-ac"),
        "Biased est.": ("Yes", "Yes", "ch05-kimura-ac"),
        "Use of a model": ("Model-free", "Model-free", "ch05-kimura-ac"),
        "Hybrid or pure": ("Hybrid", "Hybrid", "ch05-kimura-ac"),
        "On-line": ("Yes", "Yes", "ch05-kimura-ac")}),
    "Konda's": ("course_lib.hybrid.actor_critic.konda_actor_critic", {
        "Performance analysis": ("Q^π(s, a)", "Q^π(s, a)", "ch05-konda"),
        "Biased est.": ("Yes", "Yes", "ch05-konda"),
        "Use of a model": ("Model-free", "Model-free", "ch05-konda"),
        "Hybrid or pure": ("Hybrid", "Hybrid", "ch05-konda"),
        "On-line": ("Yes", "Yes", "ch05-konda")}),
    "PEGASUS": ("course_lib.hybrid.pegasus", {
        "Performance analysis": ("V^π(s)", "V^π(s)", "ch06-pegasus"),
        "Biased est.": ("Yes", "Yes", "ch06-overfit"),
        "Use of a model": ("Model-based", "Model-based", "ch06-pegasus"),
        "Hybrid or pure": ("Hybrid", "Neither: no value function is learnt; V̂ is evaluated", "ch06-pegasus"),
        "On-line": ("No", "No", "ch06-pegasus")}),
}

_PAGE = {"ch03": "03_policy_search.html", "ch04": "04_exact_gradient_lab.html",
         "ch05": "05_hybrid_methods.html", "ch06": "06_pegasus_and_summary.html"}


def _link(label: str) -> str:
    return f"{_PAGE[label[:4]]}#{label}"


def disagreements():
    """(method, column, thesis, book) for every cell where the book's evidence differs from the thesis."""
    return [(m, c, t, b) for m, (_, cells) in ROWS.items() for c, (t, b, _) in cells.items() if t != b]


def table_markdown(show_thesis: bool = True) -> str:
    """Markdown for the regenerated table; a differing cell shows the book's entry, the thesis's struck through."""
    head = "| Method | " + " | ".join(COLUMNS) + " |\n|" + "---|" * (len(COLUMNS) + 1) + "\n"
    rows = []
    for method, (impl, cells) in ROWS.items():
        out = []
        for c in COLUMNS:
            thesis, book, label = cells[c]
            text = book if thesis == book or not show_thesis else f"**{book}** (thesis: ~~{thesis}~~)"
            out.append(f"[{text}]({_link(label)})")
        rows.append(f"| `{method}` | " + " | ".join(out) + " |")
    return head + "\n".join(rows)
