"""The goalkeeper's behaviour: the thesis's state machine (§5.1.1.1) in the framework of
`behavior/framework.py`, the save sequence of §5.2, getting up, head control, positioning, and
the game states the GameController drives.

Options (components) and their states:

- ``GameControl`` (root, `behavior/game_control.py`): every state and sub-state of both
  protocols (initial, ready, set, playing, finished, penalized, HSL stopped, timeout, set plays,
  the shoot-out's penalty keeper and striker), chosen by common transitions on the `GameState`.
- ``Keeper`` (playing), the thesis's diagram plus what a game needs::

    [start] => SeekingGoal
    SeekingGoal     --goalFound-->   Positioning
    Positioning     --inPosition-->  SeekingBall
    Positioning     --goalLost-->    SeekingGoal
    SeekingBall     --ballFound-->   Defending
    Defending       --ballAtFeet-->  ClearingBall
    Defending       --ballNear-->    MovingToTheBall
    Defending       --ballLost-->    SeekingBall
    MovingToTheBall --ballNear-->    ClearingBall     (near enough to kick)
    MovingToTheBall --ballLost-->    SeekingBall
    ClearingBall    --ballCleared--> SeekingGoal
  added (§5.2 save sequence and game needs):
    Positioning / Defending / MovingToTheBall --shotIncoming--> Saving
    Saving   --savedDown--> Holding   --holdOver--> GettingUp
    Saving   --savedStanding--> Defending                       (squat: no fall)
    GettingUp --upAndBallAtFeet--> ClearingBall   --upright--> SeekingGoal (back to the goal
              centre by localization through Positioning)
    any thesis state --fallen--> GettingUp
    Defending / SeekingBall --displaced--> Positioning;  Defending --goalLost--> SeekingGoal
    MovingToTheBall --ballEscaped--> Positioning;  ClearingBall --clearTimeout--> SeekingGoal
    MovingToTheBall / ClearingBall --theirSetPlay--> Positioning (the other team's set play)
- ``ClearBall`` (called by ClearingBall): approach -> kick -> kicked (target).
- ``PenaltyKeeper`` / ``PenaltyStriker`` (shoot-out, their penalty kick): `game_control.py`,
  decisions in `penalty_keeper.py` / `penalty_striker.py`.

Order of evaluation (first true wins): fallen, then shotIncoming, then the thesis's transitions
in its order, then the added ones. shotIncoming also needs a ball in play (tracked without
jumps for `shot_min_track_s`, seen within `shot_seen_within_s`, rolling towards the goal) and
the keeper inside its penalty area, whatever the policy says. Near the feet the ball is below
the upper camera (the simulated keeper has no lower camera), so a ball lost there is kept at
its last seen position for `ball_memory_s` (ballFound / ballAtFeet / clearing use it).

The thesis uses one name, ballNear, for two different distances; here Defending --ballNear-->
means "a slow ball inside the penalty area close enough to go for" (`ball_near_m`) and
MovingToTheBall --ballNear--> "close enough to line up the kick" (`kick_range_m`).

Behaviour never imports motion or the simulator: motions' reaches come in through
`KeeperInputs.motions`, the defence decision from a `DefencePolicy` handed to the constructor."""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as dc_field

from goalie.behavior import head as headctl
from goalie.behavior.defence_policy import DefenceInputs, DefencePolicy
from goalie.behavior.framework import (
    Activation,
    ActivationRecord,
    Engine,
    Option,
    State,
    Timing,
    Transition,
    trace_strings,
)
from goalie.behavior.game_control import (
    game_control_option,
    penalty_keeper_option,
    penalty_striker_option,
)
from goalie.behavior.penalty_keeper import PenaltyKeeperParams
from goalie.behavior.penalty_striker import PenaltyStrikerParams
from goalie.behavior.positioning import bisector_position, facing, home_position
from goalie.fast_init import fast_init
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.geometry.kinematics import NaoDimensions
from goalie.representations.behavior import (
    DEFENCE_MOTIONS,
    BehaviorOutput,
    DefenceDecision,
    HeadRequest,
    MotionKind,
    MotionRequest,
    WalkRequest,
)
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
    """Waiting position in front of the goal centre when the ball is unknown."""
    in_position_m: float
    in_position_rad: float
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
    blind_spot_max_speed_m_s: float
    """A ball that vanished in the blind spot faster than this was a shot passing by, not a
    ball waiting at the feet to be cleared, m/s."""
    """Near the feet the ball is below the upper camera's view (the simulated keeper has no
    lower camera): clearing goes on from its last seen position (moved by odometry) this long."""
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


