//! The peak resident memory of this process, as the kernel counts it
//! (`VmHWM` in `/proc/self/status`): what the summary sets beside the
//! estimate.

/// Bytes at the peak so far; None where `/proc` does not say.
pub fn peak_resident() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    super::available::kib_field(&status, "VmHWM")
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_peak_grows_with_what_was_touched() {
        let before = super::peak_resident().expect("Linux has /proc/self/status");
        let block = vec![1u8; 64 << 20];
        let after = super::peak_resident().unwrap();
        assert!(block.iter().map(|&b| b as u64).sum::<u64>() == 64 << 20);
        assert!(after >= before, "{after} < {before}");
        assert!(after >= 64 << 20, "peak {after} below the 64 MiB touched");
    }
}
