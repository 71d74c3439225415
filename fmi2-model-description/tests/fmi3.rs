//! The FMI 3.0 reader: each mapping of the module's doc, on a description written as the
//! FMI 3.0 standard's examples write them (value references deliberately not positions).

use fmi2_model_description::{Causality, Initial, ModelDescription, Unknown, VarType, Variability};

const DESCRIPTION: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Sample" instantiationToken="{1234-abcd}" generationTool="hand">
  <CoSimulation modelIdentifier="Sample" canHandleVariableCommunicationStepSize="true"
      canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true"/>
  <UnitDefinitions><Unit name="m"><BaseUnit m="1"/></Unit></UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Length" unit="m"/>
    <Float32Type name="Small"/>
    <EnumerationType name="Mode">
      <Item name="off" value="1"/>
      <Item name="on" value="2" description="running"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories><Category name="logEvents" description="events"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.01"/>
  <ModelVariables>
    <Float64 name="time" valueReference="100" causality="independent" variability="continuous"/>
    <Float64 name="x" valueReference="7" causality="output" declaredType="Length" initial="exact" start="0.5">
      <Alias name="position" description="the same x"/>
    </Float64>
    <Int32 name="count" valueReference="3" causality="output"/>
    <Boolean name="on" valueReference="4" causality="parameter" variability="fixed" start="false"/>
    <String name="label" valueReference="5" causality="parameter" variability="fixed"><Start value="abc"/></String>
    <Enumeration name="mode" valueReference="6" causality="parameter" variability="tunable" declaredType="Mode" start="2"/>
    <Float32 name="f32" valueReference="8" causality="input" start="0"/>
    <Float64 name="u" valueReference="9" causality="input" start="0" description="the input" unit="m" min="-1" max="1.5"/>
    <Float64 name="vector" valueReference="10" causality="output"><Dimension start="3"/></Float64>
    <UInt64 name="n" valueReference="11" causality="structuralParameter" variability="fixed" start="3"/>
    <Int32 name="size" valueReference="12" causality="structuralParameter" variability="fixed" start="3"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7" dependencies="9 8"/>
    <Output valueReference="3"/>
    <Output valueReference="10" dependencies="9"/>
    <InitialUnknown valueReference="7" dependencies=""/>
  </ModelStructure>
</fmiModelDescription>
"#;

fn read() -> ModelDescription {
    ModelDescription::parse_fmi3("sample.xml", DESCRIPTION).expect("a valid FMI 3.0 description")
}

#[test]
fn the_root_and_the_co_simulation_flags_read_with_the_3_0_spellings() {
    let description = read();
    assert_eq!(description.fmi_version, "3.0");
    assert_eq!(description.guid, "{1234-abcd}", "the instantiation token");
    let cs = description.co_simulation.as_ref().expect("a CoSimulation element");
    assert_eq!(cs.model_identifier, "Sample");
    assert!(cs.can_get_and_set_state && cs.can_serialize_state && cs.provides_directional_derivative);
    assert!(cs.can_handle_variable_step);
    assert_eq!(description.default_experiment.and_then(|e| e.stop_time), Some(2.0));
    assert_eq!(description.unit_definitions[0].name, "m");
    assert_eq!(description.log_categories[0].name, "logEvents");
}

#[test]
fn exchanged_types_map_to_the_2_0_ones_with_their_attributes() {
    let description = read();
    let names: Vec<&str> = description.variables.iter().map(|v| v.name.as_str()).collect();
    assert_eq!(names, ["time", "x", "position", "count", "on", "label", "mode", "u"]);
    let x = description.variable("x").unwrap();
    assert_eq!(
        (x.var_type, x.value_reference, x.causality),
        (VarType::Real, 7, Causality::Output)
    );
    assert_eq!((x.start.as_deref(), x.initial), (Some("0.5"), Some(Initial::Exact)));
    assert_eq!(description.unit_of(x), Some("m"), "through the declared Float64Type");
    let alias = description.variable("position").unwrap();
    assert_eq!((alias.value_reference, alias.var_type), (7, VarType::Real));
    assert_eq!(alias.description.as_deref(), Some("the same x"));
    let count = description.variable("count").unwrap();
    assert_eq!(count.var_type, VarType::Integer);
    assert_eq!(
        count.variability,
        Variability::Discrete,
        "FMI 3.0: only Float variables default to continuous"
    );
    assert_eq!(description.variable("on").unwrap().start.as_deref(), Some("false"));
    assert_eq!(
        description.variable("label").unwrap().start.as_deref(),
        Some("abc"),
        "from <Start value>"
    );
    let mode = description.variable("mode").unwrap();
    assert_eq!(
        (mode.var_type, mode.variability),
        (VarType::Enumeration, Variability::Tunable)
    );
    let items = &description.declared_type_of(mode).unwrap().items;
    assert_eq!((items[1].name.as_str(), items[1].value), ("on", 2));
    assert_eq!(description.variable("time").unwrap().causality, Causality::Independent);
    let u = description.variable("u").unwrap();
    assert_eq!(
        (
            u.description.as_deref(),
            u.unit.as_deref(),
            u.min.as_deref(),
            u.max.as_deref()
        ),
        (Some("the input"), Some("m"), Some("-1"), Some("1.5")),
        "a row's own attributes, as FMI 2.0 reads them from <Real>"
    );
}

