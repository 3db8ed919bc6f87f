"""`goalie bench vision --dataset DIR --format voc|yolo|coco`: the ball detector (and, where
segmentation masks exist, the field boundary) on labelled real images.

Every detection counts (`ball`): detections (boxes centre +- radius) and labelled ball boxes
are matched greedily by decreasing IoU, a pair at IoU >= 0.5 a hit; `ball_best_per_image` keeps
only the most confident detection of each image (the figure before every ball was scored).
The camera pose of these images is unknown, so the ball is searched over scales and decided by
the patch network (`detect_balls_without_pose`); the field boundary is compared per column with
the top edge of the mask's field class.

Layouts read: voc: images with a Pascal VOC XML of the same stem beside them (no XML: no
ball); yolo: `images/*.png|jpg` with `labels/*.txt` (class cx cy w h, normalised; class 0 =
ball) and optional `yoeo_segmentations/*.png` (2 = field); coco: `annotations/*.json` with
`images/` holding the files (category `ball`).

`ball_unseen` scores the images the ball network was not trained on (its model card lists the
images it was fitted on; `split_half` is how the training script picks them: half B of each
set is the fixed validation split)."""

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
from numpy.typing import NDArray

from goalie.bench.vision_eval import BOUNDARY_HIT_PX, FeatureScore
from goalie.config import Settings
from goalie.perception import ball_cnn
from goalie.perception.ball import detect_balls_without_pose
from goalie.perception.cvtypes import u8
from goalie.perception.field_boundary import FieldExtraction, extract_field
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
        out.append(
            LabelledImage(img, boxes, group=img.parent.name, extra={"labelled": xml.is_file()})
        )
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
        robots: list[Box] = []
        for line in lab.read_text().splitlines():
            f = line.split()
            if len(f) != 5 or f[0] not in ("0", "2"):
                continue
            try:
                cx, cy, bw, bh = (float(x) for x in f[1:])
            except ValueError:
                continue
            box = ((cx - bw / 2) * w, (cy - bh / 2) * h, (cx + bw / 2) * w, (cy + bh / 2) * h)
            (boxes if f[0] == "0" else robots).append(box)
        seg = img.parent.parent / "yoeo_segmentations" / (img.stem + ".png")
        out.append(
            LabelledImage(
                img,
                boxes,
                seg if seg.is_file() else None,
                img.parent.parent.name,
                {"robots": robots},
            )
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


@dataclass
class BoxScore:
    """Detections against labelled boxes over many images: greedy matching at IoU >= 0.5."""

    tp: int = 0
    fp: int = 0
    fn: int = 0
    centre_px: list[float] = field(default_factory=list)
    radius_px: list[float] = field(default_factory=list)
    """|found radius - labelled radius| (half the box's mean side), pixels."""
    radius_rel: list[float] = field(default_factory=list)

    def add(self, dets: list[Box], truth: list[Box]) -> None:
        pairs: list[tuple[float, int, int]] = sorted(
            ((-iou(d, t), i, j) for i, d in enumerate(dets) for j, t in enumerate(truth)),
        )
        used_d: set[int] = set()
        used_t: set[int] = set()
        for neg, i, j in pairs:
            if -neg < 0.5 or i in used_d or j in used_t:
                continue
            used_d.add(i)
            used_t.add(j)
            d, t = dets[i], truth[j]
            self.tp += 1
            self.centre_px.append(
                math.dist(
                    ((d[0] + d[2]) / 2, (d[1] + d[3]) / 2), ((t[0] + t[2]) / 2, (t[1] + t[3]) / 2)
                )
            )
            rd = (d[2] - d[0] + d[3] - d[1]) / 4
            rt = (t[2] - t[0] + t[3] - t[1]) / 4
            self.radius_px.append(abs(rd - rt))
            self.radius_rel.append(abs(rd - rt) / max(rt, 1e-9))
        self.fp += len(dets) - len(used_d)
        self.fn += len(truth) - len(used_t)

    def to_json(self) -> dict[str, float | int | None]:
        def q(v: list[float], p: float) -> float | None:
            return float(np.percentile(v, p)) if v else None

        return {
            "precision": self.tp / (self.tp + self.fp) if self.tp + self.fp else None,
            "recall": self.tp / (self.tp + self.fn) if self.tp + self.fn else None,
            "median_px": q(self.centre_px, 50),
            "p95_px": q(self.centre_px, 95),
            "radius_median_px": q(self.radius_px, 50),
            "radius_median_rel": q(self.radius_rel, 50),
            "tp": self.tp,
            "fp": self.fp,
            "fn": self.fn,
        }


def circle_box(u: float, v: float, r: float) -> Box:
    return (u - r, v - r, u + r, v + r)


class UnreadableImage(ValueError):
    """An image file that cannot be decoded."""


def read_rgb(path: Path) -> NDArray[np.uint8]:
    """An image file as RGB uint8; `UnreadableImage` for a missing, truncated or corrupt one."""
    try:
        data = np.fromfile(str(path), np.uint8)
    except OSError as e:
        raise UnreadableImage(f"cannot read image {path}: {e.strerror}") from None
    bgr = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if bgr is None or bgr.ndim != 3 or bgr.shape[0] < 2 or bgr.shape[1] < 2:
        raise UnreadableImage(f"cannot decode image {path} (corrupt, truncated or not an image)")
    return np.ascontiguousarray(bgr[:, :, ::-1], dtype=np.uint8)


def evaluate_dataset(settings: Settings, d: Path, fmt: str, console: Any = None) -> dict[str, Any]:
    """Every ball (`ball`), the best detection per image only (`ball_best_per_image`), the
    images of the fixed validation half never trained on (`ball_unseen`), robots where the
    labels have them, the field boundary where masks exist, and the search's time per image."""
    import time

    from goalie.bench.output import progress_bar

    params = settings.load(VisionParams, "vision")
    cnn = ball_cnn.load()
    items = READERS[fmt](d)
    ball, best1, unseen_s, robots = BoxScore(), BoxScore(), BoxScore(), BoxScore()
    labelled = BoxScore()
    n_unseen = 0
    n_robot_images = 0
    unreadable = 0
    fb = FeatureScore()
    times: list[float] = []
    with progress_bar("images", console) as prog:
        task = prog.add_task("images", total=len(items))
        for it in items:
            prog.update(task, advance=1)
            try:
                rgb = read_rgb(it.path)
            except UnreadableImage:
                unreadable += 1
                continue
            h, w = rgb.shape[:2]
            t0 = time.perf_counter()
            half = u8(cv2.resize(rgb, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
            fe = extract_field(rgb, params.field, half)
            dets = detect_balls_without_pose(
                rgb, fe.rows if fe is not None else None, params.ball_search, cnn
            )
            times.append(1e3 * (time.perf_counter() - t0))
            boxes = [circle_box(c.centre_px[0], c.centre_px[1], c.radius_px) for c in dets]
            ball.add(boxes, it.balls)
            if it.extra.get("labelled", True):
                labelled.add(boxes, it.balls)
            best1.add(boxes[:1], it.balls)
            if it.path.stem not in cnn.trained_on:
                n_unseen += 1
                unseen_s.add(boxes, it.balls)
            if "robots" in it.extra:
                n_robot_images += 1
                robots.add([], list(it.extra["robots"]))
            if it.field_mask is not None:
                _score_boundary(fb, it.field_mask, fe, h, w)
    return {
        "dataset": str(d),
        "format": fmt,
        "images": len(items),
        "unreadable_images": unreadable,
        "ball": ball.to_json(),
        "ball_labelled_images": labelled.to_json(),
        "ball_best_per_image": best1.to_json(),
        "ball_unseen": unseen_s.to_json(),
        "unseen_images": n_unseen,
        "robots": robots.to_json() if n_robot_images else None,
        "field_boundary": fb.to_json(),
        "posefree_ms_median": float(np.median(times)) if times else None,
        "corners": None,
        "posts": None,
    }


def _score_boundary(
    fb: FeatureScore, mask_path: Path, fe: FieldExtraction | None, h: int, w: int
) -> None:
    m = cv2.imread(str(mask_path), cv2.IMREAD_GRAYSCALE)
    if m is None:
        return
    if m.shape != (h, w):
        m = cv2.resize(m, (w, h), interpolation=cv2.INTER_NEAREST)
    f = m == 2
    has = f.any(axis=0)
    if not has.any():
        return
    top = np.argmax(f, axis=0).astype(float)
    if fe is None:
        fb.fn += 1
        return
    err = np.abs(fe.rows[has] - top[has])
    fb.errors_px.extend(float(e) for e in err[::8])
    if float(np.median(err)) <= BOUNDARY_HIT_PX:
        fb.tp += 1
    else:
        fb.fp += 1
        fb.fn += 1
