"""Head control (pure functions): where the head should look this cycle. Targets are clamped to
the NAO's joint limits (FACTS §2: yaw ±119.5°, pitch −38.5°…+29.5°); the motion engine slews
towards them at the head's speed limits, and the scan patterns move slower than those limits
so images are not blurred (peak scan speed = 4 * amplitude / period)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.geometry.kinematics import NaoDimensions
from goalie.representations.behavior import HeadRequest


def clamp(robot: NaoDimensions, yaw: float, pitch: float) -> HeadRequest:
    """A head request within the joint limits."""
    y, p = robot.clamp_head(yaw, pitch)
    return HeadRequest(y, p)


def look_at_ground(
    robot: NaoDimensions, x: float, y: float, camera_height_m: float, min_dist_m: float = 0.15
) -> HeadRequest:
    """Centre the robot-relative ground point (x, y) (metres) in the upper camera."""
    d = max(math.hypot(x, y), min_dist_m)
    # The upper camera is tilted 1.2 deg down on its mount; positive pitch looks down.
    pitch = math.atan2(camera_height_m, d) - robot.upper_camera.tilt_rad
    return clamp(robot, math.atan2(y, x), pitch)


def look_at_field(
    robot: NaoDimensions, pose: Pose2D, point: FieldXY, camera_height_m: float
) -> HeadRequest:
    """Look at a field point from the estimated pose."""
    r = pose.to_robot(point)
    return look_at_ground(robot, r.x, r.y, camera_height_m)


def triangle(t_s: float, period_s: float) -> float:
    """A triangle wave in [-1, 1] with the given period (0 at t = 0, rising)."""
    ph = (t_s / period_s) % 1.0
    if ph < 0.25:
        return 4.0 * ph
    if ph < 0.75:
        return 2.0 - 4.0 * ph
    return 4.0 * ph - 4.0


def scan(
    robot: NaoDimensions,
    t_s: float,
    amplitude_rad: float,
    period_s: float,
    pitch_rad: float,
    centre_yaw_rad: float = 0.0,
) -> HeadRequest:
    """Sweep the yaw around `centre_yaw_rad` (triangle wave) at a fixed pitch."""
    return clamp(robot, centre_yaw_rad + amplitude_rad * triangle(t_s, period_s), pitch_rad)


@dataclass(frozen=True)
class BallSearch:
    """A ball search under way: when it began, the head's yaw then and its fixations."""

    since_s: float
    start_yaw_rad: float
    fixations_rad: tuple[float, ...]


def ball_search_fixations(
    first_yaw_rad: float, side: float, side_yaw_rad: float
) -> tuple[float, ...]:
    """The yaw fixations of a ball search: first where the ball was last seen (or straight
    ahead), then the side `side` (+1 left, -1 right) and the other side, then ahead; the last
    three repeat (`fixation_yaw`)."""
    s = 1.0 if side >= 0.0 else -1.0
    return (first_yaw_rad, s * side_yaw_rad, -s * side_yaw_rad, 0.0)


def fixation_yaw(
    t_s: float,
    start_yaw_rad: float,
    fixations_rad: tuple[float, ...],
    dwell_s: float,
    slew_rad_s: float,
    repeat_from: int = 1,
) -> float:
    """The yaw target `t_s` after a search began at `start_yaw_rad`: each fixation is held for
    the time the head needs to get there at `slew_rad_s` plus `dwell_s` (a still camera
    sees a sharp image, a sweeping one a blurred one), then the next; after the last,
    the fixations from `repeat_from` on again, in a loop."""
    if not fixations_rad or dwell_s <= 0.0 or slew_rad_s <= 0.0:
        raise ValueError("a fixation scan needs fixations, dwell_s > 0 and slew_rad_s > 0")

    def held_s(frm: float, to: float) -> float:
        return abs(to - frm) / slew_rad_s + dwell_s

    prev, t = start_yaw_rad, t_s
    for f in fixations_rad:
        t -= held_s(prev, f)
        if t < 0.0:
            return f
        prev = f
    loop = fixations_rad[min(repeat_from, len(fixations_rad) - 1) :]
    # the loop enters its first fixation from its last one
    spans = [held_s(loop[k - 1], loop[k]) for k in range(len(loop))]
    t %= sum(spans)
    for f, span in zip(loop, spans, strict=True):
        t -= span
        if t < 0.0:
            return f
    return loop[-1]  # rounding at the loop's very end


def scan_speed(amplitude_rad: float, period_s: float) -> float:
    """Peak yaw speed of `scan`, rad/s."""
    return 4.0 * amplitude_rad / period_s
