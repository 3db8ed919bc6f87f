"""A team's own policy, loaded by `package.module:Class` (`--policy` of `goalie bench shots`,
`agent.policy` in the configuration), guarded so that one bad cycle cannot stop a benchmark.

The class implements `goalie.behavior.defence_policy.DefencePolicy`. It is built as
`Class.from_settings(settings, field)` when it has that classmethod, else `Class()`. Loading
errors (no such module or class, not a class, missing `decide`/`reset`, a constructor that
raises) are a `PolicyLoadError` naming the policy. At run time `GuardedPolicy` turns an
exception or a return value that is not a valid `DefenceDecision` into "none" for that cycle
and records it (`episode_errors`, reset per episode): the benchmark counts the episode as an
error of that policy and goes on."""

from __future__ import annotations

import importlib
import math
import sys
from pathlib import Path
from typing import Any, get_args

from goalie.behavior.defence_policy import DefenceInputs, DefencePolicy
from goalie.config import Settings
from goalie.geometry.field import FieldGeometry
from goalie.representations.behavior import DefenceAction, DefenceDecision

ACTIONS = frozenset(get_args(DefenceAction))


class PolicyLoadError(ValueError):
    """The plug-in cannot be loaded or does not implement the interface (one line)."""


def is_plugin_name(name: str) -> bool:
    return ":" in name


def load_plugin(spec: str, settings: Settings, field: FieldGeometry) -> GuardedPolicy:
    mod_name, _, cls_name = spec.partition(":")
    if not mod_name or not cls_name:
        raise PolicyLoadError(f"policy '{spec}': expected package.module:Class")
    # The current directory is importable, as for `python -m` (a team's examples/ folder).
    cwd = str(Path.cwd())
    if cwd not in sys.path:
        sys.path.append(cwd)
    try:
        module = importlib.import_module(mod_name)
    except Exception as e:
        raise PolicyLoadError(
            f"policy '{spec}': cannot import '{mod_name}': {type(e).__name__}: {e}"
        ) from None
    cls = getattr(module, cls_name, None)
    if cls is None:
        raise PolicyLoadError(f"policy '{spec}': module '{mod_name}' has no '{cls_name}'")
    if not isinstance(cls, type):
        raise PolicyLoadError(f"policy '{spec}': '{cls_name}' is not a class")
    missing = [m for m in ("decide", "reset") if not callable(getattr(cls, m, None))]
    if missing:
        raise PolicyLoadError(
            f"policy '{spec}': '{cls_name}' does not implement DefencePolicy "
            f"(no {', '.join(missing)} method)"
        )
    try:
        factory = getattr(cls, "from_settings", None)
        inner = factory(settings, field) if callable(factory) else cls()
    except Exception as e:
        raise PolicyLoadError(
            f"policy '{spec}': constructing it raised {type(e).__name__}: {e}"
        ) from None
    return GuardedPolicy(inner, spec)


def check_decision(d: Any) -> str:
    """'' when `d` is a valid decision, else what is wrong with it."""
    if not isinstance(d, DefenceDecision):
        return f"returned {type(d).__name__}, not a DefenceDecision"
    if d.action not in ACTIONS:
        return f"returned the unknown action {d.action!r}"
    ty, tx = d.target_y_m, d.target_x_m
    if not isinstance(ty, (int, float)) or not isinstance(tx, (int, float)):
        return "returned a non-numeric target"
    if d.action in ("sidestep", "walk_intercept") and not math.isfinite(ty):
        return f"returned a walk with target_y_m {ty}"
    return ""


class GuardedPolicy:
    """A plug-in behind a guard: exceptions and garbage become "none" and are recorded."""

    def __init__(self, inner: DefencePolicy, spec: str) -> None:
        self.inner = inner
        self.name = spec
        self.episode_errors: list[str] = []

    def reset(self) -> None:
        self.episode_errors = []
        try:
            self.inner.reset()
        except Exception as e:
            self.episode_errors.append(f"reset raised {type(e).__name__}: {e}")

    def decide(self, inputs: DefenceInputs) -> DefenceDecision:
        try:
            d = self.inner.decide(inputs)
        except Exception as e:
            self.episode_errors.append(f"decide raised {type(e).__name__}: {e}")
            return DefenceDecision("none", reason="plug-in raised")
        why = check_decision(d)
        if why:
            self.episode_errors.append(why)
            return DefenceDecision("none", reason="plug-in returned garbage")
        return d
