"""The keeper's log: MCAP files (zstd chunks) of JSON messages, one JSON schema per channel, so
that MCAP viewers (Foxglove, `mcap` CLI) open them; images as `foxglove.RawImage` (encoding
"yuyv", data base64 as Foxglove's JSON encoding has it).

Writing never blocks the caller: messages go through a queue to a writer thread (the motion
thread logs every 12 ms cycle). A log is a directory of `PREFIX-NNNN.mcap` files, one series
per writing process: a file is closed and the next begun past `file_bytes`; past `max_bytes` in
all, the oldest file of the series is deleted (a ring of the newest minutes). A full queue
drops messages, counted."""

from __future__ import annotations

import contextlib
import json
import queue
import threading
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, BinaryIO

from goalie.log.codec import to_json

RAW_IMAGE_SCHEMA: dict[str, Any] = {
    "title": "foxglove.RawImage",
    "type": "object",
    "properties": {
        "timestamp": {
            "type": "object",
            "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}},
        },
        "frame_id": {"type": "string"},
        "width": {"type": "integer"},
        "height": {"type": "integer"},
        "encoding": {"type": "string"},
        "step": {"type": "integer"},
        "data": {"type": "string", "contentEncoding": "base64"},
    },
}


@dataclass(frozen=True)
class LogLimits:
    file_bytes: int = 64 * 1024 * 1024
    """Begin a new file past this size, bytes."""
    max_bytes: int = 2 * 1024 * 1024 * 1024
    """Delete the oldest files past this total, bytes."""
    queue_messages: int = 4096
    """Messages waiting for the writer at most (more are dropped, counted)."""


class McapLog:
    """A log being written; `put` from any thread."""

    def __init__(
        self, directory: Path, limits: LogLimits | None = None, prefix: str = "keeper"
    ) -> None:
        self.prefix = prefix
        self.dir = directory
        self.dir.mkdir(parents=True, exist_ok=True)
        self.limits = limits or LogLimits()
        self.schemas: dict[str, dict[str, Any]] = {}
        self.q: queue.Queue[tuple[str, int, Any] | None] = queue.Queue(self.limits.queue_messages)
        self.stats: Counter[str] = Counter()
        self.files: list[Path] = []
        self.bytes_deleted = 0
        self._n = 0
        self._f: BinaryIO | None = None
        self._w: Any = None
        self._channels: dict[str, int] = {}
        self.error: str | None = None
        self.thread = threading.Thread(target=self._run, name="log-writer", daemon=True)
        self.thread.start()

    def channel(self, topic: str, schema: dict[str, Any]) -> None:
        """Declare a topic and its schema (before the first `put` on it)."""
        self.schemas[topic] = schema

    def put(self, topic: str, time_ns: int, msg: Any) -> None:
        """Queue one message (a dataclass tree or a JSON-able dict); never blocks."""
        try:
            self.q.put_nowait((topic, time_ns, msg))
        except queue.Full:
            self.stats["dropped_queue_full"] += 1

    def _open(self) -> None:
        from mcap.writer import CompressionType, Writer

        path = self.dir / f"{self.prefix}-{self._n:04d}.mcap"
        self._n += 1
        self._f = path.open("wb")
        self._w = Writer(self._f, compression=CompressionType.ZSTD, chunk_size=1024 * 1024)
        self._w.start(profile="", library="goalie")
        self._channels = {}
        self.files.append(path)

    def _close_file(self) -> None:
        if self._w is not None:
            self._w.finish()
            self._w = None
        if self._f is not None:
            self._f.close()
            self._f = None

    def _rotate(self) -> None:
        self._close_file()
        self._open()
        total = sum(p.stat().st_size for p in self.files if p.exists())
        while total > self.limits.max_bytes and len(self.files) > 1:
            old = self.files.pop(0)
            size = old.stat().st_size
            old.unlink()
            total -= size
            self.bytes_deleted += size
            self.stats["files_deleted"] += 1

    def _write(self, topic: str, t: int, msg: Any) -> None:
        if self._w is None:
            self._open()
        cid = self._channels.get(topic)
        if cid is None:
            schema = self.schemas.get(topic, {"type": "object"})
            sid = self._w.register_schema(
                name=str(schema.get("title", topic.strip("/").replace("/", "."))),
                encoding="jsonschema",
                data=json.dumps(schema).encode(),
            )
            cid = self._w.register_channel(topic=topic, message_encoding="json", schema_id=sid)
            self._channels[topic] = cid
        data = json.dumps(msg if isinstance(msg, dict) else to_json(msg)).encode()
        self._w.add_message(channel_id=cid, log_time=t, publish_time=t, data=data)
        self.stats["messages"] += 1
        assert self._f is not None
        if self._f.tell() > self.limits.file_bytes:
            self._rotate()

    def _run(self) -> None:
        while True:
            item = self.q.get()
            if item is None:
                break
            if self.error is not None:
                continue
            try:
                self._write(*item)
            except (OSError, TypeError, ValueError) as e:
                self.error = f"{type(e).__name__}: {e}"
        with contextlib.suppress(OSError):
            self._close_file()

    def close(self, timeout_s: float = 30.0) -> None:
        try:
            self.q.put(None, timeout=timeout_s)
        except queue.Full:
            self.stats["dropped_at_close"] += 1
        self.thread.join(timeout=timeout_s)

    def total_bytes(self) -> int:
        return sum(p.stat().st_size for p in self.files if p.exists()) + 0


@dataclass(frozen=True)
class LogMessage:
    topic: str
    time_ns: int
    data: Any
    """The decoded JSON."""


def log_files(path: Path) -> list[Path]:
    if path.is_dir():
        # The run's settings (meta-*) first, then each process's series in order.
        return sorted(path.glob("*.mcap"), key=lambda p: (not p.name.startswith("meta-"), p.name))
    return [path]


def read_log(path: Path, stats: Counter[str] | None = None) -> Iterator[LogMessage]:
    """The messages of a log (a directory or one .mcap file) in file order. A truncated or
    corrupt file ends its part of the log, counted in `stats`; the next file goes on."""
    from mcap.records import Channel, Message
    from mcap.stream_reader import StreamReader

    stats = stats if stats is not None else Counter()
    for p in log_files(path):
        try:
            f = p.open("rb")
        except OSError:
            stats["unreadable_file"] += 1
            continue
        with f:
            channels: dict[int, str] = {}
            try:
                for rec in StreamReader(f, validate_crcs=True).records:
                    if isinstance(rec, Channel):
                        channels[rec.id] = rec.topic
                    elif isinstance(rec, Message):
                        try:
                            data = json.loads(rec.data)
                        except (ValueError, UnicodeDecodeError):
                            stats["bad_message"] += 1
                            continue
                        yield LogMessage(channels.get(rec.channel_id, "?"), rec.log_time, data)
            except Exception as e:  # the reader and zstd raise many types on a damaged file
                stats[f"corrupt_file:{type(e).__name__}"] += 1
