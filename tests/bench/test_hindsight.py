"""`hindsight`: the upper bound by re-simulation from saved states."""

from __future__ import annotations

from goalie.bench.hindsight import HindsightStats, _restore, _save, run_hindsight
from goalie.bench.metrics import KEPT_OUT
from goalie.bench.runner import EpisodeTask, SettingsSpec, _session
from goalie.bench.suites import make_suite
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
