//! The binary form of a unit's (or a run's) dynamic state: a header — the
//! format tag and the grit version that wrote it — then the state, both in
//! postcard (serde; integers as varints, `f64` as its 8 little-endian bytes,
//! so every value round-trips bit for bit).
//!
//! A state is read back only by the same grit version: the layout follows the
//! solvers' data structures and is not kept compatible across versions.

use serde::Serialize;
use serde::de::DeserializeOwned;
use thiserror::Error;

/// Format tag at the start of every encoded state.
pub const STATE_FORMAT: &str = "grit-state";

/// The version that writes, and the only one that reads, a state.
pub const STATE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// Why a state could not be encoded or read back.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum StateError {
    #[error("cannot encode the state: {0}")]
    Encode(postcard::Error),
    #[error("not a grit state (no header)")]
    NoHeader,
    #[error("not a grit state (wrong format tag)")]
    WrongFormat,
    #[error("not a grit state (no version)")]
    NoVersion,
    #[error(
        "the state was written by grit {version}; this is grit {}, which reads only its own",
        STATE_VERSION
    )]
    OtherVersion { version: String },
    #[error("the state is damaged or truncated: {0}")]
    Damaged(postcard::Error),
    #[error("the state is damaged: {0} bytes past its end")]
    PastTheEnd(usize),
}

/// `value` behind the header, as bytes.
pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, StateError> {
    postcard::to_allocvec(&(STATE_FORMAT, STATE_VERSION, value)).map_err(StateError::Encode)
}

/// Refuses bytes that do not start with this version's header.
pub fn check_header(bytes: &[u8]) -> Result<(), StateError> {
    header(bytes).map(|_| ())
}

/// The payload after the header, checked.
fn header(bytes: &[u8]) -> Result<&[u8], StateError> {
    let (format, rest): (String, &[u8]) =
        postcard::take_from_bytes(bytes).map_err(|_| StateError::NoHeader)?;
    if format != STATE_FORMAT {
        return Err(StateError::WrongFormat);
    }
    let (version, rest): (String, &[u8]) =
        postcard::take_from_bytes(rest).map_err(|_| StateError::NoVersion)?;
    if version != STATE_VERSION {
        return Err(StateError::OtherVersion { version });
    }
    Ok(rest)
}

/// The value behind the header of `bytes`: refuses another format, another
/// version, a truncated or over-long payload, with a message saying which.
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, StateError> {
    let rest = header(bytes)?;
    let (value, rest): (T, &[u8]) = postcard::take_from_bytes(rest).map_err(StateError::Damaged)?;
    if !rest.is_empty() {
        return Err(StateError::PastTheEnd(rest.len()));
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_bit_for_bit_and_damage_is_refused() {
        let v = vec![0.1f64, -0.0, f64::MIN_POSITIVE / 3.0, f64::MAX, f64::NAN];
        let bytes = encode(&v).unwrap();
        let back: Vec<f64> = decode(&bytes).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back), bits(&v));
        let cut = decode::<Vec<f64>>(&bytes[..bytes.len() - 1])
            .unwrap_err()
            .to_string();
        assert!(cut.contains("damaged or truncated"), "{cut}");
        let mut long = bytes.clone();
        long.push(0);
        let long = decode::<Vec<f64>>(&long).unwrap_err().to_string();
        assert!(long.contains("1 bytes past its end"), "{long}");
        let other = postcard::to_allocvec(&(STATE_FORMAT, "0.0.0-other", &v)).unwrap();
        let other = decode::<Vec<f64>>(&other).unwrap_err().to_string();
        assert!(other.contains("written by grit 0.0.0-other"), "{other}");
        assert!(
            decode::<Vec<f64>>(b"junk")
                .unwrap_err()
                .to_string()
                .contains("not a grit state")
        );
    }
}
