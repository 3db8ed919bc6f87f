"""Line corners L, T and X on the inverse-perspective image (thesis §4.1.1).

White binarization of the IPM image, contours of the white lines and of the green between
them, convexity defects deeper than a threshold -> candidates; each candidate is classified by
counting the lines that cross a square traced around it (2 -> L, 3 -> T, 4 -> X) and checking
that the arms are perpendicular / collinear; the junction is then the intersection of the arm
lines, fitted through their crossings of two nested squares."""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.field import IntersectionType
from goalie.perception import corner_kernels
from goalie.perception.corner_candidates import (
    Squares,
    angle_diff,
    defect_candidates,
    merge_points,
    nested_arms,
    polygon_corner_candidates,
    white_mask,
)
from goalie.perception.cvtypes import U8, u8
from goalie.perception.ipm import IpmView
from goalie.perception.params import CornerParams

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Corner:
    type: IntersectionType
    position: tuple[float, float]
    """Robot frame, metres."""
    orientation_rad: float
    """Robot frame, as geometry.field.Intersection defines it for the type."""
    ipm_px: tuple[float, float]


def _angle(v: Array) -> float:
    return math.atan2(float(v[1]), float(v[0]))


def _fit_line(points: Array) -> tuple[Array, Array]:
    """Total least squares: (point on line, unit direction)."""
    c = points.mean(axis=0)
    _, _, vt = np.linalg.svd(points - c)
    return c, vt[0]


def _intersect(l1: tuple[Array, Array], l2: tuple[Array, Array]) -> Array | None:
    (p, u), (q, v) = l1, l2
    a = np.column_stack([u, -v])
    if abs(np.linalg.det(a)) < 1e-6:
        return None
    t = np.linalg.solve(a, q - p)
    return np.asarray(p + t[0] * u, np.float64)


def classify(
    centre: Array, outer: list[Array], inner: list[Array], tol: float, tol_x: float
) -> tuple[IntersectionType, Array, float] | None:
    """Type, refined position and orientation from the crossings (ground metres) of the outer
    and inner squares around `centre`; None when the arms do not form an L, T or X. Each arm's
    direction is that of its inner -> outer crossing; L and T arms must be perpendicular (and a
    T's bar straight) within `tol`, X arms within `tol_x` (the centre circle bends its arms)."""
    n = len(outer)
    if n not in (2, 3, 4):
        return None
    arms: list[Array] = []
    angs: list[float] = []
    for o in outer:
        a = _angle(o - centre)
        best = min(inner, key=lambda q: angle_diff(_angle(q - centre), a), default=None)
        if best is None or angle_diff(_angle(best - centre), a) > 0.6:
            return None
        arms.append(np.vstack([best, o]))
        angs.append(_angle(o - best))
    perp = math.pi / 2
    if n == 2:
        if abs(angle_diff(angs[0], angs[1]) - perp) > tol:
            return None
        x = _intersect(_fit_line(arms[0]), _fit_line(arms[1]))
        if x is None:
            return None
        u1 = arms[0][1] - x
        u2 = arms[1][1] - x
        n1, n2 = float(np.linalg.norm(u1)), float(np.linalg.norm(u2))
        if n1 < 1e-9 or n2 < 1e-9:  # an arm's end on the intersection: no direction
            return None
        return "L", x, _angle(u1 / n1 + u2 / n2)
    if n == 3:
        for i in range(3):
            j, k = [m for m in range(3) if m != i]
            if abs(angle_diff(angs[j], angs[k]) - math.pi) <= tol and (
                abs(angle_diff(angs[i], angs[j]) - perp) <= tol
            ):
                bar = _fit_line(np.vstack([arms[j], arms[k]]))
                x = _intersect(bar, _fit_line(arms[i]))
                if x is None:
                    return None
                return "T", x, _angle(arms[i][1] - x)
        return None
    order = np.argsort([_angle(o - centre) for o in outer])
    a4 = [angs[i] for i in order]
    arms4 = [arms[i] for i in order]
    if not all(abs(angle_diff(a4[i], a4[(i + 2) % 4]) - math.pi) <= tol_x for i in range(2)):
        return None
    l1 = _fit_line(np.vstack([arms4[0], arms4[2]]))
    l2 = _fit_line(np.vstack([arms4[1], arms4[3]]))
    x = _intersect(l1, l2)
    if x is None:
        return None

    # X: the direction of the straighter of the two lines (the halfway line at the circle).
    def resid(line: tuple[Array, Array], pts: Array) -> float:
        c, u = line
        d = pts - c
        return float(np.abs(d[:, 0] * u[1] - d[:, 1] * u[0]).sum())

    straight = (
        l1
        if resid(l1, np.vstack([arms4[0], arms4[2]])) <= resid(l2, np.vstack([arms4[1], arms4[3]]))
        else l2
    )
    return "X", x, _angle(straight[1])


