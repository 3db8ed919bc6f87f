"""Parameters are validated by range when they load (config/ranges.py): each value a new user
tried that hung, divided by zero, crashed in MuJoCo or was silently accepted is now one clear
error line and exit code 2; fields without a declared range stay free."""

import dataclasses
import importlib

import pytest

from goalie.cli import main
from goalie.config import ConfigError, Settings, parse_dataclass
from goalie.config.ranges import CHECKS, RANGES, between, ge, range_field

MODULES = {
    "field": "goalie.geometry.field:FieldDimensions",
    "robot": "goalie.geometry.kinematics:NaoDimensions",
    "sim": "goalie.sim.params:SimParams",
    "oracle": "goalie.sim.oracle:OracleParams",
    "game_defence": "goalie.sim.scenarios.game_defence:GameDefenceParams",
    "vision": "goalie.perception.params:VisionParams",
    "camera": "goalie.perception.calibration:CameraCalibration",
    "ball_filter": "goalie.modeling.ball_filter:BallFilterParams",
    "localization": "goalie.modeling.localization.params:LocalizationParams",
    "shot_prediction": "goalie.modeling.shot_prediction:ShotPredictionParams",
    "team_ball": "goalie.modeling.team_ball:TeamBallParams",
    "odometry": "goalie.modeling.odometry:OdometryParams",
    "motion": "goalie.motion.params:MotionParams",
    "agent": "goalie.agent:AgentParams",
    "keeper": "goalie.behavior.keeper.parameters:KeeperParams",
    "penalty_keeper": "goalie.behavior.penalty_keeper:PenaltyKeeperParams",
    "penalty_striker": "goalie.behavior.penalty_striker:PenaltyStrikerParams",
    "gamecontroller": "goalie.net.params:GameControllerParams",
    "policy_naodevils": "goalie.behavior.policies.naodevils:NaoDevilsParams",
    "policy_oracle": "goalie.behavior.policies.oracle:OracleParams",
    "policy_ours": "goalie.behavior.policies.ours:OursParams",
    "policy_runswift": "goalie.behavior.policies.runswift:RunswiftParams",
    "policy_hulks": "goalie.behavior.policies.hulks:HulksParams",
    "policy_thesis": "goalie.behavior.policies.thesis:ThesisParams",
    "policy_bhuman": "goalie.behavior.policies.bhuman:BHumanParams",
}


def _cls(path: str) -> type:
    mod, name = path.split(":")
    return getattr(importlib.import_module(mod), name)


@pytest.mark.parametrize(
    ("argv", "text"),
    [
        (["sim", "--set", "sim.cycle_steps=0"], "key 'cycle_steps' must be >= 1, got 0"),
        (["sim", "--set", "sim.motion_steps=0"], "key 'motion_steps' must be >= 1, got 0"),
        (["sim", "--set", "sim.motion_steps=3"], "cycle_steps must be a multiple of motion_steps"),
        (
            ["sim", "--set", "field.goal_inner_width_m=-1.5"],
            "key 'goal_inner_width_m' must be > 0, got -1.5",
        ),
        (["sim", "--scenario", "game-defence", "--shots", "-3"], "--shots must be >= 1, got -3"),
        (["sim", "--set", "oracle.miss_rate=2"], "key 'miss_rate' must be >= 0 and <= 1, got 2"),
        (["sim", "--set", "sim.physics_dt_s=nan"], "key 'physics_dt_s' must be > 0, got nan"),
    ],
)
def test_out_of_range_is_one_error_line_and_exit_2(argv, text, capsys):
    assert main([*argv, "--no-render"]) == 2
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if "error" in line]
    assert len(lines) == 1 and text in lines[0] and "Traceback" not in err


def test_every_declared_range_names_a_real_field_and_the_defaults_fit():
    known = {}
    for path in MODULES.values():
        stack = [_cls(path)]
        while stack:
            c = stack.pop()
            known[f"{c.__module__}.{c.__qualname__}"] = {f.name for f in dataclasses.fields(c)}
            stack += [f.type for f in dataclasses.fields(c) if isinstance(f.type, type)]
            hints = __import__("typing").get_type_hints(c)
            stack += [t for t in hints.values() if dataclasses.is_dataclass(t)]
    for key, fields in {**RANGES, **{k: {} for k in CHECKS}}.items():
        assert key in known, key
        assert set(fields) <= known[key], (key, set(fields) - known[key])
    s = Settings()
    for module, path in MODULES.items():
        s.load(_cls(path), module)  # the shipped values are inside their ranges


def test_fields_without_a_range_stay_free_and_metadata_ranges_work():
    # A signed offset has no range: any number loads.
    s = Settings()
    s.add_override("keeper.kick_ball_y_m=-7.0")
    assert s.load(_cls(MODULES["keeper"]), "keeper").kick_ball_y_m == -7.0

    @dataclasses.dataclass(frozen=True)
    class P:
        free: float
        count: int = range_field(ge(1), default=1)
        share: tuple[float, ...] = range_field(between(0.0, 1.0), default=())

    assert parse_dataclass(P, {"free": -1e9, "count": 3, "share": [0.0, 1.0]}, "x").count == 3
    with pytest.raises(ConfigError, match=r"x: key 'count' must be >= 1, got 0"):
        parse_dataclass(P, {"free": 0.0, "count": 0}, "x")
    with pytest.raises(ConfigError, match=r"key 'share' must be >= 0 and <= 1"):
        parse_dataclass(P, {"free": 0.0, "share": [0.5, 1.5]}, "x")


def test_the_layer_that_sets_a_bad_value_is_named():
    s = Settings()
    s.add_override("localization.num_particles=0")
    with pytest.raises(ConfigError, match=r"^--set localization\.\*: key 'num_particles'"):
        s.load(_cls(MODULES["localization"]), "localization")


def test_ours_takes_its_range_from_the_tuners_bounds():
    # One range per parameter: a negative defer margin (dive a little more eagerly) is inside
    # the bounds `goalie tune` searches, so it loads; past the bound it is refused.
    s = Settings()
    s.add_override("policy_ours.defer_margin=-0.1")
    assert s.load(_cls(MODULES["policy_ours"]), "policy_ours").defer_margin == -0.1
    s = Settings()
    s.add_override("policy_ours.defer_margin=0.6")
    with pytest.raises(ConfigError, match="defer_margin"):
        s.load(_cls(MODULES["policy_ours"]), "policy_ours")
