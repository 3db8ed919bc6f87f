"""Frozen dataclasses <-> JSON values, exactly (floats round-trip through repr; NaN and inf as
the strings "nan", "inf", "-inf" so that the JSON stays standard), and a JSON schema for each,
for the log's channels."""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from functools import cache
from typing import Any, Literal, Union, get_args, get_origin, get_type_hints

import numpy as np

_SPECIAL = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def to_json(v: Any) -> Any:
    """A JSON value of a dataclass / tuple / number tree."""
    if dataclasses.is_dataclass(v) and not isinstance(v, type):
        return {f.name: to_json(getattr(v, f.name)) for f in dataclasses.fields(v)}
    if isinstance(v, bool) or v is None or isinstance(v, str | int):
        return v
    if isinstance(v, float):
        return v if math.isfinite(v) else ("nan" if math.isnan(v) else ("inf" if v > 0 else "-inf"))
    if isinstance(v, np.ndarray):
        return to_json(v.tolist())
    if isinstance(v, np.generic):
        return to_json(v.item())
    if isinstance(v, list | tuple):
        return [to_json(x) for x in v]
    if isinstance(v, dict):
        return {str(k): to_json(x) for k, x in v.items()}
    raise TypeError(f"cannot log a {type(v).__name__}")


@cache
def _hints(cls: type) -> dict[str, Any]:
    return get_type_hints(cls)


def from_json(tp: Any, v: Any) -> Any:
    """The value of type `tp` that `to_json` turned into `v` (TypeError/ValueError if it does not
    fit: a corrupt log)."""
    origin = get_origin(tp)
    if tp is Any:
        return v
    if origin is Union or origin is types.UnionType:
        args = get_args(tp)
        if v is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return from_json(a, v)
            except (TypeError, ValueError, KeyError) as e:
                errors.append(e)
        raise ValueError(f"no member of {tp} fits {v!r}")
    if origin is Literal:
        if v not in get_args(tp):
            raise ValueError(f"{v!r} not in {tp}")
        return v
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        if not isinstance(v, dict):
            raise TypeError(f"{tp.__name__}: expected an object")
        hints = _hints(tp)
        kw = {
            f.name: from_json(hints[f.name], v[f.name])
            for f in dataclasses.fields(tp)
            if f.name in v
        }
        return tp(**kw)
    if origin is tuple:
        args = get_args(tp)
        if not isinstance(v, list):
            raise TypeError("expected a list")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(from_json(args[0], x) for x in v)
        if len(args) != len(v):
            raise ValueError("tuple length")
        return tuple(from_json(a, x) for a, x in zip(args, v, strict=True))
    if origin is dict:
        _, va = get_args(tp)
        if not isinstance(v, dict):
            raise TypeError("expected an object")
        return {k: from_json(va, x) for k, x in v.items()}
    if tp is float:
        if isinstance(v, str) and v in _SPECIAL:
            return _SPECIAL[v]
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise TypeError("expected a number")
        return float(v)
    if tp is int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise TypeError("expected an integer")
        return v
    if tp is bool:
        if not isinstance(v, bool):
            raise TypeError("expected a boolean")
        return v
    if tp is str:
        if not isinstance(v, str):
            raise TypeError("expected a string")
        return v
    raise TypeError(f"cannot read {tp}")


_NUMBER = {"anyOf": [{"type": "number"}, {"type": "string", "enum": ["nan", "inf", "-inf"]}]}


def schema_of(tp: Any) -> dict[str, Any]:
    """A JSON schema (draft 2020-12 subset) of `to_json`'s output for `tp`."""
    origin = get_origin(tp)
    if tp is Any:
        return {}
    if origin is Union or origin is types.UnionType:
        return {"anyOf": [schema_of(a) for a in get_args(tp)]}
    if tp is type(None):
        return {"type": "null"}
    if origin is Literal:
        return {"enum": list(get_args(tp))}
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        hints = _hints(tp)
        return {
            "type": "object",
            "title": tp.__name__,
            "properties": {f.name: schema_of(hints[f.name]) for f in dataclasses.fields(tp)},
        }
    if origin is tuple:
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return {"type": "array", "items": schema_of(args[0])}
        return {"type": "array", "prefixItems": [schema_of(a) for a in args]}
    if origin is dict:
        return {"type": "object", "additionalProperties": schema_of(get_args(tp)[1])}
    if tp is float:
        return dict(_NUMBER)
    if tp is int:
        return {"type": "integer"}
    if tp is bool:
        return {"type": "boolean"}
    if tp is str:
        return {"type": "string"}
    return {}


__all__ = ["from_json", "schema_of", "to_json", "typing"]
