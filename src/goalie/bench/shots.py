"""`goalie bench shots`: every policy on identical shots, metrics, report, plots, HTML."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from goalie.bench.metrics import (
    failures,
    paired_p_values,
    score,
    shot_outcomes,
    wrong_side_dive,
)
from goalie.bench.report import (
    crossing_of,
    html_page,
    markdown_report,
    plot_episode,
    plot_heatmaps,
    plot_save_rates,
)
from goalie.bench.runner import EpisodeRecord, EpisodeTask, SettingsSpec, run_all
from goalie.bench.suites import make_suite
from goalie.sim.session import load_world
from goalie.sim.shots import ShotSpec

ALL_POLICIES = ("ours", "thesis", "bhuman", "hulks", "naodevils", "runswift", "stand", "oracle")


@dataclass
class BenchmarkRun:
    result: dict[str, Any]
    """The JSON document: suite, tier, n, seed, policies -> metrics."""
    shots: list[ShotSpec]
    baseline: list[EpisodeRecord]
    """The shots with no keeper on the field."""
    by_policy: dict[str, list[EpisodeRecord]]
    wall_s: float
    sim_s: float


def default_workers() -> int:
    return os.cpu_count() or 1


def run_benchmark(
    spec: SettingsSpec,
    suite: str,
    n: int,
    seed: int,
    tier: str,
    policies: Sequence[str],
    workers: int = 1,
    ray_address: str | None = None,
    progress: Callable[[EpisodeRecord], None] | None = None,
    shared: bool = True,
) -> BenchmarkRun:
    """`shared`: the built-in policies' episodes of a shot run as one shared trunk that forks
    where their decisions part (`bench/shared.py`; the same records as run apart)."""
    import time

    from goalie.bench.shared import plan

    world = load_world(spec.build())
    shots = make_suite(suite, world.field, n, seed, world.sim_params.ball_deceleration_m_s2)
    tasks = [EpisodeTask(spec, None, "features", s, i) for i, s in enumerate(shots)]
    pl = plan(policies, tier, world.sim_params.world, shared)
    if pl.shared:
        first = pl.shared[0]
        tasks += [EpisodeTask(spec, first, tier, s, i, pl.shared) for i, s in enumerate(shots)]
    for p in pl.alone:
        tasks += [EpisodeTask(spec, p, tier, s, i) for i, s in enumerate(shots)]
    t0 = time.perf_counter()
    recs = run_all(tasks, workers, ray_address, progress)
    wall = time.perf_counter() - t0
    baseline = recs[:n]
    got: dict[str, list[EpisodeRecord]] = {p: [] for p in policies}
    k = len(pl.shared)
    for j in range(n if k else 0):
        for p, r in zip(pl.shared, recs[n + j * k : n + (j + 1) * k], strict=True):
            got[p].append(r)
    rest = recs[n + n * k :]
    for m, p in enumerate(pl.alone):
        got[p] = rest[n * m : n * (m + 1)]
    by_policy = {p: got[p] for p in policies}
    result = score_run(suite, tier, n, seed, baseline, by_policy)
    result["world"] = world.sim_params.world
    result["body"] = world.sim_params.body
    result["decision_latency_s"] = world.sim_params.decision_latency_s
    result["overrides"] = list(spec.overrides)
    result["profiles"] = {"robot": spec.robot, "scenario": spec.scenario}
    sim_s = sum(r.sim_time_s for rs in by_policy.values() for r in rs)
    return BenchmarkRun(result, shots, baseline, by_policy, wall, sim_s)


BOUND_POLICIES = ("hindsight", "hindsight_causal", "oracle")
"""`oracle_ratio` is against the first of these that ran; `bound_ratios` against each."""


def score_run(
    suite: str,
    tier: str,
    n: int,
    seed: int,
    baseline: Sequence[EpisodeRecord],
    by_policy: dict[str, list[EpisodeRecord]],
) -> dict[str, Any]:
    """The JSON document of a run: every policy's `score` against the baseline, the bound it
    is compared with, and the paired McNemar p-values (`policies.<a>.mcnemar_p.<b>`)."""
    on_target = [r.summary.outcome == "goal" for r in baseline]
    bounds = {
        b: int(score([r.summary for r in by_policy[b]], on_target)["saves"])  # type: ignore[call-overload]
        for b in BOUND_POLICIES
        if b in by_policy
    }
    bound = next(iter(bounds), None)
    metrics: dict[str, Any] = {}
    for p, rs in by_policy.items():
        wrong = [
            wrong_side_dive(r.summary.motions, r.keeper_track, baseline[r.summary.index].ball_track)
            for r in rs
        ]
        metrics[p] = score([r.summary for r in rs], on_target, bounds.get(bound or ""), wrong)
        saves = int(metrics[p]["saves"])
        metrics[p]["bound_ratios"] = {b: saves / s if s else None for b, s in bounds.items()}
    fails = {p: failures([r.summary for r in rs], on_target) for p, rs in by_policy.items()}
    for p, row in paired_p_values(fails).items():
        metrics[p]["mcnemar_p"] = row
    for p, rs in by_policy.items():
        metrics[p]["outcomes"] = shot_outcomes([r.summary for r in rs], len(baseline))
    return {
        "suite": suite,
        "tier": tier,
        "n": n,
        "seed": seed,
        "bound": bound,
        "significance": 0.01,
        "on_target": on_target,
        "policies": metrics,
    }


def write_outputs(
    run: BenchmarkRun, out: Path, html_path: Path | None, episode_plots: int
) -> list[Path]:
    """Markdown report, PNG plots and the HTML page; returns the files written."""
    world = load_world(SettingsSpec().build())
    field = world.field
    out.mkdir(parents=True, exist_ok=True)
    written = []
    md = markdown_report(run.result)
    (out / "report.md").write_text(md)
    written.append(out / "report.md")
    plot_save_rates(run.result, out / "save_rate.png")
    crossings = [crossing_of(r, field.own_goal_line_x) for r in run.baseline]
    on_target = [r.summary.outcome == "goal" for r in run.baseline]
    plot_heatmaps(
        field,
        run.shots,
        on_target,
        crossings,
        run.by_policy,
        out / "heatmap_origin.png",
        out / "heatmap_crossing.png",
    )
    images = [out / "save_rate.png", out / "heatmap_origin.png", out / "heatmap_crossing.png"]
    written += images
    ep_dir = out / "episodes"
    ep_dir.mkdir(exist_ok=True)
    # Episodes worth a look: the first policy's goals conceded on target, then its saves.
    first = next(iter(run.by_policy))
    recs = run.by_policy[first]
    chosen = [i for i, r in enumerate(recs) if on_target[i] and r.summary.outcome == "goal"]
    chosen += [i for i, r in enumerate(recs) if on_target[i] and r.summary.outcome != "goal"]
    chosen = chosen[:episode_plots]
    replay: list[tuple[str, EpisodeRecord]] = []
    for i in chosen:
        for p, rs in run.by_policy.items():
            path = ep_dir / f"{p}_{i:04d}.png"
            plot_episode(field, rs[i], run.shots[i], path)
            written.append(path)
            replay.append((f"shot {i} · {p} · {rs[i].summary.outcome}", rs[i]))
    if html_path is not None:
        html_path.parent.mkdir(parents=True, exist_ok=True)
        ep_imgs = [ep_dir / f"{first}_{i:04d}.png" for i in chosen[:4]]
        html_path.write_text(html_page(run.result, md, images + ep_imgs, field, replay))
        written.append(html_path)
    return written
