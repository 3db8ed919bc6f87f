"""The motion engine: walk limits and odometry, keyframe motions, falling and getting up."""

import math

import pytest

from goalie.config import Settings
from goalie.geometry.kinematics import NaoDimensions
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest

DT = 1 / 150


@pytest.fixture
def engine(settings: Settings, nao: NaoDimensions) -> MotionEngine:
    return MotionEngine(settings.load(MotionParams, "motion"), nao)


STILL = WalkRequest()
LEVEL = HeadRequest(0.0, 0.3)


def run(engine, kind, seconds, walk=STILL, head=LEVEL):
    engine.set_request(MotionRequest(kind, walk), head)
    cmds = []
    for _ in range(round(seconds / DT)):
        cmds.append(engine.tick(DT))
    return cmds


def test_walk_limits_and_odometry_is_the_commanded_motion(engine):
    cmds = run(engine, "walk", 4.0, WalkRequest(1.0, 1.0, 5.0))
    vx = cmds[-1].base_delta.x / DT
    assert vx == pytest.approx(engine.params.max_vx_m_s, rel=1e-6)
    assert cmds[-1].base_delta.y / DT == pytest.approx(engine.params.max_vy_m_s, rel=1e-6)
    assert cmds[-1].base_delta.theta / DT == pytest.approx(engine.params.max_vtheta_rad_s)
    # odometry composes exactly the commanded deltas (noise is the world's, not the engine's)
    from goalie.geometry.frames import Pose2D

    o = Pose2D(0.0, 0.0, 0.0)
    for c in cmds:
        o = o.compose(c.base_delta)
    assert (o.x, o.y, o.theta) == pytest.approx(
        (engine.odometry.x, engine.odometry.y, engine.odometry.theta)
    )
    back = run(engine, "walk", 3.0, WalkRequest(-1.0, 0.0, 0.0))
    assert back[-1].base_delta.x / DT == pytest.approx(-engine.params.max_vx_m_s / 2)


def test_bad_walk_request_does_not_move(engine):
    cmds = run(engine, "walk", 0.5, WalkRequest(math.nan, 0.1, 0.0))
    assert all(c.base_delta.x == 0.0 for c in cmds)


def test_dive_falls_stays_down_and_gets_up_where_it_lies(engine):
    cmds = run(engine, "dive_left", 0.3)
    st = engine.status()
    assert st.active == "dive_left" and not st.done and not st.fallen
    run(engine, "dive_left", 0.2)
    assert engine.status().fallen and engine.status().done
    assert engine.pose.torso_offset_m[1] > 0.2  # lying to the left
    # while down: no walking, no second dive
    cmds = run(engine, "walk", 0.5, WalkRequest(0.2, 0.0, 0.0))
    assert all(c.base_delta.x == 0.0 for c in cmds) and engine.status().fallen
    run(engine, "dive_right", 0.3)
    assert engine.status().active == "dive_left"
    y0 = engine.odometry.y
    cmds = run(engine, "get_up", 0.05)
    assert engine.odometry.y - y0 == pytest.approx(0.27, abs=0.01)  # the feet move under the torso
    assert engine.status().active == "get_up" and engine.status().fallen
    run(engine, "get_up", 3.0)
    st = engine.status()
    assert not st.fallen and st.done and st.active == "stand"
    assert engine.pose == engine.stand_pose


def test_squat_stands_up_by_itself_and_does_not_repeat(engine):
    run(engine, "squat", 0.3)
    assert engine.status().active == "squat"
    assert engine.pose.torso_offset_m[2] < 0.25
    run(engine, "squat", 1.0)
    st = engine.status()
    assert st.active == "stand" and not st.fallen
    run(engine, "squat", 0.5)  # the same request again: not restarted until it changes
    assert engine.status().active == "stand"
    run(engine, "stand", 0.05)
    run(engine, "squat", 0.05)
    assert engine.status().active == "squat"


def test_motions_cannot_be_interrupted(engine):
    run(engine, "kick", 0.1)
    run(engine, "walk", 0.2, WalkRequest(0.2, 0.0, 0.0))
    assert engine.status().active == "kick"


def test_get_up_needs_a_fall(engine):
    run(engine, "get_up", 0.3)
    assert engine.status().active == "stand"


def test_head_follows_request_within_speed_and_limits(engine, nao):
    run(engine, "stand", 0.1, head=HeadRequest(3.0, 0.3))
    assert engine.head_yaw == pytest.approx(nao.head_yaw_speed_rad_s * 0.1, abs=0.03)
    run(engine, "stand", 2.0, head=HeadRequest(3.0, 2.0))
    assert engine.head_yaw == pytest.approx(nao.head_yaw_limit_rad)
    assert engine.head_pitch == pytest.approx(nao.head_pitch_max_rad)


def test_on_the_dynamic_body_walk_requests_are_limited_as_its_joint_walk_limits_them(nao):
    """The joint-space walk (motion/walk.py) scales a combined request into the ellipsoid of its
    top speeds; the keeper's engine commands (and reports as odometry) the same speeds there,
    not the kinematic body's limits each alone (issue 15: the dynamic keeper's odometry ran
    ahead of its feet by up to 2x)."""
    from dataclasses import replace

    from goalie.geometry.nao_model import load_nao_model
    from goalie.motion.engine import JOINT_WALK, joint_walk_goal, resolve_walk_limits
    from goalie.motion.walk import Walk

    s = Settings()
    mp = s.load(MotionParams, "motion")
    assert resolve_walk_limits(mp, s).walk_limits == "joint_walk"  # the default body
    s.add_override('sim.body="kinematic"')
    assert resolve_walk_limits(mp, s).walk_limits == "own"
    s.add_override('sim.body="dynamic"')
    assert resolve_walk_limits(mp, s).walk_limits == "joint_walk"
    assert resolve_walk_limits(replace(mp, walk_limits="own"), s).walk_limits == "own"

    eng = MotionEngine(replace(mp, walk_limits="joint_walk"), nao)
    cmds = run(eng, "walk", 3.0, WalkRequest(1.0, 1.0, 5.0))
    v = [getattr(cmds[-1].base_delta, k) / DT for k in ("x", "y", "theta")]
    walk = Walk(load_nao_model(), JOINT_WALK)
    walk.request(1.0, 1.0, 5.0)
    assert v == pytest.approx(list(walk.target), rel=1e-6)
    w = JOINT_WALK
    r = (v[0] / w.max_forward_mps) ** 2 + (v[1] / w.max_sideways_mps) ** 2
    assert r + (v[2] / w.max_turn_radps) ** 2 == pytest.approx(1.0)
    assert v[0] < 0.6 * mp.max_vx_m_s  # well under what the kinematic limits would command
    # one component alone reaches its own top speed; backwards 0.6 of forward
    assert joint_walk_goal(0.0, -1.0, 0.0) == pytest.approx((0.0, -w.max_sideways_mps, 0.0))
    assert joint_walk_goal(-1.0, 0.0, 0.0)[0] == pytest.approx(-0.6 * w.max_forward_mps)
    # the kinematic body's engine is unchanged: each limit alone
    own = MotionEngine(replace(mp, walk_limits="own"), nao)
    cmds = run(own, "walk", 3.0, WalkRequest(1.0, 1.0, 5.0))
    assert cmds[-1].base_delta.x / DT == pytest.approx(mp.max_vx_m_s)
