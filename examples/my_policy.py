"""A worked example of a team's own defence policy, measured on the benchmark's shots:

    goalie bench shots --suite standard --n 200 --policy ours,examples.my_policy:LastMomentKeeper

(run from the repository root: the current directory is importable). The class implements
`goalie.behavior.defence_policy.DefencePolicy`: a `name`, `reset()` before every shot, and
`decide(inputs)` every cycle, returning a `DefenceDecision`. Units: metres, seconds, radians;
robot frame x forward, y left.

The rule: when the predicted crossing of the keeper's y axis (`shot.keeper_crossing_y_m`) is
near enough for standing, do nothing; otherwise start the cheapest motion that covers it at the
moment the ball arrives, but only in the last `lead_s` seconds before it does."""

from __future__ import annotations

import math

from goalie.behavior.defence_policy import DefenceInputs
from goalie.config import Settings
from goalie.geometry.field import FieldGeometry
from goalie.representations.behavior import DefenceDecision

BALL_RADIUS_M = 0.05


class LastMomentKeeper:
    name = "last-moment"

    def __init__(self, lead_s: float = 0.6, min_goal_probability: float = 0.4) -> None:
        self.lead_s = lead_s
        self.min_goal_probability = min_goal_probability

    @classmethod
    def from_settings(cls, settings: Settings, field: FieldGeometry) -> LastMomentKeeper:
        """Optional: the benchmark builds the policy with this when it exists."""
        return cls()

    def reset(self) -> None:
        pass

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        shot = inputs.shot
        y, t = shot.keeper_crossing_y_m, shot.time_to_keeper_s
        if not (inputs.ball.valid and math.isfinite(y) and math.isfinite(t)):
            return DefenceDecision("none", reason="no crossing")
        if shot.goal_probability < self.min_goal_probability or t > self.lead_s:
            return DefenceDecision("none", reason=f"wait (t {t:.2f} s)")
        # the cheapest motion (by time on the ground) that covers y when the ball arrives
        best = None
        for m in inputs.motions:
            if m.name in ("sidestep", "walk") or (m.falls and not inputs.in_own_penalty_area):
                continue
            reach = m.reach_at(t) + BALL_RADIUS_M
            inner = max(m.min_lateral_m - BALL_RADIUS_M, 0.0)
            side_ok = m.side == "both" or (m.side == "left") == (y >= 0.0)
            cheaper = best is None or m.ground_time_s < best.ground_time_s
            if side_ok and inner <= abs(y) <= reach and cheaper:
                best = m
        if best is None or best.name == "stand":
            return DefenceDecision("none", reason="standing covers or nothing does")
        action = {"squat": "squat", "plant": "plant", "dive_left": "dive_left"}.get(
            best.name, "dive_right"
        )
        return DefenceDecision(action, target_y_m=y, reason=f"{best.name} at y {y:+.2f}")  # type: ignore[arg-type]
