"""The keeper's two cameras as devices: `read(timeout_s)` gives the newest YUYV frame with its
exposure time, or None when none came in time (counted, never a hang).

- `V4l2Camera`: a NAO V6 camera (FACTS-NAO §3: /dev/video-top 640x480, /dev/video-bottom
  320x240, YUYV, 30 Hz) through OpenCV's V4L2 back end, with the YUYV fourcc and
  CAP_PROP_CONVERT_RGB off so the frame arrives as the driver's packed bytes. Its exposure
  stamp is the V4L2 buffer timestamp (CAP_PROP_POS_MSEC: CLOCK_MONOTONIC for UVC devices).
- `SocketCameras`: the simulated NAO's cameras (goalie.port.camera_wire), found next to the
  LoLA socket."""

from __future__ import annotations

import contextlib
import os
import socket
import threading
import time
from collections import Counter
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from goalie.port.camera_wire import (
    HEADER,
    WireError,
    camera_socket_path,
    pack_subscription,
    unpack_header,
)

UPPER_DEVICE = "/dev/video-top"
LOWER_DEVICE = "/dev/video-bottom"
UPPER_SIZE = (640, 480)
LOWER_SIZE = (320, 240)
CAMERA_HZ = 30.0


class CameraUnavailable(RuntimeError):
    """No camera where one was asked for: a one-line user error."""


@dataclass(frozen=True)
class CapturedFrame:
    name: str
    """'upper' or 'lower'."""
    image: NDArray[np.uint8]
    """H x W x 2 YUYV."""
    exposure_s: float
    """CLOCK_MONOTONIC at exposure, seconds."""
    sequence: int
    episode: int = -1
    """The simulator's placement counter (-1: a real camera)."""
    start_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Where the simulator placed the keeper for this episode (m, m, rad)."""
    tally: tuple[int, int, int] | None = None
    """The simulator's shots, saves, goals so far (None: a real camera)."""


class CameraDevice(Protocol):
    name: str
    stats: Counter[str]

    def read(self, timeout_s: float) -> CapturedFrame | None: ...

    def close(self) -> None: ...


class _Latest:
    """The newest frame of one camera, handed from a reader thread to `read`."""

    def __init__(self, name: str) -> None:
        self.name = name
        self.stats: Counter[str] = Counter()
        self._cv = threading.Condition()
        self._frame: CapturedFrame | None = None
        self._taken = -1
        self.closed = False

    def put(self, f: CapturedFrame) -> None:
        with self._cv:
            if self._frame is not None and self._frame.sequence != self._taken:
                self.stats["overwritten"] += 1  # the reader was slower than the camera
            self._frame = f
            self._cv.notify_all()
        self.stats["frames"] += 1

    def read(self, timeout_s: float) -> CapturedFrame | None:
        """The newest frame not read before; None after `timeout_s` without one."""
        end = time.monotonic() + timeout_s
        with self._cv:
            while self._frame is None or self._frame.sequence == self._taken:
                left = end - time.monotonic()
                if left <= 0 or self.closed:
                    self.stats["timeouts"] += 1
                    return None
                self._cv.wait(left)
            self._taken = self._frame.sequence
            return self._frame

    def latest(self) -> CapturedFrame | None:
        """The newest frame at once, read or not (marked read: `overwritten` counts only frames
        no one saw; the lower camera is taken this way, beside the upper one's frame)."""
        with self._cv:
            if self._frame is not None:
                self._taken = self._frame.sequence
            return self._frame

    def close(self) -> None:
        with self._cv:
            self.closed = True
            self._cv.notify_all()