KINDS: tuple[IntersectionType, ...] = ("L", "T", "X")
"""`corner_kernels.classify_junction`'s codes 1, 2, 3."""


def classify_px(
    view: IpmView,
    centre: Array,
    outer_px: list[tuple[float, float]],
    inner_px: list[tuple[float, float]] | None,
    tol: float,
    tol_x: float,
) -> tuple[IntersectionType, Array, float] | None:
    """`classify` of crossings given as IPM pixels (col, row), in one compiled pass
    (`corner_kernels.classify_junction`); `inner_px` None or empty: the arms run through the
    candidate itself (halfway from `centre` to the outer crossings). The same junctions as
    `classify` of the crossings mapped to the ground, to rounding; an X's orientation (defined
    modulo pi / 2) may differ by pi."""
    outer = np.asarray(outer_px, np.float64).reshape(-1, 2)
    from_centre = not inner_px
    inner = outer if from_centre else np.asarray(inner_px, np.float64).reshape(-1, 2)
    out = np.empty(3)
    code = corner_kernels.classify_junction(
        view.ground_from_ipm, centre, outer, inner, from_centre, tol, tol_x, out
    )
    if code == 0:
        return None
    return KINDS[code - 1], out[:2].copy(), float(out[2])


def arm_directions(kind: str, ori: float) -> list[float]:
    """Directions (rad, IPM-free robot frame) of the arms a junction of `kind` with orientation
    `ori` has for certain: L at ori +- 45 deg, T's stem and bar, X's straight line (the other
    one may be the bending centre circle)."""
    if kind == "L":
        return [ori + math.pi / 4, ori - math.pi / 4]
    if kind == "T":
        return [ori, ori + math.pi / 2, ori - math.pi / 2]
    return [ori, ori + math.pi]


def arms_long(
    kind: str, pos: Array, ori: float, valid: U8, view: IpmView, white: U8, reach_m: float
) -> bool:
    """Every arm continues as a line out to `reach_m` where it is in view: a short tick (the
    centre mark on the halfway line, a penalty mark) is not an arm. A 3x3 neighbourhood of each
    sample is read, for the arm's direction error."""
    h, w = valid.shape
    for a in arm_directions(kind, ori):
        u = np.array([math.cos(a), math.sin(a)])
        pts = view.from_robot(np.array([pos + f * reach_m * u for f in (0.8, 1.0)]))
        seen = hit = False
        for c, r in pts:
            ci, ri = round(c), round(r)
            if not (1 <= ci < w - 1 and 1 <= ri < h - 1):
                continue
            if not valid[ri - 1 : ri + 2, ci - 1 : ci + 2].all():
                continue
            seen = True
            hit |= bool(white[ri - 1 : ri + 2, ci - 1 : ci + 2].any())
        if seen and not hit:
            return False
    return True


def _t_behind_post(
    kind: IntersectionType,
    pos: Array,
    ori: float,
    posts_xy: tuple[tuple[float, float], ...],
    max_distance_m: float,
) -> tuple[IntersectionType, Array, float]:
    """An L with a goal post base within `max_distance_m` straight behind one of its arms (on
    that arm's line, opposite to it) is a T on the goal line whose bar continues to the post,
    where the post's IPM streak hides it (the goal-area T beside each post). Posts stand on the
    goal line and no L of the field lies that close to a post on its line."""
    if kind != "L":
        return kind, pos, ori
    for k, a in enumerate(arm_directions("L", ori)):
        u = np.array([math.cos(a), math.sin(a)])
        for q in posts_xy:
            d = np.asarray(q, float) - pos
            along = float(d @ u)
            across = abs(float(d[0] * u[1] - d[1] * u[0]))
            if -max_distance_m <= along < -0.1 and across <= POST_ON_LINE_M:
                stem = arm_directions("L", ori)[1 - k]
                return "T", pos, stem
    return kind, pos, ori


