"""Train the learned patch detector (goalie.perception.ball_cnn) and export it to ONNX.

    python scripts/render_ball_cnn_frames.py --frames 2400            # once: the frame cache
    python scripts/render_ball_cnn_frames.py --frames 900 --world clean --seed 101 \
        --out runs/ball_cnn/frames_clean                              # and the clean world's
    python scripts/train_ball_cnn.py data  [--frames runs/ball_cnn/frames] [--seed 0]
        [--clean-frames runs/ball_cnn/frames_clean | none]
        [--real /work/shared/data/real-dev] [--cache runs/ball_cnn/patches.npz]
        [--mine MODEL.onnx | none] [--hard-copies 3]
    python scripts/train_ball_cnn.py train [--epochs 20] [--seed 0] [--threads 1]
        [--input-side 24|32] [--widths 8,16,32] [--hidden 96] [--max-samples N]
        [--cache runs/ball_cnn/patches.npz] [--out src/goalie/perception/models/ball_cnn.onnx]

The shipped model: the realistic render, `data --clean-frames none` as it was then (mining with
the model before it; background spots thinned before mining), `train --epochs 12
--max-samples 120000 --threads 1 --input-side 24 --widths 8,16,32 --hidden 96`. The retrained
model of commit 1b41f02 (not shipped: fewer pixels-tier saves, docs/benchmark.md, "NimbRo's
false balls"): both renders above, `data` with the defaults (mining with the shipped model),
the same `train` with `--max-samples 130000`.

`data` (numpy/OpenCV only) builds the patch set; `train` needs PyTorch (`pip install
.[train]`), one or two threads. Both are seeded; the same arguments give the same weights.

Data recipe (every sample is a candidate the detector itself would look at: `ball_proposals`
pose-free over all radii and, on rendered frames, pose-guided by the radius per row the
robot's estimated camera pose gives, plus jittered spots around each true ball, plus spots on
robot parts at ball-like scales):
- realistic-world frames (`scripts/render_ball_cnn_frames.py`: robots, the SPL ball's print,
  hall light, camera noise, blur, rolling shutter, YUYV; two thirds upper camera, one third
  lower camera with the ball near the feet), and clean-world frames (`--world clean`: no
  camera effects, the clean world's own ball print; the same split of cameras). Frames whose
  number is a multiple of 10 are the fixed validation split, never trained on;
- the labelled NimbRo frames of split half A (`split_half`); half B is validation. The NaoTH
  and TORSO-21 sets are never trained on (held-out test sets);
- augmentation on every training frame but the first copy: colour gain per channel,
  brightness/contrast, gamma, Gaussian noise, blur, motion blur, JPEG, YUYV chroma round trip,
  mirror (real frames), and pasted synthetic black-and-white ball prints (with shading and a
  shadow; labelled balls) and robot-like grey shapes (labelled robots).
Labels per candidate (u, v, r) against each true ball (centre c, radius R): ball when
|(u, v) - c| < 0.5 R and 0.55 < r / R < 1.8 (regression targets (c - (u, v)) / r, log(R / r));
background when no ball box overlaps the candidate's box with IoU > 0.1 (robot when its centre
lies in a robot box); else not used. A rendered ball hidden behind a robot is neither.
Besides the detector's own candidates: the keeper path's dark-blob spots (stored with each
rendered frame) and spots on each robot's feet at the size a ball would have there. Hard
negatives: each non-ball training sample the `--mine` model takes for a ball (p > HARD_P) is
added `--hard-copies` more times, jittered; they are never thinned away, neither by the random
thinning of background spots per frame (the model is asked about every spot first) nor by
`--max-samples`."""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from goalie.bench.vision_dataset import READERS, iou, split_half  # noqa: E402
from goalie.config import Settings  # noqa: E402
from goalie.perception.ball_cnn import (  # noqa: E402
    CLASSES,
    CONTEXT,
    INPUT_SIDES,
    MODEL_PATH,
    PATCH,
    crop_patch,
    to_input,
)
from goalie.perception.ball_proposals import ball_proposals  # noqa: E402
from goalie.perception.field_boundary import extract_field  # noqa: E402
from goalie.perception.image_format import rgb_to_yuyv, yuyv_to_rgb  # noqa: E402
from goalie.perception.params import VisionParams  # noqa: E402

Arr = np.ndarray
Box = tuple[float, float, float, float]
REAL_SETS = (("nimbro-train-subset", "voc"),)
"""Real sets trained on (half A); NaoTH and TORSO-21 are held out entirely."""
VAL = 10
"""Added to a sample's source code when it belongs to the validation split."""
SOURCES = ("upper", "lower", "nimbro", "clean_upper", "clean_lower")
"""Sample sources (`src % VAL`): realistic-world upper / lower camera, NimbRo, clean-world
upper / lower camera."""
CLEAN = 3
"""Added to a rendered frame's source code when it comes from the clean world."""
THRESHOLDS = (0.5, 0.7, 0.8, 0.9, 0.95, 0.98, 0.99, 0.995, 0.999)
"""p(ball) thresholds the validation figures are given at (the detector's are chosen there)."""
HARD_P = 0.3
"""A non-ball sample the mining model gives p(ball) above this is a hard negative."""
Rng = np.random.Generator


