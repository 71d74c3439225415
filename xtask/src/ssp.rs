//! `target/fmu/BalancingRobotSystem.ssp`: the robot closed loop as a standard SSP 1.0
//! archive, the one system file every tool reads (cosim, fmpy.ssp, OMSimulator, ...).
//!
//! The system is `systems/robot.json`, the one definition of the robot's wiring, read and
//! checked by the master's own stages (crate `system-description`): its instances in
//! order, its connections expanded (`"plant -> controller"`: the six sensors) and checked
//! against the packed FMUs' model descriptions, its start and stop time. The archive
//! holds `SystemStructure.ssd` and both FMUs under `resources/`. Each component declares a
//! connector for every output of its FMU (tools that record connectors, like fmpy.ssp,
//! then record all of them) and for every *connected* input only: fmpy 0.3.32's
//! `get_connections` wires an unconnected input connector to the source of the input
//! before it (a loop variable left over), which feeds `motor_command` into the plant's
//! `external_force` (docs/cross-tool.md).

use fmi2_model_description::{Causality, ModelDescription, ScalarVariable, escape};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use system_description::SystemDescription;
use system_description::connections::{Connection, InputSources, connect};
use system_description::names::{NamedInstance, Names, VariableId};

pub const SYSTEM_NAME: &str = "BalancingRobotSystem";

/// One component of the system: instance name, the packed FMU it instantiates, and that
/// FMU's model description.
struct Component {
    name: String,
    fmu: PathBuf,
    model: ModelDescription,
}

impl Component {
    fn model_identifier(&self) -> &str {
        self.model
            .co_simulation
            .as_ref()
            .map_or("", |cs| cs.model_identifier.as_str())
    }
}

/// The SSP type and kind of an input or output; `None` for any other variable.
fn connector(variable: &ScalarVariable) -> Option<(&'static str, &'static str)> {
    let kind = match variable.causality {
        Causality::Input => "input",
        Causality::Output => "output",
        _ => return None,
    };
    // SSP has no enumeration connectors of FMI's kind: they travel as Integer.
    Some((kind, variable.var_type.wire().name()))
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

/// The description's connections, expanded and checked against the components' models.
fn connections(description: &SystemDescription, components: &[Component]) -> Result<Vec<Connection>, String> {
    let names = Names::new(
        components
            .iter()
            .map(|component| NamedInstance {
                name: &component.name,
                fmu: component.model_identifier(),
                model: &component.model,
            })
            .collect(),
    )
    .map_err(|e| e.to_string())?;
    connect(&description.connections, &names, &mut InputSources::default()).map_err(|e| e.to_string())
}

/// The SystemStructure.ssd text for `components` wired by `links`.
fn system_structure(description: &SystemDescription, components: &[Component], links: &[Connection]) -> String {
    let variable = |id: VariableId| &components[id.instance].model.variables[id.index];
    let mut ssd = String::new();
    ssd.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    ssd.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" \
         name=\"{SYSTEM_NAME}\" generationTool=\"cargo xtask package\">\n"
    ));
    ssd.push_str(&format!(
        "  <ssd:System name=\"{SYSTEM_NAME}\" description=\"Self-balancing robot: plant and PD controller in closed loop\">\n"
    ));
    ssd.push_str("    <ssd:Elements>\n");
    for (instance, component) in components.iter().enumerate() {
        ssd.push_str(&format!(
            "      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">\n",
            escape(&component.name),
            escape(component.model_identifier())
        ));
        ssd.push_str("        <ssd:Connectors>\n");
        for (index, variable) in component.model.variables.iter().enumerate() {
            let Some((kind, ssc_type)) = connector(variable) else {
                continue;
            };
            let connected = links.iter().any(|link| link.to == VariableId { instance, index });
            if kind == "output" || connected {
                ssd.push_str(&format!(
                    "          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{ssc_type}/></ssd:Connector>\n",
                    escape(&variable.name)
                ));
            }
        }
        ssd.push_str("        </ssd:Connectors>\n");
        ssd.push_str("      </ssd:Component>\n");
    }
    ssd.push_str("    </ssd:Elements>\n");
    ssd.push_str("    <ssd:Connections>\n");
    for link in links {
        ssd.push_str(&format!(
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>\n",
            escape(&components[link.from.instance].name),
            escape(&variable(link.from).name),
            escape(&components[link.to.instance].name),
            escape(&variable(link.to).name)
        ));
    }
    ssd.push_str("    </ssd:Connections>\n");
    ssd.push_str("  </ssd:System>\n");
    ssd.push_str(&format!(
        "  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\"/>\n",
        description.start_time, description.stop_time
    ));
    ssd.push_str("</ssd:SystemStructureDescription>\n");
    ssd
}

/// The components of a system file, each with its packed FMU's model description;
/// `None` while one of the FMUs is not packed.
fn components(description: &SystemDescription) -> Result<Option<Vec<Component>>, String> {
    let mut components = Vec::new();
    for spec in &description.fmus {
        let fmu = description.resolve(&spec.path);
        if !fmu.is_file() {
            return Ok(None);
        }
        let text = read_model_description(&fmu)?;
        let model = ModelDescription::parse(&fmu.display().to_string(), &text).map_err(|e| e.to_string())?;
        components.push(Component {
            name: spec.name.clone(),
            fmu,
            model,
        });
    }
    Ok(Some(components))
}

/// Writes `<fmu_dir>/BalancingRobotSystem.ssp` for the system file `system` once its
/// packed FMUs exist; `None` while one is missing.
pub fn write_robot_system(system: &Path, fmu_dir: &Path) -> Result<Option<PathBuf>, String> {
    write_system(system, fmu_dir, None)
}

