"""vfc.Robot: joints, limits, poses and Jacobians against the published
parameters and finite differences."""

import numpy as np
import pytest

import vfc


@pytest.fixture
def panda(root):
    return vfc.Robot.from_urdf(root / "fixtures/robots/panda.urdf", tip="panda_link8")


def test_joints_and_limits_come_from_the_file(panda):
    assert panda.dofs == 7
    assert panda.joint_names[0] == "panda_joint1"
    assert panda.upper.dtype == np.float64
    assert panda.upper[0] == pytest.approx(2.8973)
    assert panda.velocity[4] == pytest.approx(2.61)


def test_the_flange_is_where_the_dh_table_puts_it(panda):
    pose = panda.pose(np.zeros(7))
    assert pose.shape == (4, 4)
    np.testing.assert_allclose(pose[:3, 3], [0.088, 0.0, 0.926], atol=1e-12)
    np.testing.assert_allclose(pose[3], [0, 0, 0, 1])


def finite_difference(robot, q, link=None, h=1e-7):
    j = np.zeros((6, len(q)))
    for c in range(len(q)):
        dq = np.zeros(len(q))
        dq[c] = h
        tp, tm = robot.pose(q + dq, link), robot.pose(q - dq, link)
        j[:3, c] = (tp[:3, 3] - tm[:3, 3]) / (2 * h)
        dr = tp[:3, :3] @ tm[:3, :3].T
        w = np.array([dr[2, 1] - dr[1, 2], dr[0, 2] - dr[2, 0], dr[1, 0] - dr[0, 1]]) / 2
        j[3:, c] = w / (2 * h)
    return j


@pytest.mark.parametrize("link", [None, "panda_link4", "panda_link6"])
def test_jacobians_match_finite_differences_for_the_tip_and_any_link(panda, link):
    q = np.array([0.3, -0.5, 0.2, -2.0, 0.4, 1.5, 0.7])
    j = panda.jacobian(q, link)
    assert j.shape == (6, 7)
    np.testing.assert_allclose(j, finite_difference(panda, q, link), atol=1e-6)
    if link == "panda_link4":
        # joints 5..7 move nothing before link 4
        assert np.all(j[:, 4:] == 0.0)


def test_bad_input_is_an_exception_with_the_reason(panda, root):
    with pytest.raises(ValueError, match="7 are expected"):
        panda.pose(np.zeros(3))
    with pytest.raises(ValueError, match="nowhere"):
        panda.pose(np.zeros(7), link="nowhere")
    with pytest.raises(OSError, match="cannot read"):
        vfc.Robot.from_urdf(root / "no/such.urdf")
    bad = root / "fixtures/vf/teleop.vf"  # not XML
    with pytest.raises(ValueError):
        vfc.Robot.from_urdf(bad)
