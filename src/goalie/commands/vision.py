"""`goalie vision IMAGE... --out DIR`: run the vision pipeline on image files and write overlays
(field boundary, corners with their type letter, posts, ball) as PNG and the percepts as JSON.

A plain image has no camera pose: the pipeline then assumes a NAO standing upright with the
upper camera, the head at `--head-yaw` / `--head-pitch` (default 0 and 0.35 rad, looking at the
field in front) and the knee bend of the standing posture (`--knee`, rad), intrinsics from the
profile's camera TOML (config camera.toml, the ideal NAO camera by default) unless `--camera
TOML` gives others; intrinsics are scaled to the image size. With `vision.ball_detector = "cnn"`
the ball is searched over all sizes (the pose-free search), not at the sizes the assumed pose
gives."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from goalie.output import write_json

DEFAULT_HEAD_PITCH_RAD = 0.35


def _percepts_json(p: Any) -> dict[str, Any]:
    return {
        "time_s": p.time_s,
        "balls": [
            {
                "position_m": [b.position.x, b.position.y],
                "pixel": list(b.pixel) if b.pixel else None,
                "radius_px": b.radius_px,
                "confidence": b.confidence,
            }
            for b in p.balls
        ],
        "landmarks": [
            {
                "kind": lm.kind,
                "position_m": [lm.position.x, lm.position.y],
                "orientation_rad": lm.orientation,
                "side": lm.side,
                "pixel": list(lm.pixel) if lm.pixel else None,
            }
            for lm in p.landmarks
        ],
        "boundary_polygon": [list(q) for q in p.boundary.polygon] if p.boundary else None,
        "rejected": dict(p.rejected),
    }


def run(args: argparse.Namespace) -> int:
    import cv2
    import numpy as np

    from goalie.commands.common import CliError, settings_from_args
    from goalie.geometry.camera import CameraIntrinsics
    from goalie.geometry.field import FieldDimensions, FieldGeometry
    from goalie.geometry.frames import Pose2D
    from goalie.geometry.kinematics import NaoDimensions, camera_model
    from goalie.motion.engine import MotionParams
    from goalie.perception.calibration import CameraCalibration, read_camera_toml
    from goalie.perception.overlay import draw_overlay
    from goalie.perception.pipeline import VisionPerception
    from goalie.representations.sensor import CameraFrame, JointAngles, SensorFrame

    settings = settings_from_args(args)
    field = FieldGeometry(settings.load(FieldDimensions, "field"))
    nao = settings.load(NaoDimensions, "robot")
    vp = VisionPerception.from_settings(settings, field)
    if vp.model_error is not None:
        raise CliError(vp.model_error)
    # The pose is only assumed: the cnn detector searches all ball sizes.
    vp.pose_free = True
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    motion = settings.load(MotionParams, "motion")
    calibrated = (
        read_camera_toml(Path(args.camera))
        if args.camera
        else settings.load(CameraCalibration, "camera").upper_camera.to_intrinsics()
    )
    for name in args.images:
        path = Path(name)
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR) if path.is_file() else None
        if bgr is None:
            raise CliError(f"cannot read image {path} (missing, truncated or not an image)")
        rgb = np.ascontiguousarray(bgr[:, :, ::-1], dtype=np.uint8)
        h, w = rgb.shape[:2]
        k = calibrated
        if (k.width, k.height) != (w, h):
            # Same lens at another resolution: scale the intrinsics.
            sx, sy = w / k.width, h / k.height
            k = CameraIntrinsics(w, h, k.fx * sx, k.fy * sy, k.cx * sx, k.cy * sy, k.distortion)
        knee = args.knee if args.knee is not None else motion.stand_knee_rad
        cam = camera_model(
            nao, nao.torso_height(knee), args.head_yaw, args.head_pitch, intrinsics=k
        )
        frame = SensorFrame(
            time_s=0.0,
            joints=JointAngles(args.head_yaw, args.head_pitch),
            camera=CameraFrame(rgb, cam, 0.0),
            camera_model=cam,
            odometry=Pose2D(0.0, 0.0, 0.0),
            fallen=False,
        )
        percepts = vp.step(frame)
        overlay = draw_overlay(rgb, percepts)
        cv2.imwrite(str(out / f"{path.stem}_overlay.png"), overlay[:, :, ::-1])
        write_json(out / f"{path.stem}_percepts.json", _percepts_json(percepts))
        nb = len(percepts.balls)
        nl = len(percepts.landmarks)
        print(
            f"{path.name}: {nb} ball(s), {nl} landmark(s)"
            + (f", rejected {dict(percepts.rejected)}" if percepts.rejected else "")
        )
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("vision", parents=[common], help="run the vision on images, write overlays")
    p.add_argument("images", nargs="+", help="image files (PNG, JPEG)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--head-yaw", type=float, default=0.0, help="rad (default 0)")
    p.add_argument(
        "--head-pitch",
        type=float,
        default=DEFAULT_HEAD_PITCH_RAD,
        help=f"rad, positive looks down (default {DEFAULT_HEAD_PITCH_RAD})",
    )
    p.add_argument(
        "--knee", type=float, default=None, help="knee bend, rad (default: standing posture)"
    )
    p.add_argument(
        "--camera",
        help="camera TOML from `goalie calibrate` (default: the profile's camera.toml)",
    )
    p.set_defaults(func=run)