# ---------------------------------------------------------------- synthetic objects


def draw_bw_ball(img: Arr, cx: float, cy: float, r: float, rng: np.random.Generator) -> None:
    """Paste a black-and-white ball print (shaded white disc, dark pentagon patches, a shadow)
    into `img` in place, drawn at 4x and area-averaged for soft edges."""
    s = 4
    m = math.ceil(1.6 * r) + 2
    x0, y0 = round(cx) - m, round(cy) - m
    size = 2 * m + 1
    h, w = img.shape[:2]
    if x0 + size <= 0 or y0 + size <= 0 or x0 >= w or y0 >= h:
        return
    big = size * s
    c = ((cx - x0) * s + s / 2, (cy - y0) * s + s / 2)
    rr = r * s
    yy, xx = np.mgrid[0:big, 0:big].astype(np.float32)
    d = np.hypot(xx - c[0], yy - c[1]) / rr
    disc = d <= 1.0
    # Shadow on the grass below-right of the ball.
    shadow = np.hypot((xx - c[0] - 0.15 * rr) / 1.1, (yy - c[1] - 0.75 * rr) / 0.45) / rr <= 1.0
    white = rng.uniform(170, 255)
    tint = rng.uniform(0.9, 1.05, 3)
    light = np.clip(1.0 - 0.35 * d**2 - 0.15 * (yy - c[1]) / rr * rng.uniform(0, 1), 0.3, 1.0)
    col = np.empty((big, big, 3), np.float32)
    for k in range(3):
        col[..., k] = white * tint[k] * light
    # Patches: one near the centre, five around it, foreshortened towards the rim.
    patch_mask = np.zeros((big, big), np.uint8)
    a0 = rng.uniform(0, 2 * math.pi)
    centres = [(rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25))]
    for i in range(5):
        a = a0 + i * 2 * math.pi / 5
        dd = rng.uniform(0.75, 0.95)
        centres.append((dd * math.cos(a), dd * math.sin(a)))
    for px, py in centres:
        rad = math.hypot(px, py)
        size_k = 0.33 * rr * math.sqrt(max(0.05, 1 - min(rad, 0.99) ** 2)) ** 0.5
        ang = math.atan2(py, px)
        pts = []
        rot = rng.uniform(0, 2 * math.pi)
        for j in range(5):
            t = rot + j * 2 * math.pi / 5
            ex, ey = math.cos(t), math.sin(t)
            # Squash along the radial direction (foreshortening).
            sq = math.sqrt(max(0.1, 1 - min(rad, 0.99) ** 2))
            er = ex * math.cos(ang) + ey * math.sin(ang)
            et = -ex * math.sin(ang) + ey * math.cos(ang)
            er *= sq
            qx = er * math.cos(ang) - et * math.sin(ang)
            qy = er * math.sin(ang) + et * math.cos(ang)
            pts.append((c[0] + px * rr + size_k * qx, c[1] + py * rr + size_k * qy))
        cv2.fillPoly(patch_mask, [np.round(np.array(pts)).astype(np.int32)], 1)
    dark = rng.uniform(10, 70)
    patch_col = np.array([dark, dark, dark], np.float32) * rng.uniform(0.8, 1.2, 3)
    col[patch_mask > 0] = patch_col * light[patch_mask > 0, None]
    # Compose at full size.
    sx0, sy0 = max(0, -x0), max(0, -y0)
    sx1, sy1 = min(size, w - x0), min(size, h - y0)
    roi = img[y0 + sy0 : y0 + sy1, x0 + sx0 : x0 + sx1].astype(np.float32)
    alpha = cv2.resize(disc.astype(np.float32), (size, size), interpolation=cv2.INTER_AREA)
    sh = cv2.resize(shadow.astype(np.float32), (size, size), interpolation=cv2.INTER_AREA)
    colour = cv2.resize(col * disc[..., None], (size, size), interpolation=cv2.INTER_AREA)
    colour = colour / np.maximum(alpha[..., None], 1e-3)
    a = alpha[sy0:sy1, sx0:sx1, None]
    shade = 1.0 - rng.uniform(0.2, 0.5) * sh[sy0:sy1, sx0:sx1, None] * (1 - a)
    out = roi * shade * (1 - a) + colour[sy0:sy1, sx0:sx1] * a
    img[y0 + sy0 : y0 + sy1, x0 + sx0 : x0 + sx1] = np.clip(out, 0, 255).astype(np.uint8)


