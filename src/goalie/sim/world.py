"""Generates the MuJoCo world (MJCF) from `FieldGeometry` and the NAO dimensions: carpet, lines,
goals with nets, the ball, and a NAO-V6-sized keeper whose head carries the camera.

Collision groups: the ball collides with everything; the keeper, the goals and the carpet collide
only with the ball (the keeper is driven kinematically through a weld, so it must not fight the
floor). Lines are visual only."""

from __future__ import annotations

import math

import numpy as np

from goalie.geometry.field import FieldGeometry
from goalie.geometry.kinematics import KEEPER_JOINTS, NaoDimensions
from goalie.geometry.transforms import rot_y
from goalie.sim.obstacle import obstacle_mjcf
from goalie.sim.params import SimParams
from goalie.sim.realism import WorldParams, ball_visual, world_assets, world_bodies

_WHITE = "0.95 0.95 0.95 1"
_YELLOW = "0.95 0.85 0.1 1"


def _f(v: float) -> str:
    return f"{v:.6g}"


def _v(*vals: float) -> str:
    return " ".join(_f(v) for v in vals)


def _line_boxes(field: FieldGeometry) -> list[str]:
    lw = field.dims.line_width_m
    out = []
    for s in field.segments:
        cx, cy = (s.start.x + s.end.x) / 2, (s.start.y + s.end.y) / 2
        half = s.length / 2 + lw / 2
        out.append(
            f'<geom name="line_{s.name}" type="box" material="line" contype="0" conaffinity="0" '
            f'pos="{_v(cx, cy, 0.0006)}" size="{_v(half, lw / 2, 0.0005)}" '
            f'euler="0 0 {_f(s.direction)}"/>'
        )
    c = field.centre_circle
    n = 48
    for i in range(n):
        a0, a1 = 2 * math.pi * i / n, 2 * math.pi * (i + 1) / n
        am = (a0 + a1) / 2
        chord = 2 * c.radius_m * math.sin(math.pi / n)
        r_mid = c.radius_m * math.cos(math.pi / n)
        out.append(
            f'<geom name="circle_{i}" type="box" material="line" contype="0" conaffinity="0" '
            f'pos="{_v(c.centre.x + r_mid * math.cos(am), c.centre.y + r_mid * math.sin(am), 0.0006)}" '
            f'size="{_v(lw / 2, chord / 2 + 0.002, 0.0005)}" euler="0 0 {_f(am)}"/>'
        )
    return out


def _goal(
    field: FieldGeometry, own: bool, params: SimParams, net_material: str = "net"
) -> list[str]:
    sgn = -1.0 if own else 1.0
    posts = [p for p in field.goal_posts if p.own == own]
    r = field.post_radius
    h = field.dims.goal_height_m
    depth = field.dims.goal_depth_m
    px = posts[0].base.x
    py = field.goal_post_y
    bar_z = field.crossbar_axis_z
    back_x = sgn * (field.half_length + depth)
    tag = "own" if own else "opp"
    net = f'solref="{_v(*params.net_solref)}" material="{net_material}" contype="0" conaffinity="1"'
    out = [
        f'<geom name="{tag}_post_{p.side}" type="cylinder" material="goal" contype="0" '
        f'conaffinity="1" fromto="{_v(p.base.x, p.base.y, 0, p.base.x, p.base.y, h)}" size="{_f(r)}"/>'
        for p in posts
    ]
    out.append(
        f'<geom name="{tag}_crossbar" type="cylinder" material="goal" contype="0" conaffinity="1" '
        f'fromto="{_v(px, -py, bar_z, px, py, bar_z)}" size="{_f(r)}"/>'
    )
    mid_x = (px + back_x) / 2
    half_d = abs(back_x - px) / 2
    t = 0.01
    out += [
        f'<geom name="{tag}_net_back" type="box" {net} pos="{_v(back_x + sgn * t, 0, h / 2)}" '
        f'size="{_v(t, py + r, h / 2)}"/>',
        f'<geom name="{tag}_net_left" type="box" {net} pos="{_v(mid_x, py + r + t, h / 2)}" '
        f'size="{_v(half_d, t, h / 2)}"/>',
        f'<geom name="{tag}_net_right" type="box" {net} pos="{_v(mid_x, -(py + r + t), h / 2)}" '
        f'size="{_v(half_d, t, h / 2)}"/>',
        f'<geom name="{tag}_net_top" type="box" {net} pos="{_v(mid_x, 0, h + t)}" '
        f'size="{_v(half_d, py + r, t)}"/>',
    ]
    return out


