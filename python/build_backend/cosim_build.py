"""The PEP 517 backend of `pip install ./python`: maturin's, after one step of our own.

Before maturin builds the wheel, the `cosim` binary is built (the worker processes of
studies) and the robot's FMUs are packed by the workspace's own
`cargo xtask package` (into the workspace's target folder, or `CARGO_TARGET_DIR`, so the
Python build shares every crate already built) and copied, with the robot's system files,
into `cosim/data/` (the binary into `cosim/data/bin/`) in the layout of the repository (`systems/robot.json` names
`../target/fmu/BalancingRobot.fmu`), so that the files resolve inside the installed
package exactly as they do in the checkout. Everything else is maturin's.
"""

import os
import shutil
import subprocess
from pathlib import Path

from maturin import *  # noqa: F401,F403 (the hooks this backend does not change)
import maturin

PACKAGE = Path(__file__).resolve().parent.parent
WORKSPACE = PACKAGE.parent
DATA = PACKAGE / "cosim" / "data"
FMUS = ("BalancingRobot.fmu", "PDController.fmu")


def _target_dir():
    return Path(os.environ.get("CARGO_TARGET_DIR", WORKSPACE / "target"))


def _pack_data():
    """Packs the FMUs and copies them and the system files into cosim/data/."""
    if not (WORKSPACE / "xtask").is_dir():
        raise RuntimeError("build the package from the repository checkout (pip install ./python)")
    subprocess.run(["cargo", "xtask", "package", "BalancingRobot", "PDController"], cwd=WORKSPACE, check=True)
    # The studies' worker processes (cosim sweep-worker) are the CLI binary.
    subprocess.run(["cargo", "build", "--release", "--quiet", "-p", "cosim", "--bin", "cosim"], cwd=WORKSPACE, check=True)
    shutil.rmtree(DATA, ignore_errors=True)
    fmus = DATA / "target" / "fmu"
    fmus.mkdir(parents=True)
    for fmu in FMUS:
        shutil.copy2(_target_dir() / "fmu" / fmu, fmus / fmu)
    binaries = DATA / "bin"
    binaries.mkdir()
    shutil.copy2(_target_dir() / "release" / "cosim", binaries / "cosim")
    systems = DATA / "systems"
    (systems / "params").mkdir(parents=True)
    for source in sorted((WORKSPACE / "systems").glob("*.json")) + sorted((WORKSPACE / "systems" / "params").glob("*.json")):
        shutil.copy2(source, systems / source.relative_to(WORKSPACE / "systems"))


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    _pack_data()
    return maturin.build_wheel(wheel_directory, config_settings, metadata_directory)


def build_editable(wheel_directory, config_settings=None, metadata_directory=None):
    _pack_data()
    return maturin.build_editable(wheel_directory, config_settings, metadata_directory)
