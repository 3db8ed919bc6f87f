"""`naodevils`: the Nao Devils keeper rules (KeeperProvider.cpp, keeperProvider.cfg), written
from FACTS §5, not from their code.

Act when the keeper is in its goal area, the ball was seen within `seen_within_s`, the ball's
line passes the keeper closer than `max_closest_approach_m`, the predicted goal-line crossing is
within the posts plus `post_margin_m`, and the ball is faster than `min_speed_m_s`; |y| of the
crossing of the keeper's axis up to `block_radius_m` (`block_radius_shootout_m` in a penalty
shoot-out) -> block (our `plant`, medium range, FACTS §4), beyond -> dive to that side (a dive
also needs the keeper's heading within `dive_max_heading_rad` of straight ahead); at least
`min_block_interval_s` between two block *motions*: the lockout starts when a block or dive
motion actually starts (`DefenceInputs.last_save_s`, the keeper's start of a defence motion, or
a running one in `DefenceInputs.motion`), not when the rule merely proposes one,
so the proposal that starts the motion is not locked out by itself.

Checked against FACTS §5 and its "Details checked later" (those stand where they differ): the
interval is the config's 7 s since the last dive (the summary says 8 s); only player 1 dives
(the simulated keeper is always player 1, so the check is always true here).

Where our body forces a deviation: the Nao Devils' block covers 300 mm and their dive 700 mm
(FACTS §4); our `plant` and dives reach what our body reaches (motion files), and the
300 mm / 180 mm thresholds are kept as published, so a ball 0.6-0.7 m out gets a dive that
our body cannot stretch to."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.common import side_dive
from goalie.geometry.field import FieldGeometry
from goalie.representations.behavior import DefenceDecision


@dataclass(frozen=True)
class NaoDevilsParams:
    """config/policy_naodevils.toml."""

    seen_within_s: float
    max_closest_approach_m: float
    post_margin_m: float
    min_speed_m_s: float
    block_radius_m: float
    block_radius_shootout_m: float
    min_block_interval_s: float
    """Seconds from the start of one block/dive motion until the next may start."""
    goal_area_margin_m: float
    dive_max_heading_rad: float
    """A dive needs the keeper's field heading within this of straight ahead."""


BLOCK_MOTIONS = frozenset({"plant", "dive_left", "dive_right"})


class NaoDevilsPolicy:
    name = "naodevils"

    def __init__(self, params: NaoDevilsParams, field: FieldGeometry) -> None:
        self.params = params
        self.field = field
        self.reset()

    def reset(self) -> None:
        self.last_block_s = -math.inf

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        # the keeper started a block motion (not merely a proposal of this rule)
        self.last_block_s = max(self.last_block_s, inputs.last_save_s)
        m = inputs.motion
        if m.active in BLOCK_MOTIONS:
            self.last_block_s = max(self.last_block_s, inputs.time_s - m.phase_s)
        b = inputs.ball
        if not (
            b.valid
            and self.field.in_own_goal_area(inputs.pose.pose.position, p.goal_area_margin_m)
            and inputs.time_s - b.time_last_seen_s <= p.seen_within_s
        ):
            return DefenceDecision("none", reason="naodevils: not keeping")
        x, y = b.position.x, b.position.y
        vx, vy = b.velocity
        speed = math.hypot(vx, vy)
        if speed <= p.min_speed_m_s or x * vx + y * vy >= 0.0:
            return DefenceDecision("none", reason="naodevils: ball not coming")
        closest = abs(x * vy - y * vx) / speed
        fx, fy = b.field_position.x, b.field_position.y
        fvx, fvy = b.field_velocity
        gx = self.field.own_goal_line_x
        if fvx >= 0.0:
            return DefenceDecision("none", reason="naodevils: ball not towards goal")
        yc = fy + fvy / fvx * (gx - fx)
        if closest >= p.max_closest_approach_m or abs(yc) > (
            self.field.dims.goal_inner_width_m / 2.0 + p.post_margin_m
        ):
            return DefenceDecision("none", reason="naodevils: no goal threat")
        if inputs.time_s - self.last_block_s < p.min_block_interval_s:
            return DefenceDecision("none", reason="naodevils: block interval")
        y_int = y - x * vy / vx if vx < 0.0 else y
        r = p.block_radius_shootout_m if inputs.penalty_shootout else p.block_radius_m
        if abs(y_int) <= r:
            return DefenceDecision("plant", target_y_m=y_int, reason="naodevils: block")
        if abs(inputs.pose.pose.theta) > p.dive_max_heading_rad:
            return DefenceDecision("none", reason="naodevils: heading too far off to dive")
        side = side_dive(y_int)
        return DefenceDecision(side, target_y_m=y_int, reason="naodevils: dive")
