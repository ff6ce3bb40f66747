//! The full report's cost at scale: time per particle-step and peak memory per
//! particle of the uniform box (`feather_benchmarks::scaling_simulation`) from
//! N = 1e4 to 1.6e7, each point in a process of its own (`feather scaling`) so
//! that its peak memory is its own; and the trend of the benchmark history
//! (`results/bench_history.csv`, appended by `scripts/bench.sh history`).

use crate::metric::{Cost, Metric, Row};
use crate::plot::{write_png, Panel, Series, Style};
use crate::report::work_precision::distinct;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::Path;

/// Box sizes of the full report's scaling table.
pub const FULL_SIZES: [usize; 5] = [10_000, 100_000, 1_000_000, 4_000_000, 16_000_000];
/// Thread counts of the scaling table.
pub const THREADS: [usize; 2] = [1, 2];
/// The trend figure of the benchmark history, in the report's folder.
pub const HISTORY_FIGURE: &str = "bench_history.png";
/// Steps per point (the first five untimed).
pub const STEPS: usize = 25;

/// One measured point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScalingRow {
    pub particles: usize,
    pub threads: usize,
    pub timed_steps: usize,
    pub us_per_particle_step: f64,
    pub bytes_per_particle: f64,
}

impl ScalingRow {
    /// Measures a point in this process, on the current thread pool.
    pub fn measure(n: usize, steps: usize) -> Self {
        let point = feather_benchmarks::measure_scaling(n, steps);
        Self {
            particles: point.particles,
            threads: rayon::current_num_threads(),
            timed_steps: point.timed_steps,
            us_per_particle_step: point.us_per_particle_step,
            bytes_per_particle: point.peak_bytes as f64 / point.particles as f64,
        }
    }

    /// Measures a point in a new process of this program (`feather scaling`).
    pub fn measure_apart(n: usize, threads: usize, steps: usize) -> Result<Self, String> {
        let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
        let output = std::process::Command::new(&exe)
            .args(["scaling", "--particles", &n.to_string(), "--threads", &threads.to_string()])
            .args(["--steps", &steps.to_string()])
            .output()
            .map_err(|e| format!("cannot run {}: {e}", exe.display()))?;
        if !output.status.success() {
            return Err(format!(
                "the scaling run at N = {n} on {threads} threads failed: {}",
                String::from_utf8_lossy(&output.stderr)
            ));
        }
        let text = String::from_utf8_lossy(&output.stdout);
        let line = text.lines().last().unwrap_or_default();
        serde_json::from_str(line).map_err(|e| format!("the scaling run printed `{line}`: {e}"))
    }
}

/// The rows as metrics: the time as cost, the memory as information.
pub fn metrics(rows: &[ScalingRow]) -> Vec<Metric> {
    let reference =
        "uniform periodic box of feather-benchmarks (scaling_simulation), steps 6-25, one process per point";
    rows.iter()
        .flat_map(|r| {
            let wall_s = r.us_per_particle_step * 1e-6 * (r.particles * r.timed_steps) as f64;
            let cost = Cost { wall_s, steps: r.timed_steps as u64, particles: r.particles };
            let scheme = format!("sph, {} threads", r.threads);
            let row = Row { problem: "scaling", scheme: &scheme, resolution: r.particles, cost };
            [
                Metric::cost(&row, "us_per_particle_step", r.us_per_particle_step, reference),
                Metric::info(&row, "peak_bytes_per_particle", r.bytes_per_particle, reference),
            ]
        })
        .collect()
}

/// The Markdown table of the rows, one line per size, a column pair per thread count.
pub fn markdown(rows: &[ScalingRow]) -> String {
    let mut threads: Vec<usize> = rows.iter().map(|r| r.threads).collect();
    threads.sort_unstable();
    threads.dedup();
    let mut md = String::from("| particles |");
    for t in &threads {
        let _ = write!(md, " us per particle-step, {t} threads | bytes per particle, {t} threads |");
    }
    md.push_str("\n| ---: |");
    md.push_str(&" ---: | ---: |".repeat(threads.len()));
    md.push('\n');
    let mut sizes: Vec<usize> = rows.iter().map(|r| r.particles).collect();
    sizes.sort_unstable();
    sizes.dedup();
    for n in sizes {
        let _ = write!(md, "| {n} |");
        for &t in &threads {
            match rows.iter().find(|r| r.particles == n && r.threads == t) {
                Some(r) => {
                    let _ = write!(md, " {:.3} | {:.0} |", r.us_per_particle_step, r.bytes_per_particle);
                }
                None => md.push_str(" | |"),
            }
        }
        md.push('\n');
    }
    md
}

