"""vfc.Controller: loading, parameters, the state written in place, cycles,
reports and dumps, and bad input that never crashes the interpreter."""

import numpy as np
import pytest

import vfc

DEG = np.pi / 180
Q0 = np.array([0, 40, 0, -80, 0, 60, 0]) * DEG


@pytest.fixture
def robot(root):
    return vfc.Robot.from_urdf(root / "fixtures/robots/lbr7.urdf")


@pytest.fixture
def teleop(robot, root):
    ctl = vfc.Controller(robot, frames=["goal"])
    assert ctl.load_file(root / "examples/teleop_plane/teleop.vf") == []
    return ctl


def goal_at(robot, q, offset):
    pose = robot.pose(q)
    pose[:3, 3] += offset
    return pose


def test_the_tip_follows_a_goal_below_the_table_and_stops_on_it(robot, teleop):
    q = Q0.copy()
    goal = goal_at(robot, q, [0.0, 0.0, -0.5])  # far below the 10 cm table
    lowest = np.inf
    for _ in range(400):
        teleop.set_state(q)
        teleop.set_frame("goal", goal)
        step = teleop.cycle()
        assert step.status == "optimal", step
        q = q + step.dq
        lowest = min(lowest, robot.pose(q)[2, 3])
        assert np.all(q <= robot.upper) and np.all(q >= robot.lower)
    assert lowest >= 0.10 - 1e-6
    assert robot.pose(q)[2, 3] == pytest.approx(0.10, abs=1e-4), "it reached the table"


def test_out_receives_dq_in_place(robot, teleop):
    teleop.set_state(Q0)
    teleop.set_frame("goal", goal_at(robot, Q0, [0.01, 0, 0]))
    out = np.zeros(7)
    step = teleop.cycle(out=out)
    assert step.dq is out
    assert np.abs(out).max() > 0


def test_parameters_are_set_by_name_and_checked(robot, root):
    ctl = vfc.Controller(robot, frames=["goal", "workspace"])
    ctl.load_file(root / "fixtures/vf/workspace.vf")
    assert "reach" in ctl.parameters and len(ctl.parameters) == 2
    assert sorted(ctl.parameters) == ["center", "reach"]
    ctl.parameters["reach"] = "20 cm"
    assert ctl.parameters["reach"] == "0.2 m"
    with pytest.raises(vfc.VfcError, match="reach"):
        ctl.parameters["reach"] = "20 deg"
    assert ctl.parameters["reach"] == "0.2 m", "a rejected value changes nothing"
    with pytest.raises(KeyError, match="`center`, `reach`"):
        ctl.parameters["raech"] = "1 m"


def test_a_file_with_errors_raises_load_error_and_changes_nothing(robot, teleop):
    with pytest.raises(vfc.LoadError) as caught:
        teleop.load_str("constraint table { plane nose normal (0, 0, 1) through (0, 0, 1) m; }\n")
    (d,) = caught.value.diagnostics
    assert d.code == "E0101" and "nose" in d.message
    assert "E0101" in str(caught.value)
    teleop.set_state(Q0)
    teleop.set_frame("goal", robot.pose(Q0))
    teleop.cycle()
    names = [r["name"] for r in teleop.report()]
    assert names == ["follow_goal", "table", "joint_limits", "joint_speed"]
    with pytest.raises(vfc.LoadError) as caught:
        teleop.load_file("no/such/file.vf")
    assert caught.value.diagnostics[0].code == "E0002"


def test_activation_report_and_dump(robot, teleop):
    teleop.deactivate("table")
    teleop.set_state(Q0)
    teleop.set_frame("goal", goal_at(robot, Q0, [0, 0, -0.01]))
    teleop.cycle()
    names = [r["name"] for r in teleop.report()]
    assert "table" not in names
    teleop.activate("table")
    teleop.cycle()
    table = next(r for r in teleop.report() if r["name"] == "table")
    assert table["margins"].shape == (1,) and table["margins"][0] >= -1e-12
    problem = teleop.dump()
    # The table is the one row; the position and speed limits are joint bounds,
    # the tighter of the two on each side.
    assert problem["n"] == 7 and len(problem["Ax"]) == 1
    assert len(problem["Lx"]) == len(problem["Ux"]) == 7
    assert all(lo < 0 < up for lo, up in zip(problem["Lx"], problem["Ux"]))
    with pytest.raises(KeyError, match="no fixture `tabel`"):
        teleop.activate("tabel")