@dataclass
class KeeperContext:
    """The per-cycle world of the options: inputs, memory, outputs."""

    inp: KeeperInputs
    params: KeeperParams
    field: FieldGeometry
    robot: NaoDimensions
    policy: DefencePolicy
    goal_seen_s: float = -math.inf
    ball_memory: FieldXY | None = None
    ball_memory_s: float = -math.inf
    ball_tracked_since_s: float = math.inf
    ball_memory_speed_m_s: float = 0.0
    """Ball speed when last seen: a ball that vanished fast (a shot into the camera's blind
    spot at the feet) is not waiting there to be cleared."""
    motion: MotionRequest = dc_field(default_factory=MotionRequest)
    head: HeadRequest = dc_field(default_factory=lambda: HeadRequest(0.0, 0.3))
    head_skill: str = "look_ahead"
    """The head-control skill that set `head` (recorded last in the trace)."""
    save_motion: MotionKind = "stand"
    last_save_s: float = -math.inf
    """When the keeper last started a defence motion (a policy's lockouts), seconds."""
    _decision: DefenceDecision | None = None
    last_decision: DefenceDecision = dc_field(default_factory=lambda: DefenceDecision("none"))
    penalty: PenaltyKeeperParams = dc_field(default_factory=lambda: _default_penalty()[0])
    striker: PenaltyStrikerParams = dc_field(default_factory=lambda: _default_penalty()[1])
    keep_off_ball_m: float = 0.0
    """The other team takes a set play: stay this far from the ball, never play it (0: no)."""
    stay_home: bool = False
    """The other team's goal kick / penalty kick: wait in the goal."""

    @property
    def set_play_distance_m(self) -> float:
        return self.params.set_play_distance_m

    # --- derived -----------------------------------------------------------------------------
    @property
    def me(self) -> Pose2D:
        return self.inp.pose.pose

    @property
    def t(self) -> float:
        return self.inp.time_s

    @property
    def fallen(self) -> bool:
        return self.inp.fallen or self.inp.motion.fallen

    @property
    def pose_std_m(self) -> float:
        c = self.inp.pose.covariance
        v = c[0][0] + c[1][1]
        return math.sqrt(v) if v >= 0 else math.inf

    @property
    def localized(self) -> bool:
        return self.inp.pose.confident and self.pose_std_m <= self.params.pose_std_max_m

    @property
    def ball(self) -> BallModel:
        return self.inp.ball

    @property
    def ball_dist(self) -> float:
        b = self.inp.ball
        return math.hypot(b.position.x, b.position.y) if b.valid else math.inf

    @property
    def ball_speed(self) -> float:
        v = self.inp.ball.velocity
        return math.hypot(v[0], v[1])

    def ball_in_area(self, margin_m: float) -> bool:
        """The ball is inside the own penalty area by at least margin_m (and in the field)."""
        b = self.inp.ball
        f = self.field
        return (
            b.valid
            and b.field_position.x > f.own_goal_line_x + margin_m
            and f.in_own_penalty_area(b.field_position, -margin_m)
        )

    def ball_for_kick(self) -> FieldXY | None:
        """The ball's field position for clearing: the model's if seen just now, else the last
        seen position for `ball_memory_s`; None when unknown."""
        b = self.inp.ball
        if b.valid and self.t - b.time_last_seen_s < 0.2:
            return b.field_position
        if (
            self.ball_memory is not None
            and self.t - self.ball_memory_s <= self.params.ball_memory_s
        ):
            return self.ball_memory
        return None

    def ball_hidden_near(self) -> bool:
        """The model lost the ball, but it was last seen where the camera cannot see (just in
        front of the feet) within `ball_memory_s`: it is still there."""
        if self.inp.ball.valid or self.ball_memory is None:
            return False
        if self.t - self.ball_memory_s > self.params.ball_memory_s:
            return False
        return self.me.position.dist(self.ball_memory) <= self.params.blind_spot_m

    def keeper_in_area(self) -> bool:
        return self.field.in_own_penalty_area(self.me.position, 0.1)

    def decision(self) -> DefenceDecision:
        """The defence policy's decision this cycle (asked once per cycle, when needed)."""
        if self._decision is None:
            i = self.inp
            self._decision = self.policy.decide(
                DefenceInputs(
                    time_s=i.time_s,
                    ball=i.ball,
                    shot=i.shot,
                    pose=i.pose,
                    percepts=i.percepts,
                    motions=i.motions,
                    in_own_penalty_area=self.keeper_in_area(),
                    penalty_shootout=i.game.game_phase == "penalty_shootout",
                    motion=i.motion,
                    last_save_s=self.last_save_s,
                )
            )
            self.last_decision = self._decision
        return self._decision

    def target_position(self) -> Pose2D:
        """Where the keeper should stand now (bisector rule or home), facing the ball; during
        the other team's set play never nearer the ball than the legal distance."""
        p = self.params
        if self.stay_home:
            h = home_position(self.field, p.home_offset_m)
            return Pose2D(h.x, h.y, facing(h, self.ball.field_position) if self.ball.valid else 0.0)
        if self.ball.valid and self.keep_off_ball_m > 0.0:
            return _keep_off(self, self.keep_off_ball_m)
        if self.ball.valid:
            xy = bisector_position(
                self.field,
                self.ball.field_position,
                p.cover_half_width_m,
                p.min_from_goal_line_m,
                p.goal_area_margin_m,
            )
            return Pose2D(xy.x, xy.y, facing(xy, self.ball.field_position))
        h = home_position(self.field, p.home_offset_m)
        return Pose2D(h.x, h.y, 0.0)

    # --- skills (set outputs) -------------------------------------------------------------------
    def walk_to(self, target: Pose2D) -> None:
        p = self.params
        me = self.me
        r = me.to_robot(target.position)
        d = math.hypot(r.x, r.y)
        heading = target.theta
        if d > p.face_target_beyond_m:
            # Far away: face where it goes, unless that means walking backwards into the goal.
            heading = facing(me.position, target.position)
        eth = wrap_angle(heading - me.theta)
        self.motion = MotionRequest(
            "walk",
            WalkRequest(p.walk_gain_per_s * r.x, p.walk_gain_per_s * r.y, p.turn_gain_per_s * eth),
        )

    def stand(self) -> None:
        self.motion = MotionRequest("stand")

    def track_ball(self) -> None:
        b = self.ball
        lead = self.params.ball_lead_s
        x = b.position.x + b.velocity[0] * lead
        y = b.position.y + b.velocity[1] * lead
        self.head = headctl.look_at_ground(self.robot, x, y, self.params.camera_height_m)
        self.head_skill = "track_ball"

    def scan_for_ball(self) -> None:
        p = self.params
        self.head_skill = "scan_ball"
        self.head = headctl.scan(
            self.robot, self.t, p.scan_yaw_rad, p.scan_period_s, p.scan_pitch_rad
        )

    def scan_for_landmarks(self, centre_yaw_rad: float = 0.0) -> None:
        p = self.params
        self.head_skill = "scan_landmarks"
        self.head = headctl.scan(
            self.robot,
            self.t,
            p.scan_yaw_rad,
            p.scan_period_s,
            p.landmark_scan_pitch_rad,
            centre_yaw_rad,
        )

    def look_around(self) -> None:
        """Ball if known; landmarks when localization is weak; the ball scan otherwise."""
        if self.ball.valid:
            self.track_ball()
        elif not self.localized:
            self.scan_for_landmarks()
        else:
            self.scan_for_ball()


