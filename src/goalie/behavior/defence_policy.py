"""The seam between behaviour and the defence decision (issue 5 fills it with `ours`, `thesis`,
the peer teams' rules, `stand` and `oracle`). Behaviour calls `decide` every cycle while it
defends; the policy never moves the robot itself."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from goalie.representations.behavior import DefenceDecision
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction
from goalie.representations.motion import MotionReach, MotionStatus
from goalie.representations.perception import Percepts

_STANDING = MotionStatus("stand", 0.0, True, False)


@dataclass(frozen=True)
class DefenceInputs:
    """Everything a policy may look at in one cycle."""

    time_s: float
    ball: BallModel
    shot: ShotPrediction
    pose: RobotPoseEstimate
    percepts: Percepts
    """This cycle's raw percepts (the thesis policy works on them directly)."""
    motions: tuple[MotionReach, ...]
    """The defence motions available, with their reach over time."""
    in_own_penalty_area: bool
    penalty_shootout: bool = False
    motion: MotionStatus = _STANDING
    """The motion running now and since when (a policy's own lockouts between motions)."""


class DefencePolicy(Protocol):
    name: str

    def reset(self) -> None: ...

    def decide(self, inputs: DefenceInputs) -> DefenceDecision: ...
