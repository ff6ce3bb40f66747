//! `feather verify --quick` as part of the test suite: every problem runs, writes
//! its JSON fields, and meets its thresholds, except the misses listed here.
//! A listed miss that starts passing fails the test too, so the list stays true.

use feather::scene::{SchemeChoice, Steps};
use feather_verify::problem::{Mode, TimeSteps};
use feather_verify::problems::all;
use feather_verify::verify::{verify, VerifyOptions};

/// Thresholds the quick suite misses (problem, scheme, resolution, metric; "*"
/// and 0 match any). Each is an issue target not met, with the measured value;
/// the closing notes of the verification issue discuss them.
const KNOWN_MISSES: &[(&str, &str, usize, &str)] = &[
    // Sod, L1(density) order between 160-320-640: SPH 0.56, 0.38; rpSPH 0.64 at 640
    // (target >= 0.8); L1 at the PySPH-matched spacing: SPH 4.46e-3, rpSPH 4.89e-3
    // (target <= 2.4e-3). Rarefaction-head smoothing and particle noise dominate.
    ("sod", "sph", 320, "order_l1_density"),
    ("sod", "sph", 640, "order_l1_density"),
    ("sod", "rpsph", 640, "order_l1_density"),
    ("sod", "*", 640, "l1_density_pysph_window"),
    // Isothermal tube, SPH L1(density) order 0.70, 0.68 (Sod's target 0.8 applied here).
    ("isothermal_tube", "sph", 0, "order_l1_density"),
    // Colliding flows at Mach 30 and 100: the 1D-compressed sheet is resolved by one
    // particle row per kernel, so the post-shock density is far too low, the shock
    // front is wide and the streams interpenetrate (all three targets missed).
    ("colliding_mach30", "*", 0, "*"),
    ("colliding_mach100", "*", 0, "*"),
    // Orbit B, max relative Jacobi-integral error over 10 orbits at T/400: 9.42e-5 (target <= 1.5 x
    // REBOUND leapfrog's 5.60e-5 = 8.40e-5). feather's kick-drift-kick (SPEC.md section 5) has a larger
    // energy-error constant here than REBOUND's drift-kick-drift: the same KDK in Python gives 9.419e-5,
    // a DKD in Python 5.603e-5; feather matches the Python KDK to 1e-10 kpc (`distance_to_python_kdk`).
    ("orbits", "none", 400, "max_rel_jacobi_error[B]"),
    // Isothermal two-fluid KH, best growth-rate error 32 -> 64 across: 0.176 -> 0.232 (ratio 1.32; issue
    // target: the error does not grow with resolution). Both are rpSPH with the Balsara switch; SPH's
    // fitted rate falls with resolution (3.28 -> 1.53 with the switch: the mode stalls at the density jump).
    ("kh_isothermal", "best", 64, "best_error_ratio"),
    // Sedov blast, rpSPH: the total energy grows from the first steps (x47 by t = 0.1 at 32 across; the
    // rpSPH momentum equation and the SPH energy equation are not an energy-conserving pair), and the time
    // step collapses at 0.794 of the end time at 50 across.
    ("sedov", "rpsph", 0, "end_time_reached[monaghan]"),
];

fn matches(pattern: &(&str, &str, usize, &str), m: &feather_verify::metric::Metric) -> bool {
    let (problem, scheme, resolution, metric) = *pattern;
    problem == m.problem
        && (scheme == "*" || scheme == m.scheme)
        && (resolution == 0 || resolution == m.resolution)
        && (metric == "*" || metric == m.metric)
}

/// Runs the quick suite with `time_steps` in a fresh folder and prints its table.
fn quick_suite(time_steps: TimeSteps) -> (tempfile::TempDir, feather_verify::verify::VerifyReport) {
    let dir = tempfile::tempdir().unwrap();
    let options = VerifyOptions {
        mode: Mode::Quick,
        only: Vec::new(),
        schemes: vec![SchemeChoice::Sph, SchemeChoice::Rpsph],
        out_dir: dir.path().to_path_buf(),
        time_steps,
    };
    let report = verify(&options, &all(), |_| {});
    println!("{}", report.table());
    assert!(report.failures.is_empty(), "problems that did not run: {:?}", report.failures);
    (dir, report)
}

/// The missed thresholds that [`KNOWN_MISSES`] does not list.
fn newly_missed(report: &feather_verify::verify::VerifyReport) -> Vec<String> {
    report
        .results
        .iter()
        .filter(|m| !m.pass && !KNOWN_MISSES.iter().any(|k| matches(k, m)))
        .map(|m| {
            format!(
                "{} {} {} {} = {} (threshold {:?})",
                m.problem, m.scheme, m.resolution, m.metric, m.value, m.threshold
            )
        })
        .collect()
}

#[test]
fn quick_suite_runs_and_meets_its_thresholds_except_known_misses() {
    let (dir, report) = quick_suite(TimeSteps::default());
    for problem in &all() {
        assert!(report.results.iter().any(|m| m.problem == problem.name()), "{} gave no metrics", problem.name());
        let folder = dir.path().join(problem.name());
        let has_png =
            std::fs::read_dir(&folder).unwrap().any(|e| e.unwrap().path().extension().is_some_and(|x| x == "png"));
        assert!(has_png, "{} wrote no PNG", problem.name());
    }
    let unexpected = newly_missed(&report);
    assert!(unexpected.is_empty(), "thresholds newly missed:\n{}", unexpected.join("\n"));
    let now_passing: Vec<_> =
        KNOWN_MISSES.iter().filter(|k| !report.results.iter().any(|m| !m.pass && matches(k, m))).collect();
    assert!(now_passing.is_empty(), "listed misses that now pass (remove them): {now_passing:?}");

    let json: serde_json::Value = serde_json::to_value(&report).unwrap();
    assert_eq!(json["schema"], "feather-verify/1");
    assert_eq!(json["mode"], "quick");
    for key in [
        "problem",
        "scheme",
        "resolution",
        "metric",
        "value",
        "threshold",
        "pass",
        "reference",
        "wall_s",
        "steps",
        "particle_steps_per_s",
    ] {
        assert!(json["results"][0].get(key).is_some(), "result lacks `{key}`");
    }
}

/// Individual time steps (with the limiter) must meet every threshold the
/// global step meets.
#[test]
fn quick_suite_with_individual_steps_misses_no_more_than_the_global_step() {
    let (_dir, report) = quick_suite(TimeSteps { steps: Steps::Individual, limiter: true });
    let unexpected = newly_missed(&report);
    assert!(unexpected.is_empty(), "thresholds missed with individual steps only:\n{}", unexpected.join("\n"));
}
