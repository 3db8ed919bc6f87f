"""The ball filter's capture of a kicked ball, offline (issue 20): record the keeper's inputs to
its ball filter in benchmark episodes once, then replay them into a fresh `BallFilter` of any
configuration in seconds and score it against the simulator's true ball.

    # record (features tier, the default body; one process) and score the shipped filter
    PYTHONPATH=src python scripts/ball_filter_replay.py record --suite hard --n 60 --seed 1000000
    # replay a variant of the filter on the same inputs
    PYTHONPATH=src python scripts/ball_filter_replay.py replay \
        /tmp/ball_filter_replay/hard_n60_s1000000.pkl --set ball_filter.kick_sigma_m_s=2.5

Recording wraps the agent's `BallFilter.step` (it keeps each cycle's `BallFilterInputs` and the
model the filter returned, and calls the filter unchanged) and reads the truth in the episode's
cycle hook: the episodes are those of `goalie bench shots`. A replay is open loop: the keeper
moved as the recorded filter made it move.

Scored per cycle, in bins of time since the true kick and since the kick was detected (the first
cycle from the true kick on whose model is valid and not resting): the velocity error |v - v_true|
(m/s, the robot's axes), the goal-line crossing error (m) and crossing-time error (s) of the
model (the keeper's robot-frame model put on the field with the *true* robot pose, so that
localisation errors do not count), the share of cycles with a crossing prediction, and per shot
the first time its crossing prediction is within 0.1 m. Only shots whose true ball crosses the
goal line count, and only cycles before it does and before anything touched it. The maths are
the pure functions at the top (tested in tests/modeling/test_ball_filter_replay.py)."""

from __future__ import annotations

import argparse
import math
import pickle
import sys
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

BINS: tuple[tuple[float, float], ...] = ((0.0, 0.1), (0.1, 0.2), (0.2, 0.4), (0.4, 0.8))
"""Seconds after the kick."""
CLOSE_M = 0.1
"""A crossing prediction within this of the truth counts as captured, metres."""
TOUCH_DV_M_S = 0.2
"""A true velocity change larger than this in one cycle is a touch (friction takes 0.01)."""
SEEN_WINDOW_S = 0.2
MIN_SEEN = 2
"""A shot counts only if the keeper saw the ball at least this often in the first
`SEEN_WINDOW_S` after the kick (no filter can capture a kick it is not shown)."""


# --- the pure maths -------------------------------------------------------------------------
def goal_line_crossing(
    x: float, y: float, vx: float, vy: float, line_x: float, decel_m_s2: float
) -> tuple[float, float]:
    """Where (field y, m) and when (s from now) a ball at (x, y) rolling with (vx, vy) and
    constant deceleration `decel_m_s2` along its track crosses x = line_x; (nan, inf) if it
    stops first or rolls away."""
    dx = line_x - x
    if vx == 0.0 or dx * vx <= 0.0 or not all(map(math.isfinite, (x, y, vx, vy))):
        return math.nan, math.inf
    speed = math.hypot(vx, vy)
    dist = dx / vx * speed
    if decel_m_s2 <= 0.0:
        return y + vy / vx * dx, dist / speed
    disc = speed * speed - 2.0 * decel_m_s2 * dist
    if disc < 0.0:
        return math.nan, math.inf
    return y + vy / vx * dx, (speed - math.sqrt(disc)) / decel_m_s2