POST_ON_LINE_M = 0.1
"""A post base this close to an arm's line (metres) lies on it (post radius 5 cm plus the base's
position error)."""


def _absent_arms_seen(
    kind: str, pos: Array, ori: float, valid: U8, view: IpmView, dist_m: float, white: U8
) -> bool:
    """An L could be a T or an X, a T an X, if the missing arms fall where the camera does not
    see: require the directions where no arm was found to be in view."""
    if kind == "X":
        return True
    if not (math.isfinite(ori) and np.all(np.isfinite(pos))):
        return False
    if kind == "L":
        # Arms at ori +- 45 deg; absent ones opposite.
        dirs = [ori + math.pi + math.pi / 4, ori + math.pi - math.pi / 4]
    else:
        dirs = [ori + math.pi]
    h, w = valid.shape
    for a in dirs:
        u = np.array([math.cos(a), math.sin(a)])
        c, r = view.from_robot((pos + dist_m * u)[None, :])[0]
        if not (math.isfinite(c) and math.isfinite(r)):
            return False
        ci, ri = round(c), round(r)
        if not (0 <= ci < w and 0 <= ri < h) or valid[ri, ci] == 0:
            return False
        # Paint all along where no arm was found: an arm was missed there.
        pts = view.from_robot(np.array([pos + f * u for f in (0.12, 0.16, 0.2)]))
        n_white = n_valid = 0
        for c, r in pts:
            if not (math.isfinite(c) and math.isfinite(r)):
                continue
            ci, ri = round(c), round(r)
            if 0 <= ci < w and 0 <= ri < h and valid[ri, ci]:
                n_valid += 1
                n_white += int(white[ri, ci] > 0)
        if n_valid >= 2 and n_white == n_valid:
            return False
    return True


def detect_corners(
    ipm_rgb: U8,
    valid: U8,
    view: IpmView,
    p: CornerParams,
    posts_xy: tuple[tuple[float, float], ...] = (),
) -> list[Corner]:
    """Corners in an IPM image; `valid` marks IPM pixels that show the field (0/255);
    `posts_xy`, the detected goal-post bases (robot frame, metres)."""
    s = view.m_per_px
    white = white_mask(ipm_rgb, p)
    white = u8(cv2.bitwise_and(white, valid))
    # Defects of the white lines (inner sides of L, T, X) and of the green between them (the
    # outer side of an L whose inside is enclosed by lines).
    green = u8(cv2.bitwise_and(cv2.bitwise_not(white), valid))
    green = u8(cv2.erode(green, np.ones((3, 3), np.uint8)))
    depth = p.defect_depth_m / s
    cands = defect_candidates(white, depth) + defect_candidates(green, depth)
    if p.extra_candidates > 0:
        # Convexity defects miss junctions whose sides are cut by the view or enclosed by
        # lines; right-angled vertices of the white mask's polygons (outer and hole contours)
        # add candidates, and the square test decides as for the others.
        cands += polygon_corner_candidates(white, 0.03 / s, p.extra_candidates)
    # Candidates are merged only when very close: an average over a wide radius can land off
    # the junction, where the squares then fail.
    cands = merge_points(cands, p.candidate_merge_m / s)
    min_run = max(1, round(p.min_run_m / s))
    max_run = max(min_run + 1, round(p.max_run_m / s))
    out: list[Corner] = []
    base_half = p.square_half_m / s
    halves = sorted({max(3, round(f * base_half)) for f in p.nested_square_scales}, reverse=True)
    merge_px = p.merge_radius_m / s
    for cx, cy in cands:
        # A candidate at a junction already found is the same junction.
        if any((cx - k.ipm_px[0]) ** 2 + (cy - k.ipm_px[1]) ** 2 <= merge_px**2 for k in out):
            continue
        g = view.ground_from_ipm
        centre = np.array(
            [g[0, 0] * cx + g[0, 1] * cy + g[0, 2], g[1, 0] * cx + g[1, 1] * cy + g[1, 2]]
        )
        sq = Squares(white, valid, cx, cy, min_run, max_run)
        c = _classify_squares(sq, valid, view, p, centre, white, posts_xy)
        if c is None and halves:
            c = _classify_nested(sq, valid, view, p, centre, white, halves, posts_xy)
        if c is not None:
            out.append(c)
    # One junction may be found from several candidates: keep the first of each.
    kept: list[Corner] = []
    for c in out:
        if all(math.dist(c.position, k.position) > p.merge_radius_m for k in kept):
            kept.append(c)
    return kept


