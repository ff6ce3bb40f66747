//! Whole runs: bit-identical results for 1 and 2 threads, and run-time failures
//! that name the particle, field and time after writing the last good state.

mod support;

use feather::integrate::RunError;
use feather::kernel::SceneKernel;
use feather::run::{run_scene, RunFailure, RunOptions};
use feather::scene::{MonaghanParameters, Scene, ViscosityChoice};
use feather::scheme::{ConductionSignal, Conductivity, ConductivitySwitch, TimeDependentViscosity};
use feather::smoothing::SmoothingKind;
use std::path::Path;
use support::{run_with_threads, same_files};

fn scene(scheme: &str, extra_time: &str, domain: &str, velocity: &str) -> Scene {
    let text = format!(
        r#"
name = "test"
[domain]
{domain}
[initial_conditions]
kind = "lattice"
lattice = "hexagonal"
particles_across = 24
density = 1.0
jitter = 0.3
seed = 5
velocity = {velocity}
pressure = 1.0
[hydro]
scheme = "{scheme}"
[eos]
kind = "ideal_gas"
gamma = 1.6666666666666667
[time]
end = 0.2
{extra_time}
"#
    );
    Scene::from_toml_str(&text, "test scene").unwrap()
}

const PERIODIC: &str = "min = [0.0, 0.0]\nmax = [1.0, 1.0]\nperiodic = [true, true]";

/// An ingredient on top of a formulation and kernel.
#[derive(Clone, Copy, Debug)]
enum Ingredient {
    None,
    /// A time-dependent viscosity coefficient with the Balsara switch.
    ViscositySwitch,
    /// The smoothing length from the density, with the grad-h terms.
    DensityH,
    /// A conductivity coefficient per particle (SPHENIX's switch), on top of the
    /// time-dependent viscosity its limiter reads.
    ConductivitySwitch,
}

/// The formulations with the thesis's kernel (and pressure–energy SPH), one with a Wendland kernel, and
/// standard SPH with each ingredient that carries state between steps.
const SCHEMES: [(&str, SceneKernel, Ingredient); 8] = [
    ("pesph", SceneKernel::CubicSpline, Ingredient::None),
    ("sph", SceneKernel::CubicSpline, Ingredient::None),
    ("rpsph", SceneKernel::CubicSpline, Ingredient::None),
    ("sph", SceneKernel::WendlandC4, Ingredient::None),
    ("sph", SceneKernel::CubicSpline, Ingredient::ViscositySwitch),
    ("sph", SceneKernel::CubicSpline, Ingredient::DensityH),
    ("rpsph", SceneKernel::WendlandC4, Ingredient::DensityH),
    ("sph", SceneKernel::WendlandC4, Ingredient::ConductivitySwitch),
];

/// The test scene with `scheme`, `kernel` and `ingredient`; the label names its folders.
fn scheme_scene(scheme: &str, kernel: SceneKernel, ingredient: Ingredient) -> (Scene, String) {
    let mut scene = scene(scheme, "", PERIODIC, "[0.3, -0.1]");
    scene.hydro.kernel = kernel;
    match ingredient {
        Ingredient::None => {}
        Ingredient::ViscositySwitch => {
            scene.viscosity = ViscosityChoice::Monaghan(MonaghanParameters {
                balsara: true,
                time_dependent: Some(TimeDependentViscosity::default()),
                ..MonaghanParameters::default()
            })
        }
        Ingredient::DensityH => scene.smoothing.rule = SmoothingKind::Density,
        Ingredient::ConductivitySwitch => {
            scene.viscosity = ViscosityChoice::Monaghan(MonaghanParameters {
                time_dependent: Some(TimeDependentViscosity::default()),
                ..MonaghanParameters::default()
            });
            scene.conductivity = Some(Conductivity {
                alpha: 1.0,
                signal: ConductionSignal::Combined,
                switch: Some(ConductivitySwitch::default()),
            });
        }
    }
    (scene, format!("{scheme}-{}-{ingredient:?}", kernel.name()))
}

/// Every snapshot is identical byte for byte with 1 and 2 threads (gather loops,
/// fixed-order sums, stable sorts).
#[test]
fn runs_are_bit_identical_for_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    for (scheme, kernel, ingredient) in SCHEMES {
        let (scene, scheme) = scheme_scene(scheme, kernel, ingredient);
        let one = dir.path().join(format!("{scheme}-1"));
        let two = dir.path().join(format!("{scheme}-2"));
        let a = run_with_threads(&scene, 1, &one).unwrap();
        let b = run_with_threads(&scene, 2, &two).unwrap();
        assert!(a.steps > 10, "{scheme}: only {} steps", a.steps);
        assert_eq!(a.steps, b.steps);
        same_files(&one, &two, &["snapshot_0000.npz", "snapshot_0005.npz", "snapshot_0010.npz", "conserved.csv"]);
    }
}

fn run_to(scene: &Scene, out: &Path, resume: bool) -> Result<feather::run::RunSummary, RunFailure> {
    run_scene(scene, &RunOptions { out: out.to_path_buf(), progress: false, resume })
}

