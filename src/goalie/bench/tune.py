"""`goalie tune`: search the `ours` policy's parameters on tuning seeds that the reports never use
(issue 20). Optuna's TPE sampler proposes parameter sets; each trial runs the keeper on the same
tuning shots (features tier) and scores save rate minus false-dive rate; trials run in worker
processes or as Ray tasks. The result is a `policy_ours.toml` with the best parameters and a
report (the tuning and the report seeds, every trial, the best, trials per minute, and, when
asked, the tuned and the untuned parameters' scores on report seeds).

Seeds: a suite is generated from (n, seed); shot i of seed s has the simulator seed
s * 1_000_003 + i and its parameters from `default_rng([s, suite])`, so suites of different seeds
share no shot. `REPORT_SEEDS` are the seeds every report and the README use; `TUNING_SEEDS` are
disjoint from them by construction, and `goalie tune` refuses a tuning seed outside them."""

from __future__ import annotations

import math
import multiprocessing as mp
import os
import time
import tomllib
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any

from goalie.bench import metrics
from goalie.bench.metrics import EpisodeSummary
from goalie.bench.runner import SettingsSpec
from goalie.bench.suites import make_suite
from goalie.sim.shots import ShotSpec

REPORT_SEEDS = range(0, 1000)
"""Suite seeds for reports, benchmarks and the README's figures (`goalie bench shots --seed`)."""
TUNING_SEEDS = range(1_000_000, 2_000_000)
"""Suite seeds for tuning only; disjoint from `REPORT_SEEDS`."""
DEFAULT_TUNING_SEED = 1_000_000

SEARCH_SPACE: dict[str, tuple[float, float]] = {
    "ground_cost_per_s": (0.0, 0.15),
    "defer_margin": (-0.05, 0.1),
    "penalty_defer_margin": (-0.05, 0.1),
    "early_inflation": (0.0, 3.0),
    "early_s": (0.0, 0.3),
    "info_shrink": (0.2, 0.95),
    "min_time_std_s": (0.0, 0.15),
    "start_latency_s": (0.0, 0.08),
    "min_gain": (0.0, 0.2),
    "min_goal_probability_fall": (0.2, 0.8),
    "deadline_z": (0.0, 2.0),
    "deadline_max_time_std_s": (0.05, 0.5),
}
"""Default search ranges (inside `ours.PARAM_BOUNDS`); `--param NAME=LO:HI` replaces or adds."""

PENALTY_SPACE: dict[str, tuple[float, float]] = {
    "penalty_defer_margin": (-0.1, 0.1),
    "penalty_ground_cost_per_s": (0.0, 0.1),
    "penalty_prior_margin_m": (0.0, 0.3),
    "penalty_min_time_std_s": (0.0, 0.15),
    "penalty_deadline_z": (0.0, 2.0),
    "penalty_lookahead_steps": (1.0, 5.0),
    "penalty_info_shrink": (0.2, 0.9),
    "penalty_early_inflation": (0.0, 2.0),
    "penalty_time_nodes": (3.0, 11.0),
    "penalty_prior_truncate": (0.0, 1.0),
    "penalty_deadline_max_time_std_s": (0.05, 0.5),
    "penalty_closed_loop": (0.0, 1.0),
}
"""Only the parameters a penalty kick uses (`--space penalty`): tuning them cannot change the
keeper on any other shot. Not `penalty_goal_probability` nor `penalty_on_target_odds`: the
penalty suite has no kick that misses, so its score cannot see the dives they make for one."""

WHOLE_NUMBER_PARAMS = ("lookahead_steps", "time_nodes", "prior_truncate", "closed_loop")
"""Parameters (by the end of their name) searched as whole numbers, as `OursParams` requires."""

SPACES = {"default": SEARCH_SPACE, "penalty": PENALTY_SPACE}

FALSE_DIVE_WEIGHT = 1.0
"""Score = save rate - this x false-dive rate (dives on shots that would miss)."""


class TuneError(ValueError):
    """Bad tuning input (one line; the CLI exits with 2)."""


