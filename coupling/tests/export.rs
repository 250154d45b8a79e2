//! The FMI 2.0 export (`grit_coupling::export_fmi2!`) driven through its C
//! entry points, and the modelDescription.xml generator.
//!
//! `Toy` is exported by the macro in this test crate, so `fmi2DoStep` & co. are
//! ordinary Rust functions here: each test calls them as a C importer would,
//! with a logger callback that records every message.

use grit_coupling::fmi2::description::{ModelInfo, model_description};
use grit_coupling::fmi2::export::{ExportedUnit, file_uri_to_path};
use grit_coupling::fmi2::types::*;
use grit_coupling::unit::{check_interval, check_lengths, check_step, lookup};
use grit_coupling::{Call, Causality, LifeCycle, Unit, UnitError, VariableBlock, Variables};
use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::ptr::{null, null_mut};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

// ---------------------------------------------------------------------------
// The toy unit

const GUID: &str = "{6a1c0f2e-toy}";
/// do_step panics when the input u has this value.
const PANIC_INPUT: f64 = 666.0;
/// do_step refuses (with a `%` in its message) when u has this value.
const REFUSED_INPUT: f64 = 100.0;
/// do_step succeeds with two warnings (one with a `%`) when u has this value.
const WARNING_INPUT: f64 = 7.0;

const U: u32 = 0;
const Y: u32 = 1;
const GAIN: u32 = 2;
const POOL: u32 = 3;

/// y' = gain·u, integrated by explicit Euler over each communication step; the
/// output `pool_threads` is the size of the rayon pool do_step ran in (−1
/// outside any pool). Built from `toy.txt` in the resources folder
/// (`key = value` lines: y0, gain, threads, panic_on_build).
struct Toy {
    life: LifeCycle,
    variables: Variables,
    u: f64,
    y: f64,
    gain: f64,
    pool_threads: f64,
    time: f64,
    stop: Option<f64>,
    threads: usize,
    /// Raised by the last step, until taken.
    warnings: Vec<String>,
}

fn toy_variables() -> Variables {
    toy_blocks().into_iter().collect()
}

fn toy_blocks() -> Vec<VariableBlock> {
    let var = VariableBlock::scalar;
    vec![
        var("u", U, Causality::Input, "m/s", "speed & <rate> \"in\" 'x'"),
        var("y", Y, Causality::Output, "m", "position"),
        var("gain", GAIN, Causality::Parameter, "", ""),
        var(
            "pool_threads",
            POOL,
            Causality::Output,
            "",
            "threads of the pool",
        ),
    ]
}

/// The toy's start values (its own defaults), as the XML must state them.
fn toy_start(vr: u32) -> Option<f64> {
    match vr {
        U => Some(0.0),
        GAIN => Some(1.0),
        _ => None,
    }
}

impl ExportedUnit for Toy {
    type Error = String;

    fn instantiate(resources: &Path, guid: &str) -> Result<Self, String> {
        if guid != GUID {
            return Err(format!("GUID mismatch: this unit is {GUID}, not {guid}"));
        }
        let file = resources.join("toy.txt");
        let text = std::fs::read_to_string(&file)
            .map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        let mut toy = Toy {
            life: LifeCycle::new(),
            variables: toy_variables(),
            u: toy_start(U).unwrap(),
            y: 0.0,
            gain: toy_start(GAIN).unwrap(),
            pool_threads: 0.0,
            time: 0.0,
            stop: None,
            threads: 1,
            warnings: Vec::new(),
        };
        for (n, line) in text.lines().enumerate() {
            let bad = || format!("{} line {}: cannot parse '{line}'", file.display(), n + 1);
            let (key, value) = line.split_once('=').ok_or_else(bad)?;
            let value: f64 = value.trim().parse().map_err(|_| bad())?;
            match key.trim() {
                "y0" => toy.y = value,
                "gain" => toy.gain = value,
                "threads" => toy.threads = value as usize,
                "panic_on_build" => panic!("toy panics while building"),
                _ => return Err(bad()),
            }
        }
        Ok(toy)
    }

    fn threads(&self) -> usize {
        self.threads
    }
}

impl Unit for Toy {
    fn variables(&self) -> &Variables {
        &self.variables
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), UnitError> {
        self.life.check(Call::SetupExperiment)?;
        check_interval(start, stop)?;
        self.life.advance(Call::SetupExperiment)?;
        self.time = start;
        self.stop = stop;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::EnterInitializationMode)
    }

    fn exit_initialization_mode(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::ExitInitializationMode)
    }

    fn get_real(&self, refs: &[u32], out: &mut [f64]) -> Result<(), UnitError> {
        self.life.check(Call::GetReal)?;
        check_lengths(Call::GetReal, refs.len(), out.len())?;
        for (r, o) in refs.iter().zip(out) {
            *o = match lookup(&self.variables, *r)?.value_reference() {
                U => self.u,
                Y => self.y,
                GAIN => self.gain,
                _ => self.pool_threads,
            };
        }
        Ok(())
    }

    fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<(), UnitError> {
        self.life.check(Call::SetReal)?;
        check_lengths(Call::SetReal, refs.len(), values.len())?;
        for (r, v) in refs.iter().zip(values) {
            let var = lookup(&self.variables, *r)?;
            self.life.check_settable(var)?;
            match var.value_reference() {
                U => self.u = *v,
                _ => self.gain = *v,
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), UnitError> {
        self.life.check(Call::DoStep)?;
        check_step(t, h, self.time, self.stop)?;
        if self.u == PANIC_INPUT {
            panic!("toy panics on u = {PANIC_INPUT}");
        }
        if self.u == REFUSED_INPUT {
            return Err(UnitError::StepFailed(
                "u is 100% of the limit (%s %d %n)".into(),
            ));
        }
        self.y += self.gain * self.u * h;
        self.time = t + h;
        if self.u == WARNING_INPUT {
            self.warnings = vec![
                format!("u = {} is 70% of the limit", self.u),
                "a second warning".into(),
            ];
        }
        self.pool_threads = match rayon::current_thread_index() {
            Some(_) => rayon::current_num_threads() as f64,
            None => -1.0,
        };
        Ok(())
    }

    fn terminate(&mut self) -> Result<(), UnitError> {
        self.life.advance(Call::Terminate)
    }

    fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }
}

grit_coupling::export_fmi2!(Toy);

// ---------------------------------------------------------------------------
// The importer side: resources, a recording logger, instances

#[derive(Debug, Clone)]
struct Record {
    instance: String,
    status: Fmi2Status,
    category: String,
    message: String,
}

/// The messages of one instance; its address is the componentEnvironment.
#[derive(Default)]
struct Log(Mutex<Vec<Record>>);

impl Log {
    fn records(&self) -> Vec<Record> {
        self.0.lock().unwrap().clone()
    }
    fn clear(&self) {
        self.0.lock().unwrap().clear();
    }
    /// The last message, which must be an fmi2Error one containing `needle`.
    fn assert_last_error(&self, needle: &str) {
        let records = self.records();
        let last = records
            .last()
            .unwrap_or_else(|| panic!("no message, wanted '{needle}'"));
        assert_eq!(last.status, Fmi2Status::Error, "{last:?}");
        assert_eq!(last.category, "logStatusError", "{last:?}");
        assert!(
            last.message.contains(needle),
            "'{}' does not contain '{needle}'",
            last.message
        );
    }
}

type PlainLogger =
    unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2String, Fmi2Status, Fmi2String, Fmi2String);

/// Records one message. Not variadic: C-variadic definitions are unstable in
/// Rust (`c_variadic`), so this non-variadic C-ABI function is transmuted to the
/// variadic fmi2CallbackLogger type. The export passes no variadic arguments,
/// and a variadic call with only the fixed arguments into a non-variadic
/// function is ABI-compatible on x86-64 System V (the fixed arguments travel
/// in the same registers; the callee ignores %al, the vector-register count)
/// and on AArch64 (the fixed arguments of a variadic call are passed as for a
/// normal call) for these pointer/int arguments.
unsafe extern "C" fn record_message(
    env: Fmi2ComponentEnvironment,
    instance: Fmi2String,
    status: Fmi2Status,
    category: Fmi2String,
    message: Fmi2String,
) {
    // SAFETY: env is the &Log the test put in the callbacks; the strings are
    // NUL-terminated (the export's contract, checked by these tests).
    let (log, text) = unsafe {
        let text = |p: Fmi2String| CStr::from_ptr(p).to_string_lossy().into_owned();
        (
            &*(env as *const Log),
            [text(instance), text(category), text(message)],
        )
    };
    let [instance, category, message] = text;
    log.0.lock().unwrap().push(Record {
        instance,
        status,
        category,
        message,
    });
}