def test_bad_state_refuses_the_cycle_and_says_why(robot, teleop):
    q = Q0.copy()
    q[2] = np.nan
    teleop.set_state(q)
    step = teleop.cycle()
    assert step.status == "refused"
    assert np.all(step.dq == 0.0)
    assert "joints" in step.message and "a3" in step.message
    pose = robot.pose(Q0)
    pose[0, 3] = np.inf
    teleop.set_state(Q0)
    teleop.set_frame("goal", pose)
    step = teleop.cycle()
    assert step.status == "refused" and "goal" in step.message


def test_wrong_sizes_and_unknown_names_are_exceptions(robot, teleop):
    with pytest.raises(ValueError, match="7 are expected"):
        teleop.set_state(np.zeros(6))
    with pytest.raises(ValueError, match="is 4 x 4"):
        teleop.set_frame("goal", np.eye(3))
    with pytest.raises(ValueError, match="not a rotation"):
        teleop.set_frame("goal", 2 * np.eye(4))
    with pytest.raises(ValueError, match="Jacobian is 6 x 7"):
        teleop.set_frame("goal", np.eye(4), np.zeros((6, 3)))
    with pytest.raises(KeyError, match="no frame `gaol`"):
        teleop.set_frame("gaol", np.eye(4))
    with pytest.raises(KeyError, match="no sensor"):
        teleop.set_sensor("wrench", np.zeros(6))
    with pytest.raises(ValueError, match="velocity mode needs"):
        vfc.Controller(robot, mode="velocity")
    with pytest.raises(ValueError, match="unknown backend"):
        vfc.Controller(robot, backend="lapack")
    with pytest.raises(ValueError, match="kinds are"):
        vfc.Controller(robot, sensors={"f": "pressure"})


def test_a_sensor_is_written_in_place(robot, root):
    ctl = vfc.Controller(robot, sensors={"wrench": "wrench"})
    ctl.load_str("uses frame tip; uses sensor wrench: wrench;\n"
                 "objective comply { admittance tip wrench gain 1 mm/N; }\n")
    ctl.set_state(Q0)
    ctl.set_sensor("wrench", [0, 0, -10, 0, 0, 0])
    step = ctl.cycle()
    assert step.status == "optimal"
    dz = (robot.jacobian(Q0) @ step.dq)[2]
    assert dz == pytest.approx(-0.01, rel=1e-3), "1 mm/N times 10 N down"
    with pytest.raises(ValueError, match="6 are expected"):
        ctl.set_sensor("wrench", [1, 2, 3])


def test_reading_an_unknown_parameter_names_the_declared_ones(robot, root):
    ctl = vfc.Controller(robot, frames=["goal", "workspace"])
    with pytest.raises(KeyError, match="declare none"):
        ctl.parameters["reach"]
    ctl.load_file(root / "fixtures/vf/workspace.vf")
    with pytest.raises(KeyError, match="`center`, `reach`"):
        ctl.parameters["raech"]


def test_a_round_trip_makes_no_rust_allocation(robot, teleop):
    q = Q0.copy()
    goal = goal_at(robot, q, [0.02, 0.0, -0.02])
    dq = np.zeros(7)
    for _ in range(20):  # warm-up: the tableau takes its shape
        teleop.set_state(q)
        teleop.set_frame("goal", goal)
        teleop.cycle(out=dq)
    before = vfc.rust_allocations()
    for _ in range(200):
        teleop.set_state(q)
        teleop.set_frame("goal", goal)
        step = teleop.cycle(out=dq)
        q = q + dq
    assert step.status == "optimal"
    assert vfc.rust_allocations() - before == 0


