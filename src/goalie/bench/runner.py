"""Runs benchmark episodes inline, in worker processes or as Ray tasks. Each episode is fully
determined by its task (settings, policy, tier, shot), so every backend gives the same results."""

from __future__ import annotations

import atexit
import ctypes
import gc
import multiprocessing as mp
import os
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import Any

from goalie.bench.metrics import EpisodeSummary
from goalie.config import Settings
from goalie.sim.shots import ShotSpec


@dataclass(frozen=True)
class SettingsSpec:
    """Picklable description of `Settings`: profiles and `--set` overrides."""

    robot: str | None = None
    scenario: str | None = None
    overrides: tuple[str, ...] = ()

    def build(self, extra: Sequence[str] = ()) -> Settings:
        s = Settings(robot=self.robot, scenario=self.scenario)
        for o in (*self.overrides, *extra):
            s.add_override(o)
        return s


@dataclass(frozen=True)
class EpisodeTask:
    settings: SettingsSpec
    policy: str | None
    """None: the shot without a keeper (to find whether it is on target)."""
    tier: str
    """'features' (oracle percepts) or 'pixels' (rendered images through the vision)."""
    shot: ShotSpec
    index: int
    shared: tuple[str, ...] = ()
    """Several policies' episodes of the shot through one shared trunk (`bench/shared.py`):
    then `policy` is the first of them and the task gives one record per policy."""


@dataclass
class EpisodeRecord:
    """An episode's summary plus the tracks the report draws."""

    summary: EpisodeSummary
    ball_track: list[tuple[float, float, float]] = field(default_factory=list)
    keeper_track: list[tuple[float, float, float]] = field(default_factory=list)
    predicted_crossing: list[tuple[float, float]] = field(default_factory=list)
    sim_time_s: float = 0.0


_SESSIONS: dict[tuple[Any, ...], Any] = {}
HINDSIGHT = "hindsight"
"""The upper bound (bench/hindsight.py): not a policy the agent runs, a search per shot."""
HINDSIGHT_CAUSAL = "hindsight_causal"
"""The same search with no motion before a reacting keeper could act (bench/hindsight.py)."""
HINDSIGHT_POLICIES = (HINDSIGHT, HINDSIGHT_CAUSAL)


def _close_sessions() -> None:
    """Close the cached sessions before the interpreter tears its modules down: a renderer
    freed after that finds OSMesa's module gone and prints errors at exit."""
    for s in _SESSIONS.values():
        (s[1] if isinstance(s, tuple) else s).close()
    _SESSIONS.clear()


atexit.register(_close_sessions)


def _session(task: EpisodeTask) -> Any:
    from goalie.sim.session import KeeperSession, load_world
    from goalie.sim.simulator import Simulator

    key = (task.settings, task.policy, task.tier, task.shared)
    if key not in _SESSIONS:
        # hindsight re-simulates a standing keeper's episode (bench/hindsight.py)
        policy = "stand" if task.policy in HINDSIGHT_POLICIES else task.policy
        extra = [f'agent.policy="{policy}"'] if policy else []
        world = load_world(task.settings.build(extra))
        if task.policy is None:
            _SESSIONS[key] = (
                world,
                Simulator(world.field, world.robot, world.sim_params, False, world.world_params),
            )
        else:
            _SESSIONS[key] = KeeperSession(world)
        # Everything built so far lives as long as the process: the cyclic garbage collector
        # need not scan it again and again during the episodes.
        gc.freeze()
    return _SESSIONS[key]


def run_task(task: EpisodeTask) -> EpisodeRecord:
    """Run one episode in this process (sessions are cached per process)."""
    from goalie.sim.episode import run_episode

    assert not task.shared, "a shared task gives several records: run_task_records"
    s = _session(task)
    if task.policy is None:
        _, sim = s
        r = run_episode(sim, None, task.shot, render=False)
        name = "none"
    else:
        if task.policy in HINDSIGHT_POLICIES:
            from goalie.bench.hindsight import hindsight_episode

            r = hindsight_episode(task.shot, s, causal=task.policy == HINDSIGHT_CAUSAL)
        else:
            r = s.run(task.shot, render=task.tier == "pixels")
        name = task.policy
    errors = getattr(s, "agent", None) and getattr(s.agent.policy, "episode_errors", None)
    error = f"{errors[0]} ({len(errors)} cycles)" if errors else ""
    return _record(task.index, name, r, error)


def _record(index: int, name: str, r: Any, error: str = "") -> EpisodeRecord:
    summ = EpisodeSummary(index, name, r.outcome, r.touched, r.kick_time_s, tuple(r.motions), error)
    end = r.ball_track[-1][0] if r.ball_track else 0.0
    return EpisodeRecord(summ, r.ball_track, r.keeper_track, r.predicted_crossing, end)


_SHARED_POLICIES: dict[tuple[Any, ...], list[tuple[str, Any]]] = {}


def run_task_records(task: EpisodeTask) -> list[EpisodeRecord]:
    """A task's records: one, or one per policy of a shared task (in `task.shared`'s order)."""
    if not task.shared:
        return [run_task(task)]
    from goalie.behavior.policies import make_policy
    from goalie.bench.shared import run_shared

    s = _session(task)
    key = (task.settings, task.shared)
    if key not in _SHARED_POLICIES:
        # One object per policy, reused across shots like a session's policy (reset per shot).
        w = s.world
        _SHARED_POLICIES[key] = [(p, make_policy(p, w.settings, w.field)) for p in task.shared]
    out = run_shared(s, _SHARED_POLICIES[key], task.shot)
    return [_record(task.index, p, out[p]) for p in task.shared]


