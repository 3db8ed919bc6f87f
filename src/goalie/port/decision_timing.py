"""How late the robot's decisions act: the estimate a cognition cycle hands its policy.

On the robot a frame is exposed, delivered some tens of milliseconds later, waits while the
previous frame is processed, is processed itself, and the motion thread takes the request at
its next LoLA cycle. A policy that commits at the last moment must know that delay and how long
until its next chance to decide (the frame period), or every last-moment dive starts late.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class DecisionTiming:
    """Running estimates from the cycles just done (monotonic seconds throughout).

    - `latency_s(exposure_s, now_s)`: this frame's age now, plus the computation a cycle has
      taken (the `quantile` of the last `window` cycles), plus the motion thread's mean pick-up
      (half its cycle);
    - `period_s()`: the median interval between the exposures of processed frames (0 until two
      were seen).
    """

    def __init__(self, pickup_cycle_s: float, window: int = 30, quantile: float = 0.8) -> None:
        if not 0.0 <= quantile <= 1.0:
            raise ValueError(f"quantile must be in [0, 1], got {quantile}")
        if window < 1 or pickup_cycle_s < 0.0:
            raise ValueError("window must be >= 1 and pickup_cycle_s >= 0")
        self.pickup_s = 0.5 * pickup_cycle_s
        self.quantile = quantile
        self._compute: deque[float] = deque(maxlen=window)
        self._intervals: deque[float] = deque(maxlen=window)
        self._last_exposure: float | None = None

    def latency_s(self, exposure_s: float, now_s: float) -> float:
        age = max(0.0, now_s - exposure_s)
        compute = float(np.quantile(self._compute, self.quantile)) if self._compute else 0.0
        return age + compute + self.pickup_s

    def period_s(self) -> float:
        return float(np.median(self._intervals)) if self._intervals else 0.0

    def cycle_done(self, exposure_s: float, started_s: float, done_s: float) -> None:
        """A cycle on the frame exposed at `exposure_s` ran from `started_s` to `done_s`."""
        self._compute.append(max(0.0, done_s - started_s))
        last = self._last_exposure
        if last is not None and exposure_s > last:
            self._intervals.append(exposure_s - last)
        self._last_exposure = exposure_s

    def reset_period(self) -> None:
        """A new placement: the frame interval restarts (the computation's estimate stays)."""
        self._last_exposure = None
