//! The process's peak resident memory, as the kernel counts it (`VmHWM` in
//! `/proc/self/status` on Linux), for reports of renders under a memory budget.

/// Peak resident set size in bytes, where the system reports it.
pub fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}
