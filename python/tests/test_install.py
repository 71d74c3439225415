"""The package as installed: imported from site-packages, carrying the robot's files."""

import os
import subprocess
import sys
import zipfile

import cosim
from conftest import ROOT


def test_the_installed_package_is_imported_not_the_source_folder():
    assert os.path.realpath(cosim.__file__).startswith(os.path.realpath(sys.prefix))
    assert not os.path.realpath(cosim.__file__).startswith(str(ROOT / "python"))


def test_the_wheel_carries_both_fmus_and_the_robot_systems():
    for name in ["BalancingRobot", "PDController"]:
        path = cosim.fmu_path(name)
        assert path.endswith(name + ".fmu")
        with zipfile.ZipFile(path) as fmu:
            assert "modelDescription.xml" in fmu.namelist()
            assert "binaries/linux64/%s.so" % name in fmu.namelist()
    for name in ["robot", "robot-scenario", "robot-vex", "params/vex-like", "params/tutorial"]:
        assert os.path.isfile(cosim.system_path(name))
    from cosim._data import worker_program

    assert os.access(worker_program(), os.X_OK), "the studies' worker processes"


def test_unknown_packaged_files_are_refused_with_the_names_there_are():
    try:
        cosim.fmu_path("Robot")
    except cosim.Error as error:
        assert str(error) == "no packaged FMU named 'Robot' (there are: BalancingRobot, PDController)"
    else:
        raise AssertionError("no error")
    try:
        cosim.system_path("robots")
    except cosim.Error as error:
        assert str(error).startswith("no packaged system file named 'robots' (there are: params/line-tracker, ")
    else:
        raise AssertionError("no error")


def test_the_robot_runs_outside_the_checkout(tmp_path):
    code = "import cosim; print(repr(float(cosim.run(stop_time=2)['plant.theta'][-1])))"
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    from conftest import cli
    import csv

    cli("run", "--stop", "2", "--no-plot", "-o", tmp_path / "cli.csv")
    with open(tmp_path / "cli.csv") as f:
        rows = list(csv.reader(f))
    assert done.stdout.strip() == repr(float(rows[-1][rows[0].index("plant.theta")]))


def test_fmpy_simulates_the_packaged_fmus():
    import fmpy
    from fmpy.validation import validate_fmu

    for name in ["BalancingRobot", "PDController"]:
        assert validate_fmu(cosim.fmu_path(name)) == []
    result = fmpy.simulate_fmu(cosim.fmu_path("BalancingRobot"), stop_time=0.5, output=["theta"])
    assert len(result) > 1 and result["theta"][0] == 0.0
