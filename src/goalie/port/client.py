"""The keeper on a NAO: `goalie run --backend lola`.

Two processes, no lock held across a cycle:
- **motion** (a thread of the main process, at the LoLA rate): blocks on the next sensor
  message (never on cognition), takes the newest motion request cognition sent (a pipe, polled
  without waiting), ticks the motion engine by 12 ms (by the cycles it did not answer too, when
  it came late: `RuntimeParams.catch_up_cycles`), answers with the actuator message, and
  writes the joint and IMU readings into a shared-memory ring (`HistoryRing`, a sequence-locked
  slot per cycle). When cognition's request is older than `deadline_s` a missed deadline is
  counted and the last request kept; older than `stale_s`, the body stands.
- **cognition** (its own process, so its Python never holds the motion thread's interpreter
  lock; niced below motion): waits for the next upper-camera frame, takes the camera pose at
  its exposure from the ring (interpolated), runs the keeper's agent with the motion status of
  that moment, and sends the request.

Nothing here imports the simulator: the same code runs against a NAO's LoLA and V4L2 cameras
or against `goalie robot-sim`. Every blocking call has a timeout."""

from __future__ import annotations

import bisect
import logging
import math
import select
import socket
import threading
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from goalie.agent import Agent
from goalie.config import Settings
from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.field import FieldDimensions, FieldGeometry
from goalie.geometry.frames import Pose2D, wrap_angle
from goalie.geometry.kinematics import NaoDimensions, torso_from_camera
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.geometry.nao_model import NaoModel, load_nao_model
from goalie.geometry.transforms import Transform3, rot_x, rot_y
from goalie.log.codec import schema_of
from goalie.log.mcap_log import McapLog
from goalie.modeling.body_state import camera_pose, is_fallen
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.motion.joint_engine import JointController
from goalie.perception.image_format import yuyv_to_rgb
from goalie.port import puppet
from goalie.port.camera import CapturedFrame
from goalie.port.decision_timing import DecisionTiming
from goalie.port.lola import (
    CYCLE_S,
    LolaActuators,
    LolaDecoder,
    LolaSensors,
    LolaStream,
    encode_actuators,
    foot_pressure,
    imu_reading,
)
from goalie.port.realtime import set_realtime
from goalie.representations.behavior import HeadRequest, MotionRequest
from goalie.representations.motion import BodyCommand, MotionStatus
from goalie.representations.sensor import (
    CameraFrame,
    FootPressure,
    ImuReading,
    JointAngles,
    SensorFrame,
)

log = logging.getLogger("goalie.lola")
_HY, _HP = LOLA_JOINT_INDEX["HeadYaw"], LOLA_JOINT_INDEX["HeadPitch"]
FALLEN_TILT_RAD = math.radians(45.0)


@dataclass(frozen=True)
class RuntimeParams:
    deadline_s: float = 0.1
    """Cognition's request counts as late (a missed deadline) past this age: three frames."""
    stale_s: float = 0.5
    """Past this age the body stands instead of following the last request."""
    image_every: int = 30
    """Log one camera image in this many frames (30: 1 Hz)."""
    log_particles: int = 100
    """Particles logged per cycle (the first N)."""
    connect_timeout_s: float = 10.0
    seed: int = 0
    cognition_nice: int = 5
    """The cognition process runs this much nicer than motion (motion goes first)."""
    startup_timeout_s: float = 180.0
    """Cognition (a new process: imports, compiled kernels, cameras) must be up by then."""
    motion_rt_priority: int = 10
    """SCHED_FIFO priority of the motion thread (goalie.port.realtime; 0: normal scheduling)."""
    lower_match_s: float = 0.02
    """The lower camera's newest frame joins an upper frame's cycle when exposed within this of
    it (robot-sim renders both at one instant; a NAO's two free-running 30 Hz cameras are at
    most half a period apart), s."""
    catch_up_cycles: int = 4
    """After LoLA cycles left unanswered (a late motion thread), the motion engine and the joint
    layer advance by the cycles since the last answer, at most this many; past it the body held
    its last targets meanwhile and its motions go on from where they stopped."""

    def __post_init__(self) -> None:
        if self.catch_up_cycles < 1:
            raise ValueError(f"catch_up_cycles must be >= 1, got {self.catch_up_cycles}")
        if not 0.0 <= self.lower_match_s < 0.1:
            raise ValueError(f"lower_match_s must be in [0, 0.1), got {self.lower_match_s}")