fn variadic_logger() -> Fmi2CallbackLogger {
    // SAFETY: same size (function pointers); calling it through the variadic
    // type with no variadic argument is ABI-compatible, see record_message.
    Some(unsafe {
        std::mem::transmute::<
            PlainLogger,
            unsafe extern "C" fn(
                Fmi2ComponentEnvironment,
                Fmi2String,
                Fmi2Status,
                Fmi2String,
                Fmi2String,
                ...
            ),
        >(record_message)
    })
}

fn callbacks(log: &Log) -> Fmi2CallbackFunctions {
    Fmi2CallbackFunctions {
        logger: variadic_logger(),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: log as *const Log as *mut c_void,
    }
}

/// A fresh resources folder with `toy.txt`, its name with a space and a `%`
/// so that the URI needs percent-encoding.
fn resources(toy_txt: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let dir = std::env::temp_dir().join(format!(
        "grit fmi2 100% {}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let dir = dir.join("resources");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("toy.txt"), toy_txt).unwrap();
    dir
}

/// `file:///…/` with the bytes outside the unreserved set and `/` encoded.
fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_str().unwrap().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    uri.push('/');
    uri
}

/// One instance of the toy, freed on drop, with its own log.
struct Fmu {
    c: Fmi2Component,
    log: Box<Log>,
    resources: PathBuf,
}

impl Fmu {
    fn new(name: &str, toy_txt: &str) -> Fmu {
        let log = Box::<Log>::default();
        let dir = resources(toy_txt);
        let c = instantiate_with(name, 1, GUID, &file_uri(&dir), Some(&callbacks(&log)));
        assert!(!c.is_null(), "{:?}", log.records());
        Fmu {
            c,
            log,
            resources: dir,
        }
    }

    fn setup(&self, start: f64, stop: Option<f64>) -> Fmi2Status {
        // SAFETY: a live component of this library.
        unsafe {
            fmi2SetupExperiment(
                self.c,
                FMI2_FALSE,
                0.0,
                start,
                stop.is_some() as c_int,
                stop.unwrap_or(0.0),
            )
        }
    }

    fn initialise(&self) {
        assert_eq!(self.setup(0.0, None), Fmi2Status::Ok);
        // SAFETY: a live component of this library.
        unsafe {
            assert_eq!(fmi2EnterInitializationMode(self.c), Fmi2Status::Ok);
            assert_eq!(fmi2ExitInitializationMode(self.c), Fmi2Status::Ok);
        }
    }

    fn set(&self, vr: u32, value: f64) -> Fmi2Status {
        // SAFETY: a live component, one-element arrays.
        unsafe { fmi2SetReal(self.c, &vr, 1, &value) }
    }

    fn get(&self, vr: u32) -> Result<f64, Fmi2Status> {
        let mut value = f64::NAN;
        // SAFETY: a live component, one-element arrays.
        match unsafe { fmi2GetReal(self.c, &vr, 1, &mut value) } {
            Fmi2Status::Ok => Ok(value),
            s => Err(s),
        }
    }

    fn step(&self, t: f64, h: f64) -> Fmi2Status {
        // SAFETY: a live component.
        unsafe { fmi2DoStep(self.c, t, h, FMI2_TRUE) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: a live component, not used again.
        unsafe { fmi2FreeInstance(self.c) };
        let _ = std::fs::remove_dir_all(self.resources.parent().unwrap());
    }
}

fn instantiate_with(
    name: &str,
    fmu_type: c_int,
    guid: &str,
    uri: &str,
    callbacks: Option<&Fmi2CallbackFunctions>,
) -> Fmi2Component {
    let (name, guid, uri) = (cs(name), cs(guid), cs(uri));
    // SAFETY: NUL-terminated strings and a callbacks struct that outlive the call.
    unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            fmu_type,
            guid.as_ptr(),
            uri.as_ptr(),
            callbacks.map_or(null(), |c| c as *const _),
            FMI2_FALSE,
            FMI2_FALSE,
        )
    }
}

fn cs(s: &str) -> CString {
    CString::new(s).unwrap()
}

/// Every `%` of a message that reached the logger is part of a `%%` pair: the
/// logger, a printf-style function, will read no argument.
fn assert_percent_escaped(message: &str) {
    let mut chars = message.chars();
    while let Some(c) = chars.next() {
        if c == '%' {
            assert_eq!(chars.next(), Some('%'), "unescaped % in '{message}'");
        }
    }
}

// ---------------------------------------------------------------------------
// Tests

#[test]
fn the_life_cycle_moves_values_in_and_out() {
    let fmu = Fmu::new("toy", "y0 = 1.5\ngain = 2\nthreads = 2\n");
    // inputs may be set right after instantiation
    assert_eq!(fmu.set(U, 3.0), Fmi2Status::Ok);
    assert_eq!(fmu.setup(0.0, Some(10.0)), Fmi2Status::Ok);
    // SAFETY: a live component.
    unsafe {
        assert_eq!(fmi2EnterInitializationMode(fmu.c), Fmi2Status::Ok);
        assert_eq!(fmi2ExitInitializationMode(fmu.c), Fmi2Status::Ok);
    }
    assert_eq!(fmu.get(Y), Ok(1.5));
    assert_eq!(fmu.get(GAIN), Ok(2.0));
    for k in 0..3 {
        assert_eq!(fmu.step(0.5 * k as f64, 0.5), Fmi2Status::Ok);
    }
    // y = 1.5 + 2·3·1.5
    assert_eq!(fmu.get(Y), Ok(10.5));
    // the step ran inside the instance's own pool of threads() threads
    assert_eq!(fmu.get(POOL), Ok(2.0));

    // several references at once, in the caller's order
    let refs = [POOL, U, Y];
    let mut out = [0.0; 3];
    // SAFETY: three-element arrays.
    assert_eq!(
        unsafe { fmi2GetReal(fmu.c, refs.as_ptr(), 3, out.as_mut_ptr()) },
        Fmi2Status::Ok
    );
    assert_eq!(out, [2.0, 3.0, 10.5]);

    let mut time = 0.0;
    let mut terminated = FMI2_TRUE;
    // SAFETY: a live component, writable outputs.
    unsafe {
        assert_eq!(
            fmi2GetRealStatus(
                fmu.c,
                Fmi2StatusKind::LastSuccessfulTime as c_int,
                &mut time
            ),
            Fmi2Status::Ok
        );
        assert_eq!(
            fmi2GetBooleanStatus(fmu.c, Fmi2StatusKind::Terminated as c_int, &mut terminated),
            Fmi2Status::Ok
        );
        assert_eq!(fmi2Terminate(fmu.c), Fmi2Status::Ok);
    }
    assert_eq!(time, 1.5);
    assert_eq!(terminated, FMI2_FALSE);
    // outputs stay readable after terminate
    assert_eq!(fmu.get(Y), Ok(10.5));
    // logging is off and nothing failed: no message at all
    assert!(fmu.log.records().is_empty(), "{:?}", fmu.log.records());
}

