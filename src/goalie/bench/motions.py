"""`goalie bench motions`: every joint-space motion played on the dynamic NAO body under physics,
many times with seeded small disturbances (a push on the torso, joint offsets, carpet friction),
and the figures the defence needs: the reach at ball height over time, time to the ground,
success rate, duration; the walk's speeds and falls; and the kick from the striker's approach
(`kick_from_approach`: the ball's speed and direction, whether the body stays on its feet).

The body stands alone on a flat carpet (sim/nao_body.py `standalone_mjcf`); the motion is
played at the motion rate from the measured joints at its start, as the keeper plays it."""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass, field

import mujoco
import numpy as np
from numpy.typing import NDArray

from goalie.behavior import penalty_striker as striker
from goalie.behavior.keeper.parameters import KeeperParams
from goalie.behavior.penalty_striker import PenaltyStrikerParams
from goalie.bench.blocking import (
    BLOCK_MOTIONS,
    PROBE_HORIZON_S,
    PROBE_TC_S,
    BlockProbes,
    block_reach,
    run_block_extent,
)
from goalie.config import Settings
from goalie.geometry.field import FieldDimensions
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.geometry.kinematics import NaoDimensions
from goalie.geometry.nao_joints import LOLA_JOINTS
from goalie.geometry.nao_model import load_nao_model
from goalie.motion.joint_engine import JointController, balance
from goalie.motion.joint_motion import JointMotion, JointMotionPlayer, load_joint_motions
from goalie.motion.walk import Walk, WalkParams
from goalie.representations.motion import BodyCommand
from goalie.sim.nao_body import NaoBody, SensorNoise, standalone_mjcf
from goalie.sim.params import SimParams
from goalie.sim.world import ball_rolling_friction

REACH_SAMPLE_S = 0.02
"""Spacing of the reach samples, seconds."""
DIVE_REACH_TARGET_M = 0.6
"""A dive succeeds when its reach at ball height is this by 0.5 s (issue 15)."""
GET_UP_LIMIT_S = 5.0
KICK_BALL_TOL_M = (0.035, 0.03)
"""The keeper kicks when the ball lies within this of it (`kick_tol_x_m`, `_y_m`): the bench
draws the ball's place uniformly inside."""
FROM_WALK_S = (0.6, 1.2)
"""A defence motion started from a walk (`--from-walk`): the walk runs this long (uniform) first,
so the motion starts at any phase of a step."""
FROM_WALK_REQUEST = ((0.0, 0.15), (0.04, 0.12), (-0.6, 0.6))
"""... with a request drawn uniformly from these (forward m/s, sideways m/s with a random sign,
turn rad/s; the walk scales them into its limits), like the keeper's positioning steps."""
KICK_MIN_SPEED_MPS = 0.8
"""A kick succeeds when the ball leaves forward at this (it rolls some 1 m at the carpet's
0.3 m/s^2) and the keeper stays on its feet."""


@dataclass
class RunResult:
    """One run of one motion."""

    reach: list[tuple[float, float]]
    """(t s, reach m) at ball height on the motion's side."""
    time_to_ground_s: float
    success: bool
    duration_s: float
    clamped: int
    ball_speed_mps: float = math.nan
    """Kick: the ball's top speed, forward component, m/s."""
    time_up_s: float = math.nan
    """Get-up: when the body was upright (and stayed so), s from the start; inf: never."""
    blocks: NDArray[np.bool_] | None = None
    """Defence motion: which probe balls it blocked (`goalie.bench.blocking`)."""


@dataclass
class Disturbance:
    """The seeded small disturbances of one run."""

    push_mps: tuple[float, float]
    """Torso velocity added at the start (x, y), m/s."""
    joint_offsets_rad: NDArray[np.float64]
    friction: float


def draw_disturbance(rng: np.random.Generator) -> Disturbance:
    return Disturbance(
        (float(rng.normal(0, 0.03)), float(rng.normal(0, 0.03))),
        rng.normal(0.0, 0.01, len(LOLA_JOINTS)),
        float(rng.uniform(0.8, 1.2)),
    )


