"""The simulated NAO's cameras on the wire: a Unix stream socket next to the LoLA socket
(`camera_socket_path`: the LoLA path + ".cameras", e.g. /tmp/robocup.cameras).

After connecting, a reader receives frames of both cameras back to back, each a `HEADER`
(little endian) followed by `payload_bytes` of YUYV (H x W x 2, the layout of the NAO's V4L2
devices, FACTS-NAO §3):

| field | type | meaning |
|---|---|---|
| magic | 4 bytes | b"GCAM" |
| version | u8 | 1 |
| camera | u8 | 0 upper, 1 lower |
| width, height | u16, u16 | pixels |
| payload_bytes | u32 | width * height * 2 |
| exposure_s | f64 | CLOCK_MONOTONIC at exposure, seconds (what a V4L2 buffer timestamp is) |
| sequence | u64 | per camera, from 0 |
| episode | i32 | the placement counter (a new shot: the keeper was put at its start pose) |
| start_x, start_y, start_theta | 3 x f64 | that start pose on the field, m and rad |
| shots, saves, goals | 3 x u32 | the referee's tally so far (the scoreboard) |

The placement fields are what a referee (GameController 'set') would tell the keeper in a
game; a real camera has none (episode -1).

A reader may send, right after connecting, a subscription `SUBSCRIBE` (b"GSUB", u8 mask: bit 0
upper, bit 1 lower): the cameras it reads. Only those are sent to it, and a camera no reader
subscribes to is not rendered (as a NAO's device that nobody opened does not stream). A reader
that sends none gets both."""

from __future__ import annotations

import struct
from dataclasses import dataclass

MAGIC = b"GCAM"
VERSION = 1
HEADER = struct.Struct("<4sBBHHIdQidddIII")
SUBSCRIBE = struct.Struct("<4sB")
SUBSCRIBE_MAGIC = b"GSUB"
BOTH_CAMERAS = 0b11
CAMERA_NAMES = ("upper", "lower")
MAX_PAYLOAD = 1280 * 960 * 2


def camera_socket_path(lola_socket: str) -> str:
    return lola_socket + ".cameras"


@dataclass(frozen=True)
class FrameHeader:
    camera: int
    """0 upper, 1 lower."""
    width: int
    height: int
    payload_bytes: int
    exposure_s: float
    """CLOCK_MONOTONIC seconds at exposure."""
    sequence: int
    episode: int
    start_pose: tuple[float, float, float]
    """m, m, rad."""
    tally: tuple[int, int, int] = (0, 0, 0)
    """Shots, saves, goals so far."""


def pack_header(h: FrameHeader) -> bytes:
    return HEADER.pack(
        MAGIC,
        VERSION,
        h.camera,
        h.width,
        h.height,
        h.payload_bytes,
        h.exposure_s,
        h.sequence,
        h.episode,
        *h.start_pose,
        *h.tally,
    )


class WireError(ValueError):
    pass


def pack_subscription(upper: bool, lower: bool) -> bytes:
    return SUBSCRIBE.pack(SUBSCRIBE_MAGIC, int(upper) | (int(lower) << 1))


def unpack_subscription(data: bytes) -> int:
    """The camera mask of a subscription (bit 0 upper, bit 1 lower)."""
    if len(data) != SUBSCRIBE.size:
        raise WireError("bad_subscription")
    magic, mask = SUBSCRIBE.unpack(data)
    if magic != SUBSCRIBE_MAGIC or not 0 < mask <= BOTH_CAMERAS:
        raise WireError("bad_subscription")
    return int(mask)


def unpack_header(data: bytes) -> FrameHeader:
    magic, ver, cam, w, h, n, t, seq, ep, x, y, th, shots, saves, goals = HEADER.unpack(data)
    if magic != MAGIC or ver != VERSION:
        raise WireError("bad_magic")
    if cam > 1 or n != w * h * 2 or n > MAX_PAYLOAD or n == 0:
        raise WireError("bad_header")
    return FrameHeader(cam, w, h, n, t, seq, ep, (x, y, th), (shots, saves, goals))