def draw_robot(
    img: Arr, foot_u: float, foot_v: float, height: float, rng: np.random.Generator
) -> Box:
    """Paste a robot-like figure (light grey torso, head, legs, arms, darker joints) standing at
    (foot_u, foot_v), `height` pixels tall; its box."""
    h_img, w_img = img.shape[:2]
    wdt = height * rng.uniform(0.4, 0.6)
    grey = rng.uniform(150, 235)
    base = np.clip(np.array([grey, grey, grey]) * rng.uniform(0.93, 1.05, 3), 0, 255)
    dark = np.clip(base * rng.uniform(0.25, 0.55), 0, 255)
    accent = rng.choice([0, 1, 2])
    team = dark.copy()
    team[accent] = min(255, team[accent] + 90)

    def rect(x0: float, y0: float, x1: float, y1: float, c: Arr) -> None:
        cv2.rectangle(
            img,
            (round(foot_u + x0 * wdt), round(foot_v - y1 * height)),
            (round(foot_u + x1 * wdt), round(foot_v - y0 * height)),
            tuple(float(v) for v in c),
            -1,
        )

    shade = rng.uniform(0.8, 0.95)
    rect(-0.4, 0.0, -0.05, 0.45, base * shade)  # legs
    rect(0.05, 0.0, 0.4, 0.45, base * shade)
    rect(-0.42, 0.0, -0.03, 0.06, dark)  # feet
    rect(0.03, 0.0, 0.42, 0.06, dark)
    rect(-0.42, 0.2, 0.42, 0.25, team)  # knees / jersey band
    rect(-0.45, 0.45, 0.45, 0.8, base)  # torso
    rect(-0.3, 0.55, 0.3, 0.72, team)
    rect(-0.72, 0.5, -0.47, 0.8, base * shade)  # arms
    rect(0.47, 0.5, 0.72, 0.8, base * shade)
    cv2.ellipse(
        img,
        (round(foot_u), round(foot_v - 0.89 * height)),
        (max(1, round(0.25 * wdt)), max(1, round(0.11 * height))),
        0,
        0,
        360,
        tuple(float(v) for v in base),
        -1,
    )
    cv2.circle(
        img,
        (round(foot_u), round(foot_v - 0.89 * height)),
        max(1, round(0.06 * height)),
        tuple(float(v) for v in dark),
        -1,
    )
    x0, x1 = foot_u - 0.72 * wdt, foot_u + 0.72 * wdt
    return (max(0.0, x0), max(0.0, foot_v - height), min(w_img - 1.0, x1), min(h_img - 1.0, foot_v))


def augment_image(img: Arr, rng: np.random.Generator) -> Arr:
    """Another camera: colour cast, exposure, gamma, noise, blur, JPEG, YUYV subsampling."""
    q = img.astype(np.float32)
    q = q * rng.uniform(0.8, 1.2, 3) * rng.uniform(0.6, 1.35)
    q = (q - 128) * rng.uniform(0.75, 1.25) + 128 + rng.uniform(-20, 20)
    q = np.clip(q, 0, 255)
    if rng.random() < 0.4:
        q = 255 * (q / 255) ** rng.uniform(0.7, 1.4)
    if rng.random() < 0.35:
        q = cv2.GaussianBlur(q, (0, 0), rng.uniform(0.4, 1.6))
    if rng.random() < 0.15:
        k = int(rng.integers(3, 8))
        ker = np.zeros((k, k), np.float32)
        ker[k // 2, :] = 1.0 / k
        m = cv2.getRotationMatrix2D((k / 2 - 0.5, k / 2 - 0.5), float(rng.uniform(0, 180)), 1.0)
        q = cv2.filter2D(q, -1, cv2.warpAffine(ker, m, (k, k)))
    if rng.random() < 0.5:
        q = q + rng.normal(0, rng.uniform(2, 10), q.shape).astype(np.float32)
    out = np.clip(q, 0, 255).astype(np.uint8)
    if rng.random() < 0.5 and out.shape[1] % 2 == 0:
        out = yuyv_to_rgb(rgb_to_yuyv(out))
    if rng.random() < 0.3:
        ok, enc = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(40, 90))])
        if ok:
            out = np.asarray(cv2.imdecode(enc, cv2.IMREAD_UNCHANGED), np.uint8)
    return np.ascontiguousarray(out)


