"""TOML -> frozen dataclass, with layering and strict validation."""

from __future__ import annotations

import dataclasses
import re
import tomllib
import types
import typing
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from goalie.config.ranges import CHECKS, class_key, declared_range, range_error

CONFIG_DIR = Path(__file__).resolve().parent
T = TypeVar("T")

REFERENCE = re.compile(r"@([a-z_][a-z0-9_]*)\.([a-z_][a-z0-9_.]*?)(?:\s*/\s*([1-9][0-9]*))?")
"""A value that is another module's: `"@field.ball_rolling_decel_m_s2"`, or a part of it,
`"@field.ball_diameter_m/2"`. Physical constants live in one file and every module that
needs one names it so (a `--set` of the constant reaches all of them; a `--set` of the
module's own key still overrides it there alone)."""


class ConfigError(ValueError):
    """A configuration file or override is wrong; the message names the source and the key."""


def _type_name(tp: Any) -> str:
    return getattr(tp, "__name__", str(tp))


def _coerce(value: Any, tp: Any, source: str, key: str) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp) and isinstance(tp, type):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{source}: key '{key}' must be a table, got {value!r}")
        return parse_dataclass(tp, value, source, prefix=f"{key}.")
    if origin is typing.Literal:
        allowed = typing.get_args(tp)
        if value not in allowed:
            raise ConfigError(
                f"{source}: key '{key}' must be one of {list(allowed)}, got {value!r}"
            )
        return value
    if origin in (types.UnionType, typing.Union):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        errors = []
        for a in args:
            if a is type(None):
                continue
            try:
                return _coerce(value, a, source, key)
            except ConfigError as e:
                errors.append(str(e))
        raise ConfigError(errors[0] if errors else f"{source}: key '{key}' has a wrong type")
    if origin is tuple:
        args = typing.get_args(tp)
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{source}: key '{key}' must be an array, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(v, args[0], source, f"{key}[{i}]") for i, v in enumerate(value))
        if len(args) != len(value):
            raise ConfigError(f"{source}: key '{key}' must have {len(args)} elements")
        return tuple(
            _coerce(v, a, source, f"{key}[{i}]")
            for i, (a, v) in enumerate(zip(args, value, strict=True))
        )
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{source}: key '{key}' must be a number, got {value!r}")
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{source}: key '{key}' must be an integer, got {value!r}")
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{source}: key '{key}' must be true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ConfigError(f"{source}: key '{key}' must be a string, got {value!r}")
        return value
    raise ConfigError(f"{source}: key '{key}' has unsupported type {_type_name(tp)}")


def parse_dataclass(cls: type[T], data: Mapping[str, Any], source: str, prefix: str = "") -> T:
    """Build the frozen dataclass `cls` from `data`; every field must be given, no extra keys."""
    if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
        raise TypeError(f"{cls!r} is not a dataclass")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for k in data:
        if k not in fields:
            raise ConfigError(f"{source}: unknown key '{prefix}{k}'")
    kwargs: dict[str, Any] = {}
    for name, f in fields.items():
        if name in data:
            kwargs[name] = _coerce(data[name], hints[name], source, prefix + name)
            _check_range(cls, f, kwargs[name], source, prefix + name)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise ConfigError(f"{source}: missing key '{prefix}{name}'")
    obj = cls(**kwargs)
    for ok, why in CHECKS.get(class_key(cls), ()):
        if not ok(obj):
            raise ConfigError(f"{source}: {prefix}{why}")
    return obj


def _check_range(cls: type, f: dataclasses.Field[Any], value: Any, source: str, key: str) -> None:
    """The value lies in the field's declared range (`config/ranges.py`); fields without one
    accept any value of their type."""
    r = declared_range(cls, f)
    if r is None:
        return
    why = range_error(r, value)
    if why is not None:
        raise ConfigError(f"{source}: key '{key}' {why}")


