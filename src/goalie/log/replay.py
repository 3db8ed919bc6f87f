"""`goalie replay LOG`: the logged sensor frames through the keeper again, decision by decision.

Each cognition cycle of a `goalie run --backend lola` log holds the frame the agent saw
(`FrameRecord`: time, head angles, odometry, camera poses, IMU, feet, the motion thread's status)
and its outputs. The replay rebuilds the agent from the logged settings (plus any `--set`),
applies the logged placements (agent reset with the same random seed), and feeds every frame:
with the logged image when the log has one for that cycle (the vision pipeline runs again),
else with the logged percepts. Its behaviour output (motion request, head request, option
trace) is compared with the logged one, exactly."""

from __future__ import annotations

import base64
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.frames import Pose2D
from goalie.geometry.transforms import Transform3
from goalie.log.codec import from_json, to_json
from goalie.log.mcap_log import LogMessage, read_log
from goalie.representations.motion import MotionStatus
from goalie.representations.perception import Percepts
from goalie.representations.sensor import (
    CameraFrame,
    FootPressure,
    ImuReading,
    JointAngles,
    SensorFrame,
)


@dataclass(frozen=True)
class FrameRecord:
    """What one cognition cycle was given (the log's /keeper/frame)."""

    time_s: float
    """Exposure of the upper image, s since the run's start."""
    episode: int
    head: tuple[float, float]
    """Yaw, pitch, rad."""
    odometry: tuple[float, float, float]
    """m, m, rad."""
    fallen: bool
    camera_pose: tuple[float, ...]
    """Upper camera in the robot frame: 9 rotation entries (row major), then 3 of translation, m."""
    lower_camera_pose: tuple[float, ...] | None
    joint_positions_rad: tuple[float, ...] | None
    imu: ImuReading | None
    fsr: FootPressure | None
    motion: MotionStatus
    """The motion thread's status the agent was given."""
    decision_latency_s: float = 0.0
    """The port's estimate of how late this cycle's requests act, s (0 in logs before it)."""
    frame_period_s: float = 0.0
    """The port's estimate of the time to the next decision, s (0: unknown)."""


def _pose12(c: CameraModel) -> tuple[float, ...]:
    t = c.robot_from_camera
    return (*np.asarray(t.rotation).ravel().tolist(), *np.asarray(t.translation).tolist())


def frame_record(frame: SensorFrame, motion: MotionStatus, episode: int) -> FrameRecord:
    o = frame.odometry
    low = frame.lower_camera_model
    return FrameRecord(
        frame.time_s,
        episode,
        (frame.joints.head_yaw, frame.joints.head_pitch),
        (o.x, o.y, o.theta),
        frame.fallen,
        _pose12(frame.camera_model),
        None if low is None else _pose12(low),
        frame.joint_positions_rad,
        frame.imu,
        frame.fsr,
        motion,
        frame.decision_latency_s,
        frame.frame_period_s,
    )


def _rgb(msg: dict[str, Any]) -> NDArray[np.uint8]:
    """The RGB image of a logged YUYV RawImage message."""
    from goalie.perception.image_format import yuyv_to_rgb

    raw = base64.b64decode(msg["data"])
    w, h = int(msg["width"]), int(msg["height"])
    return yuyv_to_rgb(np.frombuffer(raw, np.uint8).reshape(h, w, 2))


def _stamp_s(msg: dict[str, Any]) -> float:
    ts = msg["timestamp"]
    return float(ts["sec"]) + float(ts["nsec"]) * 1e-9


def _camera(k: CameraIntrinsics, pose: tuple[float, ...]) -> CameraModel:
    r = np.array(pose[:9], dtype=np.float64).reshape(3, 3)
    return CameraModel(k, Transform3(r, np.array(pose[9:12], dtype=np.float64)))


@dataclass
class Cycle:
    """One logged cognition cycle, gathered from its messages."""

    ns: int
    frame: dict[str, Any] | None = None
    percepts: dict[str, Any] | None = None
    behavior: dict[str, Any] | None = None
    ball: dict[str, Any] | None = None
    pose: dict[str, Any] | None = None
    image: dict[str, Any] | None = None
    lower_image: dict[str, Any] | None = None
    """The lower camera's image the cycle's vision was given (logged with the upper one)."""


