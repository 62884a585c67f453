"""Figures shared by several chapters.  Each function draws on a given ``ax`` and returns it."""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch

from .envs.gridworld import MOVES
from ._checks import check_array, check_real
from .stats import ci95

__all__ = ["band", "plot_grid_values", "draw_loop_diagram", "draw_method_diagram"]


def band(ax, x, runs, *, label=None, color=None, alpha: float = 0.25, axis: int = 0, **line_kw):
    """Draw the mean over runs and its 95 % band (:func:`course_lib.stats.ci95`) on ``ax``.

    Parameters
    ----------
    ax : matplotlib Axes
    x : array_like, shape (T,)
    runs : array_like, shape (n_runs, T) (runs along ``axis``)
    label, color : passed to the mean's line; the band takes the line's colour.
    alpha : float
        Opacity of the band.

    Returns
    -------
    line : the mean's ``Line2D``
    """
    if not hasattr(ax, "fill_between"):
        raise TypeError(f"ax must be a matplotlib Axes; got {type(ax).__name__}")
    alpha = check_real("alpha", alpha, low=0, high=1)
    x, runs = check_array("x", x, shape=(None,)), check_array("runs", runs)
    m, lo, hi = ci95(runs, axis=axis)
    if np.shape(m) != x.shape:
        raise ValueError(f"x and runs must agree: len(x) = {x.shape[0]} points, runs has {np.shape(m)} per run")
    (line,) = ax.plot(x, m, label=label, color=color, **line_kw)
    ax.fill_between(x, lo, hi, color=line.get_color(), alpha=alpha, linewidth=0)
    return line


def plot_grid_values(env, v, policy=None, *, ax=None, title=None, cmap="viridis", vmin=None, vmax=None,
                     colorbar=True):
    """Heat map of state values on a :class:`~course_lib.envs.GridWorld`, with greedy arrows.

    Parameters
    ----------
    env : GridWorld
    v : array_like, shape (S,)
        One value per free cell.
    policy : array_like, shape (S, A), optional
        Arrows point along each state's most probable action (goal cells get none).
    """
    v = np.asarray(v, dtype=float)
    if v.shape != (env.n_cells,):
        raise ValueError(f"v must have one value per free cell, shape ({env.n_cells},); got {v.shape}")
    ax = ax or plt.gca()
    img = np.full(env.chars.shape, np.nan)
    for i, rc in enumerate(env.cells):
        img[rc] = v[i]
    im = ax.imshow(np.ma.masked_invalid(img), cmap=cmap, vmin=vmin, vmax=vmax)
    walls = np.where(env.chars == "#", 1.0, np.nan)
    ax.imshow(walls, cmap="Greys", vmin=0, vmax=1.5)
    if policy is not None:
        best = np.asarray(policy).argmax(axis=1)
        for i, (r, c) in enumerate(env.cells):
            if i in env.goals:
                ax.text(c, r, "G", ha="center", va="center", color="white", fontweight="bold")
                continue
            dr, dc = MOVES[best[i]]
            ax.arrow(c - 0.25 * dc, r - 0.25 * dr, 0.4 * dc, 0.4 * dr, head_width=0.18, length_includes_head=True,
                     color="white")
    ax.set_xticks([])
    ax.set_yticks([])
    if title:
        ax.set_title(title)
    if colorbar:
        ax.figure.colorbar(im, ax=ax, fraction=0.035, pad=0.02, label="value")
    return ax


def _box(ax, xy, text, color):
    x, y = xy
    ax.add_patch(FancyBboxPatch((x - 0.9, y - 0.32), 1.8, 0.64, boxstyle="round,pad=0.05", fc=color, ec="black"))
    ax.text(x, y, text, ha="center", va="center", fontsize=10)


def _arrow(ax, a, b, text="", rad=0.0, offset=(0, 0.15)):
    ax.add_patch(FancyArrowPatch(a, b, arrowstyle="-|>", mutation_scale=14, connectionstyle=f"arc3,rad={rad}"))
    if text:
        ax.text((a[0] + b[0]) / 2 + offset[0], (a[1] + b[1]) / 2 + offset[1], text, ha="center", fontsize=9)


def draw_loop_diagram(ax=None):
    """The learner–environment loop of the thesis's Figure 2.1."""
    ax = ax or plt.gca()
    _box(ax, (0, 1.2), "Learner\n(policy $\\pi$)", "#cfe2f3")
    _box(ax, (0, -1.2), "Environment\n($P^a_{ss'}$, $R^a_{ss'}$)", "#d9ead3")
    _arrow(ax, (1.0, 1.1), (1.0, -1.1), "action $a_t$", rad=-0.5, offset=(1.0, 0))
    _arrow(ax, (-1.0, -1.1), (-1.0, 1.1), "state $s_{t+1}$\nreward $r_{t+1}$", rad=-0.5, offset=(-1.2, 0))
    ax.set_xlim(-3, 3)
    ax.set_ylim(-2, 2)
    ax.axis("off")
    return ax


def draw_method_diagram(kind: str, ax=None):
    """What a method updates: ``"value"`` (thesis Fig. 2.3) or ``"policy"`` (Fig. 2.4)."""
    if kind not in ("value", "policy"):
        raise ValueError(f"kind must be 'value' or 'policy'; got {kind!r}")
    ax = ax or plt.gca()
    if kind == "value":
        _box(ax, (-2.2, 0), "experience\n$(s, a, r, s')$", "#eeeeee")
        _box(ax, (0, 0), "update value\n$Q(s,a)$", "#cfe2f3")
        _box(ax, (2.2, 0), "extract policy\n$\\arg\\max_a Q(s,a)$", "#fce5cd")
        _arrow(ax, (-1.3, 0), (-0.9, 0))
        _arrow(ax, (0.9, 0), (1.3, 0))
        _arrow(ax, (2.2, 0.4), (-2.2, 0.4), "act greedily (with exploration)", rad=0.45, offset=(0, 0.7))
        ax.set_title("value-function method: learns $Q$, the policy is derived")
    else:
        _box(ax, (-2.2, 0), "experience\n$(s, a, r)$", "#eeeeee")
        _box(ax, (0, 0), "estimate\n$\\nabla_\\theta \\rho$", "#cfe2f3")
        _box(ax, (2.2, 0), "update policy\n$\\theta \\leftarrow \\theta + \\alpha\\nabla\\rho$", "#fce5cd")
        _arrow(ax, (-1.3, 0), (-0.9, 0))
        _arrow(ax, (0.9, 0), (1.3, 0))
        _arrow(ax, (2.2, 0.4), (-2.2, 0.4), "act with $\\pi_\\theta$ (stochastic)", rad=0.45, offset=(0, 0.7))
        ax.set_title("direct policy search: learns $\\theta$, no value needed")
    ax.set_xlim(-3.4, 3.4)
    ax.set_ylim(-0.8, 1.9)
    ax.axis("off")
    return ax
