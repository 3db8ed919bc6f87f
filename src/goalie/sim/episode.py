"""One shot episode: the simulator as the keeper's robot port, the agent's cycle at 30 Hz, the
motion at its own rate, physics underneath, and the referee."""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Protocol

import numpy as np
from numpy.typing import NDArray

from goalie.agent import Agent, CycleRecord
from goalie.geometry.camera import CameraModel
from goalie.geometry.frames import Pose2D
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.geometry.nao_model import NaoModel, load_nao_model
from goalie.modeling.body_state import camera_pose
from goalie.representations.behavior import HeadRequest, MotionRequest
from goalie.representations.game import DEFAULT_PLAYING, GameState
from goalie.representations.motion import BodyCommand
from goalie.representations.sensor import CameraFrame, ImuReading, JointAngles, SensorFrame
from goalie.representations.team import Teammate
from goalie.sim.obstacle import place_obstacle
from goalie.sim.referee import Outcome, Referee
from goalie.sim.shots import ShotSpec
from goalie.sim.simulator import Simulator, SlipNoise

if TYPE_CHECKING:
    from goalie.motion.engine import MotionEngine
    from goalie.sim.nao_camera import NaoCameras
    from goalie.sim.realism import EpisodeWorld


@dataclass
class EpisodeResult:
    """Outcome and tracks of one episode (times in seconds from the episode start)."""

    shot: ShotSpec
    outcome: Outcome
    touched: bool
    kick_time_s: float
    decided_time_s: float
    ball_track: list[tuple[float, float, float]] = field(default_factory=list)
    """(t, x, y) field frame, one per cycle."""
    keeper_track: list[tuple[float, float, float]] = field(default_factory=list)
    """(t, x, y) true keeper base, one per cycle."""
    predicted_crossing: list[tuple[float, float]] = field(default_factory=list)
    """(t, crossing y) whenever a crossing was predicted."""
    motions: list[tuple[float, str]] = field(default_factory=list)
    """(t, name) each time the active motion changed."""
    frames_rendered: int = 0
    rejected: dict[str, int] = field(default_factory=dict)
    game_states: list[tuple[float, str]] = field(default_factory=list)
    """(t, state) each time the game state the keeper obeyed changed ('penalized' if so)."""

    def to_json(self) -> dict[str, object]:
        return {
            "outcome": self.outcome,
            "touched": self.touched,
            "kick_time_s": self.kick_time_s,
            "decided_time_s": self.decided_time_s,
            "origin": [self.shot.origin.x, self.shot.origin.y],
            "target": [self.shot.target.x, self.shot.target.y],
            "speed_m_s": self.shot.speed_m_s,
            "seed": self.shot.seed,
        }


def begin_scene_episode(sim: Simulator, shot: ShotSpec, with_keeper: bool) -> EpisodeWorld | None:
    """Draw and apply the realistic world of `shot` (robots, light, clutter) from the shot's
    seed, or None in the clean world. Every process that simulates or renders the shot draws
    the same world from it."""
    sc = sim.scene
    if sc is None:
        return None
    ux, uy = shot.direction
    keeper = (shot.keeper_start.x, shot.keeper_start.y) if with_keeper else None
    return sc.begin_episode(
        np.random.default_rng([shot.seed, 13]),
        sim.data,
        (shot.origin.x, shot.origin.y),
        keeper,
        (ux, uy, shot.rest_s),
    )


def camera_rng(shot: ShotSpec) -> np.random.Generator:
    """The random stream of the NAO cameras' noise and errors in `shot`."""
    return np.random.default_rng([shot.seed, 15])


