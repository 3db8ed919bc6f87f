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


# --- the kick re-fit (docs/keeper-analysis.md §10) --------------------------------------------
def _kick_errors(params, seeds, speed=1.7, dist=1.6, after=(0.1, 0.25)):
    """Mean |velocity error| (m/s) over the cycles `after` the kick, over kicked balls at
    `speed` from `dist` metres in front of a standing keeper (the oracle's noise), and every
    model's finiteness."""
    errs = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        ang = rng.uniform(-0.3, 0.3)
        frames = track(
            rng,
            origin=(-4.25 + dist, rng.uniform(-0.3, 0.3)),
            vel=(-speed * math.cos(ang), speed * math.sin(ang)),
            t_kick=1.0 + rng.uniform(0.0, DT),
            duration_s=1.6,
        )
        for f, m in zip(frames, run(BallFilter(params), frames), strict=True):
            assert all(math.isfinite(v) for v in (m.position.x, m.position.y, *m.velocity))
            if after[0] <= f.t - 1.0 < after[1]:
                truth = true_robot_state(f)
                errs.append(math.hypot(m.velocity[0] - truth[2], m.velocity[1] - truth[3]))
    return float(np.mean(errs))


def test_a_kicked_ball_is_captured_within_a_few_percepts(params):
    """A ball kicked at 1.7 m/s 1.6 m from a standing keeper (40 tracks): 0.2-0.4 s after the
    kick (from the sixth percept that shows it moving) the velocity is within 0.25 m/s on
    average, 0.1-0.25 s within 0.5 m/s; the re-fit, which this clean hand-over from resting to
    rolling does not need, leaves it as the plain IMM has it."""
    seeds = range(40)
    plain = dataclasses.replace(params, kick_refit_percepts=0)
    assert _kick_errors(params, seeds, after=(0.2, 0.4)) < 0.25
    early = _kick_errors(params, seeds, after=(0.1, 0.25))
    assert early < 0.5
    assert early == pytest.approx(_kick_errors(plain, seeds, after=(0.1, 0.25)), abs=0.02)


def _kick_outside_gate(filt, speed=2.8, x0=1.4, k_kick=30):
    """A resting ball whose rolling hypothesis is held the likelier one (model probabilities
    set each cycle), kicked straight at the keeper at cycle `k_kick`: (the filter, its models)."""
    odo = Pose2D(0.0, 0.0, 0.0)
    cov = diag_cov(0.03, 0.03)
    out = []
    for k in range(45):
        t = k * DT
        if k < k_kick:
            filt.mu = np.array([0.99, 0.01])  # rolling the likelier, as the walk made it
        x = x0 - speed * max(0.0, t - k_kick * DT)
        perc = Percepts(t, (BallPercept(RobotXY(x, 0.0), cov, 0.9),))
        out.append(filt.step(BallFilterInputs(perc, odo, POSE, t)))
    return filt, out


def test_a_kick_outside_the_rolling_gate_is_refitted_not_restarted(params):
    """The keeper's own motion can make the rolling hypothesis the likelier one of a resting
    ball (seen in the replays; here forced by setting the model probabilities each cycle). The
    rolling hypothesis then gets no kick spread, its velocity spread shrinks, and the kick's
    percepts fall outside its gate: the plain IMM counts them as outliers and restarts the
    track after `reinit_after_outliers` of them; the re-fit takes the first one as the kick."""
    speed, k_kick = 2.8, 30
    filt, ms = _kick_outside_gate(BallFilter(params))
    plain, ps = _kick_outside_gate(BallFilter(dataclasses.replace(params, kick_refit_percepts=0)))
    assert plain.rejected["outlier"] >= 2  # the plain IMM's capture waits for a restart
    assert filt.kick_refits >= 1 and filt.rejected["outlier"] < plain.rejected["outlier"]
    # the second percept after the kick: the re-fit has the shot, the plain filter not yet
    k = k_kick + 2
    assert ms[k].velocity[0] == pytest.approx(-speed, abs=0.6)
    assert abs(ps[k].velocity[0]) < 1.0
    assert ms[-1].velocity[0] == pytest.approx(-speed, abs=0.15)


def test_a_far_false_ball_is_still_an_outlier_with_the_refit(params):
    """The re-fit takes a percept outside the gate only when a kick from the rest position
    explains it: a false ball 2 m away does not move the resting ball."""
    filt = BallFilter(params)
    odo = Pose2D(0.0, 0.0, 0.0)
    cov = diag_cov(0.03, 0.03)
    for k in range(30):
        perc = Percepts(k * DT, (BallPercept(RobotXY(2.0, 0.0), cov, 0.9),))
        filt.step(BallFilterInputs(perc, odo, POSE, k * DT))
    far = Percepts(30 * DT, (BallPercept(RobotXY(1.0, 1.8), cov, 0.9),))
    m = filt.step(BallFilterInputs(far, odo, POSE, 30 * DT))
    assert filt.rejected["outlier"] == 1 and filt.kick_refits == 0
    assert m.position.x == pytest.approx(2.0, abs=0.02) and math.hypot(*m.velocity) < 0.05


def test_the_refit_is_deterministic_and_reset(params):
    a, first = _kick_outside_gate(BallFilter(params))
    assert a.kick_refits >= 1
    a.reset()
    assert a.kick_refits == 0 and not a._recent
    assert _kick_outside_gate(a)[1] == first
    assert all(math.isfinite(v) for m in first for v in (*m.velocity, *sum(m.covariance, ())))


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("kick_refit_percepts", "-1"),
        ("kick_refit_percepts", "31"),
        ("kick_time_spread_speed_m_s", "-0.5"),
        ("kick_time_spread_speed_m_s", "nan"),
    ],
)
def test_bad_refit_settings_are_rejected(key, value):
    from goalie.config import ConfigError, Settings

    s = Settings()
    s.add_override(f"ball_filter.{key}={value}")
    with pytest.raises(ConfigError, match=key):
        s.load(BallFilterParams, BallFilter.NAME)


def test_an_unknown_ball_filter_key_is_rejected():
    from goalie.config import ConfigError, Settings

    s = Settings()
    with pytest.raises(ConfigError, match="kick_prior_mean"):
        s.add_override("ball_filter.kick_prior_mean=1.0")
        s.load(BallFilterParams, BallFilter.NAME)
