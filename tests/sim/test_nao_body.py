"""The dynamic NAO V6 body: the data, the generated MJCF, and that it stands on its own legs."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from goalie.geometry.kinematics import NaoDimensions
from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, LOLA_JOINTS
from goalie.geometry.nao_model import NaoModelError, load_nao_model, parse_model
from goalie.sim.nao_body import NaoBody, SensorNoise, standalone_mjcf

DT = 1.0 / 300.0


def stand_angles() -> np.ndarray:
    """B-Human's stand (FACTS-NAO §5.3) with the arms hanging."""
    q = np.zeros(25)
    for s in "LR":
        q[LOLA_JOINT_INDEX[f"{s}HipPitch"]] = math.radians(-20.05)
        q[LOLA_JOINT_INDEX[f"{s}KneePitch"]] = math.radians(48.03)
        q[LOLA_JOINT_INDEX[f"{s}AnklePitch"]] = math.radians(-27.98)
        q[LOLA_JOINT_INDEX[f"{s}ShoulderPitch"]] = math.radians(90.0)
    q[LOLA_JOINT_INDEX["LShoulderRoll"]] = 0.15
    q[LOLA_JOINT_INDEX["RShoulderRoll"]] = -0.15
    q[LOLA_JOINT_INDEX["LElbowRoll"]] = -0.4
    q[LOLA_JOINT_INDEX["RElbowRoll"]] = 0.4
    return q


@pytest.fixture(scope="module")
def world(nao: NaoDimensions) -> tuple[mujoco.MjModel, mujoco.MjData, NaoBody]:
    nm = load_nao_model()
    m = mujoco.MjModel.from_xml_string(standalone_mjcf(nm, nao, DT))
    d = mujoco.MjData(m)
    return m, d, NaoBody(m, d, nm)


def test_mass_and_inertia_shift() -> None:
    nm = load_nao_model()
    assert nm.total_mass_kg == pytest.approx(5.35943, abs=1e-4)  # B-Human's sum (FACTS-NAO §1.1)
    # the parallel-axis shift reproduces the URDF's inertias about the CoM (FACTS-NAO §1.1)
    thigh = nm.joint("LHipPitch").inertia_com()
    assert thigh[0] == pytest.approx(5.098e-4, rel=0.03)
    assert thigh[1] == pytest.approx(4.654e-4, rel=0.03)
    tibia = nm.joint("LKneePitch").inertia_com()
    assert tibia[0] == pytest.approx(4.462e-4, rel=0.03)
    torso = nm.links[0].inertia_com()
    assert torso[0] == pytest.approx(5.062e-3 - 1.04956 * 0.04342**2, rel=0.03)


def test_model_joints_limits_and_coupling(
    world: tuple[mujoco.MjModel, mujoco.MjData, NaoBody],
) -> None:
    m, _, _ = world
    assert m.nu == 25
    assert [m.actuator(i).name for i in range(m.nu)] == list(LOLA_JOINTS)
    assert m.njnt == 27  # 26 hinges and the free base
    assert m.jnt_type[m.joint("keeper_root").id] == mujoco.mjtJoint.mjJNT_FREE
    assert m.body_mass.sum() == pytest.approx(5.35943, abs=1e-4)
    assert np.allclose(m.jnt_range[m.joint("LKneePitch").id], [-0.0923, 2.1125])
    assert np.allclose(m.jnt_range[m.joint("RHipRoll").id], [-0.7905, 0.3794])
    # the servo's torque at stall (knee: gear 130.85, 7.78 N m) and its back-EMF as damping
    assert np.allclose(m.actuator_forcerange[m.actuator("LKneePitch").id], [-7.78, 7.78])
    assert m.dof_damping[m.joint("LKneePitch").dofadr[0]] == pytest.approx(0.1 + 7.78 / 6.40)
    eq = m.eq("hip_yaw_pitch_coupling")
    assert m.eq_type[eq.id] == mujoco.mjtEq.mjEQ_JOINT
    assert m.nsensor == 2 + 8
    # no mocap, no weld: nothing holds the torso but the legs
    assert m.nmocap == 0


