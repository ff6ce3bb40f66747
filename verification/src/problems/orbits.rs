//! Test-particle orbits in the galaxy potential (SPEC.md section 6) against REBOUND (Rein & Liu 2012,
//! A&A 537, A128) with IAS15 (Rein & Spiegel 2015, MNRAS 446, 1424): the part of a galaxy run that moves
//! the particles — the kick–drift–kick leapfrog and the external acceleration — checked alone.
//!
//! Reference: `reference_data/orbits/*.json`, written by `scripts/rebound_reference.py` (REBOUND 5.2.2,
//! IAS15 at epsilon 1e-9, inertial frame, spiral rotating at Omega_p, massless particle moved by an
//! `additional_forces` callback; see that script for the independent Cartesian form of the forces). Every
//! orbit starts at (4, 0) kpc moving in +y; T = 2 pi R / v_c(R) at R = 4 kpc (0.1483 kpc/(km/s), 145 Myr):
//! A circular in the axisymmetric potential; B the same initial conditions with the standard spiral
//! (eps0 = 0.1); C eccentric (v = 1.2 v_c; R from 4.0 to 12.3 kpc) with the spiral; D the same initial
//! conditions without it (R from 4.0 to 9.0 kpc). The references sample every T/10 over 10 T and record a
//! regularity check: an orbit started 1e-9 kpc further out separates by at most 2.0e-6 (B), 1.5e-7 (A),
//! 9.5e-8 (C), 2.2e-7 kpc (D) within the 10 T. (Over longer times B is chaotic — the offset reaches kpc by
//! 30 T — and so is C by ~60 T; within the run B's amplification of ~2000 is why its errors are ~25 times
//! A's.)
//!
//! Run: each orbit is a scene of one test particle (`[hydro] enabled = false`: the solver's same
//! [`Simulation`](feather::integrate::Simulation) step with only a_ext) at the fixed step dt = T/N for
//! N = 400, 800, 1600, 3200 (Full adds 6400) steps per period, to 10 T. Snapshots every T (a whole number
//! of steps), so the driver's landing on snapshot times changes no step beyond round-off. Axisymmetric
//! orbits (A, D) also run 100 T at T/800 for L_z.
//!
//! Metrics (resolution = N; scheme "none", since no SPH runs):
//! - `position_error_10T[X]`: |r - r_ref| at t = 10 T. On B at T/800, T/1600, T/3200: at most 1.5 times
//!   REBOUND's own second-order leapfrog at the same dt (the issue's threshold; the stored measurement,
//!   0.146, 0.0377, 0.00949 kpc, equals the issue's 0.146, 0.038, 0.0095). Other orbits: information, with
//!   `position_error_to_rebound_leapfrog[X]`, the ratio to REBOUND leapfrog on the same orbit.
//! - `position_error_halving_ratio[X,min]` (>= 3.5) and `[X,max]` (<= 4.5): e(dt) / e(dt/2) between
//!   T/800 → T/1600 → T/3200 (second order, the issue's 3.5–4.5), and `position_error_order[X]`, its log2.
//! - `max_rel_jacobi_error[X]`: max over every step of |E_J / E_J(0) - 1|, E_J = v^2/2 + Phi - Omega_p L_z.
//!   On B at T/400: at most 1.5 times REBOUND leapfrog's (5.6e-5, measured and the issue's number). The
//!   halving ratios `jacobi_error_halving_ratio[X,min|max]` (3.5–4.5: "falls as dt^2") apply to B, C, D;
//!   on the circular orbit A the dt^2 term of the leapfrog's energy error vanishes (the numerical orbit is
//!   circular to O(dt^2), so the shadow correction varies only at O(dt^4)), and the error falls as dt^4
//!   to round-off — information only.
//! - `max_rel_lz_drift_100T[X]` (A, D): max |L_z / L_z(0) - 1| over 100 T at T/800, at most 1e-13 (a
//!   central force leaves L_z unchanged in every kick and drift; only round-off remains).
//! - `distance_to_python_kdk[X]`: |r - r_KDK| at 10 T against the same kick–drift–kick written in Python
//!   with the script's forces (stored in the reference), at most 1e-7 kpc: feather runs exactly the KDK of
//!   SPEC.md section 5, so the differences from REBOUND's drift–kick–drift leapfrog are the scheme's.
//! - `reference_force_mismatch[X]`, `reference_jacobi_mismatch[X]`: the Rust potential and acceleration at
//!   the reference states against the Python values stored with them, relative, at most 1e-12 (two
//!   independent implementations agree to round-off). Information: `reference_regularity_separation[X]`
//!   (kpc, the 1e-9 kpc offset's largest separation within the run) and `reference_ias15_accuracy[X]`
//!   (kpc, IAS15 at epsilon 1e-9 against 1e-11).
//!
//! Measured (both modes): every threshold passes except B's Jacobi error at T/400, 9.42e-5 against
//! 1.5 x 5.60e-5 = 8.40e-5 (a known miss, in every report's summary): KDK's energy-error constant
//! on B is 1.68 times DKD's, while its position error there is 0.70 times DKD's (and 1.01, 2.7, 2.4 times
//! on A, C, D).
//!
//! Files: `errors_<X>.csv` (N, dt/T, position error at 10 T, largest position error over the samples, max
//! relative E_J error, REBOUND leapfrog's two), `trajectory_<X>.csv` (time, reference x, y, feather x, y at
//! T/800), `convergence.png` (position and E_J error against dt/T, log-log, with dt^2 lines, and the
//! orbits), and each run's output folder.

