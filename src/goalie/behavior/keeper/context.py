"""The per-cycle world of the keeper's options (`KeeperContext`): inputs, memory, the derived
quantities the conditions read and the skills that set the outputs."""

from __future__ import annotations

import math
from dataclasses import dataclass
from dataclasses import field as dc_field

from goalie.behavior import head as headctl
from goalie.behavior.defence_policy import DefenceInputs, DefencePolicy
from goalie.behavior.keeper.parameters import KeeperInputs, KeeperParams
from goalie.behavior.penalty_keeper import PenaltyKeeperParams
from goalie.behavior.penalty_striker import PenaltyStrikerParams
from goalie.behavior.positioning import bisector_position, facing, home_position
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.geometry.kinematics import NaoDimensions
from goalie.representations.behavior import (
    DefenceDecision,
    HeadRequest,
    MotionKind,
    MotionRequest,
    WalkRequest,
)
from goalie.representations.modeling import BallModel


@dataclass
class KeeperContext:
    """The per-cycle world of the options: inputs, memory, outputs."""

    inp: KeeperInputs
    params: KeeperParams
    field: FieldGeometry
    robot: NaoDimensions
    policy: DefencePolicy
    penalty: PenaltyKeeperParams
    striker: PenaltyStrikerParams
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
    keep_off_ball_m: float = 0.0
    """The other team takes a set play: stay this far from the ball, never play it (0: no)."""
    stay_home: bool = False
    """The other team's goal kick / penalty kick: wait in the goal."""
    penalty_stance: bool = False
    """A ball rested on the own penalty mark and has not come to rest elsewhere since: stand
    in the penalty stance (`KeeperParams.penalty_stance_m`)."""
    ball_search: headctl.BallSearch | None = None
    """The ball search of the cycles before (None: the last cycle did not search)."""
    ball_searched: bool = False
    """This cycle searched for the ball (`scan_for_ball`): the search goes on next cycle."""
    last_head_yaw_rad: float = 0.0
    """The yaw the head was last asked for (where a new search starts from), rad."""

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
                    decision_latency_s=i.decision_latency_s,
                    frame_period_s=i.frame_period_s,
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
            return keep_off_position(self, self.keep_off_ball_m)
        if self.ball.valid and self.penalty_stance:
            h = home_position(self.field, p.penalty_stance_m)
            return Pose2D(h.x, h.y, facing(h, self.ball.field_position))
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
        still = p.penalty_still_within_m if self.penalty_stance else p.still_within_m
        if d <= still and abs(eth) <= p.still_within_rad:
            self.stand()
            return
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
        """Fixate in turn where the ball was last seen (if within `ball_memory_s`), one side,
        the other side and ahead, each from the search's first cycle on. A sweep tied to the
        clock went to the left first whatever the ball's side: a ball that lay to the right
        was not seen for a second."""
        p = self.params
        s = self.ball_search
        if s is None:
            first, side = 0.0, 1.0
            if self.ball_memory is not None and self.t - self.ball_memory_s <= p.ball_memory_s:
                r = self.me.to_robot(self.ball_memory)
                bearing = math.atan2(r.y, r.x)
                first = max(-p.ball_scan_side_yaw_rad, min(p.ball_scan_side_yaw_rad, bearing))
                side = 1.0 if bearing >= 0.0 else -1.0
            fix = headctl.ball_search_fixations(first, side, p.ball_scan_side_yaw_rad)
            s = self.ball_search = headctl.BallSearch(self.t, self.last_head_yaw_rad, fix)
        self.ball_searched = True
        yaw = headctl.fixation_yaw(
            self.t - s.since_s,
            s.start_yaw_rad,
            s.fixations_rad,
            p.ball_scan_dwell_s,
            self.robot.head_yaw_speed_rad_s,
        )
        self.head = headctl.clamp(self.robot, yaw, p.scan_pitch_rad)
        self.head_skill = "scan_ball"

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


def keep_off_position(c: KeeperContext, distance_m: float) -> Pose2D:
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


CLEAR_APPROACH_M = 0.35
"""The keeper walks to this far behind the ball (along the kick) before it lines up."""
GOAL_CLEARANCE_M = 0.25
"""A kick's approach point keeps this far from the own goal's posts and nets (half the body
with its arms, 0.15 m, the post's 0.05 m radius and a step's error)."""


def clear_direction(c: KeeperContext, ball: FieldXY | None = None) -> float:
    """Kick away from the own goal centre through the ball (at most 1 rad off the field's x),
    turned further to the side (up to 90 deg) where that would put the keeper against its
    goal's frame to kick (`clear_of_goal`)."""
    g = c.field.own_goal_centre
    b = ball if ball is not None else c.ball.field_position
    a = math.atan2(b.y - g.y, b.x - g.x)
    return clear_of_goal(c.field, b, max(-1.0, min(1.0, a)))


def _to_segment_m(p: FieldXY, a: FieldXY, b: FieldXY) -> float:
    dx, dy = b.x - a.x, b.y - a.y
    t = max(0.0, min(1.0, ((p.x - a.x) * dx + (p.y - a.y) * dy) / (dx * dx + dy * dy)))
    return math.hypot(p.x - a.x - t * dx, p.y - a.y - t * dy)


def clear_of_goal(field: FieldGeometry, ball: FieldXY, preferred_rad: float) -> float:
    """The kick direction nearest `preferred_rad` (field frame; turned in 5 deg steps towards
    the ball's side, away from the goal's middle, at most 90 deg off the field's x) whose
    approach point `CLEAR_APPROACH_M` behind the ball keeps `GOAL_CLEARANCE_M` from the own
    goal's posts and its side and back nets; `preferred_rad` if none does. A ball beside the
    post was cleared from the goal line: the keeper walked into the post and the net and fell
    in the kick (game-defence seed 4 at eb41817)."""
    left, right = (p.base for p in field.goal_posts if p.own)
    back = field.dims.goal_depth_m
    lb, rb = FieldXY(left.x - back, left.y), FieldXY(right.x - back, right.y)
    frame = ((left, lb), (right, rb), (lb, rb))

    def clear(h: float) -> bool:
        s = FieldXY(
            ball.x - CLEAR_APPROACH_M * math.cos(h), ball.y - CLEAR_APPROACH_M * math.sin(h)
        )
        return all(_to_segment_m(s, a, b) >= GOAL_CLEARANCE_M for a, b in frame)

    if clear(preferred_rad):
        return preferred_rad
    side = 1.0 if ball.y >= 0.0 else -1.0  # never across the goal's front
    for k in range(1, 37):
        h = preferred_rad + side * math.radians(5.0 * k)
        if abs(h) <= math.pi / 2 and clear(h):
            return h
    return preferred_rad
