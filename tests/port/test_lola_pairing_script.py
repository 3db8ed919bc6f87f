"""scripts/lola_pairing.py: its timing and pairing maths (the measurement itself runs
robot-sim, the keeper and the simulator for minutes and is run by hand, docs/nao.md)."""

from __future__ import annotations

from types import ModuleType

import pytest

from tests.scripts import load_script


@pytest.fixture(scope="module")
def pairing() -> ModuleType:
    return load_script("lola_pairing")


def test_the_in_process_run_takes_the_lola_runs_rate_and_latency(pairing: ModuleType) -> None:
    run = {"cognition_hz": 10.7, "decision_latency_s": {"p10": 0.12, "p50": 0.153, "p90": 0.2}}
    assert pairing.in_process_timing(run, "lola", 1 / 300, 1) == [
        "sim.cycle_steps=28",  # 300 Hz physics / 10.7 Hz
        "sim.decision_latency_s=0.153",
    ]
    # a whole number of motion ticks (the simulator's rule): 28.04 steps -> 9 ticks of 3
    assert pairing.in_process_timing(run, "lola", 1 / 300, 3)[0] == "sim.cycle_steps=27"
    assert pairing.in_process_timing({"cognition_hz": 6.18}, "default", 1 / 300, 3) == []
    with pytest.raises(SystemExit):
        pairing.in_process_timing({"cognition_hz": 0.0}, "lola", 1 / 300, 1)


def test_saves_are_the_benchmarks_and_the_pairing_counts_each_side(pairing: ModuleType) -> None:
    on = [True, True, True, False, False]
    lola = ["save", "goal", "miss", "goal", "miss"]  # a miss of a threat counts as kept out
    sim = ["goal", "save", "save", "miss", "miss"]
    a, b = pairing.saved(lola, on), pairing.saved(sim, on)
    assert a == [True, False, True, False, False] and b == [False, True, True, False, False]
    r = pairing.rate(a, on, lola)
    # the off-target shot the keeper turned into a goal is a threat too (an own goal)
    assert r["saves"] == 2 and r["threats"] == 4 and r["save_rate"] == pytest.approx(0.5)
    lo, hi = r["save_rate_ci"]
    assert lo < 0.5 < hi
