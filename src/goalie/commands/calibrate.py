"""`goalie calibrate IMAGES... --pattern COLSxROWS --square M [--out camera.toml]`: camera
intrinsics from chessboard images (thesis §4.2.3) with OpenCV, written as a camera TOML for a
robot profile (config/robots/NAME/camera.toml). COLSxROWS counts inner corners."""

from __future__ import annotations

import argparse
import re
from pathlib import Path
from typing import Any


def parse_pattern(text: str) -> tuple[int, int]:
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text)
    if not m or int(m.group(1)) < 2 or int(m.group(2)) < 2:
        raise ValueError(f"--pattern {text!r}: expected COLSxROWS of inner corners, e.g. 9x6")
    return int(m.group(1)), int(m.group(2))


def run(args: argparse.Namespace) -> int:
    import cv2
    import numpy as np

    from goalie.commands.common import CliError
    from goalie.perception.calibration import calibrate, camera_toml

    try:
        pattern = parse_pattern(args.pattern)
    except ValueError as e:
        raise CliError(str(e)) from None
    if not args.square > 0:
        raise CliError("--square must be a positive length in metres")
    images = []
    for name in args.images:
        img = cv2.imread(name, cv2.IMREAD_COLOR)
        if img is None:
            raise CliError(f"cannot read image {name}")
        images.append((name, np.asarray(img, np.uint8)))
    res = calibrate(images, pattern, args.square, fix_distortion=args.no_distortion)
    if res is None:
        raise CliError(f"the {pattern[0]}x{pattern[1]} pattern was found in fewer than 3 images")
    k = res.intrinsics
    text = camera_toml(k, res.rms_px, f"{len(res.used)} images, pattern {args.pattern}")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(
        f"fx {k.fx:.2f}  fy {k.fy:.2f}  cx {k.cx:.2f}  cy {k.cy:.2f}  rms {res.rms_px:.3f} px"
        f"  ({len(res.used)} used, {len(res.skipped)} skipped) -> {out}"
    )
    return 0


def register(sub: Any, common: argparse.ArgumentParser) -> None:
    p = sub.add_parser("calibrate", help="camera intrinsics from chessboard images")
    p.add_argument("images", nargs="+")
    p.add_argument("--pattern", required=True, help="inner corners COLSxROWS, e.g. 9x6")
    p.add_argument("--square", type=float, required=True, help="square side, metres")
    p.add_argument("--out", default="camera.toml", help="camera TOML to write")
    p.add_argument(
        "--no-distortion", action="store_true", help="calibrate an ideal pinhole (no distortion)"
    )
    p.set_defaults(func=run)
