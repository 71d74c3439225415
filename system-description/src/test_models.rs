//! Hand-written model descriptions for tests: stand-ins for packed FMUs, so that every
//! stage is tested without building one (feature `test-models` for the crates that build
//! on these stages); and the one writer of the zip archives (SSP files, FMU variants)
//! that tests make.

use crate::Result;
use crate::names::{NamedInstance, Names};
use fmi2_model_description::ModelDescription;
use std::io::Write;
use std::path::Path;

/// A model description with these `(name, causality, type)` variables, value
/// references counting from 0; a hand-written stand-in for a packed FMU.
pub fn model(variables: &[(&str, &str, &str)]) -> ModelDescription {
    let rows: String = variables
        .iter()
        .enumerate()
        .map(|(vr, (name, causality, kind))| {
            let start = if *causality == "input" || *causality == "parameter" {
                r#" start="0""#
            } else {
                ""
            };
            format!(
                r#"<ScalarVariable name="{name}" valueReference="{vr}" causality="{causality}"><{kind}{start}/></ScalarVariable>"#
            )
        })
        .collect();
    let xml = format!(
        r#"<fmiModelDescription fmiVersion="2.0" modelName="M" guid="g">
             <CoSimulation modelIdentifier="M"/><ModelVariables>{rows}</ModelVariables>
           </fmiModelDescription>"#
    );
    ModelDescription::parse("m.xml", &xml).expect("the test model parses")
}

/// A gain like the test FMU's: Real u -> y, Integer ni -> no, Boolean bi -> bo.
pub fn gain() -> ModelDescription {
    model(&[
        ("u", "input", "Real"),
        ("k", "parameter", "Real"),
        ("y", "output", "Real"),
        ("ni", "input", "Integer"),
        ("no", "output", "Integer"),
        ("bi", "input", "Boolean"),
        ("bo", "output", "Boolean"),
        ("label", "output", "String"),
    ])
}

pub fn names<'a>(instances: &[&'a str], model: &'a ModelDescription) -> Result<Names<'a>> {
    Names::new(
        instances
            .iter()
            .map(|name| NamedInstance {
                name,
                fmu: "gain.fmu",
                model,
            })
            .collect(),
    )
}

/// Writes a zip archive (deflated) of these `(name, bytes)` entries at `path`.
pub fn write_zip(path: &Path, entries: &[(&str, &[u8])]) {
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).expect("the archive can be created"));
    let options = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (name, data) in entries {
        zip.start_file(*name, options).expect("an entry can be started");
        zip.write_all(data).expect("an entry can be written");
    }
    zip.finish().expect("the archive can be finished");
}
