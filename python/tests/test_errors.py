"""Bad input raises cosim.Error with the CLI's message word for word; what was computed
before a failure stays on the exception; the interpreter survives."""

import json

import pytest

import cosim
from conftest import ROOT, cli_error


def refusal(call, *cli_arguments, kind=cosim.Error, cwd=None):
    with pytest.raises(kind) as raised:
        call()
    assert str(raised.value) == cli_error(*cli_arguments, cwd=cwd)
    return raised.value


def test_a_misspelt_parameter(tmp_path):
    error = refusal(lambda: cosim.run(params={"controller.k_tlit": -3000}),
                    "run", cosim.system_path(), "--param", "controller.k_tlit=-3000.0", "-o", tmp_path / "x.csv",
                    kind=cosim.DescriptionError)
    assert error.partial is None


def test_a_parameter_of_the_wrong_type(tmp_path):
    refusal(lambda: cosim.run(params={"controller.k_tilt": "fast"}),
            "run", cosim.system_path(), "--param", "controller.k_tilt=fast", "-o", tmp_path / "x.csv", kind=cosim.DescriptionError)
    refusal(lambda: cosim.run(params={"plant.motor_enabled": 0.5}),
            "run", cosim.system_path(), "--param", "plant.motor_enabled=0.5", "-o", tmp_path / "x.csv", kind=cosim.DescriptionError)
    refusal(lambda: cosim.run(params={"nodot": 1}),
            "run", cosim.system_path(), "--param", "nodot=1.0", "-o", tmp_path / "x.csv", kind=cosim.DescriptionError)


def test_a_missing_system_file(tmp_path):
    missing = tmp_path / "nowhere.json"
    refusal(lambda: cosim.run(missing), "run", missing, "-o", tmp_path / "x.csv", kind=cosim.DescriptionError)
    refusal(lambda: cosim.System(missing), "run", missing, "-o", tmp_path / "x.csv", kind=cosim.DescriptionError)


def test_a_system_whose_fmu_is_missing(tmp_path):
    system = {"fmus": [{"path": str(tmp_path / "No.fmu"), "name": "a"}], "stop_time": 1, "step_size": 0.1}
    (tmp_path / "s.json").write_text(json.dumps(system))
    refusal(lambda: cosim.run(system), "run", tmp_path / "s.json", "-o", tmp_path / "x.csv", kind=cosim.FmuError)


def test_a_study_with_a_typo(tmp_path):
    study = {"system": str(ROOT / "systems/robot.json"), "stop_time": 1,
             "design": {"kind": "list", "parameters": ["controller.k_tilt"], "points": [[-3000]]},
             "metrics": [{"name": "m", "kind": "rms", "variable": "plant.thetaa"}]}
    (tmp_path / "study.json").write_text(json.dumps(study))
    with pytest.raises(cosim.DescriptionError) as raised:
        cosim.sweep(tmp_path / "study.json", progress=False)
    assert str(raised.value) == cli_error("sweep", tmp_path / "study.json", "-o", tmp_path / "x.csv")
    with pytest.raises(cosim.DescriptionError) as from_dict:
        cosim.sweep(study, progress=False)
    assert str(from_dict.value) == str(raised.value).replace(str(tmp_path / "study.json"), "the study dict")


def test_an_unknown_algorithm_and_a_bad_signal():
    with pytest.raises(cosim.DescriptionError, match="^unknown algorithm 'fast': use jacobi or gauss-seidel$"):
        cosim.run(algorithm="fast")
    with pytest.raises(cosim.DescriptionError, match="^signals: "):
        cosim.run(signals=[{"to": "plant.disturbance_force", "kind": "wave"}])


def test_an_fmu_that_fails_mid_run_keeps_the_rows_before(tmp_path, misbehaving):
    system = {"fmus": [{"path": misbehaving, "name": "m", "parameters": {"mode": 1, "at": 0.45}}],
              "stop_time": 1, "step_size": 0.1}
    (tmp_path / "s.json").write_text(json.dumps(system))
    with pytest.raises(cosim.SimulationError) as raised:
        cosim.run(system)
    assert str(raised.value) == cli_error("run", tmp_path / "s.json", "--no-plot", "-o", tmp_path / "x.csv")
    partial = raised.value.partial
    assert isinstance(partial, cosim.Result)
    assert list(partial["time"]) == pytest.approx([0.0, 0.1, 0.2, 0.3, 0.4])
    with open(tmp_path / "x.csv") as f:
        assert len(f.read().splitlines()) == 1 + partial.rows, "the CLI kept the same rows"
    assert cosim.run(stop_time=0.01).rows == 11, "the interpreter goes on"


def test_a_stepped_system_that_fails_keeps_its_rows(misbehaving):
    system = {"fmus": [{"path": misbehaving, "name": "m", "parameters": {"mode": 3, "at": 0.25}}],
              "stop_time": 1, "step_size": 0.1}
    stepped = cosim.System(system)
    with pytest.raises(cosim.SimulationError, match="fmi2DoStep failed with Fatal") as raised:
        while stepped.step():
            pass
    assert list(raised.value.partial["m.y"]) == pytest.approx([0.0, 0.1, 0.2])
    with pytest.raises(cosim.Error, match=r"^step: the system is terminated \(make a new one\)$"):
        stepped.step()
    assert stepped.result().rows == 3
