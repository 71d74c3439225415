"""Python arguments as the library's settings: the same meaning, and the same refusals,
as the CLI's options (a parameter dict entry becomes the text of a ``--param``)."""

from __future__ import annotations

import json
import numbers
import os
from typing import Any, Dict, Mapping, Optional, Tuple, Union

from ._data import system_path

PathLike = Union[str, "os.PathLike[str]"]
SystemArg = Union[None, PathLike, Mapping[str, Any]]
Source = Union[str, Tuple[str, str]]


def source(system: SystemArg) -> Source:
    """A system file's path, or a dict's JSON text with the folder its paths start from
    (the current one); None is the packaged robot (``systems/robot.json``)."""
    if system is None:
        return system_path("robot")
    if isinstance(system, Mapping):
        return (json.dumps(system), os.getcwd())
    return os.fspath(system)


def param_text(name: str, value: Any) -> str:
    """``instance.name=value`` as ``--param`` takes it: booleans as true/false, numbers
    with every digit (``repr``), anything else as its text (refused there unless it reads
    as one of those)."""
    if isinstance(value, bool) or type(value).__name__ == "bool_":
        text = "true" if value else "false"
    elif isinstance(value, numbers.Real):
        text = repr(float(value))
    else:
        text = str(value)
    return "%s=%s" % (name, text)


# The keyword arguments of `cosim.run` and `cosim.System` that are settings.
SETTINGS = ("params", "param_files", "start_time", "stop_time", "step_size", "output_interval",
            "algorithm", "initial_exchange", "record", "signals")


def settings(arguments: Mapping[str, Any]) -> Dict[str, Any]:
    """The settings among a call's arguments (its ``locals()``), as the native module
    takes them."""
    given = {name: arguments.get(name) for name in SETTINGS}
    record, signals = given["record"], given["signals"]
    return {
        "params": [param_text(name, value) for name, value in (given["params"] or {}).items()],
        "param_files": [os.fspath(f) for f in (given["param_files"] or [])],
        "start_time": _number(given["start_time"]),
        "stop_time": _number(given["stop_time"]),
        "step_size": _number(given["step_size"]),
        "output_interval": _number(given["output_interval"]),
        "algorithm": given["algorithm"],
        "initial_exchange": given["initial_exchange"],
        "record": None if record is None else [str(r) for r in record],
        "signals": None if signals is None else json.dumps(list(signals)),
    }


def _number(value: Optional[float]) -> Optional[float]:
    return None if value is None else float(value)
