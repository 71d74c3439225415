//! Exact values, step by step, for Jacobi and Gauss-Seidel on the test FMUs.
// Step-indexed loops read like the tables they check.
#![allow(clippy::needless_range_loop)]

use packed_fmu_tests::master::*;

/// u(t) = 1 + t drives g1 (k = 2), g1.y drives g2 (k = 3); h = 0.1, 8 steps.
fn chain(algorithm: &str, extra: &str) -> String {
    format!(
        r#"{{
        "fmus": [
            {{ "path": "{{gain}}", "name": "g1", "parameters": {{ "k": 2.0 }} }},
            {{ "path": "{{gain}}", "name": "g2", "parameters": {{ "k": 3.0 }} {extra} }}
        ],
        "connections": ["g1.y -> g2.u"],
        "signals": [{{ "to": "g1.u", "kind": "ramp", "slope": 1.0, "offset": 1.0 }}],
        "record": ["g1.y", "g2.y"],
        "stop_time": 0.8, "step_size": 0.1, "algorithm": "{algorithm}"
    }}"#
    )
}

fn time_at(step: usize) -> f64 {
    0.0 + step as f64 * 0.1
}

/// The ramp exactly as the master computes it.
fn ramp_at(step: usize) -> f64 {
    1.0 + 1.0 * (time_at(step) - 0.0)
}

#[test]
fn gauss_seidel_chain_sees_new_outputs_in_the_same_step() {
    let (_, memory) = run(&chain("gauss-seidel", ""));
    let (g1, g2) = (memory.series("g1.y").unwrap(), memory.series("g2.y").unwrap());
    assert_eq!(memory.time.len(), 9);
    for step in 0..9 {
        assert_eq!(memory.time[step], time_at(step));
        let held = if step == 0 { ramp_at(0) } else { ramp_at(step - 1) };
        assert_eq!(g1[step], 2.0 * held, "g1.y at step {step}");
        assert_eq!(g2[step], 3.0 * (2.0 * held), "g2.y at step {step}");
    }
}

#[test]
fn jacobi_chain_delays_one_step_per_instance() {
    let (_, memory) = run(&chain("jacobi", ""));
    let (g1, g2) = (memory.series("g1.y").unwrap(), memory.series("g2.y").unwrap());
    for step in 0..9 {
        let held = if step == 0 { ramp_at(0) } else { ramp_at(step - 1) };
        assert_eq!(g1[step], 2.0 * held, "g1.y at step {step}");
        let expected = if step == 0 {
            3.0 * (2.0 * ramp_at(0))
        } else {
            3.0 * g1[step - 1]
        };
        assert_eq!(g2[step], expected, "g2.y at step {step}");
    }
    // The change of g1.y at t1 reaches g2.y one macro step later than under Gauss-Seidel.
    let (_, gs) = run(&chain("gauss-seidel", ""));
    assert_eq!(gs.series("g2.y").unwrap()[2], 3.0 * g1[2]);
    assert_eq!(g2[2], 3.0 * g1[1]);
}

