"""What a defence motion blocks under physics, measured with probe balls (issue 15).

The farthest low body point (`MotionWorld.reach`) overstates what a falling body stops: a dive
that falls diagonally has its hand far out but ahead of the line, where the ball has passed by
the time the hand is down, and a plant whose feet slide to one side reaches far on that side
only. So each run of a defence motion also rolls virtual balls along the carpet at the body:
straight at the robot frame of the motion's start (along its -x axis), at centre offsets
`PROBE_Y_M` on the motion's side(s), crossing the frame's y axis `PROBE_TC_S` after the start,
at each of `PROBE_SPEEDS_MPS`. A probe is blocked when at some motion tick its sphere (the
ball's radius, resting on the carpet) touches a body geom. The probes have no mass and no
contacts: the body falls as it would with one real ball. A probe's block is the ball's
first touch, in front of the goal line (`PROBE_BEHIND_M`; it may still deflect in: the shots
benchmark scores that)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
from numpy.typing import NDArray

PROBE_Y_M = np.round(np.arange(0.0, 0.851, 0.025), 4)
"""Ball-centre offsets from the frame's x axis, metres (on the motion's side, or both)."""
PROBE_TC_S = np.round(np.arange(0.0, 1.501, 0.05), 4)
"""When the ball's centre crosses the frame's y axis, seconds after the motion starts."""
PROBE_SPEEDS_MPS = (1.2, 2.2)
"""Ball speeds (the standard suite's balls pass the keeper at about 1-2.5 m/s); a probe offset
counts only if blocked at each."""
PROBE_WINDOW_M = 0.6
"""Probes farther than this from the frame's y axis (along x) are not tested (no body part
gets there)."""
PROBE_BEHIND_M = 0.25
"""A touch counts only while the probe's centre is at most this far behind the frame's y axis:
the keeper stands 0.25 m in front of its goal line (`KeeperSession`'s start), and a ball
touched farther back has (all but) crossed it."""
PROBE_HORIZON_S = float(PROBE_TC_S[-1]) + PROBE_WINDOW_M / min(PROBE_SPEEDS_MPS)
"""A run with probes lasts at least this long, seconds (the last probes have passed)."""
BLOCK_MOTIONS = ("stand", "squat", "plant", "dive_left", "dive_right")
"""The motions whose runs carry probes (the defence motions of the reach tables)."""
BLOCK_RATE = 0.9
"""A ball-centre offset counts as blocked at a crossing time when at least this share of the
runs blocked it (at every speed)."""


def sphere_gaps(
    m: object, d: object, geoms: list[int], pts: NDArray[np.float64], radius: float
) -> NDArray[np.float64]:
    """For spheres of `radius` at `pts` (N x 3, world), the smallest distance to any of
    `geoms` (spheres, capsules, boxes; others by their bounding sphere), metres; <= 0 touch."""
    best = np.full(len(pts), np.inf)
    for g in geoms:
        size = m.geom_size[g]  # type: ignore[attr-defined]
        c = d.geom_xpos[g]  # type: ignore[attr-defined]
        typ = int(m.geom_type[g])  # type: ignore[attr-defined]
        rel = pts - c
        if typ == mujoco.mjtGeom.mjGEOM_SPHERE:
            dist = np.sqrt(np.einsum("ij,ij->i", rel, rel)) - size[0]
        elif typ == mujoco.mjtGeom.mjGEOM_CAPSULE:
            ax = d.geom_xmat[g].reshape(3, 3)[:, 2]  # type: ignore[attr-defined]
            t = np.clip(rel @ ax, -size[1], size[1])
            off = rel - t[:, None] * ax
            dist = np.sqrt(np.einsum("ij,ij->i", off, off)) - size[0]
        elif typ == mujoco.mjtGeom.mjGEOM_BOX:
            rot = d.geom_xmat[g].reshape(3, 3)  # type: ignore[attr-defined]
            q = np.abs(rel @ rot) - size
            outside = np.sqrt(np.einsum("ij,ij->i", np.maximum(q, 0.0), np.maximum(q, 0.0)))
            dist = outside + np.minimum(q.max(axis=1), 0.0)
        else:
            rb = float(m.geom_rbound[g])  # type: ignore[attr-defined]
            dist = np.sqrt(np.einsum("ij,ij->i", rel, rel)) - rb
        np.minimum(best, dist, out=best)
    return best - radius


@dataclass
class BlockProbes:
    """The probe balls of one run: their grid and which were blocked."""

    side: str
    """'left', 'right' or 'both' (both: each offset on either side)."""
    frame: tuple[float, float, float]
    """The robot frame at the motion's start (x, y, yaw), world."""
    radius_m: float

    def __post_init__(self) -> None:
        signs = {"left": (1.0,), "right": (-1.0,)}.get(self.side, (1.0, -1.0))
        tc, y, s, v = np.meshgrid(
            PROBE_TC_S, PROBE_Y_M, np.array(signs), np.array(PROBE_SPEEDS_MPS), indexing="ij"
        )
        self.shape = tc.shape
        self._tc, self._y, self._v = tc.ravel(), (y * s).ravel(), v.ravel()
        self.blocked = np.zeros(self._tc.size, dtype=bool)

    def update(self, t: float, m: object, d: object, geoms: list[int]) -> None:
        """Test the probes near the frame's y axis at time `t` after the motion's start."""
        x = self._v * (self._tc - t)
        act = np.flatnonzero((x <= PROBE_WINDOW_M) & (x >= -PROBE_BEHIND_M) & ~self.blocked)
        if act.size == 0:
            return
        fx, fy, yaw = self.frame
        c, s = math.cos(yaw), math.sin(yaw)
        xa, ya = x[act], self._y[act]
        pts = np.column_stack(
            (fx + c * xa - s * ya, fy + s * xa + c * ya, np.full(act.size, self.radius_m))
        )
        hit = sphere_gaps(m, d, geoms, pts, self.radius_m) <= 0.0
        self.blocked[act[hit]] = True

    def grid(self) -> NDArray[np.bool_]:
        """Blocked, as (crossing time, offset, side, speed)."""
        return self.blocked.reshape(self.shape)


def longest_run(ok: NDArray[np.bool_]) -> tuple[int, int]:
    """The longest stretch of blocked offsets, as (first, one past the last) indices; (0, 0)
    when none is."""
    best, start = (0, 0), None
    for i, v in enumerate([*ok.tolist(), False]):
        if v and start is None:
            start = i
        elif not v and start is not None:
            if i - start > best[1] - best[0]:
                best = (start, i)
            start = None
    return best


def block_reach(grids: list[NDArray[np.bool_]], radius_m: float) -> tuple[list[float], float]:
    """What the runs' blocks support, in the reach tables' convention (ball radius excluded):
    per crossing time (`PROBE_TC_S`) the outer edge of the longest stretch of ball-centre
    offsets each blocked in `BLOCK_RATE` of the runs at every speed (and on both sides for a
    symmetric motion), less the ball radius (0 where none is); and the motion's inner edge
    (`MotionReach.min_lateral_m`: the median inner edge of those stretches where the reach is
    within 90 % of its largest, plus the ball radius; 0 when they start at the centre)."""
    rate = np.mean(np.stack(grids), axis=0)  # (tc, y, side, speed)
    ok = (rate >= BLOCK_RATE).all(axis=(2, 3))
    runs = [longest_run(ok[i]) for i in range(len(PROBE_TC_S))]
    reach = [max(0.0, float(PROBE_Y_M[hi - 1]) - radius_m) if hi > lo else 0.0 for lo, hi in runs]
    # the inner edge of the motion's full block (a dive's while it lies), not of a stretch
    # the falling body passes through on its way
    full = 0.9 * max(reach)
    edges = [float(PROBE_Y_M[lo]) for (lo, _), r in zip(runs, reach, strict=True) if r >= full]
    inner = float(np.median(edges)) if edges else 0.0
    return reach, inner + radius_m if inner > 0.0 else 0.0


def run_block_extent(grid: NDArray[np.bool_], tc_s: float, radius_m: float) -> float:
    """One run's blocked reach (ball radius excluded) for a ball crossing at `tc_s`: the outer
    edge of its longest stretch of blocked offsets, metres."""
    i = int(np.argmin(np.abs(PROBE_TC_S - tc_s)))
    lo, hi = longest_run(grid[i].all(axis=(1, 2)))
    return float(PROBE_Y_M[hi - 1]) - radius_m if hi > lo else -radius_m
