"""cosim.run(): the CLI's run, bit for bit, into NumPy, pandas, the CSV and the view."""

import math

import numpy
import pandas
import pytest

import cosim
from conftest import ROOT, ROUND_TRIP, cli


def cli_rows(tmp_path, *arguments):
    """The CSV `cosim run ARGUMENTS` writes: its bytes and its table."""
    path = tmp_path / "cli.csv"
    cli("run", *arguments, "--no-plot", "-o", path)
    return path.read_bytes(), pandas.read_csv(path, **ROUND_TRIP)


def assert_same_bits(result, table):
    assert list(result) == list(table.columns)
    for name in table.columns:
        assert result[name].tobytes() == table[name].to_numpy(dtype=numpy.float64).tobytes(), name


CASES = [
    ({}, []),
    ({"stop_time": 2, "params": {"controller.k_tilt": -3000, "plant.theta0": 0.1}},
     ["--stop", "2", "--param", "controller.k_tilt=-3000.0", "--param", "plant.theta0=0.1"]),
    ({"system": str(ROOT / "systems/robot-scenario.json"), "algorithm": "jacobi", "stop_time": 6,
      "param_files": [str(ROOT / "systems/params/vex-like.json")]},
     [ROOT / "systems/robot-scenario.json", "--algorithm", "jacobi", "--stop", "6",
      "--params", ROOT / "systems/params/vex-like.json"]),
    ({"stop_time": 1, "output_interval": 0.01, "initial_exchange": False, "params": {"plant.motor_enabled": True}},
     ["--stop", "1", "--output-interval", "0.01", "--no-initial-exchange", "--param", "plant.motor_enabled=true"]),
]


@pytest.mark.parametrize("keywords, arguments", CASES)
def test_a_run_is_the_cli_run_bit_for_bit_and_writes_its_csv(tmp_path, keywords, arguments):
    keywords = dict(keywords)
    system = keywords.pop("system", None)
    result = cosim.run(system, **keywords)
    csv, table = cli_rows(tmp_path, *arguments)
    assert_same_bits(result, table)
    result.to_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == csv
    assert result.csv().encode() == csv


def test_a_result_reads_as_arrays_a_frame_and_a_structured_array():
    result = cosim.run(stop_time=0.5)
    assert result.rows == 501 and len(result.time) == 501
    assert result.time[-1] == 0.5
    assert result.units["plant.theta"] == "rad"
    frame = result.to_pandas()
    assert list(frame.columns) == list(result)
    assert frame["plant.p"].to_numpy().tobytes() == result["plant.p"].tobytes()
    array = result.to_numpy()
    assert array.dtype.names == tuple(result)
    assert array["controller.motor_command"].tobytes() == result["controller.motor_command"].tobytes()
    with pytest.raises(ValueError):
        result["plant.theta"][0] = 1.0  # read-only: a result is what was computed
    with pytest.raises(KeyError, match="no column 'plant.thetaa'"):
        result["plant.thetaa"]
    assert repr(result) == "<cosim.Result: 501 rows of %d variables, t = 0 to 0.5 s>" % (len(result) - 1)


def test_record_and_signals_change_what_a_run_records_and_drives(tmp_path):
    push = [{"to": "plant.disturbance_force", "kind": "pulse", "time": 0.5, "duration": 0.1, "amplitude": 2.0}]
    result = cosim.run(stop_time=2, record=["plant.theta", "plant.p"], signals=push)
    assert list(result) == ["time", "plant.theta", "plant.p"]
    calm = cosim.run(stop_time=2, record=["plant.theta"])
    assert calm["plant.theta"][400] == result["plant.theta"][400]
    assert calm["plant.theta"][700] != result["plant.theta"][700]


def test_the_view_is_the_clis_page(tmp_path):
    result = cosim.run(stop_time=1)
    path = result.view(tmp_path / "run.html")
    page = open(path).read()
    cli("run", "--stop", "1", "--no-plot", "--view", "-o", tmp_path / "run.csv")
    assert page == (tmp_path / "run.html").read_text()
    frame = result._repr_html_()
    assert frame.startswith('<iframe srcdoc="&lt;!DOCTYPE html&gt;'), frame[:80]
    assert "&lt;script" in frame and "<script" not in frame


def test_nan_and_infinity_are_passed_as_the_cli_passes_them(tmp_path):
    for value, text in [(math.nan, "nan"), (math.inf, "inf")]:
        with pytest.raises(cosim.Error) as raised:
            cosim.run(stop_time=0.1, params={"plant.theta0": value})
        from conftest import cli_error

        assert str(raised.value) == cli_error("run", cosim.system_path(), "--stop", "0.1", "--param", "plant.theta0=" + text,
                                              "--no-plot", "-o", tmp_path / "x.csv")


def test_enumeration_items_are_taken_by_name():
    named = cosim.run(stop_time=1, params={"controller.mode": "lqr", "controller.estimator": "kalman"})
    numbered = cosim.run(stop_time=1, params={"controller.mode": 3, "controller.estimator": 3})
    assert named.csv() == numbered.csv()
    with pytest.raises(cosim.DescriptionError, match=r"'lqrr' is not an item of ControllerMode \(items: pd \(1\), pid \(2\), lqr \(3\)\)$"):
        cosim.run(stop_time=1, params={"controller.mode": "lqrr"})
