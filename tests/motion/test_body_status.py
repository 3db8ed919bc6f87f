"""The keeper's motion status and odometry follow what the joint layer plays (the dynamic NAO,
the robot's LoLA side), not the keyframe engine's own timing."""

from __future__ import annotations

import pytest

from goalie.config import Settings
from goalie.geometry.kinematics import NaoDimensions
from goalie.geometry.nao_model import load_nao_model
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.motion.joint_engine import JointController
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest
from goalie.representations.motion import MotionStatus

DT = 1 / 150


def _pair() -> tuple[MotionEngine, JointController]:
    s = Settings()
    eng = MotionEngine(s.load(MotionParams, "motion"), s.load(NaoDimensions, "robot"))
    return eng, JointController(load_nao_model())


def _tick(eng: MotionEngine, ctl: JointController) -> MotionStatus:
    """One motion tick as the LoLA side runs it (a body held at its targets: no physics)."""
    cmd = eng.tick(DT)
    ctl.tick(cmd, DT, ctl.stand.copy(), None, None)
    eng.follow(ctl.status(), ctl.odometry_step)
    return eng.status()


def _ask(eng: MotionEngine, kind: str, vx: float = 0.0) -> None:
    eng.set_request(MotionRequest(kind, WalkRequest(vx, 0.0, 0.0)), HeadRequest(0.0, 0.3))


def test_a_kick_asked_while_walking_is_the_status_until_the_joint_kick_ends() -> None:
    eng, ctl = _pair()
    _ask(eng, "walk", 0.15)
    for _ in range(round(1.0 / DT)):
        assert _tick(eng, ctl).active in ("stand", "walk")
    assert ctl.walk.active
    _ask(eng, "kick")
    kick_ticks = 0
    odo0 = eng.odometry
    for _ in range(round(4.0 / DT)):
        st = _tick(eng, ctl)
        body_kicks = ctl.pending == "kick" or ctl.playing == "kick"
        # the same tick: the status says kick exactly while the joint layer waits or kicks
        assert (st.active == "kick" and not st.done) == body_kicks
        kick_ticks += int(st.active == "kick")
        if kick_ticks and not body_kicks:
            break
    kick_s = kick_ticks * DT
    # the walk's stop, then the whole joint kick (1.476 s), not the keyframe kick's 0.84 s
    assert kick_s > ctl.motions["kick"].duration_s + 0.1
    assert kick_s < ctl.motions["kick"].duration_s + 1.0
    assert st == MotionStatus("stand", st.phase_s, True, False)
    # odometry: the walk's last steps only, no keyframe step of 8 cm forward
    d = odo0.inverse().compose(eng.odometry)
    assert 0.0 <= d.x < 0.06 and abs(d.y) < 1e-9


def test_a_standing_kick_does_not_move_the_odometry() -> None:
    eng, ctl = _pair()
    _ask(eng, "kick")
    n = round(ctl.motions["kick"].duration_s / DT)
    for i in range(n + 3):
        st = _tick(eng, ctl)
        if i < n - 1:
            assert st.active == "kick" and not st.done, i
    assert st.active == "stand" and st.done
    assert eng.odometry.x == 0.0 and eng.odometry.y == 0.0 and eng.odometry.theta == 0.0


@pytest.mark.parametrize("kind", ["dive_left", "dive_right", "plant"])
def test_a_falling_motion_is_the_status_until_its_joint_motion_ends_then_lying(
    kind: str,
) -> None:
    eng, ctl = _pair()
    _ask(eng, kind)
    n = round(ctl.motions[kind].duration_s / DT)
    for i in range(n + 10):
        st = _tick(eng, ctl)
        assert st.active == kind
        if i < n - 1:
            assert not st.done and not st.fallen, i  # the IMU tells an earlier fall
        elif i > n:
            assert st.done and st.fallen
    assert ctl.motions[kind].duration_s > eng.motions[kind].duration_s + 0.5


def test_a_squat_ends_when_the_joint_squat_ends() -> None:
    eng, ctl = _pair()
    _ask(eng, "squat")
    n = round(ctl.motions["squat"].duration_s / DT)
    seen = [_tick(eng, ctl) for _ in range(round(eng.motions["squat"].duration_s / DT) + 2)]
    assert all(s.active == "squat" and not s.done for s in seen[: n - 1])
    # the joint squat (1.0 s) ends before the keyframe one (1.07 s): the body stands
    assert all(s.active == "stand" and s.done for s in seen[n + 1 :])


def test_a_get_up_is_the_status_while_the_joint_layer_gets_up() -> None:
    eng, ctl = _pair()
    ctl.down, ctl._down_from = True, "dive_left"
    ctl.state = "fallen_back"
    _ask(eng, "get_up")
    st = _tick(eng, ctl)
    assert ctl.getting_up
    assert st.active == "get_up" and not st.done and st.fallen


def test_a_body_that_gave_up_getting_up_is_a_failed_get_up_not_the_dive_again() -> None:
    """After its last failed try the body lies: the keeper sees the get-up done and the body
    down, not the dive that brought it down starting anew (game-defence seed 0 counted that as
    a dive without a ball in play)."""
    eng, ctl = _pair()
    ctl.down, ctl._down_from = True, "dive_left"
    ctl.state = "fallen_front"  # no IMU in these ticks: the state stays
    _ask(eng, "get_up")
    assert _tick(eng, ctl).active == "get_up"
    ctl.get_up_tries = ctl.get_up_params.max_tries  # every try failed
    for _ in range(5):
        st = _tick(eng, ctl)
        assert ctl.gave_up
        assert st.active == "get_up" and st.done and st.fallen
