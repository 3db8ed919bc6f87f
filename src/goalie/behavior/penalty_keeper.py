"""The penalty keeper (shoot-out, and the other team's penalty kick in a game): its legal start
pose and its decision, kept in one file with its parameters in `config/penalty_keeper.toml` so
it can be tuned on its own.

Rules: the keeper stands with its feet on the goal line and must not move them before the
striker touches the ball (the HSL referee penalises a keeper that leaves its line before the
ball has moved 5 cm; SPL likewise). So: stand still on the line, head tracking the ball, until
the ball has left its spot; then decide once.

Decision (FACTS §5, the penalty keepers checked against the teams' code):
- B-Human `PenaltyKeeper.cpp`: jumps when the ball was seen within 500 ms, rolls towards the
  goal (vx < 0) and reaches the keeper's line within 0.01–10.5 s; left or right by where it
  crosses; it does not get up during the shoot-out;
- HULKs `penalty_shot_direction_estimation.rs`: triggers at vx <= -0.5 m/s; jumps to the side
  once the ball has moved sideways about 0.04 m from its spot, else a centre jump.
Here: triggered as HULKs (speed towards the goal) within B-Human's time window and seen-within;
the side by the crossing point on the keeper's line (B-Human), falling back to HULKs' sideways
displacement when the velocity gives no crossing; inside `centre_half_width_m` a centre squat."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

from goalie.geometry.frames import FieldXY

PenaltyAction = Literal["none", "dive_left", "dive_right", "squat"]


@dataclass(frozen=True)
class PenaltyKeeperParams:
    """Config `penalty_keeper.toml`. Metres, seconds, m/s."""

    line_offset_m: float
    """The start pose's distance in front of the goal line's centre (0: feet on the line)."""
    touch_move_m: float
    """The ball moved this far from its spot: the striker touched it (HSL referee: 5 cm)."""
    touch_speed_m_s: float
    """... or rolls at least this fast."""
    trigger_vx_m_s: float
    """React once the ball rolls towards the goal at least this fast (HULKs: 0.5)."""
    seen_within_s: float
    """The ball model must be this fresh (B-Human: 500 ms)."""
    min_time_to_line_s: float
    """React when the ball reaches the keeper's line within [min, max] s (B-Human 0.01-10.5)."""
    max_time_to_line_s: float
    centre_half_width_m: float
    """A ball crossing within this of the keeper: centre squat instead of a dive."""
    side_shift_m: float
    """HULKs: a ball this far sideways from its spot goes to that side."""
    wide_margin_m: float
    """A crossing farther than this beyond a post misses the goal: no motion."""


def ball_touched(
    params: PenaltyKeeperParams, ball: FieldXY, speed_m_s: float, spot: FieldXY
) -> bool:
    """The striker has touched the ball: it left its spot or rolls."""
    return ball.dist(spot) > params.touch_move_m or speed_m_s >= params.touch_speed_m_s


def penalty_decision(
    params: PenaltyKeeperParams,
    ball: FieldXY,
    velocity: tuple[float, float],
    age_s: float,
    spot: FieldXY,
    keeper: FieldXY,
    goal_half_width_m: float,
) -> PenaltyAction:
    """What the penalty keeper does this cycle (field frame, own goal at -x): 'none' until the
    ball comes, then a dive to the side of its crossing or a centre squat."""
    vx, vy = velocity
    if not (math.isfinite(vx) and math.isfinite(vy) and math.isfinite(ball.x)):
        return "none"
    if age_s > params.seen_within_s or vx > -params.trigger_vx_m_s:
        return "none"
    dx = ball.x - keeper.x
    if dx <= 0.0:
        return "none"  # past the keeper's line already
    t = dx / -vx
    if not params.min_time_to_line_s <= t <= params.max_time_to_line_s:
        return "none"
    y_cross = ball.y + vy * t
    if abs(y_cross) > goal_half_width_m + params.wide_margin_m:
        return "none"
    off = y_cross - keeper.y
    if abs(off) <= params.centre_half_width_m:
        shift = ball.y - spot.y
        if abs(vy) < 1e-6 and abs(shift) >= params.side_shift_m:
            # No sideways velocity yet, but the ball went sideways from its spot (HULKs).
            return "dive_left" if shift > 0 else "dive_right"
        return "squat"
    return "dive_left" if off > 0 else "dive_right"
