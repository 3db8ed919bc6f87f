"""What behaviour asks of motion, and what it reports."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

from goalie.fast_init import fast_init

MotionKind = Literal[
    "stand", "walk", "dive_left", "dive_right", "plant", "squat", "get_up", "kick", "sidestep"
]

DEFENCE_MOTIONS: tuple[MotionKind, ...] = ("dive_left", "dive_right", "plant", "squat")
"""The falling or blocking motions a defence decision may start."""


@fast_init
@dataclass(frozen=True)
class WalkRequest:
    """Walk with a velocity in the robot frame: m/s, m/s, rad/s (clipped by the walk's limits)."""

    vx: float = 0.0
    vy: float = 0.0
    vtheta: float = 0.0


@fast_init
@dataclass(frozen=True)
class HeadRequest:
    """Head targets, radians (positive pitch looks down); the motion layer limits the speed."""

    yaw: float
    pitch: float


@fast_init
@dataclass(frozen=True)
class MotionRequest:
    """The motion to run. `walk` is used when kind is 'walk'."""

    kind: MotionKind = "stand"
    walk: WalkRequest = field(default_factory=WalkRequest)
    kick_direction: float = 0.0
    """Robot frame, radians, for 'kick'."""


@fast_init
@dataclass(frozen=True)
class BehaviorOutput:
    motion: MotionRequest
    head: HeadRequest
    trace: tuple[str, ...] = ()
    """Activation trace of this cycle: option -> state -> skill, outermost first."""


DefenceAction = Literal[
    "none", "dive_left", "dive_right", "plant", "squat", "sidestep", "walk_intercept"
]


@fast_init
@dataclass(frozen=True)
class DefenceDecision:
    """What a `DefencePolicy` chose this cycle."""

    action: DefenceAction
    target_y_m: float = 0.0
    """Robot-frame lateral target (metres) for 'sidestep' / 'walk_intercept'."""
    reason: str = ""
    """Short human-readable why, for traces and reports."""
    target_x_m: float = math.nan
    """Robot-frame forward target (metres) for 'walk_intercept'; NaN keeps the keeper's own
    distance from the goal (its positioning)."""
