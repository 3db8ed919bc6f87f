"""The cognition cycle assembled from its stages' declarations (DESIGN.md, "The cycle").

Each stage declares a `Contract` (the representations it requires and provides, by name, and
its parameter section); `assemble` orders the stages so that every representation is provided
before it is read, and refuses a cycle in which a required representation has no provider or
one is provided twice. `run` executes one cycle over a `Representations` table that holds, by
name, every representation of the cycle (for logs and traces). Which provider runs for a
representation is configuration (`agent.toml`'s `[providers]`), not code."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from goalie.config import ConfigError
from goalie.module import Contract


class CycleError(ConfigError):
    """The stages do not make a cycle: a representation without provider, or with two."""


Representations = dict[str, Any]
"""One cycle's representations by name (the cycle's inputs, then what each stage provided)."""


@dataclass(frozen=True)
class Stage:
    """One step of the cycle: `run(owner, table)` reads its required representations (a table
    holding only those) and returns its provided ones, in the order its contract names them.
    `owner` is the object whose modules the stage runs (the `Agent`), passed in rather than
    bound, so that the owner holds no reference cycle through its stages."""

    name: str
    contract: Contract
    run: Callable[[Any, Mapping[str, Any]], tuple[Any, ...]]


def assemble(stages: Sequence[Stage], inputs: Iterable[str]) -> tuple[Stage, ...]:
    """The stages in an order where each runs after the providers of what it requires (the
    given order where that holds). `inputs` are the representations the cycle starts with."""
    given = tuple(inputs)
    provider: dict[str, str] = {name: "the cycle's inputs" for name in given}
    for st in stages:
        for rep in st.contract.provides:
            if rep in provider:
                raise CycleError(
                    f"cycle: representation '{rep}' is provided by both {provider[rep]} "
                    f"and stage '{st.name}'"
                )
            provider[rep] = f"stage '{st.name}'"
    for st in stages:
        for rep in st.contract.requires:
            if rep not in provider:
                raise CycleError(
                    f"cycle: stage '{st.name}' requires '{rep}', which no stage provides"
                )
    ordered: list[Stage] = []
    ready = set(given)
    pending = list(stages)
    while pending:
        nxt = next((s for s in pending if all(r in ready for r in s.contract.requires)), None)
        if nxt is None:
            names = ", ".join(s.name for s in pending)
            raise CycleError(f"cycle: stages {names} require each other's representations")
        pending.remove(nxt)
        ordered.append(nxt)
        ready.update(nxt.contract.provides)
    return tuple(ordered)


def run(stages: Sequence[Stage], reps: Representations, owner: Any = None) -> Representations:
    """One cycle: each stage in order, over `reps` (filled in place and returned)."""
    for st in stages:
        c = st.contract
        out = st.run(owner, {name: reps[name] for name in c.requires})
        if len(out) != len(c.provides):
            raise RuntimeError(
                f"stage '{st.name}' returned {len(out)} values for {len(c.provides)} provided"
            )
        for name, value in zip(c.provides, out, strict=True):
            reps[name] = value
    return reps
