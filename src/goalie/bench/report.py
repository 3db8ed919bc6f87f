"""The save-rate report: Markdown, PNG plots and one self-contained HTML page with an animated
top-down replay of chosen episodes."""

from __future__ import annotations

import base64
import html
import itertools
import json
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from goalie.bench.plots import OUTCOME_COLOURS, draw_field
from goalie.bench.runner import EpisodeRecord
from goalie.geometry.field import FieldGeometry
from goalie.sim.shots import ShotSpec


def crossing_of(rec: EpisodeRecord, goal_line_x: float) -> tuple[float, float]:
    """(y, seconds after the kick) where a no-keeper track crosses the goal line; NaNs if not."""
    kick = rec.summary.kick_time_s
    tr = rec.ball_track
    for (t0, x0, y0), (t1, x1, y1) in itertools.pairwise(tr):
        if x0 >= goal_line_x > x1:
            f = (x0 - goal_line_x) / (x0 - x1)
            return y0 + f * (y1 - y0), t0 + f * (t1 - t0) - kick
    return math.nan, math.nan


def _opt(v: Any, d: int = 3) -> str:
    return "–" if v is None else f"{v:.{d}f}"


METRIC_COLUMNS: tuple[tuple[str, Any], ...] = (
    ("shots", lambda m: str(m["shots"])),
    ("on target", lambda m: str(m["on_target"])),
    ("threats", lambda m: str(m["threats"])),
    ("saves", lambda m: str(m["saves"])),
    ("save rate", lambda m: f"{m['save_rate']:.3f}"),
    ("95 % CI", lambda m: f"[{m['save_rate_ci'][0]:.3f}, {m['save_rate_ci'][1]:.3f}]"),
    ("oracle ratio", lambda m: _opt(m["oracle_ratio"])),
    ("own goals", lambda m: str(m["own_goals"])),
    ("timeouts", lambda m: str(m["timeouts"])),
    ("false dives", lambda m: str(m["false_dives"])),
    ("false-dive rate", lambda m: f"{m['false_dive_rate']:.3f}"),
    ("wrong side", lambda m: str(m["wrong_side_dives"])),
    ("errors", lambda m: str(m["errors"])),
    ("mean reaction [s]", lambda m: _opt(m["mean_reaction_s"], 2)),
)
"""The per-policy table, one definition for the Markdown report and the HTML page."""


def metric_rows(result: dict[str, Any]) -> list[list[str]]:
    """One row of `METRIC_COLUMNS` cells per policy, the policy's name first."""
    return [[n] + [fmt(m) for _, fmt in METRIC_COLUMNS] for n, m in result["policies"].items()]


def paired_cells(result: dict[str, Any]) -> list[list[tuple[str, bool]]] | None:
    """The paired McNemar table: per row policy, per column policy, (signed p, significant);
    None without p-values. The sign says whether the row's policy saved more (+) or fewer (−)."""
    alpha = result.get("significance", 0.01)
    pol = result["policies"]
    names = list(pol)
    if len(names) < 2 or not all("mcnemar_p" in m for m in pol.values()):
        return None
    table = []
    for a in names:
        row = []
        for b in names:
            if a == b:
                row.append(("", False))
                continue
            p = pol[a]["mcnemar_p"][b]
            d = pol[a]["saves"] - pol[b]["saves"]
            sign = "+" if d > 0 else "−" if d < 0 else "="
            row.append((f"{sign}{p:.2g}", p < alpha))
        table.append(row)
    return table


def _definitions(result: dict[str, Any]) -> str:
    bound = result.get("bound")
    return (
        f"{result['n']} shots, seed {result['seed']}; on target = scores with no keeper on the "
        "field; threats = on target + own goals; save rate = saves / threats (timeouts are no "
        "saves); false dive = a falling or blocking motion on a shot that would not score; "
        f"oracle ratio = saves / saves of `{bound or '-'}`."
    )


def markdown_report(result: dict[str, Any]) -> str:
    alpha = result.get("significance", 0.01)
    heads = ["policy"] + [h for h, _ in METRIC_COLUMNS]
    lines = [
        f"# Save-rate benchmark: suite `{result['suite']}`, tier `{result['tier']}`",
        "",
        _definitions(result),
        "",
        "| " + " | ".join(heads) + " |",
        "|---" * len(heads) + "|",
    ]
    lines += ["| " + " | ".join(r) + " |" for r in metric_rows(result)]
    names = list(result["policies"])
    bounds = list(next(iter(result["policies"].values())).get("bound_ratios", {}))
    if len(bounds) > 1:  # the ratio to each bound that ran (plain and causal hindsight, oracle)
        lines += ["", "| policy | " + " | ".join(f"ratio to `{b}`" for b in bounds) + " |"]
        lines.append("|---" * (len(bounds) + 1) + "|")
        for n, m in result["policies"].items():
            lines.append(
                f"| {n} | " + " | ".join(_opt(m["bound_ratios"][b]) for b in bounds) + " |"
            )
    paired = paired_cells(result)
    if paired is not None:
        lines += [
            "",
            f"Paired exact McNemar p (same shots; **bold** = significant at {alpha}; the sign "
            "says whether the row's policy saved more (+) or fewer (−) than the column's):",
            "",
            "| | " + " | ".join(names) + " |",
            "|---" * (len(names) + 1) + "|",
        ]
        for a, row in zip(names, paired, strict=True):
            cells = [f"**{t}**" if sig else t for t, sig in row]
            lines.append(f"| {a} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Plots: `save_rate.png`, `heatmap_origin.png`, `heatmap_crossing.png`, "
        "`episodes/*.png`; interactive page: the `--html` file.",
        "",
    ]
    return "\n".join(lines)


