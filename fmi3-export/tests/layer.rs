//! The FMI 3.0 layer on a minimal model: every kind of function, the state machine, the
//! refusals word for word, a panic as fmi3Fatal, and the signatures of `fmi-sys`.

use fmi3_export::types::*;
use fmi3_testing::{Api, Instance, REFUSED};
use test_probe::Probe;

fmi3_export::export_fmu!(Probe, "<p>probe</p>");

fn api() -> Api {
    Api::in_process::<Probe>()
}

fn probe(fail_at: i32, failure: i32) -> Instance {
    let instance = api().instantiate("probe");
    assert_eq!(instance.set("fail_at", fail_at), FMI3_OK);
    assert_eq!(instance.set("failure", failure), FMI3_OK);
    instance.initialize();
    instance
}

#[test]
fn a_panic_becomes_fatal_and_never_unwinds_into_c() {
    let instance = probe(2, 1);
    assert_eq!((instance.step(0.0, 0.1), instance.step(0.1, 0.1)), (FMI3_OK, FMI3_OK));
    assert_eq!(instance.step(0.2, 0.1), FMI3_FATAL);
    let log = instance.take_log();
    let last = log.last().unwrap();
    assert_eq!(last.status, FMI3_FATAL);
    assert_eq!(last.category, "logStatusError");
    assert!(
        last.message
            .starts_with("fmi3DoStep: internal error (panic): probe panics"),
        "{}",
        last.message
    );
    // Fatal is final: every later call answers fmi3Fatal, the refused ones too.
    assert_eq!(instance.step(0.3, 0.1), FMI3_FATAL);
    assert_eq!(instance.reset(), FMI3_FATAL);
    // SAFETY: the instance is live.
    assert_eq!(
        unsafe { (instance.api.enter_event_mode)(instance.instance) },
        FMI3_FATAL
    );
}

fmi2_testing::caught_panic_tests!(probe(0, 1).step(0.0, 0.1) => FMI3_FATAL, "100% certainty");

#[test]
fn a_discarded_step_leaves_step_mode_for_step_discarded() {
    let instance = probe(1, 2);
    assert_eq!(instance.step(0.0, 0.1), FMI3_OK);
    let discarded = instance.do_step(0.1, 0.1);
    assert_eq!((discarded.status, discarded.last_successful_time), (FMI3_DISCARD, 0.1));
    assert!(!discarded.terminate_simulation && !discarded.event_handling_needed && !discarded.early_return);
    assert_eq!(instance.last_message(), "fmi3DoStep: probe discards");
    assert_eq!(
        instance.refused_step(0.1, 0.1),
        "fmi3DoStep: illegal call sequence: not allowed in state StepDiscarded"
    );
    assert_eq!(instance.get::<i32>("steps"), 1);
    assert_eq!(instance.terminate(), FMI3_OK);

    let instance = probe(0, 3);
    assert_eq!(instance.step(0.0, 0.1), FMI3_ERROR);
    assert_eq!(instance.last_message(), "fmi3DoStep: probe fails");
    assert_eq!(
        instance.refused_step(0.0, 0.1),
        "fmi3DoStep: illegal call sequence: not allowed in state Error"
    );
    assert_eq!(instance.reset(), FMI3_OK, "reset leaves the Error state");
}

/// FMI 3.0: a model that asks to stop completes its step with fmi3OK and
/// `terminateSimulation = true` (FMI 2.0 answers fmi2Discard and a status query).
#[test]
fn a_request_to_stop_is_terminate_simulation() {
    let instance = probe(2, 4);
    assert_eq!(instance.set_debug_logging(true, &["logEvents"]), FMI3_OK);
    let first = instance.do_step(0.0, 0.25);
    assert_eq!(
        (first.status, first.terminate_simulation, first.last_successful_time),
        (FMI3_OK, false, 0.25)
    );
    assert_eq!(instance.step(0.25, 0.25), FMI3_OK);
    let stop = instance.do_step(0.5, 0.25);
    assert_eq!(
        (
            stop.status,
            stop.terminate_simulation,
            stop.event_handling_needed,
            stop.early_return,
            stop.last_successful_time
        ),
        (FMI3_OK, true, false, false, 0.75)
    );
    assert_eq!(instance.last_message(), "fmi3DoStep: probe asks to stop");
    assert_eq!(instance.get::<i32>("steps"), 3);
    assert_eq!(instance.terminate(), FMI3_OK);
}