use crate::csv;
use crate::metric::{Cost, Metric, Row};
use crate::plot::{write_png, Panel, Series, Style};
use crate::problem::{Context, Mode, Problem, ProblemError};
use feather::potential::{ExternalPotential, SpiralGalaxy};
use feather::run::{run_scene_observed, Observation};
use feather::scene::Scene;
use nalgebra::Vector2;
use rayon::prelude::*;
use serde::Deserialize;

/// The orbit-verification problem.
pub struct Orbits;

const NAME: &str = "orbits";

/// Scheme column of the metrics: no SPH runs.
const SCHEME: &str = "none";

/// The committed references, compiled in (cargo rebuilds when they change).
const REFERENCES: [&str; 4] = [
    include_str!("../../../reference_data/orbits/A_circular_axisymmetric.json"),
    include_str!("../../../reference_data/orbits/B_circular_spiral.json"),
    include_str!("../../../reference_data/orbits/C_eccentric_spiral.json"),
    include_str!("../../../reference_data/orbits/D_eccentric_axisymmetric.json"),
];

/// The orbit the issue's thresholds against REBOUND leapfrog are set on.
const LEAPFROG_ORBIT: &str = "B";

/// Steps per period at which the position error is compared with REBOUND leapfrog and its halving ratio
/// is judged (the issue's T/800, T/1600, T/3200).
const POSITION_SERIES: [usize; 3] = [800, 1600, 3200];

/// Steps per period of the Jacobi comparison with REBOUND leapfrog (the issue's T/400).
const JACOBI_LEAPFROG_STEPS: usize = 400;

/// Allowed factor over REBOUND leapfrog (issue).
const LEAPFROG_FACTOR: f64 = 1.5;

/// Error ratio per halving of dt for second order (issue: 3.5–4.5).
const HALVING_RATIO: [f64; 2] = [3.5, 4.5];

/// L_z conservation in the axisymmetric potential (issue), over `LZ_ORBITS` periods at T/`LZ_STEPS`.
const LZ_TOLERANCE: f64 = 1e-13;
const LZ_ORBITS: usize = 100;
const LZ_STEPS: usize = 800;

