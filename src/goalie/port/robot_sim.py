"""`goalie robot-sim`: the simulator's NAO behind the robot's own interfaces, in real time.

- LoLA (FACTS-NAO §2): a Unix stream socket (default /tmp/robocup). Every 12 ms the server
  advances the physics to the cycle's time, sends one 896-byte sensor message and waits for the
  actuator answer until the cycle ends; a late or missing answer is counted and the body holds
  the last command (what LoLA does then is not documented; holding is the benign choice); one
  that comes after the wait is applied before the next message.
- Cameras (FACTS-NAO §3): upper 640x480 and lower 320x240, YUYV, 30 Hz, rendered on their own
  thread from a copy of the physics state and served on `camera_socket_path` (goalie.port.
  camera_wire). A frame that is still being rendered when the next is due is skipped, counted.
- The body is `sim.body`'s. The dynamic NAO (goalie.sim.dynamic_keeper) is driven as a NAO:
  the 25 LoLA positions and stiffnesses go to its servos each cycle, and the sensor message
  carries its encoders, IMU and foot sensors with their noise; the keeper names the shot it
  acts on in `GoalieSimEpisode`, and until it has seen a new placement the body is held in
  the stand (a referee's placement). The kinematic puppet (goalie.port.puppet): its 14 joints
  follow the LoLA positions, its torso the simulator-only `GoalieSimBody` key.
- Shots come as in `goalie sim --shots N --seed S` (`iter_random_shots(field, seed)`: any
  number of them, the first N the same), one after another, each decided by the referee."""

from __future__ import annotations

import contextlib
import logging
import math
import os
import select
import socket
import threading
import time
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from goalie.geometry.frames import Pose2D
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, NUM_LOLA_JOINTS
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.perception.image_format import rgb_to_yuyv
from goalie.port import puppet
from goalie.port.camera_wire import (
    BOTH_CAMERAS,
    SUBSCRIBE,
    FrameHeader,
    WireError,
    camera_socket_path,
    pack_header,
    unpack_subscription,
)
from goalie.port.lola import (
    CYCLE_S,
    SIM_BODY_COUNT,
    SIM_BODY_ID_PREFIX,
    SIM_PUPPET_ID_PREFIX,
    LolaActuators,
    LolaError,
    LolaSensors,
    LolaStream,
    actuators_from_map,
    default_sensors,
    encode_sensors,
)
from goalie.port.realtime import set_realtime
from goalie.representations.motion import BodyCommand
from goalie.sim.bodies import make_simulator
from goalie.sim.episode import begin_scene_episode, camera_rng
from goalie.sim.referee import Referee
from goalie.sim.session import World, baseline_outcomes
from goalie.sim.shots import ShotSpec, iter_random_shots
from goalie.sim.simulator import SlipNoise

log = logging.getLogger("goalie.robot_sim")
SIM_ROBOT_CONFIG = (
    f"{SIM_PUPPET_ID_PREFIX}001",
    "6.0.0",
    f"{SIM_BODY_ID_PREFIX}-HEAD-0001",
    "6.0.0",
)
"""Body ID (20 characters) etc.: tells the keeper it talks to this simulator's puppet."""
SIM_DYNAMIC_ROBOT_CONFIG = (f"{SIM_BODY_ID_PREFIX}-DYNAMIC01", *SIM_ROBOT_CONFIG[1:])
"""... to this simulator's dynamic NAO (driven by its joints alone, as a NAO)."""
assert len(SIM_ROBOT_CONFIG[0]) == 20 and len(SIM_ROBOT_CONFIG[2]) == 20
assert len(SIM_DYNAMIC_ROBOT_CONFIG[0]) == 20
GRAVITY = 9.81
ACK_TIMEOUT_S = 3.0
"""The longest a shot waits for the keeper to see it before the kick's countdown, seconds."""
FIRST_ACK_TIMEOUT_S = 120.0
"""... until the connected keeper has acknowledged its first shot (its cognition starting up:
loading, compiling; tens of seconds on a loaded host), seconds of simulated time."""