@dataclass(frozen=True)
class MotionSample:
    """One motion cycle's readings, for the camera pose at an exposure."""

    t: float
    """CLOCK_MONOTONIC at the sensor message, s."""
    episode: int
    head: tuple[float, float]
    """Measured head yaw, pitch, rad."""
    angles: tuple[float, float]
    """IMU roll, pitch, rad."""
    torso_offset_m: tuple[float, float, float]
    """Commanded torso origin in the robot frame, m."""
    odometry: Pose2D
    fallen: bool
    sensors: LolaSensors
    joint_kinematics: bool = False
    """The camera pose comes from the measured joints (a NAO's legs hold the torso), not from
    the commanded torso placement (the simulator's puppet)."""


@dataclass
class RunStats:
    lola_cycles: int = 0
    """Sensor messages answered."""
    lola_late: int = 0
    """Answers sent later than a cycle after their sensor message, plus sensor messages
    skipped because a newer one was already waiting."""
    intervals_ms: list[float] = field(default_factory=list)
    latencies_ms: list[float] = field(default_factory=list)
    cognition_missed: int = 0
    stood_stale: int = 0
    fall_protections: int = 0
    """Falls the joint layer saw outside a motion that falls (it started fall protection)."""
    rejected: Counter[str] = field(default_factory=Counter)
    events: Counter[str] = field(default_factory=Counter)
    t_start: float = 0.0
    t_end: float = 0.0
    realtime: str = "off"
    """The motion thread's scheduling (`goalie.port.realtime.set_realtime`)."""


def _interp(a: float, b: float, f: float) -> float:
    return a + f * (b - a)


def sample_at(history: list[MotionSample], t: float) -> tuple[MotionSample, bool]:
    """The motion state at time `t` from a time-ordered history: linear between the two samples
    around it (angles, torso, odometry), the nearer one's flags; and whether `t` was inside."""
    times = [s.t for s in history]
    i = bisect.bisect_left(times, t)
    if i == 0:
        return history[0], t >= history[0].t
    if i >= len(history):
        return history[-1], False
    a, b = history[i - 1], history[i]
    f = (t - a.t) / (b.t - a.t) if b.t > a.t else 0.0
    near = a if f < 0.5 else b
    oa, ob = a.odometry, b.odometry
    odo = Pose2D(
        _interp(oa.x, ob.x, f),
        _interp(oa.y, ob.y, f),
        wrap_angle(oa.theta + f * wrap_angle(ob.theta - oa.theta)),
    )
    s = MotionSample(
        t,
        near.episode,
        (_interp(a.head[0], b.head[0], f), _interp(a.head[1], b.head[1], f)),
        (_interp(a.angles[0], b.angles[0], f), _interp(a.angles[1], b.angles[1], f)),
        (
            _interp(a.torso_offset_m[0], b.torso_offset_m[0], f),
            _interp(a.torso_offset_m[1], b.torso_offset_m[1], f),
            _interp(a.torso_offset_m[2], b.torso_offset_m[2], f),
        ),
        odo,
        near.fallen,
        near.sensors,
        near.joint_kinematics,
    )
    return s, True


def camera_at(
    dims: NaoDimensions,
    s: MotionSample,
    upper: bool,
    intrinsics: CameraIntrinsics,
    model: NaoModel | None = None,
) -> CameraModel:
    """The camera in the robot frame. A NAO (`s.joint_kinematics`): forward kinematics of the
    measured joints (the head's interpolated) from the lower sole, tilted by the IMU's roll and
    pitch (needs the body `model`). The puppet: its commanded torso placement, the IMU's tilt
    and the measured head angles."""
    if s.joint_kinematics:
        if model is None:
            raise ValueError("a camera pose from the joints needs the NAO's body model")
        q = list(s.sensors.position)
        q[_HY], q[_HP] = s.head
        mount = dims.upper_camera if upper else dims.lower_camera
        return CameraModel(intrinsics, camera_pose(model, tuple(q), *s.angles, mount))
    torso = Transform3(rot_y(s.angles[1]) @ rot_x(s.angles[0]), np.array(s.torso_offset_m))
    return CameraModel(intrinsics, torso @ torso_from_camera(dims, s.head[0], s.head[1], upper))


MOTION_NAMES = (
    "stand",
    "walk",
    "dive_left",
    "dive_right",
    "plant",
    "squat",
    "get_up",
    "kick",
    "fall_protect",
)
"""Motion names the ring can carry (the engine's, by index; unknown ones as 'stand')."""
_NJ = 25
_SLOT = 1 + 13 + 4 + _NJ + 3 + 3 + 2 + 8 + 1 + 1
"""seq, t, episode, head 2, angles 2, torso 3, odometry 3, fallen; status 4; positions;
gyro, accel (keeper sign), angles; fsr; joint kinematics; seq again."""


