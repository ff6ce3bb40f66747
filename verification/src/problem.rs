//! The verification-problem abstraction: build the scene for a scheme and
//! resolution, run it, measure against the reference, return metrics; and write
//! the profile data (CSV) and a picture (PNG) so a person can look.

use crate::configuration::SchemeConfig;
use crate::metric::Metric;
use feather::run::RunOptions;
use feather::scene::{Scene, SchemeChoice, Steps};
use std::path::PathBuf;

/// How much to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Small resolutions: the whole suite in under 3 minutes on 2 cores.
    Quick,
    /// The higher resolutions.
    Full,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Quick => "quick",
            Mode::Full => "full",
        }
    }
}

/// What a problem is asked to do.
#[derive(Debug, Clone)]
pub struct Context {
    pub mode: Mode,
    pub schemes: Vec<SchemeConfig>,
    /// The problem's own folder for CSV, PNG and resolved scene files.
    pub out_dir: PathBuf,
    /// How the problem's SPH runs step in time.
    pub time_steps: TimeSteps,
    /// Name each run on standard error as it starts and show its progress and
    /// estimated time left (the full suite's runs take minutes to hours).
    pub progress: bool,
}

impl Context {
    /// The options of the run `name`, in its folder of the problem's; with
    /// progress on, the run is named on standard error as it starts.
    pub fn run_options(&self, name: &str) -> RunOptions {
        if self.progress {
            eprintln!("    run {name}");
        }
        RunOptions { out: self.out_dir.join(name), progress: self.progress, resume: false }
    }

    /// Sets the problem's chosen time stepping on an SPH `scene`.
    pub fn apply_time_steps(&self, scene: &mut Scene) {
        scene.time.steps = self.time_steps.steps;
        scene.time.limiter = self.time_steps.limiter;
    }
}

/// Global or individual time steps (with or without the limiter) for the
/// problems' SPH runs; test-particle orbits always take their fixed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeSteps {
    pub steps: Steps,
    pub limiter: bool,
}

impl Default for TimeSteps {
    fn default() -> Self {
        Self { steps: Steps::Global, limiter: true }
    }
}

impl TimeSteps {
    /// "global", "individual" or "individual without limiter".
    pub fn label(self) -> &'static str {
        match (self.steps, self.limiter) {
            (Steps::Global, _) => "global",
            (Steps::Individual, true) => "individual",
            (Steps::Individual, false) => "individual without limiter",
        }
    }
}

/// A problem failed to run at all (as opposed to missing a threshold).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct ProblemError(pub String);

impl From<std::io::Error> for ProblemError {
    fn from(e: std::io::Error) -> Self {
        ProblemError(format!("cannot write output: {e}"))
    }
}

/// One verification problem.
pub trait Problem: Sync {
    /// Short name, as used by `feather verify --only`.
    fn name(&self) -> &'static str;
    /// The metric a reader looks at first (the summary's headline error).
    fn headline(&self) -> &'static str;
    /// Runs every scheme and resolution of the mode and returns the metrics.
    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError>;
}

/// The scheme's name as scenes and reports spell it.
pub fn scheme_name(scheme: SchemeChoice) -> &'static str {
    match scheme {
        SchemeChoice::Sph => "sph",
        SchemeChoice::Rpsph => "rpsph",
        SchemeChoice::Pesph => "pesph",
    }
}