def _check_partial(cls: type[Any], data: Mapping[str, Any], source: str, prefix: str = "") -> None:
    """Validate a partial layer: known keys and the right types, missing keys allowed."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    for k, v in data.items():
        if k not in fields:
            raise ConfigError(f"{source}: unknown key '{prefix}{k}'")
        tp = hints[k]
        if dataclasses.is_dataclass(tp) and isinstance(v, Mapping):
            _check_partial(typing.cast(type[Any], tp), v, source, f"{prefix}{k}.")
        else:
            # The layer that sets an out-of-range value is the one named.
            _check_range(cls, fields[k], _coerce(v, tp, source, prefix + k), source, prefix + k)


def _deep_merge(base: dict[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in top.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = _deep_merge(dict(out[k]), v)
        else:
            out[k] = v
    return out


def _read_toml(path: Path) -> dict[str, Any]:
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML: {e}") from None


def _set_path(d: dict[str, Any], keys: list[str], value: Any) -> None:
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    d[keys[-1]] = value


def parse_set_option(text: str) -> tuple[str, list[str], Any]:
    """`module.key=value` (key may be dotted) -> (module, key path, value parsed as TOML)."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected module.key=value")
    lhs, rhs = text.split("=", 1)
    parts = [p.strip() for p in lhs.strip().split(".")]
    if len(parts) < 2 or not all(parts):
        raise ConfigError(f"--set {text!r}: expected module.key=value")
    try:
        value = tomllib.loads(f"v = {rhs.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        value = rhs.strip()
    return parts[0], parts[1:], value


@dataclass
class Settings:
    """Where parameters come from: robot and scenario profiles and command-line overrides."""

    robot: str | None = None
    scenario: str | None = None
    overrides: dict[str, dict[str, Any]] = field(default_factory=dict)
    config_dir: Path = CONFIG_DIR
    set_items: list[str] = field(default_factory=list)
    """The `--set` texts in the order given (to hand the same settings to worker processes)."""

    def add_override(self, text: str) -> None:
        """Add a `--set module.key=value`; the module must exist and the key must be known."""
        module, keys, value = parse_set_option(text)
        default = self.config_dir / f"{module}.toml"
        if not default.is_file():
            known = ", ".join(sorted(p.stem for p in self.config_dir.glob("*.toml")))
            raise ConfigError(f"--set {text!r}: unknown module '{module}' (known: {known})")
        d: dict[str, Any] = _read_toml(default)
        for k in keys[:-1]:
            sub = d.get(k)
            if not isinstance(sub, dict):
                raise ConfigError(f"--set {text!r}: unknown key '{'.'.join(keys)}' in {default}")
            d = sub
        if keys[-1] not in d:
            raise ConfigError(f"--set {text!r}: unknown key '{'.'.join(keys)}' in {default}")
        _set_path(self.overrides.setdefault(module, {}), keys, value)
        self.set_items.append(text)

    def layers(self, module: str) -> list[tuple[str, dict[str, Any]]]:
        """(source, data) for each layer that exists, default first."""
        default = self.config_dir / f"{module}.toml"
        if not default.is_file():
            raise ConfigError(f"{default}: no default configuration for module '{module}'")
        out = [(str(default), _read_toml(default))]
        if self.robot:
            p = self.config_dir / "robots" / self.robot / f"{module}.toml"
            if not (self.config_dir / "robots" / self.robot).is_dir():
                raise ConfigError(f"robot profile '{self.robot}' not found")
            if p.is_file():
                out.append((str(p), _read_toml(p)))
        if self.scenario:
            sdir = self.config_dir / "scenarios" / self.scenario
            if not sdir.is_dir():
                raise ConfigError(f"scenario '{self.scenario}' not found")
            p = sdir / f"{module}.toml"
            if p.is_file():
                out.append((str(p), _read_toml(p)))
        if module in self.overrides:
            out.append((f"--set {module}.*", self.overrides[module]))
        return out

    def raw(self, module: str, key: str, _depth: int = 0) -> Any:
        """Module `module`'s value of the (dotted) `key` after layering, references resolved."""
        merged: dict[str, Any] = {}
        for _, data in self.layers(module):
            merged = _deep_merge(merged, data)
        v: Any = merged
        for k in key.split("."):
            if not isinstance(v, Mapping) or k not in v:
                raise ConfigError(f"reference '@{module}.{key}': no such key")
            v = v[k]
        return self._resolve(v, f"{module}.{key}", _depth + 1)

    def keeper_body(self) -> str:
        """`sim.body` ('kinematic' or 'dynamic'), read as a setting: the keeper's modules do not
        import the simulator; 'kinematic' where the configuration has no `sim` module."""
        try:
            return str(self.raw("sim", "body"))
        except ConfigError:
            return "kinematic"

    def _resolve(self, value: Any, where: str, depth: int = 0) -> Any:
        """`value`, or the value of the module key it references (`REFERENCE`)."""
        if isinstance(value, Mapping):
            return {k: self._resolve(v, f"{where}.{k}", depth) for k, v in value.items()}
        if not (isinstance(value, str) and value.startswith("@")):
            return value
        m = REFERENCE.fullmatch(value)
        if m is None:
            raise ConfigError(f"{where}: bad reference {value!r} (expected '@module.key[/N]')")
        if depth > 8:
            raise ConfigError(f"{where}: references nest too deep (a cycle?)")
        target = self.raw(m.group(1), m.group(2), depth)
        if m.group(3) is None:
            return target
        if isinstance(target, bool) or not isinstance(target, int | float):
            raise ConfigError(f"{where}: {value!r} divides {target!r}, not a number")
        return target / int(m.group(3))

    def load(self, cls: type[T], module: str) -> T:
        """Parse module `module`'s parameters into `cls`, layering every source (references
        to other modules' values resolved, see `REFERENCE`)."""
        layers = [(s, self._resolve(d, module)) for s, d in self.layers(module)]
        merged: dict[str, Any] = {}
        for source, data in layers:
            _check_partial(cls, data, source)
            merged = _deep_merge(merged, data)
        return parse_dataclass(
            cls, merged, layers[0][0] if len(layers) == 1 else f"{module} (merged)"
        )


def load_file(cls: type[T], path: Path) -> T:
    """Parse one TOML file fully into `cls`."""
    return parse_dataclass(cls, _read_toml(path), str(path))
