//! `feather report` on a tiny plan: two reports from the same code on 1 and 2
//! threads carry identical metrics and final-state hashes apart from timings,
//! and the report's structure (its files and the README's headings) is pinned.
//! `feather compare` on a pair of metric files where one metric regresses. The
//! project README's results table is the summary of the committed baseline.

use feather::scene::{InitialConditions, SchemeChoice};
use feather_verify::configuration::SchemeConfig;
use feather_verify::metric::MetricKind;
use feather_verify::problem::Mode;
use feather_verify::report::{write_report, ReportMetrics, ReportPlan};
use feather_verify::summary::{block_of, readme_block};
use std::path::Path;
use std::process::Command;

/// Two cheap problems (colliding flows, orbits), a 400-particle galaxy to 15 Myr, a two-case study at
/// N = 300 to 7.6 Myr, hot loops at N = 2000.
fn tiny_plan() -> ReportPlan {
    let mut plan =
        ReportPlan::quick(vec![SchemeConfig::plain(SchemeChoice::Sph), SchemeConfig::plain(SchemeChoice::Rpsph)]);
    plan.name = "tiny".to_string();
    plan.verify_mode = Mode::Quick;
    plan.problems = vec!["colliding_mach30".to_string(), "orbits".to_string()];
    let scene = &mut plan.galaxy[0];
    if let InitialConditions::Disk(disk) = &mut scene.initial_conditions {
        disk.particles = 400;
    }
    scene.time.end = 2.0 * scene.output.snapshot_interval.expect("the default scene has a snapshot interval");
    let study = &mut plan.sweeps[0];
    if let InitialConditions::Disk(disk) = &mut study.base.initial_conditions {
        disk.particles = 300;
    }
    study.base.time.end = study.base.output.snapshot_interval.expect("the study has a snapshot interval");
    study.overrides.temperature = vec![25_000.0, 50_000.0];
    study.overrides.scheme = vec!["sph".to_string()];
    plan.kernel_particles = 2000;
    plan.kernel_repeats = 3;
    plan.progress = false;
    plan
}

/// The report written on a pool of `threads` threads into `out`.
fn tiny_report(threads: usize, out: &Path) -> ReportMetrics {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| write_report(&tiny_plan(), out, |_| {})).expect("the tiny report is written");
    ReportMetrics::read(out).expect("metrics.json reads back")
}

/// The metrics with every timing, thread count and date removed.
fn without_timings(mut m: ReportMetrics) -> ReportMetrics {
    m.verification.wall_s = 0.0;
    m.verification.threads = 0;
    m.provenance = None;
    for metric in m.verification.results.iter_mut().chain(&mut m.galaxy).chain(&mut m.benchmarks) {
        metric.wall_s = 0.0;
        metric.particle_steps_per_s = 0.0;
        if metric.kind == MetricKind::Cost {
            metric.value = 0.0;
        }
    }
    m
}

/// Every file's path relative to `root`, sorted, one per line.
fn file_list(root: &Path) -> String {
    fn walk(dir: &Path, root: &Path, found: &mut Vec<String>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                walk(&path, root, found);
            } else {
                found.push(path.strip_prefix(root).unwrap().display().to_string());
            }
        }
    }
    let mut found = Vec::new();
    walk(root, root, &mut found);
    found.sort();
    found.join("\n")
}

