//! Whether a trajectory file is whole: its classic NetCDF header (CDF-1 or
//! CDF-2, the format grit writes) read by hand, for the number of records
//! it promises and where each variable's data lies, against the file's
//! size. A file cut short (a full disk, a copy that stopped, a crashed
//! host) then says how many frames are whole. Changed bytes inside the
//! data cannot be seen: the classic format has no checksums.

use std::path::Path;

/// What the header says against what the file holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Integrity {
    /// Every record the header counts is in the file.
    Whole { records: u64 },
    /// The file ends inside the data: `readable` of `records` are whole.
    CutShort {
        records: u64,
        readable: u64,
        size: u64,
        needed: u64,
    },
    /// The file ends inside its header (or the header is not one).
    BadHeader { size: u64, why: &'static str },
    /// Not a classic NetCDF file (HDF5-based netCDF-4, CDF-5, anything else):
    /// nothing to say.
    NotClassic,
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    offset_bytes: usize,
}

type Cut = &'static str;

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], Cut> {
        let end = self.at.checked_add(n).ok_or("a length overflows")?;
        let s = self.bytes.get(self.at..end).ok_or(ENDS_IN_HEADER)?;
        self.at = end;
        Ok(s)
    }
    fn u32(&mut self) -> Result<u32, Cut> {
        let b = self.take(4)?;
        Ok(u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn offset(&mut self) -> Result<u64, Cut> {
        if self.offset_bytes == 8 {
            let b = self.take(8)?;
            Ok(u64::from_be_bytes(b.try_into().map_err(|_| "bad offset")?))
        } else {
            self.u32().map(u64::from)
        }
    }
    /// A name or a text: its length, its bytes, padding to 4.
    fn skip_padded(&mut self, n: usize) -> Result<(), Cut> {
        self.take(n.div_ceil(4) * 4).map(|_| ())
    }
    fn name(&mut self) -> Result<(), Cut> {
        let n = self.u32()? as usize;
        self.skip_padded(n)
    }
    /// A list's tag (0 with count 0 when absent) and its count.
    fn list(&mut self, tag: u32) -> Result<usize, Cut> {
        let (t, n) = (self.u32()?, self.u32()?);
        match t {
            0 if n == 0 => Ok(0),
            t if t == tag => Ok(n as usize),
            _ => Err("a list has a wrong tag"),
        }
    }
    fn attributes(&mut self) -> Result<(), Cut> {
        for _ in 0..self.list(0x0C)? {
            self.name()?;
            let size = type_size(self.u32()?)?;
            let n = self.u32()? as usize;
            self.skip_padded(n.checked_mul(size).ok_or("a length overflows")?)?;
        }
        Ok(())
    }
}

fn type_size(nc_type: u32) -> Result<usize, Cut> {
    match nc_type {
        1 | 2 => Ok(1),
        3 => Ok(2),
        4 | 5 => Ok(4),
        6 => Ok(8),
        _ => Err("a variable has an unknown type"),
    }
}

const ENDS_IN_HEADER: Cut = "it ends inside the header";

/// Reads the header of the file at `path` (its first 64 KiB, more while the
/// header goes on) and compares it with the file's size.
pub fn check(path: &Path) -> std::io::Result<Integrity> {
    use std::io::Read;
    let file = std::fs::File::open(path)?;
    let size = file.metadata()?.len();
    let mut prefix = 64 << 10;
    loop {
        let mut bytes = Vec::new();
        (&file).take(prefix).read_to_end(&mut bytes)?;
        match check_prefix(&bytes, size) {
            Integrity::BadHeader { why, .. } if why == ENDS_IN_HEADER && prefix < size => {
                prefix *= 4;
                use std::io::Seek;
                (&file).seek(std::io::SeekFrom::Start(0))?;
            }
            found => return Ok(found),
        }
    }
}

/// [`check`] on a whole file's bytes.
pub fn check_bytes(bytes: &[u8]) -> Integrity {
    check_prefix(bytes, bytes.len() as u64)
}

/// [`check`] on the first bytes of a file of `size` bytes.
fn check_prefix(bytes: &[u8], size: u64) -> Integrity {
    let offset_bytes = match bytes.get(..4) {
        Some([b'C', b'D', b'F', 1]) => 4,
        Some([b'C', b'D', b'F', 2]) => 8,
        Some(_) => return Integrity::NotClassic,
        None if bytes.is_empty() || bytes.starts_with(&b"CDF"[..bytes.len().min(3)]) => {
            return Integrity::BadHeader {
                size,
                why: ENDS_IN_HEADER,
            };
        }
        None => return Integrity::NotClassic,
    };
    let mut r = Reader {
        bytes,
        at: 4,
        offset_bytes,
    };
    match layout(&mut r) {
        Ok((records, fixed_end, record_vars, record_size)) => {
            let needed_for = |k: u64| {
                record_vars
                    .iter()
                    .map(|&(begin, vsize)| {
                        k.checked_sub(1)
                            .map_or(0, |k1| begin + k1 * record_size + vsize)
                    })
                    .max()
                    .unwrap_or(0)
                    .max(fixed_end)
            };
            let needed = needed_for(records);
            if size >= needed {
                return Integrity::Whole { records };
            }
            let readable = (0..records)
                .rev()
                .find(|&k| needed_for(k) <= size)
                .unwrap_or(0);
            Integrity::CutShort {
                records,
                readable,
                size,
                needed,
            }
        }
        Err(why) => Integrity::BadHeader { size, why },
    }
}

/// Where the data lies: the records the header counts, where the fixed
/// data ends, each record variable's (begin, vsize), the size of one record.
type Layout = (u64, u64, Vec<(u64, u64)>, u64);

fn layout(r: &mut Reader<'_>) -> Result<Layout, Cut> {
    let records = u64::from(r.u32()?);
    let mut record_dim = None;
    for d in 0..r.list(0x0A)? {
        r.name()?;
        if r.u32()? == 0 {
            record_dim = Some(d as u32);
        }
    }
    r.attributes()?;
    let (mut fixed_end, mut record_vars) = (0u64, Vec::new());
    for _ in 0..r.list(0x0B)? {
        r.name()?;
        let rank = r.u32()? as usize;
        let mut first = None;
        for k in 0..rank {
            let id = r.u32()?;
            if k == 0 {
                first = Some(id);
            }
        }
        r.attributes()?;
        type_size(r.u32()?)?;
        let vsize = u64::from(r.u32()?);
        let begin = r.offset()?;
        if first.is_some() && first == record_dim {
            record_vars.push((begin, vsize));
        } else {
            fixed_end = fixed_end.max(begin + vsize);
        }
    }
    // one record variable alone is not padded: its vsize is the record
    let record_size = record_vars.iter().map(|v| v.1).sum();
    Ok((records, fixed_end, record_vars, record_size))
}