def _keep_off(c: KeeperContext, distance_m: float) -> Pose2D:
    """The bisector position, moved towards the goal centre until it is `distance_m` from the
    ball (a set play of the other team)."""
    p = c.params
    ball = c.ball.field_position
    xy = bisector_position(
        c.field, ball, p.cover_half_width_m, p.min_from_goal_line_m, p.goal_area_margin_m
    )
    if xy.dist(ball) < distance_m:
        # On the ray from the ball through the home position, at the legal distance, but never
        # behind `min_from_goal_line_m` (if even that is too near, the keeper waits there).
        g = home_position(c.field, p.home_offset_m)
        d = ball.dist(g)
        if d > 1e-9:
            ux, uy = (g.x - ball.x) / d, (g.y - ball.y) / d
            xy = FieldXY(ball.x + ux * distance_m, ball.y + uy * distance_m)
            x_min = c.field.own_goal_line_x + p.min_from_goal_line_m
            if xy.x < x_min and ux < 0.0:
                k = (x_min - ball.x) / ux
                xy = FieldXY(x_min, ball.y + uy * k)
        else:
            xy = g
    return Pose2D(xy.x, xy.y, facing(xy, ball))


_DEFAULTS: tuple[PenaltyKeeperParams, PenaltyStrikerParams] | None = None