#[test]
fn variables_the_master_cannot_exchange_are_kept_with_the_reason() {
    let description = read();
    let unsupported: Vec<(&str, &str)> = description
        .unsupported
        .iter()
        .map(|v| (v.name.as_str(), v.kind.as_str()))
        .collect();
    assert_eq!(
        unsupported,
        [
            ("f32", "a Float32 variable"),
            ("vector", "an array of Float64"),
            ("n", "a UInt64 variable"),
            (
                "size",
                "a structural parameter (set in Configuration Mode, which cosim does not use)"
            ),
        ]
    );
    assert_eq!(
        description.missing_variable("f32"),
        "has variable 'f32', a Float32 variable, which cosim does not support (it exchanges scalar Float64, Int32, Boolean and Enumeration variables)"
    );
    assert_eq!(description.missing_variable("nothing"), "has no variable 'nothing'");
    assert!(
        description.type_definitions.iter().all(|t| t.name != "Small"),
        "a Float32Type is left out"
    );
}

#[test]
fn the_structure_is_given_by_index_as_in_2_0_without_what_was_left_out() {
    let structure = read().model_structure;
    // x is the 2nd variable, count the 4th, u the 8th; f32 and vector are not variables.
    assert_eq!(
        structure.outputs,
        [
            Unknown {
                index: 2,
                dependencies: Some(vec![8])
            },
            Unknown {
                index: 4,
                dependencies: None
            },
        ]
    );
    assert_eq!(
        structure.initial_unknowns,
        [Unknown {
            index: 2,
            dependencies: Some(vec![])
        }]
    );
}

#[test]
fn errors_say_where_the_file_is_wrong() {
    let broken = DESCRIPTION.replace(
        r#"name="count" valueReference="3""#,
        r#"name="count" valueReference="three""#,
    );
    let error = ModelDescription::parse_fmi3("sample.xml", &broken).unwrap_err();
    assert_eq!(error.message, "variable count: missing or bad valueReference");
    assert_eq!((error.file.as_str(), error.line), ("sample.xml", 21));
    let bad_causality = DESCRIPTION.replace(
        r#"name="u" valueReference="9" causality="input""#,
        r#"name="u" valueReference="9" causality="sideways""#,
    );
    let error = ModelDescription::parse_fmi3("sample.xml", &bad_causality).unwrap_err();
    assert_eq!(error.message, "variable u: unknown causality \"sideways\"");
}

/// `<Clock>`s: each with its attributes as written and the variables whose `clocks`
/// attribute names it (a variable may name several); a clock stays out of the exchanged
/// variables, named when referred to.
#[test]
fn clocks_read_with_the_variables_they_clock() {
    let text = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Clocked" instantiationToken="{t}">
  <CoSimulation modelIdentifier="Clocked" hasEventMode="true"/>
  <ModelVariables>
    <Int32 name="in" valueReference="1" causality="input" variability="discrete" clocks="20" start="0"/>
    <Float64 name="out" valueReference="2" causality="output" variability="discrete" clocks="21 20"/>
    <Float64 name="free" valueReference="3" causality="output"/>
    <Clock name="fast" valueReference="20" causality="input" intervalVariability="constant" intervalDecimal="0.01" shiftDecimal="0.005"/>
    <Clock name="slow" valueReference="21" causality="input" intervalVariability="fixed"/>
    <Clock name="bad" valueReference="22" causality="input" intervalVariability="constant" intervalDecimal="soon"/>
  </ModelVariables>
</fmiModelDescription>
"#;
    let error = ModelDescription::parse_fmi3("clocked.xml", text)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("clock bad: intervalDecimal \"soon\" is not a number"),
        "{error}"
    );
    let description = ModelDescription::parse_fmi3("clocked.xml", &text.replace("\"soon\"", "\"1\"")).unwrap();
    type Read<'a> = (&'a str, u32, &'a str, Option<f64>, Option<f64>, &'a [u32]);
    let clocks: Vec<Read> = description
        .clocks
        .iter()
        .map(|c| {
            assert_eq!(c.causality, Causality::Input);
            (
                c.name.as_str(),
                c.value_reference,
                c.interval_variability.as_str(),
                c.interval,
                c.shift,
                &c.clocked[..],
            )
        })
        .collect();
    assert_eq!(
        clocks,
        [
            ("fast", 20, "constant", Some(0.01), Some(0.005), &[1, 2][..]),
            ("slow", 21, "fixed", None, None, &[2][..]),
            ("bad", 22, "constant", Some(1.0), None, &[][..]),
        ]
    );
    assert!(description.variables.iter().all(|v| v.name != "fast"));
    assert!(
        description
            .unsupported
            .iter()
            .any(|v| v.name == "fast" && v.kind == "a Clock variable")
    );
}
