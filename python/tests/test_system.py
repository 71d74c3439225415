"""cosim.System: stepping from Python gives the run's rows; values read and set between
steps; states saved and restored; a controller written in Python balances the plant."""

import pytest

import cosim


def test_a_system_stepped_to_its_stop_time_records_the_runs_rows():
    whole = cosim.run(stop_time=1.5)
    with cosim.System(stop_time=1.5) as system:
        system.initialize()
        assert system.time == 0.0 and system.stop_time == 1.5
        assert system.step(7) is True
        assert system.time == 0.007
        while system.step(100):
            pass
        stepped = system.result()
    assert system.time == 1.5
    assert list(stepped) == list(whole)
    for name in whole:
        assert stepped[name].tobytes() == whole[name].tobytes(), name
    with pytest.raises(cosim.Error, match="the system is terminated"):
        system.step()


def test_values_are_read_and_set_by_name_between_steps(plant_alone):
    with cosim.System(plant_alone, params={"plant.theta0": 0.05}) as system:
        assert system.get("plant.theta") == 0.05
        system.step(10)
        assert system.get("plant.fallen") == 0.0
        assert system.get("plant.encoder_left") == 0.0
        system.set("plant.motor_command", 40)
        system.step(200)
        assert system.get("plant.encoder_left") != 0.0, "the command drove the wheels"


def test_refused_sets_say_why(plant_alone):
    robot = cosim.System()
    with pytest.raises(cosim.DescriptionError) as connected:
        robot.set("plant.motor_command", 1)
    assert str(connected.value) == ("set plant.motor_command: the system sets this input at every step "
                                    "(a connection or a signal drives it)")
    with pytest.raises(cosim.DescriptionError, match=r"^set plant.theta: only inputs and parameters can be set \(causality output\)$"):
        robot.set("plant.theta", 0.1)
    with pytest.raises(cosim.DescriptionError, match=r"^set plant.nothing: instance 'plant' \(.*BalancingRobot.fmu\) has no variable 'nothing'$"):
        robot.set("plant.nothing", 0.1)
    with pytest.raises(cosim.DescriptionError, match=r"^get robot.theta: no instance named 'robot' \(instances: plant, controller\)$"):
        robot.get("robot.theta")
    with pytest.raises(cosim.DescriptionError, match=r"^set plant.motor_command: NaN is not a finite number$"):
        cosim.System(plant_alone).set("plant.motor_command", float("nan"))
    robot.step()
    with pytest.raises(cosim.DescriptionError, match=r"^set plant.M: a fixed parameter cannot change after initialization \(only tunable ones can\)$"):
        robot.set("plant.M", 1.0)
    robot.set("controller.k_tilt", -3000.0)  # tunable: allowed between steps
    robot.terminate()


def test_a_restored_state_repeats_the_same_future():
    system = cosim.System(stop_time=1.0)
    system.step(300)
    saved = system.save_state()
    assert repr(saved) == "<cosim.State at t = 0.3 s>"
    system.step(400)
    first = system.result()
    system.restore_state(saved)
    assert system.time == 0.3 and system.result().rows == 301
    system.step(400)
    again = system.result()
    for name in first:
        assert again[name].tobytes() == first[name].tobytes(), name
    other = cosim.System(stop_time=1.0)
    with pytest.raises(cosim.Error, match="that state belongs to another system"):
        other.restore_state(saved)
    system.terminate()


def pd_balances(plant_alone, k_tilt, k_rate):
    """The docs' example: a PD law on the true tilt, written in Python, drives the plant."""
    with cosim.System(plant_alone, params={"plant.theta0": 0.05}) as robot:
        while robot.step():
            theta, rate = robot.get("plant.theta"), robot.get("plant.theta_dot")
            command = max(-127.0, min(127.0, k_tilt * theta + k_rate * rate))
            robot.set("plant.motor_command", round(command))
        return robot.result()


def test_a_pd_law_in_python_balances_the_plant_alone(plant_alone):
    result = pd_balances(plant_alone, -2500.0, -15.0)
    assert result["plant.fallen"].max() == 0.0
    assert abs(result["plant.theta"][-500:]).max() < 0.02
    fell = pd_balances(plant_alone, 0.0, 0.0)
    assert fell["plant.fallen"].max() == 1.0, "without the law it falls: the law is doing the work"
