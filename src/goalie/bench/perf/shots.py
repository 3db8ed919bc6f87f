"""`shots_per_s_features`: keeper episodes per wall-clock second at the features tier on all
cores (the `ours` policy, suite `standard`), for a run of 300 shots, the size the save-rate
targets ask for (n >= 300), so the worker start (compiled kernels, the sessions; the imports
too where workers are spawned rather than forked, `bench/runner.py`) weighs as much as in a
real run; `shots_per_s_features_60`: the same for a 60-shot run. The wall time includes the
no-keeper baseline episodes every run needs.
`shots_per_s_features_dynamic` (or `_kinematic` when `sim.body` is "dynamic"): the 300-shot
figure with the other keeper body.
`realtime_factor_pixels`: simulated seconds per wall-clock second at the pixels tier
(rendering + vision), one process.

`host_ref_ms`: how fast the host is at the moment, for reading the figures above: a fixed
pure-Python loop timed in one process per core at once (the mean of their best of three).
On this 2-core machine it takes about 80 ms when the host is quiet and 100 ms or more when the
virtual CPUs are shared; the episode rates scale about inversely with it."""

from __future__ import annotations

import multiprocessing as mp
import time
from dataclasses import replace

from goalie.config import Settings


def _reference_loop_ms(_: int = 0) -> float:
    """Best of three runs of a fixed loop of float additions, milliseconds."""
    best = float("inf")
    for _ in range(3):
        t = time.perf_counter()
        s = 0.0
        for i in range(2_000_000):
            s += i * 0.5
        best = min(best, time.perf_counter() - t)
    return best * 1e3


def host_reference_ms(processes: int) -> float:
    """`_reference_loop_ms` in `processes` processes at once (the mean), or in this one."""
    if processes <= 1:
        return _reference_loop_ms()
    with mp.get_context("spawn").Pool(processes) as pool:
        times = pool.map(_reference_loop_ms, range(processes))
    return sum(times) / len(times)


def measure(settings: Settings) -> dict[str, float]:
    from goalie.bench.runner import SettingsSpec
    from goalie.bench.shots import default_workers, run_benchmark
    from goalie.sim.params import SimParams

    spec = SettingsSpec(settings.robot, settings.scenario, tuple(settings.set_items))
    workers = default_workers()
    out: dict[str, float] = {"host_ref_ms": host_reference_ms(workers)}
    for n, key in ((300, "shots_per_s_features"), (60, "shots_per_s_features_60")):
        feats = run_benchmark(spec, "standard", n, 123, "features", ["ours"], workers=workers)
        out[key] = n / feats.wall_s
    # the other keeper body, the same 300 shots (the dynamic NAO costs more physics per step)
    body = settings.load(SimParams, "sim").body
    other = "kinematic" if body == "dynamic" else "dynamic"
    other_spec = replace(spec, overrides=(*spec.overrides, f'sim.body="{other}"'))
    feats = run_benchmark(other_spec, "standard", 300, 123, "features", ["ours"], workers=workers)
    out[f"shots_per_s_features_{other}"] = 300 / feats.wall_s
    pix = run_benchmark(spec, "standard", 3, 123, "pixels", ["ours"], workers=1)
    out["realtime_factor_pixels"] = pix.sim_s / pix.wall_s
    out["host_ref_after_ms"] = host_reference_ms(workers)
    return out