def _default_penalty() -> tuple[PenaltyKeeperParams, PenaltyStrikerParams]:
    """The shipped penalty keeper and striker parameters (when the caller passed none)."""
    global _DEFAULTS
    if _DEFAULTS is None:
        from goalie.config import Settings

        s = Settings()
        _DEFAULTS = (
            s.load(PenaltyKeeperParams, "penalty_keeper"),
            s.load(PenaltyStrikerParams, "penalty_striker"),
        )
    return _DEFAULTS


# --- predicates (transitions are written apart from the actions) -------------------------------

Pred = Transition[KeeperContext]


def goal_found(c: KeeperContext, _: Timing) -> bool:
    """Localized, and the own goal (its posts or the penalty-area features) was seen lately, or
    the pose is so certain that the goal's place is known anyway."""
    seen = c.t - c.goal_seen_s <= c.params.goal_memory_s
    return c.localized and (seen or c.pose_std_m <= c.params.goal_sure_std_m)


def goal_lost(c: KeeperContext, _: Timing) -> bool:
    return not c.localized


def in_position(c: KeeperContext, _: Timing) -> bool:
    tgt = c.target_position()
    d = c.me.position.dist(tgt.position)
    return (
        d <= c.params.in_position_m
        and abs(wrap_angle(tgt.theta - c.me.theta)) <= c.params.in_position_rad
    )


def displaced(c: KeeperContext, _: Timing) -> bool:
    return c.me.position.dist(c.target_position().position) > c.params.displaced_m


def ball_found(c: KeeperContext, _: Timing) -> bool:
    return c.ball.valid or c.ball_hidden_near()


def ball_lost(c: KeeperContext, _: Timing) -> bool:
    return not c.ball.valid and not c.ball_hidden_near()


def _playable(c: KeeperContext) -> bool:
    return (
        c.keep_off_ball_m <= 0.0
        and c.ball.valid
        and c.ball_speed < c.params.ball_slow_m_s
        and c.ball_in_area(c.params.area_margin_m)
    )


def _hidden_playable(c: KeeperContext) -> bool:
    m = c.ball_memory
    return (
        c.keep_off_ball_m <= 0.0
        and c.ball_hidden_near()
        and c.ball_memory_speed_m_s < c.params.blind_spot_max_speed_m_s
        and m is not None
        and m.x > c.field.own_goal_line_x + c.params.area_margin_m
        and c.field.in_own_penalty_area(m, -c.params.area_margin_m)
    )


def ball_at_feet(c: KeeperContext, _: Timing) -> bool:
    return (_playable(c) and c.ball_dist <= c.params.ball_at_feet_m) or _hidden_playable(c)


def ball_near(c: KeeperContext, _: Timing) -> bool:
    """Defending: a slow ball in the penalty area close enough to go for."""
    return _playable(c) and c.ball_dist <= c.params.ball_near_m


def ball_near_to_kick(c: KeeperContext, _: Timing) -> bool:
    """MovingToTheBall: close enough to line up the kick."""
    return c.ball.valid and c.ball_dist <= c.params.kick_range_m


def ball_escaped(c: KeeperContext, _: Timing) -> bool:
    """The ball left the penalty area, went far, or is rolling fast: stop going for it."""
    b = c.ball
    return b.valid and (
        not c.ball_in_area(0.0)
        or c.ball_dist > c.params.ball_near_m + 0.5
        or c.ball_speed > 2 * c.params.ball_slow_m_s
    )