/// Every refusal of `fmi3DoStep`, word for word (the FMI 2.0 layer's, with FMI 3.0's
/// names): each answers fmi3Error and takes no step.
#[test]
fn every_do_step_refusal_names_its_reason() {
    let instance = api().instantiate("refusals");
    assert_eq!(
        instance.refused_step(0.0, 0.25),
        "fmi3DoStep: illegal call sequence: not allowed in state Instantiated"
    );
    assert_eq!(instance.enter_init(0.0, Some(0.75)), FMI3_OK);
    assert_eq!(
        instance.refused_step(0.0, 0.25),
        "fmi3DoStep: illegal call sequence: not allowed in state InitializationMode"
    );
    assert_eq!(instance.exit_init(), FMI3_OK);
    fmi2_testing::assert_step_refusals(&instance, "fmi3", "fmi3EnterInitializationMode");
    assert_eq!(instance.get::<i32>("steps"), 1, "a refused step takes no step");
    let (mut event, mut terminate, mut early) = (false, false, false);
    // SAFETY: the instance is live; a NULL lastSuccessfulTime is refused before the step.
    let status = unsafe {
        (instance.api.do_step)(
            instance.instance,
            0.25,
            0.25,
            true,
            &mut event,
            &mut terminate,
            &mut early,
            std::ptr::null_mut(),
        )
    };
    assert_eq!(
        (status, instance.last_message().as_str()),
        (FMI3_ERROR, "fmi3DoStep: NULL lastSuccessfulTime pointer")
    );
    assert_eq!(instance.get::<i32>("steps"), 1);
    assert_eq!(instance.terminate(), FMI3_OK);
    assert_eq!(
        instance.refused_step(0.25, 0.25),
        "fmi3DoStep: illegal call sequence: not allowed in state Terminated"
    );
}

