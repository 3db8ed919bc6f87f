"""The NAO V6's LoLA messages (FACTS-NAO §2): msgpack maps over a Unix stream socket, one sensor
message per 12 ms cycle from the robot, one actuator message back.

Pure encode/decode; the sockets live in `goalie.port.client` and `goalie.port.robot_sim`.
Where the clients disagree (FACTS-NAO §2.2):
- `Status` arrives as msgpack integers (B-Human, Nao Devils) or floats (nao_lola): both accepted.
- `Battery` is charge, status, current, temperature (B-Human, HULKs, Nao Devils; nao_lola's
  charge, current, status, temperature order is taken as wrong).
- The accelerometer's raw sign is kept in `LolaSensors.accelerometer`; `imu_reading` negates it as
  B-Human and HULKs do.
Any message that is not a map, lacks a key, has a list of the wrong length, a value of the wrong
type or a NaN/inf is refused with `LolaError(reason)`; `LolaDecoder` counts the reasons."""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from typing import Any

import msgpack

from goalie.geometry.nao_joints import NUM_LOLA_JOINTS
from goalie.representations.sensor import FootPressure, ImuReading

CYCLE_S = 0.012
"""LoLA's cycle: one sensor message every 12 ms (83 Hz)."""
SENSOR_PACKET_BYTES = 896
"""The size of a sensor message with float32 values and integer statuses (FACTS-NAO §2.1)."""
DEFAULT_SOCKET = "/tmp/robocup"

_J = NUM_LOLA_JOINTS
SENSOR_FLOAT_KEYS: dict[str, int] = {
    "Stiffness": _J,
    "Position": _J,
    "Temperature": _J,
    "Current": _J,
    "Battery": 4,
    "Accelerometer": 3,
    "Gyroscope": 3,
    "Angles": 2,
    "Sonar": 2,
    "FSR": 8,
    "Touch": 14,
}
"""Sensor keys with float32 values and their element counts (LoLA's own key order)."""
SENSOR_KEYS: tuple[str, ...] = (*SENSOR_FLOAT_KEYS, "Status", "RobotConfig")

ACTUATOR_LED_KEYS: dict[str, int] = {
    "Chest": 3,
    "LEar": 10,
    "REar": 10,
    "LEye": 24,
    "REye": 24,
    "LFoot": 3,
    "RFoot": 3,
    "Skull": 12,
}
"""Actuator LED keys (floats 0..1) and their counts (FACTS-NAO §2.3)."""

SIM_BODY_KEY = "GoalieSimBody"
"""Simulator-only actuator key, sent only to a body whose RobotConfig body ID starts with
`SIM_BODY_ID_PREFIX`: the shot (placement) the command is meant for, then the kinematic
puppet's base motion and torso placement (dx, dy, dtheta, torso x, y, z, roll, pitch; m, rad),
which a real NAO's legs produce by themselves."""
SIM_BODY_ID_PREFIX = "GOALIE-SIM"
SIM_BODY_COUNT = 9
SIM_PUPPET_ID_PREFIX = SIM_BODY_ID_PREFIX + "-PUPPET"
"""Body ID of the simulator's kinematic puppet (it needs `SIM_BODY_KEY`); any other simulated
body is driven by its joints alone, as a NAO, and is told only the placement it obeys."""
SIM_EPISODE_KEY = "GoalieSimEpisode"
"""Simulator-only actuator key for a simulated body that is not the puppet: [the shot
(placement) the command is meant for]."""
MAX_MESSAGE_BYTES = 65536
"""Anything longer is not a LoLA message (the sensor message is 896 bytes)."""