def cycles_of(messages: Iterator[LogMessage], stats: Counter[str]) -> Iterator[Any]:
    """('meta', data), ('reset', data) and ('cycle', Cycle) in log order."""
    cur: Cycle | None = None
    keys = {
        "/keeper/frame": "frame",
        "/keeper/percepts": "percepts",
        "/keeper/behavior": "behavior",
        "/keeper/ball": "ball",
        "/keeper/pose": "pose",
        "/camera/upper/image": "image",
        "/camera/lower/image": "lower_image",
    }
    for m in messages:
        if m.topic == "/meta":
            yield ("meta", m.data)
        elif m.topic == "/keeper/reset":
            if cur is not None:
                yield ("cycle", cur)
                cur = None
            yield ("reset", m.data)
        elif m.topic in keys:
            if m.topic == "/keeper/frame" or cur is None or cur.ns != m.time_ns:
                if cur is not None:
                    yield ("cycle", cur)
                cur = Cycle(m.time_ns)
                if m.topic != "/keeper/frame":
                    stats["cycle_without_frame"] += 1
            setattr(cur, keys[m.topic], m.data)
    if cur is not None:
        yield ("cycle", cur)


class _LoggedOrVision:
    """Perception for the replay: the vision pipeline when the frame has an image, else the
    logged percepts of the cycle."""

    def __init__(self, vision: Any) -> None:
        self.vision = vision
        self.logged = Percepts(0.0)

    def step(self, frame: SensorFrame) -> Percepts:
        if frame.camera is not None:
            p: Percepts = self.vision.step(frame)
            return p
        return self.logged

    def reset(self) -> None:
        self.vision.reset()


@dataclass
class ReplayResult:
    cycles: int = 0
    compared: int = 0
    with_image: int = 0
    differences: list[dict[str, Any]] = field(default_factory=list)
    percept_differences: int = 0
    """Cycles with an image whose re-run percepts differ from the logged ones."""
    skipped: Counter[str] = field(default_factory=Counter)
    log_problems: Counter[str] = field(default_factory=Counter)
    episodes: list[dict[str, Any]] = field(default_factory=list)
    """Per placement: tracks for the HTML replay."""

    def summary(self) -> dict[str, Any]:
        return {
            "cycles": self.cycles,
            "compared": self.compared,
            "with_image": self.with_image,
            "decisions_differing": len(self.differences),
            "percept_differences": self.percept_differences,
            "first_differences": self.differences[:20],
            "skipped": dict(self.skipped),
            "log_problems": dict(self.log_problems),
        }


def _decision(b: dict[str, Any]) -> tuple[Any, Any, Any]:
    return b.get("motion"), b.get("head"), b.get("trace")


