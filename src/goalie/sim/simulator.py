"""The MuJoCo world at run time: reset, kick, drive the keeper body, step, render, read truth.

The keeper is kinematic with real contact: its torso follows a mocap target through a weld, its
joints follow position servos, so a ball that hits the moving body bounces off it."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from goalie.geometry.camera import CameraIntrinsics, CameraModel
from goalie.geometry.camera_kernels import camera_in_robot
from goalie.geometry.field import FieldGeometry
from goalie.geometry.frames import FieldXY, Pose2D, wrap_angle
from goalie.geometry.kinematics import BODY_FROM_OPTICAL, KEEPER_JOINTS, NaoDimensions
from goalie.geometry.transforms import Transform3, quat_zxy
from goalie.representations.motion import BodyCommand
from goalie.representations.sensor import FootPressure, GroundTruth, ImuReading
from goalie.sim.errors import RenderUnavailable
from goalie.sim.params import SimParams
from goalie.sim.realism import WorldParams
from goalie.sim.world import build_mjcf

if TYPE_CHECKING:
    from goalie.motion.joint_engine import JointController
    from goalie.sim.realistic_scene import RealisticScene

os.environ.setdefault("MUJOCO_GL", "osmesa")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])

try:
    import mujoco  # MUJOCO_GL must be set before this import
except (RuntimeError, ImportError, OSError) as _e:
    raise RenderUnavailable(
        f"MuJoCo could not start its GL back end (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): {_e}."
        " Use MUJOCO_GL=osmesa with Debian's libosmesa6: apt-get install -y libosmesa6"
    ) from None

# MuJoCo camera frame (x right, y up, z backwards) -> OpenCV optical frame (x right, y down, z fwd)
_MJCAM_FROM_OPTICAL = np.diag([1.0, -1.0, -1.0])

MAX_TORSO_SPEED_M_S = 5.0
"""Bound on the keeper torso's speed (the dive's is 1.5 m/s at its fastest, tested), for the
contact-free fast path of `Simulator.step`."""


@dataclass(frozen=True)
class StepEvents:
    """What happened during `Simulator.step`."""

    keeper_touched_ball: bool = False


_NOTHING = StepEvents()
_TOUCHED = StepEvents(keeper_touched_ball=True)


class SlipNoise:
    """Standard normal draws for the walk slip, three per moving motion tick, fetched from
    `rng` in blocks (one numpy call per `block` values instead of one per tick). The values
    are the same sequence as drawing them three at a time."""

    def __init__(self, rng: np.random.Generator, block: int = 384) -> None:
        self.rng = rng
        self.block = block
        self._buf: list[float] = []
        self._i = 0

    def draw3(self) -> tuple[float, float, float]:
        i = self._i
        if i + 3 > len(self._buf):
            self._buf = self._buf[i:] + self.rng.standard_normal(self.block).tolist()
            i = 0
        self._i = i + 3
        b = self._buf
        return b[i], b[i + 1], b[i + 2]


class Simulator:
    """One MuJoCo world with a ball and (optionally) the keeper."""

    def __init__(
        self,
        field: FieldGeometry,
        robot: NaoDimensions,
        params: SimParams,
        with_keeper: bool = True,
        realism: WorldParams | None = None,
    ) -> None:
        self.field = field
        self.robot = robot
        self.params = params
        self.with_keeper = with_keeper
        real = realism if params.world == "realistic" else None
        self._realism = real
        self.model = mujoco.MjModel.from_xml_string(self._mjcf())
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.scene: RealisticScene | None = None
        """The realistic world's movable parts (None in the clean world)."""
        if real is not None:
            from goalie.sim.realistic_scene import RealisticScene

            n = real.field_robots if params.robots < 0 else params.robots
            if n > 4:
                raise ValueError(f"sim.robots = {n} out of range: 0..4 (or -1)")
            self.scene = RealisticScene(
                m,
                real,
                n,
                (field.half_length, field.half_width),
                field.carpet_half_extents,
                field.goal_post_y,
                field.ball_radius,
                # The model's step (the MJCF rounds physics_dt_s), as the data's time advances.
                params.motion_steps * float(m.opt.timestep),
            )
        self._dt = float(m.opt.timestep)
        # The arrays read every motion tick, held once (each attribute access of MuJoCo's
        # bindings builds a new view: a few microseconds, a dozen times a tick).
        self._xpos = self.data.xpos
        self._xmat = self.data.xmat
        self._qvel = self.data.qvel
        self._ball_body = m.body("ball").id
        self._ball_geom = m.geom("ball_geom").id
        self._ball_qadr = int(m.joint("ball_free").qposadr[0])
        self._ball_vadr = int(m.joint("ball_free").dofadr[0])
        self._renderer: mujoco.Renderer | None = None
        self._lower_renderer: mujoco.Renderer | None = None
        self._keeper_geoms: frozenset[int] = frozenset()
        self._placed_torso: tuple[object, ...] = ()
        self._placed_joints: tuple[tuple[str, float], ...] = ()
        self._joint_index: dict[tuple[str, ...], tuple[NDArray[np.intp], NDArray[np.intp]]] = {}
        if with_keeper:
            torso = m.body("torso").id
            self._torso_body = torso
            self._keeper_geoms = frozenset(
                g for g in range(m.ngeom) if self._is_descendant(int(m.geom_bodyid[g]), torso)
            )
            bg = self._ball_geom
            self._contact_radius_m = self._keeper_reach_m() + float(
                np.linalg.norm(m.geom_pos[bg]) + m.geom_rbound[bg] + m.geom_margin[bg]
            )
            self._setup_actuators()
            self._cam = m.camera("head_cam").id
            self._lower_cam = m.camera("lower_cam").id
            self._root_qadr = int(m.joint("keeper_root").qposadr[0])
            self._root_vadr = int(m.joint("keeper_root").dofadr[0])
        self.base_pose = Pose2D(0.0, 0.0, 0.0)
        """True pose of the keeper's robot frame (feet) on the field."""
        self.last_command: BodyCommand | None = None
        self.intrinsics = CameraIntrinsics.from_fov(
            params.render_width, params.render_height, robot.upper_camera.vfov_rad
        )
        lc = robot.lower_camera
        self.lower_intrinsics = CameraIntrinsics.from_fov(lc.width, lc.height, lc.vfov_rad)

    def _mjcf(self) -> str:
        return build_mjcf(self.field, self.robot, self.params, self.with_keeper, self._realism)

    def _setup_actuators(self) -> None:
        m = self.model
        self._mocap = int(m.body_mocapid[m.body("keeper_target").id])
        self._act = {j: m.actuator(j).id for j in KEEPER_JOINTS}
        self._joint_qadr = {j: int(m.joint(j).qposadr[0]) for j in KEEPER_JOINTS}

    def body_sensors(
        self,
    ) -> tuple[tuple[float, ...] | None, ImuReading | None, FootPressure | None]:
        """Joint encoders (25, LoLA order), IMU and foot sensors; None on the kinematic body."""
        return None, None, None

    def imu_fallen(self) -> bool | None:
        """Fallen as the body's own IMU tells it; None on the kinematic body (no IMU)."""
        return None

    def joint_layer(self) -> JointController | None:
        """The body's own joint-space motion layer (the dynamic NAO's), whose state the robot
        knows (what it plays, its walk's odometry); None on the kinematic body."""
        return None

    def body_motion(self) -> str:
        """The motion the body plays now where it plays its own (the dynamic NAO's joint layer
        starts a kick only once its walk stands, later than the motion engine's); "" on the
        kinematic body, which plays what the motion engine commands."""
        return ""

    def body_state(self) -> tuple[object, ...]:
        """The keeper body's state that lives outside MuJoCo's (for re-simulating from a saved
        MuJoCo state: `bench.hindsight`); `restore_body_state` takes it back, any number of
        times."""
        return (self.base_pose, self.last_command, self._placed_torso, self._placed_joints)

    def restore_body_state(self, state: tuple[object, ...]) -> None:
        self.base_pose, self.last_command, self._placed_torso, self._placed_joints = state  # type: ignore[assignment]

    def _keeper_reach_m(self) -> float:
        """An upper bound, whatever the joint angles, of how far any point of the keeper's
        geoms (with their contact margin) can be from the torso origin: along each geom's chain
        of bodies, the sum of the body offsets (and twice the joint offsets: a hinge off the
        body origin swings it) plus the geom's offset and bounding radius."""
        m = self.model
        torso = self._torso_body
        reach = 0.0
        for g in self._keeper_geoms:
            r = float(np.linalg.norm(m.geom_pos[g]) + m.geom_rbound[g] + m.geom_margin[g])
            b = int(m.geom_bodyid[g])
            while b != torso and b > 0:
                r += float(np.linalg.norm(m.body_pos[b]))
                for j in range(int(m.body_jntadr[b]), int(m.body_jntadr[b] + m.body_jntnum[b])):
                    r += 2.0 * float(np.linalg.norm(m.jnt_pos[j]))
                b = int(m.body_parentid[b])
            reach = max(reach, r)
        return reach

    def _is_descendant(self, body: int, root: int) -> bool:
        while body > 0:
            if body == root:
                return True
            body = int(self.model.body_parentid[body])
        return False

    # --- state ------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.data.time)

    def reset(self, ball: FieldXY, keeper: Pose2D | None, command: BodyCommand | None) -> None:
        """Ball at rest at `ball`; keeper base at `keeper` in the posture of `command`."""
        mujoco.mj_resetData(self.model, self.data)
        if self.scene is not None:
            self.scene.data_reset()
        self.last_command = None
        r = self.field.ball_radius
        self.data.qpos[self._ball_qadr : self._ball_qadr + 7] = [ball.x, ball.y, r, 1, 0, 0, 0]
        if self.with_keeper and keeper is not None and command is not None:
            self.base_pose = keeper
            self._place_body(command, teleport=True)
        mujoco.mj_forward(self.model, self.data)

    def kick(self, vx: float, vy: float) -> None:
        """Give the ball a rolling velocity (m/s, field frame), spin matching (no skid)."""
        r = self.field.ball_radius
        v = self._ball_vadr
        # A free joint's angular velocity is in the body frame: rotate the world spin into it
        # (a ball that has rolled before is not at its reference orientation).
        spin_world = np.array([-vy / r, vx / r, 0.0])
        body_from_world = np.array(self.data.xmat[self._ball_body]).reshape(3, 3).T
        self.data.qvel[v : v + 6] = [vx, vy, 0.0, *(body_from_world @ spin_world)]

    def ball_position(self) -> NDArray[np.float64]:
        return np.array(self.data.xpos[self._ball_body])

    def ball_state(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Ball position (m) and linear velocity (m/s), world frame, as floats (cheap: no
        arrays, for the per-step referee)."""
        px, py, pz = self._xpos[self._ball_body].tolist()
        v = self._ball_vadr
        vx, vy, vz = self._qvel[v : v + 3].tolist()
        return (px, py, pz), (vx, vy, vz)

    def ball_velocity(self) -> NDArray[np.float64]:
        v = self._ball_vadr
        return np.array(self.data.qvel[v : v + 3])

    def set_ball(self, pos: tuple[float, float, float], vel: tuple[float, float, float]) -> None:
        a, v = self._ball_qadr, self._ball_vadr
        self.data.qpos[a : a + 3] = pos
        self.data.qvel[v : v + 6] = [*vel, 0.0, 0.0, 0.0]
        mujoco.mj_forward(self.model, self.data)

    def joint_angle(self, name: str) -> float:
        return float(self.data.qpos[self._joint_qadr[name]])

    def torso_world(self) -> Transform3:
        t = self._torso_body
        return Transform3(np.array(self.data.xmat[t]).reshape(3, 3), np.array(self.data.xpos[t]))

    def torso_up_and_height(self) -> tuple[float, float]:
        """The z component of the torso's z axis (1 upright) and its origin's height, metres
        (what `torso_world` gives, without building a transform)."""
        t = self._torso_body
        return float(self._xmat[t][8]), float(self._xpos[t][2])

    def robot_pose_true(self) -> Pose2D:
        """The keeper's robot frame: the commanded base (feet) pose on the field."""
        return self.base_pose

    def truth(self) -> GroundTruth:
        px, py, pz = self._xpos[self._ball_body].tolist()
        v = self._ball_vadr
        vx, vy = self._qvel[v : v + 2].tolist()
        return GroundTruth(
            robot_pose=self.robot_pose_true(),
            ball_position=FieldXY(px, py),
            ball_velocity=(vx, vy),
            ball_height_m=pz,
        )

    # --- keeper -----------------------------------------------------------------------------
    def _place_body(self, cmd: BodyCommand, teleport: bool) -> None:
        d = self.data
        b = self.base_pose
        # Only what changed is written: standing, the torso target stays; the head moves alone.
        torso = (b, cmd.torso_offset_m, cmd.torso_roll_rad, cmd.torso_pitch_rad)
        if teleport or torso != self._placed_torso:
            self._placed_torso = torso
            ox, oy, oz = cmd.torso_offset_m
            c, s = math.cos(b.theta), math.sin(b.theta)
            pos = (b.x + c * ox - s * oy, b.y + s * ox + c * oy, oz)
            q = quat_zxy(b.theta, cmd.torso_roll_rad, cmd.torso_pitch_rad)
            d.mocap_pos[self._mocap] = pos
            d.mocap_quat[self._mocap] = q
            if teleport:
                a = self._root_qadr
                d.qpos[a : a + 3] = pos
                d.qpos[a + 3 : a + 7] = q
                d.qvel[self._root_vadr : self._root_vadr + 6] = 0.0
        if teleport or cmd.joints != self._placed_joints:
            self._placed_joints = cmd.joints
            names, angles = zip(*cmd.joints, strict=True) if cmd.joints else ((), ())
            idx = self._joint_index.get(names)
            if idx is None:
                idx = (
                    np.array([self._act[n] for n in names], dtype=np.intp),
                    np.array([self._joint_qadr[n] for n in names], dtype=np.intp),
                )
                self._joint_index[names] = idx
            d.ctrl[idx[0]] = angles
            if teleport:
                d.qpos[idx[1]] = angles

    def apply(self, cmd: BodyCommand, noise: SlipNoise | None = None) -> None:
        """Move the body: the base by `cmd.base_delta` (with walk slip when `noise` is given), the
        torso and joints to the command's posture."""
        d = cmd.base_delta
        moving = d.x or d.y or d.theta
        if not moving and cmd is self.last_command:
            return  # the same still command again (the motion engine reuses it)
        if moving:
            if noise is not None and self.params.walk_slip > 0:
                s = self.params.walk_slip
                zx, zy, zt = noise.draw3()
                d = Pose2D(d.x * (1 + s * zx), d.y * (1 + s * zy), d.theta * (1 + s * zt))
            self.base_pose = self.base_pose.compose(d)
        self.last_command = cmd
        self._place_body(cmd, teleport=False)

    # --- stepping -----------------------------------------------------------------------------
    def step(self, n: int) -> StepEvents:
        """Advance n physics steps; report keeper-ball contact."""
        m, d = self.model, self.data
        sc = self.scene
        if sc is not None and sc.moving(d.time) and sc.due(d.time):
            sc.update(d, d.time)
        if not self._keeper_geoms:
            mujoco.mj_step(m, d, n)
            return _NOTHING
        # No keeper geom can touch the ball while it is farther from the torso than the body's
        # reach plus what both can travel in these n steps: then the n steps run in one call,
        # without looking at contacts.
        xpos = self._xpos
        bx, by, bz = xpos[self._ball_body].tolist()
        tx, ty, tz = xpos[self._torso_body].tolist()
        v = self._ball_vadr
        vx, vy, vz = self._qvel[v : v + 3].tolist()
        speed = math.sqrt(vx * vx + vy * vy + vz * vz)
        r = self._contact_radius_m + n * self._dt * (2.0 * speed + MAX_TORSO_SPEED_M_S)
        if (bx - tx) ** 2 + (by - ty) ** 2 + (bz - tz) ** 2 > r * r:
            mujoco.mj_step(m, d, n)
            return _NOTHING
        bg = self._ball_geom
        keeper = self._keeper_geoms
        touched = False
        for _ in range(n):
            mujoco.mj_step(m, d)
            if not touched and d.ncon:
                # A handful of contacts (the ball on the carpet, maybe a post or the keeper):
                # plain ints are cheaper than array masks here.
                for g1, g2 in d.contact.geom.tolist():
                    if (g1 == bg and g2 in keeper) or (g2 == bg and g1 in keeper):
                        touched = True
                        break
        return _TOUCHED if touched else _NOTHING

    # --- camera ---------------------------------------------------------------------------------
    def field_from_camera(self, lower: bool = False) -> Transform3:
        """Exact pose of a head camera's optical frame (upper, or `lower`) in the field frame."""
        c = self._lower_cam if lower else self._cam
        r = np.array(self.data.cam_xmat[c]).reshape(3, 3) @ _MJCAM_FROM_OPTICAL
        return Transform3(r, np.array(self.data.cam_xpos[c]))

    def camera_model(self, lower: bool = False) -> CameraModel:
        """A head camera (the upper, or the `lower` one that sees the feet) in the keeper's robot
        frame, as the robot's kinematics would give."""
        b = self.base_pose
        c_id = self._lower_cam if lower else self._cam
        d = self.data
        rot, pos = np.empty((3, 3)), np.empty(3)
        camera_in_robot(d.cam_xmat[c_id], d.cam_xpos[c_id], b.x, b.y, b.theta, rot, pos)
        k = self.lower_intrinsics if lower else self.intrinsics
        return CameraModel(k, Transform3(rot, pos))

    def _make_renderer(self, height: int, width: int) -> mujoco.Renderer:
        try:
            return mujoco.Renderer(self.model, height, width)
        except Exception as e:  # the GL back end raises various types
            raise RenderUnavailable(
                f"offscreen rendering failed with MUJOCO_GL={os.environ.get('MUJOCO_GL')}: {e}."
                " Install OSMesa: apt-get install -y libosmesa6"
            ) from None

    def _head_renderer(self, lower: bool) -> mujoco.Renderer:
        """The upper or lower head camera's renderer (made on first use), its scene updated."""
        if lower:
            if self._lower_renderer is None:
                k = self.lower_intrinsics
                self._lower_renderer = self._make_renderer(k.height, k.width)
            r = self._lower_renderer
        else:
            if self._renderer is None:
                self._renderer = self._make_renderer(
                    self.params.render_height, self.params.render_width
                )
            r = self._renderer
        r.update_scene(self.data, camera=self._lower_cam if lower else self._cam)
        return r

    def render(self, lower: bool = False) -> NDArray[np.uint8]:
        """The head camera image (the upper one, or the `lower` one at its own resolution),
        RGB uint8 (H, W, 3)."""
        return np.asarray(self._head_renderer(lower).render())

    def render_geom_ids(self, lower: bool = False) -> NDArray[np.int32]:
        """Which geom each pixel of the head camera's image (as `render`) shows, -1 for none:
        the vision truth's visibility test (what the rendered image really hides)."""
        r = self._head_renderer(lower)
        r.enable_segmentation_rendering()
        try:
            seg = np.asarray(r.render())
        finally:
            r.disable_segmentation_rendering()
        ids = seg[:, :, 0].astype(np.int32)
        return np.where(seg[:, :, 1] == int(mujoco.mjtObj.mjOBJ_GEOM), ids, -1)

    def render_topdown(self, width: int = 640, height: int = 480) -> NDArray[np.uint8]:
        """A free camera looking at the own goal from above and behind, for pictures."""
        if self._renderer is None:
            self.render()
        assert self._renderer is not None
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = [-3.3, 0.0, 0.0]
        cam.distance = 5.5
        cam.azimuth = 180.0
        cam.elevation = -45.0
        self._renderer.update_scene(self.data, camera=cam)
        return np.asarray(self._renderer.render())

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        if self._lower_renderer is not None:
            self._lower_renderer.close()
            self._lower_renderer = None


def heading_of(rot: NDArray[np.float64]) -> float:
    """Yaw of a rotation matrix's x axis projected on the ground."""
    return wrap_angle(math.atan2(float(rot[1, 0]), float(rot[0, 0])))


__all__ = ["BODY_FROM_OPTICAL", "RenderUnavailable", "Simulator", "StepEvents", "heading_of"]