def _camera_xyaxes(tilt_rad: float) -> str:
    # MuJoCo cameras look along their -z with y up; in the head frame (x forward, y left, z up)
    # that is x_cam = -y_head, y_cam = z_head, tilted down about y_head by the mount's tilt.
    r = rot_y(tilt_rad) @ np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    return _v(*r[:, 0], *r[:, 1])


def _keeper(dims: NaoDimensions, params: SimParams) -> str:
    arm = dims.upper_arm_m + dims.lower_arm_m + dims.hand_offset_x_m
    hy, hz = dims.hip_offset_y_m, dims.hip_offset_z_m
    # Body masses roughly as the NAO's (kg); the total is scaled to `keeper_mass_kg`.
    m = params.keeper_mass_kg / 5.3
    up, lo = dims.upper_camera, dims.lower_camera
    arm_geom = (
        f'type="capsule" size="0.025" fromto="0 0 0 0 0 {_f(-arm)}" mass="{_f(0.35 * m)}" '
        f'material="robot" contype="0" conaffinity="1"'
    )

    def leg(side: str, y: float) -> str:
        return f"""
      <body name="{side}_thigh" pos="0 {_f(y)} {_f(-hz)}" gravcomp="1">
        <joint name="{side}_hip_roll" type="hinge" axis="1 0 0" range="-0.8 0.8"/>
        <joint name="{side}_hip_pitch" type="hinge" axis="0 1 0" range="-1.6 0.5"/>
        <geom type="capsule" size="0.035" fromto="0 0 0 0 0 {_f(-dims.thigh_m)}" mass="{_f(0.4 * m)}"
              material="robot" contype="0" conaffinity="1"/>
        <body name="{side}_tibia" pos="0 0 {_f(-dims.thigh_m)}" gravcomp="1">
          <joint name="{side}_knee" type="hinge" axis="0 1 0" range="-0.1 2.2"/>
          <geom type="capsule" size="0.03" fromto="0 0 0 0 0 {_f(-dims.tibia_m)}" mass="{_f(0.3 * m)}"
                material="robot" contype="0" conaffinity="1"/>
          <body name="{side}_foot" pos="0 0 {_f(-dims.tibia_m)}" gravcomp="1">
            <joint name="{side}_ankle_pitch" type="hinge" axis="0 1 0" range="-1.2 1.0"/>
            <geom type="box" size="0.08 0.045 0.01" pos="0.02 0 {_f(-dims.foot_height_m + 0.01)}"
                  mass="{_f(0.2 * m)}" material="robot" contype="0" conaffinity="1"/>
          </body>
        </body>
      </body>"""

    def arm_body(side: str, y: float) -> str:
        return f"""
      <body name="{side}_arm" pos="0 {_f(y)} {_f(dims.shoulder_offset_z_m)}" gravcomp="1">
        <joint name="{side}_shoulder_pitch" type="hinge" axis="0 1 0" range="-2.1 2.1"/>
        <joint name="{side}_shoulder_roll" type="hinge" axis="1 0 0" range="-3.2 3.2"/>
        <geom {arm_geom}/>
      </body>"""

    return f"""
    <body name="keeper_target" mocap="true" pos="0 0 0.3"/>
    <body name="torso" pos="0 0 0.3">
      <freejoint name="keeper_root"/>
      <geom name="torso_geom" type="box" size="0.05 0.075 0.11" pos="0 0 0.03" mass="{_f(1.5 * m)}"
            material="robot_dark" contype="0" conaffinity="1"/>
      <body name="neck" pos="0 0 {_f(dims.neck_offset_z_m)}" gravcomp="1">
        <joint name="head_yaw" type="hinge" axis="0 0 1" range="-2.09 2.09"/>
        <inertial pos="0 0 0" mass="0.07" diaginertia="1e-4 1e-4 1e-4"/>
        <body name="head" gravcomp="1">
          <joint name="head_pitch" type="hinge" axis="0 1 0" range="-0.68 0.52"/>
          <geom name="head_geom" type="sphere" size="0.06" pos="0 0 0.05" mass="{_f(0.6 * m)}"
                material="robot" contype="0" conaffinity="1"/>
          <camera name="head_cam" pos="{_v(*up.offset_m)}" xyaxes="{_camera_xyaxes(up.tilt_rad)}"
                  fovy="{_f(math.degrees(up.vfov_rad))}"/>
          <camera name="lower_cam" pos="{_v(*lo.offset_m)}" xyaxes="{_camera_xyaxes(lo.tilt_rad)}"
                  fovy="{_f(math.degrees(lo.vfov_rad))}"/>
        </body>
      </body>{arm_body("l", dims.shoulder_offset_y_m)}{arm_body("r", -dims.shoulder_offset_y_m)}{leg("l", hy)}{leg("r", -hy)}
    </body>"""


