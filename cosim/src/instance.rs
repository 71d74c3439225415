//! One Co-Simulation instance over the `fmi` crate: FMI calls by value reference, each
//! status turned into our error (instance, call, time, the FMU's last log message), and the
//! optional `--log-fmi-calls` trace. No allocation on the success path.

use crate::error::{Error, Result};
use crate::fmu::Fmu;
use crate::logging;
use fmi::fmi2::instance::{CoSimulation, Common, Instance};
use fmi::fmi2::{Fmi2Error, Fmi2Res};
use std::fmt::Debug;
use std::sync::Arc;

pub struct FmuInstance {
    pub name: String,
    // Field order matters: the instance is dropped (fmi2FreeInstance) before the import.
    inner: Instance<fmi::CS>,
    pub fmu: Arc<Fmu>,
    pub log_calls: bool,
    terminated: bool,
    failed: bool,
}

fn status_name(result: &std::result::Result<Fmi2Res, Fmi2Error>) -> &'static str {
    match result {
        Ok(Fmi2Res::OK) => "OK",
        Ok(Fmi2Res::Warning) => "Warning",
        Ok(Fmi2Res::Pending) => "Pending",
        Err(Fmi2Error::Discard) => "Discard",
        Err(Fmi2Error::Error) => "Error",
        Err(Fmi2Error::Fatal) => "Fatal",
        Err(_) => "Error",
    }
}

impl FmuInstance {
    pub fn new(fmu: Arc<Fmu>, name: &str, logging_on: bool, log_calls: bool) -> Result<FmuInstance> {
        logging::install();
        logging::forget(name);
        let inner = fmu
            .import
            .instantiate_cs(name, false, logging_on)
            .map_err(|e| Error::Instantiation {
                instance: name.into(),
                fmu: fmu.name.clone(),
                message: logging::last_message(name).or(Some(e.to_string())),
            })?;
        if log_calls {
            eprintln!(
                "[{name}] fmi2Instantiate(instanceName=\"{name}\", fmuType=fmi2CoSimulation, loggingOn={logging_on}) -> OK"
            );
        }
        // The fmi crate checks neither; a mismatch means the binary is not the FMU described.
        let version = Common::get_version(&inner).to_string();
        let platform = Common::get_types_platform(&inner).to_string();
        if !version.starts_with("2.") || platform != "default" {
            return Err(Error::Capability {
                name: fmu.name.clone(),
                capability: format!(
                    "the binary reports fmi2GetVersion \"{version}\" and fmi2GetTypesPlatform \"{platform}\" (expected 2.x and default)"
                ),
            });
        }
        Ok(FmuInstance {
            name: name.into(),
            inner,
            fmu,
            log_calls,
            terminated: false,
            failed: false,
        })
    }

    /// Turns a status into our error; a Pending or Warning result is fine.
    fn check(&mut self, call: &'static str, time: f64, result: std::result::Result<Fmi2Res, Fmi2Error>) -> Result<()> {
        match result {
            Ok(Fmi2Res::Pending) => {
                self.failed = true;
                Err(Error::Fmi {
                    instance: self.name.clone(),
                    call,
                    status: "Pending",
                    time,
                    message: Some("asynchronous steps are not supported".into()),
                })
            }
            Ok(_) => Ok(()),
            Err(e) => {
                self.failed = true;
                let status = status_name(&Err(e));
                Err(Error::Fmi {
                    instance: self.name.clone(),
                    call,
                    status,
                    time,
                    message: logging::last_message(&self.name),
                })
            }
        }
    }

    /// A get or set call's result: traced with its values under `--log-fmi-calls`, checked.
    /// Always inlined: it is on the stepping loop's path, six times per instance and step.
    #[inline(always)]
    fn traced(
        &mut self,
        call: &'static str,
        vrs: &[u32],
        values: &dyn Debug,
        time: f64,
        result: std::result::Result<Fmi2Res, Fmi2Error>,
    ) -> Result<()> {
        if self.log_calls {
            self.trace(call, vrs, values, &result);
        }
        self.check(call, time, result)
    }

