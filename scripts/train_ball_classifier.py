"""Train the ball patch classifier (goalie.perception.ball_classifier) and write its weights.

    python scripts/train_ball_classifier.py [--frames 600] [--seed 0] [--real DIR]
        [--out src/goalie/perception/models/ball_classifier.npz]

Positives: the true ball in rendered frames (random keeper views, black-and-white and orange
balls), with jitter of centre and radius. Negatives: patches of the field at random spots sized
as a ball would be there (lines, corners, post bases, the net, the boundary), and the
detector's own candidates that are not the ball. With --real DIR (Pascal VOC layout) the
labelled real images of half A (`split_half`) add positives and hard negatives (this classifier
serves the keeper's path, `detect_balls` with a pose; the pose-free search on real images uses
`ball_verifier`, trained by `scripts/train_ball_verifier.py`). A two-layer perceptron
(16 ReLU units) is fitted with Adam on the logistic loss, all in numpy."""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from goalie.perception import mlp  # noqa: E402
from goalie.perception.ball_classifier import MODEL_PATH, patch_features  # noqa: E402


def rendered_samples(
    n_frames: int, seed: int, realistic_frames: int = 0
) -> tuple[list[np.ndarray], list[int]]:
    import cv2

    from goalie.config import Settings
    from goalie.perception.ball import expected_radius_px
    from goalie.perception.cvtypes import u8
    from goalie.perception.pipeline import VisionPerception
    from goalie.sim.ground_truth import render_random_view
    from goalie.sim.session import KeeperSession, camera_rig_world

    xs: list[np.ndarray] = []
    ys: list[int] = []
    rng = np.random.default_rng(seed)
    runs = [("bw", "clean", n_frames), ("orange", "clean", n_frames // 3)]
    if realistic_frames:
        runs.append(("bw", "realistic", realistic_frames))
    for style, world_name, frames in runs:
        s = Settings()
        s.add_override(f'sim.ball_style="{style}"')
        s.add_override(f'sim.world="{world_name}"')
        world = camera_rig_world(s)
        session = KeeperSession(world)
        sim = session.sim
        posture = session.agent.initial_posture()
        vp = VisionPerception.from_settings(s, world.field)
        # Every candidate reaches the classifier stage's output (for the hard negatives).
        vp.params = dataclasses.replace(
            vp.params, ball=dataclasses.replace(vp.params.ball, min_confidence=0.0)
        )
        orange = style == "orange"
        for _ in range(frames):
            view = render_random_view(sim, posture, rng)
            img, cam, truth = view.image, view.camera, view.truth
            if view.frame is not None:
                # The realistic world: the robot's own (estimated) camera pose sizes the
                # patches and finds the detector's candidates, as in the keeper.
                cam = view.frame.camera
            tb = truth.ball
            if tb is not None and tb.distance_m < 6.0:
                for _ in range(3):
                    j = 0.12 * tb.radius_px
                    f = patch_features(
                        img,
                        tb.pixel[0] + rng.normal(0, j),
                        tb.pixel[1] + rng.normal(0, j),
                        tb.radius_px * rng.uniform(0.85, 1.15),
                        orange,
                    )
                    if f is not None:
                        xs.append(f)
                        ys.append(1)
            # Negatives: random spots on the field, sized as a ball there.
            h, w = img.shape[:2]
            half = u8(cv2.resize(img, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
            vp.process(img, cam, 0.0)
            fe = vp.last_debug.field if vp.last_debug else None
            if fe is None:
                continue
            pts = np.column_stack([rng.uniform(0, w, 40), rng.uniform(0, h, 40)])
            r = expected_radius_px(cam, pts, world.field.ball_radius)
            for (u, v), rr in zip(pts, r, strict=True):
                if not math.isfinite(rr) or rr < 2 or v < fe.rows[int(u)] - rr:
                    continue
                if tb is not None and math.dist((u, v), tb.pixel) < 2.5 * tb.radius_px:
                    continue
                f = patch_features(img, u, v, rr, orange)
                if f is not None:
                    xs.append(f)
                    ys.append(0)
            # Hard negatives: the detector's own candidates (any confidence) away from the ball
            # (robots' hands and feet, shadows, clutter at the boundary).
            if vp.last_debug is not None:
                for c in vp.last_debug.balls:
                    if tb is not None and math.dist(c.centre_px, tb.pixel) < 1.5 * tb.radius_px:
                        continue
                    f = patch_features(img, *c.centre_px, c.expected_radius_px, orange)
                    if f is not None:
                        xs.append(f)
                        ys.append(0)
            # Hard negatives along white paint and goal parts: pixels with high min-channel.
            mn = half.min(axis=2)
            cand = np.argwhere(mn > 150)
            if len(cand):
                for k in rng.choice(len(cand), size=min(15, len(cand)), replace=False):
                    v, u = (cand[k] + 0.5) * 2 - 0.5
                    rr = float(
                        expected_radius_px(cam, np.array([[u, v]]), world.field.ball_radius)[0]
                    )
                    if not math.isfinite(rr) or rr < 2:
                        continue
                    if tb is not None and math.dist((u, v), tb.pixel) < 2.5 * tb.radius_px:
                        continue
                    f = patch_features(img, u, v, rr, orange)
                    if f is not None:
                        xs.append(f)
                        ys.append(0)
        session.close()
    return xs, ys


def real_samples(d: Path, seed: int) -> tuple[list[np.ndarray], list[int]]:
    import cv2

    from goalie.bench.vision_dataset import iou, read_voc, split_half
    from goalie.config import Settings
    from goalie.perception.ball_proposals import ball_proposals
    from goalie.perception.cvtypes import u8
    from goalie.perception.field_boundary import extract_field
    from goalie.perception.params import VisionParams

    p = Settings().load(VisionParams, "vision")
    rng = np.random.default_rng(seed)
    xs: list[np.ndarray] = []
    ys: list[int] = []
    items = [it for it in read_voc(d) if split_half(it.path) == "A"]
    for it in items:
        bgr = cv2.imread(str(it.path))
        if bgr is None:
            continue
        rgb = np.ascontiguousarray(bgr[:, :, ::-1])
        h, w = rgb.shape[:2]
        for b in it.balls:
            cx, cy, r = (b[0] + b[2]) / 2, (b[1] + b[3]) / 2, (b[2] - b[0] + b[3] - b[1]) / 4
            for _ in range(3):
                f = patch_features(
                    rgb,
                    cx + rng.normal(0, 0.1 * r),
                    cy + rng.normal(0, 0.1 * r),
                    r * rng.uniform(0.85, 1.15),
                )
                if f is not None:
                    xs.append(f)
                    ys.append(1)
        half = u8(cv2.resize(rgb, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
        fe = extract_field(rgb, p.field, half)
        if fe is None:
            continue
        # Hard negatives: the pose-free search's proposals away from the labelled ball.
        for _c, u, v, r in ball_proposals(rgb, fe.rows, p.ball_search):
            box = (u - r, v - r, u + r, v + r)
            if any(iou(box, b) > 0.2 for b in it.balls):
                continue
            f = patch_features(rgb, u, v, r)
            if f is not None:
                xs.append(f)
                ys.append(0)
    return xs, ys


def train(
    x: np.ndarray, y: np.ndarray, seed: int, hidden: int = 16, epochs: int = 600
) -> dict[str, np.ndarray]:
    return mlp.train(x, y, seed, hidden, epochs, lr=0.01, weight_decay=1e-4)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=600)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--realistic-frames", type=int, default=0, help="also frames of the realistic world"
    )
    ap.add_argument("--real", help="Pascal VOC folder of labelled real images (every other used)")
    ap.add_argument("--out", default=str(MODEL_PATH))
    a = ap.parse_args()
    xs, ys = rendered_samples(a.frames, a.seed, a.realistic_frames)
    if a.real:
        rx, ry = real_samples(Path(a.real), a.seed)
        xs += rx
        ys += ry
    x = np.array(xs)
    y = np.array(ys, float)
    idx = np.random.default_rng(a.seed).permutation(len(y))
    x, y = x[idx], y[idx]
    n_val = len(y) // 5
    w = train(x[n_val:], y[n_val:], a.seed)
    pv = mlp.forward(w, x[:n_val])
    acc = float(((pv >= 0.5) == (y[:n_val] == 1)).mean())
    tp = float(((pv >= 0.5) & (y[:n_val] == 1)).sum())
    print(
        f"samples {len(y)} (positives {int(y.sum())}); validation accuracy {acc:.3f}, "
        f"recall {tp / max(1, (y[:n_val] == 1).sum()):.3f}"
    )
    w = train(x, y, a.seed)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(a.out, **{k: v.astype(np.float32) for k, v in w.items()})
    print(f"wrote {a.out} ({Path(a.out).stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