def paste_objects(
    img: Arr, rows: Arr | None, rng: np.random.Generator, balls: list[Box], robots: list[Box]
) -> None:
    """Synthetic balls and robots on the field part of `img`, in place; their boxes appended."""
    h, w = img.shape[:2]
    top = 0.0 if rows is None else float(np.nanmin(rows))
    for _ in range(int(rng.integers(0, 3))):
        fv = rng.uniform(max(top, 0.25 * h), h * 1.05)
        hh = rng.uniform(0.3, 1.3) * h * (0.3 + 0.7 * fv / h)
        fu = rng.uniform(0, w)
        if any(iou((fu - hh / 2, fv - hh, fu + hh / 2, fv), b) > 0.0 for b in balls):
            continue
        robots.append(draw_robot(img, fu, fv, hh, rng))
    for _ in range(int(rng.integers(0, 3))):
        v = rng.uniform(max(top, 0.1 * h), h)
        r = float(np.exp(rng.uniform(math.log(3.0), math.log(0.2 * h))))
        r = min(r, 3.0 + 0.25 * h * (v / h) ** 1.5 * rng.uniform(0.5, 1.5))
        u = rng.uniform(r * 0.3, w - r * 0.3)
        box = (u - r, v - r, u + r, v + r)
        if any(iou(box, b) > 0.0 for b in balls) or any(iou(box, b) > 0.05 for b in robots):
            continue
        draw_bw_ball(img, u, v, r, rng)
        balls.append(box)


# ---------------------------------------------------------------- samples


class MaxMiner:
    """Several mining models as one: a spot is as hard as the model it fools most (a model
    trained on its predecessor's false balls may have forgotten others, so the rounds'
    models are asked together)."""

    def __init__(self, models: list[object]) -> None:
        self.models = models

    def predict(self, patches: Arr) -> object:
        outs = [m.predict(patches) for m in self.models]  # type: ignore[attr-defined]
        p = np.max(np.stack([o.p_ball for o in outs]), axis=0)
        return SimpleNamespace(p_ball=p)


class Samples:
    def __init__(self, miner: object | None = None, hard_copies: int = 0) -> None:
        self.x: list[Arr] = []
        self.y: list[int] = []
        self.reg: list[tuple[float, float, float]] = []
        self.src: list[int] = []
        self.hard: list[bool] = []
        self.miner = miner
        """The current model (`BallCnn`): its false balls are the hard negatives."""
        self.hard_copies = hard_copies
        self.n_hard = 0

    def add(
        self,
        img: Arr,
        u: float,
        v: float,
        r: float,
        y: int,
        reg: tuple[float, float, float],
        src: int,
    ) -> None:
        p = crop_patch(img, u, v, r)
        if p is None:
            return
        self.x.append(p)
        self.y.append(y)
        self.reg.append(reg)
        self.src.append(src)
        self.hard.append(False)

    def hard_p(self, img: Arr, spots: list[tuple[float, float, float]]) -> Arr:
        """p(ball) the mining model gives each spot (0 without a model or for a spot that
        cannot be cut)."""
        out = np.zeros(len(spots))
        if self.miner is None or self.hard_copies <= 0 or not spots:
            return out
        patches = [crop_patch(img, u, v, r) for u, v, r in spots]
        ok = [i for i, q in enumerate(patches) if q is not None]
        if ok:
            pr = self.miner.predict(np.stack([patches[i] for i in ok]))  # type: ignore[attr-defined]
            out[ok] = pr.p_ball
        return out

    def mine(self, img: Arr, start: int, spots: list[tuple[float, float, float]], rng: Rng) -> None:
        """Hard negatives: the samples from `start` on that are no ball but that the current
        model takes for one (p(ball) > HARD_P) are added again `hard_copies` times, each
        jittered a little in place and scale (training frames only)."""
        if self.miner is None or self.hard_copies <= 0 or start >= len(self.y):
            return
        idx = [i for i in range(start, len(self.y)) if self.y[i] != 1]
        if not idx:
            return
        out = self.miner.predict(np.stack([self.x[i] for i in idx]))  # type: ignore[attr-defined]
        for j, i in enumerate(idx):
            if float(out.p_ball[j]) <= HARD_P:
                continue
            self.n_hard += 1
            self.hard[i] = True
            u, v, r = spots[i - start]
            for _ in range(self.hard_copies):
                rr = r * math.exp(rng.normal(0, 0.12))
                uu, vv = u + rng.normal(0, 0.1) * r, v + rng.normal(0, 0.1) * r
                self.add(img, uu, vv, rr, self.y[i], (0.0, 0.0, 0.0), self.src[i])
                self.hard[-1] = True