def test_fixtures_that_cannot_all_hold_name_themselves(robot):
    ctl = vfc.Controller(robot)
    # Written so, they are refused at load: no pose satisfies both.
    with pytest.raises(vfc.LoadError) as caught:
        ctl.load_str(
            "uses frame tip;\n"
            "constraint floor { plane tip normal (0, 0, 1) through (0, 0, 30 cm); }\n"
            "constraint ceiling { plane tip normal (0, 0, -1) through (0, 0, 20 cm); }\n",
        )
    (d,) = caught.value.diagnostics
    assert d.code == "E0501" and "`floor` and `ceiling`" in d.message
    # A ceiling lowered at run time makes them conflict while running.
    ctl.load_str(
        "uses frame tip;\n"
        "constraint floor { plane tip normal (0, 0, 1) through (0, 0, 30 cm); }\n"
        "param ceiling_z = 40 cm;\n"
        "constraint ceiling { plane tip normal (0, 0, -1) through (0, 0, ceiling_z); }\n",
        path="planes.vf",
    )
    ctl.parameters["ceiling_z"] = "20 cm"
    ctl.set_state(Q0)
    # Recovery (the default): both planes give way by the least squares, so the
    # step aims the tip half way, at z = 25 cm (to first order).
    step = ctl.cycle()
    assert step.status == "recovering"
    assert sorted(step.conflicts) == ["ceiling", "floor"]
    z = robot.pose(Q0)[2, 3] + (robot.jacobian(Q0) @ step.dq)[2]
    assert z == pytest.approx(0.25, abs=1e-6)
    found = {v["name"]: v for v in ctl.violations()}
    assert found["floor"]["source"] == "planes.vf:2:12"
    assert found["floor"]["first_cycle"] == found["floor"]["last_cycle"] == 1
    assert found["floor"]["worst_depth"] == pytest.approx(0.30 - robot.pose(Q0)[2, 3])
    assert found["floor"]["unit"] == "m" and found["floor"]["relaxed_cycles"] == 1
    # Hold still: the old behaviour, on request.
    ctl.on_conflict = "hold_still"
    step = ctl.cycle()
    assert step.status == "infeasible"
    assert sorted(step.conflicts) == ["ceiling", "floor"]
    assert np.all(step.dq == 0.0), "hold still"
    with pytest.raises(ValueError, match="recover"):
        ctl.on_conflict = "stop"


def test_steps_that_leave_a_curved_region_are_counted_as_overshoots(robot):
    # A goal 1 m away at gain 1: the steps are far larger than the 5 cm ball,
    # whose rows are its tangent planes, so the tip leaves it although every
    # row held; the report counts those cycles and says what to change.
    ctl = vfc.Controller(robot, frames=["goal"])
    centre = robot.pose(Q0)[:3, 3]
    ctl.load_str(
        "uses frame tip, goal;\n"
        "objective reach { follow tip -> goal; rows translation; gain 1; }\n"
        f"constraint ball {{ sphere tip center ({centre[0]}, {centre[1]}, {centre[2]}) m radius 5 cm inside; }}\n"
        "constraint limits { joint_limits all absolute; }\n",
        path="ball.vf",
    )
    q = Q0.copy()
    goal = goal_at(robot, q, [1.0, 0.0, 0.0])
    for _ in range(20):
        ctl.set_state(q)
        ctl.set_frame("goal", goal)
        q = q + ctl.cycle().dq
    (ball,) = ctl.violations()
    assert ball["name"] == "ball" and ball["source"] == "ball.vf:3:12"
    assert ball["overshoots"] >= 1
    assert "deeper than the step before allowed" in ball["text"]
    assert "cartesian_limits" in ball["text"]


def test_priorities_are_read_and_set_by_name(robot):
    ctl = vfc.Controller(robot, frames=["goal"])
    ctl.load_str(
        "uses frame tip, goal;\n"
        "objective follow_goal { follow tip -> goal; priority 4; }\n"
        "constraint floor { plane tip normal (0, 0, 1) through (0, 0, 0); }\n"
        "constraint limits { joint_limits all velocity dt 2 ms; }\n"
    )
    assert ctl.priority("follow_goal") == (4, 4)
    assert ctl.priority("floor") == (2, 3)
    assert ctl.priority("limits") == (1, 3)
    ctl.set_priority("floor", 1)
    assert ctl.priority("floor") == (1, 1)
    ctl.set_priority("floor", None)
    assert ctl.priority("floor") == (2, 3)
    with pytest.raises(ValueError, match="1 \\(most important\\) to 255"):
        ctl.set_priority("floor", 0)
    with pytest.raises(KeyError, match="no fixture `roof`"):
        ctl.priority("roof")
