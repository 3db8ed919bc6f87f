"""The keeper behind LoLA against robot-sim in lockstep: simulated time, no socket, no threads.

The keeper's own LoLA-side code runs as on the robot: the motion thread's per-message handling
(`MotionSide.answer`, `record`, the history ring), cognition's per-frame handling
(`CognitionSide.handle`: placements, the camera pose at exposure from the joint and IMU
history, the agent's cycle, the latency estimate), the messages between them; robot-sim's
dynamic NAO is driven by `RobotSim.lockstep` one LoLA cycle at a time. Only the clock is
simulated: a camera frame every `frame_cycles` LoLA cycles, each handled `latency_s` after its
exposure (delivery and computation take no other time), its request taken by the motion
thread's next cycle. So a run is deterministic, whatever the host's load, and compares shot by
shot with the in-process simulator at the same timing (`sim.cycle_steps`,
`sim.decision_latency_s`); what differs then is the interface, not real time.

Percepts come from the oracle on the simulator's truth at the frame's exposure (the features
tier; `pixels=True`: the NAO camera model's rendered images through the keeper's vision)."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from goalie.config import Settings
from goalie.port.camera import CapturedFrame
from goalie.port.client import (
    CognitionConfig,
    CognitionSide,
    HistoryRing,
    MotionSide,
    RuntimeParams,
)
from goalie.port.lola import (
    CYCLE_S,
    LolaActuators,
    LolaStream,
    actuators_from_map,
    decode_sensors,
    encode_actuators,
    encode_sensors,
)
from goalie.port.robot_sim import RobotSim
from goalie.representations.perception import Percepts
from goalie.representations.sensor import GroundTruth, SensorFrame
from goalie.sim.oracle import OracleParams, OraclePerception
from goalie.sim.session import World


@dataclass(frozen=True)
class CycleTrace:
    """One cognition cycle of a shot, for comparing runs (times from the shot's placement)."""

    t_s: float
    """Simulator time of the frame's exposure, s."""
    ball: tuple[float, float] | None
    """The ball model's field position, m (None: no ball)."""
    pose: tuple[float, float, float]
    """The pose estimate, m, m, rad."""
    motion: str
    """The motion request's kind."""
    active: str
    """What the motion layer played (the status the cycle saw)."""
    true_ball: tuple[float, float]
    """The ball's true field position at the exposure, m."""
    true_pose: tuple[float, float, float]
    """The keeper's true pose at the exposure, m, m, rad."""
    latency_s: float
    """The decision latency the cycle's frame told the policy, s."""
    period_s: float
    """... and the frame period, s."""
    crossing: tuple[float, float, float] | None
    """The shot prediction: crossing y (m), its std (m), time to cross (s); None: no crossing."""
    trace: tuple[str, ...]
    """The behaviour's option trace."""


@dataclass
class ShotTrace:
    seed: int
    outcome: str = ""
    touched: bool = False
    kick_s: float = math.nan
    """Simulator time of the kick, s."""
    cycles: list[CycleTrace] = field(default_factory=list)
    motions: list[tuple[float, str]] = field(default_factory=list)
    """(simulator time s, name) each time what the joint layer plays changed."""


class _TimedPipe:
    """Both ends of cognition's pipe in one process: what cognition sends, the motion side
    receives at its next cycle."""

    def __init__(self) -> None:
        self.msgs: list[tuple[Any, ...]] = []

    def send(self, msg: tuple[Any, ...]) -> None:
        self.msgs.append(msg)

    def poll(self, timeout: float = 0.0) -> bool:
        return bool(self.msgs)

    def recv(self) -> tuple[Any, ...]:
        return self.msgs.pop(0)


class _LowerCamera:
    """The lower camera: the frame taken with the upper one (None: not read, or the features
    tier)."""

    def __init__(self) -> None:
        self.frame: CapturedFrame | None = None
        self.stats: dict[str, int] = {}

    def latest(self) -> CapturedFrame | None:
        return self.frame

    def close(self) -> None:
        pass


class _TruthOracle:
    """The oracle's percepts on the simulator's truth at the frame's exposure (the LoLA side's
    frame carries none: a robot has no truth)."""

    CONTRACT = OraclePerception.CONTRACT
    reads_lower_camera = False

    def __init__(self, oracle: OraclePerception, truth: Callable[[float], GroundTruth]) -> None:
        self.oracle = oracle
        self.truth = truth

    def step(self, frame: SensorFrame) -> Percepts:
        return self.oracle.step(replace(frame, truth=self.truth(frame.time_s)))

    def reset(self) -> None:
        self.oracle.reset()


class _Cognition(CognitionSide):
    """Cognition with the in-process session's random streams at each placement (so that the
    two runs draw alike while they see alike)."""

    oracle: OraclePerception | None
    seeds: dict[int, int]
    """The shot seed of each placement (episode)."""

    def _placement(self, f: CapturedFrame) -> None:
        super()._placement(f)
        seed = self.seeds[f.episode]
        self.agent.localization.rng = np.random.default_rng([seed, 2])
        if self.oracle is not None:
            self.oracle.rng = np.random.default_rng([seed, 1])


def run_lockstep(
    world: World,
    shots: int,
    seed: int = 0,
    frame_cycles: int = 5,
    latency_s: float = 0.083,
    pixels: bool = False,
    params: RuntimeParams | None = None,
    jitter: Callable[[int], tuple[float, bool]] | None = None,
    lower_lag: int = 0,
    render_copy: bool = False,
) -> list[ShotTrace]:
    """`shots` of robot-sim's shots (`goalie sim --shots N --seed S`'s) played by the keeper's
    LoLA side in lockstep: a frame every `frame_cycles` LoLA cycles, handled `latency_s` after
    its exposure (rounded to whole cycles; the keeper is told its estimate, as on the robot).
    `jitter(frame)`: that frame's latency instead and whether it is dropped (a real-time run's
    spread, drawn by the caller); a frame is never handled before an earlier one. `lower_lag`:
    the lower camera's frame beside an upper one is from this many frames before (a camera
    reader that took the lower frame before the one of the same instant had come in).
    `render_copy`: the frames rendered as robot-sim's camera process renders them, on a
    simulator of its own posed from each frame's physics state."""
    if frame_cycles < 1 or latency_s < 0.0:
        raise ValueError("frame_cycles must be >= 1 and latency_s >= 0")
    settings: Settings = world.settings
    d = tempfile.mkdtemp(prefix="goalie-lockstep-")
    rs = RobotSim(world, os.path.join(d, "robocup"), seed=seed, cameras=False)
    p = params or RuntimeParams(seed=seed)
    side = MotionSide(settings, "unused", p)
    ring = HistoryRing(mp.get_context("spawn"), slots=256)
    pipe = _TimedPipe()
    now = [0.0]
    cfg = CognitionConfig(settings, "unused", "none", p, None, None, 0.0)
    cams: Any = None
    cam_sim: Any = None
    if pixels:
        from goalie.sim.episode import begin_scene_episode, camera_rng
        from goalie.sim.nao_camera import NaoCameras

        if rs.sim.scene is None:
            raise ValueError("the pixels tier needs the realistic world (sim.world)")
        cam_sim = rs.sim
        if render_copy:
            from goalie.sim.bodies import make_simulator

            cam_sim = make_simulator(
                world.field, world.robot, world.sim_params, realism=world.world_params
            )
        assert cam_sim.scene is not None
        cams = NaoCameras(cam_sim, cam_sim.scene.params)
    lower = _LowerCamera()
    cog = _Cognition(cfg, ring, pipe, (None, lower, lower), clock=lambda: now[0])
    cog.oracle = None
    reads_lower = bool(getattr(cog.agent.perception, "reads_lower_camera", True))
    truths: dict[float, GroundTruth] = {}
    sim_t: list[float] = []
    """Per frame (by sequence): the simulator's time at its exposure."""
    if not pixels:
        oracle = OraclePerception(
            settings.load(OracleParams, OraclePerception.NAME),
            cog.field,
            np.random.default_rng(seed),
        )
        cog.oracle = oracle
        cog.agent.perception = _TruthOracle(oracle, lambda t: truths[round(t, 6)])
    cog.seeds = {}
    delay = max(0, round(latency_s / CYCLE_S))
    pickup_s = 0.5 * CYCLE_S
    stream = LolaStream()
    out: list[ShotTrace] = []
    pending: list[tuple[int, CapturedFrame]] = []
    retry: list[CapturedFrame] = []
    lows: list[CapturedFrame] = []
    """The lower camera's last frames (the newest last)."""
    answer: LolaActuators | None = None
    episode = -1
    shot_k = 0
    seq = 0
    last_playing = ""
    tiny = np.zeros((2, 2, 2), np.uint8)
    try:
        k = 0
        while len(rs.stats.episodes) < shots:
            s = decode_sensors(encode_sensors(rs.lockstep(answer)))  # float32, as on the wire
            t = k * CYCLE_S
            if rs.episode != episode:  # a new placement (robot-sim's clock restarted)
                if out:
                    e = rs.stats.episodes[-1]
                    out[-1].outcome, out[-1].touched = e["outcome"], bool(e["touched"])
                episode, shot_k = rs.episode, k
                cog.seeds[episode] = rs.shot.seed
                out.append(ShotTrace(rs.shot.seed))
                if pixels:
                    w_ep = begin_scene_episode(cam_sim, rs.shot, True)
                    assert w_ep is not None
                    cams.begin_episode(w_ep, camera_rng(rs.shot))
            tr = out[-1]
            if rs.kicked and math.isnan(tr.kick_s):
                tr.kick_s = rs.kick_time
            if (k - shot_k) % frame_cycles == 0:
                img = tiny
                o = rs.stats.outcomes
                tally = (rs.stats.shots, o["save"], o["goal"])
                ks = rs.shot.keeper_start
                start = (ks.x, ks.y, ks.theta)
                if pixels:
                    if cam_sim is not rs.sim:  # as robot-sim's camera process: the state copied
                        import mujoco

                        cam_sim.data.qpos[:] = rs.sim.data.qpos
                        cam_sim.data.time = rs.sim.time
                        assert cam_sim.scene is not None
                        cam_sim.scene.update(cam_sim.data, rs.sim.time)
                        mujoco.mj_forward(cam_sim.model, cam_sim.data)
                    up, low = cams.capture_both(reads_lower)
                    img = up.image
                    if low is not None:
                        lows.append(CapturedFrame("lower", low.image, t, seq, episode, start))
                        del lows[: -4 - lower_lag]
                f = CapturedFrame("upper", img, t, seq, episode, start, tally)
                seq += 1
                truths[round(t, 6)] = rs.sim.truth()
                sim_t.append(rs.sim.time)
                due = k + delay
                dropped = False
                if jitter is not None:
                    lat, dropped = jitter(seq - 1)
                    due = k + max(0, round(lat / CYCLE_S))
                if not dropped:
                    pending.append((max(due, pending[-1][0] if pending else due), f))
            # cognition: the frames due (exposure + the latency, less the motion's pick-up)
            while pending and pending[0][0] <= k:
                _, f = pending.pop(0)
                i = next((i for i, lf in enumerate(lows) if lf.sequence == f.sequence), None)
                lower.frame = None if i is None else lows[max(0, i - lower_lag)]
                now[0] = t - pickup_s
                if not cog.handle(f):
                    retry.append(f)
                else:
                    _trace(cog, out[f.episode], sim_t[f.sequence], truths[round(f.exposure_s, 6)])
            act = side.answer([s], t, pipe)
            side.record(t, s, act, ring)
            playing = side.joints.playing
            if playing != last_playing:
                tr.motions.append((rs.sim.time, playing))
                last_playing = playing
            for f in retry:  # the reset is in: the frame's episode has a history now
                now[0] = t
                if cog.handle(f):
                    _trace(cog, out[f.episode], sim_t[f.sequence], truths[round(f.exposure_s, 6)])
            retry = []
            objs = stream.feed(encode_actuators(act))
            answer = actuators_from_map(objs[0])
            k += 1
        # the placement after the last shot opened a trace of its own
        return out[:shots]
    finally:
        if cam_sim is not None and cam_sim is not rs.sim:
            cam_sim.close()
        rs.close()


def _trace(cog: CognitionSide, tr: ShotTrace, sim_t: float, truth: GroundTruth) -> None:
    rec = cog.agent.last
    assert rec is not None
    b = rec.ball
    ball = (b.field_position.x, b.field_position.y) if b.valid else None
    q = rec.pose.pose
    sh = rec.shot
    tr.cycles.append(
        CycleTrace(
            sim_t,
            ball,
            (q.x, q.y, q.theta),
            rec.behavior.motion.kind,
            cog.status.active,
            (truth.ball_position.x, truth.ball_position.y),
            (truth.robot_pose.x, truth.robot_pose.y, truth.robot_pose.theta),
            cog.latencies_s[-1],
            cog.timing.period_s(),
            (sh.crossing_y_m, sh.crossing_std_m, sh.time_to_cross_s) if sh.crosses_line else None,
            rec.behavior.trace,
        )
    )
