"""The balancing-robot co-simulation kit from Python, at the speed of the ``cosim`` CLI.

A thin layer over the same Rust library as the command line: the same systems, settings,
results and messages, bit for bit.

>>> import cosim
>>> result = cosim.run(stop_time=2)                      # the robot's closed loop
>>> theta = result["plant.theta"]                         # a NumPy array
>>> study = cosim.sweep("examples/pd-gains.json")         # a pandas DataFrame

- :func:`run`: one run of a system (default: the robot) into a :class:`Result`;
- :class:`System`: a system stepped from Python (a controller written in Python);
- :func:`sweep`: a parameter study on every core, or on a Dask cluster;
- :func:`fmu_path`, :func:`system_path`: the packaged FMUs and system files, e.g. for fmpy.

Errors are :class:`Error` and its subclasses, with the CLI's messages; what was computed
before a failure is on the exception's ``partial``.
"""

from ._native import (
    DescriptionError,
    Error,
    FileError,
    FmuError,
    Interrupted,
    SimulationError,
    __version__,
)
from ._data import fmu_path, system_path
from ._result import Result
from ._run import run
from ._system import State, System
from ._sweep import sweep

__all__ = [
    "DescriptionError",
    "Error",
    "FileError",
    "FmuError",
    "Interrupted",
    "Result",
    "SimulationError",
    "State",
    "System",
    "__version__",
    "fmu_path",
    "run",
    "sweep",
    "system_path",
]
