//! A small FMI 3.0 caller for tests, the counterpart of `fmi2-testing`: the 75 functions
//! as a table of C function pointers ([`Api`], generated from the layer's
//! [`fmi3_functions!`](fmi3_export::fmi3_functions)), taken from the layer's handlers for a
//! model linked into the test ([`Api::in_process`]) or from a packed FMU's library
//! ([`PackedFmu`]), an [`Instance`] that calls them with typed arguments and collects
//! the FMU's log messages, and the random walk over every function
//! ([`random_call_sequences`]).

use fmi2_export::Model;
use fmi3_export::types::*;
use std::collections::HashMap;
use std::ffi::CString;

pub use fmi2_testing::LogLine;
use fmi2_testing::{ExportText, Log};

macro_rules! api {
    ([]
     offered { $($name:ident: $typedef:ident = $handler:ident [$($mark:tt)*] ($($argument:ident: $type:ty),*) $(-> $return:ty)?;)* }
     refused { $($refused:ident: $refused_typedef:ident = $why:literal $(/ $clocked_why:literal)? ($($refused_argument:ident: $refused_type:ty),*) -> $refused_return:ty;)* }
     clocked { $($clocked:ident: $clocked_typedef:ident = $clocked_handler:ident $unclocked_why:literal [$($clocked_mark:tt)*] ($($clocked_argument:ident: $clocked_type:ty),*) -> $clocked_return:ty;)* }) => {
        /// Every function of FMI 3.0, and the model description.
        #[derive(Clone, Copy)]
        #[allow(non_snake_case)]
        pub struct Api {
            $(pub $handler: unsafe extern "C" fn($($type),*) $(-> $return)?,)*
            $(pub $refused: unsafe extern "C" fn($($refused_type),*) -> $refused_return,)*
            $(pub $clocked_handler: unsafe extern "C" fn($($clocked_type),*) -> $clocked_return,)*
            pub model_description: ExportText,
        }

        impl Api {
            /// The layer's handlers for `M`, linked into the test itself.
            pub fn in_process<M: Model>() -> Api {
                use fmi3_export::functions;
                Api {
                    $($handler: functions::$handler::<M>,)*
                    $($refused: functions::refused::$refused::<M>,)*
                    $($clocked_handler: fmi3_export::clocks::$clocked_handler::<M>,)*
                    model_description: functions::export_model_description::<M>,
                }
            }

            /// Takes the functions from a loaded FMU library.
            ///
            /// # Safety
            /// The library must export FMI 3.0 functions with the standard's signatures.
            pub unsafe fn load(library: &libloading::Library) -> Result<Api, String> {
                // SAFETY: the symbols have the table's signatures (this function's contract).
                unsafe {
                    Ok(Api {
                        $($handler: *symbol(library, concat!(stringify!($name), "\0"))?,)*
                        $($refused: *symbol(library, concat!(stringify!($refused), "\0"))?,)*
                        $($clocked_handler: *symbol(library, concat!(stringify!($clocked), "\0"))?,)*
                        model_description: *symbol(library, "fmi3exportModelDescription\0")?,
                    })
                }
            }
        }

        /// Every function of `fmi3Functions.h`: a packed FMU must export them all.
        pub const FUNCTIONS: &[&str] = &[$(stringify!($name),)* $(stringify!($refused),)* $(stringify!($clocked)),*];
        /// The functions these FMUs refuse with `fmi3Error`, and why.
        pub const REFUSED: &[(&str, &str)] = &[$((stringify!($refused), $why)),*];
    };
}

fmi3_export::fmi3_functions!(api);

/// A symbol of `library`; `name` ends in NUL.
///
/// # Safety
/// `T` must be the symbol's type.
unsafe fn symbol<'a, T>(library: &'a libloading::Library, name: &str) -> Result<libloading::Symbol<'a, T>, String> {
    // SAFETY: `T` is the symbol's type (this function's contract).
    unsafe { library.get::<T>(name.as_bytes()) }
        .map_err(|error| format!("missing {}: {error}", name.trim_end_matches('\0')))
}

/// A packed FMI 3.0 `.fmu`, unzipped into a temporary directory with its library loaded.
pub struct PackedFmu {
    pub api: Api,
    pub library: libloading::Library,
    /// The unzipped archive; removed on drop.
    pub dir: std::path::PathBuf,
}

/// The library of an FMI 3.0 FMU for this platform, inside the unzipped archive.
pub fn binary_path(dir: &std::path::Path, model_identifier: &str) -> std::path::PathBuf {
    dir.join(format!("binaries/x86_64-linux/{model_identifier}.so"))
}

impl PackedFmu {
    /// Opens `target/fmu/fmi3/<relative>` of this workspace (e.g. `BalancingRobot.fmu`,
    /// `test/Gain.fmu`).
    pub fn open_packed(relative: &str, model_identifier: &str) -> Result<PackedFmu, String> {
        PackedFmu::open(
            &fmi2_testing::packed_file(&format!("fmi3/{relative}"))?,
            model_identifier,
        )
    }

    pub fn open(path: &std::path::Path, model_identifier: &str) -> Result<PackedFmu, String> {
        let dir = fmi2_testing::unpack(path, "fmi3-export-test")?;
        let binary = binary_path(&dir, model_identifier);
        // SAFETY: an FMU library runs no code when loaded (it has no initializers).
        let library =
            unsafe { libloading::Library::new(&binary) }.map_err(|error| format!("{}: {error}", binary.display()))?;
        // SAFETY: an FMU exports the FMI functions with the standard's signatures.
        let api = unsafe { Api::load(&library) }?;
        Ok(PackedFmu { api, library, dir })
    }

