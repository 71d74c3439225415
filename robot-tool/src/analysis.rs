//! What `robot analyze` reports for a setup: the closed loop's poles and stability, the
//! margins, the warnings, as text, as JSON, and as Bode and Nyquist plots (docs/analyze.md).

use crate::analyze::{
    Crossing, Margins, OpenLoop, Time, continuous_closed_loop, filter_time_constant, latency_margin, log_frequencies,
    margins, sampled_gain_margins,
};
use crate::setup::Setup;
use nalgebra::Complex;
use pd_controller::design::{ClosedLoop, Law};
use serde_json::{Value as Json, json};

type C64 = Complex<f64>;

/// Below these a margin is reported as thin: a gain margin of 2 (6 dB) up or 0.5 down, a
/// phase margin of 30°, the lower ends of the usual guidance (Åström and Murray, *Feedback
/// Systems*, 2nd ed., §10.3: gain margins of 2 to 5, phase margins of 30° to 60°).
pub const GAIN_MARGIN_GOAL: f64 = 2.0;
pub const PHASE_MARGIN_GOAL: f64 = 30.0;

/// The most extra IR latency searched for the latency margin, samples.
const LATENCY_SEARCH: usize = 400;

/// The analysis of one loop.
pub struct Analysis {
    pub open_loop: OpenLoop,
    /// Sampled: the multipliers of one common period of IR and motor; continuous: the
    /// closed-loop eigenvalues, 1/s.
    pub poles: Vec<C64>,
    pub stable: bool,
    /// The exact plant-input gain factors of the periodic loop (sampled only): below 1, above 1.
    pub exact_gain: (Option<f64>, Option<f64>),
    /// Extra IR latency the periodic loop tolerates, samples (sampled only).
    pub latency_margin: Option<usize>,
    pub margins: Margins,
    /// The frequency response on its grid, Hz.
    pub frequencies: Vec<f64>,
    pub response: Vec<C64>,
}

impl Analysis {
    pub fn of(setup: &Setup, time: Time) -> Result<Analysis, String> {
        let closed_loop = setup.closed_loop(setup.law);
        if time == Time::Continuous && !(closed_loop.alpha > 0.0 && closed_loop.alpha < 1.0) {
            return Err(format!(
                "--continuous: the filtered differentiator needs 0 < alpha < 1 (alpha = {})",
                closed_loop.alpha
            ));
        }
        let open_loop = OpenLoop { closed_loop, time };
        let (poles, stable) = poles(&closed_loop, time);
        let top = match time {
            Time::Sampled => 0.499 / closed_loop.period,
            Time::Continuous => 1000.0,
        };
        let frequencies = log_frequencies(0.01, top, 2000);
        let response: Vec<C64> = frequencies.iter().map(|&f| open_loop.at(f)).collect();
        let sampled = time == Time::Sampled && stable;
        Ok(Analysis {
            open_loop,
            poles,
            stable,
            exact_gain: if sampled {
                sampled_gain_margins(&closed_loop)
            } else {
                (None, None)
            },
            latency_margin: if sampled {
                latency_margin(&closed_loop, LATENCY_SEARCH)
            } else {
                None
            },
            margins: if stable {
                margins(|f| open_loop.at(f), &frequencies, &response)
            } else {
                Margins::default()
            },
            frequencies,
            response,
        })
    }

    /// The gain margins the report leads with: the exact ones of the periodic loop when
    /// sampled, the response's when continuous.
    pub fn gain_margins(&self) -> (Option<f64>, Option<f64>) {
        match self.open_loop.time {
            Time::Sampled => self.exact_gain,
            Time::Continuous => (
                self.margins.gain_lower().map(|c| c.value),
                self.margins.gain_upper().map(|c| c.value),
            ),
        }
    }

