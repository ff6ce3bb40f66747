//! The `feather` command line.

use clap::{Parser, Subcommand};
use feather::run::{default_out_dir, run_scene_observed, RunFailure, RunOptions};
use feather::scene::{PotentialChoice, Scene, Steps};
use feather_verify::compare::{compare, only_scheme, Tolerances};
use feather_verify::configuration::SchemeConfig;
use feather_verify::galaxy::{run_galaxy, run_galaxy_observed, GalaxyError};
use feather_verify::kept_case::keep_case;
use feather_verify::problem::{Mode, TimeSteps};
use feather_verify::problems::all;
use feather_verify::report::{write_report, ReportMetrics, ReportPlan, DEFAULT_SCENE};
use feather_verify::snapshot_formats::ExtraSnapshots;
use feather_verify::sweep::{montage_cases, summarize, write_montage, write_structure_plot, Case, SweepFile};
use feather_verify::thesis::{
    judge, markdown, random_disk_noise_floor, read_claims, read_result, read_summary, Studies,
};
use feather_verify::verify::VerifyOptions;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "feather", version, about = "2D SPH and rpSPH for gas in spiral galaxies")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print a report's summary (problem by scheme: thresholds met, headline
    /// error, cost), or rewrite the summary block of a README with it.
    Summary {
        /// A metrics.json, a report folder, or a `feather verify --json` file.
        metrics: PathBuf,
        /// Rewrite the lines between `<!-- summary:start -->` and `<!-- summary:end -->` of this file.
        #[arg(long)]
        readme: Option<PathBuf>,
    },
    /// Run a scene (the built-in default scene when none is given).
    Run {
        /// Scene file (TOML).
        scene: Option<PathBuf>,
        /// Output folder (default: out/<scene name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Continue an interrupted run in the output folder from its last
        /// checkpoint (written with every snapshot), bit for bit; the scene may
        /// change only its end time, to a later one. Without a checkpoint the
        /// run starts from t = 0.
        #[arg(long)]
        resume: bool,
    },
    /// Run the verification problems and judge them against their references.
    Verify {
        /// Small resolutions (the default; under 3 minutes on 2 cores).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The higher resolutions.
        #[arg(long)]
        full: bool,
        /// Run only these problems (comma-separated names).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Scheme configurations (comma-separated): sph, rpsph or pesph, then +ingredients (+wendland_c4, +n48, +viscosity_switch, +density_h, +conductivity, +conductivity_switch), or modern.
        #[arg(long, value_delimiter = ',', default_value = "sph,rpsph")]
        schemes: Vec<String>,
        /// Write the results as feather-verify/1 JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Folder for each problem's CSV, PNG and run output.
        #[arg(long, default_value = "out/verify")]
        out: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Time steps of the SPH runs: global or individual (test-particle orbits keep their fixed step).
        #[arg(long, default_value = "global")]
        steps: String,
        /// With individual steps: turn the Saitoh & Makino (2009) limiter off.
        #[arg(long)]
        no_limiter: bool,
    },
    /// Regenerate the reproducibility report: verification, galaxy scene, hot
    /// loops, speed against error, final-state hashes and provenance, as
    /// README.md, metrics.json, figures, CSVs and resolved scenes in one folder.
    Report {
        /// The quick suite and the built-in default scene (the default; under 10 minutes on 2 cores).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The higher verification resolutions and the standard galaxy at N = 50 000 (hours).
        #[arg(long)]
        full: bool,
        /// Output folder (default: out/report-quick or out/report-full).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Scheme configurations (comma-separated): sph, rpsph or pesph, then +ingredients (+wendland_c4, +n48, +viscosity_switch, +density_h, +conductivity, +conductivity_switch), or modern.
        #[arg(long, value_delimiter = ',', default_value = "sph,rpsph")]
        schemes: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Keep every run's snapshots and checkpoint (deleted by default once hashed).
        #[arg(long)]
        keep_snapshots: bool,
    },
    /// Compare two reports (metrics.json files or report folders) metric by
    /// metric; exits with 1 if NEW regresses beyond the tolerances.
    Compare {
        /// The reference report.
        base: PathBuf,
        /// The report of the change.
        new: PathBuf,
        /// NAME=REL, where NAME is `accuracy` (default 0.05), `cost` (0.25),
        /// `info` (0.05) or a metric name; repeatable.
        #[arg(long)]
        tolerance: Vec<String>,
        /// Runs shorter than this (s) in BASE are not judged on cost.
        #[arg(long, default_value_t = 1.0)]
        cost_floor: f64,
        /// Do not judge cost at all (compare reports from different machines).
        #[arg(long)]
        no_cost: bool,
        /// Show only rows that are not judged the same.
        #[arg(long)]
        changed_only: bool,
        /// BASE_SCHEME=NEW_SCHEME: compare BASE's rows of the configuration BASE_SCHEME
        /// with NEW's rows of NEW_SCHEME (BASE and NEW may be the same file).
        #[arg(long)]
        schemes: Option<String>,
        /// Also write the tables to this Markdown file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Set the galaxy on a grid (scripts/grid_reference.py) beside feather's runs of
    /// the same scene: maps on one colour scale and the methods' numbers.
    Crosscheck {
        /// Output folders of scripts/grid_reference.py (repeat the flag).
        #[arg(long, required = true)]
        grid: Vec<PathBuf>,
        /// Output folders of `feather run` on the same galaxy scene (repeat the flag).
        #[arg(long, required = true)]
        run: Vec<PathBuf>,
        /// Folder for crosscheck.md, crosscheck.json and maps.png.
        #[arg(long)]
        out: PathBuf,
        /// A crosscheck.json to hold the result to: exit 1 when a difference
        /// between the first grid and the first run grew beyond its margin.
        #[arg(long)]
        baseline: Option<PathBuf>,
        /// A grid's control, scripts/grid_reference.py --strength 0 (repeat the
        /// flag): the k-th belongs to the k-th --grid.
        #[arg(long)]
        control_grid: Vec<PathBuf>,
        /// A run's control (eps0 = 0), a run folder or one kept in results/ with
        /// its analysis.csv (repeat the flag): the k-th belongs to the k-th --run.
        #[arg(long)]
        control_run: Vec<PathBuf>,
    },
    /// Run every case of a parameter sweep over a galaxy scene and tabulate the analysis.
    Sweep {
        /// Sweep file (TOML): a base scene and lists of overrides.
        sweep: PathBuf,
        /// Cases run at once.
        #[arg(long, default_value_t = 1)]
        jobs: usize,
        /// Write one self-contained shell command per case (and a last one that
        /// writes the summary) to this file instead of running.
        #[arg(long, conflicts_with_all = ["case", "summarize"])]
        emit_jobs: Option<PathBuf>,
        /// Run only this case (its folder name).
        #[arg(long, conflicts_with = "summarize")]
        case: Option<String>,
        /// Only gather the finished cases into the summary table.
        #[arg(long)]
        summarize: bool,
        /// Output folder (default: out/sweep/<sweep name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Continue each case from its last checkpoint (as `feather run --resume`),
        /// so a long sweep can be run in chunks.
        #[arg(long, conflicts_with = "summarize")]
        resume: bool,
        /// Run nothing: copy each finished case in --out (or only --case) to
        /// this folder, with its result and analysis and, for the cases the
        /// montage draws, a coarse copy of the map at the comparison time.
        #[arg(long, conflicts_with_all = ["summarize", "resume", "emit_jobs"])]
        keep: Option<PathBuf>,
    },
    /// Time a whole step and the peak memory on a uniform periodic box of N
    /// particles (ideal gas, standard SPH, ~32 neighbours); prints one JSON line.
    Scaling {
        /// Particles (about; a square lattice).
        #[arg(long, default_value_t = 1 << 20)]
        particles: usize,
        /// Steps; the first five are not timed.
        #[arg(long, default_value_t = 25)]
        steps: usize,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Judge the thesis's reported trends against finished studies and write the
    /// side-by-side table (claim, measured, agree).
    Thesis {
        /// Output folder of the temperature sweep (holds summary.csv).
        #[arg(long)]
        temperature: Option<PathBuf>,
        /// Output folder of the strength sweep.
        #[arg(long)]
        strength: Option<PathBuf>,
        /// Output folder of the resolution sweep.
        #[arg(long)]
        resolution: Option<PathBuf>,
        /// Output folder of a `feather run` of the standard scene (holds result.json).
        #[arg(long)]
        standard: Option<PathBuf>,
        /// Output folder of a `feather run` of scenes/galaxy_spurs_5000k.toml.
        #[arg(long)]
        spurs: Option<PathBuf>,
        /// Output folders of resolution sweeps of the standard scene with
        /// controls (sweeps/resolution_standard.toml, resolution_large.toml;
        /// repeat the flag): their trend with N and its fit, in a section of
        /// the table and in resolution_trend.png beside --out.
        #[arg(long)]
        resolution_trend: Vec<PathBuf>,
        /// The claims and their criteria.
        #[arg(long, default_value = "reference_data/thesis/trends.toml")]
        trends: PathBuf,
        /// Also write the table to this Markdown file.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run { scene, out, threads, resume } => run(scene, out, threads, resume),
        Command::Summary { metrics, readme } => match summary(&metrics, readme) {
            Ok(()) => ExitCode::SUCCESS,
            Err(message) => {
                eprintln!("error: {message}");
                ExitCode::from(2)
            }
        },
        Command::Verify { quick: _, full, only, schemes, json, out, threads, steps, no_limiter } => {
            let steps = match steps.as_str() {
                "global" => Steps::Global,
                "individual" => Steps::Individual,
                other => {
                    eprintln!("error: --steps: unknown choice `{other}`, expected `global` or `individual`");
                    return ExitCode::from(2);
                }
            };
            if no_limiter && steps == Steps::Global {
                eprintln!("error: --no-limiter needs --steps individual");
                return ExitCode::from(2);
            }
            let time_steps = TimeSteps { steps, limiter: !no_limiter };
            verify(if full { Mode::Full } else { Mode::Quick }, only, schemes, json, out, threads, time_steps)
        }
        Command::Report { quick: _, full, out, schemes, threads, keep_snapshots } => {
            report(full, out, schemes, threads, keep_snapshots)
        }
        Command::Compare { base, new, tolerance, cost_floor, no_cost, changed_only, schemes, out } => {
            let options = CompareOptions { cost_floor, no_cost, changed_only, schemes, out };
            compare_reports(&base, &new, &tolerance, options)
        }
        Command::Crosscheck { grid, run, out, baseline, control_grid, control_run } => {
            match crosscheck(&grid, &run, &out, baseline, [control_grid, control_run]) {
                Ok(()) => ExitCode::SUCCESS,
                Err((code, message)) => {
                    eprintln!("error: {message}");
                    ExitCode::from(code)
                }
            }
        }
        Command::Sweep { sweep, jobs, emit_jobs, case, summarize, out, threads, resume, keep } => {
            if let Err(code) = set_threads(threads) {
                return code;
            }
            let done = match keep {
                Some(dest) => keep_sweep_cases(&sweep, case, out, &dest),
                None => run_sweep(&sweep, jobs, emit_jobs, case, summarize, out, resume),
            };
            match done {
                Ok(()) => ExitCode::SUCCESS,
                Err((code, message)) => {
                    eprintln!("error: {message}");
                    ExitCode::from(code)
                }
            }
        }
        Command::Scaling { particles, steps, threads } => {
            if let Err(code) = set_threads(threads) {
                return code;
            }
            if steps <= feather_benchmarks::SCALING_WARM_STEPS || particles == 0 {
                eprintln!(
                    "error: --steps must exceed {} and --particles be positive",
                    feather_benchmarks::SCALING_WARM_STEPS
                );
                return ExitCode::from(2);
            }
            let point = feather_verify::report::scaling::ScalingRow::measure(particles, steps);
            println!("{}", serde_json::to_string(&point).expect("a scaling row serialises"));
            ExitCode::SUCCESS
        }
        Command::Thesis { temperature, strength, resolution, standard, spurs, resolution_trend, trends, out } => {
            let studies = ThesisStudies { temperature, strength, resolution, standard, spurs, resolution_trend };
            match thesis(studies, &trends, out) {
                Ok(()) => ExitCode::SUCCESS,
                Err(message) => {
                    eprintln!("error: {message}");
                    ExitCode::from(2)
                }
            }
        }
    }
}

/// `feather summary`: prints the summary block of `metrics`, or writes it into `readme`.
fn summary(metrics: &std::path::Path, readme: Option<PathBuf>) -> Result<(), String> {
    let block = feather_verify::summary::readme_block(&ReportMetrics::read(metrics)?);
    let Some(path) = readme else {
        print!("{block}");
        return Ok(());
    };
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let new = feather_verify::summary::replace_block(&text, &block).map_err(|e| format!("{}: {e}", path.display()))?;
    std::fs::write(&path, new).map_err(|e| format!("cannot write {}: {e}", path.display()))
}

/// `feather crosscheck`; errors carry the exit code (2 bad input, 1 a grown difference or output).
/// `controls`: the grids' and the runs' eps0 = 0 runs, in the order of `grids` and `runs`.
fn crosscheck(
    grids: &[PathBuf],
    runs: &[PathBuf],
    out: &std::path::Path,
    baseline: Option<PathBuf>,
    controls: [Vec<PathBuf>; 2],
) -> Result<(), (u8, String)> {
    use feather_verify::crosscheck::{
        add_control, feather_method, grid_control, grid_method, grown_differences, markdown, run_control, write_maps,
        Method,
    };
    let scene_path = runs[0].join("run").join("used_scene.toml");
    let scene = Scene::from_file(&scene_path).map_err(|e| (2, e.to_string()))?;
    let PotentialChoice::SpiralGalaxy(parameters) = scene.potential else {
        return Err((2, format!("{}: not a galaxy scene", scene_path.display())));
    };
    let galaxy = parameters.potential();
    let mut methods = Vec::new();
    for dir in grids {
        methods.push(grid_method(dir, &galaxy).map_err(|e| (2, e))?);
    }
    for dir in runs {
        methods.push(feather_method(dir, &galaxy).map_err(|e| (2, e))?);
    }
    let [control_grids, control_runs] = controls;
    if control_grids.len() > grids.len() || control_runs.len() > runs.len() {
        return Err((2, "more --control-grid or --control-run than --grid or --run".to_string()));
    }
    for (method, dir) in methods.iter_mut().zip(&control_grids) {
        add_control(method, &grid_control(dir, &galaxy).map_err(|e| (2, e))?);
    }
    for (method, dir) in methods[grids.len()..].iter_mut().zip(&control_runs) {
        add_control(method, &run_control(dir).map_err(|e| (2, e))?);
    }
    std::fs::create_dir_all(out).map_err(|e| (1, format!("cannot create {}: {e}", out.display())))?;
    let table = markdown(&methods);
    print!("{table}");
    let write = |name: &str, text: &str| {
        std::fs::write(out.join(name), text).map_err(|e| (1, format!("cannot write {}: {e}", out.join(name).display())))
    };
    write("crosscheck.md", &table)?;
    write("crosscheck.json", &(serde_json::to_string_pretty(&methods).map_err(|e| (1, e.to_string()))? + "\n"))?;
    let (grid_dirs, run_dirs): (Vec<&std::path::Path>, Vec<&std::path::Path>) =
        (grids.iter().map(PathBuf::as_path).collect(), runs.iter().map(PathBuf::as_path).collect());
    write_maps(&out.join("maps.png"), &grid_dirs, &run_dirs, &methods, &galaxy).map_err(|e| (1, e))?;
    if let Some(path) = baseline {
        let text = std::fs::read_to_string(&path).map_err(|e| (2, format!("cannot read {}: {e}", path.display())))?;
        let before: Vec<Method> = serde_json::from_str(&text).map_err(|e| (2, format!("{}: {e}", path.display())))?;
        let grown = grown_differences(&before, &methods);
        if !grown.is_empty() {
            return Err((1, format!("the methods moved apart against {}: {}", path.display(), grown.join("; "))));
        }
        eprintln!("no grid-feather difference grew against {}", path.display());
    }
    Ok(())
}

/// The study folders `feather thesis` is given.
struct ThesisStudies {
    temperature: Option<PathBuf>,
    strength: Option<PathBuf>,
    resolution: Option<PathBuf>,
    standard: Option<PathBuf>,
    spurs: Option<PathBuf>,
    resolution_trend: Vec<PathBuf>,
}

/// `feather thesis`: reads the given studies, judges the claims, prints the
/// table and, with resolution-trend sweeps, their trend below it.
fn thesis(given: ThesisStudies, trends: &std::path::Path, out: Option<PathBuf>) -> Result<(), String> {
    let summary = |dir: Option<PathBuf>| dir.map(|d| read_summary(&d.join("summary.csv"))).transpose();
    let result = |dir: Option<PathBuf>| dir.map(|d| read_result(&d.join("result.json"))).transpose();
    let studies = Studies {
        temperature: summary(given.temperature)?,
        strength: summary(given.strength)?,
        resolution: summary(given.resolution)?,
        standard: result(given.standard)?,
        spurs: result(given.spurs)?,
    };
    let claims = read_claims(trends)?;
    let mut table = markdown(&claims, &judge(&studies, &random_disk_noise_floor));
    if !given.resolution_trend.is_empty() {
        let mut cases = Vec::new();
        for dir in &given.resolution_trend {
            cases.extend(read_summary(&dir.join("summary.csv"))?);
        }
        let found = feather_verify::resolution_trend::trends(&cases);
        table.push_str(
            "
## The standard scene's structure against N

",
        );
        table.push_str(&feather_verify::resolution_trend::markdown(&found));
        if let Some(dir) = out.as_ref().and_then(|p| p.parent()) {
            let plot = dir.join("resolution_trend.png");
            if feather_verify::resolution_trend::write_plot(&plot, &found)? {
                table.push_str(
                    "
![The excess and the controls against N](resolution_trend.png)
",
                );
            }
        }
    }
    print!("{table}");
    if let Some(path) = out {
        std::fs::write(&path, &table).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

/// `feather sweep`; errors carry the exit code (2 bad input, 3 a case failed, 1 output).
fn run_sweep(
    path: &std::path::Path,
    jobs: usize,
    emit_jobs: Option<PathBuf>,
    only_case: Option<String>,
    summarize_only: bool,
    out: Option<PathBuf>,
    resume: bool,
) -> Result<(), (u8, String)> {
    let sweep = SweepFile::from_file(path).map_err(|e| (2, e))?;
    let cases = sweep.cases().map_err(|e| (2, e))?;
    let out = out.unwrap_or_else(|| PathBuf::from("out/sweep").join(&sweep.name));
    if jobs == 0 {
        return Err((2, "--jobs: expected an integer >= 1, got 0".to_string()));
    }
    if let Some(file) = emit_jobs {
        let absolute = |p: &std::path::Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let exe = std::env::current_exe().map_err(|e| (1, e.to_string()))?;
        let (exe, sweep_path, out) = (absolute(&exe), absolute(path), absolute(&out));
        let quote = |p: &std::path::Path| format!("'{}'", p.display().to_string().replace('\'', "'\\''"));
        let resume_flag = if resume { " --resume" } else { "" };
        let mut text = String::new();
        for case in &cases {
            text.push_str(&format!(
                "{} sweep {} --case '{}' --out {} --threads 1{resume_flag}\n",
                quote(&exe),
                quote(&sweep_path),
                case.name,
                quote(&out)
            ));
        }
        text.push_str(&format!("{} sweep {} --summarize --out {}\n", quote(&exe), quote(&sweep_path), quote(&out)));
        std::fs::write(&file, text).map_err(|e| (1, format!("cannot write {}: {e}", file.display())))?;
        eprintln!("wrote {} case commands and a summary command to {}", cases.len(), file.display());
        return Ok(());
    }
    if !summarize_only {
        let selected: Vec<&Case> = match &only_case {
            Some(name) => match cases.iter().find(|c| &c.name == name) {
                Some(c) => vec![c],
                None => {
                    let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
                    return Err((2, format!("--case: unknown case `{name}`, expected one of {}", names.join(", "))));
                }
            },
            None => cases.iter().collect(),
        };
        run_cases(&selected, &out, jobs, resume).map_err(|e| (3, e))?;
        if only_case.is_some() {
            return Ok(());
        }
    }
    let (csv, markdown) = summarize(&out, &cases).map_err(|e| (1, e))?;
    std::fs::create_dir_all(&out).map_err(|e| (1, e.to_string()))?;
    std::fs::write(out.join("summary.csv"), csv).map_err(|e| (1, e.to_string()))?;
    std::fs::write(out.join("summary.md"), &markdown).map_err(|e| (1, e.to_string()))?;
    print!("{markdown}");
    if write_montage(&out, &sweep.name, &cases).map_err(|e| (1, e))? {
        eprintln!("wrote {}", out.join("montage.png").display());
    }
    if write_structure_plot(&out, &sweep.name, &cases).map_err(|e| (1, e))? {
        eprintln!("wrote {}", out.join("structure.png").display());
    }
    Ok(())
}

/// `feather sweep --keep DEST`: copies the finished cases in `out` (all, or
/// `only_case`) to DEST with `feather_verify::kept_case::keep_case`; errors
/// carry the exit code (2 bad input or an unfinished --case, 1 output).
fn keep_sweep_cases(
    path: &std::path::Path,
    only_case: Option<String>,
    out: Option<PathBuf>,
    dest: &std::path::Path,
) -> Result<(), (u8, String)> {
    let sweep = SweepFile::from_file(path).map_err(|e| (2, e))?;
    let cases = sweep.cases().map_err(|e| (2, e))?;
    let out = out.unwrap_or_else(|| PathBuf::from("out/sweep").join(&sweep.name));
    if let Some(name) = &only_case {
        if !cases.iter().any(|c| &c.name == name) {
            return Err((2, format!("--case: unknown case `{name}`")));
        }
    }
    let montage: Vec<String> = montage_cases(&cases).into_iter().map(|c| c.name).collect();
    let mut kept = 0;
    for case in cases.iter().filter(|c| only_case.as_ref().is_none_or(|name| &c.name == name)) {
        let with_map = montage.contains(&case.name);
        if keep_case(&out.join(&case.name), &dest.join(&case.name), with_map).map_err(|e| (1, e))? {
            kept += 1;
        } else if only_case.is_some() {
            return Err((2, format!("case {} has not finished in {}", case.name, out.display())));
        }
    }
    eprintln!("kept {kept} finished cases of {} in {}", cases.len(), dest.display());
    Ok(())
}

/// Runs cases `jobs` at a time; each writes its analysis and `<out>/<case>/result.json`.
fn run_cases(cases: &[&Case], out: &std::path::Path, jobs: usize, resume: bool) -> Result<(), String> {
    let next = std::sync::atomic::AtomicUsize::new(0);
    let errors = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(cases.len()) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                let Some(case) = cases.get(k) else { break };
                match run_galaxy(&case.scene, &out.join(&case.name), false, resume) {
                    Ok(result) => eprintln!(
                        "case {} of {} done: {} ({} steps, {:.1} s)",
                        k + 1,
                        cases.len(),
                        case.name,
                        result.steps,
                        result.wall_seconds
                    ),
                    Err(e) => errors.lock().expect("error list").push(format!("case {}: {e}", case.name)),
                }
            });
        }
    });
    let errors = errors.into_inner().expect("error list");
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors.join("; "))
    }
}

