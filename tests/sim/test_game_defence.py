"""The game-defence run in the simulator (oracle percepts, no rendering), with its invariants:
the keeper never leaves its penalty area except to go for the ball, never dives without a
ball in play, and always ends back in its goal."""

import json

import pytest

from goalie.cli import main
from goalie.representations.behavior import BehaviorOutput, MotionRequest, WalkRequest
from goalie.sim.scenarios import run_modes
from goalie.sim.scenarios.game_defence import GameDefence

THESIS_STATES = {"SeekingGoal", "Positioning", "SeekingBall", "Defending"}


@pytest.fixture(scope="module")
def run4(settings):
    g = GameDefence(settings, seed=3, render=False, shots=4)
    try:
        summary = g.run()
        in_goal = g.keeper_in_goal()
    finally:
        g.close()
    return summary, in_goal


def test_registered():
    assert "game-defence" in run_modes()


def test_keeper_finds_goal_defends_and_keeps_the_invariants(run4):
    s, in_goal = run4
    assert s["invariant_violations"] == 0, s["violations"]
    assert s["shots"] == 4
    assert s["goals"] + s["referee_saves"] + s["misses"] + s["timeouts"] == 4
    assert s["saves"] >= 2 and s["saves"] <= s["on_target"] <= 4
    assert s["save_rate"] == s["saves"] / s["threats"]
    assert s["time_to_goal_s"] is not None and s["time_to_goal_s"] < 25.0
    assert set(s["states_seen"]) >= THESIS_STATES
    assert {"Saving", "Holding", "GettingUp"} <= set(s["states_seen"])
    assert in_goal


def _walk_until_violation(settings, walk) -> tuple[GameDefence, list[str]]:
    """Once the keeper is in its goal, its behaviour replaced by `walk(pose estimate) ->
    WalkRequest` for up to 40 s or until an invariant is violated; the new violations' kinds."""
    g = GameDefence(settings, seed=1, render=False, shots=1)
    while not g.armed:
        g.step_cycle()

    def step(inp):
        return BehaviorOutput(
            MotionRequest("walk", walk(inp.pose.pose)), g.agent.last.behavior.head
        )

    g.agent.behavior.step = step  # type: ignore[method-assign]
    before = len(g.violations)
    for _ in range(30 * 40):  # the dynamic NAO walks 0.1-0.15 m/s
        g.step_cycle()
        if len(g.violations) > before:
            break
    return g, [v["type"] for v in g.violations[before:]]


def test_leaving_the_area_is_caught(settings):
    """The invariant check is live: a keeper that walks off is reported."""
    g, kinds = _walk_until_violation(settings, lambda me: WalkRequest(0.25, 0.0, 0.0))
    g.close()
    assert "left_penalty_area" in kinds


def test_walking_into_the_own_goal_is_caught(settings):
    """The goal's mouth is exempt only for a keeper that dived into it, not one that walks."""
    from goalie.geometry.frames import FieldXY

    inside = FieldXY(-4.5 - 0.3, 0.0)  # 0.3 m behind the goal line

    def walk_in(me):
        r = me.to_robot(inside)
        return WalkRequest(r.x, r.y, -me.theta)  # facing the field

    g, kinds = _walk_until_violation(settings, walk_in)
    x = g.sim.base_pose.position.x
    g.close()
    assert x < g.world.field.own_goal_line_x == -4.5
    assert "left_penalty_area" in kinds


def test_dive_without_ball_is_caught(settings):
    g = GameDefence(settings, seed=1, render=False, shots=1)
    try:
        while not g.armed:
            g.step_cycle()
        keeper = g.agent.behavior
        keeper.step = lambda inp: BehaviorOutput(  # type: ignore[method-assign]
            MotionRequest("dive_left"), g.agent.last.behavior.head
        )
        for _ in range(10):
            g.step_cycle()
        assert [v["type"] for v in g.violations] == ["dive_without_ball_in_play"]
    finally:
        g.close()


def test_cli_writes_the_json(tmp_path, capsys):
    out = tmp_path / "gd.json"
    rc = main(
        ["sim", "--scenario", "game-defence", "--no-render", "--shots", "1", "--json", str(out)]
    )
    assert rc == 0
    d = json.loads(out.read_text())
    for k in ("shots", "goals", "saves", "clears", "invariant_violations"):
        assert k in d
    assert d["shots"] == 1 and d["perception"] == "oracle"


def test_config_profile_scenarios_still_work(tmp_path):
    out = tmp_path / "s.json"
    assert (
        main(["sim", "--scenario", "hsl-small", "--no-render", "--shots", "1", "--json", str(out)])
        == 0
    )
    assert json.loads(out.read_text())["shots"] == 1
