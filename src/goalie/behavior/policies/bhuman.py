"""`bhuman`: B-Human's keeper catch rules, written from the rules and parameters in FACTS §5
(HandleGoalkeeperCatchBall / InterceptBall, behaviorParameters.cfg), not from their code.

Act when the time until the ball crosses the keeper's y axis (friction model) is in
[min_time_s, max_time_s], the ball was seen within `seen_within_s`, it rolls towards the own
goal, it is closer than `max_ball_distance_m`, and the keeper is inside its penalty area; after
`prepare_s` of that ("prepare"), choose by the lateral offset |y| of the crossing: stand, walk
sideways (walk radius scaled with the time to cross), genuflect (if enabled), jump; if the
crossing is sooner than `min_jump_time_s`, walk instead of jumping. FACTS lists the genuflect
check after the walk check, so with a walk radius of at least 250 mm a genuflect never wins
unless `genuflect_before_walk` is set.

FACTS §5 "Details checked later" (these stand): it prepares when the time to the keeper's y
axis is in [min_time_s, max_time_s] and stays prepared while it is in [stay_min_time_s,
stay_max_time_s]; stand within `stand_radius_m` with `stand_hysteresis_m` (once standing, up
to the sum); jumps are offered only inside the penalty area and not near a post (the keeper
farther than `near_post_m` from both posts: FACTS gives no number, ours); walking sideways also
needs |y| <= `walk_max_offset_m`, the ball's predicted stop point x < `walk_max_stop_x_m`
(robot frame), the ball within `walk_max_distance_m` and the keeper upright. Penalty keeper
(shoot-out): jumps to the crossing's side when the time to the line is in
[shootout_min_time_s, shootout_max_time_s], the ball was seen within `shootout_seen_within_s`
and rolls towards the goal.

Where our body forces a deviation: B-Human's keeperJump holds the ball 500 ms after the start
and reaches 600 mm, its genuflect ~353 ms / 200 mm (FACTS §4); ours are our motion files'
dives and squat (the `@own-body` profile plays them at B-Human's timing). Getting up after 2 s
is our keeper's own get-up (its hold time), not the policy's."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.common import side_dive
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY
from goalie.modeling.prediction import line_crossing
from goalie.representations.behavior import DefenceDecision


@dataclass(frozen=True)
class BHumanParams:
    """config/policy_bhuman.toml (B-Human's names in the comments there)."""

    min_time_s: float
    max_time_s: float
    seen_within_s: float
    max_ball_distance_m: float
    stand_radius_m: float
    walk_radius_m: tuple[float, float]
    walk_radius_time_s: tuple[float, float]
    genuflect_enabled: bool
    genuflect_before_walk: bool
    genuflect_radius_m: float
    jump_radius_m: float
    ball_radius_m: float
    min_jump_time_s: float
    prepare_s: float
    decel_m_s2: float
    stay_min_time_s: float
    stay_max_time_s: float
    stand_hysteresis_m: float
    near_post_m: float
    walk_max_offset_m: float
    walk_max_stop_x_m: float
    walk_max_distance_m: float
    shootout_min_time_s: float
    shootout_max_time_s: float
    shootout_seen_within_s: float


class BHumanPolicy:
    name = "bhuman"

    def __init__(self, params: BHumanParams, field: FieldGeometry) -> None:
        self.params = params
        self.field_posts = [FieldXY(field.own_goal_line_x, s * field.goal_post_y) for s in (1, -1)]
        self.reset()

    def reset(self) -> None:
        self.prepare_since = math.nan
        self.standing = False

    def walk_radius(self, t_s: float) -> float:
        (r0, r1), (t0, t1) = self.params.walk_radius_m, self.params.walk_radius_time_s
        f = min(max((t_s - t0) / (t1 - t0), 0.0), 1.0)
        return r0 + f * (r1 - r0)

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        b = inputs.ball
        y, t = line_crossing(b.position.x, b.position.y, *b.velocity, 0.0, p.decel_m_s2)
        towards = b.field_velocity[0] < 0.0
        if inputs.penalty_shootout:
            return self.penalty_keeper(inputs, y, t, towards)
        prepared = not math.isnan(self.prepare_since)
        lo, hi = (
            (p.stay_min_time_s, p.stay_max_time_s) if prepared else (p.min_time_s, p.max_time_s)
        )
        ok = (
            b.valid
            and math.isfinite(t)
            and lo <= t <= hi
            and inputs.time_s - b.time_last_seen_s <= p.seen_within_s
            and towards
            and b.position.distance < p.max_ball_distance_m
            and inputs.in_own_penalty_area
        )
        if not ok:
            self.prepare_since = math.nan
            self.standing = False
            return DefenceDecision("none", reason="bhuman: not catching")
        if not prepared:
            self.prepare_since = inputs.time_s
        if inputs.time_s - self.prepare_since < p.prepare_s - 1e-9:
            return DefenceDecision("none", reason="bhuman: preparing catch")
        a = abs(y)
        walk = self.walk_radius(t)
        stand_r = p.stand_radius_m + (p.stand_hysteresis_m if self.standing else 0.0)
        self.standing = a <= stand_r
        if self.standing:
            return DefenceDecision("none", reason="bhuman: stand")
        if p.genuflect_enabled and p.genuflect_before_walk and a <= p.genuflect_radius_m:
            return DefenceDecision("squat", reason="bhuman: genuflect")
        if a <= walk and self.may_walk(inputs, y):
            return DefenceDecision("sidestep", target_y_m=y, reason=f"bhuman: walk (r {walk:.2f})")
        if p.genuflect_enabled and a <= p.genuflect_radius_m:
            return DefenceDecision("squat", reason="bhuman: genuflect")
        if a < p.jump_radius_m + p.ball_radius_m:
            if t < p.min_jump_time_s:
                if self.may_walk(inputs, y):
                    return DefenceDecision("sidestep", target_y_m=y, reason="bhuman: soon, walk")
                return DefenceDecision("none", reason="bhuman: too soon, cannot walk")
            if self.near_post(inputs):
                return DefenceDecision("none", reason="bhuman: no jump near a post")
            side = side_dive(y)
            return DefenceDecision(side, target_y_m=y, reason="bhuman: jump")
        return DefenceDecision("none", reason="bhuman: out of reach")

    def may_walk(self, inputs: DefenceInputs, y: float) -> bool:
        """The intercept gate's extra conditions (FACTS §5 details)."""
        p = self.params
        b = inputs.ball
        vx, vy = b.velocity
        v = math.hypot(vx, vy)
        stop_x = b.position.x + vx * v / (2.0 * p.decel_m_s2)
        return (
            abs(y) <= p.walk_max_offset_m
            and stop_x < p.walk_max_stop_x_m
            and b.position.distance < p.walk_max_distance_m
            and not inputs.motion.fallen
        )

    def near_post(self, inputs: DefenceInputs) -> bool:
        f = self.field_posts
        me = inputs.pose.pose.position
        return any(me.dist(q) <= self.params.near_post_m for q in f)

    def penalty_keeper(
        self, inputs: DefenceInputs, y: float, t: float, towards: bool
    ) -> DefenceDecision:
        p = self.params
        b = inputs.ball
        if (
            b.valid
            and math.isfinite(t)
            and p.shootout_min_time_s <= t <= p.shootout_max_time_s
            and inputs.time_s - b.time_last_seen_s <= p.shootout_seen_within_s
            and towards
        ):
            return DefenceDecision(side_dive(y), target_y_m=y, reason="bhuman: penalty jump")
        return DefenceDecision("none", reason="bhuman: penalty keeper waits")