def to_field(
    pose: tuple[float, float, float], rel: tuple[float, float], vel: tuple[float, float]
) -> tuple[float, float, float, float]:
    """A robot-frame position and velocity put on the field with the robot pose (x, y, theta)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    return (
        pose[0] + c * rel[0] - s * rel[1],
        pose[1] + s * rel[0] + c * rel[1],
        c * vel[0] - s * vel[1],
        s * vel[0] + c * vel[1],
    )


@dataclass(frozen=True)
class Row:
    """One scored cycle."""

    shot: int
    t_kick_s: float
    """Seconds since the true kick."""
    t_detect_s: float
    """Seconds since the kick was detected (nan before)."""
    vel_err_m_s: float
    cross_err_m: float
    """|predicted - true| goal-line crossing y, m; nan without a prediction."""
    time_err_s: float
    """|predicted - true| time to the goal line, s; nan without a prediction."""


def score_cycle(
    model_field: tuple[float, float, float, float] | None,
    true_field: tuple[float, float, float, float],
    line_x: float,
    decel_m_s2: float,
) -> tuple[float, float, float]:
    """Velocity error (m/s), crossing error (m) and time error (s) of one cycle's model (field
    frame (x, y, vx, vy); None: no valid model, scored as a zero velocity and no prediction)
    against the truth."""
    tx, ty, tvx, tvy = true_field
    if model_field is None:
        return math.hypot(tvx, tvy), math.nan, math.nan
    mx, my, mvx, mvy = model_field
    verr = math.hypot(mvx - tvx, mvy - tvy)
    yt, tt = goal_line_crossing(tx, ty, tvx, tvy, line_x, decel_m_s2)
    ym, tm = goal_line_crossing(mx, my, mvx, mvy, line_x, decel_m_s2)
    if not (math.isfinite(ym) and math.isfinite(yt)):
        return verr, math.nan, math.nan
    return verr, abs(ym - yt), abs(tm - tt)


def _q(v: Sequence[float], q: float) -> float:
    return float(np.quantile(v, q)) if len(v) else math.nan


def bin_table(
    rows: Sequence[Row], key: str, bins: Sequence[tuple[float, float]] = BINS
) -> list[dict[str, float]]:
    """Per bin of `key` ('t_kick_s' or 't_detect_s'): cycles, the share with a crossing
    prediction, median and p90 of the velocity, crossing and time errors (over the cycles with
    a prediction for the latter two)."""
    out = []
    for lo, hi in bins:
        sel = [r for r in rows if lo <= getattr(r, key) < hi]
        ce = [r.cross_err_m for r in sel if math.isfinite(r.cross_err_m)]
        te = [r.time_err_s for r in sel if math.isfinite(r.time_err_s)]
        ve = [r.vel_err_m_s for r in sel]
        out.append(
            {
                "lo": lo,
                "hi": hi,
                "cycles": float(len(sel)),
                "predicted": len(ce) / len(sel) if sel else math.nan,
                "vel_med": _q(ve, 0.5),
                "vel_p90": _q(ve, 0.9),
                "cross_med": _q(ce, 0.5),
                "cross_p90": _q(ce, 0.9),
                "time_med": _q(te, 0.5),
                "time_p90": _q(te, 0.9),
            }
        )
    return out


def first_within(rows: Sequence[Row], key: str, tol_m: float = CLOSE_M) -> dict[int, float]:
    """Per shot, the first `key` time at which the crossing prediction is within `tol_m` of the
    truth (inf if never while scored)."""
    out: dict[int, float] = {}
    for r in rows:
        out.setdefault(r.shot, math.inf)
        if math.isfinite(r.cross_err_m) and r.cross_err_m <= tol_m:
            out[r.shot] = min(out[r.shot], getattr(r, key))
    return out


# --- recording ------------------------------------------------------------------------------
@dataclass
class EpisodeLog:
    """One episode's ball-filter inputs and truth, cycle by cycle."""

    index: int
    kick_time_s: float
    outcome: str
    inputs: list[Any] = field(default_factory=list)
    """`BallFilterInputs` per cycle."""
    live: list[Any] = field(default_factory=list)
    """The `BallModel` the keeper's filter returned per cycle."""
    truth: list[tuple[float, float, float, float, float, float, float, float]] = field(
        default_factory=list
    )
    """(time, robot x, y, theta, ball x, y, vx, vy) per cycle, field frame."""