/// Agreement of the Rust and Python potentials and forces at the reference states (round-off level).
const CROSS_CHECK_TOLERANCE: f64 = 1e-12;

/// Agreement with the Python kick–drift–kick at 10 T, kpc. Round-off (evaluation order, accumulated
/// time) amplified by the orbit gives up to 2.5e-9 kpc (B at T/3200, measured); REBOUND's drift–kick–drift
/// differs from KDK by 1e-5 kpc (C) to 0.1 kpc (B) at the same steps, so 1e-7 still tells the schemes apart.
const KDK_TOLERANCE: f64 = 1e-7;

/// Points per period of the drawn orbits.
const PATH_POINTS_PER_PERIOD: usize = 100;

/// Half-width of the open domain, kpc (C reaches 12.3 kpc).
const DOMAIN_HALF_WIDTH: f64 = 50.0;

const REFERENCE_SOURCE: &str = "REBOUND 5.2.2 IAS15 (reference_data/orbits, scripts/rebound_reference.py)";

#[derive(Debug, Deserialize)]
struct Reference {
    label: String,
    potential: PotentialParameters,
    initial_conditions: InitialState,
    period: f64,
    orbits: usize,
    samples_per_period: usize,
    samples: Samples,
    checks: Checks,
    rebound_leapfrog: Vec<LeapfrogRun>,
    python_kdk: Vec<KdkRun>,
}

#[derive(Debug, Deserialize)]
struct PotentialParameters {
    core_radius: f64,
    v_max: f64,
    pitch_angle_deg: f64,
    strength: f64,
    reference_radius: f64,
    pattern_speed: f64,
    ramp_time: f64,
}

#[derive(Debug, Deserialize)]
struct InitialState {
    position: [f64; 2],
    velocity: [f64; 2],
}

#[derive(Debug, Deserialize)]
struct Samples {
    time: Vec<f64>,
    position: Vec<[f64; 2]>,
    velocity: Vec<[f64; 2]>,
    acceleration: Vec<[f64; 2]>,
    jacobi: Vec<f64>,
}

#[derive(Debug, Deserialize)]
struct Checks {
    ias15_epsilon_check: EpsilonCheck,
    regularity: Regularity,
}

#[derive(Debug, Deserialize)]
struct EpsilonCheck {
    max_position_difference_kpc: f64,
}

#[derive(Debug, Deserialize)]
struct Regularity {
    max_separation_kpc: f64,
}

#[derive(Debug, Deserialize)]
struct LeapfrogRun {
    steps_per_period: usize,
    position_error_kpc: f64,
    max_relative_jacobi_error: f64,
}

#[derive(Debug, Deserialize)]
struct KdkRun {
    steps_per_period: usize,
    final_position: [f64; 2],
}

impl Reference {
    fn parse(text: &str) -> Result<Self, ProblemError> {
        let r: Reference = serde_json::from_str(text).map_err(|e| ProblemError(format!("orbit reference: {e}")))?;
        let n = r.orbits * r.samples_per_period + 1;
        let s = &r.samples;
        if [s.time.len(), s.position.len(), s.velocity.len(), s.acceleration.len(), s.jacobi.len()]
            .iter()
            .any(|&len| len != n)
        {
            return Err(ProblemError(format!("orbit reference {}: expected {n} samples", r.label)));
        }
        Ok(r)
    }

    fn galaxy(&self) -> SpiralGalaxy {
        let p = &self.potential;
        SpiralGalaxy {
            core_radius: p.core_radius,
            v_max: p.v_max,
            pitch_angle: p.pitch_angle_deg.to_radians(),
            strength: p.strength,
            reference_radius: p.reference_radius,
            pattern_speed: p.pattern_speed,
            ramp_time: p.ramp_time,
        }
    }

    fn leapfrog(&self, steps_per_period: usize) -> Option<&LeapfrogRun> {
        self.rebound_leapfrog.iter().find(|r| r.steps_per_period == steps_per_period)
    }