def parse_ranges(
    texts: Sequence[str], base: Mapping[str, tuple[float, float]] = SEARCH_SPACE
) -> dict[str, tuple[float, float]]:
    """`NAME=LO:HI` items over `base`; each range must be non-empty and inside the parameter's
    valid range."""
    from goalie.behavior.policies.ours import PARAM_BOUNDS

    out = dict(base)
    for t in texts:
        name, sep, rng = t.partition("=")
        lo_s, sep2, hi_s = rng.partition(":")
        name = name.strip()
        if not sep or not sep2:
            raise TuneError(f"--param '{t}': expected NAME=LO:HI")
        try:
            lo, hi = float(lo_s), float(hi_s)
        except ValueError:
            raise TuneError(f"--param '{t}': LO and HI must be numbers") from None
        out[name] = (lo, hi)
    for name, (lo, hi) in out.items():
        if name not in PARAM_BOUNDS:
            raise TuneError(
                f"unknown parameter '{name}' (known: {', '.join(sorted(PARAM_BOUNDS))})"
            )
        if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
            raise TuneError(f"parameter '{name}': range [{lo}, {hi}] is empty")
        vlo, vhi = PARAM_BOUNDS[name]
        if lo < vlo or hi > vhi:
            raise TuneError(
                f"parameter '{name}': range [{lo}, {hi}] outside its valid range [{vlo}, {vhi}]"
            )
    return out


@dataclass(frozen=True)
class TrialTask:
    """One parameter set on a list of shots (picklable)."""

    number: int
    settings: SettingsSpec
    params: tuple[tuple[str, float], ...]
    shots: tuple[ShotSpec, ...]


@dataclass
class TrialResult:
    number: int
    summaries: list[EpisodeSummary] = field(default_factory=list)
    error: str | None = None
    wall_s: float = 0.0


_SESSION: dict[SettingsSpec, Any] = {}


def _policy_overrides(params: Sequence[tuple[str, float]]) -> list[str]:
    return [f"policy_ours.{k}={v!r}" for k, v in params]


def run_trial(task: TrialTask) -> TrialResult:
    """Run `task`'s shots with `ours` at `task.params` in this process (one session per process,
    its policy swapped per trial). An exception is the trial's error, not the caller's."""
    t0 = time.perf_counter()
    try:
        from goalie.behavior.policies.ours import OursParams, OursPolicy
        from goalie.behavior.policies.penalty_cover import load_penalty_cover
        from goalie.sim.session import KeeperSession, load_world

        if task.settings not in _SESSION:
            _SESSION[task.settings] = KeeperSession(
                load_world(task.settings.build(['agent.policy="ours"']))
            )
        session = _SESSION[task.settings]
        settings = task.settings.build(_policy_overrides(task.params))
        policy = OursPolicy(
            settings.load(OursParams, "policy_ours"),
            session.world.field,
            load_penalty_cover(settings.keeper_body()),
        )
        session.agent.policy = policy
        session.agent.behavior.policy = policy
        out = []
        for i, shot in enumerate(task.shots):
            r = session.run(shot, render=False)
            out.append(
                EpisodeSummary(i, "ours", r.outcome, r.touched, r.kick_time_s, tuple(r.motions))
            )
        return TrialResult(task.number, out, None, time.perf_counter() - t0)
    except Exception as e:  # a failed trial is counted and the search goes on
        return TrialResult(task.number, [], f"{type(e).__name__}: {e}", time.perf_counter() - t0)


def score(summaries: Sequence[EpisodeSummary], on_target: Sequence[bool]) -> dict[str, float]:
    """The benchmark's save rate and false-dive rate (`goalie.bench.metrics.score`, the one
    definition: timeouts are not saves, own goals count against the keeper) and the tuning
    score from them."""
    m = metrics.score(summaries, on_target)
    rate, fdr = float(m["save_rate"]), float(m["false_dive_rate"])  # type: ignore[arg-type]
    return {
        "on_target": int(m["on_target"]),  # type: ignore[call-overload]
        "saves": int(m["saves"]),  # type: ignore[call-overload]
        "save_rate": rate,
        "false_dive_rate": fdr,
        "score": rate - FALSE_DIVE_WEIGHT * fdr,
    }


Evaluator = Callable[[TrialTask], TrialResult]


