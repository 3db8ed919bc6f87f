"""Issue 16's pairing measurement: the keeper behind LoLA against the in-process simulator on
the same shots.

1. `goalie robot-sim --socket S --seed SEED` (the dynamic NAO, realistic world, rendered
   cameras) and `goalie run --backend lola --socket S --duration D`, two processes as on a
   robot; robot-sim is stopped when the keeper's run ends. The LoLA figures: cycles answered and
   late (the keeper's and robot-sim's counts), motion-thread jitter p99, cognition's rate, the
   decision latency the keeper measured, and the shots with their outcomes.
2. `goalie sim --shots N --seed SEED` (in process, rendered) on the same N shots (robot-sim
   plays `goalie sim`'s shots in order), set to the LoLA run's timing: `sim.cycle_steps` from its
   cognition rate and `sim.decision_latency_s` its median measured latency (`--timing default`:
   the simulator's own 30 Hz and NAO latency instead).
3. Both save rates by the benchmark's definition (each shot also run with no keeper) and the
   exact McNemar test on the shots one keeper saved and the other did not.

    PYTHONPATH=src python scripts/lola_pairing.py --duration 600 --seed 0 --out runs/pairing \\
        [--set KEY=VALUE ...] [--timing lola|default] [--skip-lola] [--skip-sim]

Prints one table and writes `pairing.json` (with the runs' JSONs beside it) to --out. Run it on
a quiet host (it is a real-time measurement: other jobs make LoLA cycles late and cognition
slow); it takes the duration plus the in-process run (a rendered dynamic shot takes 10-15 s
here, so 10 minutes of shots take about as long again)."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from goalie.bench.metrics import KEPT_OUT, mcnemar_exact, wilson_interval

GOALIE = [sys.executable, "-c", "import sys; from goalie.cli import main; sys.exit(main())"]


def _sets(items: list[str]) -> list[str]:
    return [a for kv in items for a in ("--set", kv)]


def run_lola(a: argparse.Namespace, out: Path) -> None:
    """robot-sim and the keeper on LoLA for `a.duration` seconds of the keeper's run."""
    sock = os.path.join(tempfile.mkdtemp(prefix="goalie-pair-"), "robocup")
    sim_cmd = [*GOALIE, "robot-sim", "--socket", sock, "--seed", str(a.seed)]
    sim_cmd += ["--json", str(out / "robot_sim.json"), *_sets(a.set)]
    run_cmd = [*GOALIE, "run", "--backend", "lola", "--socket", sock, "--seed", str(a.seed)]
    run_cmd += ["--duration", str(a.duration), "--json", str(out / "run.json"), *_sets(a.set)]
    with (out / "robot_sim.log").open("w") as sim_log, (out / "run.log").open("w") as run_log:
        server = subprocess.Popen(sim_cmd, stderr=sim_log, stdout=sim_log)
        try:
            end = time.monotonic() + 120.0
            while not os.path.exists(sock):  # robot-sim listens once its camera process is up
                if server.poll() is not None or time.monotonic() > end:
                    raise SystemExit(f"robot-sim did not start; see {out / 'robot_sim.log'}")
                time.sleep(0.2)
            keeper = subprocess.run(run_cmd, stderr=run_log, stdout=run_log, check=False)
            if keeper.returncode != 0:
                raise SystemExit(f"the keeper's run failed; see {out / 'run.log'}")
        finally:
            server.send_signal(signal.SIGINT)  # robot-sim writes its JSON and stops
            try:
                server.wait(timeout=300.0)  # the no-keeper baseline of its shots runs first
            except subprocess.TimeoutExpired:
                server.kill()


def run_in_process(a: argparse.Namespace, out: Path, shots: int, timing: list[str]) -> None:
    cmd = [*GOALIE, "sim", "--shots", str(shots), "--seed", str(a.seed)]
    cmd += ["--json", str(out / "sim.json"), "--out", str(out / "sim"), *_sets(a.set + timing)]
    with (out / "sim.log").open("w") as log:
        if subprocess.run(cmd, stderr=log, stdout=log, check=False).returncode != 0:
            raise SystemExit(f"the in-process run failed; see {out / 'sim.log'}")


def in_process_timing(
    run: dict[str, Any], how: str, physics_dt_s: float, motion_steps: int
) -> list[str]:
    """The `--set`s that give the in-process keeper the LoLA keeper's decision rate (physics
    steps per cycle, a whole number of motion ticks) and latency (none for `default`)."""
    if how == "default":
        return []
    hz = float(run["cognition_hz"])
    lat = (run.get("decision_latency_s") or {}).get("p50")
    if hz <= 0 or lat is None:
        raise SystemExit("the LoLA run measured no cognition rate or latency: --timing default?")
    steps = max(1, round(1.0 / (hz * physics_dt_s * motion_steps))) * motion_steps
    return [f"sim.cycle_steps={steps}", f"sim.decision_latency_s={lat:.3f}"]


def saved(outcomes: list[str], on_target: list[bool]) -> list[bool]:
    """Per shot: a threat kept out (the benchmark's save)."""
    return [on and o in KEPT_OUT for o, on in zip(outcomes, on_target, strict=True)]