    /// Thin margins, each a sentence.
    pub fn warnings(&self) -> Vec<String> {
        if !self.stable {
            return vec!["the closed loop is unstable: no margins".into()];
        }
        let mut warnings = Vec::new();
        let (lower, upper) = self.gain_margins();
        if let Some(upper) = upper.filter(|g| *g < GAIN_MARGIN_GOAL) {
            warnings.push(format!(
                "gain margin ×{upper:.3} up is below ×{GAIN_MARGIN_GOAL} (a {:.0} % stronger drive destabilises the loop)",
                (upper - 1.0) * 100.0
            ));
        }
        if let Some(lower) = lower.filter(|g| *g > 1.0 / GAIN_MARGIN_GOAL) {
            warnings.push(format!(
                "gain margin ×{lower:.3} down is above ×{} (a {:.0} % weaker drive destabilises the loop)",
                1.0 / GAIN_MARGIN_GOAL,
                (1.0 - lower) * 100.0
            ));
        }
        if let Some(phase) = self.margins.phase().filter(|p| p.value.abs() < PHASE_MARGIN_GOAL) {
            warnings.push(format!(
                "phase margin {:.1}° at {:.3} Hz is below {PHASE_MARGIN_GOAL}°",
                phase.value, phase.frequency
            ));
        }
        warnings
    }
}

/// The closed loop's poles and whether they are all stable.
fn poles(closed_loop: &ClosedLoop, time: Time) -> (Vec<C64>, bool) {
    let mut poles: Vec<C64> = match time {
        Time::Sampled => closed_loop.monodromy().complex_eigenvalues().iter().copied().collect(),
        Time::Continuous => continuous_closed_loop(closed_loop)
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect(),
    };
    poles.sort_by(|a, b| instability(b, time).total_cmp(&instability(a, time)));
    let stable = poles.iter().all(|z| is_stable(z, time));
    (poles, stable)
}

/// How far a pole lies outside the stable region: |z| − 1 (sampled) or Re s (continuous).
fn instability(pole: &C64, time: Time) -> f64 {
    match time {
        Time::Sampled => pole.norm() - 1.0,
        Time::Continuous => pole.re,
    }
}

/// Inside the unit circle (sampled) or in the left half-plane (continuous).
fn is_stable(pole: &C64, time: Time) -> bool {
    instability(pole, time) < 0.0
}

fn complex_text(z: &C64) -> String {
    if z.im.abs() < 1e-12 {
        format!("{:.6}", z.re)
    } else {
        format!("{:.6} {} {:.6}i", z.re, if z.im < 0.0 { '-' } else { '+' }, z.im.abs())
    }
}

fn factor_text(factor: Option<f64>) -> String {
    factor.map_or("none".into(), |g| format!("×{g:.4} ({:+.2} dB)", 20.0 * g.log10()))
}

/// The report as text.
pub fn report(analysis: &Analysis, setup: &Setup) -> String {
    let cl = &analysis.open_loop.closed_loop;
    let law_name = setup.mode;
    let mut text = match analysis.open_loop.time {
        Time::Sampled => format!(
            "{law_name} loop sampled at T = {} s: IR held {} samples and {} samples late, motor refreshed every {}, one-step delay\n",
            cl.period, cl.ir_hold, cl.ir_latency, cl.motor_refresh
        ),
        Time::Continuous => format!(
            "{law_name} loop, continuous textbook model: ideal sensors, no delay, differentiators s/(τs + 1) with τ = {:.6} s\n",
            filter_time_constant(cl)
        ),
    };
    text += &poles_text(analysis);
    if !analysis.stable {
        let unstable: Vec<String> = analysis
            .poles
            .iter()
            .filter(|z| !is_stable(z, analysis.open_loop.time))
            .map(complex_text)
            .collect();
        text += &format!(
            "unstable poles: {}\nmargins: none (the closed loop is unstable)\n",
            unstable.join(", ")
        );
        return text;
    }
    let (lower, upper) = analysis.gain_margins();
    let battery = setup.robot.motor.battery_voltage;
    let volts = |g: Option<f64>| g.map_or(String::new(), |g| format!(", battery {:.3} V", battery * g));
    let exact = if analysis.open_loop.time == Time::Sampled {
        " (exact, periodic loop)"
    } else {
        ""
    };
    text += &format!("gain margin up{exact}: {}{}\n", factor_text(upper), volts(upper));
    text += &format!("gain margin down{exact}: {}{}\n", factor_text(lower), volts(lower));
    if let Some(extra) = analysis.latency_margin {
        let more = if extra >= LATENCY_SEARCH { " or more" } else { "" };
        text += &format!(
            "latency margin (exact): {:.1} ms more IR latency{more}\n",
            extra as f64 * cl.period * 1e3
        );
    }
    let m = &analysis.margins;
    if analysis.open_loop.time == Time::Sampled {
        text += "from the loop broken at the plant input, each hold as its fundamental harmonic:\n";
        for (name, crossing) in [("up", m.gain_upper()), ("down", m.gain_lower())] {
            if let Some(c) = crossing {
                text += &format!(
                    "  gain margin {name}: {} at {:.3} Hz\n",
                    factor_text(Some(c.value)),
                    c.frequency
                );
            }
        }
    }
    text += &match m.phase() {
        Some(p) => format!(
            "phase margin: {:.2}° at {:.3} Hz{}\n",
            p.value,
            p.frequency,
            other_crossovers(m, p)
        ),
        None => "phase margin: none (|L| never crosses 1)\n".into(),
    };
    if let Some(delay) = m.delay() {
        text += &format!("delay margin: {:.2} ms\n", delay * 1e3);
    }
    text
}