class _Safe:
    """`fn` with an exception turned into the trial's error (picklable when `fn` is)."""

    def __init__(self, fn: Evaluator) -> None:
        self.fn = fn

    def __call__(self, task: TrialTask) -> TrialResult:
        try:
            return self.fn(task)
        except Exception as e:  # a failed trial is counted and the search goes on
            return TrialResult(task.number, [], f"{type(e).__name__}: {e}")


def _call(item: tuple[_Safe, TrialTask]) -> TrialResult:
    """A module-level function for Ray (which takes functions, not callable objects)."""
    fn, task = item
    return fn(task)


def _map(
    evaluate: Evaluator, tasks: Sequence[TrialTask], workers: int, ray_address: str | None
) -> Iterator[TrialResult]:
    fn = _Safe(evaluate)
    if ray_address is not None:
        try:
            import ray  # noqa: F401
        except ImportError as e:
            raise TuneError("--ray needs the 'ray' package: pip install 'goalie[ray]'") from e
        from goalie.bench.ray_local import ray_map

        one_thread = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
        yield from ray_map(
            _call, [(fn, t) for t in tasks], ray_address, max(workers, 1), one_thread
        )
        return
    if workers <= 1:
        for t in tasks:
            yield fn(t)
        return
    yield from _POOL.get(workers).imap_unordered(fn, tasks)


def _connect_ray(address: str | None, workers: int) -> bool:
    """Connect to Ray once for a whole search (`ray_map` otherwise starts and stops a cluster per
    batch of trials, and its workers' keeper sessions with it: about 3 s and a world load per
    batch); True when this call connected, so the caller shuts it down."""
    if address is None:
        return False
    try:
        import ray
    except ImportError as e:
        raise TuneError("--ray needs the 'ray' package: pip install 'goalie[ray]'") from e
    if ray.is_initialized():
        return False
    from goalie.bench.ray_local import init_local_ray

    env = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}
    if address == "local":
        init_local_ray(max(workers, 1), env)
    else:
        ray.init(address=address, log_to_driver=False, runtime_env={"env_vars": env})
    return True


class _Pools:
    """One spawn pool for a whole search (worker sessions live across trials)."""

    def __init__(self) -> None:
        self.pool: Any = None
        self.size = 0

    def get(self, workers: int) -> Any:
        if self.pool is None or self.size != workers:
            self.close()
            saved = os.environ.get("MUJOCO_GL")
            os.environ["MUJOCO_GL"] = "disable"  # features tier: nothing is rendered
            try:
                self.pool = mp.get_context("spawn").Pool(workers)
            finally:
                if saved is None:
                    os.environ.pop("MUJOCO_GL", None)
                else:
                    os.environ["MUJOCO_GL"] = saved
            self.size = workers
        return self.pool

    def close(self) -> None:
        if self.pool is not None:
            self.pool.close()
            self.pool.join()
            self.pool = None


_POOL = _Pools()


@dataclass
class TuneResult:
    params: dict[str, float]
    """Every `ours` parameter, the best trial's values in place of the defaults."""
    report: dict[str, Any]


def base_params(spec: SettingsSpec) -> dict[str, float]:
    """The `ours` parameters of these settings (defaults, profiles, overrides)."""
    from goalie.behavior.policies.ours import OursParams

    p = spec.build().load(OursParams, "policy_ours")
    return {f.name: float(getattr(p, f.name)) for f in fields(p)}


def on_target_of(spec: SettingsSpec, shots: Sequence[ShotSpec]) -> list[bool]:
    """Whether each shot scores with no keeper on the field."""
    from goalie.sim.episode import run_episode
    from goalie.sim.session import load_world
    from goalie.sim.simulator import Simulator

    w = load_world(spec.build())
    sim = Simulator(w.field, w.robot, w.sim_params, False)
    try:
        return [run_episode(sim, None, s, render=False).outcome == "goal" for s in shots]
    finally:
        sim.close()


