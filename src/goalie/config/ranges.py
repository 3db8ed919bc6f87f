"""Value ranges of the parameters, checked when they load (`config/loader.py`), so a value that
would hang, divide by zero or crash deep inside (`sim.cycle_steps = 0`, `sim.motion_steps = 0`,
a negative goal width, `oracle.miss_rate = 2`) is one clear error naming the file and the key.

Two ways to declare a range, both optional (a field without one accepts any value of its type):
- per field, in the dataclass: `x: float = range_field(ge(0.0))` (or any
  `dataclasses.field(metadata={"range": ...})`), for new parameters;
- here, in `RANGES`, by the dataclass's `module.QualName` and the field name: the table for
  every parameter dataclass that existed when this was written (kept apart from the dataclasses
  so that the branches editing them merge). A test checks every entry names a real field.
A range applies to each element of a tuple. `CHECKS` holds the few rules between fields.

The table was drawn up from the shipped values: probabilities and rates in [0, 1], counts >= 1,
physical sizes and periods > 0, other non-negative quantities >= 0; signed quantities (offsets,
angles, positions) are left free."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Range:
    """lo <= value <= hi (strict with lo_open / hi_open); None: unbounded on that side."""

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def contains(self, v: float) -> bool:
        if isinstance(v, float) and math.isnan(v):
            return False
        if self.lo is not None and (v <= self.lo if self.lo_open else v < self.lo):
            return False
        return not (self.hi is not None and (v >= self.hi if self.hi_open else v > self.hi))

    def describe(self) -> str:
        lo = None if self.lo is None else ("> " if self.lo_open else ">= ") + f"{self.lo:g}"
        hi = None if self.hi is None else ("< " if self.hi_open else "<= ") + f"{self.hi:g}"
        if lo and hi:
            return f"{lo} and {hi}"
        return lo or hi or "any value"


def ge(x: float) -> Range:
    return Range(lo=x)


def gt(x: float) -> Range:
    return Range(lo=x, lo_open=True)


def between(lo: float, hi: float) -> Range:
    return Range(lo, hi)


def range_field(r: Range, **kwargs: Any) -> Any:
    """A dataclass field with a declared range (`dataclasses.field` keyword arguments pass on)."""
    return dataclasses.field(metadata={"range": r}, **kwargs)


NON_NEG = ge(0.0)
POSITIVE = gt(0.0)
POS_INT = ge(1)
PROB = between(0.0, 1.0)
PORT = between(0, 65535)

RANGES: dict[str, dict[str, Range]] = {
    "goalie.geometry.field.FieldDimensions": {
        "length_m": POSITIVE,
        "width_m": POSITIVE,
        "border_strip_m": NON_NEG,
        "line_width_m": POSITIVE,
        "goal_area_length_m": POSITIVE,
        "goal_area_width_m": POSITIVE,
        "penalty_area_length_m": POSITIVE,
        "penalty_area_width_m": POSITIVE,
        "penalty_mark_distance_m": NON_NEG,
        "penalty_mark_size_m": NON_NEG,
        "centre_circle_diameter_m": NON_NEG,
        "goal_inner_width_m": POSITIVE,
        "goal_depth_m": NON_NEG,
        "goal_height_m": POSITIVE,
        "post_diameter_m": POSITIVE,
        "post_x_offset_m": NON_NEG,
        "ball_diameter_m": POSITIVE,
        "ball_mass_kg": POSITIVE,
        "ball_rolling_decel_m_s2": NON_NEG,
    },
    "goalie.geometry.kinematics.NaoDimensions": {
        "neck_offset_z_m": NON_NEG,
        "hip_offset_z_m": NON_NEG,
        "hip_offset_y_m": NON_NEG,
        "thigh_m": NON_NEG,
        "tibia_m": NON_NEG,
        "foot_height_m": NON_NEG,
        "shoulder_offset_y_m": NON_NEG,
        "shoulder_offset_z_m": NON_NEG,
        "upper_arm_m": NON_NEG,
        "lower_arm_m": NON_NEG,
        "hand_offset_x_m": NON_NEG,
        "head_yaw_limit_rad": NON_NEG,
        "head_pitch_max_rad": NON_NEG,
        "head_yaw_speed_rad_s": NON_NEG,
        "head_pitch_speed_rad_s": NON_NEG,
    },
    "goalie.geometry.kinematics.CameraMount": {
        "tilt_rad": NON_NEG,
        "width": POS_INT,
        "height": POS_INT,
        "vfov_rad": NON_NEG,
    },
    "goalie.sim.params.SimParams": {
        "physics_dt_s": POSITIVE,
        "cycle_steps": POS_INT,
        "motion_steps": POS_INT,
        "ball_deceleration_m_s2": NON_NEG,
        "ball_sliding_friction": NON_NEG,
        "ball_restitution_solref": NON_NEG,
        "net_solref": NON_NEG,
        "render_width": NON_NEG,
        "render_height": NON_NEG,
        "weld_solref": NON_NEG,
        "servo_kp": NON_NEG,
        "servo_kv": NON_NEG,
        "joint_armature": NON_NEG,
        "keeper_mass_kg": POSITIVE,
        "time_after_kick_s": NON_NEG,
        "rest_speed_m_s": NON_NEG,
        "rest_time_s": NON_NEG,
        "walk_slip": NON_NEG,
        "odometry_drift_rad_per_m": NON_NEG,
        "decision_latency_s": between(0.0, 1.0),
    },
    "goalie.sim.oracle.OracleParams": {
        "ball_sigma_m": NON_NEG,
        "ball_sigma_per_m": NON_NEG,
        "landmark_sigma_m": NON_NEG,
        "landmark_sigma_per_m": NON_NEG,
        "orientation_sigma_rad": NON_NEG,
        "miss_rate": PROB,
        "false_positive_rate": PROB,
        "latency_frames": NON_NEG,
        "max_distance_m": NON_NEG,
        "image_margin_px": NON_NEG,
    },
    "goalie.sim.scenarios.game_defence.GameDefenceParams": {
        "shots": POS_INT,
        "shot_dist_m": NON_NEG,
        "shot_max_abs_y_m": NON_NEG,
        "shot_target_abs_y_m": NON_NEG,
        "shot_speed_m_s": NON_NEG,
        "rest_s": NON_NEG,
        "keeper_ready_s": NON_NEG,
        "max_wait_s": NON_NEG,
        "flight_timeout_s": NON_NEG,
        "clear_timeout_s": NON_NEG,
        "goal_area_margin_m": NON_NEG,
        "area_margin_m": NON_NEG,
    },
    "goalie.perception.params.FieldParams": {
        "downsample": POS_INT,
        "hue_min": NON_NEG,
        "hue_max": NON_NEG,
        "saturation_min": NON_NEG,
        "value_min": NON_NEG,
        "column_gap_px": NON_NEG,
        "median_columns": POS_INT,
        "min_green_fraction": PROB,
    },
    "goalie.perception.params.IpmParams": {
        "m_per_px": NON_NEG,
        "max_distance_m": NON_NEG,
        "min_distance_m": NON_NEG,
        "margin_m": NON_NEG,
    },
    "goalie.perception.params.CornerParams": {
        "white_value_min": NON_NEG,
        "white_saturation_max": NON_NEG,
        "defect_depth_m": NON_NEG,
        "extra_candidates": NON_NEG,
        "merge_radius_m": NON_NEG,
        "candidate_merge_m": NON_NEG,
        "square_half_m": NON_NEG,
        "square_min_valid": NON_NEG,
        "nested_square_scales": NON_NEG,
        "nested_min_valid": NON_NEG,
        "arm_min_m": NON_NEG,
        "post_margin_m": NON_NEG,
        "post_t_distance_m": NON_NEG,
        "ball_margin_m": NON_NEG,
        "min_run_m": NON_NEG,
        "max_run_m": NON_NEG,
        "angle_tolerance_rad": NON_NEG,
        "x_angle_tolerance_rad": NON_NEG,
        "sigma_m": NON_NEG,
        "sigma_per_m": NON_NEG,
    },
    "goalie.perception.params.PostParams": {
        "yellow_hue_min": NON_NEG,
        "yellow_hue_max": NON_NEG,
        "yellow_saturation_min": NON_NEG,
        "max_distance_m": NON_NEG,
        "sigma_m": NON_NEG,
        "sigma_per_m": NON_NEG,
    },
    "goalie.perception.params.BallParams": {
        "dark_value_max": NON_NEG,
        "dark_saturation_max": NON_NEG,
        "orange_hue_min": NON_NEG,
        "orange_hue_max": NON_NEG,
        "orange_saturation_min": NON_NEG,
        "radius_ratio_min": NON_NEG,
        "radius_ratio_max": NON_NEG,
        "min_confidence": NON_NEG,
        "max_distance_m": NON_NEG,
        "max_candidates": POS_INT,
        "sigma_m": NON_NEG,
        "sigma_per_m": NON_NEG,
        "cnn_min_confidence": PROB,
        "cnn_max_candidates": POS_INT,
        "cnn_max_candidates_lower": POS_INT,
        "cnn_min_confidence_lower": PROB,
        "max_balls": POS_INT,
    },
    "goalie.perception.params.BallSearchParams": {
        "radii_px": NON_NEG,
        "min_contrast": NON_NEG,
        "proposals_per_radius": POS_INT,
        "nms_fraction": PROB,
        "radius_factors": NON_NEG,
        "min_confidence": NON_NEG,
        "max_balls": POS_INT,
        "cnn_min_confidence": PROB,
        "cnn_proposals_per_radius": POS_INT,
    },
    "goalie.perception.calibration.IntrinsicsParams": {
        "width": POS_INT,
        "height": POS_INT,
        "fx": NON_NEG,
        "fy": NON_NEG,
        "cx": NON_NEG,
        "cy": NON_NEG,
    },
    "goalie.modeling.ball_filter.BallFilterParams": {
        "decel_m_s2": NON_NEG,
        "rolling_accel_noise_m2_s3": NON_NEG,
        "resting_pos_noise_m2_s": NON_NEG,
        "resting_vel_sigma_m_s": NON_NEG,
        "kick_sigma_m_s": NON_NEG,
        "p_rest_to_roll": NON_NEG,
        "p_roll_to_rest": NON_NEG,
        "p_roll_to_rest_fast": NON_NEG,
        "stop_speed_m_s": NON_NEG,
        "reference_cycle_s": NON_NEG,
        "gate_chi2": NON_NEG,
        "reinit_after_outliers": NON_NEG,
        "reinit_cluster_m": NON_NEG,
        "valid_age_s": NON_NEG,
        "restart_age_s": NON_NEG,
        "forget_age_s": NON_NEG,
        "confirm_percepts": between(1, 10),
        "max_position_std_m": NON_NEG,
        "init_speed_sigma_m_s": NON_NEG,
        "min_measurement_sigma_m": NON_NEG,
        "odometry_trans_noise": NON_NEG,
        "odometry_rot_noise": NON_NEG,
        "odometry_history_s": NON_NEG,
        "resting_probability": PROB,
        "max_abs_value": NON_NEG,
        "kick_refit_percepts": between(0, 30),
        "kick_time_spread_speed_m_s": between(0.0, 20.0),
        "kick_glr_nats": NON_NEG,
    },
    "goalie.modeling.localization.params.LocalizationParams": {
        "num_particles": POS_INT,
        "min_particles": POS_INT,
        "kld_epsilon": NON_NEG,
        "kld_z": NON_NEG,
        "kld_bin_m": NON_NEG,
        "kld_bin_rad": NON_NEG,
        "outlier_prob": PROB,
        "orientation_outlier_prob": PROB,
        "post_side_mismatch_factor": NON_NEG,
        "gate_chi2": NON_NEG,
        "initial_likelihood": NON_NEG,
        "alpha_slow": NON_NEG,
        "alpha_fast": NON_NEG,
        "reset_ratio_threshold": NON_NEG,
        "max_inject_fraction": PROB,
        "candidates_per_injected": POS_INT,
        "min_percepts_for_reset": NON_NEG,
        "reset_min_gain": NON_NEG,
        "resample_neff_fraction": PROB,
        "start_sigma_xy_m": NON_NEG,
        "start_sigma_theta_rad": NON_NEG,
        "return_from_penalty_dx_m": NON_NEG,
        "region_sigma_theta_rad": NON_NEG,
        "own_half_margin_m": NON_NEG,
        "outside_half_weight": NON_NEG,
        "max_percept_age_s": NON_NEG,
        "getup_sigma_xy_m": NON_NEG,
        "getup_sigma_theta_rad": NON_NEG,
        "fallen_motion_scale": NON_NEG,
        "max_odometry_step_m": NON_NEG,
        "max_odometry_step_rad": NON_NEG,
        "mode_cell_m": NON_NEG,
        "mode_cell_rad": NON_NEG,
        "mode_radius_m": NON_NEG,
        "mode_radius_rad": NON_NEG,
        "confident_max_std_m": NON_NEG,
        "confident_max_std_rad": NON_NEG,
        "confident_min_mode_weight": NON_NEG,
        "confident_min_ratio": NON_NEG,
        "placement_mix_fraction": PROB,
        "placement_keep_m": NON_NEG,
        "striker_start_behind_m": NON_NEG,
    },
    "goalie.modeling.localization.observations.PerceptModelParams": {
        "min_range_m": NON_NEG,
        "max_range_m": NON_NEG,
        "min_sigma_m": NON_NEG,
        "min_sigma_per_m": NON_NEG,
        "rel_sigma_floor": NON_NEG,
        "bearing_sigma_floor_rad": NON_NEG,
        "orientation_sigma_rad": NON_NEG,
        "sigma_scale": NON_NEG,
        "max_observations": POS_INT,
    },
    "goalie.modeling.localization.models.MotionModelParams": {
        "trans_sigma_per_m": NON_NEG,
        "trans_sigma_per_rad": NON_NEG,
        "rot_sigma_per_rad": NON_NEG,
        "rot_sigma_per_m": NON_NEG,
        "diffusion_xy_m_per_sqrt_s": NON_NEG,
        "diffusion_theta_rad_per_sqrt_s": NON_NEG,
    },
    "goalie.modeling.shot_prediction.ShotPredictionParams": {
        "decel_m_s2": NON_NEG,
        "min_speed_m_s": NON_NEG,
        "min_std_m": NON_NEG,
        "max_std_m": NON_NEG,
    },
    "goalie.modeling.team_ball.TeamBallParams": {
        "max_age_s": NON_NEG,
        "decel_m_s2": NON_NEG,
        "position_std_m": NON_NEG,
    },
    "goalie.motion.params.MotionParams": {
        "max_vx_m_s": NON_NEG,
        "max_vy_m_s": NON_NEG,
        "max_vtheta_rad_s": NON_NEG,
        "accel_m_s2": NON_NEG,
        "stand_knee_rad": NON_NEG,
    },
    "goalie.behavior.keeper.parameters.KeeperParams": {
        "camera_height_m": POSITIVE,
        "cover_half_width_m": POSITIVE,
        "min_from_goal_line_m": NON_NEG,
        "goal_area_margin_m": NON_NEG,
        "home_offset_m": NON_NEG,
        "penalty_stance_m": NON_NEG,
        "penalty_mark_radius_m": NON_NEG,
        "in_position_m": NON_NEG,
        "in_position_rad": NON_NEG,
        "still_within_m": NON_NEG,
        "still_within_rad": NON_NEG,
        "penalty_still_within_m": NON_NEG,
        "displaced_m": NON_NEG,
        "walk_gain_per_s": NON_NEG,
        "turn_gain_per_s": NON_NEG,
        "face_target_beyond_m": NON_NEG,
        "ball_slow_m_s": NON_NEG,
        "ball_near_m": NON_NEG,
        "ball_at_feet_m": NON_NEG,
        "kick_range_m": NON_NEG,
        "ball_cleared_m": NON_NEG,
        "area_margin_m": NON_NEG,
        "kick_ball_x_m": NON_NEG,
        "kick_tol_x_m": NON_NEG,
        "kick_tol_y_m": NON_NEG,
        "kick_tol_rad": NON_NEG,
        "clear_timeout_s": NON_NEG,
        "ball_memory_s": NON_NEG,
        "blind_spot_max_speed_m_s": NON_NEG,
        "blind_spot_m": NON_NEG,
        "goal_memory_s": NON_NEG,
        "pose_std_max_m": NON_NEG,
        "goal_sure_std_m": NON_NEG,
        "goal_landmark_radius_m": NON_NEG,
        "shot_min_track_s": NON_NEG,
        "shot_seen_within_s": NON_NEG,
        "shot_min_speed_m_s": NON_NEG,
        "shot_max_jump_m": NON_NEG,
        "hold_s": NON_NEG,
        "scan_yaw_rad": NON_NEG,
        "scan_period_s": POSITIVE,
        "scan_pitch_rad": NON_NEG,
        "ball_scan_side_yaw_rad": between(0.0, 2.09),
        "ball_scan_dwell_s": between(0.01, 2.0),
        "landmark_scan_pitch_rad": NON_NEG,
        "ball_lead_s": NON_NEG,
        "set_play_distance_m": NON_NEG,
    },
    "goalie.behavior.penalty_keeper.PenaltyKeeperParams": {
        "touch_move_m": NON_NEG,
        "touch_speed_m_s": NON_NEG,
    },
    "goalie.behavior.penalty_striker.PenaltyStrikerParams": {
        "aim_inside_post_m": NON_NEG,
        "tol_x_m": NON_NEG,
        "tol_y_m": NON_NEG,
        "tol_rad": NON_NEG,
        "approach_gain_per_s": NON_NEG,
        "max_speed_m_s": NON_NEG,
        "kick_timeout_s": NON_NEG,
    },
    "goalie.net.params.GameControllerParams": {
        "team_number": NON_NEG,
        "player_number": NON_NEG,
        "port": PORT,
        "return_port": PORT,
        "return_period_s": POSITIVE,
        "silence_timeout_s": NON_NEG,
        "resync_after_stale": NON_NEG,
        "max_datagrams_per_poll": POS_INT,
    },
    "goalie.net.params.TeamCommParams": {
        "port_base": PORT,
        "bind_port": PORT,
        "destination_port": PORT,
        "max_payload_bytes": NON_NEG,
        "min_interval_s": NON_NEG,
        "budget_reserve": NON_NEG,
        "half_duration_s": NON_NEG,
        "time_margin_s": NON_NEG,
        "keep_s": NON_NEG,
    },
    "goalie.net.params.BuiltinParams": {
        "version": NON_NEG,
        "send_period_s": POSITIVE,
        "opponent_team_number": NON_NEG,
        "message_budget": NON_NEG,
        "players_per_team": NON_NEG,
    },
    "goalie.behavior.policies.naodevils.NaoDevilsParams": {
        "seen_within_s": NON_NEG,
        "max_closest_approach_m": NON_NEG,
        "post_margin_m": NON_NEG,
        "min_speed_m_s": NON_NEG,
        "block_radius_m": NON_NEG,
        "block_radius_shootout_m": NON_NEG,
        "min_block_interval_s": NON_NEG,
    },
    "goalie.behavior.policies.oracle.OracleParams": {
        "decel_m_s2": NON_NEG,
        "ball_radius_m": NON_NEG,
        "min_margin_m": NON_NEG,
        "lead_s": NON_NEG,
    },
    # ours.OursParams: its own PARAM_BOUNDS (the search ranges of `goalie tune`), checked on load.
    "goalie.behavior.policies.runswift.RunswiftParams": {
        "dive_max_line_distance_m": NON_NEG,
        "dive_max_heading_rad": NON_NEG,
        "dive_box_m": NON_NEG,
        "approach_distance_m": NON_NEG,
        "track_inside_posts_m": NON_NEG,
        "track_off_line_m": NON_NEG,
    },
    "goalie.behavior.policies.hulks.HulksParams": {
        "jump_max_distance_m": NON_NEG,
        "jump_min_approach_m_s": NON_NEG,
        "stance_radius_m": NON_NEG,
        "jump_radius_m": NON_NEG,
        "intercept_max_distance_m": NON_NEG,
        "intercept_min_speed_m_s": NON_NEG,
        "intercept_max_offset_m": NON_NEG,
    },
    "goalie.behavior.policies.thesis.ThesisParams": {
        "decel_m_s2": NON_NEG,
        "stride_frames": NON_NEG,
        "ball_radius_m": NON_NEG,
    },
    "goalie.behavior.policies.bhuman.BHumanParams": {
        "min_time_s": NON_NEG,
        "max_time_s": NON_NEG,
        "seen_within_s": NON_NEG,
        "max_ball_distance_m": NON_NEG,
        "stand_radius_m": NON_NEG,
        "walk_radius_m": NON_NEG,
        "walk_radius_time_s": NON_NEG,
        "genuflect_radius_m": NON_NEG,
        "jump_radius_m": NON_NEG,
        "ball_radius_m": NON_NEG,
        "min_jump_time_s": NON_NEG,
        "prepare_s": NON_NEG,
        "decel_m_s2": NON_NEG,
    },
}

Check = tuple[Callable[[Any], bool], str]
CHECKS: dict[str, tuple[Check, ...]] = {
    "goalie.sim.params.SimParams": (
        (
            lambda p: p.cycle_steps % p.motion_steps == 0,
            "cycle_steps must be a multiple of motion_steps (motion ticks per cycle)",
        ),
    ),
    "goalie.modeling.localization.params.LocalizationParams": (
        (lambda p: p.min_particles <= p.num_particles, "min_particles must be <= num_particles"),
    ),
}


def class_key(cls: type) -> str:
    return f"{cls.__module__}.{cls.__qualname__}"


def declared_range(cls: type, f: dataclasses.Field[Any]) -> Range | None:
    """The field's range: its metadata's, else the table's; None if none is declared."""
    r = f.metadata.get("range") if f.metadata else None
    if isinstance(r, Range):
        return r
    return RANGES.get(class_key(cls), {}).get(f.name)


def range_error(r: Range, value: Any) -> str | None:
    """Why `value` (a number or a tuple of numbers) is outside `r`; None if inside or not a
    number."""
    vals = value if isinstance(value, tuple) else (value,)
    for v in vals:
        if isinstance(v, bool) or not isinstance(v, int | float):
            continue
        if not r.contains(v):
            return f"must be {r.describe()}, got {value!r}"
    return None