#[test]
fn every_refusal_is_an_error_with_its_message() {
    let fmu = Fmu::new("refusals", "");
    let c = fmu.c;
    let vr = [99u32];
    let value = [0.0];
    let mut status_out = 0.0;
    let mut flag = 0;
    // raw out-pointers, so that the case closures are Fn
    let status_out: *mut f64 = &mut status_out;
    let flag: *mut c_int = &mut flag;
    let name = cs("logNonsense");
    let names = [name.as_ptr()];
    type Case<'a> = (&'a str, Box<dyn Fn() -> Fmi2Status + 'a>, &'a str);
    // SAFETY (every closure): a live component and arrays of the stated
    // length, or the null pointers under test.
    let cases: Vec<Case> = vec![
        (
            "step before initialisation",
            Box::new(|| fmu.step(0.0, 1.0)),
            "fmi2DoStep is not allowed in state Instantiated",
        ),
        (
            "get before initialisation",
            Box::new(|| fmu.get(Y).unwrap_err()),
            "fmi2GetReal is not allowed in state Instantiated",
        ),
        (
            "exit before enter",
            Box::new(|| unsafe { fmi2ExitInitializationMode(c) }),
            "fmi2ExitInitializationMode is not allowed in state Instantiated",
        ),
        (
            "terminate before initialisation",
            Box::new(|| unsafe { fmi2Terminate(c) }),
            "fmi2Terminate is not allowed in state Instantiated",
        ),
        (
            "set an unknown reference",
            Box::new(|| unsafe { fmi2SetReal(c, vr.as_ptr(), 1, value.as_ptr()) }),
            "fmi2SetReal: unknown value reference 99",
        ),
        (
            "set an output",
            Box::new(|| fmu.set(Y, 1.0)),
            "y (value reference 1) is output and cannot be set",
        ),
        (
            "null vr",
            Box::new(|| unsafe { fmi2SetReal(c, null(), 2, value.as_ptr()) }),
            "fmi2SetReal: the array vr is NULL but has 2 elements",
        ),
        (
            "null value",
            Box::new(|| unsafe { fmi2SetReal(c, vr.as_ptr(), 1, null()) }),
            "fmi2SetReal: the array value is NULL but has 1 elements",
        ),
        (
            "null get value",
            Box::new(|| unsafe { fmi2GetReal(c, vr.as_ptr(), 1, null_mut()) }),
            "fmi2GetReal: the array value is NULL",
        ),
        (
            "stop before start",
            Box::new(|| fmu.setup(2.0, Some(1.0))),
            "are not an interval",
        ),
        (
            "get a string",
            Box::new(|| unsafe { fmi2GetString(c, vr.as_ptr(), 1, null_mut()) }),
            "fmi2GetString: unknown value reference 99 (this unit has no String variables)",
        ),
        (
            "set a string",
            Box::new(|| unsafe { fmi2SetString(c, vr.as_ptr(), 1, null()) }),
            "fmi2SetString: unknown value reference 99 (this unit has no String variables)",
        ),
        (
            "get an integer",
            Box::new(|| unsafe { fmi2GetInteger(c, vr.as_ptr(), 1, null_mut()) }),
            "unknown value reference 99 (this unit has no Integer variables)",
        ),
        (
            "set an integer",
            Box::new(|| unsafe { fmi2SetInteger(c, vr.as_ptr(), 1, null()) }),
            "fmi2SetInteger: unknown value reference 99",
        ),
        (
            "get a boolean",
            Box::new(|| unsafe { fmi2GetBoolean(c, vr.as_ptr(), 1, null_mut()) }),
            "unknown value reference 99 (this unit has no Boolean variables)",
        ),
        (
            "set a boolean with a null vr",
            Box::new(|| unsafe { fmi2SetBoolean(c, null(), 1, null()) }),
            "fmi2SetBoolean: the array vr is NULL",
        ),
        (
            "last successful time before setup",
            Box::new(|| unsafe {
                fmi2GetRealStatus(c, Fmi2StatusKind::LastSuccessfulTime as c_int, status_out)
            }),
            "fmi2LastSuccessfulTime is not known before fmi2SetupExperiment",
        ),
        (
            "real status of another kind",
            Box::new(|| unsafe {
                fmi2GetRealStatus(c, Fmi2StatusKind::DoStepStatus as c_int, status_out)
            }),
            "fmi2GetRealStatus(fmi2DoStepStatus) is not supported by this unit",
        ),
        (
            "real status into null",
            Box::new(|| unsafe {
                fmi2GetRealStatus(c, Fmi2StatusKind::LastSuccessfulTime as c_int, null_mut())
            }),
            "the array value is NULL",
        ),
        (
            "boolean status of an unknown kind",
            Box::new(|| unsafe { fmi2GetBooleanStatus(c, 17, flag) }),
            "fmi2GetBooleanStatus(the unknown status kind 17) is not supported by this unit",
        ),
        (
            "unknown log category",
            Box::new(|| unsafe { fmi2SetDebugLogging(c, FMI2_TRUE, 1, names.as_ptr()) }),
            "unknown log category 'logNonsense'",
        ),
        (
            "null categories",
            Box::new(|| unsafe { fmi2SetDebugLogging(c, FMI2_TRUE, 3, null()) }),
            "the array categories is NULL",
        ),
    ];
    for (what, call, message) in &cases {
        fmu.log.clear();
        assert_eq!(call(), Fmi2Status::Error, "{what}");
        let records = fmu.log.records();
        assert_eq!(records.len(), 1, "{what}: {records:?}");
        fmu.log.assert_last_error(message);
        assert_eq!(records[0].instance, "refusals");
    }

    // the same calls with nothing to do are fine, null arrays included
    // SAFETY: zero-length arrays may be null.
    unsafe {
        assert_eq!(fmi2GetString(c, null(), 0, null_mut()), Fmi2Status::Ok);
        assert_eq!(fmi2SetInteger(c, null(), 0, null()), Fmi2Status::Ok);
        assert_eq!(fmi2GetBoolean(c, null(), 0, null_mut()), Fmi2Status::Ok);
        assert_eq!(fmi2SetReal(c, null(), 0, null()), Fmi2Status::Ok);
    }

    // a unit error with '%' in it reaches the logger with every % doubled
    fmu.initialise();
    fmu.log.clear();
    assert_eq!(fmu.set(U, REFUSED_INPUT), Fmi2Status::Ok);
    assert_eq!(fmu.step(0.0, 1.0), Fmi2Status::Error);
    fmu.log
        .assert_last_error("fmi2DoStep: step failed: u is 100%% of the limit (%%s %%d %%n)");
    // a failed step does not advance the time
    let mut time = f64::NAN;
    // SAFETY: a live component, a writable output.
    unsafe { fmi2GetRealStatus(c, Fmi2StatusKind::LastSuccessfulTime as c_int, &mut time) };
    assert_eq!(time, 0.0);
    // a step that does not start at the unit's time
    assert_eq!(fmu.set(U, 1.0), Fmi2Status::Ok);
    assert_eq!(fmu.step(0.5, 1.0), Fmi2Status::Error);
    fmu.log
        .assert_last_error("the step starts at t = 5e-1 but the unit is at t = 0e0");
    // calls out of order after initialisation
    // SAFETY: a live component.
    assert_eq!(unsafe { fmi2EnterInitializationMode(c) }, Fmi2Status::Error);
    fmu.log
        .assert_last_error("fmi2EnterInitializationMode is not allowed in state StepMode");
    assert_eq!(fmu.set(GAIN, 3.0), Fmi2Status::Error);
    fmu.log
        .assert_last_error("cannot be set after initialisation");

    for record in fmu.log.records() {
        assert_percent_escaped(&record.message);
    }
    // the refusals left the unit usable
    assert_eq!(fmu.step(0.0, 1.0), Fmi2Status::Ok);
    assert_eq!(fmu.get(Y), Ok(1.0));
}

#[test]
fn unsupported_functions_are_errors_that_say_so() {
    let fmu = Fmu::new("unsupported", "");
    let c = fmu.c;
    let vr = [0u32];
    let order = [1 as Fmi2Integer];
    let mut real = [0.0];
    let mut status = Fmi2Status::Ok;
    let mut integer: Fmi2Integer = 0;
    let mut string: Fmi2String = null();
    let kind = Fmi2StatusKind::DoStepStatus as c_int;
    // SAFETY: a live component and valid (unused) out-pointers.
    let calls: [(&str, Fmi2Status); 7] = unsafe {
        [
            (
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivative(
                    c,
                    vr.as_ptr(),
                    1,
                    vr.as_ptr(),
                    1,
                    real.as_ptr(),
                    real.as_mut_ptr(),
                ),
            ),
            (
                "fmi2SetRealInputDerivatives",
                fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), real.as_ptr()),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), real.as_mut_ptr()),
            ),
            ("fmi2CancelStep", fmi2CancelStep(c)),
            ("fmi2GetStatus", fmi2GetStatus(c, kind, &mut status)),
            (
                "fmi2GetIntegerStatus",
                fmi2GetIntegerStatus(c, kind, &mut integer),
            ),
            (
                "fmi2GetStringStatus",
                fmi2GetStringStatus(c, kind, &mut string),
            ),
        ]
    };
    let records = fmu.log.records();
    assert_eq!(records.len(), calls.len(), "{records:?}");
    for ((function, status), record) in calls.iter().zip(&records) {
        assert_eq!(*status, Fmi2Status::Error, "{function}");
        assert_eq!(record.status, Fmi2Status::Error);
        assert_eq!(record.category, "logStatusError");
        assert_eq!(record.instance, "unsupported");
        assert_eq!(
            record.message,
            format!("{function} is not supported by this unit")
        );
    }
    // nothing was written
    assert!(string.is_null() && integer == 0);
    assert_eq!(status, Fmi2Status::Ok);
}