class HistoryRing:
    """The motion thread's readings in shared memory, one slot per LoLA cycle. A writer fills
    a slot between two equal sequence numbers; a reader that finds them unequal skips the slot
    (it was being rewritten), so no lock is ever held."""

    def __init__(self, ctx: Any, slots: int = 256) -> None:
        self.slots = slots
        self.buf = ctx.RawArray("d", slots * _SLOT)
        self.count = ctx.RawValue("q", 0)

    def write(self, m: MotionSample, status: MotionStatus) -> None:
        n = int(self.count.value)
        base = (n % self.slots) * _SLOT
        s = m.sensors
        imu = imu_reading(s)
        act = MOTION_NAMES.index(status.active) if status.active in MOTION_NAMES else 0
        vals = [
            m.t,
            float(m.episode),
            *m.head,
            *m.angles,
            *m.torso_offset_m,
            m.odometry.x,
            m.odometry.y,
            m.odometry.theta,
            float(m.fallen),
            float(act),
            status.phase_s,
            float(status.done),
            float(status.fallen),
            *s.position,
            *imu.gyro_radps,
            *imu.accel_mps2,
            *imu.angles_rad,
            *s.fsr,
            float(m.joint_kinematics),
        ]
        b = self.buf
        b[base] = float(n)
        b[base + 1 : base + 1 + len(vals)] = vals
        b[base + _SLOT - 1] = float(n)
        self.count.value = n + 1

    def read(self, newest: int | None = None) -> list[tuple[MotionSample, MotionStatus]]:
        """The samples still in the ring, oldest first (the newest `newest` at most)."""
        n = int(self.count.value)
        first = max(0, n - self.slots + 1, n - (newest or self.slots))
        out = []
        for i in range(first, n):
            base = (i % self.slots) * _SLOT
            v = self.buf[base : base + _SLOT]
            if v[0] != float(i) or v[-1] != float(i):
                continue  # being rewritten
            out.append(_unpack_slot(v))
        return out


def _unpack_slot(v: list[float]) -> tuple[MotionSample, MotionStatus]:
    j = 18
    pos = tuple(v[j : j + _NJ])
    j += _NJ
    gyro = (v[j], v[j + 1], v[j + 2])
    acc = (v[j + 3], v[j + 4], v[j + 5])
    ang = (v[j + 6], v[j + 7])
    fsr = tuple(v[j + 8 : j + 16])
    sensors = _RingSensors(pos, ImuReading(gyro, acc, ang), fsr)
    m = MotionSample(
        v[1],
        int(v[2]),
        (v[3], v[4]),
        (v[5], v[6]),
        (v[7], v[8], v[9]),
        Pose2D(v[10], v[11], v[12]),
        bool(v[13]),
        sensors,  # type: ignore[arg-type]
        bool(v[j + 16]),
    )
    status = MotionStatus(MOTION_NAMES[int(v[14])], v[15], bool(v[16]), bool(v[17]))
    return m, status


@dataclass(frozen=True)
class _RingSensors:
    """What the cognition side needs of a sensor message (from the ring)."""

    position: tuple[float, ...]
    imu: ImuReading
    fsr: tuple[float, ...]


