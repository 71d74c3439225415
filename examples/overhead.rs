//! Per-step cost of the master on two trivial FMUs (Gain -> Integrator, 1 ms steps, no
//! recording), the number to compare with a raw dlopen loop:
//! `cargo xtask package && cargo run --release --example overhead [steps]`.

use cosim::description::{Base, SystemDescription};

fn main() {
    let steps: u64 = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(10_000);
    for algorithm in ["jacobi", "gauss-seidel"] {
        let json = format!(
            r#"{{ "fmus": [
                {{ "path": "target/fmu/test/Gain.fmu", "name": "gain" }},
                {{ "path": "target/fmu/test/Integrator.fmu", "name": "integrator" }} ],
              "connections": ["gain.y -> integrator.u"],
              "signals": [{{ "to": "gain.u", "kind": "constant", "value": 1.0 }}],
              "record": ["integrator.x"],
              "stop_time": {}, "step_size": 0.001, "algorithm": "{algorithm}" }}"#,
            steps as f64 * 0.001
        );
        let d = SystemDescription::from_json("overhead", &json, Base::CurrentDir).expect("valid JSON");
        let mut system = cosim::build(&d, cosim::Options::default()).unwrap_or_else(|e| panic!("{e}"));
        system.initialize().unwrap_or_else(|e| panic!("{e}"));
        let started = std::time::Instant::now();
        while system.tick < system.steps {
            system.step().unwrap_or_else(|e| panic!("{e}"));
        }
        let seconds = started.elapsed().as_secs_f64();
        assert_eq!(system.time(), 0.0 + steps as f64 * 0.001);
        println!(
            "{algorithm:>12}: {steps} steps in {:.4} s, {:.3} µs per step (2 instances, {} FMI calls per step)",
            seconds,
            seconds * 1e6 / steps as f64,
            calls_per_step(&system)
        );
    }
}

/// One get or set call per non-empty batch, one fmi2DoStep per instance.
fn calls_per_step(system: &cosim::System) -> usize {
    let count = |ranges: &[std::ops::Range<usize>]| ranges.iter().filter(|r| !r.is_empty()).count();
    system.instances.len()
        + count(&system.get_real.ranges)
        + count(&system.get_int.ranges)
        + count(&system.get_bool.ranges)
        + count(&system.set_real.ranges)
        + count(&system.set_int.ranges)
        + count(&system.set_bool.ranges)
}