#[test]
fn fmu_state_functions_refuse_what_the_unit_and_the_pointers_do_not_allow() {
    // the toy unit keeps the default Unit::save_state / restore_state: it
    // cannot save; the pointers are checked before anything is touched
    let fmu = Fmu::new("states", "");
    let c = fmu.c;
    let mut state: Fmi2FmuState = null_mut();
    let mut size = 0usize;
    let mut bytes = [0 as Fmi2Byte; 8];
    let junk = *b"junkjunk";
    // SAFETY: a live component; `state` is NULL, `size` and `bytes` writable.
    let calls: [(Fmi2Status, &str); 5] = unsafe {
        [
            (
                fmi2GetFMUstate(c, &mut state),
                "fmi2GetFMUstate: unit state: this unit cannot save its state",
            ),
            (
                fmi2SetFMUstate(c, state),
                "fmi2SetFMUstate: FMUstate is NULL (or not an FMU state of this unit)",
            ),
            (
                fmi2SerializedFMUstateSize(c, state, &mut size),
                "fmi2SerializedFMUstateSize: FMUstate is NULL (or not an FMU state of this unit)",
            ),
            (
                fmi2SerializeFMUstate(c, state, bytes.as_mut_ptr(), 8),
                "fmi2SerializeFMUstate: FMUstate is NULL (or not an FMU state of this unit)",
            ),
            (
                fmi2DeSerializeFMUstate(c, junk.as_ptr().cast(), 8, &mut state),
                "fmi2DeSerializeFMUstate: not a grit state",
            ),
        ]
    };
    let records = fmu.log.records();
    assert_eq!(records.len(), calls.len(), "{records:?}");
    for ((status, message), record) in calls.iter().zip(&records) {
        assert_eq!(*status, Fmi2Status::Error, "{message}");
        assert!(record.message.starts_with(message), "{}", record.message);
    }
    // freeing a NULL state is a no-op; a NULL slot is refused
    // SAFETY: as above; a NULL slot is what is being refused.
    unsafe {
        assert_eq!(fmi2FreeFMUstate(c, &mut state), Fmi2Status::Ok);
        assert_eq!(fmi2FreeFMUstate(c, null_mut()), Fmi2Status::Error);
    }
    fmu.log
        .assert_last_error("fmi2FreeFMUstate: FMUstate is NULL");
    // nothing was written, and the unit still works
    assert!(state.is_null() && size == 0 && bytes == [0; 8]);
    fmu.initialise();
    assert_eq!(fmu.step(0.0, 1.0), Fmi2Status::Ok);
}

#[test]
fn a_panic_is_fatal_and_leaves_the_instance_dead() {
    let fmu = Fmu::new("panicky", "y0 = 4");
    fmu.initialise();
    assert_eq!(fmu.set(U, PANIC_INPUT), Fmi2Status::Ok);
    assert_eq!(fmu.step(0.0, 1.0), Fmi2Status::Fatal);
    let records = fmu.log.records();
    assert_eq!(records.len(), 1, "{records:?}");
    assert_eq!(records[0].status, Fmi2Status::Fatal);
    assert_eq!(records[0].category, "logStatusFatal");
    assert_eq!(
        records[0].message,
        "fmi2DoStep panicked: toy panics on u = 666"
    );

    // every later call is an error, with a log line
    let mut time = 0.0;
    // SAFETY: the component is still allocated (dead, not freed).
    let later = unsafe {
        [
            fmu.get(Y).unwrap_err(),
            fmu.set(U, 1.0),
            fmu.step(1.0, 1.0),
            fmi2Terminate(fmu.c),
            fmi2Reset(fmu.c),
            fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 0, null()),
            fmi2GetRealStatus(
                fmu.c,
                Fmi2StatusKind::LastSuccessfulTime as c_int,
                &mut time,
            ),
            fmi2GetString(fmu.c, null(), 0, null_mut()),
        ]
    };
    assert!(later.iter().all(|s| *s == Fmi2Status::Error), "{later:?}");
    let records = fmu.log.records();
    assert_eq!(records.len(), 1 + later.len());
    for record in &records[1..] {
        assert_eq!(record.status, Fmi2Status::Error);
        assert!(
            record.message.contains(
                "the instance is unusable after an earlier failure (fmi2DoStep panicked: toy panics on u = 666)"
            ),
            "{}",
            record.message
        );
    }
    // fmi2FreeInstance (in Drop) still frees it
}

#[test]
fn a_null_component_is_an_error_everywhere() {
    let c: Fmi2Component = null_mut();
    let vr = [0u32];
    let mut real = [0.0];
    let mut flag = 0;
    // SAFETY: a null component must be refused without being dereferenced.
    let statuses = unsafe {
        [
            fmi2SetDebugLogging(c, FMI2_TRUE, 0, null()),
            fmi2SetupExperiment(c, FMI2_FALSE, 0.0, 0.0, FMI2_FALSE, 0.0),
            fmi2EnterInitializationMode(c),
            fmi2ExitInitializationMode(c),
            fmi2Terminate(c),
            fmi2Reset(c),
            fmi2GetReal(c, vr.as_ptr(), 1, real.as_mut_ptr()),
            fmi2SetReal(c, vr.as_ptr(), 1, real.as_ptr()),
            fmi2GetInteger(c, null(), 0, null_mut()),
            fmi2SetString(c, null(), 0, null()),
            fmi2DoStep(c, 0.0, 1.0, FMI2_FALSE),
            fmi2CancelStep(c),
            fmi2GetFMUstate(c, null_mut()),
            fmi2GetRealStatus(c, 2, real.as_mut_ptr()),
            fmi2GetBooleanStatus(c, 3, &mut flag),
        ]
    };
    assert!(
        statuses.iter().all(|s| *s == Fmi2Status::Error),
        "{statuses:?}"
    );
    assert_eq!(real, [0.0]);
    // SAFETY: null is a no-op.
    unsafe { fmi2FreeInstance(null_mut()) };

    // a pointer that is not an instance of this library (no tag) is refused too
    let mut not_an_instance = [0u64; 16];
    let c = not_an_instance.as_mut_ptr().cast::<c_void>();
    // SAFETY: readable memory of an instance's size that holds no tag.
    unsafe {
        assert_eq!(fmi2Terminate(c), Fmi2Status::Error);
        fmi2FreeInstance(c);
    }
}

