"""`goalie sim --scenario game-defence`: one continuous run of the whole keeper.

The keeper starts at the touchline, finds its goal, positions itself, and defends a series of
shots. A shooter places the ball at each shot's origin once the keeper is back in its goal,
lets it rest, and kicks it; the referee decides goal / save / miss; after a save the keeper gets
up and clears the ball if it lies in the penalty area, then walks back. The head camera is
rendered every cycle and fed to the OpenCV vision when `goalie.perception.pipeline` is
installed (oracle percepts otherwise, or with `render=False`).

Invariants checked every cycle on the true state:
- ``left_penalty_area``: once it reached its goal, the keeper stays in its penalty area
  (grown by `area_margin_m`), or in its goal's mouth where a dive carried it, unless it is
  going for the ball or clearing it;
- ``dive_without_ball_in_play``: a defence motion (dive, plant, squat) starts only while a
  kicked ball is rolling;
- ``not_back_in_goal``: the keeper is back in its goal area before each shot (within
  `max_wait_s`) and at the end of the run."""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from goalie.agent import Agent, PerceptionProvider
from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.behavior import DEFENCE_MOTIONS
from goalie.sim.bodies import make_simulator
from goalie.sim.episode import SimPort
from goalie.sim.oracle import OracleParams, OraclePerception
from goalie.sim.referee import Referee
from goalie.sim.session import World, baseline_outcomes, load_world
from goalie.sim.shots import ShotSpec, random_shots

NAME = "game-defence"


CHASE_STATES = ("MovingToTheBall", "ClearingBall")
FALLEN_STATES = ("Saving", "Holding", "GettingUp")
"""The keeper's states in which a dive may have carried it into its goal's mouth."""


@dataclass(frozen=True)
class GameDefenceParams:
    """Config `game_defence.toml`. Metres, seconds, radians."""

    shots: int
    start_pose: tuple[float, float, float]
    """Keeper start (x, y, heading) on the field."""
    ball_rest: tuple[float, float]
    shot_dist_m: tuple[float, float]
    shot_max_abs_y_m: float
    shot_target_abs_y_m: float
    shot_speed_m_s: tuple[float, float]
    rest_s: float
    keeper_ready_s: float
    max_wait_s: float
    flight_timeout_s: float
    clear_timeout_s: float
    goal_area_margin_m: float
    area_margin_m: float


def _vision(settings: Settings, world: World) -> PerceptionProvider | None:
    try:
        mod = importlib.import_module("goalie.perception.pipeline")
    except ModuleNotFoundError:
        return None
    vp: PerceptionProvider = mod.VisionPerception.from_settings(settings, world.field)
    return vp