class MotionWorld:
    """The body alone on a carpet, and the runs of motions on it."""

    def __init__(self, settings: Settings) -> None:
        self.params = settings.load(SimParams, "sim")
        self.dims = settings.load(NaoDimensions, "robot")
        self.ball_d = settings.load(FieldDimensions, "field").ball_diameter_m
        self.nao = load_nao_model()
        self.dt = self.params.physics_dt_s
        self.steps_per_tick = self.params.motion_steps
        r = self.ball_d / 2
        # the simulator's ball (it slides off the foot, then rolls and slows as on the field)
        contact = (
            self.params.ball_sliding_friction,
            ball_rolling_friction(self.params, r),
            *self.params.ball_restitution_solref,
        )
        xml = standalone_mjcf(self.nao, self.dims, self.dt, ball_radius_m=r, ball_contact=contact)
        keeper = settings.load(KeeperParams, "keeper")
        self.kick_ball_m = (keeper.kick_ball_x_m, keeper.kick_ball_y_m)
        """Where the kick expects the ball, robot frame (the keeper's `kick_ball_x_m`, `_y_m`)."""
        self.striker = settings.load(PenaltyStrikerParams, "penalty_striker")
        self.m = mujoco.MjModel.from_xml_string(xml)
        self.d = mujoco.MjData(self.m)
        self.body = NaoBody(self.m, self.d, self.nao)
        self.motions = load_joint_motions()
        self.stand = JointMotionPlayer(self.motions["stand"], np.zeros(len(LOLA_JOINTS))).at(1e9)[0]
        self._geoms = list(self.body.geoms)
        self._floor_geom = self.m.geom("carpet").id
        self._ball_q = int(self.m.joint("ball").qposadr[0])
        self._ball_v = int(self.m.joint("ball").dofadr[0])

    # --- state ---------------------------------------------------------------------------
    def reset(self, dist: Disturbance, lying: str = "", settle_s: float = 0.3) -> None:
        mujoco.mj_resetData(self.m, self.d)
        self.m.geom_friction[self._floor_geom, 0] = dist.friction
        q = self.stand + dist.joint_offsets_rad
        pitch = {"": 0.0, "front": math.pi / 2, "back": -math.pi / 2}[lying]
        if lying:
            q = self.lying_pose(lying) + dist.joint_offsets_rad
        self.body.place(q, pitch_rad=pitch)
        self.run_still(q, settle_s if not lying else 1.0)
        v = self.body.root_vadr
        self.d.qvel[v] += dist.push_mps[0]
        self.d.qvel[v + 1] += dist.push_mps[1]

    def lying_pose(self, side: str) -> NDArray[np.float64]:
        q = self.stand.copy()
        idx = {n: i for i, n in enumerate(LOLA_JOINTS)}
        for s in "LR":
            q[idx[f"{s}HipPitch"]] = 0.0
            q[idx[f"{s}KneePitch"]] = 0.0
            q[idx[f"{s}AnklePitch"]] = 0.0
            q[idx[f"{s}ShoulderPitch"]] = 1.5 if side == "front" else 1.6
        return q

    def run_still(self, q: NDArray[np.float64], seconds: float) -> None:
        n = round(seconds / (self.dt * self.steps_per_tick))
        s = np.ones(len(LOLA_JOINTS))
        for _ in range(n):
            self.body.command(q, s, self.dt * self.steps_per_tick)
            mujoco.mj_step(self.m, self.d, self.steps_per_tick)

    def torso_up_height(self) -> tuple[float, float]:
        rot, pos = self.body.torso_pose()
        return float(rot[2, 2]), float(pos[2])

    def fallen(self) -> bool:
        up, h = self.torso_up_height()
        return up < 0.7 or h < 0.16

    def upright(self) -> bool:
        up, h = self.torso_up_height()
        return up > 0.9 and h > 0.26

    def robot_frame(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the robot frame now: under the ankles' midpoint, the torso's heading."""
        la = self.d.xpos[self.m.body("LFoot").id]
        ra = self.d.xpos[self.m.body("RFoot").id]
        rot, _ = self.body.torso_pose()
        return (
            float(la[0] + ra[0]) / 2,
            float(la[1] + ra[1]) / 2,
            math.atan2(float(rot[1, 0]), float(rot[0, 0])),
        )

    def reach(self, frame: tuple[float, float, float], side: str) -> float:
        """How far out from the robot frame's x axis, on `side`, the body parts low enough to
        stop a rolling ball (lowest point below the ball's diameter) extend, metres."""
        return low_reach(self.m, self.d, self._geoms, frame, side, self.ball_d)

    # --- runs ----------------------------------------------------------------------------
    def play(
        self,
        motion: JointMotion,
        seconds: float,
        on_tick: Callable[[float], None] | None = None,
    ) -> int:
        """Play `motion` from the measured joints for `seconds` (past its end it holds the last
        keyframe); returns the number of targets clamped."""
        body = self.body
        before = body.clamped
        player = JointMotionPlayer(motion, body.joint_positions(None, _NO_NOISE))
        tick = self.dt * self.steps_per_tick
        t = 0.0
        for _ in range(round(seconds / tick)):
            q, s = player.at(t)
            if player.balancing(t):  # the motion balances on the IMU, as the keeper plays it
                q = balance(q, body.imu(None, _NO_NOISE))
            body.command(q, s, tick)
            mujoco.mj_step(self.m, self.d, self.steps_per_tick)
            t += tick
            if on_tick is not None:
                on_tick(t)
        return body.clamped - before

    def place_ball(self, frame: tuple[float, float, float], x: float, y: float) -> None:
        """The ball at rest at (x, y) in the robot frame `frame`."""
        fx, fy, yaw = frame
        c, s = math.cos(yaw), math.sin(yaw)
        q, v = self._ball_q, self._ball_v
        r = self.ball_d / 2
        self.d.qpos[q : q + 7] = [fx + c * x - s * y, fy + s * x + c * y, r, 1, 0, 0, 0]
        self.d.qvel[v : v + 6] = 0.0
        mujoco.mj_forward(self.m, self.d)

    def ball_velocity(self, frame: tuple[float, float, float]) -> tuple[float, float]:
        """The ball's horizontal velocity in the robot frame `frame`, m/s."""
        v = self.d.qvel[self._ball_v : self._ball_v + 2]
        c, s = math.cos(frame[2]), math.sin(frame[2])
        return float(c * v[0] + s * v[1]), float(-s * v[0] + c * v[1])

    def walk_for(self, request: tuple[float, float, float], seconds: float) -> None:
        """Walk with `request` for `seconds` from the stand (the walk's posture settled first),
        the body's sensors fed back as on the robot (no sensor noise)."""
        walk = Walk(self.nao, WalkParams())
        tick = self.dt * self.steps_per_tick
        q0, _ = walk.tick(tick, None, None, self.stand)
        self.run_still(q0, 0.3)
        walk.request(*request)
        ones = np.ones(len(LOLA_JOINTS))
        for _ in range(round(seconds / tick)):
            fsr, imu = self.body.fsr(None, _NO_NOISE), self.body.imu(None, _NO_NOISE)
            q, _ = walk.tick(tick, fsr, imu, self.stand)
            self.body.command(q, ones, tick)
            mujoco.mj_step(self.m, self.d, self.steps_per_tick)

    def walk_first(self, rng: np.random.Generator) -> None:
        """Walk with a seeded request (`FROM_WALK_REQUEST`) for a seeded time (`FROM_WALK_S`):
        where a defence motion started from a walk begins."""
        (x0, x1), (y0, y1), (t0, t1) = FROM_WALK_REQUEST
        req = (
            float(rng.uniform(x0, x1)),
            float(rng.uniform(y0, y1) * rng.choice((-1.0, 1.0))),
            float(rng.uniform(t0, t1)),
        )
        self.walk_for(req, float(rng.uniform(*FROM_WALK_S)))

    def run(
        self,
        name: str,
        rng: np.random.Generator,
        motion: JointMotion | None = None,
        from_walk: bool = False,
    ) -> RunResult:
        """One seeded run of the motion `name` (or of `motion`, a candidate, under that name);
        `from_walk`: a defence motion starts while the body walks (`FROM_WALK_S`,
        `FROM_WALK_REQUEST`), as the keeper's usually does, not from the stand."""
        motion = motion if motion is not None else self.motions[name]
        dist = draw_disturbance(rng)
        lying = {"get_up_front": "front", "get_up_back": "back"}.get(name, "")
        after = name[len("get_up_") :] if name.startswith("get_up_") else ""
        if after in self.motions:  # the get-up of a motion that leaves the body low: after it
            self.reset(dist)
            self.play(self.motions[after], self.motions[after].duration_s)
            lying = after
        else:
            self.reset(dist, lying)
            if from_walk and name in BLOCK_MOTIONS:
                self.walk_first(rng)
        frame = self.robot_frame()
        kick = name == "kick"
        if kick:
            (bx, by), (tx, ty) = self.kick_ball_m, KICK_BALL_TOL_M
            self.place_ball(frame, bx + rng.uniform(-tx, tx), by + rng.uniform(-ty, ty))
        ball_v = [0.0]
        reach: list[tuple[float, float]] = []
        ground = [math.inf]
        fell = [False]
        tipped = [False]
        upright_since = [math.inf]
        next_sample = [0.0]
        probes = BlockProbes(motion.side, frame, self.ball_d / 2) if name in BLOCK_MOTIONS else None

        def tick(t: float) -> None:
            if probes is not None:
                probes.update(t, self.m, self.d, self._geoms)
            if t + 1e-9 >= next_sample[0]:
                reach.append((round(next_sample[0], 4), self.reach(frame, motion.side)))
                next_sample[0] += REACH_SAMPLE_S
            if kick:
                ball_v[0] = max(ball_v[0], self.ball_velocity(frame)[0])
            if self.torso_up_height()[0] < 0.6:
                tipped[0] = True
            if self.fallen():
                fell[0] = True
                ground[0] = min(ground[0], t)
            if self.upright():
                upright_since[0] = min(upright_since[0], t)
            else:
                upright_since[0] = math.inf

        horizon = motion.duration_s + 0.5
        if lying:
            horizon = GET_UP_LIMIT_S
        if probes is not None:
            horizon = max(horizon, PROBE_HORIZON_S)
        clamped = self.play(motion, horizon, tick)
        blocks = probes.grid() if probes is not None else None
        if name.startswith("dive"):
            # it blocks a ball passing 0.6 m out (reach, ball radius excluded) at 0.5 s
            assert blocks is not None
            b05 = run_block_extent(blocks, 0.5, self.ball_d / 2)
            success = b05 >= DIVE_REACH_TARGET_M - 1e-9 and fell[0]
        elif lying:
            success = upright_since[0] <= GET_UP_LIMIT_S - 0.5  # up, and stays up 0.5 s
        elif kick:
            success = not tipped[0] and ball_v[0] >= KICK_MIN_SPEED_MPS
        else:  # stays on its feet (a plant kneels low, but must not tip over; it falls = true
            # only in that it holds the block until a get-up)
            success = not tipped[0]
        time_up = upright_since[0] if lying else math.nan
        return RunResult(
            reach,
            ground[0],
            success,
            motion.duration_s,
            clamped,
            ball_v[0] if kick else math.nan,
            time_up,
            blocks,
        )


_NO_NOISE = SensorNoise()

KICK_APPROACH_BALL_M = ((0.5, 0.9), (-0.15, 0.15))
"""A kick from the approach: the ball lies this far ahead (x, uniform) and aside (y) of the
standing body at the start, metres; the striker walks 1 m to its ball (`sim/game_shots.py`)."""
KICK_APPROACH_AIM_RAD = 0.35
"""... and is to be kicked towards a direction within this of the body's heading (uniform; the
striker's aim 0.35 m inside a post from the penalty mark is 0.3 rad off the goal's centre)."""
KICK_MEASURE_M = 0.3
"""The ball's speed and direction are read when it has rolled this far from where it lay: clear
of the foot, sliding done (a ball kicked at its centre's height slides, then rolls at 5/7 of
its speed), rolling as the ball models' velocity estimates it."""
KICK_DECISION_TICKS = 5
"""The approach decides every this many motion ticks (30 Hz at 150 Hz, as cognition)."""


@dataclass(frozen=True)
class KickRun:
    """One kick from the approach (`kick_from_approach`)."""

    ball_speed_mps: float
    """The ball's speed when it had rolled `KICK_MEASURE_M` (its top speed if it never did)."""
    direction_error_rad: float
    """The ball's direction (from where it lay to where it was measured) minus the aim, rad;
    nan where it hardly moved."""
    fell: bool
    """The torso tipped past 53 deg (z up < 0.6) from the kick's request to its end + 0.5 s."""
    aligned: bool
    """The approach reached the striker's tolerances (else it kicked at the timeout)."""
    approach_s: float
    """From the start to the kick's request, s."""
    ball_at_kick_m: tuple[float, float]
    """Where the ball lay in the robot frame when the kick motion started, metres."""
    clamped: int
    stand_wait_s: float = math.nan
    """From the kick's request to its start (the walk finishing its steps), s."""


def kick_from_approach(
    world: MotionWorld,
    rng: np.random.Generator,
    motion: JointMotion | None = None,
    ball_m: tuple[tuple[float, float], tuple[float, float]] = KICK_APPROACH_BALL_M,
) -> KickRun:
    """The striker's kick as the game plays it, on the body alone: the ball `ball_m` ahead,
    an aim drawn within `KICK_APPROACH_AIM_RAD`, the penalty striker's approach
    (`behavior/penalty_striker.py`, on the body's true robot frame and ball: the motion is
    measured here, not the localization) through the walk to the kick pose, then 'kick' asked of
    the joint layer (which lets the walk stand first); `motion` replaces the kick file's."""
    world.reset(draw_disturbance(rng))
    motions = dict(world.motions)
    if motion is not None:
        motions["kick"] = motion
    ctl = JointController(world.nao, motions)
    body = world.body
    noise = SensorNoise()
    tick = world.dt * world.steps_per_tick
    f0 = world.robot_frame()
    (x0, x1), (y0, y1) = ball_m
    world.place_ball(f0, float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)))
    q = world._ball_q
    ball0 = FieldXY(float(world.d.qpos[q]), float(world.d.qpos[q + 1]))
    aim_h = f0[2] + float(rng.uniform(-KICK_APPROACH_AIM_RAD, KICK_APPROACH_AIM_RAD))
    aim = FieldXY(ball0.x + 3.0 * math.cos(aim_h), ball0.y + 3.0 * math.sin(aim_h))
    bx, by = world.kick_ball_m
    sp = world.striker
    clamped0 = body.clamped
    cmd = _controller_cmd("walk")
    t, kick_t = 0.0, math.nan
    aligned = False
    fell = False
    rest: tuple[float, float] | None = None
    at_kick = (math.nan, math.nan)
    started = math.nan
    top, speed, err = 0.0, math.nan, math.nan
    end_t = math.inf
    n = 0
    while t < end_t:
        if math.isnan(kick_t) and n % KICK_DECISION_TICKS == 0:
            ball = FieldXY(float(world.d.qpos[q]), float(world.d.qpos[q + 1]))
            me = Pose2D(*world.robot_frame())
            target = striker.kick_pose(ball, aim, bx, by)
            if striker.aligned(sp, me, target) or t >= sp.kick_timeout_s:
                aligned = t < sp.kick_timeout_s
                kick_t = t
                cmd = _controller_cmd("kick")
            else:
                vx, vy, om = striker.approach_command(sp, me, target)
                step = Pose2D(vx * tick, vy * tick, om * tick)
                cmd = BodyCommand(step, (0.0, 0.0, 0.3), 0.0, 0.0, (), "walk")
        qq, ss = ctl.tick(
            cmd, tick, body.joint_positions(rng, noise), body.imu(rng, noise), body.fsr(rng, noise)
        )
        body.command(qq, ss, tick)
        mujoco.mj_step(world.m, world.d, world.steps_per_tick)
        t += tick
        n += 1
        if math.isnan(kick_t):
            continue
        if world.torso_up_height()[0] < 0.6:
            fell = True
        if rest is None and ctl.playing == "kick":
            rest = (float(world.d.qpos[q]), float(world.d.qpos[q + 1]))
            fx, fy, fyaw = world.robot_frame()
            c, s_ = math.cos(fyaw), math.sin(fyaw)
            dx, dy = rest[0] - fx, rest[1] - fy
            at_kick = (c * dx + s_ * dy, -s_ * dx + c * dy)
            started = t - tick
            end_t = t + motions["kick"].duration_s + 0.5
        if rest is not None and math.isnan(speed):
            v = world.d.qvel[world._ball_v : world._ball_v + 2]
            top = max(top, float(math.hypot(v[0], v[1])))
            px, py = float(world.d.qpos[q]) - rest[0], float(world.d.qpos[q + 1]) - rest[1]
            if math.hypot(px, py) >= KICK_MEASURE_M:
                speed = float(math.hypot(v[0], v[1]))
                err = wrap_angle(math.atan2(py, px) - aim_h)
        if math.isinf(end_t) and t > kick_t + 3.0:
            end_t = t  # the kick never started (the body fell waiting for the walk to stand)
    if math.isnan(speed) and rest is not None:
        px, py = float(world.d.qpos[q]) - rest[0], float(world.d.qpos[q + 1]) - rest[1]
        speed = top
        if math.hypot(px, py) > 0.02:
            err = wrap_angle(math.atan2(py, px) - aim_h)
    return KickRun(
        speed if not math.isnan(speed) else 0.0,
        err,
        fell,
        aligned,
        kick_t,
        at_kick,
        body.clamped - clamped0,
        started - kick_t,
    )