/// `fmi3EnterInitializationMode` takes the experiment; a refused one leaves the instance
/// in Instantiated with the times it had (the saved state says so).
#[test]
fn a_refused_enter_initialization_mode_changes_nothing() {
    let instance = api().instantiate("experiment");
    assert_eq!(instance.enter_init(f64::NAN, None), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3EnterInitializationMode: startTime must be finite, got NaN"
    );
    assert_eq!(instance.enter_init(2.0, Some(1.0)), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3EnterInitializationMode: stopTime 1 must be finite and not before startTime 2"
    );
    assert_eq!(instance.set("period", 200.0), FMI3_OK);
    assert_eq!(instance.enter_init(5.0, Some(6.0)), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3EnterInitializationMode: period = 200 is longer than 100 s"
    );
    let state = instance.get_state();
    let json = String::from_utf8(instance.serialize(&state)).unwrap();
    assert!(
        json.contains(r#""state":"Instantiated","time":0.0,"start_time":0.0,"stop_time":null"#),
        "{json}"
    );
    assert_eq!(instance.free_state(state), FMI3_OK);
    assert_eq!(instance.set("period", 2.0), FMI3_OK);
    assert_eq!(
        (instance.enter_init(5.0, Some(6.0)), instance.exit_init()),
        (FMI3_OK, FMI3_OK)
    );
    assert_eq!(instance.get::<f64>("time"), 5.0);
    assert_eq!(instance.step(5.0, 0.5), FMI3_OK);
    assert_eq!(instance.get::<f64>("time"), 5.5);
}

/// The table's types as FMI 3.0 passes them: Float64, Int32, Boolean (one byte), and the
/// Enumeration through Int64 only; a wrong type, a NaN, a value outside the range and a
/// wrong nValues are refused and change nothing.
#[test]
fn each_type_goes_through_its_own_functions() {
    let instance = api().instantiate("types");
    assert_eq!(instance.set("mode", 2i64), FMI3_OK);
    assert_eq!(instance.set("mode", 2i32), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetInt32: value reference 4 is the Enumeration variable \"mode\", not a Int32 variable"
    );
    assert_eq!(instance.set("mode", 3i64), FMI3_ERROR);
    // The FMI 2.0 layer's words: ranges are quoted as numbers of the table.
    assert_eq!(
        instance.last_message(),
        "fmi3SetInt64: variable \"mode\" cannot be set to 3.0: allowed range is [1.0, 2.0]"
    );
    assert_eq!(instance.set("mode", i64::MAX), FMI3_ERROR);
    assert_eq!(instance.set("fail_at", 7i64), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetInt64: value reference 1 is the Int32 variable \"fail_at\", not a Int64 variable"
    );
    assert_eq!(instance.set("u", f64::NAN), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetFloat64: variable \"u\" cannot be set to NaN: not a finite number"
    );
    assert_eq!(instance.set("u", 1.5), FMI3_OK);
    assert_eq!(instance.set("flag", false), FMI3_OK);
    // SAFETY: the instance is live; the arrays hold one element, nValues says two.
    let status = unsafe { (instance.api.set_float64)(instance.instance, &instance.vr("u"), 1, &9.0, 2) };
    assert_eq!(status, FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetFloat64: nValues 2 differs from nValueReferences 1: every variable of this FMU is a scalar"
    );
    instance.initialize();
    assert_eq!(
        (instance.get::<f64>("u"), instance.get::<f64>("y")),
        (1.5, 3.0),
        "the refused sets changed nothing"
    );
    assert_eq!((instance.get::<i64>("mode"), instance.get::<bool>("flag")), (2, false));
    assert_eq!(instance.try_get::<f64>("steps"), Err(FMI3_ERROR));
    assert_eq!(instance.set("y", 1.0), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetFloat64: variable \"y\" (Output, Continuous) cannot be set in state StepMode"
    );
}

/// The independent variable `time` is read with fmi3GetFloat64, alone or among others.
#[test]
fn time_is_the_independent_variable() {
    let instance = probe(-1, 1);
    assert_eq!(instance.set("u", 2.0), FMI3_OK);
    assert_eq!(instance.step(0.0, 0.25), FMI3_OK);
    let vr = [instance.vr("y"), fmi3_export::TIME_VALUE_REFERENCE, instance.vr("u")];
    let mut values = [0.0; 3];
    assert_eq!(f64_get(&instance, &vr, &mut values), FMI3_OK);
    assert_eq!(values, [2.0, 0.25, 2.0]);
    assert_eq!(instance.set("time", 1.0), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetFloat64: value reference 1000000 does not exist"
    );
    let vr = [fmi3_export::TIME_VALUE_REFERENCE, 99];
    assert_eq!(f64_get(&instance, &vr, &mut values[..2]), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3GetFloat64: value reference 99 does not exist"
    );
}

fn f64_get(instance: &Instance, vr: &[u32], values: &mut [f64]) -> fmi3Status {
    <f64 as fmi3_testing::Values>::get(instance, vr, values)
}

#[test]
fn instantiate_checks_the_token_and_the_name() {
    let api = api();
    let (none, log) = api.instantiate_with(Some("wrong"), "{0}", None);
    assert!(none.is_none());
    assert_eq!(
        log.last().unwrap().message,
        format!(
            "fmi3InstantiateCoSimulation: instantiationToken {{0}} does not match this FMU's {}: the modelDescription.xml belongs to another build",
            api.token()
        )
    );
    let (none, log) = api.instantiate_with(None, &api.token(), None);
    assert!(none.is_none());
    assert_eq!(
        log.last().unwrap().message,
        "fmi3InstantiateCoSimulation: instanceName is NULL"
    );
    assert_eq!(
        api.token(),
        fmi2_export::guid::<Probe>(),
        "the token is the FMI 2.0 GUID"
    );
    let (some, _) = api.instantiate_with(Some("with resources"), &api.token(), Some("/tmp/resources/"));
    assert!(some.is_some());
    // eventModeUsed and earlyReturnAllowed are accepted: no events, no early return.
    let token = std::ffi::CString::new(api.token()).unwrap();
    // SAFETY: valid strings; no logger.
    let instance = unsafe {
        (api.instantiate_co_simulation)(
            c"events".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            true,
            true,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            None,
        )
    };
    assert!(!instance.is_null());
    // SAFETY: made just above, freed once.
    unsafe { (api.free_instance)(instance) };
}

type LogLines = std::sync::Mutex<Vec<(fmi3Status, String)>>;

unsafe extern "C" fn remember(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the test passes its `LogLines` and a NUL-terminated message comes back.
    let (lines, message) = unsafe { (&*env.cast::<LogLines>(), std::ffi::CStr::from_ptr(message)) };
    lines
        .lock()
        .unwrap()
        .push((status, message.to_string_lossy().into_owned()));
}

/// Model Exchange and Scheduled Execution are not offered: NULL, and a message why.
#[test]
fn model_exchange_and_scheduled_execution_instantiate_nothing() {
    let api = api();
    let lines = LogLines::default();
    let env = &lines as *const LogLines as fmi3InstanceEnvironment;
    let token = std::ffi::CString::new(api.token()).unwrap();
    // SAFETY: valid strings and logger.
    let me = unsafe {
        (api.instantiate_model_exchange)(
            c"me".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            true,
            env,
            Some(remember),
        )
    };
    // SAFETY: as above.
    let se = unsafe {
        (api.instantiate_scheduled_execution)(
            c"se".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            true,
            env,
            Some(remember),
            None,
            None,
            None,
        )
    };
    assert!(me.is_null() && se.is_null());
    assert_eq!(
        *lines.lock().unwrap(),
        [
            (FMI3_ERROR, "fmi3InstantiateModelExchange: not supported: Model Exchange is not implemented: Co-Simulation only".to_string()),
            (FMI3_ERROR, "fmi3InstantiateScheduledExecution: not supported: Scheduled Execution is not implemented: Co-Simulation only".to_string()),
        ]
    );
}

/// Zero arguments for the refused functions: NULL pointers, zero counts and times.
trait Zero {
    fn zero() -> Self;
}
impl<T> Zero for *const T {
    fn zero() -> Self {
        std::ptr::null()
    }
}
impl<T> Zero for *mut T {
    fn zero() -> Self {
        std::ptr::null_mut()
    }
}
macro_rules! zero {
    ($($type:ty = $value:expr),*) => { $(impl Zero for $type { fn zero() -> Self { $value } })* };
}
zero!(usize = 0, u32 = 0, f64 = 0.0, bool = false);

macro_rules! call_refused {
    ([$instance:ident $messages:ident]
     offered { $($offered:tt)* }
     refused { $($name:ident: $typedef:ident = $why:literal $(/ $clocked_why:literal)? (instance: fmi3Instance $(, $argument:ident: $type:ty)*) -> $return:ty;)* }
     clocked { $($clocked:ident: $clocked_typedef:ident = $clocked_handler:ident $unclocked_why:literal [$($clocked_mark:tt)*] (instance: fmi3Instance $(, $clocked_argument:ident: $clocked_type:ty)*) -> $clocked_return:ty;)* }) => {
        $(
            // SAFETY: a refused function reads only the instance.
            let status = unsafe { ($instance.api.$name)($instance.instance $(, <$type as Zero>::zero())*) };
            $messages.push((status, $instance.last_message()));
        )*
        $(
            // SAFETY: for a model without a clock these read only the instance.
            let status = unsafe { ($instance.api.$clocked_handler)($instance.instance $(, <$clocked_type as Zero>::zero())*) };
            $messages.push((status, $instance.last_message()));
        )*
    };
}

/// Each function these FMUs do not offer answers fmi3Error and says why, in any state.
#[test]
fn every_refused_function_answers_error_and_says_why() {
    for initialized in [false, true] {
        let instance = api().instantiate("refused");
        if initialized {
            instance.initialize();
        }
        let mut messages = Vec::new();
        fmi3_export::fmi3_functions!(call_refused instance messages);
        let expected: Vec<(fmi3Status, String)> = REFUSED
            .iter()
            .chain(fmi3_export::surface::UNCLOCKED_REFUSALS)
            .map(|(name, why)| (FMI3_ERROR, format!("{name}: not supported: {why}")))
            .collect();
        assert_eq!(messages, expected);
        assert_eq!(messages.len(), 48);
    }
}

/// The FMU state: saved, restored, serialized as JSON headed by the token, and a state of
/// another build refused by name.
#[test]
fn fmu_states_round_trip_and_a_foreign_one_is_refused() {
    let instance = probe(-1, 1);
    assert_eq!(instance.set("u", 1.0), FMI3_OK);
    assert_eq!(instance.step(0.0, 0.5), FMI3_OK);
    let saved = instance.get_state();
    assert_eq!((instance.set("u", 4.0), instance.step(0.5, 0.5)), (FMI3_OK, FMI3_OK));
    assert_eq!((instance.get::<f64>("y"), instance.get::<f64>("time")), (4.0, 1.0));
    let bytes = instance.serialize(&saved);
    assert!(bytes.starts_with(format!("{{\"guid\":\"{}\"", api().token()).as_bytes()));
    assert_eq!(instance.set_state(&saved), FMI3_OK);
    assert_eq!(
        (
            instance.get::<f64>("y"),
            instance.get::<f64>("time"),
            instance.get::<i32>("steps")
        ),
        (1.0, 0.5, 1)
    );
    let copy = instance.deserialize(&bytes).unwrap();
    assert_eq!(instance.serialize(&copy), bytes);
    let text = String::from_utf8(bytes).unwrap().replace(&api().token(), "{other}");
    assert_eq!(instance.deserialize(text.as_bytes()), Err(FMI3_ERROR));
    assert_eq!(
        instance.last_message(),
        format!(
            "fmi3DeserializeFMUState: serialized state has instantiationToken {{other}}, this FMU is {}",
            api().token()
        )
    );
    assert_eq!(
        (instance.free_state(saved), instance.free_state(copy)),
        (FMI3_OK, FMI3_OK)
    );
}

/// Logging: calls are traced only when asked for; an unknown category is refused.
#[test]
fn debug_logging_traces_calls_on_request() {
    let instance = probe(-1, 1);
    instance.take_log();
    assert_eq!(instance.step(0.0, 0.1), FMI3_OK);
    assert!(instance.take_log().is_empty());
    assert_eq!(instance.set_debug_logging(true, &["logCalls"]), FMI3_OK);
    assert_eq!(instance.step(0.1, 0.1), FMI3_OK);
    let log = instance.take_log();
    assert_eq!(log.len(), 1);
    assert_eq!(
        (log[0].status, log[0].category.as_str(), log[0].message.as_str()),
        (
            FMI3_OK,
            "logCalls",
            "fmi3DoStep(currentCommunicationPoint=0.1, communicationStepSize=0.1)"
        )
    );
    assert_eq!(instance.set_debug_logging(true, &["logEverything"]), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetDebugLogging: unknown log category \"logEverything\""
    );
    assert_eq!(instance.get::<i32>("steps"), 2);
}

/// Calls outside their states are refused with the state's FMI 3.0 name.
#[test]
fn the_state_machine_refuses_calls_out_of_order() {
    let instance = api().instantiate("order");
    assert_eq!(instance.try_get::<f64>("u"), Err(FMI3_ERROR));
    assert_eq!(
        instance.last_message(),
        "fmi3GetFloat64: illegal call sequence: not allowed in state Instantiated"
    );
    assert_eq!(instance.exit_init(), FMI3_ERROR);
    assert_eq!(instance.terminate(), FMI3_ERROR);
    assert_eq!(instance.enter_init(0.0, None), FMI3_OK);
    assert_eq!(instance.enter_init(0.0, None), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3EnterInitializationMode: illegal call sequence: not allowed in state InitializationMode"
    );
    assert_eq!(instance.exit_init(), FMI3_OK);
    assert_eq!(instance.terminate(), FMI3_OK);
    assert_eq!(instance.set("u", 1.0), FMI3_ERROR);
    assert_eq!(
        instance.last_message(),
        "fmi3SetFloat64: illegal call sequence: not allowed in state Terminated"
    );
    assert_eq!(instance.get::<f64>("u"), 0.0, "getters work in Terminated");
    assert_eq!(instance.reset(), FMI3_OK);
    assert_eq!(instance.enter_init(0.0, None), FMI3_OK, "reset returns to Instantiated");
    // SAFETY: the version string is static.
    let version = unsafe { std::ffi::CStr::from_ptr((instance.api.get_version)()) };
    assert_eq!(version.to_str(), Ok("3.0"));
}

/// Assigns each exported function of the table to `fmi-sys`'s typedef of the same row,
/// which compiles only if the signatures are the same.
macro_rules! assign_to_fmi_sys_typedefs {
    ([]
     offered { $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)* }
     refused { $($refused:ident: $refused_typedef:ident = $why:literal $(/ $clocked_why:literal)? ($($refused_argument:ident: $refused_type:ty),*) -> $refused_return:ty;)* }
     clocked { $($clocked:ident: $clocked_typedef:ident = $clocked_handler:ident $unclocked_why:literal [$($clocked_mark:tt)*] ($($clocked_argument:ident: $clocked_type:ty),*) -> $clocked_return:ty;)* }) => {
        $(let _: fmi_sys::fmi3::$typedef = Some($name);)*
        $(let _: fmi_sys::fmi3::$refused_typedef = Some($refused);)*
        $(let _: fmi_sys::fmi3::$clocked_typedef = Some($clocked);)*
    };
}

