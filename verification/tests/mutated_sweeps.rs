//! Sweep files as a script might garble them (see `solver/tests/support/mutation.rs`)
//! give their cases or one line of error, never a panic (proptest, 10 000 cases).

#[path = "../../solver/tests/support/mutation.rs"]
mod mutation;

use feather_verify::sweep::SweepFile;
use mutation::{mutate, Mutation};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Every shipped sweep file, the texts to mutate.
const SWEEPS: &[&str] = &[
    include_str!("../../sweeps/noise_floor.toml"),
    include_str!("../../sweeps/resolution.toml"),
    include_str!("../../sweeps/resolution_large.toml"),
    include_str!("../../sweeps/resolution_n3000_12000.toml"),
    include_str!("../../sweeps/resolution_standard.toml"),
    include_str!("../../sweeps/spurs.toml"),
    include_str!("../../sweeps/strength.toml"),
    include_str!("../../sweeps/strength_n6000.toml"),
    include_str!("../../sweeps/temperature.toml"),
    include_str!("../../sweeps/temperature_n6000.toml"),
];

#[test]
fn a_mutated_sweep_file_gives_its_cases_or_one_line_of_error() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sweep.toml");
    // The sweep files name their base scene relative to sweeps/; the copy names it in full.
    let scenes = format!("\"{}/", std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes").display());
    let mut runner = TestRunner::new(Config { cases: 10_000, failure_persistence: None, ..Config::default() });
    let (cases_made, errors) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let inputs = (0..SWEEPS.len(), prop::collection::vec(any::<Mutation>(), 1..5));
    runner
        .run(&inputs, |(base, mutations)| {
            let text = mutate(SWEEPS[base], &mutations);
            std::fs::write(&file, text.replace("\"../scenes/", &scenes)).unwrap();
            let outcome = std::panic::catch_unwind(|| SweepFile::from_file(&file).and_then(|sweep| sweep.cases()));
            prop_assert!(outcome.is_ok(), "panicked on:\n{text}");
            match outcome.unwrap() {
                Ok(_) => cases_made.set(cases_made.get() + 1),
                Err(message) => {
                    prop_assert!(!message.contains('\n'), "more than one line: {message}");
                    prop_assert!(!message.trim().is_empty());
                    errors.set(errors.get() + 1);
                }
            }
            Ok(())
        })
        .unwrap();
    eprintln!("{} sweep files gave their cases, {} one-line errors", cases_made.get(), errors.get());
    assert!(cases_made.get() >= 500 && errors.get() >= 500, "the mutations reach both outcomes too rarely");
}
