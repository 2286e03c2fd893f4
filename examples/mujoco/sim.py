"""The 7-joint arm of ``lbr7.xml`` in MuJoCo, held by ``.vf`` fixtures.

Every 2 ms control cycle (500 Hz), in this order:

1. read the joint positions ``q`` from MuJoCo;
2. write them, and the tool frame from vfc's own kinematics, into the vfc state;
3. run the controller (the goal frame moves on a path);
4. send ``q + dq`` to the position actuators as their targets;
5. step the physics (four 0.5 ms steps).

The physics lags the command (servo dynamics, inertia); the tests check that
the fixtures hold on the simulated robot, not on vfc's own integrator.
"""

import pathlib

import mujoco
import numpy as np

import vfc

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parents[1]
Q0 = np.radians([0, 40, 0, -80, 0, 60, 0])
RATE = 500
SUBSTEPS = 4


def model():
    """The MuJoCo model and a fresh data at ``Q0``, at rest."""
    m = mujoco.MjModel.from_xml_path(str(HERE / "lbr7.xml"))
    d = mujoco.MjData(m)
    d.qpos[:] = Q0
    d.ctrl[:] = Q0
    mujoco.mj_forward(m, d)
    return m, d


def robot():
    """vfc's model of the same arm, from the URDF."""
    return vfc.Robot.from_urdf(ROOT / "fixtures/robots/lbr7.urdf")


def table_contact_force(m, d):
    """Total normal force (N) between the tool and the table top."""
    tool = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tool")
    table = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "table_top")
    force = np.zeros(6)
    total = 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        if {c.geom1, c.geom2} == {tool, table}:
            mujoco.mj_contactForce(m, d, i, force)
            total += abs(force[0])
    return total


def run(fixtures, goal, seconds):
    """Runs the loop for ``seconds`` with the ``.vf`` text ``fixtures`` and the
    goal position ``goal(t)`` (the goal keeps the tool's start orientation).

    Returns a dict of arrays: ``t``, ``q`` (measured), ``tool`` (measured tool
    position, m), ``axis`` (the tool's z axis), ``goal``, ``force`` (tool-table
    contact, N) and ``status``.
    """
    m, d = model()
    arm = robot()
    ctl = vfc.Controller(arm, frames=["goal"])
    ctl.load_str(fixtures, path=str(HERE / "task.vf"))
    start = arm.pose(Q0)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
    cycles = int(seconds * RATE)
    log = {k: [] for k in ("t", "q", "tool", "axis", "goal", "force", "status")}
    pose = start.copy()
    for k in range(cycles):
        t = k / RATE
        q = d.qpos.copy()  # 1. measured
        ctl.set_state(q)  # 2. joints and the tool frame from vfc's kinematics
        pose[:3, 3] = goal(t)
        ctl.set_frame("goal", pose)
        step = ctl.cycle()  # 3.
        d.ctrl[:] = q + step.dq  # 4. targets of the position servos
        for _ in range(SUBSTEPS):  # 5.
            mujoco.mj_step(m, d)
        log["t"].append(t)
        log["q"].append(d.qpos.copy())
        log["tool"].append(d.site_xpos[site].copy())
        log["axis"].append(d.site_xmat[site].reshape(3, 3)[:, 2].copy())
        log["goal"].append(pose[:3, 3].copy())
        log["force"].append(table_contact_force(m, d))
        log["status"].append(step.status)
    out = {k: np.array(v) for k, v in log.items() if k != "status"}
    out["status"] = log["status"]
    return out


def waypoints(points, duration):
    """A goal moving at constant speed through ``points`` in ``duration`` s each."""
    points = [np.asarray(p, dtype=float) for p in points]

    def goal(t):
        i = min(int(t / duration), len(points) - 2)
        s = min(max(t / duration - i, 0.0), 1.0)
        return (1 - s) * points[i] + s * points[i + 1]

    return goal


TELEOP = """uses frame tip, goal;
objective follow_goal { follow tip -> goal; gain 0.2; }
constraint table { plane tip normal (0, 0, 1) through (0, 0, 10 cm); }
constraint joint_limits { joint_limits all absolute; }
constraint joint_speed { joint_limits all velocity dt 2 ms; }
"""

RCM = """uses frame tip, goal;
objective follow_goal { follow tip -> goal; rows translation; gain 0.2; }
constraint port { rcm tip through (0.6035, 0, 0.27) m tolerance 0.8 mm sides 8; }
constraint joint_limits { joint_limits all absolute; }
constraint joint_speed { joint_limits all velocity dt 2 ms; }
"""

FREE = """uses frame tip, goal;
objective follow_goal { follow tip -> goal; gain 0.2; }
constraint joint_limits { joint_limits all absolute; }
constraint joint_speed { joint_limits all velocity dt 2 ms; }
"""

# The operator's goal for the table task: down through the virtual plane (at
# 10 cm; the real table top is at 9 cm), along it, and up again.
TELEOP_GOAL = waypoints(
    [(0.6035, 0, 0.22), (0.60, 0, 0.04), (0.60, 0.12, 0.04), (0.50, 0.12, 0.04), (0.50, -0.05, 0.20)],
    1.5,
)


def rcm_goal(t):
    """The tool tip circling 2 cm about a point 7 cm below the port."""
    a = 2 * np.pi * t / 4.0
    return np.array([0.6035 + 0.02 * np.sin(a), 0.02 * (1 - np.cos(a)), 0.20])


def free_goal(t):
    """A slow circle in free space (4 cm/s)."""
    a = 2 * np.pi * t / 6.0
    return np.array([0.6035 + 0.04 * np.sin(a), 0.04 * (1 - np.cos(a)), 0.22 + 0.02 * np.sin(a)])


def distance_to_line(point, through, axis):
    """Distance from ``point`` to the line through ``through`` along ``axis``."""
    r = point - through
    return float(np.linalg.norm(r - np.dot(r, axis) * axis))


def main():
    """Runs the table task and plots it to ``teleop.png``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    log = run(TELEOP, TELEOP_GOAL, 6.0)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    ax1.plot(log["t"], log["goal"][:, 2] * 100, "--", label="goal z")
    ax1.plot(log["t"], log["tool"][:, 2] * 100, label="tool z (MuJoCo)")
    ax1.axhline(10, color="k", lw=0.8, label="virtual plane (.vf)")
    ax1.axhline(9, color="brown", lw=0.8, label="real table top")
    ax1.set_ylabel("height (cm)")
    ax1.legend(loc="upper right", fontsize=8)
    ax2.plot(log["t"], log["force"], label="tool-table contact force")
    ax2.set_ylabel("force (N)")
    ax2.set_xlabel("time (s)")
    ax2.legend(loc="upper right", fontsize=8)
    fig.suptitle("vfc in MuJoCo: teleoperation onto a table at 500 Hz")
    fig.tight_layout()
    fig.savefig(HERE / "teleop.png", dpi=90)
    print(f"lowest tool z {log['tool'][:, 2].min() * 1000:.2f} mm, "
          f"largest contact force {log['force'].max():.3f} N -> {HERE / 'teleop.png'}")


if __name__ == "__main__":
    main()
