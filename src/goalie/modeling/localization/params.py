"""The localization's parameters (`localization.toml`), per-cycle inputs and debug output.

Symmetry. The field is point-symmetric: (x, y, theta) and (-x, -y, theta + pi) explain every
percept equally (post sides included). The keeper resolves it by what it knows, not by what it
sees:
- it is (re)started from a known pose or region in its own half (`reset`, `reset_region`);
- as the goalkeeper it never plays in the opponent half, so particles beyond the halfway line
  (plus `own_half_margin_m`) are down-weighted by `outside_half_weight` at each sensor update,
  and injected poses are only drawn inside the own half. A mirror hypothesis can therefore
  neither be created nor survive; tracking keeps the right one;
- the game state places it: a robot coming back from a penalty enters at the touchline of its
  own half level with the own penalty mark, +/- `return_from_penalty_dx_m` (B-Human's
  `returnFromPenalty` zones), facing into the field, either touchline (the percepts decide
  which); in the penalty shoot-out the keeper starts on its goal line; at `initial` the robot
  stands on a touchline of its own half. Each of these resets the particles to that region.
  While penalized no sensor update is made (the robot is off the field).
When the game state says we are not the goalkeeper, the own-half rule is dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.fast_init import fast_init
from goalie.geometry.frames import Pose2D
from goalie.modeling.localization.models import MotionModelParams
from goalie.modeling.localization.observations import PerceptModelParams
from goalie.representations.game import GameState
from goalie.representations.perception import Percepts

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class LocalizationParams:
    """Parameters of `MonteCarloLocalization` (config/localization.toml). SI units."""

    num_particles: int
    """Particles after a reset, and the most the filter ever keeps."""
    min_particles: int
    """The fewest the filter keeps (KLD-sampling: a compact cloud needs few)."""
    kld_epsilon: float
    """KLD-sampling: the bound on the divergence of the particle approximation."""
    kld_z: float
    """KLD-sampling: normal quantile of the probability that the bound holds (2.33: 99 %)."""
    kld_bin_m: float
    """KLD-sampling histogram cell, metres (x and y)."""
    kld_bin_rad: float
    """KLD-sampling histogram cell, radians."""
    percepts: PerceptModelParams
    motion: MotionModelParams
    outlier_prob: float
    """Clutter floor of each percept's likelihood, 0..1."""
    orientation_outlier_prob: float
    """Floor of the orientation part of a corner's likelihood, 0..1."""
    post_side_mismatch_factor: float
    """Likelihood factor of a post percept whose side disagrees with the associated post."""
    gate_chi2: float
    """A percept whose best association has a larger chi^2 counts as clutter."""
    initial_likelihood: float
    """w_slow and w_fast after a reset: the average per-percept likelihood of a well-localized
    robot (a cloud that fits worse than threshold x this injects poses at once)."""
    alpha_slow: float
    """Rate of the long-term likelihood average w_slow, per update with percepts."""
    alpha_fast: float
    """Rate of the short-term likelihood average w_fast."""
    reset_ratio_threshold: float
    """Poses are injected while w_fast / w_slow is below this."""
    max_inject_fraction: float
    """At most this share of the particles is replaced in one cycle."""
    candidates_per_injected: int
    """Sensor resetting draws this many candidate poses per injected one and keeps the best."""
    min_percepts_for_reset: int
    """Sensor resetting needs at least this many percepts in the cycle (one percept constrains
    a pose too little, and a lone false corner must not relocate the keeper)."""
    reset_min_gain: float
    """A candidate must explain the cycle's percepts this many times better than the particles
    do on average (geometric mean over the weighted particles)."""
    resample_neff_fraction: float
    """Resample when the effective sample size falls below this share of the particles."""
    start_sigma_xy_m: float
    """Spread around a known start pose."""
    start_sigma_theta_rad: float
    touchline_x_range_m: tuple[float, float]
    """x range (field frame) of the touchline start region at `initial`, own half."""
    return_from_penalty_dx_m: float
    """Half length of the return-from-penalty region along the touchline around the own
    penalty mark's x (B-Human GlobalTeammatesTracker: 700 mm)."""
    region_sigma_theta_rad: float
    """Heading spread of a region start (facing into the field)."""
    own_half_margin_m: float
    """The goalkeeper's allowed region ends this far beyond the halfway line."""
    outside_half_weight: float
    """Weight factor per sensor update for a goalkeeper particle outside its allowed region."""
    max_percept_age_s: float
    """Percepts older than this (exposure time vs cycle time) are dropped; younger ones are
    moved into the current robot frame by the odometry since their exposure."""
    getup_sigma_xy_m: float
    """Position noise added when the robot gets up after a fall or dive."""
    getup_sigma_theta_rad: float
    fallen_motion_scale: float
    """The motion noise is multiplied by this while the robot lies on the ground."""
    max_odometry_step_m: float
    """An odometry delta larger than this in one cycle is rejected as a jump."""
    max_odometry_step_rad: float
    mode_cell_m: float
    """Grid cell of the mode search."""
    mode_cell_rad: float
    mode_radius_m: float
    """Neighbourhood of the mode's mean-shift refinement."""
    mode_radius_rad: float
    confident_max_std_m: float
    """Confident only if the mode's position std (sqrt of the covariance trace) is below."""
    confident_max_std_rad: float
    confident_min_mode_weight: float
    """... and the mode carries at least this share of the weight ..."""
    confident_min_ratio: float
    """... and w_fast / w_slow is at least this (not lost)."""
    placement_mix_fraction: float = 0.2
    """A placement by the game (initial, the shoot-out) that the confident estimate already
    agrees with replaces only this share of the particles by the placement region (the rest
    keeps tracking: no jump of the reported pose); otherwise all of them."""
    placement_keep_m: float = 1.0
    """The estimate agrees with a shoot-out placement pose within this distance, metres."""
    striker_start_behind_m: float = 1.0
    """Shoot-out striker placement: this far behind the ball on the opponent's penalty mark."""


@fast_init
@dataclass(frozen=True)
class LocalizationInputs:
    """What the filter needs each cycle."""

    time_s: float
    """Cycle time, seconds."""
    odometry: Pose2D
    """Accumulated odometry pose (metres, radians); deltas are taken here."""
    percepts: Percepts
    fallen: bool = False
    """The robot lies on the ground: no sensor update, larger motion noise."""
    game: GameState | None = None
    """None: no controller; the robot is assumed to be the goalkeeper, playing."""


@dataclass(frozen=True)
class LocalizationDebug:
    """Filter internals for plots and benchmarks (not read by other modules)."""

    particles: F64
    weights: F64
    w_slow: float
    w_fast: float
    injected: int
    observations: int
    mode_weight: float