def ball_cleared(c: KeeperContext, t: Timing) -> bool:
    pos = c.ball_for_kick()
    if pos is None:
        return t.state_time_s > 1.0
    f = c.field
    inside = pos.x > f.own_goal_line_x and f.in_own_penalty_area(pos, 0.1)
    return c.me.position.dist(pos) > c.params.ball_cleared_m or not inside


def their_set_play(c: KeeperContext, _: Timing) -> bool:
    """The other team takes a set play: hands off the ball (legal distance)."""
    return c.keep_off_ball_m > 0.0


def clear_timeout(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s > c.params.clear_timeout_s


def ball_in_play(c: KeeperContext) -> bool:
    """A shot is on: the ball is tracked, fresh, and rolling towards the own goal."""
    b, p = c.ball, c.params
    return (
        b.valid
        and c.t - b.time_last_seen_s <= p.shot_seen_within_s
        and c.t - c.ball_tracked_since_s >= p.shot_min_track_s
        and c.ball_speed >= p.shot_min_speed_m_s
        and b.field_velocity[0] < 0.0
    )


def shot_incoming(c: KeeperContext, _: Timing) -> bool:
    """The policy wants a defence motion now, for a ball in play, inside the penalty area
    (only the keeper inside its own penalty area may dive, FACTS §4)."""
    if c.fallen or not c.keeper_in_area() or not ball_in_play(c):
        return False
    d = c.decision()
    if d.action in DEFENCE_MOTIONS:
        c.save_motion = d.action
        c.last_save_s = c.t
        return True
    return False


def fallen(c: KeeperContext, _: Timing) -> bool:
    return c.fallen


def saved_down(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and m.done and c.fallen


def saved_standing(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and m.done and not c.fallen and m.active in ("stand", "walk")


def hold_over(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s >= c.params.hold_s


def upright(c: KeeperContext, t: Timing) -> bool:
    m = c.inp.motion
    return t.state_time_s > 0.1 and not c.fallen and m.done


def up_and_ball_at_feet(c: KeeperContext, t: Timing) -> bool:
    near = _playable(c) and c.ball_dist <= c.params.ball_near_m
    return upright(c, t) and (near or _hidden_playable(c))


def aligned_for_kick(c: KeeperContext, _: Timing) -> bool:
    p = c.params
    pos = c.ball_for_kick()
    if pos is None:
        return False
    r = c.me.to_robot(pos)
    err = wrap_angle(clear_direction(c, pos) - c.me.theta)
    return (
        abs(r.x - p.kick_ball_x_m) <= p.kick_tol_x_m
        and abs(r.y - p.kick_ball_y_m) <= p.kick_tol_y_m
        and abs(err) <= p.kick_tol_rad
    )


def kick_done(c: KeeperContext, t: Timing) -> bool:
    return t.state_time_s > 0.2 and c.inp.motion.done


def ball_still_here(c: KeeperContext, t: Timing) -> bool:
    pos = c.ball_for_kick()
    return (
        t.state_time_s > 1.0
        and pos is not None
        and c.me.position.dist(pos) <= c.params.ball_near_m
        and c.field.in_own_penalty_area(pos, 0.0)
    )


def clear_direction(c: KeeperContext, ball: FieldXY | None = None) -> float:
    """Kick away from the own goal centre through the ball (at most 1 rad off the field's x)."""
    g = c.field.own_goal_centre
    b = ball if ball is not None else c.ball.field_position
    a = math.atan2(b.y - g.y, b.x - g.x)
    return max(-1.0, min(1.0, a))


# --- actions -----------------------------------------------------------------------------------

Act = Activation[KeeperContext]


def act_seeking_goal(c: KeeperContext, a: Act) -> None:
    if c.localized:
        # Turn so the goal is comfortably inside the head's yaw range, and look at it.
        g = c.me.to_robot(c.field.own_goal_centre)
        bearing = math.atan2(g.y, g.x)
        limit = 0.75 * c.robot.head_yaw_limit_rad
        if abs(bearing) > limit:
            turn = c.params.turn_gain_per_s * (bearing - math.copysign(limit, bearing))
            c.motion = MotionRequest("walk", WalkRequest(0.0, 0.0, turn))
        else:
            c.stand()
        c.scan_for_landmarks(max(-limit, min(limit, bearing)))
        a.skill("look_for_goal")
    else:
        c.motion = MotionRequest("walk", WalkRequest(0.0, 0.0, 0.4))
        c.scan_for_landmarks()
        a.skill("scan_landmarks")


def act_positioning(c: KeeperContext, a: Act) -> None:
    c.walk_to(c.target_position())
    c.look_around()
    a.skill("walk_to_position")


def act_seeking_ball(c: KeeperContext, a: Act) -> None:
    c.walk_to(c.target_position())
    if c.localized:
        c.scan_for_ball()
    else:
        c.scan_for_landmarks()
    a.skill("scan_ball")


def act_defending(c: KeeperContext, a: Act) -> None:
    if not c.ball.valid and c.ball_memory is not None:
        # Hidden at the feet: look as far down as the head goes, stay.
        r = c.me.to_robot(c.ball_memory)
        c.head = headctl.look_at_ground(c.robot, r.x, r.y, c.params.camera_height_m)
        c.head_skill = "look_at_feet"
        c.stand()
        a.skill("look_at_feet")
        return
    c.track_ball()
    d = c.decision()
    if d.action in ("sidestep", "walk_intercept") and math.isfinite(d.target_y_m):
        gain = c.params.walk_gain_per_s
        tgt = c.target_position()
        eth = wrap_angle(tgt.theta - c.me.theta)
        vx = gain * d.target_x_m if math.isfinite(d.target_x_m) else 0.0
        c.motion = MotionRequest(
            "sidestep" if d.action == "sidestep" else "walk",
            WalkRequest(vx, gain * d.target_y_m, c.params.turn_gain_per_s * eth),
        )
        a.skill(d.action)
    else:
        c.walk_to(c.target_position())
        a.skill("guard")


def act_moving_to_ball(c: KeeperContext, a: Act) -> None:
    b = c.ball.field_position
    h = clear_direction(c)
    back = 0.35
    tgt = FieldXY(b.x - back * math.cos(h), b.y - back * math.sin(h))
    c.walk_to(Pose2D(tgt.x, tgt.y, h))
    c.track_ball()
    a.skill("approach_ball")


def act_clearing(c: KeeperContext, a: Act) -> None:
    a.call(CLEAR_BALL)


def act_saving(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest(c.save_motion)
    if c.ball.valid:
        c.track_ball()
    a.skill(c.save_motion)


def act_holding(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest(c.save_motion)
    if c.ball.valid:
        c.track_ball()
    a.skill("hold")


def act_getting_up(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest("get_up")
    c.look_around()
    a.skill("get_up")


# ClearBall sub-option


def act_approach_kick(c: KeeperContext, a: Act) -> None:
    p = c.params
    b = c.ball_for_kick()
    if b is None:
        c.stand()
        c.scan_for_ball()
        a.skill("scan_ball")
        return
    h = clear_direction(c, b)
    # Robot pose that puts the ball at (kick_ball_x, kick_ball_y) in the robot frame.
    ch, sh = math.cos(h), math.sin(h)
    x = b.x - (ch * p.kick_ball_x_m - sh * p.kick_ball_y_m)
    y = b.y - (sh * p.kick_ball_x_m + ch * p.kick_ball_y_m)
    r = c.me.to_robot(FieldXY(x, y))
    eth = wrap_angle(h - c.me.theta)
    g = p.walk_gain_per_s
    c.motion = MotionRequest("walk", WalkRequest(g * r.x, g * r.y, p.turn_gain_per_s * eth))
    rb = c.me.to_robot(b)
    c.head = headctl.look_at_ground(c.robot, rb.x, rb.y, p.camera_height_m)
    c.head_skill = "look_at_ball_memory"
    a.skill("align_kick")


def act_kick(c: KeeperContext, a: Act) -> None:
    c.motion = MotionRequest("kick")
    c.head = HeadRequest(0.0, c.robot.head_pitch_max_rad)
    c.head_skill = "look_down"
    a.skill("kick")


def act_kicked(c: KeeperContext, a: Act) -> None:
    c.stand()
    c.look_around()
    a.skill("watch_ball")


CLEAR_BALL: Option[KeeperContext] = Option(
    "ClearBall",
    [
        State("approach", act_approach_kick, (Pred("aligned", aligned_for_kick, "kick"),)),
        State("kick", act_kick, (Pred("kickDone", kick_done, "kicked"),)),
        State(
            "kicked", act_kicked, (Pred("ballStillHere", ball_still_here, "approach"),), target=True
        ),
    ],
    initial="approach",
)


def _keeper_option() -> Option[KeeperContext]:
    fall = Pred("fallen", fallen, "GettingUp")
    save = Pred("shotIncoming", shot_incoming, "Saving")
    return Option(
        "Keeper",
        [
            State(
                "SeekingGoal",
                act_seeking_goal,
                (fall, Pred("goalFound", goal_found, "Positioning")),
            ),
            State(
                "Positioning",
                act_positioning,
                (
                    fall,
                    save,
                    Pred("inPosition", in_position, "SeekingBall"),
                    Pred("goalLost", goal_lost, "SeekingGoal"),
                ),
            ),
            State(
                "SeekingBall",
                act_seeking_ball,
                (
                    fall,
                    Pred("ballFound", ball_found, "Defending"),
                    Pred("displaced", displaced, "Positioning"),
                ),
            ),
            State(
                "Defending",
                act_defending,
                (
                    fall,
                    save,
                    Pred("ballAtFeet", ball_at_feet, "ClearingBall"),
                    Pred("ballNear", ball_near, "MovingToTheBall"),
                    Pred("ballLost", ball_lost, "SeekingBall"),
                    Pred("goalLost", goal_lost, "SeekingGoal"),
                    Pred("displaced", displaced, "Positioning"),
                ),
            ),
            State(
                "MovingToTheBall",
                act_moving_to_ball,
                (
                    fall,
                    save,
                    Pred("theirSetPlay", their_set_play, "Positioning"),
                    Pred("ballNear", ball_near_to_kick, "ClearingBall"),
                    Pred("ballLost", ball_lost, "SeekingBall"),
                    Pred("ballEscaped", ball_escaped, "Positioning"),
                ),
            ),
            State(
                "ClearingBall",
                act_clearing,
                (
                    fall,
                    Pred("theirSetPlay", their_set_play, "Positioning"),
                    Pred("ballCleared", ball_cleared, "SeekingGoal"),
                    Pred("clearTimeout", clear_timeout, "SeekingGoal"),
                ),
            ),
            State(
                "Saving",
                act_saving,
                (
                    Pred("savedDown", saved_down, "Holding"),
                    Pred("savedStanding", saved_standing, "Defending"),
                ),
            ),
            State("Holding", act_holding, (Pred("holdOver", hold_over, "GettingUp"),)),
            State(
                "GettingUp",
                act_getting_up,
                (
                    Pred("upAndBallAtFeet", up_and_ball_at_feet, "ClearingBall"),
                    Pred("upright", upright, "SeekingGoal"),
                ),
            ),
        ],
        initial="SeekingGoal",
    )


class Keeper:
    """The keeper behaviour module: `KeeperInputs` -> `BehaviorOutput` (with the trace)."""

    NAME = "keeper"

    def __init__(
        self,
        params: KeeperParams,
        field: FieldGeometry,
        robot: NaoDimensions,
        policy: DefencePolicy,
        penalty: PenaltyKeeperParams | None = None,
        striker: PenaltyStrikerParams | None = None,
    ) -> None:
        self.params = params
        if penalty is None or striker is None:
            dp, ds = _default_penalty()
            penalty, striker = penalty or dp, striker or ds
        self.penalty_params = penalty
        self.striker_params = striker
        self.field = field
        self._goal_feats: list[FieldXY] | None = None
        self._goal_feat_xy: list[tuple[float, float]] | None = None
        self.robot = robot
        self.policy = policy
        self.keeper_option = _keeper_option()
        self.penalty_option = penalty_keeper_option()
        self.striker_option = penalty_striker_option()
        self.engine: Engine[KeeperContext] = Engine(
            game_control_option(self.keeper_option, self.penalty_option, self.striker_option)
        )
        self.reset()

    def reset(self) -> None:
        self.engine.reset()
        self.keeper_option.reset()
        self.penalty_option.reset()
        self.striker_option.reset()
        CLEAR_BALL.reset()
        self.policy.reset()
        self.goal_seen_s = -math.inf
        self.ball_memory: FieldXY | None = None
        self.ball_memory_s = -math.inf
        self.ball_memory_speed_m_s = 0.0
        self.ball_tracked_since_s = math.inf
        self._last_fresh_ball: FieldXY | None = None
        self.save_motion: MotionKind = "stand"
        self.last_save_s = -math.inf
        self.last_trace: tuple[ActivationRecord, ...] = ()
        self.last_decision = DefenceDecision("none")

    def _goal_features(self) -> list[FieldXY]:
        """The own goal's surroundings: its posts, the corners in the penalty area, the mark
        (a per-field constant, computed once)."""
        feats = self._goal_feats
        if feats is None:
            f = self.field
            feats = [p.base for p in f.goal_posts if p.own]
            feats += [i.position for i in f.intersections if f.in_own_penalty_area(i.position, 0.1)]
            feats.append(f.penalty_mark(own=True))
            self._goal_feats = feats
        return feats

    def _update_goal_seen(self, inp: KeeperInputs) -> None:
        """Remember when a landmark of the own goal's surroundings was last seen."""
        r = self.params.goal_landmark_radius_m
        pose = inp.pose.pose
        feats = self._goal_feat_xy
        if feats is None:
            feats = self._goal_feat_xy = [(q.x, q.y) for q in self._goal_features()]
        c, sn = math.cos(pose.theta), math.sin(pose.theta)
        for lm in inp.percepts.landmarks:
            # Pose2D.to_field and FieldXY.dist written out (a few percepts times ten features
            # every cycle)
            px, py = lm.position.x, lm.position.y
            fx, fy = pose.x + c * px - sn * py, pose.y + sn * px + c * py
            if not (math.isfinite(fx) and math.isfinite(fy)):
                continue
            if any(math.hypot(fx - qx, fy - qy) <= r for qx, qy in feats):
                self.goal_seen_s = inp.time_s
                return

    @property
    def state(self) -> str:
        """The active state of the Keeper option (for tests and traces)."""
        return self.keeper_option.active

    def step(self, inp: KeeperInputs) -> BehaviorOutput:
        self._update_goal_seen(inp)
        b = inp.ball
        if b.valid and inp.time_s - b.time_last_seen_s < 0.2:
            self.ball_memory, self.ball_memory_s = b.field_position, b.time_last_seen_s
            self.ball_memory_speed_m_s = math.hypot(*b.field_velocity)
        # A ball is "tracked" while the model is refreshed by percepts every cycle without
        # jumping; a stale or jumping model (lost, reacquired, a false positive) starts over.
        fresh = b.valid and inp.time_s - b.time_last_seen_s <= self.params.shot_seen_within_s
        prev = self._last_fresh_ball
        if not fresh:
            self.ball_tracked_since_s = math.inf
            self._last_fresh_ball = None
        else:
            jumped = prev is not None and prev.dist(b.field_position) > self.params.shot_max_jump_m
            if jumped or not math.isfinite(self.ball_tracked_since_s):
                self.ball_tracked_since_s = inp.time_s
            self._last_fresh_ball = b.field_position
        ctx = KeeperContext(
            inp,
            self.params,
            self.field,
            self.robot,
            self.policy,
            self.goal_seen_s,
            self.ball_memory,
            self.ball_memory_s,
            self.ball_tracked_since_s,
        )
        ctx.save_motion = self.save_motion
        ctx.penalty, ctx.striker = self.penalty_params, self.striker_params
        ctx.last_save_s = self.last_save_s
        ctx.ball_memory_speed_m_s = self.ball_memory_speed_m_s
        trace = self.engine.execute(ctx, inp.time_s)
        # Head control runs beside the body's skill (B-Human's HeadControl): its skill closes
        # the trace, one level below the innermost option.
        depth = max((r.depth for r in trace if r.kind == "option"), default=0) + 1
        self.last_trace = (*trace, ActivationRecord(depth, "skill", ctx.head_skill))
        self.save_motion = ctx.save_motion
        self.last_save_s = ctx.last_save_s
        self.last_decision = ctx.last_decision
        return BehaviorOutput(ctx.motion, ctx.head, trace_strings(self.last_trace))
