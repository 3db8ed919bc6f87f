"""Keyframe motions as data: parsing, mirroring, interpolation, published reach and timing."""

import contextlib
import itertools
import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from goalie.motion.keyframes import (
    MotionDataError,
    ease,
    load_motions,
    parse_motion,
    pose_at,
    resolve,
    standing_pose,
)
from goalie.motion.reach import load_motion_reaches


@pytest.fixture(scope="module")
def reaches(kinematic_settings):
    """The keyframes' own reach (forward kinematics: the kinematic body's table)."""
    return {r.name: r for r in load_motion_reaches(kinematic_settings)}


@pytest.fixture(scope="module")
def motions():
    return load_motions()


def time_to_reach(r, need):
    return next(
        (t for t, x in zip(r.times_s, r.lateral_reach_m, strict=False) if x >= need), math.inf
    )


def test_every_defence_motion_publishes_its_reach(reaches):
    assert set(reaches) == {
        "dive_left",
        "dive_right",
        "plant",
        "squat",
        "stand",
        "sidestep",
        "walk",
    }
    for r in reaches.values():
        assert len(r.times_s) == len(r.lateral_reach_m) and r.times_s[0] == 0.0
        assert all(b >= a for a, b in zip(r.times_s, r.times_s[1:], strict=False))


def test_dive_reach_and_timing(reaches, motions):
    """FACTS §4: B-Human keeperJump 500 ms, jumpRadius 600 mm; HULKs 0.4 s."""
    d = reaches["dive_left"]
    assert d.side == "left" and d.falls
    assert 0.58 <= d.lateral_reach_m[-1] <= 0.65
    assert 0.35 <= time_to_reach(d, 0.55) <= 0.5
    ground = sum(k.duration_s for k in motions["dive_left"].keyframes[:3])
    assert 0.4 <= ground <= 0.5
    assert d.min_lateral_m == 0.0  # the legs cover the inner part
    assert d.reach_at(0.0) < 0.12  # standing at the start
    r = reaches["dive_right"]
    assert r.side == "right" and r.lateral_reach_m == pytest.approx(d.lateral_reach_m)
    assert d.ground_time_s > 0.5 and d.duration_s > 1.5  # lying + getting up


def test_squat_and_plant(reaches):
    s, p, stand = reaches["squat"], reaches["plant"], reaches["stand"]
    assert s.side == "both" and not s.falls and s.ground_time_s == 0.0
    assert 0.2 <= max(s.lateral_reach_m) <= 0.3
    assert time_to_reach(s, 0.2) <= 0.36
    assert p.falls and max(s.lateral_reach_m) < max(p.lateral_reach_m) < 0.5  # medium range
    assert 0.05 <= stand.lateral_reach_m[0] <= 0.12  # B-Human: a standing keeper covers 60 mm


def test_sidestep_reach_follows_the_walk_limits(reaches):
    s = reaches["sidestep"]
    stand = reaches["stand"].lateral_reach_m[0]
    assert s.reach_at(0.0) == pytest.approx(stand)
    # 0.6 m/s^2 up to 0.15 m/s (motion.toml): 0.25 s accelerating, then 0.15 m/s
    assert s.reach_at(0.2) == pytest.approx(stand + 0.5 * 0.6 * 0.04)
    assert s.reach_at(2.0) == pytest.approx(stand + 0.5 * 0.6 * 0.25**2 + 0.15 * 1.75)
    assert not s.falls and s.ground_time_s == 0.0


def test_mirror_is_exact(motions):
    left, right = motions["dive_left"], motions["dive_right"]
    for a, b in zip(left.keyframes, right.keyframes, strict=False):
        assert a.duration_s == b.duration_s
        if a.torso_roll_rad is None:
            assert b.torso_roll_rad is None
        else:
            assert a.torso_roll_rad == pytest.approx(-b.torso_roll_rad)
        ja, jb = dict(a.joints), dict(b.joints)
        if "l_shoulder_roll" in ja:
            assert jb["r_shoulder_roll"] == pytest.approx(-ja["l_shoulder_roll"])


