"""The arm in MuJoCo physics held by `.vf` fixtures (examples/mujoco): vfc's
kinematics against MuJoCo's, and each task checked on the simulated robot,
with its servo lag, not on vfc's own integrator."""

import importlib.util
import os
import pathlib

import numpy as np
import pytest

# scripts/test.sh installs MuJoCo and requires these tests; elsewhere they are
# skipped without it.
if os.environ.get("VFC_REQUIRE_MUJOCO"):
    import mujoco
else:
    mujoco = pytest.importorskip("mujoco")

ROOT = pathlib.Path(__file__).resolve().parents[3]
spec = importlib.util.spec_from_file_location("sim", ROOT / "examples/mujoco/sim.py")
sim = importlib.util.module_from_spec(spec)
spec.loader.exec_module(sim)


def test_vfc_kinematics_match_mujocos_to_1e_9():
    m, d = sim.model()
    arm = sim.robot()
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
    rng = np.random.default_rng(1)
    jp, jr = np.zeros((3, 7)), np.zeros((3, 7))
    for _ in range(50):
        q = rng.uniform(arm.lower, arm.upper)
        d.qpos[:] = q
        mujoco.mj_forward(m, d)
        mujoco.mj_jacSite(m, d, jp, jr, site)
        pose, jac = arm.pose(q), arm.jacobian(q)
        np.testing.assert_allclose(pose[:3, 3], d.site_xpos[site], atol=1e-9)
        np.testing.assert_allclose(pose[:3, :3], d.site_xmat[site].reshape(3, 3), atol=1e-9)
        np.testing.assert_allclose(jac[:3], jp, atol=1e-9)
        np.testing.assert_allclose(jac[3:], jr, atol=1e-9)


@pytest.fixture(scope="module")
def teleop():
    return sim.run(sim.TELEOP, sim.TELEOP_GOAL, 6.0)


def test_teleoperation_never_touches_the_real_table(teleop):
    # The goal goes 6 cm below the virtual plane (10 cm) and 5 cm below the
    # real table top (9 cm).
    assert teleop["goal"][:, 2].min() < 0.05
    assert set(teleop["status"]) == {"optimal"}
    assert teleop["force"].max() == 0.0, "no contact force between tool and table"
    assert teleop["tool"][:, 2].min() >= 0.10 - 0.001, "at most 1 mm below the plane"
    assert teleop["tool"][:, 2].min() <= 0.10 + 0.001, "it did slide on the plane"


def test_joint_limits_hold_on_the_physics(teleop):
    arm = sim.robot()
    assert np.all(teleop["q"] >= arm.lower) and np.all(teleop["q"] <= arm.upper)


def test_the_shaft_stays_within_1_mm_of_the_port():
    log = sim.run(sim.RCM, sim.rcm_goal, 8.0)
    assert set(log["status"]) == {"optimal"}
    port = np.array([0.6035, 0, 0.27])
    worst = max(sim.distance_to_line(port, p, a) for p, a in zip(log["tool"], log["axis"]))
    assert worst < 0.001, f"{worst * 1000:.3f} mm"
    # and the tip does move: it circles below the port
    assert np.ptp(log["tool"][:, 0]) > 0.02


def test_unconstrained_tracking_error_stays_below_5_mm():
    log = sim.run(sim.FREE, sim.free_goal, 8.0)
    err = np.linalg.norm(log["tool"] - log["goal"], axis=1)
    assert err[500:].max() < 0.005, f"{err[500:].max() * 1000:.2f} mm"