def tune(
    spec: SettingsSpec,
    suite: str,
    budget: int,
    n: int,
    seed: int = DEFAULT_TUNING_SEED,
    space: Mapping[str, tuple[float, float]] = SEARCH_SPACE,
    workers: int = 1,
    ray_address: str | None = None,
    report_n: int = 0,
    report_seed: int = 0,
    evaluate: Evaluator = run_trial,
    progress: Callable[[int, TrialResult], None] | None = None,
) -> TuneResult:
    """Search `space` with `budget` trials of `n` shots of `suite` at tuning seed `seed`."""
    import optuna

    from goalie.sim.session import load_world

    if budget <= 0:
        raise TuneError(f"--budget must be positive, got {budget}")
    if n <= 0:
        raise TuneError(f"--n must be positive, got {n}")
    if seed not in TUNING_SEEDS:
        raise TuneError(
            f"tuning seed {seed} outside the tuning seeds [{TUNING_SEEDS.start}, "
            f"{TUNING_SEEDS.stop}) (the report seeds are [{REPORT_SEEDS.start}, "
            f"{REPORT_SEEDS.stop}))"
        )
    if report_n and report_seed not in REPORT_SEEDS:
        raise TuneError(
            f"report seed {report_seed} outside [{REPORT_SEEDS.start}, {REPORT_SEEDS.stop})"
        )
    space = parse_ranges([], space)
    world = load_world(spec.build())
    try:
        shots = make_suite(suite, world.field, n, seed, world.sim_params.ball_deceleration_m_s2)
    except KeyError as e:
        raise TuneError(str(e.args[0])) from None
    on_target = on_target_of(spec, shots)
    if not any(on_target):
        raise TuneError(
            f"suite '{suite}' has no on-target shot in {n} tuning shots: nothing to save, "
            "nothing to tune (tune on penalty, standard or hard)"
        )
    base = base_params(spec)
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    study = optuna.create_study(
        direction="maximize",
        sampler=optuna.samplers.TPESampler(seed=seed % 2**31, constant_liar=True),
    )
    study.enqueue_trial({k: min(max(base[k], lo), hi) for k, (lo, hi) in space.items()})
    dists: dict[str, optuna.distributions.BaseDistribution] = {
        k: optuna.distributions.FloatDistribution(
            lo, hi, step=1.0 if k.endswith(WHOLE_NUMBER_PARAMS) else None
        )
        for k, (lo, hi) in space.items()
    }
    trials: list[dict[str, Any]] = []
    batch = max(1, workers)
    t0 = time.perf_counter()
    done = 0
    ray_started = _connect_ray(ray_address, workers)
    try:
        while done < budget:
            k = min(batch, budget - done)
            asked = [study.ask(dists) for _ in range(k)]
            tasks = [
                TrialTask(tr.number, spec, tuple(sorted(tr.params.items())), tuple(shots))
                for tr in asked
            ]
            by_number = {tr.number: tr for tr in asked}
            results = sorted(_map(evaluate, tasks, workers, ray_address), key=lambda r: r.number)
            for r in results:
                tr = by_number[r.number]
                row: dict[str, Any] = {"number": r.number, "params": dict(tr.params)}
                if r.error is not None:
                    study.tell(tr, state=optuna.trial.TrialState.FAIL)
                    row.update(state="failed", error=r.error)
                else:
                    sc = score(r.summaries, on_target)
                    study.tell(tr, sc["score"])
                    row.update(state="complete", **sc)
                row["wall_s"] = round(r.wall_s, 3)
                trials.append(row)
                done += 1
                if progress is not None:
                    progress(done, r)
    finally:
        _POOL.close()
        if ray_started:
            import ray

            ray.shutdown()
    wall = time.perf_counter() - t0
    complete = [t for t in trials if t["state"] == "complete"]
    if not complete:
        raise TuneError(f"every trial failed (first error: {trials[0].get('error')})")
    best = max(complete, key=lambda t: (t["score"], -t["number"]))
    params = dict(base)
    params.update(best["params"])
    report: dict[str, Any] = {
        "policy": "ours",
        "suite": suite,
        "tier": "features",
        "budget": budget,
        "n_per_trial": n,
        "tuning_seed": seed,
        "tuning_seeds": [TUNING_SEEDS.start, TUNING_SEEDS.stop],
        "report_seeds": [REPORT_SEEDS.start, REPORT_SEEDS.stop],
        "on_target": sum(on_target),
        "space": {k: list(v) for k, v in space.items()},
        "workers": "ray" if ray_address else workers,
        "wall_s": round(wall, 2),
        "trials_per_minute": round(60.0 * len(trials) / wall, 3) if wall > 0 else None,
        "failed": len(trials) - len(complete),
        "best": best,
        "untuned": base,
        "trials": trials,
    }
    if report_n > 0:
        report["report"] = evaluate_on_report(
            spec,
            suite,
            report_n,
            report_seed,
            {"untuned": base, "tuned": params},
            workers,
            ray_address,
            evaluate,
        )
    return TuneResult(params, report)