    /// Loads the unpacked library `cycles` times, runs `run` on a fresh instance each time,
    /// frees it and unloads the library (dlclose): nothing the library made may outlive it.
    pub fn load_run_unload(
        &self,
        model_identifier: &str,
        cycles: usize,
        run: impl Fn(&Instance),
    ) -> Result<(), String> {
        let binary = binary_path(&self.dir, model_identifier);
        for _ in 0..cycles {
            // SAFETY: an FMU library runs no code when loaded (it has no initializers).
            let library = unsafe { libloading::Library::new(&binary) }.map_err(|error| error.to_string())?;
            // SAFETY: an FMU exports the FMI functions with the standard's signatures.
            let api = unsafe { Api::load(&library) }?;
            run(&api.instantiate("cycle"));
            drop(library);
        }
        Ok(())
    }
}

impl Drop for PackedFmu {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// FMI 3.0's logger is an ordinary C function (not variadic).
unsafe extern "C" fn collect_log(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the environment is the `Log` an `Instance` owns (see `instantiate_with`),
    // alive as long as the FMU instance that logs; the layer sends NUL-terminated strings.
    unsafe { (*env.cast::<Log>()).push(status, category, message) }
}

/// Value references by name, from an FMI 3.0 model description.
pub fn value_references(model_description: &str) -> HashMap<String, fmi3ValueReference> {
    let document = roxmltree::Document::parse(model_description).expect("a readable model description");
    let variables = document
        .descendants()
        .find(|node| node.has_tag_name("ModelVariables"))
        .expect("ModelVariables");
    variables
        .children()
        .filter(|node| node.is_element())
        .map(|node| {
            let vr = node.attribute("valueReference").and_then(|vr| vr.parse().ok());
            (
                node.attribute("name").unwrap_or_default().to_string(),
                vr.expect("a valueReference"),
            )
        })
        .collect()
}

/// An FMU state pointer; the test frees it with `Instance::free_state`.
#[derive(Debug, PartialEq)]
pub struct FmuState(pub fmi3FMUState);

/// What `fmi3DoStep` answered: its status and out-arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub status: fmi3Status,
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// An FMU instance under test.
pub struct Instance {
    pub api: Api,
    pub instance: fmi3Instance,
    log: Box<Log>,
    value_references: HashMap<String, fmi3ValueReference>,
}

// SAFETY: each Instance is used by one thread at a time; the FMU promises instances are
// independent.
unsafe impl Send for Instance {}

mod instance;
mod walk;
pub use instance::Values;
pub use walk::random_call_sequences;

impl Api {
    /// The modelDescription.xml the library generates.
    pub fn model_description_text(&self) -> String {
        fmi2_testing::exported_text(self.model_description)
    }

    /// The instantiation token written in the library's model description.
    pub fn token(&self) -> String {
        let text = self.model_description_text();
        let document = roxmltree::Document::parse(&text).expect("a readable model description");
        document
            .root_element()
            .attribute("instantiationToken")
            .expect("an instantiationToken")
            .into()
    }

    /// Whether the model description declares Event Mode (`hasEventMode`): a clocked FMU.
    pub fn has_event_mode(&self) -> bool {
        let text = self.model_description_text();
        let document = roxmltree::Document::parse(&text).expect("a readable model description");
        let co_simulation = document.descendants().find(|node| node.has_tag_name("CoSimulation"));
        co_simulation.and_then(|node| node.attribute("hasEventMode")) == Some("true")
    }

    /// Instantiates a Co-Simulation instance, with Event Mode if the FMU has it; `None` if
    /// the FMU refused (see the log).
    pub fn instantiate_with(
        &self,
        name: Option<&str>,
        token: &str,
        resource_path: Option<&str>,
    ) -> (Option<Instance>, Vec<LogLine>) {
        self.instantiate_event_mode(name, token, resource_path, self.has_event_mode())
    }

    /// Instantiates a Co-Simulation instance with `eventModeUsed` as given.
    pub fn instantiate_event_mode(
        &self,
        name: Option<&str>,
        token: &str,
        resource_path: Option<&str>,
        event_mode_used: bool,
    ) -> (Option<Instance>, Vec<LogLine>) {
        let log: Box<Log> = Box::default();
        let name = name.map(|name| CString::new(name).unwrap());
        let (token, path) = (
            CString::new(token).unwrap(),
            resource_path.map(|p| CString::new(p).unwrap()),
        );
        let c = |text: &Option<CString>| text.as_ref().map_or(std::ptr::null(), |text| text.as_ptr());
        // SAFETY: the strings outlive the call; the log the callback writes to is boxed and
        // owned by the `Instance`, so it outlives the FMU instance.
        let instance = unsafe {
            (self.instantiate_co_simulation)(
                c(&name),
                token.as_ptr(),
                c(&path),
                false,
                false,
                event_mode_used,
                false,
                std::ptr::null(),
                0,
                &*log as *const _ as fmi3InstanceEnvironment,
                Some(collect_log),
                None,
            )
        };
        let lines = log.lines();
        if instance.is_null() {
            return (None, lines);
        }
        let value_references = value_references(&self.model_description_text());
        (
            Some(Instance {
                api: *self,
                instance,
                log,
                value_references,
            }),
            lines,
        )
    }

    /// Instantiates with the right token, panicking (in the test) if the FMU refuses.
    pub fn instantiate(&self, name: &str) -> Instance {
        let (instance, log) = self.instantiate_with(Some(name), &self.token(), None);
        instance.unwrap_or_else(|| panic!("fmi3InstantiateCoSimulation refused: {log:?}"))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: `self.instance` came from this library's instantiate and is freed only
        // here; the log it writes to is dropped after it.
        unsafe { (self.api.free_instance)(self.instance) };
    }
}
