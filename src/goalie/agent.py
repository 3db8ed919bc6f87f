"""The keeper's cycle of DESIGN.md for one robot:
SensorFrame -> perception -> modeling -> behaviour -> motion request -> (motion ticks) -> port.

The cycle is assembled (`goalie.cycle`) from each stage's declared `Contract` (the
representations it requires and provides, its parameter section) and the providers that
`agent.toml` names; every representation of the newest cycle is in `Agent.representations` by
name. The perception provider object is the caller's (the simulator's oracle or the OpenCV
pipeline, both providing `percepts`); the keeper's modules never import the simulator."""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, Protocol

import numpy as np

from goalie.behavior.defence_policy import DefencePolicy
from goalie.behavior.keeper import Keeper, KeeperInputs, KeeperParams
from goalie.behavior.penalty_keeper import PenaltyKeeperParams
from goalie.behavior.penalty_striker import PenaltyStrikerParams
from goalie.behavior.policies import make_policy, truth_channel
from goalie.config import Settings
from goalie.cycle import CycleError, Representations, Stage, assemble, run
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
from goalie.modeling.odometry import ImuOdometry, OdometryParams
from goalie.modeling.shot_prediction import ShotPredictionParams, ShotPredictor
from goalie.modeling.team_ball import CONTRACT as TEAM_BALL
from goalie.modeling.team_ball import TeamBallParams, team_ball
from goalie.module import Contract
from goalie.motion.engine import MotionEngine, MotionParams, resolve_walk_limits
from goalie.motion.reach import load_motion_reaches
from goalie.representations.behavior import BehaviorOutput
from goalie.representations.game import DEFAULT_PLAYING, GameState
from goalie.representations.modeling import BallModel, RobotPoseEstimate, ShotPrediction
from goalie.representations.motion import BodyCommand, MotionStatus
from goalie.representations.perception import Percepts
from goalie.representations.sensor import SensorFrame


@dataclass(frozen=True)
class AgentParams:
    """Which provider runs for each representation of the cycle (`agent.toml`, per robot)."""

    policy: str
    """Defence policy name (see goalie.behavior.policies)."""
    perception: Literal["auto", "oracle", "vision"]
    """Provider of `percepts` in the simulator: auto, the vision pipeline when the camera is
    rendered, else oracle percepts; oracle or vision, always that one (vision needs images)."""
    ball_model: Literal["team_ball", "own_ball"] = "team_ball"
    """Provider of `ball_model`: team_ball, the own ball model or else a teammate's (team
    messages); own_ball, the own ball model only."""


CYCLE_INPUTS = ("sensor_frame", "controller_game", "motion_status", "motion_reaches")
"""What the cycle starts with: the port's sensor frame, the GameController's state (None: the
frame's or playing), the motion layer's status, the motions' reaches."""

PERCEPTION = Contract(("sensor_frame",), ("percepts",), "oracle|vision")
"""What every perception provider declares (`OraclePerception`, `VisionPerception`)."""
GAME_STATE = Contract(("sensor_frame", "controller_game"), ("game_state",))
OWN_BALL = Contract(("own_ball_model",), ("ball_model",))


class PerceptionProvider(Protocol):
    """Anything that turns a sensor frame into percepts (oracle or vision)."""

    def step(self, frame: SensorFrame) -> Percepts: ...

    def reset(self) -> None: ...


def _perception_contract(p: object) -> Contract:
    c = getattr(type(p), "CONTRACT", None)
    return c if isinstance(c, Contract) else PERCEPTION


