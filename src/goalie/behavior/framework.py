"""A small hierarchical state machine after CABSL (B-Human's C-based agent behaviour
specification language) and the thesis's §5.1: behaviour is made of *options* (the thesis's
components); an option is a set of *states*, exactly one of which is active; each state has an
*action* (what it does every cycle it is active) and *transitions*, Boolean predicates written
apart from the actions, that pick the next state. An action may *call* sub-options, which are
then active for that cycle, and run *skills* (named leaf behaviours). Every cycle the engine
records the activation trace option -> state -> ... -> skill.

Semantics (as CABSL):
- transitions are evaluated before the action, in the order given, first true wins; an option's
  `common` transitions are tried before the active state's own;
- an option that was not executed in the previous cycle starts again in its initial state;
- `state_time_s` / `option_time_s` count from the entry into the state / the option's activation;
- a state marked `target` means the option reached its goal; the caller sees it as
  `Activation.call(...) -> True` and, next cycle, through `Timing.sub_done`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

from goalie.fast_init import fast_init

C = TypeVar("C")


@fast_init
@dataclass(frozen=True)
class Timing:
    """What a transition predicate may know besides the context."""

    state_time_s: float
    """Seconds since the active state was entered."""
    option_time_s: float
    """Seconds since the option was activated."""
    sub_done: bool
    """The last sub-option called by this state (previous cycle) was in a target state."""


Predicate = Callable[[C, Timing], bool]


@dataclass(frozen=True)
class Transition(Generic[C]):
    """Go to `target` when `when(context, timing)` is true. `name` is the thesis's label
    (goalFound, ballNear, ...)."""

    name: str
    when: Predicate[C]
    target: str


@dataclass(frozen=True)
class State(Generic[C]):
    """One state of an option."""

    name: str
    action: Callable[[C, Activation[C]], None]
    transitions: tuple[Transition[C], ...] = ()
    target: bool = False
    """Reaching this state means the option achieved its goal."""


@fast_init
@dataclass(frozen=True)
class ActivationRecord:
    """One line of the activation trace: an option's active state or a skill, with depth."""

    depth: int
    kind: str
    """'option' or 'skill'."""
    name: str
    """Option or skill name."""
    state: str = ""
    """Active state (options only)."""
    state_time_s: float = 0.0
    option_time_s: float = 0.0
    transition: str = ""
    """The transition taken this cycle into `state`, '' if none."""


class Option(Generic[C]):
    """A component of the behaviour: states, one active at a time."""

    def __init__(
        self,
        name: str,
        states: Sequence[State[C]],
        initial: str,
        common: Sequence[Transition[C]] = (),
    ) -> None:
        self.name = name
        self.states = {s.name: s for s in states}
        if len(self.states) != len(states):
            raise ValueError(f"option {name}: duplicate state names")
        if initial not in self.states:
            raise ValueError(f"option {name}: unknown initial state {initial}")
        for s in (*states, None):
            trans = common if s is None else s.transitions
            for t in trans:
                if t.target not in self.states:
                    raise ValueError(f"option {name}: transition {t.name} to unknown {t.target}")
        self.initial = initial
        self.common = tuple(common)
        self.reset()

    def reset(self) -> None:
        self.active = self.initial
        self.state_start_s = 0.0
        self.option_start_s = 0.0
        self.last_cycle = -2
        self.sub_done = False

    @property
    def done(self) -> bool:
        """The active state is a target state."""
        return self.states[self.active].target


class Activation(Generic[C]):
    """Handed to a state's action: call sub-options, record skills, read the timing."""

    def __init__(self, engine: Engine[C], option: Option[C], depth: int, timing: Timing) -> None:
        self._engine = engine
        self._option = option
        self._depth = depth
        self.timing = timing

    @property
    def state_time_s(self) -> float:
        return self.timing.state_time_s

    @property
    def option_time_s(self) -> float:
        return self.timing.option_time_s

    def call(self, option: Option[C]) -> bool:
        """Run `option` as a sub-option this cycle; True if it is (now) in a target state."""
        done = self._engine.run_option(option, self._depth + 1)
        self._option.sub_done = done
        return done

    def skill(self, name: str) -> None:
        """Record that the skill `name` ran (the leaf of the trace)."""
        self._engine.record(ActivationRecord(self._depth + 1, "skill", name))


class Engine(Generic[C]):
    """Runs a root option once per cycle over a context and keeps the activation trace."""

    def __init__(self, root: Option[C]) -> None:
        self.root = root
        self.cycle = 0
        self.time_s = 0.0
        self.context: C | None = None
        self.trace: list[ActivationRecord] = []
        self._options: list[Option[C]] = []

    def reset(self) -> None:
        for o in self._options:
            o.reset()
        self.root.reset()
        self.cycle = 0
        self.trace = []

    def execute(self, context: C, time_s: float) -> tuple[ActivationRecord, ...]:
        """One cycle: evaluate transitions and actions from the root down."""
        self.cycle += 1
        self.time_s = time_s
        self.context = context
        self.trace = []
        self.run_option(self.root, 0)
        return tuple(self.trace)

    def record(self, rec: ActivationRecord) -> None:
        self.trace.append(rec)

    def run_option(self, option: Option[C], depth: int) -> bool:
        if option not in self._options:
            self._options.append(option)
        ctx = self.context
        assert ctx is not None
        t = self.time_s
        if option.last_cycle != self.cycle - 1 and option.last_cycle != self.cycle:
            option.active = option.initial
            option.state_start_s = t
            option.option_start_s = t
            option.sub_done = False
        option.last_cycle = self.cycle
        timing = Timing(t - option.state_start_s, t - option.option_start_s, option.sub_done)
        taken = ""
        changed = False
        state = option.states[option.active]
        for tr in (*option.common, *state.transitions):
            if tr.target != option.active and tr.when(ctx, timing):
                option.active = tr.target
                option.state_start_s = t
                option.sub_done = False
                taken = tr.name
                changed = True
                break
        state = option.states[option.active]
        if changed:  # the state and its start time changed
            timing = Timing(t - option.state_start_s, t - option.option_start_s, option.sub_done)
        self.record(
            ActivationRecord(
                depth,
                "option",
                option.name,
                state.name,
                timing.state_time_s,
                timing.option_time_s,
                taken,
            )
        )
        option.sub_done = False
        state.action(ctx, Activation(self, option, depth, timing))
        return option.done


def trace_strings(trace: Sequence[ActivationRecord]) -> tuple[str, ...]:
    """The trace as `Option:State` and `skill` strings, outermost first."""
    return tuple(f"{r.name}:{r.state}" if r.kind == "option" else r.name for r in trace)
