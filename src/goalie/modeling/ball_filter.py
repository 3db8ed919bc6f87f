"""The ball filter: an interacting-multiple-model Kalman filter with a *rolling* hypothesis
(constant rolling-friction deceleration along the velocity, FACTS §3) and a *resting* hypothesis
(the ball lies still), outlier gating, and the keeper's own motion folded in.

The state of both hypotheses is (x, y, vx, vy) in the *odometry frame* (the frame in which the
robot's accumulated odometry is expressed). A percept (robot frame at its exposure time) enters
through the odometry pose of that time, and the output is turned back into the robot frame of
this cycle through the current odometry pose. That is the same as applying every odometry delta
to a robot-relative state (B-Human's BallModel), but keeps the filter linear between percepts and
handles the percepts' latency exactly; the keeper's steps and dives move the robot, not the
ball, so the model survives them. Odometry slip is covered by process noise proportional to the
keeper's motion between updates.

The kick is an impulse the rolling model cannot predict: when the resting hypothesis hands
probability to the rolling one, the rolling hypothesis receives a velocity spread
`kick_sigma_m_s`, so it captures a kicked ball within a few frames.

Where the IMM misses a kick (the rolling hypothesis already the likelier one of a resting ball,
its velocity spread small, the kick's percepts outside its gate), a percept outside both gates
is first offered to a *kick re-fit* (`ball_filter_kick`, docs/keeper-analysis.md §10).

Output (`BallModel`): position and velocity in the robot frame of this cycle (the velocity is
the ball's ground velocity expressed in the robot's axes, the keeper's own motion removed),
their covariance (x, y, vx, vy), the field-frame position and velocity through the pose
estimate, the time last seen, validity (seen within `valid_age_s`, position std below
`max_position_std_m`) and whether the resting hypothesis wins.

Bad input (NaN percepts, NaN odometry, a broken covariance) is dropped and counted in
`rejected` (and `cycle_rejected` for this cycle); outliers (percepts outside the gate) are
counted too."""

from __future__ import annotations

import math
from collections import Counter, deque
from dataclasses import dataclass
from typing import Literal

import numpy as np

from goalie.fast_init import fast_init
from goalie.geometry.frames import FieldXY, Pose2D, RobotXY
from goalie.modeling import ball_filter_kernels as bk
from goalie.modeling import ball_filter_kick as kick
from goalie.modeling import kalman
from goalie.modeling.kalman import Array
from goalie.module import Contract
from goalie.representations.modeling import BallModel, RobotPoseEstimate
from goalie.representations.perception import Percepts

ROLLING, RESTING = 0, 1


@dataclass(frozen=True)
class BallFilterParams:
    """Parameters of the ball filter (config/ball_filter.toml)."""

    decel_m_s2: float
    """Rolling deceleration, m/s^2 (FACTS §3: 0.30)."""
    rolling_accel_noise_m2_s3: float
    """Spectral density of the white acceleration noise of the rolling model."""
    resting_pos_noise_m2_s: float
    """Position random walk of the resting model, m^2/s."""
    resting_vel_sigma_m_s: float
    """Velocity standard deviation the resting model keeps (it says 'about zero')."""
    kick_sigma_m_s: float
    """Velocity spread given to the rolling hypothesis when it comes from the resting one."""
    p_rest_to_roll: float
    """Probability per reference cycle that a resting ball starts rolling (a kick)."""
    p_roll_to_rest: float
    """Probability per reference cycle that a slow rolling ball stops."""
    p_roll_to_rest_fast: float
    """The same for a ball faster than `stop_speed_m_s` (stopped by an obstacle)."""
    stop_speed_m_s: float
    """Below this speed a rolling ball may come to rest by friction."""
    reference_cycle_s: float
    """The cycle the transition probabilities are given for, seconds."""
    gate_chi2: float
    """Squared Mahalanobis distance beyond which a percept is an outlier (2 dof)."""
    reinit_after_outliers: int
    """This many consecutive outliers that agree with each other restart the track."""
    reinit_cluster_m: float
    """Consecutive outliers agree when within this distance of each other, metres."""
    valid_age_s: float
    """The model is valid while the ball was seen within this time."""
    restart_age_s: float
    """After this long unseen, a percept outside the gate restarts the track at once."""
    forget_age_s: float
    """After this long unseen, the track is forgotten: the next percept starts a new one."""
    confirm_percepts: int
    """A track with fewer percepts than this is unconfirmed: unseen for `restart_age_s`, it is
    dropped and the next percept starts a new one, however wide the gate has grown (a single
    false ball would otherwise hand its position to the real ball found later as a jump: a
    velocity)."""
    max_position_std_m: float
    """The model is invalid when its position standard deviation exceeds this."""
    init_speed_sigma_m_s: float
    """Velocity standard deviation of a new track."""
    min_measurement_sigma_m: float
    """Floor of the percept's position standard deviation."""
    odometry_trans_noise: float
    """Odometry position error per metre the keeper moved (fraction)."""
    odometry_rot_noise: float
    """Odometry heading error per radian the keeper turned (fraction)."""
    odometry_history_s: float
    """Odometry poses kept to place late percepts, seconds."""
    resting_probability: float
    """The ball is reported resting when the resting hypothesis has more than this probability."""
    max_abs_value: float
    """Percept coordinates and odometry beyond this magnitude (metres) are bad input."""
    kick_refit_percepts: int
    """Accepted percepts kept to re-fit a kick (the change point and the rolled track after it);
    0: no re-fit (the plain IMM)."""
    kick_glr_nats: float
    """A kick is declared when it explains the kept percepts better than the IMM by this
    log-likelihood ratio, nats (the prior odds against a kick: log(1 / p_rest_to_roll) = 3.9)."""
    kick_time_spread_speed_m_s: float
    """The re-fit's start spread for the kick's unknown time in a frame interval dt: this speed
    times dt / sqrt(12), m/s (the kick prior's sigma was overconfident: velocity NEES, §10)."""
    output: Literal["best", "mixture"]
    """The model reported: the most probable hypothesis, or the IMM mixture of both (whose
    covariance carries the spread between a rolling and a resting ball)."""


