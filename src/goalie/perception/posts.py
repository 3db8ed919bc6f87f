"""Goal posts (thesis §4.1.2, made robust with the camera pose): hypotheses where something
stands on the carpet in front of the field boundary, checked against what the camera pose
predicts for a post there.

Per reduced column whose carpet (scanned bottom-up) ends below the field boundary, the end is
a candidate base; its ground point gives the distance, so the camera model predicts the
post's image: its axis up to below the crossbar and its width at each height (a 100 mm
cylinder). At each of 9 heights the colour profile across the axis must show (a) an edge on
each side, the two a post's width apart (0.6-1.45 widths: blur and shading), (b) beyond both
edges ground that differs from the bar (a net's thin stripe has the same mesh on both sides;
walls and windows have no such edges), (c) smooth colour between the edges (a lit cylinder,
not a robot's parts). The bar must keep one colour up to as high as the image shows it, be
seen over `min_visible_height_m`, have no robot jersey (saturated, not green) beside it, and
for yellow posts have their hue; the colour of white posts is not used (under a hall's light
they are often darker than the wall behind them, and tinted). Adjacent accepted columns are
one post, based at the middle of its foot, centred between its edges. Side: from the other
post (the goal's width away) or, for a lone post, from the crossbar's direction at its top."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraModel
from goalie.perception import kernels
from goalie.perception.cvtypes import U8
from goalie.perception.field_boundary import FieldExtraction, column_tops
from goalie.perception.params import PostParams

PROFILE_STEPS = 25
"""Samples of the colour profile across a post hypothesis (from -3 to +3 half-widths)."""
Integral = NDArray[np.int32] | NDArray[np.float64]
"""An integral image (`cv2.integral`): exact integer sums either way."""
GOAL_WIDTH_TOLERANCE_M = 0.35
"""Two posts are one goal's when their distance is the goal's width (centres) within this."""


@dataclass(frozen=True)
class Post:
    base_px: tuple[float, float]
    """Lowest point of the post (full-resolution pixels)."""
    position: tuple[float, float]
    """Centre of the post's base, robot frame, metres."""
    side: str
    score: float = 0.0
    """Fraction of the checked heights where the bar stands out on both sides."""