def significant_pairs(result: dict[str, Any], policy: str) -> dict[str, bool]:
    """For each other policy: the paired difference is significant at the run's level."""
    alpha = result.get("significance", 0.01)
    row = result["policies"][policy].get("mcnemar_p", {})
    return {b: p < alpha for b, p in row.items()}


def plot_save_rates(result: dict[str, Any], path: Path) -> None:
    names = list(result["policies"])
    rates = [result["policies"][n]["save_rate"] for n in names]
    ci = np.array([result["policies"][n]["save_rate_ci"] for n in names])
    fig, ax = plt.subplots(figsize=(max(5, 1.1 * len(names) + 2), 4))
    x = np.arange(len(names))
    # clipped: at a rate of 0 or 1 the interval's end can differ from it by rounding alone
    err = np.clip(np.vstack([np.array(rates) - ci[:, 0], ci[:, 1] - np.array(rates)]), 0, None)
    colours = [
        "#2ca02c" if n == "ours" else "#7f7f7f" if n == "oracle" else "#1f77b4" for n in names
    ]
    ax.bar(x, rates, yerr=err, capsize=4, color=colours)
    ax.set_xticks(x, names)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("save rate (saves / on target)")
    ax.set_title(
        f"suite {result['suite']}, tier {result['tier']}, n = {result['n']} (95 % Wilson CI)"
    )
    for xi, r in zip(x, rates, strict=True):
        ax.text(float(xi), r + 0.02, f"{r:.2f}", ha="center", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _grid_axes(n: int) -> tuple[Any, np.ndarray]:
    cols = min(4, n)
    rows = math.ceil(n / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.2 * rows), squeeze=False)
    return fig, axes


def plot_heatmaps(
    field: FieldGeometry,
    shots: Sequence[ShotSpec],
    on_target: Sequence[bool],
    crossings: Sequence[tuple[float, float]],
    by_policy: dict[str, list[EpisodeRecord]],
    out_origin: Path,
    out_crossing: Path,
) -> None:
    """Save probability over shot origin (x from the goal line, y) and over the crossing point
    (y on the goal line, seconds from kick to line), on-target shots only, one panel per policy."""
    gx = field.own_goal_line_x
    idx = [i for i, t in enumerate(on_target) if t]
    ox = np.array([shots[i].origin.x - gx for i in idx])
    oy = np.array([shots[i].origin.y for i in idx])
    cy = np.array([crossings[i][0] for i in idx])
    ct = np.array([crossings[i][1] for i in idx])
    specs = [
        (
            out_origin,
            ox,
            oy,
            (0.5, 5.0),
            (-3.2, 3.2),
            "distance from goal line [m]",
            "origin y [m]",
        ),
        (out_crossing, cy, ct, (-0.8, 0.8), (0.0, 4.0), "crossing y [m]", "kick to line [s]"),
    ]
    for path, xs, ys, xr, yr, xl, yl in specs:
        fig, axes = _grid_axes(len(by_policy))
        for ax, (name, recs) in zip(axes.flat, by_policy.items(), strict=False):
            saved = np.array([recs[i].summary.outcome != "goal" for i in idx], float)
            xb, yb = np.linspace(*xr, 7), np.linspace(*yr, 7)
            tot, _, _ = np.histogram2d(xs, ys, [xb, yb])
            sv, _, _ = np.histogram2d(xs, ys, [xb, yb], weights=saved)
            with np.errstate(invalid="ignore", divide="ignore"):
                prob = np.where(tot > 0, sv / tot, np.nan)
            im = ax.pcolormesh(xb, yb, prob.T, cmap="RdYlGn", vmin=0, vmax=1)
            ax.set_title(name, fontsize=9)
            ax.set_xlabel(xl, fontsize=8)
            ax.set_ylabel(yl, fontsize=8)
        for ax in list(axes.flat)[len(by_policy) :]:
            ax.axis("off")
        fig.colorbar(im, ax=axes, shrink=0.8, label="save probability")
        fig.savefig(path, dpi=100)
        plt.close(fig)


