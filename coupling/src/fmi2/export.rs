//! A [`Unit`] exported as an FMI 2.0 co-simulation shared library.
//!
//! [`crate::export_fmi2!`]`(MyUnit)` in a `cdylib` crate defines the 34 FMI 2.0
//! co-simulation functions (`fmi2Instantiate`, `fmi2DoStep`, …, see
//! [`FMI2_CO_SIMULATION_FUNCTIONS`](super::types::FMI2_CO_SIMULATION_FUNCTIONS))
//! with the standard C signatures; each one is a thin call into the generic
//! function of this module with the same name in snake case, so the logic is
//! written once, here.
//!
//! * The component (fmi2Component) is a `Box<Instance<U>>` turned into a raw
//!   pointer. Each instance owns its unit, its own rayon pool (built at
//!   instantiation with [`ExportedUnit::threads`] threads; every unit call runs
//!   in `pool.install`) and its logger: there is no global state, instances are
//!   independent, and an instance may be called from any thread (one call at a
//!   time, as FMI 2.0 requires).
//! * No panic crosses the C boundary: every entry point runs under
//!   `catch_unwind`. A panic gives fmi2Fatal and leaves the instance dead: every
//!   later call except fmi2FreeInstance gives fmi2Error with a log line. (The
//!   library must be built with `panic = "unwind"`, the default.)
//! * Every refusal (null component or array, unknown value reference, call out
//!   of life-cycle order, a unit error) gives fmi2Error and, where an instance
//!   or callbacks are known, a message through the importer's logger: status
//!   fmi2Error, category `logStatusError`, formatted in Rust and passed as the
//!   `message` argument with every `%` doubled and no format arguments. Errors
//!   are always logged; with debug logging on, each call is also logged with
//!   its arguments (status fmi2OK, category `logAll`).
//! * A step that succeeds with warnings ([`Unit::take_warnings`]) logs each
//!   one (status fmi2Warning, category `logStatusWarning`, always logged) and
//!   returns fmi2Warning.
//!
//! # Safety contract of the entry points
//!
//! The `unsafe fn`s of this module take the raw arguments of their FMI 2.0
//! function and rely on the caller keeping the FMI 2.0 contract:
//! * `c` is null or a component that [`instantiate`] (for the same `U`)
//!   returned and [`free_instance`] has not freed yet, used by one thread at a
//!   time (a null component is refused; a pointer to anything else is detected
//!   only on a best-effort basis, by a tag);
//! * an array argument with its length `n` is null (refused unless `n == 0`) or
//!   points to `n` valid elements, writable for output arrays;
//! * a string argument is null (refused) or a NUL-terminated string;
//! * the callback functions given to fmi2Instantiate are null or callable with
//!   their C signatures for the life of the instance.

use super::description::LOG_CATEGORIES;
use super::types::{
    FMI2_FALSE, FMI2_TYPES_PLATFORM, FMI2_VERSION, Fmi2Boolean, Fmi2Byte, Fmi2CallbackFunctions,
    Fmi2Component, Fmi2FmuState, Fmi2Real, Fmi2Status, Fmi2String, Fmi2ValueReference,
};
use crate::unit::{Unit, UnitError};
use std::any::Any;
use std::ffi::{CStr, CString, c_char, c_int};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// A unit a shared library can export.
pub trait ExportedUnit: Unit + Send + Sized + 'static {
    /// Builds the unit from the FMU's resources folder (fmuResourceLocation, a
    /// file:// URI already turned into a path); `guid` is the fmuGUID the
    /// importer gave — refuse a mismatch with the unit's own.
    fn instantiate(resources: &Path, guid: &str) -> Result<Self, String>;

    /// Threads of the instance's own rayon pool (default 1; 0 counts as 1).
    fn threads(&self) -> usize {
        1
    }
}

/// The tag at the start of every live instance ("gritfmi2"), cleared when freed.
const MAGIC: u64 = u64::from_be_bytes(*b"gritfmi2");

const LOG_WARNING: &CStr = c"logStatusWarning";
const LOG_ERROR: &CStr = c"logStatusError";
const LOG_FATAL: &CStr = c"logStatusFatal";
const LOG_ALL: &CStr = c"logAll";

/// The importer's logger and the instance's logging settings.
#[derive(Clone)]
struct Logger {
    /// instanceName, passed back with every message.
    name: CString,
    callbacks: Option<Fmi2CallbackFunctions>,
    /// fmi2SetDebugLogging's loggingOn (errors are logged anyway).
    on: bool,
    /// The categories fmi2SetDebugLogging enabled; `None`: all of them.
    categories: Option<Vec<String>>,
}

// SAFETY: the only part of Logger that is not Send is the componentEnvironment
// pointer inside the callbacks, which grit never dereferences: it only hands it
// back to the importer's logger, and FMI 2.0 makes the importer responsible for
// its callbacks, with calls on one instance never concurrent.
unsafe impl Send for Logger {}

impl Logger {
    fn new(name: CString, callbacks: Option<Fmi2CallbackFunctions>, on: bool) -> Self {
        Logger {
            name,
            callbacks,
            on,
            categories: None,
        }
    }

    fn emit(&self, status: Fmi2Status, category: &CStr, message: &str) {
        let Some(callbacks) = &self.callbacks else {
            return;
        };
        let Some(logger) = callbacks.logger else {
            return;
        };
        let text = CString::new(escape_percent(message)).unwrap_or_default();
        // SAFETY: `logger` is the importer's fmi2CallbackLogger (callable for the
        // life of the instance, contract of fmi2Instantiate); the three strings
        // are NUL-terminated and outlive the call; the message has no conversion
        // specification (every `%` doubled), so the logger reads no variadic
        // argument and passing none is correct.
        unsafe {
            logger(
                callbacks.component_environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                text.as_ptr(),
            )
        }
    }

    /// A warning of the unit ([`Unit::take_warnings`]): always logged, as it is.
    fn warning(&self, message: &str) {
        self.emit(Fmi2Status::Warning, LOG_WARNING, message);
    }

