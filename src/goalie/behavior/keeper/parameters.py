"""The keeper behaviour's parameters (`keeper.toml`) and its per-cycle inputs."""

from __future__ import annotations

from dataclasses import dataclass

from goalie.fast_init import fast_init
from goalie.representations.game import DEFAULT_PLAYING, GameState
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction
from goalie.representations.motion import MotionReach, MotionStatus
from goalie.representations.perception import Percepts


@dataclass(frozen=True)
class KeeperParams:
    """Parameters of the keeper behaviour (config `keeper.toml`). Metres, seconds, radians."""

    camera_height_m: float
    """Upper camera height when standing, for head angles."""
    # positioning
    cover_half_width_m: float
    """B-Human: the post-to-post angle seen from the ball spans 2 x this around the keeper."""
    min_from_goal_line_m: float
    goal_area_margin_m: float
    """The keeper stays at least this far inside the goal-area line."""
    home_offset_m: float
    penalty_stance_m: float
    """A ball resting on the own penalty mark (their penalty kick): stand this far in front of
    the goal line's centre (the rules' place; it also leaves the most time to see the shot)."""
    penalty_mark_radius_m: float
    """... a ball at rest within this of the mark, metres."""
    """Waiting position in front of the goal centre when the ball is unknown."""
    in_position_m: float
    in_position_rad: float
    still_within_m: float
    """Nearer than this to where it should stand (and within `still_within_rad` of its heading)
    the keeper stands instead of stepping: a standing NAO starts a dive at once, a walking one
    first finishes its step (the dynamic body's reach from a walk), metres."""
    still_within_rad: float
    penalty_still_within_m: float
    """The same in the penalty stance: the rules hold the keeper's feet still until the ball is
    touched, and a walk back to the line that the kick interrupts costs the dive, metres."""
    displaced_m: float
    """Farther than this from its position while defending: reposition."""
    walk_gain_per_s: float
    turn_gain_per_s: float
    face_target_beyond_m: float
    """Walking farther than this, the keeper faces where it goes."""
    # ball predicates
    ball_slow_m_s: float
    """A ball slower than this is not a shot (it can be played)."""
    ball_near_m: float
    ball_at_feet_m: float
    kick_range_m: float
    ball_cleared_m: float
    area_margin_m: float
    """The ball must be this far inside the penalty area for the keeper to go for it."""
    # clearing
    kick_ball_x_m: float
    """Ball position in the robot frame for the kick (in front of the right foot)."""
    kick_ball_y_m: float
    kick_tol_x_m: float
    kick_tol_y_m: float
    kick_tol_rad: float
    clear_timeout_s: float
    ball_memory_s: float
    """Near the feet the ball is below the upper camera's view (the vision reads the upper
    camera only; the oracle percepts also see through the lower one): clearing goes on from
    its last seen position this long."""
    blind_spot_max_speed_m_s: float
    """A ball that vanished in the blind spot faster than this was a shot passing by, not a
    ball waiting at the feet to be cleared, m/s."""
    blind_spot_m: float
    """A ball lost closer than this to the feet is below the camera's view, not gone."""
    # localization
    goal_memory_s: float
    """The goal counts as found this long after a goal landmark was seen."""
    pose_std_max_m: float
    """Localization is weak beyond this position standard deviation."""
    goal_sure_std_m: float
    """Below this position standard deviation the goal's place is known without seeing it."""
    goal_landmark_radius_m: float
    """A landmark percept within this of an own-goal feature (via the pose) is 'goal seen'."""
    # save
    shot_min_track_s: float
    """A ball counts as in play only when tracked continuously this long (a fresh track's
    velocity is noise) ..."""
    shot_seen_within_s: float
    """... seen this recently (B-Human: 100 ms) ..."""
    shot_min_speed_m_s: float
    """... and rolling at least this fast towards the own goal."""
    shot_max_jump_m: float
    """A model moving more than this in one cycle restarts the tracking time."""
    hold_s: float
    """Stay on the ground this long after a save (thesis §5.2)."""
    # head
    scan_yaw_rad: float
    scan_period_s: float
    scan_pitch_rad: float
    ball_scan_side_yaw_rad: float
    """The ball search's side fixations, yaw left and right of ahead, rad."""
    ball_scan_dwell_s: float
    """The ball search holds the head still this long at each fixation, s."""
    landmark_scan_pitch_rad: float
    ball_lead_s: float
    """Track the ball where it will be this much later."""
    # game rules
    set_play_distance_m: float = 0.75
    """During the other team's set play stay at least this far from the ball (SPL rules)."""


@fast_init
@dataclass(frozen=True)
class KeeperInputs:
    """Everything the keeper behaviour reads in one cycle."""

    time_s: float
    ball: BallModel
    pose: RobotPoseEstimate
    shot: ShotPrediction
    percepts: Percepts
    motion: MotionStatus
    game: GameState = DEFAULT_PLAYING
    fallen: bool = False
    """From the robot port (sensor frame)."""
    motions: tuple[MotionReach, ...] = ()
    decision_latency_s: float = 0.0
    """From the sensor frame: how long until a request made now acts, s."""
    frame_period_s: float = 0.0
    """From the sensor frame: how long until the next decision, s (0: unknown)."""
