"""Values that are another module's (`"@module.key"`): the physical constants live in one
file (field.toml) and every module, policy and the simulator reads them from there."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import pytest

from goalie.config import ConfigError, Settings
from goalie.config.loader import CONFIG_DIR
from goalie.geometry.field import FieldDimensions
from goalie.modeling.ball_filter import BallFilterParams
from goalie.modeling.shot_prediction import ShotPredictionParams
from goalie.sim.params import SimParams


@dataclass(frozen=True)
class Uses:
    decel_m_s2: float
    radius_m: float


def _dir(tmp_path: Path, uses: str) -> Settings:
    (tmp_path / "phys.toml").write_text("decel = 0.25\ndiameter = 0.1\nname = 'x'\n")
    (tmp_path / "uses.toml").write_text(uses)
    return Settings(config_dir=tmp_path)


def test_a_reference_reads_the_other_modules_value_and_a_part_of_it(tmp_path):
    s = _dir(tmp_path, 'decel_m_s2 = "@phys.decel"\nradius_m = "@phys.diameter/2"\n')
    assert s.load(Uses, "uses") == Uses(0.25, 0.05)


def test_setting_the_constant_reaches_every_reader_and_a_readers_own_set_only_it():
    s = Settings()
    s.add_override("field.ball_rolling_decel_m_s2=0.45")
    assert s.load(BallFilterParams, "ball_filter").decel_m_s2 == 0.45
    assert s.load(SimParams, "sim").ball_deceleration_m_s2 == 0.45
    s = Settings()
    s.add_override("ball_filter.decel_m_s2=0.5")
    assert s.load(BallFilterParams, "ball_filter").decel_m_s2 == 0.5
    assert s.load(ShotPredictionParams, "shot_prediction").decel_m_s2 == 0.30


@pytest.mark.parametrize(
    ("uses", "text"),
    [
        ('decel_m_s2 = "@phys.nope"\nradius_m = 0.1\n', "reference '@phys.nope': no such key"),
        ('decel_m_s2 = "@nomodule.x"\nradius_m = 0.1\n', "no default configuration"),
        ('decel_m_s2 = "@phys"\nradius_m = 0.1\n', "bad reference"),
        ('decel_m_s2 = "@phys.name/2"\nradius_m = 0.1\n', "not a number"),
        ('decel_m_s2 = "@uses.decel_m_s2"\nradius_m = 0.1\n', "nest too deep"),
        ('decel_m_s2 = "@phys.name"\nradius_m = 0.1\n', "must be a number"),
    ],
)
def test_a_bad_reference_is_a_config_error(tmp_path, uses, text):
    s = _dir(tmp_path, uses)
    with pytest.raises(ConfigError, match=text):
        s.load(Uses, "uses")


def test_the_shipped_friction_and_ball_size_are_written_once():
    field = Settings().load(FieldDimensions, "field")
    assert field.ball_rolling_decel_m_s2 == 0.30
    copies = []
    for p in sorted(CONFIG_DIR.rglob("*.toml")):
        if p.name == "field.toml":
            continue
        data = tomllib.loads(p.read_text())
        for k, v in data.items():
            physical = k.endswith(("decel_m_s2", "deceleration_m_s2", "ball_radius_m"))
            if physical and not isinstance(v, str):
                copies.append(f"{p.relative_to(CONFIG_DIR)}: {k} = {v}")
    assert copies == []
