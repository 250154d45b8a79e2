//! Raw arrays and strings of the C caller, checked into slices and `CStr`s.

use super::error::CallError;
use crate::fmi2::types::Fmi2String;
use std::ffi::CStr;

/// The slice of `n` elements at `ptr`; refused when `ptr` is null (unless
/// `n == 0`), misaligned or `n` is too large.
///
/// # Safety
/// A non-null `ptr` points to `n` valid elements that stay valid and unwritten
/// for `'a`.
pub(super) unsafe fn slice_in<'a, T>(
    ptr: *const T,
    n: usize,
    name: &str,
) -> Result<&'a [T], CallError> {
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
pub(super) unsafe fn slice_out<'a, T>(
    ptr: *mut T,
    n: usize,
    name: &str,
) -> Result<&'a mut [T], CallError> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, name)?;
    // SAFETY: as in slice_in, and the elements are writable and unaliased.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

fn check_array<T>(ptr: *const T, n: usize, name: &str) -> Result<(), CallError> {
    if ptr.is_null() {
        return Err(CallError::NullArray {
            name: name.to_string(),
            n,
        });
    }
    if !ptr.is_aligned() {
        return Err(CallError::MisalignedArray {
            name: name.to_string(),
        });
    }
    if n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(CallError::ArrayLength {
            name: name.to_string(),
            n,
        });
    }
    Ok(())
}

/// The string at `ptr`, or an error naming the argument when it is null.
///
/// # Safety
/// A non-null `ptr` is a NUL-terminated string valid for `'a`.
pub(super) unsafe fn c_string<'a>(ptr: Fmi2String, name: &str) -> Result<&'a CStr, CallError> {
    if ptr.is_null() {
        return Err(CallError::NullString {
            name: name.to_string(),
        });
    }
    // SAFETY: non-null and NUL-terminated by the contract above.
    Ok(unsafe { CStr::from_ptr(ptr) })
}