/// The hand-written types give the exported functions exactly the standard's signatures.
#[test]
fn exported_signatures_match_fmi_sys() {
    fmi3_export::fmi3_functions!(assign_to_fmi_sys_typedefs);
}

macro_rules! names_and_typedefs {
    ([]
     offered { $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)* }
     refused { $($refused:ident: $refused_typedef:ident = $why:literal $(/ $clocked_why:literal)? ($($refused_argument:ident: $refused_type:ty),*) -> $refused_return:ty;)* }
     clocked { $($clocked:ident: $clocked_typedef:ident = $clocked_handler:ident $unclocked_why:literal [$($clocked_mark:tt)*] ($($clocked_argument:ident: $clocked_type:ty),*) -> $clocked_return:ty;)* }) => {
        [$((stringify!($name), stringify!($typedef)),)* $((stringify!($refused), stringify!($refused_typedef)),)* $((stringify!($clocked), stringify!($clocked_typedef))),*]
    };
}

/// The table holds the 75 functions of `fmi3Functions.h`, each once, with the typedef of
/// its own name (the signature check above then covers every one).
#[test]
fn the_table_holds_every_function_of_the_standard_once() {
    fmi2_testing::assert_function_table(&fmi3_export::fmi3_functions!(names_and_typedefs), 75);
}