def test_stands_five_seconds_and_sensors(
    world: tuple[mujoco.MjModel, mujoco.MjData, NaoBody],
) -> None:
    m, d, body = world
    mujoco.mj_resetData(m, d)
    q = stand_angles()
    body.place(q)
    z0 = body.torso_pose()[1][2]
    assert z0 == pytest.approx(0.315, abs=0.01)
    hyp_l, hyp_r = m.joint("LHipYawPitch").qposadr[0], m.joint("RHipYawPitch").qposadr[0]
    q_cmd = q.copy()
    q_cmd[LOLA_JOINT_INDEX["LHipYawPitch"]] = -0.1
    for _ in range(int(5.0 / DT)):
        body.command(q_cmd, np.ones(25), DT)
        mujoco.mj_step(m, d)
    rot, pos = body.torso_pose()
    assert pos[2] == pytest.approx(z0, abs=0.02)
    assert rot[2, 2] > 0.98
    assert d.qpos[hyp_r] == pytest.approx(d.qpos[hyp_l], abs=0.01)  # one motor for both
    assert d.qpos[hyp_l] == pytest.approx(-0.1, abs=0.03)
    fsr = body.fsr(None, SensorNoise())
    assert sum(fsr.left_kg) + sum(fsr.right_kg) == pytest.approx(5.36, rel=0.05)
    assert min(fsr.left_kg + fsr.right_kg) > 0.2  # standing flat: every sensor loaded
    imu = body.imu(None, SensorNoise())
    assert imu.accel_mps2[2] == pytest.approx(9.81, abs=0.3)
    assert all(abs(g) < 0.05 for g in imu.gyro_radps)
    rng = np.random.default_rng(1)
    enc = body.joint_positions(rng, SensorNoise())
    assert np.max(np.abs(enc - body.joint_positions(None, SensorNoise()))) < 0.02


def test_limp_body_collapses(world: tuple[mujoco.MjModel, mujoco.MjData, NaoBody]) -> None:
    m, d, body = world
    mujoco.mj_resetData(m, d)
    body.place(stand_angles())
    for _ in range(int(1.5 / DT)):
        body.command(stand_angles(), np.zeros(25), DT)
        mujoco.mj_step(m, d)
    assert body.torso_pose()[1][2] < 0.2


def test_command_clamped_counted_and_slewed(
    world: tuple[mujoco.MjModel, mujoco.MjData, NaoBody],
) -> None:
    m, d, body = world
    mujoco.mj_resetData(m, d)
    body.place(stand_angles())
    before = body.clamped
    q = stand_angles()
    q[LOLA_JOINT_INDEX["LKneePitch"]] = 3.0  # past 2.1125
    q[LOLA_JOINT_INDEX["HeadYaw"]] = math.nan
    body.command(q, np.ones(25), 0.01)
    assert body.clamped - before == 2
    k = LOLA_JOINT_INDEX["LKneePitch"]
    # one 10 ms command moves the target by at most the motor's speed (6.4 rad/s) * 10 ms
    assert body.target[k] == pytest.approx(stand_angles()[k] + 0.0640239, abs=1e-6)
    for _ in range(100):
        body.command(q, np.ones(25), 0.01)
    assert body.target[k] == pytest.approx(2.1125)
    assert np.isfinite(body.target).all()


PINNED_DT = 1.0 / 1000.0


@pytest.fixture(scope="module")
def pinned(nao: NaoDimensions) -> tuple[mujoco.MjModel, mujoco.MjData, NaoBody]:
    """The body with its torso welded 1 m up in the air and no gravity: the joints move only
    by their motors and the loads a test applies."""
    nm = load_nao_model()
    xml = standalone_mjcf(nm, nao, PINNED_DT)
    xml = xml.replace("<equality>", '<equality><weld body1="torso"/>', 1)
    xml = xml.replace('<body name="torso" pos="0 0 0.32"', '<body name="torso" pos="0 0 1"', 1)
    assert 'pos="0 0 1"' in xml
    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.gravity[:] = 0.0
    d = mujoco.MjData(m)
    return m, d, NaoBody(m, d, nm)


def _drive(
    pinned: tuple[mujoco.MjModel, mujoco.MjData, NaoBody],
    joint: str,
    load_nm: float,
    stiffness: float,
    seconds: float,
    from_lower: bool = False,
) -> tuple[float, float, float]:
    """Drive `joint` from mid-range (or from its lower limit) towards its upper limit (the
    target there at once) against a constant `load_nm` (opposing); (speed at the end rad/s,
    motor torque N m, angle moved rad)."""
    m, d, body = pinned
    mujoco.mj_resetData(m, d)
    i = LOLA_JOINT_INDEX[joint]
    lo, hi = body.lower[i], body.upper[i]
    d.qpos[body.qadr[i]] = lo + 0.02 if from_lower else (lo + hi) / 2
    mujoco.mj_forward(m, d)
    q = np.array(d.qpos[body.qadr])
    start = float(q[i])
    body.target = q.copy()
    target = q.copy()
    target[i] = body.upper[i]
    s = np.ones(25)
    s[i] = stiffness
    dof = int(m.joint(joint).dofadr[0])
    for _ in range(round(seconds / PINNED_DT)):
        body.command(target, s, 100.0)  # dt 100 s: no slewing, the whole step at once
        d.qfrc_applied[dof] = -load_nm
        mujoco.mj_step(m, d)
    speed = float(d.qvel[dof])
    # the motor's torque: the servo's (clipped) plus its back-EMF (part of the joint damping)
    emf = stiffness * body.stall[i] / body.no_load[i]
    return (
        speed,
        float(d.actuator_force[body.act[i]]) - emf * speed,
        float(d.qpos[body.qadr[i]]) - start,
    )


