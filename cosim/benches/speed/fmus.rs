//! The FMUs' own cost against a hand count of their floating-point work.
//!
//! The limit is what the counted operations cost at this machine's throughput, measured
//! in the same run: no memory traffic, no branches, no FMI layer, every operation
//! independent of the others. It is a floor, not a target any real code reaches exactly.

use crate::raw::{Raw, vr};
use crate::{STEP, Settings, Table, per, seconds, times};
use cosim::fmu::Fmu;
use std::hint::black_box;
use std::path::Path;

/// Operations of one classical RK4 step of the plant (fmu/src/model.rs `integrate`), by
/// hand from the code: per derivative (physics `Robot::derivative` with the gears in
/// contact) 1 sin_cos, 5 divisions (p_dot/r, k/R, force/r, the two /det), 37 additions
/// and multiplications; four derivatives, then the stages (3 × 9), the weighted sum
/// (4 × 10), the drive's voltage and contact (3 divisions, 3) and the backlash gap (1
/// division, 9).
const RK4: Work = Work {
    sin_cos: 4.0,
    divisions: 24.0,
    arithmetic: 227.0,
    ..Work::NONE
};

/// Per fmi2DoStep of 1 ms besides its one RK4 step, with every effect on (recounted for
/// issue 23):
/// - the encoder count: 2 divisions, 6;
/// - the gyro and accelerometer reading (every 1 ms): four Gaussian samples, i.e. two
///   Box–Muller pairs, each 1 ln, 1 sqrt, 1 sin_cos and 34 operations (two xoshiro256++
///   draws of 11 integer operations and their conversion, 8 floating-point); the bias
///   walk and the rate (8), the specific force (11: its sin_cos and the accelerations
///   are the RK4 step's first derivative, shared), the two axes' noise and clamp (8),
///   the three ADC conversions (3 divisions, 15): 2 ln, 2 sqrt, 2 sin_cos, 3 divisions,
///   110 operations;
/// - the events: the step's tolerance, the two snapped ends and the next solver point
///   (3 divisions, 22); the IR reading every 38 ms and the refresh every 20 ms are left out.
const DO_STEP_EXTRA: Work = Work {
    sin_cos: 2.0,
    ln: 2.0,
    sqrt: 2.0,
    divisions: 2.0 + 3.0 + 3.0,
    arithmetic: 6.0 + 110.0 + 22.0,
    ..Work::NONE
};

/// One sample of the controller (controller/src/algorithm.rs `sample`) with the default
/// estimator (`ir`, which takes the IR angle as it is): four IR distances (3 divisions and
/// 3 each), the tilt (5), the position (1 division, 4), two differentiators (1 division and
/// 5 each), the control law (9), the tilt angle (1 division, 1 and an atan); and the
/// sample count of its fmi2DoStep (the tolerance and the index reached: 1 division, 9).
const SAMPLE: Work = Work {
    atan: 1.0,
    divisions: 17.0,
    arithmetic: 50.0,
    ..Work::NONE
};

struct Work {
    sin_cos: f64,
    atan: f64,
    ln: f64,
    sqrt: f64,
    divisions: f64,
    arithmetic: f64,
}

impl Work {
    const NONE: Work = Work {
        sin_cos: 0.0,
        atan: 0.0,
        ln: 0.0,
        sqrt: 0.0,
        divisions: 0.0,
        arithmetic: 0.0,
    };
}

/// Seconds per operation at this machine's throughput.
struct Rates {
    sin_cos: f64,
    atan: f64,
    ln: f64,
    sqrt: f64,
    division: f64,
    arithmetic: f64,
}

const REPS: usize = 400_000;
const LANES: usize = 4;

/// Seconds per operation of `kernel`, which does `operations` of them on an input that
/// depends on nothing before (the inputs go through `black_box`, so the loop is not
/// vectorized, as the FMUs' scalar code is not): the throughput of independent work.
fn throughput(operations: f64, kernel: impl Fn(f64) -> f64) -> f64 {
    let mut sums = [0.0; LANES];
    let elapsed = seconds(|| {
        for i in (0..REPS).step_by(LANES) {
            for (lane, sum) in sums.iter_mut().enumerate() {
                *sum += kernel(black_box(0.1 + (i + lane) as f64 * 1e-7));
            }
        }
    });
    black_box(sums);
    elapsed / (REPS as f64 * operations)
}

