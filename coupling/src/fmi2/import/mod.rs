//! Loading a unit exported as an FMI 2.0 co-simulation shared library (an
//! unpacked FMU folder: `modelDescription.xml`, `binaries/linux64/<id>.so`,
//! `resources/`) and driving it as a [`Unit`], so that the master runs the
//! same scene in-process or through the C ABI.
//!
//! All 34 co-simulation functions are resolved at load (a library missing
//! one is refused, as FMPy does); the calls the [`Unit`] trait needs are
//! made through the copied function pointers. Messages the library logs are
//! collected per instance and returned with the error of the failing call;
//! those logged with status fmi2Warning are also kept apart, and
//! [`Unit::take_warnings`] hands them over (fmi2Warning from a call is a
//! success).

//!
//! Files: `model.rs` (modelDescription.xml, file URIs), `library.rs` (the
//! shared library and its functions), `error.rs` ([`LoadError`]), this file
//! (the instance as a [`Unit`]).

mod error;
mod library;
mod model;

pub use error::LoadError;
pub use model::{ModelDescription, ReadError, file_uri, read_model_description};

use super::types::*;
use crate::unit::{Unit, UnitError};
use crate::variable::Variables;
use libloading::Library;
use library::Functions;
use std::ffi::{CStr, CString};
use std::path::Path;
use std::sync::Mutex;

/// The messages an instance logged.
struct LogSink {
    messages: Mutex<Vec<String>>,
    /// The text of the fmi2Warning messages not yet taken.
    warnings: Mutex<Vec<String>>,
}

/// A printf format without arguments as the text it prints: `%%` → `%`
/// (how grit's units, and any that follow FMI 2.0's advice, pass a message).
fn unescape_percent(format: &str) -> String {
    format.replace("%%", "%")
}

/// The logger handed to the library. FMI declares it variadic; grit's units
/// (and any unit following the standard's advice) pass the formatted message
/// and no format arguments, so the fixed arguments are all there is to read.
unsafe extern "C" fn collect_log(
    env: Fmi2ComponentEnvironment,
    _instance: Fmi2String,
    status: Fmi2Status,
    category: Fmi2String,
    message: Fmi2String,
) {
    let text = |s: Fmi2String| {
        if s.is_null() {
            String::new()
        } else {
            // SAFETY: the library passes NUL-terminated strings valid for the call.
            unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned()
        }
    };
    if env.is_null() {
        return;
    }
    // SAFETY: env is the LogSink boxed by SharedUnit::load, alive until the
    // instance is freed (the library calls the logger only before that).
    let sink = unsafe { &*(env as *const LogSink) };
    let message = unescape_percent(&text(message));
    if status == Fmi2Status::Warning
        && let Ok(mut w) = sink.warnings.lock()
    {
        w.push(message.clone());
    }
    if let Ok(mut m) = sink.messages.lock() {
        m.push(format!("[{status:?}] {}: {message}", text(category)));
    }
}

/// A unit in a shared library, behind the [`Unit`] trait.
pub struct SharedUnit {
    functions: Functions,
    component: Fmi2Component,
    description: ModelDescription,
    /// Kept alive while the instance exists: the library holds pointers to them.
    _callbacks: Box<Fmi2CallbackFunctions>,
    log: Box<LogSink>,
    _name: CString,
    // dropped last: the function pointers point into it
    _library: Library,
}

// SAFETY: grit's exported units may be called from any thread (one call at a
// time per instance, which `&mut self` guarantees for the stepping calls and
// the library's own checks guard for `get_real`).
unsafe impl Send for SharedUnit {}