def label_spots(
    s: Samples,
    img: Arr,
    spots: list[tuple[float, float, float]],
    balls: list[Box],
    hidden: list[Box],
    robots: list[Box],
    src: int,
    rng: np.random.Generator,
    neg_keep: float,
    n_jitter: int,
    expected: Arr | None = None,
) -> None:
    truths = [
        ((b[0] + b[2]) / 2, (b[1] + b[3]) / 2, (b[2] - b[0] + b[3] - b[1]) / 4) for b in balls
    ]
    start = len(s.y)
    added: list[tuple[float, float, float]] = []
    # Robot feet and shins at the size a ball would have there (the keeper path's worst false
    # balls): extra candidates, labelled like every other spot below.
    h = img.shape[0]
    for b in robots:
        for _ in range(4):
            v = rng.uniform(b[3] - 0.2 * (b[3] - b[1]), b[3])
            re = math.nan
            if expected is not None and len(expected) == h:
                re = float(expected[int(np.clip(round(v), 0, h - 1))])
            if not math.isfinite(re):
                re = rng.uniform(0.04, 0.12) * (b[3] - b[1])
            r = max(2.0, re * math.exp(rng.normal(0, 0.2)))
            spots = [*spots, (rng.uniform(b[0], b[2]), v, r)]
    # The mining model's p(ball) of every spot, so that no hard negative is thinned away by
    # `neg_keep` before it is mined (training frames only).
    p_mine = s.hard_p(img, spots) if src < VAL else np.zeros(len(spots))
    for (u, v, r), pm in zip(spots, p_mine, strict=True):
        lab = None
        for cx, cy, rr in truths:
            if rr > 1.0 and math.hypot(u - cx, v - cy) < 0.5 * rr and 0.55 < r / rr < 1.8:
                lab = (1, ((cx - u) / r, (cy - v) / r, math.log(rr / r)))
                break
        if lab is None:
            box = (u - r, v - r, u + r, v + r)
            if any(iou(box, b) > 0.1 for b in balls + hidden):
                continue
            in_robot = any(b[0] <= u <= b[2] and b[1] <= v <= b[3] for b in robots)
            if not in_robot and pm <= HARD_P and rng.random() > neg_keep:
                continue
            lab = (2 if in_robot else 0, (0.0, 0.0, 0.0))
        n0 = len(s.y)
        s.add(img, u, v, r, lab[0], lab[1], src)
        if len(s.y) > n0:
            added.append((u, v, r))
    if src < VAL:
        s.mine(img, start, added, rng)
    for cx, cy, rr in truths:
        if rr < 1.5:
            continue
        for _ in range(n_jitter):
            r = rr * math.exp(rng.uniform(-0.5, 0.5))
            u = cx + rng.normal(0, 0.2) * rr
            v = cy + rng.normal(0, 0.2) * rr
            s.add(img, u, v, r, 1, ((cx - u) / r, (cy - v) / r, math.log(rr / r)), src)
    # Robot parts at ball-like scales.
    for b in robots:
        for _ in range(3):
            r = rng.uniform(0.05, 0.25) * (b[3] - b[1])
            s.add(img, rng.uniform(b[0], b[2]), rng.uniform(b[1], b[3]), r, 2, (0.0, 0.0, 0.0), src)


def spots_of(
    img: Arr, vp: VisionParams, expected: Arr | None
) -> tuple[list[tuple[float, float, float]], Arr | None]:
    fe = extract_field(img, vp.field)
    rows = fe.rows if fe is not None else None
    n = vp.ball_search.cnn_proposals_per_radius
    props = ball_proposals(img, rows, vp.ball_search, per_radius=n)
    spots = [(float(u), float(v), float(r)) for _c, u, v, r in props]
    if expected is not None and len(expected) == img.shape[0]:
        spots += [
            (float(u), float(v), float(r))
            for _c, u, v, r in ball_proposals(img, rows, vp.ball_search, expected, "bw", n)
        ]
    return spots, rows


def rendered(
    s: Samples, frames_dir: Path, seed: int, vp: VisionParams, copies: int, clean: bool = False
) -> int:
    """Samples from the cached rendered frames (`clean`: of the clean world); the number of
    frames read."""
    rng = np.random.default_rng([seed, 1] if clean else seed)
    n = 0
    t0 = time.time()
    for meta_path in sorted(frames_dir.glob("*.json")):
        idx = int(meta_path.stem)
        meta = json.loads(meta_path.read_text())
        bgr = cv2.imread(str(meta_path.with_suffix(".png")), cv2.IMREAD_COLOR)
        if bgr is None:
            continue
        img = np.ascontiguousarray(bgr[:, :, ::-1])
        expected = np.array(
            [np.nan if x is None else float(x) for x in meta["expected_rows"]], np.float64
        )
        val = idx % 10 == 0
        src = (1 if meta["lower"] else 0) + (CLEAN if clean else 0) + (VAL if val else 0)
        balls: list[Box] = []
        hidden: list[Box] = []
        tb = meta["ball"]
        if tb is not None:
            (u, v), r = tb["pixel"], tb["radius_px"]
            (balls if tb["counted"] else hidden).append((u - r, v - r, u + r, v + r))
        robots = [tuple(b[:4]) for b in meta["robots"]]
        blobs = [(float(u), float(v), float(r)) for u, v, r in meta.get("blob_spots", [])]
        for k in range(1 if val else copies):
            one(s, img, expected, balls, hidden, robots, src, rng, vp, k > 0, blobs)
        n += 1
        if n % 200 == 0:
            print(f"  frames {n} {time.time() - t0:.0f}s {len(s.y)} samples", flush=True)
    return n


