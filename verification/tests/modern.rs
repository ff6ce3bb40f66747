//! The `modern` scheme configuration against the modern-schemes issue's
//! quick-suite targets for the two problems standard SPH fails worst:
//! McNally et al.'s Kelvin–Helmholtz growth-rate error <= 0.10 at 64 across
//! (0.71 for standard SPH) and the Gresho vortex's L1(v_phi) <= 0.06 at 64
//! (0.107), with the Balsara base viscosity (the suite's headline rows).
//! Measured at commit c00cb8d: 0.033 and 0.048.

use feather_verify::configuration::SchemeConfig;
use feather_verify::problem::{Mode, TimeSteps};
use feather_verify::problems::all;
use feather_verify::verify::{verify, VerifyOptions};

#[test]
fn modern_meets_the_kelvin_helmholtz_and_gresho_targets() {
    let dir = tempfile::tempdir().unwrap();
    let options = VerifyOptions {
        mode: Mode::Quick,
        only: vec!["kelvin_helmholtz".to_string(), "gresho".to_string()],
        schemes: vec![SchemeConfig::parse("modern").unwrap()],
        out_dir: dir.path().to_path_buf(),
        time_steps: TimeSteps::default(),
        progress: false,
    };
    let report = verify(&options, &all(), |_| {});
    assert!(report.failures.is_empty(), "{:?}", report.failures);
    let value = |problem: &str, metric: &str| {
        let found = report.results.iter().find(|m| m.problem == problem && m.metric == metric && m.resolution == 64);
        found.unwrap_or_else(|| panic!("{problem}: no {metric} at 64")).value
    };
    let growth = value("kelvin_helmholtz", "growth_rate_error[balsara]");
    let gresho = value("gresho", "l1_v_phi[balsara]");
    assert!(growth <= 0.10, "KH growth-rate error {growth} at 64, target 0.10");
    assert!(gresho <= 0.06, "Gresho L1(v_phi) {gresho} at 64, target 0.06");
}
