//! `feather report`: regenerates every number and figure of a reproducibility
//! report in one self-contained folder — the verification suite, the galaxy
//! scene, the hot-loop timings, speed against error, final-state hashes and
//! provenance — as `README.md`, `metrics.json`, figures, CSVs and resolved scenes.

pub mod drift;
pub mod provenance;
pub mod readme;
pub mod scaling;
pub mod state_hash;
pub mod work_precision;

use crate::configuration::SchemeConfig;
use crate::galaxy::{run_galaxy, GalaxyResult, COMPARISON_MYR, MYR};
use crate::metric::{Cost, Metric, Row};
use crate::problem::{scheme_name, Mode, TimeSteps};
use crate::problems::all;
use crate::summary;
use crate::sweep::{summarize, write_montage, write_structure_plot, Overrides, SweepFile};
use crate::thesis::{judge, markdown, random_disk_noise_floor, read_result, read_summary, shipped_claims, Studies};
use crate::verify::{verify, ProblemFailure, VerifyOptions, VerifyReport};
use feather::scene::{InitialConditions, Scene, Steps};
use provenance::Provenance;
use serde::{Deserialize, Serialize};
use state_hash::{hash_runs, StateHash};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The built-in default scene (a reduced standard galaxy), as `feather run` uses it.
pub const DEFAULT_SCENE: &str = include_str!("../../../scenes/default.toml");

/// The thesis's standard galaxy at its resolution, N = 50 000.
pub const STANDARD_SCENE: &str = include_str!("../../../scenes/galaxy_standard.toml");

/// The hard cases: gas at 50 K (spiral shocks at Mach ~300) and a spiral of strength 0.35.
pub const HARD_SCENES: [(&str, &str); 2] = [
    ("scenes/galaxy_cold_50k.toml", include_str!("../../../scenes/galaxy_cold_50k.toml")),
    ("scenes/galaxy_strong_arms.toml", include_str!("../../../scenes/galaxy_strong_arms.toml")),
];

/// Particles of the hard cases in the full report.
pub const HARD_PARTICLES: usize = 5000;

/// The figure of every problem's headline error against wall time, in the report's folder.
pub const SUMMARY_FIGURE: &str = "summary.png";

/// The schema name of `metrics.json` (the `feather-verify/1` fields and more).
pub const REPORT_SCHEMA: &str = "feather-report/1";

/// What a report runs.
#[derive(Debug, Clone)]
pub struct ReportPlan {
    /// "quick", "full", or a name of one's own.
    pub name: String,
    pub verify_mode: Mode,
    /// Verification problems; empty means all.
    pub problems: Vec<String>,
    /// Scheme configurations of the verification and the galaxy scenes.
    pub schemes: Vec<SchemeConfig>,
    /// Galaxy scenes, each run once per scheme configuration.
    pub galaxy: Vec<Scene>,
    /// Parameter studies over a galaxy scene, with the plain formulations among the schemes.
    pub sweeps: Vec<ReportSweep>,
    /// Particles and calls of the hot-loop timings.
    pub kernel_particles: usize,
    pub kernel_repeats: usize,
    /// Box sizes of the scaling table (`scaling`), each on 1 and 2 threads; none in the quick report.
    pub scaling_sizes: Vec<usize>,
    /// The benchmark history to draw (`scripts/bench.sh history`), if any.
    pub bench_history: Option<PathBuf>,
    /// Show the galaxy runs' progress bars.
    pub progress: bool,
    /// Keep the runs' snapshots and checkpoints (otherwise deleted once hashed).
    pub keep_snapshots: bool,
}

/// A parameter study: every combination of the overrides on a base scene.
#[derive(Debug, Clone)]
pub struct ReportSweep {
    pub name: String,
    pub base: Scene,
    pub overrides: Overrides,
}

/// The names of the plain configurations among `schemes` (the studies vary
/// the formulation only).
fn plain_formulations(schemes: &[SchemeConfig]) -> Vec<String> {
    schemes.iter().filter(|c| c.is_plain()).map(SchemeConfig::name).collect()
}

