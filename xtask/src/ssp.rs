//! `target/fmu/BalancingRobotSystem.ssp`: the robot closed loop as a standard SSP 1.0
//! archive, the one system file every tool reads (cosim, fmpy.ssp, OMSimulator, ...).
//!
//! The archive holds `SystemStructure.ssd` and both FMUs under `resources/`. Every output
//! is connected to the other component's input of the same name, which gives the default
//! system of `cosim run`: the six sensor outputs of the plant into the controller,
//! `motor_command` back. Each component declares a connector for every output of its FMU
//! (tools that record connectors, like fmpy.ssp, then record all of them) and for every
//! *connected* input only: fmpy 0.3.32's `get_connections` wires an unconnected input
//! connector to the source of the input before it (a loop variable left over), which
//! feeds `motor_command` into the plant's `external_force` (docs/cross-tool.md).

use fmi2_model_description::{Causality, ModelDescription, ScalarVariable, escape};
use std::io::{Read, Write};
use std::path::Path;

/// One component of the system: instance name and the packed FMU it instantiates.
pub struct Component<'a> {
    pub name: &'a str,
    pub model_identifier: &'a str,
}

/// The closed loop: plant first (the stepping order of every tool that follows the SSD's
/// element order), then the controller.
pub const ROBOT: [Component<'static>; 2] = [
    Component {
        name: "plant",
        model_identifier: "BalancingRobot",
    },
    Component {
        name: "controller",
        model_identifier: "PDController",
    },
];

pub const SYSTEM_NAME: &str = "BalancingRobotSystem";

/// A connector: an input or output of an FMU with its SSP type.
#[derive(Debug, PartialEq)]
struct Connector {
    name: String,
    kind: &'static str,
    ssc_type: &'static str,
}

/// The inputs and outputs of a model description in declaration order, read with the
/// project's one model-description reader.
fn connectors(model_description: &str) -> Result<Vec<Connector>, String> {
    let parsed = ModelDescription::parse("modelDescription.xml", model_description).map_err(|e| e.to_string())?;
    let connector = |v: &ScalarVariable| {
        let kind = match v.causality {
            Causality::Input => "input",
            Causality::Output => "output",
            _ => return None,
        };
        Some(Connector {
            name: v.name.clone(),
            kind,
            // SSP has no enumeration connectors of FMI's kind: they travel as Integer.
            ssc_type: v.var_type.wire().name(),
        })
    };
    Ok(parsed.variables.iter().filter_map(connector).collect())
}

fn read_model_description(fmu: &Path) -> Result<String, String> {
    let file = std::fs::File::open(fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut archive = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", fmu.display()))?;
    let mut entry = archive
        .by_name("modelDescription.xml")
        .map_err(|e| format!("{}: no modelDescription.xml: {e}", fmu.display()))?;
    let mut text = String::new();
    entry
        .read_to_string(&mut text)
        .map_err(|e| format!("{}: {e}", fmu.display()))?;
    Ok(text)
}

/// Every output of one component to the same-named input (of the same type) of another:
/// (from component, to component, connector name).
fn connections<'c>(components: &'c [(&Component, Vec<Connector>)]) -> Vec<(usize, usize, &'c str)> {
    let mut out = Vec::new();
    for (a, (_, from_connectors)) in components.iter().enumerate() {
        for (b, (_, to_connectors)) in components.iter().enumerate() {
            if a == b {
                continue;
            }
            for output in from_connectors.iter().filter(|c| c.kind == "output") {
                if to_connectors
                    .iter()
                    .any(|c| c.kind == "input" && c.name == output.name && c.ssc_type == output.ssc_type)
                {
                    out.push((a, b, output.name.as_str()));
                }
            }
        }
    }
    out
}

/// The SystemStructure.ssd text for `components` with their inputs and outputs.
fn system_structure(components: &[(&Component, Vec<Connector>)]) -> String {
    let links = connections(components);
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" \
         name=\"{SYSTEM_NAME}\" generationTool=\"cargo xtask package\">\n"
    ));
    x.push_str(&format!(
        "  <ssd:System name=\"{SYSTEM_NAME}\" description=\"Self-balancing robot: plant and PD controller in closed loop\">\n"
    ));
    x.push_str("    <ssd:Elements>\n");
    for (i, (component, connectors)) in components.iter().enumerate() {
        x.push_str(&format!(
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">\n",
            escape(component.name),
            escape(component.model_identifier)
        ));
        x.push_str("        <ssd:Connectors>\n");
        let connected = |c: &Connector| c.kind == "output" || links.iter().any(|l| l.1 == i && l.2 == c.name);
        for c in connectors.iter().filter(|c| connected(c)) {
            x.push_str(&format!(
                "          <ssd:Connector name=\"{}\" kind=\"{}\"><ssc:{}/></ssd:Connector>\n",
                escape(&c.name),
                c.kind,
                c.ssc_type
            ));
        }
        x.push_str("        </ssd:Connectors>\n");
        x.push_str("      </ssd:Component>\n");
    }
    x.push_str("    </ssd:Elements>\n");
    x.push_str("    <ssd:Connections>\n");
    for (from, to, name) in &links {
        x.push_str(&format!(
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{name}\" endElement=\"{}\" endConnector=\"{name}\"/>\n",
            escape(components[*from].0.name),
            escape(components[*to].0.name),
            name = escape(name)
        ));
    }
    x.push_str("    </ssd:Connections>\n");
    x.push_str("  </ssd:System>\n");
    x.push_str("  <ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"10.0\"/>\n");
    x.push_str("</ssd:SystemStructureDescription>\n");
    x
}

