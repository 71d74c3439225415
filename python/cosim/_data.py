"""The files the wheel carries: the robot's FMUs and system files, in the repository's
layout under ``data/`` (``systems/robot.json`` names ``../target/fmu/BalancingRobot.fmu``),
so that the system files resolve inside the package as they do in the checkout."""

from __future__ import annotations

import os
from pathlib import Path

from ._native import Error

DATA = Path(__file__).resolve().parent / "data"
FMUS = ("BalancingRobot", "PDController")


def fmu_path(name: str) -> str:
    """The packaged FMU ``name`` (``"BalancingRobot"`` or ``"PDController"``), for any
    FMI tool.

    >>> import fmpy, cosim
    >>> fmpy.simulate_fmu(cosim.fmu_path("BalancingRobot"), stop_time=1.0)  # doctest: +SKIP
    """
    if name not in FMUS:
        raise Error("no packaged FMU named %r (there are: %s)" % (name, ", ".join(FMUS)))
    return str(_existing(DATA / "target" / "fmu" / (name + ".fmu")))


def worker_program() -> str:
    """The packaged ``cosim`` binary, which runs a study's worker processes."""
    path = _existing(DATA / "bin" / "cosim")
    if not os.access(path, os.X_OK):
        path.chmod(path.stat().st_mode | 0o111)
    return str(path)


def system_path(name: str = "robot") -> str:
    """A packaged system file of ``systems/``: ``"robot"`` (the default closed loop),
    ``"robot-scenario"``, ``"robot-vex"``, or a parameter file such as ``"params/vex-like"``.
    """
    path = DATA / "systems" / (name + ".json")
    if not path.is_file():
        known = sorted(str(p.relative_to(DATA / "systems").with_suffix("")) for p in (DATA / "systems").rglob("*.json"))
        raise Error("no packaged system file named %r (there are: %s)" % (name, ", ".join(known)))
    return str(path)


def _existing(path: Path) -> Path:
    if not path.is_file():
        raise Error("%s: not found (the package was installed without its data: pip install ./python)" % path)
    return path
