"""The robot simulator's save rate is the benchmark's (`bench.metrics.score`): on-target shots
from each shot's no-keeper outcome, a timeout is not a save, an own goal counts against."""

from goalie.port.robot_sim import RobotSimStats


def _stats(outcomes: list[str]) -> RobotSimStats:
    s = RobotSimStats()
    for i, o in enumerate(outcomes):
        s.outcomes[o] += 1
        s.shots += 1
        s.episodes.append({"episode": i, "outcome": o, "seed": i, "touched": o == "save"})
    return s


def test_save_rate_uses_the_no_keeper_outcomes():
    s = _stats(["save", "miss", "goal", "timeout", "goal"])
    base = ["goal", "goal", "goal", "goal", "miss"]  # the last: an own goal
    m = s.summary(base)
    assert m["on_target"] == 4
    assert m["saves"] == 2  # the save and the on-target shot the keeper deflected wide
    assert m["own_goals"] == 1
    assert m["timeouts"] == 1
    assert abs(m["save_rate"] - 2 / 5) < 1e-12  # threats: 4 on target + 1 own goal


def test_without_baseline_there_is_no_save_rate():
    m = _stats(["save", "miss"]).summary()
    assert m["save_rate"] is None and m["shots"] == 2
