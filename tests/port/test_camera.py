"""The simulated cameras' wire format and the socket camera device: frames by camera, newest
first, a stream that stops or breaks counted, never a hang; V4L2 absent: a clear error."""

from __future__ import annotations

import os
import socket
import tempfile
import threading
import time

import numpy as np
import pytest

from goalie.port.camera import (
    CameraUnavailable,
    CapturedFrame,
    SocketCameras,
    V4l2Camera,
    _Latest,
)
from goalie.port.camera_wire import (
    HEADER,
    SUBSCRIBE,
    FrameHeader,
    WireError,
    camera_socket_path,
    pack_header,
    pack_subscription,
    unpack_header,
    unpack_subscription,
)


def _frame(cam: int, w: int, h: int, seq: int, value: int) -> bytes:
    hdr = FrameHeader(cam, w, h, w * h * 2, 100.0 + seq, seq, 2, (-4.25, 0.1, 0.0), (5, 2, 3))
    return pack_header(hdr) + bytes([value]) * (w * h * 2)


def test_header_round_trip_and_refusals() -> None:
    h = FrameHeader(1, 320, 240, 320 * 240 * 2, 12.5, 7, 3, (1.0, 2.0, 0.5), (4, 1, 2))
    assert unpack_header(pack_header(h)) == h
    assert HEADER.size == len(pack_header(h))
    with pytest.raises(WireError):
        unpack_header(b"XXXX" + pack_header(h)[4:])
    bad = FrameHeader(0, 640, 480, 5, 0.0, 0, 0, (0.0, 0.0, 0.0))
    with pytest.raises(WireError):
        unpack_header(pack_header(bad))


def _serve(path: str, payload: bytes, then_close: bool, ready: threading.Event) -> None:
    srv = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    srv.bind(path)
    srv.listen(1)
    srv.settimeout(3.0)
    ready.set()
    c, _ = srv.accept()
    c.settimeout(1.0)
    assert unpack_subscription(c.recv(SUBSCRIBE.size)) == 0b11  # as robot-sim reads it
    c.sendall(payload)
    if not then_close:
        time.sleep(1.5)
    c.close()
    srv.close()


def test_socket_cameras_split_streams_and_count_a_truncated_end() -> None:
    with tempfile.TemporaryDirectory() as d:
        lola = os.path.join(d, "robocup")
        payload = _frame(0, 8, 4, 0, 10) + _frame(1, 4, 2, 0, 20) + _frame(0, 8, 4, 1, 30)
        payload += _frame(0, 8, 4, 2, 40)[:50]  # the stream breaks inside a frame
        ready = threading.Event()
        th = threading.Thread(target=_serve, args=(camera_socket_path(lola), payload, True, ready))
        th.start()
        ready.wait(3.0)
        cams = SocketCameras(lola, connect_timeout_s=2.0)
        f = cams.upper.read(2.0)
        th.join(3.0)
        time.sleep(0.1)
        assert f is not None and f.image.shape == (4, 8, 2)
        # Newest first: the second upper frame replaced the first before it was read.
        assert f.sequence in (0, 1)
        lower = cams.lower.latest()
        assert lower is not None and int(lower.image[0, 0, 0]) == 20 and lower.tally == (5, 2, 3)
        assert lower.episode == 2 and lower.start_pose == (-4.25, 0.1, 0.0)
        t = time.monotonic()
        while cams.upper.read(0.2) is not None:
            pass
        assert cams.upper.read(0.3) is None  # closed: returns at once, counted
        assert time.monotonic() - t < 2.0
        assert cams.stats["truncated_frame"] == 1
        assert cams.upper.stats["timeouts"] >= 1
        cams.close()


def test_camera_that_stops_delivering_times_out() -> None:
    with tempfile.TemporaryDirectory() as d:
        lola = os.path.join(d, "robocup")
        ready = threading.Event()
        th = threading.Thread(
            target=_serve, args=(camera_socket_path(lola), _frame(0, 8, 4, 0, 1), False, ready)
        )
        th.start()
        ready.wait(3.0)
        cams = SocketCameras(lola, connect_timeout_s=2.0)
        assert cams.upper.read(1.0) is not None
        t = time.monotonic()
        assert cams.upper.read(0.3) is None
        assert 0.25 < time.monotonic() - t < 1.5
        th.join(3.0)
        cams.close()


def test_no_camera_is_a_clear_error() -> None:
    with pytest.raises(CameraUnavailable, match="does not exist"):
        V4l2Camera("upper", "/dev/no-such-video", (640, 480), 30.0)
    with tempfile.TemporaryDirectory() as d, pytest.raises(CameraUnavailable, match="no camera"):
        SocketCameras(os.path.join(d, "robocup"), connect_timeout_s=0.1)
    _ = np


@pytest.mark.parametrize(
    ("sent", "mask", "bad"),
    [
        (pack_subscription(True, False), 0b01, False),
        (pack_subscription(True, True), 0b11, False),
        (b"", 0b11, False),  # a reader that says nothing gets both
        (b"GSUB\x07", 0b11, True),
        (b"junk!", 0b11, True),
    ],
)
def test_a_reader_gets_the_cameras_it_subscribed_to(sent: bytes, mask: int, bad: bool) -> None:
    from goalie.port.robot_sim import _CameraClient

    server_side, reader = socket.socketpair(socket.AF_UNIX, socket.SOCK_STREAM)
    if sent:
        reader.sendall(sent)
    c = _CameraClient(server_side)
    assert c.mask == mask and c.bad_subscription == bad
    c.offer(b"frame")
    reader.settimeout(2.0)
    assert reader.recv(16) == b"frame"
    c.alive = False
    reader.close()


def test_subscription_round_trip_and_refusals() -> None:
    assert unpack_subscription(pack_subscription(True, False)) == 1
    assert unpack_subscription(pack_subscription(False, True)) == 2
    for bad in (pack_subscription(False, False), b"GSUB", b"XSUB\x01"):
        with pytest.raises(WireError):
            unpack_subscription(bad)


def test_overwritten_counts_only_frames_no_reader_saw() -> None:
    cam = _Latest("lower")
    img = np.zeros((2, 4, 2), np.uint8)
    for seq in range(3):
        cam.put(CapturedFrame("lower", img, float(seq), seq))
        got = cam.latest()  # a cycle takes each frame as it comes
        assert got is not None and got.sequence == seq
    assert cam.stats["overwritten"] == 0
    cam.put(CapturedFrame("lower", img, 3.0, 3))
    cam.put(CapturedFrame("lower", img, 4.0, 4))  # frame 3 was never seen
    assert cam.stats["overwritten"] == 1 and cam.stats["frames"] == 5
    got = cam.latest()
    assert got is not None and got.sequence == 4
    assert cam.read(0.01) is None  # latest() took frame 4: nothing new to read
    assert cam.stats["timeouts"] == 1
