//! The netCDF pieces the writer needs beyond the crate: the `NC_CHAR` type
//! and one write call.

use netcdf::types::{NcTypeDescriptor, NcVariableType};

/// NetCDF `NC_CHAR`: the crate has no built-in char type.
#[repr(transparent)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct NcChar(pub(super) i8);

// SAFETY: `NcChar` is a transparent one-byte type, the size of NC_CHAR, with no
// padding and no `Drop`.
unsafe impl NcTypeDescriptor for NcChar {
    fn type_descriptor() -> NcVariableType {
        NcVariableType::Char
    }
}

/// Bytes of `text`, cut or padded with `pad` to `width`.
pub(super) fn chars(text: &str, width: usize, pad: u8) -> Vec<NcChar> {
    let mut bytes: Vec<u8> = text.bytes().take(width).collect();
    bytes.resize(width, pad);
    bytes.into_iter().map(|b| NcChar(b as i8)).collect()
}

/// `put_values` on the variable `name`.
pub(super) fn put<T, E>(
    file: &mut netcdf::FileMut,
    name: &str,
    data: &[T],
    extents: E,
) -> Result<(), netcdf::Error>
where
    T: NcTypeDescriptor,
    E: TryInto<netcdf::Extents>,
    E::Error: Into<netcdf::Error>,
{
    let mut var = file
        .variable_mut(name)
        .ok_or_else(|| netcdf::Error::NotFound(format!("variable {name}")))?;
    var.put_values(data, extents)
}
