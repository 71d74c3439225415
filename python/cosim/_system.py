"""``cosim.System``: a system stepped from Python."""

from __future__ import annotations

from types import TracebackType
from typing import Any, Iterable, Mapping, Optional, Type

from . import _native
from ._result import Result, with_results
from ._settings import PathLike, SystemArg, settings, source


class State:
    """A saved state of one :class:`System` (every FMU's state and the master's own)."""

    def __init__(self, owner: "System", index: int, time: float) -> None:
        self._owner = owner
        self._index = index
        self.time = time

    def __repr__(self) -> str:
        return "<cosim.State at t = %g s>" % self.time


class System:
    """A system (default: the robot's closed loop) stepped from Python.

    The same system files and arguments as :func:`cosim.run`; stepped to its stop time,
    it records the same rows. Between steps any variable can be read (``get``) and any
    input that nothing in the system drives, or tunable parameter, set (``set``): this is
    how a controller written in Python drives the plant FMU alone.

    >>> with cosim.System(plant_only, stop_time=5) as robot:   # doctest: +SKIP
    ...     while robot.step():
    ...         theta = robot.get("plant.theta")
    ...         robot.set("plant.motor_command", round(-2000 * theta))
    ...     result = robot.result()

    ``step()`` initializes the system first if ``initialize()`` was not called. The GIL is
    released while stepping; Ctrl-C stops a long ``step(n)`` between chunks of steps.
    """

    @with_results
    def __init__(
        self,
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
    ) -> None:
        self._native = _native.NativeSystem(source(system), settings(locals()))

    @with_results
    def initialize(self) -> None:
        """Sets up the experiment and runs the FMUs' initialization (once)."""
        self._native.initialize()

    @with_results
    def step(self, n: int = 1) -> bool:
        """Makes up to ``n`` base steps (never past the stop time); whether steps are left."""
        if n < 0:
            raise ValueError("step(n): n must not be negative, not %d" % n)
        return self._native.step(n)

    @property
    def time(self) -> float:
        return self._native.time

    @property
    def stop_time(self) -> float:
        return self._native.stop_time

    def get(self, name: str) -> float:
        """The current value of ``instance.variable``, asked of its FMU (Integer,
        Enumeration and Boolean variables as numbers)."""
        return self._native.get(name)

    def set(self, name: str, value: float) -> None:
        """Sets an input that no connection or signal drives, or a parameter (a tunable
        one once initialized); refused with the reason otherwise."""
        if isinstance(value, bool):
            value = float(value)
        self._native.set(name, float(value))

    def save_state(self) -> State:
        """Saves the state of every FMU and of the master (initializing first if needed)."""
        return State(self, self._native.save_state(), self.time)

    def restore_state(self, state: State) -> None:
        """Goes back to a saved state; rows recorded after it are dropped from the result."""
        if state._owner is not self:
            raise _native.Error("restore_state: that state belongs to another system")
        self._native.restore_state(state._index)

    def terminate(self) -> None:
        """Terminates the FMUs (later calls do nothing); the result stays readable."""
        self._native.terminate()

    def result(self) -> Result:
        """The rows recorded so far."""
        return Result(self._native.result())

    def __enter__(self) -> "System":
        return self

    def __exit__(
        self,
        kind: Optional[Type[BaseException]],
        value: Optional[BaseException],
        traceback: Optional[TracebackType],
    ) -> None:
        self.terminate()