/// The FMI 3.0 model description of the table: the token, one independent `time` whose
/// value reference no row has, each row as the element of its type with the FMI 2.0
/// value reference, Boolean starts as words, the Enumeration's declared type.
#[test]
fn the_model_description_is_the_tables_in_fmi_3() {
    let text = api().model_description_text();
    let document = roxmltree::Document::parse(&text).unwrap();
    let root = document.root_element();
    assert_eq!(
        (root.attribute("fmiVersion"), root.attribute("instantiationToken")),
        (Some("3.0"), Some(fmi2_export::guid::<Probe>().as_str()))
    );
    let cs = root.children().find(|n| n.has_tag_name("CoSimulation")).unwrap();
    assert_eq!(cs.attribute("modelIdentifier"), Some("Probe"));
    assert_eq!(cs.attribute("canGetAndSetFMUState"), Some("true"));
    let variables: Vec<_> = root
        .descendants()
        .find(|n| n.has_tag_name("ModelVariables"))
        .unwrap()
        .children()
        .filter(|n| n.is_element())
        .collect();
    let independent: Vec<_> = variables
        .iter()
        .filter(|n| n.attribute("causality") == Some("independent"))
        .collect();
    assert_eq!(independent.len(), 1);
    assert_eq!(
        (
            independent[0].tag_name().name(),
            independent[0].attribute("name"),
            independent[0].attribute("valueReference")
        ),
        ("Float64", Some("time"), Some("1000000"))
    );
    let rows: Vec<(&str, &str, &str, Option<&str>)> = variables[1..]
        .iter()
        .map(|n| {
            (
                n.tag_name().name(),
                n.attribute("name").unwrap(),
                n.attribute("valueReference").unwrap(),
                n.attribute("start"),
            )
        })
        .collect();
    assert_eq!(
        rows,
        [
            ("Int32", "steps", "0", None),
            ("Int32", "fail_at", "1", Some("-1")),
            ("Int32", "failure", "2", Some("1")),
            ("Float64", "period", "3", Some("1.0")),
            ("Enumeration", "mode", "4", Some("1")),
            ("Boolean", "flag", "5", Some("true")),
            ("Float64", "u", "6", Some("0.0")),
            ("Float64", "y", "7", None),
        ]
    );
    assert_eq!(variables[5].attribute("declaredType"), Some("ProbeMode"));
}

