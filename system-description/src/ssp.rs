//! SSP 1.0: a `.ssp` archive (SystemStructure.ssd + resources/*.fmu) or a bare `.ssd`,
//! turned into a [`SystemDescription`]. Supported: one flat `<ssd:System>` of FMU
//! components, component-to-component connections, parameter bindings with inline
//! `<ssv:ParameterSet>` values, and `<ssd:DefaultExperiment>`. SSP has no step size: the
//! default is 1 ms (`cosim run --step` overrides it).

use crate::error::{Error, Result, file_error};
use crate::read::{Cap, PARAMETER_FILE, SSD, SSP_FILE, read_bytes_capped, read_capped, read_entry_capped};
use crate::{Algorithm, Base, ConnectionSpec, FmuSpec, SystemDescription, Value};
use fmi2_model_description::{at_node, parse_xml};
use std::collections::BTreeMap;
use std::io::{Cursor, Read};
use std::path::Path;
use std::sync::Arc;

pub const DEFAULT_STEP: f64 = 1e-3;

/// An SSP archive, read from disk and its zip directory parsed once; the SSD, the
/// parameter files and the FMUs are read out of it. Cloning shares the bytes.
#[derive(Clone, Debug)]
pub struct SspArchive {
    /// The archive's path, for messages.
    name: String,
    zip: zip::ZipArchive<Cursor<Arc<[u8]>>>,
}

impl SspArchive {
    pub fn open(path: &Path) -> Result<SspArchive> {
        let name = path.display().to_string();
        let bytes = read_bytes_capped(path, SSP_FILE)?;
        let zip = zip::ZipArchive::new(Cursor::new(Arc::from(bytes)))
            .map_err(|e| file_error(&name, format!("not an SSP (zip) archive: {e}")))?;
        Ok(SspArchive { name, zip })
    }

    /// Reads one entry with `read`; `None` when there is no such entry.
    fn read<T>(
        &self,
        entry: &str,
        read: impl FnOnce(&mut dyn Read) -> std::io::Result<T>,
    ) -> Option<std::io::Result<T>> {
        // A clone shares the parsed directory and the bytes; it only has its own cursor.
        let mut zip = self.zip.clone();
        let mut file = zip.by_name(entry).ok()?;
        Some(read(&mut file))
    }

    /// The text of an entry within `cap`; `None` when there is no such entry.
    fn read_text(&self, entry: &str, cap: Cap) -> Option<std::result::Result<String, String>> {
        let mut zip = self.zip.clone();
        let mut file = zip.by_name(entry).ok()?;
        Some(read_entry_capped(&mut file, cap))
    }

    /// The text of a file the SSD names (a parameter file); errors say which is missing.
    fn resource(&self, entry: &str) -> std::result::Result<String, String> {
        self.read_text(entry, PARAMETER_FILE)
            .ok_or_else(|| format!("no {entry} in {}", self.name))?
            .map_err(|e| format!("{}!{entry}: {e}", self.name))
    }

    /// The bytes of an entry (an FMU), and its name `archive!entry` for messages.
    pub fn file(&self, entry: &str, max_bytes: u64) -> Result<(String, Vec<u8>)> {
        let data = self
            .read(entry, |file| {
                let mut data = Vec::new();
                file.take(max_bytes.saturating_add(1))
                    .read_to_end(&mut data)
                    .map(|_| data)
            })
            .ok_or_else(|| file_error(&self.name, format!("no {entry} inside")))??;
        if data.len() as u64 > max_bytes {
            return Err(file_error(
                &self.name,
                format!("entry '{entry}' unpacks to more than {max_bytes} bytes (the limit per entry)"),
            ));
        }
        Ok((format!("{}!{entry}", self.name), data))
    }
}

pub fn load_ssp(path: &Path) -> Result<SystemDescription> {
    let archive = SspArchive::open(path)?;
    let text = archive
        .read_text("SystemStructure.ssd", SSD)
        .ok_or_else(|| file_error(&archive.name, "no SystemStructure.ssd inside"))?
        .map_err(|e| file_error(format!("{}!SystemStructure.ssd", archive.name), e))?;
    parse_ssd(
        &format!("{}!SystemStructure.ssd", archive.name),
        &text,
        Base::Archive(archive),
    )
}

