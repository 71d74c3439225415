//! The export layer on a minimal model: panics become fmi2Fatal, discards become
//! fmi2Discard, and the signatures are the standard's.

use fmi2_export::types::*;
use fmi2_testing::{Api, Slave};
use test_probe::{Probe, VARIABLES, Var};

fmi2_export::export_fmu!(Probe, "<p>probe</p>");

fn probe(fail_at: i32, failure: i32) -> Slave {
    let slave = Api::in_process::<Probe>().instantiate("probe");
    assert_eq!(slave.set_integer("fail_at", fail_at), FMI2_OK);
    assert_eq!(slave.set_integer("failure", failure), FMI2_OK);
    slave.initialize();
    slave
}

#[test]
fn a_panic_becomes_fatal_and_never_unwinds_into_c() {
    let slave = probe(2, 1);
    assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
    assert_eq!(slave.step(0.1, 0.1), FMI2_OK);
    assert_eq!(slave.step(0.2, 0.1), FMI2_FATAL);
    let log = slave.take_log();
    let last = log.last().unwrap();
    assert_eq!(last.status, FMI2_FATAL);
    assert!(
        last.message.contains("panic") && last.message.contains("100% certainty"),
        "{}",
        last.message
    );
    // Fatal is final: every later call answers fmi2Fatal, and freeing still works.
    assert_eq!(slave.step(0.3, 0.1), FMI2_FATAL);
    assert_eq!(slave.reset(), FMI2_FATAL);
}

fmi2_testing::caught_panic_tests!(probe(0, 1).step(0.0, 0.1) => FMI2_FATAL, "100% certainty");

#[test]
fn discard_and_error_move_the_state_machine() {
    let slave = probe(1, 2);
    assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
    assert_eq!(slave.step(0.1, 0.1), FMI2_DISCARD);
    assert!(slave.last_message().contains("probe discards"));
    assert_eq!(slave.step(0.1, 0.1), FMI2_ERROR, "no step after a discarded one");
    let mut last_time = 0.0;
    let status = unsafe { fmi2GetRealStatus(slave.component, FMI2_LAST_SUCCESSFUL_TIME, &mut last_time) };
    assert_eq!((status, last_time), (FMI2_OK, 0.1));
    assert_eq!(slave.terminated(), Some(FMI2_FALSE), "a discard is no request to stop");
    assert_eq!(slave.terminate(), FMI2_OK);

    let slave = probe(0, 3);
    assert_eq!(slave.step(0.0, 0.1), FMI2_ERROR);
    assert_eq!(slave.step(0.0, 0.1), FMI2_ERROR);
    assert!(slave.last_message().contains("illegal call sequence"));
    assert_eq!(slave.reset(), FMI2_OK, "reset leaves the Error state");
}

/// FMI 2.0 §4.2.3: a model that asks to stop completes its step, answers fmi2Discard, and
/// the master reads fmi2Terminated true and the step's end as the last successful time.
#[test]
fn a_request_to_stop_ends_the_step_at_its_end() {
    let slave = probe(2, 4);
    assert_eq!((slave.step(0.0, 0.25), slave.step(0.25, 0.25)), (FMI2_OK, FMI2_OK));
    assert_eq!(slave.step(0.5, 0.25), FMI2_DISCARD);
    assert_eq!(slave.last_message(), "fmi2DoStep: probe asks to stop");
    assert_eq!(slave.terminated(), Some(FMI2_TRUE));
    assert_eq!(slave.last_successful_time(), Some(0.75));
    assert_eq!(slave.integer("steps"), 3);
}

#[test]
fn tunable_parameters_change_between_steps_fixed_ones_do_not() {
    let slave = probe(5, 2);
    assert_eq!(slave.set_integer("failure", 3), FMI2_OK, "tunable while stepping");
    assert_eq!(
        slave.set_integer("fail_at", 1),
        FMI2_ERROR,
        "fixed after initialization"
    );
    assert!(slave.last_message().contains("fail_at"));
}

