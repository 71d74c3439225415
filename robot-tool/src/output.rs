//! What `cargo robot design` prints and writes: the report, the parameter file of the gains
//! (the format of `cosim run --params`), and the source of the controller's mode defaults.

use crate::design::{Check, Design, ModeGains, poles};
use nalgebra::{Complex, DMatrix};
use pd_controller::CONTROLLER_MODE;
use pd_controller::design::zoh;
use pd_controller::modes::{PidGains, StateGains};
use std::fmt::Write;

/// The design as JSON, for a check from outside (`scripts/riccati_check.py`): A, B, Q, R,
/// the period, and each LQR's X and K (the discrete one with its Ad, Bd), matrices as rows.
pub fn design_json(design: &Design, q: &[f64; 4], r: f64) -> serde_json::Value {
    let rows = |m: &DMatrix<f64>| -> Vec<Vec<f64>> { m.row_iter().map(|row| row.iter().copied().collect()).collect() };
    let (ad, bd) = zoh(&design.a, &design.b, design.period);
    let q = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(q));
    serde_json::json!({
        "A": rows(&design.a),
        "B": rows(&design.b),
        "Q": rows(&q),
        "R": [[r]],
        "period": design.period,
        "continuous": {"X": rows(&design.continuous.cost), "K": rows(&design.continuous.gain)},
        "discrete": {"Ad": rows(&ad), "Bd": rows(&bd), "X": rows(&design.discrete.cost), "K": rows(&design.discrete.gain)},
    })
}

fn matrix_text(matrix: &DMatrix<f64>) -> String {
    let mut text = String::new();
    for row in matrix.row_iter() {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>12.4}")).collect();
        writeln!(text, "  [{} ]", cells.join("")).unwrap();
    }
    text
}

fn poles_text(poles: &[Complex<f64>]) -> String {
    let text: Vec<String> = poles
        .iter()
        .map(|z| {
            if z.im.abs() < 1e-9 {
                format!("{:.4}", z.re)
            } else {
                format!("{:.4} {} {:.4}i", z.re, if z.im < 0.0 { '-' } else { '+' }, z.im.abs())
            }
        })
        .collect();
    text.join(", ")
}

fn gain_text(gain: &DMatrix<f64>) -> String {
    let cells: Vec<String> = gain.iter().map(|v| format!("{v:.4}")).collect();
    format!("[{}]", cells.join(", "))
}

fn check_text(check: &Check) -> String {
    let verdict = if check.spectral_radius < 1.0 {
        "stable"
    } else {
        "UNSTABLE"
    };
    format!(
        "spectral radius {:.6} over {} samples ({verdict}), slowest decay {:.3} 1/s",
        check.spectral_radius, check.samples, check.decay_rate
    )
}

/// The printed report: A, B, open-loop poles, the continuous and discrete K with their
/// closed-loop poles, and the modes' gains with their sampled-loop checks.
pub fn report(design: &Design, input: &str, sampling: &str) -> String {
    let mut text = String::new();
    let t = &mut text;
    writeln!(
        t,
        "Linearised at upright, x = (p, theta, p_dot, theta_dot), u = {input}:"
    )
    .unwrap();
    writeln!(t, "A =\n{}B =\n{}", matrix_text(&design.a), matrix_text(&design.b)).unwrap();
    writeln!(t, "open-loop poles: {}", poles_text(&poles(&design.a))).unwrap();
    let continuous = &design.continuous;
    writeln!(t, "\ncontinuous LQR (u = -K x): K = {}", gain_text(&continuous.gain)).unwrap();
    writeln!(t, "  Riccati residual {:.1e} (relative)", continuous.residual).unwrap();
    let closed = &design.a - &design.b * &continuous.gain;
    writeln!(t, "  closed-loop poles: {}", poles_text(&poles(&closed))).unwrap();
    let discrete = &design.discrete;
    writeln!(
        t,
        "\ndiscrete LQR at T = {} s (ZOH): K = {}",
        design.period,
        gain_text(&discrete.gain)
    )
    .unwrap();
    writeln!(t, "  Riccati residual {:.1e} (relative)", discrete.residual).unwrap();
    let (ad, bd) = zoh(&design.a, &design.b, design.period);
    let closed = poles(&(ad - bd * &discrete.gain));
    writeln!(t, "  closed-loop poles z: {}", poles_text(&closed)).unwrap();
    let rates: Vec<Complex<f64>> = closed.iter().map(|z| z.ln() / design.period).collect();
    writeln!(t, "  as s = ln(z)/T: {}", poles_text(&rates)).unwrap();
    if let Some(modes) = &design.modes {
        write_modes(t, modes, sampling);
    }
    text
}