class LolaError(ValueError):
    """A LoLA message that cannot be used; `reason` is the counter key."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason


@dataclass(frozen=True)
class LolaSensors:
    """One sensor message, values as LoLA sends them (SI units; joint arrays in LoLA order)."""

    position: tuple[float, ...]
    """Joint angles, rad."""
    stiffness: tuple[float, ...]
    """0..1."""
    current: tuple[float, ...]
    """A."""
    temperature: tuple[float, ...]
    """Deg C."""
    status: tuple[int, ...]
    """Per-joint temperature status 0 normal .. 3 critical."""
    accelerometer: tuple[float, float, float]
    """Raw LoLA sign (about (0, 0, -9.81) standing), m/s^2."""
    gyroscope: tuple[float, float, float]
    """rad/s."""
    angles: tuple[float, float]
    """Roll, pitch of the IMU board's fusion, rad."""
    battery: tuple[float, float, float, float]
    """Charge 0..1, status bit flags, current A, temperature deg C."""
    fsr: tuple[float, ...]
    """LFoot FL, FR, RL, RR, RFoot FL, FR, RL, RR, kg."""
    touch: tuple[float, ...]
    """14 buttons and bumpers, 0/1."""
    sonar: tuple[float, float]
    """Left, right, m."""
    robot_config: tuple[str, str, str, str]
    """Body ID, body version, head ID, head version."""

    @property
    def is_simulated(self) -> bool:
        return self.robot_config[0].startswith(SIM_BODY_ID_PREFIX)

    @property
    def is_puppet(self) -> bool:
        """The simulator's kinematic puppet: its legs do not walk; `SIM_BODY_KEY` moves it."""
        return self.robot_config[0].startswith(SIM_PUPPET_ID_PREFIX)


def imu_reading(s: LolaSensors) -> ImuReading:
    """The IMU in the keeper's convention (accelerometer negated as B-Human and HULKs do)."""
    ax, ay, az = s.accelerometer
    return ImuReading(s.gyroscope, (-ax, -ay, -az), s.angles)


def foot_pressure(s: LolaSensors) -> FootPressure:
    f = s.fsr
    return FootPressure((f[0], f[1], f[2], f[3]), (f[4], f[5], f[6], f[7]))


@dataclass(frozen=True)
class LolaActuators:
    """One actuator message (joint arrays in LoLA order)."""

    position: tuple[float, ...]
    """Joint targets, rad."""
    stiffness: tuple[float, ...]
    """0..1."""
    leds: tuple[tuple[str, tuple[float, ...]], ...] = ()
    """(key, values 0..1) for any of ACTUATOR_LED_KEYS."""
    sonar: tuple[bool, bool] | None = None
    """Enable left/right; None leaves the key out (B-Human does)."""
    sim_body: tuple[float, ...] | None = None
    """SIM_BODY_KEY's values, only for the simulator's puppet."""
    sim_episode: int | None = None
    """SIM_EPISODE_KEY's value, only for another simulated body."""


# --- encode ---------------------------------------------------------------------------------


def encode_sensors(s: LolaSensors) -> bytes:
    """The sensor message as LoLA sends it: float32 values, integer statuses."""
    m: dict[str, Any] = {
        "Stiffness": list(s.stiffness),
        "Position": list(s.position),
        "Temperature": list(s.temperature),
        "Current": list(s.current),
        "Battery": list(s.battery),
        "Accelerometer": list(s.accelerometer),
        "Gyroscope": list(s.gyroscope),
        "Angles": list(s.angles),
        "Sonar": list(s.sonar),
        "FSR": list(s.fsr),
        "Touch": list(s.touch),
        "Status": [int(v) for v in s.status],
        "RobotConfig": list(s.robot_config),
    }
    out: bytes = msgpack.packb(m, use_single_float=True)
    return out


def encode_actuators(a: LolaActuators) -> bytes:
    m: dict[str, Any] = {"Position": list(a.position), "Stiffness": list(a.stiffness)}
    for k, v in a.leds:
        m[k] = list(v)
    if a.sonar is not None:
        m["Sonar"] = [bool(a.sonar[0]), bool(a.sonar[1])]
    if a.sim_body is not None:
        m[SIM_BODY_KEY] = list(a.sim_body)
    if a.sim_episode is not None:
        m[SIM_EPISODE_KEY] = [int(a.sim_episode)]
    out: bytes = msgpack.packb(m, use_single_float=True)
    return out


# --- decode ---------------------------------------------------------------------------------


