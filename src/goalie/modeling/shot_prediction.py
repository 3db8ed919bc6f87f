"""Shot prediction: will the ball cross the own goal line between the posts, where (with its
uncertainty, the ball model's covariance propagated through the crossing), when, and how likely
is a goal if the keeper does nothing; and where and when the ball passes the keeper's own y axis.

Motion model: constant rolling deceleration along the velocity until the ball stops (FACTS §3).
The keeper's body is not counted in the goal probability ("if the keeper does nothing" means
the ball's own path into the goal)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from goalie.fast_init import fast_init
from goalie.geometry.field import FieldGeometry
from goalie.modeling import kalman
from goalie.modeling.kalman import Array
from goalie.modeling.prediction import stop_distance, time_to_travel
from goalie.module import Contract
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction


@dataclass(frozen=True)
class ShotPredictionParams:
    """Parameters of the shot prediction (config/shot_prediction.toml)."""

    decel_m_s2: float
    """Rolling deceleration, m/s^2 (FACTS §3)."""
    min_speed_m_s: float
    """A slower ball is no shot."""
    min_std_m: float
    """Floor of the crossing-point standard deviation, metres."""
    max_std_m: float
    """Ceiling of the crossing-point standard deviation, metres."""


@fast_init
@dataclass(frozen=True)
class LineCrossing:
    """A ball's crossing of a line x = const (in whatever frame the state was given)."""

    y_m: float
    """Crossing point along the line; NaN if the ball does not move towards it."""
    y_std_m: float
    time_s: float
    """inf if the ball stops first or moves away."""
    time_std_s: float
    reach_probability: float
    """Probability that it reaches the line before stopping."""


_LIMIT = 1e4
"""States or covariances beyond this magnitude are bad input (no shot)."""


def _phi(z: float) -> float:
    return 0.5 * (1.0 + math.erf(z / math.sqrt(2.0)))


def _crossing_with_jacobian(
    x: float, y: float, vx: float, vy: float, line_x: float, decel: float
) -> tuple[tuple[float, float, float], tuple[tuple[float, float, float, float], ...]] | None:
    """(y at the line, time to reach it, stop distance minus track distance) for the state
    (x, y, vx, vy), and their derivatives with respect to it (3 rows of 4, closed form; the
    time's row is NaN when the ball stops first). None if the ball does not move towards the
    line."""
    dx = line_x - x
    if abs(vx) < 1e-9 or dx * vx <= 0:
        return None
    speed = math.hypot(vx, vy)
    r = dx / vx
    dist = r * speed  # along the track
    yc = y + vy * r
    margin = stop_distance(speed, decel) - dist
    t = time_to_travel(dist, speed, decel)
    # d dist / d(x, vx, vy); d speed / d v = v / speed
    dd_x = -speed / vx
    dd_vx = r * (vx / speed) - r * speed / vx
    dd_vy = r * (vy / speed)
    j_y = (-vy / vx, 1.0, -vy * r / vx, r)
    j_m = (-dd_x, 0.0, vx / decel - dd_vx, vy / decel - dd_vy)
    if math.isfinite(t) and dist > 0:
        if decel <= 1e-12:
            t_d, t_v = 1.0 / speed, -dist / (speed * speed)
        else:
            sq = math.sqrt(max(speed * speed - 2.0 * decel * dist, 0.0))
            t_d = 1.0 / sq if sq > 0 else math.inf
            t_v = (1.0 - speed / sq) / decel if sq > 0 else -math.inf
        j_t = (t_d * dd_x, 0.0, t_d * dd_vx + t_v * vx / speed, t_d * dd_vy + t_v * vy / speed)
    else:
        j_t = (math.nan,) * 4
    return (yc, t, margin), (j_y, j_t, j_m)


Rows = Sequence[Sequence[float]]
"""A small matrix as nested floats (a numpy array's `tolist()`, or tuples)."""


def _quad_diag(j: Rows, cov: Rows) -> list[float]:
    """The diagonal of J cov J^T, in floats (3 x 4 times 4 x 4: numpy's per-call overhead
    would be most of the cost). NaN rows give NaN."""
    out = []
    for row in j:
        v = 0.0
        for ja, ca in zip(row, cov, strict=True):
            v += ja * (ca[0] * row[0] + ca[1] * row[1] + ca[2] * row[2] + ca[3] * row[3])
        out.append(v)
    return out