/// The same system over the FMI 3.0 FMUs of `fmi3_dir`, written there: the SSD is the FMI
/// 2.0 system's (the two versions' FMUs have the same variables, value references and
/// types, and SSP 1.0 names connector types as FMI 2.0 does), the archive holds the FMI 3.0
/// FMU of each component under the same name.
pub fn write_robot_system_fmi3(system: &Path, fmi3_dir: &Path) -> Result<Option<PathBuf>, String> {
    write_system(system, fmi3_dir, Some(fmi3_dir))
}

/// Writes `<out_dir>/BalancingRobotSystem.ssp`; each component's FMU comes from the system
/// file, or, with `fmus_from`, the FMU of the same file name there.
fn write_system(system: &Path, out_dir: &Path, fmus_from: Option<&Path>) -> Result<Option<PathBuf>, String> {
    let description = SystemDescription::from_json_file(system).map_err(|e| e.to_string())?;
    let Some(components) = components(&description)? else {
        return Ok(None);
    };
    let ssd = system_structure(&description, &components, &connections(&description, &components)?);
    let path = out_dir.join(format!("{SYSTEM_NAME}.ssp"));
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
    for component in &components {
        let fmu = match (fmus_from, component.fmu.file_name()) {
            (Some(dir), Some(name)) => dir.join(name),
            _ => component.fmu.clone(),
        };
        if !fmu.is_file() {
            return Ok(None);
        }
        let data = std::fs::read(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        zip.start_file(format!("resources/{}.fmu", component.model_identifier()), stored)
            .map_err(|e| e.to_string())?;
        zip.write_all(&data).map_err(io)?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(Some(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLANT: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="P" guid="{p}">
    <CoSimulation modelIdentifier="BalancingRobot"/><ModelVariables>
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

    const CONTROLLER: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="C" guid="{c}">
    <CoSimulation modelIdentifier="PDController"/><ModelVariables>
    <ScalarVariable name="ir" valueReference="0" causality="input" variability="discrete"><Integer start="0"/></ScalarVariable>
    <ScalarVariable name="motor_command" valueReference="7" causality="output" variability="continuous"><Real/></ScalarVariable>
    </ModelVariables></fmiModelDescription>"#;

    /// The SSD of the two models above wired as `connections` says.
    fn wired(plant: &str, connections_json: &str) -> Result<String, String> {
        let json = format!(
            r#"{{ "fmus": [{{ "path": "p.fmu", "name": "plant" }}, {{ "path": "c.fmu", "name": "controller" }}],
                 "connections": {connections_json}, "stop_time": 10.0, "step_size": 0.001 }}"#
        );
        let description = SystemDescription::from_json("robot.json", &json, system_description::Base::CurrentDir)
            .map_err(|e| e.to_string())?;
        let component = |name: &str, xml: &str| Component {
            name: name.into(),
            fmu: PathBuf::from(format!("{name}.fmu")),
            model: ModelDescription::parse("modelDescription.xml", xml).unwrap(),
        };
        let components = [component("plant", plant), component("controller", CONTROLLER)];
        let links = connections(&description, &components)?;
        Ok(system_structure(&description, &components, &links))
    }

    #[test]
    fn connectors_are_the_outputs_and_the_connected_inputs_in_order() {
        let ssd = wired(PLANT, r#"["plant -> controller", "controller -> plant"]"#).unwrap();
        let plant = &ssd[ssd.find("name=\"plant\"").unwrap()..ssd.find("name=\"controller\"").unwrap()];
        let connectors: Vec<&str> = plant
            .lines()
            .filter_map(|line| line.trim().strip_prefix("<ssd:Connector name=\""))
            .collect();
        assert_eq!(
            connectors,
            [
                "motor_command\" kind=\"input\"><ssc:Real/></ssd:Connector>",
                "ir\" kind=\"output\"><ssc:Integer/></ssd:Connector>",
                "fallen\" kind=\"output\"><ssc:Boolean/></ssd:Connector>"
            ]
        );
    }

    #[test]
    fn the_system_files_connections_are_written_as_expanded() {
        let ssd = wired(
            PLANT,
            r#"["plant -> controller", "controller.motor_command -> plant.motor_command"]"#,
        )
        .unwrap();
        assert!(ssd.contains(
            "<ssd:Connection startElement=\"plant\" startConnector=\"ir\" endElement=\"controller\" endConnector=\"ir\"/>"
        ));
        assert!(ssd.contains("<ssd:Connection startElement=\"controller\" startConnector=\"motor_command\" endElement=\"plant\" endConnector=\"motor_command\"/>"));
        assert_eq!(ssd.matches("<ssd:Connection ").count(), 2);
        assert!(ssd.contains("source=\"resources/BalancingRobot.fmu\""));
        assert!(ssd.contains("<ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"10.0\"/>"));
        // The plant's unconnected input has no connector (fmpy.ssp would miswire it).
        let plant_extra = PLANT.replace(
            "</ModelVariables>",
            "<ScalarVariable name=\"push\" valueReference=\"99\" causality=\"input\"><Real start=\"0\"/></ScalarVariable></ModelVariables>",
        );
        let ssd = wired(&plant_extra, r#"["plant -> controller", "controller -> plant"]"#).unwrap();
        assert!(!ssd.contains("\"push\""));
    }

    #[test]
    fn a_connection_the_models_refuse_is_an_error() {
        let error = wired(PLANT, r#"["plant.ir -> controller.motor_command"]"#).unwrap_err();
        assert!(error.contains("'controller.motor_command' is not an input"), "{error}");
    }
}