/// The crossovers other than `shown`, in brackets, or nothing.
fn other_crossovers(margins: &Margins, shown: Crossing) -> String {
    let others: Vec<String> = margins
        .phase_crossings
        .iter()
        .filter(|c| **c != shown)
        .map(|c| format!("{:.2}° at {:.3} Hz", c.value, c.frequency))
        .collect();
    match others.is_empty() {
        true => String::new(),
        false => format!(" (other crossovers: {})", others.join(", ")),
    }
}

fn poles_text(analysis: &Analysis) -> String {
    let cl = &analysis.open_loop.closed_loop;
    let shown: Vec<String> = analysis.poles.iter().take(8).map(complex_text).collect();
    let more = analysis.poles.len().saturating_sub(8);
    let more = if more > 0 {
        format!(" (and {more} more)")
    } else {
        String::new()
    };
    match analysis.open_loop.time {
        Time::Sampled => {
            let period = cl.samples_per_period() as f64 * cl.period;
            let radius = analysis.poles.first().map_or(0.0, |z| z.norm());
            format!(
                "closed loop: {} (spectral radius {radius:.6} per {:.0} ms period, slowest decay {:+.3} 1/s)\npoles (multipliers per period, largest first): {}{more}\n",
                if analysis.stable { "stable" } else { "UNSTABLE" },
                period * 1e3,
                radius.ln() / period,
                shown.join(", ")
            )
        }
        Time::Continuous => format!(
            "closed loop: {}\npoles (1/s, least stable first): {}{more}\n",
            if analysis.stable { "stable" } else { "UNSTABLE" },
            shown.join(", ")
        ),
    }
}

/// The analysis as JSON; with the continuous loop's model too, for an outside check.
pub fn json(analysis: &Analysis) -> Json {
    let cl = &analysis.open_loop.closed_loop;
    let crossings = |list: &[Crossing]| -> Vec<Json> {
        list.iter()
            .map(|c| json!({"value": c.value, "frequency": c.frequency}))
            .collect()
    };
    let (lower, upper) = analysis.gain_margins();
    let (a, b) = cl.plant.continuous();
    let law = match cl.law {
        Law::Fig5(g) => json!({"kind": "fig5", "k_position": g.k_position, "k_tilt": g.k_tilt,
            "k_tilt_rate": g.k_tilt_rate, "k_speed": g.k_speed}),
        Law::State(s) => json!({"kind": "state", "k": s.k, "ki_position": s.ki_position, "ki_tilt": s.ki_tilt}),
    };
    json!({
        "time": if analysis.open_loop.time == Time::Sampled { "sampled" } else { "continuous" },
        "stable": analysis.stable,
        "poles": analysis.poles.iter().map(|z| [z.re, z.im]).collect::<Vec<_>>(),
        "gain_margin_lower": lower,
        "gain_margin_upper": upper,
        "latency_margin_samples": analysis.latency_margin,
        "gain_crossings": crossings(&analysis.margins.gain_crossings),
        "phase_crossings": crossings(&analysis.margins.phase_crossings),
        "delay_margin": analysis.margins.delay(),
        "model": {
            "A": (0..4).map(|i| (0..4).map(|j| a[(i, j)]).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "B": (0..4).map(|i| b[i]).collect::<Vec<_>>(),
            "ir_sensor_distance": cl.plant.ir_sensor_distance,
            "wheel_radius": cl.plant.wheel_radius(),
            "filter_time_constant": filter_time_constant(cl),
            "law": law,
        },
    })
}