    /// An error: always logged.
    fn error(&self, message: &str) {
        self.emit(Fmi2Status::Error, LOG_ERROR, message);
    }

    /// A fatal error: always logged.
    fn fatal(&self, message: &str) {
        self.emit(Fmi2Status::Fatal, LOG_FATAL, message);
    }

    /// A debug trace line, formatted only when logging is on for `logAll`.
    fn trace(&self, message: impl FnOnce() -> String) {
        let enabled = self.on
            && self
                .categories
                .as_ref()
                .is_none_or(|c| c.iter().any(|c| c.as_bytes() == LOG_ALL.to_bytes()));
        if enabled {
            self.emit(Fmi2Status::Ok, LOG_ALL, &message());
        }
    }
}

/// `message` with every `%` doubled (it is a printf format without arguments)
/// and NUL bytes removed.
pub fn escape_percent(message: &str) -> String {
    let mut out = String::with_capacity(message.len() + 8);
    for c in message.chars() {
        match c {
            '%' => out.push_str("%%"),
            '\0' => {}
            c => out.push(c),
        }
    }
    out
}

/// One FMU instance: what an fmi2Component points to. `repr(C)` keeps the tag
/// first, where each entry point reads it before trusting the rest.
#[repr(C)]
pub struct Instance<U> {
    magic: u64,
    logger: Logger,
    guid: String,
    resources: PathBuf,
    /// Why the instance is unusable (a panic), if it is.
    dead: Option<String>,
    /// The unit's time: the start time after fmi2SetupExperiment, the end of
    /// the last successful communication step after fmi2DoStep.
    time: Option<f64>,
    pool: rayon::ThreadPool,
    unit: U,
}

/// An instance is Send when its unit is (checked at compile time).
#[allow(dead_code)]
fn instance_is_send<U: ExportedUnit>() {
    fn send<T: Send>() {}
    send::<Instance<U>>();
}

impl<U: ExportedUnit> Instance<U> {
    /// Runs `f` on the unit inside the instance's pool.
    fn run<T: Send>(
        &mut self,
        f: impl FnOnce(&mut U) -> Result<T, UnitError> + Send,
    ) -> Result<T, String> {
        let unit = &mut self.unit;
        self.pool.install(|| f(unit)).map_err(|e| e.to_string())
    }
}

/// The text of a panic payload.
fn panic_message(payload: &(dyn Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_string()
    }
}

/// `message` prefixed with the function name, unless it starts with it.
fn prefixed(function: &str, message: String) -> String {
    if message.starts_with(function) {
        message
    } else {
        format!("{function}: {message}")
    }
}

/// The live instance behind `c`, or `None` for a null or untagged pointer.
///
/// # Safety
/// `c` is null or a component of [`instantiate`]`::<U>` not yet freed, not in
/// use by another thread.
unsafe fn instance<'a, U>(c: Fmi2Component) -> Option<&'a mut Instance<U>> {
    let p = c.cast::<Instance<U>>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: by the contract above, a non-null `c` points to a live
    // Instance<U> (repr(C): the tag is its first 8 bytes); only the tag is read
    // before it has been checked.
    if unsafe { std::ptr::addr_of!((*p).magic).read() } != MAGIC {
        return None;
    }
    // SAFETY: a tagged, live Instance<U> that no one else is using.
    Some(unsafe { &mut *p })
}

/// Runs `body` on the live instance behind `c`, under `catch_unwind`: Ok →
/// fmi2OK; Err(message) → fmi2Error with the message logged; a panic →
/// fmi2Fatal, logged, and the instance dead; a null component or a dead
/// instance → fmi2Error.
///
/// # Safety
/// As [`instance`].
unsafe fn with_instance<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance<U>) -> Result<(), String>,
) -> Fmi2Status {
    // SAFETY: forwarded from this function's contract.
    unsafe {
        with_instance_status::<U>(c, function, |instance| {
            body(instance).map(|()| Fmi2Status::Ok)
        })
    }
}

/// As [`with_instance`], with the status of a successful `body` chosen by it
/// (fmi2OK or fmi2Warning).
///
/// # Safety
/// As [`instance`].
unsafe fn with_instance_status<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    body: impl FnOnce(&mut Instance<U>) -> Result<Fmi2Status, String>,
) -> Fmi2Status {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: forwarded from this function's contract.
        let Some(instance) = (unsafe { instance::<U>(c) }) else {
            // no instance, so no logger to tell
            return Fmi2Status::Error;
        };
        if let Some(reason) = &instance.dead {
            instance.logger.error(&format!(
                "{function}: the instance is unusable after an earlier failure ({reason}); only fmi2FreeInstance is allowed"
            ));
            return Fmi2Status::Error;
        }
        match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
            Ok(Ok(status)) => status,
            Ok(Err(message)) => {
                instance.logger.error(&prefixed(function, message));
                Fmi2Status::Error
            }
            Err(payload) => {
                let reason = format!("{function} panicked: {}", panic_message(&*payload));
                instance.logger.fatal(&reason);
                instance.dead = Some(reason);
                Fmi2Status::Fatal
            }
        }
    }));
    outcome.unwrap_or(Fmi2Status::Fatal)
}

/// The slice of `n` elements at `ptr`; refused when `ptr` is null (unless
/// `n == 0`), misaligned or `n` is too large.
///
/// # Safety
/// A non-null `ptr` points to `n` valid elements that stay valid and unwritten
/// for `'a`.
unsafe fn slice_in<'a, T>(ptr: *const T, n: usize, name: &str) -> Result<&'a [T], String> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, name)?;
    // SAFETY: non-null, aligned, n elements by the contract above, and
    // n * size_of::<T>() ≤ isize::MAX (checked).
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// As [`slice_in`], for an output array.
///
/// # Safety
/// A non-null `ptr` points to `n` writable elements used by no one else for `'a`.
unsafe fn slice_out<'a, T>(ptr: *mut T, n: usize, name: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, name)?;
    // SAFETY: as in slice_in, and the elements are writable and unaliased.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

