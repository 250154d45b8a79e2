//! A [`Unit`](crate::Unit) exported as an FMI 2.0 co-simulation shared library.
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
//! * A step that succeeds with warnings ([`Unit::take_warnings`](crate::Unit::take_warnings)) logs each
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

//!
//! # Files
//!
//! `instance.rs` (the trait [`ExportedUnit`], the instance and the
//! `catch_unwind` every entry point runs under), `logger.rs` (the importer's logger), `pointers.rs` (raw arrays and
//! strings checked into slices), `uri.rs` (fmuResourceLocation), `error.rs`
//! (the refusals), the entry points by FMI function group — `lifecycle.rs`
//! (instantiate, set-up, initialisation, terminate, reset, free), `values.rs`
//! (get/set, do step, status), `state.rs` (FMU states) — and `macros.rs`
//! ([`crate::export_fmi2!`]).

mod error;
mod instance;
mod lifecycle;
mod logger;
mod macros;
mod pointers;
mod state;
mod uri;
mod values;

pub use error::UriError;
pub use instance::{ExportedUnit, Instance};
pub use lifecycle::{
    enter_initialization_mode, exit_initialization_mode, free_instance, get_types_platform,
    get_version, instantiate, reset, set_debug_logging, setup_experiment, terminate,
};
pub use logger::escape_percent;
pub use state::{
    de_serialize_fmu_state, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state,
};
pub use uri::file_uri_to_path;
pub use values::{
    do_step, get_boolean_status, get_real, get_real_status, no_variables, set_real, unsupported,
};
