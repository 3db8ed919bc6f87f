"""The referee: goal (ball wholly over the goal line between the posts and under the crossbar),
save (a keeper contact and no goal), miss (no goal, no contact) or timeout, from the keeper's
view of a shot at its goal. Our own kick at the opponent's goal (`attacking`: the shoot-out
kick our striker takes) is scored (the ball wholly in the opponent's goal) or missed (it leaves
the field elsewhere, or rests once the kick's time is up), or a timeout."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from goalie.geometry.field import FieldGeometry

Outcome = Literal["goal", "save", "miss", "timeout", "scored", "missed"]


@dataclass
class Referee:
    """Watches one episode. Call `update` after physics steps; `decided` tells when it is over."""

    field: FieldGeometry
    decel_m_s2: float
    rest_speed_m_s: float
    rest_time_s: float
    touched: bool = False
    outcome: Outcome | None = None
    time_decided_s: float = math.nan
    first_touch_s: float = math.nan
    _rest_since: float = math.nan
    kicked: bool = False
    attacking: bool = False
    """The kick is ours, at the opponent's goal (our contact is the kick, not a save)."""

    def __post_init__(self) -> None:
        # The lines the decisions test, once (`update` runs every motion tick).
        f = self.field
        r = f.ball_radius
        self._beyond_x = f.own_goal_line_x - f.dims.line_width_m / 2 - r  # whole ball over the line
        self._goal_half_y = f.dims.goal_inner_width_m / 2
        self._goal_top_z = f.dims.goal_height_m - f.dims.post_diameter_m
        self._out_y = f.half_width + f.dims.line_width_m / 2 + r  # ... over a touchline
        self._theirs_x = f.half_length + f.dims.line_width_m / 2 + r  # over their goal line

    def is_scored(self, x: float, y: float, z: float) -> bool:
        """The ball is wholly in the opponent's goal."""
        return x > self._theirs_x and abs(y) < self._goal_half_y and z < self._goal_top_z

    def is_goal(self, x: float, y: float, z: float) -> bool:
        beyond = x < self._beyond_x
        inside = abs(y) < self._goal_half_y and z < self._goal_top_z
        return beyond and inside

    def update(
        self,
        t: float,
        pos: tuple[float, float, float],
        vel: tuple[float, float, float],
        touched: bool,
    ) -> None:
        if self.outcome is not None:
            return
        if touched and not self.touched:
            self.touched = True
            self.first_touch_s = t
        x, y, z = pos
        if self.is_goal(x, y, z):
            self._decide("goal", t)
            return
        if self.attacking:
            self._update_ours(t, pos, vel)
            return
        if not self.kicked:
            return
        speed = math.hypot(vel[0], vel[1])
        out_of_field = x < self._beyond_x or abs(y) > self._out_y
        if speed < self.rest_speed_m_s:
            if math.isnan(self._rest_since):
                self._rest_since = t
            if t - self._rest_since >= self.rest_time_s:
                self._decide("save" if self.touched else "miss", t)
                return
        else:
            self._rest_since = math.nan
        # Past the goal line outside the goal, over a touchline, or bounced off the keeper and
        # rolling away from the goal: no goal any more.
        away = self.touched and vel[0] > 0.05 and not self._near_goal(x, y)
        if out_of_field or away:
            self._decide("save" if self.touched else "miss", t)

    def _update_ours(
        self, t: float, pos: tuple[float, float, float], vel: tuple[float, float, float]
    ) -> None:
        x, y, z = pos
        if self.is_scored(x, y, z):
            self._decide("scored", t)
            return
        if x > self._theirs_x or abs(y) > self._out_y:  # beside their goal, over a touchline
            self._decide("missed", t)
            return
        if not self.kicked:
            return  # the kick's time (`ShotSpec.rest_s`) is not up: a ball at rest can wait
        if math.hypot(vel[0], vel[1]) < self.rest_speed_m_s:
            if math.isnan(self._rest_since):
                self._rest_since = t
            if t - self._rest_since >= self.rest_time_s:
                self._decide("missed", t)
        else:
            self._rest_since = math.nan

    def _near_goal(self, x: float, y: float) -> bool:
        f = self.field
        return x < f.own_goal_line_x + 0.5 and abs(y) < f.goal_post_y + 0.3

    def timeout(self, t: float) -> None:
        if self.outcome is None:
            self._decide("timeout", t)

    def _decide(self, outcome: Outcome, t: float) -> None:
        self.outcome = outcome
        self.time_decided_s = t