fn check_array<T>(ptr: *const T, n: usize, name: &str) -> Result<(), String> {
    if ptr.is_null() {
        return Err(format!("the array {name} is NULL but has {n} elements"));
    }
    if !ptr.is_aligned() {
        return Err(format!("the array {name} is not aligned"));
    }
    if n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(format!("the array {name} has an impossible length {n}"));
    }
    Ok(())
}

/// The string at `ptr`, or an error naming the argument when it is null.
///
/// # Safety
/// A non-null `ptr` is a NUL-terminated string valid for `'a`.
unsafe fn c_string<'a>(ptr: Fmi2String, name: &str) -> Result<&'a CStr, String> {
    if ptr.is_null() {
        return Err(format!("{name} is NULL"));
    }
    // SAFETY: non-null and NUL-terminated by the contract above.
    Ok(unsafe { CStr::from_ptr(ptr) })
}

fn status_kind_name(kind: c_int) -> String {
    match kind {
        0 => "fmi2DoStepStatus".into(),
        1 => "fmi2PendingStatus".into(),
        2 => "fmi2LastSuccessfulTime".into(),
        3 => "fmi2Terminated".into(),
        k => format!("the unknown status kind {k}"),
    }
}

/// Turns fmuResourceLocation, a `file:` URI (`file:///path/to/resources/`,
/// `file:/path`, `file://localhost/path`, percent-encoded, trailing slash
/// optional), into a path without trailing slash. Refused: another scheme, a
/// remote host, a relative or empty path, a bad or NUL percent-escape.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let not_file = || format!("'{uri}' is not a file:// URI");
    let (scheme, rest) = uri.split_once(':').ok_or_else(not_file)?;
    if !scheme.eq_ignore_ascii_case("file") {
        return Err(not_file());
    }
    let path = match rest.strip_prefix("//") {
        Some(after) => {
            let (host, path) = after.split_at(after.find('/').unwrap_or(after.len()));
            if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
                return Err(format!(
                    "'{uri}' names the host '{host}': only local files are supported"
                ));
            }
            path
        }
        None => rest,
    };
    if !path.starts_with('/') {
        return Err(format!("'{uri}' has no absolute path"));
    }
    let mut bytes = Vec::with_capacity(path.len());
    let raw = path.as_bytes();
    let mut i = 0;
    while i < raw.len() {
        if raw[i] == b'%' {
            let hex = raw
                .get(i + 1..i + 3)
                .and_then(|h| std::str::from_utf8(h).ok())
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("'{uri}' has a bad percent-escape at byte {i}"))?;
            if hex == 0 {
                return Err(format!("'{uri}' contains an encoded NUL byte"));
            }
            bytes.push(hex);
            i += 3;
        } else {
            bytes.push(raw[i]);
            i += 1;
        }
    }
    while bytes.len() > 1 && bytes.last() == Some(&b'/') {
        bytes.pop();
    }
    bytes_to_path(bytes, uri)
}

#[cfg(unix)]
fn bytes_to_path(bytes: Vec<u8>, _uri: &str) -> Result<PathBuf, String> {
    use std::os::unix::ffi::OsStringExt;
    Ok(PathBuf::from(std::ffi::OsString::from_vec(bytes)))
}

#[cfg(not(unix))]
fn bytes_to_path(bytes: Vec<u8>, uri: &str) -> Result<PathBuf, String> {
    let s = String::from_utf8(bytes).map_err(|_| format!("'{uri}' is not UTF-8 once decoded"))?;
    // file:///C:/dir → C:/dir
    let b = s.as_bytes();
    if b.len() >= 3 && b[0] == b'/' && b[1].is_ascii_alphabetic() && b[2] == b':' {
        return Ok(PathBuf::from(&s[1..]));
    }
    Ok(PathBuf::from(s))
}

fn build_pool(threads: usize) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .thread_name(|i| format!("grit-fmi2-{i}"))
        // a panicking rayon::spawn task would abort the host by default
        .panic_handler(|_| {})
        .build()
        .map_err(|e| format!("cannot start a pool of {threads} threads: {e}"))
}

// ---------------------------------------------------------------------------
// The entry points, in the order of FMI2_CO_SIMULATION_FUNCTIONS.

/// fmi2GetTypesPlatform: `"default"` (static, NUL-terminated).
pub fn get_types_platform() -> *const c_char {
    FMI2_TYPES_PLATFORM.as_ptr()
}

/// fmi2GetVersion: `"2.0"` (static, NUL-terminated).
pub fn get_version() -> *const c_char {
    FMI2_VERSION.as_ptr()
}

/// fmi2SetDebugLogging: stores loggingOn and the enabled categories (none
/// given: all); an unknown category is refused.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn set_debug_logging<U: ExportedUnit>(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n_categories: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: the module contract covers `c` and the `categories` array.
    unsafe {
        with_instance::<U>(c, "fmi2SetDebugLogging", |instance| {
            let names = slice_in(categories, n_categories, "categories")?;
            let mut enabled = Vec::with_capacity(names.len());
            for (k, &name) in names.iter().enumerate() {
                let name = c_string(name, &format!("categories[{k}]"))?.to_string_lossy();
                if !LOG_CATEGORIES.iter().any(|(known, _)| *known == name) {
                    let known: Vec<&str> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(format!(
                        "unknown log category '{name}' (this unit has {})",
                        known.join(", ")
                    ));
                }
                enabled.push(name.into_owned());
            }
            instance.logger.on = logging_on != FMI2_FALSE;
            instance.logger.categories = (!enabled.is_empty()).then_some(enabled);
            instance.logger.trace(|| {
                format!(
                    "fmi2SetDebugLogging(loggingOn = {logging_on}, nCategories = {n_categories})"
                )
            });
            Ok(())
        })
    }
}

