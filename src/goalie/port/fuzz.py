"""Hostile LoLA sensor messages for the decoder's fuzz test (scripts/fuzz_lola.py runs 10 000+):
valid messages mutated by truncation, bit flips, missing keys, wrong types and lengths, NaN and
infinity, plus raw garbage and msgpack headers that promise more than they hold."""

from __future__ import annotations

import math
import time
from collections import Counter
from typing import Any

import msgpack
import numpy as np

from goalie.port.lola import SENSOR_KEYS, LolaDecoder, LolaStream, default_sensors, encode_sensors

_BASE = encode_sensors(default_sensors())
_JUNK: tuple[Any, ...] = (None, True, "x", b"\x00", {}, [], [1, [2]], {"a": 1}, 2**64 - 1, -(2**63))


def _map() -> dict[Any, Any]:
    m: dict[Any, Any] = msgpack.unpackb(_BASE)
    return m


def hostile_message(rng: np.random.Generator) -> bytes:
    """One message, most of them broken in some way (about 1 in 12 left valid)."""
    kind = int(rng.integers(12))
    keys = list(SENSOR_KEYS)
    if kind == 0:
        return _BASE
    if kind == 1:  # truncated
        return _BASE[: int(rng.integers(0, len(_BASE)))]
    if kind == 2:  # bit flips
        b = bytearray(_BASE)
        for _ in range(int(rng.integers(1, 8))):
            i = int(rng.integers(len(b)))
            b[i] ^= 1 << int(rng.integers(8))
        return bytes(b)
    if kind == 3:  # random bytes
        return rng.bytes(int(rng.integers(0, 1200)))
    m = _map()
    k = keys[int(rng.integers(len(keys)))]
    if kind == 4:
        del m[k]
    elif kind == 5:  # wrong length
        v = list(m[k])
        m[k] = v[: max(0, len(v) - int(rng.integers(1, 3)))] if rng.random() < 0.5 else v + v
    elif kind == 6:  # wrong type for the whole value
        m[k] = _JUNK[int(rng.integers(len(_JUNK)))]
    elif kind == 7:  # a wrong element
        v = list(m[k])
        v[int(rng.integers(len(v)))] = _JUNK[int(rng.integers(len(_JUNK)))]
        m[k] = v
    elif kind == 8:  # NaN or infinity
        k = keys[int(rng.integers(len(keys) - 2))]
        v = list(m[k])
        v[int(rng.integers(len(v)))] = (math.nan, math.inf, -math.inf)[int(rng.integers(3))]
        m[k] = v
    elif kind == 9:  # not a map at all
        listed: bytes = msgpack.packb(list(m.values()))
        return listed
    elif kind == 10:  # headers promising more than follows (array32 / map32 / str32 / bin32)
        head = (b"\xdd", b"\xdf", b"\xdb", b"\xc6")[int(rng.integers(4))]
        return head + b"\xff\xff\xff\xff" + rng.bytes(int(rng.integers(0, 16)))
    else:  # deep nesting
        depth = int(rng.integers(10, 3000))
        return b"\x91" * depth + b"\x00"
    out: bytes = msgpack.packb(m, use_single_float=bool(rng.random() < 0.5))
    return out


def run_fuzz(n: int, seed: int = 0) -> dict[str, Any]:
    """Decode `n` hostile messages, one by one and as one stream; the counts by reason."""
    rng = np.random.default_rng(seed)
    dec = LolaDecoder()
    stream = LolaStream()
    t0 = time.perf_counter()
    streamed = 0
    for _ in range(n):
        msg = hostile_message(rng)
        dec.decode_bytes(msg)
        streamed += len(stream.feed(msg))
    return {
        "messages": n,
        "accepted": dec.accepted,
        "rejected": dict(sorted(dec.rejected.items())),
        "stream_objects": streamed,
        "stream_rejected": dict(Counter(stream.rejected)),
        "seconds": time.perf_counter() - t0,
    }