def record(suite: str, n: int, seed: int, policy: str, overrides: Sequence[str]) -> dict[str, Any]:
    from rich.progress import track

    from goalie.bench.runner import SettingsSpec
    from goalie.bench.suites import make_suite
    from goalie.sim.session import KeeperSession, load_world

    spec = SettingsSpec(overrides=tuple(overrides))
    world0 = load_world(spec.build())
    shots = make_suite(suite, world0.field, n, seed, world0.sim_params.ball_deceleration_m_s2)
    session = KeeperSession(load_world(spec.build([f'agent.policy="{policy}"'])))
    filt = session.agent.ball_filter
    inner_step = filt.step
    logs: list[EpisodeLog] = []
    cur: list[EpisodeLog] = []

    def step(inputs: Any) -> Any:  # the recording hook: the filter itself is unchanged
        out = inner_step(inputs)
        cur[0].inputs.append(inputs)
        cur[0].live.append(out)
        return out

    filt.step = step  # type: ignore[method-assign]

    def hook(frame: Any, _rec: Any) -> None:
        tr = frame.truth
        rp, bp = tr.robot_pose, tr.ball_position
        cur[0].truth.append((frame.time_s, rp.x, rp.y, rp.theta, bp.x, bp.y, *tr.ball_velocity))

    try:
        for i, s in track(list(enumerate(shots)), description=f"recording {suite}"):
            cur[:] = [EpisodeLog(i, math.nan, "")]
            r = session.run(s, render=False, on_cycle=hook)
            cur[0].kick_time_s = r.kick_time_s
            cur[0].outcome = r.outcome
            logs.append(cur[0])
    finally:
        session.close()
    return {
        "suite": suite,
        "n": n,
        "seed": seed,
        "policy": policy,
        "overrides": list(overrides),
        "body": world0.sim_params.body,
        "line_x": world0.field.own_goal_line_x,
        "decel_m_s2": world0.sim_params.ball_deceleration_m_s2,
        # plain dicts: a pickle of this script's classes would need it imported as __main__
        "episodes": [vars(e) for e in logs],
    }


# --- replay ---------------------------------------------------------------------------------
def _scored(ep: EpisodeLog, models: Sequence[Any], line_x: float, decel: float) -> list[Row]:
    """The rows of one episode (empty if its true ball never heads over the goal line or the
    keeper hardly saw it after the kick)."""
    seen = sum(
        1
        for inp in ep.inputs
        if inp.percepts.balls and 0.0 <= inp.percepts.time_s - ep.kick_time_s < SEEN_WINDOW_S
    )
    if seen < MIN_SEEN:
        return []
    rows: list[Row] = []
    t_detect = math.nan
    prev_v: tuple[float, float] | None = None
    crossing = False
    for m, tr in zip(models, ep.truth, strict=True):
        t, rx, ry, rth, bx, by, bvx, bvy = tr
        tk = t - ep.kick_time_s
        if tk < 0.0:
            prev_v = (bvx, bvy)
            continue
        dv = math.hypot(bvx - prev_v[0], bvy - prev_v[1]) if prev_v is not None else 0.0
        if dv > TOUCH_DV_M_S and tk > 0.1:  # the kick changes the velocity; later, a touch
            break
        prev_v = (bvx, bvy)
        if bx <= line_x:
            break
        yt, _ = goal_line_crossing(bx, by, bvx, bvy, line_x, decel)
        if tk > 0.05 and not math.isfinite(yt):
            break  # the true ball no longer reaches the line
        crossing = crossing or math.isfinite(yt)
        mf = to_field((rx, ry, rth), (m.position.x, m.position.y), m.velocity) if m.valid else None
        if math.isnan(t_detect) and m.valid and not m.resting:
            t_detect = t
        v, c, te = score_cycle(mf, (bx, by, bvx, bvy), line_x, decel)
        rows.append(Row(ep.index, tk, t - t_detect, v, c, te))
    return rows if crossing else []


def replay(rec: dict[str, Any], overrides: Sequence[str], live: bool = False) -> list[Row]:
    """Every scored cycle of the recording through a fresh filter of the given configuration
    (`live`: score the models the keeper's filter returned instead)."""
    from goalie.bench.runner import SettingsSpec
    from goalie.modeling.ball_filter import BallFilter, BallFilterParams

    settings = SettingsSpec(overrides=tuple(overrides)).build()
    params = settings.load(BallFilterParams, BallFilter.NAME)
    rows: list[Row] = []
    for d in rec["episodes"]:
        ep = EpisodeLog(**d)
        if live:
            models = ep.live
        else:
            f = BallFilter(params)
            models = [f.step(inp) for inp in ep.inputs]
        rows += _scored(ep, models, rec["line_x"], rec["decel_m_s2"])
    return rows


