//! The memory a run may take: the smallest of what the kernel says is
//! available (`MemAvailable` in `/proc/meminfo`), what the control group
//! leaves (`memory.max − memory.current`, cgroup v2) and the limit set in
//! the environment variable `GRIT_MEMORY_LIMIT`.

use std::fmt;

/// The environment variable that caps the memory grit plans for.
pub const LIMIT_VARIABLE: &str = "GRIT_MEMORY_LIMIT";

/// Where the figure of [`Available`] comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `MemAvailable` in `/proc/meminfo`.
    Kernel,
    /// The control group's `memory.max` less its `memory.current`.
    ControlGroup,
    /// [`LIMIT_VARIABLE`].
    Variable,
    /// A budget the caller gave (`scene::Budget::Bytes`).
    Budget,
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Source::Kernel => "MemAvailable in /proc/meminfo",
            Source::ControlGroup => "the control group's memory.max less memory.current",
            Source::Variable => LIMIT_VARIABLE,
            Source::Budget => "the budget given",
        })
    }
}

/// Bytes a run may take, and where that figure comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Available {
    pub bytes: u64,
    pub source: Source,
}

/// A [`LIMIT_VARIABLE`] that is not a size.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{LIMIT_VARIABLE} = \"{value}\" is not a size: give bytes, or a number with K, M, G or T (powers of 1024), e.g. 8G"
)]
pub struct LimitError {
    pub value: String,
}

/// What this machine (or [`LIMIT_VARIABLE`]) leaves a run; `Ok(None)` when
/// neither the kernel nor the variable says.
pub fn available() -> Result<Option<Available>, LimitError> {
    let limit = match std::env::var(LIMIT_VARIABLE) {
        Ok(v) => Some(parse_size(&v).ok_or(LimitError { value: v })?),
        Err(_) => None,
    };
    let candidates = [
        std::fs::read_to_string("/proc/meminfo")
            .ok()
            .and_then(|t| mem_available(&t))
            .map(|bytes| Available {
                bytes,
                source: Source::Kernel,
            }),
        control_group().map(|bytes| Available {
            bytes,
            source: Source::ControlGroup,
        }),
        limit.map(|bytes| Available {
            bytes,
            source: Source::Variable,
        }),
    ];
    Ok(candidates.into_iter().flatten().min_by_key(|a| a.bytes))
}

/// `MemAvailable` of a `/proc/meminfo` text, in bytes.
fn mem_available(meminfo: &str) -> Option<u64> {
    kib_field(meminfo, "MemAvailable")
}

/// The field `key` of a `/proc` text of `Key:   N kB` lines, in bytes.
pub(crate) fn kib_field(text: &str, key: &str) -> Option<u64> {
    let line = text
        .lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))?;
    let kib: u64 = line.trim().trim_end_matches("kB").trim().parse().ok()?;
    kib.checked_mul(1024)
}

/// What the cgroup v2 of this process may still take.
fn control_group() -> Option<u64> {
    let read = |name: &str| std::fs::read_to_string(format!("/sys/fs/cgroup/{name}")).ok();
    let max: u64 = read("memory.max")?.trim().parse().ok()?;
    let current: u64 = read("memory.current")?.trim().parse().ok()?;
    Some(max.saturating_sub(current))
}

/// A size: bytes, or a number followed by K, M, G or T (with an optional
/// `iB` or `B`), powers of 1024.
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let t = t
        .strip_suffix("iB")
        .or_else(|| t.strip_suffix('B'))
        .unwrap_or(t);
    let (number, scale) = match t.char_indices().last()? {
        (k, c) if c.is_ascii_alphabetic() => {
            let power = match c.to_ascii_uppercase() {
                'K' => 1,
                'M' => 2,
                'G' => 3,
                'T' => 4,
                _ => return None,
            };
            (&t[..k], 1024f64.powi(power))
        }
        _ => (t, 1.0),
    };
    let value: f64 = number.trim().parse().ok()?;
    let bytes = value * scale;
    (bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64).then_some(bytes as u64)
}

/// A size for people: `12.3 GiB`, `640 MiB`, `12 KiB`.
pub fn human(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes;
    let mut unit = 0;
    while value >= 1024.0 && unit < UNITS.len() - 1 {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 || value >= 100.0 {
        format!("{value:.0} {}", UNITS[unit])
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_are_read_in_powers_of_1024() {
        assert_eq!(parse_size("4096"), Some(4096));
        assert_eq!(parse_size("8G"), Some(8 << 30));
        assert_eq!(parse_size("1.5 GiB"), Some(3 << 29));
        assert_eq!(parse_size("512M"), Some(512 << 20));
        assert_eq!(parse_size("2kB"), Some(2048));
        for bad in ["", "G", "-1G", "8X", "nan", "1e400", "0"] {
            assert_eq!(parse_size(bad), None, "{bad}");
        }
    }

    #[test]
    fn mem_available_is_read_from_meminfo() {
        let text = "MemTotal:       24000000 kB\nMemFree:  100 kB\nMemAvailable:   20000000 kB\n";
        assert_eq!(mem_available(text), Some(20_000_000 * 1024));
        assert_eq!(mem_available("MemTotal: 1 kB\n"), None);
    }

    #[test]
    fn human_sizes() {
        assert_eq!(human(512.0), "512 B");
        assert_eq!(human(1536.0), "1.5 KiB");
        assert_eq!(human(300.0 * 1048576.0), "300 MiB");
        assert_eq!(human(12.34 * 1073741824.0), "12.3 GiB");
    }
}
