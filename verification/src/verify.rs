//! `feather verify`: runs the problems, prints the table, writes the
//! `feather-verify/1` JSON, and says whether everything passed.

use crate::configuration::SchemeConfig;
use crate::metric::Metric;
use crate::problem::{Context, Mode, Problem, TimeSteps};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

/// What to verify.
#[derive(Debug, Clone)]
pub struct VerifyOptions {
    pub mode: Mode,
    /// Problem names to run; empty means all.
    pub only: Vec<String>,
    pub schemes: Vec<SchemeConfig>,
    pub out_dir: PathBuf,
    pub time_steps: TimeSteps,
    /// Name every run as it starts, with its progress and time left.
    pub progress: bool,
}

/// A problem that could not run at all.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProblemFailure {
    pub problem: String,
    pub error: String,
}

/// The `feather-verify/1` document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VerifyReport {
    pub schema: String,
    pub mode: String,
    pub threads: usize,
    /// [`TimeSteps::label`] of the runs.
    #[serde(default = "global_label")]
    pub time_steps: String,
    pub commit: String,
    pub results: Vec<Metric>,
    pub failures: Vec<ProblemFailure>,
    pub wall_s: f64,
}

impl VerifyReport {
    /// Whether every metric passed and every problem ran.
    pub fn passed(&self) -> bool {
        self.failures.is_empty() && self.results.iter().all(|m| m.pass)
    }

    /// The table printed by `feather verify`.
    pub fn table(&self) -> String {
        let mut out = String::new();
        let width = self.results.iter().map(|m| m.scheme.len()).chain([6]).max().unwrap_or(6);
        let _ = writeln!(
            out,
            "{:<18} {:<width$} {:>5} {:<36} {:>12} {:>12} {:<5} {:>8}",
            "problem", "scheme", "res", "metric", "value", "threshold", "pass", "wall s"
        );
        for m in &self.results {
            let threshold = match m.threshold {
                Some(t) => format!("{}{t:.3e}", if m.goal == crate::metric::Goal::AtMost { "<=" } else { ">=" }),
                None => "-".to_string(),
            };
            let pass = if m.threshold.is_none() {
                ""
            } else if m.pass {
                "yes"
            } else {
                "NO"
            };
            let _ = writeln!(
                out,
                "{:<18} {:<width$} {:>5} {:<36} {:>12.4e} {:>12} {:<5} {:>8.2}",
                m.problem, m.scheme, m.resolution, m.metric, m.value, threshold, pass, m.wall_s
            );
        }
        for f in &self.failures {
            let _ = writeln!(out, "{:<18} did not run: {}", f.problem, f.error);
        }
        let failed = self.results.iter().filter(|m| !m.pass).count();
        let checked = self.results.iter().filter(|m| m.threshold.is_some()).count();
        let _ = writeln!(
            out,
            "{} of {checked} thresholds passed, {} problem(s) did not run; {:.1} s wall.",
            checked - failed,
            self.failures.len(),
            self.wall_s
        );
        out
    }
}

/// Runs the selected problems, one after another (each is parallel inside).
pub fn verify(options: &VerifyOptions, problems: &[Box<dyn Problem>], mut progress: impl FnMut(&str)) -> VerifyReport {
    let start = Instant::now();
    let mut results = Vec::new();
    let mut failures = Vec::new();
    for problem in problems.iter().filter(|p| options.only.is_empty() || options.only.iter().any(|o| o == p.name())) {
        progress(problem.name());
        let context = Context {
            mode: options.mode,
            schemes: options.schemes.clone(),
            out_dir: options.out_dir.join(problem.name()),
            time_steps: options.time_steps,
            progress: options.progress,
        };
        let outcome = std::fs::create_dir_all(&context.out_dir)
            .map_err(|e| e.to_string())
            .and_then(|_| problem.run(&context).map_err(|e| e.to_string()));
        match outcome {
            Ok(metrics) => results.extend(metrics),
            Err(error) => failures.push(ProblemFailure { problem: problem.name().to_string(), error }),
        }
    }
    VerifyReport {
        schema: "feather-verify/1".to_string(),
        mode: options.mode.name().to_string(),
        threads: rayon::current_num_threads(),
        time_steps: options.time_steps.label().to_string(),
        commit: current_commit(),
        results,
        failures,
        wall_s: start.elapsed().as_secs_f64(),
    }
}

/// The label of reports written before the choice was recorded.
fn global_label() -> String {
    TimeSteps::default().label().to_string()
}

/// `git rev-parse HEAD` of the working directory, with `-dirty` when the tree
/// has uncommitted changes; "unknown" outside a checkout.
pub fn current_commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "HEAD"]) {
        Some(hash) => match git(&["status", "--porcelain", "--untracked-files=no"]) {
            Some(status) if !status.is_empty() => format!("{hash}-dirty"),
            _ => hash,
        },
        None => "unknown".to_string(),
    }
}
