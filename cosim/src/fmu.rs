//! One FMU file: checked, unzipped once (bounded, see [`crate::unpack`]; or found
//! unpacked already in the content-hash cache, [`crate::cache`]), its binary
//! loaded once and every FMI symbol checked, shared by every instance made from it.
//!
//! The library is unloaded (and a private unpacked folder deleted) when the `Fmu` is dropped, so
//! each [`crate::instance::FmuInstance`] holds an `Arc<Fmu>`: the FMU outlives its instances
//! by construction. `Fmu` is `Send + Sync`, so a parallel sweep loads each FMU once and
//! every worker instantiates its own.
//!
//! The library is loaded by libloading into the `fmi` crate's bindings (`Fmi2Binding` or
//! `Fmi3Binding`, from `fmi-sys`); the crate's own import is not used: it unpacks without
//! bounds, and its binding panics on the first call of a missing symbol. An FMI 3.0
//! description is read into the same [`ModelDescription`] as a 2.0 one
//! ([`ModelDescription::parse_fmi3`]): past this file and [`crate::instance`], the master
//! does not know which version an FMU implements.

use crate::error::{Error, Result, file_error, system};
use crate::system_description::read::{MODEL_DESCRIPTION, read_entry_capped};
use crate::system_description::{Base, FmuSpec, SystemDescription};
use crate::unpack::{Limits, Unpacked};
use fmi::fmi2::binding::Fmi2Binding;
use fmi::fmi3::binding::Fmi3Binding;
use fmi2_model_description::{ModelDescription, ScalarVariable};
use std::collections::HashMap;
use std::io::Cursor;
use std::path::Path;
use std::sync::Arc;

/// The FMI version an FMU implements: the API its instances are called through.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

impl FmiVersion {
    /// The version a description's `fmiVersion` names, if the master imports it.
    fn of(fmi_version: &str) -> Option<FmiVersion> {
        if fmi_version.starts_with("2.") {
            Some(FmiVersion::Fmi2)
        } else if fmi_version.starts_with("3.") {
            Some(FmiVersion::Fmi3)
        } else {
            None
        }
    }

    /// The folder of `binaries/` that holds this platform's library (FMI 2.0 §2.1: `linux64`;
    /// FMI 3.0 §2.5.1.4: the platform tuple).
    pub fn binary_folder(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "linux64",
            FmiVersion::Fmi3 => "x86_64-linux",
        }
    }

    /// The standard's own name of the version, as messages show it.
    pub fn name(self) -> &'static str {
        match self {
            FmiVersion::Fmi2 => "FMI 2.0",
            FmiVersion::Fmi3 => "FMI 3.0",
        }
    }
}

/// The FMU's library, loaded into the bindings of its version.
#[expect(
    clippy::large_enum_variant,
    reason = "one per FMU, inside its Arc; boxing would add an indirection to every call"
)]
pub(crate) enum Binding {
    Fmi2(Fmi2Binding),
    Fmi3(Fmi3Binding),
}

pub struct Fmu {
    /// The name used in messages: the path, or `ssp!resources/x.fmu`.
    pub name: String,
    pub description: ModelDescription,
    pub version: FmiVersion,
    // Field order matters: the library is unloaded before its folder is removed.
    pub(crate) binding: Binding,
    unpacked: Unpacked,
}

/// The names of `$symbol`s that `$binding` lacks.
macro_rules! missing_symbols {
    ($binding:expr, $($symbol:ident),* $(,)?) => {{
        let mut missing: Vec<&'static str> = Vec::new();
        $(if $binding.$symbol.is_err() { missing.push(stringify!($symbol)); })*
        missing
    }};
}

