"""`hindsight`: the upper bound by re-simulation from saved states."""

from __future__ import annotations

import dataclasses
import math

import pytest

from goalie.bench.hindsight import (
    MEASURABLE_SIGMAS,
    HindsightStats,
    ReactionLimits,
    _restore,
    _save,
    run_hindsight,
    shot_seen_time,
)
from goalie.bench.metrics import DEFENCE_MOTIONS, KEPT_OUT
from goalie.bench.runner import EpisodeTask, SettingsSpec, _session
from goalie.bench.suites import make_suite
from goalie.sim.oracle import OracleParams
from goalie.sim.session import load_world


def _shots(n):
    w = load_world(SettingsSpec().build())
    return make_suite("hard", w.field, n, 0, w.sim_params.ball_deceleration_m_s2)


def test_restored_state_replays_the_same_physics():
    shot = _shots(1)[0]
    s = _session(EpisodeTask(SettingsSpec(), "hindsight", "features", shot, 0))
    snaps = []
    s.run(shot, render=False, on_cycle=lambda f, r: snaps.append(_save(s.sim, s.agent.motion)))
    mid = snaps[len(snaps) // 2]
    a, b = [], []
    for out in (a, b):
        eng = _restore(s.sim, mid)
        for _ in range(20):
            s.sim.apply(eng.tick(s.sim.params.motion_steps * s.sim.params.physics_dt_s))
            s.sim.step(s.sim.params.motion_steps)
            out.append((s.sim.ball_state(), s.sim.base_pose, s.sim.torso_up_and_height()))
    assert a == b
    assert s.sim.time > mid.time_s


def test_hindsight_keeps_out_what_standing_keeps_out_and_more():
    shots = _shots(4)
    s = _session(EpisodeTask(SettingsSpec(), "hindsight", "features", shots[0], 0))
    stats = HindsightStats()
    found = 0
    for shot in shots:
        stand = s.run(shot, render=False)
        r, motion = run_hindsight(s, shot, stats)
        if stand.outcome in KEPT_OUT:
            assert r.outcome in KEPT_OUT and motion == ""
        if motion:
            found += 1
            assert r.outcome in KEPT_OUT and r.motions[-1][1] == motion
        again, m2 = run_hindsight(s, shot)
        assert (again.outcome, m2) == (r.outcome, motion)  # deterministic
    assert stats.searched_shots >= 1 and stats.branches >= 1
    assert found >= 1  # fast corner shots that standing concedes, a motion saves


def test_oracle_ratio_is_against_hindsight_when_it_ran():
    from goalie.bench.shots import run_benchmark

    run = run_benchmark(SettingsSpec(), "hard", 3, 0, "features", ["stand", "hindsight"])
    r = run.result
    assert r["bound"] == "hindsight"
    hs, st = r["policies"]["hindsight"], r["policies"]["stand"]
    assert hs["saves"] >= st["saves"]
    if hs["saves"]:
        assert st["oracle_ratio"] == st["saves"] / hs["saves"] and hs["oracle_ratio"] == 1.0
    assert hs["false_dives"] == 0


def test_on_a_penalty_kick_no_motion_starts_before_the_kick():
    """The rules hold a penalty keeper's feet still until the ball is touched: the bound too."""
    w = load_world(SettingsSpec().build())
    shots = make_suite("penalty", w.field, 4, 0, w.sim_params.ball_deceleration_m_s2)
    s = _session(EpisodeTask(SettingsSpec(), "hindsight", "features", shots[0], 0))
    starts = []
    for shot in shots:
        res, motion = run_hindsight(s, shot)
        starts += [t - shot.rest_s for t, m in res.motions if m == motion and motion]
    assert starts, "some penalty needed a motion"
    assert min(starts) >= -1e-9


def _limits() -> ReactionLimits:
    w = load_world(SettingsSpec().build())
    return ReactionLimits.from_params(w.sim_params, w.settings.load(OracleParams, "oracle"))


def test_reaction_limits_come_from_the_config():
    w = load_world(SettingsSpec().build())
    sp, op = w.sim_params, w.settings.load(OracleParams, "oracle")
    lim = ReactionLimits.from_params(sp, op)
    period = sp.cycle_steps * sp.physics_dt_s
    assert lim.frame_period_s == pytest.approx(1 / 30)
    assert lim.percept_age_s == pytest.approx(op.latency_frames * period)
    assert lim.earliest(1.1) == pytest.approx(1.1 + op.latency_frames * period + 0.04)
    slow = ReactionLimits.from_params(dataclasses.replace(sp, decision_latency_s=0.1), op)
    assert slow.earliest(1.1) - lim.earliest(1.1) == pytest.approx(0.06)


def _track(speed_before: float, speed_after: float, kick_s: float = 1.0, dist_m: float = 1.0):
    """A ball rolling towards a keeper at the origin along -x, frames every 1/30 s; returns
    (ball track, keeper track)."""
    ball, keeper, x = [], [], dist_m
    for k in range(60):
        t = k / 30
        ball.append((t, x, 0.0))
        keeper.append((t, 0.0, 0.0))
        x -= (speed_after if t >= kick_s - 1e-5 else speed_before) / 30
    return ball, keeper


def test_the_shot_is_seen_in_the_first_frame_where_the_ball_moved_measurably():
    lim = _limits()
    sigma_1m = lim.ball_sigma_m + lim.ball_sigma_per_m * 1.0
    # 2 m/s: 6.7 cm in the first frame after the kick, beyond 2 sigma at 1 m (6 cm)
    assert MEASURABLE_SIGMAS * sigma_1m < 2.0 / 30
    ball, keeper = _track(0.0, 2.0)
    assert shot_seen_time(ball, keeper, 1.0, lim) == pytest.approx(1.0 + 1 / 30)
    # 1 m/s: 3.3 cm after one frame is within the noise, 6.5 cm after two is not
    ball, keeper = _track(0.0, 1.0)
    assert shot_seen_time(ball, keeper, 1.0, lim) == pytest.approx(1.0 + 2 / 30)
    # a ball already rolling (a dribble) is seen by its change of motion, not by its rolling
    ball, keeper = _track(0.5, 0.5 + 2.0)
    assert shot_seen_time(ball, keeper, 1.0, lim) == pytest.approx(1.0 + 1 / 30)
    ball, keeper = _track(0.5, 0.5)
    assert shot_seen_time(ball, keeper, 1.0, lim) == math.inf


@pytest.fixture(scope="module")
def bounds_run():
    from goalie.bench.shots import run_benchmark

    return run_benchmark(
        SettingsSpec(), "hard", 8, 0, "features", ["ours", "hindsight", "hindsight_causal"]
    )


def test_the_causal_bound_starts_no_motion_before_its_earliest_time(bounds_run):
    lim = _limits()
    started = 0
    for r in bounds_run.by_policy["hindsight_causal"]:
        s = r.summary
        # the record's tracks are those of the standing keeper's episode that was searched
        earliest = lim.earliest(shot_seen_time(r.ball_track, r.keeper_track, s.kick_time_s, lim))
        assert (
            earliest
            >= s.kick_time_s
            + lim.frame_period_s
            + lim.percept_age_s
            + lim.decision_latency_s
            - 1e-5
        )
        defence = [t for t, m in s.motions if m in DEFENCE_MOTIONS]
        started += bool(defence)
        assert all(t >= earliest - 1e-5 for t in defence)
    assert started >= 2  # it did search and move on some shots


def test_the_causal_bound_lies_between_ours_and_hindsight(bounds_run):
    r = bounds_run.result
    pol = r["policies"]
    causal, plain, ours = (pol[p]["saves"] for p in ("hindsight_causal", "hindsight", "ours"))
    assert ours <= causal <= plain
    assert causal < plain  # the first 8 hard shots hold ones saved only by starting early
    # oracle_ratio stays against the plain bound; bound_ratios gives both
    assert r["bound"] == "hindsight"
    assert pol["ours"]["oracle_ratio"] == ours / plain
    assert pol["ours"]["bound_ratios"] == {
        "hindsight": ours / plain,
        "hindsight_causal": ours / causal,
    }
    assert pol["hindsight_causal"]["false_dives"] == 0


def test_on_a_penalty_kick_the_causal_bound_waits_for_the_seen_ball():
    w = load_world(SettingsSpec().build())
    shots = make_suite("penalty", w.field, 4, 0, w.sim_params.ball_deceleration_m_s2)
    s = _session(EpisodeTask(SettingsSpec(), "hindsight_causal", "features", shots[0], 0))
    lim = _limits()
    starts = []
    for shot in shots:
        res, motion = run_hindsight(s, shot, causal=True)
        if motion:
            t = res.motions[-1][0]
            earliest = lim.earliest(
                shot_seen_time(res.ball_track, res.keeper_track, res.kick_time_s, lim)
            )
            assert t >= earliest - 1e-5
            starts.append(t - shot.rest_s)
    assert starts, "some penalty needed a motion"
    assert min(starts) >= 1 / 30 + lim.percept_age_s + lim.decision_latency_s - 1e-5