def plot_episode(field: FieldGeometry, rec: EpisodeRecord, shot: ShotSpec, path: Path) -> None:
    """Top-down: ball track, keeper path, predicted crossing points and the chosen motions."""
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_field(ax, field)
    ax.set_xlim(field.own_goal_line_x - 0.7, shot.origin.x + 0.5)
    ax.set_ylim(-3.4, 3.4)
    col = OUTCOME_COLOURS.get(rec.summary.outcome, "k")
    bx = [x for _, x, _ in rec.ball_track]
    by = [y for _, _, y in rec.ball_track]
    ax.plot(bx, by, color=col, lw=2, label=f"ball ({rec.summary.outcome})")
    kx = [x for _, x, _ in rec.keeper_track]
    ky = [y for _, _, y in rec.keeper_track]
    ax.plot(kx, ky, color="#1f3fbf", lw=2, label="keeper")
    if rec.predicted_crossing:
        py = [y for _, y in rec.predicted_crossing if math.isfinite(y)]
        ax.scatter(
            [field.own_goal_line_x] * len(py),
            py,
            s=8,
            color="yellow",
            zorder=6,
            label="predicted crossings",
        )
    times = [t for t, _, _ in rec.keeper_track]
    for t, name in rec.summary.motions:
        if name in ("stand", "walk") or not times:
            continue
        j = min(range(len(times)), key=lambda i: abs(times[i] - t))
        ax.annotate(
            name,
            (kx[j], ky[j]),
            xytext=(10, 10),
            textcoords="offset points",
            color="white",
            fontsize=8,
            arrowprops={"arrowstyle": "-", "color": "white"},
        )
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title(
        f"{rec.summary.policy}: shot {rec.summary.index}, {shot.speed_m_s:.2f} m/s", fontsize=10
    )
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def _img_tag(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'


_REPLAY_JS = (Path(__file__).parent / "replay.js").read_text()


def html_page(
    result: dict[str, Any],
    markdown: str,
    images: Sequence[Path],
    field: FieldGeometry,
    replay: Sequence[tuple[str, EpisodeRecord]],
) -> str:
    """One self-contained page: tables, plots (inline PNG) and the replay (inline JS, no network)."""
    segs = [[s.start.x, s.start.y, s.end.x, s.end.y] for s in field.segments]
    posts = [[p.base.x, p.base.y] for p in field.goal_posts if p.own]
    view = [field.own_goal_line_x - 0.8, 0.3, -3.5, 3.5]
    episodes = [
        {
            "label": label,
            "colour": OUTCOME_COLOURS.get(rec.summary.outcome, "#000"),
            "ball": [[round(t, 3), round(x, 3), round(y, 3)] for t, x, y in rec.ball_track],
            "keeper": [[round(t, 3), round(x, 3), round(y, 3)] for t, x, y in rec.keeper_track],
            "motions": [[round(t, 3), n] for t, n in rec.summary.motions],
        }
        for label, rec in replay
    ]
    data = json.dumps(
        {"field": {"segments": segs, "posts": posts, "view": view}, "episodes": episodes}
    )
    rows = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>"
        for r in metric_rows(result)
    )
    heads = "".join(
        f"<th>{html.escape(h)}</th>" for h in ["policy"] + [h for h, _ in METRIC_COLUMNS]
    )
    names = list(result["policies"])
    paired = paired_cells(result)
    paired_html = ""
    if paired is not None:
        ph = "".join(f"<th>{html.escape(n)}</th>" for n in names)
        pr = "".join(
            f"<tr><th>{html.escape(a)}</th>"
            + "".join(
                f"<td><b>{html.escape(t)}</b></td>" if sig else f"<td>{html.escape(t)}</td>"
                for t, sig in row
            )
            + "</tr>"
            for a, row in zip(names, paired, strict=True)
        )
        paired_html = (
            f"<h2>Paired differences</h2><p>Exact McNemar p on the same shots; <b>bold</b>: "
            f"significant at {result.get('significance', 0.01)}; + the row's policy saved more, "
            f"− fewer.</p><table><tr><th></th>{ph}</tr>{pr}</table>"
        )
    imgs = "\n".join(_img_tag(p) for p in images)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>goalie save-rate report: {html.escape(result["suite"])}</title>
<style>
body {{ font-family: sans-serif; margin: 1.5em; max-width: 1200px; }}
table {{ border-collapse: collapse; }} td, th {{ border: 1px solid #ccc; padding: 3px 8px; text-align: right; }}
img {{ max-width: 100%; margin: 0.5em 0; display: block; }}
canvas {{ border: 1px solid #333; }}
</style></head><body>
<h1>Save-rate benchmark</h1>
<p>suite <b>{html.escape(result["suite"])}</b>, tier <b>{html.escape(result["tier"])}</b>,
{html.escape(_definitions(result))}</p>
<table><tr>{heads}</tr>{rows}</table>
{paired_html}
<h2>Replay</h2>
<p><select id="episode"></select> <button id="play">pause</button> frame <span id="frame">0</span></p>
<canvas id="replay" width="560" height="560"></canvas>
<h2>Plots</h2>
{imgs}
<details><summary>Markdown report</summary><pre>{html.escape(markdown)}</pre></details>
<script type="application/json" id="replay-data">{data}</script>
<script>{_REPLAY_JS}</script>
</body></html>
"""