impl ReportPlan {
    /// The quick verification suite, the built-in default scene (N = 4000), a
    /// temperature study of it at N = 2000 to the comparison time (25 000,
    /// 50 000 and 75 000 K: the thesis's figs. 3.3–3.4 at low resolution) and the
    /// hot loops at N = 1e5: under 10 minutes on 2 cores.
    pub fn quick(schemes: Vec<SchemeConfig>) -> Self {
        let scene = Scene::from_toml_str(DEFAULT_SCENE, "built-in default scene").expect("the default scene is valid");
        let mut study = scene.clone();
        if let InitialConditions::Disk(disk) = &mut study.initial_conditions {
            disk.particles = 2000;
        }
        let interval = study.output.snapshot_interval.expect("the default scene has a snapshot interval");
        study.time.end = (COMPARISON_MYR * MYR / interval).round() * interval;
        let temperature = ReportSweep {
            name: "temperature".to_string(),
            base: study,
            overrides: Overrides {
                temperature: vec![25_000.0, 50_000.0, 75_000.0],
                scheme: plain_formulations(&schemes),
                ..Overrides::default()
            },
        };
        Self {
            name: "quick".to_string(),
            verify_mode: Mode::Quick,
            problems: Vec::new(),
            schemes,
            galaxy: vec![scene],
            sweeps: vec![temperature],
            kernel_particles: 100_000,
            kernel_repeats: 11,
            scaling_sizes: Vec::new(),
            bench_history: None,
            progress: true,
            keep_snapshots: false,
        }
    }

    /// The full verification resolutions, the standard galaxy at the thesis's
    /// N = 50 000 to 180 Myr with the global and with individual time steps, the
    /// two hard cases at N = 5000 to 180 Myr with the global step, the
    /// temperature and strength studies at N = 6000
    /// (`sweeps/temperature_n6000.toml` and `sweeps/strength_n6000.toml`, read
    /// from the working directory: the repository root), the hot loops at N = 1e6,
    /// the scaling table from N = 1e4 to 1.6e7 and the benchmark history's trend.
    pub fn full(schemes: Vec<SchemeConfig>) -> Result<Self, String> {
        let scene =
            Scene::from_toml_str(STANDARD_SCENE, "scenes/galaxy_standard.toml").expect("the standard scene is valid");
        let mut individual = scene.clone();
        individual.name = format!("{}_individual", scene.name);
        individual.time.steps = Steps::Individual;
        let mut galaxy = vec![scene, individual];
        for (source, text) in HARD_SCENES {
            let mut hard = Scene::from_toml_str(text, source).expect("the hard scenes are valid");
            if let InitialConditions::Disk(disk) = &mut hard.initial_conditions {
                disk.particles = HARD_PARTICLES;
            }
            hard.name = format!("{}_n{HARD_PARTICLES}", hard.name);
            galaxy.push(hard);
        }
        let mut sweeps = Vec::new();
        for file in ["sweeps/temperature_n6000.toml", "sweeps/strength_n6000.toml"] {
            let sweep = SweepFile::from_file(Path::new(file))?;
            let base = Scene::from_file(&sweep.base).map_err(|e| e.to_string())?;
            let overrides = Overrides { scheme: plain_formulations(&schemes), ..sweep.overrides };
            sweeps.push(ReportSweep { name: sweep.name, base, overrides });
        }
        Ok(Self {
            name: "full".to_string(),
            verify_mode: Mode::Full,
            galaxy,
            sweeps,
            kernel_particles: 1_000_000,
            kernel_repeats: 5,
            scaling_sizes: scaling::FULL_SIZES.to_vec(),
            bench_history: Some(PathBuf::from("results/bench_history.csv")),
            ..Self::quick(schemes)
        })
    }
}

/// `metrics.json`: the `feather-verify/1` document (its fields at the top level)
/// with the galaxy and hot-loop numbers, the final-state hashes and provenance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReportMetrics {
    #[serde(flatten)]
    pub verification: VerifyReport,
    /// [`REPORT_SCHEMA`]; absent in a plain `feather verify --json` file.
    #[serde(default)]
    pub report: String,
    /// Per galaxy run: the analysis at the comparison time and the end, with its cost.
    #[serde(default)]
    pub galaxy: Vec<Metric>,
    /// Hot-loop timings (cost metrics, ns per particle).
    #[serde(default)]
    pub benchmarks: Vec<Metric>,
    #[serde(default)]
    pub galaxy_failures: Vec<ProblemFailure>,
    #[serde(default)]
    pub state_hashes: Vec<StateHash>,
    #[serde(default)]
    pub provenance: Option<Provenance>,
}

