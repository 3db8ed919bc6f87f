"""The keeper behaviour module: `KeeperInputs` -> `BehaviorOutput` (with the trace)."""

from __future__ import annotations

import math

from goalie.behavior.defence_policy import DefencePolicy
from goalie.behavior.framework import ActivationRecord, Engine, trace_strings
from goalie.behavior.game_control import (
    game_control_option,
    penalty_keeper_option,
    penalty_striker_option,
)
from goalie.behavior.head import BallSearch
from goalie.behavior.keeper.context import KeeperContext
from goalie.behavior.keeper.options import clear_ball_option, keeper_option
from goalie.behavior.keeper.parameters import KeeperInputs, KeeperParams
from goalie.behavior.penalty_keeper import PenaltyKeeperParams
from goalie.behavior.penalty_striker import PenaltyStrikerParams
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY
from goalie.geometry.kinematics import NaoDimensions
from goalie.module import Contract
from goalie.representations.behavior import BehaviorOutput, DefenceDecision, MotionKind


def default_penalty_params() -> tuple[PenaltyKeeperParams, PenaltyStrikerParams]:
    """The shipped penalty keeper and striker parameters (when the caller passed none)."""
    from goalie.config import Settings

    s = Settings()
    return s.load(PenaltyKeeperParams, "penalty_keeper"), s.load(
        PenaltyStrikerParams, "penalty_striker"
    )


class Keeper:
    """The keeper behaviour module: `KeeperInputs` -> `BehaviorOutput` (with the trace)."""

    NAME = "keeper"
    CONTRACT = Contract(
        (
            "sensor_frame",
            "ball_model",
            "robot_pose",
            "shot_prediction",
            "percepts",
            "motion_status",
            "game_state",
            "motion_reaches",
        ),
        ("behavior_output",),
        NAME,
    )
    """Head control runs inside (B-Human's HeadControl beside the body's skill): the output
    carries both the motion and the head request."""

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
            dp, ds = default_penalty_params()
            penalty, striker = penalty or dp, striker or ds
        self.penalty_params = penalty
        self.striker_params = striker
        self.field = field
        self._goal_feats: list[FieldXY] | None = None
        self._goal_feat_xy: list[tuple[float, float]] | None = None
        self.robot = robot
        self.policy = policy
        self.clear_ball_option = clear_ball_option()
        self.keeper_option = keeper_option(self.clear_ball_option)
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
        self.clear_ball_option.reset()
        self.policy.reset()
        self.goal_seen_s = -math.inf
        self.ball_memory: FieldXY | None = None
        self.ball_memory_s = -math.inf
        self.ball_memory_speed_m_s = 0.0
        self.ball_tracked_since_s = math.inf
        self._last_fresh_ball: FieldXY | None = None
        self.penalty_stance = False
        self.save_motion: MotionKind = "stand"
        self.last_save_s = -math.inf
        self.last_trace: tuple[ActivationRecord, ...] = ()
        self.last_decision = DefenceDecision("none")
        self.ball_search: BallSearch | None = None
        self.last_head_yaw_rad = 0.0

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

    def _update_penalty_stance(self, inp: KeeperInputs) -> None:
        """A ball at rest on the own penalty mark puts the keeper in its penalty stance; it holds
        it through the shot and leaves it when the ball rests again anywhere else (the ball
        model's resting hypothesis, not its speed: just after the kick that still lags)."""
        b, p = inp.ball, self.params
        if b.valid and b.resting:
            mark = self.field.penalty_mark(own=True)
            self.penalty_stance = b.field_position.dist(mark) <= p.penalty_mark_radius_m

    def new_context(self, inp: KeeperInputs) -> KeeperContext:
        """This cycle's context: the inputs and the keeper's memory."""
        return KeeperContext(
            inp,
            self.params,
            self.field,
            self.robot,
            self.policy,
            self.penalty_params,
            self.striker_params,
            goal_seen_s=self.goal_seen_s,
            ball_memory=self.ball_memory,
            ball_memory_s=self.ball_memory_s,
            ball_tracked_since_s=self.ball_tracked_since_s,
            ball_memory_speed_m_s=self.ball_memory_speed_m_s,
            penalty_stance=self.penalty_stance,
            save_motion=self.save_motion,
            last_save_s=self.last_save_s,
            ball_search=self.ball_search,
            last_head_yaw_rad=self.last_head_yaw_rad,
        )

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
        self._update_penalty_stance(inp)
        ctx = self.new_context(inp)
        trace = self.engine.execute(ctx, inp.time_s)
        # Head control runs beside the body's skill (B-Human's HeadControl): its skill closes
        # the trace, one level below the innermost option.
        depth = max((r.depth for r in trace if r.kind == "option"), default=0) + 1
        self.last_trace = (*trace, ActivationRecord(depth, "skill", ctx.head_skill))
        self.save_motion = ctx.save_motion
        self.last_save_s = ctx.last_save_s
        self.last_decision = ctx.last_decision
        self.ball_search = ctx.ball_search if ctx.ball_searched else None
        self.last_head_yaw_rad = ctx.head.yaw
        return BehaviorOutput(ctx.motion, ctx.head, trace_strings(self.last_trace))