def evaluate_on_report(
    spec: SettingsSpec,
    suite: str,
    n: int,
    seed: int,
    candidates: Mapping[str, Mapping[str, float]],
    workers: int = 1,
    ray_address: str | None = None,
    evaluate: Evaluator = run_trial,
) -> dict[str, Any]:
    """Each candidate parameter set's score on `n` shots of report seed `seed`."""
    from goalie.sim.session import load_world

    world = load_world(spec.build())
    shots = make_suite(suite, world.field, n, seed, world.sim_params.ball_deceleration_m_s2)
    on_target = on_target_of(spec, shots)
    names = list(candidates)
    # Split each candidate's shots into `workers` chunks so both run in parallel.
    chunks = max(1, workers)
    tasks = []
    for ci, name in enumerate(names):
        items = tuple(sorted(candidates[name].items()))
        for j in range(chunks):
            part = tuple(shots[j::chunks])
            tasks.append(TrialTask(ci * chunks + j, spec, items, part))
    results = {r.number: r for r in _map(evaluate, tasks, workers, ray_address)}
    _POOL.close()
    out: dict[str, Any] = {"seed": seed, "n": n}
    for ci, name in enumerate(names):
        summ: list[EpisodeSummary] = []
        for j in range(chunks):
            r = results[ci * chunks + j]
            if r.error is not None:
                raise TuneError(f"report run of '{name}' failed: {r.error}")
            for s in r.summaries:  # back to the suite's shot numbers
                summ.append(
                    EpisodeSummary(
                        j + s.index * chunks,
                        s.policy,
                        s.outcome,
                        s.touched,
                        s.kick_time_s,
                        s.motions,
                    )
                )
        out[name] = score(summ, on_target)
    return out


def write_toml(result: TuneResult, path: Path) -> list[Path]:
    """The parameters as a `policy_ours.toml` (its header: the tuning in brief) and the full
    report beside it as `<stem>.report.json`."""
    from goalie.behavior.policies.ours import OursParams
    from goalie.output import write_json

    r = result.report
    b = r["best"]
    lines = [
        "# Defence policy `ours`, tuned by `goalie tune` (behavior/policies/ours.py).",
        f"# suite {r['suite']}, {r['budget']} trials of {r['n_per_trial']} shots, tuning seed "
        f"{r['tuning_seed']} (tuning seeds [{r['tuning_seeds'][0]}, {r['tuning_seeds'][1]}), "
        f"report seeds [{r['report_seeds'][0]}, {r['report_seeds'][1]}))",
        f"# best trial {b['number']}: score {b['score']:.4f}, save rate {b['save_rate']:.4f}, "
        f"false-dive rate {b['false_dive_rate']:.4f}; {r['failed']} failed trials; "
        f"report: {path.with_suffix('.report.json').name}",
    ]
    if "report" in r:
        rep = r["report"]
        lines.append(
            f"# report seed {rep['seed']}, n {rep['n']}: untuned score "
            f"{rep['untuned']['score']:.4f}, tuned {rep['tuned']['score']:.4f}"
        )
    for f in fields(OursParams):
        lines.append(f"{f.name} = {result.params[f.name]!r}")
    text = "\n".join(lines) + "\n"
    # What is written must load back as the policy's parameters.
    from goalie.config.loader import parse_dataclass

    parse_dataclass(OursParams, tomllib.loads(text), str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    rp = path.with_suffix(".report.json")
    write_json(rp, r)
    return [path, rp]