impl ReportMetrics {
    /// Reads a `metrics.json`, a report folder holding one, or a `feather verify --json` file.
    pub fn read(path: &Path) -> Result<Self, String> {
        let file = if path.is_dir() { path.join("metrics.json") } else { path.to_path_buf() };
        let text = std::fs::read_to_string(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        let deserializer = &mut serde_json::Deserializer::from_str(&text);
        serde_path_to_error::deserialize(deserializer)
            .map_err(|e| format!("{}: not a feather metrics file: {e}", file.display()))
    }
}

/// One galaxy run of a report.
pub struct GalaxyRun {
    /// Folder relative to the report folder.
    pub folder: String,
    pub scheme: String,
    pub result: GalaxyResult,
    /// Its conserved quantities over the run ([`drift::drift_metrics`]).
    pub drift: Vec<Metric>,
}

/// One case of a parameter study.
pub struct SweepCase {
    pub name: String,
    pub scheme: String,
    /// None if the case did not run to its end.
    pub result: Option<GalaxyResult>,
}

/// One parameter study of a report: its summary table, montage and structure plot.
pub struct SweepRun {
    pub name: String,
    /// Folder relative to the report folder.
    pub folder: String,
    pub cases: Vec<SweepCase>,
    pub montage: bool,
    /// Whether `structure.png` (the statistic against time) was drawn.
    pub structure_plot: bool,
}

/// Everything a report's README is written from.
pub struct Report {
    pub plan_name: String,
    pub metrics: ReportMetrics,
    pub galaxy_runs: Vec<GalaxyRun>,
    pub sweeps: Vec<SweepRun>,
    /// Work–precision figures and the problem each belongs to.
    pub work_precision: Vec<(String, Option<String>)>,
    /// The scaling table's points (none in the quick report).
    pub scaling: Vec<scaling::ScalingRow>,
    /// The benchmark history drawn in [`scaling::HISTORY_FIGURE`], if any.
    pub bench_history: Option<Vec<scaling::HistoryRow>>,
    /// The thesis comparison of the report's own studies ([`THESIS_TABLE`]).
    pub thesis_table: String,
}

/// The thesis comparison in a report folder.
pub const THESIS_TABLE: &str = "thesis_comparison.md";

/// `feather thesis` on the report's own studies (a study counts as the
/// temperature, strength or resolution study by the first word of its name)
/// and on its SPH run of the standard galaxy, if it made one.
fn thesis_table(out: &Path, sweeps: &[SweepRun], galaxy_runs: &[GalaxyRun]) -> Result<String, String> {
    let mut studies = Studies::default();
    for sweep in sweeps {
        let cases = Some(read_summary(&out.join(&sweep.folder).join("summary.csv"))?);
        match sweep.name.split('_').next() {
            Some("temperature") => studies.temperature = cases,
            Some("strength") => studies.strength = cases,
            Some("resolution") => studies.resolution = cases,
            _ => {}
        }
    }
    if let Some(run) = galaxy_runs.iter().find(|r| r.scheme == "sph" && r.result.name == "galaxy_standard") {
        studies.standard = Some(read_result(&out.join(&run.folder).join("result.json"))?);
    }
    Ok(markdown(&shipped_claims(), &judge(&studies, &random_disk_noise_floor)))
}

/// Runs `plan` into `out` and writes the report; `progress` receives one line per stage.
pub fn write_report(plan: &ReportPlan, out: &Path, mut progress: impl FnMut(&str)) -> Result<Report, String> {
    let start = Instant::now();
    let mut provenance = Provenance::now();
    create(out)?;
    progress(&format!("verification ({} mode) ...", plan.verify_mode.name()));
    let options = VerifyOptions {
        mode: plan.verify_mode,
        only: plan.problems.clone(),
        schemes: plan.schemes.clone(),
        out_dir: out.join("verification"),
        time_steps: TimeSteps::default(),
        progress: plan.progress && plan.verify_mode == Mode::Full,
    };
    let verification = verify(&options, &all(), |name| progress(&format!("  {name}")));
    write_json(&out.join("verification").join("verification.json"), &verification)?;

    let mut galaxy_runs = Vec::new();
    let mut galaxy_failures = Vec::new();
    for scene in &plan.galaxy {
        for config in &plan.schemes {
            let scene = config.configure(scene.clone()).map_err(|e| e.to_string())?;
            let folder = format!("galaxy/{}_{config}", scene.name);
            progress(&format!("galaxy scene `{}` with {config} ...", scene.name));
            match run_galaxy(&scene, &out.join(&folder), plan.progress, false) {
                Ok(result) => {
                    remove_unshown_map_values(&out.join(&folder), &result)?;
                    let scheme = config.name();
                    let drift = drift::drift_metrics(&out.join(&folder), &scheme, scene.time.end, &result)?;
                    galaxy_runs.push(GalaxyRun { folder, scheme, result, drift })
                }
                Err(e) => galaxy_failures.push(ProblemFailure { problem: folder, error: e.to_string() }),
            }
        }
    }

    let mut sweeps = Vec::new();
    for sweep in &plan.sweeps {
        sweeps.push(run_sweep(sweep, out, &mut galaxy_failures, &mut progress)?);
    }

    let thesis_table = thesis_table(out, &sweeps, &galaxy_runs)?;
    std::fs::write(out.join(THESIS_TABLE), &thesis_table).map_err(|e| format!("cannot write {THESIS_TABLE}: {e}"))?;

    progress(&format!("hot loops at N = {} ...", plan.kernel_particles));
    let mut benchmarks = kernel_metrics(plan.kernel_particles, plan.kernel_repeats);
    let mut scaling_rows = Vec::new();
    for &n in &plan.scaling_sizes {
        for threads in scaling::THREADS {
            progress(&format!("scaling: N = {n} on {threads} threads ..."));
            scaling_rows.push(scaling::ScalingRow::measure_apart(n, threads, scaling::STEPS)?);
        }
    }
    benchmarks.extend(scaling::metrics(&scaling_rows));
    let bench_history = match &plan.bench_history {
        Some(path) => {
            let rows = scaling::read_history(path)?;
            scaling::write_history_figure(&out.join(scaling::HISTORY_FIGURE), &rows)?;
            Some(rows)
        }
        None => None,
    };

    progress("speed against error, hashes, README ...");
    let work_dir = out.join("work_precision");
    create(&work_dir)?;
    let mut work_precision = Vec::new();
    for problem in work_precision::problems(&verification.results) {
        let figure = work_precision::write_problem(&work_dir, &verification.results, &problem)?;
        work_precision.push((problem, figure));
    }
    summary::write_figure(&out.join(SUMMARY_FIGURE), &verification.results)?;
    let state_hashes = hash_runs(out)?;
    if !plan.keep_snapshots {
        remove_states(out)?;
    }
    provenance.wall_s = start.elapsed().as_secs_f64();
    let metrics = ReportMetrics {
        verification,
        report: REPORT_SCHEMA.to_string(),
        galaxy: galaxy_runs
            .iter()
            .flat_map(|r| galaxy_metrics(&r.scheme, &r.result).into_iter().chain(r.drift.iter().cloned()))
            .chain(sweeps.iter().flat_map(|s| {
                s.cases.iter().filter_map(|c| c.result.as_ref().map(|r| galaxy_metrics(&c.scheme, r))).flatten()
            }))
            .collect(),
        benchmarks,
        galaxy_failures,
        state_hashes,
        provenance: Some(provenance),
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    let report = Report {
        plan_name: plan.name.clone(),
        metrics,
        galaxy_runs,
        sweeps,
        work_precision,
        scaling: scaling_rows,
        bench_history,
        thesis_table,
    };
    let readme = readme::markdown(&report, out);
    std::fs::write(out.join("README.md"), readme).map_err(|e| format!("cannot write README.md: {e}"))?;
    let table = readme::verification_table(&report);
    std::fs::write(out.join("verification.md"), table).map_err(|e| format!("cannot write verification.md: {e}"))?;
    Ok(report)
}

fn create(dir: &Path) -> Result<(), String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), String> {
    let text = serde_json::to_string_pretty(value).map_err(|e| format!("cannot serialise {}: {e}", path.display()))?;
    std::fs::write(path, text).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// The numbers of one galaxy run as information metrics (no threshold: the
/// thesis comparison is `feather thesis`'s), with the run's cost.
fn galaxy_metrics(scheme: &str, r: &GalaxyResult) -> Vec<Metric> {
    let cost = Cost { wall_s: r.wall_seconds, steps: r.steps, particles: r.particles };
    let row = Row { problem: &r.name, scheme, resolution: r.particles, cost };
    let reference = "thesis section 3 (standard galaxy; `feather thesis` judges the trends)";
    let mut metrics = vec![Metric::info(&row, "l_end_over_l0", r.l_end_over_l0, reference)];
    for (label, s) in [("comparison", &r.comparison), ("end", &r.end)] {
        for (name, value) in [
            ("time_myr", s.time_myr),
            ("interarm_statistic", s.interarm_variance),
            ("arm_contrast", s.arm_contrast),
            ("shear_slope", s.shear_slope),
            ("spur_spacing_pc", s.spur_spacing_pc),
            ("spur_pitch_deg", s.spur_pitch_deg),
        ] {
            metrics.push(Metric::info(&row, &format!("{name}[{label}]"), value, reference));
        }
    }
    metrics.push(Metric::info(&row, "particle_updates", r.particle_updates_run as f64, "cost"));
    metrics
}

/// Runs every case of `sweep` one after another into `<out>/sweeps/<name>/`
/// (the base scene is written there as `base.toml`), then its summary, montage
/// and structure plot.
fn run_sweep(
    sweep: &ReportSweep,
    out: &Path,
    failures: &mut Vec<ProblemFailure>,
    progress: &mut impl FnMut(&str),
) -> Result<SweepRun, String> {
    let folder = format!("sweeps/{}", sweep.name);
    let dir = out.join(&folder);
    create(&dir)?;
    let base = dir.join("base.toml");
    std::fs::write(&base, sweep.base.to_toml()).map_err(|e| format!("cannot write {}: {e}", base.display()))?;
    let file = SweepFile { name: sweep.name.clone(), base, overrides: sweep.overrides.clone() };
    let cases = file.cases()?;
    let mut results = Vec::new();
    for (k, case) in cases.iter().enumerate() {
        progress(&format!("study `{}`, case {} of {}: {} ...", sweep.name, k + 1, cases.len(), case.name));
        let result = match run_galaxy(&case.scene, &dir.join(&case.name), false, false) {
            Ok(result) => {
                remove_unshown_map_values(&dir.join(&case.name), &result)?;
                Some(result)
            }
            Err(e) => {
                failures.push(ProblemFailure { problem: format!("{folder}/{}", case.name), error: e.to_string() });
                None
            }
        };
        let scheme = scheme_name(case.scene.hydro.scheme).to_string();
        results.push(SweepCase { name: case.name.clone(), scheme, result });
    }
    let (csv, markdown) = summarize(&dir, &cases)?;
    let write = |name: &str, text: &str| {
        std::fs::write(dir.join(name), text).map_err(|e| format!("cannot write {folder}/{name}: {e}"))
    };
    write("summary.csv", &csv)?;
    write("summary.md", &markdown)?;
    let montage = write_montage(&dir, &sweep.name, &cases)?;
    let structure_plot = write_structure_plot(&dir, &sweep.name, &cases)?;
    Ok(SweepRun { name: sweep.name.clone(), folder, cases: results, montage, structure_plot })
}

/// The hot-loop timings as cost metrics.
fn kernel_metrics(particles: usize, repeats: usize) -> Vec<Metric> {
    feather_benchmarks::time_kernels(particles, repeats)
        .iter()
        .map(|t| {
            let seconds = t.ns_per_particle * 1e-9 * t.particles as f64;
            // `steps` counts the timed calls.
            let cost = Cost { wall_s: seconds, steps: t.repeats as u64, particles: t.particles };
            let row = Row { problem: "hot_loops", scheme: t.scheme, resolution: t.particles, cost };
            let reference = format!(
                "median of {} calls on the uniform periodic box of feather-benchmarks (criterion: benches/kernels.rs)",
                t.repeats
            );
            Metric::cost(&row, &format!("{}_ns_per_particle", t.kernel), t.ns_per_particle, &reference)
        })
        .collect()
}

/// Deletes the map values (`map_NNNN.npz`, 1 MB each) of the snapshots the
/// README does not show; those of the comparison time and the end stay.
fn remove_unshown_map_values(folder: &Path, result: &GalaxyResult) -> Result<(), String> {
    for index in (0..result.snapshots).filter(|&k| k != result.comparison.index && k != result.end.index) {
        let path = folder.join(format!("map_{index:04}.npz"));
        if path.exists() {
            std::fs::remove_file(&path).map_err(|e| format!("cannot remove {}: {e}", path.display()))?;
        }
    }
    Ok(())
}

/// Deletes every snapshot and checkpoint under `dir` (they are hashed first; a
/// rerun regenerates them bit for bit).
fn remove_states(dir: &Path) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot list {}: {e}", dir.display()))?;
    for entry in entries {
        let path: PathBuf = entry.map_err(|e| e.to_string())?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        if path.is_dir() {
            remove_states(&path)?;
        } else if (name.starts_with("snapshot_") || name == "checkpoint.npz" || name == "last_good.npz")
            && name.ends_with(".npz")
        {
            std::fs::remove_file(&path).map_err(|e| format!("cannot remove {}: {e}", path.display()))?;
        }
    }
    Ok(())
}