@pytest.mark.parametrize("joint", ["LKneePitch", "RHipRoll", "LElbowRoll", "RShoulderPitch"])
def test_motor_stalls_at_its_stall_torque(
    pinned: tuple[mujoco.MjModel, mujoco.MjData, NaoBody], joint: str
) -> None:
    _, _, body = pinned
    stall = body.stall[LOLA_JOINT_INDEX[joint]]
    # a load of 98 % of the stall torque: it creeps; 102 %: it is pushed back
    v_under, torque, _ = _drive(pinned, joint, 0.98 * stall, 1.0, 0.3)
    assert torque == pytest.approx(stall, rel=0.03)
    assert 0.0 < v_under < 0.05 * body.no_load[LOLA_JOINT_INDEX[joint]]
    v_over, _, moved_over = _drive(pinned, joint, 1.02 * stall, 1.0, 0.3)
    assert v_over < 0.0 and moved_over < 0.0
    # at half stiffness the motor holds half of it
    v_half, torque_half, _ = _drive(pinned, joint, 0.49 * stall, 0.5, 0.3)
    assert torque_half == pytest.approx(0.5 * stall, rel=0.03)
    assert abs(v_half) < 0.05 * body.no_load[LOLA_JOINT_INDEX[joint]]


@pytest.mark.parametrize("joint", ["LKneePitch", "LHipRoll", "RElbowRoll", "LShoulderPitch"])
def test_free_joint_runs_at_most_at_no_load_speed(
    pinned: tuple[mujoco.MjModel, mujoco.MjData, NaoBody], joint: str
) -> None:
    _, _, body = pinned
    i = LOLA_JOINT_INDEX[joint]
    w0, stall = body.no_load[i], body.stall[i]
    # top speed while still far from the target (well before the limit)
    travel = body.upper[i] - body.lower[i]
    v, _, moved = _drive(pinned, joint, 0.0, 1.0, 0.6 * travel / w0, from_lower=True)
    assert 0.0 < moved < 0.9 * travel
    # on the torque-speed line, less the gears' own damping: stall = (stall/w0 + gears) v
    gears = body.passive[i]
    assert v == pytest.approx(stall / (stall / w0 + gears), rel=0.03)
    assert v <= w0
    # at half the stall torque as load: half of that speed
    v_half, _, _ = _drive(pinned, joint, 0.5 * stall, 1.0, 0.6 * travel / w0, from_lower=True)
    assert v_half == pytest.approx(0.5 * stall / (stall / w0 + gears), rel=0.03)


def test_bad_model_data_is_refused() -> None:
    with pytest.raises(NaoModelError, match="unknown key 'colour'"):
        parse_model({"colour": 1}, "x.toml")
    with pytest.raises(NaoModelError, match="positive stall torque"):
        parse_model({"gear": {"g": {"stall_nm": 0.0, "no_load_radps": 4.0}}}, "x.toml")
    with pytest.raises(NaoModelError, match=r"unknown key 'gear\.g\.rpm'"):
        parse_model({"gear": {"g": {"rpm": 1}}}, "x.toml")


def test_one_read_is_the_three_sensor_reads(
    world: tuple[mujoco.MjModel, mujoco.MjData, NaoBody],
) -> None:
    from goalie.sim.nao_body import NormalBlocks

    m, d, body = world
    body.place(stand_angles())
    for _ in range(30):  # moving a little, feet loaded
        body.command(stand_angles() + 0.05, np.ones(25), DT * 2)
        mujoco.mj_step(m, d, 2)
    noise = SensorNoise()
    a, b = np.random.default_rng(9), np.random.default_rng(9)
    blocks = NormalBlocks(b, block=50)  # a reading crosses a block's end
    for _ in range(3):
        q = body.joint_positions(a, noise)
        imu, fsr = body.imu(a, noise), body.fsr(a, noise)
        q2, imu2, fsr2 = body.read(blocks, noise)
        assert np.array_equal(q, q2)
        assert imu == imu2 and fsr == fsr2
    assert sum(fsr.left_kg) + sum(fsr.right_kg) > 3.0  # the feet carry the body


def test_servo_kernel_clamps_counts_and_slews() -> None:
    from goalie.sim.nao_body import servo_targets

    lower, upper = np.array([-1.0, -1.0, -1.0, -1.0]), np.array([1.0, 1.0, 1.0, 1.0])
    target = np.array([0.0, 0.5, 0.9, 0.0])
    step = np.full(4, 0.2)
    t = np.array([0.1, 3.0, -0.5, math.nan])
    n = servo_targets(t, lower, upper, target, step)
    assert n == 2  # 3.0 past the limit, the NaN
    # to 0.1 (within a step), towards the limit by a step, towards -0.5 by a step, held
    assert target.tolist() == pytest.approx([0.1, 0.7, 0.7, 0.0])