def one(
    s: Samples,
    img: Arr,
    expected: Arr | None,
    balls: list[Box],
    hidden: list[Box],
    robots: list[Box],
    src: int,
    rng: np.random.Generator,
    vp: VisionParams,
    augment: bool,
    blobs: list[tuple[float, float, float]] = (),  # type: ignore[assignment]
) -> None:
    balls = list(balls)
    robots = list(robots)
    img = img.copy()
    if augment:
        fe = extract_field(img, vp.field)
        if rng.random() < 0.5:
            paste_objects(img, fe.rows if fe is not None else None, rng, balls, robots)
        img = augment_image(img, rng)
    spots, _ = spots_of(img, vp, expected)
    # The keeper path's dark-blob candidates (of the frame before augmentation): every one
    # kept, they are where its false balls were.
    label_spots(s, img, list(blobs) + spots, balls, hidden, robots, src, rng, 0.3, 4, expected)


def real_items(real: Path) -> list[tuple[str, object, str]]:
    out = []
    for d, fmt in REAL_SETS:
        p = real / d
        if not p.is_dir():
            continue
        for it in READERS[fmt](p):
            out.append((d, it, split_half(it.path)))
    return out


def real(s: Samples, real_dir: Path, seed: int, vp: VisionParams, copies: int) -> list[str]:
    """Samples from the real sets: half A for training (augmented copies), half B once as
    validation; the names of the images trained on."""
    rng = np.random.default_rng(seed + 1)
    trained: list[str] = []
    for d, it, half in real_items(real_dir):
        bgr = cv2.imread(str(it.path), cv2.IMREAD_COLOR)  # type: ignore[attr-defined]
        if bgr is None:
            continue
        # Unlabelled NimbRo frames may show a ball all the same: not used as negatives.
        if not it.balls and d.startswith("nimbro"):  # type: ignore[attr-defined]
            continue
        val = half != "A"
        if not val:
            trained.append(it.path.stem)  # type: ignore[attr-defined]
        rgb = np.ascontiguousarray(bgr[:, :, ::-1])
        robots = list(getattr(it, "extra", {}).get("robots", []))
        src = 2 + (VAL if val else 0)
        for k in range(1 if val else copies):
            img = rgb.copy()
            balls = list(it.balls)  # type: ignore[attr-defined]
            rb = list(robots)
            if k > 0 and rng.random() < 0.5:
                img = np.ascontiguousarray(img[:, ::-1])
                w = img.shape[1]
                balls = [(w - 1 - b[2], b[1], w - 1 - b[0], b[3]) for b in balls]
                rb = [(w - 1 - b[2], b[1], w - 1 - b[0], b[3]) for b in rb]
            if k > 0:
                fe = extract_field(img, vp.field)
                if rng.random() < 0.5:
                    paste_objects(img, fe.rows if fe is not None else None, rng, balls, rb)
                img = augment_image(img, rng)
            spots, _ = spots_of(img, vp, None)
            label_spots(s, img, spots, balls, [], rb, src, rng, 0.35, 6)
    return trained


def cmd_data(a: argparse.Namespace) -> None:
    vp = Settings().load(VisionParams, "vision")
    miner = None
    if a.mine != "none":
        from goalie.perception.ball_cnn import BallCnn

        models: list[object] = [BallCnn(Path(m)) for m in a.mine.split(",")]
        miner = models[0] if len(models) == 1 else MaxMiner(models)
    s = Samples(miner, a.hard_copies)
    t0 = time.time()
    trained = real(s, Path(a.real), a.seed, vp, a.real_copies)
    print(
        f"real: {len(s.y)} samples from {len(trained)} images, {time.time() - t0:.0f}s", flush=True
    )
    nf = rendered(s, Path(a.frames), a.seed, vp, a.copies)
    print(f"rendered: {nf} frames, {len(s.y)} samples in all, {time.time() - t0:.0f}s")
    if a.clean_frames != "none":
        nc = rendered(s, Path(a.clean_frames), a.seed, vp, a.copies, clean=True)
        print(f"clean world: {nc} frames, {len(s.y)} samples in all, {time.time() - t0:.0f}s")
    print(f"hard negatives: {s.n_hard} spots, {int(np.sum(s.hard))} samples with their copies")
    y = np.array(s.y, np.int64)
    print(
        f"total {len(y)} samples: "
        + ", ".join(f"{c} {int((y == i).sum())}" for i, c in enumerate(CLASSES))
    )
    Path(a.cache).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(
        a.cache,
        x=np.array(s.x, np.uint8),
        y=y,
        reg=np.array(s.reg, np.float32),
        src=np.array(s.src, np.int64),
        hard=np.array(s.hard, bool),
        trained_on=np.array(sorted(trained)),
        recipe=json.dumps(vars(a)),
    )


