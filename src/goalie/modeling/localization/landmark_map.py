"""The localization map: every landmark a percept can be associated with, as numpy arrays
built from `geometry.field.FieldGeometry` (the one source of truth).

Landmarks are ordered by association group so that each group is a contiguous slice (views, no
copies, in the vectorised sensor model):

    L corners | T junctions | X crossings | posts (left, right) | penalty marks

Orientation conventions are those of `geometry.field.Intersection`: L is the bisector pointing
into the corner (period 2 pi), T the stem direction (period 2 pi), X one of its lines (period
pi / 2). Posts and penalty marks have no orientation. Post sides are as seen from the field
looking into that goal; they survive the field's point symmetry (the left post of the own goal
mirrors onto the left post of the opponent goal), so a side does not break the symmetry. A
percept's side is soft evidence (see `models.log_likelihood_terms`): every post percept is
associated within the group of all posts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from types import MappingProxyType

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.field import FieldGeometry

F64 = NDArray[np.float64]

# Association groups. A percept's group decides which landmarks it may be associated with.
GROUP_L = 0
GROUP_T = 1
GROUP_X = 2
GROUP_POST_LEFT = 3
GROUP_POST_RIGHT = 4
GROUP_POST_ANY = 5
GROUP_PENALTY_MARK = 6
GROUP_NAMES = ("L", "T", "X", "post_left", "post_right", "post", "penalty_mark")
SIDE_NONE = 0
SIDE_LEFT = 1
SIDE_RIGHT = 2

ORIENTATION_PERIOD_RAD = MappingProxyType(
    {GROUP_L: 2 * math.pi, GROUP_T: 2 * math.pi, GROUP_X: math.pi / 2}
)
"""Period of a group's orientation; groups not listed have no orientation."""


@dataclass(frozen=True)
class LandmarkMap:
    """Landmark positions (field frame, metres) and orientations (radians, NaN if none)."""

    xy: F64
    """(M, 2) positions."""
    orientation: F64
    """(M,) radians; NaN where the kind has none."""
    names: tuple[str, ...]
    slices: dict[int, slice]
    """Association group -> the landmarks it may match."""
    grid_origin: tuple[float, float]
    """Field position of the association grid's cell (0, 0) corner, metres."""
    grid_cell_m: float
    grid_shape: tuple[int, int]
    """(nx, ny) cells."""
    nearest: NDArray[np.int16]
    """(groups, nx, ny): index of the group's landmark nearest to each cell centre (the
    Voronoi diagram of the group, as a lookup table)."""
    orientation_filled: F64
    """`orientation` with 0 where NaN (for arithmetic that is masked later)."""
    side: NDArray[np.int64]
    """(M,) SIDE_LEFT / SIDE_RIGHT for posts, SIDE_NONE otherwise."""

    @cached_property
    def x(self) -> F64:
        """(M,) x of `xy`, contiguous (indexing a 1-D array is much cheaper)."""
        return np.ascontiguousarray(self.xy[:, 0])

    @cached_property
    def y(self) -> F64:
        """(M,) y of `xy`, contiguous."""
        return np.ascontiguousarray(self.xy[:, 1])

    @cached_property
    def nearest_flat(self) -> NDArray[np.int16]:
        """`nearest` flattened (contiguous), for the compiled sensor model."""
        return np.ascontiguousarray(self.nearest.reshape(-1))

    def nearest_landmark(self, group: NDArray[np.int64], fx: F64, fy: F64) -> NDArray[np.int64]:
        """Index of the landmark of `group` nearest to field points (fx, fy); points beyond the
        grid use its border cells. Shapes broadcast: group (J,), fx and fy (P, J)."""
        nx, ny = self.grid_shape
        ix = ((fx - self.grid_origin[0]) * (1.0 / self.grid_cell_m)).astype(np.int64)
        iy = ((fy - self.grid_origin[1]) * (1.0 / self.grid_cell_m)).astype(np.int64)
        np.clip(ix, 0, nx - 1, out=ix)
        np.clip(iy, 0, ny - 1, out=iy)
        flat = (group * nx + ix) * ny + iy
        return np.asarray(self.nearest.reshape(-1)[flat], dtype=np.int64)

    @staticmethod
    def from_field(
        field: FieldGeometry, grid_cell_m: float = 0.05, grid_margin_m: float = 1.0
    ) -> LandmarkMap:
        xy: list[tuple[float, float]] = []
        ori: list[float] = []
        names: list[str] = []
        slices: dict[int, slice] = {}

        def add(group: int, items: list[tuple[str, float, float, float]]) -> None:
            start = len(xy)
            for name, x, y, o in items:
                names.append(name)
                xy.append((x, y))
                ori.append(o)
            slices[group] = slice(start, len(xy))

        for group, kind in ((GROUP_L, "L"), (GROUP_T, "T"), (GROUP_X, "X")):
            add(
                group,
                [
                    (i.name, i.position.x, i.position.y, i.orientation)
                    for i in field.intersections
                    if i.type == kind
                ],
            )
        posts_start = len(xy)
        for group, side_name in ((GROUP_POST_LEFT, "left"), (GROUP_POST_RIGHT, "right")):
            add(
                group,
                [
                    (p.name, p.base.x, p.base.y, math.nan)
                    for p in field.goal_posts
                    if p.side == side_name
                ],
            )
        slices[GROUP_POST_ANY] = slice(posts_start, len(xy))
        add(
            GROUP_PENALTY_MARK,
            [
                (n, m.x, m.y, math.nan)
                for n, m in zip(
                    ("own_penalty_mark", "opp_penalty_mark"), field.penalty_marks, strict=True
                )
            ],
        )
        side = np.full(len(xy), SIDE_NONE, np.int64)
        side[slices[GROUP_POST_LEFT]] = SIDE_LEFT
        side[slices[GROUP_POST_RIGHT]] = SIDE_RIGHT
        lxy = np.array(xy, float)
        lori = np.array(ori, float)
        cx, cy = field.carpet_half_extents
        ox, oy = -cx - grid_margin_m, -cy - grid_margin_m
        nx = math.ceil(2 * (cx + grid_margin_m) / grid_cell_m)
        ny = math.ceil(2 * (cy + grid_margin_m) / grid_cell_m)
        gx = ox + (np.arange(nx) + 0.5) * grid_cell_m
        gy = oy + (np.arange(ny) + 0.5) * grid_cell_m
        n_groups = len(GROUP_NAMES)
        nearest = np.zeros((n_groups, nx, ny), np.int16)
        for g in range(n_groups):
            sl = slices[g]
            d2 = (gx[:, None, None] - lxy[None, None, sl, 0]) ** 2 + (
                gy[None, :, None] - lxy[None, None, sl, 1]
            ) ** 2
            nearest[g] = np.argmin(d2, axis=2) + sl.start
        return LandmarkMap(
            lxy,
            lori,
            tuple(names),
            slices,
            (ox, oy),
            grid_cell_m,
            (nx, ny),
            nearest,
            np.nan_to_num(lori, nan=0.0),
            side,
        )

    def __len__(self) -> int:
        return len(self.names)