def ball_rolling_friction(params: SimParams, radius_m: float) -> float:
    """MuJoCo rolling-friction coefficient (metres) giving the configured deceleration.

    A solid sphere rolling without slip under a resisting torque mu_r * m * g decelerates at
    a = mu_r * g / (r * (1 + 2/5)); solve for mu_r."""
    return params.ball_deceleration_m_s2 * 1.4 * radius_m / 9.81


def build_mjcf(
    field: FieldGeometry,
    dims: NaoDimensions,
    params: SimParams,
    with_keeper: bool = True,
    realism: WorldParams | None = None,
    static_bodies: bool = False,
) -> str:
    """The whole world as an MJCF string; with `realism`, the realistic world's hall, robots,
    lights, the SPL ball's print and meshed goal nets (goalie.sim.realism).

    `static_bodies` (the dynamic NAO's world): the carpet and the opponent's goal in static
    bodies of their own instead of the world body. The same geoms and contacts, less collision
    work: MuJoCo tests every collidable body against the world body's geoms through one
    bounding-volume tree, and the carpet's infinite plane in it made every node of that tree
    overlap every body; a static body with a plane is paired with every body and tested
    directly, and a far static body (the other goal) is dropped by the sweep-and-prune. The
    contacts come out in the same order except where a body touches the own goal too (the goal's
    contacts then come before the carpet's: the same forces up to rounding)."""
    cx, cy = field.carpet_half_extents
    r = field.ball_radius
    goal_rgba = _WHITE if params.goal_style == "white" else _YELLOW
    if params.ball_style == "bw":
        ball_tex = (
            '<texture name="ball_tex" type="cube" builtin="checker" rgb1="0.95 0.95 0.95" '
            'rgb2="0.06 0.06 0.06" width="96" height="96"/>'
        )
        ball_mat = '<material name="ball" texture="ball_tex" specular="0.2"/>'
    else:
        ball_tex = ""
        ball_mat = '<material name="ball" rgba="1 0.45 0.05 1" specular="0.2"/>'
    mu_r = ball_rolling_friction(params, r)
    net_mat = "net_mesh" if realism is not None else "net"
    opp_goal = _goal(field, False, params, net_mat)
    carpet = (
        f'<geom name="carpet" type="plane" size="{_v(cx, cy, 0.1)}" material="carpet" contype="0"\n'
        f'          conaffinity="1" friction="{_v(params.ball_sliding_friction, 0.005, mu_r)}" '
        'condim="6"/>'
    )
    if static_bodies:
        # the bodies' order (the other goal, the carpet, then the ball and the keeper) keeps
        # the contacts in the order the world body gave them (see the docstring)
        statics = [
            '<body name="opp_goal">',
            *("  " + g for g in opp_goal),
            "</body>",
            '<body name="carpet_body">',
            "  " + carpet,
            "</body>",
        ]
        carpet, opp_goal = "", statics
    geoms = "\n    ".join(_line_boxes(field) + _goal(field, True, params, net_mat) + opp_goal)
    extra_assets = extra_bodies = ball_mesh = ""
    ball_group = ""
    shadow = 0
    samples = 4
    if realism is not None:
        extra_assets = world_assets(realism) + "\n    " + ball_visual(r)
        extra_bodies = world_bodies(field.carpet_half_extents, realism.shadows)
        # The collision sphere is hidden (group 3); the printed mesh shows and rolls with it.
        ball_group = ' group="3"'
        ball_mesh = (
            '\n      <geom name="ball_print" type="mesh" mesh="ball_mesh" material="ball_print" '
            'contype="0" conaffinity="0" mass="0"/>'
        )
        shadow = realism.shadow_size if realism.shadows else 0
        # No multisampling: the camera model blurs and adds noise (and OSMesa's resolve of
        # the samples in the pixel read-out was most of a frame's render time).
        samples = 0
    keeper = _keeper(dims, params) if with_keeper else ""
    actuators = ""
    equality = ""
    if with_keeper:
        actuators = "\n    ".join(
            f'<position name="{j}" joint="{j}" kp="{_f(params.servo_kp)}" kv="{_f(params.servo_kv)}"/>'
            for j in KEEPER_JOINTS
        )
        equality = (
            f'<weld name="keeper_weld" body1="keeper_target" body2="torso" '
            f'solref="{_v(*params.weld_solref)}"/>'
        )
    return f"""<mujoco model="goalie_field">
  <compiler angle="radian"/>
  <option timestep="{_f(params.physics_dt_s)}" integrator="implicitfast" cone="elliptic"
          noslip_iterations="0"/>
  <visual>
    <quality shadowsize="{shadow}" offsamples="{samples}"/>
    <global offwidth="{max(params.render_width, 640)}" offheight="{max(params.render_height, 480)}"/>
    <headlight ambient="0.45 0.45 0.45" diffuse="0.5 0.5 0.5" specular="0.05 0.05 0.05"/>
    <map znear="0.01" zfar="30"/>
  </visual>
  <default>
    <joint armature="{_f(params.joint_armature)}" damping="0.5" limited="true"/>
  </default>
  <asset>
    <material name="carpet" rgba="0.18 0.52 0.2 1" specular="0" shininess="0"/>
    <material name="line" rgba="{_WHITE}" specular="0" emission="0.2"/>
    <material name="goal" rgba="{goal_rgba}" specular="0.1" emission="0.1"/>
    <material name="net" rgba="0.8 0.8 0.8 0.25" specular="0"/>
    <material name="robot" rgba="0.85 0.85 0.88 1" specular="0.3"/>
    <material name="robot_dark" rgba="0.3 0.35 0.6 1" specular="0.3"/>
    {ball_tex}
    {ball_mat}{extra_assets}
  </asset>
  <worldbody>
    <light name="sun" directional="true" pos="0 0 8" dir="0.2 0.1 -1" diffuse="0.45 0.45 0.45"
           castshadow="false"/>
    {carpet}
    {geoms}
    <body name="ball" pos="0 0 {_f(r)}">
      <freejoint name="ball_free"/>
      <geom name="ball_geom" type="sphere" size="{_f(r)}" mass="{_f(field.dims.ball_mass_kg)}"
            material="ball" contype="1" conaffinity="1" condim="6"
            friction="{_v(params.ball_sliding_friction, 0.005, mu_r)}"
            solref="{_v(*params.ball_restitution_solref)}"{ball_group}/>{ball_mesh}
    </body>{keeper}
    {obstacle_mjcf()}
    {extra_bodies}
  </worldbody>
  <equality>
    {equality}
  </equality>
  <actuator>
    {actuators}
  </actuator>
</mujoco>
"""
