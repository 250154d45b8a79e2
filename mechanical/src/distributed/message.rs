//! The messages of the exchange: a 7-byte header (kind, a failed flag,
//! the orientation kind, the record count) and fixed-size records,
//! little-endian, so that every value arrives bit for bit; [`Reader`]
//! checks a message against its header before any record is read.

use super::exchange::ExchangeError;
use crate::Vec3;
use crate::orientation::Orientation;
use nalgebra::{Quaternion, UnitQuaternion};

pub(super) const UNTRACKED: u8 = 0;
pub(super) const PLANAR: u8 = 1;
pub(super) const SPATIAL: u8 = 2;

pub(super) const MIGRATE: u8 = 1;
pub(super) const GHOSTS: u8 = 2;
pub(super) const UPDATE: u8 = 3;

/// kind (u8), failed (u8), orientation kind (u8), record count (u32).
pub(super) const HEADER: usize = 7;

pub(super) fn kind_name(kind: u8) -> &'static str {
    match kind {
        MIGRATE => "migration",
        GHOSTS => "ghost",
        _ => "ghost update",
    }
}

/// Bytes of one orientation.
pub(super) fn orientation_bytes(kind: u8) -> usize {
    match kind {
        PLANAR => 8,
        SPATIAL => 32,
        _ => 0,
    }
}

/// Bytes of one record of a message `kind`.
pub(super) fn record_bytes(kind: u8, orientation: u8) -> usize {
    orientation_bytes(orientation)
        + match kind {
            // id; x, v, ω, F, τ; R, m, 1/m, 1/I, dissipated, Σ dissipated; material, group, free
            MIGRATE => 4 + 5 * 24 + 6 * 8 + 2 + 2 + 1,
            // id, shift; x + sL, v, ω; R, m; material, group, free
            GHOSTS => 4 + 3 + 3 * 24 + 2 * 8 + 2 + 2 + 1,
            // id; x + sL, v, ω
            _ => 4 + 3 * 24,
        }
}

pub(super) fn orientation_kind(o: &Orientation) -> u8 {
    match o {
        Orientation::Untracked => UNTRACKED,
        Orientation::Planar(_) => PLANAR,
        Orientation::Spatial(_) => SPATIAL,
    }
}

pub(super) fn put_u32(b: &mut Vec<u8>, v: u32) {
    b.extend_from_slice(&v.to_le_bytes());
}
pub(super) fn put_u16(b: &mut Vec<u8>, v: u16) {
    b.extend_from_slice(&v.to_le_bytes());
}
pub(super) fn put_f64(b: &mut Vec<u8>, v: f64) {
    b.extend_from_slice(&v.to_le_bytes());
}
pub(super) fn put_vec3(b: &mut Vec<u8>, v: &Vec3) {
    put_f64(b, v.x);
    put_f64(b, v.y);
    put_f64(b, v.z);
}
pub(super) fn put_orientation(b: &mut Vec<u8>, o: &Orientation, i: usize) {
    match o {
        Orientation::Untracked => {}
        Orientation::Planar(t) => put_f64(b, t[i]),
        Orientation::Spatial(q) => {
            for c in q[i].coords.iter() {
                put_f64(b, *c);
            }
        }
    }
}

pub(super) fn start(b: &mut Vec<u8>, kind: u8, orientation: u8) {
    b.clear();
    b.extend_from_slice(&[kind, 0, orientation, 0, 0, 0, 0]);
}

/// Writes the record count and the failed flag into a started message.
pub(super) fn finish(b: &mut [u8], count: usize, failed: bool) {
    b[1] = u8::from(failed);
    b[3..7].copy_from_slice(&(count as u32).to_le_bytes());
}

/// A message checked against its header: the records start at HEADER.
pub(super) struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    from: usize,
}

impl<'a> Reader<'a> {
    /// Checks the header of `bytes` from rank `from` (kind, failed flag,
    /// orientation, length) and returns the reader and the record count.
    pub(super) fn open(
        bytes: &'a [u8],
        from: usize,
        kind: u8,
        orientation: u8,
    ) -> Result<(Self, usize), ExchangeError> {
        if bytes.len() < HEADER {
            return Err(ExchangeError::Length {
                from,
                expected: HEADER,
                got: bytes.len(),
            });
        }
        if bytes[0] != kind {
            return Err(ExchangeError::Kind {
                from,
                expected: kind_name(kind),
                got: bytes[0],
            });
        }
        if bytes[1] != 0 {
            return Err(ExchangeError::PeerFailed(from));
        }
        if bytes[2] != orientation {
            return Err(ExchangeError::Orientation {
                from,
                expected: orientation,
                got: bytes[2],
            });
        }
        let count = u32::from_le_bytes([bytes[3], bytes[4], bytes[5], bytes[6]]) as usize;
        let expected = count
            .checked_mul(record_bytes(kind, orientation))
            .and_then(|r| r.checked_add(HEADER))
            .unwrap_or(usize::MAX);
        if bytes.len() != expected {
            return Err(ExchangeError::Length {
                from,
                expected,
                got: bytes.len(),
            });
        }
        Ok((
            Reader {
                bytes,
                at: HEADER,
                from,
            },
            count,
        ))
    }

    pub(super) fn take<const N: usize>(&mut self) -> Result<[u8; N], ExchangeError> {
        let out = self
            .bytes
            .get(self.at..self.at + N)
            .and_then(|s| <[u8; N]>::try_from(s).ok())
            .ok_or(ExchangeError::Length {
                from: self.from,
                expected: self.at + N,
                got: self.bytes.len(),
            })?;
        self.at += N;
        Ok(out)
    }
    pub(super) fn u8(&mut self) -> Result<u8, ExchangeError> {
        Ok(self.take::<1>()?[0])
    }
    pub(super) fn u16(&mut self) -> Result<u16, ExchangeError> {
        Ok(u16::from_le_bytes(self.take()?))
    }
    pub(super) fn u32(&mut self) -> Result<u32, ExchangeError> {
        Ok(u32::from_le_bytes(self.take()?))
    }
    pub(super) fn f64(&mut self) -> Result<f64, ExchangeError> {
        Ok(f64::from_le_bytes(self.take()?))
    }
    pub(super) fn vec3(&mut self) -> Result<Vec3, ExchangeError> {
        Ok(Vec3::new(self.f64()?, self.f64()?, self.f64()?))
    }
    /// One orientation onto `o` (of the kind the header was checked against).
    pub(super) fn orientation_onto(&mut self, o: &mut Orientation) -> Result<(), ExchangeError> {
        match o {
            Orientation::Untracked => {}
            Orientation::Planar(t) => t.push(self.f64()?),
            Orientation::Spatial(q) => {
                let (i, j, k, w) = (self.f64()?, self.f64()?, self.f64()?, self.f64()?);
                q.push(UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k)));
            }
        }
        Ok(())
    }
    /// One orientation into slot `at` of `o`.
    pub(super) fn orientation_at(
        &mut self,
        o: &mut Orientation,
        at: usize,
    ) -> Result<(), ExchangeError> {
        match o {
            Orientation::Untracked => {}
            Orientation::Planar(t) => t[at] = self.f64()?,
            Orientation::Spatial(q) => {
                let (i, j, k, w) = (self.f64()?, self.f64()?, self.f64()?, self.f64()?);
                q[at] = UnitQuaternion::new_unchecked(Quaternion::new(w, i, j, k));
            }
        }
        Ok(())
    }
}

// ---- in-place reordering with reused scratch ----
