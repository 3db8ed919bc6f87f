"""Percepts: what perception found in one frame, in the robot frame (metres, radians)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

from goalie.fast_init import fast_init
from goalie.geometry.frames import RobotXY

Cov2 = tuple[tuple[float, float], tuple[float, float]]
LandmarkKind = Literal["L", "T", "X", "post", "penalty_mark"]
Side = Literal["left", "right", "unknown"]


def diag_cov(sx: float, sy: float) -> Cov2:
    """A diagonal 2x2 covariance from standard deviations (metres)."""
    return ((sx * sx, 0.0), (0.0, sy * sy))


@fast_init
@dataclass(frozen=True)
class BallPercept:
    """A ball seen in one image."""

    position: RobotXY
    """Ball centre on the ground, robot frame, metres."""
    covariance: Cov2
    """Of `position`, m^2."""
    confidence: float
    """0..1."""
    pixel: tuple[float, float] | None = None
    """Centre in the image (col, row), pixels; None for oracle percepts."""
    radius_px: float | None = None
    """Radius in the image, pixels."""


@fast_init
@dataclass(frozen=True)
class LandmarkPercept:
    """A field feature: a line intersection (L/T/X), a goal post base or a penalty mark."""

    kind: LandmarkKind
    position: RobotXY
    """Robot frame, metres."""
    covariance: Cov2
    """Of `position`, m^2."""
    orientation: float | None = None
    """Robot frame, radians, where the kind defines one (see geometry.field.Intersection)."""
    side: Side = "unknown"
    """For posts: which post of a goal, seen from the field."""
    pixel: tuple[float, float] | None = None


@dataclass(frozen=True)
class FieldBoundary:
    """The upper edge of the field in the image: per-column row (pixels) and its polygon."""

    rows: tuple[float, ...]
    polygon: tuple[tuple[float, float], ...]


@fast_init
@dataclass(frozen=True)
class Percepts:
    """Everything perception provides for one cycle."""

    time_s: float
    """Exposure time of the frame the percepts come from, seconds."""
    balls: tuple[BallPercept, ...] = ()
    landmarks: tuple[LandmarkPercept, ...] = ()
    boundary: FieldBoundary | None = None
    rejected: dict[str, int] = field(default_factory=dict)
    """Reasons why input was dropped this cycle, with counts (bad image, NaN pose, ...)."""