/// The FMI 3.0 description's Enumeration items and its model structure, dependencies as
/// value references.
#[test]
fn the_fmi_3_description_lists_the_items_and_the_structure() {
    let text = api().model_description_text();
    let document = roxmltree::Document::parse(&text).unwrap();
    let root = document.root_element();
    let items: Vec<_> = root
        .descendants()
        .filter(|n| n.has_tag_name("Item"))
        .map(|n| (n.attribute("name"), n.attribute("value")))
        .collect();
    assert_eq!(items, [(Some("single"), Some("1")), (Some("double"), Some("2"))]);
    let structure: Vec<_> = root
        .descendants()
        .find(|n| n.has_tag_name("ModelStructure"))
        .unwrap()
        .children()
        .filter(|n| n.is_element())
        .map(|n| {
            (
                n.tag_name().name(),
                n.attribute("valueReference").unwrap(),
                n.attribute("dependencies"),
            )
        })
        .collect();
    assert_eq!(
        structure,
        [
            ("Output", "0", Some("")),
            ("Output", "7", Some("")),
            ("InitialUnknown", "0", Some("")),
            ("InitialUnknown", "7", Some("4 6")),
        ]
    );
}

/// The FMI 3.0 random walk finds a panic: Probe's `fail_at`/`failure` parameters get random
/// values, and a step that panics answers fmi3Fatal, which the walk reports.
#[test]
fn random_call_sequences_report_a_panic_as_fatal() {
    let error = fmi3_testing::random_call_sequences(&api(), 7, 200, 300).expect_err("Probe panics somewhere");
    assert!(error.contains("fmi3Fatal"), "{error}");
}

