//! The export layer on a minimal model: panics become fmi2Fatal, discards become
//! fmi2Discard, and the signatures are the standard's.

use fmi2_export::types::*;
use fmi2_export::{Logger, Model, StepError, Variable};
use fmi2_testing::{Api, Slave};
use serde::{Deserialize, Serialize};

/// Counts steps; `fail_at` makes the step with that number panic (1), discard (2) or fail (3).
#[derive(Clone, Default, Serialize, Deserialize)]
struct Probe {
    steps: i32,
    fail_at: i32,
    failure: i32,
    period: f64,
}

type Var = Variable<Probe>;
static VARIABLES: &[Var] = &[
    Var::integer_output("steps", |m| &mut m.steps)
        .describe("Steps taken")
        .initial_dependencies(&[]),
    Var::integer_parameter("fail_at", |m| &mut m.fail_at, -1).describe("Step that fails"),
    Var::integer_parameter("failure", |m| &mut m.failure, 1)
        .describe("1 panic, 2 discard, 3 error")
        .tunable(),
    Var::real_parameter("period", |m| &mut m.period, 1.0)
        .unit("s")
        .positive()
        .describe("A strictly positive parameter"),
];

impl Model for Probe {
    const MODEL_IDENTIFIER: &'static str = "Probe";
    const DESCRIPTION: &'static str = "Test model";
    fn variables() -> &'static [Variable<Self>] {
        VARIABLES
    }
    fn validate(&self) -> Result<(), String> {
        if self.steps < 0 {
            return Err(format!("steps = {} is negative", self.steps));
        }
        Ok(())
    }
    fn initialize(&mut self, _start_time: f64) {
        self.steps = 0;
    }
    fn do_step(&mut self, _time: f64, _step: f64, _logger: &Logger) -> Result<(), StepError> {
        if self.steps == self.fail_at {
            match self.failure {
                1 => panic!("probe panics at step {} with 100% certainty", self.steps),
                2 => return Err(StepError::Discard("probe discards".into())),
                _ => return Err(StepError::Error("probe fails".into())),
            }
        }
        self.steps += 1;
        Ok(())
    }
}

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

/// Run by `a_caught_panic_prints_nothing_on_the_hosts_stderr` in a process of its own: one
/// panic inside an FMI call, then one outside any.
#[test]
#[ignore = "run in a child process by a_caught_panic_prints_nothing_on_the_hosts_stderr"]
fn panics_inside_and_outside_a_call() {
    let slave = probe(0, 1);
    assert_eq!(slave.step(0.0, 0.1), FMI2_FATAL);
    let outside = std::panic::catch_unwind(|| panic!("a panic outside any FMI call"));
    assert!(outside.is_err());
}

#[test]
fn a_caught_panic_prints_nothing_on_the_hosts_stderr() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--ignored",
            "--exact",
            "panics_inside_and_outside_a_call",
            "--nocapture",
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        !stderr.contains("100% certainty"),
        "the FMU's panic reached stderr:\n{stderr}"
    );
    assert!(
        stderr.contains("a panic outside any FMI call"),
        "other panics must still print:\n{stderr}"
    );
}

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
    let rows = fmi2_export::fmi2_functions!(names_and_typedefs);
    assert_eq!(rows.len(), 34);
    for (position, (name, typedef)) in rows.iter().enumerate() {
        assert_eq!(format!("{name}TYPE"), *typedef);
        assert!(
            !rows[..position].iter().any(|(earlier, _)| earlier == name),
            "{name} twice"
        );
    }
}

/// The random walk of `fmi2_testing` finds a panic: Probe's `fail_at`/`failure` parameters get
/// random values, and a step that panics answers fmi2Fatal, which the walk reports.
#[test]
fn random_call_sequences_report_a_panic_as_fatal() {
    let error = fmi2_testing::random_call_sequences(&Api::in_process::<Probe>(), 7, 200, 300)
        .expect_err("Probe panics somewhere");
    assert!(error.contains("fmi2Fatal"), "{error}");
}
