"""Copies of a running episode (`sim.episode.Episode`) to go on with later, each as if it had
run alone from the start: the benchmark's shared runner (`goalie.bench.shared`) forks an
episode where the policies' decisions part.

A fork is a deep copy of the episode's Python state (agent, policies, random generators,
referee, port, the episode loop's quantities) plus a copy of MuJoCo's `MjData`. What cannot or
need not be copied is shared by the forks: MuJoCo's objects (the model, the data and every
array viewing the data's memory: a fork writes its copies of the model's arrays and of the
data back into the one live `MjModel` and `MjData` before it runs, so the views stay right;
the dynamic body changes its servos' gains in the model), sockets (the built-in GameController's; a
fork drains them before it runs: a lost packet never changes an episode, see `net.builtin`),
numba's dispatchers, modules and classes. Functions with a closure are copied with their
cells, so that a closure over a mutable object (a behaviour option's sub-option) refers to the
fork's copy of it. Branches run one at a time in one process."""

from __future__ import annotations

import copy
import ctypes
import dataclasses
import enum
import inspect
import socket
import types
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

from goalie.net.sockets import drain

_ATOMIC = (int, float, complex, bool, str, bytes, type(None), range, type)
_SHARED_MODULES = ("mujoco", "numba", "_thread", "threading", "socket", "ctypes")


def _shared_type(obj: object) -> bool:
    if isinstance(obj, socket.socket | types.ModuleType):
        return True
    mod = type(obj).__module__ or ""
    return mod.split(".")[0] in _SHARED_MODULES


def _data_ranges(data: Any) -> list[tuple[int, int]]:
    """The address ranges of every array of an `MjData`."""
    out = []
    for name in dir(data):
        if name.startswith("_"):
            continue
        try:
            v = getattr(data, name)
        except Exception:  # some accessors need arguments or raise
            continue
        if isinstance(v, np.ndarray) and v.nbytes:
            p = v.__array_interface__["data"][0]
            out.append((p, p + v.nbytes))
    return out


_SPANS: dict[int, tuple[Any, int, int]] = {}


def _span(obj: Any) -> tuple[int, int]:
    """The address range holding every array of an `MjModel` or `MjData` (MuJoCo allocates
    each one's arrays in one buffer). A model's: what a body changes during an episode (the
    servos' gains and limits at a stiffness, the joints' damping) is in there."""
    hit = _SPANS.get(id(obj))
    if hit is None or hit[0] is not obj:
        r = _data_ranges(obj)
        hit = _SPANS[id(obj)] = (obj, min(a for a, _ in r), max(b for _, b in r))
    return hit[1], hit[2]


def _memory(start: int, end: int) -> np.ndarray:
    return np.ctypeslib.as_array((ctypes.c_uint8 * (end - start)).from_address(start))


_IMMUTABLE: dict[int, tuple[object, bool]] = {}
"""Objects found (deeply) immutable or not, by id, with the object (its id stays taken)."""
_IMMUTABLE_MAX = 200_000
"""The cache starts over beyond this many entries (the objects of past episodes pile up)."""


def _immutable(o: object) -> bool:
    """`o` cannot change: an atomic value, a function without a closure, an enum member, or a
    tuple, frozenset or frozen dataclass of such (what it caches in its `__dict__` included).
    A fork shares it instead of copying it (most of an episode's objects by count: geometry,
    parameters, keyframes)."""
    if isinstance(o, (*_ATOMIC, enum.Enum)):
        return True
    hit = _IMMUTABLE.get(id(o))
    if hit is not None and hit[0] is o:
        return hit[1]
    if isinstance(o, types.FunctionType):
        ok = not o.__closure__
    elif isinstance(o, tuple | frozenset):
        ok = all(_immutable(x) for x in o)
    elif dataclasses.is_dataclass(o) and getattr(type(o), "__dataclass_params__").frozen:  # noqa: B009
        d = getattr(o, "__dict__", None)
        vals = list(d.values()) if d is not None else []
        for cls in inspect.getmro(type(o)):
            slots: tuple[str, ...] = getattr(cls, "__slots__", ())
            vals += [getattr(o, s) for s in slots if hasattr(o, s)]
        ok = all(_immutable(x) for x in vals)
    else:
        ok = False
    if len(_IMMUTABLE) >= _IMMUTABLE_MAX:
        _IMMUTABLE.clear()
    _IMMUTABLE[id(o)] = (o, ok)
    return ok