/// fmi2Instantiate: a co-simulation instance of `U` built by
/// [`ExportedUnit::instantiate`] from the resources folder, or NULL (with a
/// message through the logger, if any) for a null instanceName, fmuGUID or
/// fmuResourceLocation, fmuType ModelExchange, a bad URI, a unit that refuses
/// or panics.
///
/// `fmu_type` is the fmi2Type enum as its C `int`, so that any value is safe.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `functions` is null or points to an fmi2CallbackFunctions, copied here.
pub unsafe fn instantiate<U: ExportedUnit>(
    instance_name: Fmi2String,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: `functions` is null or points to a valid
        // fmi2CallbackFunctions (module contract); it is copied out.
        let callbacks = (!functions.is_null()).then(|| unsafe { *functions });
        // SAFETY: the strings are null or NUL-terminated (module contract).
        let name = unsafe { c_string(instance_name, "instanceName") };
        let mut logger = Logger::new(
            name.as_ref().map(|n| (*n).to_owned()).unwrap_or_default(),
            callbacks,
            logging_on != FMI2_FALSE,
        );
        // SAFETY: as above.
        match unsafe { new_instance::<U>(&mut logger, name, fmu_type, guid, resource_location) } {
            Ok(instance) => Box::into_raw(Box::new(instance)).cast(),
            Err(message) => {
                logger.error(&prefixed("fmi2Instantiate", message));
                std::ptr::null_mut()
            }
        }
    }));
    outcome.unwrap_or(std::ptr::null_mut())
}

/// The checks and the construction of fmi2Instantiate.
///
/// # Safety
/// `guid` and `resource_location` are null or NUL-terminated.
unsafe fn new_instance<U: ExportedUnit>(
    logger: &mut Logger,
    name: Result<&CStr, String>,
    fmu_type: c_int,
    guid: Fmi2String,
    resource_location: Fmi2String,
) -> Result<Instance<U>, String> {
    name?;
    match fmu_type {
        1 => {}
        0 => {
            return Err(
                "fmuType fmi2ModelExchange is not supported: this is a co-simulation unit".into(),
            );
        }
        t => return Err(format!("unknown fmuType {t}")),
    }
    // SAFETY: null or NUL-terminated (contract above).
    let guid = unsafe { c_string(guid, "fmuGUID") }?
        .to_str()
        .map_err(|_| "fmuGUID is not UTF-8".to_string())?
        .to_string();
    // SAFETY: as above.
    let location = unsafe { c_string(resource_location, "fmuResourceLocation") }?;
    let location = location
        .to_str()
        .map_err(|_| "fmuResourceLocation is not UTF-8".to_string())?;
    let resources = file_uri_to_path(location).map_err(|e| format!("fmuResourceLocation {e}"))?;

    let pool = build_pool(1)?;
    let built = catch_unwind(AssertUnwindSafe(|| {
        pool.install(|| U::instantiate(&resources, &guid))
    }));
    let unit = match built {
        Ok(result) => result?,
        Err(payload) => {
            return Err(format!(
                "building {} panicked: {}",
                std::any::type_name::<U>(),
                panic_message(&*payload)
            ));
        }
    };
    let threads = unit.threads().max(1);
    let pool = if threads == 1 {
        pool
    } else {
        build_pool(threads)?
    };
    logger.trace(|| {
        format!(
            "fmi2Instantiate: {} from {} with {threads} thread(s)",
            std::any::type_name::<U>(),
            resources.display()
        )
    });
    Ok(Instance {
        magic: MAGIC,
        logger: logger.clone(),
        guid,
        resources,
        dead: None,
        time: None,
        pool,
        unit,
    })
}

/// fmi2FreeInstance: drops the instance (its unit and its pool); null is a
/// no-op. Allowed on a dead instance.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points); `c` is
/// not used again.
pub unsafe fn free_instance<U: ExportedUnit>(c: Fmi2Component) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: module contract.
        let Some(instance) = (unsafe { instance::<U>(c) }) else {
            return;
        };
        instance.magic = 0;
        let logger = instance.logger.clone();
        // SAFETY: `c` came from Box::into_raw in `instantiate` (its tag was
        // intact) and the caller gives it up.
        let boxed = unsafe { Box::from_raw(c.cast::<Instance<U>>()) };
        if let Err(payload) = catch_unwind(AssertUnwindSafe(move || drop(boxed))) {
            logger.error(&format!(
                "fmi2FreeInstance: dropping the unit panicked: {}",
                panic_message(&*payload)
            ));
        }
    }));
}

/// fmi2SetupExperiment → [`Unit::setup_experiment`] (the tolerance is not used).
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn setup_experiment<U: ExportedUnit>(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2SetupExperiment", |instance| {
            let stop = (stop_time_defined != FMI2_FALSE).then_some(stop_time);
            instance.logger.trace(|| {
                format!(
                    "fmi2SetupExperiment(toleranceDefined = {tolerance_defined}, tolerance = {tolerance:e}, \
                     startTime = {start_time:e}, stopTimeDefined = {stop_time_defined}, stopTime = {stop_time:e})"
                )
            });
            instance.run(|u| u.setup_experiment(start_time, stop))?;
            instance.time = Some(start_time);
            Ok(())
        })
    }
}

/// One life-cycle call without arguments.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
unsafe fn simple_call<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    call: fn(&mut U) -> Result<(), UnitError>,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, function, |instance| {
            instance.logger.trace(|| format!("{function}()"));
            instance.run(call)
        })
    }
}

/// fmi2EnterInitializationMode → [`Unit::enter_initialization_mode`].
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn enter_initialization_mode<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        simple_call::<U>(
            c,
            "fmi2EnterInitializationMode",
            U::enter_initialization_mode,
        )
    }
}

/// fmi2ExitInitializationMode → [`Unit::exit_initialization_mode`].
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn exit_initialization_mode<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe { simple_call::<U>(c, "fmi2ExitInitializationMode", U::exit_initialization_mode) }
}

/// fmi2Terminate → [`Unit::terminate`].
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn terminate<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe { simple_call::<U>(c, "fmi2Terminate", U::terminate) }
}