/// The modes in the sampled loop (`sampling` says what it holds and delays): the laws as
/// designed, the `pd` gains, and the retuned `lqr`/`pid` gains.
fn write_modes(t: &mut String, modes: &ModeGains, sampling: &str) {
    let (l, p) = (&modes.lqr, &modes.pid);
    writeln!(t, "\nin the sampled loop ({sampling}):").unwrap();
    writeln!(
        t,
        "  discrete LQR as designed: {}",
        check_text(&modes.designed_lqr_check)
    )
    .unwrap();
    writeln!(t, "  LQI (pid) as designed: {}", check_text(&modes.designed_pid_check)).unwrap();
    writeln!(t, "  pd gains: {}", check_text(&modes.pd_check)).unwrap();
    writeln!(
        t,
        "lqr mode (retuned for the sampled loop): {}",
        check_text(&modes.lqr_check)
    )
    .unwrap();
    writeln!(
        t,
        "  lqr_k_position {}, lqr_k_tilt {}, lqr_k_speed {}, lqr_k_tilt_rate {}",
        rounded(l.k_position),
        rounded(l.k_tilt),
        rounded(l.k_speed),
        rounded(l.k_tilt_rate)
    )
    .unwrap();
    writeln!(
        t,
        "pid mode (the LQI with the integral of p, retuned): {}",
        check_text(&modes.pid_check)
    )
    .unwrap();
    writeln!(
        t,
        "  pid_kp_position {}, pid_ki_position {}, pid_kd_position {}, pid_kp_tilt {}, pid_ki_tilt {}, pid_kd_tilt {}",
        rounded(p.kp_position),
        rounded(p.ki_position),
        rounded(p.kd_position),
        rounded(p.kp_tilt),
        rounded(p.ki_tilt),
        rounded(p.kd_tilt)
    )
    .unwrap();
}

/// Six significant digits, as the defaults and the parameter files carry them.
pub fn rounded(value: f64) -> String {
    if value == 0.0 {
        return "0.0".into();
    }
    let decimals = (5 - value.abs().log10().floor() as i32).max(1) as usize;
    format!("{value:.decimals$}")
}

/// A parameter file (`cosim run --params FILE`) selecting `mode` with its designed gains.
pub fn parameter_file(modes: &ModeGains, mode: &str, description: &str) -> String {
    let value = CONTROLLER_MODE.value_of(mode).unwrap_or(1);
    let mut gains = vec![("mode".to_string(), value.to_string())];
    let named = |prefix: &str, pairs: &[(&str, f64)]| -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(name, v)| (format!("{prefix}{name}"), rounded(*v)))
            .collect()
    };
    gains.extend(if mode == "pid" {
        named("pid_", &pid_pairs(&modes.pid))
    } else {
        named("lqr_", &lqr_pairs(&modes.lqr))
    });
    let lines: Vec<String> = gains.iter().map(|(k, v)| format!("      \"{k}\": {v}")).collect();
    format!(
        "{{\n  \"description\": {},\n  \"parameters\": {{\n    \"controller\": {{\n{}\n    }}\n  }}\n}}\n",
        serde_json::to_string(description).unwrap(),
        lines.join(",\n")
    )
}

/// The lqr gains by parameter name without the `lqr_` prefix.
pub fn lqr_pairs(gains: &StateGains) -> [(&'static str, f64); 4] {
    [
        ("k_position", gains.k_position),
        ("k_tilt", gains.k_tilt),
        ("k_speed", gains.k_speed),
        ("k_tilt_rate", gains.k_tilt_rate),
    ]
}

/// The pid gains by parameter name without the `pid_` prefix.
pub fn pid_pairs(gains: &PidGains) -> [(&'static str, f64); 6] {
    [
        ("kp_position", gains.kp_position),
        ("ki_position", gains.ki_position),
        ("kd_position", gains.kd_position),
        ("kp_tilt", gains.kp_tilt),
        ("ki_tilt", gains.ki_tilt),
        ("kd_tilt", gains.kd_tilt),
    ]
}

/// The source of `controller/src/mode_defaults.rs`.
pub fn defaults_source(modes: &ModeGains) -> String {
    let fields = |pairs: &[(&str, f64)]| -> String {
        pairs
            .iter()
            .map(|(name, v)| format!("    {name}: {},\n", rounded(*v)))
            .collect()
    };
    format!(
        "//! The default gains of the `lqr` and `pid` modes, written by `cargo robot design --defaults`\n\
         //! for the default robot and sample period (do not edit by hand: run it again after a\n\
         //! change of the plant's defaults; `robot-tool`'s tests fail while this file is stale).\n\
         \n\
         use crate::modes::{{PidGains, StateGains}};\n\
         \n\
         pub const DEFAULT_LQR_GAINS: StateGains = StateGains {{\n{}}};\n\
         \n\
         pub const DEFAULT_PID_GAINS: PidGains = PidGains {{\n{}}};\n",
        fields(&lqr_pairs(&modes.lqr)),
        fields(&pid_pairs(&modes.pid))
    )
}