class SocketCameras:
    """Both simulated cameras from one socket; a reader thread splits the stream."""

    def __init__(
        self, lola_socket: str, connect_timeout_s: float = 5.0, lower: bool = True
    ) -> None:
        """`lower`: read the lower camera too (else only the upper one is sent and rendered)."""
        self.path = camera_socket_path(lola_socket)
        self.upper = _Latest("upper")
        self.lower = _Latest("lower")
        self.stats: Counter[str] = Counter()
        self.sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        end = time.monotonic() + connect_timeout_s
        while True:
            try:
                self.sock.connect(self.path)
                break
            except OSError as e:
                if time.monotonic() >= end:
                    self.sock.close()
                    raise CameraUnavailable(
                        f"no camera socket at {self.path}: {e.strerror or e}"
                    ) from None
                time.sleep(0.05)
        self.sock.settimeout(0.5)
        try:
            self.sock.sendall(pack_subscription(True, lower))
        except OSError as e:
            self.sock.close()
            raise CameraUnavailable(f"camera socket {self.path}: {e.strerror or e}") from None
        self.stop = False
        self.thread = threading.Thread(target=self._run, name="cameras", daemon=True)
        self.thread.start()

    @staticmethod
    def available(lola_socket: str) -> bool:
        return os.path.exists(camera_socket_path(lola_socket))

    def _recv(self, n: int) -> bytes | None:
        buf = bytearray()
        while len(buf) < n:
            if self.stop:
                return None
            try:
                chunk = self.sock.recv(min(1 << 20, n - len(buf)))
            except TimeoutError:
                self.stats["silent_0_5s"] += 1
                continue
            except OSError:
                return None
            if not chunk:
                if buf:
                    self.stats["truncated_frame"] += 1
                return None
            buf += chunk
        return bytes(buf)

    def _run(self) -> None:
        while not self.stop:
            head = self._recv(HEADER.size)
            if head is None:
                break
            try:
                h = unpack_header(head)
            except WireError as e:
                self.stats[str(e)] += 1
                break  # framing lost: a stream cannot resynchronise safely
            payload = self._recv(h.payload_bytes)
            if payload is None:
                break
            img = np.frombuffer(payload, np.uint8).reshape(h.height, h.width, 2)
            dev = self.upper if h.camera == 0 else self.lower
            dev.put(
                CapturedFrame(
                    dev.name, img, h.exposure_s, h.sequence, h.episode, h.start_pose, h.tally
                )
            )
        if not self.stop:
            self.stats["closed"] += 1
        self.upper.close()
        self.lower.close()

    def close(self) -> None:
        self.stop = True
        with contextlib.suppress(OSError):
            self.sock.shutdown(socket.SHUT_RDWR)
        self.thread.join(timeout=2.0)
        self.sock.close()


class V4l2Camera:
    """One NAO camera through OpenCV's V4L2 back end, read on its own thread."""

    def __init__(self, name: str, device: str, size: tuple[int, int], fps: float) -> None:
        import cv2

        if not os.path.exists(device):
            raise CameraUnavailable(
                f"no {name} camera: {device} does not exist (this is not a NAO; for the simulated "
                "one start `goalie robot-sim` with the same --socket)"
            )
        cap = cv2.VideoCapture(device, cv2.CAP_V4L2)
        if not cap.isOpened():
            raise CameraUnavailable(f"cannot open {device} with V4L2")
        cap.set(cv2.CAP_PROP_FOURCC, cv2.VideoWriter.fourcc(*"YUYV"))
        cap.set(cv2.CAP_PROP_FRAME_WIDTH, size[0])
        cap.set(cv2.CAP_PROP_FRAME_HEIGHT, size[1])
        cap.set(cv2.CAP_PROP_FPS, fps)
        cap.set(cv2.CAP_PROP_CONVERT_RGB, 0)
        if hasattr(cv2, "CAP_PROP_READ_TIMEOUT_MSEC"):
            cap.set(cv2.CAP_PROP_READ_TIMEOUT_MSEC, 1000)
        self.cap: Any = cap
        self.name = name
        self.size = size
        self.latest = _Latest(name)
        self.stats = self.latest.stats
        self.stop = False
        self.seq = 0
        self.thread = threading.Thread(target=self._run, name=f"v4l2-{name}", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        import cv2

        w, h = self.size
        while not self.stop:
            ok, buf = self.cap.read()
            t_read = time.monotonic()
            if not ok or buf is None or buf.size != w * h * 2:
                self.stats["bad_reads"] += 1
                time.sleep(0.01)
                continue
            stamp_ms = float(self.cap.get(cv2.CAP_PROP_POS_MSEC))
            # The buffer timestamp, if the driver gives one on this clock; else the read time.
            t = stamp_ms / 1000.0 if 0.0 < t_read - stamp_ms / 1000.0 < 1.0 else t_read
            img = np.ascontiguousarray(buf.reshape(h, w, 2), dtype=np.uint8)
            self.latest.put(CapturedFrame(self.name, img, t, self.seq))
            self.seq += 1
        self.latest.close()

    def read(self, timeout_s: float) -> CapturedFrame | None:
        return self.latest.read(timeout_s)

    def close(self) -> None:
        self.stop = True
        self.thread.join(timeout=2.0)
        self.cap.release()


def open_cameras(lola_socket: str, source: str, lower: bool = True) -> tuple[Any, Any, Any]:
    """(upper, lower, owner to close) for `source` 'auto' (the simulated NAO's socket when it
    exists, else the V4L2 devices), 'socket' or 'v4l2'. Without `lower` the simulated NAO
    renders and sends only the upper camera (the lower device is still opened on a NAO)."""
    if source == "socket" or (source == "auto" and SocketCameras.available(lola_socket)):
        cams = SocketCameras(lola_socket, lower=lower)
        return cams.upper, cams.lower, cams
    upper = V4l2Camera("upper", UPPER_DEVICE, UPPER_SIZE, CAMERA_HZ)
    try:
        lower_cam = V4l2Camera("lower", LOWER_DEVICE, LOWER_SIZE, CAMERA_HZ)
    except CameraUnavailable:
        upper.close()
        raise

    class _Both:
        def close(self) -> None:
            upper.close()
            lower_cam.close()

    return upper.latest, lower_cam.latest, _Both()