/// fmi2Reset: the unit rebuilt by [`ExportedUnit::instantiate`] from the same
/// resources and GUID (back to the instantiated state; the pool is kept). If
/// the rebuild fails, the old unit stays as it was.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn reset<U: ExportedUnit>(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2Reset", |instance| {
            instance.logger.trace(|| "fmi2Reset()".into());
            let Instance {
                pool,
                resources,
                guid,
                ..
            } = &*instance;
            let unit = pool.install(|| U::instantiate(resources, guid))?;
            instance.unit = unit;
            instance.time = None;
            Ok(())
        })
    }
}

/// fmi2GetReal → [`Unit::get_real`].
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn get_real<U: ExportedUnit>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: module contract (`vr` readable, `value` writable, nvr elements).
    unsafe {
        with_instance::<U>(c, "fmi2GetReal", |instance| {
            let refs = slice_in(vr, nvr, "vr")?;
            let out = slice_out(value, nvr, "value")?;
            instance.run(|u| u.get_real(refs, out))?;
            instance
                .logger
                .trace(|| format!("fmi2GetReal(vr = {refs:?}) = {out:?}"));
            Ok(())
        })
    }
}

/// fmi2SetReal → [`Unit::set_real`].
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn set_real<U: ExportedUnit>(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: module contract (`vr` and `value` readable, nvr elements).
    unsafe {
        with_instance::<U>(c, "fmi2SetReal", |instance| {
            let refs = slice_in(vr, nvr, "vr")?;
            let values = slice_in(value, nvr, "value")?;
            instance
                .logger
                .trace(|| format!("fmi2SetReal(vr = {refs:?}, value = {values:?})"));
            instance.run(|u| u.set_real(refs, values))
        })
    }
}

/// fmi2Get/SetInteger, fmi2Get/SetBoolean, fmi2Get/SetString: the unit has only
/// Real variables, so `nvr == 0` is fmi2OK and any reference is unknown
/// (fmi2Error). The value array is not touched.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn no_variables<U: ExportedUnit>(
    c: Fmi2Component,
    function: &'static str,
    vr: *const Fmi2ValueReference,
    nvr: usize,
) -> Fmi2Status {
    // SAFETY: module contract (`vr` readable, nvr elements).
    unsafe {
        with_instance::<U>(c, function, |instance| {
            let refs = slice_in(vr, nvr, "vr")?;
            instance
                .logger
                .trace(|| format!("{function}(vr = {refs:?})"));
            let kind = function
                .trim_start_matches("fmi2Get")
                .trim_start_matches("fmi2Set");
            match refs.first() {
                None => Ok(()),
                Some(r) => Err(format!(
                    "unknown value reference {r} (this unit has no {kind} variables)"
                )),
            }
        })
    }
}

/// A function this unit does not support: fmi2Error with the log line
/// "`function` is not supported by this unit".
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn unsupported<U: ExportedUnit>(c: Fmi2Component, function: &'static str) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, function, |_| {
            Err(format!("{function} is not supported by this unit"))
        })
    }
}

/// Tag of an FMU state made by this module.
const STATE_MAGIC: u64 = u64::from_be_bytes(*b"gritstat");

/// An FMU state (fmi2FMUstate): the bytes of [`Unit::save_state`], behind a
/// tag. The importer holds it as a raw pointer from fmi2GetFMUstate or
/// fmi2DeSerializeFMUstate until fmi2FreeFMUstate.
#[repr(C)]
struct FmuState {
    magic: u64,
    bytes: Vec<u8>,
}

/// The FMU state behind `state`, or an error for a null or untagged pointer.
///
/// # Safety
/// `state` is null or an FMU state of this module not yet freed.
unsafe fn fmu_state<'a>(state: Fmi2FmuState, name: &str) -> Result<&'a mut FmuState, String> {
    let p = state.cast::<FmuState>();
    if p.is_null() || !p.is_aligned() {
        return Err(format!("{name} is NULL (or not an FMU state of this unit)"));
    }
    // SAFETY: by the contract above a non-null `state` points to a live
    // FmuState (repr(C): the tag is its first 8 bytes).
    if unsafe { std::ptr::addr_of!((*p).magic).read() } != STATE_MAGIC {
        return Err(format!("{name} is not an FMU state of this unit"));
    }
    // SAFETY: a tagged, live FmuState that only this call uses.
    Ok(unsafe { &mut *p })
}

/// Stores `bytes` in `*slot`: into the state already there (FMI 2.0: a
/// non-NULL `*FMUstate` is updated), else a new one.
///
/// # Safety
/// `slot` is null (refused) or writable; `*slot` is null or an FMU state of
/// this module not yet freed.
unsafe fn store_state(slot: *mut Fmi2FmuState, bytes: Vec<u8>) -> Result<(), String> {
    if slot.is_null() {
        return Err("FMUstate is NULL".into());
    }
    // SAFETY: `slot` is non-null and writable by the contract above.
    let current = unsafe { *slot };
    if current.is_null() {
        let boxed = Box::new(FmuState {
            magic: STATE_MAGIC,
            bytes,
        });
        // SAFETY: as above.
        unsafe { *slot = Box::into_raw(boxed).cast() };
    } else {
        // SAFETY: a non-null `*slot` is an FMU state of this module (contract).
        unsafe { fmu_state(current, "*FMUstate")? }.bytes = bytes;
    }
    Ok(())
}

/// fmi2GetFMUstate → [`Unit::save_state`] into `*state` (a new state when
/// `*state` is NULL, else the one there is overwritten).
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `state` is null or writable, `*state` null or an FMU state of this unit.
pub unsafe fn get_fmu_state<U: ExportedUnit>(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2GetFMUstate", |instance| {
            instance.logger.trace(|| "fmi2GetFMUstate".to_string());
            let bytes = instance.run(|u| u.save_state())?;
            // SAFETY: `state` per this function's contract.
            store_state(state, bytes)
        })
    }
}

/// fmi2SetFMUstate → [`Unit::restore_state`] (refused, nothing changed, for
/// a state of another unit or version).
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `state` is null or an FMU state of this unit not yet freed.
pub unsafe fn set_fmu_state<U: ExportedUnit>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2SetFMUstate", |instance| {
            instance.logger.trace(|| "fmi2SetFMUstate".to_string());
            // SAFETY: `state` per this function's contract.
            let bytes = &fmu_state(state, "FMUstate")?.bytes;
            instance.run(|u| u.restore_state(bytes))
        })
    }
}