#[test]
fn instantiate_refuses_with_null_and_a_message() {
    let log = Log::default();
    let cb = callbacks(&log);
    let dir = resources("y0 = 1");
    let uri = file_uri(&dir);
    let bad_dir = resources("y0 = one");
    let panic_dir = resources("panic_on_build = 1");
    let empty = resources("");
    std::fs::remove_file(empty.join("toy.txt")).unwrap();
    let ok = |c: Fmi2Component| {
        assert!(!c.is_null());
        // SAFETY: a live component, freed once.
        unsafe { fmi2FreeInstance(c) };
    };

    ok(instantiate_with("fine", 1, GUID, &uri, Some(&cb)));
    assert!(log.records().is_empty());
    // trailing slash optional, file:/ form
    let short = format!("file:{}", uri.trim_start_matches("file://"));
    ok(instantiate_with("short", 1, GUID, &short, Some(&cb)));
    ok(instantiate_with(
        "trim",
        1,
        GUID,
        uri.trim_end_matches('/'),
        Some(&cb),
    ));

    let uri_of = |d: &Path| file_uri(d);
    let cases: Vec<(Fmi2Component, &str)> = vec![
        (
            instantiate_with("me", 0, GUID, &uri, Some(&cb)),
            "fmi2Instantiate: fmuType fmi2ModelExchange is not supported",
        ),
        (
            instantiate_with("weird", 7, GUID, &uri, Some(&cb)),
            "unknown fmuType 7",
        ),
        (
            instantiate_with("guid", 1, "{other}", &uri, Some(&cb)),
            "GUID mismatch: this unit is {6a1c0f2e-toy}, not {other}",
        ),
        (
            instantiate_with("http", 1, GUID, "http://example.invalid/res", Some(&cb)),
            "is not a file:// URI",
        ),
        (
            instantiate_with("missing", 1, GUID, &uri_of(&empty), Some(&cb)),
            "cannot read",
        ),
        (
            instantiate_with("unparsable", 1, GUID, &uri_of(&bad_dir), Some(&cb)),
            "line 1: cannot parse 'y0 = one'",
        ),
        (
            instantiate_with("builder", 1, GUID, &uri_of(&panic_dir), Some(&cb)),
            "panicked: toy panics while building",
        ),
    ];
    let records = log.records();
    assert_eq!(records.len(), cases.len(), "{records:?}");
    for (k, ((c, message), record)) in cases.iter().zip(&records).enumerate() {
        assert!(c.is_null(), "case {k}");
        assert_eq!(record.status, Fmi2Status::Error);
        assert_eq!(record.category, "logStatusError");
        assert!(record.message.contains(message), "{record:?}");
        assert!(
            record.message.starts_with("fmi2Instantiate: "),
            "{record:?}"
        );
        assert_percent_escaped(&record.message);
    }
    assert_eq!(log.records()[0].instance, "me");

    // null strings
    log.clear();
    let (guid, uri_c) = (cs(GUID), cs(&uri));
    // SAFETY: null or NUL-terminated strings, a valid callbacks struct.
    unsafe {
        let name = cs("n");
        let cb = &cb as *const Fmi2CallbackFunctions;
        let f = FMI2_FALSE;
        assert!(fmi2Instantiate(null(), 1, guid.as_ptr(), uri_c.as_ptr(), cb, f, f).is_null());
        assert!(fmi2Instantiate(name.as_ptr(), 1, null(), uri_c.as_ptr(), cb, f, f).is_null());
        assert!(fmi2Instantiate(name.as_ptr(), 1, guid.as_ptr(), null(), cb, f, f).is_null());
        // no callbacks: NULL even with every other argument right, and no
        // crash; callbacks without a logger and a refused argument: NULL
        assert!(
            fmi2Instantiate(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                uri_c.as_ptr(),
                null(),
                f,
                f
            )
            .is_null()
        );
        let mut silent = callbacks(&log);
        silent.logger = None;
        assert!(
            fmi2Instantiate(
                name.as_ptr(),
                0,
                guid.as_ptr(),
                uri_c.as_ptr(),
                &silent,
                f,
                f
            )
            .is_null()
        );
    }
    let records = log.records();
    let messages: Vec<&str> = records.iter().map(|r| r.message.as_str()).collect();
    assert_eq!(
        messages,
        [
            "fmi2Instantiate: instanceName is NULL",
            "fmi2Instantiate: fmuGUID is NULL",
            "fmi2Instantiate: fmuResourceLocation is NULL",
        ]
    );
    // a null instanceName is passed back as ""
    assert_eq!(records[0].instance, "");
    assert_eq!(records[1].instance, "n");
    for d in [dir, bad_dir, panic_dir, empty] {
        let _ = std::fs::remove_dir_all(d.parent().unwrap());
    }
}

#[test]
fn instances_are_independent_also_on_two_threads_at_once() {
    let a = Fmu::new("a", "y0 = 0\ngain = 1\nthreads = 1");
    let b = Fmu::new("b", "y0 = 100\ngain = 2\nthreads = 3");
    a.initialise();
    b.initialise();
    assert_eq!(a.set(U, 1.0), Fmi2Status::Ok);
    assert_eq!(b.set(U, -1.0), Fmi2Status::Ok);
    let steps = 200;
    let h = 0.01;
    // raw pointers are not Send: hand the components over as addresses
    let run = |c: usize| {
        for k in 0..steps {
            // SAFETY: a live component used by this thread only, meanwhile.
            let s = unsafe { fmi2DoStep(c as Fmi2Component, k as f64 * h, h, FMI2_FALSE) };
            assert_eq!(s, Fmi2Status::Ok);
        }
    };
    let barrier = std::sync::Barrier::new(2);
    std::thread::scope(|scope| {
        for c in [a.c as usize, b.c as usize] {
            let (barrier, run) = (&barrier, &run);
            scope.spawn(move || {
                barrier.wait();
                run(c);
            });
        }
    });
    let ya = a.get(Y).unwrap();
    let yb = b.get(Y).unwrap();
    assert!((ya - steps as f64 * h).abs() < 1e-9, "{ya}");
    assert!((yb - (100.0 - 2.0 * steps as f64 * h)).abs() < 1e-9, "{yb}");
    // each stepped in its own pool
    assert_eq!(a.get(POOL), Ok(1.0));
    assert_eq!(b.get(POOL), Ok(3.0));

    // a refusal on one instance is logged to that instance only, by name
    assert_eq!(a.set(Y, 0.0), Fmi2Status::Error);
    assert_eq!(a.log.records().len(), 1);
    assert_eq!(a.log.records()[0].instance, "a");
    assert!(b.log.records().is_empty());
    // a dead instance does not affect the other
    assert_eq!(a.set(U, PANIC_INPUT), Fmi2Status::Ok);
    assert_eq!(a.step(steps as f64 * h, h), Fmi2Status::Fatal);
    assert_eq!(b.step(steps as f64 * h, h), Fmi2Status::Ok);
    assert!(b.log.records().is_empty());
}

#[test]
fn version_and_types_platform_are_static_strings() {
    // SAFETY: no arguments; the results are static NUL-terminated strings.
    let (version, platform) = unsafe {
        (
            CStr::from_ptr(fmi2GetVersion()),
            CStr::from_ptr(fmi2GetTypesPlatform()),
        )
    };
    assert_eq!(version.to_str(), Ok("2.0"));
    assert_eq!(platform.to_str(), Ok("default"));
    // the same pointer every time: static, not per call
    // SAFETY: as above.
    assert_eq!(unsafe { fmi2GetVersion() }, version.as_ptr());
}

#[test]
fn reset_goes_back_to_the_instantiated_state() {
    let fmu = Fmu::new("reset", "y0 = 2\ngain = 1");
    fmu.initialise();
    assert_eq!(fmu.set(U, 5.0), Fmi2Status::Ok);
    assert_eq!(fmu.step(0.0, 1.0), Fmi2Status::Ok);
    assert_eq!(fmu.get(Y), Ok(7.0));
    // SAFETY: a live component.
    unsafe {
        assert_eq!(fmi2Terminate(fmu.c), Fmi2Status::Ok);
        assert_eq!(fmi2Reset(fmu.c), Fmi2Status::Ok);
    }
    // instantiated again: no outputs before initialisation, no time
    assert_eq!(fmu.get(Y), Err(Fmi2Status::Error));
    fmu.log
        .assert_last_error("fmi2GetReal is not allowed in state Instantiated");
    let mut time = 0.0;
    // SAFETY: a live component, a writable output.
    let s = unsafe { fmi2GetRealStatus(fmu.c, 2, &mut time) };
    assert_eq!(s, Fmi2Status::Error);
    fmu.initialise();
    assert_eq!(fmu.get(Y), Ok(2.0));
    assert_eq!(fmu.get(U), Ok(0.0));
    assert_eq!(fmu.step(0.0, 1.0), Fmi2Status::Ok);
    assert_eq!(fmu.get(Y), Ok(2.0));

    // a rebuild that fails leaves the unit as it was
    std::fs::write(fmu.resources.join("toy.txt"), "y0 = ?").unwrap();
    // SAFETY: a live component.
    assert_eq!(unsafe { fmi2Reset(fmu.c) }, Fmi2Status::Error);
    fmu.log.assert_last_error("fmi2Reset: ");
    fmu.log.assert_last_error("cannot parse 'y0 = ?'");
    assert_eq!(fmu.step(1.0, 1.0), Fmi2Status::Ok);
}