/// Writes `<fmu_dir>/BalancingRobotSystem.ssp` from the packed FMUs in `fmu_dir`.
pub fn write_robot_system(fmu_dir: &Path) -> Result<std::path::PathBuf, String> {
    let mut parts = Vec::new();
    let mut binaries = Vec::new();
    for component in &ROBOT {
        let fmu = fmu_dir.join(format!("{}.fmu", component.model_identifier));
        let model_description = read_model_description(&fmu)?;
        parts.push((component, connectors(&model_description)?));
        binaries.push((
            component,
            std::fs::read(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?,
        ));
    }
    let ssd = system_structure(&parts);
    let path = fmu_dir.join(format!("{SYSTEM_NAME}.ssp"));
    let io = |e: std::io::Error| format!("writing {}: {e}", path.display());
    let mut zip = zip::ZipWriter::new(std::fs::File::create(&path).map_err(io)?);
    let deflated = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    // The FMUs are zip archives already: stored as they are.
    let stored = deflated.compression_method(zip::CompressionMethod::Stored);
    zip.start_file("SystemStructure.ssd", deflated)
        .map_err(|e| e.to_string())?;
    zip.write_all(ssd.as_bytes()).map_err(io)?;
    for (component, data) in binaries {
        zip.start_file(format!("resources/{}.fmu", component.model_identifier), stored)
            .map_err(|e| e.to_string())?;
        zip.write_all(&data).map_err(io)?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLANT: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="P" guid="{p}"><ModelVariables>
    <ScalarVariable name="motor_command" valueReference="0" causality="input" variability="continuous" description="a &lt; b">
      <Real start="0.0" unit="1"/>
    </ScalarVariable>
    <ScalarVariable name="ir" valueReference="3" causality="output" variability="discrete">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="fallen" valueReference="13" causality="output" variability="discrete">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="m" valueReference="17" causality="parameter" variability="fixed">
      <Real start="0.2"/>
    </ScalarVariable>
    </ModelVariables></fmiModelDescription>"#;

    const CONTROLLER: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="C" guid="{c}"><ModelVariables>
    <ScalarVariable name="ir" valueReference="0" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="motor_command" valueReference="7" causality="output" variability="continuous"><Real/></ScalarVariable>
    </ModelVariables></fmiModelDescription>"#;

    #[test]
    fn connectors_are_the_inputs_and_outputs_in_order() {
        let found = connectors(PLANT).unwrap();
        let names: Vec<_> = found.iter().map(|c| (c.name.as_str(), c.kind, c.ssc_type)).collect();
        assert_eq!(
            names,
            [
                ("motor_command", "input", "Real"),
                ("ir", "output", "Integer"),
                ("fallen", "output", "Boolean")
            ]
        );
    }

    #[test]
    fn outputs_connect_to_same_named_inputs_both_ways() {
        let ssd = system_structure(&[
            (&ROBOT[0], connectors(PLANT).unwrap()),
            (&ROBOT[1], connectors(CONTROLLER).unwrap()),
        ]);
        assert!(ssd.contains(
            "<ssd:Connection startElement=\"plant\" startConnector=\"ir\" endElement=\"controller\" endConnector=\"ir\"/>"
        ));
        assert!(ssd.contains("<ssd:Connection startElement=\"controller\" startConnector=\"motor_command\" endElement=\"plant\" endConnector=\"motor_command\"/>"));
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 2);
        assert!(ssd.contains("source=\"resources/BalancingRobot.fmu\""));
        assert!(ssd.contains("<ssd:Connector name=\"fallen\" kind=\"output\"><ssc:Boolean/></ssd:Connector>"));
        // The plant's unconnected input has no connector (fmpy.ssp would miswire it).
        let plant_extra = PLANT.replace(
            "</ModelVariables>",
            "<ScalarVariable name=\"push\" valueReference=\"99\" causality=\"input\"><Real start=\"0\"/></ScalarVariable></ModelVariables>",
        );
        let ssd = system_structure(&[
            (&ROBOT[0], connectors(&plant_extra).unwrap()),
            (&ROBOT[1], connectors(CONTROLLER).unwrap()),
        ]);
        assert!(!ssd.contains("\"push\""));
        assert!(ssd.contains("<ssd:Connector name=\"motor_command\" kind=\"input\"><ssc:Real/></ssd:Connector>"));
        assert!(ssd.contains("<ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"10.0\"/>"));
    }
}
