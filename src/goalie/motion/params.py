"""The motion engine's parameters (`motion.toml`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal


@dataclass(frozen=True)
class MotionParams:
    max_vx_m_s: float
    """Forward walk speed limit (backwards: half)."""
    max_vy_m_s: float
    max_vtheta_rad_s: float
    accel_m_s2: float
    """Walk acceleration limit."""
    stand_knee_rad: float
    """Knee bend of the standing / walking posture."""
    arm_pitch_rad: float
    """Shoulder pitch of the standing posture (0 = arms hanging down, negative = forward)."""
    reach_table: str = "auto"
    """'' : the defence motions' reach from forward kinematics of their keyframes (what the
    kinematic body blocks); a name: what the dynamic body blocks, measured under physics
    (motion/data/reach/NAME.json, scripts/reach_tables.py); 'auto': 'dynamic' when the keeper
    drives the dynamic body (`sim.body`), else ''."""
    walk_limits: Literal["auto", "own", "joint_walk"] = "auto"
    """How walk requests are limited (and so what the odometry reports): 'own', by the limits
    above, each alone, with `accel_m_s2` (the kinematic body follows them exactly); 'joint_walk',
    as the joint-space walk that drives the dynamic NAO limits them (`motion/walk.py`
    `WalkParams`: its top speeds combined inside their ellipsoid, backwards 0.6 of forward), so
    the commanded walk, and the odometry, is what that walk is asked to do (the ramp stays
    `accel_m_s2`: the walk ramps its own steps; a slower ramp here would slow it twice);
    'auto': 'joint_walk' when the keeper drives the dynamic body (`sim.body`), else 'own'."""
