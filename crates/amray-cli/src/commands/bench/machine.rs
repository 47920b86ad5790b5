//! What a bench result says about where and when it ran: host name, CPU model and
//! counts (from `/proc/cpuinfo`), the commit (`git rev-parse --short HEAD` at run time)
//! and the UTC date. Anything that cannot be read is "unknown", never an error: a
//! result without a commit is still a result.

use serde::{Deserialize, Serialize};

/// The machine and build a bench ran on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MachineInfo {
    /// `--machine`, or the host name.
    pub machine: String,
    /// The CPU's model name.
    pub cpu_model: String,
    /// Physical cores (distinct core ids per package), 0 when unknown.
    pub cores: usize,
    /// Hardware threads the OS offers.
    pub hardware_threads: usize,
    /// Threads the renderer's pool uses.
    pub threads: usize,
    /// `git rev-parse --short HEAD`, or "unknown".
    pub commit: String,
    /// UTC, ISO 8601 to the second.
    pub date: String,
}

impl MachineInfo {
    /// This machine now, named `machine` (else by its host name).
    pub fn here(machine: Option<&str>) -> MachineInfo {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let (cpu_model, cores) = parse_cpuinfo(&cpuinfo);
        MachineInfo {
            machine: machine.map_or_else(hostname, str::to_string),
            cpu_model,
            cores,
            hardware_threads: std::thread::available_parallelism().map_or(0, |n| n.get()),
            threads: rayon::current_num_threads(),
            commit: commit(),
            date: utc_date(std::time::SystemTime::now()),
        }
    }
}

/// The model name and the physical core count of a `/proc/cpuinfo` text.
fn parse_cpuinfo(text: &str) -> (String, usize) {
    let value = |line: &str, key: &str| {
        let (k, v) = line.split_once(':')?;
        (k.trim() == key).then(|| v.trim().to_string())
    };
    let model = text
        .lines()
        .find_map(|l| value(l, "model name"))
        .unwrap_or_else(|| "unknown".into());
    // A core is a (physical id, core id) pair; without those lines (some VMs) the count
    // of processors is the best there is.
    let mut cores = std::collections::BTreeSet::new();
    let mut package = String::new();
    let mut processors = 0;
    for line in text.lines() {
        if let Some(p) = value(line, "physical id") {
            package = p;
        } else if let Some(c) = value(line, "core id") {
            cores.insert((package.clone(), c));
        } else if value(line, "processor").is_some() {
            processors += 1;
        }
    }
    let count = if cores.is_empty() {
        processors
    } else {
        cores.len()
    };
    (model, count)
}

fn hostname() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

fn commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .stderr(std::process::Stdio::null())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// `t` as `YYYY-MM-DDThh:mm:ssZ` (the civil-from-days conversion of H. Hinnant's
/// date algorithms, so that no date crate is needed for one timestamp).
fn utc_date(t: std::time::SystemTime) -> String {
    let secs = t
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, UNIX_EPOCH};

    #[test]
    fn dates_in_utc() {
        assert_eq!(utc_date(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        // 2000-02-29 (a leap day of a century year) and a time of day.
        let leap = UNIX_EPOCH + Duration::from_secs(951_782_400 + 3_723);
        assert_eq!(utc_date(leap), "2000-02-29T01:02:03Z");
        let later = UNIX_EPOCH + Duration::from_secs(1_797_465_600);
        assert_eq!(utc_date(later), "2026-12-17T00:00:00Z");
    }

    #[test]
    fn cpuinfo_model_and_cores() {
        let two_threads_per_core = "processor\t: 0\nmodel name\t: AMD EPYC\nphysical id\t: 0\ncore id\t: 0\n\n\
            processor\t: 1\nmodel name\t: AMD EPYC\nphysical id\t: 0\ncore id\t: 0\n\n\
            processor\t: 2\nmodel name\t: AMD EPYC\nphysical id\t: 0\ncore id\t: 1\n";
        assert_eq!(parse_cpuinfo(two_threads_per_core), ("AMD EPYC".into(), 2));
        let no_ids = "processor : 0\nmodel name : X\nprocessor : 1\n";
        assert_eq!(parse_cpuinfo(no_ids), ("X".into(), 2));
        assert_eq!(parse_cpuinfo(""), ("unknown".into(), 0));
    }
}