def cmd_train(a: argparse.Namespace) -> None:
    import torch
    from torch import nn

    torch.set_num_threads(a.threads)
    torch.manual_seed(a.seed)
    rng = np.random.default_rng(a.seed)
    d = np.load(a.cache)
    x, y, reg, src = d["x"], d["y"], d["reg"], d["src"]
    hard = d["hard"] if "hard" in d else np.zeros(len(y), bool)
    if a.max_samples and len(y) > a.max_samples:
        # Keep every ball, every hard negative and the validation split; thin the others
        # evenly (seeded).
        keep = np.flatnonzero((y == 1) | (src >= VAL) | hard)
        rest = rng.permutation(np.flatnonzero(y != 1))[: max(0, a.max_samples - len(keep))]
        sel = np.sort(np.concatenate([keep, rest]))
        x, y, reg, src = x[sel], y[sel], reg[sel], src[sel]
    side = a.input_side
    if side != PATCH:
        # The network sees the cut patches area-resized, as `BallCnn` gives them.
        x = np.concatenate([to_input(x[i : i + 4096], side) for i in range(0, len(x), 4096)])
    # The fixed validation split: rendered frames numbered 0 mod 10 and NimbRo half B.
    val = np.flatnonzero(src >= VAL)
    tr = np.flatnonzero(src < VAL)
    src = src % VAL

    class Net(nn.Module):
        def __init__(self) -> None:
            super().__init__()
            layers: list[nn.Module] = []
            c_in = 3
            for c in widths:
                layers += [nn.Conv2d(c_in, c, 3, padding=1), nn.ReLU(), nn.MaxPool2d(2)]
                c_in = c
            last = side // 2 ** len(widths)
            self.f = nn.Sequential(
                *layers,
                nn.Flatten(),
                nn.Linear(c_in * last * last, a.hidden),
                nn.ReLU(),
                nn.Linear(a.hidden, len(CLASSES) + 3),
            )

        def forward(self, t: torch.Tensor) -> torch.Tensor:
            return self.f(t / 255.0 - 0.5)  # type: ignore[no-any-return]

    widths = [int(c) for c in a.widths.split(",")]
    net = Net()
    xt = torch.from_numpy(x).permute(0, 3, 1, 2).float()
    yt = torch.from_numpy(y)
    rt = torch.from_numpy(reg)
    counts = np.bincount(y, minlength=len(CLASSES)).astype(np.float64)
    wcls = torch.tensor((counts.sum() / np.maximum(counts, 1)) ** 0.5, dtype=torch.float32)
    opt = torch.optim.AdamW(net.parameters(), lr=3e-3, weight_decay=1e-4)
    steps = a.epochs * math.ceil(len(tr) / a.batch)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=3e-3, total_steps=steps)
    ce = nn.CrossEntropyLoss(weight=wcls, reduction="none")
    # --real-weight > 1: real frames (the cameras the keeper will meet) count more.
    sw = torch.from_numpy(np.where(src == 2, a.real_weight, 1.0).astype(np.float32))
    t0 = time.time()
    for ep in range(a.epochs):
        net.train()
        order = tr[rng.permutation(len(tr))]
        tot = 0.0
        for i in range(0, len(order), a.batch):
            b = torch.from_numpy(order[i : i + a.batch])
            xb = xt[b]
            if True:  # mirror half the batch (labels mirrored too)
                flip = torch.rand(len(b)) < 0.5
                xb = xb.clone()
                xb[flip] = xb[flip].flip(3)
                rb = rt[b].clone()
                rb[flip, 0] = -rb[flip, 0]
            out = net(xb)
            wb = sw[b]
            loss = (ce(out[:, : len(CLASSES)], yt[b]) * wb).sum() / wb.sum()
            pos = yt[b] == 1
            if pos.any():
                loss = loss + 2.0 * nn.functional.smooth_l1_loss(
                    out[pos, len(CLASSES) :], rb[pos], beta=0.1
                )
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
            tot += float(loss.detach()) * len(b)
        net.eval()
        with torch.no_grad():
            ov = net(xt[torch.from_numpy(val)])
            pred = ov[:, : len(CLASSES)].argmax(1).numpy()
        acc = float((pred == y[val]).mean())
        print(
            f"epoch {ep} loss {tot / len(tr):.4f} val acc {acc:.4f} {time.time() - t0:.0f}s",
            flush=True,
        )
    net.eval()
    with torch.no_grad():
        ov = net(xt[torch.from_numpy(val)]).numpy()
    pv = np.exp(ov[:, :3] - ov[:, :3].max(1, keepdims=True))
    pv /= pv.sum(1, keepdims=True)
    yv = y[val]
    pos = yv == 1
    stats = {
        "val_samples": len(val),
        "val_ball_recall@0.5": float((pv[pos, 1] > 0.5).mean()) if pos.any() else None,
        "val_ball_fpr@0.5": float((pv[~pos, 1] > 0.5).mean()),
        "val_centre_err_r": float(np.median(np.hypot(*(ov[pos, 3:5] - reg[val][pos, :2]).T))),
        "val_logscale_err": float(np.median(np.abs(ov[pos, 5] - reg[val][pos, 2]))),
    }
    # Per threshold on p(ball): recall of the balls, false balls per 1000 non-ball samples
    # (each source of the validation split): where the detector's thresholds come from.
    for k, name in enumerate(SOURCES):
        m = src[val] == k
        for t in THRESHOLDS:
            mp, mn = m & pos, m & ~pos
            if mp.any() and mn.any():
                stats[f"val_{name}@{t}"] = (
                    round(float((pv[mp, 1] > t).mean()), 4),
                    round(1000 * float((pv[mn, 1] > t).mean()), 2),
                )
        # The robot class on the same split: recall of robot samples, precision of p > 0.5.
        mr = m & (yv == 2)
        pr = m & (pv[:, 2] > 0.5)
        if mr.any() and pr.any():
            stats[f"val_robot_recall_{name}"] = float((pv[mr, 2] > 0.5).mean())
            stats[f"val_robot_precision_{name}"] = float((yv[pr] == 2).mean())
    for k, name in enumerate(SOURCES):
        m = src[val] == k
        if m.any():
            stats[f"val_acc_{name}"] = float((pv[m].argmax(1) == yv[m]).mean())
            mp = m & pos
            if mp.any():
                stats[f"val_ball_recall_{name}"] = float((pv[mp, 1] > 0.5).mean())
    print(stats)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    torch.onnx.export(
        net,
        (torch.zeros(1, 3, side, side),),
        str(out),
        input_names=["patch"],
        output_names=["out"],
        dynamic_axes={"patch": {0: "n"}, "out": {0: "n"}},
        opset_version=13,
        dynamo=False,
    )
    card = {
        "input": [3, side, side],
        "classes": list(CLASSES),
        "outputs": ["logit_" + c for c in CLASSES] + ["du_per_r", "dv_per_r", "log_scale"],
        "context": CONTEXT,
        "sha256": hashlib.sha256(out.read_bytes()).hexdigest(),
        "trained_on": [str(t) for t in d["trained_on"]],
        "recipe": json.loads(str(d["recipe"])),
        "train": {k: v for k, v in vars(a).items() if k not in ("cache", "out")},
        "samples": {c: int((y == i).sum()) for i, c in enumerate(CLASSES)},
        "patch_validation": stats,
    }
    out.with_suffix(".json").write_text(json.dumps(card, indent=1) + "\n")
    print(f"wrote {out} ({out.stat().st_size} bytes) and its card")