class SimPort:
    """The simulator seen as a robot: sensor frames out, body commands in.

    Odometry is the sum of commanded base motions with a drift (a per-episode heading error
    per metre walked and scale error, `sim.odometry_drift_*`); the true motion carries the
    walk's slip. In the realistic world the cameras are the NAO's (goalie.sim.nao_camera):
    YUYV images with the estimated camera pose, captured `world.image_latency_ticks` motion
    ticks before the cycle that receives them."""

    def __init__(self, sim: Simulator, rng: np.random.Generator) -> None:
        self.sim = sim
        self.rng = rng
        self.slip = SlipNoise(rng)
        self.odometry = Pose2D(0.0, 0.0, 0.0)
        self.drift_rad_per_m = 0.0
        self.scale_error = 0.0
        self.cameras: NaoCameras | None = None
        self.pending: tuple[CameraFrame, CameraFrame | None] | None = None
        self._body_model: NaoModel | None = None
        self.render_lower = True
        """Whether the lower camera is rendered (`run_episode` turns it off for a perception
        that does not read it: the image would cost as much as the upper one, for nothing)."""
        if sim.scene is not None:
            from goalie.sim.nao_camera import NaoCameras

            self.cameras = NaoCameras(sim, sim.scene.params) if sim.with_keeper else None

    def reset(self) -> None:
        self.odometry = Pose2D(0.0, 0.0, 0.0)

    def begin_episode(self, shot: ShotSpec, with_keeper: bool) -> None:
        """Draw the episode's odometry drift and (realistic world) its world, from the shot's
        seed in streams of their own (the clean world's other draws stay as they were)."""
        p = self.sim.params
        drift = np.random.default_rng([shot.seed, 14])
        self.drift_rad_per_m = p.odometry_drift_rad_per_m * float(drift.standard_normal())
        self.scale_error = p.odometry_drift_m_per_m * float(drift.standard_normal())
        self.pending = None
        w = begin_scene_episode(self.sim, shot, with_keeper)
        if w is not None and self.cameras is not None:
            self.cameras.begin_episode(w, camera_rng(shot))

    def capture(self) -> None:
        """Take both camera images now, for the next cycle (realistic world)."""
        if self.cameras is not None:
            up, low = self.cameras.capture_both(self.render_lower)
            enc, imu, _ = self.sim.body_sensors()
            fk = self._measured_cameras(enc, imu)
            if fk is not None:  # a NAO computes the pose at exposure from its own sensors
                up = replace(up, camera=fk[0])
                low = None if low is None else replace(low, camera=fk[1])
            self.pending = (up, low)

    def _measured_cameras(
        self, enc: tuple[float, ...] | None, imu: ImuReading | None
    ) -> tuple[CameraModel, CameraModel] | None:
        """A body with encoders `enc` and an IMU (the dynamic NAO): both cameras' models as the
        robot computes them, forward kinematics of the measured joints on the IMU's torso tilt
        (as the LoLA port does); None for the kinematic body (its pose errors are drawn)."""
        if enc is None or imu is None:
            return None
        if self._body_model is None:
            self._body_model = load_nao_model()
        sim, robot = self.sim, self.sim.robot
        roll, pitch = imu.angles_rad
        up = camera_pose(self._body_model, enc, roll, pitch, robot.upper_camera)
        low = camera_pose(self._body_model, enc, roll, pitch, robot.lower_camera)
        return CameraModel(sim.intrinsics, up), CameraModel(sim.lower_intrinsics, low)

    def apply(self, cmd: BodyCommand, engine: MotionEngine | None = None) -> None:
        """Drive the body one motion tick. A body with its own joint layer (the dynamic NAO)
        tells what it plays and its odometry to the motion `engine` that made `cmd`
        (`MotionEngine.follow`), and odometry is its own (the walk's steps; none in a kick,
        whatever the command's base motion) where it has one; else the command's."""
        self.sim.apply(cmd, self.slip)
        layer = self.sim.joint_layer()
        step = None if layer is None else layer.odometry_step
        d = cmd.base_delta if step is None else step
        if engine is not None and layer is not None:
            engine.follow(layer.status(), step)
        if d.x or d.y or d.theta:
            if self.drift_rad_per_m or self.scale_error:
                dist = math.hypot(d.x, d.y)
                k = 1.0 + self.scale_error
                d = Pose2D(d.x * k, d.y * k, d.theta + self.drift_rad_per_m * dist)
            self.odometry = self.odometry.compose(d)

    def fallen(self) -> bool:
        """The body is on the ground: torso tilted more than ~45 deg or its origin below 16 cm
        (standing: 0.32 m; squatting: 0.19 m; sitting after a plant: 0.11 m)."""
        est = self.sim.imu_fallen()
        if est is not None:  # a body with an IMU tells it itself
            return est
        up_z, height = self.sim.torso_up_and_height()
        return up_z < 0.7 or height < 0.16

    def sensor_frame(
        self,
        render: bool,
        fallen: bool | None = None,
        game_state: GameState | None = None,
        teammates: tuple[Teammate, ...] = (),
    ) -> SensorFrame:
        sim = self.sim
        cams = self.cameras
        lower_image = None
        encoders, imu, fsr = sim.body_sensors()
        if cams is not None:
            if render:
                if self.pending is None:
                    self.capture()
                assert self.pending is not None
                image, lower_image = self.pending
                self.pending = None
            else:
                image = None
            err = cams.last_errors
            fk = self._measured_cameras(encoders, imu)
            if fk is not None and encoders is not None:
                cam, lower_cam = fk
                joints = JointAngles(
                    encoders[LOLA_JOINT_INDEX["HeadYaw"]], encoders[LOLA_JOINT_INDEX["HeadPitch"]]
                )
            else:
                cam = cams.camera_model(False, err)
                lower_cam = cams.camera_model(True, err)
                joints = JointAngles(
                    sim.joint_angle("head_yaw") + err.head_yaw_rad,
                    sim.joint_angle("head_pitch") + err.head_pitch_rad,
                )
        else:
            cam = sim.camera_model()
            image = CameraFrame(sim.render(), cam, sim.time) if render else None
            lower_cam = sim.camera_model(lower=True)
            joints = JointAngles(sim.joint_angle("head_yaw"), sim.joint_angle("head_pitch"))
        return SensorFrame(
            time_s=sim.time,
            joints=joints,
            camera=image,
            camera_model=cam,
            lower_camera=lower_image,
            lower_camera_model=lower_cam,
            odometry=self.odometry,
            fallen=self.fallen() if fallen is None else fallen,
            truth=sim.truth(),
            game_state=game_state,
            teammates=teammates,
            joint_positions_rad=encoders,
            imu=imu,
            fsr=fsr,
            decision_latency_s=sim.params.decision_latency_s,
            frame_period_s=sim.params.cycle_steps * sim.params.physics_dt_s,
        )


