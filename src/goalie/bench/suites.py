"""Shot suites: each name gives a fixed list of seeded `ShotSpec`s for an (n, seed), the same on
every run and every backend."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.sim.shots import ShotSpec

SuiteFn = Callable[[FieldGeometry, int, int, float], list[ShotSpec]]
SUITES: dict[str, SuiteFn] = {}
DESCRIPTIONS: dict[str, str] = {}

REST_S = 1.0
"""The ball rests at its origin this long before the kick, so the keeper can see it and position."""


def suite(name: str, description: str) -> Callable[[SuiteFn], SuiteFn]:
    def deco(fn: SuiteFn) -> SuiteFn:
        SUITES[name] = fn
        DESCRIPTIONS[name] = description
        return fn

    return deco


def _reach_speed(distance_m: float, decel: float, margin_m_s: float) -> float:
    """Speed that rolls `distance_m` and still moves at `margin_m_s` there."""
    return math.sqrt(margin_m_s**2 + 2.0 * decel * distance_m)


def _shot_seed(seed: int, i: int) -> int:
    return int(seed) * 1_000_003 + i


@suite("penalty", "from the penalty mark, aimed across the goal mouth, 1.2-2.5 m/s")
def penalty(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 1])
    mark = field.penalty_mark(own=True)
    half = field.dims.goal_inner_width_m / 2 - field.ball_radius
    gx = field.own_goal_line_x
    return [
        ShotSpec(
            mark,
            FieldXY(gx, rng.uniform(-half, half)),
            rng.uniform(1.2, 2.5),
            REST_S,
            _shot_seed(seed, i),
        )
        for i in range(n)
    ]


@suite(
    "standard",
    "origins 1-4.5 m from the goal line, |y| <= 3 m; targets across and beside the goal mouth; "
    "0.8-2.5 m/s; about a quarter off target",
)
def standard(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 2])
    gx = field.own_goal_line_x
    inner = field.dims.goal_inner_width_m / 2
    out = []
    for i in range(n):
        ox = gx + rng.uniform(1.0, 4.5)
        oy = rng.uniform(-3.0, 3.0)
        if rng.random() < 0.25:  # off target: beside the posts
            ty = float(rng.choice([-1.0, 1.0])) * rng.uniform(inner + 0.15, inner + 0.9)
        else:
            ty = rng.uniform(-inner + 0.02, inner - 0.02)
        dist = math.hypot(gx - ox, ty - oy)
        vmin = max(0.8, min(2.5, _reach_speed(dist, decel, 0.25)))
        v = rng.uniform(vmin, 2.5)
        out.append(ShotSpec(FieldXY(ox, oy), FieldXY(gx, ty), v, REST_S, _shot_seed(seed, i)))
    return out


@suite("hard", "fast (2.0-3.0 m/s), close (1-2.5 m), to the corners of the goal")
def hard(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 3])
    gx = field.own_goal_line_x
    inner = field.dims.goal_inner_width_m / 2
    out = []
    for i in range(n):
        ox = gx + rng.uniform(1.0, 2.5)
        oy = rng.uniform(-1.5, 1.5)
        ty = float(rng.choice([-1.0, 1.0])) * rng.uniform(inner - 0.25, inner - 0.06)
        out.append(
            ShotSpec(
                FieldXY(ox, oy), FieldXY(gx, ty), rng.uniform(2.0, 3.0), REST_S, _shot_seed(seed, i)
            )
        )
    return out


@suite("no-threat", "slow balls that stop short and wide balls: counts needless dives")
def no_threat(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 4])
    gx = field.own_goal_line_x
    inner = field.dims.goal_inner_width_m / 2
    out = []
    for i in range(n):
        ox = gx + rng.uniform(1.5, 4.5)
        oy = rng.uniform(-2.5, 2.5)
        if i % 2 == 0:  # slow: stops 0.4-1.2 m before the line
            ty = rng.uniform(-inner, inner)
            dist = math.hypot(gx - ox, ty - oy)
            short = rng.uniform(0.4, 1.2)
            v = math.sqrt(2.0 * decel * max(0.1, dist - short))
        else:  # wide: passes 0.3-1.2 m outside a post
            ty = float(rng.choice([-1.0, 1.0])) * rng.uniform(inner + 0.3, inner + 1.2)
            v = rng.uniform(1.0, 2.2)
        out.append(ShotSpec(FieldXY(ox, oy), FieldXY(gx, ty), v, REST_S, _shot_seed(seed, i)))
    return out


@suite(
    "long",
    "origins 4.5-9 m from the goal line, |y| <= 3 m; targets across the goal mouth (a fifth "
    "beside it); fast enough to arrive (up to 3.5 m/s)",
)
def long(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 5])
    gx = field.own_goal_line_x
    inner = field.dims.goal_inner_width_m / 2
    out = []
    for i in range(n):
        ox = gx + rng.uniform(4.5, 9.0)
        oy = rng.uniform(-3.0, 3.0)
        if rng.random() < 0.2:
            ty = float(rng.choice([-1.0, 1.0])) * rng.uniform(inner + 0.15, inner + 0.9)
        else:
            ty = rng.uniform(-inner + 0.02, inner - 0.02)
        dist = math.hypot(gx - ox, ty - oy)
        vmin = min(3.5, _reach_speed(dist, decel, 0.3))
        v = rng.uniform(vmin, max(vmin, 3.5))
        out.append(ShotSpec(FieldXY(ox, oy), FieldXY(gx, ty), v, REST_S, _shot_seed(seed, i)))
    return out


@suite(
    "rebound",
    "half at a post (glancing: the ball's centre within 0.9 x (post + ball radius) of the "
    "post's axis), 1.5-4 m out, 1.2-2.5 m/s; half on target from 2-4 m out, clipping the "
    "edge of a standing-NAO-sized obstacle 0.9-1.6 m in front of the goal line (the path "
    "0.01-0.3 x (its radius + ball radius) inside its edge), 1.2-2.5 m/s",
)
def rebound(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    from goalie.sim.obstacle import RADIUS_M

    rng = np.random.default_rng([seed, 6])
    gx = field.own_goal_line_x
    r_ball = field.ball_radius
    out = []
    for i in range(n):
        if i % 2 == 0:  # off a post
            side = float(rng.choice([-1.0, 1.0]))
            post = side * field.goal_post_y
            ty = post + rng.uniform(-0.9, 0.9) * (field.post_radius + r_ball)
            d = rng.uniform(1.5, 4.0)
            oy = rng.uniform(-2.0, 2.0)
            tgt, ox, obstacle = FieldXY(gx, ty), gx + d, None
            v = rng.uniform(max(1.2, _reach_speed(math.hypot(d, ty - oy), decel, 0.6)), 2.5)
        else:  # clipping a robot standing in front of the goal
            inner = field.dims.goal_inner_width_m / 2
            tgt = FieldXY(gx, rng.uniform(-inner + 0.05, inner - 0.05))
            d = rng.uniform(2.0, 4.0)
            oy = rng.uniform(-2.0, 2.0)
            ox = gx + d
            bx = gx + rng.uniform(0.9, 1.6)
            f = (bx - ox) / (tgt.x - ox)
            path_y = oy + f * (tgt.y - oy)  # the straight path's y where it passes the robot
            # the path's centre (1 - u) x (half width + ball radius) from the robot's: it hits
            # the robot's edge, u of the way in
            gap = (1.0 - rng.uniform(0.01, 0.3)) * (RADIUS_M + r_ball)
            obstacle = (bx, path_y + float(rng.choice([-1.0, 1.0])) * gap)
            v = rng.uniform(max(1.2, _reach_speed(math.hypot(d, tgt.y - oy), decel, 0.6)), 2.5)
        out.append(
            ShotSpec(
                FieldXY(ox, oy),
                tgt,
                v,
                REST_S,
                _shot_seed(seed, i),
                obstacle=obstacle,
            )
        )
    return out


@suite(
    "shootout",
    "the penalty shoot-out: ball on the penalty mark, keeper on the goal line, game phase "
    "penalty shoot-out; the striker's approach sets the kick 2-6 s after the start; aimed "
    "across the goal mouth (to 0.1 m outside the posts), 1.2-1.8 m/s",
)
def shootout(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 7])
    mark = field.penalty_mark(own=True)
    gx = field.own_goal_line_x
    half = field.dims.goal_inner_width_m / 2 + 0.1
    keeper = Pose2D(gx + 0.05, 0.0, 0.0)  # on the goal line (feet just in front of it)
    return [
        ShotSpec(
            mark,
            FieldXY(gx, rng.uniform(-half, half)),
            rng.uniform(1.2, 1.8),
            rng.uniform(2.0, 6.0),
            _shot_seed(seed, i),
            keeper_start=keeper,
            penalty_shootout=True,
        )
        for i in range(n)
    ]


DRIBBLE_GAP_S = 1.6
"""Seconds between a dribble's pushes (a pushed ball has about stopped by then)."""


