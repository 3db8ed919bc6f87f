"""The dynamic NAO's cost cuts change nothing the simulation computes: the carpet and the other
goal in static bodies of their own (issue 15, the dynamic body's speed)."""

from __future__ import annotations

from collections import Counter

import mujoco
import numpy as np
import pytest

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.motion import BodyCommand
from goalie.sim.dynamic_keeper import DynamicSimulator, dynamic_world_mjcf
from goalie.sim.session import World, load_world


def _cmd(motion: str) -> BodyCommand:
    return BodyCommand(Pose2D(0.0, 0.0, 0.0), (0.0, 0.0, 0.3), 0.0, 0.0, (), motion)


@pytest.fixture(scope="module")
def world() -> World:
    s = Settings()
    s.add_override('sim.body="dynamic"')
    return load_world(s)


def _diving_sim(world: World, ball: FieldXY) -> DynamicSimulator:
    """The dynamic keeper just inside its left post, about to dive left into it."""
    sim = DynamicSimulator(world.field, world.robot, world.sim_params)
    f = world.field
    sim.reset(ball, Pose2D(f.own_goal_line_x + 0.15, f.goal_post_y - 0.3, 0.0), _cmd("stand"))
    return sim


def _contacts(m: mujoco.MjModel, d: mujoco.MjData) -> list[tuple[object, ...]]:
    out = []
    for i in range(d.ncon):
        c = d.contact[i]
        geoms = c.geom.tolist()
        names = tuple(sorted(m.geom(g).name or m.body(m.geom_bodyid[g]).name for g in geoms))
        out.append((names, *c.pos.tolist(), float(c.dist), *c.frame.tolist()))
    return out


def test_static_bodies_give_the_same_contacts(world: World) -> None:
    """The keeper dives into its left post with the ball lying against the post: in every
    state of the dive the world with static bodies finds the same contacts (bit for bit), in
    the same order and with the same accelerations unless the own goal is touched."""
    f = world.field
    sim = _diving_sim(world, FieldXY(f.own_goal_line_x + 0.1, f.goal_post_y))
    m, d = sim.model, sim.data
    assert m.body("carpet_body").id > 0 and m.body("opp_goal").id > 0  # the split world
    flat = mujoco.MjModel.from_xml_string(
        dynamic_world_mjcf(world.field, world.robot, world.sim_params, static_bodies=False)
    )
    fd = mujoco.MjData(flat)
    spec = (
        mujoco.mjtState.mjSTATE_PHYSICS
        | mujoco.mjtState.mjSTATE_CTRL
        | mujoco.mjtState.mjSTATE_WARMSTART
        | mujoco.mjtState.mjSTATE_MOCAP_POS
        | mujoco.mjtState.mjSTATE_MOCAP_QUAT
    )
    state = np.empty(mujoco.mj_stateSize(m, spec))
    seen: Counter[str] = Counter()
    for _ in range(150):
        sim.apply(_cmd("dive_left"))
        sim.step(world.sim_params.motion_steps)
        mujoco.mj_getState(m, d, state, spec)
        for a in ("actuator_gainprm", "actuator_biasprm", "actuator_forcerange", "dof_damping"):
            getattr(flat, a)[:] = getattr(m, a)
        mujoco.mj_setState(flat, fd, state, spec)
        mujoco.mj_forward(m, d)
        mujoco.mj_forward(flat, fd)
        split, whole = _contacts(m, d), _contacts(flat, fd)
        assert Counter(split) == Counter(whole)
        goal = any(n.startswith("own_") for c in split for n in c[0])  # type: ignore[attr-defined]
        if not goal:
            assert split == whole
            np.testing.assert_array_equal(d.qacc, fd.qacc)
        seen.update(n for c in split for n in c[0])  # type: ignore[attr-defined]
    # the dive did touch the carpet and the post, and the ball lay against the post
    posts = sum(k for n, k in seen.items() if n.startswith("own_post"))
    assert seen["carpet"] > 0 and posts > 0 and seen["ball_geom"] > 0
