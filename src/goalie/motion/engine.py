"""The motion engine: turns behaviour's `MotionRequest` and `HeadRequest` into `BodyCommand`s at
the motion rate.

- Omnidirectional walk with NAO-like speed and acceleration limits (`motion.toml`).
- Keyframe motions (dives, plant, squat, get-up, kick) played from their data files
  (`motion/keyframes.py`, `motion/data/*.toml`) by one player; a motion runs to its end once
  started (it cannot be interrupted); a motion that falls leaves the body on the ground
  (`MotionStatus.fallen`) until `get_up` is requested. A keyframe motion starts on a new request
  (the request must change to something else before the same motion can run again).
- The head slews at limited speed within the NAO's joint limits, unless a motion moves it.

Odometry is what the motion *commanded* (walk velocity integrated, keyframe base motions,
the get-up's move under the torso), as a real walking engine reports it. The noise is not added
here: it belongs to the world, where the true motion differs from the commanded one. The
simulator's port applies the walk slip (`sim.walk_slip`, relative per-step noise) to the true
base motion only, so odometry error = true - commanded, as on a robot whose feet slip.

A body that plays its own joint-space motions (the dynamic NAO's joint layer,
`motion/joint_engine.py`) reports back each tick (`follow`): then `status` is the motion the body
plays (a kick that waits for the walk to stand, then 1.48 s of joint-space kick, not the
keyframe's 0.84 s) and the odometry is its walk's (none in a kick: no keyframe step), as the
robot's motion layer knows them."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from goalie.geometry.frames import Pose2D
from goalie.geometry.kinematics import NaoDimensions
from goalie.module import Contract
from goalie.motion.keyframes import (
    BodyPose,
    MotionData,
    load_motions,
    on_ground_at,
    pose_at,
    resolve,
    standing_pose,
)
from goalie.motion.params import MotionParams as MotionParams  # re-exported: its old home
from goalie.motion.walk import WalkParams, walk_speed
from goalie.representations.behavior import HeadRequest, MotionRequest, WalkRequest
from goalie.representations.motion import BodyCommand, MotionStatus


def _clip(v: float, lo: float, hi: float) -> float:
    return max(lo, min(hi, v))


def _approach(cur: float, target: float, step: float) -> float:
    if target > cur:
        return min(target, cur + step)
    return max(target, cur - step)


JOINT_WALK = WalkParams()
"""The joint-space walk's parameters (the one the dynamic NAO's motion layer runs)."""


def joint_walk_goal(vx: float, vy: float, vtheta: float) -> tuple[float, float, float]:
    """The speeds the joint-space walk takes from a request (`walk_speed`: the translation
    scaled into its top speeds keeping its direction, the turn clipped, then all three scaled
    into the ellipsoid of the top speeds), m/s, m/s, rad/s."""
    return walk_speed(JOINT_WALK, vx, vy, vtheta)


def resolve_walk_limits(params: MotionParams, settings: Any) -> MotionParams:
    """`params` with `walk_limits` 'auto' resolved: 'joint_walk' when `sim.body` (read as a
    setting: the keeper does not import the simulator) is the dynamic body, else 'own'."""
    if params.walk_limits != "auto":
        return params
    dynamic = settings.keeper_body() == "dynamic"
    return replace(params, walk_limits="joint_walk" if dynamic else "own")


_HEAD_JOINTS = ("head_yaw", "head_pitch")
_ZERO = Pose2D(0.0, 0.0, 0.0)
KEYFRAME_KINDS = ("dive_left", "dive_right", "plant", "squat", "get_up", "kick")


class MotionEngine:
    """Walk, keyframe motions and head."""

    NAME = "motion"
    CONTRACT = Contract(("behavior_output",), (), NAME)
    """A sink of the cognition cycle: its `BodyCommand`s come at the motion rate (`tick`)."""

    def __init__(
        self,
        params: MotionParams,
        robot: NaoDimensions,
        motions: dict[str, MotionData] | None = None,
    ) -> None:
        self.params = params
        self.robot = robot
        self.motions = motions if motions is not None else load_motions()
        self.stand_pose = standing_pose(robot, params.stand_knee_rad, params.arm_pitch_rad)
        self._follows = False
        """A body reports back (`follow`): `status` is the body's."""
        self.reset()

    def reset(self, head: tuple[float, float] = (0.0, 0.3)) -> None:
        self.request = MotionRequest()
        self.head_request = HeadRequest(*head)
        self.head_yaw, self.head_pitch = head
        self._head_req: HeadRequest | None = None
        self._head_target = (0.0, 0.0)
        self._walk_req: MotionRequest | None = None
        self._walk_goal = (0.0, 0.0, 0.0)
        self.v = [0.0, 0.0, 0.0]
        self.odometry = Pose2D(0.0, 0.0, 0.0)
        self._odometry_before = self.odometry
        self.active = "stand"
        self.phase_s = 0.0
        self.pose = self.stand_pose
        self.fallen = False
        self._body_pose: BodyPose | None = None
        self._body_joints: list[tuple[str, float]] = []
        self._joints: tuple[tuple[str, float], ...] = ()
        self._joints_key: tuple[BodyPose, float, float] | None = None
        self._still: BodyCommand | None = None
        self._kf: MotionData | None = None
        self._kf_start = self.stand_pose
        self._kf_poses: list[BodyPose] = []
        self._kf_t = 0.0
        self._kf_start_fallen = False
        self._started_kind = ""
        self._body: MotionStatus | None = None

    def set_request(self, motion: MotionRequest, head: HeadRequest) -> None:
        self.request = motion
        self.head_request = head

    def _walk_target(self) -> WalkRequest:
        if self.request.kind in ("walk", "sidestep"):
            return self.request.walk
        return WalkRequest()

    def standing_posture(self) -> BodyCommand:
        """The standing posture with the current head angles, no base motion."""
        return self._command(Pose2D(0.0, 0.0, 0.0), self.stand_pose, None)

    def _command(self, delta: Pose2D, pose: BodyPose, head: dict[str, float] | None) -> BodyCommand:
        key = (pose, self.head_yaw, self.head_pitch)
        still = self._still
        if (
            not head
            and delta is _ZERO
            and key == self._joints_key
            and still is not None
            and still.motion == self.active
        ):
            # Nothing moves: the same command as before (the port can skip it).
            return still
        if head or key != self._joints_key:
            joints = [("head_yaw", self.head_yaw), ("head_pitch", self.head_pitch)]
            if head:
                joints = [(n, head.get(n, v)) for n, v in joints]
            # The body joints of the last pose, reused while it stays (standing, walking).
            if self._body_pose is not pose:
                self._body_pose = pose
                self._body_joints = [(n, v) for n, v in pose.joints if n not in _HEAD_JOINTS]
            joints += self._body_joints
            self._joints = tuple(joints)
            self._joints_key = None if head else key
        cmd = BodyCommand(
            delta,
            pose.torso_offset_m,
            pose.torso_roll_rad,
            pose.torso_pitch_rad,
            self._joints,
            self.active,
        )
        self._still = cmd if delta is _ZERO and self._joints_key is not None else None
        return cmd

    def _start(self, m: MotionData) -> Pose2D:
        """Start keyframe motion `m`; returns the base motion of a rebase (else zero)."""
        delta = Pose2D(0.0, 0.0, 0.0)
        start = self.pose
        if m.rebase:
            ox, oy, oz = start.torso_offset_m
            delta = Pose2D(ox, oy, 0.0)
            start = BodyPose(
                (0.0, 0.0, oz), start.torso_roll_rad, start.torso_pitch_rad, start.joints
            )
        self._kf = m
        self._kf_start = start
        self._kf_poses = resolve(m, start, self.stand_pose)
        self._kf_t = 0.0
        self._kf_start_fallen = self.fallen
        self.active, self.phase_s = m.name, 0.0
        self.v = [0.0, 0.0, 0.0]
        self._started_kind = m.name
        self.pose = start
        return delta

    def _base_motion(self, m: MotionData, t0: float, t1: float) -> Pose2D:
        """Base motion of keyframe motion `m` between t0 and t1 (robot frame)."""
        dx = dy = dth = 0.0
        t = 0.0
        for k in m.keyframes:
            a, b = t, t + k.duration_s
            t = b
            if k.duration_s <= 0:
                continue
            overlap = max(0.0, min(b, t1) - max(a, t0))
            f = overlap / k.duration_s
            dx, dy, dth = (
                dx + f * k.base_delta[0],
                dy + f * k.base_delta[1],
                dth + f * k.base_delta[2],
            )
        return Pose2D(dx, dy, dth)

    def _head(self, dt: float) -> None:
        req = self.head_request
        if req is not self._head_req:  # a new request (once per cognition cycle at most)
            self._head_req = req
            self._head_target = self.robot.clamp_head(req.yaw, req.pitch)
        yaw_t, pitch_t = self._head_target
        if yaw_t == self.head_yaw and pitch_t == self.head_pitch:
            return  # there already
        if not (math.isfinite(yaw_t) and math.isfinite(pitch_t)):
            return
        self.head_yaw = _approach(self.head_yaw, yaw_t, self.robot.head_yaw_speed_rad_s * dt)
        self.head_pitch = _approach(
            self.head_pitch, pitch_t, self.robot.head_pitch_speed_rad_s * dt
        )

    def tick(self, dt: float) -> BodyCommand:
        """Advance the motion by dt seconds."""
        kind = self.request.kind
        self._odometry_before = self.odometry
        if kind != self._started_kind:
            self._started_kind = ""
        self._head(dt)
        delta = _ZERO
        if self._kf is None and kind in KEYFRAME_KINDS and kind != self._started_kind:
            m = self.motions.get(kind)
            allowed = (kind == "get_up") == self.fallen
            if m is not None and allowed:
                delta = self._start(m)
        if self._kf is not None:
            m = self._kf
            t0 = self._kf_t
            self._kf_t = min(m.duration_s, t0 + dt)
            if m.duration_s - self._kf_t < 1e-9:
                self._kf_t = m.duration_s
            self.phase_s += dt
            d = self._base_motion(m, t0, self._kf_t)
            delta = delta.compose(d)
            self.pose = pose_at(m, self._kf_poses, self._kf_start, self._kf_t)
            self.fallen = on_ground_at(m, self._kf_start_fallen, self._kf_t)
            head = None if m.head_controlled else self.pose.joint_map()
            if head is not None:
                self.head_yaw = head.get("head_yaw", self.head_yaw)
                self.head_pitch = head.get("head_pitch", self.head_pitch)
            if self._kf_t >= m.duration_s - 1e-9:
                self._kf = None
                if not m.falls:
                    self.fallen = False
                    self.pose = self.stand_pose
                    self.active, self.phase_s = "stand", 0.0
            self.odometry = self.odometry.compose(delta)
            return self._command(delta, self.pose, None)
        if self.fallen:
            # Lying after a dive or a plant: hold still until get_up is requested.
            self.phase_s += dt
            return self._command(delta, self.pose, None)
        p = self.params
        if self.request is not self._walk_req:  # a new request: its speed limits, once
            self._walk_req = self.request
            w = self._walk_target()
            if not (math.isfinite(w.vx) and math.isfinite(w.vy) and math.isfinite(w.vtheta)):
                w = WalkRequest()  # bad input: stop
            if p.walk_limits == "joint_walk":
                self._walk_goal = joint_walk_goal(w.vx, w.vy, w.vtheta)
            else:
                self._walk_goal = (
                    _clip(w.vx, -p.max_vx_m_s / 2, p.max_vx_m_s),
                    _clip(w.vy, -p.max_vy_m_s, p.max_vy_m_s),
                    _clip(w.vtheta, -p.max_vtheta_rad_s, p.max_vtheta_rad_s),
                )
        tx, ty, tt = self._walk_goal
        a = p.accel_m_s2 * dt
        vx = _approach(self.v[0], tx, a)
        vy = _approach(self.v[1], ty, a)
        vt = _approach(self.v[2], tt, a * 4)
        self.v = [vx, vy, vt]
        moving = abs(vx) > 1e-6 or abs(vy) > 1e-6 or abs(vt) > 1e-6
        name = "walk" if moving else "stand"
        if name != self.active:
            self.active, self.phase_s = name, 0.0
        self.phase_s += dt
        if vx or vy or vt:
            delta = Pose2D(vx * dt, vy * dt, vt * dt)
            self.odometry = self.odometry.compose(delta)
        self.pose = self.stand_pose
        return self._command(delta, self.pose, None)

    def follow(self, body: MotionStatus | None, step: Pose2D | None) -> None:
        """What the body did in the tick after the last `tick`: the motion it plays (None:
        standing or walking as commanded; `JointController.status`) and its odometry (robot
        frame; None: the command's base motion stands), which replaces the tick's commanded base
        motion in `odometry`. From the first call on, `status` follows the body."""
        self._follows = True
        self._body = body
        if step is not None:
            self.odometry = self._odometry_before
            if step.x or step.y or step.theta:
                self.odometry = self.odometry.compose(step)

    def status(self) -> MotionStatus:
        playing = self._kf is not None
        if self._follows:
            if self._body is not None:
                return self._body
            if playing or self.fallen:  # the body stands already (it ended first, or refused)
                return MotionStatus("stand", 0.0, True, False)
        return MotionStatus(self.active, self.phase_s, not playing, self.fallen)

    @staticmethod
    def head_for_target(x: float, y: float, camera_height_m: float) -> HeadRequest:
        """Head angles that centre a robot-relative ground point (metres) in the upper camera."""
        d = math.hypot(x, y)
        return HeadRequest(math.atan2(y, x), math.atan2(camera_height_m, max(d, 0.05)) - 0.02)
