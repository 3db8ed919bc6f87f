"""Shots: a `ShotSpec` fully determines an episode (with the configuration)."""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D

DEFAULT_KEEPER_START = Pose2D(-4.25, 0.0, 0.0)
"""On the SPL field, 25 cm in front of the own goal centre, facing the field."""


@dataclass(frozen=True)
class ShotSpec:
    """One shot at the own goal.

    origin: where the ball rests (field frame, metres); target: where it is aimed (field frame,
    usually on the goal line); speed_m_s: initial rolling speed; rest_s: seconds the ball rests
    before the kick; seed: every random draw of the episode derives from it; keeper_start: the
    keeper's pose at the start; pushes: small kicks before the shot, (seconds from the episode
    start, vx, vy in m/s), a dribble (the shot is then aimed from where the ball is at the
    kick); obstacle: field xy of a robot-sized obstacle the ball can deflect off (None: none);
    penalty_shootout: the game is in a penalty shoot-out; ours: the kick is our striker's, at
    the opponent's goal (the referee's outcome is then scored or missed)."""

    origin: FieldXY
    target: FieldXY
    speed_m_s: float
    rest_s: float
    seed: int
    keeper_start: Pose2D = DEFAULT_KEEPER_START
    pushes: tuple[tuple[float, float, float], ...] = ()
    obstacle: tuple[float, float] | None = None
    penalty_shootout: bool = False
    ours: bool = False

    def velocity_from(self, x: float, y: float) -> tuple[float, float]:
        """The shot's velocity aimed from (x, y) at the target (a dribbled ball's kick)."""
        dx, dy = self.target.x - x, self.target.y - y
        n = math.hypot(dx, dy)
        if n < 1e-9:
            return self.velocity
        return dx / n * self.speed_m_s, dy / n * self.speed_m_s

    @property
    def direction(self) -> tuple[float, float]:
        dx, dy = self.target.x - self.origin.x, self.target.y - self.origin.y
        n = math.hypot(dx, dy)
        return dx / n, dy / n

    @property
    def velocity(self) -> tuple[float, float]:
        ux, uy = self.direction
        return ux * self.speed_m_s, uy * self.speed_m_s


def iter_random_shots(
    field: FieldGeometry,
    seed: int,
    dist_range_m: tuple[float, float] = (1.5, 4.0),
    max_abs_y_m: float = 2.0,
    target_abs_y_m: float = 1.0,
    speed_range_m_s: tuple[float, float] = (0.8, 2.5),
    rest_s: float = 1.0,
    decel_m_s2: float | None = None,
) -> Iterator[ShotSpec]:
    """Seeded shots without end from the own half towards (and beside) the own goal, each fast
    enough to reach the goal line (rolling deceleration `decel_m_s2`, default the field's)."""
    if decel_m_s2 is None:
        decel_m_s2 = field.dims.ball_rolling_decel_m_s2
    rng = np.random.default_rng(seed)
    gx = field.own_goal_line_x
    i = 0
    while True:
        d = rng.uniform(*dist_range_m)
        oy = rng.uniform(-max_abs_y_m, max_abs_y_m)
        ty = rng.uniform(-target_abs_y_m, target_abs_y_m)
        reach = math.sqrt(2.0 * decel_m_s2 * math.hypot(d, ty - oy)) + 0.2
        v = rng.uniform(max(speed_range_m_s[0], min(reach, speed_range_m_s[1])), speed_range_m_s[1])
        yield ShotSpec(FieldXY(gx + d, oy), FieldXY(gx, ty), v, rest_s, int(seed * 100003 + i))
        i += 1


def random_shots(field: FieldGeometry, n: int, seed: int, **ranges: Any) -> list[ShotSpec]:
    """The first `n` of `iter_random_shots(field, seed, **ranges)`: a longer run begins with
    the same shots."""
    return list(itertools.islice(iter_random_shots(field, seed, **ranges), n))
