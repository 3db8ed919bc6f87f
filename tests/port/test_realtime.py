"""Real-time scheduling of the LoLA threads: off, granted (SCHED_FIFO at the priority asked) or
refused with a reason; never an exception for a refusal; a priority out of range is an error."""

from __future__ import annotations

import os
import sys
import threading

import pytest

from goalie.port.realtime import GIL_SWITCH_INTERVAL_S, MAX_RT_PRIORITY, set_realtime


def _in_thread(priority: int) -> tuple[str, int | None]:
    """set_realtime in a thread of its own (the test's thread keeps its scheduling)."""
    out: list[tuple[str, int | None]] = []

    def run() -> None:
        r = set_realtime(priority)
        policy = os.sched_getscheduler(0) if hasattr(os, "sched_getscheduler") else None
        out.append((r, policy))

    t = threading.Thread(target=run)
    t.start()
    t.join(5.0)
    return out[0]


def test_priority_zero_leaves_the_thread_alone() -> None:
    result, policy = _in_thread(0)
    assert result == "off"
    assert policy != getattr(os, "SCHED_FIFO", -1)


def test_a_priority_is_granted_as_fifo_or_refused_with_a_reason() -> None:
    before = sys.getswitchinterval()
    try:
        result, policy = _in_thread(5)
        if result == "fifo:5":
            assert policy == os.SCHED_FIFO
            assert sys.getswitchinterval() == pytest.approx(GIL_SWITCH_INTERVAL_S)
        else:
            assert result.startswith("refused: ") and len(result) > len("refused: ")
            assert policy != getattr(os, "SCHED_FIFO", -1)
    finally:
        sys.setswitchinterval(before)


@pytest.mark.parametrize("bad", [-1, MAX_RT_PRIORITY + 1])
def test_a_priority_out_of_range_is_an_error(bad: int) -> None:
    with pytest.raises(ValueError, match="priority"):
        set_realtime(bad)


@pytest.mark.parametrize(
    "argv",
    [
        ["run", "--backend", "lola", "--rt-priority", "100", "--duration", "1"],
        ["robot-sim", "--rt-priority", "-1", "--duration", "1"],
    ],
)
def test_the_commands_refuse_a_priority_out_of_range_in_one_line(argv: list[str]) -> None:
    from goalie.cli import main

    assert main(argv) == 2
