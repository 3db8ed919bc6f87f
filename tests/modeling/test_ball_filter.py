"""The ball filter: consistency (NEES) on simulated noisy tracks, the keeper's own motion,
resting/rolling, gating, reacquisition, bad input, determinism."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import settings as hsettings
from hypothesis import strategies as st

from goalie.geometry.frames import Pose2D, RobotXY
from goalie.modeling import kalman
from goalie.modeling.ball_filter import BallFilter, BallFilterInputs, BallFilterParams
from goalie.representations.modeling import RobotPoseEstimate
from goalie.representations.perception import BallPercept, Percepts, diag_cov
from tests.modeling.tracks import DT, track, true_robot_state

POSE = RobotPoseEstimate(Pose2D(-4.25, 0.0, 0.0), ((1e-4, 0, 0), (0, 1e-4, 0), (0, 0, 1e-4)), True)


@pytest.fixture(scope="module")
def params(settings):
    return settings.load(BallFilterParams, BallFilter.NAME)


def run(filt, frames):
    out = []
    for f in frames:
        out.append(filt.step(BallFilterInputs(f.percepts, f.odometry, f.pose, f.t)))
    return out


def nees_values(params, seeds, **kw):
    vals = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        ang = rng.uniform(-0.4, 0.4)
        speed = rng.uniform(0.8, 2.2)
        frames = track(
            rng,
            origin=(rng.uniform(-2.5, -1.5), rng.uniform(-1.0, 1.0)),
            vel=(-speed * math.cos(ang), speed * math.sin(ang)),
            **kw,
        )
        models = run(BallFilter(params), frames)
        for f, m in zip(frames, models, strict=True):
            if f.t < 1.2 or math.hypot(f.ball[2], f.ball[3]) < 0.05 or f.ball[0] < -4.5:
                continue
            xe = np.array([m.position.x, m.position.y, *m.velocity])
            vals.append(kalman.nees(xe, np.array(m.covariance), true_robot_state(f)))
    return np.array(vals)


def test_nees_consistent_on_noisy_tracks(params):
    v = nees_values(params, range(12))
    assert len(v) > 400
    assert 0.5 * 4 <= v.mean() <= 2.0 * 4, v.mean()


def test_nees_consistent_while_the_keeper_walks_and_turns(params):
    v = nees_values(params, range(100, 108), keeper_vy=0.15, keeper_vtheta=0.2)
    assert 0.5 * 4 <= v.mean() <= 2.0 * 4, v.mean()


def test_converges_to_the_true_state(params):
    rng = np.random.default_rng(5)
    frames = track(rng, origin=(-2.0, 0.3), vel=(-1.6, -0.1))
    m = run(BallFilter(params), frames[: round(2.0 / DT)])[-1]
    truth = true_robot_state(frames[round(2.0 / DT) - 1])
    est = np.array([m.position.x, m.position.y, *m.velocity])
    assert np.abs(est[:2] - truth[:2]).max() < 0.05
    assert np.abs(est[2:] - truth[2:]).max() < 0.1
    assert m.valid and not m.resting


def test_resting_then_rolling(params):
    rng = np.random.default_rng(1)
    frames = track(rng, t_kick=1.0)
    models = run(BallFilter(params), frames)
    assert models[round(0.9 / DT)].resting
    assert all(not m.resting for m in models[round(1.2 / DT) : round(2.5 / DT)])


def test_survives_the_keeper_moving_while_blind(params):
    """A resting ball, unseen while the keeper steps 0.4 m sideways and turns 0.5 rad: the
    model, moved by odometry alone, still says where the ball is relative to the robot."""
    rng = np.random.default_rng(2)
    frames = track(rng, t_kick=99.0, duration_s=2.0, keeper_vy=0.4, keeper_vtheta=0.5)
    filt = BallFilter(params)
    for f in frames:
        blind = 0.5 <= f.t < 1.5
        perc = Percepts(f.t) if blind else f.percepts
        m = filt.step(BallFilterInputs(perc, f.odometry, f.pose, f.t))
        if f.t >= 1.4 and blind:
            truth = true_robot_state(f)
            assert math.hypot(m.position.x - truth[0], m.position.y - truth[1]) < 0.03


def test_outlier_is_gated_and_counted(params):
    rng = np.random.default_rng(3)
    frames = track(rng)
    filt = BallFilter(params)
    run(filt, frames[:60])
    f = frames[60]
    fp = BallPercept(RobotXY(3.0, -1.5), diag_cov(0.05, 0.05), 0.4)
    perc = Percepts(f.t, (*f.percepts.balls, fp))
    before = filt.rejected["outlier"]
    m = filt.step(BallFilterInputs(perc, f.odometry, f.pose, f.t))
    assert filt.rejected["outlier"] == before + 1
    truth = true_robot_state(f)
    assert math.hypot(m.position.x - truth[0], m.position.y - truth[1]) < 0.1


def test_consistent_outliers_restart_the_track(params):
    filt = BallFilter(params)
    odo = Pose2D(0.0, 0.0, 0.0)
    for k in range(30):
        perc = Percepts(k * DT, (BallPercept(RobotXY(2.0, 0.0), diag_cov(0.02, 0.02), 0.9),))
        filt.step(BallFilterInputs(perc, odo, POSE, k * DT))
    # The ball was moved by hand: from now on it is elsewhere.
    ms = []
    for k in range(30, 36):
        perc = Percepts(k * DT, (BallPercept(RobotXY(1.0, 1.0), diag_cov(0.02, 0.02), 0.9),))
        ms.append(filt.step(BallFilterInputs(perc, odo, POSE, k * DT)))
    assert ms[-1].position.x == pytest.approx(1.0, abs=0.05)
    assert ms[-1].position.y == pytest.approx(1.0, abs=0.05)
    assert filt.rejected["outlier"] == params.reinit_after_outliers
    assert ms[0].position.x != pytest.approx(1.0, abs=0.5)  # the first one was gated


def test_reacquires_within_three_frames_after_occlusion(params):
    for seed in range(5):
        rng = np.random.default_rng(seed)
        frames = track(rng)
        filt = BallFilter(params)
        occ0, occ1 = 1.2, 1.7
        n_after = None
        for f in frames:
            perc = Percepts(f.t) if occ0 <= f.t < occ1 else f.percepts
            m = filt.step(BallFilterInputs(perc, f.odometry, f.pose, f.t))
            if occ0 + 0.4 <= f.t < occ1:
                assert not m.valid  # stale: not to be acted on
            if f.t >= occ1 and n_after is None:
                n_after = 0
            if n_after is not None and f.t >= occ1:
                n_after += 1
                if m.valid:
                    break
        assert n_after is not None and n_after <= 3


def test_nan_percepts_dropped_and_counted(params):
    filt = BallFilter(params)
    odo = Pose2D(0.0, 0.0, 0.0)
    good = BallPercept(RobotXY(2.0, 0.0), diag_cov(0.02, 0.02), 0.9)
    bad = BallPercept(RobotXY(math.nan, 0.0), diag_cov(0.02, 0.02), 0.9)
    badcov = BallPercept(RobotXY(2.0, 0.01), ((math.nan, 0.0), (0.0, 1.0)), 0.9)
    m = filt.step(BallFilterInputs(Percepts(0.0, (bad,)), odo, POSE, 0.0))
    assert not m.valid and filt.rejected["nan_percept"] == 1
    m = filt.step(BallFilterInputs(Percepts(DT, (good, bad)), odo, POSE, DT))
    assert m.valid and filt.rejected["nan_percept"] == 2
    m = filt.step(
        BallFilterInputs(Percepts(2 * DT, (badcov,)), Pose2D(math.nan, 0, 0), POSE, 2 * DT)
    )
    assert filt.rejected["bad_covariance"] == 1 and filt.rejected["nan_odometry"] == 1
    assert m.valid and all(math.isfinite(v) for v in (m.position.x, m.position.y))


finite = st.floats(allow_nan=True, allow_infinity=True, width=64)


@hsettings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(finite, finite, st.floats(0.0, 10.0), finite, finite, finite), max_size=20)
)
def test_never_raises_on_any_input(params, rows):
    filt = BallFilter(params)
    t = 0.0
    for x, y, sg, ox, oy, ot in rows:
        t += DT
        perc = Percepts(t, (BallPercept(RobotXY(x, y), diag_cov(sg, sg), 0.5),))
        m = filt.step(BallFilterInputs(perc, Pose2D(ox, oy, ot), POSE, t))
        if m.valid:
            assert math.isfinite(m.position.x) and math.isfinite(m.position.y)


def test_deterministic(params):
    frames = track(np.random.default_rng(9))
    a = run(BallFilter(params), frames)
    b = run(BallFilter(params), frames)
    assert a == b


def test_a_single_false_ball_does_not_hand_its_position_to_the_real_one(params):
    """One false percept starts a track that nothing confirms. The real ball, seen a second
    later elsewhere (inside the gate, which has grown meanwhile), starts its own track: no
    velocity from the jump between them."""
    filt = BallFilter(params)
    odo = Pose2D(0.0, 0.0, 0.0)
    cov = diag_cov(0.05, 0.05)
    false_ball = BallPercept(RobotXY(3.0, -1.0), cov, 0.9)
    filt.step(BallFilterInputs(Percepts(0.0, (false_ball,)), odo, POSE, 0.0))
    real = BallPercept(RobotXY(0.75, -0.6), cov, 0.9)
    m = filt.step(BallFilterInputs(Percepts(1.0, (real,)), odo, POSE, 1.0))
    assert m.valid and m.position.x == pytest.approx(0.75, abs=0.01)
    assert math.hypot(*m.velocity) < 0.05  # a new track: not 2.2 m/s from the jump
    # with the confirmation off, the same percepts update the false ball's track
    old = BallFilter(dataclasses.replace(params, confirm_percepts=1))
    old.step(BallFilterInputs(Percepts(0.0, (false_ball,)), odo, POSE, 0.0))
    m = old.step(BallFilterInputs(Percepts(1.0, (real,)), odo, POSE, 1.0))
    assert math.hypot(*m.velocity) > 1.0


def test_a_confirmed_track_survives_a_short_loss(params):
    filt = BallFilter(params)
    odo = Pose2D(0.0, 0.0, 0.0)
    cov = diag_cov(0.02, 0.02)
    for k in range(3):
        m = filt.step(
            BallFilterInputs(
                Percepts(k * DT, (BallPercept(RobotXY(2.0, 0.0), cov, 0.9),)), odo, POSE, k * DT
            )
        )
    assert m.valid
    t = 2 * DT + params.restart_age_s + 0.1  # unseen longer than restart_age_s
    m = filt.step(
        BallFilterInputs(Percepts(t, (BallPercept(RobotXY(2.02, 0.0), cov, 0.9),)), odo, POSE, t)
    )
    assert m.valid and m.position.x == pytest.approx(2.02, abs=0.02)
    assert filt.percepts_in_track == 4  # the same track, updated (not restarted)