    /// The scene of this orbit's test particle at dt = T / `steps_per_period`, to `orbits` periods.
    fn scene(&self, steps_per_period: usize, orbits: usize) -> Result<Scene, ProblemError> {
        let p = &self.potential;
        let [x, y] = self.initial_conditions.position;
        let [vx, vy] = self.initial_conditions.velocity;
        let w = DOMAIN_HALF_WIDTH;
        let text = format!(
            r#"name = "orbit_{label}_{steps_per_period}"
[domain]
min = [{mw:?}, {mw:?}]
max = [{w:?}, {w:?}]
periodic = [false, false]
[initial_conditions]
kind = "test_particles"
positions = [[{x:?}, {y:?}]]
velocities = [[{vx:?}, {vy:?}]]
[hydro]
enabled = false
[eos]
kind = "isothermal"
sound_speed = 1.0
[potential]
kind = "spiral_galaxy"
core_radius = {a:?}
v_max = {v_max:?}
pitch_angle_deg = {pitch:?}
strength = {strength:?}
reference_radius = {r0:?}
pattern_speed = {omega:?}
ramp_time = {ramp:?}
[time]
end = {end:?}
dt_max = {dt:?}
[output]
snapshot_interval = {period:?}
diagnostics_interval = {diagnostics:?}
"#,
            label = self.label,
            mw = -w,
            a = p.core_radius,
            v_max = p.v_max,
            pitch = p.pitch_angle_deg,
            strength = p.strength,
            r0 = p.reference_radius,
            omega = p.pattern_speed,
            ramp = p.ramp_time,
            end = orbits as f64 * self.period,
            dt = self.period / steps_per_period as f64,
            period = self.period,
            diagnostics = self.period / self.samples_per_period as f64,
        );
        Scene::from_toml_str(&text, NAME).map_err(|e| ProblemError(e.to_string()))
    }
}

/// E_J = v^2/2 + Phi(r, t) - Omega_p L_z, and L_z, per unit mass.
fn jacobi_and_lz(galaxy: &SpiralGalaxy, x: &Vector2<f64>, v: &Vector2<f64>, time: f64) -> (f64, f64) {
    let lz = x.x * v.y - x.y * v.x;
    (0.5 * v.norm_squared() + galaxy.potential(x, time) - galaxy.pattern_speed * lz, lz)
}

/// What one run of one orbit measured.
struct OrbitRun {
    steps_per_period: usize,
    /// Position at every reference sample time reached.
    positions: Vec<Vector2<f64>>,
    /// Position `PATH_POINTS_PER_PERIOD` times per period, for the figure.
    path: Vec<(f64, f64)>,
    max_rel_jacobi_error: f64,
    max_rel_lz_drift: f64,
    cost: Cost,
}

impl OrbitRun {
    fn position_error(&self, reference: &Reference, k: usize) -> f64 {
        let [x, y] = reference.samples.position[k];
        (self.positions[k] - Vector2::new(x, y)).norm()
    }

    /// |r - r_ref| at the end of the reference (10 T).
    fn final_error(&self, reference: &Reference) -> f64 {
        self.position_error(reference, reference.samples.time.len() - 1)
    }

    fn max_error(&self, reference: &Reference) -> f64 {
        (0..reference.samples.time.len()).map(|k| self.position_error(reference, k)).fold(0.0, f64::max)
    }
}

