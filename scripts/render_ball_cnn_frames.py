"""Render the realistic-world frames the ball network is trained on, once, into a cache.

    python scripts/render_ball_cnn_frames.py [--frames 1500] [--lower-every 3] [--seed 100]
        [--world realistic|clean] [--out runs/ball_cnn/frames]

Each frame is a `render_random_view` of the realistic world (robots, the SPL ball's print,
hall light, NAO camera noise, blur, rolling shutter, YUYV), upper camera, or the lower one
(ball near the feet) for every `--lower-every`-th frame. Written per frame: NNNNN.png (RGB as
the robot's YUYV decodes) and NNNNN.json (the truth ball's pixel, radius and distance, robot
boxes (the shooter included, with the arms' and toes' margin), the radius a ball would have
per image row from the robot's *estimated* camera pose, as the keeper's path computes it, and
the keeper path's dark-blob candidates of the upper camera, the spots the network is asked
about besides the proposals). `--world clean` renders the clean world instead (no camera
effects and its own ball print: the noise-free frames the network must also know; its own
folder and seed). Frames already in --out are skipped, so an interrupted run resumes. Seeded;
the benchmark's seeds (0..10) are not used. runs/ is gitignored; regenerate with the same
command."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from goalie.config import Settings  # noqa: E402
from goalie.geometry.camera import CameraModel  # noqa: E402
from goalie.perception.ball import dark_blob_spots, expected_radius_rows  # noqa: E402
from goalie.perception.cvtypes import u8  # noqa: E402
from goalie.perception.field_boundary import extract_field  # noqa: E402
from goalie.perception.params import VisionParams  # noqa: E402
from goalie.sim.ground_truth import (  # noqa: E402
    ROBOT_VISUAL_MARGIN_M,
    render_random_view,
    robot_boxes,
)
from goalie.sim.session import KeeperSession, camera_rig_world  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=1500)
    ap.add_argument("--lower-every", type=int, default=3)
    ap.add_argument("--seed", type=int, default=100)
    ap.add_argument("--world", choices=("realistic", "clean"), default="realistic")
    ap.add_argument("--out", default=str(ROOT / "runs" / "ball_cnn" / "frames"))
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    st = Settings()
    st.add_override(f'sim.world="{a.world}"')
    world = camera_rig_world(st)
    session = KeeperSession(world)
    sim = session.sim
    posture = session.agent.initial_posture()
    r_ball = world.field.ball_radius
    vp = st.load(VisionParams, "vision")
    t0 = time.time()
    try:
        for i in range(a.frames):
            stem = out / f"{i:05d}"
            if stem.with_suffix(".json").is_file():
                continue
            # One generator per frame: a frame does not depend on which ones were skipped.
            rng = np.random.default_rng([a.seed, i])
            lower = a.lower_every > 0 and i % a.lower_every == a.lower_every - 1
            view = render_random_view(sim, posture, rng, lower=lower)
            cam = view.frame.camera if view.frame is not None else view.camera
            tb = view.truth.ball
            meta = {
                "lower": lower,
                "ball": None
                if tb is None
                else {
                    "pixel": list(tb.pixel),
                    "radius_px": tb.radius_px,
                    "distance_m": tb.distance_m,
                    "counted": tb.counted,
                },
                "robots": [
                    list(b)
                    for b in robot_boxes(view.camera, view.pose, view.robots, ROBOT_VISUAL_MARGIN_M)
                ],
                "blob_spots": [] if lower else blob_spots(view.image, cam, r_ball, vp),
                "expected_rows": [
                    None if not np.isfinite(x) else round(float(x), 3)
                    for x in expected_radius_rows(cam, r_ball)
                ],
            }
            cv2.imwrite(str(stem.with_suffix(".png")), view.image[:, :, ::-1])
            stem.with_suffix(".json").write_text(json.dumps(meta))
            if i % 50 == 0:
                print(f"frame {i} {time.time() - t0:.0f}s", flush=True)
    finally:
        session.close()
    return 0


def blob_spots(
    image: np.ndarray, cam: CameraModel, r_ball: float, vp: VisionParams
) -> list[list[float]]:
    """The dark-blob spots (u, v, r) the keeper's cnn path gives the network (as
    `VisionPerception.process` computes them)."""
    h, w = image.shape[:2]
    half = u8(cv2.resize(image, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
    fe = extract_field(image, vp.field, half)
    if fe is None:
        return []
    half_hsv = u8(cv2.cvtColor(half, cv2.COLOR_RGB2HSV))
    field_half = u8(cv2.resize(fe.mask_small, (w // 2, h // 2), interpolation=cv2.INTER_NEAREST))
    spots = dark_blob_spots(
        u8(image), half_hsv, field_half, cam, r_ball, vp.ball, vp.field, fe.rows
    )
    return [[round(float(x), 2) for x in row] for row in spots]


if __name__ == "__main__":
    raise SystemExit(main())