impl SharedUnit {
    /// Loads the unpacked FMU in `fmu_dir` and instantiates it as `name`.
    pub fn load(fmu_dir: &Path, name: &str) -> Result<Self, LoadError> {
        let xml_path = fmu_dir.join("modelDescription.xml");
        let xml =
            std::fs::read_to_string(&xml_path).map_err(|source| LoadError::ReadDescription {
                path: xml_path.clone(),
                source,
            })?;
        let description =
            read_model_description(&xml).map_err(|source| LoadError::Description {
                path: xml_path.clone(),
                source,
            })?;
        let (library, library_path, functions) =
            library::open(fmu_dir, &description.model_identifier)?;
        let log = Box::new(LogSink {
            messages: Mutex::new(Vec::new()),
            warnings: Mutex::new(Vec::new()),
        });
        type Fixed = unsafe extern "C" fn(
            Fmi2ComponentEnvironment,
            Fmi2String,
            Fmi2Status,
            Fmi2String,
            Fmi2String,
        );
        // SAFETY: a C-variadic pointer called with only its fixed arguments
        // reaches a non-variadic function of the same fixed parameters
        // compatibly on the System V x86-64 ABI (the caller's extra %al is
        // ignored); stable Rust cannot define a variadic function itself.
        let logger = unsafe {
            std::mem::transmute::<
                Fixed,
                unsafe extern "C" fn(
                    Fmi2ComponentEnvironment,
                    Fmi2String,
                    Fmi2Status,
                    Fmi2String,
                    Fmi2String,
                    ...
                ),
            >(collect_log)
        };
        let callbacks = Box::new(Fmi2CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &*log as *const LogSink as Fmi2ComponentEnvironment,
        });
        let nul = |what| move |_| LoadError::Nul { what };
        let name_c = CString::new(name).map_err(nul("the instance name"))?;
        let guid = CString::new(description.guid.as_str()).map_err(nul("the GUID"))?;
        let resources = std::fs::canonicalize(fmu_dir.join("resources")).map_err(|source| {
            LoadError::Resources {
                fmu_dir: fmu_dir.to_path_buf(),
                source,
            }
        })?;
        let uri = CString::new(file_uri(&resources)).map_err(nul("the resource path"))?;
        // SAFETY: every pointer is valid for the call; callbacks and log live
        // in boxes owned by the returned SharedUnit, as long as the instance.
        let component = unsafe {
            (functions.instantiate)(
                name_c.as_ptr(),
                Fmi2Type::CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                &*callbacks,
                FMI2_FALSE,
                FMI2_FALSE,
            )
        };
        let unit = SharedUnit {
            functions,
            component,
            description,
            _callbacks: callbacks,
            log,
            _name: name_c,
            _library: library,
        };
        if component.is_null() {
            return Err(LoadError::Instantiate {
                path: library_path,
                messages: unit.messages().join("; "),
            });
        }
        Ok(unit)
    }

    /// What the model description says.
    pub fn description(&self) -> &ModelDescription {
        &self.description
    }

    /// The messages the instance logged so far.
    pub fn messages(&self) -> Vec<String> {
        self.log
            .messages
            .lock()
            .map(|m| m.clone())
            .unwrap_or_default()
    }

    fn check(&self, call: &str, status: Fmi2Status) -> Result<(), UnitError> {
        match status {
            Fmi2Status::Ok | Fmi2Status::Warning => Ok(()),
            other => {
                let last = self
                    .log
                    .messages
                    .lock()
                    .ok()
                    .and_then(|m| m.last().cloned())
                    .unwrap_or_default();
                Err(UnitError::StepFailed(format!(
                    "{call} returned {other:?}: {last}"
                )))
            }
        }
    }
}

impl Drop for SharedUnit {
    fn drop(&mut self) {
        if !self.component.is_null() {
            // SAFETY: the component came from fmi2Instantiate of this library
            // and is freed once.
            unsafe { (self.functions.free_instance)(self.component) };
        }
    }
}

fn as_char(b: bool) -> Fmi2Boolean {
    if b { FMI2_TRUE } else { FMI2_FALSE }
}

impl Unit for SharedUnit {
    fn variables(&self) -> &Variables {
        &self.description.variables
    }

