"""``python -m vfc.bench``: the 7-joint teleoperation set (follow, a table
plane, joint position and speed limits) from Python, median and p99 per cycle:

- the Rust cycle alone (``Controller.benchmark``);
- the Python round trip: ``set_state(q)``, ``set_frame("goal", pose)``,
  ``cycle(out=dq)`` and reading ``dq``.

Run it from the repository's top folder (it reads ``fixtures/robots/lbr7.urdf``
and ``examples/teleop_plane/teleop.vf``), or pass that folder as the argument.
"""

import pathlib
import sys
import time

import numpy as np

import vfc


def percentiles(times_us):
    t = np.sort(np.asarray(times_us))
    return float(np.median(t)), float(t[min(len(t) - 1, int(np.ceil(0.99 * len(t))) - 1)])


def main(argv):
    root = pathlib.Path(argv[1] if len(argv) > 1 else ".")
    robot = vfc.Robot.from_urdf(root / "fixtures/robots/lbr7.urdf")
    ctl = vfc.Controller(robot, frames=["goal"])
    ctl.load_file(root / "examples/teleop_plane/teleop.vf")
    rng = np.random.default_rng(13)
    q0 = np.radians([0, 40, 0, -80, 0, 60, 0])
    count = 20000
    # States about the start whose tool is above the table (a state below it
    # is infeasible under the speed limits: no step reaches the table at once).
    qs = q0 + rng.uniform(-0.2, 0.2, size=(4 * count, 7))
    qs = np.array([q for q in qs if robot.pose(q)[2, 3] > 0.12][:count])
    goals = []
    for q in qs[:1000]:
        pose = robot.pose(q)
        pose[:3, 3] += rng.uniform(-0.02, 0.02, 3)
        goals.append(pose)
    dq = np.zeros(7)

    ctl.set_state(qs[0])
    ctl.set_frame("goal", goals[0])
    rust = ctl.benchmark(count)

    trip = np.empty(count)
    clock = time.perf_counter_ns
    for i in range(count):
        q, goal = qs[i], goals[i % 1000]
        start = clock()
        ctl.set_state(q)
        ctl.set_frame("goal", goal)
        step = ctl.cycle(out=dq)
        _ = dq[0]
        trip[i] = (clock() - start) / 1000.0
        if step.status != "optimal":
            raise SystemExit(f"cycle {i}: {step.status} {step.message}")
    for name, t in [("rust cycle alone", rust), ("python round trip", trip)]:
        median, p99 = percentiles(t[count // 10:])
        print(f"{name:20s} median {median:7.2f} us   p99 {p99:7.2f} us")


if __name__ == "__main__":
    main(sys.argv)
