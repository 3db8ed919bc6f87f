"""Real-time scheduling for the threads that keep LoLA's 12 ms cycle (the keeper's motion
thread, robot-sim's LoLA loop): SCHED_FIFO at a fixed priority, as the NAO teams run their
motion threads, so that cognition, rendering and logging on the same cores cannot delay a
cycle by a scheduler time slice (several ms). Where the system refuses (no CAP_SYS_NICE, no
RLIMIT_RTPRIO), the thread keeps its normal priority and the run says so."""

from __future__ import annotations

import os
import sys

MAX_RT_PRIORITY = 99
GIL_SWITCH_INTERVAL_S = 0.0005
"""How long another Python thread may hold the interpreter lock before the real-time thread
gets it (Python's default is 5 ms, almost half a cycle)."""


def set_realtime(priority: int) -> str:
    """Put the calling thread on SCHED_FIFO at `priority` (1..99; 0 leaves it as it is) and
    shorten the interpreter lock's switch interval. Returns what happened, for the run's
    summary: "off", "fifo:N", or "refused: <reason>". Never raises for a refusal."""
    if not 0 <= priority <= MAX_RT_PRIORITY:
        raise ValueError(f"real-time priority must be 0..{MAX_RT_PRIORITY}, got {priority}")
    if priority == 0:
        return "off"
    if not hasattr(os, "sched_setscheduler"):
        return "refused: no sched_setscheduler on this system"
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
    except OSError as e:  # EPERM: no permission for real-time scheduling
        return f"refused: {e.strerror or e}"
    sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
    return f"fifo:{priority}"
