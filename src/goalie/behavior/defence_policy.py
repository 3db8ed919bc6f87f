"""The seam between behaviour and the defence decision: the `DefencePolicy` interface.

Behaviour calls `decide` every cycle (30 Hz) while it defends; the policy never moves the robot
itself: it names an action, and the keeper runs it (a blocking motion only for a ball in play
with the keeper inside its penalty area, whatever the policy says). The built-in policies
(`goalie.behavior.policies`) and a team's own plug-in (`goalie bench shots --policy
package.module:Class`, see the README's save-rate benchmark section) implement the same interface.

Frames and units: the robot frame has x forward, y left (metres, m/s) from the keeper's feet;
the field frame has its origin at the centre spot, x towards the opponent goal (the own goal
line is at x = -4.5 m on the SPL field). Times are seconds on the simulation clock; angles
radians. A policy gets no simulator truth (only the built-in `oracle` has a separate channel to
it); NaN and inf can occur in the inputs (an unseen ball, a ball that will not arrive)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

from goalie.representations.behavior import DefenceDecision
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction
from goalie.representations.motion import MotionReach, MotionStatus
from goalie.representations.perception import Percepts

_STANDING = MotionStatus("stand", 0.0, True, False)


@dataclass(frozen=True)
class DefenceInputs:
    """Everything a policy may look at in one cycle."""

    time_s: float
    """Now, seconds."""
    ball: BallModel
    """The filtered ball: robot-frame position (m) and velocity (m/s), field-frame position
    and velocity, `time_last_seen_s`, `valid` (seen recently enough to act on)."""
    shot: ShotPrediction
    """The shot prediction: goal-line crossing (field y, m; time, s; std), the crossing of the
    keeper's y axis (`keeper_crossing_y_m`, robot frame; `time_to_keeper_s`), goal probability
    if the keeper does nothing (0..1)."""
    pose: RobotPoseEstimate
    """The keeper's own pose estimate (field frame: m, m, rad) and its covariance."""
    percepts: Percepts
    """This cycle's raw percepts (robot-frame ball candidates with covariance, landmarks)."""
    motions: tuple[MotionReach, ...]
    """The defence motions available, with their reach over time (`MotionReach.reach_at`:
    metres on the motion's side `t` seconds after its start, ball radius not included)."""
    in_own_penalty_area: bool
    """The keeper may dive (only inside its own penalty area)."""
    penalty_shootout: bool = False
    """The game is in a penalty shoot-out."""
    motion: MotionStatus = _STANDING
    """The motion running now (`active` name, `phase_s` seconds since it started, `fallen`)."""
    last_save_s: float = -math.inf
    """When the keeper last started a defence motion on a policy's decision (seconds on the
    same clock as `time_s`; -inf if never): a policy's lockouts between motions."""
    decision_latency_s: float = 0.0
    """How long after `time_s` a motion chosen now starts to move, beyond the motion's own
    start latency: the robot's delivery, computation and pick-up (0 in the simulator's own
    loop), s."""
    frame_period_s: float = 0.0
    """How long until the next decision, s (0: unknown; a policy assumes its own cycle)."""


@runtime_checkable
class DefencePolicy(Protocol):
    """A defence decision rule.

    - `name`: a short label for reports.
    - `reset()`: called before every episode (shot); forget all memory.
    - `decide(inputs)`: called every cycle while defending; returns a `DefenceDecision`:
      `action` one of "none", "dive_left", "dive_right" (fall to that side), "plant" (sit down
      with the legs spread, medium range), "squat" (short range, no fall), "sidestep" /
      "walk_intercept" (walk to `target_y_m`, robot-frame metres; `walk_intercept` may also set
      `target_x_m`), plus a free-text `reason`. Must not raise; must be fast (well under a
      millisecond: it runs 30 times a simulated second)."""

    name: str

    def reset(self) -> None: ...

    def decide(self, inputs: DefenceInputs) -> DefenceDecision: ...
