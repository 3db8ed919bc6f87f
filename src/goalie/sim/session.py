"""Builds a simulated keeper session from settings and runs shots."""

from __future__ import annotations

import copy
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from goalie.agent import Agent
from goalie.config import ConfigError, Settings
from goalie.geometry.field import FieldDimensions, FieldGeometry
from goalie.geometry.frames import Pose2D
from goalie.geometry.kinematics import NaoDimensions
from goalie.net.builtin import SimGameLink
from goalie.net.params import GameControllerParams
from goalie.sim.bodies import make_simulator
from goalie.sim.episode import EpisodeResult, FrameHook, NetLink, run_episode
from goalie.sim.oracle import OracleParams, OraclePerception
from goalie.sim.params import SimParams
from goalie.sim.realism import MAX_FIELD_ROBOTS, WorldParams, check_robot_positions
from goalie.sim.shots import ShotSpec
from goalie.sim.simulator import Simulator

if TYPE_CHECKING:  # the vision pipeline (OpenCV) is imported only when frames are rendered
    from goalie.perception.pipeline import VisionPerception


@dataclass
class World:
    settings: Settings
    field: FieldGeometry
    robot: NaoDimensions
    sim_params: SimParams
    world_params: WorldParams | None = None
    """The realistic world's ranges (config `world.toml`) when `sim.world` is "realistic"."""


def load_world(settings: Settings) -> World:
    sp = settings.load(SimParams, "sim")
    field = FieldGeometry(settings.load(FieldDimensions, "field"))
    wp = None
    if sp.world == "realistic":
        wp = settings.load(WorldParams, "world")
        if not -1 <= sp.robots <= MAX_FIELD_ROBOTS:
            raise ConfigError(
                f"sim.robots = {sp.robots} out of range: 0..{MAX_FIELD_ROBOTS}"
                " (-1: world.field_robots)"
            )
        check_robot_positions(
            wp.robot_positions,
            (field.half_length, field.half_width),
            field.goal_post_y,
            field.carpet_half_extents,
        )
    return World(settings, field, settings.load(NaoDimensions, "robot"), sp, wp)


def camera_rig_world(settings: Settings) -> World:
    """`load_world` with the kinematic keeper whatever `sim.body` says: a camera rig that
    stands exactly at the pose and head angles it is given (rendered datasets and vision
    benchmarks, `ground_truth.render_random_view`); the dynamic NAO would settle, step and sway
    away from them under physics."""
    rig = copy.deepcopy(settings)
    rig.add_override('sim.body="kinematic"')
    return load_world(rig)


class KeeperSession:
    """A simulator with the keeper and its agent, reused across shots."""

    def __init__(self, world: World, seed: int = 0) -> None:
        self.world = world
        self.sim = make_simulator(
            world.field, world.robot, world.sim_params, realism=world.world_params
        )
        self.oracle = OraclePerception(
            world.settings.load(OracleParams, OraclePerception.NAME),
            world.field,
            np.random.default_rng(seed),
        )
        start = Pose2D(world.field.own_goal_line_x + 0.25, 0.0, 0.0)
        self.agent = Agent(world.settings, world.field, world.robot, self.oracle, start)
        # The built-in GameController drives the keeper over UDP on loopback (issue 8).
        gc = world.settings.load(GameControllerParams, "gamecontroller")
        self.link: NetLink | None = SimGameLink(gc) if gc.builtin.enabled else None
        self.vision: VisionPerception | None = None

    def run(self, shot: ShotSpec, render: bool, on_cycle: FrameHook | None = None) -> EpisodeResult:
        self.prepare(shot, render)
        return run_episode(self.sim, self.agent, shot, render, on_cycle, self.link)

    def prepare(self, shot: ShotSpec, render: bool = False) -> None:
        """Set the session up for `shot` (its random streams, the perception provider)."""
        # Every random draw of an episode derives from its seed (determinism).
        self.oracle.rng = np.random.default_rng([shot.seed, 1])
        self.agent.localization.rng = np.random.default_rng([shot.seed, 2])
        # agent.perception: "auto" sends rendered frames through the vision pipeline and uses the
        # oracle without images; "oracle" / "vision" always that provider.
        choice = self.agent.params.perception
        vision = choice == "vision" or (choice == "auto" and render)
        self.agent.perception = self._vision() if vision else self.oracle

    def _vision(self) -> VisionPerception:
        if self.vision is None:
            from goalie.perception.pipeline import VisionPerception

            self.vision = VisionPerception.from_settings(self.world.settings, self.world.field)
        return self.vision

    def close(self) -> None:
        self.sim.close()
        if self.link is not None:
            self.link.close()


def run_shots(
    world: World,
    shots: Sequence[ShotSpec],
    render: bool,
    progress: Callable[[int, EpisodeResult], None] | None = None,
    on_cycle: FrameHook | None = None,
) -> list[EpisodeResult]:
    session = KeeperSession(world)
    out = []
    try:
        for i, s in enumerate(shots):
            r = session.run(s, render, on_cycle)
            out.append(r)
            if progress is not None:
                progress(i, r)
    finally:
        session.close()
    return out


def baseline_outcomes(world: World, shots: Sequence[ShotSpec]) -> list[str]:
    """Each shot's outcome with no keeper on the field ('goal' = on target), as the benchmark
    runs it."""
    sim = Simulator(world.field, world.robot, world.sim_params, False)
    try:
        return [run_episode(sim, None, s, render=False).outcome for s in shots]
    finally:
        sim.close()


def summarize(results: Sequence[EpisodeResult], baseline: Sequence[str]) -> dict[str, float | int]:
    """The benchmark's metrics (`goalie.bench.metrics.score`, the one definition) of a run of
    shots, with each shot's no-keeper outcome in `baseline`; plus the raw outcome counts."""
    from goalie.bench.metrics import EpisodeSummary, score

    eps = [
        EpisodeSummary(i, "", r.outcome, r.touched, r.kick_time_s, tuple(r.motions))
        for i, r in enumerate(results)
    ]
    m = score(eps, [b == "goal" for b in baseline])
    keys = ("shots", "on_target", "threats", "saves", "goals", "own_goals", "timeouts")
    out: dict[str, float | int] = {k: int(m[k]) for k in keys}  # type: ignore[call-overload]
    out["misses"] = sum(r.outcome == "miss" for r in results)
    out["save_rate"] = float(m["save_rate"])  # type: ignore[arg-type]
    out["false_dives"] = int(m["false_dives"])  # type: ignore[call-overload]
    return out