@suite(
    "dribble",
    "a dribble from 3.5-5 m out: pushes of 0.3-0.6 m every 1.6 s towards the goal until the "
    "ball is 1-2.5 m from the goal line, then a shot from there across the goal mouth "
    "(a fifth beside it), 1.0-2.5 m/s",
)
def dribble(field: FieldGeometry, n: int, seed: int, decel: float) -> list[ShotSpec]:
    rng = np.random.default_rng([seed, 8])
    gx = field.own_goal_line_x
    inner = field.dims.goal_inner_width_m / 2
    out = []
    for i in range(n):
        x, y = gx + rng.uniform(3.5, 5.0), rng.uniform(-2.0, 2.0)
        origin = FieldXY(x, y)
        stop = gx + rng.uniform(1.0, 2.5)
        pushes = []
        t = 0.5
        while x > stop + 0.15:
            d = min(rng.uniform(0.3, 0.6), x - stop)
            # towards the goal centre, a little off
            ang = math.atan2(-y * 0.5, gx - x) + rng.uniform(-0.3, 0.3)
            v = math.sqrt(2.0 * decel * d)
            pushes.append((t, v * math.cos(ang), v * math.sin(ang)))
            x, y = x + d * math.cos(ang), y + d * math.sin(ang)
            t += DRIBBLE_GAP_S
        if rng.random() < 0.2:
            ty = float(rng.choice([-1.0, 1.0])) * rng.uniform(inner + 0.15, inner + 0.7)
        else:
            ty = rng.uniform(-inner + 0.02, inner - 0.02)
        out.append(
            ShotSpec(
                origin,
                FieldXY(gx, ty),
                rng.uniform(1.0, 2.5),
                t,
                _shot_seed(seed, i),
                pushes=tuple(pushes),
            )
        )
    return out


def make_suite(
    name: str, field: FieldGeometry, n: int, seed: int, decel_m_s2: float
) -> list[ShotSpec]:
    if name not in SUITES:
        raise KeyError(f"unknown suite '{name}' (known: {', '.join(sorted(SUITES))})")
    return SUITES[name](field, n, seed, decel_m_s2)