/// fmi2FreeFMUstate: frees `*state` and sets it to NULL (a NULL `*state` is
/// a no-op).
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `state` is null or writable, `*state` null or an FMU state of this unit.
pub unsafe fn free_fmu_state<U: ExportedUnit>(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2FreeFMUstate", |instance| {
            instance.logger.trace(|| "fmi2FreeFMUstate".to_string());
            if state.is_null() {
                return Err("FMUstate is NULL".into());
            }
            // SAFETY: non-null and writable per this function's contract.
            let current = *state;
            if current.is_null() {
                return Ok(());
            }
            // SAFETY: `*state` is an FMU state of this unit (contract).
            let s = fmu_state(current, "*FMUstate")?;
            s.magic = 0;
            // SAFETY: made by Box::into_raw in store_state or de_serialize,
            // tagged (checked above) and freed only here, once: `*state` is
            // set to NULL.
            drop(Box::from_raw(current.cast::<FmuState>()));
            // SAFETY: as above.
            *state = std::ptr::null_mut();
            Ok(())
        })
    }
}

/// fmi2SerializedFMUstateSize: the bytes of `state`.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `state` is an FMU state of this unit, `size` null or writable.
pub unsafe fn serialized_fmu_state_size<U: ExportedUnit>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2SerializedFMUstateSize", |_| {
            // SAFETY: `state` and `size` per this function's contract.
            let len = fmu_state(state, "FMUstate")?.bytes.len();
            let out = slice_out(size, 1, "size")?;
            out[0] = len;
            Ok(())
        })
    }
}

/// fmi2SerializeFMUstate: copies the bytes of `state` into `out` (`size`
/// must be [`serialized_fmu_state_size`]'s).
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `state` is an FMU state of this unit, `out` null or `size` writable bytes.
pub unsafe fn serialize_fmu_state<U: ExportedUnit>(
    c: Fmi2Component,
    state: Fmi2FmuState,
    out: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2SerializeFMUstate", |_| {
            // SAFETY: `state` and `out` per this function's contract.
            let bytes = &fmu_state(state, "FMUstate")?.bytes;
            if size != bytes.len() {
                return Err(format!(
                    "size = {size}, but the state takes {} bytes (fmi2SerializedFMUstateSize)",
                    bytes.len()
                ));
            }
            let out = slice_out(out.cast::<u8>(), size, "serializedState")?;
            out.copy_from_slice(bytes);
            Ok(())
        })
    }
}

/// fmi2DeSerializeFMUstate: a state from the bytes of fmi2SerializeFMUstate
/// (of this unit's kind and grit version: refused otherwise, with the
/// reason) into `*state`, as fmi2GetFMUstate does.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `bytes` null or `size` readable bytes, `state` null or writable, `*state`
/// null or an FMU state of this unit.
pub unsafe fn de_serialize_fmu_state<U: ExportedUnit>(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2DeSerializeFMUstate", |_| {
            // SAFETY: `bytes` per this function's contract.
            let data = slice_in(bytes.cast::<u8>(), size, "serializedState")?;
            crate::state::check_header(data)?;
            // SAFETY: `state` per this function's contract.
            store_state(state, data.to_vec())
        })
    }
}

/// fmi2DoStep → [`Unit::do_step`] (synchronous; noSetFMUStatePriorToCurrentPoint
/// is not used: a state taken before the step stays valid). The warnings of
/// the step ([`Unit::take_warnings`]) are logged one by one (fmi2Warning,
/// `logStatusWarning`), and the step then returns fmi2Warning.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points).
pub unsafe fn do_step<U: ExportedUnit>(
    c: Fmi2Component,
    current_communication_point: Fmi2Real,
    communication_step_size: Fmi2Real,
    no_set_fmu_state_prior_to_current_point: Fmi2Boolean,
) -> Fmi2Status {
    let (t, h) = (current_communication_point, communication_step_size);
    // SAFETY: module contract.
    unsafe {
        with_instance_status::<U>(c, "fmi2DoStep", |instance| {
            instance.logger.trace(|| {
                format!(
                    "fmi2DoStep(currentCommunicationPoint = {t:e}, communicationStepSize = {h:e}, \
                     noSetFMUStatePriorToCurrentPoint = {no_set_fmu_state_prior_to_current_point})"
                )
            });
            instance.run(|u| u.do_step(t, h))?;
            instance.time = Some(t + h);
            let warnings = instance.unit.take_warnings();
            for w in &warnings {
                instance.logger.warning(w);
            }
            Ok(if warnings.is_empty() {
                Fmi2Status::Ok
            } else {
                Fmi2Status::Warning
            })
        })
    }
}

/// fmi2GetRealStatus: fmi2LastSuccessfulTime is the unit's time (the start time
/// after fmi2SetupExperiment, the end of the last successful step after
/// fmi2DoStep); other kinds are not supported.
///
/// `kind` is the fmi2StatusKind enum as its C `int`, so that any value is safe.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `value` is null (refused) or writable.
pub unsafe fn get_real_status<U: ExportedUnit>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2GetRealStatus", |instance| {
            if kind != 2 {
                return Err(format!(
                    "fmi2GetRealStatus({}) is not supported by this unit",
                    status_kind_name(kind)
                ));
            }
            let out = slice_out(value, 1, "value")?;
            let time = instance.time.ok_or(
                "fmi2LastSuccessfulTime is not known before fmi2SetupExperiment".to_string(),
            )?;
            out[0] = time;
            instance
                .logger
                .trace(|| format!("fmi2GetRealStatus(fmi2LastSuccessfulTime) = {time:e}"));
            Ok(())
        })
    }
}