def _floats(m: dict[Any, Any], key: str, n: int) -> tuple[float, ...]:
    if key not in m:
        raise LolaError("missing_key", key)
    v = m[key]
    if not isinstance(v, list | tuple):
        raise LolaError("wrong_type", key)
    if len(v) != n:
        raise LolaError("wrong_length", f"{key}: {len(v)} != {n}")
    out = []
    for x in v:
        # bool is an int in Python; LoLA never sends booleans in a float array.
        if isinstance(x, bool) or not isinstance(x, float | int):
            raise LolaError("wrong_type", key)
        f = float(x)
        if not math.isfinite(f):
            raise LolaError("nan", key)
        out.append(f)
    return tuple(out)


def _status(m: dict[Any, Any]) -> tuple[int, ...]:
    # Integers (B-Human, Nao Devils) or floats (nao_lola): both, if integral and 0..3.
    vals = _floats(m, "Status", _J)
    out = []
    for f in vals:
        if f != int(f) or not 0 <= f <= 3:
            raise LolaError("out_of_range", "Status")
        out.append(int(f))
    return tuple(out)


def _strings(m: dict[Any, Any], key: str, n: int) -> tuple[str, ...]:
    if key not in m:
        raise LolaError("missing_key", key)
    v = m[key]
    if not isinstance(v, list | tuple) or len(v) != n:
        raise LolaError("wrong_length" if isinstance(v, list | tuple) else "wrong_type", key)
    out = []
    for x in v:
        if isinstance(x, bytes):
            x = x.decode("utf-8", "replace")
        if not isinstance(x, str):
            raise LolaError("wrong_type", key)
        out.append(x)
    return tuple(out)


def unpack(data: bytes) -> Any:
    """One msgpack object from exactly `data`; LolaError('truncated'|'malformed') otherwise."""
    if len(data) > MAX_MESSAGE_BYTES:
        raise LolaError("too_long", str(len(data)))
    u = msgpack.Unpacker(
        raw=False,
        strict_map_key=False,
        max_buffer_size=MAX_MESSAGE_BYTES,
        unicode_errors="replace",
    )
    try:
        u.feed(data)
        obj = u.unpack()
    except msgpack.OutOfData:
        raise LolaError("truncated") from None
    except (ValueError, TypeError, msgpack.UnpackException, RecursionError) as e:
        raise LolaError("malformed", type(e).__name__) from None
    if u.tell() != len(data):
        raise LolaError("malformed", "extra data")
    return obj


def sensors_from_map(m: Any) -> LolaSensors:
    if not isinstance(m, dict):
        raise LolaError("not_map", type(m).__name__)
    f = {k: _floats(m, k, n) for k, n in SENSOR_FLOAT_KEYS.items()}
    status = _status(m)
    rc = _strings(m, "RobotConfig", 4)
    b = f["Battery"]
    return LolaSensors(
        position=f["Position"],
        stiffness=f["Stiffness"],
        current=f["Current"],
        temperature=f["Temperature"],
        status=status,
        accelerometer=(f["Accelerometer"][0], f["Accelerometer"][1], f["Accelerometer"][2]),
        gyroscope=(f["Gyroscope"][0], f["Gyroscope"][1], f["Gyroscope"][2]),
        angles=(f["Angles"][0], f["Angles"][1]),
        battery=(b[0], b[1], b[2], b[3]),
        fsr=f["FSR"],
        touch=f["Touch"],
        sonar=(f["Sonar"][0], f["Sonar"][1]),
        robot_config=(rc[0], rc[1], rc[2], rc[3]),
    )


def decode_sensors(data: bytes) -> LolaSensors:
    return sensors_from_map(unpack(data))