/// Runs one orbit's scene at T / `steps_per_period` for `orbits` periods.
fn run_orbit(
    reference: &Reference,
    context: &Context,
    steps_per_period: usize,
    orbits: usize,
) -> Result<OrbitRun, ProblemError> {
    let label = format!("{}_{steps_per_period}_{orbits}T", reference.label);
    let scene = reference.scene(steps_per_period, orbits)?;
    let galaxy = reference.galaxy();
    let stride = steps_per_period / reference.samples_per_period;
    let samples = reference.samples.time.len();
    let mut positions = Vec::new();
    let mut path = Vec::new();
    let path_stride = (steps_per_period / PATH_POINTS_PER_PERIOD).max(1);
    let (mut jacobi0, mut lz0) = (0.0, 0.0);
    let (mut max_j, mut max_lz) = (0.0f64, 0.0f64);
    let mut time_mismatch: Option<(u64, f64)> = None;
    let mut observe = |o: &Observation<'_>| {
        let (x, v) = (o.particles.position[0], o.particles.velocity[0]);
        let (jacobi, lz) = jacobi_and_lz(&galaxy, &x, &v, o.time);
        if o.step == 0 {
            (jacobi0, lz0) = (jacobi, lz);
        }
        max_j = max_j.max((jacobi / jacobi0 - 1.0).abs());
        max_lz = max_lz.max((lz / lz0 - 1.0).abs());
        if (o.step as usize).is_multiple_of(path_stride) {
            path.push((x.x, x.y));
        }
        let k = o.step as usize / stride;
        if (o.step as usize).is_multiple_of(stride) && k < samples {
            if (o.time - reference.samples.time[k]).abs() > 1e-9 * reference.period {
                time_mismatch.get_or_insert((o.step, o.time));
            }
            positions.push(x);
        }
    };
    let options = context.run_options(&label);
    let summary = run_scene_observed(&scene, &options, &mut observe)
        .map_err(|e| ProblemError(format!("{label}: run failed: {e}")))?;
    if let Some((step, time)) = time_mismatch {
        return Err(ProblemError(format!("{label}: step {step} at t = {time} is not on the reference sample time")));
    }
    let expected_steps = (orbits * steps_per_period) as u64;
    if summary.steps != expected_steps || positions.len() != samples.min(orbits * reference.samples_per_period + 1) {
        return Err(ProblemError(format!(
            "{label}: took {} steps (expected {expected_steps}) and reached {} sample times",
            summary.steps,
            positions.len()
        )));
    }
    Ok(OrbitRun {
        steps_per_period,
        positions,
        path,
        max_rel_jacobi_error: max_j,
        max_rel_lz_drift: max_lz,
        cost: Cost { wall_s: summary.wall_seconds, steps: summary.steps, particles: summary.particles },
    })
}

/// Largest relative differences of the Rust acceleration and Jacobi integral from the reference's own.
fn cross_check(reference: &Reference) -> (f64, f64) {
    let galaxy = reference.galaxy();
    let s = &reference.samples;
    let mut force = 0.0f64;
    let mut jacobi = 0.0f64;
    for k in 0..s.time.len() {
        let x = Vector2::new(s.position[k][0], s.position[k][1]);
        let v = Vector2::new(s.velocity[k][0], s.velocity[k][1]);
        let a_ref = Vector2::new(s.acceleration[k][0], s.acceleration[k][1]);
        force = force.max((galaxy.acceleration(&x, s.time[k]) - a_ref).norm() / a_ref.norm());
        jacobi = jacobi.max((jacobi_and_lz(&galaxy, &x, &v, s.time[k]).0 / s.jacobi[k] - 1.0).abs());
    }
    (force, jacobi)
}

/// Error ratio per halving of dt: metrics `<name>_halving_ratio[X,min|max]` (thresholds when `judged`) and
/// `<name>_order[X]`.
fn halving_metrics(row: &Row<'_>, name: &str, label: &str, coarse: f64, fine: f64, judged: bool) -> Vec<Metric> {
    let ratio = coarse / fine;
    let source = "issue: second order, error ratio 3.5-4.5 per halving of dt";
    let order = Metric::info(row, &format!("{name}_order[{label}]"), ratio.log2(), "log2 of the halving ratio");
    if judged {
        vec![
            Metric::at_least(row, &format!("{name}_halving_ratio[{label},min]"), ratio, HALVING_RATIO[0], source),
            Metric::at_most(row, &format!("{name}_halving_ratio[{label},max]"), ratio, HALVING_RATIO[1], source),
            order,
        ]
    } else {
        vec![Metric::info(row, &format!("{name}_halving_ratio[{label}]"), ratio, source), order]
    }
}

