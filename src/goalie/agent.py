"""Wires the modules into the cycle of DESIGN.md:
SensorFrame -> perception -> modeling -> behaviour -> motion request -> (motion ticks) -> port.

Which perception provides `Percepts` is the caller's choice (the simulator's oracle or the
OpenCV pipeline); the keeper's modules never import the simulator."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np

from goalie.behavior.defence_policy import DefencePolicy
from goalie.behavior.keeper import Keeper, KeeperInputs, KeeperParams
from goalie.behavior.penalty_keeper import PenaltyKeeperParams
from goalie.behavior.penalty_striker import PenaltyStrikerParams
from goalie.behavior.policies import make_policy, truth_channel
from goalie.config import Settings
from goalie.fast_init import fast_init
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D
from goalie.geometry.kinematics import NaoDimensions
from goalie.modeling.ball_filter import BallFilter, BallFilterInputs, BallFilterParams
from goalie.modeling.localization import (
    LocalizationInputs,
    LocalizationParams,
    MonteCarloLocalization,
)
from goalie.modeling.shot_prediction import ShotPredictionParams, ShotPredictor
from goalie.modeling.team_ball import TeamBallParams, team_ball
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.motion.reach import load_motion_reaches
from goalie.representations.behavior import BehaviorOutput
from goalie.representations.game import DEFAULT_PLAYING, GameState
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction
from goalie.representations.motion import BodyCommand, MotionStatus
from goalie.representations.perception import Percepts
from goalie.representations.sensor import SensorFrame


@dataclass(frozen=True)
class AgentParams:
    policy: str
    """Defence policy name (see goalie.behavior.policies)."""
    perception: Literal["auto", "oracle", "vision"]
    """auto: the vision pipeline when the camera is rendered, else oracle percepts."""


class PerceptionProvider(Protocol):
    """Anything that turns a sensor frame into percepts (oracle or vision)."""

    def step(self, frame: SensorFrame) -> Percepts: ...

    def reset(self) -> None: ...


def _game_state(frame: SensorFrame, game: GameState | None) -> GameState:
    """The game state to obey: the argument, else the frame's (when the port carries one, as
    with the GameController link), else playing."""
    if game is not None:
        return game
    from_frame = getattr(frame, "game_state", None)
    return from_frame if isinstance(from_frame, GameState) else DEFAULT_PLAYING


@fast_init
@dataclass(frozen=True)
class CycleRecord:
    """One cycle's outputs, for traces, plots and replay."""

    time_s: float
    percepts: Percepts
    pose: RobotPoseEstimate
    ball: BallModel
    shot: ShotPrediction
    behavior: BehaviorOutput
    game: GameState = DEFAULT_PLAYING
    """The game state this cycle obeyed (the SensorFrame's, or the default)."""


class Agent:
    """The keeper's cognition and motion for one robot."""

    def __init__(
        self,
        settings: Settings,
        field: FieldGeometry,
        robot: NaoDimensions,
        perception: PerceptionProvider,
        start_pose: Pose2D,
        rng: np.random.Generator | None = None,
        policy: DefencePolicy | None = None,
    ) -> None:
        self.field = field
        self.robot = robot
        self.params = settings.load(AgentParams, "agent")
        self.perception = perception
        self.localization = MonteCarloLocalization(
            settings.load(LocalizationParams, MonteCarloLocalization.NAME),
            field,
            rng if rng is not None else np.random.default_rng(0),
            start_pose,
        )
        self.ball_filter = BallFilter(settings.load(BallFilterParams, BallFilter.NAME))
        self.shot_predictor = ShotPredictor(
            settings.load(ShotPredictionParams, ShotPredictor.NAME), field
        )
        self.team_ball = settings.load(TeamBallParams, "team_ball")
        kp = settings.load(KeeperParams, Keeper.NAME)
        self.policy = (
            policy if policy is not None else make_policy(self.params.policy, settings, field)
        )
        self.behavior = Keeper(
            kp,
            field,
            robot,
            self.policy,
            settings.load(PenaltyKeeperParams, "penalty_keeper"),
            settings.load(PenaltyStrikerParams, "penalty_striker"),
        )
        self._truth = truth_channel(self.policy)
        self.motion = MotionEngine(settings.load(MotionParams, MotionEngine.NAME), robot)
        self.reaches = load_motion_reaches(settings)
        team = getattr(self.policy, "own_body_team", None)
        if isinstance(team, str):  # a peer's `@own-body` profile: its team's motion timings
            self._own_body(team)
        self.rejected: Counter[str] = Counter()
        self.last: CycleRecord | None = None

    def _own_body(self, team: str) -> None:
        from goalie.behavior.policies.own_body import scale_motion, scale_reach, time_scales

        k = time_scales(team, self.reaches)
        motions = {
            n: scale_motion(m, k[n]) if n in k else m for n, m in self.motion.motions.items()
        }
        self.motion = MotionEngine(self.motion.params, self.robot, motions)
        self.reaches = tuple(scale_reach(r, k[r.name]) if r.name in k else r for r in self.reaches)

    def reset(self, start_pose: Pose2D) -> None:
        self.perception.reset()
        self.localization.reset(start_pose)
        self.ball_filter.reset()
        self.behavior.reset()
        self.motion.reset()
        self.last = None

    def cycle(
        self, frame: SensorFrame, game: GameState | None = None, motion: MotionStatus | None = None
    ) -> CycleRecord:
        """One cognition cycle. `game` comes from the GameController (default: playing);
        `motion`: the motion layer's state when it runs elsewhere (the robot port's motion
        thread), else this agent's own engine's."""
        if self._truth is not None:  # the oracle policy's own line; no other policy has one
            self._truth.put(frame.truth)
        percepts = self.perception.step(frame)
        for k, v in percepts.rejected.items():
            self.rejected[k] += v
        game = _game_state(frame, game)
        pose = self.localization.step(
            LocalizationInputs(frame.time_s, frame.odometry, percepts, frame.fallen, game)
        )
        ball = self.ball_filter.step(BallFilterInputs(percepts, frame.odometry, pose, frame.time_s))
        for k, v in self.ball_filter.cycle_rejected.items():
            self.rejected[f"ball_filter.{k}"] += v
        if frame.teammates:
            ball = team_ball(ball, frame.teammates, pose.pose, frame.time_s, self.team_ball)
        shot = self.shot_predictor.step(ball, pose)
        out = self.behavior.step(
            KeeperInputs(
                time_s=frame.time_s,
                ball=ball,
                pose=pose,
                shot=shot,
                percepts=percepts,
                motion=self.motion.status() if motion is None else motion,
                game=game,
                fallen=frame.fallen,
                motions=self.reaches,
            )
        )
        self.motion.set_request(out.motion, out.head)
        self.last = CycleRecord(frame.time_s, percepts, pose, ball, shot, out, game)
        return self.last

    def motion_tick(self, dt: float) -> BodyCommand:
        return self.motion.tick(dt)

    def initial_posture(self) -> BodyCommand:
        return self.motion.standing_posture()