/// One row of the benchmark history.
#[derive(Debug, Clone, PartialEq)]
pub struct HistoryRow {
    pub commit: String,
    pub benchmark: String,
    pub value: f64,
}

/// Reads `results/bench_history.csv` (columns commit, date, machine, rustc,
/// benchmark, value, unit).
pub fn read_history(path: &Path) -> Result<Vec<HistoryRow>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().enumerate().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        let [commit, _, _, _, benchmark, value, _] = fields[..] else {
            return Err(format!("{} line {}: expected 7 fields, found {}", path.display(), k + 1, fields.len()));
        };
        let value = value.parse().map_err(|e| format!("{} line {}: value `{value}`: {e}", path.display(), k + 1))?;
        rows.push(HistoryRow { commit: commit.to_string(), benchmark: benchmark.to_string(), value });
    }
    Ok(rows)
}

/// The commits of the history in the order they first appear.
pub fn commits(rows: &[HistoryRow]) -> Vec<String> {
    distinct(rows.iter().map(|r| r.commit.as_str())).into_iter().map(String::from).collect()
}

/// The trend figure: each benchmark's value at each commit over its value at
/// the first commit that has it, against the commit's place in the history.
pub fn write_history_figure(path: &Path, rows: &[HistoryRow]) -> Result<(), String> {
    let commits = commits(rows);
    let mut by_benchmark: BTreeMap<&str, Vec<(f64, f64)>> = BTreeMap::new();
    for r in rows {
        let place = commits.iter().position(|c| *c == r.commit).expect("listed above") as f64;
        by_benchmark.entry(&r.benchmark).or_default().push((place, r.value));
    }
    let series = by_benchmark
        .into_iter()
        .map(|(benchmark, points)| {
            let first = points[0].1;
            Series {
                label: benchmark.to_string(),
                points: points.iter().map(|&(x, v)| (x, v / first)).collect(),
                style: if benchmark.starts_with("instructions") { Style::Dashed } else { Style::Line },
            }
        })
        .collect();
    let panel = Panel {
        title: "Benchmark history (scripts/bench.sh history)".to_string(),
        x_label: "commit (place in results/bench_history.csv)".to_string(),
        y_label: "median over its first recorded value".to_string(),
        log_x: false,
        log_y: true,
        series,
    };
    write_png(path, &[panel], 1).map_err(|e| format!("cannot draw {}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_rows_are_read_in_order_and_bad_lines_named() {
        let dir = std::env::temp_dir().join(format!("feather-history-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("h.csv");
        let header = "commit,date,machine,rustc,benchmark,value,unit\n";
        std::fs::write(&path, format!("{header}b1,d,m,r,force/x,10.0,ns\na2,d,m,r,force/x,5.0,ns\nb1,d,m,r,i,7,i\n"))
            .unwrap();
        let rows = read_history(&path).unwrap();
        assert_eq!(commits(&rows), ["b1", "a2"]);
        assert_eq!(rows[1].value, 5.0);
        std::fs::write(&path, format!("{header}b1,d,m,force/x,10.0,ns\n")).unwrap();
        assert!(read_history(&path).unwrap_err().contains("line 2"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn the_table_has_a_line_per_size_and_columns_per_thread_count() {
        let row = |particles, threads, us| ScalingRow {
            particles,
            threads,
            timed_steps: 20,
            us_per_particle_step: us,
            bytes_per_particle: 500.0,
        };
        let md = markdown(&[row(100, 1, 1.0), row(100, 2, 0.5), row(1000, 1, 1.1)]);
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[2], "| 100 | 1.000 | 500 | 0.500 | 500 |");
        assert_eq!(lines[3], "| 1000 | 1.100 | 500 | | |");
    }
}