@dataclass
class RobotSimStats:
    cycles: int = 0
    answered: int = 0
    late: int = 0
    """Cycles whose actuator answer did not arrive before the cycle ended."""
    overruns: int = 0
    """Cycles the server itself started late (more than a cycle behind its schedule)."""
    answers_between: int = 0
    """Answers that came in after the cycle's wait had ended (it had taken an earlier, late
    answer, or none came in time): applied before the next message."""
    frames: Counter[str] = field(default_factory=Counter)
    frames_skipped: int = 0
    """Frames not rendered: the camera process was still busy with the previous one."""
    frames_skipped_by_reader: int = 0
    """Rendered frames a camera reader was too slow to take."""
    render_s: list[float] = field(default_factory=list)
    camera_clients: int = 0
    rejected: Counter[str] = field(default_factory=Counter)
    clients: int = 0
    disconnects: int = 0
    shots: int = 0
    outcomes: Counter[str] = field(default_factory=Counter)
    episodes: list[dict[str, Any]] = field(default_factory=list)
    ack_delay_s: list[float] = field(default_factory=list)
    """Per shot: reset to the keeper's first answer naming it (simulated seconds)."""
    unacknowledged_kicks: int = 0
    """Shots kicked before the keeper had seen them (after `ACK_TIMEOUT_S`)."""
    shot_specs: list[ShotSpec] = field(default_factory=list)
    """The shots played, in order (their no-keeper outcomes give the save rate)."""
    realtime: str = "off"
    """The LoLA loop's scheduling (`goalie.port.realtime.set_realtime`)."""

    def summary(self, baseline: Sequence[str] | None = None) -> dict[str, Any]:
        """The run's counts; with each shot's no-keeper outcome (`baseline_outcomes`) the
        benchmark's metrics too (`goalie.bench.metrics.score`, the one definition), else
        `save_rate` is None (a shot that would have missed cannot be told from a save)."""
        from goalie.bench.metrics import EpisodeSummary, score

        m: dict[str, object] = {}
        if baseline is not None:
            eps = [
                EpisodeSummary(i, "", e["outcome"], bool(e["touched"]), math.nan, ())
                for i, e in enumerate(self.episodes)
            ]
            m = score(eps, [b == "goal" for b in baseline])
        return {
            "lola_cycles": self.cycles,
            "lola_answered_in_time": self.answered,
            "lola_late": self.late,
            "server_overruns": self.overruns,
            "lola_answers_between_cycles": self.answers_between,
            "lola_realtime": self.realtime,
            "frames": dict(self.frames),
            "frames_skipped": self.frames_skipped,
            "frames_skipped_by_reader": self.frames_skipped_by_reader,
            "render_ms_p50": 1000 * float(np.median(self.render_s)) if self.render_s else None,
            "rejected": dict(self.rejected),
            "clients": self.clients,
            "disconnects": self.disconnects,
            "shots": self.shots,
            "on_target": m.get("on_target"),
            "saves": m.get("saves", self.outcomes["save"]),
            "goals": self.outcomes["goal"],
            "own_goals": m.get("own_goals"),
            "misses": self.outcomes["miss"],
            "timeouts": self.outcomes["timeout"],
            "save_rate": m.get("save_rate"),
            "ack_delay_s_p50": float(np.median(self.ack_delay_s)) if self.ack_delay_s else None,
            "unacknowledged_kicks": self.unacknowledged_kicks,
            "episodes": self.episodes,
        }


def torso_angles(r: np.ndarray) -> tuple[float, float]:
    """LoLA's Angles of a torso rotation (world from torso): roll about x, pitch about y
    (positive leaning forward), rad."""
    roll = math.atan2(float(r[2, 1]), float(r[2, 2]))
    pitch = math.atan2(-float(r[2, 0]), math.hypot(float(r[0, 0]), float(r[1, 0])))
    return roll, pitch