/// Every function of FMI 2.0 Co-Simulation (the common ones and the CS ones): the standard
/// requires a binary to export them all, and the master calls through them unchecked.
fn missing_fmi2_symbols(binding: &Fmi2Binding) -> Vec<&'static str> {
    missing_symbols!(
        binding,
        fmi2GetTypesPlatform,
        fmi2GetVersion,
        fmi2SetDebugLogging,
        fmi2Instantiate,
        fmi2FreeInstance,
        fmi2SetupExperiment,
        fmi2EnterInitializationMode,
        fmi2ExitInitializationMode,
        fmi2Terminate,
        fmi2Reset,
        fmi2GetReal,
        fmi2GetInteger,
        fmi2GetBoolean,
        fmi2GetString,
        fmi2SetReal,
        fmi2SetInteger,
        fmi2SetBoolean,
        fmi2SetString,
        fmi2GetFMUstate,
        fmi2SetFMUstate,
        fmi2FreeFMUstate,
        fmi2SerializedFMUstateSize,
        fmi2SerializeFMUstate,
        fmi2DeSerializeFMUstate,
        fmi2GetDirectionalDerivative,
        fmi2SetRealInputDerivatives,
        fmi2GetRealOutputDerivatives,
        fmi2DoStep,
        fmi2CancelStep,
        fmi2GetStatus,
        fmi2GetRealStatus,
        fmi2GetIntegerStatus,
        fmi2GetBooleanStatus,
        fmi2GetStringStatus,
    )
}

/// The FMI 3.0 functions the master calls: it calls through them unchecked. (The
/// standard asks a binary for every function, Model Exchange's too; the master does not
/// refuse a Co-Simulation FMU for lacking those it never calls.)
fn missing_fmi3_symbols(binding: &Fmi3Binding) -> Vec<&'static str> {
    missing_symbols!(
        binding,
        fmi3GetVersion,
        fmi3SetDebugLogging,
        fmi3InstantiateCoSimulation,
        fmi3FreeInstance,
        fmi3EnterInitializationMode,
        fmi3ExitInitializationMode,
        fmi3Terminate,
        fmi3GetFloat64,
        fmi3GetInt32,
        fmi3GetInt64,
        fmi3GetBoolean,
        fmi3SetFloat64,
        fmi3SetInt32,
        fmi3SetInt64,
        fmi3SetBoolean,
        fmi3GetFMUState,
        fmi3SetFMUState,
        fmi3FreeFMUState,
        fmi3DoStep,
    )
}

/// The Event Mode functions the master calls for an FMU with a clock.
fn missing_event_mode_symbols(binding: &Fmi3Binding) -> Vec<&'static str> {
    missing_symbols!(
        binding,
        fmi3EnterEventMode,
        fmi3SetClock,
        fmi3UpdateDiscreteStates,
        fmi3EnterStepMode,
        fmi3GetIntervalDecimal,
        fmi3GetShiftDecimal,
    )
}

