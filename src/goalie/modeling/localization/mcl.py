"""Augmented Monte-Carlo localization (thesis §4.2.6, after Thrun et al., Probabilistic
Robotics, table 8.3) with sensor resetting, for a goalkeeper.

Each cycle:
1. motion update from the odometry delta since the last cycle, noise proportional to the motion
   plus a slow diffusion in time (`models.sample_motion`);
2. sensor update: every valid landmark percept is associated per particle with its best-fitting
   landmark and weighted by the Gaussian sensor model (`models.py`), times the role prior below;
3. w_slow / w_fast: exponential averages (rates alpha_slow << alpha_fast) of the average
   per-percept likelihood (the geometric mean over the percepts of one cycle, so the number of
   percepts does not move it);
4. low-variance resampling when the effective sample size is low or poses are to be injected;
   a share max(0, 1 - (w_fast / w_slow) / reset_ratio_threshold) (capped) of the particles is
   replaced by poses drawn from the current percepts (sensor resetting, Lenser & Veloso 2000),
   inside the allowed region, scored by the sensor model over all percepts and kept only if
   they explain them clearly better than the cloud does (clutter also lowers w_fast, but then
   no candidate passes, so nothing is injected). Thrun's uniform random poses were tried as
   extra candidates and slowed recovery under clutter (`goalie bench localization` with a noisy
   oracle), so candidates come from the percepts only;
5. the estimate is the heaviest mode's mean and covariance (`models.best_mode`), flagged
   confident when that mode is compact and carries most of the weight.

Symmetry (the field is point-symmetric; the keeper resolves it by what it knows): see
`params.py`, beside the parameters it sets.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from typing import Self

import numpy as np
from numpy.typing import NDArray

from goalie.config import Settings
from goalie.geometry.field import FieldDimensions, FieldGeometry
from goalie.geometry.frames import Pose2D
from goalie.modeling.localization import kernels
from goalie.modeling.localization.landmark_map import LandmarkMap
from goalie.modeling.localization.models import (
    best_mode,
    kld_sample_count,
    low_variance_resample,
    motion_sigmas,
    occupied_bins,
    poses_from_observations,
    sample_motion,
    sensor_log_likelihood,
    wrap,
)
from goalie.modeling.localization.observations import (
    Observations,
    observations_from_percepts,
)
from goalie.modeling.localization.params import (
    LocalizationDebug,
    LocalizationInputs,
    LocalizationParams,
)
from goalie.module import Contract, Module
from goalie.representations.game import GameState
from goalie.representations.modeling import Cov3, RobotPoseEstimate
from goalie.representations.perception import LandmarkPercept

F64 = NDArray[np.float64]


class MonteCarloLocalization(Module[LocalizationInputs, RobotPoseEstimate, LocalizationParams]):
    """Augmented MCL over field landmarks and odometry. Randomness from the given Generator."""

    NAME = "localization"
    Params = LocalizationParams
    CONTRACT = Contract(
        ("sensor_frame", "odometry", "percepts", "game_state"), ("robot_pose",), NAME
    )

    def __init__(
        self,
        params: LocalizationParams,
        field: FieldGeometry,
        rng: np.random.Generator,
        start: Pose2D | None = None,
    ) -> None:
        super().__init__(params)
        self.field = field
        self.map = LandmarkMap.from_field(field)
        self.rng = rng
        self.resets: Counter[str] = Counter()
        """Resets made by game-state transitions, by reason."""
        self.reset(start)

    @classmethod
    def from_settings(
        cls,
        settings: Settings,
        field: FieldGeometry | None = None,
        rng: np.random.Generator | None = None,
        start: Pose2D | None = None,
    ) -> Self:
        """From config/localization.toml (and the field profile unless `field` is given)."""
        if field is None:
            field = FieldGeometry(settings.load(FieldDimensions, "field"))
        return cls(
            settings.load(LocalizationParams, cls.NAME),
            field,
            rng if rng is not None else np.random.default_rng(0),
            start,
        )

    # --- resets -----------------------------------------------------------------------------------
    def reset(self, start: Pose2D | None = None) -> None:
        """Forget everything; particles around `start` (default: the own goal centre, facing
        the field, the keeper's place)."""
        p = self.params
        if start is None:
            start = Pose2D(self.field.own_goal_line_x + 0.25, 0.0, 0.0)
        n = p.num_particles
        self.particles = np.empty((n, 3))
        self.particles[:, 0] = start.x + p.start_sigma_xy_m * self.rng.standard_normal(n)
        self.particles[:, 1] = start.y + p.start_sigma_xy_m * self.rng.standard_normal(n)
        self.particles[:, 2] = wrap(
            start.theta + p.start_sigma_theta_rad * self.rng.standard_normal(n)
        )
        self._reset_common()

    def reset_region(self, region: str) -> None:
        """Particles over a start region of the own half: 'touchline' (initial), 'return'
        (back from a penalty), 'goal_line' (penalty shoot-out), 'own_half' (uniform)."""
        p = self.params
        n = p.num_particles
        rng = self.rng
        hl, hw = self.field.half_length, self.field.half_width
        if region in ("touchline", "return"):
            if region == "touchline":
                lo, hi = p.touchline_x_range_m
            else:
                mx = self.field.penalty_mark(own=True).x
                lo, hi = mx - p.return_from_penalty_dx_m, mx + p.return_from_penalty_dx_m
            side = np.where(rng.random(n) < 0.5, 1.0, -1.0)
            self.particles = np.column_stack(
                [
                    rng.uniform(lo, hi, n),
                    side * hw + p.start_sigma_xy_m * rng.standard_normal(n),
                    wrap(-side * math.pi / 2 + p.region_sigma_theta_rad * rng.standard_normal(n)),
                ]
            )
        elif region == "goal_line":
            self.reset(Pose2D(-hl, 0.0, 0.0))
            return
        elif region == "own_half":
            self.particles = self._uniform(n)
        else:
            raise ValueError(f"unknown start region {region!r}")
        self._reset_common()

    def _reset_common(self) -> None:
        n = self.params.num_particles
        self.weights = np.full(n, 1.0 / n)
        self.w_slow = self.params.initial_likelihood
        self.w_fast = self.params.initial_likelihood
        self.last_odometry: Pose2D | None = None
        self._odometry_history: deque[tuple[float, Pose2D]] = deque(maxlen=64)
        self.last_time: float | None = None
        self.was_fallen = False
        self.last_game: GameState | None = None
        self.goalkeeper = True
        self.injected = 0
        self._last_mean_ll = 0.0
        self.n_obs = 0
        self.time_since_percepts_s = 0.0
        self.estimate = self._estimate()

    # --- helpers ----------------------------------------------------------------------------------
    def _allowed(self, poses: F64) -> NDArray[np.bool_]:
        """Poses on the carpet and, for the goalkeeper, in its own half (+ margin)."""
        cx, cy = self.field.carpet_half_extents
        ok = (np.abs(poses[:, 0]) <= cx) & (np.abs(poses[:, 1]) <= cy)
        if self.goalkeeper:
            ok &= poses[:, 0] <= self.params.own_half_margin_m
        return np.asarray(ok, dtype=np.bool_)

    def _uniform(self, n: int) -> F64:
        cx, cy = self.field.carpet_half_extents
        x_hi = min(cx, self.params.own_half_margin_m) if self.goalkeeper else cx
        return np.column_stack(
            [
                self.rng.uniform(-cx, x_hi, n),
                self.rng.uniform(-cy, cy, n),
                self.rng.uniform(-math.pi, math.pi, n),
            ]
        )

    def _sensor_log_lik(self, poses: F64, obs: Observations) -> F64:
        p = self.params
        return sensor_log_likelihood(
            poses,
            obs,
            self.map,
            p.outlier_prob,
            p.orientation_outlier_prob,
            p.gate_chi2,
            p.post_side_mismatch_factor,
        )

    def _mix_in(self, region: str | None, pose: Pose2D | None, reason: str) -> None:
        """Replace `placement_mix_fraction` of the particles (the lightest) by the placement
        region / pose; the rest keeps tracking."""
        p = self.params
        n = len(self.particles)
        k = max(1, round(p.placement_mix_fraction * n))
        keep_particles, keep_weights = self.particles.copy(), self.weights.copy()
        keep_state = (self.w_slow, self.w_fast, self.last_odometry, self.last_time)
        history, last_game, goalkeeper = self._odometry_history, self.last_game, self.goalkeeper
        if pose is not None:
            self.reset(pose)
        else:
            assert region is not None
            self.reset_region(region)
        fresh = self.particles[:k].copy()
        order = np.argsort(keep_weights)  # lightest first
        keep_particles[order[:k]] = fresh
        w = keep_weights.copy()
        w[order[:k]] = np.mean(keep_weights) if n else 0.0
        self.particles, self.weights = keep_particles, w / w.sum()
        self.w_slow, self.w_fast, self.last_odometry, self.last_time = keep_state
        self._odometry_history, self.last_game, self.goalkeeper = history, last_game, goalkeeper
        self.estimate = self._estimate()
        self.resets[f"{reason}_kept"] += 1

    def _agrees(self, pose: Pose2D | None) -> bool:
        """The estimate is confident and in the own half (pose None) or near `pose`."""
        e = self.estimate
        if not e.confident:
            return False
        if pose is None:
            return e.pose.x <= self.params.own_half_margin_m
        return e.pose.position.dist(pose.position) <= self.params.placement_keep_m

    def _handle_game(self, game: GameState | None) -> bool:
        """Apply game-state transitions (placements by state and role); return False while no
        sensor update may be made.

        - back from a penalty: the return-from-penalty region;
        - entering `initial`: a touchline of the own half, unless the estimate is confident in
          the own half already (the keeper stayed in its goal: keep it, with a share of
          touchline particles in case it was carried), so no jump to a touchline guess;
        - the shoot-out, entering `set` or `playing` in a role: the keeper on its goal line, the
          striker behind the ball on the opponent's penalty mark (kept likewise if the estimate
          is already there);
        - at `initial` and `ready`, and always as the goalkeeper, only the own half is allowed
          (the mirror pose can neither be created nor survive); the shoot-out striker plays in
          the opponent half."""
        if game is None:
            return True
        prev = self.last_game
        shootout = game.game_phase == "penalty_shootout"
        striker = (
            shootout and game.kicking_team is not None and game.kicking_team == game.team_number
        )
        own_half = (game.we_are_goalkeeper or game.state in ("initial", "ready")) and not striker
        self.goalkeeper = own_half
        if prev is not None and prev.penalized and not game.penalized:
            self.reset_region("return")
            self.resets["return_from_penalty"] += 1
        elif not shootout and game.state == "initial" and (prev is None or prev.state != "initial"):
            if self._agrees(None):
                self._mix_in("touchline", None, "initial_touchline")
            else:
                self.reset_region("touchline")
                self.resets["initial_touchline"] += 1
        elif shootout and game.state in ("set", "playing"):
            prev_striker = (
                prev is not None
                and prev.game_phase == "penalty_shootout"
                and prev.kicking_team is not None
                and prev.kicking_team == prev.team_number
            )
            entered = (
                prev is None
                or prev.game_phase != "penalty_shootout"
                or prev.state not in ("set", "playing")
                or prev_striker != striker
            )
            if entered:
                if striker:
                    mark = self.field.penalty_mark(own=False)
                    place = Pose2D(mark.x - self.params.striker_start_behind_m, 0.0, 0.0)
                    reason = "shootout_striker"
                else:
                    place = Pose2D(-self.field.half_length, 0.0, 0.0)
                    reason = "shootout_goal_line"
                if self._agrees(place):
                    self._mix_in(None, place, reason)
                else:
                    self.reset(place)
                    self.resets[reason] += 1
        self.goalkeeper = own_half
        self.last_game = game
        return not game.penalized

    def _odometry_delta(self, odo: Pose2D) -> tuple[float, float, float]:
        p = self.params
        if not all(math.isfinite(v) for v in (odo.x, odo.y, odo.theta)):
            self.reject("nonfinite_odometry")
            return (0.0, 0.0, 0.0)
        last = self.last_odometry
        self.last_odometry = odo
        if last is None:
            return (0.0, 0.0, 0.0)
        d = last.delta_to(odo)
        if math.hypot(d.x, d.y) > p.max_odometry_step_m or abs(d.theta) > p.max_odometry_step_rad:
            self.reject("odometry_jump")
            return (0.0, 0.0, 0.0)
        return (d.x, d.y, d.theta)

    def _current_frame(
        self, inputs: LocalizationInputs
    ) -> tuple[tuple[LandmarkPercept, ...], Pose2D | None]:
        """The landmark percepts and the motion of the robot frame since they were taken
        (latency compensation: `observations_from_percepts` shifts them by it; None: not
        moved)."""
        lms = inputs.percepts.landmarks
        t_exp, now = inputs.percepts.time_s, inputs.time_s
        if not lms or self.last_odometry is None:
            return lms, None
        if not (math.isfinite(t_exp) and math.isfinite(now)) or t_exp >= now - 1e-6:
            return lms, None
        if now - t_exp > self.params.max_percept_age_s:
            self.reject("percepts_too_old", len(lms))
            return (), None
        then = None
        # The last odometry recorded at or before the exposure: searched from the newest end
        # (latency is a frame or two; the history holds 64).
        for t, odo in reversed(self._odometry_history):
            if t <= t_exp + 1e-6:
                then = odo
                break
        if then is None or then == self.last_odometry:
            return lms, None  # not moved since the exposure
        return lms, then.delta_to(self.last_odometry)

    # --- the cycle --------------------------------------------------------------------------------
    def step(self, inputs: LocalizationInputs) -> RobotPoseEstimate:
        p = self.params
        rng = self.rng
        sensing = self._handle_game(inputs.game)
        t = inputs.time_s
        dt = 0.0
        if not math.isfinite(t):
            self.reject("nonfinite_time")
        else:
            if self.last_time is not None:
                dt = t - self.last_time
                if dt < 0.0:
                    self.reject("time_backwards")
                    dt = 0.0
            self.last_time = t
        # 1. motion update
        delta = self._odometry_delta(inputs.odometry)
        if self.last_odometry is not None and math.isfinite(t):
            self._odometry_history.append((t, self.last_odometry))
        sig = motion_sigmas(delta, dt, p.motion)
        if inputs.fallen:
            sig = (
                sig[0] * p.fallen_motion_scale,
                sig[1] * p.fallen_motion_scale,
                sig[2] * p.fallen_motion_scale,
            )
        elif self.was_fallen:
            sig = (
                math.hypot(sig[0], p.getup_sigma_xy_m),
                math.hypot(sig[1], p.getup_sigma_xy_m),
                math.hypot(sig[2], p.getup_sigma_theta_rad),
            )
        self.was_fallen = inputs.fallen
        self.particles = sample_motion(self.particles, delta, sig, rng)
        # 2. sensor update
        self.injected = 0
        lms, moved = self._current_frame(inputs)
        obs = observations_from_percepts(lms, p.percepts, self.rejected, moved)
        if len(obs) and (inputs.fallen or not sensing):
            self.reject("percepts_ignored_fallen_or_penalized", len(obs))
            obs = Observations.empty()
        self.n_obs = len(obs)
        if len(obs):
            self.time_since_percepts_s = 0.0
            ll = self._sensor_log_lik(self.particles, obs)
            # w ~ w * likelihood * role prior (see _allowed), and the likelihood averages
            cx, cy = self.field.carpet_half_extents
            w = np.empty_like(self.weights)
            mean_ll, w_avg, neff = kernels.weight_update_kernel(
                self.weights,
                ll,
                self.particles,
                len(obs),
                float(cx),
                float(cy),
                p.own_half_margin_m if self.goalkeeper else math.inf,
                math.log(p.outside_half_weight),
                w,
            )
            self.weights = w
            self._last_mean_ll = mean_ll
            self.w_slow += p.alpha_slow * (w_avg - self.w_slow)
            self.w_fast += p.alpha_fast * (w_avg - self.w_fast)
            ratio = self.w_fast / self.w_slow if self.w_slow > 0 else 1.0
            inject = min(p.max_inject_fraction, max(0.0, 1.0 - ratio / p.reset_ratio_threshold))
            n_inject = round(inject * p.num_particles)
            if n_inject > 0 or neff < p.resample_neff_fraction * len(self.weights):
                self._resample_and_inject(n_inject, obs)
        else:
            self.time_since_percepts_s += dt
        self.estimate = self._estimate()
        return self.estimate

    def _resample_and_inject(self, n_inject: int, obs: Observations) -> None:
        p = self.params
        rng = self.rng
        # A filter that injects doubts itself: it gets every particle.
        n = p.num_particles if n_inject > 0 else self._sample_count()
        idx = low_variance_resample(self.weights, n, rng)
        particles = self.particles[idx]
        if n_inject > 0 and len(obs) >= p.min_percepts_for_reset:
            # Sensor resetting, guarded against clutter: a candidate is kept only if it explains
            # this cycle's percepts `reset_min_gain` times better than the particles on average
            # (a false corner lowers w_fast too, but then no pose explains the percepts better).
            k = n_inject * p.candidates_per_injected
            cand = poses_from_observations(obs, self.map, k, rng)
            cand = cand[self._allowed(cand)]
            if len(cand):
                ll = self._sensor_log_lik(cand, obs)
                ok = ll >= self._last_mean_ll + math.log(p.reset_min_gain)
                cand, ll = cand[ok], ll[ok]
            if len(cand):
                cw = np.exp(ll - ll.max())
                new = cand[low_variance_resample(cw, n_inject, rng)]
                slots = rng.choice(n, size=n_inject, replace=False)
                particles[slots] = new
                self.injected = n_inject
        self.particles = particles
        self.weights = np.full(n, 1.0 / n)

    def _sample_count(self) -> int:
        """How many particles the next generation needs (KLD-sampling): the bins the current
        posterior covers, found on a systematic sample of the largest size, set the count
        between `min_particles` and `num_particles`."""
        p = self.params
        if p.min_particles >= p.num_particles:
            return p.num_particles
        probe = self.particles[low_variance_resample(self.weights, p.num_particles, self.rng)]
        k = occupied_bins(probe, p.kld_bin_m, p.kld_bin_rad)
        n = math.ceil(kld_sample_count(k, p.kld_epsilon, p.kld_z))
        return min(max(n, p.min_particles), p.num_particles)

    def _estimate(self) -> RobotPoseEstimate:
        p = self.params
        mode = best_mode(
            self.particles,
            self.weights,
            p.mode_cell_m,
            p.mode_cell_rad,
            p.mode_radius_m,
            p.mode_radius_rad,
        )
        self.mode_weight = mode.weight
        cov = mode.covariance
        std_xy = math.sqrt(max(float(cov[0, 0] + cov[1, 1]), 0.0))
        std_th = math.sqrt(max(float(cov[2, 2]), 0.0))
        ratio = self.w_fast / self.w_slow if self.w_slow > 0 else 1.0
        confident = (
            std_xy <= p.confident_max_std_m
            and std_th <= p.confident_max_std_rad
            and mode.weight >= p.confident_min_mode_weight
            and ratio >= p.confident_min_ratio
        )
        (c00, c01, c02), (c10, c11, c12), (c20, c21, c22) = cov.tolist()
        cov3: Cov3 = ((c00, c01, c02), (c10, c11, c12), (c20, c21, c22))
        return RobotPoseEstimate(Pose2D(*mode.mean), cov3, confident)

    def debug(self) -> LocalizationDebug:
        """A copy of the filter's internals (computed only when asked for)."""
        return LocalizationDebug(
            self.particles.copy(),
            self.weights.copy(),
            self.w_slow,
            self.w_fast,
            self.injected,
            self.n_obs,
            self.mode_weight,
        )