#[test]
fn a_step_with_warnings_returns_fmi2_warning_and_logs_each_one() {
    let fmu = Fmu::new("warned", "");
    fmu.initialise();
    assert_eq!(fmu.set(U, WARNING_INPUT), Fmi2Status::Ok);
    assert_eq!(fmu.step(0.0, 0.5), Fmi2Status::Warning);
    // the step was taken: y = 7 · 0.5, and 0.5 is the last successful time
    assert_eq!(fmu.get(Y), Ok(3.5));
    let mut time = 0.0;
    // SAFETY: a live component, a writable output.
    let s = unsafe {
        fmi2GetRealStatus(
            fmu.c,
            Fmi2StatusKind::LastSuccessfulTime as c_int,
            &mut time,
        )
    };
    assert_eq!((s, time), (Fmi2Status::Ok, 0.5));
    let records = fmu.log.records();
    let got: Vec<(&str, Fmi2Status, &str, &str)> = records
        .iter()
        .map(|r| {
            (
                r.instance.as_str(),
                r.status,
                r.category.as_str(),
                r.message.as_str(),
            )
        })
        .collect();
    // logged as they are (no function prefix), the `%` doubled for printf
    assert_eq!(
        got,
        [
            (
                "warned",
                Fmi2Status::Warning,
                "logStatusWarning",
                "u = 7 is 70%% of the limit"
            ),
            (
                "warned",
                Fmi2Status::Warning,
                "logStatusWarning",
                "a second warning"
            ),
        ]
    );
    // handed over once: the next step (same input, new warnings) logs them
    // again, one with no warning is fmi2OK and silent
    fmu.log.clear();
    assert_eq!(fmu.set(U, 1.0), Fmi2Status::Ok);
    assert_eq!(fmu.step(0.5, 0.5), Fmi2Status::Ok);
    assert!(fmu.log.records().is_empty(), "{:?}", fmu.log.records());
    // warnings are logged whatever the debug-logging categories: here only
    // logStatusError is enabled; logStatusWarning is a known category
    let (errors, warnings) = (cs("logStatusError"), cs("logStatusWarning"));
    // SAFETY: a live component, one-element arrays of NUL-terminated strings.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, [warnings.as_ptr()].as_ptr()),
            Fmi2Status::Ok
        );
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, FMI2_FALSE, 1, [errors.as_ptr()].as_ptr()),
            Fmi2Status::Ok
        );
    }
    assert_eq!(fmu.set(U, WARNING_INPUT), Fmi2Status::Ok);
    assert_eq!(fmu.step(1.0, 0.5), Fmi2Status::Warning);
    let records = fmu.log.records();
    assert_eq!(records.len(), 2, "{records:?}");
    assert!(records.iter().all(|r| r.status == Fmi2Status::Warning));
    assert_eq!(fmu.get(Y), Ok(3.5 + 0.5 + 3.5));
}

#[test]
fn debug_logging_traces_calls_and_errors_are_always_logged() {
    let fmu = Fmu::new("debug", "");
    let all = cs("logAll");
    let errors = cs("logStatusError");
    // SAFETY: a live component, a one-element array of NUL-terminated strings.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 0, null()),
            Fmi2Status::Ok
        );
    }
    fmu.initialise();
    assert_eq!(fmu.step(0.0, 0.25), Fmi2Status::Ok);
    let records = fmu.log.records();
    assert!(
        records
            .iter()
            .all(|r| r.status == Fmi2Status::Ok && r.category == "logAll")
    );
    let messages: Vec<&str> = records.iter().map(|r| r.message.as_str()).collect();
    assert!(
        messages[0].starts_with("fmi2SetDebugLogging(loggingOn = 1"),
        "{messages:?}"
    );
    assert!(
        messages.contains(&"fmi2EnterInitializationMode()"),
        "{messages:?}"
    );
    assert!(
        messages.contains(
            &"fmi2DoStep(currentCommunicationPoint = 0e0, communicationStepSize = 2.5e-1, noSetFMUStatePriorToCurrentPoint = 1)"
        ),
        "{messages:?}"
    );

    // only logStatusError enabled: no trace lines
    fmu.log.clear();
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, [errors.as_ptr()].as_ptr()),
            Fmi2Status::Ok
        );
    }
    assert_eq!(fmu.step(0.25, 0.25), Fmi2Status::Ok);
    assert!(fmu.log.records().is_empty());
    // logAll enabled again by name
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, FMI2_TRUE, 1, [all.as_ptr()].as_ptr()),
            Fmi2Status::Ok
        );
    }
    assert_eq!(fmu.get(U), Ok(0.0));
    assert!(
        fmu.log
            .records()
            .last()
            .unwrap()
            .message
            .starts_with("fmi2GetReal(vr = [0]) = [0.0]")
    );

    // logging off: successful calls are silent, errors still logged
    fmu.log.clear();
    // SAFETY: as above.
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(fmu.c, FMI2_FALSE, 0, null()),
            Fmi2Status::Ok
        );
    }
    assert_eq!(fmu.step(0.5, 0.25), Fmi2Status::Ok);
    assert!(fmu.log.records().is_empty());
    assert_eq!(fmu.step(5.0, 0.25), Fmi2Status::Error);
    assert_eq!(fmu.log.records().len(), 1);
    fmu.log.assert_last_error("the step starts at t = 5e0");
}

#[test]
fn all_34_functions_exist_with_the_standard_signatures() {
    // Each address taken through its standard C function type (a mismatch
    // does not compile), in the order of FMI2_CO_SIMULATION_FUNCTIONS.
    type C = Fmi2Component;
    type S = Fmi2Status;
    type Vr = *const Fmi2ValueReference;
    type Kind = c_int;
    let get_types_platform: unsafe extern "C" fn() -> *const c_char = fmi2GetTypesPlatform;
    let get_version: unsafe extern "C" fn() -> *const c_char = fmi2GetVersion;
    let set_debug_logging: unsafe extern "C" fn(C, Fmi2Boolean, usize, *const Fmi2String) -> S =
        fmi2SetDebugLogging;
    let instantiate: unsafe extern "C" fn(
        Fmi2String,
        c_int,
        Fmi2String,
        Fmi2String,
        *const Fmi2CallbackFunctions,
        Fmi2Boolean,
        Fmi2Boolean,
    ) -> C = fmi2Instantiate;
    let free_instance: unsafe extern "C" fn(C) = fmi2FreeInstance;
    let setup: unsafe extern "C" fn(C, Fmi2Boolean, f64, f64, Fmi2Boolean, f64) -> S =
        fmi2SetupExperiment;
    let simple: [unsafe extern "C" fn(C) -> S; 4] = [
        fmi2EnterInitializationMode,
        fmi2ExitInitializationMode,
        fmi2Terminate,
        fmi2Reset,
    ];
    let get_real: unsafe extern "C" fn(C, Vr, usize, *mut f64) -> S = fmi2GetReal;
    let get_integer: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2Integer) -> S = fmi2GetInteger;
    let get_boolean: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2Boolean) -> S = fmi2GetBoolean;
    let get_string: unsafe extern "C" fn(C, Vr, usize, *mut Fmi2String) -> S = fmi2GetString;
    let set_real: unsafe extern "C" fn(C, Vr, usize, *const f64) -> S = fmi2SetReal;
    let set_integer: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Integer) -> S = fmi2SetInteger;
    let set_boolean: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Boolean) -> S = fmi2SetBoolean;
    let set_string: unsafe extern "C" fn(C, Vr, usize, *const Fmi2String) -> S = fmi2SetString;
    let get_state: unsafe extern "C" fn(C, *mut Fmi2FmuState) -> S = fmi2GetFMUstate;
    let set_state: unsafe extern "C" fn(C, Fmi2FmuState) -> S = fmi2SetFMUstate;
    let free_state: unsafe extern "C" fn(C, *mut Fmi2FmuState) -> S = fmi2FreeFMUstate;
    let state_size: unsafe extern "C" fn(C, Fmi2FmuState, *mut usize) -> S =
        fmi2SerializedFMUstateSize;
    let serialize: unsafe extern "C" fn(C, Fmi2FmuState, *mut Fmi2Byte, usize) -> S =
        fmi2SerializeFMUstate;
    let deserialize: unsafe extern "C" fn(C, *const Fmi2Byte, usize, *mut Fmi2FmuState) -> S =
        fmi2DeSerializeFMUstate;
    let directional: unsafe extern "C" fn(C, Vr, usize, Vr, usize, *const f64, *mut f64) -> S =
        fmi2GetDirectionalDerivative;
    let set_derivatives: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Integer, *const f64) -> S =
        fmi2SetRealInputDerivatives;
    let get_derivatives: unsafe extern "C" fn(C, Vr, usize, *const Fmi2Integer, *mut f64) -> S =
        fmi2GetRealOutputDerivatives;
    let do_step: unsafe extern "C" fn(C, f64, f64, Fmi2Boolean) -> S = fmi2DoStep;
    let cancel: unsafe extern "C" fn(C) -> S = fmi2CancelStep;
    let status: unsafe extern "C" fn(C, Kind, *mut Fmi2Status) -> S = fmi2GetStatus;
    let real_status: unsafe extern "C" fn(C, Kind, *mut f64) -> S = fmi2GetRealStatus;
    let integer_status: unsafe extern "C" fn(C, Kind, *mut Fmi2Integer) -> S = fmi2GetIntegerStatus;
    let boolean_status: unsafe extern "C" fn(C, Kind, *mut Fmi2Boolean) -> S = fmi2GetBooleanStatus;
    let string_status: unsafe extern "C" fn(C, Kind, *mut Fmi2String) -> S = fmi2GetStringStatus;

    let addresses: [usize; 34] = [
        get_types_platform as usize,
        get_version as usize,
        set_debug_logging as usize,
        instantiate as usize,
        free_instance as usize,
        setup as usize,
        simple[0] as usize,
        simple[1] as usize,
        simple[2] as usize,
        simple[3] as usize,
        get_real as usize,
        get_integer as usize,
        get_boolean as usize,
        get_string as usize,
        set_real as usize,
        set_integer as usize,
        set_boolean as usize,
        set_string as usize,
        get_state as usize,
        set_state as usize,
        free_state as usize,
        state_size as usize,
        serialize as usize,
        deserialize as usize,
        directional as usize,
        set_derivatives as usize,
        get_derivatives as usize,
        do_step as usize,
        cancel as usize,
        status as usize,
        real_status as usize,
        integer_status as usize,
        boolean_status as usize,
        string_status as usize,
    ];
    assert_eq!(addresses.len(), FMI2_CO_SIMULATION_FUNCTIONS.len());
    let distinct: std::collections::HashSet<usize> = addresses.iter().copied().collect();
    assert!(addresses.iter().all(|a| *a != 0));
    assert_eq!(distinct.len(), 34, "two entry points share an address");

    // the names are the exported symbol names: the macro's source spells each
    // `pub unsafe extern "C" fn <name>(`
    let source = include_str!("../src/fmi2/export/macros.rs");
    for name in FMI2_CO_SIMULATION_FUNCTIONS {
        assert_eq!(
            source
                .matches(&format!("pub unsafe extern \"C\" fn {name}("))
                .count(),
            1,
            "{name}"
        );
    }
}