    #[cold]
    fn trace(&self, call: &str, vrs: &[u32], values: &dyn Debug, result: &std::result::Result<Fmi2Res, Fmi2Error>) {
        eprintln!(
            "[{}] {call}(vr={vrs:?}, value={values:?}) -> {}",
            self.name,
            status_name(result)
        );
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        let result = Common::set_debug_logging(&mut self.inner, on, categories);
        if self.log_calls {
            eprintln!(
                "[{}] fmi2SetDebugLogging(loggingOn={on}, categories={categories:?}) -> {}",
                self.name,
                status_name(&result)
            );
        }
        self.check("fmi2SetDebugLogging", f64::NAN, result)
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<()> {
        let result = Common::setup_experiment(&mut self.inner, None, start, stop);
        if self.log_calls {
            eprintln!(
                "[{}] fmi2SetupExperiment(toleranceDefined=false, startTime={start:?}, stopTimeDefined={}, stopTime={:?}) -> {}",
                self.name,
                stop.is_some(),
                stop.unwrap_or(0.0),
                status_name(&result)
            );
        }
        self.check("fmi2SetupExperiment", start, result)
    }

    pub fn enter_initialization_mode(&mut self, time: f64) -> Result<()> {
        let result = Common::enter_initialization_mode(&mut self.inner);
        if self.log_calls {
            eprintln!(
                "[{}] fmi2EnterInitializationMode() -> {}",
                self.name,
                status_name(&result)
            );
        }
        self.check("fmi2EnterInitializationMode", time, result)
    }

    pub fn exit_initialization_mode(&mut self, time: f64) -> Result<()> {
        let result = Common::exit_initialization_mode(&mut self.inner);
        if self.log_calls {
            eprintln!(
                "[{}] fmi2ExitInitializationMode() -> {}",
                self.name,
                status_name(&result)
            );
        }
        self.check("fmi2ExitInitializationMode", time, result)
    }

    #[inline]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<()> {
        let result = self.inner.do_step(time, step, true);
        if self.log_calls {
            eprintln!(
                "[{}] fmi2DoStep(currentCommunicationPoint={time:?}, communicationStepSize={step:?}, noSetFMUStatePriorToCurrentPoint=true) -> {}",
                self.name,
                status_name(&result)
            );
        }
        self.check("fmi2DoStep", time, result)
    }

    /// Terminates once, and only an instance that has not failed (the standard forbids it then).
    pub fn terminate(&mut self, time: f64) -> Result<()> {
        if self.terminated || self.failed {
            return Ok(());
        }
        self.terminated = true;
        let result = Common::terminate(&mut self.inner);
        if self.log_calls {
            eprintln!("[{}] fmi2Terminate() -> {}", self.name, status_name(&result));
        }
        self.check("fmi2Terminate", time, result)
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64], time: f64) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        let result = Common::get_real(&mut self.inner, vrs, values);
        self.traced("fmi2GetReal", vrs, &values, time, result)
    }

    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        let result = Common::get_integer(&mut self.inner, vrs, values);
        self.traced("fmi2GetInteger", vrs, &values, time, result)
    }

    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        let result = Common::get_boolean(&mut self.inner, vrs, values);
        self.traced("fmi2GetBoolean", vrs, &values, time, result)
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64], time: f64) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        let result = Common::set_real(&mut self.inner, vrs, values);
        self.traced("fmi2SetReal", vrs, &values, time, result)
    }

    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32], time: f64) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        let result = Common::set_integer(&mut self.inner, vrs, values);
        self.traced("fmi2SetInteger", vrs, &values, time, result)
    }

    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32], time: f64) -> Result<()> {
        if vrs.is_empty() {
            return Ok(());
        }
        let result = Common::set_boolean(&mut self.inner, vrs, values);
        self.traced("fmi2SetBoolean", vrs, &values, time, result)
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        if self.log_calls {
            eprintln!("[{}] fmi2FreeInstance()", self.name);
        }
    }
}