@dataclass
class _Walk:
    shared: dict[int, object]
    closures: list[types.FunctionType]
    sockets: list[socket.socket]
    datas: list[Any]


def _walk(root: object, data: Any) -> _Walk:
    """Every object reachable from `root` that a fork must share, and the functions with a
    closure (copied with their cells)."""
    lo, hi = _span(data)
    w = _Walk({id(data): data}, [], [], [data])
    seen: set[int] = set()
    stack: list[object] = [root]
    while stack:
        o = stack.pop()
        if id(o) in seen or isinstance(o, _ATOMIC):
            continue
        seen.add(id(o))
        if _immutable(o):
            w.shared[id(o)] = o
            continue
        if _shared_type(o):
            w.shared[id(o)] = o
            if isinstance(o, socket.socket):
                w.sockets.append(o)
            continue
        if isinstance(o, np.ndarray):
            p = o.__array_interface__["data"][0]
            if lo <= p < hi:
                w.shared[id(o)] = o  # a view of the live MjData
            elif o.dtype == object:
                stack.extend(o.ravel().tolist())
            continue
        if isinstance(o, types.FunctionType):
            if o.__closure__:
                w.closures.append(o)
                stack.extend(c.cell_contents for c in o.__closure__)
            continue
        if isinstance(o, types.MethodType):
            stack.append(o.__self__)
            continue
        if isinstance(o, types.BuiltinFunctionType | types.CodeType):
            continue
        if isinstance(o, dict):
            stack.extend(o.keys())
            stack.extend(o.values())
            continue
        if isinstance(o, list | tuple | set | frozenset):
            stack.extend(o)
            continue
        d = getattr(o, "__dict__", None)
        if d is not None:
            stack.extend(d.values())
        for cls in type(o).__mro__:
            for s in getattr(cls, "__slots__", ()):
                if hasattr(o, s):
                    stack.append(getattr(o, s))
    return w


def _function_shell(f: types.FunctionType) -> types.FunctionType:
    """`f` with new, empty cells (filled by `fork` once every copied function exists: closures
    may refer to each other)."""
    assert f.__closure__ is not None
    cells = tuple(types.CellType() for _ in f.__closure__)
    g = types.FunctionType(f.__code__, f.__globals__, f.__name__, f.__defaults__, cells)
    g.__kwdefaults__ = f.__kwdefaults__
    g.__dict__.update(f.__dict__)
    return g


@dataclass
class Fork:
    """A copy of something that runs on the live `MjData` (`root`: an episode, with whatever
    else travels with it), to go on with after `activate`."""

    root: Any
    data: Any
    """The live `MjData` (shared)."""
    model: Any
    saved: Any
    """This fork's copy of the data."""
    saved_model: np.ndarray
    """This fork's copy of the model's arrays."""
    sockets: list[socket.socket]

    def activate(self) -> Any:
        """Put this fork's MuJoCo state into the live model and data (and empty the shared
        sockets); returns `root`."""
        a, b = _span(self.model)
        _memory(a, b)[:] = self.saved_model
        mujoco.mj_copyData(self.data, self.model, self.saved)
        for s in self.sockets:
            drain(s, 1 << 16)
        return self.root


def fork(root: Any, model: Any, data: Any) -> Fork:
    """A fork of `root` (any object graph running on `data` of `model`): its Python state
    deep-copied, sharing what `_walk` says, with a copy of `data`."""
    w = _walk(root, data)
    memo: dict[int, Any] = dict(w.shared)
    memo[id(model)] = model
    shells = [(f, _function_shell(f)) for f in w.closures]
    memo.update((id(f), g) for f, g in shells)
    for f, g in shells:
        assert f.__closure__ is not None and g.__closure__ is not None
        for old, new in zip(f.__closure__, g.__closure__, strict=True):
            new.cell_contents = copy.deepcopy(old.cell_contents, memo)
    copied = copy.deepcopy(root, memo)
    saved = mujoco.MjData(model)
    mujoco.mj_copyData(saved, model, data)
    a, b = _span(model)
    return Fork(copied, data, model, saved, _memory(a, b).copy(), w.sockets)


__all__ = ["Fork", "fork"]