class GameDefence:
    """The run; `step_cycle` advances one cognition cycle (tests drive it directly)."""

    def __init__(
        self,
        settings: Settings,
        seed: int = 0,
        render: bool = True,
        shots: int | None = None,
        use_vision: bool = True,
    ) -> None:
        self.settings = settings
        self.world = world = load_world(settings)
        self.params = p = settings.load(GameDefenceParams, "game_defence")
        self.render = render
        self.seed = seed
        field = world.field
        self.sim = make_simulator(field, world.robot, world.sim_params)
        perception: PerceptionProvider | None = None
        if render and use_vision:
            perception = _vision(settings, world)
        self.perception_name = "vision" if perception is not None else "oracle"
        if perception is None:
            perception = OraclePerception(
                settings.load(OracleParams, OraclePerception.NAME),
                field,
                np.random.default_rng([seed, 1]),
            )
        self.start = Pose2D(*p.start_pose)
        self.agent = Agent(settings, field, world.robot, perception, self.start)
        n = p.shots if shots is None else shots
        self.shots: list[ShotSpec] = random_shots(
            field,
            n,
            seed,
            dist_range_m=p.shot_dist_m,
            max_abs_y_m=p.shot_max_abs_y_m,
            target_abs_y_m=p.shot_target_abs_y_m,
            speed_range_m_s=p.shot_speed_m_s,
            rest_s=p.rest_s,
            decel_m_s2=world.sim_params.ball_deceleration_m_s2,
        )
        self.rest = FieldXY(*p.ball_rest)
        first = self.shots[0].origin if self.shots else self.rest
        self.sim.reset(first, self.start, self.agent.initial_posture())
        self.port = SimPort(self.sim, np.random.default_rng([seed, 2]))
        self.agent.reset(self.start)
        # bookkeeping
        self.phase = "wait_keeper"
        self.phase_start = 0.0
        self.in_goal_since = math.nan
        self.shot_index = 0
        self.referee: Referee | None = None
        self.outcomes: list[dict[str, Any]] = []
        self.violations: list[dict[str, Any]] = []
        self.clears = 0
        self.kicked_by_keeper = False
        self.armed = False
        self.outside = False
        self.carried_into_goal = False
        self.first_in_goal_s = math.nan
        self.last_motion = "stand"
        self.last_state = ""
        self.states_seen: set[str] = set()
        self.frames_rendered = 0
        self.done = False
        self.camera_image: Any = None

    # --- helpers -------------------------------------------------------------------------------
    @property
    def t(self) -> float:
        return self.sim.time

    def _violate(self, kind: str, detail: str = "") -> None:
        self.violations.append(
            {"type": kind, "time_s": round(self.t, 3), "shot": self.shot_index, "detail": detail}
        )

    def keeper_in_goal(self) -> bool:
        return self.world.field.in_own_goal_area(
            self.sim.base_pose.position, self.params.goal_area_margin_m
        )

    def _ball_xy(self) -> FieldXY:
        b = self.sim.ball_position()
        return FieldXY(float(b[0]), float(b[1]))

    def _ball_speed(self) -> float:
        v = self.sim.ball_velocity()
        return math.hypot(float(v[0]), float(v[1]))

    def _set_phase(self, phase: str) -> None:
        self.phase = phase
        self.phase_start = self.t

    def _park_ball(self) -> None:
        """The shooter gets the ball back and puts it at the next shot's origin at once (so the
        keeper can see it while it returns); after the last shot, out of play."""
        nxt = self.shot_index + 1
        at = self.shots[nxt].origin if nxt < len(self.shots) else self.rest
        self.sim.set_ball((at.x, at.y, self.world.field.ball_radius), (0, 0, 0))

    # --- one cycle -----------------------------------------------------------------------------
    def step_cycle(self) -> None:
        sim, agent = self.sim, self.agent
        sp = sim.params
        frame = self.port.sensor_frame(self.render)
        self.frames_rendered += int(self.render)
        rec = agent.cycle(frame)
        if (
            self.camera_image is None
            and frame.camera is not None
            and rec.percepts.balls
            and self.phase == "flight"
        ):
            self.camera_image = frame.camera.image
        state = agent.behavior.state
        self.states_seen.add(state)
        self._check_invariants(state)
        self._shooter(state)
        motion_dt = sp.motion_steps * sp.physics_dt_s
        for _ in range(sp.cycle_steps // sp.motion_steps):
            self.port.apply(agent.motion_tick(motion_dt), agent.motion)
            ev = sim.step(sp.motion_steps)
            active = agent.motion.status().active
            if active != self.last_motion:
                if active in DEFENCE_MOTIONS and not self._ball_in_play():
                    self._violate("dive_without_ball_in_play", active)
                self.last_motion = active
            if self.referee is not None and self.phase == "flight":
                bp, bv = sim.ball_position(), sim.ball_velocity()
                self.referee.update(
                    sim.time,
                    (float(bp[0]), float(bp[1]), float(bp[2])),
                    (float(bv[0]), float(bv[1]), float(bv[2])),
                    ev.keeper_touched_ball,
                )
            elif ev.keeper_touched_ball and "kick" in (active, sim.body_motion()):
                self.kicked_by_keeper = True

    def _ball_in_play(self) -> bool:
        return self.phase == "flight" and self._ball_speed() > 0.1

    def _check_invariants(self, state: str) -> None:
        f = self.world.field
        me = self.sim.base_pose.position
        if not self.armed and self.keeper_in_goal():
            self.armed = True
            self.first_in_goal_s = self.t
        # A dive near the line can carry the body into its own goal (the dynamic NAO falls
        # where physics takes it); lying or standing up in the goal's mouth after a save is
        # not leaving, walking into it is.
        in_mouth = (
            f.own_goal_line_x - f.dims.goal_depth_m <= me.x <= f.own_goal_line_x
            and abs(me.y) <= f.dims.goal_inner_width_m / 2.0
        )
        # carried in by a dive: exempt until it is out of the mouth again
        self.carried_into_goal = in_mouth and (self.carried_into_goal or state in FALLEN_STATES)
        outside = (
            self.armed
            and state not in CHASE_STATES
            and not self.carried_into_goal
            and not f.in_own_penalty_area(me, self.params.area_margin_m)
        )
        if outside and not self.outside:
            # One violation per excursion.
            self._violate("left_penalty_area", f"{state} at ({me.x:.2f}, {me.y:.2f})")
        self.outside = outside
        self.last_state = state

    def _shooter(self, state: str) -> None:
        p = self.params
        f = self.world.field
        if self.phase == "wait_keeper":
            ready = self.keeper_in_goal() and state in ("SeekingBall", "Defending")
            if ready and math.isnan(self.in_goal_since):
                self.in_goal_since = self.t
            if not ready:
                self.in_goal_since = math.nan
            waited = self.t - self.phase_start
            if (ready and self.t - self.in_goal_since >= p.keeper_ready_s) or waited > p.max_wait_s:
                if not ready:
                    self._violate("not_back_in_goal", f"{state}")
                if self.shot_index >= len(self.shots):
                    self.done = True
                    return
                self._set_phase("placed")
        elif self.phase == "placed":
            if self.t - self.phase_start >= p.rest_s:
                s = self.shots[self.shot_index]
                self.sim.kick(*s.velocity)
                sp = self.sim.params
                self.referee = Referee(
                    f, sp.ball_deceleration_m_s2, sp.rest_speed_m_s, sp.rest_time_s
                )
                self.referee.kicked = True
                self._set_phase("flight")
        elif self.phase == "flight":
            ref = self.referee
            assert ref is not None
            if ref.outcome is None and self.t - self.phase_start > p.flight_timeout_s:
                ref.timeout(self.t)
            if ref.outcome is not None:
                s = self.shots[self.shot_index]
                self.outcomes.append(
                    {
                        "shot": self.shot_index,
                        "outcome": ref.outcome,
                        "origin": [round(s.origin.x, 3), round(s.origin.y, 3)],
                        "target": [round(s.target.x, 3), round(s.target.y, 3)],
                        "speed_m_s": round(s.speed_m_s, 3),
                        "decided_s": round(self.t, 3),
                    }
                )
                self.kicked_by_keeper = False
                if ref.outcome == "goal" or not f.in_own_penalty_area(self._ball_xy(), 0.0):
                    self._park_ball()
                    self._next_shot()
                else:
                    self._set_phase("clearing")
        elif self.phase == "clearing":
            out = not f.in_own_penalty_area(self._ball_xy(), 0.0)
            if out:
                if self.kicked_by_keeper:
                    self.clears += 1
                self._park_ball()
                self._next_shot()
            elif self.t - self.phase_start > p.clear_timeout_s:
                self._park_ball()
                self._next_shot()

    def _next_shot(self) -> None:
        self.shot_index += 1
        self.referee = None
        self.in_goal_since = math.nan
        self._set_phase("wait_keeper")

    def summary(self) -> dict[str, Any]:
        """Counts of the referee's outcomes, and the benchmark's metrics (`bench.metrics.score`,
        the one definition: each shot played is also run with no keeper on the field)."""
        from goalie.bench.metrics import EpisodeSummary, score

        counts = {
            k: sum(o["outcome"] == k for o in self.outcomes)
            for k in ("goal", "save", "miss", "timeout")
        }
        played = self.shots[: len(self.outcomes)]
        base = baseline_outcomes(self.world, played) if played else []
        m = score(
            [
                EpisodeSummary(i, "", o["outcome"], o["outcome"] == "save", math.nan, ())
                for i, o in enumerate(self.outcomes)
            ],
            [b == "goal" for b in base],
        )
        return {
            "scenario": NAME,
            "seed": self.seed,
            "perception": self.perception_name,
            "rendered": self.render,
            "shots": len(self.outcomes),
            "on_target": m["on_target"],
            "threats": m["threats"],
            "saves": m["saves"],
            "save_rate": m["save_rate"],
            "own_goals": m["own_goals"],
            "goals": counts["goal"],
            "referee_saves": counts["save"],
            "misses": counts["miss"],
            "timeouts": counts["timeout"],
            "clears": self.clears,
            "invariant_violations": len(self.violations),
            "violations": self.violations,
            "time_to_goal_s": None
            if math.isnan(self.first_in_goal_s)
            else round(self.first_in_goal_s, 2),
            "sim_time_s": round(self.t, 2),
            "frames_rendered": self.frames_rendered,
            "states_seen": sorted(self.states_seen),
            "episodes": self.outcomes,
        }

    def run(self, progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
        """Until every shot is decided and the keeper is back (or failed to come back)."""
        last = -1
        while not self.done:
            self.step_cycle()
            if progress is not None and self.shot_index != last:
                last = self.shot_index
                progress(min(self.shot_index, len(self.shots)), len(self.shots))
        return self.summary()

    def close(self) -> None:
        self.sim.close()


def run(
    settings: Settings,
    seed: int = 0,
    render: bool = True,
    progress: Callable[[int, int], None] | None = None,
    shots: int | None = None,
) -> dict[str, Any]:
    """The registered run mode: returns the JSON summary."""
    g = GameDefence(settings, seed, render, shots)
    try:
        return g.run(progress)
    finally:
        g.close()
