"""The dynamic NAO V6 body: MJCF generated from the body data (`geometry/data/nao_v6.toml` via
`goalie.geometry.nao_model`), and `NaoBody`, the robot side of it at run time (joint commands
in, sensors out), as LoLA would be.

- 26 hinges (25 LoLA joints plus RHipYawPitch, tied to LHipYawPitch by a joint equality as the
  one shared motor ties them); the base is a free joint: nothing holds the torso up but the legs.
- Link masses, CoMs and inertias shifted from the joint origin to the CoM (FACTS-NAO §1.1).
- Collision shapes: capsules for the limbs, a box for the torso, a sphere for the head, the sole's
  box for each foot (FACTS-NAO §1.5, §1.6). No self-collision (the legs may pass through each
  other in the widest stances; the robot's shells would stop them).
- 25 position actuators in LoLA order, ctrlrange = the joint limits; the gain is the motor
  class's kp times the joint's stiffness 0..1; commands are slewed at the motor's no-load speed.
- The motors' torque-speed line (a DC motor at its voltage limit, FACTS-NAO §1.4, data in
  `nao_v6.toml` [gear]): torque = clip(kp s (target - q), +-s stall) - s (stall / no_load) qdot,
  so at most s stall (1 - |qdot| / no_load) drives the joint, a held joint stalls at s stall and
  an unloaded one runs at no more than the no-load speed. The back-EMF term is joint damping
  (MuJoCo integrates it implicitly, stable at any speed), the clip the actuator's forcerange;
  both follow the stiffness (`NaoBody.set_stiffness`), so nothing is computed per physics step.
- Sensors: gyro and accelerometer at the IMU, four touch sensors under each sole at the FSRs.

Names: bodies are the link names with the torso called "torso"; joints and actuators the LoLA
names; the free joint "keeper_root"; cameras "head_cam" (upper) and "lower_cam"."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.kinematics import CameraMount, NaoDimensions
from goalie.geometry.nao_joints import LOLA_JOINTS
from goalie.geometry.nao_model import LinkSpec, MotorSpec, NaoModel
from goalie.geometry.transforms import rot_y
from goalie.jit import njit
from goalie.representations.sensor import FootPressure, ImuReading

FSR_NAMES = ("FL", "FR", "RL", "RR")
"""The four sensors of a foot in LoLA order (front-left, front-right, rear-left, rear-right)."""

GRAVITY_MPS2 = 9.81


def _f(v: float) -> str:
    return f"{v:.6g}"


def _v(*vals: float) -> str:
    return " ".join(_f(v) for v in vals)


def _camera_xyaxes(tilt_rad: float) -> str:
    # MuJoCo cameras look along their -z with y up; in the head frame (x forward, y left, z up)
    # that is x_cam = -y_head, y_cam = z_head, tilted down about y_head by the mount's tilt.
    r = rot_y(tilt_rad) @ np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return _v(*r[:, 0], *r[:, 1])


def _camera(name: str, c: CameraMount) -> str:
    return (
        f'<camera name="{name}" pos="{_v(*c.offset_m)}" xyaxes="{_camera_xyaxes(c.tilt_rad)}" '
        f'fovy="{_f(math.degrees(c.vfov_rad))}"/>'
    )


def _geoms(link: LinkSpec, model: NaoModel) -> list[str]:
    """Collision shapes of a link (FACTS-NAO §1.6, simplified to capsules where it allows)."""
    n = link.name
    side = 1.0 if n.startswith("L") else -1.0
    if n == "torso":
        return ['<geom name="torso_geom" type="box" size="0.05 0.06 0.095" pos="0 0 0.02"/>']
    if n == "Head":
        return ['<geom name="head_geom" type="sphere" size="0.062" pos="0 0 0.055"/>']
    if n.endswith("Biceps"):
        return ['<geom type="capsule" size="0.025" fromto="-0.01 0 0 0.085 0 0"/>']
    if n.endswith("ForeArm"):
        return ['<geom type="capsule" size="0.023" fromto="0 0 0 0.05 0 0"/>']
    if n.endswith("Wrist"):
        return ['<geom type="box" size="0.04 0.025 0.025" pos="0.04 0 0"/>']
    if n.endswith("Hip"):
        return ['<geom type="sphere" size="0.045" pos="0 0 -0.01"/>']
    if n.endswith("Thigh"):
        return ['<geom type="capsule" size="0.035" fromto="0 0 -0.015 0 0 -0.085"/>']
    if n.endswith("Tibia"):
        return ['<geom type="capsule" size="0.033" fromto="0 0 -0.015 0 0 -0.088"/>']
    if n.endswith("Foot"):
        f = model.foot
        half_x = (f.front_m + f.back_m) / 2
        cx = (f.front_m - f.back_m) / 2
        half_y = (f.inner_m + f.outer_m) / 2
        cy = side * (f.outer_m - f.inner_m) / 2
        hz = f.sole_thickness_m / 2
        return [
            f'<geom name="{n}_sole" type="box" class="nao_sole" size="{_v(half_x, half_y, hz)}" '
            f'pos="{_v(cx, cy, -f.height_m + hz)}"/>',
            *_fsr_sites(n[0], model),
        ]
    return []


def _fsr_sites(side: str, model: NaoModel) -> list[str]:
    """Four boxes, one per sensor, tiling the sole around the sensors' centre and reaching a
    little past its edges and below it: a touch sensor sums the contact forces inside."""
    f = model.foot
    pts = f.fsr_left_m if side == "L" else f.fsr_right_m
    sy = 1.0 if side == "L" else -1.0
    x_split = (pts[0][0] + pts[2][0]) / 2
    y_split = sum(p[1] for p in pts) / 4
    x0, x1 = -f.back_m - 0.01, f.front_m + 0.01
    outer, inner = sy * (f.outer_m + 0.01), -sy * (f.inner_m + 0.01)
    y_left, y_right = max(outer, inner), min(outer, inner)
    out = []
    for name, (px, py) in zip(FSR_NAMES, pts, strict=True):
        xa, xb = (x_split, x1) if px > x_split else (x0, x_split)
        ya, yb = (y_split, y_left) if py > y_split else (y_right, y_split)
        out.append(
            f'<site name="{side}Fsr{name}" type="box" group="4" '
            f'pos="{_v((xa + xb) / 2, (ya + yb) / 2, -f.height_m)}" '
            f'size="{_v((xb - xa) / 2, (yb - ya) / 2, 0.008)}"/>'
        )
    return out


def _body(link: LinkSpec, model: NaoModel, dims: NaoDimensions, children: str) -> str:
    xx, yy, zz, xy, xz, yz = link.inertia_com()
    inertial = (
        f'<inertial pos="{_v(*link.com_m)}" mass="{_f(link.mass_kg)}" '
        f'fullinertia="{_v(xx, yy, zz, xy, xz, yz)}"/>'
    )
    inner = [inertial, *_geoms(link, model)]
    if link.name == "torso":
        inner.insert(0, '<freejoint name="keeper_root"/>')
        inner.append(f'<site name="imu" pos="{_v(*model.imu_pos_m)}" size="0.005"/>')
    else:
        m = model.motors[link.motor]
        inner.insert(
            0,
            f'<joint name="{link.joint}" type="hinge" axis="{_v(*link.axis)}" '
            f'range="{_v(link.lower_rad, link.upper_rad)}" damping="{_f(_damping(link, m))}" '
            f'armature="{_f(m.armature_kgm2)}"/>',
        )
    if link.name == "Head":
        inner += [_camera("head_cam", dims.upper_camera), _camera("lower_cam", dims.lower_camera)]
    pos = "" if link.name == "torso" else f' pos="{_v(*link.pos_m)}"'
    body = "\n".join(inner) + children
    return f'\n<body name="{link.name}"{pos} childclass="nao">\n{body}\n</body>'


def _damping(link: LinkSpec, motor: MotorSpec, stiffness: float = 1.0) -> float:
    """A joint's viscous damping, N m s/rad: the gears' own plus the motor's back-EMF at
    `stiffness` (stall / no-load speed: the slope of the torque-speed line). RHipYawPitch has no
    motor of its own (the left one's drives both)."""
    if link.joint == "RHipYawPitch":
        return motor.damping_nms_per_rad
    return motor.damping_nms_per_rad + stiffness * link.stall_nm / link.no_load_radps


@dataclass(frozen=True)
class BodyMjcf:
    """The pieces of MJCF the body adds to a world."""

    default: str
    """`<default>` classes (inside the world's <default>)."""
    body: str
    """The body tree (inside <worldbody>), the torso at `torso_pos`."""
    equality: str
    actuators: str
    sensors: str


def body_mjcf(
    model: NaoModel,
    dims: NaoDimensions,
    torso_pos: tuple[float, float, float] = (0.0, 0.0, 0.32),
    sole_friction: float = 1.0,
) -> BodyMjcf:
    """The MJCF of the body. Geoms are contype 1, conaffinity 2: they collide with anything
    whose conaffinity has bit 1 (the carpet, the goals, the ball) but not with each other."""
    children: dict[str, list[LinkSpec]] = {}
    for link in model.links[1:]:
        children.setdefault(link.parent, []).append(link)

    def tree(link: LinkSpec) -> str:
        return _body(link, model, dims, "".join(tree(c) for c in children.get(link.name, [])))

    torso = tree(model.links[0]).replace(
        '<body name="torso" childclass="nao">',
        f'<body name="torso" pos="{_v(*torso_pos)}" childclass="nao">',
        1,
    )
    default = f"""
    <default class="nao">
      <geom contype="1" conaffinity="2" condim="3" priority="1" friction="0.7 0.005 0.0001"
            solref="0.01 1" material="robot" group="1"/>
      <site rgba="0.9 0.2 0.2 0.3"/>
      <default class="nao_sole">
        <geom friction="{_f(sole_friction)} 0.005 0.0001" condim="3" material="robot_dark"/>
      </default>
    </default>"""
    acts = []
    for j in LOLA_JOINTS:
        link = model.joint(j)
        m = model.motors[link.motor]
        acts.append(
            f'<position name="{j}" joint="{j}" kp="{_f(m.kp_nm_per_rad)}" '
            f'ctrlrange="{_v(link.lower_rad, link.upper_rad)}" '
            f'forcerange="{_v(-link.stall_nm, link.stall_nm)}"/>'
        )
    sensors = ['<gyro name="imu_gyro" site="imu"/>', '<accelerometer name="imu_acc" site="imu"/>']
    for side in "LR":
        sensors += [f'<touch name="{side}Fsr{n}" site="{side}Fsr{n}"/>' for n in FSR_NAMES]
    equality = (
        '<joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" '
        'polycoef="0 1 0 0 0" solref="0.005 1"/>'
    )
    return BodyMjcf(default, torso, equality, "\n".join(acts), "\n".join(sensors))


def standalone_mjcf(
    model: NaoModel,
    dims: NaoDimensions,
    timestep_s: float,
    floor_friction: float = 1.0,
    ball_radius_m: float = 0.0,
    ball_contact: tuple[float, float, float, float] | None = None,
) -> str:
    """The body alone on a flat carpet, for the motion bench and the tests; with a ball (the
    SPL's: 44 g, FACTS-NAO §7) parked out of the way when `ball_radius_m` > 0 (the kick's).
    `ball_contact` (sliding friction, rolling friction m, solref time constant s and damping
    ratio) makes it the simulator's ball (`sim/world.py`: it slides, then rolls and slows as on
    the field); else a plain sphere. Elliptic friction cones as in the simulator's world: with
    pyramidal ones the plant's get-up stood 10 of 10 runs here and 3 of 10 in the world's
    physics."""
    b = body_mjcf(model, dims)
    ball = ""
    if ball_radius_m > 0:
        contact = 'friction="0.3 0.005 0.0001"'
        if ball_contact is not None:
            slide, roll, tc, damp = ball_contact
            contact = f'condim="6" friction="{_v(slide, 0.005, roll)}" solref="{_v(tc, damp)}"'
        ball = (
            f'<body name="ball" pos="5 5 {_f(ball_radius_m)}"><freejoint name="ball"/>'
            f'<geom name="ball" type="sphere" size="{_f(ball_radius_m)}" mass="0.044" '
            f'contype="1" conaffinity="3" {contact} material="robot_dark"/>'
            "</body>"
        )
    return f"""<mujoco model="nao_v6">
  <compiler angle="radian" balanceinertia="true"/>
  <option timestep="{_f(timestep_s)}" integrator="implicitfast" cone="elliptic"/>
  <asset>
    <material name="robot" rgba="0.85 0.85 0.88 1"/>
    <material name="robot_dark" rgba="0.3 0.35 0.6 1"/>
    <material name="carpet" rgba="0.18 0.52 0.2 1"/>
  </asset>
  <default>{b.default}
  </default>
  <worldbody>
    <light directional="true" pos="0 0 5" dir="0 0 -1"/>
    <geom name="carpet" type="plane" size="10 10 0.1" material="carpet" contype="0"
          conaffinity="1" friction="{_f(floor_friction)} 0.005 0.0001"/>
    {b.body}
    {ball}
  </worldbody>
  <equality>{b.equality}</equality>
  <actuator>{b.actuators}</actuator>
  <sensor>{b.sensors}</sensor>
</mujoco>
"""


# --- run time ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class SensorNoise:
    """Standard deviations of the sensor noise (FACTS-NAO §4 has no datasheet values; these
    are of the order the teams' filters assume)."""

    encoder_rad: float = 0.002
    gyro_radps: float = 0.01
    accel_mps2: float = 0.05
    angle_rad: float = 0.005
    fsr_kg: float = 0.02


class NaoBody:
    """The body inside a MuJoCo model/data pair, seen as LoLA sees it: 25 position targets and
    stiffnesses in, encoders, IMU and FSRs out.

    A target past a joint's limit is clamped to it and counted (`clamped`); targets are slewed
    at the motor's no-load speed; stiffness scales the servo gain."""

    def __init__(self, mj_model: object, mj_data: object, model: NaoModel) -> None:
        import mujoco

        self.m = mj_model
        self.d = mj_data
        self.model = model
        m = mj_model
        self._mj = mujoco
        self.act = np.array([m.actuator(j).id for j in LOLA_JOINTS], dtype=np.intp)  # type: ignore[attr-defined]
        a0 = int(self.act[0])
        contiguous = bool((self.act == np.arange(a0, a0 + len(self.act))).all())
        self._ctrl: slice | NDArray[np.intp] = (
            slice(a0, a0 + len(self.act)) if contiguous else self.act
        )
        """Where the targets go in `ctrl` (a slice where the actuators are in LoLA order)."""
        self.qadr = np.array(
            [int(m.joint(j).qposadr[0]) for j in LOLA_JOINTS],  # type: ignore[attr-defined]
            dtype=np.intp,
        )
        self.vadr = np.array(
            [int(m.joint(j).dofadr[0]) for j in LOLA_JOINTS],  # type: ignore[attr-defined]
            dtype=np.intp,
        )
        self.rhyp_qadr = int(m.joint("RHipYawPitch").qposadr[0])  # type: ignore[attr-defined]
        self.root_qadr = int(m.joint("keeper_root").qposadr[0])  # type: ignore[attr-defined]
        self.root_vadr = int(m.joint("keeper_root").dofadr[0])  # type: ignore[attr-defined]
        self.torso = int(m.body("torso").id)  # type: ignore[attr-defined]
        self.imu_site = int(m.site("imu").id)  # type: ignore[attr-defined]
        root = m.body_rootid  # type: ignore[attr-defined]
        self.geoms = [
            g
            for g in range(m.ngeom)  # type: ignore[attr-defined]
            if int(root[int(m.geom_bodyid[g])]) == self.torso  # type: ignore[attr-defined]
        ]
        """The body's own geoms."""
        lim = model.limits()
        self.lower = np.array([lim[j][0] for j in LOLA_JOINTS])
        self.upper = np.array([lim[j][1] for j in LOLA_JOINTS])
        self.speed = np.array([model.joint(j).velocity_radps for j in LOLA_JOINTS])
        self.kp = np.array([model.motors[model.joint(j).motor].kp_nm_per_rad for j in LOLA_JOINTS])
        self.stall = np.array([model.joint(j).stall_nm for j in LOLA_JOINTS])
        """Stall torque per joint at stiffness 1, N m."""
        self.no_load = np.array([model.joint(j).no_load_radps for j in LOLA_JOINTS])
        """No-load speed per joint at stiffness 1, rad/s."""
        self.passive = np.array(
            [model.motors[model.joint(j).motor].damping_nms_per_rad for j in LOLA_JOINTS]
        )
        """The gears' own viscous damping per joint, N m s/rad."""
        self._back_emf = self.stall / self.no_load
        self._sens = {}
        for name in ("imu_gyro", "imu_acc", *(f"{s}Fsr{n}" for s in "LR" for n in FSR_NAMES)):
            s = m.sensor(name)  # type: ignore[attr-defined]
            self._sens[name] = int(s.adr[0])
        self._gyro_adr = self._sens["imu_gyro"]
        self._acc_adr = self._sens["imu_acc"]
        self._fsr_adr = np.array(
            [self._sens[f"{s}Fsr{n}"] for s in "LR" for n in FSR_NAMES], dtype=np.intp
        )
        self._fsr_list = self._fsr_adr.tolist()
        # the data's arrays read or written every motion tick, held once (an attribute access
        # of MuJoCo's bindings builds a new view each time)
        d = mj_data
        self._qpos: NDArray[np.float64] = d.qpos  # type: ignore[attr-defined]
        self._sensordata: NDArray[np.float64] = d.sensordata  # type: ignore[attr-defined]
        self._site_xmat: NDArray[np.float64] = d.site_xmat  # type: ignore[attr-defined]
        self._imu_up: NDArray[np.float64] = self._site_xmat[self.imu_site, 6:9]
        """A view of the IMU site's rotation's third row (world z in the torso frame)."""
        self._ctrl_arr: NDArray[np.float64] = d.ctrl  # type: ignore[attr-defined]
        self.target = np.zeros(len(LOLA_JOINTS))
        self.stiffness = np.ones(len(LOLA_JOINTS))
        self._stiffness_in: object = None
        self._step_dt = (math.nan, self.speed)
        self.clamped = 0
        """How many joint targets past a limit were clamped (counted per joint and command)."""
        self.set_stiffness(self.stiffness)

    # --- commands -------------------------------------------------------------------------
    def set_stiffness(self, stiffness: NDArray[np.float64]) -> None:
        """Stiffness 0..1 per joint (LoLA order): the servo gain, the torque limit and the
        back-EMF damping are the motor's times it. (The same
        array object as the last call is taken as unchanged: callers pass fresh arrays or
        constant ones, never one they changed in place.)"""
        if stiffness is self._stiffness_in:
            return
        self._stiffness_in = stiffness
        s = np.clip(np.asarray(stiffness, float), 0.0, 1.0)
        if np.array_equal(s, self.stiffness) and hasattr(self, "_gain_set"):
            return
        self._gain_set = True
        self.stiffness = s
        g = self.kp * s
        m = self.m
        m.actuator_gainprm[self.act, 0] = g  # type: ignore[attr-defined]
        m.actuator_biasprm[self.act, 1] = -g  # type: ignore[attr-defined]
        # the torque-speed line at this stiffness (see the module's docstring)
        limit = self.stall * s
        m.actuator_forcerange[self.act, 0] = -limit  # type: ignore[attr-defined]
        m.actuator_forcerange[self.act, 1] = limit  # type: ignore[attr-defined]
        m.dof_damping[self.vadr] = self.passive + s * self._back_emf  # type: ignore[attr-defined]

    def command(
        self, targets: NDArray[np.float64], stiffness: NDArray[np.float64], dt_s: float
    ) -> None:
        """Targets (rad, LoLA order) and stiffness for the next `dt_s`: clamped to the limits
        (counted), moved towards at most at the motor's speed."""
        # a NaN target is never sent: the previous one is held (and counted)
        t = np.asarray(targets, dtype=np.float64)
        if self._step_dt[0] != dt_s:
            self._step_dt = (dt_s, self.speed * dt_s)
        # clamp, count, slew in one compiled pass (a dozen numpy calls on 25 values cost more)
        target = self.target.copy()
        self.clamped += servo_targets(t, self.lower, self.upper, target, self._step_dt[1])
        self.target = target
        self._ctrl_arr[self._ctrl] = target
        self.set_stiffness(stiffness)

    def place(
        self,
        angles: NDArray[np.float64],
        xy_yaw: tuple[float, float, float] = (0.0, 0.0, 0.0),
        stiffness: float = 1.0,
        pitch_rad: float = 0.0,
    ) -> None:
        """Teleport: the joints at `angles` (clamped), the torso at heading yaw and pitched by
        `pitch_rad` (pi/2: lying on the front), its lowest point on the ground at (x, y), at
        rest; the targets are the angles."""
        mujoco = self._mj
        a = np.clip(np.asarray(angles, float), self.lower, self.upper)
        d = self.d
        d.qpos[self.qadr] = a  # type: ignore[attr-defined]
        d.qpos[self.rhyp_qadr] = a[7]  # type: ignore[attr-defined]
        r = self.root_qadr
        x, y, yaw = xy_yaw
        cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
        cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
        quat = [cy * cp, -sy * sp, cy * sp, sy * cp]  # yaw, then pitch about the body's y
        d.qpos[r : r + 7] = [x, y, 1.0, *quat]  # type: ignore[attr-defined]
        d.qvel[:] = 0.0  # type: ignore[attr-defined]
        mujoco.mj_kinematics(self.m, d)
        # drop the body so that its lowest geom touches the ground
        low = min(_geom_bottom(self.m, d, g) for g in self.geoms)
        d.qpos[r + 2] -= low - 0.0005  # type: ignore[attr-defined]
        self.target = a.copy()
        d.ctrl[self.act] = a  # type: ignore[attr-defined]
        self.set_stiffness(np.full(len(LOLA_JOINTS), stiffness))
        mujoco.mj_forward(self.m, d)

    # --- sensors --------------------------------------------------------------------------
    def joint_positions(
        self, rng: np.random.Generator | None, noise: SensorNoise
    ) -> NDArray[np.float64]:
        """Encoders, rad, LoLA order (with noise when `rng` is given)."""
        q = np.array(self.d.qpos[self.qadr])  # type: ignore[attr-defined]
        if rng is not None:
            q = q + rng.normal(0.0, noise.encoder_rad, q.shape)
        return q

    def imu(self, rng: np.random.Generator | None, noise: SensorNoise) -> ImuReading:
        """Gyro (rad/s) and accelerometer (m/s^2, +g up at rest) in the torso frame, and the
        board's roll/pitch (here the true attitude plus noise)."""
        sd = self.d.sensordata  # type: ignore[attr-defined]
        g0, a0 = self._sens["imu_gyro"], self._sens["imu_acc"]
        gyro = np.array(sd[g0 : g0 + 3])
        acc = np.array(sd[a0 : a0 + 3])
        r = np.array(self.d.site_xmat[self.imu_site]).reshape(3, 3)  # type: ignore[attr-defined]
        up = r.T @ np.array([0.0, 0.0, 1.0])  # world z in the torso frame
        roll = math.atan2(float(up[1]), float(up[2]))
        pitch = math.atan2(-float(up[0]), math.hypot(float(up[1]), float(up[2])))
        ang = np.array([roll, pitch])
        if rng is not None:
            gyro = gyro + rng.normal(0.0, noise.gyro_radps, 3)
            acc = acc + rng.normal(0.0, noise.accel_mps2, 3)
            ang = ang + rng.normal(0.0, noise.angle_rad, 2)
        return ImuReading(
            (float(gyro[0]), float(gyro[1]), float(gyro[2])),
            (float(acc[0]), float(acc[1]), float(acc[2])),
            (float(ang[0]), float(ang[1])),
        )

    def read(
        self, normals: NormalBlocks, noise: SensorNoise
    ) -> tuple[NDArray[np.float64], ImuReading, FootPressure]:
        """Encoders, IMU and FSRs at once, with noise from `normals`: the same values as
        `joint_positions`, `imu` and `fsr` called in that order with the generator that
        `normals` draws from (41 normals a reading, in the same order), for less per call."""
        w = normals.take(_READ_NORMALS)
        q = self._qpos[self.qadr] + noise.encoder_rad * w[:25]
        # the rest as Python floats from one list each (a numpy call per value group cost more
        # than the arithmetic); the same operations in the same order as numpy's
        z = w[25:].tolist()
        sd = self._sensordata.tolist()
        g0, a0 = self._gyro_adr, self._acc_adr
        # world z in the torso frame: the rotation's third row
        ux, uy, uz = self._imu_up.tolist()
        sg, sa, sn = noise.gyro_radps, noise.accel_mps2, noise.angle_rad
        roll = math.atan2(uy, uz) + sn * z[6]
        pitch = math.atan2(-ux, math.hypot(uy, uz)) + sn * z[7]
        imu = ImuReading(
            (sd[g0] + sg * z[0], sd[g0 + 1] + sg * z[1], sd[g0 + 2] + sg * z[2]),
            (sd[a0] + sa * z[3], sd[a0 + 1] + sa * z[4], sd[a0 + 2] + sa * z[5]),
            (roll, pitch),
        )
        sf = noise.fsr_kg
        f = [max(0.0, sd[a] / GRAVITY_MPS2 + sf * z[8 + i]) for i, a in enumerate(self._fsr_list)]
        return q, imu, FootPressure((f[0], f[1], f[2], f[3]), (f[4], f[5], f[6], f[7]))

    def fsr(self, rng: np.random.Generator | None, noise: SensorNoise) -> FootPressure:
        """The eight FSRs, kg (the normal force under each sensor's quarter of the sole / g)."""
        v = np.array(self.d.sensordata[self._fsr_adr]) / GRAVITY_MPS2  # type: ignore[attr-defined]
        if rng is not None:
            v = np.maximum(0.0, v + rng.normal(0.0, noise.fsr_kg, v.shape))
        f = [float(x) for x in v]
        return FootPressure((f[0], f[1], f[2], f[3]), (f[4], f[5], f[6], f[7]))

    # --- truth (simulator side only) ---------------------------------------------------------
    def torso_pose(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Torso rotation (3x3) and origin (m), world frame."""
        t = self.torso
        return (
            np.array(self.d.xmat[t]).reshape(3, 3),  # type: ignore[attr-defined]
            np.array(self.d.xpos[t]),  # type: ignore[attr-defined]
        )


def _geom_bottom(m: object, d: object, g: int) -> float:
    """Lowest world z of a geom (boxes by their corners, spheres and capsules by their axis)."""
    size = m.geom_size[g]  # type: ignore[attr-defined]
    pos = np.array(d.geom_xpos[g])  # type: ignore[attr-defined]
    rot = np.array(d.geom_xmat[g]).reshape(3, 3)  # type: ignore[attr-defined]
    typ = int(m.geom_type[g])  # type: ignore[attr-defined]
    if typ == 6:  # box
        return float(pos[2] - np.abs(rot[2, :]) @ size)
    if typ == 2:  # sphere
        return float(pos[2] - size[0])
    if typ == 3:  # capsule: half-length along local z
        return float(pos[2] - abs(rot[2, 2]) * size[1] - size[0])
    return float(pos[2])


_READ_NORMALS = 41
"""Normals a noisy reading draws: 25 encoders, 3 gyro, 3 accelerometer, 2 angles, 8 FSRs."""


class NormalBlocks:
    """Standard normal draws from `rng`, fetched in blocks (one numpy call per `block` values
    instead of three per reading): `take(n)` gives the next n of the same sequence as drawing
    them n at a time (numpy's `normal(0, s, n)` is `s` times them)."""

    def __init__(self, rng: np.random.Generator, block: int = 4100) -> None:
        self.rng = rng
        self.block = block
        self._buf: NDArray[np.float64] = np.empty(0)
        self._i = 0

    def take(self, n: int) -> NDArray[np.float64]:
        i = self._i
        if i + n > len(self._buf):
            self._buf = np.concatenate([self._buf[i:], self.rng.standard_normal(self.block)])
            i = 0
        self._i = i + n
        return self._buf[i : i + n]


@njit
def servo_targets(
    t: NDArray[np.float64],
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    target: NDArray[np.float64],
    step: NDArray[np.float64],
) -> int:
    """Moves `target` (in place) towards the commands `t`, clamped to [lower, upper], by at
    most `step` per joint; a NaN command holds the joint's target. Returns how many commands
    were clamped or NaN."""
    clamped = 0
    for i in range(t.shape[0]):
        v = t[i]
        if not math.isfinite(v):
            v = target[i]
            clamped += 1
        else:
            c = min(max(v, lower[i]), upper[i])
            if c != v:
                clamped += 1
            v = c
        dv = min(max(v - target[i], -step[i]), step[i])
        target[i] = target[i] + dv
    return clamped