/// A run stopped at a snapshot and resumed from its checkpoint writes the same
/// snapshots, byte for byte, as the run that never stopped.
#[test]
fn a_resumed_run_matches_the_uninterrupted_one_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    for (scheme, kernel, ingredient) in SCHEMES {
        let (full, scheme) = scheme_scene(scheme, kernel, ingredient);
        let mut first_half = full.clone();
        first_half.time.end = full.time.end / 2.0;
        let (whole, pieces) = (dir.path().join(format!("{scheme}-whole")), dir.path().join(format!("{scheme}-pieces")));
        let uninterrupted = run_to(&full, &whole, false).unwrap();
        let before = run_to(&first_half, &pieces, false).unwrap();
        let after = run_to(&full, &pieces, true).unwrap();
        assert!(before.steps > 5 && after.steps_run > 5, "{scheme}: {} + {} steps", before.steps, after.steps_run);
        assert_eq!(after.steps, uninterrupted.steps);
        assert_eq!(after.steps, before.steps + after.steps_run);
        for k in 5..=10 {
            let name = format!("snapshot_{k:04}.npz");
            let (x, y) = (std::fs::read(whole.join(&name)).unwrap(), std::fs::read(pieces.join(&name)).unwrap());
            assert!(x == y, "{scheme}: {name} differs after the resume");
        }
        assert_eq!(after.last.total_energy, uninterrupted.last.total_energy);
        assert_eq!(after.initial.total_energy, uninterrupted.initial.total_energy);
    }
}

/// A resume refuses a different scene or an earlier end, and without a
/// checkpoint the run starts from t = 0.
#[test]
fn resume_checks_the_scene_and_starts_afresh_without_a_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let sph = scene("sph", "", PERIODIC, "[0.3, -0.1]");
    let fresh = run_to(&sph, dir.path(), true).unwrap();
    assert_eq!(fresh.steps, fresh.steps_run);
    let rpsph = scene("rpsph", "", PERIODIC, "[0.3, -0.1]");
    match run_to(&rpsph, dir.path(), true) {
        Err(RunFailure::Resume(message)) => {
            assert!(message.contains("different scene") && message.contains("hydro.scheme"), "{message}")
        }
        other => panic!("expected a refused resume, got {other:?}"),
    }
    let mut shorter = sph.clone();
    shorter.time.end = sph.time.end / 2.0;
    match run_to(&shorter, dir.path(), true) {
        Err(RunFailure::Resume(message)) => assert!(message.contains("may only extend"), "{message}"),
        other => panic!("expected a refused resume, got {other:?}"),
    }
    // Resuming a finished run to the same end takes no step.
    assert_eq!(run_to(&sph, dir.path(), true).unwrap().steps_run, 0);
}

/// A small isothermal disk in the galaxy potential, in an open box of half-width `half`
/// (the disk's initial conditions do not depend on the box).
fn disk_scene(half: f64, end: f64) -> Scene {
    let text = format!(
        r#"
name = "disk"
[domain]
min = [-{half}, -{half}]
max = [{half}, {half}]
periodic = [false, false]
[initial_conditions]
kind = "disk"
particles = 400
radius = 1.0
[hydro]
scheme = "sph"
[eos]
kind = "isothermal"
temperature = 25000.0
[potential]
kind = "spiral_galaxy"
[time]
end = {end}
[output]
snapshot_interval = 0.002
"#
    );
    Scene::from_toml_str(&text, "disk scene").unwrap()
}

/// A resume may widen an open domain (its bounds only check that no particle is
/// lost), and the run goes on bit for bit; it may not narrow it.
#[test]
fn a_resume_may_widen_an_open_domain() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, pieces) = (dir.path().join("whole"), dir.path().join("pieces"));
    let uninterrupted = run_to(&disk_scene(3.0, 0.01), &whole, false).unwrap();
    run_to(&disk_scene(3.0, 0.004), &pieces, false).unwrap();
    match run_to(&disk_scene(2.5, 0.01), &pieces, true) {
        Err(RunFailure::Resume(message)) => assert!(message.contains("domain.max"), "{message}"),
        other => panic!("expected a refused resume, got {other:?}"),
    }
    let after = run_to(&disk_scene(30.0, 0.01), &pieces, true).unwrap();
    assert!(after.steps_run > 5, "{} steps after the resume", after.steps_run);
    assert_eq!(after.steps, uninterrupted.steps);
    let last = "snapshot_0005.npz";
    assert!(std::fs::read(whole.join(last)).unwrap() == std::fs::read(pieces.join(last)).unwrap());
}

#[test]
fn collapsing_time_step_stops_with_particle_and_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let scene = scene("sph", "dt_min = 0.01", PERIODIC, "[0.0, 0.0]");
    match run_with_threads(&scene, 2, dir.path()) {
        Err(RunFailure::Stopped { error: RunError::TimeStepCollapsed { dt, floor, .. }, last_good }) => {
            assert!(dt < floor);
            assert!(last_good.exists());
        }
        other => panic!("expected a collapsed time step, got {other:?}"),
    }
}

#[test]
fn particle_leaving_an_open_domain_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let open = "min = [0.0, 0.0]\nmax = [1.0, 1.0]\nperiodic = [false, false]";
    let scene = scene("sph", "", open, "[2.0, 0.0]");
    match run_with_threads(&scene, 2, dir.path()) {
        Err(RunFailure::Stopped { error: RunError::LostFromDomain { x, y, time, .. }, last_good }) => {
            assert!(!((0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y)), "({x}, {y}) is inside");
            assert!(time > 0.0);
            assert!(last_good.exists());
            let message = RunFailure::Stopped {
                error: RunError::LostFromDomain { id: 3, x, y, time },
                last_good: last_good.clone(),
            }
            .to_string();
            assert!(message.contains("particle 3 left the domain"), "{message}");
        }
        other => panic!("expected a lost particle, got {other:?}"),
    }
}
