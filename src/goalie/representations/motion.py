"""What the motion layer commands and reports."""

from __future__ import annotations

from bisect import bisect_left
from dataclasses import dataclass

from goalie.fast_init import fast_init
from goalie.geometry.frames import Pose2D


@fast_init
@dataclass(frozen=True)
class BodyCommand:
    """Where the body should be now, for the robot port (simulator or joint controller).

    The robot frame (feet) moves by `base_delta` since the previous command; the torso sits at
    `torso_offset_m` in the robot frame with roll/pitch; joints get position targets."""

    base_delta: Pose2D
    """Motion of the robot frame since the last command, in the previous robot frame (m, rad)."""
    torso_offset_m: tuple[float, float, float]
    """Torso origin in the robot frame, metres."""
    torso_roll_rad: float
    """Positive leans right (rotation about the robot x axis)."""
    torso_pitch_rad: float
    """Positive leans forward."""
    joints: tuple[tuple[str, float], ...]
    """Joint position targets by name, radians."""
    motion: str = ""
    """The motion that produced it ('stand', 'walk', 'dive_left', ...): a body that plays its
    motions in joint space (the simulator's dynamic NAO) starts them by this name."""


@fast_init
@dataclass(frozen=True)
class MotionStatus:
    """The motion layer's state, reported to behaviour each cycle."""

    active: str
    """Name of the running motion."""
    phase_s: float
    """Seconds since it started."""
    done: bool
    """The motion finished (walk and stand are always done)."""
    fallen: bool
    """The body is on the ground."""


@dataclass(frozen=True)
class MotionReach:
    """What a defence motion can cover, published by its motion definition for the decision.

    `times_s[i]` after the motion starts, the body blocks the ball out to `lateral_reach_m[i]`
    from the robot's origin along its y axis on the motion's side (positive numbers; for a
    symmetric motion such as a squat both sides). `min_lateral_m` is the inner edge it covers
    (a dive leaves a gap near the feet). Ball radius not included."""

    name: str
    """Motion name, e.g. 'dive_left', 'plant', 'squat', 'stand'."""
    side: str
    """'left', 'right' or 'both'."""
    times_s: tuple[float, ...]
    lateral_reach_m: tuple[float, ...]
    min_lateral_m: float
    duration_s: float
    """Until the motion ends (including getting up where it falls)."""
    ground_time_s: float
    """Seconds the keeper lies on the ground (the cost of a dive, thesis §5.2)."""
    falls: bool
    """The keeper ends on the ground."""

    def reach_at(self, t_s: float) -> float:
        """Lateral reach t_s after the start, metres (linear between samples)."""
        ts, rs = self.times_s, self.lateral_reach_m
        if not t_s <= ts[-1]:  # after the last sample (or NaN)
            return rs[-1]
        if t_s <= ts[0]:
            return rs[0]
        i = bisect_left(ts, t_s)  # the first sample at or after t_s (times ascend)
        f = (t_s - ts[i - 1]) / (ts[i] - ts[i - 1])
        return rs[i - 1] + f * (rs[i] - rs[i - 1])