impl Rates {
    fn measure(settings: &Settings) -> Rates {
        // Every kernel's result is added to a sum: one addition more, counted in the
        // arithmetic kernel (11 of its own, in two independent halves) and negligible
        // beside a call or a division.
        let (c1, c2, c3, c4) = (1.000_001, 0.5, 0.999_999, 0.25);
        Rates {
            sin_cos: settings.best(|| {
                throughput(1.0, |x| {
                    let (sin, cos) = x.sin_cos();
                    sin + cos
                })
            }),
            atan: settings.best(|| throughput(1.0, f64::atan)),
            ln: settings.best(|| throughput(1.0, f64::ln)),
            sqrt: settings.best(|| throughput(1.0, f64::sqrt)),
            division: settings.best(|| throughput(1.0, |x| 1.5 / x)),
            arithmetic: settings.best(|| {
                throughput(12.0, |x| {
                    ((x * c1 + c2) * (x * c3 + c4)) + ((x * c3 + c2) * (x * c1 + c4))
                })
            }),
        }
    }

    fn limit(&self, work: &Work) -> f64 {
        work.sin_cos * self.sin_cos
            + work.atan * self.atan
            + work.ln * self.ln
            + work.sqrt * self.sqrt
            + work.divisions * self.division
            + work.arithmetic * self.arithmetic
    }
}

/// Seconds per fmi2DoStep of 1 ms of a raw instance, from t = 0.
fn do_step_cost(instance: &Raw, steps: u64) -> f64 {
    seconds(|| {
        for tick in 0..steps {
            instance.step(tick as f64 * STEP, STEP);
        }
    }) / steps as f64
}

/// The plant swinging freely (it never falls: tip_over_angle above π), 20 counts on
/// the motors, with `solver_step`: seconds per fmi2DoStep of 1 ms.
fn plant_cost(settings: &Settings, fmu: &Fmu, solver_step: f64) -> f64 {
    let parameters = [
        (vr(fmu, "theta0"), 0.1),
        (vr(fmu, "tip_over_angle"), 4.0),
        (vr(fmu, "solver_step"), solver_step),
    ];
    settings.best(|| {
        let plant = Raw::new(fmu, "plant", &parameters);
        plant.set(vr(fmu, "motor_command"), 20.0);
        do_step_cost(&plant, settings.steps)
    })
}

fn open(path: &str) -> Fmu {
    Fmu::open(Path::new(path)).unwrap_or_else(|e| panic!("{e}"))
}

/// The plant per fmi2DoStep and per RK4 step (from 1 and 10 RK4 steps per fmi2DoStep),
/// the controller per sample, each with its limit.
pub fn costs(settings: &Settings, table: &mut Table) {
    let rates = Rates::measure(settings);
    let plant = open("target/fmu/BalancingRobot.fmu");
    let one = plant_cost(settings, &plant, STEP);
    let ten = plant_cost(settings, &plant, STEP / 10.0);
    let rk4 = (ten - one) / 9.0;
    let rk4_limit = rates.limit(&RK4);
    let step_limit = rk4_limit + rates.limit(&DO_STEP_EXTRA);
    table.add(
        "plant",
        "fmi2DoStep of 1 ms (1 RK4 step)",
        per(one, "step"),
        format!(
            "{} the limit {} (target ≤ 1.5×)",
            times(one, step_limit),
            per(step_limit, "step")
        ),
    );
    table.add(
        "plant",
        "one RK4 step (10 per fmi2DoStep)",
        per(rk4, "RK4 step"),
        format!("{} the limit {}", times(rk4, rk4_limit), per(rk4_limit, "RK4 step")),
    );
    let controller = open("target/fmu/PDController.fmu");
    let sample = settings.best(|| do_step_cost(&Raw::new(&controller, "controller", &[]), settings.steps));
    let sample_limit = rates.limit(&SAMPLE);
    table.add(
        "controller",
        "one sample (fmi2DoStep of 1 ms)",
        per(sample, "sample"),
        format!(
            "{} the limit {} (target ≤ 2×)",
            times(sample, sample_limit),
            per(sample_limit, "sample")
        ),
    );
    table.add(
        "machine",
        "throughput",
        format!(
            "sin_cos {:.1} ns, atan {:.1} ns, ln {:.1} ns",
            rates.sin_cos * 1e9,
            rates.atan * 1e9,
            rates.ln * 1e9
        ),
        format!(
            "sqrt {:.2} ns, division {:.2} ns, add or mul {:.2} ns",
            rates.sqrt * 1e9,
            rates.division * 1e9,
            rates.arithmetic * 1e9
        ),
    );
}
