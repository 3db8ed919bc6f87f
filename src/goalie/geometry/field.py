"""The field model: the one source of truth for the simulator, vision ground truth and
localization. Built from `FieldDimensions` (config `field.toml`), so another field (an HSL
division) is a profile, not code. Field frame: origin at the centre spot, x towards the opponent
goal, y left; own goal line at x = -length/2."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Literal

from goalie.geometry.frames import FieldXY, wrap_angle

IntersectionType = Literal["L", "T", "X"]


@dataclass(frozen=True)
class FieldDimensions:
    """Field measures, all in metres, to line centres (SPL rules, FACTS §1)."""

    length_m: float
    """Goal line to goal line."""
    width_m: float
    """Touchline to touchline."""
    border_strip_m: float
    """Carpet beyond the lines."""
    line_width_m: float
    goal_area_length_m: float
    goal_area_width_m: float
    penalty_area_length_m: float
    penalty_area_width_m: float
    penalty_mark_distance_m: float
    """From the goal line to the centre of the penalty mark."""
    penalty_mark_size_m: float
    centre_circle_diameter_m: float
    goal_inner_width_m: float
    """Between the inner faces of the posts."""
    goal_depth_m: float
    goal_height_m: float
    """Ground to the top of the crossbar."""
    post_diameter_m: float
    post_x_offset_m: float
    """Post centre relative to the goal-line centre, towards the field (B-Human: line width / 2)."""
    ball_diameter_m: float
    ball_mass_kg: float
    ball_rolling_decel_m_s2: float
    """Deceleration of the rolling ball on this carpet (rolling friction), m/s^2 (FACTS §3)."""


@dataclass(frozen=True)
class LineSegment:
    """A straight painted line, centre line from `start` to `end` (field frame, metres)."""

    name: str
    start: FieldXY
    end: FieldXY

    @property
    def length(self) -> float:
        return self.start.dist(self.end)

    @property
    def direction(self) -> float:
        """Direction start -> end, radians."""
        return math.atan2(self.end.y - self.start.y, self.end.x - self.start.x)


@dataclass(frozen=True)
class Intersection:
    """A line intersection a robot can see: type L, T or X, at `position` (field frame).

    `orientation` (radians): for L the bisector of the two arms, pointing into the corner's
    inside; for T the direction of the stem (the line that ends at the junction), away from the
    bar; for X the direction of one of the two lines (defined modulo pi/2)."""

    name: str
    type: IntersectionType
    position: FieldXY
    orientation: float


@dataclass(frozen=True)
class GoalPost:
    """A goal post: the centre of its base on the ground (field frame), radius metres.

    side: as seen from the field looking into that goal ('left' is on the left of a robot that
    faces the goal). own: True for the goal at negative x."""

    name: str
    base: FieldXY
    radius_m: float
    own: bool
    side: Literal["left", "right"]


@dataclass(frozen=True)
class Circle:
    centre: FieldXY
    radius_m: float


class FieldGeometry:
    """Every line, intersection, mark, circle and goal part of a field, derived from dimensions."""

    def __init__(self, dims: FieldDimensions) -> None:
        self.dims = dims

    # --- derived numbers -------------------------------------------------------------------
    @property
    def half_length(self) -> float:
        return self.dims.length_m / 2.0

    @property
    def half_width(self) -> float:
        return self.dims.width_m / 2.0

    @property
    def ball_radius(self) -> float:
        return self.dims.ball_diameter_m / 2.0

    @property
    def post_radius(self) -> float:
        return self.dims.post_diameter_m / 2.0

    @property
    def goal_post_y(self) -> float:
        """|y| of the post centres."""
        return self.dims.goal_inner_width_m / 2.0 + self.post_radius

    @property
    def own_goal_line_x(self) -> float:
        return -self.half_length

    @property
    def own_goal_centre(self) -> FieldXY:
        return FieldXY(-self.half_length, 0.0)

    @property
    def carpet_half_extents(self) -> tuple[float, float]:
        return (
            self.half_length + self.dims.border_strip_m,
            self.half_width + self.dims.border_strip_m,
        )

    @property
    def crossbar_axis_z(self) -> float:
        """Height of the crossbar's axis, metres."""
        return self.dims.goal_height_m - self.post_radius

    # --- lines ------------------------------------------------------------------------------
    @cached_property
    def segments(self) -> tuple[LineSegment, ...]:
        d = self.dims
        hl, hw = self.half_length, self.half_width
        out: list[LineSegment] = [
            LineSegment("touchline_left", FieldXY(-hl, hw), FieldXY(hl, hw)),
            LineSegment("touchline_right", FieldXY(-hl, -hw), FieldXY(hl, -hw)),
            LineSegment("halfway", FieldXY(0.0, -hw), FieldXY(0.0, hw)),
        ]
        for sgn, tag in ((-1.0, "own"), (1.0, "opp")):
            gx = sgn * hl
            out.append(LineSegment(f"{tag}_goal_line", FieldXY(gx, -hw), FieldXY(gx, hw)))
            for area, ln, wd in (
                ("penalty_area", d.penalty_area_length_m, d.penalty_area_width_m),
                ("goal_area", d.goal_area_length_m, d.goal_area_width_m),
            ):
                fx = gx - sgn * ln
                out.append(
                    LineSegment(f"{tag}_{area}_front", FieldXY(fx, -wd / 2), FieldXY(fx, wd / 2))
                )
                out.append(
                    LineSegment(f"{tag}_{area}_left", FieldXY(gx, wd / 2), FieldXY(fx, wd / 2))
                )
                out.append(
                    LineSegment(f"{tag}_{area}_right", FieldXY(gx, -wd / 2), FieldXY(fx, -wd / 2))
                )
            m = self.penalty_mark(own=(tag == "own"))
            h = d.penalty_mark_size_m / 2.0
            out.append(
                LineSegment(f"{tag}_penalty_mark_x", FieldXY(m.x - h, 0.0), FieldXY(m.x + h, 0.0))
            )
            out.append(LineSegment(f"{tag}_penalty_mark_y", FieldXY(m.x, -h), FieldXY(m.x, h)))
        h = d.penalty_mark_size_m / 2.0
        out.append(LineSegment("centre_mark", FieldXY(-h, 0.0), FieldXY(h, 0.0)))
        return tuple(out)

    @cached_property
    def centre_circle(self) -> Circle:
        return Circle(FieldXY(0.0, 0.0), self.dims.centre_circle_diameter_m / 2.0)

    def penalty_mark(self, own: bool = True) -> FieldXY:
        x = self.half_length - self.dims.penalty_mark_distance_m
        return FieldXY(-x if own else x, 0.0)

    @property
    def penalty_marks(self) -> tuple[FieldXY, FieldXY]:
        return (self.penalty_mark(own=True), self.penalty_mark(own=False))

    # --- intersections ------------------------------------------------------------------------
    @cached_property
    def intersections(self) -> tuple[Intersection, ...]:
        """Every L/T/X junction of the field, own half first; the opponent half is the point
        mirror (x, y) -> (-x, -y), orientation + pi."""
        d = self.dims
        hl, hw = self.half_length, self.half_width
        gx = -hl
        own: list[Intersection] = [
            Intersection("own_corner_left", "L", FieldXY(gx, hw), -math.pi / 4),
            Intersection("own_corner_right", "L", FieldXY(gx, -hw), math.pi / 4),
        ]
        for area, ln, wd in (
            ("penalty_area", d.penalty_area_length_m, d.penalty_area_width_m),
            ("goal_area", d.goal_area_length_m, d.goal_area_width_m),
        ):
            fx = gx + ln
            own += [
                Intersection(f"own_{area}_t_left", "T", FieldXY(gx, wd / 2), 0.0),
                Intersection(f"own_{area}_t_right", "T", FieldXY(gx, -wd / 2), 0.0),
                Intersection(f"own_{area}_l_left", "L", FieldXY(fx, wd / 2), -3 * math.pi / 4),
                Intersection(f"own_{area}_l_right", "L", FieldXY(fx, -wd / 2), 3 * math.pi / 4),
            ]
        r = self.centre_circle.radius_m
        own += [
            Intersection("halfway_t_left", "T", FieldXY(0.0, hw), -math.pi / 2),
            Intersection("centre_x_left", "X", FieldXY(0.0, r), math.pi / 2),
        ]
        # Point mirror: the opponent's features keep their names from the opponent's own view;
        # halfway features change side (left = +y in the field frame).
        opp = [
            Intersection(
                i.name.replace("own_", "opp_", 1)
                if i.name.startswith("own_")
                else i.name.replace("_left", "_right"),
                i.type,
                FieldXY(-i.position.x, -i.position.y),
                wrap_angle(i.orientation + math.pi),
            )
            for i in own
        ]
        return tuple(own + opp)

    # --- goals ----------------------------------------------------------------------------------
    @cached_property
    def goal_posts(self) -> tuple[GoalPost, ...]:
        x = self.half_length - self.dims.post_x_offset_m
        y = self.goal_post_y
        r = self.post_radius
        # Looking into the own goal from the field (facing -x), the post at -y is on the left.
        return (
            GoalPost("own_post_left", FieldXY(-x, -y), r, True, "left"),
            GoalPost("own_post_right", FieldXY(-x, y), r, True, "right"),
            GoalPost("opp_post_left", FieldXY(x, y), r, False, "left"),
            GoalPost("opp_post_right", FieldXY(x, -y), r, False, "right"),
        )

    # --- areas ------------------------------------------------------------------------------------
    def in_own_penalty_area(self, p: FieldXY, margin_m: float = 0.0) -> bool:
        """Inside the own penalty area (lines included), grown by `margin_m`."""
        d = self.dims
        return (
            -self.half_length - margin_m
            <= p.x
            <= -self.half_length + d.penalty_area_length_m + margin_m
            and abs(p.y) <= d.penalty_area_width_m / 2 + margin_m
        )

    def in_own_goal_area(self, p: FieldXY, margin_m: float = 0.0) -> bool:
        d = self.dims
        return (
            -self.half_length - margin_m
            <= p.x
            <= -self.half_length + d.goal_area_length_m + margin_m
            and abs(p.y) <= d.goal_area_width_m / 2 + margin_m
        )