pub fn load_ssd(path: &Path) -> Result<SystemDescription> {
    let text = read_capped(path, SSD)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    parse_ssd(&path.display().to_string(), &text, Base::Dir(dir))
}

pub fn parse_ssd(file: &str, text: &str, base: Base) -> Result<SystemDescription> {
    let doc = parse_xml(file, text)?;
    let root = doc.root_element();
    let ssd = XmlText { file, text };
    if root.tag_name().name() != "SystemStructureDescription" {
        return Err(ssd.error(root, "the root element is not <ssd:SystemStructureDescription>"));
    }
    let system = root
        .children()
        .find(|n| n.tag_name().name() == "System")
        .ok_or_else(|| ssd.error(root, "no <ssd:System> element"))?;
    let child = |name: &str| system.children().find(|n| n.tag_name().name() == name);
    let fmus = match child("Elements") {
        Some(elements) => elements
            .children()
            .filter(|n| n.is_element())
            .map(|component| ssd.component(component, &base))
            .collect::<Result<_>>()?,
        None => Vec::new(),
    };
    let connections = match child("Connections") {
        Some(list) => list
            .children()
            .filter(|n| n.tag_name().name() == "Connection")
            .map(|connection| ssd.connection(connection))
            .collect::<Result<_>>()?,
        None => Vec::new(),
    };
    let experiment = root.children().find(|n| n.tag_name().name() == "DefaultExperiment");
    Ok(SystemDescription {
        fmus,
        connections,
        signals: Vec::new(),
        input_csv: None,
        record: Vec::new(),
        start_time: ssd.time(experiment, "startTime", 0.0)?,
        stop_time: ssd.time(experiment, "stopTime", 1.0)?,
        step_size: DEFAULT_STEP,
        output_interval: None,
        parameter_files: Vec::new(),
        algorithm: Algorithm::GaussSeidel,
        order: Vec::new(),
        initial_exchange: true,
        base,
        plain_input_instance: None,
    })
}

/// An SSD or SSV file being read, for errors that point into it.
struct XmlText<'a> {
    file: &'a str,
    text: &'a str,
}

impl XmlText<'_> {
    fn error(&self, node: roxmltree::Node, message: impl Into<String>) -> Error {
        at_node(self.file, self.text, node, message).into()
    }

    /// One `<ssd:Component>` as an instance, with its parameter bindings.
    fn component(&self, component: roxmltree::Node, base: &Base) -> Result<FmuSpec> {
        let tag = component.tag_name().name();
        if tag != "Component" {
            return Err(self.error(component, format!("<{tag}> is not supported (only FMU components)")));
        }
        let name = component
            .attribute("name")
            .ok_or_else(|| self.error(component, "component without a name"))?;
        let source = component
            .attribute("source")
            .ok_or_else(|| self.error(component, format!("component {name} has no source")))?;
        if let Some(kind) = component
            .attribute("type")
            .filter(|k| *k != "application/x-fmu-sharedlibrary")
        {
            return Err(self.error(component, format!("component {name}: type {kind} is not an FMU")));
        }
        let mut parameters = BTreeMap::new();
        for binding in component
            .descendants()
            .filter(|n| n.tag_name().name() == "ParameterBinding")
        {
            let prefix = binding.attribute("prefix").unwrap_or("");
            match binding.attribute("source") {
                Some(source) => {
                    let (file, ssv) = read_resource(base, source)
                        .map_err(|message| self.error(binding, format!("component {name}: {message}")))?;
                    let doc = parse_xml(&file, &ssv)?;
                    let ssv = XmlText {
                        file: &file,
                        text: &ssv,
                    };
                    ssv.parameters(doc.root_element(), prefix, &mut parameters)?;
                }
                None => self.parameters(binding, prefix, &mut parameters)?,
            }
        }
        Ok(FmuSpec {
            path: source.to_string(),
            name: name.to_string(),
            parameters,
            start: BTreeMap::new(),
            step_multiple: 1,
            logging: false,
        })
    }

    /// Reads `<ssv:Parameter>` values below `node`; `prefix` is stripped from the names.
    fn parameters(&self, node: roxmltree::Node, prefix: &str, into: &mut BTreeMap<String, Value>) -> Result<()> {
        for parameter in node.descendants().filter(|n| n.tag_name().name() == "Parameter") {
            let name = parameter
                .attribute("name")
                .ok_or_else(|| self.error(parameter, "parameter without a name"))?;
            let value_node = parameter
                .children()
                .find(|n| n.is_element())
                .ok_or_else(|| self.error(parameter, format!("parameter {name} has no value")))?;
            let raw = value_node.attribute("value").unwrap_or("");
            let value = match value_node.tag_name().name() {
                "Boolean" => Value::Bool(raw == "true" || raw == "1"),
                "Real" | "Integer" | "Enumeration" => Value::Number(
                    raw.parse()
                        .map_err(|_| self.error(value_node, format!("parameter {name}: \"{raw}\" is not a number")))?,
                ),
                other => {
                    return Err(self.error(value_node, format!("parameter {name}: type {other} is not supported")));
                }
            };
            into.insert(name.strip_prefix(prefix).unwrap_or(name).to_string(), value);
        }
        Ok(())
    }

    /// One `<ssd:Connection>` between two components.
    fn connection(&self, connection: roxmltree::Node) -> Result<ConnectionSpec> {
        let (Some(start_element), Some(start_connector), Some(end_element), Some(end_connector)) = (
            connection.attribute("startElement"),
            connection.attribute("startConnector"),
            connection.attribute("endElement"),
            connection.attribute("endConnector"),
        ) else {
            return Err(self.error(
                connection,
                "only connections between two components are supported (startElement and endElement)",
            ));
        };
        Ok(ConnectionSpec::Pair {
            from: format!("{start_element}.{start_connector}"),
            to: format!("{end_element}.{end_connector}"),
        })
    }

    /// A time attribute of `<ssd:DefaultExperiment>`, or `default` without one.
    fn time(&self, experiment: Option<roxmltree::Node>, name: &str, default: f64) -> Result<f64> {
        let Some((node, value)) = experiment.and_then(|e| Some((e, e.attribute(name)?))) else {
            return Ok(default);
        };
        value
            .parse()
            .map_err(|_| self.error(node, format!("{name} \"{value}\" is not a number")))
    }
}

