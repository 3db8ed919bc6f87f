"""`shots_per_s_features`: keeper episodes per wall-clock second at the features tier on all
cores (the `ours` policy, suite `standard`), for a run of 300 shots, the size the save-rate
targets ask for (n >= 300), so the worker start (about 1 s: imports, compiled kernels, the
sessions) weighs as much as in a real run; `shots_per_s_features_60`: the same for a 60-shot
run. The wall time includes the no-keeper baseline episodes every run needs.
`realtime_factor_pixels`: simulated seconds per wall-clock second at the pixels tier
(rendering + vision), one process."""

from __future__ import annotations

from goalie.config import Settings


def measure(settings: Settings) -> dict[str, float]:
    from goalie.bench.runner import SettingsSpec
    from goalie.bench.shots import default_workers, run_benchmark

    spec = SettingsSpec(settings.robot, settings.scenario, tuple(settings.set_items))
    workers = default_workers()
    out: dict[str, float] = {}
    for n, key in ((300, "shots_per_s_features"), (60, "shots_per_s_features_60")):
        feats = run_benchmark(spec, "standard", n, 123, "features", ["ours"], workers=workers)
        out[key] = n / feats.wall_s
    pix = run_benchmark(spec, "standard", 3, 123, "pixels", ["ours"], workers=1)
    out["realtime_factor_pixels"] = pix.sim_s / pix.wall_s
    return out
