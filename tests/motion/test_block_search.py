"""scripts/block_search.py's motions: the candidates are valid motion files, symmetric but for
their left-right parameters, and the plant's get-up starts from the plant's end pose."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from types import ModuleType

import pytest

from goalie.motion.joint_motion import (
    DATA_DIR,
    joint_motion_toml,
    load_joint_motions,
    parse_joint_motion,
)
from tests.scripts import load_script


@pytest.fixture(scope="module")
def bs() -> ModuleType:
    return load_script("block_search")


def _start(bs: ModuleType, name: str) -> dict[str, float]:
    return {s[0]: s[1] for s in bs.SPECS[name]}


def _last_angles(m: object) -> dict[str, float]:
    out: dict[str, float] = {}
    for k in m.keyframes:  # type: ignore[attr-defined]
        out.update(dict(k.angles))
    return out


@pytest.mark.parametrize("name", ["plant", "squat"])
def test_candidates_mirror_left_and_right(bs: ModuleType, name: str) -> None:
    p = {k: v for k, v in _start(bs, name).items() if not k.startswith("d")}
    m = parse_joint_motion(bs.motion_data(name, p), "candidate")
    q = _last_angles(m)
    for j in bs.LEG[1:] + bs.ARM:
        if f"L{j}" not in q:
            continue
        sign = -1.0 if j in bs.FLIP else 1.0
        assert q[f"R{j}"] == pytest.approx(sign * q[f"L{j}"], abs=1e-9), j
    assert m.duration_s == bs.HOLD_S[name]
    assert m.falls == (name == "plant")


def test_left_right_parameter_splits_a_joint(bs: ModuleType) -> None:
    p = _start(bs, "plant")
    p.update({k: 0.0 for k in p if k.startswith("d")}, dHipRoll1=5.0)
    first = dict(parse_joint_motion(bs.motion_data("plant", p), "c").keyframes[0].angles)
    # left 5 deg more, the mirrored right 5 deg less than the shared value
    assert math.degrees(first["LHipRoll"]) == pytest.approx(p["HipRoll1"] + 5.0, abs=0.01)
    assert math.degrees(first["RHipRoll"]) == pytest.approx(-(p["HipRoll1"] - 5.0), abs=0.01)


def test_angles_past_a_limit_are_clipped_into_it(bs: ModuleType) -> None:
    p = _start(bs, "squat")
    p["KneePitch1"] = 200.0
    m = parse_joint_motion(bs.motion_data("squat", p), "c")  # would raise past the limit
    assert math.degrees(dict(m.keyframes[0].angles)["LKneePitch"]) < 121.1


def test_get_up_starts_from_the_plant_end(bs: ModuleType, tmp_path: Path) -> None:
    motions = load_joint_motions()
    p = _start(bs, "plant")
    p["HipRoll2"] = 30.0
    plant = parse_joint_motion(bs.motion_data("plant", p), "c")
    gu = bs.get_up_from(plant, motions["get_up_plant"])
    first = dict(gu.keyframes[0].angles)
    assert first["LHipRoll"] == pytest.approx(math.radians(30.0), abs=1e-3)
    assert gu.keyframes[1:] == motions["get_up_plant"].keyframes[1:]
    # written as the file: the first keyframe changed, the rest of the text as it was
    text = bs.get_up_toml(gu, DATA_DIR / "get_up_plant.toml")
    data = tomllib.loads(text)
    assert data["keyframes"][0]["deg"]["LHipRoll"] == pytest.approx(30.0, abs=0.01)
    original = tomllib.loads((DATA_DIR / "get_up_plant.toml").read_text())
    assert data["keyframes"][1:] == original["keyframes"][1:]
    parsed = parse_joint_motion(data, "get_up_plant")
    assert parsed.duration_s == motions["get_up_plant"].duration_s


def test_motion_text_keeps_falls() -> None:
    kfs = [{"t_s": 0.2, "deg": {"LKneePitch": 40.0}}]
    for falls in (True, False):
        data = tomllib.loads(joint_motion_toml("x", kfs, "note", falls=falls))
        assert data["falls"] is falls
        assert parse_joint_motion(data, "x").falls is falls
