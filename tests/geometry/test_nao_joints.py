from goalie.geometry.nao_joints import LOLA_JOINT_INDEX, LOLA_JOINTS, NUM_LOLA_JOINTS


def test_lola_order_has_25_joints_without_a_right_hip_yaw_pitch() -> None:
    assert NUM_LOLA_JOINTS == 25
    assert len(set(LOLA_JOINTS)) == 25
    assert "RHipYawPitch" not in LOLA_JOINTS
    assert LOLA_JOINTS[7] == "LHipYawPitch"
    assert LOLA_JOINTS[13] == "RHipRoll"
    assert LOLA_JOINTS[-2:] == ("LHand", "RHand")
    assert all(LOLA_JOINT_INDEX[n] == i for i, n in enumerate(LOLA_JOINTS))