#[test]
fn reports_on_one_and_two_threads_agree_apart_from_timings() {
    let dir = tempfile::tempdir().unwrap();
    let (one, two) = (dir.path().join("one"), dir.path().join("two"));
    let (a, b) = (tiny_report(1, &one), tiny_report(2, &two));
    assert_eq!(a.provenance.as_ref().unwrap().threads, 1);
    assert_eq!(b.provenance.as_ref().unwrap().threads, 2);
    assert!(!a.verification.results.is_empty() && !a.galaxy.is_empty() && !a.benchmarks.is_empty());
    assert!(a.verification.failures.is_empty() && a.galaxy_failures.is_empty());
    // Three colliding-flow runs per scheme, the orbit runs and the galaxy runs.
    assert!(a.state_hashes.len() > 10, "{:?}", a.state_hashes);
    assert_eq!(a.state_hashes, b.state_hashes);
    // As JSON, so that quantities that could not be measured (NaN, written as null) compare equal.
    let json = |m: ReportMetrics| serde_json::to_string(&without_timings(m)).unwrap();
    assert_eq!(json(a), json(b));

    let readme = std::fs::read_to_string(one.join("README.md")).unwrap();
    let headings: Vec<&str> = readme.lines().filter(|l| l.starts_with('#')).collect();
    insta::assert_snapshot!("report_structure", format!("{}\n\n{}", headings.join("\n"), file_list(&one)));
    for image in readme.split("](").skip(1).filter_map(|s| s.split(')').next()).filter(|s| s.ends_with(".png")) {
        assert!(one.join(image).is_file(), "README embeds {image}, which is not in the report");
    }
}

/// A metrics file of the form `feather verify --json` writes, with one error metric.
fn metrics_file(path: &Path, l1_density: f64, wall_s: f64) {
    let text = format!(
        r#"{{"schema": "feather-verify/1", "mode": "quick", "threads": 2, "commit": "test", "failures": [],
            "wall_s": {wall_s}, "results": [
            {{"problem": "sod", "scheme": "sph", "resolution": 160, "metric": "l1_density", "value": {l1_density},
              "threshold": 0.02, "goal": "at_most", "kind": "accuracy", "pass": true, "reference": "exact",
              "wall_s": {wall_s}, "steps": 400, "particles": 480, "particle_steps_per_s": 1.0}},
            {{"problem": "sod", "scheme": "sph", "resolution": 160, "metric": "order_l1_density", "value": 0.9,
              "threshold": 0.8, "goal": "at_least", "kind": "accuracy", "pass": true, "reference": "exact",
              "wall_s": {wall_s}, "steps": 400, "particles": 480, "particle_steps_per_s": 1.0}}]}}"#
    );
    std::fs::write(path, text).unwrap();
}

#[test]
fn compare_exits_nonzero_on_a_regression_and_zero_within_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let (base, worse, slightly) =
        (dir.path().join("base.json"), dir.path().join("worse.json"), dir.path().join("slightly.json"));
    metrics_file(&base, 0.010, 2.0);
    metrics_file(&worse, 0.012, 2.0);
    metrics_file(&slightly, 0.0101, 2.1);
    let compare = |new: &Path, extra: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_feather"))
            .args(["compare", base.to_str().unwrap(), new.to_str().unwrap()])
            .args(extra)
            .output()
            .unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stdout).to_string())
    };
    let (code, table) = compare(&worse, &[]);
    assert_eq!(code, Some(1), "{table}");
    assert!(
        table.contains("| sod | sph | 160 | `l1_density` | 1.0000e-2 | 1.2000e-2 | +20.0 % | **REGRESSION**"),
        "{table}"
    );
    assert!(table.contains("1 regression(s)."), "{table}");
    let (code, table) = compare(&worse, &["--tolerance", "l1_density=0.25"]);
    assert_eq!(code, Some(0), "{table}");
    let (code, table) = compare(&slightly, &[]);
    assert_eq!(code, Some(0), "{table}");
    let (code, _) = compare(&dir.path().join("absent.json"), &[]);
    assert_eq!(code, Some(2));
}

#[test]
fn the_readme_results_table_is_the_summary_of_the_committed_baseline() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let metrics = ReportMetrics::read(&root.join("results/report_quick/metrics.json")).unwrap();
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    assert_eq!(
        block_of(&readme),
        Some(readme_block(&metrics).as_str()),
        "README.md's table is stale: `feather summary results/report_quick/metrics.json --readme README.md`"
    );
}