def replay(
    path: Path,
    set_items: list[str] | None = None,
    t_from: float | None = None,
    t_to: float | None = None,
    max_differences: int = 1000,
) -> ReplayResult:
    """Replay the log at `path` (a directory of .mcap files or one file)."""
    from goalie.agent import Agent
    from goalie.config import Settings
    from goalie.geometry.field import FieldDimensions, FieldGeometry
    from goalie.geometry.kinematics import NaoDimensions
    from goalie.perception.pipeline import VisionPerception

    res = ReplayResult()
    agent: Agent | None = None
    perception: _LoggedOrVision | None = None
    k_up: CameraIntrinsics | None = None
    k_low: CameraIntrinsics | None = None
    episode: dict[str, Any] | None = None
    motion_kind = ""
    for kind, data in cycles_of(read_log(path, res.log_problems), res.log_problems):
        if kind == "meta":
            s = Settings(robot=data.get("robot"), scenario=data.get("scenario"))
            for item in [*data.get("set", []), *(set_items or [])]:
                s.add_override(item)
            fld = FieldGeometry(s.load(FieldDimensions, "field"))
            robot = s.load(NaoDimensions, "robot")
            uc, lc = robot.upper_camera, robot.lower_camera
            k_up = CameraIntrinsics.from_fov(uc.width, uc.height, uc.vfov_rad)
            k_low = CameraIntrinsics.from_fov(lc.width, lc.height, lc.vfov_rad)
            perception = _LoggedOrVision(VisionPerception.from_settings(s, fld))
            start = Pose2D(fld.own_goal_line_x + 0.25, 0.0, 0.0)
            agent = Agent(
                s, fld, robot, perception, start, np.random.default_rng([data.get("seed", 0), 0])
            )
            continue
        if agent is None or perception is None or k_up is None or k_low is None:
            res.skipped["before_meta"] += 1
            continue
        if kind == "reset":
            agent.localization.rng = np.random.default_rng(data["rng"])
            agent.reset(Pose2D(*data["start"]))
            episode = {"episode": data["episode"], "ball": [], "keeper": [], "motions": []}
            res.episodes.append(episode)
            motion_kind = ""
            continue
        c: Cycle = data
        if c.frame is None or c.behavior is None or c.percepts is None:
            res.skipped["incomplete_cycle"] += 1
            continue
        try:
            fr = from_json(FrameRecord, c.frame)
            logged_percepts = from_json(Percepts, c.percepts)
        except (TypeError, ValueError, KeyError) as e:
            res.skipped[f"bad_record:{type(e).__name__}"] += 1
            continue
        cam = _camera(k_up, fr.camera_pose)
        image = lower = None
        low_cam = None if fr.lower_camera_pose is None else _camera(k_low, fr.lower_camera_pose)
        if c.image is not None:
            try:
                image = CameraFrame(_rgb(c.image), cam, fr.time_s, "rgb", "upper")
                if c.lower_image is not None and low_cam is not None:
                    # the exposures' offset as logged, on the frame's clock
                    t_low = fr.time_s + _stamp_s(c.lower_image) - _stamp_s(c.image)
                    lower = CameraFrame(_rgb(c.lower_image), low_cam, t_low, "rgb", "lower")
            except (KeyError, ValueError, TypeError):
                res.skipped["bad_image"] += 1
        frame = SensorFrame(
            time_s=fr.time_s,
            joints=JointAngles(*fr.head),
            camera=image,
            camera_model=cam,
            odometry=Pose2D(*fr.odometry),
            fallen=fr.fallen,
            lower_camera_model=low_cam,
            lower_camera=lower,
            joint_positions_rad=fr.joint_positions_rad,
            imu=fr.imu,
            fsr=fr.fsr,
            decision_latency_s=fr.decision_latency_s,
            frame_period_s=fr.frame_period_s,
        )
        perception.logged = logged_percepts
        rec = agent.cycle(frame, motion=fr.motion)
        res.cycles += 1
        if image is not None:
            res.with_image += 1
            if to_json(rec.percepts) != c.percepts:
                res.percept_differences += 1
        if episode is not None:
            b = rec.ball.field_position
            episode["ball"].append((fr.time_s, b.x, b.y))
            p = rec.pose.pose
            episode["keeper"].append((fr.time_s, p.x, p.y))
            if rec.behavior.motion.kind != motion_kind:
                motion_kind = rec.behavior.motion.kind
                episode["motions"].append((fr.time_s, motion_kind))
        if (t_from is not None and fr.time_s < t_from) or (t_to is not None and fr.time_s > t_to):
            continue
        res.compared += 1
        new = to_json(rec.behavior)
        if _decision(new) != _decision(c.behavior) and len(res.differences) < max_differences:
            res.differences.append(
                {
                    "time_s": fr.time_s,
                    "episode": fr.episode,
                    "logged": {"motion": c.behavior["motion"], "trace": c.behavior["trace"]},
                    "replayed": {"motion": new["motion"], "trace": new["trace"]},
                }
            )
    return res


def replay_html(res: ReplayResult, log_path: Path, out: Path, settings_items: list[str]) -> None:
    """The replay drawn by the benchmark report's page (goalie.bench.report.html_page)."""
    import json

    from goalie.bench.metrics import EpisodeSummary
    from goalie.bench.report import html_page
    from goalie.bench.runner import EpisodeRecord
    from goalie.config import Settings
    from goalie.geometry.field import FieldDimensions, FieldGeometry

    s = Settings()
    for item in settings_items:
        s.add_override(item)
    fld = FieldGeometry(s.load(FieldDimensions, "field"))
    eps = []
    for i, e in enumerate(res.episodes):
        if not e["keeper"]:
            continue
        summ = EpisodeSummary(i, "replay", "replayed", False, 0.0, tuple(e["motions"]))
        eps.append((f"placement {e['episode']}", EpisodeRecord(summ, e["ball"], e["keeper"])))
    result = {"suite": f"replay of {log_path}", "tier": "lola log", "n": res.cycles, "seed": 0}
    result["policies"] = {}
    md = "Replay summary\n\n" + json.dumps(res.summary(), indent=1)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(html_page(result, md, [], fld, eps))
