"""Simulator parameters (config `sim.toml`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class SimParams:
    physics_dt_s: float
    """MuJoCo timestep, seconds."""
    cycle_steps: int
    """Physics steps per cognition cycle (camera frame)."""
    motion_steps: int
    """Physics steps per motion tick."""
    ball_deceleration_m_s2: float
    """Rolling deceleration of a free ball on the carpet (FACTS §3), positive m/s^2."""
    ball_sliding_friction: float
    ball_restitution_solref: tuple[float, float]
    """MuJoCo solref (timeconst s, damping ratio) of ball contacts: sets bounciness."""
    net_solref: tuple[float, float]
    """Net contacts: soft and damped, so the net stops the ball."""
    ball_style: Literal["bw", "orange"]
    """The clean world's ball: checkered ("bw") or orange (the realistic world: the SPL
    print)."""
    goal_style: Literal["white", "yellow"]
    render_width: int
    render_height: int
    weld_solref: tuple[float, float]
    """Weld of the keeper's torso to its kinematic target."""
    servo_kp: float
    """Joint position servo stiffness, N m / rad."""
    servo_kv: float
    joint_armature: float
    keeper_mass_kg: float
    time_after_kick_s: float
    """An episode ends this long after the kick at the latest (timeout)."""
    rest_speed_m_s: float
    """Below this the ball counts as at rest."""
    rest_time_s: float
    """The ball must rest this long before the referee ends the episode."""
    walk_slip: float
    """Relative standard deviation of the true walk displacement about the commanded one."""
    odometry_drift_rad_per_m: float
    """Standard deviation of heading drift of odometry per metre walked."""
    body: Literal["kinematic", "dynamic"] = "dynamic"
    """The keeper's body: 'kinematic' (a torso on a weld, joints on servos) or 'dynamic' (the
    NAO V6 under physics, sim/nao_body.py)."""
    world: Literal["clean", "realistic"] = "clean"
    """"clean": the plain field; "realistic": robots, hall, light, camera imperfections and the
    estimated camera pose (goalie.sim.realism, config `world.toml`)."""
    robots: int = -1
    """Other robots on the field in the realistic world, 0..4; -1: `world.field_robots`."""
    odometry_drift_m_per_m: float = 0.0
    """Standard deviation of odometry's scale error (metres per metre walked)."""
    decision_latency_s: float = 0.04
    """The simulated robot's delay from a cycle's frame to the motion acting on its request
    (a real robot's computation and motion pick-up; the cycle itself takes no simulated time),
    s. The port tells the keeper (`SensorFrame.decision_latency_s`) as a robot's port
    estimates it. 0..1; sim.toml's default 0.04 is a NAO's: a keeper that keeps the 30 Hz
    camera rate computes within a frame (0.033 s), and the motion thread picks the request up
    within its 12 ms LoLA cycle (0.006 s on average). The percepts' own age is modelled apart
    (the features tier's one frame, the pixels tier's `world.image_latency_ticks`)."""
