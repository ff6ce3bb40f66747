//! Scene text as a script might garble it — numbers, keys, types and sizes
//! changed, lines dropped or doubled, the file cut short — is either a valid
//! scene that writes itself out and reads back unchanged, or one line of error
//! naming the file; never a panic (proptest, 10 000 cases).

#[path = "support/mutation.rs"]
mod mutation;

use feather::scene::Scene;
use mutation::{mutate, Mutation};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Every shipped scene, the texts to mutate.
const SCENES: &[&str] = &[
    include_str!("../../scenes/default.toml"),
    include_str!("../../scenes/galaxy_cold_50k.toml"),
    include_str!("../../scenes/galaxy_spurs_5000k.toml"),
    include_str!("../../scenes/galaxy_standard.toml"),
    include_str!("../../scenes/galaxy_standard_75myr.toml"),
    include_str!("../../scenes/galaxy_strong_arms.toml"),
    include_str!("../../scenes/gresho.toml"),
    include_str!("../../scenes/kelvin_helmholtz.toml"),
    include_str!("../../scenes/kh_isothermal.toml"),
    include_str!("../../scenes/peer_shocktube.toml"),
    include_str!("../../scenes/relaxing_lattice.toml"),
    include_str!("../../scenes/sedov.toml"),
    include_str!("../../scenes/sod.toml"),
];

/// Whether the garbled `text` is a valid scene (Ok(true)), one line of error
/// (Ok(false)), or neither (Err).
fn judge(text: &str) -> Result<bool, TestCaseError> {
    let outcome = std::panic::catch_unwind(|| Scene::from_toml_str(text, "mutated.toml"));
    prop_assert!(outcome.is_ok(), "panicked on:\n{text}");
    match outcome.unwrap() {
        Ok(scene) => {
            let written = std::panic::catch_unwind(|| scene.to_toml());
            prop_assert!(written.is_ok(), "a valid scene did not write itself out:\n{text}");
            let written = written.unwrap();
            let again = Scene::from_toml_str(&written, "written.toml");
            prop_assert!(again.is_ok(), "the written scene does not read back: {:?}\n{written}", again.err());
            prop_assert_eq!(again.unwrap().to_toml(), written);
            Ok(true)
        }
        Err(error) => {
            let message = error.to_string();
            prop_assert!(message.starts_with("mutated.toml"), "{message}");
            prop_assert!(!message.contains('\n'), "more than one line: {message}");
            prop_assert!(message.len() > "mutated.toml: ".len(), "{message}");
            Ok(false)
        }
    }
}

#[test]
fn a_mutated_scene_is_valid_or_one_line_of_error() {
    let mut runner = TestRunner::new(Config { cases: 10_000, failure_persistence: None, ..Config::default() });
    let (valid, errors) = (std::cell::Cell::new(0), std::cell::Cell::new(0));
    let cases = (0..SCENES.len(), prop::collection::vec(any::<Mutation>(), 1..5));
    runner
        .run(&cases, |(base, mutations)| {
            let counter = if judge(&mutate(SCENES[base], &mutations))? { &valid } else { &errors };
            counter.set(counter.get() + 1);
            Ok(())
        })
        .unwrap();
    eprintln!("{} valid scenes, {} one-line errors", valid.get(), errors.get());
    assert!(valid.get() >= 500 && errors.get() >= 500, "the mutations reach both outcomes too rarely");
}