class _CameraClient:
    """One camera reader: the newest frame waits in a slot for its sender thread, so a slow
    reader misses frames (counted) instead of stalling the renderer."""

    def __init__(self, sock: socket.socket) -> None:
        self.sock = sock
        self.mask = BOTH_CAMERAS
        """The cameras this reader subscribed to (goalie.port.camera_wire; none sent: both)."""
        self.bad_subscription = False
        sock.settimeout(0.3)  # a reader subscribes right after connecting, if at all
        with contextlib.suppress(OSError):
            data = sock.recv(SUBSCRIBE.size)
            if data:
                try:
                    self.mask = unpack_subscription(data)
                except WireError:
                    self.bad_subscription = True
        self.sock.settimeout(5.0)
        self.cv = threading.Condition()
        self.frame: bytes | None = None
        self.skipped = 0
        self.alive = True
        threading.Thread(target=self._run, daemon=True).start()

    def offer(self, msg: bytes) -> None:
        with self.cv:
            if self.frame is not None:
                self.skipped += 1
            self.frame = msg
            self.cv.notify()

    def _run(self) -> None:
        while self.alive:
            with self.cv:
                while self.frame is None and self.alive:
                    self.cv.wait(1.0)
                msg, self.frame = self.frame, None
            if msg is None:
                continue
            try:
                self.sock.sendall(msg)
            except OSError:  # gone, or not reading for 5 s
                self.alive = False
        self.sock.close()


def _render_worker(world: World, path: str, lower_every: int, jobs: Any) -> None:
    """The camera process: its own copy of the model, posed from each job's qpos, renders both
    cameras and serves them on `path`. (Rendering in the LoLA process would hold its GIL for
    tens of milliseconds a frame; copying MjData costs more than a cycle.) In the realistic
    world it draws each shot's world from the shot's seed, as the LoLA process does, and the
    images go through the NAO camera model (goalie.sim.nao_camera) as in the pixels tier."""
    import mujoco

    from goalie.sim.nao_camera import NaoCameras

    sim = make_simulator(world.field, world.robot, world.sim_params, realism=world.world_params)
    m, d = sim.model, sim.data
    lc = world.robot.lower_camera
    cams = NaoCameras(sim, sim.scene.params) if sim.scene is not None else None
    renderers: tuple[Any, ...] = ()
    try:
        if cams is None:
            renderers = (
                mujoco.Renderer(m, world.sim_params.render_height, world.sim_params.render_width),
                mujoco.Renderer(m, lc.height, lc.width),
            )
        else:  # the camera model renders through the simulator's own renderers
            sim.render(False)
            sim.render(True)
    except Exception as e:  # GL back ends raise various types
        jobs.send(("error", f"camera rendering unavailable: {e}"))
        return
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)
    server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    server.bind(path)
    server.listen(4)
    server.setblocking(False)
    clients: list[_CameraClient] = []
    seq = [0, 0]
    n = 0
    episode = -1
    jobs.send(("ready", 0, 0, 0, 0, 0, 0.0))
    while True:
        if not jobs.poll(1.0):
            continue
        job = jobs.recv()
        if job is None:
            break
        qpos, t, ep, start, tally, shot, sim_t = job
        while True:
            try:
                sock, _ = server.accept()
            except OSError:
                break
            clients.append(_CameraClient(sock))
        t_render = time.perf_counter()
        if ep != episode and sim.scene is not None:
            episode = ep
            w_ep = begin_scene_episode(sim, shot, True)
            if cams is not None and w_ep is not None:
                cams.begin_episode(w_ep, camera_rng(shot))
        d.qpos[:] = qpos
        d.time = sim_t
        if sim.scene is not None:
            sim.scene.update(d, sim_t)
        mujoco.mj_forward(m, d)
        done = [0, 0, 0, 0, 0]
        msgs: dict[int, bytes] = {}
        # the lower camera only for a reader that reads it (rendering it costs as much as the
        # upper one)
        wants_lower = any(c.mask & 2 for c in clients)
        both_cams = n % lower_every == 0 and wants_lower
        frames = cams.capture_both(both_cams) if cams is not None else None
        for idx in (0, 1) if both_cams else (0,):
            if frames is not None:
                f = frames[idx]
                assert f is not None
                yuyv = f.image
            else:
                r = renderers[idx]
                r.update_scene(d, camera="head_cam" if idx == 0 else "lower_cam")
                yuyv = rgb_to_yuyv(np.asarray(r.render()))
            h, w = yuyv.shape[:2]
            msg = pack_header(FrameHeader(idx, w, h, w * h * 2, t, seq[idx], ep, start, tally))
            msgs[idx] = msg + yuyv.tobytes()
            seq[idx] += 1
            done[idx] += 1
        for c in clients:
            # one job's frames go together (a slot holds one message)
            # the lower frame first: a reader woken by the upper one finds the lower one of the
            # same instant in already (sent after it, the cycle took the previous lower frame)
            mine = b"".join(msgs[i] for i in sorted(msgs, reverse=True) if c.mask >> i & 1)
            if mine:
                c.offer(mine)
        for c in [c for c in clients if not c.alive]:
            clients.remove(c)
            done[2] += 1
        done[3] = sum(c.skipped for c in clients)
        done[4] = sum(c.bad_subscription for c in clients)
        n += 1
        jobs.send(("done", *done, time.perf_counter() - t_render))
    for c in clients:
        c.alive = False
    server.close()
    with contextlib.suppress(FileNotFoundError):
        os.unlink(path)


