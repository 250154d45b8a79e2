//! Values and steps: fmi2GetReal, fmi2SetReal, the Integer/Boolean/String
//! variants (this unit has none), fmi2DoStep, the status functions, and the
//! functions not supported.

use super::error::CallError;
use super::instance::{ExportedUnit, with_instance, with_instance_status};
use super::pointers::{slice_in, slice_out};
use crate::fmi2::types::{
    FMI2_FALSE, Fmi2Boolean, Fmi2Component, Fmi2Real, Fmi2Status, Fmi2ValueReference,
};
use std::ffi::c_int;

/// fmi2GetReal → [`Unit::get_real`](crate::Unit::get_real).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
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

/// fmi2SetReal → [`Unit::set_real`](crate::Unit::set_real).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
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
                Some(&reference) => Err(CallError::NoVariables {
                    reference,
                    kind: kind.to_string(),
                }),
            }
        })
    }
}

/// A function this unit does not support: fmi2Error with the log line
/// "`function` is not supported by this unit".
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
pub unsafe fn unsupported<U: ExportedUnit>(c: Fmi2Component, function: &'static str) -> Fmi2Status {
    // SAFETY: module contract.
    unsafe {
        with_instance::<U>(c, function, |_| {
            Err(CallError::Unsupported(function.to_string()))
        })
    }
}

/// fmi2DoStep → [`Unit::do_step`](crate::Unit::do_step) (synchronous; noSetFMUStatePriorToCurrentPoint
/// is not used: a state taken before the step stays valid). The warnings of
/// the step ([`Unit::take_warnings`](crate::Unit::take_warnings)) are logged one by one (fmi2Warning,
/// `logStatusWarning`), and the step then returns fmi2Warning.
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points).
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
                return Err(CallError::Unsupported(format!(
                    "fmi2GetRealStatus({})",
                    status_kind_name(kind)
                )));
            }
            let out = slice_out(value, 1, "value")?;
            let time = instance.time.ok_or(CallError::TimeUnknown)?;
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
                return Err(CallError::Unsupported(format!(
                    "fmi2GetBooleanStatus({})",
                    status_kind_name(kind)
                )));
            }
            slice_out(value, 1, "value")?[0] = FMI2_FALSE;
            instance
                .logger
                .trace(|| "fmi2GetBooleanStatus(fmi2Terminated) = fmi2False".into());
            Ok(())
        })
    }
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
