"""``cosim.run()``: one run of a system into memory."""

from __future__ import annotations

from typing import Any, Iterable, Mapping, Optional

from . import _native
from ._result import Result, with_results
from ._settings import PathLike, SystemArg, settings, source


@with_results
def run(
    system: SystemArg = None,
    *,
    params: Optional[Mapping[str, Any]] = None,
    param_files: Optional[Iterable[PathLike]] = None,
    start_time: Optional[float] = None,
    stop_time: Optional[float] = None,
    step_size: Optional[float] = None,
    output_interval: Optional[float] = None,
    algorithm: Optional[str] = None,
    initial_exchange: Optional[bool] = None,
    record: Optional[Iterable[str]] = None,
    signals: Optional[Iterable[Mapping[str, Any]]] = None,
) -> Result:
    """Runs a system to its stop time, as ``cosim run`` does, and returns its rows.

    ``system``: None for the robot's closed loop (the packaged ``systems/robot.json``), the
    path of a ``.json``, ``.ssp`` or ``.ssd`` system, or a dict in the JSON system format
    (its relative paths from the current folder). ``params``: ``{"instance.name": value}``,
    applied after ``param_files`` as ``--param`` after ``--params``. The times override the
    system's; ``algorithm`` is ``"jacobi"`` or ``"gauss-seidel"``; ``initial_exchange=False``
    is ``--no-initial-exchange``; ``record`` replaces the recorded variables (``instance``
    or ``instance.variable``); ``signals`` are added to the system's (its format).

    The values are bit for bit those of ``cosim run`` with the same arguments.

    >>> result = cosim.run(stop_time=2, params={"controller.k_tilt": -3000})
    >>> result["plant.theta"][-1]                                 # doctest: +SKIP

    Raises :class:`cosim.Error` (a subclass per kind) with the CLI's message; a run that
    fails after it started has its rows so far on the exception's ``partial``. Ctrl-C stops
    the run within a fraction of a second with :class:`cosim.Interrupted`.
    """
    return Result(_native.run(source(system), settings(locals())))