def low_reach(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    geoms: list[int],
    frame: tuple[float, float, float],
    side: str,
    ball_diameter_m: float,
) -> float:
    """How far out from the frame's (x m, y m, yaw rad) x axis on `side` ("left", "right",
    else either) the `geoms` whose lowest point is below the ball's diameter extend, metres
    (bounding spheres of boxes' corners and of capsules' and cylinders' ends and middle)."""
    fx, fy, yaw = frame
    c, s = math.cos(yaw), math.sin(yaw)
    best = 0.0
    for g in geoms:
        size = m.geom_size[g]
        pos = d.geom_xpos[g]
        rot = d.geom_xmat[g].reshape(3, 3)
        typ = int(m.geom_type[g])
        if typ == mujoco.mjtGeom.mjGEOM_BOX:
            signs = np.array([[a, b, e] for a in (-1, 1) for b in (-1, 1) for e in (-1, 1)])
            pts = pos + (signs * size) @ rot.T
            rad = np.zeros(len(pts))
        elif typ in (mujoco.mjtGeom.mjGEOM_CAPSULE, mujoco.mjtGeom.mjGEOM_CYLINDER):
            ax = rot[:, 2] * size[1]
            pts = np.array([pos - ax, pos, pos + ax])
            rad = np.full(3, size[0])
        else:
            pts = np.array([pos])
            rad = np.array([size[0]])
        low = pts[:, 2] - rad < ball_diameter_m
        if not low.any():
            continue
        p, r = pts[low], rad[low]
        y = -s * (p[:, 0] - fx) + c * (p[:, 1] - fy)
        if side == "left":
            v = float(np.max(y + r))
        elif side == "right":
            v = float(np.max(-y + r))
        else:
            v = float(np.max(np.abs(y) + r))
        best = max(best, v)
    return best