def test_non_falling_motions_end_standing(motions, nao):
    stand = standing_pose(nao, 0.8, -0.15)
    for m in motions.values():
        if m.falls:
            continue
        end = resolve(m, stand, stand)[-1]
        assert end.torso_offset_m == pytest.approx(stand.torso_offset_m), m.name
        assert dict(end.joints) == pytest.approx(dict(stand.joints)), m.name


def test_interpolation_hits_the_keyframes(motions, nao):
    stand = standing_pose(nao, 0.8, -0.15)
    m = motions["dive_left"]
    poses = resolve(m, stand, stand)
    t = 0.0
    for k, p in zip(m.keyframes, poses, strict=False):
        t += k.duration_s
        got = pose_at(m, poses, stand, t - 1e-9 if k.duration_s else t)
        assert got.torso_roll_rad == pytest.approx(p.torso_roll_rad, abs=1e-3)
    assert pose_at(m, poses, stand, 0.0).torso_offset_m == pytest.approx(stand.torso_offset_m)


@pytest.mark.parametrize("kind", ["linear", "smooth", "ease_in", "ease_out"])
def test_ease_endpoints_and_monotone(kind):
    xs = [ease(kind, i / 20) for i in range(21)]
    assert xs[0] == 0.0 and xs[-1] == pytest.approx(1.0)
    assert all(b >= a for a, b in itertools.pairwise(xs))


@pytest.mark.parametrize(
    ("data", "msg"),
    [
        ({"name": "x", "keyframes": [{"duration_s": 0.1}], "bogus": 1}, "unknown key 'bogus'"),
        ({"name": "x", "keyframes": []}, "keyframes"),
        ({"name": "x", "keyframes": [{"duration_s": -1}]}, ">= 0"),
        ({"name": "x", "keyframes": [{"duration_s": 0.1, "joints": {"tail": 1}}]}, "unknown joint"),
        (
            {"name": "x", "keyframes": [{"duration_s": 0.1, "interpolation": "cubic"}]},
            "interpolation",
        ),
        ({"name": "x", "keyframes": [{"duration_s": 0.1, "torso_offset_m": [1, 2]}]}, "3 numbers"),
        ({"name": "x", "mirror": "nope"}, "unknown motion"),
        ({"name": "x", "side": "up", "keyframes": [{"duration_s": 0.1}]}, "side"),
    ],
)
def test_malformed_files_are_errors_naming_the_key(data, msg):
    with pytest.raises(MotionDataError, match=msg):
        parse_motion(data, "test.toml", {})


@given(
    st.dictionaries(st.text(max_size=8), st.one_of(st.integers(), st.text(max_size=4), st.none()))
)
def test_arbitrary_input_never_crashes_differently(data):
    with contextlib.suppress(MotionDataError):
        parse_motion(data, "fuzz.toml", {})


def test_reach_at_interpolates_like_a_linear_scan() -> None:
    """The bisection lookup against the plain scan over the samples, at, between, before and
    after them and for NaN."""
    import math

    import numpy as np

    from goalie.representations.motion import MotionReach

    def scan(m: MotionReach, t: float) -> float:
        ts, rs = m.times_s, m.lateral_reach_m
        if t <= ts[0]:
            return rs[0]
        for i in range(1, len(ts)):
            if t <= ts[i]:
                return rs[i - 1] + (t - ts[i - 1]) / (ts[i] - ts[i - 1]) * (rs[i] - rs[i - 1])
        return rs[-1]

    rng = np.random.default_rng(2)
    times = tuple(np.cumsum(rng.uniform(0.01, 0.1, 12)).tolist())
    m = MotionReach("x", "both", times, tuple(rng.uniform(0, 1, 12).tolist()), 0.0, 1.0, 0.0, False)
    probes = [*times, *rng.uniform(-0.2, times[-1] + 0.2, 200).tolist(), -1.0, 99.0]
    for t in probes:
        assert m.reach_at(t) == scan(m, t)
    assert m.reach_at(math.nan) == m.lateral_reach_m[-1]
