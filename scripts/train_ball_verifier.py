"""Train the ball verifier (goalie.perception.ball_verifier) for the pose-free ball search.

    python scripts/train_ball_verifier.py [--frames 400] [--seed 0]
        [--real DIR --format voc|yolo|coco] [--half A|B] [--hidden 32] [--epochs 800]
        [--out src/goalie/perception/models/ball_verifier.npz]

Samples are the spots the detector itself looks at: `ball_proposals` over scales, each at the
radius factors of `vision.toml [ball_search]`.
- Rendered frames (random keeper views with the black-and-white ball, `sim.ground_truth`): the
  true ball with jitter of centre and radius is positive; proposals away from it, and spots
  near it with a wrong centre or radius, are negative.
- With --real DIR: the labelled real images of one half (`split_half`, blocks of consecutive
  frames; --half, A by default) that carry a label (unlabelled NimbRo images often show a ball
  all the same, so they are not used as negatives), the same way, with augmentation of the
  positives (mirror, colour gain per channel, brightness, blur, noise). The other half is never
  seen; the weights file records the stems of the images of the training half, and
  `goalie bench vision --dataset` reports the others as `ball_unseen`.
A two-layer perceptron (ReLU) is fitted with Adam on the class-weighted logistic loss, in
numpy, seeded. Prints the detector's precision/recall on the held-out half (top detection per
image, IoU >= 0.5) when --real is given."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from goalie.bench.vision_dataset import READERS, iou, split_half  # noqa: E402
from goalie.config import Settings  # noqa: E402
from goalie.perception import mlp  # noqa: E402
from goalie.perception.ball_proposals import ball_proposals  # noqa: E402
from goalie.perception.ball_verifier import (  # noqa: E402
    MODEL_PATH,
    crop_patch,
    patch_vector,
)
from goalie.perception.params import BallSearchParams, VisionParams  # noqa: E402

Arr = np.ndarray


def circle_box(u: float, v: float, r: float) -> tuple[float, float, float, float]:
    return (u - r, v - r, u + r, v + r)


def augment(patch: Arr, rng: np.random.Generator) -> Arr:
    """Mirror, colour gain per channel, brightness, and now and then blur or noise (other
    cameras: another colour cast, exposure, motion blur, sensor noise)."""
    import cv2

    p = patch[:, ::-1] if rng.random() < 0.5 else patch
    gain = rng.uniform(0.85, 1.15, 3) * rng.uniform(0.7, 1.3)
    q = p.astype(np.float64) * gain
    if rng.random() < 0.3:
        q = cv2.GaussianBlur(q, (0, 0), rng.uniform(0.5, 1.5))
    if rng.random() < 0.3:
        q = q + rng.normal(0, rng.uniform(2, 8), q.shape)
    return np.ascontiguousarray(np.clip(q, 0, 255).astype(np.uint8))


def image_samples(
    img: Arr,
    rows: Arr | None,
    balls: list[tuple[float, float, float, float]],
    sp: BallSearchParams,
    rng: np.random.Generator,
    n_pos: int,
    aug: bool,
) -> tuple[list[Arr], list[int]]:
    """Positives around each labelled box and negatives from the proposals and near misses."""
    xs: list[Arr] = []
    ys: list[int] = []

    def add(u: float, v: float, r: float, y: int, do_aug: bool) -> None:
        p = crop_patch(img, u, v, r)
        if p is None:
            return
        if do_aug:
            p = augment(p, rng)
        xs.append(patch_vector(np.ascontiguousarray(p)))
        ys.append(y)

    for b in balls:
        cx, cy = (b[0] + b[2]) / 2, (b[1] + b[3]) / 2
        r = (b[2] - b[0] + b[3] - b[1]) / 4
        if r < 2:
            continue
        for k in range(n_pos):
            j = 0.08 * r
            add(
                cx + rng.normal(0, j),
                cy + rng.normal(0, j),
                r * rng.uniform(0.88, 1.12),
                1,
                aug and k > 0,
            )
        # Near misses: the ball off centre, or a radius far from its own.
        for _ in range(3):
            a = rng.uniform(0, 2 * math.pi)
            d = rng.uniform(0.6, 1.2) * r
            add(cx + d * math.cos(a), cy + d * math.sin(a), r * rng.uniform(0.8, 1.2), 0, aug)
        add(cx, cy, r * rng.uniform(0.4, 0.55), 0, aug)
        add(cx, cy, r * rng.uniform(1.8, 2.4), 0, aug)
    for _c, u, v, r in ball_proposals(img, rows, sp):
        for k in sp.radius_factors:
            rr = r * k
            box = circle_box(u, v, rr)
            best = max((iou(box, b) for b in balls), default=0.0)
            if best < 0.3:
                # Negatives augmented as often as positives: the augmentation itself must not
                # tell the classes apart.
                add(u, v, rr, 0, aug and rng.random() < 0.5)
    return xs, ys


def rendered_samples(n_frames: int, seed: int, sp: BallSearchParams) -> tuple[list[Arr], list[int]]:
    from goalie.perception.pipeline import VisionPerception
    from goalie.sim.ground_truth import render_random_view
    from goalie.sim.session import KeeperSession, camera_rig_world

    rng = np.random.default_rng(seed)
    s = Settings()
    s.add_override('sim.ball_style="bw"')
    world = camera_rig_world(s)
    session = KeeperSession(world)
    sim = session.sim
    posture = session.agent.initial_posture()
    vp = VisionPerception.from_settings(s, world.field)
    xs: list[Arr] = []
    ys: list[int] = []
    for _ in range(n_frames):
        view = render_random_view(sim, posture, rng)
        img, cam, truth = view.image, view.camera, view.truth
        vp.process(img, cam, 0.0)
        fe = vp.last_debug.field if vp.last_debug else None
        balls = []
        tb = truth.ball
        if tb is not None and tb.distance_m < 6.0:
            balls.append(circle_box(tb.pixel[0], tb.pixel[1], tb.radius_px))
        x, y = image_samples(img, fe.rows if fe else None, balls, sp, rng, 3, True)
        xs += x
        ys += y
    session.close()
    return xs, ys


def read_rgb(path: Path) -> Arr | None:
    import cv2

    bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    return None if bgr is None else np.ascontiguousarray(bgr[:, :, ::-1])


def field_rows(rgb: Arr, p: VisionParams) -> Arr | None:
    import cv2

    from goalie.perception.field_boundary import extract_field

    h, w = rgb.shape[:2]
    half = np.asarray(cv2.resize(rgb, (w // 2, h // 2), interpolation=cv2.INTER_AREA), np.uint8)
    fe = extract_field(rgb, p.field, half)
    return None if fe is None else fe.rows


def real_samples(items: list, p: VisionParams, seed: int) -> tuple[list[Arr], list[int]]:
    rng = np.random.default_rng(seed + 1)
    xs: list[Arr] = []
    ys: list[int] = []
    for it in items:
        rgb = read_rgb(it.path)
        if rgb is None:
            continue
        x, y = image_samples(rgb, field_rows(rgb, p), it.balls, p.ball_search, rng, 8, True)
        xs += x
        ys += y
    return xs, ys


def train(x: Arr, y: Arr, seed: int, hidden: int, epochs: int, batch: int = 4096) -> dict[str, Arr]:
    # Positives weigh half the class ratio (as tuned when the verifier was first trained).
    return mlp.train(
        x, y, seed, hidden, epochs, lr=0.003, weight_decay=1e-3, positive_weight=0.5, batch=batch
    )


def evaluate(items: list, p: VisionParams, w: dict[str, Arr]) -> tuple[int, int, int]:
    """tp, fp, fn of the top detection per image (IoU >= 0.5)."""
    from goalie.perception.ball import detect_balls_without_pose
    from goalie.perception.ball_verifier import BallVerifier

    ver = BallVerifier({k: np.asarray(a, np.float64) for k, a in w.items()})
    tp = fp = fn = 0
    for it in items:
        rgb = read_rgb(it.path)
        if rgb is None:
            continue
        dets = detect_balls_without_pose(rgb, field_rows(rgb, p), p.ball_search, ver)[:1]
        hit = False
        for c in dets:
            box = circle_box(c.centre_px[0], c.centre_px[1], c.radius_px)
            if any(iou(box, b) >= 0.5 for b in it.balls):
                hit = True
                tp += 1
            else:
                fp += 1
        fn += len(it.balls) - int(hit)
    return tp, fp, fn


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--frames", type=int, default=400)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--real", help="folder of labelled real images")
    ap.add_argument("--format", default="voc", choices=sorted(READERS))
    ap.add_argument("--half", default="A", choices=["A", "B"], help="half of --real trained on")
    ap.add_argument("--hidden", type=int, default=32)
    ap.add_argument("--epochs", type=int, default=300)
    ap.add_argument("--out", default=str(MODEL_PATH))
    a = ap.parse_args()
    p = Settings().load(VisionParams, "vision")
    xs: list[Arr] = []
    ys: list[int] = []
    if a.frames > 0:
        xs, ys = rendered_samples(a.frames, a.seed, p.ball_search)
        print(f"rendered: {len(ys)} samples, {sum(ys)} positive", flush=True)
    train_items: list = []
    train_half: list = []
    test_items: list = []
    if a.real:
        items = READERS[a.format](Path(a.real))
        # Images without a label are left out of training: the NimbRo set has balls in many
        # of them (the labels are incomplete), and their proposals would teach "no ball".
        train_half = [it for it in items if split_half(it.path) == a.half]
        train_items = [it for it in train_half if it.balls]
        test_items = [it for it in items if split_half(it.path) != a.half]
        rx, ry = real_samples(train_items, p, a.seed)
        print(
            f"real half {a.half}: {len(train_items)} images, {len(ry)} samples, "
            f"{sum(ry)} positive; {len(test_items)} images held out",
            flush=True,
        )
        xs += rx
        ys += ry
    x = np.array(xs)
    y = np.array(ys, float)
    w = train(x, y, a.seed, a.hidden, a.epochs)
    pr = mlp.forward(w, x)
    print(f"training accuracy {float(((pr >= 0.5) == (y == 1)).mean()):.4f}", flush=True)
    if test_items:
        tp, fp, fn = evaluate(test_items, p, w)
        print(
            f"held-out half: precision {tp / max(1, tp + fp):.3f} recall {tp / max(1, tp + fn):.3f}"
            f" (tp {tp} fp {fp} fn {fn})"
        )
    out = {k: v.astype(np.float32) for k, v in w.items()}
    # Every image of the training half counts as seen (the unlabelled ones were not fitted on,
    # but they are neighbours in time of those that were).
    seen = np.array(sorted(it.path.stem for it in train_half), dtype=np.str_)
    Path(a.out).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(a.out, trained_on=seen, **out)  # type: ignore[arg-type]
    print(f"wrote {a.out} ({Path(a.out).stat().st_size} bytes)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