impl Problem for Orbits {
    fn name(&self) -> &'static str {
        NAME
    }

    fn headline(&self) -> &'static str {
        "max_position_error[B]"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        let references = REFERENCES.iter().map(|text| Reference::parse(text)).collect::<Result<Vec<_>, _>>()?;
        let mut steps = vec![400, 800, 1600, 3200];
        if context.mode == Mode::Full {
            steps.push(6400);
        }
        // Every run is independent: run them all in parallel (each is one particle).
        let jobs: Vec<(usize, usize, usize)> = references
            .iter()
            .enumerate()
            .flat_map(|(i, r)| {
                let long = (r.potential.strength == 0.0).then_some((i, LZ_STEPS, LZ_ORBITS));
                steps.iter().map(move |&n| (i, n, r.orbits)).chain(long)
            })
            .collect();
        let runs = jobs
            .par_iter()
            .map(|&(i, n, orbits)| run_orbit(&references[i], context, n, orbits).map(|run| (i, orbits, run)))
            .collect::<Result<Vec<_>, _>>()?;

        let mut metrics = Vec::new();
        let mut position_panel = Vec::new();
        let mut jacobi_panel = Vec::new();
        let mut orbit_panel = Vec::new();
        for (i, reference) in references.iter().enumerate() {
            let label = reference.label.as_str();
            let row0 = Row { problem: NAME, scheme: SCHEME, resolution: 0, cost: Cost::default() };
            let (force, jacobi) = cross_check(reference);
            let source = "Python implementation in scripts/rebound_reference.py, round-off level";
            metrics.push(Metric::at_most(
                &row0,
                &format!("reference_force_mismatch[{label}]"),
                force,
                CROSS_CHECK_TOLERANCE,
                source,
            ));
            metrics.push(Metric::at_most(
                &row0,
                &format!("reference_jacobi_mismatch[{label}]"),
                jacobi,
                CROSS_CHECK_TOLERANCE,
                source,
            ));
            metrics.push(Metric::info(
                &row0,
                &format!("reference_regularity_separation[{label}]"),
                reference.checks.regularity.max_separation_kpc,
                "kpc: separation within 10 T of the orbit started 1e-9 kpc out (IAS15)",
            ));
            metrics.push(Metric::info(
                &row0,
                &format!("reference_ias15_accuracy[{label}]"),
                reference.checks.ias15_epsilon_check.max_position_difference_kpc,
                "kpc: IAS15 epsilon 1e-9 against 1e-11",
            ));

            let ten: Vec<&OrbitRun> =
                runs.iter().filter(|(j, o, _)| *j == i && *o == reference.orbits).map(|(_, _, r)| r).collect();
            let mut csv_rows = Vec::new();
            let mut previous: Option<&OrbitRun> = None;
            let mut position_points = Vec::new();
            let mut jacobi_points = Vec::new();
            for run in &ten {
                let n = run.steps_per_period;
                let row = Row { problem: NAME, scheme: SCHEME, resolution: n, cost: run.cost };
                let error = run.final_error(reference);
                let leapfrog = reference.leapfrog(n);
                let judged_position = label == LEAPFROG_ORBIT && POSITION_SERIES.contains(&n);
                let name = format!("position_error_10T[{label}]");
                metrics.push(match leapfrog {
                    Some(lf) if judged_position => Metric::at_most(
                        &row,
                        &name,
                        error,
                        LEAPFROG_FACTOR * lf.position_error_kpc,
                        &format!(
                            "kpc; 1.5 x REBOUND leapfrog at the same dt on orbit B ({:.4} kpc measured; issue: 0.146, \
                             0.038, 0.0095 at T/800, T/1600, T/3200)",
                            lf.position_error_kpc
                        ),
                    ),
                    _ => Metric::info(&row, &name, error, REFERENCE_SOURCE),
                });
                if let Some(kdk) = reference.python_kdk.iter().find(|r| r.steps_per_period == n) {
                    let [x, y] = kdk.final_position;
                    let last = run.positions.len() - 1;
                    metrics.push(Metric::at_most(
                        &row,
                        &format!("distance_to_python_kdk[{label}]"),
                        (run.positions[last] - Vector2::new(x, y)).norm(),
                        KDK_TOLERANCE,
                        "kpc at 10 T: the same KDK in Python (scripts/rebound_reference.py), round-off as amplified by \
                         the orbit",
                    ));
                }
                if let Some(lf) = leapfrog {
                    metrics.push(Metric::info(
                        &row,
                        &format!("position_error_to_rebound_leapfrog[{label}]"),
                        error / lf.position_error_kpc,
                        "ratio to REBOUND's second-order leapfrog at the same dt on the same orbit",
                    ));
                }
                metrics.push(Metric::info(
                    &row,
                    &format!("max_position_error[{label}]"),
                    run.max_error(reference),
                    "kpc, largest over the samples every T/10",
                ));
                let name = format!("max_rel_jacobi_error[{label}]");
                metrics.push(match leapfrog {
                    Some(lf) if label == LEAPFROG_ORBIT && n == JACOBI_LEAPFROG_STEPS => Metric::at_most(
                        &row,
                        &name,
                        run.max_rel_jacobi_error,
                        LEAPFROG_FACTOR * lf.max_relative_jacobi_error,
                        &format!(
                            "1.5 x REBOUND leapfrog at T/400 on orbit B ({:.3e} measured; issue: 5.6e-5)",
                            lf.max_relative_jacobi_error
                        ),
                    ),
                    _ => Metric::info(&row, &name, run.max_rel_jacobi_error, "every step over 10 T"),
                });
                if let Some(prev) = previous {
                    let judged = POSITION_SERIES.contains(&prev.steps_per_period) && POSITION_SERIES.contains(&n);
                    metrics.extend(halving_metrics(
                        &row,
                        "position_error",
                        label,
                        prev.final_error(reference),
                        error,
                        judged,
                    ));
                    let judged = label != "A" && n <= *POSITION_SERIES.last().unwrap();
                    metrics.extend(halving_metrics(
                        &row,
                        "jacobi_error",
                        label,
                        prev.max_rel_jacobi_error,
                        run.max_rel_jacobi_error,
                        judged,
                    ));
                }
                previous = Some(run);
                let dt = 1.0 / n as f64;
                position_points.push((dt, error));
                jacobi_points.push((dt, run.max_rel_jacobi_error));
                csv_rows.push(vec![
                    n as f64,
                    dt,
                    error,
                    run.max_error(reference),
                    run.max_rel_jacobi_error,
                    leapfrog.map_or(f64::NAN, |lf| lf.position_error_kpc),
                    leapfrog.map_or(f64::NAN, |lf| lf.max_relative_jacobi_error),
                ]);
            }
            for (_, _, run) in runs.iter().filter(|(j, o, _)| *j == i && *o == LZ_ORBITS) {
                let row = Row { problem: NAME, scheme: SCHEME, resolution: run.steps_per_period, cost: run.cost };
                metrics.push(Metric::at_most(
                    &row,
                    &format!("max_rel_lz_drift_100T[{label}]"),
                    run.max_rel_lz_drift,
                    LZ_TOLERANCE,
                    "issue: L_z conserved to 1e-13 relative over 100 orbits in the axisymmetric potential",
                ));
            }
            csv::write(
                &context.out_dir.join(format!("errors_{label}.csv")),
                &[
                    "steps_per_period",
                    "dt_over_T",
                    "position_error_10T",
                    "max_position_error",
                    "max_rel_jacobi_error",
                    "rebound_leapfrog_position_error_10T",
                    "rebound_leapfrog_max_rel_jacobi_error",
                ],
                &csv_rows,
            )?;
            if let Some(run) = ten.iter().find(|r| r.steps_per_period == 800) {
                let s = &reference.samples;
                let rows: Vec<Vec<f64>> = (0..s.time.len())
                    .map(|k| {
                        vec![s.time[k], s.position[k][0], s.position[k][1], run.positions[k].x, run.positions[k].y]
                    })
                    .collect();
                csv::write(
                    &context.out_dir.join(format!("trajectory_{label}.csv")),
                    &["time", "reference_x", "reference_y", "feather_x", "feather_y"],
                    &rows,
                )?;
                orbit_panel.push(Series {
                    label: format!("{label} feather T/800"),
                    points: run.path.clone(),
                    style: Style::Line,
                });
                orbit_panel.push(Series {
                    label: format!("{label} REBOUND IAS15"),
                    points: s.position.iter().map(|p| (p[0], p[1])).collect(),
                    style: Style::Markers,
                });
            }
            position_panel.push(Series {
                label: format!("{label} feather"),
                points: position_points,
                style: Style::Markers,
            });
            jacobi_panel.push(Series {
                label: format!("{label} feather"),
                points: jacobi_points,
                style: Style::Markers,
            });
            if label == LEAPFROG_ORBIT {
                let lf = &reference.rebound_leapfrog;
                let dt = |r: &LeapfrogRun| 1.0 / r.steps_per_period as f64;
                position_panel.push(Series {
                    label: format!("{label} REBOUND leapfrog"),
                    points: lf.iter().map(|r| (dt(r), r.position_error_kpc)).collect(),
                    style: Style::Dashed,
                });
                jacobi_panel.push(Series {
                    label: format!("{label} REBOUND leapfrog"),
                    points: lf.iter().map(|r| (dt(r), r.max_relative_jacobi_error)).collect(),
                    style: Style::Dashed,
                });
                // dt^2 lines through feather's T/800 point.
                for (panel, points) in [(&mut position_panel, 0), (&mut jacobi_panel, 1)] {
                    let anchor = ten.iter().find(|r| r.steps_per_period == 800).map(|r| match points {
                        0 => r.final_error(reference),
                        _ => r.max_rel_jacobi_error,
                    });
                    if let Some(anchor) = anchor {
                        let line = steps
                            .iter()
                            .map(|&n| {
                                let dt = 1.0 / n as f64;
                                (dt, anchor * (dt * 800.0).powi(2))
                            })
                            .collect();
                        panel.push(Series { label: "dt^2".to_string(), points: line, style: Style::Line });
                    }
                }
            }
        }
        let panels = [
            Panel {
                title: "orbits: position error at 10 T".to_string(),
                x_label: "dt / T".to_string(),
                y_label: "|r - r_REBOUND| (kpc)".to_string(),
                log_x: true,
                log_y: true,
                series: position_panel,
            },
            Panel {
                title: "orbits: max relative Jacobi-integral error over 10 T".to_string(),
                x_label: "dt / T".to_string(),
                y_label: "max |E_J / E_J(0) - 1|".to_string(),
                log_x: true,
                log_y: true,
                series: jacobi_panel,
            },
            Panel {
                title: "orbits A-D over 10 T, inertial frame (IAS15 every T/10)".to_string(),
                x_label: "x (kpc)".to_string(),
                y_label: "y (kpc)".to_string(),
                log_x: false,
                log_y: false,
                series: orbit_panel,
            },
        ];
        write_png(&context.out_dir.join("convergence.png"), &panels, 3).map_err(|e| ProblemError(e.to_string()))?;
        Ok(metrics)
    }
}