def _box_means(
    image: U8,
    x0: NDArray[np.float64],
    x1: NDArray[np.float64],
    y0: NDArray[np.float64],
    y1: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """Mean colour (..., 3) over columns [x0, x1) and rows [y0, y1) (clipped to the image),
    and where the box is not empty: exact integer sums from the integral image of the window
    that holds every box (not of the whole frame: the hypotheses cover a part of it), in
    int32 up to 2^31 (a 640 x 480 frame holds at most 78 M), else float64."""
    h, w = image.shape[:2]
    shape = np.broadcast_shapes(x0.shape, x1.shape, y0.shape, y1.shape)
    x0f, x1f, y0f, y1f = (
        np.ascontiguousarray(np.broadcast_to(q, shape)).ravel() for q in (x0, x1, y0, y1)
    )
    a, b, c, d = (np.empty(len(x0f), np.int64) for _ in range(4))
    if len(x0f) == 0 or not kernels.box_bounds(x0f, x1f, y0f, y1f, w, h, a, b, c, d):
        return np.zeros((*shape, 3)), ((b - a) * (d - c) > 0).reshape(shape)
    ca, cb, cc, cd = int(a.min()), int(b.max()), int(c.min()), int(d.max())
    window = image[cc:cd, ca:cb]
    ii: Integral = (
        np.asarray(cv2.integral(window), np.int32)
        if window.shape[0] * window.shape[1] * 255 < 2**31
        else np.asarray(cv2.integral(window, sdepth=cv2.CV_64F), np.float64)
    )
    out = np.empty((len(a), 3))
    # Compiled passes over the boxes (a dozen passes and four gathers of (boxes, 3) arrays
    # in numpy; the numpy reference is in tests/perception/test_posts.py).
    kernels.box_means(ii, a - ca, b - ca, c - cc, d - cc, out)
    return out.reshape(*shape, 3), ((b - a) * (d - c) > 0).reshape(shape)


@dataclass(frozen=True)
class _Checks:
    """The bar checks of N post hypotheses."""

    score: NDArray[np.float64]
    """Fraction of the seen heights where the bar is a post's width and stands out on both
    sides; 0 where too little of it is seen or its colour changes along it."""
    colour: NDArray[np.float64]
    """(N, 3) the bar's median colour (RGB)."""
    top_z: NDArray[np.float64]
    """The highest checked height seen in the image, metres."""
    passed: NDArray[np.bool_]
    """(N, heights) where the bar passed."""
    seen: NDArray[np.bool_]
    """(N, heights) where the image shows that height."""
    offset_px: NDArray[np.float64]
    """(N,) the bar's middle between its edges minus the axis, pixels across, at the lowest
    height where it passed (0 where none)."""


def seen_median(values: NDArray[np.float64], seen: NDArray[np.bool_]) -> NDArray[np.float64]:
    """Per row of `values` (N, K, C), the median over the K entries where `seen` (N, K) of
    each of the C channels; NaN where none is seen. `np.nanmedian` of the values with NaN
    where not seen, to the bit (the mean of the two middle values of a sort), at a seventh of
    its time on these small arrays."""
    s = np.sort(np.where(seen[..., None], values, np.nan), axis=1)  # NaNs last
    k = seen.sum(axis=1)
    lo = np.maximum((k - 1) // 2, 0)[:, None, None]
    hi = np.minimum(k // 2, max(values.shape[1] - 1, 0))[:, None, None]
    med = (np.take_along_axis(s, lo, 1)[:, 0] + np.take_along_axis(s, hi, 1)[:, 0]) / 2
    med[k == 0] = np.nan
    return np.asarray(med, np.float64)


def _check_posts(
    image: U8,
    camera: CameraModel,
    centres: NDArray[np.float64],
    post_radius_m: float,
    crossbar_z_m: float,
    p: PostParams,
) -> _Checks:
    """How well the image shows a post standing at each of the ground points `centres` (N, 2,
    robot frame): the predicted axis sampled at heights up to below the crossbar; at each, the
    colour profile across it must have an edge on each side (a colour step of
    `min_contrast`), the two a post's width apart (blur and shading allowed for)."""
    h, w = image.shape[:2]
    n = len(centres)
    zs = np.linspace(0.08, crossbar_z_m - 2 * post_radius_m, 9)
    kz = len(zs)
    pts = np.column_stack(
        [np.repeat(centres[:, 0], kz), np.repeat(centres[:, 1], kz), np.tile(zs, n)]
    )
    uv, front = camera.project(pts)
    uv = np.nan_to_num(uv, nan=-1e6).reshape(n, kz, 2)
    front = front.reshape(n, kz)
    depth = np.linalg.norm(pts - camera.position, axis=1).reshape(n, kz)
    hw = camera.intrinsics.fx * post_radius_m / np.maximum(depth, 1e-3)
    u, v = uv[..., 0], uv[..., 1]
    step = np.abs(np.diff(v, axis=1)).mean(axis=1, keepdims=True)
    hb = np.maximum(1.0, 0.35 * step) * np.ones_like(v)
    seen = front & (u >= 3.0 * hw) & (u < w - 3.0 * hw) & (v >= hb) & (v < h - hb)
    # The colour profile across the axis, -3 to +3 half-widths, at each checked height.
    steps = np.linspace(-3.0, 3.0, PROFILE_STEPS)
    dx = (steps[1] - steps[0]) * hw
    xa = u[..., None] + steps * hw[..., None]
    y0, y1 = (v - hb)[..., None], (v + hb)[..., None]
    prof, ok_p = _box_means(image, xa - 0.5 * dx[..., None], xa + 0.5 * dx[..., None], y0, y1)
    seen &= ok_p.all(axis=-1)
    mid = steps[1:-1]  # where the colour steps are (between neighbouring samples)
    passed, jl, jr = _post_edges(prof, seen, mid, p.min_contrast)
    centre = prof[..., PROFILE_STEPS // 2, :]
    n_seen = seen.sum(axis=1)
    col = np.where(seen[..., None], centre, np.nan)
    med = seen_median(centre, seen)
    dev = np.linalg.norm(col - med[:, None, :], axis=-1)
    spread = np.max(np.where(seen, dev, 0.0), axis=1)
    top_z = np.max(np.where(seen, zs[None, :], 0.0), axis=1)
    low_z = np.min(np.where(seen, zs[None, :], np.inf), axis=1)
    ok = (n_seen >= 3) & (spread <= p.max_colour_spread)
    ok &= top_z - low_z >= p.min_visible_height_m - 1e-9
    score = np.where(ok, passed.sum(axis=1) / np.maximum(n_seen, 1), 0.0)
    mids = 0.5 * (mid[jl] + mid[jr]) * hw
    first = np.argmax(passed, axis=1)
    offset = np.where(passed.any(axis=1), mids[np.arange(n), first], 0.0)
    return _Checks(score, np.nan_to_num(med), top_z, passed, seen, offset)


def _post_edges(
    prof: NDArray[np.float64],
    seen: NDArray[np.bool_],
    mid: NDArray[np.float64],
    min_contrast: float,
) -> tuple[NDArray[np.bool_], NDArray[np.int64], NDArray[np.int64]]:
    """Per colour profile (..., PROFILE_STEPS, 3) across a hypothesis at one height: whether
    the bar passed (an edge of `min_contrast` on each side of the axis, a post's width apart,
    ground beyond them that differs from the bar, smooth colour between them) and the
    indices into `mid` of the left and right edges; one compiled pass
    (`kernels.post_edges`; `_post_edges_numpy` is the reference)."""
    shape = seen.shape
    flat = np.ascontiguousarray(prof.reshape(-1, PROFILE_STEPS, 3))
    passed = np.empty(len(flat), np.bool_)
    jl, jr = np.empty(len(flat), np.int64), np.empty(len(flat), np.int64)
    kernels.post_edges(flat, np.ascontiguousarray(seen.ravel()), mid, min_contrast, passed, jl, jr)
    return passed.reshape(shape), jl.reshape(shape), jr.reshape(shape)


def _post_edges_numpy(
    prof: NDArray[np.float64],
    seen: NDArray[np.bool_],
    mid: NDArray[np.float64],
    min_contrast: float,
) -> tuple[NDArray[np.bool_], NDArray[np.int64], NDArray[np.int64]]:
    """`_post_edges` in numpy."""
    grad = np.linalg.norm(prof[..., 2:, :] - prof[..., :-2, :], axis=-1)  # at mid
    gl = np.where((mid >= -1.8) & (mid <= -0.4), grad, -1.0)
    gr = np.where((mid >= 0.4) & (mid <= 1.8), grad, -1.0)
    jl, jr = np.argmax(gl, axis=-1), np.argmax(gr, axis=-1)
    el = np.take_along_axis(gl, jl[..., None], -1)[..., 0]
    er = np.take_along_axis(gr, jr[..., None], -1)[..., 0]
    width = mid[jr] - mid[jl]  # in half-widths: a post is 2
    centre = prof[..., PROFILE_STEPS // 2, :]
    # Beyond each edge the ground differs from the bar (a net's thin stripe has the same mesh
    # on both of its sides), and inside them the colour changes smoothly (a lit cylinder),
    # not by steps (stripes, a robot's parts).
    k = np.arange(PROFILE_STEPS - 2)
    out_l = np.take_along_axis(prof, np.maximum(jl - 2, 0)[..., None, None], -2)[..., 0, :]
    out_r = np.take_along_axis(prof, np.minimum(jr + 4, PROFILE_STEPS - 1)[..., None, None], -2)[
        ..., 0, :
    ]
    far = np.minimum(
        np.linalg.norm(out_l - centre, axis=-1), np.linalg.norm(out_r - centre, axis=-1)
    )
    between = (k >= (jl + 3)[..., None]) & (k <= (jr - 3)[..., None])
    inner = np.max(np.where(between, grad, 0.0), axis=-1)
    edge = np.minimum(el, er)
    passed = seen & (edge >= min_contrast) & (width >= 1.2) & (width <= 2.9)
    passed &= (far >= min_contrast) & (inner <= 0.6 * edge)
    return passed, jl, jr


def _crossbar(
    image: U8,
    camera: CameraModel,
    centre: NDArray[np.float64],
    colour: NDArray[np.float64],
    post_radius_m: float,
    crossbar_z_m: float,
    p: PostParams,
) -> int:
    """+1: at the crossbar's height the post's colour goes on towards the image's right only;
    -1: towards the left only; 0: not seen or both."""
    h, w = image.shape[:2]
    top = np.array([[centre[0], centre[1], crossbar_z_m]])
    tuv, tf = camera.project(top)
    if not tf[0]:
        return 0
    tu, tv = float(tuv[0, 0]), float(tuv[0, 1])
    hw = (
        camera.intrinsics.fx
        * post_radius_m
        / max(float(np.linalg.norm(top[0] - camera.position)), 1e-3)
    )
    if not (4 * hw <= tu < w - 4 * hw and hw <= tv < h - hw):
        return 0
    xs0 = np.array([tu - 4 * hw, tu + 2 * hw])
    m, ok = _box_means(image, xs0, xs0 + 2 * hw, np.full(2, tv - hw), np.full(2, tv + hw))
    if not ok.all():
        return 0
    dl, dr = (float(np.linalg.norm(m[i] - colour)) for i in range(2))
    if dr < 0.5 * p.min_contrast <= dl:
        return 1
    if dl < 0.5 * p.min_contrast <= dr:
        return -1
    return 0


def _colour_ok(colour: NDArray[np.float64], p: PostParams) -> bool:
    if p.colour != "yellow":
        return True
    px = np.clip(np.round(colour), 0, 255).astype(np.uint8).reshape(1, 1, 3)
    hue, sat, _ = (int(x) for x in cv2.cvtColor(px, cv2.COLOR_RGB2HSV)[0, 0])
    return p.yellow_hue_min <= hue <= p.yellow_hue_max and sat >= p.yellow_saturation_min


def _jersey_fraction(
    image: U8,
    camera: CameraModel,
    centre: NDArray[np.float64],
    post_radius_m: float,
    colour: NDArray[np.float64],
    p: PostParams,
) -> float:
    """Fraction of strongly coloured pixels, neither green nor yellow posts' colour (a
    robot's jersey: team colours are saturated) within three post widths of a post at
    `centre`, 0.1 to 0.6 m up, and `jersey_saturation_over_bar` more saturated than the bar
    (its RGB `colour`): a warm hall light tints a white post and all behind it alike."""
    h, w = image.shape[:2]
    pts = np.array([[centre[0], centre[1], 0.1], [centre[0], centre[1], 0.6]])
    uv, front = camera.project(pts)
    if not front.all():
        return 0.0
    d = float(np.linalg.norm(pts[0] - camera.position))
    hw = camera.intrinsics.fx * post_radius_m / max(d, 1e-3)
    u0 = int(min(max(float(uv[:, 0].min()) - 6 * hw, 0.0), w))
    u1 = int(min(max(float(uv[:, 0].max()) + 6 * hw, 0.0), w))
    v0 = int(min(max(float(uv[:, 1].min()), 0.0), h))
    v1 = int(min(max(float(uv[:, 1].max()), 0.0), h))
    if u1 - u0 < 2 or v1 - v0 < 2:
        return 0.0
    hsv = cv2.cvtColor(np.ascontiguousarray(image[v0:v1, u0:u1]), cv2.COLOR_RGB2HSV)
    hue, sat, val = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    bar = np.clip(np.round(colour), 0, 255).astype(np.uint8).reshape(1, 1, 3)
    bar_sat = int(cv2.cvtColor(bar, cv2.COLOR_RGB2HSV)[0, 0, 1])
    min_sat = max(130.0, bar_sat + p.jersey_saturation_over_bar)
    jersey = (sat >= min_sat) & (val >= 50) & ((hue < 30) | (hue > 95))
    if p.colour == "yellow":
        jersey &= (hue < p.yellow_hue_min) | (hue > p.yellow_hue_max)
    return float(np.count_nonzero(jersey)) / jersey.size


def detect_posts(
    image: U8,
    fe: FieldExtraction,
    camera: CameraModel,
    post_radius_m: float,
    crossbar_z_m: float,
    goal_width_m: float,
    p: PostParams,
) -> list[Post]:
    """Goal posts in an RGB image whose field extraction is `fe`; `goal_width_m` is the
    distance between the posts' centres."""
    h, w = image.shape[:2]
    s = fe.scale
    sh = fe.green_small.shape[0]
    tops = column_tops(fe.green_small, p.column_gap_px)
    boundary_small = fe.rows[np.clip(((np.arange(len(tops)) + 0.5) * s).astype(int), 0, w - 1)]
    cand = np.flatnonzero((tops < sh - 1) & (tops * s > boundary_small + p.min_front_px))
    if len(cand) == 0:
        return []
    us = (cand + 0.5) * s - 0.5
    vs = tops[cand].astype(np.float64) * s
    g, ok = camera.pixel_to_ground(np.column_stack([us, vs]))
    c = camera.position[:2]
    d = g - c
    dn = np.hypot(d[:, 0], d[:, 1])
    keep = ok & (dn >= 0.2) & (dn <= p.max_distance_m)
    if not keep.any():
        return []
    cand, g, d, dn = cand[keep], g[keep], d[keep], dn[keep]
    us, vs = us[keep], vs[keep]
    # The base's lowest point is the post's front; its centre lies one radius farther.
    centres = g + d / dn[:, None] * post_radius_m
    chk = _check_posts(image, camera, centres, post_radius_m, crossbar_z_m, p)
    good = chk.score >= p.min_contrast_fraction
    if p.colour == "yellow":
        good &= np.array([_colour_ok(col, p) for col in chk.colour], bool)
    idx = np.flatnonzero(good)
    # Adjacent accepted columns (within the post's width) are one post: the best of them.
    groups: list[list[int]] = []
    for i in idx:
        if groups:
            j = groups[-1][-1]
            width_cols = 2 * camera.intrinsics.fx * post_radius_m / max(float(dn[j]), 0.2) / s
            if cand[i] - cand[j] <= max(1.0, width_cols):
                groups[-1].append(int(i))
                continue
        groups.append([int(i)])
    found: list[tuple[tuple[float, float], NDArray[np.float64], float, NDArray[np.float64]]] = []
    for grp in groups:
        # The post's own columns end on the carpet at its base, the nearest of the group
        # (beside it the carpet goes on to the net or the boundary behind).
        low = max(vs[q] for q in grp)
        feet = [q for q in grp if vs[q] >= low - s]
        best = feet[len(feet) // 2]  # the middle of the post's foot
        centre, colour = centres[best], chk.colour[best]
        if (
            _jersey_fraction(image, camera, centre, post_radius_m, colour, p)
            > p.max_jersey_fraction
        ):
            continue  # a robot's arm or leg: its jersey is beside it
        base = (float(us[best] + chk.offset_px[best]), float(vs[best]))
        gb, okb = camera.pixel_to_ground(np.array([base]))
        if okb[0]:
            db = gb[0] - c
            dbn = float(np.hypot(db[0], db[1]))
            if dbn > 1e-6:
                centre = gb[0] + db / dbn * post_radius_m
        if base[1] >= h - 2:
            continue  # the post leaves the image at the bottom: its base is not seen
        found.append((base, centre, float(chk.score[best]), colour))
    sides = ["unknown"] * len(found)
    if (
        len(found) == 2
        and abs(float(np.linalg.norm(found[0][1] - found[1][1])) - goal_width_m)
        <= GOAL_WIDTH_TOLERANCE_M
    ):
        order = sorted(range(2), key=lambda q: found[q][0][0])
        sides[order[0]], sides[order[1]] = "left", "right"
    elif len(found) == 1:
        cb = _crossbar(image, camera, found[0][1], found[0][3], post_radius_m, crossbar_z_m, p)
        sides[0] = "left" if cb > 0 else "right" if cb < 0 else "unknown"
    return [
        Post(base, (float(ce[0]), float(ce[1])), side, sc)
        for (base, ce, sc, _), side in zip(found, sides, strict=True)
    ]