def rate(s: list[bool], on_target: list[bool], outcomes: list[str]) -> dict[str, Any]:
    own = sum(1 for o, on in zip(outcomes, on_target, strict=True) if not on and o == "goal")
    threats = sum(on_target) + own
    lo, hi = wilson_interval(sum(s), threats)
    return {
        "saves": sum(s),
        "threats": threats,
        "save_rate": sum(s) / threats if threats else 0.0,
        "save_rate_ci": [lo, hi],
    }


def _triple(q: dict[str, float] | None) -> str:
    return "/".join(f"{q[k]:.3f}" for k in ("p10", "p50", "p90")) if q else "-"


def _pair(h: dict[str, float] | None) -> str:
    return f"{h['before']:.0f}/{h['after']:.0f}" if h else "-"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--duration", type=float, default=600.0, help="the keeper's run, s (600)")
    ap.add_argument("--seed", type=int, default=0, help="shot seed (0: report seeds)")
    ap.add_argument("--out", required=True, help="directory for the runs' JSONs and logs")
    ap.add_argument("--set", action="append", default=[], help="MODULE.KEY=VALUE, both runs")
    ap.add_argument("--timing", choices=("lola", "default"), default="lola")
    ap.add_argument("--skip-lola", action="store_true", help="reuse --out's LoLA run")
    ap.add_argument("--skip-sim", action="store_true", help="reuse --out's in-process run")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    if not a.skip_lola:
        run_lola(a, out)
    run = json.loads((out / "run.json").read_text())
    rsim = json.loads((out / "robot_sim.json").read_text())
    episodes = rsim["episodes"]
    if not episodes:
        raise SystemExit("robot-sim finished no shot")
    n = len(episodes)
    from goalie.config import Settings
    from goalie.sim.session import baseline_outcomes, load_world
    from goalie.sim.shots import random_shots

    settings = Settings()
    for kv in a.set:
        settings.add_override(kv)
    world = load_world(settings)
    p = world.sim_params
    timing = in_process_timing(run, a.timing, p.physics_dt_s, p.motion_steps)
    if not a.skip_sim:
        run_in_process(a, out, n, timing)
    sim_eps = json.loads((out / "sim" / "episodes.json").read_text())[:n]
    shots = random_shots(world.field, n, a.seed)
    if [s.seed for s in shots] != [e["seed"] for e in episodes]:
        raise SystemExit("robot-sim's shots are not goalie sim's (another --seed or version?)")
    on = [b == "goal" for b in baseline_outcomes(world, shots)]
    lola_out = [e["outcome"] for e in episodes]
    sim_out = [e["outcome"] for e in sim_eps]
    a_s, b_s = saved(lola_out, on), saved(sim_out, on)
    only_lola = sum(x and not y for x, y in zip(a_s, b_s, strict=True))
    only_sim = sum(y and not x for x, y in zip(a_s, b_s, strict=True))
    res = {
        "shots": n,
        "seed": a.seed,
        "set": a.set,
        "in_process_timing": timing,
        "lola": {
            **rate(a_s, on, lola_out),
            "lola_cycles": run["lola_cycles"],
            "lola_late": run["lola_late"],
            "lola_in_time_fraction": run["lola_in_time_fraction"],
            "robot_sim_cycles": rsim["lola_cycles"],
            "robot_sim_late": rsim["lola_late"],
            "robot_sim_overruns": rsim["server_overruns"],
            "motion_jitter_p99_ms": run["motion_jitter_p99_ms"],
            "answer_latency_p99_ms": run["answer_latency_p99_ms"],
            "cognition_hz": run["cognition_hz"],
            "camera_frames": rsim["frames"],
            "decision_latency_s": run.get("decision_latency_s"),
            "fall_protections": run.get("fall_protections"),
            "motion_realtime": run["motion_realtime"],
            "lola_realtime": rsim["lola_realtime"],
            "host_ref_ms": run.get("host_ref_ms"),
        },
        "in_process": rate(b_s, on, sim_out),
        "only_lola_saved": only_lola,
        "only_in_process_saved": only_sim,
        "mcnemar_p": mcnemar_exact(only_lola, only_sim),
    }
    (out / "pairing.json").write_text(json.dumps(res, indent=1))
    lo, si = res["lola"], res["in_process"]
    print(f"{n} shots, seed {a.seed}; in-process timing {' '.join(timing) or 'default'}")
    print(
        f"LoLA: {lo['lola_cycles']} cycles, {lo['lola_late']} late "
        f"({100 * lo['lola_in_time_fraction']:.3f} % in time; robot-sim: "
        f"{lo['robot_sim_late']} late of {lo['robot_sim_cycles']}, "
        f"{lo['robot_sim_overruns']} overruns); jitter p99 {lo['motion_jitter_p99_ms']:.2f} ms; "
        f"falls seen {lo['fall_protections']}; "
        f"cognition {lo['cognition_hz']:.1f} Hz; decision latency p10/p50/p90 "
        f"{_triple(lo['decision_latency_s'])} s; host_ref_ms before/after "
        f"{_pair(lo['host_ref_ms'])}"
    )
    for name, r in (("LoLA", lo), ("in process", si)):
        ci = r["save_rate_ci"]
        print(
            f"{name:>10}: {r['saves']} saves of {r['threats']} threats, save rate "
            f"{r['save_rate']:.3f} [{ci[0]:.3f}, {ci[1]:.3f}]"
        )
    print(
        f"only LoLA saved {only_lola}, only in process {only_sim}: exact McNemar p = "
        f"{res['mcnemar_p']:.3f}"
    )


if __name__ == "__main__":
    main()
