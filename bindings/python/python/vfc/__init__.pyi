"""Type stubs of the package ``vfc`` (the native module ``vfc._vfc``)."""

from os import PathLike
from typing import Iterator, Mapping, Sequence

import numpy as np
import numpy.typing as npt

from .errors import LoadError as LoadError, VfcError as VfcError

__version__: str

ArrayLike = npt.ArrayLike
Path = str | PathLike[str]

class Diagnostic:
    """One finding of the checker; ``str()`` renders it as ``vfc check`` does."""

    code: str
    severity: str
    message: str
    file: str
    line: int
    column: int
    help: str | None
    labels: list[tuple[str, int, int, str]]

def check(path_or_source: str, robot: Path | None = None) -> list[Diagnostic]:
    """Checks a ``.vf`` file or text; returns every diagnostic (empty: clean)."""

class Robot:
    """A serial chain read from a URDF, with its limits and kinematics."""

    @staticmethod
    def from_urdf(path: Path, base: str | None = None, tip: str | None = None) -> Robot:
        """Reads the chain from ``base`` to ``tip`` of the URDF at ``path``."""
    @property
    def base(self) -> str: ...
    @property
    def tip(self) -> str: ...
    @property
    def dofs(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def lower(self) -> npt.NDArray[np.float64]: ...
    @property
    def upper(self) -> npt.NDArray[np.float64]: ...
    @property
    def velocity(self) -> npt.NDArray[np.float64]: ...
    def pose(self, q: ArrayLike, link: str | None = None) -> npt.NDArray[np.float64]:
        """The 4 x 4 pose of ``link`` (default the tip) at ``q``."""
    def jacobian(self, q: ArrayLike, link: str | None = None) -> npt.NDArray[np.float64]:
        """The 6 x n Jacobian of ``link`` at ``q`` (rows: linear, angular)."""

class Cycle:
    """The outcome of one cycle."""

    dq: npt.NDArray[np.float64]
    status: str
    conflicts: list[str]
    message: str | None

class Parameters:
    """Runtime parameters by name; set with ``params[name] = "20 cm"``."""

    def __getitem__(self, name: str) -> str: ...
    def __setitem__(self, name: str, value: object) -> None: ...
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int: ...
    def __iter__(self) -> Iterator[str]: ...
    def keys(self) -> list[str]: ...

class Controller:
    """A controller bound to a robot and its registry."""

    def __init__(
        self,
        robot: Robot,
        frames: Sequence[str] = ...,
        sensors: Mapping[str, str] = ...,
        backend: str = "dense",
        mode: str = "position",
        dt: float | None = None,
        on_conflict: str = "recover",
    ) -> None: ...
    on_conflict: str
    """``"recover"`` (the step back of the priority levels) or ``"hold_still"``."""
    def priority(self, name: str) -> tuple[int, int]:
        """The levels (constraints, costs) of fixture ``name``'s rows."""
    def set_priority(self, name: str, level: int | None) -> None:
        """Every row of ``name`` at ``level`` (1..255), or the defaults with None."""
    def violations(self) -> list[dict[str, object]]:
        """Fixtures violated or relaxed: name, source, first/last cycle, depth, overshoots."""
    def load_file(self, path: Path) -> list[Diagnostic]:
        """Loads a ``.vf`` file; returns its warnings; raises LoadError."""
    def load_str(self, text: str, path: str = "<string>") -> list[Diagnostic]:
        """Loads ``.vf`` text; returns its warnings; raises LoadError."""
    @property
    def parameters(self) -> Parameters: ...
    @property
    def joint_names(self) -> list[str]: ...
    def activate(self, name: str) -> None: ...
    def deactivate(self, name: str) -> None: ...
    def set_state(self, q: ArrayLike, qd: ArrayLike | None = None) -> None:
        """Writes q (and qd) and the tip frame from the robot's kinematics."""
    def set_frame(self, name: str, pose: ArrayLike, jacobian: ArrayLike | None = None) -> None: ...
    def set_sensor(self, name: str, values: ArrayLike) -> None: ...
    def cycle(self, out: npt.NDArray[np.float64] | None = None) -> Cycle:
        """Runs one cycle; ``dq`` is the command."""
    def report(self) -> list[dict[str, object]]: ...
    def dump(self) -> dict[str, object]:
        """The last cycle's problem in the ``vfc solve`` form."""

def rust_allocations() -> int:
    """Heap allocations by vfc's Rust code on this thread so far."""

def run(path: Path, backend: str = "dense") -> dict[str, object]:
    """Simulates a ``vfc run`` scenario; the summary and the log as arrays."""
