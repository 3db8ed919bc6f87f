"""Reach tables measured on the dynamic body: the script's output loads, bad files are refused."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import goalie.motion.reach as kf
from goalie.motion.keyframes import MotionDataError
from goalie.motion.reach import load_reach_table
from tests.scripts import load_script


def _script():  # type: ignore[no-untyped-def]
    return load_script("reach_tables")


BENCH = {
    "runs": 3,
    "seed": 0,
    "motions": {
        "dive_left": {
            "reach_m": [[0.0, 0.1], [0.25, 0.3], [0.5, 0.65]],
            "reach_m_at_0_5s": 0.65,
            "time_to_ground_s": 0.4,
            "success_rate": 1.0,
            "duration_s": 1.2,
        },
        "stand": {
            "reach_m": [[0.0, 0.1]],
            "reach_m_at_0_5s": 0.1,
            "time_to_ground_s": None,
            "success_rate": 1.0,
            "duration_s": 0.6,
        },
    },
    "walk": {"sideways_mps": 0.12},
}


def test_script_table_loads_as_reaches(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    t = _script().table(BENCH)
    (tmp_path / "x.json").write_text(json.dumps(t))
    monkeypatch.setattr(kf, "REACH_DIR", tmp_path)
    motions, vy = load_reach_table("x")
    assert vy == 0.12
    d = motions["dive_left"]
    assert d.side == "left" and d.falls
    assert d.reach_at(0.5) == pytest.approx(0.65)
    # no working get-up: the dive keeps the keeper down for long
    assert d.ground_time_s > 5.0
    assert motions["stand"].reach_at(1.0) == pytest.approx(0.1)


def test_bad_reach_table_is_refused(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    t = _script().table(BENCH)
    t["motions"]["dive_left"]["times_s"] = [0.0, 0.0, 0.5]
    (tmp_path / "x.json").write_text(json.dumps(t))
    (tmp_path / "y.json").write_text("{")
    monkeypatch.setattr(kf, "REACH_DIR", tmp_path)
    with pytest.raises(MotionDataError, match="bad times"):
        load_reach_table("x")
    with pytest.raises(MotionDataError, match="not a reach table"):
        load_reach_table("y")


def test_a_measured_get_up_after_the_dive_sets_its_ground_time() -> None:
    bench = dict(BENCH)
    bench["get_up"] = {
        "dive_left": {"success_rate": 1.0, "time_to_get_up_s": 4.0},
        "push_front": {"success_rate": 0.5, "time_to_get_up_s": 9.0},
    }
    d = _script().table(bench)["motions"]["dive_left"]
    # lying from the ground contact (0.4 s) to the motion's end (1.2 s), then the get-up
    assert d["ground_time_s"] == pytest.approx(0.8 + 4.0)
    assert d["duration_s"] == pytest.approx(1.2 + 4.0)
    bench["motions"] = {**BENCH["motions"], "plant": {**BENCH["motions"]["stand"]}}
    bench["motions"]["plant"]["duration_s"] = 1.5
    bench["get_up"]["plant"] = {"success_rate": 0.98, "time_to_get_up_s": 2.2}
    plant = _script().table(bench)["motions"]["plant"]
    # the block, then up (2 % of the time never: charged 10 s)
    assert plant["ground_time_s"] == pytest.approx(1.5 + 0.98 * 2.2 + 0.02 * 10.0)
    bench["get_up"] = {"dive_left": {"success_rate": 0.9, "time_to_get_up_s": 4.0}}
    assert _script().table(bench)["motions"]["dive_left"]["ground_time_s"] > 5.0  # unreliable


def test_script_prefers_what_the_probe_balls_blocked() -> None:
    bench = json.loads(json.dumps(BENCH))
    dive = bench["motions"]["dive_left"]
    dive["block_reach_m"] = [[0.0, 0.07], [0.5, 0.32], [1.0, 0.63]]
    dive["block_min_lateral_m"] = 0.175
    bench["motions"]["stand"]["block_reach_m"] = [[0.0, 0.075]]
    t = _script().table(bench)
    d = t["motions"]["dive_left"]
    assert d["lateral_reach_m"] == [0.07, 0.32, 0.63] and d["min_lateral_m"] == 0.175
    assert t["measure"] == "blocked probe balls" and t["body"] == "dynamic"


def test_auto_table_follows_the_body() -> None:
    from goalie.config import Settings
    from goalie.motion.reach import load_motion_reaches, resolve_reach_table

    dyn = Settings()
    dyn.add_override('sim.body="dynamic"')
    assert resolve_reach_table("auto", dyn) == "dynamic"
    assert resolve_reach_table("auto", Settings()) == "dynamic"  # the default body
    kin_settings = Settings()
    kin_settings.add_override('sim.body="kinematic"')
    assert resolve_reach_table("auto", kin_settings) == ""
    assert resolve_reach_table("", dyn) == ""  # an explicit choice stays
    measured, _ = load_reach_table("dynamic")
    by_name = {r.name: r for r in load_motion_reaches(dyn)}
    assert by_name["dive_left"].reach_at(0.5) == pytest.approx(measured["dive_left"].reach_at(0.5))
    kin = {r.name: r for r in load_motion_reaches(kin_settings)}
    # the kinematic body keeps the forward kinematics of its keyframes (which it blocks)
    assert kin["dive_left"].reach_at(0.5) > 0.5
    assert kin["dive_left"].times_s != measured["dive_left"].times_s


def test_script_base_keeps_the_motions_the_bench_files_do_not_measure(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The dives measured again (from a walk), the rest of the shipped table as it was."""
    mod = _script()
    bench = json.loads(json.dumps(BENCH))
    del bench["motions"]["stand"]
    bench["start"] = "walk"
    (tmp_path / "b.json").write_text(json.dumps(bench))
    base = mod.table(BENCH)
    base["motions"]["stand"]["lateral_reach_m"] = [0.075]
    (tmp_path / "base.json").write_text(json.dumps(base))
    monkeypatch.setattr(mod, "OUT_DIR", tmp_path)
    argv = [str(tmp_path / "b.json"), "--name", "n", "--base", str(tmp_path / "base.json")]
    assert mod.main(argv) == 0
    out = json.loads((tmp_path / "n.json").read_text())
    assert set(out["motions"]) == {"stand", "dive_left"}
    assert out["motions"]["stand"]["lateral_reach_m"] == [0.075]
    assert out["motions"]["dive_left"]["lateral_reach_m"] == [0.1, 0.3, 0.65]
    assert "from a walk" in out["source"] and out["walk"] == {"sideways_mps": 0.12}
    assert mod.main([str(tmp_path / "b.json"), "--base", str(tmp_path / "nope.json")]) == 2


