"""The agent feeds the keeper behaviour: game state (argument or default), motion status,
fallen from the port."""

import numpy as np

from goalie.geometry.frames import FieldXY, Pose2D
from goalie.representations.behavior import MotionRequest
from goalie.representations.game import GameState
from goalie.sim.episode import SimPort
from goalie.sim.session import KeeperSession, load_world


def test_agent_passes_game_state_and_fallen(settings):
    world = load_world(settings)
    s = KeeperSession(world)
    try:
        start = Pose2D(-4.15, 0.0, 0.0)
        s.agent.reset(start)
        s.sim.reset(FieldXY(-2.0, 0.0), start, s.agent.initial_posture())
        port = SimPort(s.sim, np.random.default_rng(0))
        rec = s.agent.cycle(port.sensor_frame(False))
        assert rec.behavior.trace[0] == "GameControl:playing"
        rec = s.agent.cycle(port.sensor_frame(False), GameState(state="initial"))
        assert rec.behavior.trace[0] == "GameControl:initial"
        assert rec.behavior.motion.kind == "stand"
        # dive by hand: the port reports the fall from the body, the motion status too
        s.agent.motion.set_request(MotionRequest("dive_left"), rec.behavior.head)
        dt = world.sim_params.motion_steps * world.sim_params.physics_dt_s
        for _ in range(round(2.0 / dt)):  # the dynamic NAO is down about 1 s after the start
            port.apply(s.agent.motion_tick(dt))
            s.sim.step(world.sim_params.motion_steps)
            frame = port.sensor_frame(False)
            if frame.fallen:
                break
        assert frame.fallen and s.agent.motion.status().fallen
        rec = s.agent.cycle(frame)
        assert rec.behavior.trace[:2] == ("GameControl:playing", "Keeper:GettingUp")
    finally:
        s.close()


def test_penalty_shootout_keeper_stays_on_its_line_and_only_blocks(settings):
    from goalie.sim.referee import Referee

    world = load_world(settings)
    s = KeeperSession(world)
    # The other team kicks (team 2), the controller names us (player 1) goalkeeper.
    so = GameState(state="playing", game_phase="penalty_shootout", kicking_team=2)
    p = world.sim_params
    dt = p.motion_steps * p.physics_dt_s
    outcomes, motions = [], set()
    try:
        for ty, v, seed in [(0.4, 1.5, 3), (-0.3, 1.8, 4), (0.65, 1.6, 6)]:
            start = Pose2D(-4.3, 0.0, 0.0)
            s.agent.reset(start)
            s.sim.reset(FieldXY(-3.2, 0.0), start, s.agent.initial_posture())
            s.oracle.rng = np.random.default_rng(seed)
            port = SimPort(s.sim, np.random.default_rng(seed))
            ref = Referee(world.field, p.ball_deceleration_m_s2, p.rest_speed_m_s, p.rest_time_s)
            for cyc in range(30 * 6):
                if cyc == 45:
                    d = np.array([-1.3, ty]) / np.hypot(1.3, ty)
                    s.sim.kick(*(v * d))
                    ref.kicked = True
                rec = s.agent.cycle(port.sensor_frame(False), so)
                assert rec.behavior.trace[0] == "GameControl:penalty_keeper"
                for _ in range(p.cycle_steps // p.motion_steps):
                    port.apply(s.agent.motion_tick(dt))
                    ev = s.sim.step(p.motion_steps)
                    motions.add(s.agent.motion.status().active)
                    bp, bv = s.sim.ball_position(), s.sim.ball_velocity()
                    if ref.kicked:
                        ref.update(
                            s.sim.time,
                            tuple(map(float, bp)),
                            tuple(map(float, bv)),
                            ev.keeper_touched_ball,
                        )
                # on its line (after the kick a dive's fall may shift the feet a little)
                assert abs(s.sim.base_pose.x - start.x) < (0.1 if ref.kicked else 0.05)
                if ref.outcome:
                    break
            outcomes.append(ref.outcome)
    finally:
        s.close()
    # No walking: the policy's blocking motions only (a plant keeps the feet on the line too).
    assert motions <= {"stand", "dive_left", "dive_right", "squat", "plant", "get_up"}
    assert motions & {"dive_left", "dive_right", "squat", "plant"}
    assert outcomes.count("save") >= 2
