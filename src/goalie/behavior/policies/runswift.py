"""`runswift`: the rUNSWift goalie rules (Goalie.py), written from FACTS §5, not from their code.

Centre dive (our `plant`) when the keeper is within `dive_max_line_distance_m` of its goal line,
its heading within ±`dive_max_heading_rad`, and the ball within `dive_box_m` in x and |y|
(robot frame), one dive allowed until the ball is cleared (farther than `return_distance_m`);
otherwise approach (and kick) a ball closer than `approach_distance_m`, going back to the goal
only once it is farther than `return_distance_m` (FACTS §5 details: 1.5 m in, 2 m out);
otherwise track the ball's y, clamped to `track_inside_posts_m` inside the posts, standing
`track_off_line_m` in front of the goal line (a walk target in x and y).

Where our body forces a deviation: our keeper has no separate approach-and-kick skill for a
policy to call; the approach is a walk to the ball (`walk_intercept` with the ball's
robot-frame x and y as its target), and the kick is our keeper's own clearing (`ClearBall`)
once the ball is slow at its feet. rUNSWift's `goalieCentre` takes 3 x 300 ms and holds 1.2 s
(FACTS §5 details); our `plant` has our motion file's timing (the `@own-body` profile uses
theirs). The tracking and approach are walks only while our keeper is `Defending` (its own
positioning runs in the other states)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.behavior.defence_policy import DefenceInputs
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY
from goalie.representations.behavior import DefenceDecision


@dataclass(frozen=True)
class RunswiftParams:
    """config/policy_runswift.toml."""

    dive_max_line_distance_m: float
    dive_max_heading_rad: float
    dive_box_m: float
    approach_distance_m: float
    return_distance_m: float
    """Approaching, the keeper goes back to its goal once the ball is this far, metres."""
    approach_stop_m: float
    """The approach walks to this far behind the ball (the kick's foot distance), metres."""
    track_inside_posts_m: float
    track_off_line_m: float


class RunswiftPolicy:
    name = "runswift"

    def __init__(self, params: RunswiftParams, field: FieldGeometry) -> None:
        self.params = params
        self.field = field
        self.reset()

    def reset(self) -> None:
        self.approaching = False
        self.dived = False
        self.cleared_s = -math.inf

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        b = inputs.ball
        if inputs.motion.active == "plant" or inputs.last_save_s > self.cleared_s:
            self.dived = True
        if not b.valid:
            return DefenceDecision("none", reason="runswift: no ball")
        me = inputs.pose.pose
        gx = self.field.own_goal_line_x
        x, y = b.position.x, b.position.y
        dist = b.position.distance
        if dist > p.return_distance_m:
            self.dived = False  # the ball is cleared: the next dive is allowed
            self.cleared_s = inputs.time_s
        if (
            not self.dived
            and me.x - gx <= p.dive_max_line_distance_m
            and abs(me.theta) <= p.dive_max_heading_rad
            and abs(x) <= p.dive_box_m
            and abs(y) <= p.dive_box_m
        ):
            return DefenceDecision("plant", reason="runswift: centre dive")
        if dist < p.approach_distance_m:
            self.approaching = True
        elif dist > p.return_distance_m:
            self.approaching = False
        if self.approaching:
            k = max(dist - p.approach_stop_m, 0.0) / dist if dist > 1e-9 else 0.0
            return DefenceDecision(
                "walk_intercept", target_y_m=y, target_x_m=x * k, reason="runswift: approach"
            )
        lim = self.field.dims.goal_inner_width_m / 2.0 - p.track_inside_posts_m
        ty = min(max(b.field_position.y, -lim), lim)
        target = me.to_robot(FieldXY(gx + p.track_off_line_m, ty))
        if not (math.isfinite(target.x) and math.isfinite(target.y)):
            return DefenceDecision("none", reason="runswift: no track target")
        return DefenceDecision(
            "walk_intercept", target_y_m=target.y, target_x_m=target.x, reason="runswift: track"
        )