def report(rows: Sequence[Row], title: str) -> dict[str, Any]:
    """Print the tables; return them."""
    out: dict[str, Any] = {"title": title, "shots": len({r.shot for r in rows})}
    print(f"\n## {title}: {out['shots']} shots that cross the goal line, seen after the kick")
    for key, name in (("t_kick_s", "since the true kick"), ("t_detect_s", "since detection")):
        tab = bin_table(rows, key)
        fw = [v for v in first_within(rows, key).values()]
        fin = [v for v in fw if math.isfinite(v)]
        out[key] = {"bins": tab, "first_within_med_s": _q(fin, 0.5), "never": len(fw) - len(fin)}
        print(
            f"\n{name} [s] | cycles | predicted | v err med / p90 [m/s] | "
            "crossing err med / p90 [m] | time err med / p90 [s]"
        )
        print("|---|---|---|---|---|---|")
        for b in tab:
            print(
                f"| {b['lo']:.1f}-{b['hi']:.1f} | {b['cycles']:.0f} | {b['predicted']:.2f} | "
                f"{b['vel_med']:.2f} / {b['vel_p90']:.2f} | {b['cross_med']:.3f} / "
                f"{b['cross_p90']:.3f} | {b['time_med']:.3f} / {b['time_p90']:.3f} |"
            )
        q = [_q(fin, x) for x in (0.25, 0.5, 0.75)]
        print(
            f"first crossing within {CLOSE_M} m ({name}): quartiles {q[0]:.3f} / {q[1]:.3f} / "
            f"{q[2]:.3f} s; never {len(fw) - len(fin)} of {len(fw)}"
        )
    det = {}
    for r in rows:
        if math.isfinite(r.t_detect_s) and r.shot not in det:
            det[r.shot] = r.t_kick_s - r.t_detect_s
    d = list(det.values())
    out["detect_delay_med_s"] = _q(d, 0.5)
    print(f"detection {_q(d, 0.5):.3f} s after the true kick (median; p90 {_q(d, 0.9):.3f})")
    return out


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record", help="run episodes, keep the filter's inputs and the truth")
    r.add_argument("--suite", default="hard")
    r.add_argument("--n", type=int, default=60)
    r.add_argument("--seed", type=int, default=1000000)
    r.add_argument("--policy", default="ours")
    r.add_argument("--set", action="append", default=[], help="episode override (the world)")
    r.add_argument("--out", default="/tmp/ball_filter_replay")
    p = sub.add_parser("replay", help="feed recorded inputs to a filter variant")
    p.add_argument("recordings", nargs="+")
    p.add_argument("--set", action="append", default=[], help="ball filter override")
    p.add_argument("--live", action="store_true", help="score the recorded models")
    p.add_argument("--json", help="write the tables here")
    a = ap.parse_args(argv)
    if a.cmd == "record":
        rec = record(a.suite, a.n, a.seed, a.policy, a.set)
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        path = out / f"{a.suite}_n{a.n}_s{a.seed}.pkl"
        with path.open("wb") as fh:
            pickle.dump(rec, fh)
        print(f"wrote {path}")
        report(replay(rec, [], live=True), f"{a.suite} (live)")
        return 0
    tables = []
    for fn in a.recordings:
        try:
            with Path(fn).open("rb") as fh:
                rec = pickle.load(fh)
        except (OSError, pickle.UnpicklingError, EOFError) as e:
            print(f"error: cannot read {fn}: {e}", file=sys.stderr)
            return 2
        rows = replay(rec, a.set, live=a.live)
        tables.append(report(rows, f"{rec['suite']} n={rec['n']} seed={rec['seed']} {a.set}"))
    if a.json:
        import json

        Path(a.json).write_text(json.dumps(tables, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