class MotionSide:
    """The main process: the LoLA connection and the motion thread."""

    def __init__(self, settings: Settings, socket_path: str, params: RuntimeParams) -> None:
        self.path = socket_path
        self.p = params
        robot = settings.load(NaoDimensions, "robot")
        self.motion = MotionEngine(settings.load(MotionParams, MotionEngine.NAME), robot)
        self.joints = JointController(load_nao_model())
        """A NAO's joint-space motion layer (walk, joint motions, fall protection, get-ups);
        the puppet takes the motion engine's 14 joints and `SIM_BODY_KEY` instead."""
        self.stats = RunStats()
        self.stop = threading.Event()
        self.episode_done = -1
        self.t0 = time.monotonic()
        self.mcap: McapLog | None = None
        self.cognition_ready = threading.Event()
        self.cognition_error: str | None = None
        self.cognition_stats: dict[str, Any] = {}
        # the motion thread's own state between cycles
        self._positions = puppet.default_positions()
        self._stiffness: tuple[float, ...] = (1.0,) * len(self._positions)
        self._last_t: float | None = None
        self._req: tuple[float, MotionRequest, HeadRequest] | None = None
        self._req_seen: tuple[float, MotionRequest, HeadRequest] | None = None
        self._last_missed_at = 0.0
        self._cmd: BodyCommand | None = None

    def connect(self) -> socket.socket:
        end = time.monotonic() + self.p.connect_timeout_s
        while True:
            s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
            try:
                s.connect(self.path)
                return s
            except OSError as e:
                s.close()
                if time.monotonic() >= end or self.stop.is_set():
                    raise ConnectionError(
                        f"no LoLA at {self.path}: {e.strerror or e}"
                        " (on a NAO: is lola running? here: start `goalie robot-sim`)"
                    ) from None
                time.sleep(0.01)

    def motion_loop(self, conn: socket.socket, ring: HistoryRing, pipe: Any) -> None:
        """Until stopped or LoLA closes: each sensor message answered (`answer`), then its
        readings recorded (`record`, after the answer: the cycle's latency first)."""
        st = self.stats
        st.realtime = set_realtime(self.p.motion_rt_priority)
        stream = LolaStream()
        dec = LolaDecoder()
        conn.setblocking(False)
        while not self.stop.is_set():
            r, _, _ = select.select([conn], [], [], 0.5)
            if not r:
                st.events["lola_silent_0_5s"] += 1
                continue
            try:
                data = conn.recv(65536)
            except BlockingIOError:
                continue
            except OSError:
                data = b""
            if not data:
                st.events["lola_socket_closed"] += 1
                log.warning("LoLA socket closed")
                self.stop.set()
                break
            t = time.monotonic()
            msgs = [m for m in (dec.decode(o) for o in stream.feed(data)) if m is not None]
            for k, v in (stream.rejected + dec.rejected).items():
                st.rejected[k] += v
            stream.rejected.clear()
            dec.rejected.clear()
            if not msgs:
                continue  # nothing valid (or half a message): wait for the next one
            act = self.answer(msgs, t, pipe)
            try:
                conn.sendall(encode_actuators(act))
            except BlockingIOError:
                st.rejected["lola_send_would_block"] += 1
            except OSError:
                st.events["lola_socket_closed"] += 1
                self.stop.set()
                break
            lat = time.monotonic() - t
            st.latencies_ms.append(lat * 1000.0)
            if lat > CYCLE_S:
                st.lola_late += 1
            self.record(t, msgs[-1], act, ring)

    def answer(self, msgs: list[LolaSensors], t: float, pipe: Any) -> LolaActuators:
        """The actuator answer to the newest of `msgs` (the sensor messages that came in
        together, oldest first; received at CLOCK_MONOTONIC `t`): cognition's messages taken
        from `pipe` without waiting, the motion engine and the body's joint layer ticked."""
        st = self.stats
        st.lola_late += len(msgs) - 1  # only the newest is answered
        s = msgs[-1]
        if self._last_t is not None:
            st.intervals_ms.append((t - self._last_t) * 1000.0)
        self._last_t = t
        self._take_cognition(pipe, t)
        # The cycles not answered passed for the body: the motions advance by them (up to
        # `catch_up_cycles`), and the tilt and fall state follow each of their IMU readings.
        # Ticked 12 ms an answer, a motion thread answering every third cycle walked at a third
        # of the walk's timing and integrated a third of the gyro: the body tipped over sideways
        # while the fall detector read a third of its roll.
        if not s.is_puppet:
            for m in msgs[:-1]:
                self.joints.observe(imu_reading(m), CYCLE_S)
        dt = min(len(msgs), self.p.catch_up_cycles) * CYCLE_S
        self._resolve_walk_limits(s)
        cmd = self.motion.tick(dt)
        body = None
        episode = None
        if s.is_puppet:
            self._positions = puppet.to_lola(cmd.joints, self._positions)
            self._stiffness = (1.0,) * len(self._positions)
            d = cmd.base_delta
            body = (
                float(self.episode_done),
                d.x,
                d.y,
                d.theta,
                *cmd.torso_offset_m,
                cmd.torso_roll_rad,
                cmd.torso_pitch_rad,
            )
        else:
            protections = self.joints.protections
            targets, stiff = self.joints.tick(
                cmd, dt, np.asarray(s.position), imu_reading(s), foot_pressure(s), CYCLE_S
            )
            st.fall_protections += self.joints.protections - protections
            self._positions, self._stiffness = targets.tolist(), tuple(stiff.tolist())
            # the keeper sees what the joint layer plays and its odometry
            self.motion.follow(self.joints.status(), self.joints.odometry_step)
            if s.is_simulated:
                episode = self.episode_done
        self._cmd = cmd
        st.lola_cycles += 1
        return LolaActuators(
            tuple(self._positions), self._stiffness, sim_body=body, sim_episode=episode
        )

    def _resolve_walk_limits(self, s: LolaSensors) -> None:
        """`motion.walk_limits` 'auto' by the body LoLA names: a NAO's (the joint-space walk's
        limits, as the in-process keeper of the dynamic body has them), else the puppet's own.
        Left 'auto', the engine clipped each speed alone to the puppet's limits: behind LoLA the
        dynamic NAO walked and turned otherwise than in process."""
        mp = self.motion.params
        if mp.walk_limits == "auto":
            self.motion.params = replace(mp, walk_limits="own" if s.is_puppet else "joint_walk")

    def _take_cognition(self, pipe: Any, t: float) -> None:
        """Cognition's messages (requests, placements: the motion engine starts over), then
        the request the motion engine follows: the newest; past `deadline_s` a missed deadline
        is counted and it goes on; past `stale_s` the body stands."""
        st = self.stats
        while pipe.poll():
            try:
                msg = pipe.recv()
            except (EOFError, OSError):
                st.events["cognition_gone"] += 1
                self.stop.set()
                break
            if msg[0] == "request":
                self._req = (msg[1], msg[2], msg[3])
            elif msg[0] == "reset" and msg[1] != self.episode_done:
                self.motion.reset()
                self.joints.reset()
                self._req = self._req_seen = None
                self.episode_done = msg[1]
            elif msg[0] == "stats":
                self.cognition_stats = msg[1]
            elif msg[0] == "ready":
                self.cognition_ready.set()
            elif msg[0] == "error":
                self.cognition_error = msg[1]
                self.stop.set()
        req = self._req
        if req is None:
            return
        age = t - req[0]
        if age > self.p.stale_s:
            if self.motion.request.kind != "stand" or req is not self._req_seen:
                st.stood_stale += 1
                self.motion.set_request(MotionRequest(), self.motion.head_request)
            self._req_seen = req
        else:
            if age > self.p.deadline_s and t - self._last_missed_at > self.p.deadline_s:
                st.cognition_missed += 1
                self._last_missed_at = t
            if req is not self._req_seen:
                self.motion.set_request(req[1], req[2])
                self._req_seen = req

    def record(self, t: float, s: LolaSensors, act: LolaActuators, ring: HistoryRing) -> None:
        """The answered cycle's readings into the ring, the answer with them into the log."""
        cmd = self._cmd
        assert cmd is not None
        status = self.motion.status()
        roll, pitch = s.angles
        tilted = abs(roll) > FALLEN_TILT_RAD or abs(pitch) > FALLEN_TILT_RAD
        if not s.is_puppet:
            tilted = tilted or is_fallen(self.joints.state)
        sample = MotionSample(
            t,
            self.episode_done,
            (s.position[_HY], s.position[_HP]),
            s.angles,
            cmd.torso_offset_m,
            self.motion.odometry,
            status.fallen or tilted,
            s,
            not s.is_puppet,
        )
        ring.write(sample, status)
        if self.mcap is not None:
            ns = int((t - self.t0) * 1e9)
            self.mcap.put("/lola/sensors", ns, s)
            self.mcap.put(
                "/lola/actuators",
                ns,
                {
                    "position": list(act.position),
                    "stiffness": list(act.stiffness),
                    "sim_body": act.sim_body,
                    "sim_episode": act.sim_episode,
                    "motion": status.active,
                },
            )


