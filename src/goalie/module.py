"""The module contract (B-Human's MODULE / HULKs' cycle context): declared inputs, outputs and
parameters, and a counter of dropped bad input (DESIGN.md, conventions 4 and 10)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass
from typing import ClassVar, Generic, Self, TypeVar

from goalie.config import Settings

InT = TypeVar("InT")
OutT = TypeVar("OutT")
ParT = TypeVar("ParT")


@dataclass(frozen=True)
class Contract:
    """What a stage of the cycle reads and writes, by representation name (B-Human's REQUIRES /
    PROVIDES), and the section of its parameters (`config/<params>.toml`; '' for none). The
    cycle is assembled from these (`goalie.cycle`)."""

    requires: tuple[str, ...]
    provides: tuple[str, ...]
    params: str = ""


class Module(Generic[InT, OutT, ParT]):
    """A stage of the cycle. Subclasses set `NAME` (its TOML file `config/<NAME>.toml`) and
    implement `step`. Bad input is dropped with `self.reject(reason)`, never raised."""

    NAME: ClassVar[str]
    Params: ClassVar[type]

    def __init__(self, params: ParT) -> None:
        self.params = params
        self.rejected: Counter[str] = Counter()

    @classmethod
    def from_settings(cls, settings: Settings) -> Self:
        return cls(settings.load(cls.Params, cls.NAME))

    def reject(self, reason: str, n: int = 1) -> None:
        """Count a piece of input dropped for `reason`."""
        self.rejected[reason] += n

    def reset(self) -> None:
        """Forget state between episodes."""

    def step(self, inputs: InT) -> OutT:
        raise NotImplementedError
