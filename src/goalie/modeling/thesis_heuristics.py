"""The thesis's heuristics for the keeper's decision, §5.2.1, as pure functions.

The thesis's frame (Figures 17-20): the robot stands at (0, 0) on its goal line; Y is the ball's
distance from the goal (forward, towards the field), X is the horizontal (lateral) offset; the
goal line is Y = 0. Ours (DESIGN.md): field x points to the opponent goal, y to the left, the own
goal line is x = -4.5; the robot frame has x forward, y left. So for a keeper facing the field,
thesis (X, Y) = (field y, field x - goal_line_x) = (robot y, robot x) with the robot on the line.
`thesis_from_field` / `field_from_thesis` convert; the functions below work in the thesis's
(X, Y) and say so.

Equations (numbers as in the thesis):
  (1) Y = H tan(theta_v)                      ball distance from the head angles
  (2) X = R tan(theta_h),  R = H / cos(theta_v)
  (3) X = H tan(theta_h) / cos(theta_v)
  (4) V_y = Y_old - Y_new                     speed from two frames
  (5) a_y = V_old - V_new                     acceleration from three frames
  (6) Y - Y_new = m (X - X_new),  m = (Y_old - Y_new) / (X_old - X_new)
  (7) X_contact = -Y_new / m + X_new
  §5.2.1.5: the ball hits the goal if its distance from the goal is less than the distance it
  travels before stopping (stop distance v^2 / 2|a|, FACTS §3), and the time it hits follows from
  the same constant-deceleration model.

Erratum: the thesis prints the right-hand form of (7) as (X_new - X_old) Y_new / (Y_new - Y_old)
+ X_new; that has the sign of the correction term flipped (try P_old = (0, 2), P_new = (1, 1): the
line meets Y = 0 at X = 2, the printed form gives 0). We implement the left-hand form
-Y_new / m + X_new, which is the thesis's own derivation from (6).

theta_v in (1)-(3) is the vertical motor's angle measured from the vertical (looking straight
down = 0), theta_h the horizontal motor's angle from straight ahead; H is the camera's height
above the ball centre. `head_to_thesis_angles` maps NAO head joints (pitch 0 = horizontal,
positive down) to them."""

from __future__ import annotations

import math

import numpy as np

from goalie.geometry.camera import CameraModel
from goalie.geometry.frames import FieldXY, RobotXY
from goalie.modeling.prediction import stop_distance, time_to_travel
from goalie.perception.head_angle import head_angle_ball

# --- frames ----------------------------------------------------------------------------------


def thesis_from_field(p: FieldXY, goal_line_x: float) -> tuple[float, float]:
    """Field point -> thesis (X, Y): X lateral (= field y), Y distance from the goal line."""
    return p.y, p.x - goal_line_x


def field_from_thesis(x_lat: float, y_dist: float, goal_line_x: float) -> FieldXY:
    """Thesis (X, Y) -> field point."""
    return FieldXY(goal_line_x + y_dist, x_lat)


def thesis_from_robot(p: RobotXY) -> tuple[float, float]:
    """Robot-frame point -> thesis (X, Y) with the robot at the thesis's origin."""
    return p.y, p.x


# --- §5.2.1.2: coordinates of the ball -----------------------------------------------------------


def head_to_thesis_angles(
    head_yaw_rad: float, head_pitch_rad: float, camera_tilt_rad: float = 0.0
) -> tuple[float, float]:
    """NAO head joints (pitch positive down, 0 = horizontal) and the camera's tilt below the head
    axis -> the thesis's (theta_h, theta_v), theta_v measured from the vertical."""
    return head_yaw_rad, math.pi / 2.0 - (head_pitch_rad + camera_tilt_rad)


def ball_from_head_angles(
    height_m: float, theta_h_rad: float, theta_v_rad: float
) -> tuple[float, float]:
    """Eqs. (1)-(3): the ball's thesis (X, Y) from the motor angles when the camera looks at the
    ball (`perception.head_angle`, the one implementation). NaN beyond the horizon."""
    forward, left = head_angle_ball(height_m, theta_v_rad, theta_h_rad)
    return left, forward


def ball_from_camera(
    camera: CameraModel, pixel: tuple[float, float], ball_radius_m: float
) -> RobotXY | None:
    """The ball centre on the ground from its image centre through the camera model (our
    replacement for eqs. 1-3, valid anywhere in the image): the pixel's ray meets the plane at
    the ball-centre height. None if the ray does not meet it."""
    xy, ok = camera.pixel_to_ground(np.array([pixel], dtype=np.float64), ball_radius_m)
    if not bool(ok[0]):
        return None
    return RobotXY(float(xy[0, 0]), float(xy[0, 1]))


# --- §5.2.1.3: speed and acceleration --------------------------------------------------------


def speed_from_frames(y_old: float, y_new: float, dt_s: float = 1.0) -> float:
    """Eq. (4): V_y = Y_old - Y_new, positive while the ball approaches the goal. The thesis
    gives it per frame (dt_s = 1); with the frame interval it is in m/s."""
    return (y_old - y_new) / dt_s


def acceleration_from_frames(v_old: float, v_new: float, dt_s: float = 1.0) -> float:
    """Eq. (5): a_y = V_old - V_new (a slowing ball gives a positive number), per frame or,
    with the frame interval, m/s^2."""
    return (v_old - v_new) / dt_s


# --- §5.2.1.4: collision point -----------------------------------------------------------------


def line_slope(x_old: float, y_old: float, x_new: float, y_new: float) -> float:
    """Eq. (6): m = (Y_old - Y_new) / (X_old - X_new); inf for a ball moving straight along Y."""
    dx = x_old - x_new
    if dx == 0.0:
        return math.inf if y_old != y_new else math.nan
    return (y_old - y_new) / dx


def collision_point(x_old: float, y_old: float, x_new: float, y_new: float) -> float:
    """Eq. (7): X where the line through P_old and P_new meets the goal line Y = 0,
    X_contact = -Y_new / m + X_new (see the erratum in the module docstring). NaN when the ball
    moves parallel to the goal line or stands still."""
    m = line_slope(x_old, y_old, x_new, y_new)
    if math.isnan(m) or m == 0.0:
        return math.nan
    if math.isinf(m):
        return x_new
    return -y_new / m + x_new


def approaching(y_old: float, y_new: float) -> bool:
    """The ball moves towards the goal line (eq. 4 positive)."""
    return speed_from_frames(y_old, y_new) > 0.0


# --- §5.2.1.5: does it reach the goal, and when -----------------------------------------------


def reaches_goal(distance_m: float, speed_m_s: float, decel_m_s2: float) -> bool:
    """§5.2.1.5: the ball hits the goal if its distance from it is less than the distance it
    rolls before stopping (v^2 / 2|a|, FACTS §3)."""
    if speed_m_s <= 0.0:
        return False
    if decel_m_s2 <= 0.0:
        return True
    return distance_m < stop_distance(speed_m_s, decel_m_s2)


def time_to_goal(distance_m: float, speed_m_s: float, decel_m_s2: float) -> float:
    """Seconds until the ball has rolled `distance_m` (constant deceleration); inf if it stops
    first."""
    return time_to_travel(distance_m, speed_m_s, max(decel_m_s2, 0.0))


def distance_to_collision(x_new: float, y_new: float, x_contact: float) -> float:
    """Distance along the track from the newest point to the collision point, metres."""
    return math.hypot(x_new - x_contact, y_new)
