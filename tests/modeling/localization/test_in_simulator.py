"""The filter on oracle percepts in the simulator: the keeper script of `goalie bench
localization` (walk-in from the touchline, shuffle, dive, look around, kidnapping)."""

import json
import math
from pathlib import Path

import pytest

from goalie.bench.localization_eval import make_mcl, make_oracle, run_trajectory, score
from goalie.cli import main
from goalie.config import Settings
from goalie.sim.session import load_world
from goalie.sim.simulator import Simulator


@pytest.fixture(scope="module")
def oracle_run():  # type: ignore[no-untyped-def]
    world = load_world(Settings())
    sim = Simulator(world.field, world.robot, world.sim_params)
    try:
        trace = run_trajectory(world, sim, make_oracle(world, 3), make_mcl(world, 3), 3, False)
    finally:
        sim.close()
    return world, trace


def test_keeper_script_meets_the_targets_on_oracle_percepts(oracle_run) -> None:  # type: ignore[no-untyped-def]
    world, trace = oracle_run
    phases = {s.phase for s in trace.samples}
    assert {"walk_in", "shuffle", "dive", "look_around", "kidnapped"} <= phases
    assert any(s.fallen for s in trace.samples)
    res = score([trace], world.field)
    assert res["near_goal_mean_pos_err_m"] <= 0.10
    assert res["near_goal_mean_heading_err_deg"] <= 5.0
    assert res["near_goal_mirror_cycles"] == 0
    assert res["recovery_s"] is not None and res["recovery_s"] <= 5.0
    assert res["frac_good"] > 0.9
    # the kidnapping really moved the body by 2 m
    t0 = trace.kidnap_time_s
    before = [s.truth for s in trace.samples if s.t < t0][-1]
    after = next(s.truth for s in trace.samples if s.t >= t0)
    assert math.hypot(after.x - before.x, after.y - before.y) == pytest.approx(2.0, abs=0.05)


def test_bench_localization_cli(tmp_path: Path) -> None:
    out = tmp_path / "loc.json"
    png = tmp_path / "loc.png"
    rc = main(
        [
            "bench",
            "localization",
            "--seeds",
            "1",
            "--oracle-only",
            "--json",
            str(out),
            "--png",
            str(png),
        ]
    )
    assert rc == 0
    data = json.loads(out.read_text())
    assert data["pixels"] is None  # --oracle-only (or no vision pipeline on this branch)
    assert data["world"] == "clean"
    for k in ("mean_pos_err_m", "p95_pos_err_m", "mean_heading_err_deg", "frac_good", "recovery_s"):
        assert isinstance(data["oracle"][k], float)
    assert png.stat().st_size > 10_000
    assert main(["bench", "localization", "--seeds", "0"]) == 2


class _FakeVision:
    """Stands in for goalie.perception.pipeline.VisionPerception (built on another branch):
    checks that it is given rendered frames and answers with oracle percepts."""

    frames = 0

    def __init__(self, oracle: object) -> None:
        self.oracle = oracle

    @classmethod
    def from_settings(cls, settings: Settings, field: object) -> "_FakeVision":
        world = load_world(settings)
        return cls(make_oracle(world, 0))

    def step(self, frame):  # type: ignore[no-untyped-def]
        assert frame.camera is not None
        assert frame.camera.image.shape == (480, 640, 3)
        _FakeVision.frames += 1
        return self.oracle.step(frame)  # type: ignore[attr-defined]


def test_bench_localization_pixels_tier_uses_rendered_frames(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys
    import types

    pkg = types.ModuleType("goalie.perception")
    mod = types.ModuleType("goalie.perception.pipeline")
    mod.VisionPerception = _FakeVision  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, "goalie.perception", pkg)
    monkeypatch.setitem(sys.modules, "goalie.perception.pipeline", mod)
    out = tmp_path / "loc.json"
    assert (
        main(["bench", "localization", "--seeds", "1", "--cycles", "12", "--json", str(out)]) == 0
    )
    data = json.loads(out.read_text())
    assert data["pixels"]["cycles"] == 12
    assert _FakeVision.frames == 12
    assert data["oracle"]["cycles"] == 12


def test_the_realistic_world_is_what_the_pixels_tier_sees(tmp_path: Path) -> None:
    """`bench localization --world realistic` renders the NAO's camera in the realistic world
    (robots, light, YUYV frames with the estimated pose), not the clean field."""
    from goalie.sim.bodies import make_simulator

    s = Settings()
    s.add_override('sim.world="realistic"')
    world = load_world(s)
    sim = make_simulator(world.field, world.robot, world.sim_params, realism=world.world_params)
    seen: list[object] = []

    class Spy:
        def step(self, frame):  # type: ignore[no-untyped-def]
            seen.append(frame.camera)
            from goalie.representations.perception import Percepts

            return Percepts(frame.time_s)

    try:
        run_trajectory(world, sim, Spy(), make_mcl(world, 3), 3, True, max_cycles=3)
    finally:
        sim.close()
    assert sim.scene is not None and len(seen) == 3
    frame = seen[0]
    assert frame is not None and frame.encoding == "yuyv"  # type: ignore[attr-defined]
    out = tmp_path / "loc.json"
    args = ["bench", "localization", "--world", "realistic", "--seeds", "1", "--cycles", "2"]
    assert main([*args, "--oracle-only", "--json", str(out)]) == 0
    assert json.loads(out.read_text())["world"] == "realistic"