class _Cameras:
    """The main process's side of the camera process: one frame in flight at most."""

    def __init__(self, world: World, path: str, stats: RobotSimStats, lower_every: int) -> None:
        import multiprocessing as mp

        ctx = mp.get_context("spawn")  # no fork of a process holding GL and MuJoCo state
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(
            target=_render_worker, args=(world, path, lower_every, child), daemon=True
        )
        self.proc.start()
        self.stats = stats
        self.busy = True  # until "ready"
        self.error: str | None = None

    def _drain(self) -> None:
        while self.conn.poll():
            try:
                msg = self.conn.recv()
            except (EOFError, OSError):
                self.error = self.error or "the camera process ended"
                self.busy = True  # nothing more to submit to
                return
            if msg[0] == "error":
                self.error = msg[1]
            else:
                self.busy = False
                self.stats.frames["upper"] += msg[1]
                self.stats.frames["lower"] += msg[2]
                if msg[3]:
                    self.stats.rejected["camera_client_dropped"] += msg[3]
                self.stats.frames_skipped_by_reader = msg[4]
                if msg[5]:
                    self.stats.rejected["camera_bad_subscription"] = msg[5]
                self.stats.render_s.append(msg[6])

    def wait_ready(self, timeout_s: float) -> None:
        t = time.monotonic() + timeout_s
        while self.busy and self.error is None and time.monotonic() < t:
            if self.conn.poll(0.1):
                self._drain()
            if not self.proc.is_alive():
                self.error = self.error or "the camera process ended"
        if self.busy and self.error is None:
            self.error = "the camera process did not start in time"

    def submit(
        self,
        qpos: Any,
        exposure: float,
        episode: int,
        start: Pose2D,
        shot: ShotSpec,
        sim_time_s: float,
    ) -> None:
        self._drain()
        if self.busy:
            self.stats.frames_skipped += 1
            return
        self.busy = True
        o = self.stats.outcomes
        tally = (self.stats.shots, o["save"], o["goal"])
        pose = (start.x, start.y, start.theta)
        self.conn.send((np.array(qpos), exposure, episode, pose, tally, shot, sim_time_s))

    def stop(self) -> None:
        with contextlib.suppress(OSError):
            self.conn.send(None)
        self.proc.join(timeout=3.0)
        if self.proc.is_alive():
            self.proc.terminate()
            self.proc.join(timeout=1.0)


class _NoCameras:
    """No camera process (`RobotSim(cameras=False)`: a LoLA body alone, for tests)."""

    error: str | None = None

    def submit(self, *args: object) -> None:
        pass

    def stop(self) -> None:
        pass


