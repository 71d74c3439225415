//! The writer and the reader agree: what is written reads back as the same value, and the
//! checked-in descriptions of the workspace's FMUs (which their crates' tests keep equal
//! to what the export layer generates) are reproduced byte for byte.

use fmi2_model_description::*;

fn checked_in(model_identifier: &str) -> String {
    let path = format!(
        "{}/../modelDescription/{model_identifier}.xml",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

#[test]
fn the_writer_reproduces_the_checked_in_descriptions_exactly() {
    for model_identifier in ["BalancingRobot", "PDController"] {
        let text = checked_in(model_identifier);
        let read = ModelDescription::parse(model_identifier, &text).unwrap();
        assert!(
            read.variables.len() > 10,
            "{model_identifier}: read only {:?}",
            read.variables
        );
        let written = read.to_xml();
        assert!(written == text, "{model_identifier}: the writer changed the text");
        assert_eq!(ModelDescription::parse(model_identifier, &written).unwrap(), read);
        for v in &read.variables {
            let calculated = v.effective_initial() == Some(Initial::Calculated);
            assert!(
                v.start.is_some() != calculated,
                "{model_identifier}.{}: FMI 2.0 wants a start value exactly when initial is not calculated",
                v.name
            );
        }
    }
}

#[test]
fn the_plants_description_reads_as_typed_values() {
    let read = ModelDescription::parse("BalancingRobot.xml", &checked_in("BalancingRobot")).unwrap();
    let motor = read.variable("motor_command").expect("motor_command");
    assert_eq!(
        (motor.causality, motor.variability, motor.var_type),
        (Causality::Input, Variability::Continuous, VarType::Real)
    );
    assert_eq!(read.unit_of(motor), Some("1"));
    let tilt = read.variable("theta").expect("theta");
    assert_eq!((tilt.causality, tilt.start.as_deref()), (Causality::Output, None));
    assert_eq!(tilt.effective_initial(), Some(Initial::Calculated));
    let index = 1 + read.variables.iter().position(|v| v.name == "theta").unwrap() as u32;
    let output = read.model_structure.outputs.iter().find(|u| u.index == index);
    assert_eq!(output.and_then(|u| u.dependencies.clone()), Some(vec![]));
    let initial = read.model_structure.initial_unknowns.iter().find(|u| u.index == index);
    let theta0 = 1 + read.variables.iter().position(|v| v.name == "theta0").unwrap() as u32;
    assert_eq!(initial.map(|u| u.dependencies.clone()), Some(Some(vec![theta0])));
    let cs = read.co_simulation.as_ref().expect("CoSimulation");
    assert!(cs.can_get_and_set_state && cs.can_not_use_memory_management_functions && !cs.needs_execution_tool);
    assert_eq!(read.log_categories[0].name, "logEvents");
    assert_eq!(read.default_experiment.and_then(|e| e.step_size), Some(0.001));
}

fn variable(name: &str, value_reference: u32, var_type: VarType) -> ScalarVariable {
    ScalarVariable::new(name, value_reference, var_type)
}

/// Every element and attribute the crate knows, and every word of every enum.
fn everything() -> ModelDescription {
    ModelDescription {
        fmi_version: "2.0".into(),
        model_name: "Everything".into(),
        guid: "{0000-1111}".into(),
        description: Some("uses every attribute".into()),
        generation_tool: Some("hand".into()),
        variable_naming_convention: Some("structured".into()),
        number_of_event_indicators: Some(2),
        model_exchange: Some(ModelExchange {
            model_identifier: "EverythingME".into(),
        }),
        co_simulation: Some(every_capability()),
        unit_definitions: vec![Unit { name: "m/s".into() }, Unit { name: "1".into() }],
        type_definitions: every_simple_type(),
        log_categories: vec![
            LogCategory {
                name: "logAll".into(),
                description: Some("everything".into()),
            },
            LogCategory {
                name: "logBare".into(),
                description: None,
            },
        ],
        default_experiment: Some(DefaultExperiment {
            start_time: Some(-1.0),
            stop_time: None,
            tolerance: Some(1e-6),
            step_size: Some(f64::INFINITY),
        }),
        variables: every_kind_of_variable(),
        model_structure: every_kind_of_unknown(),
        unsupported: Vec::new(),
        clocks: Vec::new(),
    }
}

/// One variable of each causality, variability, initial and type, with every attribute.
fn every_kind_of_variable() -> Vec<ScalarVariable> {
    vec![
        ScalarVariable {
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            initial: Some(Initial::Exact),
            description: Some("a \"quoted\" <gain> & more".into()),
            start: Some("1.5".into()),
            unit: Some("m/s".into()),
            min: Some("-INF".into()),
            max: Some("1e300".into()),
            ..variable("k", 0, VarType::Real)
        },
        ScalarVariable {
            causality: Causality::CalculatedParameter,
            variability: Variability::Tunable,
            initial: Some(Initial::Approx),
            declared_type: Some("Speed".into()),
            start: Some("0.0".into()),
            ..variable("k2", 1, VarType::Real)
        },
        ScalarVariable {
            causality: Causality::Input,
            variability: Variability::Discrete,
            start: Some("-3".into()),
            min: Some("-5".into()),
            max: Some("5".into()),
            ..variable("count", 2, VarType::Integer)
        },
        ScalarVariable {
            causality: Causality::Output,
            variability: Variability::Constant,
            initial: Some(Initial::Exact),
            start: Some("true".into()),
            ..variable("on", 3, VarType::Boolean)
        },
        ScalarVariable {
            initial: Some(Initial::Calculated),
            ..variable("label", 4, VarType::String)
        },
        ScalarVariable {
            causality: Causality::Output,
            variability: Variability::Discrete,
            declared_type: Some("Mode".into()),
            ..variable("mode", 5, VarType::Enumeration)
        },
        ScalarVariable {
            causality: Causality::Independent,
            description: Some("time".into()),
            ..variable("time", 6, VarType::Real)
        },
    ]
}

/// Every CoSimulation flag, each set to the value that is not its default.
fn every_capability() -> CoSimulationCaps {
    CoSimulationCaps {
        model_identifier: "Everything".into(),
        needs_execution_tool: true,
        can_handle_variable_step: true,
        can_interpolate_inputs: true,
        max_output_derivative_order: 2,
        can_run_asynchronously: true,
        can_be_instantiated_only_once: true,
        can_not_use_memory_management_functions: false,
        can_get_and_set_state: true,
        can_serialize_state: false,
        provides_directional_derivative: true,
    }
}

/// A Real type with a unit and an Enumeration type without, with items with and without
/// a description.
fn every_simple_type() -> Vec<SimpleType> {
    let item = |name: &str, value, description: Option<&str>| EnumerationItem {
        name: name.into(),
        value,
        description: description.map(Into::into),
    };
    vec![
        SimpleType {
            name: "Speed".into(),
            var_type: VarType::Real,
            unit: Some("m/s".into()),
            items: Vec::new(),
        },
        SimpleType {
            name: "Mode".into(),
            var_type: VarType::Enumeration,
            unit: None,
            items: vec![item("off", 1, Some("motor off & <idle>")), item("on", -2, None)],
        },
    ]
}

/// Outputs with empty and listed dependencies, a derivative without, an initial unknown.
fn every_kind_of_unknown() -> ModelStructure {
    ModelStructure {
        outputs: vec![
            Unknown {
                index: 4,
                dependencies: Some(vec![]),
            },
            Unknown {
                index: 6,
                dependencies: Some(vec![1, 3]),
            },
        ],
        derivatives: vec![Unknown {
            index: 7,
            dependencies: None,
        }],
        initial_unknowns: vec![Unknown {
            index: 6,
            dependencies: Some(vec![2]),
        }],
    }
}

#[test]
fn a_description_with_every_attribute_reads_back_as_written() {
    let original = everything();
    let xml = original.to_xml();
    assert_eq!(
        ModelDescription::parse("everything.xml", &xml).unwrap(),
        original,
        "{xml}"
    );
    for expected in [
        r#"<ModelExchange modelIdentifier="EverythingME"/>"#,
        r#"<CoSimulation modelIdentifier="Everything" needsExecutionTool="true" canHandleVariableCommunicationStepSize="true""#,
        r#"description="a &quot;quoted&quot; &lt;gain&gt; &amp; more""#,
        r#"causality="calculatedParameter" variability="tunable" initial="approx""#,
        r#"<Real declaredType="Speed" start="0.0"/>"#,
        r#"<Unknown index="6" dependencies="1 3"/>"#,
        r#"<DefaultExperiment startTime="-1.0" tolerance="1e-6" stepSize="INF"/>"#,
        r#"<Category name="logBare"/>"#,
        "<Enumeration>\n        <Item name=\"off\" value=\"1\" description=\"motor off &amp; &lt;idle&gt;\"/>\n        <Item name=\"on\" value=\"-2\"/>\n      </Enumeration>",
    ] {
        assert!(xml.contains(expected), "{expected} is not in\n{xml}");
    }
    let read = ModelDescription::parse("everything.xml", &xml).unwrap();
    assert_eq!(
        read.unit_of(&read.variables[1]),
        Some("m/s"),
        "through the declared type"
    );
    assert_eq!(read.unit_of(&read.variables[5]), None);
    let mode = read
        .declared_type_of(read.variable("mode").unwrap())
        .expect("the mode's type");
    assert_eq!((mode.name.as_str(), mode.items.len()), ("Mode", 2));
}

#[test]
fn missing_attributes_take_the_standards_defaults() {
    let text = r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="7"><Real/></ScalarVariable>
    <ScalarVariable name="p" valueReference="8" causality="parameter" variability="fixed"><Integer start="2"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
    let read = ModelDescription::parse("m.xml", text).unwrap();
    let x = &read.variables[0];
    assert_eq!(
        (x.causality, x.variability, x.initial),
        (Causality::Local, Variability::Continuous, None)
    );
    assert_eq!(x.effective_initial(), Some(Initial::Calculated));
    assert_eq!(read.variables[1].effective_initial(), Some(Initial::Exact));
    assert_eq!((x.description.as_deref(), read.description.as_deref()), (None, None));
    let cs = read.co_simulation.unwrap();
    assert!(!cs.can_handle_variable_step && cs.max_output_derivative_order == 0);
    assert!(read.model_exchange.is_none() && read.default_experiment.is_none());
    assert_eq!(read.model_structure, ModelStructure::default());
}

fn error(text: &str) -> String {
    ModelDescription::parse("bad.xml", text).unwrap_err().to_string()
}

#[test]
fn errors_name_the_file_the_culprit_and_the_position() {
    let wrap = |variables: &str| {
        format!(
            "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\">\n<ModelVariables>\n{variables}\n</ModelVariables></fmiModelDescription>"
        )
    };
    assert_eq!(
        error("<fmi2ModelDescription/>"),
        "bad.xml: the root element is not <fmiModelDescription> (line 1, column 1)"
    );
    assert_eq!(
        error(&wrap(
            r#"  <ScalarVariable valueReference="1"><Real/></ScalarVariable>"#
        )),
        "bad.xml: ScalarVariable without a name (line 3, column 3)"
    );
    assert_eq!(
        error(&wrap(
            r#"<ScalarVariable name="x" valueReference="-1"><Real/></ScalarVariable>"#
        )),
        "bad.xml: variable x: missing or bad valueReference (line 3, column 1)"
    );
    assert_eq!(
        error(&wrap(
            r#"<ScalarVariable name="x" valueReference="1"><Annotations/></ScalarVariable>"#
        )),
        "bad.xml: variable x has no type element (line 3, column 1)"
    );
    assert_eq!(
        error(&wrap(
            r#"<ScalarVariable name="x" valueReference="1"> <Float/></ScalarVariable>"#
        )),
        "bad.xml: variable x: unknown type <Float> (line 3, column 46)"
    );
    assert_eq!(
        error(&wrap(
            r#"<ScalarVariable name="x" valueReference="1" causality="Output"><Real/></ScalarVariable>"#
        )),
        "bad.xml: variable x: unknown causality \"Output\" (line 3, column 1)"
    );
    assert_eq!(
        error(&wrap(
            r#"<ScalarVariable name="x" valueReference="1" initial="guess"><Real/></ScalarVariable>"#
        )),
        "bad.xml: variable x: unknown initial \"guess\" (line 3, column 1)"
    );
    assert_eq!(
        error(
            "<fmiModelDescription><TypeDefinitions><SimpleType name=\"Mode\"><Enumeration>\n<Item name=\"pd\" value=\"one\"/></Enumeration></SimpleType></TypeDefinitions></fmiModelDescription>"
        ),
        "bad.xml: type Mode: an <Item> needs a name and a whole-number value (line 2, column 1)"
    );
    let structure = "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"g\"><ModelStructure><Outputs>\n<Unknown index=\"1\" dependencies=\"2 x\"/></Outputs></ModelStructure></fmiModelDescription>";
    assert_eq!(
        error(structure),
        "bad.xml: Outputs: the index and dependencies of an <Unknown> are whole numbers (line 2, column 1)"
    );
    assert_eq!(
        error("<fmiModelDescription>"),
        "bad.xml: the root node was opened but never closed (line 1, column 1)",
        "roxmltree's message, with its position"
    );
}