@dataclass(frozen=True)
class CognitionConfig:
    """What the cognition process is started with (picklable)."""

    settings: Settings
    socket_path: str
    camera: str
    params: RuntimeParams
    log_dir: str | None
    log_limits: Any
    t0: float


class CognitionSide:
    """The cognition process: cameras, the agent, the cycle's log."""

    def __init__(
        self,
        cfg: CognitionConfig,
        ring: HistoryRing,
        pipe: Any,
        cameras: tuple[Any, Any, Any] | None = None,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        """`cameras` (upper, lower, owner to close): else opened from `cfg`; `clock`: the
        CLOCK_MONOTONIC reading (the lockstep pairing's simulated time instead)."""
        from goalie.perception.pipeline import VisionPerception
        from goalie.port.camera import open_cameras

        self.cfg = cfg
        self.p = cfg.params
        self.ring = ring
        self.pipe = pipe
        settings = cfg.settings
        self.field = FieldGeometry(settings.load(FieldDimensions, "field"))
        self.robot = settings.load(NaoDimensions, "robot")
        start = Pose2D(self.field.own_goal_line_x + 0.25, 0.0, 0.0)
        vision = VisionPerception.from_settings(settings, self.field)
        self.agent = Agent(
            settings, self.field, self.robot, vision, start, np.random.default_rng([self.p.seed, 0])
        )
        uc, lc = self.robot.upper_camera, self.robot.lower_camera
        self.k_upper = CameraIntrinsics.from_fov(uc.width, uc.height, uc.vfov_rad)
        self.k_lower = CameraIntrinsics.from_fov(lc.width, lc.height, lc.vfov_rad)
        self.body_model = load_nao_model()
        self.stats: Counter[str] = Counter()
        self.episode = -1
        self.t0 = cfg.t0
        self.status = MotionStatus("stand", 0.0, True, False)
        self._lower_used: CapturedFrame | None = None
        """The lower camera's frame the newest cycle's vision was given (the log keeps it)."""
        self.mcap: McapLog | None = None
        if cfg.log_dir is not None:
            from goalie.log.keeper_log import declare_keeper_channels

            self.mcap = McapLog(Path(cfg.log_dir), cfg.log_limits, prefix="cognition")
            declare_keeper_channels(self.mcap)
        reads_lower = bool(getattr(vision, "reads_lower_camera", True))
        if cameras is None:
            cameras = open_cameras(cfg.socket_path, cfg.camera, reads_lower)
        self.upper, self.lower, self.cams = cameras
        self.clock = clock
        self.frames = 0
        self.t_first: float | None = None
        self.tally_first: tuple[int, int, int] | None = None
        self.tally: tuple[int, int, int] | None = None
        self.timing = DecisionTiming(CYCLE_S)
        self.latencies_s: list[float] = []
        """The decision latency each cycle's frame told the policy (`decision_latency_s`)."""

    def _placement(self, f: CapturedFrame) -> None:
        """A new simulator placement: reset the agent as the in-process simulator does at a
        shot's start, and tell the motion thread."""
        self.episode = f.episode
        start = Pose2D(*f.start_pose)
        rng_seed = [self.p.seed, f.episode]
        self.agent.localization.rng = np.random.default_rng(rng_seed)
        self.agent.reset(start)
        self.timing.reset_period()
        self.pipe.send(("reset", f.episode))
        if self.mcap is not None:
            from goalie.log.keeper_log import log_reset

            log_reset(self.mcap, f.exposure_s - self.t0, f.episode, start, rng_seed)
        self.stats["placements"] += 1

    def loop(self, stop: Any, deadline: float | None) -> None:
        st = self.stats
        while not stop.is_set() and (deadline is None or time.monotonic() < deadline):
            f = self.upper.read(0.5)
            if f is None:
                st["camera_timeouts"] += 1
                if getattr(self.upper, "closed", False):
                    st["camera_closed"] += 1
                    stop.wait(0.5)
                continue
            # The motion thread resets within a cycle of a placement; until then the frame
            # has no history of its episode.
            end = time.monotonic() + 0.1
            while not self.handle(f):
                if time.monotonic() >= end:
                    st["reset_not_acknowledged"] += 1
                    break
                time.sleep(0.003)
        if self.t_first is not None:
            st["active_ms"] = int((time.monotonic() - self.t_first) * 1000)

    def handle(self, f: CapturedFrame) -> bool:
        """One upper-camera frame: a placement it names, the camera pose at its exposure, the
        agent's cycle, the request to the motion thread. False: the motion thread has not yet
        written a sample of the frame's episode (nothing done but the placement; try again)."""
        st = self.stats
        if f.tally is not None:
            self.tally_first = self.tally_first or f.tally
            self.tally = f.tally
        if f.episode >= 0 and f.episode != self.episode:
            self._placement(f)
        hist = self.ring.read()
        if f.episode >= 0:
            hist = [h for h in hist if h[0].episode == f.episode]
            if not hist:
                return False
        if not hist:
            st["no_motion_history"] += 1
            return True
        samples = [h[0] for h in hist]
        ms, inside = sample_at(samples, f.exposure_s)
        if not inside:
            st["pose_outside_history"] += 1
        # The status of the newest cycle (what the motion engine is doing now).
        self.status = hist[-1][1]
        started = self.clock()
        frame = self._sensor_frame(f, ms, started, samples)
        self.latencies_s.append(frame.decision_latency_s)
        rec = self.agent.cycle(frame, motion=self.status)
        done = self.clock()
        self.pipe.send(("request", done, rec.behavior.motion, rec.behavior.head))
        self.timing.cycle_done(f.exposure_s, started, done)
        st["cognition_cycles"] += 1
        if self.t_first is None:
            self.t_first = self.clock()
            st["startup_ms"] = int((self.t_first - self.t0) * 1000)
        if self.mcap is not None:
            self._log_cycle(f, frame, rec, self.frames % self.p.image_every == 0)
        self.frames += 1
        return True

    def close(self) -> dict[str, Any]:
        self.cams.close()
        out: dict[str, Any] = dict(self.stats)
        out["cameras"] = {"upper": dict(self.upper.stats), "lower": dict(self.lower.stats)}
        out["tally_first"] = self.tally_first
        out["tally"] = self.tally
        if self.latencies_s:
            q = np.percentile(self.latencies_s, [10, 50, 90])
            out["decision_latency_s"] = {"p10": float(q[0]), "p50": float(q[1]), "p90": float(q[2])}
        if self.mcap is not None:
            self.mcap.close()
            out["log"] = {
                "files": [str(p) for p in self.mcap.files],
                "bytes": self.mcap.total_bytes() + self.mcap.bytes_deleted,
                "stats": dict(self.mcap.stats),
                "error": self.mcap.error,
            }
        return out

    def _sensor_frame(
        self, f: CapturedFrame, ms: MotionSample, now: float, history: list[MotionSample]
    ) -> SensorFrame:
        t = f.exposure_s - self.t0
        cam = camera_at(self.robot, ms, True, self.k_upper, self.body_model)
        low = camera_at(self.robot, ms, False, self.k_lower, self.body_model)
        lf = self.lower.latest()
        lower = None
        self._lower_used = None
        # The lower frame of the same moment only, posed at its own exposure. Any lower frame
        # of the last 0.1 s was taken before, with the upper one's camera pose: the previous
        # one (robot-sim's lower frame came after the upper one it was rendered with), a ball
        # 0.1 m behind where it was, as seen now.
        if lf is not None and abs(lf.exposure_s - f.exposure_s) <= self.p.lower_match_s:
            lcam = low
            if lf.exposure_s != f.exposure_s:
                ml = sample_at(history, lf.exposure_s)[0]
                lcam = camera_at(self.robot, ml, False, self.k_lower, self.body_model)
            tl = lf.exposure_s - self.t0
            lower = CameraFrame(yuyv_to_rgb(lf.image), lcam, tl, "rgb", "lower")
            self._lower_used = lf
        elif lf is not None:
            self.stats["lower_frame_not_matched"] += 1
        s: Any = ms.sensors
        fsr = s.fsr
        return SensorFrame(
            time_s=t,
            joints=JointAngles(ms.head[0], ms.head[1]),
            camera=CameraFrame(yuyv_to_rgb(f.image), cam, t, "rgb", "upper"),
            camera_model=cam,
            odometry=ms.odometry,
            fallen=ms.fallen,
            lower_camera_model=low,
            lower_camera=lower,
            joint_positions_rad=s.position,
            imu=s.imu,
            fsr=FootPressure(tuple(fsr[:4]), tuple(fsr[4:8])),
            decision_latency_s=self.timing.latency_s(f.exposure_s, now),
            frame_period_s=self.timing.period_s(),
        )

    def _log_cycle(self, f: CapturedFrame, frame: SensorFrame, rec: Any, image: bool) -> None:
        from goalie.log.keeper_log import log_cycle

        assert self.mcap is not None
        images: list[tuple[str, Any, float]] = []
        if image:
            images.append(("upper", f.image, f.exposure_s))
            lf = self._lower_used  # not the newest: one may arrive before the log writes
            if lf is not None:
                images.append(("lower", lf.image, lf.exposure_s))
        parts = self.agent.localization.particles[: self.p.log_particles]
        log_cycle(self.mcap, frame, self.status, f.episode, rec, parts, tuple(images))


def cognition_main(
    cfg: CognitionConfig, ring: HistoryRing, pipe: Any, stop: Any, deadline: float | None
) -> None:
    """The cognition process's entry point: reports 'ready' or 'error', runs, sends its stats."""
    import contextlib
    import os

    with contextlib.suppress(OSError):
        os.nice(cfg.params.cognition_nice)
    try:
        side = CognitionSide(cfg, ring, pipe)
    except Exception as e:  # CameraUnavailable, config errors: one line for the user
        pipe.send(("error", f"{e}"))
        return
    pipe.send(("ready",))
    try:
        side.loop(stop, deadline)
    except Exception as e:
        log.exception("cognition failed")
        pipe.send(("error", f"cognition: {type(e).__name__}: {e}"))
    finally:
        pipe.send(("stats", side.close()))


class KeeperRuntime:
    """Starts both sides and collects their figures."""

    def __init__(
        self,
        settings: Settings,
        socket_path: str,
        camera: str,
        params: RuntimeParams,
        log_dir: str | None = None,
        log_limits: Any = None,
    ) -> None:
        import multiprocessing as mp

        self.ctx = mp.get_context("spawn")
        self.settings = settings
        self.path = socket_path
        self.camera = camera
        self.p = params
        self.log_dir = log_dir
        self.log_limits = log_limits
        self.motion = MotionSide(settings, socket_path, params)
        self.stop = self.motion.stop
        self.error: str | None = None
        self.cognition_stats: dict[str, Any] = {}

    def run(self, duration_s: float | None, on_ready: Any = None) -> RunStats:
        ms = self.motion
        ring = HistoryRing(self.ctx)
        mine, theirs = self.ctx.Pipe()
        cstop = self.ctx.Event()
        conn = ms.connect()
        ms.t0 = time.monotonic()
        if self.log_dir is not None:
            ms.mcap = McapLog(Path(self.log_dir), self.log_limits, prefix="motion")
            ms.mcap.channel("/lola/sensors", schema_of(LolaSensors))
        # LoLA sends from the connection on: the motion thread answers from the first message
        # (starting the cognition process first left LoLA's first 0.1-0.2 s unanswered).
        motion = threading.Thread(
            target=self._guard, args=(ms.motion_loop, conn, ring, mine), name="motion"
        )
        motion.start()
        cfg = CognitionConfig(
            self.settings, self.path, self.camera, self.p, self.log_dir, self.log_limits, ms.t0
        )
        proc = self.ctx.Process(
            target=cognition_main, args=(cfg, ring, theirs, cstop, None), daemon=True
        )
        try:
            proc.start()
        except BaseException:
            self.stop.set()
            motion.join(timeout=2.0)
            conn.close()
            raise
        try:
            # The motion thread answers LoLA (standing) while cognition starts; the run's
            # duration counts from cognition's first breath.
            end_wait = time.monotonic() + self.p.startup_timeout_s
            while not (ms.cognition_ready.is_set() or self.stop.is_set()):
                if time.monotonic() > end_wait or not proc.is_alive():
                    self.error = "cognition did not start in time"
                    self.stop.set()
                    break
                ms.cognition_ready.wait(0.2)
            ms.stats.t_start = time.monotonic()
            deadline = None if duration_s is None else ms.stats.t_start + duration_s
            while not self.stop.is_set():
                left = 0.5 if deadline is None else min(0.5, deadline - time.monotonic())
                if left <= 0:
                    break
                self.stop.wait(left)
                if not proc.is_alive() and not self.stop.is_set():
                    self.stop.set()
        finally:
            ms.stats.t_end = time.monotonic()
            cstop.set()
            proc.join(timeout=10.0)
            self.stop.set()
            motion.join(timeout=2.0)
            conn.close()  # at once: LoLA's cycles after the motion thread are not answered
            # Whatever the cognition process sent last (its stats) is still in the pipe.
            while mine.poll(0.2):
                try:
                    msg = mine.recv()
                except (EOFError, OSError):
                    break
                if msg[0] == "stats":
                    ms.cognition_stats = msg[1]
                elif msg[0] == "error":
                    self.error = msg[1]
            if proc.is_alive():
                proc.terminate()
            if ms.mcap is not None:
                ms.mcap.close()
        self.cognition_stats = ms.cognition_stats
        if ms.cognition_error is not None:
            self.error = ms.cognition_error
        if self.error is None:
            self.error = getattr(self, "_thread_error", None)
        if self.error is not None:
            raise RuntimeError(self.error)
        return ms.stats

    def _guard(self, fn: Any, *args: Any) -> None:
        try:
            fn(*args)
        except Exception as e:  # a bug must stop the run, not leave one thread running
            self._thread_error = f"motion thread: {type(e).__name__}: {e}"
            log.exception("motion thread failed")
            self.stop.set()


def summary(stats: RunStats, cognition: dict[str, Any]) -> dict[str, Any]:
    """The run's figures (`goalie run --backend lola --json`): the motion thread's `stats` and
    the stats the cognition process sent at its end (`KeeperRuntime.cognition_stats`): its
    cycles and rate (from its first frame: the process's start-up is not its rate), camera
    timeouts and the scoreboard robot-sim stamps on its frames (shots, saves and goals during
    the run; 0 on a robot)."""
    dur = max(1e-9, stats.t_end - stats.t_start)
    iv = np.array(stats.intervals_ms) if stats.intervals_ms else np.zeros(1)
    lat = np.array(stats.latencies_ms) if stats.latencies_ms else np.zeros(1)
    jitter = np.abs(iv - CYCLE_S * 1000.0)
    cycles = int(cognition.get("cognition_cycles", 0))
    active_s = float(cognition.get("active_ms", 0)) / 1000.0
    first, last = cognition.get("tally_first"), cognition.get("tally")
    shots, saves, goals = (last[i] - first[i] for i in range(3)) if first and last else (0, 0, 0)
    return {
        "duration_s": dur,
        "lola_cycles": stats.lola_cycles,
        "lola_late": stats.lola_late,
        "lola_in_time_fraction": (stats.lola_cycles - stats.lola_late) / stats.lola_cycles
        if stats.lola_cycles
        else 0.0,
        "motion_jitter_p99_ms": float(np.percentile(jitter, 99)),
        "motion_jitter_p50_ms": float(np.percentile(jitter, 50)),
        "answer_latency_p99_ms": float(np.percentile(lat, 99)),
        "cognition_hz": cycles / active_s if active_s > 0 else 0.0,
        "cognition_cycles": cycles,
        "cognition_startup_s": float(cognition.get("startup_ms", 0)) / 1000.0,
        "decision_latency_s": cognition.get("decision_latency_s"),
        "cognition_missed": stats.cognition_missed,
        "stood_after_stale_request": stats.stood_stale,
        "fall_protections": stats.fall_protections,
        "camera_timeouts": int(cognition.get("camera_timeouts", 0)),
        "shots": shots,
        "saves": saves,
        "goals": goals,
        "rejected": dict(stats.rejected),
        "events": dict(stats.events),
        "motion_realtime": stats.realtime,
    }
