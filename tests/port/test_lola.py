"""The LoLA codec: the real layout (896 bytes), both Status encodings, the battery order, and
hostile messages dropped and counted."""

from __future__ import annotations

import math
from dataclasses import replace

import msgpack
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, LOLA_JOINTS
from goalie.port.fuzz import hostile_message, run_fuzz
from goalie.port.lola import (
    SENSOR_KEYS,
    SENSOR_PACKET_BYTES,
    SIM_EPISODE_KEY,
    LolaActuators,
    LolaDecoder,
    LolaError,
    LolaStream,
    decode_actuators,
    decode_sensors,
    default_sensors,
    encode_actuators,
    encode_sensors,
    foot_pressure,
    imu_reading,
)


def _sensors() -> object:
    s = default_sensors()
    pos = tuple(0.01 * (i + 1) for i in range(25))
    return replace(s, position=pos, battery=(0.85, 128.0, -1.2, 31.0), status=(0,) * 24 + (3,))


def test_sensor_message_is_896_bytes_with_the_real_keys() -> None:
    data = encode_sensors(_sensors())  # type: ignore[arg-type]
    assert len(data) == SENSOR_PACKET_BYTES
    m = msgpack.unpackb(data)
    assert set(m) == set(SENSOR_KEYS)
    assert len(m["Position"]) == 25 and len(m["Touch"]) == 14 and len(m["FSR"]) == 8
    # Status as msgpack positive fixints (one byte each), values as float32 (0xca).
    assert data.count(b"\xca") == 4 * 25 + 4 + 3 + 3 + 2 + 2 + 8 + 14


def test_round_trip_and_joint_order() -> None:
    s = _sensors()
    d = decode_sensors(encode_sensors(s))  # type: ignore[arg-type]
    assert LOLA_JOINTS[LOLA_JOINT_INDEX["LKneePitch"]] == "LKneePitch"
    assert d.position[LOLA_JOINT_INDEX["RHand"]] == pytest.approx(0.25, abs=1e-6)
    assert d.position[LOLA_JOINT_INDEX["HeadYaw"]] == pytest.approx(0.01, abs=1e-7)
    assert d.status[-1] == 3 and d.status[0] == 0
    # Battery: charge, status, current, temperature (the three team clients).
    assert d.battery == pytest.approx((0.85, 128.0, -1.2, 31.0), abs=1e-6)


def test_status_as_float_accepted_and_fractional_refused() -> None:
    m = msgpack.unpackb(encode_sensors(default_sensors()))
    m["Status"] = [1.0] * 25
    assert decode_sensors(msgpack.packb(m)).status == (1,) * 25
    m["Status"] = [0.5] * 25
    with pytest.raises(LolaError) as e:
        decode_sensors(msgpack.packb(m))
    assert e.value.reason == "out_of_range"


def test_imu_sign_and_feet() -> None:
    d = default_sensors()
    assert imu_reading(d).accel_mps2[2] == pytest.approx(9.81)
    assert foot_pressure(d).left_kg == d.fsr[:4]


@pytest.mark.parametrize(
    ("mutate", "reason"),
    [
        (lambda m: m.pop("Gyroscope"), "missing_key"),
        (lambda m: m.__setitem__("Position", [0.0] * 24), "wrong_length"),
        (lambda m: m.__setitem__("Position", "abc"), "wrong_type"),
        (lambda m: m.__setitem__("Angles", [math.nan, 0.0]), "nan"),
        (lambda m: m.__setitem__("Touch", [True] * 14), "wrong_type"),
        (lambda m: m.__setitem__("RobotConfig", [1, 2, 3, 4]), "wrong_type"),
    ],
)
def test_bad_sensor_messages_counted(mutate: object, reason: str) -> None:
    m = msgpack.unpackb(encode_sensors(default_sensors()))
    mutate(m)  # type: ignore[operator]
    dec = LolaDecoder()
    assert dec.decode_bytes(msgpack.packb(m)) is None
    assert dec.rejected == {reason: 1}


def test_truncated_and_garbage() -> None:
    data = encode_sensors(default_sensors())
    dec = LolaDecoder()
    assert dec.decode_bytes(data[:500]) is None
    assert dec.decode_bytes(b"\xc1\xc1") is None  # 0xc1 is never used by msgpack
    assert dec.decode_bytes(b"\x05") is None
    assert dec.rejected == {"truncated": 1, "malformed": 1, "not_map": 1}
    assert dec.decode_bytes(data) is not None and dec.accepted == 1


def test_stream_splits_and_resynchronises() -> None:
    data = encode_sensors(default_sensors())
    st_ = LolaStream()
    assert st_.feed(data[:300]) == [] and st_.pending_bytes == 300
    objs = st_.feed(data[300:] + data)
    assert len(objs) == 2 and st_.pending_bytes == 0
    assert st_.feed(b"\xc1" + data) == [] and st_.rejected["malformed"] == 1
    assert len(st_.feed(data)) == 1


def test_actuator_round_trip() -> None:
    a = LolaActuators(
        tuple(0.1 * i for i in range(25)),
        (1.0,) * 25,
        (("Chest", (1.0, 0.0, 0.5)), ("LEye", (0.5,) * 24), ("Skull", (0.0,) * 12)),
        (True, False),
    )
    b = decode_actuators(encode_actuators(a))
    assert b.position == pytest.approx(a.position, abs=1e-6)
    assert b.sonar == (True, False) and dict(b.leds)["Chest"] == pytest.approx((1.0, 0.0, 0.5))
    no_sonar = decode_actuators(encode_actuators(replace(a, sonar=None, leds=())))
    assert no_sonar.sonar is None and no_sonar.sim_body is None
    bad = msgpack.unpackb(encode_actuators(a))
    bad["Stiffness"] = [2.0] * 25
    with pytest.raises(LolaError):
        decode_actuators(msgpack.packb(bad))


@pytest.mark.parametrize("value", [[1, 2], [1.5], "3", [True]])
def test_the_simulators_placement_key_round_trips_and_bad_values_are_refused(
    value: object,
) -> None:
    a = LolaActuators((0.0,) * 25, (1.0,) * 25, sim_episode=7)
    assert decode_actuators(encode_actuators(a)).sim_episode == 7
    bad = msgpack.unpackb(encode_actuators(a))
    bad[SIM_EPISODE_KEY] = value
    with pytest.raises(LolaError):
        decode_actuators(msgpack.packb(bad))


@settings(max_examples=300, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_hostile_messages_never_raise_anything_but_counted(seed: int) -> None:
    import numpy as np

    msg = hostile_message(np.random.default_rng(seed))
    dec = LolaDecoder()
    out = dec.decode_bytes(msg)
    assert (out is None) == (sum(dec.rejected.values()) == 1)
    stream = LolaStream()
    for obj in stream.feed(msg):
        dec.decode(obj)


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=1200))
def test_random_bytes(data: bytes) -> None:
    dec = LolaDecoder()
    dec.decode_bytes(data)
    assert dec.accepted + sum(dec.rejected.values()) == 1


def test_fuzz_run_counts() -> None:
    r = run_fuzz(2000, seed=3)
    assert r["messages"] == 2000
    assert r["accepted"] + sum(r["rejected"].values()) == 2000
    assert r["accepted"] > 0 and len(r["rejected"]) >= 5
