"""fast_init: the same objects as the dataclass's own __init__, built more cheaply."""

from __future__ import annotations

import pickle
from dataclasses import FrozenInstanceError, dataclass, field

import pytest

from goalie.fast_init import fast_init
from goalie.geometry.frames import Pose2D
from goalie.representations.behavior import MotionRequest, WalkRequest


@dataclass(frozen=True, slots=True)
class _SlotsRef:
    a: float
    b: str = "x"
    c: tuple[int, ...] = field(default_factory=tuple)


@fast_init
@dataclass(frozen=True, slots=True)
class _Slots:
    a: float
    b: str = "x"
    c: tuple[int, ...] = field(default_factory=tuple)


@dataclass(frozen=True)
class _DictRef:
    a: float
    b: list[int] = field(default_factory=list)


@fast_init
@dataclass(frozen=True)
class _Dict:
    a: float
    b: list[int] = field(default_factory=list)


@pytest.mark.parametrize(
    ("fast", "ref"), [(_Slots, _SlotsRef), (_Dict, _DictRef)], ids=["slots", "dict"]
)
def test_same_fields_defaults_and_errors_as_the_dataclass(fast: type, ref: type) -> None:
    for args, kwargs in [((1.5,), {}), ((2.0,), {"b": "y" if fast is _Slots else [3]})]:
        f, r = fast(*args, **kwargs), ref(*args, **kwargs)
        assert repr(f).split("(", 1)[1] == repr(r).split("(", 1)[1]
    with pytest.raises(TypeError):
        fast()  # a required field missing
    with pytest.raises(TypeError):
        fast(1.0, nope=2)
    obj = fast(1.0)
    with pytest.raises(FrozenInstanceError):
        obj.a = 2.0
    assert fast(1.0) == fast(1.0) and fast(1.0) != fast(2.0)


def test_default_factory_makes_a_fresh_value_per_instance() -> None:
    x, y = _Dict(1.0), _Dict(1.0)
    assert x.b == [] and x.b is not y.b
    assert MotionRequest().walk == WalkRequest()


def test_hot_types_still_hash_and_pickle() -> None:
    p = Pose2D(1.0, -2.0, 0.5)
    assert hash(p) == hash(Pose2D(1.0, -2.0, 0.5))
    assert pickle.loads(pickle.dumps(p)) == p
    assert Pose2D(x=1.0, y=2.0, theta=3.0) == Pose2D(1.0, 2.0, 3.0)


def test_unsupported_dataclasses_are_refused() -> None:
    @dataclass(frozen=True)
    class Post:
        a: float

        def __post_init__(self) -> None:
            pass

    @dataclass
    class Mutable:
        a: float

    @dataclass(frozen=True)
    class KwOnly:
        a: float = field(kw_only=True)

    for cls in (Post, Mutable, KwOnly):
        with pytest.raises(TypeError, match="fast_init"):
            fast_init(cls)
