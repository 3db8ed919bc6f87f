"""The simulator with the dynamic NAO as the keeper (`sim.body = "dynamic"`): the world of
`sim/world.py` without its kinematic keeper, plus the body of `sim/nao_body.py`. The keeper's
`BodyCommand`s go through the joint-space motion layer (`motion/joint_engine.py`: joint
motions by name, the walk, fall protection) to the 25 position servos, as on the robot; the
robot frame (`base_pose`) is where the feet really are, not where the commands said."""

from __future__ import annotations

import copy
import math
from typing import cast

import mujoco
import numpy as np
from numpy.typing import NDArray

from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import Pose2D
from goalie.geometry.kinematics import NaoDimensions
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX
from goalie.geometry.nao_model import load_nao_model
from goalie.modeling.body_state import is_fallen
from goalie.motion.joint_engine import JointController
from goalie.representations.motion import BodyCommand
from goalie.representations.sensor import FootPressure, ImuReading
from goalie.sim.nao_body import NaoBody, NormalBlocks, SensorNoise, body_mjcf
from goalie.sim.params import SimParams
from goalie.sim.realism import WorldParams
from goalie.sim.simulator import Simulator, SlipNoise
from goalie.sim.world import build_mjcf

_KEEPER_TO_LOLA = {"head_yaw": "HeadYaw", "head_pitch": "HeadPitch"}


def dynamic_world_mjcf(
    field: FieldGeometry,
    dims: NaoDimensions,
    params: SimParams,
    realism: WorldParams | None = None,
    static_bodies: bool = True,
) -> str:
    """The world without the kinematic keeper (the realistic one with `realism`), with the
    dynamic NAO inserted; the carpet and the other goal in static bodies (`build_mjcf`'s
    `static_bodies`: the same contacts for less collision work) unless told otherwise."""
    xml = build_mjcf(field, dims, params, False, realism, static_bodies)
    b = body_mjcf(load_nao_model(), dims, torso_pos=(-field.half_length, 0.0, 0.32))
    parts = {
        "<compiler ": '<compiler balanceinertia="true" ',
        "<default>": "<default>" + b.default,
        "</worldbody>": b.body + "\n  </worldbody>",
        "<equality>": "<equality>\n    " + b.equality,
        "<actuator>": "<actuator>\n    " + b.actuators,
        "</mujoco>": "  <sensor>\n    " + b.sensors + "\n  </sensor>\n</mujoco>",
    }
    for tag, new in parts.items():
        if tag not in xml:
            raise ValueError(f"the world's MJCF has no {tag!r} to put the dynamic body in")
        xml = xml.replace(tag, new, 1)
    if 'material name="robot"' not in xml:
        xml = xml.replace(
            "<asset>",
            '<asset>\n    <material name="robot" rgba="0.85 0.85 0.88 1"/>'
            '\n    <material name="robot_dark" rgba="0.3 0.35 0.6 1"/>',
            1,
        )
    return xml