/// A text file named by the SSD: an entry of the archive, or a file beside the `.ssd`.
fn read_resource(base: &Base, source: &str) -> std::result::Result<(String, String), String> {
    match base {
        Base::Archive(archive) => Ok((format!("{}!{source}", archive.name), archive.resource(source)?)),
        Base::Dir(dir) => {
            let path = dir.join(source);
            let text = read_capped(&path, PARAMETER_FILE).map_err(|e| e.to_string())?;
            Ok((path.display().to_string(), text))
        }
        Base::CurrentDir => read_capped(Path::new(source), PARAMETER_FILE)
            .map(|t| (source.to_string(), t))
            .map_err(|e| e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_models::write_zip;

    // Test data: every SSD repeats the format's skeleton, so the duplicate scan pairs this one with tests/master_cli.rs's.
    const SSD: &str = r#"<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="s">
  <ssd:System name="s">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/a.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding source="resources/a.ssv" prefix="a."/></ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/b.fmu"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.5" stopTime="2"/>
</ssd:SystemStructureDescription>"#;

    const SSV: &str = r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="p">
  <ssv:Parameters>
    <ssv:Parameter name="a.k"><ssv:Real value="2.5"/></ssv:Parameter>
    <ssv:Parameter name="a.on"><ssv:Boolean value="true"/></ssv:Parameter>
    <ssv:Parameter name="a.off"><ssv:Boolean value="false"/></ssv:Parameter>
    <ssv:Parameter name="a.one"><ssv:Boolean value="1"/></ssv:Parameter>
    <ssv:Parameter name="a.zero"><ssv:Boolean value="0"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#;

    #[test]
    fn an_archive_is_read_once_and_everything_comes_out_of_it() {
        let dir = std::env::temp_dir().join(format!("system-description-ssp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("s.ssp");
        write_zip(
            &path,
            &[
                ("SystemStructure.ssd", SSD.as_bytes()),
                ("resources/a.ssv", SSV.as_bytes()),
                ("resources/a.fmu", b"not really an FMU"),
            ],
        );
        // `.ssp` is read as an archive by its extension.
        let description = SystemDescription::load(&path).unwrap();
        // The archive's bytes were read at load: the file is no longer needed.
        std::fs::remove_dir_all(&dir).unwrap();
        let names: Vec<&str> = description.fmus.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(description.fmus[0].parameters["k"], Value::Number(2.5));
        // xs:boolean, as SSP's Boolean: "true" and "1" are true, "false" and "0" false.
        let booleans: Vec<&Value> = ["on", "off", "one", "zero"]
            .iter()
            .map(|name| &description.fmus[0].parameters[*name])
            .collect();
        assert_eq!(
            booleans,
            [
                &Value::Bool(true),
                &Value::Bool(false),
                &Value::Bool(true),
                &Value::Bool(false)
            ]
        );
        assert_eq!(
            description.connections[0].ends().unwrap(),
            ("a.y".to_string(), "b.u".to_string())
        );
        assert_eq!((description.start_time, description.stop_time), (0.5, 2.0));
        let Base::Archive(archive) = &description.base else {
            panic!("an SSP's files live in its archive");
        };
        let (name, bytes) = archive.file("resources/a.fmu", 1 << 20).unwrap();
        assert_eq!(
            (name.as_str(), bytes.as_slice()),
            (
                format!("{}!resources/a.fmu", path.display()).as_str(),
                &b"not really an FMU"[..]
            )
        );
        let missing = archive.file("resources/b.fmu", 1 << 20).unwrap_err().to_string();
        assert_eq!(missing, format!("{}: no resources/b.fmu inside", path.display()));
        let exact = b"not really an FMU".len() as u64;
        assert!(
            archive.file("resources/a.fmu", exact).is_ok(),
            "an entry of the limit's size"
        );
        let too_big = archive.file("resources/a.fmu", 4).unwrap_err().to_string();
        assert_eq!(
            too_big,
            format!(
                "{}: entry 'resources/a.fmu' unpacks to more than 4 bytes (the limit per entry)",
                path.display()
            )
        );
    }

    /// `SystemDescription::load` picks the reader by the extension: a bare `.ssd` beside its
    /// `resources/` is read as SSP (the JSON reader would refuse its XML), its files found
    /// from its folder.
    #[test]
    fn a_bare_ssd_is_loaded_by_its_extension() {
        let dir = std::env::temp_dir().join(format!("system-description-ssd-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("resources")).unwrap();
        std::fs::write(dir.join("s.ssd"), SSD).unwrap();
        std::fs::write(dir.join("resources/a.ssv"), SSV).unwrap();
        let loaded = SystemDescription::load(&dir.join("s.ssd"));
        std::fs::remove_dir_all(&dir).unwrap();
        let description = loaded.unwrap();
        let names: Vec<&str> = description.fmus.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        assert_eq!(description.fmus[0].parameters["k"], Value::Number(2.5));
        assert!(matches!(&description.base, Base::Dir(folder) if *folder == dir));
    }

    #[test]
    fn ssd_errors_point_at_the_element() {
        let error = |ssd: &str| {
            parse_ssd("s.ssd", ssd, Base::Dir("/nonexistent".into()))
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            error(SSD),
            "s.ssd: component a: /nonexistent/resources/a.ssv: No such file or directory (os error 2) (line 5, column 32)"
        );
        let unbound = SSD.replace(r#"<ssd:ParameterBinding source="resources/a.ssv" prefix="a."/>"#, "");
        assert_eq!(
            error(&unbound.replace(r#"<ssd:Component name="b""#, "<ssd:Component")),
            "s.ssd: component without a name (line 7, column 7)"
        );
        assert_eq!(
            error(&unbound.replace(r#"stopTime="2""#, r#"stopTime="soon""#)),
            "s.ssd: stopTime \"soon\" is not a number (line 13, column 3)"
        );
        // A component is an FMU when its type says so or says nothing (SSP 1.0 §5.3.2).
        let typed = |kind: &str| {
            unbound.replace(
                r#"<ssd:Component name="b""#,
                &format!(r#"<ssd:Component type="{kind}" name="b""#),
            )
        };
        assert!(
            parse_ssd(
                "s.ssd",
                &typed("application/x-fmu-sharedlibrary"),
                Base::Dir("/nonexistent".into())
            )
            .is_ok()
        );
        assert_eq!(
            error(&typed("application/x-ssp-package")),
            "s.ssd: component b: type application/x-ssp-package is not an FMU (line 7, column 7)"
        );
    }
}
