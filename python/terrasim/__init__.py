"""terrasim from Python: a run of a scenario (`Sim`), stepped, read as numpy
arrays, driven and branched; whole runs (`run`) and checks (`check`).

Values are SI (m, rad, s, N, N m); world frame z up, body frame REP-103
(x forward, y left, z up). Arrays returned are copies.
"""

from ._terrasim import (
    CommandError,
    InternalError,
    ScenarioError,
    SimulationError,
    Sim,
    Snapshot,
    TerrasimError,
    UrdfError,
    check,
    run,
)

__all__ = [
    "CommandError",
    "InternalError",
    "ScenarioError",
    "SimulationError",
    "Sim",
    "Snapshot",
    "TerrasimError",
    "UrdfError",
    "check",
    "run",
]
