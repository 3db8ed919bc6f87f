"""The realistic world's cost beside the clean world's, in one process, the same shots:

`render_ms_clean`: one upper-camera frame as the clean world delivers it (MuJoCo render, RGB);
`render_ms_realistic`: one upper frame as the realistic world delivers it to today's vision
(640 x 480 rendered, blur, skew, exposure, noise, YUYV, estimated pose); `render_ms_realistic_both`:
the same with the lower camera (320 x 240) too, as robot-sim serves them; medians over a few
views; `realtime_factor_pixels_realistic` and `realtime_factor_pixels_clean`: simulated
seconds per wall-clock second of `ours` at the pixels tier (rendering, vision, keeper,
physics) over the same 3 `standard` shots. `host_ref_world_ms`: the host's speed at the time
(see `goalie.bench.perf.shots`)."""

from __future__ import annotations

import statistics
import time

import numpy as np

from goalie.config import Settings


def _render_ms(settings: Settings, world: str, lower: bool = False, frames: int = 12) -> float:
    """Median wall time of one frame: the upper camera (with `lower`, both) rendered and, in the
    realistic world, through the NAO camera model."""
    from goalie.sim.ground_truth import posture_with_head, random_keeper_view
    from goalie.sim.nao_camera import NaoCameras
    from goalie.sim.session import KeeperSession, load_world

    s = Settings(settings.robot, settings.scenario)
    for o in settings.set_items:
        s.add_override(o)
    s.add_override(f'sim.world="{world}"')
    w = load_world(s)
    session = KeeperSession(w)
    sim = session.sim
    rng = np.random.default_rng(9)
    posture = session.agent.initial_posture()
    times: list[float] = []
    try:
        cams = None
        if sim.scene is not None:
            cams = NaoCameras(sim, sim.scene.params)
        for i in range(frames):
            pose, ball, yaw, pitch = random_keeper_view(w.field, rng)
            sim.reset(ball, pose, posture_with_head(posture, yaw, pitch))
            if sim.scene is not None and cams is not None:
                wd = sim.scene.begin_episode(
                    np.random.default_rng(i), sim.data, (ball.x, ball.y), (pose.x, pose.y), None
                )
                cams.begin_episode(wd, np.random.default_rng(i))
            sim.step(10)
            t0 = time.perf_counter()
            if cams is not None:
                cams.capture_both(lower)
            else:
                sim.render()
                if lower:
                    sim.render(lower=True)
            if i > 0:  # the first frame includes the renderer's start
                times.append(time.perf_counter() - t0)
    finally:
        session.close()
    return 1e3 * statistics.median(times)


def measure(settings: Settings) -> dict[str, float]:
    from goalie.bench.perf.shots import host_reference_ms
    from goalie.bench.runner import SettingsSpec
    from goalie.bench.shots import run_benchmark

    out: dict[str, float] = {"host_ref_world_ms": host_reference_ms(1)}
    out["render_ms_clean"] = _render_ms(settings, "clean")
    out["render_ms_realistic"] = _render_ms(settings, "realistic")
    out["render_ms_realistic_both"] = _render_ms(settings, "realistic", lower=True)
    for world in ("clean", "realistic"):
        spec = SettingsSpec(
            settings.robot, settings.scenario, (*settings.set_items, f'sim.world="{world}"')
        )
        pix = run_benchmark(spec, "standard", 3, 123, "pixels", ["ours"], workers=1)
        out[f"realtime_factor_pixels_{world}"] = pix.sim_s / pix.wall_s
    return out
