"""Shared fixtures: the checkout's CLI build and test FMUs, for comparisons with `cosim`.

The package under test is the installed one (`pip install ./python`, as `cargo xtask test`
does): these tests never put the source folder on sys.path."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TARGET = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
CLI = TARGET / "release" / "cosim"
# pandas before 3 reads floats bit for bit only when asked to (3 always does, and warns).
ROUND_TRIP = {"float_precision": "round_trip"} if int(__import__("pandas").__version__.split(".")[0]) < 3 else {}
TEST_FMUS = TARGET / "fmu" / "test"


def cli(*arguments, cwd=None, check=True):
    """Runs the `cosim` binary of this checkout; the finished process."""
    done = subprocess.run([str(CLI), *map(str, arguments)], cwd=cwd, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError("cosim %s failed: %s" % (" ".join(map(str, arguments)), done.stderr))
    return done


def cli_error(*arguments, cwd=None):
    """The message of the error the CLI ends with (its `cosim: error: ` line, less that prefix)."""
    done = cli(*arguments, cwd=cwd, check=False)
    assert done.returncode == 1, (done.returncode, done.stderr)
    lines = [line for line in done.stderr.splitlines() if line.startswith("cosim: error: ")]
    assert lines, done.stderr
    return lines[-1][len("cosim: error: "):]


@pytest.fixture
def misbehaving():
    path = TEST_FMUS / "Misbehaving.fmu"
    assert path.is_file(), "cargo xtask package makes it"
    return str(path)


@pytest.fixture
def plant_alone():
    """The plant FMU alone, instance `plant`, 3 s at 1 ms: a system for a Python controller."""
    import cosim

    return {
        "fmus": [{"path": cosim.fmu_path("BalancingRobot"), "name": "plant"}],
        "stop_time": 3.0,
        "step_size": 0.001,
    }
