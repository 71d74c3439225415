//! The design against known answers: the tutorial's LQR, the Riccati residuals, the sampled
//! loop of the default robot, and the controller's mode defaults.

use nalgebra::DMatrix;
use pd_controller::PdController;
use pd_controller::mode_defaults::{DEFAULT_LQR_GAINS, DEFAULT_PID_GAINS};
use pd_controller::riccati::{care_residual, dare_residual};
use robot_physics::robot::Input;
use robot_tool::design::{Check, DEFAULT_WEIGHTS, Design, Weights, design, poles};
use robot_tool::output::{lqr_pairs, parameter_file, pid_pairs, rounded};
use robot_tool::setup::Setup;
use std::sync::OnceLock;
use system_description::ParameterFile;

fn tutorial() -> Design {
    let mut setup = Setup::load(&[]).unwrap();
    setup.robot.motor_enabled = false;
    let weights = Weights {
        q: [5000.0, 100.0, 0.0, 0.0],
        r: 1.0,
        ..DEFAULT_WEIGHTS
    };
    design(&setup, Input::ExternalForce, &weights).unwrap()
}

/// The default robot's design, once for every test (its gain searches take seconds).
fn default_design() -> &'static Design {
    static DESIGN: OnceLock<Design> = OnceLock::new();
    DESIGN.get_or_init(|| design(&Setup::load(&[]).unwrap(), Input::MotorCommand, &DEFAULT_WEIGHTS).unwrap())
}

#[test]
fn the_tutorials_gain_and_poles_are_reproduced() {
    // θ > 0 leans towards −p here, as the seed's φ: the same K, no sign change.
    let design = tutorial();
    let expected = [-70.7107, 105.5298, -37.8345, 20.9238];
    for (k, want) in design.continuous.gain.iter().zip(expected) {
        assert!((k - want).abs() < 1e-3, "K = {}", design.continuous.gain);
    }
    let closed = poles(&(&design.a - &design.b * &design.continuous.gain));
    let expected = [
        (-8.4910, -7.9283),
        (-8.4910, 7.9283),
        (-4.7592, -0.8309),
        (-4.7592, 0.8309),
    ];
    for (pole, (re, im)) in closed.iter().zip(expected) {
        assert!((pole.re - re).abs() < 1e-3 && (pole.im - im).abs() < 1e-3, "{closed:?}");
    }
    assert!(design.modes.is_none(), "u = F gives no controller gains");
}

#[test]
fn riccati_residuals_are_below_1e_9_relative() {
    let r = DMatrix::<f64>::identity(1, 1);
    for (design, weights) in [
        (tutorial(), [5000.0, 100.0, 0.0, 0.0]),
        (default_design().clone(), DEFAULT_WEIGHTS.q),
    ] {
        let q = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&weights));
        let continuous = care_residual(&design.a, &design.b, &q, &r, &design.continuous.cost);
        assert!(continuous <= 1e-9, "continuous residual {continuous}");
        let (ad, bd) = pd_controller::design::zoh(&design.a, &design.b, design.period);
        let discrete = dare_residual(&ad, &bd, &q, &r, &design.discrete.cost);
        assert!(discrete <= 1e-9, "discrete residual {discrete}");
        // The residual test can fail: a perturbed X is far from a solution.
        let perturbed = &design.continuous.cost * 1.001;
        assert!(care_residual(&design.a, &design.b, &q, &r, &perturbed) > 1e-6);
    }
}

#[test]
fn the_retuned_laws_are_stable_in_the_sampled_loop_where_the_designed_ones_are_not() {
    let modes = default_design().modes.as_ref().unwrap();
    for (name, check) in [
        ("lqr", modes.lqr_check),
        ("pid", modes.pid_check),
        ("pd", modes.pd_check),
    ] {
        println!("{name}: {check:?}");
        assert!(
            check.spectral_radius < 1.0 && check.decay_rate < -0.5,
            "{name}: {check:?}"
        );
        assert_eq!(check.samples, 380, "the common period of 38 ms IR and 20 ms motor");
    }
    // The check can fail: the LQR and LQI as designed do not survive the 38 ms IR latency.
    for check in [modes.designed_lqr_check, modes.designed_pid_check] {
        assert!(check.spectral_radius > 1.0, "{check:?}");
    }
}

/// The controller's lqr and pid defaults (its table's start values) are tested by what they
/// do, as the pd defaults are, not by the digits a Nelder–Mead search reaches (which move
/// with rounding: a change of 2e-10 in the discrete K moved `robot design`'s lqr k_tilt_rate
/// from 41.0 to 29.4). In the sampled loop of the default robot each is stable, decays
/// faster than −0.5 1/s, and at least as fast as the gains the design finds now.
#[test]
fn the_controllers_mode_defaults_are_stable_and_as_fast_as_the_design() {
    let modes = default_design().modes.clone().unwrap();
    for (mode, designed) in [("lqr", modes.lqr_check), ("pid", modes.pid_check)] {
        let mut file: ParameterFile =
            serde_json::from_str(&format!(r#"{{"parameters": {{"controller": {{"mode": "{mode}"}}}}}}"#)).unwrap();
        file.file = "mode.json".into();
        let setup = Setup::load(&[file]).unwrap();
        let shipped = Check::of(&setup.closed_loop(setup.law));
        println!("{mode}: shipped {shipped:?}, designed now {designed:?}");
        assert!(
            shipped.spectral_radius < 1.0 && shipped.decay_rate < -0.5,
            "{mode}: {shipped:?}"
        );
        assert!(
            shipped.decay_rate <= designed.decay_rate,
            "{mode}: shipped {shipped:?}, designed {designed:?}"
        );
    }
    // And the table's start values are the constants of controller/src/mode_defaults.rs.
    let lqr = lqr_pairs(&DEFAULT_LQR_GAINS).map(|(name, gain)| (format!("lqr_{name}"), gain));
    let pid = pid_pairs(&DEFAULT_PID_GAINS).map(|(name, gain)| (format!("pid_{name}"), gain));
    let description = fmi2_export::xml::description::<PdController>();
    for (name, gain) in lqr.iter().chain(&pid) {
        let start: f64 = description
            .variable(name)
            .unwrap()
            .start
            .as_deref()
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(start, *gain, "{name}");
    }
}

#[test]
fn the_parameter_file_selects_the_mode_and_its_gains() {
    let modes = default_design().modes.clone().unwrap();
    let text = parameter_file(&modes, "pid", "a \"test\"");
    let file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let controller = &file["parameters"]["controller"];
    assert_eq!(controller["mode"], 2);
    let written = controller["pid_ki_position"].as_f64().unwrap();
    assert_eq!(written, rounded(modes.pid.ki_position).parse::<f64>().unwrap());
    assert!((written - modes.pid.ki_position).abs() < 1e-5 * written.abs());
    assert_eq!(file["description"], "a \"test\"");
}
