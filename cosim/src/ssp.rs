//! SSP 1.0: a `.ssp` archive (SystemStructure.ssd + resources/*.fmu) or a bare `.ssd`,
//! turned into a [`SystemDescription`]. Supported: one flat `<ssd:System>` of FMU
//! components, component-to-component connections, parameter bindings with inline
//! `<ssv:ParameterSet>` values, and `<ssd:DefaultExperiment>`. SSP has no step size: the
//! default is 1 ms (`cosim run --step` overrides it).

use crate::description::{Algorithm, Base, ConnectionSpec, FmuSpec, SystemDescription, Value};
use crate::error::{Error, Result};
use fmi2_model_description::{at_node, parse_xml};
use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;
use std::sync::Arc;

pub const DEFAULT_STEP: f64 = 1e-3;

pub fn load_ssp(path: &Path) -> Result<SystemDescription> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| Error::File {
        file: name.clone(),
        message: e.to_string(),
    })?;
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(&bytes)).map_err(|e| Error::File {
        file: name.clone(),
        message: format!("not an SSP (zip) archive: {e}"),
    })?;
    let mut text = String::new();
    archive
        .by_name("SystemStructure.ssd")
        .map_err(|_| Error::File {
            file: name.clone(),
            message: "no SystemStructure.ssd inside".into(),
        })?
        .read_to_string(&mut text)?;
    drop(archive);
    parse_ssd(
        &format!("{name}!SystemStructure.ssd"),
        &text,
        Base::Archive {
            name,
            bytes: Arc::new(bytes),
        },
    )
}

pub fn load_ssd(path: &Path) -> Result<SystemDescription> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| Error::File {
        file: name.clone(),
        message: e.to_string(),
    })?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_ssd(&name, &text, Base::Dir(dir))
}

pub fn parse_ssd(file: &str, text: &str, base: Base) -> Result<SystemDescription> {
    let doc = parse_xml(file, text)?;
    let root = doc.root_element();
    if root.tag_name().name() != "SystemStructureDescription" {
        return Err(at_node(
            file,
            text,
            root,
            "the root element is not <ssd:SystemStructureDescription>",
        )
        .into());
    }
    let system = root
        .children()
        .find(|n| {
            n.has_tag_name(("http://ssp-standard.org/SSP1/SystemStructureDescription", "System"))
                || n.tag_name().name() == "System"
        })
        .ok_or_else(|| at_node(file, text, root, "no <ssd:System> element"))?;
    let mut fmus = Vec::new();
    if let Some(elements) = system.children().find(|n| n.tag_name().name() == "Elements") {
        for component in elements.children().filter(|n| n.is_element()) {
            if component.tag_name().name() != "Component" {
                return Err(at_node(
                    file,
                    text,
                    component,
                    format!(
                        "<{}> is not supported (only FMU components)",
                        component.tag_name().name()
                    ),
                )
                .into());
            }
            let name = component
                .attribute("name")
                .ok_or_else(|| at_node(file, text, component, "component without a name"))?;
            let source = component
                .attribute("source")
                .ok_or_else(|| at_node(file, text, component, format!("component {name} has no source")))?;
            if let Some(kind) = component
                .attribute("type")
                .filter(|k| *k != "application/x-fmu-sharedlibrary")
            {
                return Err(at_node(
                    file,
                    text,
                    component,
                    format!("component {name}: type {kind} is not an FMU"),
                )
                .into());
            }
            let mut parameters = BTreeMap::new();
            for binding in component
                .descendants()
                .filter(|n| n.tag_name().name() == "ParameterBinding")
            {
                let prefix = binding.attribute("prefix").unwrap_or("");
                match binding.attribute("source") {
                    Some(source) => {
                        let (name, ssv) = read_resource(&base, source)
                            .map_err(|message| at_node(file, text, binding, format!("component {name}: {message}")))?;
                        let doc = parse_xml(&name, &ssv)?;
                        read_parameters(&name, &ssv, doc.root_element(), prefix, &mut parameters)?;
                    }
                    None => read_parameters(file, text, binding, prefix, &mut parameters)?,
                }
            }
            fmus.push(FmuSpec {
                path: source.to_string(),
                name: name.to_string(),
                parameters,
                start: BTreeMap::new(),
                step_multiple: 1,
                logging: false,
            });
        }
    }
    let mut connections = Vec::new();
    if let Some(list) = system.children().find(|n| n.tag_name().name() == "Connections") {
        for c in list.children().filter(|n| n.tag_name().name() == "Connection") {
            let (Some(se), Some(sc), Some(ee), Some(ec)) = (
                c.attribute("startElement"),
                c.attribute("startConnector"),
                c.attribute("endElement"),
                c.attribute("endConnector"),
            ) else {
                return Err(at_node(
                    file,
                    text,
                    c,
                    "only connections between two components are supported (startElement and endElement)",
                )
                .into());
            };
            connections.push(ConnectionSpec::Pair {
                from: format!("{se}.{sc}"),
                to: format!("{ee}.{ec}"),
            });
        }
    }
    let experiment = root.children().find(|n| n.tag_name().name() == "DefaultExperiment");
    let time = |name: &str, default: f64| -> Result<f64> {
        match experiment.and_then(|e| e.attribute(name)) {
            None => Ok(default),
            Some(v) => v.parse().map_err(|_| {
                at_node(
                    file,
                    text,
                    experiment.unwrap(),
                    format!("{name} \"{v}\" is not a number"),
                )
                .into()
            }),
        }
    };
    Ok(SystemDescription {
        fmus,
        connections,
        signals: Vec::new(),
        input_csv: None,
        record: Vec::new(),
        start_time: time("startTime", 0.0)?,
        stop_time: time("stopTime", 1.0)?,
        step_size: DEFAULT_STEP,
        output_interval: None,
        algorithm: Algorithm::GaussSeidel,
        order: Vec::new(),
        base,
        plain_input_instance: None,
    })
}

