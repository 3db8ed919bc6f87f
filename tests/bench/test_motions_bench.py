"""`goalie bench motions` on the dynamic body: a few runs, figures that mean something."""

from __future__ import annotations

import math

import numpy as np

from goalie.bench.motions import (
    GET_UP_STARTS,
    MotionWorld,
    draw_disturbance,
    get_up_once,
    get_up_starts,
    run_motion_bench,
)
from goalie.config import Settings


def test_stand_holds_and_dive_reaches_out(settings: Settings) -> None:
    out = run_motion_bench(settings, 1, 0, ("stand", "dive_left"))
    m = out["motions"]
    assert isinstance(m, dict)
    assert m["stand"]["success_rate"] == 1.0
    assert m["stand"]["reach_m_at_0_5s"] < 0.15  # standing: the feet only
    dive = m["dive_left"]
    assert dive["time_to_ground_s"] < 0.8
    assert dive["reach_m"][-1][1] > 0.5  # lying, arms over the head
    times = [t for t, _ in dive["reach_m"]]
    assert times == sorted(times) and times[0] == 0.0


def test_runs_are_seeded(settings: Settings) -> None:
    w = MotionWorld(settings)
    a = w.run("squat", np.random.default_rng(4))
    b = w.run("squat", np.random.default_rng(4))
    assert a.reach == b.reach


def test_kick_is_benched_from_the_approach(settings: Settings) -> None:
    out = run_motion_bench(settings, 3, 0, ("kick",))
    k = out["motions"]["kick"]  # type: ignore[index]
    assert k["start"] == "approach" and k["runs"] == 3
    # within B-Human's kick speeds (0.49-1.8 m/s, FACTS §3) and fast enough to roll from the
    # penalty mark past the goal line (1.3-1.4 m at 0.3 m/s^2 needs 0.9 m/s)
    assert 1.0 <= k["ball_speed_mps"] <= 1.8
    assert 0.0 < k["ball_speed_sd_mps"] < 0.3 and k["ball_speed_p10_mps"] <= k["ball_speed_mps"]
    assert abs(k["direction_error_deg"]) < 10.0 and k["direction_error_sd_deg"] < 8.0
    assert k["success_rate"] == 1.0 and k["aligned_rate"] == 1.0
    x, y = k["ball_at_kick_m"]
    assert abs(x - 0.17) < 0.04 and abs(y + 0.05) < 0.03  # where the approach put the ball
    w = MotionWorld(settings)
    r = w.run("stand", np.random.default_rng(0))
    assert r.ball_speed_mps != r.ball_speed_mps  # no ball figure for other motions (nan)


def test_get_up_runs_after_a_plant_and_a_dive(settings: Settings) -> None:
    w = MotionWorld(settings)
    rng = np.random.default_rng(3)
    r = get_up_once(w, "plant", rng)
    assert r.lay_on in ("upright", "tilted")  # the genuflect: torso up, body low
    assert r.tries >= 1  # get_up_plant played (then, where it falls, the front or back one)
    assert math.isfinite(r.time_up_s) == w.upright()  # a time up only when it stood up
    d = get_up_once(w, "dive_left", rng)
    # a dive ends on the side, leaning back (the stance hip extends as it tips; the IMU says
    # so), and the get-up from the back rolls it over
    assert d.lay_on in ("fallen_back", "fallen_side")
    # get_up_back (the roll onto the front, then the front get-up) at the first try
    assert d.tries == 1 and d.time_up_s < 5.0 and w.upright()


def test_gets_up_from_the_front_after_a_push(settings: Settings) -> None:
    w = MotionWorld(settings)
    r = get_up_once(w, "push_front", np.random.default_rng(5))
    assert r.lay_on == "fallen_front"
    assert r.tries == 1 and r.time_up_s < 5.0 and w.upright()


def test_a_motions_runs_do_not_depend_on_the_others_run(settings: Settings) -> None:
    # seeded by the motion's name: --only squat gives squat the same runs as beside stand
    alone = run_motion_bench(settings, 1, 7, ("squat",))["motions"]
    both = run_motion_bench(settings, 1, 7, ("squat", "stand"))["motions"]
    assert alone["squat"] == both["squat"]  # type: ignore[index]
    other = run_motion_bench(settings, 1, 8, ("squat",))["motions"]
    assert other["squat"]["reach_m"] != alone["squat"]["reach_m"]  # type: ignore[index]


def test_gets_up_from_real_plants_at_the_first_try(settings: Settings) -> None:
    # the bench's stream for the plant start: its fourth run fell backwards on the way to the
    # split on both feet with B-Human's first keyframe (the hips 10-15 deg less bent)
    w = MotionWorld(settings)
    rng = np.random.default_rng([0, 502])
    for _ in range(4):
        r = get_up_once(w, "plant", rng)
        assert r.tries == 1 and r.time_up_s < 3.0 and w.upright()


def test_a_dive_from_a_walk_starts_where_the_walk_took_the_body(settings: Settings) -> None:
    """`--from-walk`: the body walks first (a seeded request and duration), then dives from
    wherever and however its legs are; the run is seeded like any other."""
    w = MotionWorld(settings)
    w.reset(draw_disturbance(np.random.default_rng(0)))
    x0 = w.robot_frame()
    w.walk_for((0.0, 0.12, 0.0), 1.0)
    x1 = w.robot_frame()
    assert x1[1] - x0[1] > 0.03  # it stepped to its left
    assert not w.fallen()
    a = w.run("dive_left", np.random.default_rng(3), from_walk=True)
    b = w.run("dive_left", np.random.default_rng(3), from_walk=True)
    assert a.reach == b.reach
    assert a.reach[-1][1] > 0.5  # lying, arms over the head
    out = run_motion_bench(settings, 1, 0, ("dive_left",), from_walk=True)
    assert out["start"] == "walk"


def test_only_picks_get_up_starts() -> None:
    assert get_up_starts(()) == GET_UP_STARTS
    assert get_up_starts(("get_up", "plant")) == GET_UP_STARTS
    assert get_up_starts(("get_up.plant",)) == ("plant",)
    assert get_up_starts(("get_up.push_back", "get_up.plant")) == ("plant", "push_back")
    assert get_up_starts(("plant", "walk")) == ()