/// A master sends the same value references every step: the layer checks them once
/// (existence, type, whether settable in the phase) and each value every time. A repeated
/// set is refused exactly as a first one, and a refused call changes nothing.
#[test]
fn a_repeated_set_of_value_references_is_checked_as_the_first() {
    let slave = Api::in_process::<Probe>().instantiate("repeated");
    let (set_real, get_integer) = (slave.api.set_real, slave.api.get_integer);
    let [steps, fail_at, period] = ["steps", "fail_at", "period"].map(|name| slave.vr(name));
    // SAFETY (every call below): the component is live, the arrays hold the lengths passed.
    let set =
        |vrs: &[u32], values: &[f64]| unsafe { set_real(slave.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
    assert_eq!(set(&[period], &[2.0]), FMI2_OK, "before initialization");
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
    for _ in 0..3 {
        assert_eq!(set(&[period, period], &[2.0, 3.0]), FMI2_OK);
    }
    for _ in 0..2 {
        assert_eq!(set(&[period, period], &[4.0, 0.0]), FMI2_ERROR);
        assert_eq!(
            slave.last_message(),
            "fmi2SetReal: variable \"period\" cannot be set to 0.0: it must be greater than 0"
        );
        assert_eq!(set(&[period, period], &[f64::NAN, 1.0]), FMI2_ERROR);
        assert_eq!(
            slave.last_message(),
            "fmi2SetReal: variable \"period\" cannot be set to NaN: not a finite number"
        );
    }
    assert_eq!(slave.real("period"), 3.0, "a refused set changes nothing");
    // The same value references of another type, and one that does not exist.
    assert_eq!(set(&[period, fail_at], &[1.0, 1.0]), FMI2_ERROR);
    assert_eq!(
        slave.last_message(),
        "fmi2SetReal: value reference 1 is the Integer variable \"fail_at\", not a Real variable"
    );
    let mut values = [7; 2];
    for _ in 0..2 {
        let status = unsafe { get_integer(slave.component, [steps, 99].as_ptr(), 2, values.as_mut_ptr()) };
        assert_eq!(status, FMI2_ERROR);
        assert_eq!(
            slave.last_message(),
            "fmi2GetInteger: value reference 99 does not exist"
        );
        assert_eq!(values, [7, 7], "a refused get writes nothing");
    }
    // Checked in Initialization Mode, the same set is checked again after it.
    assert_eq!(set(&[period], &[2.0]), FMI2_OK);
    assert_eq!(slave.exit_init(), FMI2_OK);
    assert_eq!(set(&[period], &[2.0]), FMI2_ERROR);
    assert_eq!(
        slave.last_message(),
        "fmi2SetReal: variable \"period\" (Parameter, Fixed) cannot be set in state StepComplete"
    );
}

#[test]
fn row_rules_are_checked_at_set_time_and_when_a_state_is_restored() {
    let slave = Api::in_process::<Probe>().instantiate("rules");
    assert_eq!(slave.set_real("period", 0.0), FMI2_ERROR);
    assert_eq!(
        slave.last_message(),
        "fmi2SetReal: variable \"period\" cannot be set to 0.0: it must be greater than 0"
    );
    // A well-formed but tampered state was never checked value by value.
    let state = slave.get_state();
    let text = String::from_utf8(slave.serialize(&state)).unwrap();
    assert!(text.contains("\"period\":1.0"), "{text}");
    for (period, message) in [
        ("0.0", "parameter period must be greater than 0, got 0"),
        ("-2.0", "variable period = -2.0: allowed range is [0.0, -]"),
    ] {
        let tampered = text.replace("\"period\":1.0", &format!("\"period\":{period}"));
        assert_eq!(slave.deserialize(tampered.as_bytes()).err(), Some(FMI2_ERROR));
        assert_eq!(
            slave.last_message(),
            format!("fmi2DeSerializeFMUstate: the FMU state is refused: {message}")
        );
    }
    let copy = slave.deserialize(&slave.serialize(&state)).expect("an untouched state");
    assert_eq!(slave.set_state(&copy), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
    assert_eq!(slave.free_state(copy), FMI2_OK);
    assert_eq!(slave.free_state(state), FMI2_OK);
}

#[test]
fn a_state_saved_after_initialization_must_keep_the_rules_between_parameters() {
    let slave = Api::in_process::<Probe>().instantiate("between");
    slave.initialize();
    let refusals =
        slave.refusals_of_tampered_states(&[("\"steps\":0", "\"steps\":-5"), ("\"StepComplete\"", "\"Fatal\"")]);
    let prefix = "fmi2DeSerializeFMUstate: the FMU state is refused:";
    assert_eq!(
        refusals,
        [
            format!("{prefix} steps = -5 is negative"),
            format!("{prefix} it was saved in state Fatal")
        ]
    );
}

#[test]
fn model_description_is_well_formed_and_consistent() {
    let xml = fmi2_export::model_description::<Probe>();
    assert!(xml.contains(&format!("guid=\"{}\"", fmi2_export::guid::<Probe>())));
    assert!(
        xml.contains(r#"<Unknown index="1" dependencies=""/>"#),
        "the output, with no direct feedthrough"
    );
    assert!(xml.contains(r#"valueReference="1" causality="parameter" variability="fixed""#));
    assert!(xml.contains(r#"variability="tunable""#));
    assert!(
        !xml.contains("<Outputs/>") && !xml.contains("<InitialUnknowns/>"),
        "empty elements are invalid FMI 2.0"
    );
    assert_eq!(fmi2_export::table_problems(VARIABLES), Vec::<String>::new());
    let read = fmi2_model_description::ModelDescription::parse("Probe", &xml).unwrap();
    assert_eq!(
        read,
        fmi2_export::xml::description::<Probe>(),
        "the XML reads back as the value written"
    );
    assert_eq!(read.variables[2].variability, fmi2_export::Variability::Tunable);
    // What the layer offers, as the standard's capability flags: variable steps, FMU states
    // got, set and serialized, no memory callbacks; nothing else.
    let caps = read.co_simulation.as_ref().expect("a Co-Simulation FMU");
    let offered = fmi2_model_description::CoSimulationCaps {
        model_identifier: "Probe".into(),
        can_handle_variable_step: true,
        can_not_use_memory_management_functions: true,
        can_get_and_set_state: true,
        can_serialize_state: true,
        ..Default::default()
    };
    assert_eq!(caps, &offered);
    // The row of `period` as declared: description, start, unit, min (positive: 0).
    let period = &read.variables[3];
    assert_eq!(
        (
            period.description.as_deref(),
            period.start.as_deref(),
            period.unit.as_deref()
        ),
        (Some("A strictly positive parameter"), Some("1.0"), Some("s"))
    );
    assert_eq!((period.min.as_deref(), period.max.as_deref()), (Some("0.0"), None));
    // Parameters and inputs are `exact` and carry their start; outputs are `calculated`
    // and carry none (FMI 2.0 §2.2.7).
    let starts: Vec<(&str, Option<&str>)> = read
        .variables
        .iter()
        .map(|v| (v.name.as_str(), v.start.as_deref()))
        .collect();
    assert_eq!(
        starts,
        [
            ("steps", None),
            ("fail_at", Some("-1")),
            ("failure", Some("1")),
            ("period", Some("1.0")),
            ("mode", Some("1")),
            ("flag", Some("true")),
            ("u", Some("0.0")),
            ("y", None)
        ]
    );
}

#[test]
fn table_problems_reports_a_row_beyond_the_layer() {
    let mut calculated = Var::real_parameter("c", |_| unreachable!(), 0.0)
        .unit("1")
        .describe("c");
    calculated.causality = fmi2_export::Causality::CalculatedParameter;
    let mut constant = Var::integer_output("k", |_| unreachable!()).describe("k");
    constant.variability = fmi2_export::Variability::Constant;
    assert_eq!(
        fmi2_export::table_problems(&[calculated, constant]),
        [
            "variable c: calculatedParameter with fixed is beyond this layer (parameter, input, output, local; fixed, tunable, discrete, continuous)",
            "variable k: output with constant is beyond this layer (parameter, input, output, local; fixed, tunable, discrete, continuous)"
        ]
    );
}

#[test]
fn table_problems_names_the_rows_that_break_a_rule() {
    static BAD: &[Var] = &[
        Var::real_parameter("zero", |m| &mut m.period, 0.0)
            .unit("s")
            .positive()
            .describe("Starts at 0 but must be positive"),
        Var::real_parameter("zero", |m| &mut m.period, 1.0).describe("Twice, and no unit"),
    ];
    assert_eq!(
        fmi2_export::table_problems(BAD),
        [
            "start value of zero lies outside its range",
            "variable name zero appears twice",
            "Real variable zero has no unit",
        ]
    );
}

static EMPTY: fmi2_export::EnumerationType = fmi2_export::EnumerationType {
    name: "Empty",
    items: &[],
};

/// One row for each rule of the validator, each breaking it and no other, so that every
/// message appears once, in table order.
fn a_table_with_every_problem() -> Vec<Var> {
    let mut continuous_integer = Var::integer_input("count", |m| &mut m.steps, 0).describe("an Integer input");
    continuous_integer.variability = fmi2_export::Variability::Continuous;
    vec![
        Var::real_parameter("", |m| &mut m.period, 1.0)
            .unit("s")
            .describe("no name"),
        Var::real_parameter("undocumented", |m| &mut m.period, 1.0).unit("s"),
        Var::real_parameter("gain", |m| &mut m.period, 1.0).describe("no unit"),
        Var::integer_parameter("n", |m| &mut m.steps, 1)
            .unit("1")
            .describe("a unit on an Integer"),
        Var::integer_parameter("n", |m| &mut m.steps, 1).describe("the same name again"),
        Var::real_parameter("low", |m| &mut m.period, -1.0)
            .unit("s")
            .min(0.0)
            .describe("starts below its minimum"),
        Var::enumeration_parameter("mode", |m| &mut m.failure, &EMPTY, 0).describe("a type without items"),
        Var::real_parameter("rate", |m| &mut m.period, 1.0)
            .unit("1/s")
            .discrete()
            .describe("a discrete parameter"),
        continuous_integer,
        Var::integer_output("silent", |m| &mut m.steps).describe("declares no initial dependencies"),
        Var::real_input("u", |m| &mut m.period, 0.0)
            .unit("1")
            .describe("an input with dependencies")
            .initial_dependencies(&["gain"]),
        Var::integer_output("y", |m| &mut m.steps)
            .describe("bad dependencies")
            .initial_dependencies(&["u", "missing", "silent", "u"]),
    ]
}

#[test]
fn table_problems_names_every_kind_of_problem() {
    assert_eq!(
        fmi2_export::table_problems(&a_table_with_every_problem()),
        [
            "variable 0 () needs a name and a description",
            "variable 1 (undocumented) needs a name and a description",
            "Real variable gain has no unit",
            "variable n: only Real variables carry a unit in FMI 2.0",
            "variable name n appears twice",
            "start value of low lies outside its range",
            "variable mode: its Enumeration type has no items",
            "start value of mode lies outside its range",
            "variable rate: Parameter with Discrete is not allowed",
            "variable count: Input with Continuous is not allowed",
            "output silent declares no initial dependencies (.initial_dependencies(&[]) if it depends on none)",
            "variable u: only outputs declare initial dependencies",
            "output y depends on missing, which is not in the table",
            "output y depends on silent, which is neither an input nor a parameter",
            "output y names u twice among its initial dependencies",
        ]
    );
}

/// Every refusal of `fmi2DoStep` by the layer, word for word: each answers fmi2Error,
/// leaves the instance as it was (no step taken) and a correct step still works after it.
#[test]
fn every_do_step_refusal_names_its_reason() {
    let slave = Api::in_process::<Probe>().instantiate("refusals");
    let illegal_in = |state: &str| format!("fmi2DoStep: illegal call sequence: not allowed in state {state}");
    assert_eq!(slave.setup(0.0, Some(0.75)), FMI2_OK);
    assert_eq!(slave.refused_step(0.0, 0.25), illegal_in("Instantiated"));
    assert_eq!(slave.enter_init(), FMI2_OK);
    assert_eq!(slave.refused_step(0.0, 0.25), illegal_in("InitializationMode"));
    assert_eq!(slave.exit_init(), FMI2_OK);
    fmi2_testing::assert_step_refusals(&slave, "fmi2", "fmi2SetupExperiment");
    assert_eq!(
        slave.refused_step(0.0, 0.25),
        "fmi2DoStep: currentCommunicationPoint 0.0 does not match the FMU's time 0.25"
    );
    assert_eq!(slave.integer("steps"), 1, "a refused step takes no step");
    assert_eq!((slave.step(0.25, 0.25), slave.step(0.5, 0.25)), (FMI2_OK, FMI2_OK));
    assert_eq!(
        slave.refused_step(0.75, 0.25),
        "fmi2DoStep: a step to 1.0 goes past the stopTime 0.75 given to fmi2SetupExperiment"
    );
    assert_eq!(slave.terminate(), FMI2_OK);
    assert_eq!(slave.refused_step(0.75, 0.25), illegal_in("Terminated"));
}

/// Masters add step sizes in floating point: 0.1 + 0.1 + 0.1 is 0.30000000000000004, a
/// step within rounding of the FMU's time is taken, and a step that ends within rounding
/// of stopTime does not go past it. A difference of one in a million is no rounding.
#[test]
fn communication_points_match_within_rounding() {
    let slave = Api::in_process::<Probe>().instantiate("rounding");
    assert_eq!(slave.setup(0.0, Some(0.3)), FMI2_OK);
    assert_eq!((slave.enter_init(), slave.exit_init()), (FMI2_OK, FMI2_OK));
    let mut time = 0.0;
    for _ in 0..3 {
        assert_eq!(slave.step(time, 0.1), FMI2_OK, "{:?}", slave.take_log());
        time += 0.1;
    }
    assert_eq!(time, 0.30000000000000004);
    assert_eq!(slave.integer("steps"), 3);
    // Near 0 the tolerance is absolute (1e-9 s), at large times relative (1e-9 of the time).
    let slave = probe(-1, 1);
    assert_eq!(slave.step(5e-10, 0.25), FMI2_OK, "{:?}", slave.take_log());
    let slave = Api::in_process::<Probe>().instantiate("late");
    assert_eq!(slave.setup(1000.0, Some(1002.0)), FMI2_OK);
    assert_eq!((slave.enter_init(), slave.exit_init()), (FMI2_OK, FMI2_OK));
    assert_eq!(slave.step(1000.0 + 5e-7, 1.0), FMI2_OK, "{:?}", slave.take_log());
    assert_eq!(slave.step(1001.0, 1.0 + 5e-7), FMI2_OK, "within rounding of stopTime");
    let slave = probe(-1, 1);
    assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
    assert_eq!(slave.step(0.1 + 1e-12, 0.1), FMI2_OK, "{:?}", slave.take_log());
    assert_eq!(
        slave.refused_step(0.2 + 1e-6, 0.1),
        "fmi2DoStep: currentCommunicationPoint 0.200001 does not match the FMU's time 0.20000000000100002"
    );
}

/// Assigns each exported function of the table to `fmi-sys`'s typedef of the same row,
/// which compiles only if the signatures are the same. `fmi2Instantiate` takes the callback
/// struct, a distinct Rust type in each crate: its layout is compared instead.
macro_rules! assign_to_fmi_sys_typedefs {
    ([]) => {};
    ([] fmi2Instantiate: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?; $($rest:tt)*) => {
        assign_to_fmi_sys_typedefs!([] $($rest)*);
    };
    ([] $name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?; $($rest:tt)*) => {
        let _: fmi_sys::fmi2::$typedef = Some($name);
        assign_to_fmi_sys_typedefs!([] $($rest)*);
    };
}

/// The hand-written types give the exported functions exactly the standard's signatures.
#[test]
fn exported_signatures_match_fmi_sys() {
    use fmi_sys::fmi2 as sys;
    fmi2_export::fmi2_functions!(assign_to_fmi_sys_typedefs);
    assert_eq!(
        size_of::<sys::fmi2CallbackFunctions>(),
        size_of::<fmi2CallbackFunctions>()
    );
    assert_eq!(
        align_of::<sys::fmi2CallbackFunctions>(),
        align_of::<fmi2CallbackFunctions>()
    );
    assert_eq!(
        std::mem::offset_of!(sys::fmi2CallbackFunctions, componentEnvironment),
        std::mem::offset_of!(fmi2CallbackFunctions, componentEnvironment)
    );
}

macro_rules! names_and_typedefs {
    ([] $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)*) => {
        [$((stringify!($name), stringify!($typedef))),*]
    };
}

/// The table holds the 34 functions of FMI 2.0 Co-Simulation (the common ones and the
/// Co-Simulation ones of `fmi2FunctionTypes.h`), each with the typedef of its own name.
#[test]
fn the_table_holds_every_co_simulation_function_once() {
    fmi2_testing::assert_function_table(&fmi2_export::fmi2_functions!(names_and_typedefs), 34);
}

/// The random walk of `fmi2_testing` finds a panic: Probe's `fail_at`/`failure` parameters get
/// random values, and a step that panics answers fmi2Fatal, which the walk reports.
#[test]
fn random_call_sequences_report_a_panic_as_fatal() {
    let error = fmi2_testing::random_call_sequences(&Api::in_process::<Probe>(), 7, 200, 300)
        .expect_err("Probe panics somewhere");
    assert!(error.contains("fmi2Fatal"), "{error}");
}

#[test]
fn instantiate_refuses_a_wrong_guid_with_its_reason_in_the_log() {
    let api = Api::in_process::<Probe>();
    let (none, log) = api.instantiate_with("wrong", "{0}", false);
    assert!(none.is_none());
    let last = log.last().unwrap();
    assert_eq!(last.status, FMI2_ERROR);
    assert_eq!(
        last.message,
        format!(
            "fmi2Instantiate: GUID {{0}} does not match this FMU's {}: the modelDescription.xml belongs to another build",
            api.guid()
        )
    );
}

/// A second model, so that a state can be handed to an instance of another model; it
/// logs an event at every step and a warning at its second.
#[derive(Clone, Default, serde::Serialize, serde::Deserialize)]
struct Counter {
    steps: i32,
    first: i32,
    second: i32,
}

static COUNTER_MODE: fmi2_export::EnumerationType = fmi2_export::EnumerationType {
    name: "CounterMode",
    items: &[("up", "counts up")],
};

/// Two rows of one Enumeration type, declared once.
static COUNTER: &[fmi2_export::Variable<Counter>] = &[
    fmi2_export::Variable::integer_output("steps", |m: &mut Counter| &mut m.steps)
        .describe("Steps taken")
        .initial_dependencies(&[]),
    fmi2_export::Variable::enumeration_parameter("first", |m: &mut Counter| &mut m.first, &COUNTER_MODE, 1)
        .describe("A mode"),
    fmi2_export::Variable::enumeration_parameter("second", |m: &mut Counter| &mut m.second, &COUNTER_MODE, 1)
        .describe("Another mode of the same type"),
];

impl fmi2_export::Model for Counter {
    const MODEL_IDENTIFIER: &'static str = "Counter";
    const DESCRIPTION: &'static str = "Counts steps";
    fn variables() -> &'static [fmi2_export::Variable<Self>] {
        COUNTER
    }
    fn initialize(&mut self, _start_time: f64) {}
    fn do_step(&mut self, _time: f64, _step: f64, logger: &fmi2_export::Logger) -> Result<(), fmi2_export::StepError> {
        self.steps += 1;
        logger.event(&format!("step {}", self.steps));
        if self.steps == 2 {
            logger.status(FMI2_WARNING, "two steps");
        }
        Ok(())
    }
}

/// FMU states are opaque pointers: the layer tags each with its model's GUID, so a state
/// one model made is refused by another (not read as the wrong type), and stays the
/// maker's to free.
#[test]
fn a_state_of_another_model_is_refused_and_left_to_its_maker() {
    let probe = probe(-1, 1);
    let counter = Api::in_process::<Counter>().instantiate("counter");
    counter.initialize();
    let state = probe.get_state();
    assert_eq!(counter.set_state(&state), FMI2_ERROR);
    assert_eq!(
        counter.last_message(),
        "fmi2SetFMUstate: the FMU state was not made by Counter"
    );
    assert_eq!(probe.set_state(&state), FMI2_OK);
    assert_eq!(probe.free_state(state), FMI2_OK);
    let own = counter.get_state();
    assert_eq!(counter.set_state(&own), FMI2_OK);
    assert_eq!(counter.free_state(own), FMI2_OK);
}

/// Before initialization the rules between parameters are not checked yet (FMI 2.0 lets a
/// tool set them in any order), so a state saved then may break one; so may a state saved
/// in Initialization Mode after a set. Both are restored, and initialization refuses them:
/// entering it, or leaving it.
#[test]
fn a_state_saved_before_the_rules_are_checked_is_restored_and_refused_at_initialization() {
    for in_initialization_mode in [false, true] {
        let slave = Api::in_process::<Probe>().instantiate("unchecked");
        assert_eq!(slave.setup(0.0, None), FMI2_OK);
        if in_initialization_mode {
            assert_eq!(slave.enter_init(), FMI2_OK);
        }
        assert_eq!(slave.set_real("period", 200.0), FMI2_OK);
        let state = slave.get_state();
        let copy = slave.deserialize(&slave.serialize(&state)).expect("restored");
        assert_eq!(slave.set_state(&copy), FMI2_OK, "{:?}", slave.take_log());
        let (status, call) = match in_initialization_mode {
            false => (slave.enter_init(), "fmi2EnterInitializationMode"),
            true => (slave.exit_init(), "fmi2ExitInitializationMode"),
        };
        assert_eq!(status, FMI2_ERROR);
        assert_eq!(
            slave.last_message(),
            format!("{call}: period = 200 is longer than 100 s")
        );
        for state in [copy, state] {
            assert_eq!(slave.free_state(state), FMI2_OK);
        }
    }
}

/// `fmi2SetDebugLogging` chooses the categories sent; an unknown one is refused by name.
/// Errors reach the tool whatever the settings: they explain a status it receives.
#[test]
fn debug_logging_sends_the_chosen_categories_only() {
    let api = Api::in_process::<Probe>();
    let (slave, _) = api.instantiate_with("logging", &api.guid(), true);
    let slave = slave.unwrap();
    let calls = |log: Vec<fmi2_testing::LogLine>| -> Vec<String> {
        log.into_iter()
            .inspect(|line| assert_eq!(line.category, "logCalls", "{}", line.message))
            .map(|line| line.message)
            .collect()
    };
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(
        calls(slave.take_log()),
        [
            "fmi2Instantiate(fmuResourceLocation=\"file:///tmp\")",
            "fmi2SetupExperiment(startTime=0, stopTimeDefined=0, stopTime=0)"
        ]
    );
    assert_eq!(slave.set_debug_logging(true, &["logEvents"]), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
    assert_eq!(calls(slave.take_log()), Vec::<String>::new());
    assert_eq!(slave.set_debug_logging(true, &["logCalls"]), FMI2_OK);
    assert_eq!(slave.exit_init(), FMI2_OK);
    let traced = calls(slave.take_log());
    assert!(
        traced.len() == 1 && traced[0].starts_with("fmi2ExitInitializationMode("),
        "{traced:?}"
    );
    assert_eq!(slave.set_debug_logging(false, &[]), FMI2_OK);
    assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
    assert_eq!(calls(slave.take_log()), Vec::<String>::new());
    assert_eq!(slave.set_debug_logging(true, &["logCalls", "nope"]), FMI2_ERROR);
    let log = slave.take_log();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(
        (log[0].category.as_str(), log[0].message.as_str()),
        ("logStatusError", "fmi2SetDebugLogging: unknown log category \"nope\"")
    );
}

/// In Initialization Mode an output read reflects the values set so far (FMI 2.0 §4.2.4);
/// after initialization a set takes effect at the next step and initializes nothing again.
#[test]
fn outputs_follow_the_values_set_in_initialization_mode_only() {
    let slave = Api::in_process::<Probe>().instantiate("refresh");
    assert_eq!(slave.setup(0.0, None), FMI2_OK);
    assert_eq!(slave.enter_init(), FMI2_OK);
    assert_eq!(slave.set_real("u", 2.0), FMI2_OK);
    assert_eq!(slave.real("y"), 2.0);
    assert_eq!(slave.set_integer("mode", 2), FMI2_OK);
    assert_eq!(slave.real("y"), 4.0);
    assert_eq!(slave.exit_init(), FMI2_OK);
    assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
    assert_eq!(slave.set_real("u", 3.0), FMI2_OK);
    assert_eq!((slave.integer("steps"), slave.real("y")), (1, 4.0));
    assert_eq!(slave.step(0.1, 0.1), FMI2_OK);
    assert_eq!((slave.integer("steps"), slave.real("y")), (2, 6.0));
}

#[test]
fn setup_experiment_refuses_times_that_are_not_finite_or_out_of_order() {
    let slave = Api::in_process::<Probe>().instantiate("times");
    for (start, stop, message) in [
        (f64::NAN, None, "startTime must be finite, got NaN"),
        (
            0.0,
            Some(f64::INFINITY),
            "stopTime inf must be finite and not before startTime 0",
        ),
        (0.0, Some(-1.0), "stopTime -1 must be finite and not before startTime 0"),
    ] {
        assert_eq!(slave.setup(start, stop), FMI2_ERROR);
        assert_eq!(slave.last_message(), format!("fmi2SetupExperiment: {message}"));
    }
    assert_eq!(
        slave.setup(1.0, Some(1.0)),
        FMI2_OK,
        "a stop at the start is a run of no steps"
    );
}

/// A model's events go out under `logEvents` when it is chosen; its warnings always, under
/// `logStatusWarning`, with the status they explain.
#[test]
fn events_follow_their_category_and_warnings_always_reach_the_tool() {
    let api = Api::in_process::<Counter>();
    let (slave, _) = api.instantiate_with("events", &api.guid(), true);
    let slave = slave.unwrap();
    assert_eq!(slave.set_debug_logging(true, &["logEvents"]), FMI2_OK);
    slave.initialize();
    let lines = |slave: &Slave| -> Vec<(fmi2Status, String, String)> {
        let log = slave.take_log().into_iter();
        log.map(|line| (line.status, line.category, line.message)).collect()
    };
    assert_eq!(
        lines(&slave)[0].2,
        "fmi2Instantiate(fmuResourceLocation=\"file:///tmp\")"
    );
    assert_eq!(slave.step(0.0, 0.1), FMI2_OK);
    assert_eq!(lines(&slave), [(FMI2_OK, "logEvents".into(), "step 1".into())]);
    assert_eq!(slave.set_debug_logging(false, &[]), FMI2_OK);
    assert_eq!(slave.step(0.1, 0.1), FMI2_OK);
    assert_eq!(
        lines(&slave),
        [(FMI2_WARNING, "logStatusWarning".into(), "two steps".into())]
    );
}

/// `documentation/index.html` is the model's prose and its table, row by row, in the
/// words of FMI 2.0, signed with the GUID it documents.
#[test]
fn the_documentation_is_the_prose_and_every_row_of_the_table() {
    let html = fmi2_export::documentation::<Probe>("<p>probe prose</p>");
    assert!(html.starts_with("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>Probe</title>"));
    assert!(html.contains("<h1>Probe</h1>\n<p>Test model</p>\n<p>probe prose</p>\n"));
    let rows: Vec<&str> = html.lines().filter(|line| line.starts_with("<tr><td>")).collect();
    assert_eq!(rows.len(), VARIABLES.len());
    assert_eq!(
        rows[4],
        "<tr><td><code>mode</code></td><td>4</td><td>parameter</td><td>fixed</td><td>Enumeration ProbeMode (1 single, 2 double)</td><td>1</td><td></td><td>[1.0, 2.0]</td><td>The gain, by name</td></tr>"
    );
    assert_eq!(
        rows[7],
        "<tr><td><code>y</code></td><td>7</td><td>output</td><td>continuous</td><td>Real</td><td></td><td>1</td><td></td><td>u times the mode</td></tr>"
    );
    let signed = format!(
        "GUID <code>{}</code>.</p>\n</body></html>\n",
        fmi2_export::guid::<Probe>()
    );
    assert!(html.ends_with(&signed), "{html}");
}

/// The model structure names each output's dependencies by 1-based index, and every
/// Enumeration type is declared once, however many rows use it.
#[test]
fn the_description_declares_dependencies_by_index_and_each_type_once() {
    let xml = fmi2_export::model_description::<Probe>();
    assert!(xml.contains(r#"<Unknown index="8" dependencies="5 7"/>"#), "{xml}");
    assert!(xml.contains(r#"<SimpleType name="ProbeMode">"#), "{xml}");
    assert!(
        xml.contains(r#"<Item name="double" value="2" description="y = 2 u"/>"#),
        "{xml}"
    );
    let xml = fmi2_export::model_description::<Counter>();
    assert_eq!(xml.matches("<SimpleType ").count(), 1, "{xml}");
    assert_eq!(xml.matches(r#"declaredType="CounterMode""#).count(), 2, "{xml}");
}
