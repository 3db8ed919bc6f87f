"""A local Ray cluster that stays on loopback (`--ray local`, the determinism tests).

Ray 2.x registers a local cluster on the machine's interface address: `ray.init()` picks the
address the default route leaves from, and even `ray.init(_node_ip_address="127.0.0.1")` is
rewritten to it (`ray._private.services.resolve_ip_for_localhost` replaces a loopback address
by `get_node_ip_address()`). The one switch that keeps the node, its GCS and raylet on
127.0.0.1 is Ray's own "no cluster" mode: `RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0` (the default on
Windows and macOS, which use it to avoid firewall prompts), under which `get_node_ip_address()`
returns the loopback address. It is read when `ray._private.ray_constants` is imported, so it is
set in the environment (for every process Ray starts) and in the already imported module."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

A = TypeVar("A")
R = TypeVar("R")

LOOPBACK = "127.0.0.1"
NO_CLUSTER_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"


def init_local_ray(num_cpus: int, env_vars: dict[str, str] | None = None) -> Any:
    """Start a local Ray cluster bound to 127.0.0.1 and connect to it (returns Ray's context)."""
    os.environ[NO_CLUSTER_ENV] = "0"
    import ray
    from ray._private import ray_constants

    ray_constants.ENABLE_RAY_CLUSTER = False
    kwargs: dict[str, Any] = {}
    if env_vars:
        kwargs["runtime_env"] = {"env_vars": env_vars}
    return ray.init(
        num_cpus=num_cpus,
        include_dashboard=False,
        log_to_driver=False,
        _node_ip_address=LOOPBACK,
        **kwargs,
    )


def node_addresses() -> list[str]:
    """The addresses the connected cluster's nodes registered with."""
    import ray

    nodes: Any = ray.nodes  # untyped in Ray
    return [str(n["NodeManagerAddress"]) for n in nodes()]


def ray_map(
    fn: Callable[[A], R],
    items: Sequence[A],
    address: str,
    num_cpus: int,
    env_vars: dict[str, str],
) -> Iterator[R]:
    """`fn` over `items` as Ray tasks, results in the order they finish. Runs on the cluster
    this process is connected to, else on one connected for the run and shut down after:
    `address` "local" starts one on loopback (`init_local_ray`), anything else is joined.
    `fn` must be a module-level function (Ray pickles it by reference)."""
    import ray

    started = False
    if not ray.is_initialized():
        if address == "local":
            init_local_ray(num_cpus, env_vars)
        else:
            ray.init(address=address, log_to_driver=False, runtime_env={"env_vars": env_vars})
        started = True
    try:
        remote = ray.remote(num_cpus=1)(fn)
        pending = [remote.remote(x) for x in items]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            for ref in done:
                out: R = ray.get(ref)
                yield out
    finally:
        if started:
            ray.shutdown()
