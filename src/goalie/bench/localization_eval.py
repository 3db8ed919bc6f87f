"""Localization benchmark: scripted keeper trajectories in the simulator, the filter fed by
oracle percepts or by the vision pipeline on rendered frames, scored against the truth.

The script drives the body itself (`SimPort.apply(BodyCommand)`, the walk and head of the
motion engine; the dive is a scripted torso roll to the ground and back), with head scanning:

1. enter at the left touchline of the own half, the filter knowing only "a touchline of the own
   half" (`reset_region("touchline")`), and walk to the goal;
2. face the field and shuffle along the goal line;
3. dive left (roll to the ground, lie, get up);
4. turn once around on the spot to look around (the goal behind included);
5. kidnapping: the body is teleported by 2 m (`sim.base_pose`; the direction changes with the
   seed, `KIDNAP_SHIFTS_M`); odometry does not see it;
   recovery_s is the time until the estimate is within 0.2 m and 10 degrees and stays there 1 s.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.modeling.localization import (
    LocalizationDebug,
    LocalizationInputs,
    MonteCarloLocalization,
)
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest
from goalie.representations.motion import BodyCommand
from goalie.representations.perception import Percepts
from goalie.representations.sensor import SensorFrame
from goalie.sim.episode import SimPort
from goalie.sim.oracle import OracleParams, OraclePerception
from goalie.sim.session import World
from goalie.sim.shots import ShotSpec
from goalie.sim.simulator import Simulator

GOOD_POS_M = 0.2
GOOD_HEADING_RAD = math.radians(10.0)
RECOVERY_HOLD_S = 1.0
KIDNAP_WINDOW_S = 10.0
KIDNAP_SHIFTS_M = ((1.2, 1.6), (1.2, -1.6), (2.0, 0.0), (0.0, 2.0))
"""Field-frame teleports (2 m each) from the goal, one per seed in turn."""


class Perceiver(Protocol):
    def step(self, frame: SensorFrame) -> Percepts: ...


@dataclass
class Sample:
    """One cognition cycle of the benchmark."""

    t: float
    truth: Pose2D
    est: Pose2D
    confident: bool
    phase: str
    fallen: bool
    n_landmarks: int


@dataclass
class RunTrace:
    samples: list[Sample] = field(default_factory=list)
    kidnap_time_s: float | None = None
    snapshots: list[tuple[str, Pose2D, LocalizationDebug]] = field(default_factory=list)
    rejected: Counter[str] = field(default_factory=Counter)


# --- the script ------------------------------------------------------------------------------
@dataclass
class Command:
    """What the script asks for in one cycle."""

    walk: WalkRequest | None
    """None: stand."""
    roll_rad: float = 0.0
    """Scripted dive: torso roll (positive leans right)."""
    drop: float = 0.0
    """0 standing .. 1 torso on the ground."""
    base_step: tuple[float, float] = (0.0, 0.0)
    """Extra base motion per motion tick during the dive, robot frame, metres."""
    fallen: bool = False
    teleport: Pose2D | None = None
    """Move the body by this (field frame dx, dy, dtheta) without odometry: kidnapping."""


def _walk_to(me: Pose2D, target: FieldXY, face: float | None, gain: float = 1.5) -> WalkRequest:
    r = me.to_robot(target)
    d = math.hypot(r.x, r.y)
    if face is None or d > 0.6:
        heading_err = math.atan2(r.y, r.x) if d > 0.05 else 0.0
    else:
        heading_err = wrap_angle(face - me.theta)
    return WalkRequest(gain * r.x, gain * r.y, 1.5 * heading_err)


def keeper_script(
    field: FieldGeometry, dt: float, kidnap_m: tuple[float, float] = KIDNAP_SHIFTS_M[0]
) -> Iterator[tuple[str, Callable[[Pose2D, float], Command | None]]]:
    """Phases as (name, per-cycle function of (true pose, phase time) -> Command or None when
    the phase is over). `kidnap_m`: the teleport, field frame, metres."""
    gx = field.own_goal_line_x
    home = FieldXY(gx + 0.25, 0.0)

    def goto(
        target: FieldXY, face: float | None, timeout_s: float
    ) -> Callable[[Pose2D, float], Command | None]:
        def f(me: Pose2D, t: float) -> Command | None:
            close = me.position.dist(target) < 0.05
            aligned = face is None or abs(wrap_angle(face - me.theta)) < 0.05
            if t > timeout_s or (close and aligned):
                return None
            return Command(_walk_to(me, target, face))

        return f

    def hold(duration_s: float) -> Callable[[Pose2D, float], Command | None]:
        return lambda me, t: None if t > duration_s else Command(None)

    def dive(side: float) -> Callable[[Pose2D, float], Command | None]:
        # 0.4 s fall with a 0.3 m lateral slide, 1.2 s on the ground, 1.6 s getting up.
        t_fall, t_lie, t_up = 0.4, 1.2, 1.6
        step = 0.3 / (t_fall / dt)

        def f(me: Pose2D, t: float) -> Command | None:
            if t < t_fall:
                a = t / t_fall
                return Command(None, -side * 1.45 * a, a, (0.0, side * step), fallen=a > 0.3)
            if t < t_fall + t_lie:
                return Command(None, -side * 1.45, 1.0, fallen=True)
            if t < t_fall + t_lie + t_up:
                a = 1.0 - (t - t_fall - t_lie) / t_up
                return Command(None, -side * 1.45 * a, a, fallen=a > 0.3)
            return None

        return f

    def spin(turns: float, rate: float) -> Callable[[Pose2D, float], Command | None]:
        dur = abs(turns) * 2 * math.pi / rate
        return lambda me, t: None if t > dur else Command(WalkRequest(0.0, 0.0, rate))

    def kidnap(dx: float, dy: float) -> Callable[[Pose2D, float], Command | None]:
        done = [False]

        def f(me: Pose2D, t: float) -> Command | None:
            if done[0]:
                return None
            done[0] = True
            return Command(None, teleport=Pose2D(dx, dy, 0.0))

        return f

    yield "walk_in", goto(FieldXY(gx + 1.2, 1.0), None, 30.0)
    yield "walk_in", goto(home, 0.0, 20.0)
    yield "goal", hold(2.0)
    yield "shuffle", goto(FieldXY(gx + 0.25, 0.6), 0.0, 8.0)
    yield "shuffle", goto(FieldXY(gx + 0.25, -0.6), 0.0, 12.0)
    yield "shuffle", goto(home, 0.0, 8.0)
    yield "dive", dive(+1.0)
    yield "goal", hold(1.5)
    yield "goal", goto(home, 0.0, 6.0)
    yield "look_around", spin(1.0, 0.6)
    yield "goal", goto(home, 0.0, 6.0)
    yield "goal", hold(1.0)
    yield "kidnap", kidnap(*kidnap_m)
    yield "kidnapped", hold(KIDNAP_WINDOW_S)
    yield "goal", goto(home, 0.0, 15.0)
    yield "goal", hold(2.0)


def _dive_command(base: BodyCommand, cmd: Command, engine: MotionEngine) -> BodyCommand:
    ox, oy, oz = base.torso_offset_m
    roll = cmd.roll_rad
    lying_z = 0.12
    z = oz + (lying_z - oz) * cmd.drop
    # The torso falls sideways: positive roll (leaning right) moves it to -y.
    lateral = -math.sin(roll) * (oz - lying_z) * 0.5
    return BodyCommand(
        Pose2D(cmd.base_step[0], cmd.base_step[1], 0.0),
        (ox, oy + lateral, z),
        roll,
        0.0,
        base.joints,
    )


def run_trajectory(
    world: World,
    sim: Simulator,
    perceiver: Perceiver,
    mcl: MonteCarloLocalization,
    seed: int,
    render: bool,
    on_cycle: Callable[[], None] | None = None,
    snapshot_phases: tuple[str, ...] = ("walk_in", "dive", "kidnapped"),
    max_cycles: int | None = None,
) -> RunTrace:
    """Run the keeper script once (or its first `max_cycles` cycles); return the per-cycle
    truth and estimate."""
    field_ = world.field
    p = world.sim_params
    rng = np.random.default_rng([seed, 7])
    engine = MotionEngine(world.settings.load(MotionParams, MotionEngine.NAME), world.robot)
    port = SimPort(sim, np.random.default_rng([seed, 8]))
    start = Pose2D(-2.8, field_.half_width, -math.pi / 2)
    sim.reset(FieldXY(0.0, 0.0), start, engine.standing_posture())
    # The realistic world (robots, light, hall, the NAO's cameras) drawn from the run's seed; the
    # ball rests at the centre (the scene's shooter stands by it and never kicks).
    port.begin_episode(
        ShotSpec(FieldXY(0.0, 0.0), FieldXY(field_.own_goal_line_x, 0.0), 0.0, 1e3, seed, start),
        True,
    )
    mcl.reset_region("touchline")
    trace = RunTrace()
    cycle_dt = p.cycle_steps * p.physics_dt_s
    motion_dt = p.motion_steps * p.physics_dt_s
    ticks = p.cycle_steps // p.motion_steps
    scan_phase = rng.uniform(0, 2 * math.pi)
    t_sim = 0.0
    snapshot_done: set[str] = set()
    last_cmd = Command(None)
    kidnap_m = KIDNAP_SHIFTS_M[seed % len(KIDNAP_SHIFTS_M)]
    for name, phase in keeper_script(field_, motion_dt, kidnap_m):
        t_phase = 0.0
        while True:
            truth = sim.base_pose
            cmd = phase(truth, t_phase)
            if cmd is None or (max_cycles is not None and len(trace.samples) >= max_cycles):
                break
            if cmd.teleport is not None:
                d = cmd.teleport
                sim.base_pose = Pose2D(
                    truth.x + d.x, truth.y + d.y, wrap_angle(truth.theta + d.theta)
                )
                trace.kidnap_time_s = sim.time
                cmd = Command(None)
            last_cmd = cmd
            # head scanning, +-1.2 rad over 4 s, looking 0.35 rad down
            yaw = 1.2 * math.sin(2 * math.pi * t_sim / 4.0 + scan_phase)
            engine.set_request(
                MotionRequest("walk", cmd.walk) if cmd.walk else MotionRequest("stand"),
                HeadRequest(yaw, 0.35),
            )
            frame = port.sensor_frame(render, fallen=cmd.fallen)
            percepts = perceiver.step(frame)
            for k, v in percepts.rejected.items():
                trace.rejected[k] += v
            est = mcl.step(
                LocalizationInputs(frame.time_s, frame.odometry, percepts, frame.fallen, None)
            )
            trace.samples.append(
                Sample(
                    frame.time_s,
                    sim.base_pose,
                    est.pose,
                    est.confident,
                    name,
                    cmd.fallen,
                    len(percepts.landmarks),
                )
            )
            if name in snapshot_phases and name not in snapshot_done and t_phase >= 1.0:
                trace.snapshots.append((name, sim.base_pose, mcl.debug()))
                snapshot_done.add(name)
            for _ in range(ticks):
                body = engine.tick(motion_dt)
                if (
                    last_cmd.drop > 0.0
                    or last_cmd.roll_rad != 0.0
                    or last_cmd.base_step != (0.0, 0.0)
                ):
                    body = _dive_command(body, last_cmd, engine)
                port.apply(body)
                sim.step(p.motion_steps)
            t_phase += cycle_dt
            t_sim += cycle_dt
            if on_cycle is not None:
                on_cycle()
    for k, v in mcl.rejected.items():
        trace.rejected[f"localization.{k}"] += v
    return trace


# --- scoring ----------------------------------------------------------------------------------
def _errors(s: Sample) -> tuple[float, float]:
    return (
        math.hypot(s.est.x - s.truth.x, s.est.y - s.truth.y),
        abs(wrap_angle(s.est.theta - s.truth.theta)),
    )


def recovery_time(trace: RunTrace) -> float | None:
    """Seconds from the kidnapping until the estimate is good and stays good RECOVERY_HOLD_S;
    None if it does not within the kidnapped window."""
    t0 = trace.kidnap_time_s
    if t0 is None:
        return None
    good_since: float | None = None
    for s in trace.samples:
        if s.t < t0:
            continue
        if s.t > t0 + KIDNAP_WINDOW_S + RECOVERY_HOLD_S:
            break
        e_p, e_h = _errors(s)
        if e_p <= GOOD_POS_M and e_h <= GOOD_HEADING_RAD:
            if good_since is None:
                good_since = s.t
            if s.t - good_since >= RECOVERY_HOLD_S:
                return good_since - t0
        else:
            good_since = None
    return None


def score(traces: list[RunTrace], field_: FieldGeometry) -> dict[str, Any]:
    """The figures of one tier over its runs. Cycles in the kidnapped window are scored only by
    recovery_s. 'near goal': the true pose inside the own penalty area."""
    pos: list[float] = []
    head: list[float] = []
    near_pos: list[float] = []
    near_head: list[float] = []
    mirror = 0
    near_n = 0
    confident = 0
    recoveries: list[float | None] = []
    for tr in traces:
        recoveries.append(recovery_time(tr))
        for s in tr.samples:
            if s.phase == "kidnapped":
                continue
            e_p, e_h = _errors(s)
            pos.append(e_p)
            head.append(e_h)
            confident += s.confident
            if field_.in_own_penalty_area(s.truth.position):
                near_n += 1
                near_pos.append(e_p)
                near_head.append(e_h)
                if s.est.x > 0.0:
                    mirror += 1
    pa = np.array(pos)
    ha = np.array(head)
    good = (pa <= GOOD_POS_M) & (ha <= GOOD_HEADING_RAD)
    rec = [r for r in recoveries if r is not None]
    return {
        "mean_pos_err_m": float(pa.mean()),
        "p95_pos_err_m": float(np.percentile(pa, 95)),
        "mean_heading_err_deg": float(np.degrees(ha.mean())),
        "frac_good": float(good.mean()),
        "recovery_s": max(rec) if rec and len(rec) == len(recoveries) else None,
        "recoveries_s": recoveries,
        "near_goal_mean_pos_err_m": float(np.mean(near_pos)) if near_pos else None,
        "near_goal_mean_heading_err_deg": float(np.degrees(np.mean(near_head)))
        if near_head
        else None,
        "near_goal_mirror_cycles": mirror,
        "near_goal_cycles": near_n,
        "frac_confident": confident / max(1, len(pos)),
        "cycles": len(pos),
        "runs": len(traces),
    }


def make_oracle(world: World, seed: int) -> OraclePerception:
    return OraclePerception(
        world.settings.load(OracleParams, OraclePerception.NAME),
        world.field,
        np.random.default_rng([seed, 1]),
    )


def make_mcl(world: World, seed: int) -> MonteCarloLocalization:
    return MonteCarloLocalization.from_settings(
        world.settings, world.field, np.random.default_rng([seed, 2])
    )
