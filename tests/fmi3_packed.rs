//! The packed FMI 3.0 FMUs of `target/fmu/fmi3/`, loaded with dlopen as a tool would: each
//! archive holds what its library generates for this source, the library runs the model
//! as the in-process layer does, the plant and the controller in closed loop give what the
//! FMI 2.0 pair gives bit for bit, and each library loads and unloads a thousand times.

use fmi3_export::types::*;
use fmi3_testing::{Api, Instance, PackedFmu, Values};

fn packed(relative: &str, model_identifier: &str) -> PackedFmu {
    PackedFmu::open_packed(relative, model_identifier).unwrap_or_else(|e| panic!("{e}"))
}

/// Each archive: the model description and documentation its library writes, which are
/// those of this source (the in-process layer's), and the library under the FMI 3.0
/// platform tuple.
#[test]
fn each_archive_holds_its_librarys_model_description_and_documentation() {
    archive_is_this_sources::<balancing_robot::BalancingRobot>("");
    archive_is_this_sources::<pd_controller::PdController>("");
    archive_is_this_sources::<fmi2_export::Clocked<pd_controller::PdController>>("clocked/");
    archive_is_this_sources::<test_gain::Gain>("test/");
    archive_is_this_sources::<test_integrator::Integrator>("test/");
    archive_is_this_sources::<test_feedthrough::Feedthrough>("test/");
}

/// The archive `<folder><model identifier>.fmu` of `M` holds what its library and the
/// in-process layer write.
fn archive_is_this_sources<M: fmi2_export::Model>(folder: &str) {
    let id = M::MODEL_IDENTIFIER;
    let relative = format!("{folder}{id}.fmu");
    let fmu = packed(&relative, id);
    let in_archive = std::fs::read_to_string(fmu.dir.join("modelDescription.xml")).unwrap();
    assert!(
        in_archive == fmu.api.model_description_text(),
        "{relative}: stale archive, repack"
    );
    assert!(
        in_archive == Api::in_process::<M>().model_description_text(),
        "{relative} is older than this source: run `cargo xtask package`"
    );
    let doc = std::fs::read_to_string(fmu.dir.join("documentation/index.html")).unwrap();
    assert!(doc.contains("instantiationToken <code>{"), "{relative}: {doc}");
    assert!(
        !fmu.dir.join("binaries/linux64").exists(),
        "{relative}: an FMI 2.0 platform folder"
    );
}

/// One closed-loop step of plant and controller, FMI 3.0: the controller reads the
/// plant's outputs, the plant the controller's command.
fn exchange(plant: &Instance, controller: &Instance) {
    for name in packed_fmu_tests::closed_loop::INTEGER_CONNECTIONS {
        assert_eq!(controller.set(name, plant.get::<i32>(name)), FMI3_OK, "{name}");
    }
    assert_eq!(
        plant.set("motor_command", controller.get::<f64>("motor_command")),
        FMI3_OK
    );
}

/// The packed FMI 3.0 plant and controller, Gauss-Seidel in a plain loop, against the
/// packed FMI 2.0 pair in the same loop: the same tilt and position bit for bit for 2 s.
#[test]
fn the_fmi3_closed_loop_is_the_fmi2_closed_loop_bit_for_bit() {
    let (plant3, controller3) = (
        packed("BalancingRobot.fmu", "BalancingRobot"),
        packed("PDController.fmu", "PDController"),
    );
    let (plant, controller) = (
        plant3.api.instantiate("plant"),
        controller3.api.instantiate("controller"),
    );
    let plant2 = packed_fmu_tests::closed_loop::packed("BalancingRobot");
    let controller2 = packed_fmu_tests::closed_loop::packed("PDController");
    let (p2, c2) = (
        plant2.api.instantiate("plant"),
        controller2.api.instantiate("controller"),
    );
    assert_eq!((plant.set("theta0", 0.05), p2.set_real("theta0", 0.05)), (FMI3_OK, 0));
    plant.initialize();
    controller.initialize();
    p2.initialize();
    c2.initialize();
    let h = 0.001;
    for k in 0..2000 {
        let t = f64::from(k) * h;
        exchange(&plant, &controller);
        assert_eq!(controller.step(t, h), FMI3_OK);
        assert_eq!(plant.step(t, h), FMI3_OK);
        for name in packed_fmu_tests::closed_loop::INTEGER_CONNECTIONS {
            assert_eq!(c2.set_integer(name, p2.integer(name)), 0);
        }
        assert_eq!(p2.set_real("motor_command", c2.real("motor_command")), 0);
        assert_eq!((c2.step(t, h), p2.step(t, h)), (0, 0));
        for name in ["theta", "p", "motor_voltage"] {
            assert_eq!(
                plant.get::<f64>(name).to_bits(),
                p2.real(name).to_bits(),
                "{name} at step {k}"
            );
        }
    }
    assert!(plant.get::<f64>("theta").abs() < 0.05, "the robot balances");
}

/// Loads the packed `<id>.fmu`, sets `name` = `value`, initializes, steps 10 ms, lets
/// `check` look at the instance and unloads the library, a thousand times.
fn loads_runs_and_unloads<V: Values>(id: &str, (name, value): (&str, V), check: impl Fn(&Instance)) {
    let run = |instance: &Instance| {
        assert_eq!(instance.set(name, value), FMI3_OK);
        instance.initialize();
        assert_eq!(instance.step(0.0, 0.01), FMI3_OK);
        check(instance);
    };
    packed(&format!("{id}.fmu"), id)
        .load_run_unload(id, fmi2_testing::load_cycles(), run)
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn loads_runs_and_unloads_a_thousand_times() {
    loads_runs_and_unloads("BalancingRobot", ("theta0", 0.1), |instance| {
        assert!(instance.get::<f64>("theta") > 0.1);
    });
}

#[test]
fn the_controller_loads_runs_and_unloads_a_thousand_times() {
    loads_runs_and_unloads("PDController", ("ir_front_left", 900), |instance| {
        assert!(
            instance.get::<f64>("tilt") < 0.0,
            "front nearer than back: leaning forward"
        );
    });
}

/// The test FMUs run as their FMI 2.0 twins: Gain's typed copies, Integrator's Euler step,
/// Feedthrough's request to stop as `terminateSimulation`.
#[test]
fn the_test_fmus_run() {
    let gain = packed("test/Gain.fmu", "Gain");
    let instance = gain.api.instantiate("gain");
    instance.initialize();
    assert_eq!(instance.set("u", 2.0), FMI3_OK);
    assert_eq!(instance.step(0.0, 0.1), FMI3_OK);
    assert_eq!(instance.get::<f64>("y"), 2.0 * instance.get::<f64>("k"));
    let integrator = packed("test/Integrator.fmu", "Integrator");
    let instance = integrator.api.instantiate("integrator");
    instance.initialize();
    assert_eq!(instance.set("u", 3.0), FMI3_OK);
    assert_eq!((instance.step(0.0, 0.5), instance.step(0.5, 0.5)), (FMI3_OK, FMI3_OK));
    assert_eq!(instance.get::<f64>("x"), 3.0);
    let feedthrough = packed("test/Feedthrough.fmu", "Feedthrough");
    let instance = feedthrough.api.instantiate("feedthrough");
    assert_eq!(instance.set("stop_at", 0.2), FMI3_OK);
    instance.initialize();
    let steps: Vec<bool> = (0..3)
        .map(|k| instance.do_step(f64::from(k) * 0.1, 0.1).terminate_simulation)
        .collect();
    assert_eq!(steps, [false, true, true]);
}