/// Reads `<ssv:Parameter>` values below `node`; `prefix` is stripped from the names.
fn read_parameters(
    file: &str,
    text: &str,
    node: roxmltree::Node,
    prefix: &str,
    into: &mut BTreeMap<String, Value>,
) -> Result<()> {
    for parameter in node.descendants().filter(|n| n.tag_name().name() == "Parameter") {
        let pname = parameter
            .attribute("name")
            .ok_or_else(|| at_node(file, text, parameter, "parameter without a name"))?;
        let value_node = parameter
            .children()
            .find(|n| n.is_element())
            .ok_or_else(|| at_node(file, text, parameter, format!("parameter {pname} has no value")))?;
        let raw = value_node.attribute("value").unwrap_or("");
        let value = match value_node.tag_name().name() {
            "Boolean" => Value::Bool(raw == "true" || raw == "1"),
            "Real" | "Integer" | "Enumeration" => Value::Number(raw.parse().map_err(|_| {
                at_node(
                    file,
                    text,
                    value_node,
                    format!("parameter {pname}: \"{raw}\" is not a number"),
                )
            })?),
            other => {
                return Err(at_node(
                    file,
                    text,
                    value_node,
                    format!("parameter {pname}: type {other} is not supported"),
                )
                .into());
            }
        };
        into.insert(pname.strip_prefix(prefix).unwrap_or(pname).to_string(), value);
    }
    Ok(())
}

/// A text file named by the SSD: an entry of the archive, or a file beside the `.ssd`.
fn read_resource(base: &Base, source: &str) -> std::result::Result<(String, String), String> {
    match base {
        Base::Archive { name, bytes } => {
            let mut archive =
                zip::ZipArchive::new(std::io::Cursor::new(bytes.as_slice())).map_err(|e| e.to_string())?;
            let mut text = String::new();
            archive
                .by_name(source)
                .map_err(|_| format!("no {source} in {name}"))?
                .read_to_string(&mut text)
                .map_err(|e| format!("{name}!{source}: {e}"))?;
            Ok((format!("{name}!{source}"), text))
        }
        Base::Dir(dir) => {
            let path = dir.join(source);
            let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            Ok((path.display().to_string(), text))
        }
        Base::CurrentDir => std::fs::read_to_string(source)
            .map(|t| (source.to_string(), t))
            .map_err(|e| format!("{source}: {e}")),
    }
}
