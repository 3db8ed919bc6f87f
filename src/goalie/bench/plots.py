"""Pictures: the field seen from above with shot tracks."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.axes import Axes
from matplotlib.patches import Circle as CirclePatch

from goalie.geometry.field import FieldGeometry

Track = list[tuple[float, float, float]]

# Every referee outcome has a colour; "scored"/"missed" are our own kick at the far goal.
OUTCOME_COLOURS = {
    "goal": "#d62728",
    "save": "#2ca02c",
    "miss": "#7f7f7f",
    "timeout": "#ff7f0e",
    "scored": "#9467bd",
    "missed": "#8c564b",
}
_ALWAYS_IN_LEGEND = ("goal", "save", "miss", "timeout")


def draw_field(ax: Axes, field: FieldGeometry, own_half_only: bool = True) -> None:
    """Carpet, lines, centre circle and goals, field frame, metres."""
    cx, cy = field.carpet_half_extents
    ax.set_facecolor("#2e8b3a")
    for s in field.segments:
        ax.plot([s.start.x, s.end.x], [s.start.y, s.end.y], color="white", lw=1.2, zorder=1)
    c = field.centre_circle
    ax.add_patch(
        CirclePatch((c.centre.x, c.centre.y), c.radius_m, fill=False, color="white", lw=1.2)
    )
    for p in field.goal_posts:
        ax.add_patch(CirclePatch((p.base.x, p.base.y), p.radius_m, color="white", zorder=3))
    for sgn in (-1, 1):
        gx = sgn * field.half_length
        bx = sgn * (field.half_length + field.dims.goal_depth_m)
        y = field.goal_post_y
        ax.plot([gx, bx, bx, gx], [y, y, -y, -y], color="#dddddd", lw=1.0, ls="--", zorder=1)
    ax.set_xlim(-cx, 0.5 if own_half_only else cx)
    ax.set_ylim(-cy, cy)
    ax.set_aspect("equal")
    ax.set_xlabel("field x [m]")
    ax.set_ylabel("field y [m]")


def plot_trajectories(
    field: FieldGeometry, episodes: Sequence[tuple[str, Track, Track]], path: Path, title: str = ""
) -> None:
    """Top-down tracks of every shot coloured by outcome, with the keeper's path.

    `episodes`: (outcome, ball track, keeper track), tracks as (t, x, y) in the field frame."""
    fig, ax = plt.subplots(figsize=(8, 8))
    draw_field(ax, field)
    for outcome, ball, keeper in episodes:
        col = OUTCOME_COLOURS[outcome]
        xs = [x for _, x, _ in ball]
        ys = [y for _, _, y in ball]
        ax.plot(xs, ys, color=col, lw=1.4, alpha=0.9, zorder=4)
        ax.plot(xs[:1], ys[:1], "o", color=col, ms=4, zorder=5)
        kx = [x for _, x, _ in keeper]
        ky = [y for _, _, y in keeper]
        ax.plot(kx, ky, color="#1f3fbf", lw=0.8, alpha=0.5, zorder=4)
    for name, col in OUTCOME_COLOURS.items():
        n = sum(e[0] == name for e in episodes)
        if n == 0 and name not in _ALWAYS_IN_LEGEND:
            continue
        ax.plot([], [], color=col, lw=2, label=f"{name} ({n})")
    ax.plot([], [], color="#1f3fbf", lw=1, label="keeper path")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(title or f"{len(episodes)} shots, top-down (own goal on the left)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
