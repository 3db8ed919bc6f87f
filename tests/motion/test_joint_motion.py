"""Joint-space motion files: validation when they load, mirroring, the player."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.motion.joint_motion import JointMotionPlayer, load_joint_motions
from goalie.motion.keyframes import MotionDataError

GOOD = """
name = "m"
[[keyframes]]
t_s = 0.2
interpolation = "linear"
stiffness = { all = 0.5, lleg = 1.0 }
[keyframes.deg]
LKneePitch = 90.0
[[keyframes]]
t_s = 0.4
[keyframes.deg]
LKneePitch = 45.0
"""


def _write(tmp: Path, text: str) -> Path:
    (tmp / "m.toml").write_text(text)
    return tmp


def test_shipped_motions_load_and_mirror() -> None:
    ms = load_joint_motions()
    for n in ("stand", "squat", "plant", "dive_left", "dive_right"):
        assert n in ms
    left, right = ms["dive_left"], ms["dive_right"]
    assert right.side == "right" and right.falls
    la = dict(left.keyframes[0].angles)
    ra = dict(right.keyframes[0].angles)
    assert ra["RKneePitch"] == pytest.approx(la["LKneePitch"])
    assert ra["RAnkleRoll"] == pytest.approx(-la["LAnkleRoll"])
    assert ra["LHipYawPitch"] == pytest.approx(la["LHipYawPitch"])  # one motor, not mirrored


def test_player_interpolates_angles_and_phase_stiffness(tmp_path: Path) -> None:
    m = load_joint_motions(_write(tmp_path, GOOD))["m"]
    start = np.zeros(25)
    p = JointMotionPlayer(m, start)
    k = LOLA_JOINT_INDEX["LKneePitch"]
    q, s = p.at(0.1)
    assert q[k] == pytest.approx(math.radians(45.0))  # linear, halfway to 90
    assert s[k] == 1.0 and s[LOLA_JOINT_INDEX["HeadYaw"]] == 0.5
    q, s = p.at(10.0)
    assert q[k] == pytest.approx(math.radians(45.0))
    assert s[LOLA_JOINT_INDEX["HeadYaw"]] == 0.5  # stiffness kept from the previous phase


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            GOOD.replace("LKneePitch = 90.0", "LKnee = 90.0"),
            "unknown joint 'keyframes[0].deg.LKnee'",
        ),
        (GOOD.replace("LKneePitch = 90.0", "LKneePitch = 130.0"), "past the joint's limits"),
        (GOOD.replace("t_s = 0.4", "t_s = 0.2"), "must be greater than the previous"),
        (GOOD.replace("LKneePitch = 90.0", "LKneePitch = nan"), "must be a finite number"),
        (GOOD.replace("all = 0.5", "all = 1.5"), "must be in 0..1"),
        (GOOD.replace('interpolation = "linear"', 'interpolation = "cubic"'), "interpolation"),
        ("speed = 2\n" + GOOD, "unknown key 'speed'"),
        (GOOD.replace("t_s = 0.4", "t_s = 0.1"), "must be greater than the previous"),
        (GOOD.replace("t_s = 0.2", "t_s = 0.0"), "must be greater than the previous"),
        (GOOD.replace("t_s = 0.2", "t_s = -1.0"), "must be greater than the previous"),
        (GOOD.replace("LKneePitch = 90.0", "LKneePitch = inf"), "must be a finite number"),
        (GOOD.replace("LKneePitch = 90.0", 'LKneePitch = "90"'), "must be a finite number"),
        (GOOD.replace("t_s = 0.4", 't_s = "0.4"'), "must be a finite number"),
        (GOOD.replace("t_s = 0.4\n", ""), "missing key 'keyframes[1].t_s'"),
        (GOOD.replace("all = 0.5", "all = nan"), "must be a finite number"),
        (GOOD.replace("lleg = 1.0", "LKnee = 1.0"), "unknown joint or group"),
        (GOOD.replace("t_s = 0.4\n", 't_s = 0.4\nbalance = "yes"\n'), "must be true or false"),
        (GOOD + "\n[[keyframes\n", "m.toml"),  # TOML syntax error, named
    ],
)
def test_bad_motion_files_are_refused_naming_the_file(
    tmp_path: Path, text: str, message: str
) -> None:
    _write(tmp_path, text)
    with pytest.raises(MotionDataError) as e:
        load_joint_motions(tmp_path)
    assert str(tmp_path / "m.toml") in str(e.value)
    assert message in str(e.value)


def test_mirror_past_a_limit_is_refused(tmp_path: Path) -> None:
    # LHipRoll 40 deg is fine; its mirror RHipRoll -40 too; LAnkleRoll 40 mirrors to RAnkleRoll
    # -40 (fine) but LHipRoll 45 -> RHipRoll -45 fine; RKneePitch range differs: 121.3 deg ok on
    # the right only, so the left mirror of it fails
    (tmp_path / "a.toml").write_text(
        'name = "a"\n[[keyframes]]\nt_s = 0.1\n[keyframes.deg]\nRKneePitch = 121.3\n'
    )
    (tmp_path / "b.toml").write_text('name = "b"\nmirror = "a"\n')
    with pytest.raises(MotionDataError, match=r"b\.toml.*mirrored.*past the joint's limits"):
        load_joint_motions(tmp_path)


def test_written_motion_file_reads_back():
    """`joint_motion_toml` (what the search scripts write) is the format the loader reads."""
    import tomllib

    from goalie.motion.joint_motion import joint_motion_toml, parse_joint_motion

    kfs = [
        {
            "t_s": 0.2,
            "interpolation": "linear",
            "stiffness": {"RKneePitch": 0.7},
            "deg": {"RKneePitch": 40.0},
        },
        {"t_s": 0.5, "balance": True, "deg": {"RKneePitch": 10.0}},
    ]
    text = joint_motion_toml("probe", kfs, "a test\nsecond line")
    assert text.startswith("# a test\n# second line\n")
    m = parse_joint_motion(tomllib.loads(text), "probe.toml")
    assert m.name == "probe"
    assert [k.t_s for k in m.keyframes] == [0.2, 0.5]
    assert [k.balance for k in m.keyframes] == [False, True]
    from goalie.motion.joint_motion import JointMotionPlayer

    player = JointMotionPlayer(m, np.zeros(25))
    # the phase that ends at the balancing keyframe balances, and so does holding its end
    assert [player.balancing(t) for t in (0.1, 0.3, 2.0)] == [False, True, True]