def line_crossing_uncertain(
    state: Sequence[float] | Array,
    cov: Rows | Array,
    line_x: float,
    decel_m_s2: float,
    min_speed_m_s: float = 0.0,
) -> LineCrossing:
    """Crossing of x = `line_x` by a ball with state (x, y, vx, vy) and covariance `cov`
    (first-order propagation through the closed-form Jacobian)."""
    x, y, vx, vy = (float(v) for v in state)
    speed = math.hypot(vx, vy)
    if speed < min_speed_m_s:
        return LineCrossing(math.nan, math.inf, math.inf, math.inf, 0.0)
    terms = _crossing_with_jacobian(x, y, vx, vy, line_x, decel_m_s2)
    if terms is None:
        return LineCrossing(math.nan, math.inf, math.inf, math.inf, 0.0)
    (yc, t, margin), rows = terms
    var = _quad_diag(rows, cov.tolist() if isinstance(cov, np.ndarray) else cov)
    y_std, t_std, m_std = (
        math.sqrt(max(float(v), 0.0)) if math.isfinite(v) else math.inf for v in var
    )
    if m_std > 1e-9 and math.isfinite(m_std):
        p_reach = _phi(margin / m_std)
    else:
        p_reach = 1.0 if margin >= 0 else 0.0
    if not math.isfinite(t):
        t_std = math.inf
    return LineCrossing(yc, y_std, t, t_std, p_reach)


def field_state(
    ball: BallModel, pose: RobotPoseEstimate
) -> tuple[tuple[float, float, float, float], list[list[float]]]:
    """The ball's (x, y, vx, vy) in the field frame and its covariance (nested floats),
    including the pose estimate's position and heading uncertainty."""
    th = pose.pose.theta
    c, s = math.cos(th), math.sin(th)
    p = kalman.rotate_cov4(ball.covariance, th)
    (pxx, pxy, _), (pyx, pyy, _), (_, _, ptt) = pose.covariance
    if all(math.isfinite(v) for v in (pxx, pxy, pyx, pyy, ptt)):
        p[0][0] += pxx
        p[0][1] += pxy
        p[1][0] += pyx
        p[1][1] += pyy
        # d R / d theta applied to the robot-frame position and velocity
        bx, by = ball.position.x, ball.position.y
        vx, vy = ball.velocity
        jt = (-s * bx - c * by, c * bx - s * by, -s * vx - c * vy, c * vx - s * vy)
        for i in range(4):
            for j in range(4):
                p[i][j] += ptt * jt[i] * jt[j]
    fv = ball.field_velocity
    return (ball.field_position.x, ball.field_position.y, fv[0], fv[1]), p


def _bounded(values: Sequence[float]) -> bool:
    """Every value finite and below `_LIMIT` in magnitude."""
    return all(abs(v) < _LIMIT for v in values)  # NaN compares False


class ShotPredictor:
    """From the ball model to a `ShotPrediction` (stateless apart from its parameters)."""

    NAME = "shot_prediction"
    CONTRACT = Contract(("ball_model", "robot_pose"), ("shot_prediction",), NAME)

    def __init__(self, params: ShotPredictionParams, field: FieldGeometry) -> None:
        self.params = params
        self.field = field

    def reset(self) -> None:
        pass

    def _clip_std(self, s: float) -> float:
        return min(max(s, self.params.min_std_m), self.params.max_std_m)

    def step(self, ball: BallModel, pose: RobotPoseEstimate) -> ShotPrediction:
        p = self.params
        bc = ball.covariance
        vx, vy = ball.velocity
        rel = (ball.position.x, ball.position.y, vx, vy)
        if not (ball.valid and _bounded(rel) and all(_bounded(row) for row in bc)):
            return ShotPrediction(False, False, math.nan, math.inf, math.inf, 0.0)
        x, cov = field_state(ball, pose)
        if not (_bounded(x) and all(_bounded(row) for row in cov)):
            return ShotPrediction(False, False, math.nan, math.inf, math.inf, 0.0)
        gl = line_crossing_uncertain(
            x, cov, self.field.own_goal_line_x, p.decel_m_s2, p.min_speed_m_s
        )
        kl = line_crossing_uncertain(rel, bc, 0.0, p.decel_m_s2, p.min_speed_m_s)
        crosses = math.isfinite(gl.time_s)
        half = self.field.dims.goal_inner_width_m / 2.0
        if math.isfinite(gl.y_m):
            sd = self._clip_std(gl.y_std_m)
            p_in = _phi((half - gl.y_m) / sd) - _phi((-half - gl.y_m) / sd)
            on = crosses and abs(gl.y_m) < half
            goal_p = gl.reach_probability * p_in
        else:
            sd, on, goal_p = math.inf, False, 0.0
        return ShotPrediction(
            crosses_line=crosses,
            on_target=on,
            crossing_y_m=gl.y_m if crosses else math.nan,
            crossing_std_m=sd,
            time_to_cross_s=gl.time_s,
            goal_probability=float(min(max(goal_p, 0.0), 1.0)),
            keeper_crossing_y_m=kl.y_m,
            time_to_keeper_s=kl.time_s,
            keeper_crossing_std_m=self._clip_std(kl.y_std_m) if math.isfinite(kl.y_m) else math.inf,
            time_to_cross_std_s=gl.time_std_s,
            time_to_keeper_std_s=kl.time_std_s,
            reach_probability=gl.reach_probability,
        )