/// A model identifier names a file in `binaries/linux64/`: no path, nothing but a C name.
fn plain_identifier(identifier: &str) -> bool {
    let mut chars = identifier.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

const _: fn() = || {
    fn shared<T: Send + Sync>() {}
    shared::<Fmu>();
};

impl Fmu {
    pub fn open(path: &Path) -> Result<Fmu> {
        Fmu::open_with(path, Limits::default())
    }

    /// Opens with caps on the unpacked size other than the default.
    pub fn open_with(path: &Path, limits: Limits) -> Result<Fmu> {
        if path.is_dir() {
            return Err(file_error(
                path,
                "is a folder, not an FMU file (an FMU is a zip archive)",
            ));
        }
        if !path.is_file() {
            return Err(Error::FmuNotFound {
                path: path.to_path_buf(),
            });
        }
        let bytes = std::fs::read(path)?;
        Fmu::from_bytes(&path.display().to_string(), bytes, limits)
    }

    /// Checks version, kind, identifier and binary, unpacks, loads the library and checks
    /// its symbols.
    pub fn from_bytes(name: &str, bytes: Vec<u8>, limits: Limits) -> Result<Fmu> {
        let corrupt = |reason: String| Error::CorruptFmu {
            name: name.into(),
            reason,
        };
        let mut archive =
            zip::ZipArchive::new(Cursor::new(&bytes)).map_err(|e| corrupt(format!("not a zip archive ({e})")))?;
        let xml = read_entry_capped(
            &mut archive
                .by_name("modelDescription.xml")
                .map_err(|_| corrupt("no modelDescription.xml inside".into()))?,
            MODEL_DESCRIPTION,
        )
        .map_err(|e| corrupt(format!("cannot read modelDescription.xml ({e})")))?;
        let (version, description) = read_description(name, &xml)?;
        let binary = co_simulation_binary(name, version, &description)?;
        if archive.by_name(&binary).is_err() {
            return Err(Error::NoBinary {
                name: name.into(),
                missing: binary,
            });
        }
        let unpacked = crate::cache::unpack_fmu(&bytes, &mut archive, limits).map_err(|error| match error {
            crate::unpack::UnpackError::Archive(reason) => corrupt(reason),
            crate::unpack::UnpackError::Disk(reason) => Error::Unpack {
                name: name.into(),
                reason,
            },
        })?;
        let clocked = !description.clocks.is_empty();
        let binding =
            load_binding(version, &unpacked.path().join(&binary), clocked).map_err(|reason| Error::Binary {
                name: name.into(),
                binary,
                reason,
            })?;
        Ok(Fmu {
            name: name.into(),
            description,
            version,
            binding,
            unpacked,
        })
    }

    /// The folder the FMU is unpacked in (its `resources/` is handed to the instances).
    pub fn folder(&self) -> &Path {
        self.unpacked.path()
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

/// The FMI version and the model description of an FMU's `modelDescription.xml`. The
/// version first: an FMI 1.0 description is refused as such, not for the first of its
/// elements that FMI 2.0 does not know.
fn read_description(name: &str, xml: &str) -> Result<(FmiVersion, ModelDescription)> {
    let file = format!("{name}!modelDescription.xml");
    let fmi_version = fmi2_model_description::parse_xml(&file, xml)?
        .root_element()
        .attribute("fmiVersion")
        .unwrap_or("")
        .to_string();
    let Some(version) = FmiVersion::of(&fmi_version) else {
        return Err(Error::WrongFmiVersion {
            name: name.into(),
            version: fmi_version,
        });
    };
    let description = match version {
        FmiVersion::Fmi2 => ModelDescription::parse(&file, xml)?,
        FmiVersion::Fmi3 => ModelDescription::parse_fmi3(&file, xml)?,
    };
    Ok((version, description))
}

/// The archive path of the Co-Simulation binary the description names, once the
/// description is one the master can run.
fn co_simulation_binary(name: &str, version: FmiVersion, description: &ModelDescription) -> Result<String> {
    let Some(cs) = &description.co_simulation else {
        return Err(Error::NotCoSimulation { name: name.into() });
    };
    if cs.needs_execution_tool {
        return Err(Error::Capability {
            name: name.into(),
            capability: "needsExecutionTool is not supported".into(),
        });
    }
    if !plain_identifier(&cs.model_identifier) {
        return Err(Error::CorruptFmu {
            name: name.into(),
            reason: format!(
                "modelIdentifier '{}' is not a plain identifier (letters, digits, '_')",
                cs.model_identifier
            ),
        });
    }
    Ok(format!(
        "binaries/{}/{}.so",
        version.binary_folder(),
        cs.model_identifier
    ))
}

/// Loads the library and checks that it exports every FMI function the master calls.
fn load_binding(version: FmiVersion, path: &Path, clocked: bool) -> std::result::Result<Binding, String> {
    let cannot = |e: libloading::Error| format!("cannot be loaded: {e}");
    let (binding, missing) = match version {
        FmiVersion::Fmi2 => {
            // SAFETY: loading runs the library's initialisers: that is what importing an
            // FMU means; the file is the FMU's own binary, inside its unpacked folder.
            let binding = unsafe { Fmi2Binding::new(path) }.map_err(cannot)?;
            let missing = missing_fmi2_symbols(&binding);
            (Binding::Fmi2(binding), missing)
        }
        FmiVersion::Fmi3 => {
            // SAFETY: as for FMI 2.0 above.
            let binding = unsafe { Fmi3Binding::new(path) }.map_err(cannot)?;
            let mut missing = missing_fmi3_symbols(&binding);
            if clocked {
                missing.extend(missing_event_mode_symbols(&binding));
            }
            (Binding::Fmi3(binding), missing)
        }
    };
    if missing.is_empty() {
        Ok(binding)
    } else {
        Err(format!("does not export {}", missing.join(", ")))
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
        FmuSet::load_with(description, Limits::default())
    }

    /// Loads with caps on the unpacked size other than the default.
    pub fn load_with(description: &SystemDescription, limits: Limits) -> Result<FmuSet> {
        let mut set = FmuSet::default();
        for spec in &description.fmus {
            if set.fmus.contains_key(&spec.path) {
                continue;
            }
            let fmu = match &description.base {
                Base::Archive(archive) => {
                    let (name, bytes) = archive.file(&spec.path, limits.entry)?;
                    Fmu::from_bytes(&name, bytes, limits)?
                }
                _ => Fmu::open_with(&description.resolve(&spec.path), limits)?,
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
