"""A cheaper `__init__` for the frozen dataclasses built thousands of times per episode (poses,
points, percepts, commands, the per-cycle representations).

A frozen dataclass's generated `__init__` sets each field through `object.__setattr__` (to get
past the frozen `__setattr__`); that costs about 0.4 us for a three-field class. This one writes
the fields directly (slot descriptors, or the instance dict), about half that. Everything else
(frozen assignment errors, equality, hashing, repr, pickling) stays the dataclass's own.

Use it above the dataclass decorator:

    @fast_init
    @dataclass(frozen=True, slots=True)
    class Pose2D: ...
"""

from __future__ import annotations

import dataclasses
from typing import Any, TypeVar

T = TypeVar("T")
_FACTORY = object()
"""Marks a field left to its default factory."""


def fast_init(cls: type[T]) -> type[T]:
    """Replace `cls.__init__` (a frozen dataclass's) with one that sets the fields directly.

    Supported: positional-or-keyword fields, with or without defaults or default factories.
    Classes with `__post_init__`, keyword-only or init=False fields raise TypeError (the
    generated `__init__` would not do what the dataclass's does)."""
    if not dataclasses.is_dataclass(cls) or not cls.__dataclass_params__.frozen:  # type: ignore[attr-defined]
        raise TypeError(f"fast_init: {cls.__name__} is not a frozen dataclass")
    if hasattr(cls, "__post_init__"):
        raise TypeError(f"fast_init: {cls.__name__} has __post_init__")
    fields = dataclasses.fields(cls)
    for f in fields:
        if not f.init or f.kw_only:
            raise TypeError(f"fast_init: {cls.__name__}.{f.name} is not a plain init field")
    slots = "__slots__" in cls.__dict__
    ns: dict[str, Any] = {"_FACTORY": _FACTORY}
    params: list[str] = []
    body: list[str] = []
    if not slots:
        body.append("    d = self.__dict__")
    for f in fields:
        name = f.name
        if f.default_factory is not dataclasses.MISSING:
            ns[f"_factory_{name}"] = f.default_factory
            params.append(f"{name}=_FACTORY")
            body.append(f"    if {name} is _FACTORY:\n        {name} = _factory_{name}()")
        elif f.default is dataclasses.MISSING:
            params.append(name)
        else:
            ns[f"_default_{name}"] = f.default
            params.append(f"{name}=_default_{name}")
        if slots:
            ns[f"_set_{name}"] = getattr(cls, name).__set__
            body.append(f"    _set_{name}(self, {name})")
        else:
            body.append(f"    d[{name!r}] = {name}")
    if not fields:
        body.append("    pass")
    src = f"def __init__(self, {', '.join(params)}):\n" + "\n".join(body) + "\n"
    exec(src, ns)
    init = ns["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__doc__ = cls.__init__.__doc__
    cls.__init__ = init  # type: ignore[method-assign]
    return cls