def main() -> None:
    ap = argparse.ArgumentParser()
    sub = ap.add_subparsers(dest="cmd", required=True)
    cache = str(ROOT / "runs" / "ball_cnn" / "patches.npz")
    d = sub.add_parser("data")
    d.add_argument("--frames", default=str(ROOT / "runs" / "ball_cnn" / "frames"))
    d.add_argument(
        "--clean-frames",
        default=str(ROOT / "runs" / "ball_cnn" / "frames_clean"),
        help="clean-world frames (render_ball_cnn_frames.py --world clean); 'none': without",
    )
    d.add_argument("--copies", type=int, default=2, help="copies of each rendered frame")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--real", default="/work/shared/data/real-dev")
    d.add_argument("--real-copies", type=int, default=4)
    d.add_argument("--cache", default=cache)
    d.add_argument(
        "--mine",
        default=str(MODEL_PATH),
        help="model(s), comma-separated, whose false balls are added again as hard negatives"
        " ('none': no mining)",
    )
    d.add_argument("--hard-copies", type=int, default=3)
    t = sub.add_parser("train")
    t.add_argument("--epochs", type=int, default=20)
    t.add_argument("--batch", type=int, default=256)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--threads", type=int, default=1)
    t.add_argument("--max-samples", type=int, default=60000)
    t.add_argument("--real-weight", type=float, default=1.0)
    t.add_argument("--widths", default="8,16,32,48", help="channels of the conv layers")
    t.add_argument("--hidden", type=int, default=64)
    t.add_argument("--input-side", type=int, default=PATCH, choices=INPUT_SIDES)
    t.add_argument("--cache", default=cache)
    t.add_argument("--out", default=str(MODEL_PATH))
    a = ap.parse_args()
    cmd_data(a) if a.cmd == "data" else cmd_train(a)


if __name__ == "__main__":
    main()
