"""Issue 20's penalty decision in whole episodes (features tier): the keeper keeps its feet
still near its goal line while the ball rests on the own penalty mark, and penalty shots that
the previous rule conceded are now saved; balls that do not threaten still get no dive."""

from __future__ import annotations

import pytest

from goalie.bench.runner import SettingsSpec
from goalie.bench.suites import make_suite
from goalie.sim.session import KeeperSession, load_world

PREVIOUS = (
    "policy_ours.early_inflation=1.0",
    "policy_ours.penalty_defer_margin=0.01",
    "policy_ours.deadline_z=inf",
    "policy_ours.penalty_deadline_z=inf",
    "keeper.penalty_mark_radius_m=0.0",
)
"""The rule before issue 20's second pass: no deadline, inflated early stds, no stance."""
MEASURED = ("policy_ours.early_inflation=0.0",)
"""The configuration of the n = 1000 penalty and hard figures (the shipped default is 1.0)."""
BLOCKS = {"dive_left", "dive_right", "plant", "squat"}


KINEMATIC = ('sim.body="kinematic"',)
"""These shots and thresholds were chosen on the kinematic body (the n = 1000 figures' body);
the dynamic NAO walks back to the line slower (0.225 m short at the kick on shot 0)."""


def _run(overrides, suite, seed, indices, n=100):
    world = load_world(SettingsSpec(overrides=(*KINEMATIC, *overrides)).build())
    shots = make_suite(suite, world.field, n, seed, world.sim_params.ball_deceleration_m_s2)
    session = KeeperSession(world)
    try:
        out = [(shots[i], session.run(shots[i], render=False)) for i in indices]
    finally:
        session.close()
    return world, out


@pytest.mark.parametrize("index", [7, 21])  # a right and a left dive (seed 101)
def test_penalty_shots_the_previous_rule_conceded_are_saved(index):
    _, old = _run(PREVIOUS, "penalty", 101, [index])
    _, new = _run(MEASURED, "penalty", 101, [index])
    assert old[0][1].outcome == "goal"
    assert new[0][1].outcome == "save", new[0][1].motions
    assert any(name.startswith("dive") for _, name in new[0][1].motions)


def test_keeper_keeps_its_feet_still_near_the_goal_line_for_a_penalty_kick():
    """Put 0.25 m in front of its line, the keeper holds its feet still there (within
    `keeper.penalty_still_within_m` of the line: the rules, and a walk back that the kick
    interrupts costs the dive); it stands at the kick."""
    world, runs = _run((), "penalty", 101, [0, 1])
    _, before = _run(PREVIOUS, "penalty", 101, [0])
    gx = world.field.own_goal_line_x
    still = world.settings.raw("keeper", "penalty_still_within_m")
    for shot, r in runs:
        at_kick = [p for p in r.keeper_track if p[0] <= shot.rest_s][-1]
        assert at_kick[1] - gx <= still + 0.01
        assert abs(at_kick[2]) <= 0.05
        before_kick = [m for t, m in r.motions if t <= shot.rest_s]
        assert before_kick[-1] == "stand"
    shot, r = before[0]
    at_kick = [p for p in r.keeper_track if p[0] <= shot.rest_s][-1]
    assert at_kick[1] - gx >= 0.4  # the bisector rule alone stands in front of the goal area


def test_no_threat_balls_get_no_block():
    _, runs = _run((), "no-threat", 101, range(8), n=8)
    for _, r in runs:
        assert not any(name in BLOCKS for _, name in r.motions), r.motions


def test_no_threat_ball_after_a_lost_track_gets_no_block():
    """Shot 6 at the NAO's decision latency: the head lost the ball after the kick and a single
    false ball drew it; that false ball's track took the real ball, found 1 s later, as a jump
    (a velocity) and the keeper dived. An unconfirmed track is now not valid and is dropped."""
    _, runs = _run((), "no-threat", 101, [6], n=8)
    assert not any(name in BLOCKS for _, name in runs[0][1].motions), runs[0][1].motions