def actuators_from_map(m: Any) -> LolaActuators:
    if not isinstance(m, dict):
        raise LolaError("not_map", type(m).__name__)
    pos = _floats(m, "Position", _J)
    stiff = _floats(m, "Stiffness", _J)
    if any(not 0.0 <= s <= 1.0 for s in stiff):
        raise LolaError("out_of_range", "Stiffness")
    leds = tuple((k, _floats(m, k, n)) for k, n in ACTUATOR_LED_KEYS.items() if k in m)
    sonar: tuple[bool, bool] | None = None
    if "Sonar" in m:
        v = m["Sonar"]
        if not isinstance(v, list | tuple) or len(v) != 2:
            raise LolaError("wrong_length", "Sonar")
        if not all(isinstance(x, bool | int) for x in v):
            raise LolaError("wrong_type", "Sonar")
        sonar = (bool(v[0]), bool(v[1]))
    body = _floats(m, SIM_BODY_KEY, SIM_BODY_COUNT) if SIM_BODY_KEY in m else None
    episode = None
    if SIM_EPISODE_KEY in m:
        v = m[SIM_EPISODE_KEY]
        if not isinstance(v, list | tuple) or len(v) != 1:
            raise LolaError("wrong_length", SIM_EPISODE_KEY)
        if isinstance(v[0], bool) or not isinstance(v[0], int):
            raise LolaError("wrong_type", SIM_EPISODE_KEY)
        episode = int(v[0])
    return LolaActuators(pos, stiff, leds, sonar, body, episode)


def decode_actuators(data: bytes) -> LolaActuators:
    return actuators_from_map(unpack(data))


class LolaStream:
    """Splits a byte stream into msgpack objects (LoLA sends maps back to back over a stream
    socket). A malformed stretch is dropped with the rest of the buffer and counted; the stream
    resynchronises on the next read (LoLA messages arrive whole, one per cycle)."""

    def __init__(self) -> None:
        self._buf = b""
        self.rejected: Counter[str] = Counter()

    def feed(self, data: bytes) -> list[Any]:
        """The complete objects now available (a partial one stays buffered)."""
        buf = self._buf + data
        out: list[Any] = []
        while buf:
            u = msgpack.Unpacker(
                raw=False,
                strict_map_key=False,
                max_buffer_size=2 * MAX_MESSAGE_BYTES,
                unicode_errors="replace",
            )
            try:
                u.feed(buf)
                obj = u.unpack()
            except msgpack.OutOfData:
                if len(buf) > MAX_MESSAGE_BYTES:
                    self.rejected["too_long"] += 1
                    buf = b""
                break
            except (ValueError, TypeError, msgpack.UnpackException, RecursionError):
                self.rejected["malformed"] += 1
                buf = b""
                break
            out.append(obj)
            buf = buf[u.tell() :]
        self._buf = buf
        return out

    @property
    def pending_bytes(self) -> int:
        """Bytes of an incomplete object still buffered (a truncated message if the stream
        ends here)."""
        return len(self._buf)


class LolaDecoder:
    """Decodes sensor messages, counting what it drops by reason."""

    def __init__(self) -> None:
        self.rejected: Counter[str] = Counter()
        self.accepted = 0

    def decode(self, obj: Any) -> LolaSensors | None:
        try:
            s = sensors_from_map(obj)
        except LolaError as e:
            self.rejected[e.reason] += 1
            return None
        self.accepted += 1
        return s

    def decode_bytes(self, data: bytes) -> LolaSensors | None:
        try:
            obj = unpack(data)
        except LolaError as e:
            self.rejected[e.reason] += 1
            return None
        return self.decode(obj)


def default_sensors(robot_config: tuple[str, str, str, str] | None = None) -> LolaSensors:
    """A standing robot's sensor message with plausible values (tests, the simulator's defaults)."""
    z = tuple(0.0 for _ in range(_J))
    return LolaSensors(
        position=z,
        stiffness=tuple(1.0 for _ in range(_J)),
        current=z,
        temperature=tuple(30.0 for _ in range(_J)),
        status=tuple(0 for _ in range(_J)),
        accelerometer=(0.0, 0.0, -9.81),
        gyroscope=(0.0, 0.0, 0.0),
        angles=(0.0, 0.0),
        battery=(1.0, 0.0, -1.0, 30.0),
        fsr=(0.6, 0.6, 0.7, 0.7, 0.6, 0.6, 0.7, 0.7),
        touch=tuple(0.0 for _ in range(14)),
        sonar=(2.55, 2.55),
        robot_config=robot_config
        or ("P0000073A07S93700001", "6.0.0", "P0000074A05S8C700002", "6.0.0"),
    )
