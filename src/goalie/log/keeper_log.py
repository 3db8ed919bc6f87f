"""What the keeper writes into its log each cognition cycle (the channels `goalie replay`
reads), shared by the robot port and tests."""

from __future__ import annotations

import base64
from typing import Any

import numpy as np
from numpy.typing import NDArray

from goalie.log.codec import schema_of
from goalie.log.mcap_log import RAW_IMAGE_SCHEMA, McapLog
from goalie.log.replay import FrameRecord, frame_record
from goalie.representations.behavior import BehaviorOutput
from goalie.representations.modeling import BallModel, ShotPrediction
from goalie.representations.motion import MotionStatus
from goalie.representations.perception import Percepts
from goalie.representations.sensor import SensorFrame

POSE_SCHEMA: dict[str, Any] = {
    "title": "goalie.PoseEstimate",
    "type": "object",
    "properties": {
        "pose": {"type": "array", "items": {"type": "number"}, "description": "x m, y m, theta"},
        "covariance": {"type": "array", "items": {"type": "array", "items": {"type": "number"}}},
        "confident": {"type": "boolean"},
        "particles": {
            "type": "array",
            "items": {"type": "array", "items": {"type": "number"}},
            "description": "x, y, theta of the first N particles",
        },
    },
}


def declare_keeper_channels(m: McapLog) -> None:
    m.channel("/keeper/frame", schema_of(FrameRecord))
    m.channel("/keeper/percepts", schema_of(Percepts))
    m.channel("/keeper/pose", POSE_SCHEMA)
    m.channel("/keeper/ball", schema_of(BallModel))
    m.channel("/keeper/shot", schema_of(ShotPrediction))
    m.channel("/keeper/behavior", schema_of(BehaviorOutput))
    m.channel("/camera/upper/image", RAW_IMAGE_SCHEMA)
    m.channel("/camera/lower/image", RAW_IMAGE_SCHEMA)


def log_reset(m: McapLog, time_s: float, episode: int, start: Any, rng: list[int]) -> None:
    m.put(
        "/keeper/reset",
        int(time_s * 1e9),
        {"episode": episode, "start": [start.x, start.y, start.theta], "rng": rng},
    )


def raw_image(name: str, yuyv: NDArray[np.uint8], exposure_s: float) -> dict[str, Any]:
    """A foxglove.RawImage message of a YUYV image."""
    h, w = yuyv.shape[:2]
    sec = int(exposure_s)
    return {
        "timestamp": {"sec": sec, "nsec": int((exposure_s - sec) * 1e9)},
        "frame_id": name,
        "width": w,
        "height": h,
        "encoding": "yuyv",
        "step": 2 * w,
        "data": base64.b64encode(yuyv.tobytes()).decode("ascii"),
    }


def log_cycle(
    m: McapLog,
    frame: SensorFrame,
    status: MotionStatus,
    episode: int,
    rec: Any,
    particles: NDArray[np.float64],
    images: tuple[tuple[str, NDArray[np.uint8], float], ...] = (),
) -> None:
    """One cycle: its inputs (frame, motion status, images given) and outputs (`rec`, a
    `goalie.agent.CycleRecord`), all at the frame's time."""
    ns = int(frame.time_s * 1e9)
    m.put("/keeper/frame", ns, frame_record(frame, status, episode))
    m.put("/keeper/percepts", ns, rec.percepts)
    pose = rec.pose
    m.put(
        "/keeper/pose",
        ns,
        {
            "pose": [pose.pose.x, pose.pose.y, pose.pose.theta],
            "covariance": [list(r) for r in pose.covariance],
            "confident": pose.confident,
            "particles": np.round(particles, 4).tolist(),
        },
    )
    m.put("/keeper/ball", ns, rec.ball)
    m.put("/keeper/shot", ns, rec.shot)
    m.put("/keeper/behavior", ns, rec.behavior)
    for name, yuyv, t in images:
        m.put(f"/camera/{name}/image", ns, raw_image(name, yuyv, t))
