"""A robot-sized collision obstacle for the `rebound` suite: an upright capsule the size of a
standing NAO that only the ball collides with (like the posts), which an episode places or
parks. A capsule rather than a box: a ball clipping a box's corner flies off sideways or back
almost whatever the offset, one clipping a round body is deflected by an angle that grows
smoothly with the overlap.

Self-contained on purpose: the realistic NAO-shaped robot models (issue 13) can replace
`obstacle_mjcf` / `place_obstacle` without touching the suites or the episode.

Size (FACTS-NAO §1.6, B-Human's SimRobot contact geometry of a NAO V6): width 0.28 m (the
torso box's 120 mm plus both upper arms' 50 mm boxes and the hips' spheres beside it, so a
radius of 0.14 m), height 0.57 m (a standing NAO)."""

from __future__ import annotations

from typing import Any

RADIUS_M = 0.14
"""Half the width of a standing NAO, metres."""
HALF_HEIGHT_M = 0.285
"""Half its height, metres."""
PARKED_POS = (0.0, 0.0, -2.0)
"""Where the obstacle waits when an episode has none: under the centre spot, below the
ground, metres. Not far away: MuJoCo scales the cameras' near clipping plane with the
model's extent, and a body parked 40 m out clipped the ground at the keeper's feet."""
BODY = "obstacle"


def obstacle_mjcf() -> str:
    """The obstacle's MJCF body (a mocap body: placed, not simulated)."""
    x, y, z = PARKED_POS
    half_cyl = HALF_HEIGHT_M - RADIUS_M  # a capsule's size is its radius and half cylinder
    return (
        f'<body name="{BODY}" mocap="true" pos="{x} {y} {z}">'
        f'<geom name="obstacle_geom" type="capsule" size="{RADIUS_M} {half_cyl}" '
        'material="robot" contype="0" conaffinity="1"/></body>'
    )


def place_obstacle(model: Any, data: Any, xy: tuple[float, float] | None) -> None:
    """Stand the obstacle at field `xy` (facing the field), or park it when None. A model
    built without the obstacle is left alone."""
    import mujoco

    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, BODY)
    if bid < 0:
        return
    mid = int(model.body_mocapid[bid])
    data.mocap_pos[mid] = PARKED_POS if xy is None else (xy[0], xy[1], HALF_HEIGHT_M)
    data.mocap_quat[mid] = [1.0, 0.0, 0.0, 0.0]
    mujoco.mj_forward(model, data)