/// A galaxy scene runs with its analysis: maps, L(t)/L(0), shear and spur numbers.
fn run_galaxy_scene(scene: &Scene, out: &std::path::Path, resume: bool, mut extra: ExtraSnapshots) -> ExitCode {
    let outcome = run_galaxy_observed(scene, out, true, resume, &mut |o| extra.observe(o));
    if let (Ok(_), Err(e)) = (&outcome, extra.finish()) {
        eprintln!("error: {e}");
        return ExitCode::from(1);
    }
    match outcome {
        Ok(r) => {
            println!(
                "Ran {} particles for {} steps to {:.1} Myr in {:.2} s wall on {} threads ({:.3e} particle-steps/s). \
                 L(end)/L(0) = {:.4}; at {:.1} Myr the interarm statistic is {:.4}, the shear slope {:.1} (km/s)/kpc. \
                 Maps, analysis.csv and result.json in {}.",
                r.particles,
                r.steps,
                r.end.time_myr,
                r.wall_seconds,
                rayon::current_num_threads(),
                r.particle_steps_per_second,
                r.l_end_over_l0,
                r.comparison.time_myr,
                r.comparison.interarm_variance,
                r.comparison.shear_slope,
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e @ GalaxyError::Run(RunFailure::Resume(_))) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e @ GalaxyError::Run(RunFailure::Stopped { .. })) => {
            eprintln!("error: run stopped: {e}");
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Sets the global thread count; Err is the exit code.
fn set_threads(threads: Option<usize>) -> Result<(), ExitCode> {
    match threads {
        Some(0) => {
            eprintln!("error: --threads: expected an integer >= 1, got 0");
            Err(ExitCode::from(2))
        }
        Some(n) => rayon::ThreadPoolBuilder::new().num_threads(n).build_global().map_err(|e| {
            eprintln!("error: cannot start {n} threads: {e}");
            ExitCode::from(1)
        }),
        None => Ok(()),
    }
}

fn verify(
    mode: Mode,
    only: Vec<String>,
    schemes: Vec<String>,
    json: Option<PathBuf>,
    out: PathBuf,
    threads: Option<usize>,
    time_steps: TimeSteps,
) -> ExitCode {
    if let Err(code) = set_threads(threads) {
        return code;
    }
    let problems = all();
    let known: Vec<&str> = problems.iter().map(|p| p.name()).collect();
    if let Some(unknown) = only.iter().find(|o| !known.contains(&o.as_str())) {
        eprintln!("error: --only: unknown problem `{unknown}`, expected one of {}", known.join(", "));
        return ExitCode::from(2);
    }
    let parsed = match parse_schemes(&schemes) {
        Ok(parsed) => parsed,
        Err(code) => return code,
    };
    let options = VerifyOptions { mode, only, schemes: parsed, out_dir: out, time_steps, progress: mode == Mode::Full };
    let report = feather_verify::verify::verify(&options, &problems, |name| eprintln!("verifying {name} ..."));
    print!("{}\n{}", feather_verify::summary::console(&report.results, &report.failures), report.table());
    if let Some(path) = json {
        let text = serde_json::to_string_pretty(&report).expect("report serialises");
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    if report.passed() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}

fn run(scene_path: Option<PathBuf>, out: Option<PathBuf>, threads: Option<usize>, resume: bool) -> ExitCode {
    let scene = match &scene_path {
        Some(path) => Scene::from_file(path),
        None => Scene::from_toml_str(DEFAULT_SCENE, "built-in default scene"),
    };
    let scene = match scene {
        Ok(scene) => scene,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if let Err(code) = set_threads(threads) {
        return code;
    }
    let out = out.unwrap_or_else(|| default_out_dir(&scene));
    let galaxy = matches!(scene.potential, PotentialChoice::SpiralGalaxy(_)) && scene.hydro.enabled;
    let mut extra = match ExtraSnapshots::for_scene(&scene, &if galaxy { out.join("run") } else { out.clone() }) {
        Ok(extra) => extra,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if galaxy {
        return run_galaxy_scene(&scene, &out, resume, extra);
    }
    let options = RunOptions { out, progress: true, resume };
    match run_scene_observed(&scene, &options, &mut |o| extra.observe(o)) {
        Ok(summary) => {
            if let Err(e) = extra.finish() {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
            println!("{}", summary.paragraph(rayon::current_num_threads()));
            ExitCode::SUCCESS
        }
        Err(e @ RunFailure::Stopped { .. }) => {
            eprintln!("error: run stopped: {e}");
            ExitCode::from(3)
        }
        Err(e @ RunFailure::Resume(_)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// `--schemes` as scheme configurations; Err is the exit code.
fn parse_schemes(schemes: &[String]) -> Result<Vec<SchemeConfig>, ExitCode> {
    schemes
        .iter()
        .map(|s| {
            SchemeConfig::parse(s).map_err(|e| {
                eprintln!("error: --schemes: {e}");
                ExitCode::from(2)
            })
        })
        .collect()
}

/// `feather report`: exit 0 when written (misses are in the report), 1 when it could not be.
fn report(
    full: bool,
    out: Option<PathBuf>,
    schemes: Vec<String>,
    threads: Option<usize>,
    keep_snapshots: bool,
) -> ExitCode {
    let schemes = match parse_schemes(&schemes) {
        Ok(schemes) => schemes,
        Err(code) => return code,
    };
    if let Err(code) = set_threads(threads) {
        return code;
    }
    let mut plan = if full {
        match ReportPlan::full(schemes) {
            Ok(plan) => plan,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        }
    } else {
        ReportPlan::quick(schemes)
    };
    plan.keep_snapshots = keep_snapshots;
    let out = out.unwrap_or_else(|| PathBuf::from(format!("out/report-{}", plan.name)));
    let start = std::time::Instant::now();
    match write_report(&plan, &out, |line| eprintln!("[{:>6.1} s] {line}", start.elapsed().as_secs_f64())) {
        Ok(report) => {
            let v = &report.metrics.verification;
            let checked = v.results.iter().filter(|m| m.threshold.is_some()).count();
            let passed = v.results.iter().filter(|m| m.threshold.is_some() && m.pass).count();
            println!(
                "Wrote the {} report to {} in {:.1} s: {passed} of {checked} verification thresholds passed, \
                 {} problem(s) and {} galaxy run(s) did not run. Open {}.",
                plan.name,
                out.display(),
                start.elapsed().as_secs_f64(),
                v.failures.len(),
                report.metrics.galaxy_failures.len(),
                out.join("README.md").display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// `feather compare`: exit 0 without regressions, 1 with, 2 on bad input.
/// `feather compare`'s switches.
struct CompareOptions {
    cost_floor: f64,
    no_cost: bool,
    changed_only: bool,
    schemes: Option<String>,
    out: Option<PathBuf>,
}

fn compare_reports(
    base: &std::path::Path,
    new: &std::path::Path,
    tolerance: &[String],
    options: CompareOptions,
) -> ExitCode {
    let CompareOptions { cost_floor, no_cost, changed_only, schemes, out } = options;
    let mut tolerances = Tolerances { cost_floor_s: cost_floor, judge_cost: !no_cost, ..Tolerances::default() };
    for assignment in tolerance {
        if let Err(e) = tolerances.set(assignment) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    }
    let (base, new) = match (ReportMetrics::read(base), ReportMetrics::read(new)) {
        (Ok(b), Ok(n)) => (b, n),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let (base, new) = match schemes.as_deref().map(|s| s.split_once('=')) {
        None => (base, new),
        Some(Some((b, n))) if !b.is_empty() && !n.is_empty() => {
            let label = format!("{n} vs {b}");
            let (base, new) = (only_scheme(&base, b, &label), only_scheme(&new, n, &label));
            for (report, name) in [(&base, b), (&new, n)] {
                if report.verification.results.is_empty() && report.galaxy.is_empty() {
                    eprintln!("error: --schemes: no rows of the scheme `{name}`");
                    return ExitCode::from(2);
                }
            }
            (base, new)
        }
        Some(_) => {
            eprintln!("error: --schemes: expected BASE_SCHEME=NEW_SCHEME, such as sph=sph+wendland_c4+n56");
            return ExitCode::from(2);
        }
    };
    let comparison = compare(&base, &new, &tolerances);
    let text = comparison.markdown(changed_only);
    print!("{text}");
    if let Some(path) = out {
        if let Err(e) = std::fs::write(&path, &text) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        }
    }
    if comparison.regressions() == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    }
}
