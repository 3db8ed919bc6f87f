"""The cycle assembled from the stages' contracts: order, refusals (a representation without
provider or with two), the providers `agent.toml` names, every representation by name."""

from __future__ import annotations

from dataclasses import replace

import pytest

from goalie.agent import CYCLE_INPUTS, Agent
from goalie.config import ConfigError, Settings
from goalie.cycle import CycleError, Stage, assemble, run
from goalie.geometry.frames import Pose2D
from goalie.module import Contract
from goalie.representations.perception import Percepts


def stage(name: str, requires: tuple[str, ...], provides: tuple[str, ...]) -> Stage:
    return Stage(
        name,
        Contract(requires, provides),
        lambda _, r: tuple(f"{name}({','.join(str(r[q]) for q in requires)})" for _ in provides),
    )


def test_assemble_orders_by_what_each_stage_requires_and_run_fills_every_representation():
    stages = [
        stage("c", ("b",), ("c",)),
        stage("b", ("a",), ("b",)),
        stage("sink", ("c",), ()),
    ]
    ordered = assemble(stages, ("a",))
    assert [s.name for s in ordered] == ["b", "c", "sink"]
    reps = run(ordered, {"a": "x"})
    assert reps == {"a": "x", "b": "b(x)", "c": "c(b(x))"}


def test_a_missing_provider_is_a_clear_error():
    with pytest.raises(CycleError, match="stage 'c' requires 'b', which no stage provides"):
        assemble([stage("c", ("b",), ("c",))], ("a",))


def test_a_doubly_provided_representation_is_a_clear_error():
    with pytest.raises(CycleError, match="'b' is provided by both stage 'one' and stage 'two'"):
        assemble([stage("one", ("a",), ("b",)), stage("two", ("a",), ("b",))], ("a",))
    with pytest.raises(CycleError, match="provided by both the cycle's inputs and stage 'x'"):
        assemble([stage("x", (), ("a",))], ("a",))


def test_stages_that_require_each_other_are_refused():
    with pytest.raises(CycleError, match="require each other"):
        assemble([stage("p", ("q",), ("p",)), stage("q", ("p",), ("q",))], ())


def test_a_cycle_error_is_a_config_error():
    assert issubclass(CycleError, ConfigError)  # the CLI prints it in one line, exit 2


class _Blind:
    """A perception that never sees anything."""

    def step(self, frame):
        return Percepts(frame.time_s)

    def reset(self):
        pass


class _Wrong(_Blind):
    CONTRACT = Contract(("sensor_frame",), ("ball_percepts",))


def _frame(t: float):
    from tests.net.test_receiver import frame

    return frame(t)


def test_the_agents_cycle_names_every_representation(settings, field, nao):
    agent = Agent(settings, field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    names = [s.name for s in agent.stages]
    assert names == [
        "game_state",
        "perception",
        "odometry",
        "localization",
        "ball_filter",
        "team_ball",
        "shot_prediction",
        "keeper",
        "motion",
    ]
    rec = agent.cycle(_frame(1.0))
    reps = agent.representations
    assert set(reps) == {
        *CYCLE_INPUTS,
        "game_state",
        "percepts",
        "odometry",
        "robot_pose",
        "own_ball_model",
        "ball_model",
        "shot_prediction",
        "behavior_output",
    }
    assert reps["robot_pose"] is rec.pose and reps["behavior_output"] is rec.behavior
    assert reps["ball_model"] is reps["own_ball_model"]  # no teammates: the own ball


def test_the_ball_model_provider_is_configuration(field, nao):
    from tests.net.test_team import decode_team_message, team_vector, to_teammate

    mate = to_teammate(decode_team_message(team_vector()), received_time_s=1.0)
    f = replace(_frame(1.0), teammates=(mate,))
    s = Settings()
    team = Agent(s, field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    assert team.cycle(f).ball.valid  # blind, but a teammate sees the ball
    s = Settings()
    s.add_override('agent.ball_model="own_ball"')
    own = Agent(s, field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    assert "own_ball" in [st.name for st in own.stages]
    assert not own.cycle(f).ball.valid  # its own model only


def test_a_bad_provider_name_or_provider_is_refused(field, nao):
    s = Settings()
    s.add_override('agent.ball_model="crystal_ball"')
    with pytest.raises(ConfigError, match="ball_model' must be one of"):
        Agent(s, field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    with pytest.raises(CycleError, match="perception provider _Wrong"):
        Agent(Settings(), field, nao, _Wrong(), Pose2D(-4.25, 0.0, 0.0))
    agent = Agent(Settings(), field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    with pytest.raises(CycleError):
        agent.perception = _Wrong()


def test_the_agents_odometry_takes_its_turn_from_the_gyro(settings, field, nao):
    """A frame with an IMU (the dynamic NAO, LoLA): the localization and the ball filter get the
    walk's odometry with the gyro's turn; without one, the walk's as it came."""
    from goalie.representations.sensor import ImuReading

    agent = Agent(settings, field, nao, _Blind(), Pose2D(-4.25, 0.0, 0.0))
    imu = ImuReading((0.0, 0.0, 0.6), (0.0, 0.0, 9.81), (0.0, 0.0))
    for k in range(4):
        agent.cycle(replace(_frame(1.0 + k / 30), imu=imu))
    assert agent.representations["odometry"].theta == pytest.approx(0.6 * 3 / 30)
    agent.reset(Pose2D(-4.25, 0.0, 0.0))
    f = replace(_frame(2.0), odometry=Pose2D(0.1, 0.0, 0.2))
    agent.cycle(f)
    assert agent.representations["odometry"] == f.odometry
