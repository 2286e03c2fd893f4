"""vfc: virtual fixtures for robot control, from Python.

Objectives and constraints written in ``.vf`` files ("follow this goal", "stay
above this plane") are combined every control cycle into one constrained
least-squares problem for the joint increments ``dq``, solved in Rust.

>>> import vfc
>>> robot = vfc.Robot.from_urdf("fixtures/robots/lbr7.urdf")        # doctest: +SKIP
>>> ctl = vfc.Controller(robot, frames=["goal"])                    # doctest: +SKIP
>>> ctl.load_file("examples/teleop_plane/teleop.vf")               # doctest: +SKIP
>>> ctl.set_state(q); ctl.set_frame("goal", goal_pose)              # doctest: +SKIP
>>> step = ctl.cycle(); q = q + step.dq                             # doctest: +SKIP
"""

from ._vfc import (
    Controller,
    Cycle,
    Diagnostic,
    Parameters,
    Robot,
    __version__,
    check,
    run,
    rust_allocations,
)
from .errors import LoadError, VfcError

__all__ = [
    "Controller",
    "Cycle",
    "Diagnostic",
    "LoadError",
    "Parameters",
    "Robot",
    "VfcError",
    "__version__",
    "check",
    "run",
    "rust_allocations",
]