@fast_init
@dataclass(frozen=True)
class BallFilterInputs:
    """One cycle's inputs: percepts, accumulated odometry, the pose estimate, the cycle time."""

    percepts: Percepts
    odometry: Pose2D
    """Accumulated odometry of this cycle (robot pose in the odometry frame)."""
    pose: RobotPoseEstimate
    """Pose on the field, for the field-frame outputs."""
    time_s: float
    """Time the model is wanted for (this cycle), seconds."""


def _finite_pose(p: Pose2D, limit: float) -> bool:
    return all(math.isfinite(v) and abs(v) <= limit for v in (p.x, p.y, p.theta))


class BallFilter:
    """Thin state around `kalman`: two hypotheses, their probabilities, the odometry history."""

    NAME = "ball_filter"
    CONTRACT = Contract(
        ("percepts", "sensor_frame", "odometry", "robot_pose"), ("own_ball_model",), NAME
    )
    STATE_DIM = 4

    def __init__(self, params: BallFilterParams) -> None:
        self.params = params
        self.rejected: Counter[str] = Counter()
        self.reset()

    def reset(self) -> None:
        self.x: Array | None = None
        """(2, 4) state of the rolling and the resting hypothesis; None without a track."""
        self.p = np.zeros((2, 4, 4))
        """(2, 4, 4) their covariances."""
        self.mu = np.array([0.5, 0.5])
        self.t_state = -math.inf
        self.last_seen = -math.inf
        self.percepts_in_track = 0
        """Percepts that started or updated the current track."""
        self._odo_state = Pose2D(0.0, 0.0, 0.0)
        self._odometry: deque[tuple[float, Pose2D]] = deque()
        self._outliers: list[tuple[float, Array, Array]] = []
        self._recent: deque[tuple[float, Array, Array, Array, Array, float]] = deque(
            maxlen=max(self.params.kick_refit_percepts, 1)
        )
        """Accepted percepts (time, z, R) in the odometry frame with the resting hypothesis's
        position and its covariance after each and the IMM's predictive log-likelihood of
        each, oldest first (for `_kick_refit`)."""
        self.kick_refits = 0
        """Kicks re-fitted in this track's life (for traces and tests)."""
        self.cycle_rejected: Counter[str] = Counter()

    # --- the cycle ---------------------------------------------------------------------------
    def step(self, inputs: BallFilterInputs) -> BallModel:
        self.cycle_rejected = Counter()
        odo = inputs.odometry
        if _finite_pose(odo, self.params.max_abs_value):
            self._odometry.append((inputs.time_s, odo))
            while (
                len(self._odometry) > 2
                and self._odometry[0][0] < inputs.time_s - self.params.odometry_history_s
            ):
                self._odometry.popleft()
        else:
            self._reject("nan_odometry")
        t = inputs.percepts.time_s
        candidates: list[tuple[Array, Array]] = []
        if not math.isfinite(t):
            if inputs.percepts.balls:
                self._reject("nan_percept_time", len(inputs.percepts.balls))
        else:
            for b in inputs.percepts.balls:
                z = self._to_odometry(b.position, b.covariance, t)
                if z is not None:
                    candidates.append(z)
        if candidates:
            self._measure(t, candidates)
        return self.model(inputs.pose, inputs.time_s)

    def _reject(self, reason: str, n: int = 1) -> None:
        self.rejected[reason] += n
        self.cycle_rejected[reason] += n

    def _odometry_at(self, t: float) -> Pose2D:
        """The odometry recorded last at or before `t` (the oldest if all are later). The
        history is in cycle order: searched from the newest end, where percepts' times are."""
        if not self._odometry:
            return Pose2D(0.0, 0.0, 0.0)
        for tt, o in reversed(self._odometry):
            if tt <= t + 1e-6:
                return o
        return self._odometry[0][1]

    def _current_odometry(self) -> Pose2D:
        return self._odometry[-1][1] if self._odometry else Pose2D(0.0, 0.0, 0.0)

    def _to_odometry(
        self, pos: RobotXY, cov: tuple[tuple[float, float], tuple[float, float]], t: float
    ) -> tuple[Array, Array] | None:
        if not (math.isfinite(pos.x) and math.isfinite(pos.y)):
            self._reject("nan_percept")
            return None
        lim = self.params.max_abs_value
        if abs(pos.x) > lim or abs(pos.y) > lim:
            self._reject("implausible_percept")
            return None
        floor = self.params.min_measurement_sigma_m**2
        try:
            (a, b), (c, d) = cov
            a, b, c, d = float(a), float(b), float(c), float(d)
            ok = all(math.isfinite(v) and abs(v) <= lim * lim for v in (a, b, c, d))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            self._reject("bad_covariance")
            a, b, c, d = floor, 0.0, 0.0, floor
        b = c = 0.5 * (b + c)
        w0 = kalman.min_eig_sym2(a, b, d)
        if w0 < floor:
            add = floor - min(w0, 0.0)
            a, d = a + add, d + add
        o = self._odometry_at(t)
        f = o.to_field(pos)
        # rot(theta) R rot(theta)^T in closed form
        co, so = math.cos(o.theta), math.sin(o.theta)
        rxx = co * co * a - 2.0 * co * so * b + so * so * d
        rxy = co * so * (a - d) + (co * co - so * so) * b
        ryy = so * so * a + 2.0 * co * so * b + co * co * d
        return np.array([f.x, f.y]), np.array([[rxx, rxy], [rxy, ryy]])

    # --- IMM ---------------------------------------------------------------------------------
    def _predicted(self, dt: float) -> tuple[Array, Array, Array]:
        """Mixed and predicted hypotheses (x (2, 4), P (2, 4, 4)) and the predicted model
        probabilities after dt (`ball_filter_kernels.imm_predict`)."""
        assert self.x is not None
        p = self.params
        xo = np.empty((2, 4))
        po = np.empty((2, 4, 4))
        c = np.empty(2)
        bk.imm_predict(
            self.x,
            self.p,
            self.mu,
            float(dt),
            p.decel_m_s2,
            p.rolling_accel_noise_m2_s3,
            p.kick_sigma_m_s**2,
            p.resting_pos_noise_m2_s,
            p.resting_vel_sigma_m_s**2,
            p.p_rest_to_roll,
            p.p_roll_to_rest,
            p.p_roll_to_rest_fast,
            p.stop_speed_m_s,
            p.reference_cycle_s,
            xo,
            po,
            c,
        )
        return xo, po, c

    def _start(self, t: float, z: Array, r: Array) -> None:
        p = self.params
        pv = np.eye(2) * p.init_speed_sigma_m_s**2
        roll = np.zeros((4, 4))
        roll[0:2, 0:2] = r
        roll[2:4, 2:4] = pv
        rest = np.zeros((4, 4))
        rest[0:2, 0:2] = r
        rest[2:4, 2:4] = np.eye(2) * p.resting_vel_sigma_m_s**2
        x = np.array([z[0], z[1], 0.0, 0.0])
        self.x = np.stack([x, x])
        self.p = np.stack([roll, rest])
        self.mu = np.array([0.5, 0.5])
        self.t_state = t
        self.last_seen = t
        self.percepts_in_track = 1
        self._odo_state = self._odometry_at(t)
        self._outliers = []
        self._recent.clear()
        self._remember(t, z, r, 0.0)

    def _remember(self, t: float, z: Array, r: Array, imm_ll: float) -> None:
        assert self.x is not None
        if self.params.kick_refit_percepts > 0:
            rest = (self.x[RESTING, 0:2].copy(), self.p[RESTING, 0:2, 0:2].copy())
            self._recent.append((t, z, r, *rest, imm_ll))

    def _odometry_noise(self, t: float, dist_m: float) -> float:
        """Variance (m^2) added to both position coordinates for the keeper's own motion since
        the last update."""
        p = self.params
        o = self._odometry_at(t)
        d = self._odo_state.delta_to(o)
        return (p.odometry_trans_noise * math.hypot(d.x, d.y)) ** 2 + (
            p.odometry_rot_noise * abs(d.theta) * dist_m
        ) ** 2

    def _measure(self, t: float, candidates: list[tuple[Array, Array]]) -> None:
        p = self.params
        unseen = t - self.last_seen
        if (
            self.x is None
            or unseen > p.forget_age_s
            or (self.percepts_in_track < p.confirm_percepts and unseen > p.restart_age_s)
        ):
            z, r = candidates[0] if len(candidates) == 1 else self._best_confidence(candidates)
            self._start(t, z, r)
            return
        if t < self.t_state - 1e-9:
            self._reject("out_of_order")
            return
        dt = t - self.t_state
        xs, ps, c = self._predicted(dt)
        o = self._odometry_at(t)
        dist = math.hypot(float(xs[0, 0]) - o.x, float(xs[0, 1]) - o.y)
        qo = self._odometry_noise(t, dist)
        ps[:, 0, 0] += qo
        ps[:, 1, 1] += qo
        best: tuple[float, int] | None = None
        for k, (z, r) in enumerate(candidates):
            d2 = bk.gate_d2(xs, ps, float(z[0]), float(z[1]), r)
            if best is None or d2 < best[0]:
                best = (d2, k)
        assert best is not None
        n_out = len(candidates) - 1
        if best[0] > p.gate_chi2 and t - self.last_seen > p.restart_age_s:
            self._start(t, *candidates[best[1]])
        else:
            z, r = candidates[best[1]]
            lik = np.empty(2)
            bk.position_update(xs, ps, float(z[0]), float(z[1]), r, lik)
            # the hypotheses' log-weights after the percept; their log-sum is the IMM's
            # predictive log-likelihood of it (kept for the kick re-fit's likelihood ratio)
            w = (math.log(c[ROLLING]) + lik[ROLLING], math.log(c[RESTING]) + lik[RESTING])
            imm_ll = kick.logsumexp2(*w)
            kicked = None
            if p.kick_refit_percepts > 0 and best[0] > p.gate_chi2:
                kicked = self._kick_refit(t, z, r, qo, imm_ll)
            if kicked is not None:
                # a kick explains the percept better than the IMM does: the re-fitted track is
                # the rolling hypothesis; the resting one keeps its own update
                xs[ROLLING], ps[ROLLING] = kicked[0], kicked[1]
                wk = (math.log(c[ROLLING]) + kicked[2], w[RESTING])
                self._accept(t, o, xs, ps, wk, kick.logsumexp2(*wk), z, r, imm_ll)
                self.kick_refits += 1
            elif best[0] > p.gate_chi2:
                n_out += 1
                self._outlier(t, z, r)
            else:
                self._accept(t, o, xs, ps, w, imm_ll, z, r, imm_ll)
        if n_out:
            self._reject("outlier", n_out)

    def _accept(
        self,
        t: float,
        o: Pose2D,
        xs: Array,
        ps: Array,
        w: tuple[float, float],
        w_sum: float,
        z: Array,
        r: Array,
        imm_ll: float,
    ) -> None:
        """The updated hypotheses become the state; the model probabilities' Bayes update from
        the log-weights `w` (prior times likelihood, per hypothesis) and their log-sum."""
        self.mu = np.array([math.exp(w[0] - w_sum), math.exp(w[1] - w_sum)])
        self.x, self.p = xs, ps
        self.t_state = t
        self.last_seen = t
        self.percepts_in_track += 1
        self._odo_state = o
        self._outliers = []
        self._remember(t, z, r, imm_ll)

    def _kick_refit(
        self, t: float, z: Array, r: Array, q_odo: float, imm_ll: float
    ) -> tuple[Array, Array, float] | None:
        """`ball_filter_kick.kick_refit` on the kept percepts and the new one (`z`, `r` at `t`,
        IMM log-likelihood `imm_ll`, plus `q_odo` m^2 of odometry noise since the last update)."""
        p = self.params
        prm = kick.KickRefitParams(
            p.kick_sigma_m_s**2,
            p.kick_time_spread_speed_m_s,
            p.decel_m_s2,
            p.rolling_accel_noise_m2_s3,
            p.kick_glr_nats,
            p.gate_chi2,
        )
        return kick.refit_from_kept(list(self._recent), t, z, r + np.eye(2) * q_odo, imm_ll, prm)

    def _best_confidence(self, candidates: list[tuple[Array, Array]]) -> tuple[Array, Array]:
        # With several candidates and no track, take the most certain one.
        return min(candidates, key=lambda zr: float(np.trace(zr[1])))

    def _outlier(self, t: float, z: Array, r: Array) -> None:
        p = self.params
        if self._outliers and float(np.hypot(*(z - self._outliers[-1][1]))) > p.reinit_cluster_m:
            self._outliers = []
        self._outliers.append((t, z, r))
        if len(self._outliers) >= p.reinit_after_outliers:
            (t0, z0, _), (t1, z1, r1) = self._outliers[0], self._outliers[-1]
            self._start(t1, z1, r1)
            if t1 - t0 > 1e-3:
                assert self.x is not None
                self.x[ROLLING, 2:4] = (z1 - z0) / (t1 - t0)

    # --- output ------------------------------------------------------------------------------
    def state_at(self, time_s: float) -> tuple[Array, Array, Array] | None:
        """(x, P) in the odometry frame at `time_s` (the most probable hypothesis, or the
        mixture, by `params.output`) and the model probabilities; None without a track."""
        if self.x is None:
            return None
        dt = max(0.0, time_s - self.t_state)
        if dt > 0:
            xs, ps, c = self._predicted(dt)
            total = float(c[0] + c[1])
            mu = np.array([c[0] / total, c[1] / total])
        else:
            xs, ps, mu = self.x, self.p, self.mu
        if self.params.output == "best":
            j = int(np.argmax(mu))
            return xs[j].copy(), ps[j].copy(), mu
        x = np.empty(4)
        pm = np.empty((4, 4))
        bk.imm_mixture(xs, ps, mu, x, pm)
        return x, pm, mu

    def model(self, pose: RobotPoseEstimate, time_s: float) -> BallModel:
        """The ball model at `time_s`, in the current robot frame and (via `pose`) the field."""
        me = pose.pose
        st = self.state_at(time_s)
        if st is None:
            zero = RobotXY(0.0, 0.0)
            big = tuple(tuple(1e3 if i == j else 0.0 for j in range(4)) for i in range(4))
            return BallModel(zero, (0.0, 0.0), big, me.to_field(zero), (0.0, 0.0), -math.inf, False)
        x, pm, mu = st
        o = self._current_odometry()
        px, py, vx, vy = x.tolist()
        rel = o.to_robot(FieldXY(px, py))
        # the velocity into the robot's axes, then the field's (rotations in floats)
        c, s = math.cos(o.theta), math.sin(o.theta)
        rvx, rvy = c * vx + s * vy, -s * vx + c * vy
        cm, sm = math.cos(me.theta), math.sin(me.theta)
        fv = (cm * rvx - sm * rvy, sm * rvx + cm * rvy)
        cov = kalman.rotate_cov4(pm.tolist(), -o.theta)
        pos_std = math.sqrt(max(kalman.max_eig_sym2(cov[0][0], cov[0][1], cov[1][1]), 0.0))
        valid = (
            time_s - self.last_seen <= self.params.valid_age_s
            and pos_std <= self.params.max_position_std_m
            and all(math.isfinite(v) for v in (px, py, vx, vy))
        )
        return BallModel(
            position=rel,
            velocity=(rvx, rvy),
            covariance=tuple(tuple(row) for row in cov),
            field_position=me.to_field(rel),
            field_velocity=fv,
            time_last_seen_s=self.last_seen,
            valid=valid,
            resting=bool(mu[RESTING] > self.params.resting_probability),
        )