def _run_indexed(item: tuple[int, EpisodeTask]) -> tuple[int, list[EpisodeRecord]]:
    return item[0], run_task_records(item[1])


def _run_chunk(items: list[tuple[int, EpisodeTask]]) -> list[tuple[int, list[EpisodeRecord]]]:
    return [_run_indexed(it) for it in items]


def _init_worker() -> None:
    os.environ.setdefault("MUJOCO_GL", "osmesa")


_INHERITED: list[dict[tuple[Any, ...], Any]] = []
"""A forked worker's copy of the parent's sessions, kept alive and never used: its sockets
(the built-in GameController's) are the parent's, and freeing it would close a renderer that
belongs to the parent."""


def _init_forked_worker() -> None:
    """A worker forked from the parent: own sessions, one BLAS thread (the parent's thread
    count came with the fork; `_ONE_THREAD` is read only when numpy is imported)."""
    _init_worker()
    if _SESSIONS:
        _INHERITED.append(dict(_SESSIONS))
        _SESSIONS.clear()
    _one_blas_thread()


def _one_blas_thread() -> None:
    """OpenBLAS in this process to one thread, if numpy's is found (else nothing)."""
    try:
        with open("/proc/self/maps") as f:
            libs = {line.split()[-1] for line in f if "openblas" in line.lower()}
    except OSError:
        return
    for path in libs:
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in ("scipy_openblas_set_num_threads64_", "openblas_set_num_threads64_"):
            fn = getattr(lib, name, None)
            if fn is not None:
                fn(1)
                return


_ONE_THREAD = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""One BLAS thread per worker: the workers already fill the cores, and idle BLAS threads spin.
Set in the environment the workers start with (BLAS reads it when numpy is imported, before
any initializer runs)."""


def _can_fork(tasks: Sequence[EpisodeTask]) -> bool:
    """Workers may be forked from this process (Linux, nothing rendered, no other thread that
    could hold a lock the child needs): they then start without importing the package again
    (about 1 s of each worker's start here, spawned)."""
    return (
        sys.platform == "linux"
        and threading.active_count() == 1
        and all(t.tier != "pixels" for t in tasks)
    )


def _chunks(tasks: Sequence[EpisodeTask], workers: int) -> list[list[tuple[int, EpisodeTask]]]:
    """The tasks as the messages to the workers: the keeper episodes first, a few per message
    in long runs (the parent's pickling then costs a third), the cheap no-keeper episodes
    (a tenth of a keeper's) last, so that the cores finish within a short episode of each
    other; the last few one by one."""
    items = sorted(enumerate(tasks), key=lambda it: it[1].policy is None)
    size = max(1, min(4, len(tasks) // (workers * 50)))
    if any(t.shared for t in tasks):
        size = 1  # a shared task is already several episodes
    tail = min(len(items), 2 * workers)
    head = items[: len(items) - tail]
    out = [head[i : i + size] for i in range(0, len(head), size)]
    return out + [[it] for it in items[len(items) - tail :]]


def iter_results(
    tasks: Sequence[EpisodeTask], workers: int = 1, ray_address: str | None = None
) -> Iterator[tuple[int, list[EpisodeRecord]]]:
    """Yield (task position, its records) as tasks finish, in any order."""
    if ray_address is not None:
        yield from _iter_ray(tasks, ray_address)
        return
    if workers <= 1:
        for i, t in enumerate(tasks):
            yield i, run_task_records(t)
        return
    if _can_fork(tasks):
        pool = mp.get_context("fork").Pool(workers, initializer=_init_forked_worker)
    else:
        pool = _spawn_pool(tasks, workers)
    with pool:
        for done in pool.imap_unordered(_run_chunk, _chunks(tasks, workers)):
            yield from done


def _spawn_pool(tasks: Sequence[EpisodeTask], workers: int) -> Any:
    env = dict(_ONE_THREAD)
    if all(t.tier != "pixels" for t in tasks):
        # Nothing to render: MuJoCo then starts without its GL back end (PyOpenGL's import
        # is about 0.1 s of each worker's start).
        env["MUJOCO_GL"] = "disable"
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)
    try:
        return mp.get_context("spawn").Pool(workers, initializer=_init_worker)
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def _iter_ray(
    tasks: Sequence[EpisodeTask], address: str
) -> Iterator[tuple[int, list[EpisodeRecord]]]:
    try:
        import ray  # noqa: F401
    except ImportError as e:
        raise RuntimeError("--ray needs the 'ray' package: pip install 'goalie[ray]'") from e
    from goalie.bench.ray_local import ray_map

    items = list(enumerate(tasks))
    yield from ray_map(_run_indexed, items, address, os.cpu_count() or 2, _ONE_THREAD)


def run_all(
    tasks: Sequence[EpisodeTask],
    workers: int = 1,
    ray_address: str | None = None,
    progress: Callable[[EpisodeRecord], None] | None = None,
) -> list[EpisodeRecord]:
    """Every task's records, in task order (a shared task's one per policy, in its order)."""
    out: list[list[EpisodeRecord] | None] = [None] * len(tasks)
    for i, recs in iter_results(tasks, workers, ray_address):
        out[i] = recs
        if progress is not None:
            for rec in recs:
                progress(rec)
    return [r for rs in out if rs is not None for r in rs]