def _check_perception(p: object) -> None:
    """A perception provider must provide `percepts` from the sensor frame."""
    c = _perception_contract(p)
    if (c.requires, c.provides) != (PERCEPTION.requires, PERCEPTION.provides):
        raise CycleError(
            f"cycle: perception provider {type(p).__name__} declares {c.requires} -> "
            f"{c.provides}, the cycle needs {PERCEPTION.requires} -> {PERCEPTION.provides}"
        )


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
        self._perception = perception
        _check_perception(perception)
        self.localization = MonteCarloLocalization(
            settings.load(LocalizationParams, MonteCarloLocalization.NAME),
            field,
            rng if rng is not None else np.random.default_rng(0),
            start_pose,
        )
        self.ball_filter = BallFilter(settings.load(BallFilterParams, BallFilter.NAME))
        self.odometry = ImuOdometry(settings.load(OdometryParams, ImuOdometry.NAME))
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
        mp = resolve_walk_limits(settings.load(MotionParams, MotionEngine.NAME), settings)
        self.motion = MotionEngine(mp, robot)
        self.reaches = load_motion_reaches(settings)
        self.port_applies_requests = False
        """The robot port hands each cycle's motion request to the motion engine itself, when
        it arrives (a simulated robot's decision latency); else the cycle does at once."""
        team = getattr(self.policy, "own_body_team", None)
        if isinstance(team, str):  # a peer's `@own-body` profile: its team's motion timings
            self._own_body(team)
        self.rejected: Counter[str] = Counter()
        self.last: CycleRecord | None = None
        self.stages = assemble(self._stages(), CYCLE_INPUTS)
        """The cycle's stages in running order (from their contracts and `agent.toml`)."""
        self.representations: Representations = {}
        """The newest cycle's representations by name (for logs and traces)."""

    @property
    def perception(self) -> PerceptionProvider:
        """The provider of `percepts` (swapped by the simulator session: oracle or vision)."""
        return self._perception

    @perception.setter
    def perception(self, provider: PerceptionProvider) -> None:
        _check_perception(provider)
        self._perception = provider

    def _stages(self) -> list[Stage]:
        """Every stage of the cycle with the providers `agent.toml` names (in the order the
        cycle ran before it was assembled from declarations: `assemble` keeps it)."""
        stages = [
            Stage("game_state", GAME_STATE, Agent._game_state_stage),
            Stage("perception", PERCEPTION, Agent._perception_stage),
            Stage("odometry", ImuOdometry.CONTRACT, Agent._odometry_stage),
            Stage("localization", MonteCarloLocalization.CONTRACT, Agent._localization_stage),
            Stage("ball_filter", BallFilter.CONTRACT, Agent._ball_filter_stage),
        ]
        if self.params.ball_model == "team_ball":
            stages.append(Stage("team_ball", TEAM_BALL, Agent._team_ball_stage))
        else:
            stages.append(Stage("own_ball", OWN_BALL, Agent._own_ball_stage))
        stages += [
            Stage("shot_prediction", ShotPredictor.CONTRACT, Agent._shot_stage),
            Stage("keeper", Keeper.CONTRACT, Agent._keeper_stage),
            Stage("motion", MotionEngine.CONTRACT, Agent._motion_stage),
        ]
        return stages

    # --- the stages (each reads only what its contract requires) ---------------------------
    def _game_state_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        return (_game_state(r["sensor_frame"], r["controller_game"]),)

    def _perception_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        percepts = self._perception.step(r["sensor_frame"])
        for k, v in percepts.rejected.items():
            self.rejected[k] += v
        return (percepts,)

    def _odometry_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        odo = self.odometry.step(r["sensor_frame"])
        for k, v in self.odometry.rejected.items():
            self.rejected[f"odometry.{k}"] += v
        self.odometry.rejected.clear()
        return (odo,)

    def _localization_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        f: SensorFrame = r["sensor_frame"]
        inp = LocalizationInputs(f.time_s, r["odometry"], r["percepts"], f.fallen, r["game_state"])
        return (self.localization.step(inp),)

    def _ball_filter_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        f: SensorFrame = r["sensor_frame"]
        ball = self.ball_filter.step(
            BallFilterInputs(r["percepts"], r["odometry"], r["robot_pose"], f.time_s)
        )
        for k, v in self.ball_filter.cycle_rejected.items():
            self.rejected[f"ball_filter.{k}"] += v
        return (ball,)

    def _team_ball_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        f: SensorFrame = r["sensor_frame"]
        ball = r["own_ball_model"]
        if f.teammates:
            ball = team_ball(ball, f.teammates, r["robot_pose"].pose, f.time_s, self.team_ball)
        return (ball,)

    def _own_ball_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        return (r["own_ball_model"],)

    def _shot_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        return (self.shot_predictor.step(r["ball_model"], r["robot_pose"]),)

    def _keeper_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        f: SensorFrame = r["sensor_frame"]
        out = self.behavior.step(
            KeeperInputs(
                time_s=f.time_s,
                ball=r["ball_model"],
                pose=r["robot_pose"],
                shot=r["shot_prediction"],
                percepts=r["percepts"],
                motion=r["motion_status"],
                game=r["game_state"],
                fallen=f.fallen,
                motions=r["motion_reaches"],
                decision_latency_s=f.decision_latency_s,
                frame_period_s=f.frame_period_s,
            )
        )
        return (out,)

    def _motion_stage(self, r: Mapping[str, Any]) -> tuple[Any, ...]:
        out: BehaviorOutput = r["behavior_output"]
        if not self.port_applies_requests:
            self.motion.set_request(out.motion, out.head)
        return ()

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
        self.odometry.reset()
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
        r: Representations = {
            "sensor_frame": frame,
            "controller_game": game,
            "motion_status": self.motion.status() if motion is None else motion,
            "motion_reaches": self.reaches,
        }
        # Filled in place: a stage that raises leaves the earlier ones' results here
        # (`resume_cycle`).
        self.representations = r
        run(self.stages, r, self)
        return self._record(frame, r)

    def resume_cycle(self, frame: SensorFrame, stage: str = "keeper") -> CycleRecord:
        """Finish a cycle interrupted in `stage` (an exception out of it): run that stage and
        the ones after it over the representations the earlier ones left, as `cycle` would
        have (the benchmark's shared runner, `goalie.bench.shared`)."""
        names = [st.name for st in self.stages]
        r = self.representations
        run(self.stages[names.index(stage) :], r, self)
        return self._record(frame, r)

    def _record(self, frame: SensorFrame, r: Representations) -> CycleRecord:
        self.last = CycleRecord(
            frame.time_s,
            r["percepts"],
            r["robot_pose"],
            r["ball_model"],
            r["shot_prediction"],
            r["behavior_output"],
            r["game_state"],
        )
        return self.last

    def motion_tick(self, dt: float) -> BodyCommand:
        return self.motion.tick(dt)

    def initial_posture(self) -> BodyCommand:
        return self.motion.standing_posture()
