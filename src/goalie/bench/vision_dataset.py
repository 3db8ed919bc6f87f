"""`goalie bench vision --dataset DIR --format voc|yolo|coco`: the ball detector (and, where
segmentation masks exist, the field boundary) on labelled real images.

Every ball reported counts (`ball`; the best one per image alone: `ball_best_per_image`); a
detection is a hit when its box (centre +- radius) overlaps a labelled ball box with IoU >= 0.5
(greedy matching, one detection per box). The camera pose of these images is unknown, so the
ball is searched over scales and checked by the detector `vision.ball_detector` names (the
patch network, `detect_balls_cnn_without_pose`, or the MLP verifier,
`detect_balls_without_pose`); the field boundary is compared per column with the top edge of
the mask's field class.

Layouts read: voc: images with a Pascal VOC XML of the same stem beside them (no XML: no
ball); yolo: `images/*.png|jpg` with `labels/*.txt` (class cx cy w h, normalised; class 0 =
ball) and optional `yoeo_segmentations/*.png` (2 = field); coco: `annotations/*.json` with
`images/` holding the files (category `ball`).

`ball_unseen` scores the images the detector was not trained on (its weights or model card list
the images they were fitted on; `split_half` is how the training scripts pick them)."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from goalie.bench.vision_eval import BOUNDARY_HIT_PX, FeatureScore
from goalie.config import Settings
from goalie.perception import ball_cnn
from goalie.perception.ball import BallCandidate, detect_balls_without_pose
from goalie.perception.ball_cnn import detect_balls_cnn_without_pose
from goalie.perception.ball_verifier import BallVerifier
from goalie.perception.cvtypes import u8
from goalie.perception.field_boundary import extract_field
from goalie.perception.params import VisionParams

Box = tuple[float, float, float, float]
"""x0, y0, x1, y1 in pixels."""
IMAGE_EXT = (".png", ".jpg", ".jpeg")


@dataclass
class LabelledImage:
    path: Path
    balls: list[Box]
    field_mask: Path | None = None
    group: str = ""
    extra: dict[str, Any] = field(default_factory=dict)
    labelled: bool = True
    """The set has a label file for the image (VOC: its XML). False: the set reads it as having
    no ball, which a set that labels only some frames does not promise."""


def iou(a: Box, b: Box) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    ua = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / ua if ua > 0 else 0.0


def read_voc(d: Path) -> list[LabelledImage]:
    out = []
    for img in sorted(p for p in d.rglob("*") if p.suffix.lower() in IMAGE_EXT):
        xml = img.with_suffix(".xml")
        boxes: list[Box] = []
        if xml.is_file():
            try:
                root = ET.parse(xml).getroot()
            except ET.ParseError:
                continue
            for obj in root.iter("object"):
                if (obj.findtext("name") or "").strip().lower() != "ball":
                    continue
                bb = obj.find("bndbox")
                if bb is None:
                    continue
                try:
                    boxes.append(
                        tuple(
                            float(bb.findtext(k) or "nan") for k in ("xmin", "ymin", "xmax", "ymax")
                        )  # type: ignore[arg-type]
                    )
                except ValueError:
                    continue
        out.append(LabelledImage(img, boxes, group=img.parent.name, labelled=xml.is_file()))
    return out


def read_yolo(d: Path) -> list[LabelledImage]:
    out = []
    for img in sorted(p for p in d.rglob("*") if p.suffix.lower() in IMAGE_EXT):
        if img.parent.name != "images":
            continue
        lab = img.parent.parent / "labels" / (img.stem + ".txt")
        if not lab.is_file():
            continue
        im = cv2.imread(str(img))
        if im is None:
            continue
        h, w = im.shape[:2]
        boxes: list[Box] = []
        for line in lab.read_text().splitlines():
            f = line.split()
            if len(f) != 5 or f[0] != "0":
                continue
            cx, cy, bw, bh = (float(x) for x in f[1:])
            boxes.append(
                ((cx - bw / 2) * w, (cy - bh / 2) * h, (cx + bw / 2) * w, (cy + bh / 2) * h)
            )
        seg = img.parent.parent / "yoeo_segmentations" / (img.stem + ".png")
        out.append(
            LabelledImage(img, boxes, seg if seg.is_file() else None, img.parent.parent.name)
        )
    return out


def read_coco(d: Path) -> list[LabelledImage]:
    out = []
    for ann in sorted((d / "annotations").glob("*.json")):
        data = json.loads(ann.read_text())
        cats = {c["id"] for c in data.get("categories", []) if c.get("name") == "ball"}
        boxes: dict[int, list[Box]] = {}
        for a in data.get("annotations", []):
            if a.get("category_id") in cats and len(a.get("bbox", [])) == 4:
                x, y, w, h = (float(v) for v in a["bbox"])
                boxes.setdefault(int(a["image_id"]), []).append((x, y, x + w, y + h))
        for im in data.get("images", []):
            p = d / "images" / im["file_name"]
            if p.is_file():
                out.append(LabelledImage(p, boxes.get(int(im["id"]), []), group=ann.stem))
    return out


READERS = {"voc": read_voc, "yolo": read_yolo, "coco": read_coco}

SPLIT_BLOCK = 200
"""Frames per block of the train/held-out split."""


def split_half(path: Path) -> str:
    """ "A" or "B": which half of a labelled set an image belongs to, for training on one and
    reporting on the other. Frames of a sequence are near-duplicates of their neighbours, so
    the split is by blocks of SPLIT_BLOCK consecutive frame numbers (the first number in the
    file name; even blocks A, odd B), not by alternate images; names without a number split
    by a checksum of the name."""
    m = re.search(r"\d+", path.stem)
    if m is None:
        return "A" if zlib.crc32(path.stem.encode()) % 2 == 0 else "B"
    return "A" if (int(m.group()) // SPLIT_BLOCK) % 2 == 0 else "B"


def _box(c: BallCandidate) -> Box:
    u, v = c.centre_px
    r = c.radius_px
    return (u - r, v - r, u + r, v + r)


def score_balls(sc: FeatureScore, dets: list[BallCandidate], truth: list[Box]) -> None:
    """Greedy matching of detections (best first) to labelled boxes at IoU >= 0.5: each box
    matches at most one detection; centre and radius errors of the matches."""
    pairs = sorted(
        (
            (iou(_box(c), b), i, j)
            for i, c in enumerate(dets)
            for j, b in enumerate(truth)
            if iou(_box(c), b) >= 0.5
        ),
        reverse=True,
    )
    used_d: set[int] = set()
    used_t: set[int] = set()
    for _v, i, j in pairs:
        if i in used_d or j in used_t:
            continue
        used_d.add(i)
        used_t.add(j)
        b = truth[j]
        c = dets[i]
        sc.tp += 1
        sc.errors_px.append(math.dist(c.centre_px, ((b[0] + b[2]) / 2, (b[1] + b[3]) / 2)))
        sc.errors_m.append(abs(c.radius_px - (b[2] - b[0] + b[3] - b[1]) / 4))
    sc.fp += len(dets) - len(used_d)
    sc.fn += len(truth) - len(used_t)


def evaluate_dataset(settings: Settings, d: Path, fmt: str, console: Any = None) -> dict[str, Any]:
    """Scores on one labelled set. `ball`: every ball the detector reports against every
    labelled ball (greedy, IoU >= 0.5; `median_m` there is the median radius error in
    pixels); `ball_best_per_image`: the best detection of each image only; `ball_unseen`:
    every ball, on the images the detector was not trained on; `ball_labelled_images`: every
    ball, on the images that have a label file (VOC: an XML beside them; a set that labels only
    some frames has balls in the others, which `ball` counts as false)."""
    params = settings.load(VisionParams, "vision")
    detector = params.ball_detector
    if detector == "cnn":
        cnn = ball_cnn.load()
        trained_on = cnn.trained_on
    else:
        verifier = BallVerifier.load()
        trained_on = verifier.trained_on
    items = READERS[fmt](d)
    ball = FeatureScore()
    best1 = FeatureScore()
    ball_unseen = FeatureScore()
    ball_labelled = FeatureScore()
    n_unseen = 0
    fb = FeatureScore()
    for it in items:
        bgr = cv2.imread(str(it.path), cv2.IMREAD_COLOR)
        if bgr is None:
            continue
        rgb = np.ascontiguousarray(bgr[:, :, ::-1], dtype=np.uint8)
        h, w = rgb.shape[:2]
        half = u8(cv2.resize(rgb, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
        fe = extract_field(rgb, params.field, half)
        rows = fe.rows if fe is not None else None
        if detector == "cnn":
            dets = detect_balls_cnn_without_pose(rgb, rows, params.ball_search, cnn, half)
        else:
            dets = detect_balls_without_pose(rgb, rows, params.ball_search, verifier)
        unseen = it.path.stem not in trained_on
        n_unseen += unseen
        score_balls(ball, dets, it.balls)
        score_balls(best1, dets[:1], it.balls)
        if unseen:
            score_balls(ball_unseen, dets, it.balls)
        if it.labelled:
            score_balls(ball_labelled, dets, it.balls)
        if it.field_mask is not None:
            m = cv2.imread(str(it.field_mask), cv2.IMREAD_GRAYSCALE)
            if m is None:
                continue
            if m.shape != (h, w):
                m = cv2.resize(m, (w, h), interpolation=cv2.INTER_NEAREST)
            f = m == 2
            has = f.any(axis=0)
            if not has.any():
                continue
            top = np.argmax(f, axis=0).astype(float)
            if fe is None:
                fb.fn += 1
                continue
            err = np.abs(fe.rows[has] - top[has])
            fb.errors_px.extend(float(e) for e in err[::8])
            if float(np.median(err)) <= BOUNDARY_HIT_PX:
                fb.tp += 1
            else:
                fb.fp += 1
                fb.fn += 1
    return {
        "dataset": str(d),
        "format": fmt,
        "detector": detector,
        "images": len(items),
        "ball": ball.to_json(),
        "ball_best_per_image": best1.to_json(),
        "ball_unseen": ball_unseen.to_json(),
        "unseen_images": n_unseen,
        "ball_labelled_images": ball_labelled.to_json(),
        "unlabelled_images": sum(1 for it in items if not it.labelled),
        "field_boundary": fb.to_json(),
        "corners": None,
        "posts": None,
    }
