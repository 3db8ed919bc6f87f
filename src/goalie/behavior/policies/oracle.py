"""`oracle`: the upper bound for the given motions. It sees the true ball state (no delay, no
noise), rolls it forward with the friction model, and whenever the ball
would score it picks the cheapest motion that surely blocks the ball where it passes the keeper's
y axis (reach over time from `DefenceInputs.motions`, with `min_margin_m` to spare; else the
block with the most margin; walking only when no block reaches). A blocking motion starts at
the last moment that still covers the ball with `lead_s` to spare: a dive started seconds early
lies on the ground or gets up again when the ball arrives. It is told the robot's decision
latency (`DefenceInputs.decision_latency_s`) as `ours` is, and judges each motion from when it
will start.

Truth reaches it by construction through its own `TruthChannel` (`self.truth`), which the
agent fills each cycle only for this exact class (`policies.truth_channel`); `DefenceInputs`,
what every other policy gets, has no truth in it."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.behavior.defence_policy import DefenceInputs
from goalie.behavior.policies.common import ACTION_OF_MOTION, WALKING, covers, intervals
from goalie.geometry.field import FieldGeometry
from goalie.modeling.prediction import line_crossing
from goalie.representations.behavior import DefenceDecision
from goalie.representations.motion import MotionReach
from goalie.representations.sensor import GroundTruth


class TruthChannel:
    """The simulator's truth for the oracle: the agent puts each cycle's `GroundTruth` (None
    on a real robot) before the cycle runs; the oracle reads `latest`."""

    def __init__(self) -> None:
        self.latest: GroundTruth | None = None

    def put(self, truth: GroundTruth | None) -> None:
        self.latest = truth


@dataclass(frozen=True)
class OracleParams:
    """config/policy_oracle.toml."""

    decel_m_s2: float
    """The simulator's rolling deceleration (sim.toml), m/s^2."""
    ball_radius_m: float
    goal_margin_m: float
    """A crossing this far outside the posts still counts as a goal (post hits)."""
    min_margin_m: float
    """A block counts as sure when the ball passes this far inside what it covers, metres."""
    lead_s: float
    """A blocking motion waits while it would still cover when started this much later
    (the cycle and the motion's start latency), seconds."""


class OraclePolicy:
    name = "oracle"

    def __init__(self, params: OracleParams, field: FieldGeometry) -> None:
        self.params = params
        self.field = field
        self.truth = TruthChannel()

    def reset(self) -> None:
        pass

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        p = self.params
        tr = self.truth.latest
        if tr is None:
            return DefenceDecision("none", reason="oracle: no truth")
        fx, fy = tr.ball_position.x, tr.ball_position.y
        fvx, fvy = tr.ball_velocity
        yc, tc = line_crossing(fx, fy, fvx, fvy, self.field.own_goal_line_x, p.decel_m_s2)
        half = self.field.dims.goal_inner_width_m / 2.0 + p.goal_margin_m
        if not (math.isfinite(tc) and abs(yc) <= half):
            return DefenceDecision("none", reason="oracle: no goal")
        me = tr.robot_pose
        rel = me.to_robot(tr.ball_position)
        c, s = math.cos(me.theta), math.sin(me.theta)
        rvx, rvy = c * fvx + s * fvy, -s * fvx + c * fvy
        yk, tk = line_crossing(rel.x, rel.y, rvx, rvy, 0.0, p.decel_m_s2)
        if not math.isfinite(tk):
            return DefenceDecision("none", reason="oracle: ball passes behind")
        # A motion chosen now starts after the robot's decision latency: it has that much less
        # time to reach the ball (until it starts, the body stands where it is: reach at 0 s).
        tk = max(tk - inputs.decision_latency_s, 0.0)

        def margin(m: MotionReach, t: float) -> float:
            """How far inside the motion's covered interval the ball passes (m); < 0 outside."""
            return max(
                (min(yk - lo, hi - yk) for lo, hi in intervals(m, t, p.ball_radius_m)),
                default=-math.inf,
            )

        allowed = [
            m
            for m in inputs.motions
            if m.name in ACTION_OF_MOTION and (not m.falls or inputs.in_own_penalty_area)
        ]
        blocks = [m for m in allowed if m.name not in WALKING and margin(m, tk) >= 0.0]
        robust = [m for m in blocks if margin(m, tk) >= p.min_margin_m]
        walks = [m for m in allowed if m.name in WALKING and covers(m, yk, tk, p.ball_radius_m)]
        if robust:  # the cheapest block that covers with room to spare
            best = min(robust, key=lambda m: (m.name != "stand", m.ground_time_s, -margin(m, tk)))
        elif blocks:  # the block that covers most surely
            best = max(blocks, key=lambda m: margin(m, tk))
        elif walks:
            best = min(walks, key=lambda m: m.duration_s)
        else:
            return DefenceDecision("none", reason="oracle: nothing saves")
        if best.name == "stand":
            return DefenceDecision("none", reason="oracle: standing covers")
        m_now = margin(best, tk)
        if (
            best.name not in WALKING
            and tk > p.lead_s
            and margin(best, tk - p.lead_s) >= min(m_now, p.min_margin_m)
        ):
            return DefenceDecision("none", reason=f"oracle: wait ({best.name} still in time)")
        return DefenceDecision(
            ACTION_OF_MOTION[best.name],
            target_y_m=yk,
            reason=f"oracle: {best.name} saves at y {yk:+.2f} in {tk:.2f} s",
        )
