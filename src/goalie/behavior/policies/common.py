"""Helpers shared by the policies: which action a motion is, what a motion covers at a time,
and the probability that it covers an uncertain crossing point."""

from __future__ import annotations

import math
from collections.abc import Mapping
from types import MappingProxyType

from goalie.representations.behavior import DefenceAction
from goalie.representations.motion import MotionReach

ACTION_OF_MOTION: Mapping[str, DefenceAction] = MappingProxyType(
    {
        "stand": "none",
        "squat": "squat",
        "plant": "plant",
        "dive_left": "dive_left",
        "dive_right": "dive_right",
        "sidestep": "sidestep",
        "walk": "walk_intercept",
    }
)
"""Motion name (MotionReach.name) -> the decision's action."""

WALKING = frozenset({"sidestep", "walk"})
"""Motions that move the keeper to a target y rather than block in place."""


def find(motions: tuple[MotionReach, ...], name: str) -> MotionReach | None:
    for m in motions:
        if m.name == name:
            return m
    return None


def intervals(m: MotionReach, t_s: float, ball_radius_m: float) -> list[tuple[float, float]]:
    """Robot-frame y intervals of ball-centre positions the motion blocks `t_s` after its start
    (the ball radius widens the body's reach on both edges)."""
    if t_s < 0.0:
        return []
    hi = m.reach_at(t_s) + ball_radius_m
    lo = max(m.min_lateral_m - ball_radius_m, 0.0)
    if hi <= lo:
        return []
    if m.side == "left":
        return [(lo, hi)]
    if m.side == "right":
        return [(-hi, -lo)]
    if lo <= 0.0:
        return [(-hi, hi)]
    return [(-hi, -lo), (lo, hi)]


def covers(m: MotionReach, y_m: float, t_s: float, ball_radius_m: float) -> bool:
    """The motion, started now, blocks a ball passing the keeper's y axis at y_m after t_s."""
    return any(lo <= y_m <= hi for lo, hi in intervals(m, t_s, ball_radius_m))


def _phi(z: float) -> float:
    return 0.5 * (1.0 + math.erf(z / math.sqrt(2.0)))


def coverage_probability(
    m: MotionReach, mu_m: float, sigma_m: float, t_s: float, ball_radius_m: float
) -> float:
    """P(the crossing point y ~ N(mu, sigma^2) falls into what the motion covers at t_s)."""
    if not (math.isfinite(mu_m) and math.isfinite(sigma_m)):
        return 0.0
    s = max(sigma_m, 1e-6)
    p: float = 0  # as sum() starts
    for lo, hi in intervals(m, t_s, ball_radius_m):
        p += _phi((hi - mu_m) / s) - _phi((lo - mu_m) / s)
    return p


def side_dive(y_m: float) -> DefenceAction:
    """The dive towards a robot-frame lateral offset (positive = left)."""
    return "dive_left" if y_m >= 0.0 else "dive_right"
