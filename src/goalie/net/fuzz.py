"""Hostile packets for every decoder (GameController v18 / v19, return packets, team messages, and
the tracker that takes any datagram): random bytes of any length, and valid packets mutated
(bit flips, random bytes at random offsets, every field set to its extremes, truncated,
extended, the header or version of another packet). A decoder must return a packet or a
`Rejected`, never raise. `python scripts/fuzz_packets.py --n 100000` runs them and prints the
counts; the property tests run fewer with hypothesis."""

from __future__ import annotations

import math
import struct
from collections import Counter
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.net.codec import (
    GC_HEADER,
    RETURN_HEADER,
    VERSION_HSL,
    VERSION_SPL,
    GameControlData,
    Rejected,
    ReturnData,
    TeamInfo,
    decode_game_control,
    decode_return,
    encode_game_control,
    encode_return,
)
from goalie.net.team_message import TeamMessage, decode_team_message, encode_team_message


def _gc(version: int) -> bytes:
    return encode_game_control(
        GameControlData(
            version=version,
            packet_number=7,
            players_per_team=5,
            competition_phase=0,
            competition_type=0,
            stopped=False,
            game_phase=0,
            state=3,
            set_play=0,
            first_half=True,
            kicking_team=5,
            secs_remaining=300,
            secondary_time=0,
            teams=(TeamInfo(5), TeamInfo(7)),
        )
    )


def _team() -> bytes:
    return encode_team_message(
        TeamMessage(
            team_number=5,
            player_number=1,
            role="keeper",
            intent="hold",
            sequence=3,
            pose=Pose2D(-4.2, 0.1, 0.0),
            pose_confident=True,
            fallen=False,
            penalized=False,
            ball_position=FieldXY(-3.0, 0.5),
            ball_velocity=(-1.0, 0.0),
            ball_age_s=0.2,
            intent_target=FieldXY(-4.2, 0.0),
        )
    )


def seeds() -> dict[str, bytes]:
    """One valid packet per decoder, to mutate."""
    return {
        "gc_v18": _gc(VERSION_SPL),
        "gc_v19": _gc(VERSION_HSL),
        "return": encode_return(ReturnData(1, 5, 0, -4200.0, 100.0, 0.1, 0.5, 1200.0, -40.0)),
        "team": _team(),
    }


_EXTREMES = (0, 1, 2, 3, 4, 5, 6, 7, 18, 19, 20, 21, 127, 128, 254, 255)
_FLOATS = (math.nan, math.inf, -math.inf, 1e38, -1e38, 3.4e38, 0.0, -0.0)


def hostile(seed: bytes, rng: np.random.Generator) -> bytes:
    """One hostile variant of `seed`."""
    b = bytearray(seed)
    op = int(rng.integers(9))
    n = len(b)
    if op == 0:  # random bytes of any length
        return rng.integers(0, 256, int(rng.integers(0, 2 * n + 8)), dtype=np.uint8).tobytes()
    if op == 1:  # bit flips
        for _ in range(int(rng.integers(1, 9))):
            i = int(rng.integers(n))
            b[i] ^= 1 << int(rng.integers(8))
    elif op == 2:  # random bytes at random offsets
        for _ in range(int(rng.integers(1, 17))):
            b[int(rng.integers(n))] = int(rng.integers(256))
    elif op == 3:  # a field's extremes (one or several bytes)
        for _ in range(int(rng.integers(1, 5))):
            b[int(rng.integers(n))] = _EXTREMES[int(rng.integers(len(_EXTREMES)))]
    elif op == 4:  # a float32 slot set to NaN / inf / huge (aligned anywhere)
        i = int(rng.integers(max(1, n - 3)))
        b[i : i + 4] = struct.pack("<f", _FLOATS[int(rng.integers(len(_FLOATS)))])
    elif op == 5:  # truncated
        del b[int(rng.integers(n)) :]
    elif op == 6:  # extended
        b += rng.integers(0, 256, int(rng.integers(1, 64)), dtype=np.uint8).tobytes()
    elif op == 7:  # another packet's header or version
        hdr = (GC_HEADER, RETURN_HEADER, b"GK\x01\x00", b"\x00\x00\x00\x00")[int(rng.integers(4))]
        b[0:4] = hdr
        if n > 4:
            b[4] = _EXTREMES[int(rng.integers(len(_EXTREMES)))]
    else:  # i16 / u16 fields at their extremes
        i = int(rng.integers(max(1, n - 1)))
        b[i : i + 2] = struct.pack("<H", (0, 0x7FFF, 0x8000, 0xFFFF)[int(rng.integers(4))])
    return bytes(b)


@dataclass
class FuzzReport:
    """Per decoder: packets fed, decoded, rejected by reason, crashes (exceptions)."""

    fed: Counter[str] = field(default_factory=Counter)
    decoded: Counter[str] = field(default_factory=Counter)
    crashes: Counter[str] = field(default_factory=Counter)
    reasons: dict[str, Counter[str]] = field(default_factory=dict)
    first_crash: dict[str, str] = field(default_factory=dict)


def _decoders() -> dict[str, Callable[[bytes], object]]:
    return {
        "gc_v18": decode_game_control,
        "gc_v19": decode_game_control,
        "return": decode_return,
        "team": decode_team_message,
    }


def packets(n: int, seed: int) -> Iterator[tuple[str, bytes]]:
    """`n` hostile packets for each decoder, interleaved."""
    rng = np.random.default_rng(seed)
    base = seeds()
    for _ in range(n):
        for name, s in base.items():
            yield name, hostile(s, rng)


def run_fuzz(n: int, seed: int, progress: Callable[[int], None] | None = None) -> FuzzReport:
    """Feed `n` hostile packets to each decoder, and every GameController one also to a
    `GameStateTracker`; count crashes (any exception)."""
    from goalie.config import Settings
    from goalie.net.params import GameControllerParams
    from goalie.net.receiver import GameStateTracker

    rep = FuzzReport()
    decoders = _decoders()
    gc = replace(Settings().load(GameControllerParams, "gamecontroller"), bind_address="127.0.0.1")
    tracker = GameStateTracker(gc, 5, 1)
    t = 0.0
    for k, (name, data) in enumerate(packets(n, seed)):
        rep.fed[name] += 1
        try:
            out = decoders[name](data)
        except Exception as e:
            rep.crashes[name] += 1
            rep.first_crash.setdefault(name, f"{type(e).__name__}: {e} on {data.hex()}")
            continue
        if isinstance(out, Rejected):
            rep.reasons.setdefault(name, Counter())[out.reason] += 1
        else:
            rep.decoded[name] += 1
        if name.startswith("gc"):
            rep.fed["tracker"] += 1
            t += 0.01
            try:
                tracker.accept(data, ("127.0.0.1", 3838), t)
                tracker.current(t)
            except Exception as e:
                rep.crashes["tracker"] += 1
                rep.first_crash.setdefault("tracker", f"{type(e).__name__}: {e}")
        if progress is not None and k % 4096 == 0:
            progress(k)
    return rep