#[test]
fn declared_gauss_seidel_order_against_the_flow_acts_like_jacobi_on_that_link() {
    let json = chain("gauss-seidel", "").replace(r#""algorithm""#, r#""order": ["g2", "g1"], "algorithm""#);
    let (_, memory) = run(&json);
    let (_, jacobi) = run(&chain("jacobi", ""));
    // Initialization follows the data flow, whatever the declared order (issue 27): g2
    // starts from g1's initial output, as under Jacobi.
    assert_eq!(memory.series("g2.y").unwrap()[0], 3.0 * (2.0 * ramp_at(0)));
    assert_eq!(memory.series("g2.y").unwrap(), jacobi.series("g2.y").unwrap());
}

#[test]
fn integer_and_boolean_values_travel_through_connections() {
    let (_, memory) = run(r#"{
        "fmus": [
            { "path": "{gain}", "name": "a", "start": { "ni": 7, "bi": true } },
            { "path": "{gain}", "name": "b" }
        ],
        "connections": ["a.no -> b.ni", { "from": "a.bo", "to": "b.bi" }],
        "record": ["a.no", "a.bo", "b.no", "b.bo"],
        "stop_time": 0.3, "step_size": 0.1
    }"#);
    assert_eq!(memory.series("a.no").unwrap(), vec![7.0; 4]);
    assert_eq!(memory.series("b.no").unwrap(), vec![7.0; 4]);
    assert_eq!(memory.series("b.bo").unwrap(), vec![1.0; 4]);
}

#[test]
fn integrator_is_forward_euler_exactly() {
    let (system, memory) = run(r#"{
        "fmus": [{ "path": "{integrator}", "name": "i", "parameters": { "x0": 1.0 } }],
        "signals": [{ "to": "i.u", "kind": "step", "time": 0.35, "before": 0.5, "after": -2.0 }],
        "stop_time": 1.0, "step_size": 0.1
    }"#);
    let states = memory.series("i.x").unwrap();
    let mut expected = 1.0;
    for step in 0..=10 {
        assert_eq!(states[step], expected, "x at step {step}");
        let input = if time_at(step) >= 0.35 { -2.0 } else { 0.5 };
        expected += 0.1 * input;
    }
    assert_eq!(system.value("i.steps"), Some(10.0));
}

#[test]
fn multi_rate_gauss_seidel_steps_the_slow_instance_every_second_step() {
    let (_, memory) = run(&chain("gauss-seidel", r#", "step_multiple": 2"#));
    let (g1, g2) = (memory.series("g1.y").unwrap(), memory.series("g2.y").unwrap());
    for step in 0..9 {
        // g2 steps at even ticks 2j with g1.y(t_{2j+1}) = 2*u(t_2j), published at once.
        let expected = if step == 0 {
            3.0 * (2.0 * ramp_at(0))
        } else {
            3.0 * (2.0 * ramp_at(2 * ((step - 1) / 2)))
        };
        assert_eq!(g2[step], expected, "g2.y at step {step}");
    }
    assert_eq!(g1[3], 2.0 * ramp_at(2));
}

/// g2 steps every `multiple` ticks, from ticks m(j − 1) on g1.y there, and publishes at
/// mj (12 steps: a whole number of slow steps for both multiples).
#[test]
fn multi_rate_jacobi_publishes_outputs_when_the_slow_step_ends() {
    for multiple in [2, 3] {
        let json = chain("jacobi", &format!(r#", "step_multiple": {multiple}"#)).replace("0.8", "1.2");
        let (_, memory) = run(&json);
        let (g1, g2) = (memory.series("g1.y").unwrap(), memory.series("g2.y").unwrap());
        assert_eq!(memory.time.len(), 13);
        for step in 0..13 {
            let expected = if step < multiple {
                3.0 * (2.0 * ramp_at(0))
            } else {
                3.0 * g1[multiple * (step / multiple - 1)]
            };
            assert_eq!(g2[step], expected, "multiple {multiple}: g2.y at step {step}");
        }
    }
}

#[test]
fn slow_integrator_gets_the_long_step() {
    let (system, memory) = run(r#"{
        "fmus": [{ "path": "{integrator}", "name": "i", "step_multiple": 4 }],
        "signals": [{ "to": "i.u", "kind": "constant", "value": 1.0 }],
        "stop_time": 1.6, "step_size": 0.1
    }"#);
    assert_eq!(system.value("i.steps"), Some(4.0));
    let states = memory.series("i.x").unwrap();
    assert_eq!(states[16], 0.0 + 4.0 * 0.1 * 1.0 + 4.0 * 0.1 + 4.0 * 0.1 + 4.0 * 0.1);
    assert_eq!(
        states[3], 0.4,
        "published when the first long step was taken (Gauss-Seidel)"
    );
}

#[test]
fn output_interval_decimates_rows() {
    let (_, memory) = run(r#"{
        "fmus": [{ "path": "{integrator}", "name": "i" }],
        "stop_time": 1.0, "step_size": 0.01, "output_interval": 0.25
    }"#);
    assert_eq!(
        memory.time,
        vec![
            0.0,
            0.0 + 25.0 * 0.01,
            0.0 + 50.0 * 0.01,
            0.0 + 75.0 * 0.01,
            0.0 + 100.0 * 0.01
        ]
    );
}

#[test]
fn time_does_not_drift_over_a_million_steps() {
    let steps: u64 = 1_000_000;
    let (system, memory) = run(r#"{
        "fmus": [{ "path": "{integrator}", "name": "i" }],
        "signals": [{ "to": "i.u", "kind": "constant", "value": 1.0 }],
        "start_time": 0.3, "stop_time": 1000.3, "step_size": 0.001, "output_interval": 1.0
    }"#);
    assert_eq!(system.tick(), steps);
    assert_eq!(system.time(), 0.3 + steps as f64 * 0.001);
    assert_eq!(*memory.time.last().unwrap(), 0.3 + steps as f64 * 0.001);
    for (j, time) in memory.time.iter().enumerate() {
        assert_eq!(*time, 0.3 + (j as u64 * 1000) as f64 * 0.001);
    }
    assert_eq!(system.value("i.steps"), Some(steps as f64));
}

#[test]
fn derived_gauss_seidel_order_follows_the_data_flow() {
    // g2 is declared first, but it is fed by g1: the derived order steps g1 first.
    let declared_backwards = r#"{
        "fmus": [
            { "path": "{gain}", "name": "g2", "parameters": { "k": 3.0 } },
            { "path": "{gain}", "name": "g1", "parameters": { "k": 2.0 } }
        ],
        "connections": ["g1.y -> g2.u"],
        "signals": [{ "to": "g1.u", "kind": "ramp", "slope": 1.0, "offset": 1.0 }],
        "record": ["g1.y", "g2.y"],
        "stop_time": 0.8, "step_size": 0.1
    }"#;
    let (system, memory) = run(declared_backwards);
    assert_eq!(system.stepping_order(), ["g1", "g2"]);
    let (_, reference) = run(&chain("gauss-seidel", ""));
    assert_eq!(memory.series("g2.y"), reference.series("g2.y"));
}

/// The chain with g2.u starting at 5 (not g1's initial 2), without the initial exchange.
fn chain_without_initial_exchange(algorithm: &str) -> String {
    chain(algorithm, r#", "start": { "u": 5.0 }"#)
        .replace(r#""algorithm""#, r#""initial_exchange": false, "algorithm""#)
}

#[test]
fn without_the_initial_exchange_jacobi_keeps_the_start_value_for_the_first_step() {
    let (_, memory) = run(&chain_without_initial_exchange("jacobi"));
    let (_, exchanged) = run(&chain("jacobi", r#", "start": { "u": 5.0 }"#));
    let (g1, g2) = (memory.series("g1.y").unwrap(), memory.series("g2.y").unwrap());
    assert_eq!(
        g1,
        exchanged.series("g1.y").unwrap(),
        "the signal into g1 is applied as before"
    );
    assert_eq!(
        exchanged.series("g2.y").unwrap()[..2],
        [6.0, 6.0],
        "exchanged: g2.u = g1.y = 2"
    );
    assert_eq!(
        g2[..2],
        [15.0, 15.0],
        "g2.u keeps its start value 5 through initialization and the first step"
    );
    for step in 2..9 {
        assert_eq!(g2[step], 3.0 * g1[step - 1], "g2.y at step {step}");
    }
}

#[test]
fn without_the_initial_exchange_gauss_seidel_differs_only_in_the_initialization_row() {
    let (_, memory) = run(&chain_without_initial_exchange("gauss-seidel"));
    let (_, exchanged) = run(&chain("gauss-seidel", r#", "start": { "u": 5.0 }"#));
    let (g2, exchanged) = (memory.series("g2.y").unwrap(), exchanged.series("g2.y").unwrap());
    assert_eq!((g2[0], exchanged[0]), (15.0, 6.0));
    // In the first step g1 steps first, so g2 already gets its new output.
    assert_eq!(g2[1..], exchanged[1..]);
}

#[test]
fn without_the_initial_exchange_an_input_waits_for_its_slow_source_to_step() {
    let json =
        chain_without_initial_exchange("jacobi").replace(r#""k": 2.0 } }"#, r#""k": 2.0 }, "step_multiple": 2 }"#);
    let (_, memory) = run(&json);
    let (g1, g2) = (memory.series("g1.y").unwrap(), memory.series("g2.y").unwrap());
    // g1's first step (0 -> 0.2) is read at tick 2: until then g2.u is 5, not g1's initial 2.
    assert_eq!(g2[..3], [15.0, 15.0, 15.0]);
    assert_eq!((g2[3], g1[2]), (3.0 * g1[2], 2.0 * ramp_at(0)));
}

/// A NaN output is reported at the time it was read, the end of the step that made it,
/// under either algorithm.
#[test]
fn a_non_finite_output_is_refused_at_the_end_of_its_step_under_both_algorithms() {
    for algorithm in ["jacobi", "gauss-seidel"] {
        let json = format!(
            r#"{{ "fmus": [{{ "path": "{}", "name": "m", "parameters": {{ "mode": 9, "at": 0.5 }} }}],
                 "stop_time": 1, "step_size": 0.1, "algorithm": "{algorithm}" }}"#,
            misbehaving()
        );
        let options = cosim::Options {
            non_finite: cosim::instance::NonFinite::Error,
            ..cosim::Options::default()
        };
        let mut system = cosim::build(&description(&json), options).unwrap();
        let error = system.run(&mut []).unwrap_err().to_string();
        assert_eq!(
            error, "instance 'm': fmi2GetReal returned NaN for 'y' at t = 0.6000000000000001 (--non-finite error)",
            "{algorithm}"
        );
    }
}

/// a and b in a loop at initialization (`y(t0) = k·u(t0)`), from the start values a.u = 8,
/// b.u = 3 (the outputs first read from them).
fn initial_loop(k_a: f64) -> String {
    format!(
        r#"{{
        "fmus": [
            {{ "path": "{{gain}}", "name": "a", "parameters": {{ "k": {k_a} }}, "start": {{ "u": 8.0 }} }},
            {{ "path": "{{gain}}", "name": "b", "parameters": {{ "k": 0.5 }}, "start": {{ "u": 3.0 }} }}
        ],
        "connections": ["a.y -> b.u", "b.y -> a.u"],
        "record": ["a.y", "b.y"],
        "stop_time": 0.2, "step_size": 0.1
    }}"#
    )
}

/// With a loop gain of 1 the first pass brings the outputs to a pair that holds (a.y =
/// 2·b.y), and the second pass finds them unchanged: two passes, each setting a's input
/// once, where a pass that stopped at the first change or never compared would take one
/// or a hundred.
#[test]
fn the_initial_exchange_passes_through_a_loop_until_its_outputs_settle() {
    let name = "the_initial_exchange_passes_through_a_loop_until_its_outputs_settle";
    let Some(trace) = stderr_of(name, || {
        let mut system = cosim::build(&description(&initial_loop(2.0)), tracing_calls()).unwrap();
        let mut memory = cosim::Recording::default();
        system.run(&mut [&mut memory]).unwrap();
        let (a, b) = (memory.series("a.y").unwrap()[0], memory.series("b.y").unwrap()[0]);
        assert_eq!(a, 2.0 * b, "a consistent pair at t0");
        assert!(a != 16.0, "the loop was passed through, not left at the start values");
    }) else {
        return;
    };
    let initialization: Vec<&str> = trace
        .lines()
        .skip_while(|line| !line.starts_with("[a] fmi2EnterInitializationMode"))
        .take_while(|line| !line.starts_with("[a] fmi2ExitInitializationMode"))
        .filter(|line| line.starts_with("[a] fmi2SetReal"))
        .collect();
    assert_eq!(initialization.len(), 2, "{trace}");
}

#[test]
fn an_initial_loop_that_does_not_settle_is_refused_by_name() {
    // A loop gain of −1: the outputs change sign with every pass.
    let error = error_of(&initial_loop(-2.0));
    assert_eq!(
        error,
        "initialization: the algebraic loop through 'a', 'b' does not settle in 100 passes (its connected outputs still change); break it with a delay, or set \"initial_exchange\": false"
    );
}