def test_the_dynamic_walks_measured_start_slows_the_sidestep() -> None:
    """The dynamic table carries how far the body has stepped aside from the stand over time
    (`goalie bench motions --only walk_start`): the sidestep's reach follows it (next to nothing
    in the first 0.25 s, the joint walk shifts its weight first), then the measured speed; the
    kinematic body keeps the ramp of its limits."""
    from goalie.config import Settings
    from goalie.motion.reach import load_motion_reaches, load_walk_start, walk_reach

    start = load_walk_start("dynamic")
    assert start and start[0] == (0.0, 0.0) and start[-1][1] > 0.05
    dyn = Settings()
    dyn.add_override('sim.body="dynamic"')
    side = {r.name: r for r in load_motion_reaches(dyn)}["sidestep"]
    stand = {r.name: r for r in load_motion_reaches(dyn)}["stand"].reach_at(0.0)
    assert side.reach_at(0.2) - stand < 0.005
    ramp = walk_reach("x", stand, 0.105, 0.6)
    assert side.reach_at(0.5) < ramp.reach_at(0.5) - 0.02
    t_end, d_end = start[-1]
    assert side.reach_at(t_end + 1.0) == pytest.approx(stand + d_end + 0.105, abs=0.01)
    kin_settings = Settings()
    kin_settings.add_override('sim.body="kinematic"')
    kin = {r.name: r for r in load_motion_reaches(kin_settings)}["sidestep"]
    assert kin.reach_at(0.5) - kin.reach_at(0.0) > 0.04


def test_min_with_keeps_what_both_starts_block() -> None:
    motions = {
        "plant": {"block_reach_m": [[0.0, 0.075], [0.5, 0.25]], "block_min_lateral_m": 0.0},
        "stand": {"block_reach_m": [[0.0, 0.075]]},
    }
    walk = {"plant": {"block_reach_m": [[0.0, 0.1], [0.5, 0.15]], "block_min_lateral_m": 0.05}}
    assert _script().lower_blocks(motions, walk) == ["plant"]
    assert motions["plant"]["block_reach_m"] == [[0.0, 0.075], [0.5, 0.15]]
    assert motions["plant"]["block_min_lateral_m"] == 0.05
    assert motions["stand"]["block_reach_m"] == [[0.0, 0.075]]  # not in the walk file