class RobotSim:
    """The simulated NAO: LoLA server, cameras, shots."""

    def __init__(
        self,
        world: World,
        socket_path: str,
        seed: int = 0,
        camera_hz: float = 30.0,
        lower_camera_hz: float = 30.0,
        rt_priority: int = 0,
        cameras: bool = True,
    ) -> None:
        self.world = world
        self.rt_priority = rt_priority
        self.dynamic = world.sim_params.body == "dynamic"
        self.robot_config = SIM_DYNAMIC_ROBOT_CONFIG if self.dynamic else SIM_ROBOT_CONFIG
        self.path = socket_path
        self.seed = seed
        self.sim = make_simulator(
            world.field, world.robot, world.sim_params, realism=world.world_params
        )
        self.motion = MotionEngine(
            world.settings.load(MotionParams, MotionEngine.NAME), world.robot
        )
        self.stats = RobotSimStats()
        self.camera_period = 1.0 / camera_hz
        lower_every = max(1, round(camera_hz / lower_camera_hz))
        self.stop = False
        with contextlib.suppress(FileNotFoundError):
            os.unlink(socket_path)
        self.server = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.server.bind(socket_path)
        self.server.listen(1)
        self.server.settimeout(0.2)
        self.renderer: _Cameras | _NoCameras = _NoCameras()
        if cameras:
            self.renderer = _Cameras(
                world, camera_socket_path(socket_path), self.stats, lower_every
            )
            self.renderer.wait_ready(60.0)
        if self.renderer.error is not None:
            self.close()
            raise RuntimeError(self.renderer.error)
        self.episode = -1
        self.client_acked = False
        """The connected keeper has acknowledged a shot (its cognition runs)."""
        self.commanded = puppet.default_positions()
        self.stiffness = [1.0] * NUM_LOLA_JOINTS
        self._prev_vel = np.zeros(3)
        self._shots = self._shot_source()
        self._lockstep_t = 0.0
        self.trace: list[tuple[float | int, ...]] | None = None
        """When a list (`--trace`), the truth per cycle: (episode, sim time s, monotonic send
        instant s, ball x y m, keeper base x y m theta rad, kicked), for comparing runs."""

    def _shot_source(self) -> Any:
        return iter_random_shots(self.world.field, self.seed)

    # --- the body -----------------------------------------------------------------------------
    def _start_shot(self, shot: ShotSpec) -> None:
        self.shot = shot
        self.episode += 1
        rng = np.random.default_rng(shot.seed)
        self.slip = SlipNoise(np.random.default_rng(rng.integers(2**63)))
        self.motion.reset()
        stand = self.motion.standing_posture()
        self.sim.reset(shot.origin, shot.keeper_start, stand)
        # The realistic world's robots, light and clutter, drawn from the shot's seed like the
        # camera process's (the shooter swings at rest_s after the reset; the kick itself waits
        # for the keeper's acknowledgement, usually a frame or two more).
        begin_scene_episode(self.sim, shot, True)
        self.base_command = stand
        p = self.sim.params
        self.ref = Referee(
            self.sim.field, p.ball_deceleration_m_s2, p.rest_speed_m_s, p.rest_time_s
        )
        # The kick's countdown starts when the keeper has seen the new episode (its first answer
        # naming it), at most `ACK_TIMEOUT_S` after the reset: a slow keeper is not shot at
        # before its first frame of the shot.
        self.acked = False
        self.reset_time = self.sim.time
        self._schedule_kick(self.sim.time + self._ack_timeout_s())
        self.kicked = False
        if self.dynamic:
            self.commanded = self.sim.controller.stand.tolist()  # type: ignore[attr-defined]
            self.stiffness = [1.0] * NUM_LOLA_JOINTS
        else:
            self.commanded = puppet.to_lola(stand.joints, puppet.default_positions())
        self._prev_vel = np.zeros(3)

    def _ack_timeout_s(self) -> float:
        return ACK_TIMEOUT_S if self.client_acked else FIRST_ACK_TIMEOUT_S

    def _schedule_kick(self, countdown_from_s: float) -> None:
        self.kick_time = countdown_from_s + self.shot.rest_s
        self.end_time = self.kick_time + self.sim.params.time_after_kick_s

    def _acknowledged(self) -> None:
        """The keeper's first answer for this episode: the countdown to the kick starts."""
        if not self.acked:
            self.acked = True
            self.stats.ack_delay_s.append(self.sim.time - self.reset_time)
            self._schedule_kick(min(self.sim.time, self.reset_time + self._ack_timeout_s()))
            self.client_acked = True

    def _advance(self, t_end: float) -> None:
        """Physics up to sim time `t_end` (whole steps), with the kick and the referee."""
        sim = self.sim
        dt = sim.params.physics_dt_s
        while sim.time + 0.5 * dt < t_end:
            if not self.kicked and sim.time + 0.5 * dt >= self.kick_time:
                if not self.acked:
                    self.stats.unacknowledged_kicks += 1
                sim.kick(*self.shot.velocity)
                self.ref.kicked = True
                self.kicked = True
            touched = sim.step(1).keeper_touched_ball
            pos, vel = sim.ball_state()
            self.ref.update(sim.time, pos, vel, touched)
            if self.ref.outcome is not None or sim.time >= self.end_time:
                self._finish()
                return

    def _finish(self) -> None:
        self.ref.timeout(self.sim.time)
        outcome = self.ref.outcome or "timeout"
        self.stats.shots += 1
        self.stats.outcomes[outcome] += 1
        s = self.shot
        self.stats.shot_specs.append(s)
        self.stats.episodes.append(
            {
                "episode": self.episode,
                "outcome": outcome,
                "seed": s.seed,
                "touched": self.ref.touched,
            }
        )
        log.info("shot %d: %s", self.stats.shots, outcome)
        self._start_shot(next(self._shots))

    def sensors(self) -> LolaSensors:
        if self.dynamic:
            return self._dynamic_sensors()
        sim = self.sim
        pos = list(self.commanded)
        for name, lola in puppet.PUPPET_TO_LOLA.items():
            pos[LOLA_JOINT_INDEX[lola]] = sim.joint_angle(name) + puppet.OFFSET_RAD.get(name, 0.0)
        tw = sim.torso_world()
        roll, pitch = torso_angles(tw.rotation)
        d = sim.data
        a = sim._root_vadr
        vel = np.array(d.qvel[a : a + 3])
        acc_world = (vel - self._prev_vel) / CYCLE_S
        self._prev_vel = vel
        # Specific force in the torso frame; LoLA's raw sign is its negative (FACTS-NAO §2.2).
        f = tw.rotation.T @ (acc_world + np.array([0.0, 0.0, GRAVITY]))
        gyro = d.qvel[a + 3 : a + 6].tolist()  # a free joint's angular velocity: body frame
        up, height = sim.torso_up_and_height()
        on_feet = up > 0.7 and height > 0.16
        w = sim.params.keeper_mass_kg / 8.0 if on_feet else 0.0
        base = default_sensors(SIM_ROBOT_CONFIG)
        return LolaSensors(
            position=tuple(pos),
            stiffness=tuple(self.stiffness),
            current=base.current,
            temperature=base.temperature,
            status=base.status,
            accelerometer=(-float(f[0]), -float(f[1]), -float(f[2])),
            gyroscope=(float(gyro[0]), float(gyro[1]), float(gyro[2])),
            angles=(roll, pitch),
            battery=base.battery,
            fsr=(w,) * 8,
            touch=base.touch,
            sonar=base.sonar,
            robot_config=SIM_ROBOT_CONFIG,
        )

    def _dynamic_sensors(self) -> LolaSensors:
        """The dynamic NAO's own sensors, with their noise: encoders, IMU, foot sensors."""
        sim: Any = self.sim
        # The robot frame where the feet are now (the servos are driven here, not by
        # `sim.apply`, which tracks it): the truth, the trace and the oracle's percepts read it.
        sim.update_base()
        enc, imu, fsr = sim.read_sensors()
        a = imu.accel_mps2  # LoLA's raw sign is the negative (FACTS-NAO §2.2)
        base = default_sensors(self.robot_config)
        return LolaSensors(
            position=tuple(float(v) for v in enc),
            stiffness=tuple(self.stiffness),
            current=base.current,
            temperature=base.temperature,
            status=base.status,
            accelerometer=(-a[0], -a[1], -a[2]),
            gyroscope=imu.gyro_radps,
            angles=imu.angles_rad,
            battery=base.battery,
            fsr=(*fsr.left_kg, *fsr.right_kg),
            touch=base.touch,
            sonar=base.sonar,
            robot_config=self.robot_config,
        )

    def _apply_dynamic(self, a: LolaActuators) -> None:
        """The answer's joints to the servos. An answer for an earlier shot (the keeper has not
        seen the placement yet) holds the stand instead: the referee has just placed the body."""
        sim: Any = self.sim
        if a.sim_episode == self.episode:
            self._acknowledged()
            q, k = np.asarray(a.position), np.asarray(a.stiffness)
        else:
            if a.sim_episode is not None:
                self.stats.rejected["stale_episode"] += 1
            q, k = sim.controller.stand, np.ones(NUM_LOLA_JOINTS)
        self.commanded, self.stiffness = q.tolist(), k.tolist()
        sim.body.command(q, k, CYCLE_S)

    def apply(self, a: LolaActuators) -> None:
        if self.dynamic:
            self._apply_dynamic(a)
            return
        self.commanded = list(a.position)
        self.stiffness = list(a.stiffness)
        body = a.sim_body
        if body is None or len(body) != SIM_BODY_COUNT or int(body[0]) != self.episode:
            # No torso placement, or one meant for an earlier shot: joints only.
            cmd = BodyCommand(
                Pose2D(0.0, 0.0, 0.0),
                self.base_command.torso_offset_m,
                self.base_command.torso_roll_rad,
                self.base_command.torso_pitch_rad,
                puppet.from_lola(a.position),
            )
            if body is not None and int(body[0]) != self.episode:
                self.stats.rejected["stale_episode"] += 1
                cmd = self.base_command
        else:
            self._acknowledged()
            _, dx, dy, dth, ox, oy, oz, roll, pitch = body
            cmd = BodyCommand(
                Pose2D(dx, dy, dth), (ox, oy, oz), roll, pitch, puppet.from_lola(a.position)
            )
            self.base_command = BodyCommand(
                Pose2D(0.0, 0.0, 0.0), (ox, oy, oz), roll, pitch, cmd.joints
            )
        self.sim.apply(cmd, self.slip)

    # --- the loop -----------------------------------------------------------------------------
    def serve(self, duration_s: float | None = None, max_shots: int | None = None) -> RobotSimStats:
        """Serve LoLA clients one after another until stopped, `duration_s` or `max_shots`."""
        t_stop = None if duration_s is None else time.monotonic() + duration_s
        self._start_shot(next(self._shots))
        while not self.stop:
            if t_stop is not None and time.monotonic() >= t_stop:
                break
            if max_shots is not None and self.stats.shots >= max_shots:
                break
            if self.renderer.error is not None:
                raise RuntimeError(self.renderer.error)
            try:
                conn, _ = self.server.accept()
            except TimeoutError:
                continue
            self.stats.clients += 1
            self.client_acked = False
            log.info("LoLA client connected")
            try:
                self._session(conn, t_stop, max_shots)
            finally:
                conn.close()
        return self.stats

    def _session(self, conn: socket.socket, t_stop: float | None, max_shots: int | None) -> None:
        stream = LolaStream()
        conn.setblocking(False)
        self.stats.realtime = set_realtime(self.rt_priority)
        sim_target = self.sim.time
        next_frame = self.sim.time

        def next_cycle(sent_at: float) -> bytes:
            """The physics to the next cycle's time, a camera frame when one is due, and the
            sensor message of that instant, to be sent at `sent_at` (perf_counter; the cycle's
            start, as LoLA does: the physics' varying cost comes after the answer, not before
            the message). The frame is stamped with that instant too: it shows that state."""
            nonlocal sim_target, next_frame
            sim_target += CYCLE_S
            episode = self.episode
            self._advance(sim_target)
            if self.episode != episode:  # a new shot: the simulator's clock restarted
                sim_target = next_frame = self.sim.time
            if self.sim.time + 1e-9 >= next_frame:
                next_frame += self.camera_period
                self.renderer.submit(
                    self.sim.data.qpos,
                    time.monotonic() + (sent_at - time.perf_counter()),
                    self.episode,
                    self.shot.keeper_start,
                    self.shot,
                    self.sim.time,
                )
            if self.trace is not None:
                bx, by, _ = self.sim.ball_position().tolist()
                kb = self.sim.base_pose
                self.trace.append(
                    (
                        self.episode,
                        round(self.sim.time, 4),
                        round(time.monotonic() + (sent_at - time.perf_counter()), 4),
                        round(bx, 4),
                        round(by, 4),
                        round(kb.x, 4),
                        round(kb.y, 4),
                        round(kb.theta, 4),
                        int(self.kicked),
                    )
                )
            return encode_sensors(self.sensors())

        t0 = time.perf_counter()
        msg = next_cycle(t0)
        k = 0
        while not self.stop:
            if t_stop is not None and time.monotonic() >= t_stop:
                return
            if max_shots is not None and self.stats.shots >= max_shots:
                return
            k += 1
            deadline = t0 + k * CYCLE_S
            # An answer that came in since the last wait ended is applied now, before this
            # cycle's message. Taken for this cycle's answer instead, it made every answer after
            # a late one act a cycle late (the wait took the previous answer, the current one
            # came during the physics), all of them counted in time.
            between = self._await_answer(conn, stream, time.perf_counter())
            if between is None:
                self.stats.disconnects += 1
                log.info("LoLA client disconnected")
                return
            self.stats.answers_between += int(between)
            try:
                conn.sendall(msg)
            except BlockingIOError:
                self.stats.rejected["client_not_reading"] += 1
            except OSError:
                self.stats.disconnects += 1
                log.info("LoLA client disconnected")
                return
            self.stats.cycles += 1
            got = self._await_answer(conn, stream, deadline)
            if got is None:
                self.stats.disconnects += 1
                log.info("LoLA client disconnected")
                return
            if got:
                self.stats.answered += 1
            else:
                self.stats.late += 1
            msg = next_cycle(deadline)
            wait = deadline - time.perf_counter()
            if wait > 0:
                time.sleep(wait)
            elif wait < -CYCLE_S:
                self.stats.overruns += 1
                # Far behind (a loaded host): restart the schedule rather than burst.
                t0 = time.perf_counter() - k * CYCLE_S

    def _await_answer(
        self, conn: socket.socket, stream: LolaStream, deadline: float
    ) -> bool | None:
        """True: an actuator message arrived in time and was applied; False: none in time;
        None: the client closed the socket."""
        while True:
            left = deadline - time.perf_counter()
            r, _, _ = select.select([conn], [], [], max(0.0, left))
            if not r:
                return False
            try:
                data = conn.recv(65536)
            except BlockingIOError:
                continue
            except OSError:
                return None
            if not data:
                return None
            objs = stream.feed(data)
            for reason, n in stream.rejected.items():
                self.stats.rejected[reason] += n
            stream.rejected.clear()
            ok = False
            for obj in objs:
                try:
                    self.apply(actuators_from_map(obj))
                    ok = True
                except LolaError as e:
                    self.stats.rejected[e.reason] += 1
            if ok:
                return True
            if left <= 0:
                return False

    def lockstep(self, answer: LolaActuators | None) -> LolaSensors:
        """One LoLA cycle without the socket and the clock (tests): `answer` to the body (None:
        none came, the body holds the last command), the physics a cycle on, the sensor message
        of that instant. The first call starts the first shot."""
        if self.episode < 0:
            self._start_shot(next(self._shots))
            self._lockstep_t = self.sim.time
        if answer is not None:
            self.apply(answer)
        self._lockstep_t += CYCLE_S
        episode = self.episode
        self._advance(self._lockstep_t)
        if self.episode != episode:
            self._lockstep_t = self.sim.time
        return self.sensors()

    def baseline(self) -> list[str]:
        """Each finished shot's outcome with no keeper on the field."""
        return baseline_outcomes(self.world, self.stats.shot_specs)

    def close(self) -> None:
        self.renderer.stop()
        self.server.close()
        with contextlib.suppress(FileNotFoundError):
            os.unlink(self.path)
        self.sim.close()
