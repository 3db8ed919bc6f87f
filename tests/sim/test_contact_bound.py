"""The keeper-ball contact check skips steps where the ball is beyond the keeper's reach: the
reach must bound every keeper geom in every posture, and touches must still be seen."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from goalie.config import Settings
from goalie.geometry.frames import FieldXY, Pose2D
from goalie.geometry.kinematics import KEEPER_JOINTS
from goalie.motion.engine import MotionEngine, MotionParams
from goalie.sim.session import load_world
from goalie.sim.simulator import Simulator


@pytest.fixture(scope="module")
def sim() -> Simulator:
    w = load_world(Settings())
    return Simulator(w.field, w.robot, w.sim_params)


def test_reach_bounds_every_geom_in_random_postures(sim: Simulator) -> None:
    m, d = sim.model, sim.data
    rng = np.random.default_rng(3)
    reach = sim._keeper_reach_m()
    worst = 0.0
    for _ in range(200):
        for j in KEEPER_JOINTS:
            jid = m.joint(j).id
            lo, hi = m.jnt_range[jid] if m.jnt_limited[jid] else (-np.pi, np.pi)
            d.qpos[sim._joint_qadr[j]] = rng.uniform(lo, hi)
        mujoco.mj_forward(m, d)
        t = d.xpos[sim._torso_body]
        for g in sim._keeper_geoms:
            far = np.linalg.norm(d.geom_xpos[g] - t) + m.geom_rbound[g]
            worst = max(worst, float(far))
    assert worst <= reach
    assert reach < 1.0  # a bound that skips nothing would be useless


def test_a_ball_rolled_into_the_keeper_is_a_touch() -> None:
    w = load_world(Settings())
    sim = Simulator(w.field, w.robot, w.sim_params)
    engine = MotionEngine(Settings().load(MotionParams, MotionEngine.NAME), w.robot)
    x0 = w.field.own_goal_line_x + 0.25
    sim.reset(FieldXY(x0 + 1.0, 0.0), Pose2D(x0, 0.0, 0.0), engine.standing_posture())
    sim.kick(-2.0, 0.0)
    touched = False
    for _ in range(300):
        touched |= sim.step(2).keeper_touched_ball
    assert touched


@pytest.mark.parametrize("kind", ["dive_left", "dive_right", "plant", "squat", "kick"])
def test_the_torso_never_outruns_the_fast_paths_speed_bound(kind: str) -> None:
    """`Simulator.step` runs n steps without looking at contacts while the ball is farther than
    the reach plus what ball and torso can travel; the torso's bound must hold in every motion,
    the get-up after a fall included."""
    from goalie.representations.behavior import HeadRequest, MotionRequest
    from goalie.sim.simulator import MAX_TORSO_SPEED_M_S

    w = load_world(Settings())
    sim = Simulator(w.field, w.robot, w.sim_params)
    engine = MotionEngine(Settings().load(MotionParams, MotionEngine.NAME), w.robot)
    x0 = w.field.own_goal_line_x + 0.25
    sim.reset(FieldXY(0.0, 0.0), Pose2D(x0, 0.0, 0.0), engine.standing_posture())
    engine.set_request(MotionRequest(kind), HeadRequest(0.0, 0.3))  # type: ignore[arg-type]
    dt = w.sim_params.motion_steps * w.sim_params.physics_dt_s
    last = np.array(sim.data.xpos[sim._torso_body])
    fastest = 0.0
    for tick in range(600):  # 4 s
        if tick == 150 and engine.status().fallen:
            engine.set_request(MotionRequest("get_up"), HeadRequest(0.0, 0.3))
        sim.apply(engine.tick(dt))
        sim.step(w.sim_params.motion_steps)
        now = np.array(sim.data.xpos[sim._torso_body])
        fastest = max(fastest, float(np.linalg.norm(now - last)) / dt)
        last = now
    assert engine.status().active != kind  # the motion ran to its end
    assert 0.3 < fastest < MAX_TORSO_SPEED_M_S