#[test]
fn the_c_header_declares_every_function_and_compiles() {
    let header = include_str!("../include/grit_fmi2.h");
    for name in FMI2_CO_SIMULATION_FUNCTIONS {
        assert!(header.contains(&format!("{name}TYPE")), "{name}TYPE");
        assert!(header.contains(&format!("{name}(")), "prototype of {name}");
    }
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    if std::process::Command::new(&cc)
        .arg("--version")
        .output()
        .is_err()
    {
        eprintln!("no C compiler ({cc}): header compile check skipped");
        return;
    }
    // every prototype must match its function type, and the types the ABI
    // relies on must have the sizes of the Rust side
    let mut c = String::from("#include \"grit_fmi2.h\"\n#include <stddef.h>\n");
    for name in FMI2_CO_SIMULATION_FUNCTIONS {
        c.push_str(&format!("{name}TYPE *p_{name} = {name};\n"));
    }
    c.push_str(&format!(
        "typedef char status_size[sizeof(fmi2Status) == {} ? 1 : -1];\n\
         typedef char callbacks_size[sizeof(fmi2CallbackFunctions) == {} ? 1 : -1];\n\
         typedef char logger_offset[offsetof(fmi2CallbackFunctions, componentEnvironment) == {} ? 1 : -1];\n\
         int check_values(void) {{ return fmi2OK + fmi2Fatal + fmi2CoSimulation + fmi2LastSuccessfulTime + fmi2True; }}\n",
        size_of::<Fmi2Status>(),
        size_of::<Fmi2CallbackFunctions>(),
        std::mem::offset_of!(Fmi2CallbackFunctions, component_environment),
    ));
    let dir = std::env::temp_dir().join(format!("grit-fmi2-header-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("check.c");
    std::fs::write(&file, c).unwrap();
    let include = Path::new(env!("CARGO_MANIFEST_DIR")).join("include");
    for std in ["-std=c99", "-std=c11"] {
        let out = std::process::Command::new(&cc)
            .args([
                std,
                "-Wall",
                "-Wextra",
                "-Werror",
                "-pedantic",
                "-fsyntax-only",
                "-I",
            ])
            .arg(&include)
            .arg(&file)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{cc} {std}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

// ---------------------------------------------------------------------------
// modelDescription.xml

fn toy_info() -> ModelInfo {
    ModelInfo {
        model_name: "Toy <model> & co".into(),
        model_identifier: "grit_toy".into(),
        guid: GUID.into(),
        description: "a 'toy' \"unit\"".into(),
        generation_tool: "grit 0.1".into(),
        default_step: Some(1e-3),
        default_stop: Some(2.5),
    }
}

/// The first child element `name` of `parent`.
fn child<'a, 'i>(parent: roxmltree::Node<'a, 'i>, name: &str) -> roxmltree::Node<'a, 'i> {
    parent
        .children()
        .find(|n| n.has_tag_name(name))
        .unwrap_or_else(|| panic!("no <{name}>"))
}

#[test]
fn the_model_description_lists_variables_structure_and_units() {
    let xml = model_description(&toy_info(), &toy_variables(), &toy_start).unwrap();
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "fmiModelDescription");
    assert_eq!(root.attribute("fmiVersion"), Some("2.0"));
    assert_eq!(root.attribute("modelName"), Some("Toy <model> & co"));
    assert_eq!(root.attribute("guid"), Some(GUID));
    assert_eq!(root.attribute("description"), Some("a 'toy' \"unit\""));
    assert_eq!(
        root.attribute("variableNamingConvention"),
        Some("structured")
    );
    // escaped in the text itself
    assert!(xml.contains("modelName=\"Toy &lt;model&gt; &amp; co\""));
    assert!(xml.contains("description=\"a &apos;toy&apos; &quot;unit&quot;\""));

    let elements: Vec<&str> = root
        .children()
        .filter(|n| n.is_element())
        .map(|n| n.tag_name().name())
        .collect();
    // the schema's order
    assert_eq!(
        elements,
        [
            "CoSimulation",
            "UnitDefinitions",
            "LogCategories",
            "DefaultExperiment",
            "ModelVariables",
            "ModelStructure"
        ]
    );
    let cs = child(root, "CoSimulation");
    assert_eq!(cs.attribute("modelIdentifier"), Some("grit_toy"));
    assert_eq!(
        cs.attribute("canHandleVariableCommunicationStepSize"),
        Some("true")
    );
    assert_eq!(cs.attribute("canGetAndSetFMUstate"), Some("true"));
    assert_eq!(cs.attribute("canSerializeFMUstate"), Some("true"));

    let units: Vec<&str> = child(root, "UnitDefinitions")
        .children()
        .filter(|n| n.is_element())
        .map(|n| n.attribute("name").unwrap())
        .collect();
    assert_eq!(units, ["m", "m/s"]);

    let de = child(root, "DefaultExperiment");
    assert_eq!(de.attribute("stepSize"), Some("0.001"));
    assert_eq!(de.attribute("stopTime"), Some("2.5"));

    let vars: Vec<_> = child(root, "ModelVariables")
        .children()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    assert_eq!(vars.len(), 4);
    let attrs = |v: &roxmltree::Node<'_, '_>| {
        let real = child(*v, "Real");
        (
            v.attribute("name").unwrap().to_string(),
            v.attribute("valueReference")
                .unwrap()
                .parse::<u32>()
                .unwrap(),
            v.attribute("causality").unwrap().to_string(),
            v.attribute("variability").unwrap().to_string(),
            real.attribute("unit").map(str::to_string),
            real.attribute("start").map(|s| s.parse::<f64>().unwrap()),
        )
    };
    let s = |x: &str| x.to_string();
    assert_eq!(
        vars.iter().map(attrs).collect::<Vec<_>>(),
        [
            (
                s("u"),
                U,
                s("input"),
                s("continuous"),
                Some(s("m/s")),
                Some(0.0)
            ),
            (s("y"), Y, s("output"), s("continuous"), Some(s("m")), None),
            (s("gain"), GAIN, s("parameter"), s("fixed"), None, Some(1.0)),
            (
                s("pool_threads"),
                POOL,
                s("output"),
                s("continuous"),
                None,
                None
            ),
        ]
    );
    assert_eq!(
        vars[0].attribute("description"),
        Some("speed & <rate> \"in\" 'x'")
    );
    assert_eq!(vars[2].attribute("initial"), Some("exact"));
    assert_eq!(vars[2].attribute("description"), None);

    // outputs y (index 2) and pool_threads (index 4), 1-based, ascending
    let structure = child(root, "ModelStructure");
    for list in ["Outputs", "InitialUnknowns"] {
        let indices: Vec<&str> = child(structure, list)
            .children()
            .filter(|n| n.has_tag_name("Unknown"))
            .map(|n| n.attribute("index").unwrap())
            .collect();
        assert_eq!(indices, ["2", "4"], "{list}");
    }
    let categories: Vec<&str> = child(root, "LogCategories")
        .children()
        .filter(|n| n.is_element())
        .map(|n| n.attribute("name").unwrap())
        .collect();
    assert_eq!(
        categories,
        [
            "logStatusWarning",
            "logStatusError",
            "logStatusFatal",
            "logAll"
        ]
    );
}

#[test]
fn the_model_description_refuses_what_fmpy_validate_would() {
    let vars = toy_variables();
    let e = model_description(&toy_info(), &vars, &|vr| (vr == GAIN).then_some(1.0))
        .unwrap_err()
        .to_string();
    assert_eq!(e, "input u (value reference 0) has no start value");
    let e = model_description(&toy_info(), &vars, &|vr| (vr == U).then_some(1.0))
        .unwrap_err()
        .to_string();
    assert_eq!(e, "parameter gain (value reference 2) has no start value");
    let e = model_description(&toy_info(), &vars, &|_| Some(f64::NAN))
        .unwrap_err()
        .to_string();
    assert!(e.contains("not finite"), "{e}");

    let mut info = toy_info();
    info.model_identifier = "grit-toy".into();
    assert!(
        model_description(&info, &vars, &toy_start)
            .unwrap_err()
            .to_string()
            .contains("not a C identifier")
    );
    let mut info = toy_info();
    info.guid.clear();
    assert_eq!(
        model_description(&info, &vars, &toy_start)
            .unwrap_err()
            .to_string(),
        "guid is empty"
    );

    let mut twice = toy_blocks();
    twice[3].name = "y".into();
    assert_eq!(
        model_description(&toy_info(), &twice.into_iter().collect(), &toy_start)
            .unwrap_err()
            .to_string(),
        "variable name 'y' appears twice"
    );
    let mut illegal = toy_blocks();
    illegal[1].name = "y position".into();
    assert!(
        model_description(&toy_info(), &illegal.into_iter().collect(), &toy_start)
            .unwrap_err()
            .to_string()
            .contains("'y position' (value reference 1) is not a legal structured name")
    );
    assert!(model_description(&toy_info(), &Variables::new(), &toy_start).is_err());
    // repeats within arrays: the first repeated element in declaration order
    let outputs = |blocks: Vec<VariableBlock>| {
        model_description(&toy_info(), &blocks.into_iter().collect(), &|_| None)
            .unwrap_err()
            .to_string()
    };
    let array = |name: &str, first, count| {
        VariableBlock::array(name, first, count, Causality::Output, "", "")
    };
    let scalar = |name: &str, r| VariableBlock::scalar(name, r, Causality::Output, "", "");
    for (blocks, repeated) in [
        (
            vec![array("T", 0, 5), array("T", 5, 3).from_index(4)],
            "T[4]",
        ),
        (
            vec![array("T", 0, 5).from_index(3), array("T", 5, 5)],
            "T[3]",
        ),
        (vec![array("T", 0, 5), scalar("T[5]", 5)], "T[5]"),
        (vec![scalar("T[2]", 0), array("T", 5, 5)], "T[2]"),
        (vec![scalar("T", 0), scalar("T", 1)], "T"),
    ] {
        assert_eq!(
            outputs(blocks),
            format!("variable name '{repeated}' appears twice")
        );
    }
    // disjoint ranges, and a plain name that is not an element
    model_description(
        &toy_info(),
        &[
            array("T", 0, 5).from_index(6),
            array("T", 5, 5),
            scalar("T", 10),
            scalar("T[01]", 11),
            array("U", 12, 5),
        ]
        .into_iter()
        .collect(),
        &|_| None,
    )
    .unwrap();
}

#[test]
fn the_model_description_of_a_large_unit() {
    // 3 blocks of 40 000 per-particle variables and one parameter
    let n = 40_000;
    let vars: Variables = [
        VariableBlock::array("T", 0, n, Causality::Output, "K", ""),
        VariableBlock::array("Q", n as u32, n, Causality::Input, "W", ""),
        VariableBlock::array("x", 2 * n as u32, n, Causality::Local, "m", ""),
        VariableBlock::scalar("k", 3 * n as u32, Causality::Parameter, "W/(m.K)", ""),
    ]
    .into_iter()
    .collect();
    let start = |vr: u32| Some(vr as f64 * 0.5);
    let mut info = toy_info();
    info.default_step = None;
    info.default_stop = None;
    let t0 = std::time::Instant::now();
    let xml = model_description(&info, &vars, &start).unwrap();
    let elapsed = t0.elapsed();
    assert_eq!(xml.matches("<ScalarVariable ").count(), 3 * n + 1);
    assert_eq!(xml.matches("<Unknown index=").count(), 2 * n);
    assert!(!xml.contains("<DefaultExperiment"));
    let doc = roxmltree::Document::parse(&xml).unwrap();
    let units: Vec<&str> = doc
        .descendants()
        .filter(|n| n.has_tag_name("Unit"))
        .map(|n| n.attribute("name").unwrap())
        .collect();
    assert_eq!(units, ["K", "W", "W/(m.K)", "m"]);
    // the last output is T[40000], index 40000; Q[1] (vr n) starts at n/2
    let outputs = doc
        .descendants()
        .find(|n| n.has_tag_name("Outputs"))
        .unwrap();
    let last = outputs.children().rfind(|n| n.is_element()).unwrap();
    assert_eq!(last.attribute("index"), Some("40000"));
    let q1 = doc
        .descendants()
        .find(|n| n.attribute("name") == Some("Q[1]"))
        .unwrap();
    let real = q1.children().find(|n| n.has_tag_name("Real")).unwrap();
    assert_eq!(real.attribute("start"), Some("20000.0"));
    // generous: the builder is one pass over a pre-sized String
    assert!(elapsed.as_secs_f64() < 2.0, "{elapsed:?}");
}

#[test]
fn resource_uris_become_paths() {
    let cases = [
        ("file:///tmp/fmu/resources/", "/tmp/fmu/resources"),
        ("file:///tmp/fmu/resources", "/tmp/fmu/resources"),
        ("file:/tmp/fmu/resources/", "/tmp/fmu/resources"),
        ("file://localhost/tmp/fmu", "/tmp/fmu"),
        (
            "file:///tmp/my%20fmu/100%25/r%C3%A9s/",
            "/tmp/my fmu/100%/rés",
        ),
    ];
    for (uri, path) in cases {
        assert_eq!(
            file_uri_to_path(uri).as_deref(),
            Ok(Path::new(path)),
            "{uri}"
        );
    }
    for bad in [
        "tmp/fmu",
        "/tmp/fmu",
        "https://example.invalid/fmu",
        "file://fileserver/share",
        "file:fmu/resources",
        "file:///tmp/%4",
        "file:///tmp/%G0",
        "file:///tmp/a%00b",
    ] {
        assert!(file_uri_to_path(bad).is_err(), "{bad}");
    }
    // round trip through the encoding the tests (and FMPy) use
    let dir = resources("");
    assert_eq!(file_uri_to_path(&file_uri(&dir)).unwrap(), dir);
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}
