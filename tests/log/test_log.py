"""The log: exact JSON round trips of the keeper's representations, MCAP files that an MCAP
reader opens with their schemas, rotation and the size limit, damaged files counted."""

from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from goalie.geometry.frames import RobotXY
from goalie.log.codec import from_json, schema_of, to_json
from goalie.log.keeper_log import raw_image
from goalie.log.mcap_log import LogLimits, McapLog, read_log
from goalie.representations.behavior import BehaviorOutput, HeadRequest, MotionRequest, WalkRequest
from goalie.representations.perception import BallPercept, Percepts


def test_round_trip_is_exact_with_nan_and_inf() -> None:
    p = Percepts(
        1.0 / 3.0,
        balls=(
            BallPercept(RobotXY(0.1, math.nan), ((1e-3, 0.0), (0.0, 2e-3)), 0.9, (3.5, 4.25), None),
        ),
        rejected={"x": 2},
    )
    back = from_json(Percepts, json.loads(json.dumps(to_json(p))))
    assert back.time_s == p.time_s and math.isnan(back.balls[0].position.y)
    assert back.balls[0].pixel == (3.5, 4.25) and back.rejected == {"x": 2}
    b = BehaviorOutput(
        MotionRequest("walk", WalkRequest(0.1, -0.2, math.inf)), HeadRequest(0.1, 0.2), ("a", "b")
    )
    assert from_json(BehaviorOutput, json.loads(json.dumps(to_json(b)))) == b
    s = schema_of(BehaviorOutput)
    assert s["properties"]["motion"]["properties"]["kind"]["enum"][0] == "stand"
    with pytest.raises((TypeError, ValueError)):
        from_json(BehaviorOutput, {"motion": {"kind": "fly"}, "head": {"yaw": 0, "pitch": 0}})


def _write(d: Path, n: int, limits: LogLimits) -> McapLog:
    log = McapLog(d, limits)
    log.channel("/x", {"type": "object", "title": "test.X"})
    rng = np.random.default_rng(0)
    for i in range(n):
        log.put("/x", i * 1000, {"i": i, "noise": rng.random(200).tolist()})
    log.close()
    return log


def test_mcap_readable_with_schema(tmp_path: Path) -> None:
    from mcap.reader import make_reader

    log = _write(tmp_path, 50, LogLimits())
    assert log.error is None and log.stats["messages"] == 50
    with log.files[0].open("rb") as f:
        r = make_reader(f)
        msgs = list(r.iter_messages())
        assert len(msgs) == 50
        schema, channel, _ = msgs[0]
        assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
        assert json.loads(schema.data)["title"] == "test.X"
    got = [m.data["i"] for m in read_log(tmp_path)]
    assert got == list(range(50))


def test_rotation_and_size_limit(tmp_path: Path) -> None:
    log = _write(tmp_path, 3000, LogLimits(file_bytes=200_000, max_bytes=600_000))
    assert len(list(tmp_path.glob("*.mcap"))) >= 2 and log.stats["files_deleted"] >= 1
    total = sum(p.stat().st_size for p in tmp_path.glob("*.mcap"))
    assert total <= 600_000 + 400_000  # the limit plus the file being written
    got = [m.data["i"] for m in read_log(tmp_path)]
    assert got == sorted(got) and got[-1] == 2999 and got[0] > 0  # the oldest were dropped


def test_truncated_and_corrupt_files_counted(tmp_path: Path) -> None:
    _write(tmp_path / "a", 400, LogLimits())
    f = next((tmp_path / "a").glob("*.mcap"))
    data = f.read_bytes()
    f.write_bytes(data[: len(data) // 2])
    stats: Counter[str] = Counter()
    got = list(read_log(tmp_path / "a", stats))
    assert len(got) < 400 and sum(v for k, v in stats.items() if k.startswith("corrupt")) == 1
    f.write_bytes(b"\x89MCAP0\r\n" + bytes(range(256)) * 4)
    stats.clear()
    assert list(read_log(f, stats)) == [] and sum(stats.values()) == 1


def test_raw_image_message() -> None:
    img = np.arange(4 * 6 * 2, dtype=np.uint8).reshape(4, 6, 2)
    m = raw_image("upper", img, 12.25)
    assert (
        m["encoding"] == "yuyv"
        and m["step"] == 12
        and m["timestamp"] == {"sec": 12, "nsec": 250000000}
    )