def _finite(v: float) -> float | None:
    return round(v, 3) if math.isfinite(v) else None


def _reach_at(reach: list[tuple[float, float]], t: float) -> float:
    best = 0.0
    for ts, r in reach:
        if ts <= t + 1e-9:
            best = max(best, r)
    return best


def _value_at(pairs: list[tuple[float, float]], t: float) -> float:
    """The value of the sample at or last before `t`."""
    v = pairs[0][1]
    for ts, r in pairs:
        if ts <= t + 1e-9:
            v = r
    return v


@dataclass
class MotionFigures:
    runs: int = 0
    successes: int = 0
    reach: list[list[float]] = field(default_factory=list)
    ground: list[float] = field(default_factory=list)
    clamped: int = 0
    duration_s: float = 0.0
    ball_speed: list[float] = field(default_factory=list)
    time_up: list[float] = field(default_factory=list)
    blocks: list[NDArray[np.bool_]] = field(default_factory=list)


def motion_rng(seed: int, name: str) -> np.random.Generator:
    """The random stream of the runs of the motion `name`: by the name (its CRC-32), so that
    a motion's figures do not depend on which other motions run beside it (`--only`)."""
    return np.random.default_rng([seed, zlib.crc32(name.encode())])


def run_motion_bench(
    settings: Settings,
    runs: int,
    seed: int,
    only: tuple[str, ...] = (),
    progress: Callable[[str], None] | None = None,
    walk_m: float = 0.0,
    from_walk: bool = False,
) -> dict[str, object]:
    """Every motion (or those in `only`) `runs` times, the walk over at least `walk_m`; the
    JSON of `goalie bench motions`. `from_walk`: the defence motions start from a walk."""
    world = MotionWorld(settings)
    # fall protection is not benched from a stand (it is a reaction to a fall; not measured)
    names = [n for n in sorted(world.motions) if (not only or n in only) and n != "fall_protect"]
    out: dict[str, object] = {}
    for name in names:
        rng = motion_rng(seed, name)
        if name == "kick":  # from the striker's approach, not from the stand
            out[name] = kick_figures(world, runs, rng, progress)
            continue
        fig = MotionFigures(duration_s=world.motions[name].duration_s)
        for _ in range(runs):
            r = world.run(name, rng, from_walk=from_walk)
            fig.runs += 1
            fig.successes += int(r.success)
            fig.reach.append([v for _, v in r.reach])
            fig.ground.append(r.time_to_ground_s)
            fig.clamped += r.clamped
            fig.ball_speed.append(r.ball_speed_mps)
            fig.time_up.append(r.time_up_s)
            if r.blocks is not None:
                fig.blocks.append(r.blocks)
            if progress is not None:
                progress(name)
        times = [round(i * REACH_SAMPLE_S, 4) for i in range(min(len(x) for x in fig.reach))]
        # the reach a defence can count on: the 10th percentile over the runs at each time
        p10 = [float(np.percentile([x[i] for x in fig.reach], 10)) for i in range(len(times))]
        mono = list(np.maximum.accumulate(p10)) if world.motions[name].falls else p10
        ground = [g for g in fig.ground if math.isfinite(g)]
        entry: dict[str, object] = {
            "reach_m": [[t, round(float(v), 4)] for t, v in zip(times, mono, strict=True)],
            "reach_m_at_0_5s": round(_reach_at(list(zip(times, mono, strict=True)), 0.5), 4),
            "time_to_ground_s": float(np.median(ground)) if ground else None,
            "success_rate": fig.successes / fig.runs,
            "duration_s": fig.duration_s,
            "runs": fig.runs,
            "clamped_targets": fig.clamped,
        }
        if fig.blocks:  # what the probe balls say it blocks (goalie.bench.blocking)
            br, inner = block_reach(fig.blocks, world.ball_d / 2)
            pairs = list(zip(PROBE_TC_S.tolist(), br, strict=True))
            entry["block_reach_m"] = [[t, round(v, 4)] for t, v in pairs]
            entry["block_min_lateral_m"] = round(inner, 4)
            entry["block_reach_m_at_0_5s"] = round(_value_at(pairs, 0.5), 4)
            ext = [run_block_extent(b, 0.5, world.ball_d / 2) for b in fig.blocks]
            entry["block_reach_m_at_0_5s_p10"] = round(float(np.percentile(ext, 10)), 4)
        ups = [v for v in fig.time_up if not math.isnan(v)]
        if ups:  # a get-up: time to upright over all runs (a failed one counts as never)
            entry["time_to_get_up_s"] = _finite(float(np.median(ups)))
            entry["time_to_get_up_p90_s"] = _finite(float(np.percentile(ups, 90)))
        out[name] = entry
    result: dict[str, object] = {
        "motions": out,
        "runs": runs,
        "seed": seed,
        "reach_sample_s": REACH_SAMPLE_S,
        "start": "walk" if from_walk else "stand",
    }
    if not only or "walk" in only:
        result["walk"] = run_walk_bench(world, runs, seed, progress, walk_m)
    if not only or "walk_start" in only:
        result["walk_start"] = run_walk_start_bench(world, max(2, runs // 4), seed)
    starts = get_up_starts(only)
    if starts and any(n.startswith("get_up_") for n in world.motions):
        result["get_up"] = run_get_up_bench(world, runs, seed, progress, starts)
    return result


def kick_figures(
    world: MotionWorld,
    runs: int,
    rng: np.random.Generator,
    progress: Callable[[str], None] | None = None,
) -> dict[str, object]:
    """`runs` kicks from the approach (`kick_from_approach`): the ball's speed (mean, spread,
    10th percentile), its direction error, how often the body stayed on its feet
    (`success_rate`) and how often the approach reached its tolerances."""
    res = []
    for _ in range(runs):
        res.append(kick_from_approach(world, rng))
        if progress is not None:
            progress("kick")
    speed = np.array([r.ball_speed_mps for r in res])
    err = np.degrees([r.direction_error_rad for r in res])
    err = err[np.isfinite(err)]
    at = np.array([r.ball_at_kick_m for r in res])

    def r3(v: float) -> float | None:
        return round(float(v), 3) if math.isfinite(v) else None

    return {
        "start": "approach",
        "runs": runs,
        "duration_s": world.motions["kick"].duration_s,
        "success_rate": float(np.mean([not r.fell for r in res])),
        "ball_speed_mps": r3(float(np.mean(speed))),
        "ball_speed_sd_mps": r3(float(np.std(speed))),
        "ball_speed_p10_mps": r3(float(np.percentile(speed, 10))),
        "ball_speed_min_mps": r3(float(np.min(speed))),
        "direction_error_deg": r3(float(np.mean(err))) if err.size else None,
        "direction_error_sd_deg": r3(float(np.std(err))) if err.size else None,
        "direction_error_abs_p90_deg": (
            r3(float(np.percentile(np.abs(err), 90))) if err.size else None
        ),
        "aligned_rate": float(np.mean([r.aligned for r in res])),
        "approach_s": r3(float(np.median([r.approach_s for r in res]))),
        "stand_wait_s": r3(float(np.nanmedian([r.stand_wait_s for r in res]))),
        "ball_at_kick_m": [r3(float(np.nanmean(at[:, 0]))), r3(float(np.nanmean(at[:, 1])))],
        "time_to_ground_s": None,
        "clamped_targets": int(sum(r.clamped for r in res)),
    }


GET_UP_STARTS = ("dive_left", "dive_right", "plant", "push_front", "push_back")
"""How the body comes to lie before a get-up run: after a real dive or plant, or pushed over
while standing (fall protection catches it) forwards or backwards."""
GET_UP_PUSH_MPS = 1.2
"""The torso's velocity change of a push that knocks the standing body over, m/s."""
GET_UP_STAY_S = 1.0
"""A get-up counts when the body has been upright this long (torso z up > 0.9, origin over
0.26 m)."""
GET_UP_HORIZON_S = 40.0
"""Each run ends this long after 'get_up' was asked, up or not (6 tries fit inside)."""


@dataclass(frozen=True)
class GetUpRun:
    """One get-up: from the request to upright (and staying so), by the keeper's joint-space
    motion layer (IMU side choice, calm-gyro wait and retries included)."""

    time_up_s: float
    """From the 'get_up' request to the first moment of a `GET_UP_STAY_S` upright stretch, s;
    inf: never within `GET_UP_HORIZON_S` or the tries."""
    tries: int
    lay_on: str
    """What the IMU said when the request came ('fallen_back', 'fallen_front', ...)."""


def _controller_cmd(motion: str) -> BodyCommand:
    return BodyCommand(Pose2D(0.0, 0.0, 0.0), (0.0, 0.0, 0.3), 0.0, 0.0, (), motion)


def get_up_once(world: MotionWorld, start: str, rng: np.random.Generator) -> GetUpRun:
    """Lie down as `start` says (seeded disturbances), then ask for 'get_up' and run the
    controller on the body's noisy sensors until it has been up `GET_UP_STAY_S` or gives up."""
    noise = SensorNoise()
    world.reset(draw_disturbance(rng))
    ctl = JointController(world.nao, world.motions)
    body = world.body
    tick = world.dt * world.steps_per_tick

    def run(motion: str, seconds: float, stop: Callable[[float], bool] | None = None) -> float:
        cmd = _controller_cmd(motion)
        t = 0.0
        for _ in range(round(seconds / tick)):
            q, s = ctl.tick(
                cmd,
                tick,
                body.joint_positions(rng, noise),
                body.imu(rng, noise),
                body.fsr(rng, noise),
            )
            body.command(q, s, tick)
            mujoco.mj_step(world.m, world.d, world.steps_per_tick)
            t += tick
            if stop is not None and stop(t):
                return t
        return math.inf

    if start in world.motions:
        run(start, 1.6)
    else:
        v = body.root_vadr
        a = float(rng.normal(0.0, 0.2))  # the push's direction, about straight
        sign = 1.0 if start == "push_front" else -1.0
        world.d.qvel[v] += sign * GET_UP_PUSH_MPS * math.cos(a)
        world.d.qvel[v + 1] += GET_UP_PUSH_MPS * math.sin(a)
        run("stand", 1.6)
    lay_on = ctl.state
    since = [math.inf]

    def up(t: float) -> bool:
        if world.upright():
            since[0] = min(since[0], t)
        else:
            since[0] = math.inf
        gave_up = not ctl.getting_up and ctl.down
        return t - since[0] >= GET_UP_STAY_S or gave_up

    run("get_up", GET_UP_HORIZON_S, up)
    return GetUpRun(since[0], ctl.get_up_tries, lay_on)


def get_up_starts(only: tuple[str, ...]) -> tuple[str, ...]:
    """The get-up section's starts that `--only` asks for: all of `GET_UP_STARTS` for none or
    'get_up', the one START for 'get_up.START' (e.g. 'get_up.plant')."""
    if not only or "get_up" in only:
        return GET_UP_STARTS
    return tuple(s for s in GET_UP_STARTS if f"get_up.{s}" in only)


def run_get_up_bench(
    world: MotionWorld,
    runs: int,
    seed: int,
    progress: Callable[[str], None] | None = None,
    starts: tuple[str, ...] = GET_UP_STARTS,
) -> dict[str, object]:
    """`runs` get-ups from each of `starts` (of `GET_UP_STARTS`): success (up within the
    tries), success within `GET_UP_LIMIT_S` of the request, time to get up, tries, where the
    IMU said it lay. Each start's runs are seeded by its place in `GET_UP_STARTS`, so one start
    alone measures what it does among all."""
    out: dict[str, object] = {}
    for k, start in enumerate(GET_UP_STARTS):
        if start not in starts:
            continue
        rng = np.random.default_rng([seed, 500 + k])
        res = []
        for _ in range(runs):
            res.append(get_up_once(world, start, rng))
            if progress is not None:
                progress("get_up")
        times = [r.time_up_s for r in res]
        lay: dict[str, int] = {}
        for r in res:
            lay[r.lay_on] = lay.get(r.lay_on, 0) + 1
        out[start] = {
            "runs": runs,
            "success_rate": float(np.mean([math.isfinite(t) for t in times])),
            "success_within_5s_rate": float(np.mean([t <= GET_UP_LIMIT_S for t in times])),
            "time_to_get_up_s": _finite(float(np.median(times))),
            "time_to_get_up_p90_s": _finite(float(np.percentile(times, 90))),
            "tries_mean": float(np.mean([r.tries for r in res])),
            "lay_on": lay,
        }
    return out


@dataclass(frozen=True)
class WalkRun:
    """One walk: the speeds reached after the first second (m/s, rad/s), falls, and the
    distance covered: start to end in a straight line (to and from each fall), metres (the
    path of the feet's midpoint would count every step's sway and a turn's shuffle)."""

    vx: float
    vy: float
    vtheta: float
    falls: int
    distance_m: float


def walk_once(
    world: MotionWorld,
    request: tuple[float, float, float],
    seconds: float,
    rng: np.random.Generator,
    push_every_s: float = 2.0,
    push_mps: float = 0.08,
    params: WalkParams | None = None,
) -> WalkRun:
    """Walk with `request` for `seconds` from the stand, pushed on the torso every
    `push_every_s` (a random horizontal velocity change of about `push_mps`); a fall is
    counted, and the body is stood up again where it lies to continue."""
    noise = SensorNoise()
    world.reset(draw_disturbance(rng))
    params = params if params is not None else WalkParams()
    walk = Walk(world.nao, params)
    tick = world.dt * world.steps_per_tick
    q = world.stand.copy()
    q0, _ = walk.tick(tick, None, None, q)
    world.run_still(q0, 0.4)
    walk.request(*request)
    start = world.robot_frame()
    at1 = start
    yaw_total, yaw_at1, last_yaw = 0.0, 0.0, start[2]
    falls = 0
    dist = 0.0
    seg = start  # where the current stretch (to the end or to a fall) began
    n = round(seconds / tick)
    push_ticks = max(1, round(push_every_s / tick))
    one_s = round(1.0 / tick)
    for i in range(1, n + 1):
        if i % push_ticks == 0:
            a = rng.uniform(0, 2 * math.pi)
            v = world.body.root_vadr
            world.d.qvel[v] += push_mps * math.cos(a)
            world.d.qvel[v + 1] += push_mps * math.sin(a)
        qq, _ = walk.tick(tick, world.body.fsr(rng, noise), world.body.imu(rng, noise), q)
        world.body.command(qq, np.ones(len(LOLA_JOINTS)), tick)
        mujoco.mj_step(world.m, world.d, world.steps_per_tick)
        f = world.robot_frame()
        yaw_total += (f[2] - last_yaw + math.pi) % (2 * math.pi) - math.pi
        last_yaw = f[2]
        if i == one_s:
            at1, yaw_at1 = f, yaw_total
        if world.fallen():
            falls += 1
            dist += math.hypot(f[0] - seg[0], f[1] - seg[1])
            x, y, yaw = f
            world.body.place(world.stand, (x, y, yaw))
            walk = Walk(world.nao, params)
            walk.request(*request)
            seg = world.robot_frame()
            last_yaw = seg[2]
    end = world.robot_frame()
    dist += math.hypot(end[0] - seg[0], end[1] - seg[1])
    t = seconds - 1.0
    c, s_ = math.cos(start[2]), math.sin(start[2])
    dx, dy = end[0] - at1[0], end[1] - at1[1]
    return WalkRun(
        (c * dx + s_ * dy) / t, (-s_ * dx + c * dy) / t, (yaw_total - yaw_at1) / t, falls, dist
    )


def poisson_upper95(k: int) -> float:
    """The one-sided 95 % upper bound of a Poisson mean after `k` events (3.0 for none):
    the mean at which k or fewer events have 5 % probability (bisection on the CDF)."""
    lo, hi = 0.0, 10.0 + 3.0 * k

    def cdf(lam: float) -> float:
        term = total = math.exp(-lam)
        for i in range(1, k + 1):
            term *= lam / i
            total += term
        return total

    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if cdf(mid) > 0.05 else (lo, mid)
    return (lo + hi) / 2


WALK_RUN_S = 6.0
"""Each walk run: this long at one requested speed from the stand, seconds."""


WALK_START_S = 1.5
"""How long the walk's start from the stand is followed (`walk_start`), seconds."""
WALK_START_SAMPLE_S = 0.05


def run_walk_start_bench(world: MotionWorld, runs: int, seed: int) -> dict[str, object]:
    """How far the body has moved sideways, from the stand, at each time after the walk is
    asked for its top sideways speed (left and right in turn): the median over `runs` seeded
    runs, [[t s, m], ...]. The decision's model of stepping aside (`goalie.motion.reach.
    walk_reach`) ramps up at once; the joint walk first shifts its weight and plans its first
    step at the speed it has then (next to none), so the body moves late."""
    p = WalkParams()
    rng = np.random.default_rng([seed, 998])
    tick = world.dt * world.steps_per_tick
    n = round(WALK_START_S / tick)
    every = round(WALK_START_SAMPLE_S / tick)
    tracks = []
    for k in range(runs):
        world.reset(draw_disturbance(rng))
        walk = Walk(world.nao, p)
        q0, _ = walk.tick(tick, None, None, world.stand)
        world.run_still(q0, 0.3)
        x0, y0, yaw0 = world.robot_frame()
        walk.request(0.0, p.max_sideways_mps * (1 if k % 2 == 0 else -1), 0.0)
        c, s = math.cos(yaw0), math.sin(yaw0)
        ys = [0.0]
        ones = np.ones(len(LOLA_JOINTS))
        for i in range(1, n + 1):
            fsr, imu = world.body.fsr(None, _NO_NOISE), world.body.imu(None, _NO_NOISE)
            q, _ = walk.tick(tick, fsr, imu, world.stand)
            world.body.command(q, ones, tick)
            mujoco.mj_step(world.m, world.d, world.steps_per_tick)
            if i % every == 0:
                x, y, _ = world.robot_frame()
                ys.append(abs(-s * (x - x0) + c * (y - y0)))
        tracks.append(ys)
    med = np.median(np.array(tracks), axis=0)
    return {
        "sideways_m": [
            [round(i * WALK_START_SAMPLE_S, 4), round(float(v), 4)] for i, v in enumerate(med)
        ],
        "runs": runs,
    }


def run_walk_bench(
    world: MotionWorld,
    runs: int,
    seed: int,
    progress: Callable[[str], None] | None = None,
    min_distance_m: float = 0.0,
) -> dict[str, float]:
    """The walk at its top speed forward, sideways (left and right) and turning, with small
    seeded pushes, `runs` // 4 rounds of the three (more while the distance walked is below
    `min_distance_m`); falls per 100 m over all of it."""
    p = WalkParams()
    rng = np.random.default_rng([seed, 999])
    seconds = WALK_RUN_S
    fwd, side, turn = [], [], []
    falls, dist = 0, 0.0
    k = 0
    rounds = max(1, runs // 4)
    # a walk that gets nowhere ends too: at most a round per 0.3 m asked for
    cap = rounds + math.ceil(min_distance_m / 0.3)
    while k < rounds or (dist < min_distance_m and k < cap):
        for req in (
            (p.max_forward_mps, 0.0, 0.0),
            (0.0, p.max_sideways_mps * (1 if k % 2 == 0 else -1), 0.0),
            (0.0, 0.0, p.max_turn_radps * (1 if k % 2 == 0 else -1)),
        ):
            r = walk_once(world, req, seconds, rng)
            falls += r.falls
            dist += r.distance_m
            if req[0]:
                fwd.append(r.vx)
            elif req[1]:
                side.append(abs(r.vy))
            else:
                turn.append(abs(r.vtheta))
            if progress is not None:
                progress("walk")
        k += 1
    return {
        "forward_mps": float(np.mean(fwd)),
        "sideways_mps": float(np.mean(side)),
        "turn_radps": float(np.mean(turn)),
        "falls_per_100m": falls / max(dist, 1e-9) * 100.0,
        "falls_per_100m_upper95": poisson_upper95(falls) / max(dist, 1e-9) * 100.0,
        "falls": float(falls),
        "distance_m": dist,
        "runs": float(len(fwd) + len(side) + len(turn)),
    }
