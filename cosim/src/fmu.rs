//! One FMU file: checked, unzipped once, shared by every instance made from it.
//!
//! The `fmi` import deletes its unzipped folder on drop, so each [`crate::instance::FmuInstance`]
//! holds an `Arc<Fmu>`: the import outlives its instances by construction. `Fmu` is `Send +
//! Sync`, so a parallel sweep loads each FMU once and every worker instantiates its own.

use crate::error::{Error, Result, system};
use crate::system_description::{Base, FmuSpec, SystemDescription};
use fmi::fmi2::import::Fmi2Import;
use fmi2_model_description::{ModelDescription, ScalarVariable};
use std::collections::HashMap;
use std::io::{Cursor, Read};
use std::path::Path;
use std::sync::Arc;

pub struct Fmu {
    /// The name used in messages: the path, or `ssp!resources/x.fmu`.
    pub name: String,
    pub description: ModelDescription,
    pub import: Fmi2Import,
}

const _: fn() = || {
    fn shared<T: Send + Sync>() {}
    shared::<Fmu>();
};

impl Fmu {
    pub fn open(path: &Path) -> Result<Fmu> {
        if !path.is_file() {
            return Err(Error::FmuNotFound {
                path: path.to_path_buf(),
            });
        }
        let bytes = std::fs::read(path)?;
        Fmu::from_bytes(&path.display().to_string(), bytes)
    }

    /// Checks what the `fmi` crate does not (version, kind, binary) before importing.
    pub fn from_bytes(name: &str, bytes: Vec<u8>) -> Result<Fmu> {
        let corrupt = |reason: String| Error::CorruptFmu {
            name: name.into(),
            reason,
        };
        let mut archive =
            zip::ZipArchive::new(Cursor::new(&bytes)).map_err(|e| corrupt(format!("not a zip archive ({e})")))?;
        let mut xml = String::new();
        archive
            .by_name("modelDescription.xml")
            .map_err(|_| corrupt("no modelDescription.xml inside".into()))?
            .read_to_string(&mut xml)
            .map_err(|e| corrupt(format!("cannot read modelDescription.xml ({e})")))?;
        let description = ModelDescription::parse(&format!("{name}!modelDescription.xml"), &xml)?;
        if !description.fmi_version.starts_with("2.") {
            return Err(Error::WrongFmiVersion {
                name: name.into(),
                version: description.fmi_version,
            });
        }
        let Some(cs) = &description.co_simulation else {
            return Err(Error::NotCoSimulation { name: name.into() });
        };
        if cs.needs_execution_tool {
            return Err(Error::Capability {
                name: name.into(),
                capability: "needsExecutionTool is not supported".into(),
            });
        }
        let binary = format!("binaries/linux64/{}.so", cs.model_identifier);
        if archive.by_name(&binary).is_err() {
            return Err(Error::NoBinary {
                name: name.into(),
                missing: binary,
            });
        }
        drop(archive);
        let import: Fmi2Import = fmi::import::new(Cursor::new(bytes)).map_err(|e| corrupt(e.to_string()))?;
        Ok(Fmu {
            name: name.into(),
            description,
            import,
        })
    }

    pub fn model_identifier(&self) -> &str {
        self.description
            .co_simulation
            .as_ref()
            .map_or("", |cs| cs.model_identifier.as_str())
    }

    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.description.variable(name)
    }
}

/// The FMUs of a description by path, each loaded once (from disk or out of the SSP
/// archive); `Send + Sync`, so one set serves many workers.
#[derive(Clone, Default)]
pub struct FmuSet {
    fmus: HashMap<String, Arc<Fmu>>,
}

impl FmuSet {
    pub fn load(description: &SystemDescription) -> Result<FmuSet> {
        let mut set = FmuSet::default();
        for spec in &description.fmus {
            if set.fmus.contains_key(&spec.path) {
                continue;
            }
            let fmu = match &description.base {
                Base::Archive(archive) => {
                    let (name, bytes) = archive.file(&spec.path)?;
                    Fmu::from_bytes(&name, bytes)?
                }
                _ => Fmu::open(&description.resolve(&spec.path))?,
            };
            set.insert(&spec.path, fmu);
        }
        Ok(set)
    }

    /// Adds an FMU loaded already (`cosim simulate` reads its model description first).
    pub fn insert(&mut self, path: &str, fmu: Fmu) {
        self.fmus.insert(path.to_string(), Arc::new(fmu));
    }

    /// The FMU loaded for a path of the description.
    pub fn get(&self, path: &str) -> Option<&Arc<Fmu>> {
        self.fmus.get(path)
    }

    /// The FMU of each instance, refusing a second instance of an FMU that allows one.
    pub fn for_instances(&self, specs: &[FmuSpec]) -> Result<Vec<Arc<Fmu>>> {
        let mut fmus: Vec<Arc<Fmu>> = Vec::with_capacity(specs.len());
        for spec in specs {
            let fmu = self
                .get(&spec.path)
                .cloned()
                .ok_or_else(|| system(format!("FMU {} was not loaded", spec.path)))?;
            let once_only = fmu
                .description
                .co_simulation
                .as_ref()
                .is_some_and(|cs| cs.can_be_instantiated_only_once);
            if once_only && fmus.iter().any(|loaded| Arc::ptr_eq(loaded, &fmu)) {
                return Err(system(format!(
                    "instance '{}': {} can be instantiated only once per process (canBeInstantiatedOnlyOncePerProcess)",
                    spec.name, fmu.name
                )));
            }
            fmus.push(fmu);
        }
        Ok(fmus)
    }
}
