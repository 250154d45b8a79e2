//! FMU states: fmi2GetFMUstate, fmi2SetFMUstate, fmi2FreeFMUstate and the
//! serialisation functions, over the bytes of [`Unit::save_state`](crate::Unit::save_state) behind a tag.

use super::error::CallError;
use super::instance::{ExportedUnit, with_instance};
use super::pointers::{slice_in, slice_out};
use crate::fmi2::types::{Fmi2Byte, Fmi2Component, Fmi2FmuState, Fmi2Status};

/// Tag of an FMU state made by this module.
const STATE_MAGIC: u64 = u64::from_be_bytes(*b"gritstat");

/// An FMU state (fmi2FMUstate): the bytes of [`Unit::save_state`](crate::Unit::save_state), behind a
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
unsafe fn fmu_state<'a>(
    state: Fmi2FmuState,
    name: &'static str,
) -> Result<&'a mut FmuState, CallError> {
    let p = state.cast::<FmuState>();
    if p.is_null() || !p.is_aligned() {
        return Err(CallError::NullState { name });
    }
    // SAFETY: by the contract above a non-null `state` points to a live
    // FmuState (repr(C): the tag is its first 8 bytes).
    if unsafe { std::ptr::addr_of!((*p).magic).read() } != STATE_MAGIC {
        return Err(CallError::ForeignState { name });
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
unsafe fn store_state(slot: *mut Fmi2FmuState, bytes: Vec<u8>) -> Result<(), CallError> {
    if slot.is_null() {
        return Err(CallError::NullSlot);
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

/// fmi2GetFMUstate → [`Unit::save_state`](crate::Unit::save_state) into `*state` (a new state when
/// `*state` is NULL, else the one there is overwritten).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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

/// fmi2SetFMUstate → [`Unit::restore_state`](crate::Unit::restore_state) (refused, nothing changed, for
/// a state of another unit or version).
///
/// # Safety
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
                return Err(CallError::NullSlot);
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
                return Err(CallError::StateSize {
                    size,
                    len: bytes.len(),
                });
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
/// See the [module contract](crate::fmi2::export#safety-contract-of-the-entry-points);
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
