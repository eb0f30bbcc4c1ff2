import numpy as np

import deltarobot as dr


def test_ik_fk_round_trip_thesis_centre():
    robot = dr.presets.thesis()
    p = np.array([0.1, 0.05, -0.76])
    theta = dr.inverse_kinematics(robot, p)
    np.testing.assert_allclose(dr.forward_kinematics(robot, theta), p, atol=1e-12)
