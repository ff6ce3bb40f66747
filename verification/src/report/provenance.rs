//! Where and how a report was made: commit, compiler, build, machine, date, wall time.

use serde::{Deserialize, Serialize};
use std::time::{SystemTime, UNIX_EPOCH};

/// The provenance block of `metrics.json` and of the report's README.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// `git rev-parse HEAD` of the working directory ("unknown" outside a checkout).
    pub commit: String,
    /// Whether tracked files had uncommitted changes.
    pub dirty: bool,
    pub rustc: String,
    /// Cargo profile, optimisation level, target and RUSTFLAGS the binary was built with.
    pub profile: String,
    pub opt_level: String,
    pub target: String,
    pub rustflags: String,
    pub cpu: String,
    /// Logical cores the machine offers.
    pub cores: usize,
    /// Worker threads the report ran with.
    pub threads: usize,
    pub os: String,
    /// Start of the report, UTC, ISO 8601.
    pub date: String,
    pub wall_s: f64,
}

impl Provenance {
    /// Reads the machine and the build now; `wall_s` is filled in at the end.
    pub fn now() -> Self {
        let commit = crate::verify::current_commit();
        let dirty = commit.ends_with("-dirty");
        Self {
            commit: commit.trim_end_matches("-dirty").to_string(),
            dirty,
            rustc: env!("FEATHER_BUILD_RUSTC").to_string(),
            profile: env!("FEATHER_BUILD_PROFILE").to_string(),
            opt_level: env!("FEATHER_BUILD_OPT_LEVEL").to_string(),
            target: env!("FEATHER_BUILD_TARGET").to_string(),
            rustflags: env!("FEATHER_BUILD_RUSTFLAGS").to_string(),
            cpu: cpu_model(),
            cores: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            threads: rayon::current_num_threads(),
            os: os_name(),
            date: iso_date(SystemTime::now().duration_since(UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0)),
            wall_s: 0.0,
        }
    }
}

/// The first `model name` of `/proc/cpuinfo`, or the architecture.
fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, name)| name.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

/// `PRETTY_NAME` of `/etc/os-release` with the kernel release, or the OS family.
fn os_name() -> String {
    let pretty = std::fs::read_to_string("/etc/os-release").ok().and_then(|text| {
        text.lines().find_map(|l| l.strip_prefix("PRETTY_NAME=")).map(|name| name.trim_matches('"').to_string())
    });
    let kernel = std::fs::read_to_string("/proc/sys/kernel/osrelease").ok().map(|k| k.trim().to_string());
    match (pretty, kernel) {
        (Some(name), Some(kernel)) => format!("{name}, kernel {kernel}"),
        (Some(name), None) => name,
        _ => std::env::consts::OS.to_string(),
    }
}

/// Seconds since 1970 as `YYYY-MM-DDTHH:MM:SSZ` (the civil-from-days algorithm of
/// H. Hinnant, "chrono-Compatible Low-Level Date Algorithms").
fn iso_date(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64;
    let second_of_day = seconds % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z.rem_euclid(146_097);
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 { month_index + 3 } else { month_index - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}Z",
        second_of_day / 3600,
        second_of_day / 60 % 60,
        second_of_day % 60
    )
}

#[cfg(test)]
mod tests {
    use super::iso_date;

    #[test]
    fn dates_match_known_instants() {
        assert_eq!(iso_date(0), "1970-01-01T00:00:00Z");
        // `date -u -d @951782400`: the leap day of 2000.
        assert_eq!(iso_date(951_782_400), "2000-02-29T00:00:00Z");
        // `date -u -d @1797579296`.
        assert_eq!(iso_date(1_797_579_296), "2026-12-18T07:34:56Z");
    }
}
