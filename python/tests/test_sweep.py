"""cosim.sweep(): the CLI's study, bit for bit, as a DataFrame; on threads, in shards,
on a Dask LocalCluster."""

import json

import numpy
import pandas
import pytest

import cosim
from conftest import ROOT, ROUND_TRIP, cli

STUDY = {
    "system": str(ROOT / "systems/robot.json"),
    "stop_time": 2.0,
    "parameters": {"plant.theta0": 0.1},
    "design": {
        "kind": "grid",
        "parameters": [
            {"parameter": "controller.k_tilt", "from": -300, "to": -9000, "count": 3},
            {"parameter": "controller.k_tilt_rate", "from": -50, "to": -1500, "count": 3},
        ],
    },
    "seeds": {"parameter": "plant.noise_seed", "count": 2},
    "metrics": [
        {"name": "fell", "kind": "any", "when": "plant.fallen"},
        {"name": "time_to_fall", "kind": "first_time", "when": "plant.fallen"},
        {"name": "rms_tilt", "kind": "rms", "variable": "plant.theta", "from": 1.0},
    ],
    "stop_when": "plant.fallen",
}


def cli_frame(tmp_path, study, *arguments):
    (tmp_path / "study.json").write_text(json.dumps(study))
    cli("sweep", tmp_path / "study.json", "-o", tmp_path / "cli.csv", *arguments)
    return pandas.read_csv(tmp_path / "cli.csv", **ROUND_TRIP)


def assert_same_rows(frame, table):
    assert list(frame.columns) == list(table.columns)
    assert len(frame) == len(table)
    for name in table.columns:
        if name == "error":
            texts = [None if isinstance(e, float) else e for e in table[name]]
            assert list(frame[name]) == texts, name
        else:
            expected = table[name].to_numpy(dtype=frame[name].dtype)
            assert frame[name].to_numpy().tobytes() == expected.tobytes(), name


def test_a_study_is_the_cli_study_bit_for_bit(tmp_path):
    table = cli_frame(tmp_path, STUDY)
    frame = cosim.sweep(STUDY, progress=False)
    assert frame["run"].dtype == numpy.int64 and list(frame["run"]) == list(range(18))
    assert frame["fell"].sum() > 0 and frame["fell"].sum() < 18, "some fall, some stand: a real study"
    assert_same_rows(frame, table)
    from_file = cosim.sweep(tmp_path / "study.json", jobs=1, progress=False)
    assert_same_rows(from_file, table)


def test_a_shard_is_its_part_of_the_rows(tmp_path):
    table = cli_frame(tmp_path, STUDY, "--shard", "2/3")
    assert_same_rows(cosim.sweep(STUDY, shard=(2, 3), progress=False), table)
    assert_same_rows(cosim.sweep(STUDY, shard="2/3", progress=False), table)
    with pytest.raises(cosim.DescriptionError, match=r"^--shard 4/3: expected i/n with 1 <= i <= n, e\.g\. 2/4$"):
        cosim.sweep(STUDY, shard=(4, 3))
    with pytest.raises(cosim.DescriptionError, match="^--jobs 0: must be at least 1$"):
        cosim.sweep(STUDY, jobs=0)


def test_a_failed_run_is_a_row_with_its_error(tmp_path, misbehaving):
    system = {"fmus": [{"path": misbehaving, "name": "m"}], "stop_time": 1.0, "step_size": 0.1}
    (tmp_path / "m.json").write_text(json.dumps(system))
    study = {"system": str(tmp_path / "m.json"),
             "design": {"kind": "list", "parameters": ["m.mode"], "points": [[0], [1], [0]]},
             "metrics": [{"name": "last", "kind": "final", "variable": "m.y"}]}
    table = cli_frame(tmp_path, study)
    frame = cosim.sweep(study, progress=False)
    assert_same_rows(frame, table)
    assert frame["error"][0] is None and frame["error"][1].startswith("instance 'm': fmi2DoStep failed with Error")


def test_the_progress_bar_counts_every_run(capsys):
    cosim.sweep(STUDY, progress=True)
    assert "18/18" in capsys.readouterr().err


def test_a_dask_cluster_gives_the_same_rows(tmp_path):
    from dask.distributed import Client, LocalCluster

    table = cli_frame(tmp_path, STUDY)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            frame = cosim.sweep(STUDY, client=client, progress=False)
    assert_same_rows(frame, table)


def test_a_crash_costs_its_run_not_the_study_nor_the_interpreter(tmp_path, misbehaving):
    system = {"fmus": [{"path": misbehaving, "name": "m"}], "stop_time": 1.0, "step_size": 0.1}
    (tmp_path / "m.json").write_text(json.dumps(system))
    study = {"system": str(tmp_path / "m.json"),
             "design": {"kind": "list", "parameters": ["m.mode"], "points": [[0], [5], [0], [7], [0], [6]]},
             "metrics": [{"name": "last", "kind": "final", "variable": "m.y"}]}
    table = cli_frame(tmp_path, study)
    frame = cosim.sweep(study, progress=False)
    assert_same_rows(frame, table)
    assert frame["error"][1] == "instance 'm': the FMU crashed (SIGSEGV) in fmi2DoStep at t = 0.5"
    assert frame["error"][3] == "instance 'm': the FMU called exit() in fmi2DoStep at t = 0.5"
    assert frame["error"][5] == "instance 'm': the FMU aborted (SIGABRT) in fmi2DoStep at t = 0.5"
    assert list(frame["last"][[0, 2, 4]]) == [1.0, 1.0, 1.0]
    threads = cosim.sweep(dict(study, design={"kind": "list", "parameters": ["m.mode"], "points": [[0], [1]]}),
                          progress=False, isolated=False)
    assert threads["error"][0] is None and threads["error"][1].startswith("instance 'm': fmi2DoStep failed")