    fn setup_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), UnitError> {
        // SAFETY: a live component of this library.
        let s = unsafe {
            (self.functions.setup_experiment)(
                self.component,
                FMI2_FALSE,
                0.0,
                start_time,
                as_char(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }

    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        // SAFETY: a live component of this library.
        let s = unsafe { (self.functions.enter_initialization_mode)(self.component) };
        self.check("fmi2EnterInitializationMode", s)
    }

    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        // SAFETY: a live component of this library.
        let s = unsafe { (self.functions.exit_initialization_mode)(self.component) };
        self.check("fmi2ExitInitializationMode", s)
    }

    fn get_real(&self, refs: &[u32], out: &mut [f64]) -> Result<(), UnitError> {
        crate::unit::check_lengths(crate::Call::GetReal, refs.len(), out.len())?;
        // SAFETY: refs and out hold refs.len() elements each.
        let s = unsafe {
            (self.functions.get_real)(self.component, refs.as_ptr(), refs.len(), out.as_mut_ptr())
        };
        self.check("fmi2GetReal", s)
    }

    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        crate::unit::check_lengths(crate::Call::SetReal, refs.len(), values.len())?;
        // SAFETY: refs and values hold refs.len() elements each.
        let s = unsafe {
            (self.functions.set_real)(self.component, refs.as_ptr(), refs.len(), values.as_ptr())
        };
        self.check("fmi2SetReal", s)
    }

    fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), UnitError> {
        // SAFETY: a live component of this library.
        let s = unsafe { (self.functions.do_step)(self.component, current_time, step, FMI2_TRUE) };
        self.check("fmi2DoStep", s)
    }

    fn terminate(&mut self) -> Result<(), UnitError> {
        // SAFETY: a live component of this library.
        let s = unsafe { (self.functions.terminate)(self.component) };
        self.check("fmi2Terminate", s)
    }

    /// The text of the messages the library logged with status fmi2Warning
    /// since the last call (fmi2DoStep returns fmi2Warning with them).
    fn take_warnings(&mut self) -> Vec<String> {
        self.log
            .warnings
            .lock()
            .map(|mut w| std::mem::take(&mut *w))
            .unwrap_or_default()
    }

    /// fmi2GetFMUstate, fmi2SerializedFMUstateSize, fmi2SerializeFMUstate,
    /// fmi2FreeFMUstate: the unit's serialized state.
    fn save_state(&self) -> Result<Vec<u8>, UnitError> {
        let f = &self.functions;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: a live component of this library; `state` is a NULL slot.
        let s = unsafe { (f.get_fmu_state)(self.component, &mut state) };
        self.check("fmi2GetFMUstate", s).map_err(as_state)?;
        let mut size = 0usize;
        // SAFETY: `state` is the unit's own, not yet freed.
        let s = unsafe { (f.serialized_fmu_state_size)(self.component, state, &mut size) };
        let mut bytes = vec![0u8; size];
        let result = self.check("fmi2SerializedFMUstateSize", s).and_then(|()| {
            // SAFETY: `state` is the unit's own; `bytes` has `size` writable bytes.
            let s = unsafe {
                (f.serialize_fmu_state)(self.component, state, bytes.as_mut_ptr().cast(), size)
            };
            self.check("fmi2SerializeFMUstate", s)
        });
        // SAFETY: `state` is the unit's own, freed once here.
        let s = unsafe { (f.free_fmu_state)(self.component, &mut state) };
        result
            .and_then(|()| self.check("fmi2FreeFMUstate", s))
            .map_err(as_state)?;
        Ok(bytes)
    }

    /// fmi2DeSerializeFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate.
    fn restore_state(&mut self, bytes: &[u8]) -> Result<(), UnitError> {
        let f = self.functions;
        let mut state: Fmi2FmuState = std::ptr::null_mut();
        // SAFETY: a live component; `bytes` has `len` readable bytes; `state` a NULL slot.
        let s = unsafe {
            (f.de_serialize_fmu_state)(
                self.component,
                bytes.as_ptr().cast(),
                bytes.len(),
                &mut state,
            )
        };
        self.check("fmi2DeSerializeFMUstate", s).map_err(as_state)?;
        // SAFETY: `state` is the unit's own, not yet freed.
        let s = unsafe { (f.set_fmu_state)(self.component, state) };
        let result = self.check("fmi2SetFMUstate", s);
        // SAFETY: `state` is the unit's own, freed once here.
        let s = unsafe { (f.free_fmu_state)(self.component, &mut state) };
        result
            .and_then(|()| self.check("fmi2FreeFMUstate", s))
            .map_err(as_state)
    }
}

/// A refusal of an FMU-state function, as a state error.
fn as_state(e: UnitError) -> UnitError {
    match e {
        UnitError::StepFailed(m) => UnitError::State(m),
        other => other,
    }
}

#[cfg(test)]
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_without_arguments_prints_single_percent_signs() {
        assert_eq!(unescape_percent("50%% of 100%%"), "50% of 100%");
        assert_eq!(
            unescape_percent(&super::super::export::escape_percent("a % b %% c")),
            "a % b %% c"
        );
    }
}
