"""scripts/ball_filter_replay.py: its scoring maths on synthetic tracks (the recording itself
runs the simulator and is exercised by hand, docs/keeper-analysis.md §10)."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from tests.scripts import load_script


@pytest.fixture(scope="module")
def bfr():
    return load_script("ball_filter_replay")


def test_goal_line_crossing_of_a_rolling_ball(bfr):
    # 2 m from the line at 2 m/s straight on, no friction: 1 s, at its y
    assert bfr.goal_line_crossing(-2.5, 0.3, -2.0, 0.0, -4.5, 0.0) == pytest.approx((0.3, 1.0))
    # with friction a = 0.3: 2 = 2 t - 0.15 t^2
    y, t = bfr.goal_line_crossing(-2.5, 0.0, -2.0, -1.0, -4.5, 0.3)
    speed, dist = math.hypot(2.0, 1.0), 2.0 * math.hypot(2.0, 1.0) / 2.0
    assert y == pytest.approx(-1.0)
    assert speed * t - 0.15 * t * t == pytest.approx(dist)
    # away from the line, stopping short, not finite: no crossing
    assert math.isnan(bfr.goal_line_crossing(-2.5, 0.0, 1.0, 0.0, -4.5, 0.3)[0])
    assert math.isnan(bfr.goal_line_crossing(-2.5, 0.0, -0.5, 0.0, -4.5, 0.3)[0])
    assert math.isnan(bfr.goal_line_crossing(math.nan, 0.0, -2.0, 0.0, -4.5, 0.3)[0])


def test_to_field_turns_and_moves(bfr):
    x, y, vx, vy = bfr.to_field((-4.0, 1.0, math.pi / 2), (1.0, 0.0), (2.0, 0.0))
    assert (x, y, vx, vy) == pytest.approx((-4.0, 2.0, 0.0, 2.0))


def test_score_cycle(bfr):
    truth = (-2.5, 0.0, -2.0, 0.0)
    assert bfr.score_cycle(truth, truth, -4.5, 0.3) == pytest.approx((0.0, 0.0, 0.0))
    v, c, t = bfr.score_cycle((-2.5, 0.0, -2.0, -0.4), truth, -4.5, 0.0)
    assert v == pytest.approx(0.4) and c == pytest.approx(0.4) and t == pytest.approx(0.0)
    # no model: the whole true speed is the error and there is no prediction
    v, c, t = bfr.score_cycle(None, truth, -4.5, 0.3)
    assert v == pytest.approx(2.0) and math.isnan(c) and math.isnan(t)


def _rows(bfr):
    r = bfr.Row
    return [
        r(0, 0.05, math.nan, 2.0, math.nan, math.nan),
        r(0, 0.15, 0.0, 1.0, 0.3, 0.2),
        r(0, 0.25, 0.1, 0.2, 0.05, 0.01),
        r(1, 0.15, 0.05, 0.5, 0.5, 0.1),
        r(1, 0.3, 0.2, 0.4, 0.2, 0.05),
    ]


def test_bin_table(bfr):
    tab = bfr.bin_table(_rows(bfr), "t_kick_s")
    assert [b["cycles"] for b in tab] == [1, 2, 2, 0]
    assert tab[0]["predicted"] == 0.0 and math.isnan(tab[0]["cross_med"])
    assert tab[1]["vel_med"] == pytest.approx(0.75) and tab[1]["cross_med"] == pytest.approx(0.4)
    assert tab[2]["time_med"] == pytest.approx(0.03)
    assert math.isnan(tab[3]["vel_med"])
    # since detection: the row before it (nan) is in no bin
    assert sum(b["cycles"] for b in bfr.bin_table(_rows(bfr), "t_detect_s")) == 4


def test_first_within(bfr):
    assert bfr.first_within(_rows(bfr), "t_kick_s") == {0: 0.25, 1: math.inf}
    assert bfr.first_within(_rows(bfr), "t_kick_s", tol_m=0.25) == {0: 0.25, 1: 0.3}


def _episode(bfr, seen=True):
    """A ball kicked at t = 1 s from (-2, 0) at 2 m/s towards the goal line (x = -4.5), the
    keeper at (-4.3, 0) facing +x; the model copies the truth from 0.1 s after the kick."""
    dt = 1.0 / 30.0
    inputs, truth, models = [], [], []
    for k in range(60):
        t = k * dt
        tk = t - 1.0
        x = -2.0 - 2.0 * max(tk, 0.0)
        v = -2.0 if tk > 0 else 0.0
        truth.append((t, -4.3, 0.0, 0.0, x, 0.0, v, 0.0))
        balls = (object(),) if seen else ()
        inputs.append(SimpleNamespace(percepts=SimpleNamespace(balls=balls, time_s=t)))
        ok = k >= 33  # 0.1 s after the kick
        models.append(
            SimpleNamespace(
                position=SimpleNamespace(x=x + 4.3, y=0.0),
                velocity=(v if ok else 0.0, 0.0),
                valid=True,
                resting=not ok,
            )
        )
    ep = bfr.EpisodeLog(0, 1.0, "goal", inputs, models, truth)
    return ep, models


def test_scored_episode(bfr):
    ep, models = _episode(bfr)
    rows = bfr._scored(ep, models, -4.5, 0.0)
    assert rows and rows[0].t_kick_s == pytest.approx(0.0)
    first = next(r for r in rows if r.t_kick_s > 0.01 and r.vel_err_m_s < 1e-9)
    assert first.t_kick_s == pytest.approx(0.1) and first.t_detect_s == pytest.approx(0.0)
    assert first.cross_err_m == pytest.approx(0.0, abs=1e-9)
    assert rows[-1].t_kick_s < 1.25  # scoring stops where the true ball crosses the line
    # a shot the keeper did not see is not scored
    ep2, models2 = _episode(bfr, seen=False)
    assert bfr._scored(ep2, models2, -4.5, 0.0) == []


def test_bad_recording_is_one_error_line(bfr, tmp_path, capsys):
    bad = tmp_path / "bad.pkl"
    bad.write_bytes(b"not a pickle")
    assert bfr.main(["replay", str(bad)]) == 2
    assert "cannot read" in capsys.readouterr().err
