"""`thesis`: the thesis's heuristic decision (§5.2.1) on the raw percepts.

Each cycle the best ball percept (robot frame; the camera-model variant of §5.2.1.2, since the
percepts are already on the ground) enters a `ThesisTracker` in the thesis's frame with the
keeper at the origin (X = robot y, Y = robot x). When the ball will reach the keeper's line
before it stops (§5.2.1.5) and its line "collides with goal" (§5.2.1.4: the line, carried on to
the goal line behind the keeper, passes between the posts, within `post_margin_m` of them), the
motion is chosen by the collision point (eq. 7): the shortest-range motion of `motion_order`
that covers |X_contact| anywhere along its reach curve (its widest sample: a squat's last sample
is standing up again; thesis §4.3: squat short, plant medium, full-body dive long); a point
beyond every motion gets the dive towards it. The thesis uses no timing: it acts as soon as the
heuristics say the ball will hit.

Where our body forces a deviation: the thesis's keeper line is its goal line (Y = 0); ours
stands in front of the goal, so eq. 7's contact point is taken on the keeper's line and the
post check on the goal line behind it. The motions are ours (reach from our motion files)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.common import ACTION_OF_MOTION, find, side_dive
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY
from goalie.modeling.thesis_tracker import ThesisEstimate, ThesisTracker
from goalie.representations.behavior import DefenceDecision


@dataclass(frozen=True)
class ThesisParams:
    """config/policy_thesis.toml."""

    decel_m_s2: float
    """Rolling deceleration for the stop distance (FACTS §3)."""
    use_measured_decel: bool
    """Use eq. 5's measured deceleration instead."""
    stride_frames: int
    """Points this many percepts apart make the 'old' and 'new' of eqs. 4-7 (the thesis: 1)."""
    motion_order: tuple[str, ...]
    """Motions from short to long range; 'dive' means the dive towards the ball's side."""
    ball_radius_m: float
    post_margin_m: float
    """A goal-line crossing this far outside a post still "collides with goal", metres."""


class ThesisPolicy:
    name = "thesis"

    def __init__(self, params: ThesisParams, field: FieldGeometry) -> None:
        self.params = params
        self.field = field
        self.tracker = ThesisTracker(
            params.decel_m_s2, params.use_measured_decel, params.stride_frames
        )
        self.rejected = 0

    def reset(self) -> None:
        self.tracker.reset()
        self.rejected = 0

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        best = None
        for b in inputs.percepts.balls:
            if not (math.isfinite(b.position.x) and math.isfinite(b.position.y)):
                self.rejected += 1
                continue
            if best is None or b.confidence > best.confidence:
                best = b
        if best is not None:
            est = self.tracker.add(inputs.percepts.time_s, best.position.y, best.position.x)
        else:
            est = self.tracker.estimate()
        if not (est.valid and est.reaches and math.isfinite(est.collision_x_m)):
            return DefenceDecision("none", reason="thesis: ball does not reach the goal")
        xc = est.collision_x_m
        if not self.collides_with_goal(est, inputs):
            return DefenceDecision("none", reason=f"thesis: passes the posts (X {xc:+.2f} m)")
        chosen = None
        for name in p.motion_order:
            motion = side_dive(xc) if name == "dive" else name
            m = find(inputs.motions, motion)
            if m is None:
                continue
            chosen = m.name
            lo = m.min_lateral_m - p.ball_radius_m
            if lo <= abs(xc) <= max(m.lateral_reach_m) + p.ball_radius_m:
                break
        if chosen is None:
            return DefenceDecision("none", reason="thesis: no motion")
        return DefenceDecision(
            ACTION_OF_MOTION.get(chosen, "none"),
            target_y_m=xc,
            reason=f"thesis: collision at {xc:+.2f} m -> {chosen}",
        )

    def collides_with_goal(self, est: ThesisEstimate, inputs: DefenceInputs) -> bool:
        """§5.2.1.4: the ball's line (newest point through the contact point on the keeper's
        line) carried on to the goal line passes between the posts (plus `post_margin_m`)."""
        me = inputs.pose.pose
        f = self.field
        half = f.dims.goal_inner_width_m / 2.0 + self.params.post_margin_m
        posts = [me.to_robot(FieldXY(f.own_goal_line_x, s * half)) for s in (1.0, -1.0)]
        gx = 0.5 * (posts[0].x + posts[1].x)  # the goal line in the thesis's Y (robot x)
        xc, xn, yn = est.collision_x_m, est.x_m, est.y_m
        if not (math.isfinite(xn) and math.isfinite(yn)) or abs(yn) < 1e-9:
            xg = xc
        else:
            xg = xc + (xc - xn) * (-gx) / yn  # along the line past Y = 0 to Y = gx
        lo, hi = sorted((posts[0].y, posts[1].y))
        return math.isfinite(xg) and lo <= xg <= hi