FrameHook = Callable[[SensorFrame, CycleRecord], None]


class NetLink(Protocol):
    """The robot's network (goalie.net): game state and teammates in, return packets out."""

    def begin_episode(self) -> None: ...

    def begin_cycle(self, time_s: float) -> tuple[GameState, tuple[Teammate, ...]]: ...

    def end_cycle(self, frame: SensorFrame, rec: CycleRecord) -> None: ...

    def close(self) -> None: ...


def run_episode(
    sim: Simulator,
    agent: Agent | None,
    shot: ShotSpec,
    render: bool,
    on_cycle: FrameHook | None = None,
    link: NetLink | None = None,
) -> EpisodeResult:
    """Run `shot` to its outcome. `agent=None` runs the shot with no keeper on the field (the
    simulator must then be built without one). `link` (the built-in GameController over
    loopback, or a real one) gives each cycle's game state."""
    ep = Episode(sim, agent, shot, render, on_cycle, link)
    while ep.cycle():
        pass
    return ep.finish()


class Episode:
    """`run_episode` one cycle at a time: every quantity of the episode loop is an attribute,
    so that the benchmark's shared runner (`goalie.bench.shared`) can copy an episode in the
    middle and go on with each copy (`cycle`, or `resume_cycle` after the agent's cycle was
    interrupted)."""

    def __init__(
        self,
        sim: Simulator,
        agent: Agent | None,
        shot: ShotSpec,
        render: bool,
        on_cycle: FrameHook | None = None,
        link: NetLink | None = None,
    ) -> None:
        self.sim, self.agent, self.shot, self.render = sim, agent, shot, render
        self.on_cycle, self.link = on_cycle, link
        p = self.p = sim.params
        rng = np.random.default_rng(shot.seed)
        port = self.port = SimPort(sim, np.random.default_rng(rng.integers(2**63)))
        port.render_lower = agent is None or getattr(agent.perception, "reads_lower_camera", True)
        if agent is not None:
            agent.reset(shot.keeper_start)
            sim.reset(shot.origin, shot.keeper_start, agent.initial_posture())
        else:
            sim.reset(shot.origin, None, None)
        place_obstacle(sim.model, sim.data, shot.obstacle)
        port.begin_episode(shot, agent is not None)
        self.ref = Referee(
            sim.field,
            p.ball_deceleration_m_s2,
            p.rest_speed_m_s,
            p.rest_time_s,
            attacking=shot.ours,
        )
        self.dt = dt = p.physics_dt_s
        self.kick_step = kick_step = round(shot.rest_s / dt)
        self.end_step = kick_step + round(p.time_after_kick_s / dt)
        self.motion_steps = p.motion_steps
        self.ticks_per_cycle = p.cycle_steps // self.motion_steps
        self.motion_dt = self.motion_steps * dt
        self.capture_tick = -1
        if render and port.cameras is not None:
            lat = port.cameras.params.image_latency_ticks
            if lat > self.ticks_per_cycle:
                raise ValueError(
                    f"world.image_latency_ticks = {lat} exceeds the {self.ticks_per_cycle} motion"
                    " ticks of a cycle"
                )
            self.capture_tick = self.ticks_per_cycle - lat - 1
        self.res = EpisodeResult(shot, "timeout", False, kick_step * dt, math.nan)
        # A robot's decision latency: each cycle's request reaches the motion this much later.
        self.pending: deque[tuple[float, MotionRequest, HeadRequest]] = deque()
        if agent is not None:
            agent.port_applies_requests = p.decision_latency_s > 0.0
        self.step = 0
        self.last_motion = ""
        self.last_game = ""
        self.frame: SensorFrame | None = None
        """The sensor frame of the cycle under way (the agent's cycle reads it)."""
        if link is not None:
            link.begin_episode()

    @property
    def done(self) -> bool:
        return self.step >= self.end_step or self.ref.outcome is not None

    def cycle(self) -> bool:
        """Run one cycle (the agent's, then the motion ticks and physics until the next); False
        once the episode is decided or over (nothing was run)."""
        if self.done:
            return False
        agent, shot, sim = self.agent, self.shot, self.sim
        rec: CycleRecord | None = None
        if agent is not None:
            link = self.link
            game, mates = link.begin_cycle(sim.time) if link is not None else (None, ())
            if shot.penalty_shootout:
                # The rules' shoot-out with us keeping: named goalkeeper, the other team kicks.
                now = game or DEFAULT_PLAYING
                game = replace(
                    now,
                    game_phase="penalty_shootout",
                    kicking_team=(now.team_number + 1) % 256,
                    goalkeeper_number=now.player_number,
                )
            frame = self.frame = self.port.sensor_frame(
                self.render, game_state=game, teammates=mates
            )
            self.res.frames_rendered += int(self.render)
            rec = agent.cycle(frame)
        self._after_agent(rec)
        return True

    def resume_cycle(self) -> bool:
        """Finish the cycle whose agent cycle was interrupted in its keeper stage
        (`Agent.resume_cycle`), then its motion ticks; as `cycle`."""
        assert self.agent is not None and self.frame is not None
        self._after_agent(self.agent.resume_cycle(self.frame))
        return True

    def _after_agent(self, rec: CycleRecord | None) -> None:
        agent, shot, sim, p, res, ref = self.agent, self.shot, self.sim, self.p, self.res, self.ref
        if agent is not None:
            assert rec is not None and self.frame is not None
            frame = self.frame
            if agent.port_applies_requests:
                b = rec.behavior
                self.pending.append((frame.time_s + p.decision_latency_s, b.motion, b.head))
            if self.link is not None:
                self.link.end_cycle(frame, rec)
            g = "penalized" if rec.game.penalized else rec.game.state
            if g != self.last_game:
                res.game_states.append((frame.time_s, g))
                self.last_game = g
            if self.on_cycle is not None:
                self.on_cycle(frame, rec)
            if rec.shot.crosses_line:
                res.predicted_crossing.append((frame.time_s, rec.shot.crossing_y_m))
        bp = sim.ball_position()
        res.ball_track.append((sim.time, float(bp[0]), float(bp[1])))
        kb = sim.base_pose
        res.keeper_track.append((sim.time, kb.x, kb.y))
        dt, kick_step, motion_steps = self.dt, self.kick_step, self.motion_steps
        pending, port = self.pending, self.port
        for tick in range(self.ticks_per_cycle):
            step = self.step
            for t_push, vx, vy in shot.pushes:  # a dribble's small kicks
                if step <= round(t_push / dt) < step + motion_steps:
                    sim.kick(vx, vy)
            if step <= kick_step < step + motion_steps:
                if shot.pushes:  # aimed from where the dribble left the ball
                    bx, by, _ = sim.ball_position().tolist()
                    sim.kick(*shot.velocity_from(bx, by))
                else:
                    sim.kick(*shot.velocity)
                ref.kicked = True
            if agent is not None:
                while pending and pending[0][0] <= sim.time + 0.5 * dt:
                    _, mreq, hreq = pending.popleft()
                    agent.motion.set_request(mreq, hreq)
                port.apply(agent.motion_tick(self.motion_dt), agent.motion)
                name = agent.motion.active
                if name != self.last_motion:
                    res.motions.append((sim.time, name))
                    self.last_motion = name
            touched = sim.step(motion_steps).keeper_touched_ball
            self.step = step + motion_steps
            if tick == self.capture_tick:
                port.capture()
            pos, vel = sim.ball_state()
            ref.update(sim.time, pos, vel, touched)
            if ref.outcome is not None:
                break

    def finish(self) -> EpisodeResult:
        """The episode's result (after the last `cycle`)."""
        ref, res = self.ref, self.res
        ref.timeout(self.sim.time)
        assert ref.outcome is not None
        res.outcome = ref.outcome
        res.touched = ref.touched
        res.decided_time_s = ref.time_decided_s
        if self.agent is not None:
            res.rejected = dict(self.agent.rejected)
        return res


def render_keeper_view(sim: Simulator) -> NDArray[np.uint8]:
    """The current head-camera image."""
    return sim.render()