def _corner(kind: IntersectionType, pos: Array, ori: float, view: IpmView) -> Corner:
    ipm = view.from_robot(pos[None, :])[0]
    return Corner(kind, (float(pos[0]), float(pos[1])), ori, (float(ipm[0]), float(ipm[1])))


def _classify_nested(
    sq: Squares,
    valid: U8,
    view: IpmView,
    p: CornerParams,
    centre: Array,
    white: U8,
    halves: list[int],
    posts_xy: tuple[tuple[float, float], ...] = (),
) -> Corner | None:
    """Second pass for a candidate the fixed squares could not classify (an arm leaving the
    view, cut by a post's or the ball's unseen streak): the arms are those seen on at least two
    of several nested squares, each square read only where it is in view."""
    s = view.m_per_px
    arms, used = nested_arms(sq, halves, p.nested_min_valid)
    if len(arms) < 2 or used == 0:
        return None
    r = classify_px(
        view,
        centre,
        [a[0] for a in arms],
        [a[1] for a in arms],
        p.angle_tolerance_rad,
        p.x_angle_tolerance_rad,
    )
    if r is None:
        return None
    kind, pos, ori = _t_behind_post(*r, posts_xy, p.post_t_distance_m)
    by_post = kind != r[0]
    reach_m = used * s
    if np.linalg.norm(pos - centre) > reach_m:
        return None
    # A T beside a post is on the goal line, where no X lies: its absent arm is not checked.
    if not by_post and not _absent_arms_seen(kind, pos, ori, valid, view, reach_m, white):
        return None
    if not arms_long(kind, pos, ori, valid, view, white, p.arm_min_m):
        return None
    return _corner(kind, pos, ori, view)


def _classify_squares(
    sq: Squares,
    valid: U8,
    view: IpmView,
    p: CornerParams,
    centre: Array,
    white: U8,
    posts_xy: tuple[tuple[float, float], ...] = (),
) -> Corner | None:
    """A candidate's junction from an outer and an inner square, the largest pair that works."""
    s = view.m_per_px
    # Near the edge of the view the big square may not fit: try smaller ones.
    for scale in (1.0, 0.7, 0.5):
        half = max(3, round(scale * p.square_half_m / s))
        half_in = max(2, round(0.55 * half))
        outer = sq.get(half, p.square_min_valid)
        if outer is None or len(outer) < 2:
            continue
        inner = sq.get(half_in, p.square_min_valid)
        # Without clean crossings on the inner square (all paint near a thick junction),
        # the arms run through the candidate itself.
        r = classify_px(view, centre, outer, inner, p.angle_tolerance_rad, p.x_angle_tolerance_rad)
        if r is None:
            continue
        kind, pos, ori = _t_behind_post(*r, posts_xy, p.post_t_distance_m)
        by_post = kind != r[0]
        if np.linalg.norm(pos - centre) > scale * p.square_half_m:
            continue
        reach_m = scale * p.square_half_m
        if not by_post and not _absent_arms_seen(kind, pos, ori, valid, view, reach_m, white):
            continue
        if not arms_long(kind, pos, ori, valid, view, white, p.arm_min_m):
            continue
        return _corner(kind, pos, ori, view)
    return None
