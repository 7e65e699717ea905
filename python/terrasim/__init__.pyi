from os import PathLike
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "PathLike[str]"]
_Set = Union[Mapping[str, Any], Sequence[str], None]
_Robot = Union[int, str]

class TerrasimError(Exception):
    file: Optional[str]
    field: Optional[str]

class ScenarioError(TerrasimError): ...
class UrdfError(TerrasimError): ...
class CommandError(TerrasimError): ...
class SimulationError(TerrasimError): ...
class InternalError(TerrasimError): ...

class Snapshot:
    """A copy of a run's whole state."""

class Sim:
    """A run of a scenario. Values SI; arrays are copies."""

    def __init__(self, scenario: _Path, *, seed: Optional[int] = None, set: _Set = None) -> None: ...
    @property
    def dt(self) -> float:
        """Tick length, s."""
    @property
    def time(self) -> float:
        """Simulated time, s."""
    @property
    def tick(self) -> int: ...
    @property
    def ticks(self) -> int:
        """Ticks in the scenario's duration."""
    @property
    def robots(self) -> List[str]: ...
    def step(self, n: int = 1) -> None:
        """Advance n ticks, the GIL released; Ctrl-C stops it."""
    def state(self) -> Dict[str, npt.NDArray[np.float64]]:
        """position, rpy, velocity (body u, v, w), yaw_rate, pivot: (n_robots, k)."""
    def wheels(self, robot: _Robot) -> Dict[str, Any]:
        """slip, slip_angle, fx, fy, fz, sinkage, torque, speed: (n_wheels,); names."""
    def set_torques(self, robot: _Robot, torques: Sequence[float]) -> None: ...
    def set_speed_targets(self, robot: _Robot, speeds: Sequence[float]) -> None: ...
    def snapshot(self) -> Snapshot: ...
    def restore(self, snap: Snapshot) -> None: ...
    def summary(self) -> Dict[str, Any]: ...
    def run(self, out: Optional[_Path] = None) -> Dict[str, Any]: ...

def run(scenario: _Path, out: Optional[_Path] = None, seed: Optional[int] = None, set: _Set = None) -> Dict[str, Any]: ...
def check(path: _Path) -> None: ...