class DynamicSimulator(Simulator):
    """`Simulator` whose keeper is the dynamic NAO."""

    def _mjcf(self) -> str:
        return dynamic_world_mjcf(self.field, self.robot, self.params, self._realism)

    def _setup_actuators(self) -> None:
        m = self.model
        self.nao = load_nao_model()
        self.body = NaoBody(m, self.data, self.nao)
        self.controller = JointController(self.nao)
        self.noise = SensorNoise()
        self.sensor_rng = np.random.default_rng(0)
        self._normals = NormalBlocks(self.sensor_rng)
        self._motion_dt = self.params.motion_steps * self.params.physics_dt_s
        self._lfoot = m.body("LFoot").id
        self._rfoot = m.body("RFoot").id
        self._joint_qadr = {k: int(m.joint(v).qposadr[0]) for k, v in _KEEPER_TO_LOLA.items()}
        self._sensors: tuple[NDArray[np.float64], ImuReading, FootPressure] | None = None

    def reset(self, ball: object, keeper: Pose2D | None, command: BodyCommand | None) -> None:
        mujoco.mj_resetData(self.model, self.data)
        if self.scene is not None:
            self.scene.data_reset()
        self.last_command = None
        r = self.field.ball_radius
        bx, by = ball.x, ball.y  # type: ignore[attr-defined]
        self.data.qpos[self._ball_qadr : self._ball_qadr + 7] = [bx, by, r, 1, 0, 0, 0]
        self.controller.reset()
        self._sensors = None
        # sensor noise seeded by the episode's start, so a shot runs the same in any worker
        k = keeper if keeper is not None else Pose2D(0.0, 0.0, 0.0)
        self.sensor_rng = np.random.default_rng(abs(hash((bx, by, k.x, k.y, k.theta))))
        self._normals = NormalBlocks(self.sensor_rng)
        if keeper is not None:
            q = self.controller.stand.copy()
            for n, v in command.joints if command is not None else ():
                if n in _KEEPER_TO_LOLA:
                    q[LOLA_JOINT_INDEX[_KEEPER_TO_LOLA[n]]] = v
            self.body.place(q, (keeper.x, keeper.y, keeper.theta))
            self.update_base()
        mujoco.mj_forward(self.model, self.data)

    def read_sensors(self) -> tuple[NDArray[np.float64], ImuReading, FootPressure]:
        """The body's encoders (LoLA order), IMU and FSRs now, with their noise (also kept for
        `body_sensors`)."""
        s = self.body.read(self._normals, self.noise)
        self._sensors = s
        return s

    def apply(self, cmd: BodyCommand, noise: SlipNoise | None = None) -> None:
        """The command through the joint-space motion layer to the servos (no slip is added:
        the feet slip or not under physics)."""
        joints, imu, fsr = self.read_sensors()
        q, s = self.controller.tick(cmd, self._motion_dt, joints, imu, fsr)
        self.body.command(q, s, self._motion_dt)
        self.last_command = cmd
        self.update_base()

    def body_state(self) -> tuple[object, ...]:
        """Besides the base's: the joint-space motion layer (walk phase, motion player, fall
        state), the sensor noise's stream and the servos' targets and stiffness, copied (the
        model and motion data shared)."""
        servos = (self.body.target.copy(), self.body.stiffness.copy())
        return (*super().body_state(), self.controller.copy(), copy.deepcopy(self._normals), servos)

    def restore_body_state(self, state: tuple[object, ...]) -> None:
        *base, controller, normals, servos = state
        super().restore_body_state(tuple(base))
        assert isinstance(controller, JointController) and isinstance(normals, NormalBlocks)
        target, stiffness = cast(tuple[NDArray[np.float64], NDArray[np.float64]], servos)
        self.body.target = target.copy()
        self.body.stiffness = stiffness.copy()
        self.controller = controller.copy()
        self._normals = copy.deepcopy(normals)
        self.sensor_rng = self._normals.rng
        self._sensors = None

    def update_base(self) -> None:
        """`base_pose` from where the feet are now (`apply` does it each tick; a caller driving
        the servos itself, robot-sim's LoLA body, calls it)."""
        xpos = self._xpos
        lx, ly, _ = xpos[self._lfoot].tolist()
        rx, ry, _ = xpos[self._rfoot].tolist()
        rot = self._xmat[self._torso_body].tolist()
        self.base_pose = Pose2D((lx + rx) / 2, (ly + ry) / 2, math.atan2(rot[3], rot[0]))

    def body_sensors(
        self,
    ) -> tuple[tuple[float, ...] | None, ImuReading | None, FootPressure | None]:
        joints, imu, fsr = self._sensors if self._sensors is not None else self.read_sensors()
        return tuple(joints.tolist()), imu, fsr

    def imu_fallen(self) -> bool | None:
        return is_fallen(self.controller.state)

    def joint_layer(self) -> JointController:
        return self.controller

    def body_motion(self) -> str:
        return self.controller.playing