/// fmi2GetBooleanStatus: fmi2Terminated is fmi2False (the unit never asks to
/// stop); other kinds are not supported.
///
/// `kind` is the fmi2StatusKind enum as its C `int`, so that any value is safe.
///
/// # Safety
/// See the [module contract](self#safety-contract-of-the-entry-points);
/// `value` is null (refused) or writable.
pub unsafe fn get_boolean_status<U: ExportedUnit>(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, "fmi2GetBooleanStatus", |instance| {
            if kind != 3 {
                return Err(format!(
                    "fmi2GetBooleanStatus({}) is not supported by this unit",
                    status_kind_name(kind)
                ));
            }
            slice_out(value, 1, "value")?[0] = FMI2_FALSE;
            instance
                .logger
                .trace(|| "fmi2GetBooleanStatus(fmi2Terminated) = fmi2False".into());
            Ok(())
        })
    }
}

/// Defines the 34 FMI 2.0 co-simulation functions for the unit type `$unit`
/// (an [`ExportedUnit`](crate::fmi2::export::ExportedUnit)), each
/// `#[unsafe(no_mangle)] pub unsafe extern "C"` with the standard C signature
/// and a thin call into [`crate::fmi2::export`]. Invoke it once, at the top
/// level of a `cdylib` crate (`crate-type = ["cdylib"]`, `panic = "unwind"`):
///
/// ```ignore
/// grit_coupling::export_fmi2!(my_crate::MyUnit);
/// ```
///
/// The enum arguments fmuType and fmi2StatusKind are taken as their C `int`
/// (the same ABI), so that an out-of-range value is refused instead of being
/// undefined behaviour.
#[macro_export]
macro_rules! export_fmi2 {
    ($unit:ty) => {
        /// fmi2GetTypesPlatform.
        ///
        /// # Safety
        /// None needed: no arguments, returns a static string.
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetTypesPlatform() -> *const ::std::ffi::c_char {
            $crate::fmi2::export::get_types_platform()
        }

        /// fmi2GetVersion.
        ///
        /// # Safety
        /// None needed: no arguments, returns a static string.
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetVersion() -> *const ::std::ffi::c_char {
            $crate::fmi2::export::get_version()
        }

        /// fmi2SetDebugLogging.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetDebugLogging(
            c: $crate::fmi2::types::Fmi2Component,
            loggingOn: $crate::fmi2::types::Fmi2Boolean,
            nCategories: usize,
            categories: *const $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::set_debug_logging::<$unit>(
                    c,
                    loggingOn,
                    nCategories,
                    categories,
                )
            }
        }

        /// fmi2Instantiate.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Instantiate(
            instanceName: $crate::fmi2::types::Fmi2String,
            fmuType: ::std::ffi::c_int,
            fmuGUID: $crate::fmi2::types::Fmi2String,
            fmuResourceLocation: $crate::fmi2::types::Fmi2String,
            functions: *const $crate::fmi2::types::Fmi2CallbackFunctions,
            visible: $crate::fmi2::types::Fmi2Boolean,
            loggingOn: $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Component {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::instantiate::<$unit>(
                    instanceName,
                    fmuType,
                    fmuGUID,
                    fmuResourceLocation,
                    functions,
                    visible,
                    loggingOn,
                )
            }
        }

        /// fmi2FreeInstance.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeInstance(c: $crate::fmi2::types::Fmi2Component) {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::free_instance::<$unit>(c) }
        }

        /// fmi2SetupExperiment.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetupExperiment(
            c: $crate::fmi2::types::Fmi2Component,
            toleranceDefined: $crate::fmi2::types::Fmi2Boolean,
            tolerance: $crate::fmi2::types::Fmi2Real,
            startTime: $crate::fmi2::types::Fmi2Real,
            stopTimeDefined: $crate::fmi2::types::Fmi2Boolean,
            stopTime: $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::setup_experiment::<$unit>(
                    c,
                    toleranceDefined,
                    tolerance,
                    startTime,
                    stopTimeDefined,
                    stopTime,
                )
            }
        }

        /// fmi2EnterInitializationMode.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2EnterInitializationMode(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::enter_initialization_mode::<$unit>(c) }
        }

        /// fmi2ExitInitializationMode.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2ExitInitializationMode(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::exit_initialization_mode::<$unit>(c) }
        }

        /// fmi2Terminate.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Terminate(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::terminate::<$unit>(c) }
        }

        /// fmi2Reset.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2Reset(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::reset::<$unit>(c) }
        }

        /// fmi2GetReal.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetReal(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            value: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_real::<$unit>(c, vr, nvr, value) }
        }

        /// fmi2GetInteger.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetInteger(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::fmi2::types::Fmi2Integer,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2GetInteger", vr, nvr) }
        }

        /// fmi2GetBoolean.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetBoolean(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2GetBoolean", vr, nvr) }
        }

        /// fmi2GetString.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetString(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *mut $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2GetString", vr, nvr) }
        }

        /// fmi2SetReal.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetReal(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            value: *const $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::set_real::<$unit>(c, vr, nvr, value) }
        }

        /// fmi2SetInteger.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetInteger(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::fmi2::types::Fmi2Integer,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2SetInteger", vr, nvr) }
        }

        /// fmi2SetBoolean.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetBoolean(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2SetBoolean", vr, nvr) }
        }

        /// fmi2SetString.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetString(
            c: $crate::fmi2::types::Fmi2Component,
            vr: *const $crate::fmi2::types::Fmi2ValueReference,
            nvr: usize,
            _value: *const $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::no_variables::<$unit>(c, "fmi2SetString", vr, nvr) }
        }

        /// fmi2GetFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: *mut $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_fmu_state::<$unit>(c, FMUstate) }
        }

        /// fmi2SetFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::set_fmu_state::<$unit>(c, FMUstate) }
        }

        /// fmi2FreeFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2FreeFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: *mut $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::free_fmu_state::<$unit>(c, FMUstate) }
        }

        /// fmi2SerializedFMUstateSize (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: $crate::fmi2::types::Fmi2FmuState,
            size: *mut usize,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::serialized_fmu_state_size::<$unit>(c, FMUstate, size) }
        }

        /// fmi2SerializeFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SerializeFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            FMUstate: $crate::fmi2::types::Fmi2FmuState,
            serializedState: *mut $crate::fmi2::types::Fmi2Byte,
            size: usize,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::serialize_fmu_state::<$unit>(
                    c,
                    FMUstate,
                    serializedState,
                    size,
                )
            }
        }

        /// fmi2DeSerializeFMUstate (grit_coupling::fmi2::export).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
            c: $crate::fmi2::types::Fmi2Component,
            serializedState: *const $crate::fmi2::types::Fmi2Byte,
            size: usize,
            FMUstate: *mut $crate::fmi2::types::Fmi2FmuState,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::de_serialize_fmu_state::<$unit>(
                    c,
                    serializedState,
                    size,
                    FMUstate,
                )
            }
        }

        /// fmi2GetDirectionalDerivative: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
            c: $crate::fmi2::types::Fmi2Component,
            _vUnknown_ref: *const $crate::fmi2::types::Fmi2ValueReference,
            _nUnknown: usize,
            _vKnown_ref: *const $crate::fmi2::types::Fmi2ValueReference,
            _nKnown: usize,
            _dvKnown: *const $crate::fmi2::types::Fmi2Real,
            _dvUnknown: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetDirectionalDerivative") }
        }

        /// fmi2SetRealInputDerivatives: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
            c: $crate::fmi2::types::Fmi2Component,
            _vr: *const $crate::fmi2::types::Fmi2ValueReference,
            _nvr: usize,
            _order: *const $crate::fmi2::types::Fmi2Integer,
            _value: *const $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2SetRealInputDerivatives") }
        }

        /// fmi2GetRealOutputDerivatives: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
            c: $crate::fmi2::types::Fmi2Component,
            _vr: *const $crate::fmi2::types::Fmi2ValueReference,
            _nvr: usize,
            _order: *const $crate::fmi2::types::Fmi2Integer,
            _value: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetRealOutputDerivatives") }
        }

        /// fmi2DoStep.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2DoStep(
            c: $crate::fmi2::types::Fmi2Component,
            currentCommunicationPoint: $crate::fmi2::types::Fmi2Real,
            communicationStepSize: $crate::fmi2::types::Fmi2Real,
            noSetFMUStatePriorToCurrentPoint: $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe {
                $crate::fmi2::export::do_step::<$unit>(
                    c,
                    currentCommunicationPoint,
                    communicationStepSize,
                    noSetFMUStatePriorToCurrentPoint,
                )
            }
        }

        /// fmi2CancelStep: not supported (steps are synchronous).
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2CancelStep(
            c: $crate::fmi2::types::Fmi2Component,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2CancelStep") }
        }

        /// fmi2GetStatus: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetStatus(
            c: $crate::fmi2::types::Fmi2Component,
            _s: ::std::ffi::c_int,
            _value: *mut $crate::fmi2::types::Fmi2Status,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetStatus") }
        }

        /// fmi2GetRealStatus.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetRealStatus(
            c: $crate::fmi2::types::Fmi2Component,
            s: ::std::ffi::c_int,
            value: *mut $crate::fmi2::types::Fmi2Real,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_real_status::<$unit>(c, s, value) }
        }

        /// fmi2GetIntegerStatus: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetIntegerStatus(
            c: $crate::fmi2::types::Fmi2Component,
            _s: ::std::ffi::c_int,
            _value: *mut $crate::fmi2::types::Fmi2Integer,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetIntegerStatus") }
        }

        /// fmi2GetBooleanStatus.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetBooleanStatus(
            c: $crate::fmi2::types::Fmi2Component,
            s: ::std::ffi::c_int,
            value: *mut $crate::fmi2::types::Fmi2Boolean,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::get_boolean_status::<$unit>(c, s, value) }
        }

        /// fmi2GetStringStatus: not supported.
        ///
        /// # Safety
        /// The FMI 2.0 caller contract (grit_coupling::fmi2::export).
        #[unsafe(no_mangle)]
        #[allow(non_snake_case)]
        pub unsafe extern "C" fn fmi2GetStringStatus(
            c: $crate::fmi2::types::Fmi2Component,
            _s: ::std::ffi::c_int,
            _value: *mut $crate::fmi2::types::Fmi2String,
        ) -> $crate::fmi2::types::Fmi2Status {
            // SAFETY: the caller keeps the FMI 2.0 contract, which is export's contract.
            unsafe { $crate::fmi2::export::unsupported::<$unit>(c, "fmi2GetStringStatus") }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_become_paths() {
        let ok = |uri: &str| file_uri_to_path(uri).unwrap();
        assert_eq!(
            ok("file:///tmp/fmu/resources/"),
            Path::new("/tmp/fmu/resources")
        );
        assert_eq!(
            ok("file:///tmp/fmu/resources"),
            Path::new("/tmp/fmu/resources")
        );
        assert_eq!(
            ok("file:/tmp/fmu/resources//"),
            Path::new("/tmp/fmu/resources")
        );
        assert_eq!(ok("FILE://localhost/tmp/x"), Path::new("/tmp/x"));
        assert_eq!(
            ok("file:///tmp/a%20b/%25c%C3%A9"),
            Path::new("/tmp/a b/%cé")
        );
        assert_eq!(ok("file:///"), Path::new("/"));
        for (bad, why) in [
            ("/tmp/fmu/resources", "not a file:// URI"),
            ("http://host/x", "not a file:// URI"),
            ("file://server/share/x", "names the host 'server'"),
            ("file:relative/x", "no absolute path"),
            ("file://", "no absolute path"),
            ("file:///tmp/%zz", "bad percent-escape"),
            ("file:///tmp/%2", "bad percent-escape"),
            ("file:///tmp/%00x", "NUL"),
        ] {
            let e = file_uri_to_path(bad).unwrap_err();
            assert!(e.contains(why), "{bad}: {e}");
        }
    }

    #[test]
    fn percent_signs_are_doubled() {
        assert_eq!(escape_percent("100% of %d\0"), "100%% of %%d");
    }
}