/// The rest of the description as written: the default experiment, `time`'s unit (the
/// table's time unit, `s`, since a row uses it), a Real row's bounds written as reals and
/// an Integer's as integers, and a table's problems passed on from the FMI 2.0 checks.
#[test]
fn the_description_writes_the_experiment_the_time_unit_and_the_bounds_by_type() {
    let text = api().model_description_text();
    assert!(
        text.contains(r#"<DefaultExperiment startTime="0.0" stopTime="1.0" stepSize="0.1"/>"#),
        "{text}"
    );
    assert!(
        text.contains(r#"<Float64 name="time" valueReference="1000000" description="Simulation time" causality="independent" variability="continuous" unit="s"/>"#),
        "{text}"
    );
    let period = text.lines().find(|l| l.contains(r#"name="period""#)).unwrap();
    assert!(period.contains(r#"min="0.0""#), "{period}");
    let mode = text.lines().find(|l| l.contains(r#"name="mode""#)).unwrap();
    assert!(mode.contains(r#"min="1" max="2""#), "{mode}");
    assert_eq!(fmi3_export::table_problems(test_probe::VARIABLES), Vec::<String>::new());
    let undocumented = [test_probe::Var::real_parameter("gain", |m| &mut m.period, 1.0).unit("1")];
    assert_eq!(
        fmi3_export::table_problems(&undocumented),
        fmi2_export::table_problems(&undocumented),
        "the FMI 2.0 checks' findings"
    );
    assert!(!fmi3_export::table_problems(&undocumented).is_empty());
}

/// `time` has the unit `s` only where a row uses it (a unit must be declared in
/// `<UnitDefinitions>`): the Integrator's rows have `1` and `1/s`, not `s`.
#[test]
fn time_has_no_unit_where_no_row_uses_seconds() {
    let text = fmi3_export::model_description::<test_integrator::Integrator>();
    let time = text.lines().find(|l| l.contains(r#"name="time""#)).unwrap();
    assert!(!time.contains("unit="), "{time}");
    assert!(!text.contains(r#"<Unit name="s"/>"#), "{text}");
}

/// An Enumeration type used by two rows is declared once: the Feedthrough test FMU's
/// `choice_in` and `choice_out`.
#[test]
fn an_enumeration_type_of_two_rows_is_declared_once() {
    let text = fmi3_export::model_description::<test_feedthrough::Feedthrough>();
    assert_eq!(text.matches("<EnumerationType ").count(), 1, "{text}");
    assert_eq!(text.matches(r#"declaredType=""#).count(), 2, "{text}");
}

/// The documentation in FMI 3.0's words: the prose, the token's name and the FMI 3.0 type
/// names of the rows.
#[test]
fn the_documentation_speaks_fmi_3() {
    let html = fmi3_export::documentation::<Probe>("<p>the probe's prose</p>");
    assert!(html.contains("<p>the probe's prose</p>"), "{html}");
    assert!(html.contains("instantiationToken"), "{html}");
    assert!(
        html.contains("<td>Float64</td>") && html.contains("<td>Int32</td>"),
        "{html}"
    );
    assert!(!html.contains("<td>Real</td>") && !html.contains("guid"), "{html}");
}

/// Every status by the standard's name, for log messages.
#[test]
fn statuses_are_named_as_the_standard_names_them() {
    let names = [FMI3_OK, FMI3_WARNING, FMI3_DISCARD, FMI3_ERROR, FMI3_FATAL, 9].map(status_name);
    assert_eq!(
        names,
        [
            "fmi3OK",
            "fmi3Warning",
            "fmi3Discard",
            "fmi3Error",
            "fmi3Fatal",
            "unknown status"
        ]
    );
}
