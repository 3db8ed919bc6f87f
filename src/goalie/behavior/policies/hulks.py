"""`hulks`: the HULKs keeper rules (defend.rs, motion_selector.rs, default.json, tag
robocup2025), written from FACTS §5, not from their code.

Jump rules: ball closer than `jump_max_distance_m`, in front, approaching faster than
`jump_min_approach_m_s`; crossing of the keeper's y axis y_int = y - x vy / vx (straight line);
|y_int| <= `stance_radius_m` -> wide stance (our `plant`, FACTS §4); up to `jump_radius_m` -> jump
to that side. Otherwise walk to intercept when the ball is within `intercept_max_distance_m`,
faster than `intercept_min_speed_m_s`, and the intercept point within `intercept_max_offset_m`.

Penalty shoot-out (FACTS §5 details, penalty_shot_direction_estimation.rs): once the ball rolls
towards the goal at `shootout_min_speed_m_s` or more, jump to the side it has moved to if it
has moved sideways more than `shootout_side_m` from its spot, else a centre jump (our `plant`).

Checked against FACTS §5 line by line. Where our body forces a deviation: the HULKs' jump is a
0.4 s keyframe covering 0.25-0.5 m and their wide stance covers up to 0.25 m (FACTS §4); ours
are our motion files' dives and `plant` (the `@own-body` profile plays them at their timing).
A centre jump is our `plant` too."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.common import side_dive
from goalie.representations.behavior import DefenceDecision


@dataclass(frozen=True)
class HulksParams:
    """config/policy_hulks.toml."""

    jump_max_distance_m: float
    jump_min_approach_m_s: float
    stance_radius_m: float
    jump_radius_m: float
    intercept_max_distance_m: float
    intercept_min_speed_m_s: float
    intercept_max_offset_m: float
    shootout_min_speed_m_s: float
    """Penalty keeper: triggers when the ball's field vx <= -this, m/s."""
    shootout_side_m: float
    """Penalty keeper: sideways movement from the spot that picks a side jump, metres."""


class HulksPolicy:
    name = "hulks"

    def __init__(self, params: HulksParams) -> None:
        self.params = params
        self.reset()

    def reset(self) -> None:
        self.spot_y = math.nan

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        b = inputs.ball
        if not b.valid:
            return DefenceDecision("none", reason="hulks: no ball")
        if inputs.penalty_shootout:
            return self.penalty_keeper(inputs)
        x, y = b.position.x, b.position.y
        vx, vy = b.velocity
        d = math.hypot(x, y)
        speed = math.hypot(vx, vy)
        approach = -(x * vx + y * vy) / d if d > 1e-9 else 0.0
        y_int = y - x * vy / vx if vx < 0.0 else math.nan
        if (
            d < p.jump_max_distance_m
            and x > 0.0
            and approach > p.jump_min_approach_m_s
            and math.isfinite(y_int)
        ):
            if abs(y_int) <= p.stance_radius_m:
                return DefenceDecision("plant", target_y_m=y_int, reason="hulks: wide stance")
            if abs(y_int) <= p.jump_radius_m:
                side = side_dive(y_int)
                return DefenceDecision(side, target_y_m=y_int, reason="hulks: jump")
        if (
            d < p.intercept_max_distance_m
            and speed > p.intercept_min_speed_m_s
            and math.isfinite(y_int)
            and abs(y_int) <= p.intercept_max_offset_m
        ):
            return DefenceDecision("walk_intercept", target_y_m=y_int, reason="hulks: intercept")
        return DefenceDecision("none", reason="hulks: nothing to do")

    def penalty_keeper(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        b = inputs.ball
        fvx = b.field_velocity[0]
        if fvx > -p.shootout_min_speed_m_s:  # still on its spot (or rolling slowly)
            self.spot_y = b.field_position.y
        if not fvx <= -p.shootout_min_speed_m_s:
            return DefenceDecision("none", reason="hulks: penalty keeper waits")
        moved = b.field_position.y - self.spot_y
        if abs(moved) > p.shootout_side_m:
            # field +y is the keeper's left when it faces the field
            side = side_dive(moved if abs(inputs.pose.pose.theta) < math.pi / 2 else -moved)
            return DefenceDecision(side, target_y_m=b.position.y, reason="hulks: penalty jump")
        return DefenceDecision("plant", reason="hulks: penalty centre jump")
