//! The Sedov–Taylor blast in 2D against its similarity solution (Sedov 1959, Similarity and Dimensional
//! Methods in Mechanics; [`crate::exact::sedov`]).
//!
//! Set-up: energy E = 1 deposited at the centre of the periodic box [-0.5, 0.5]^2 (kernel-weighted within 2h,
//! [`feather::ic::blast`]) in ideal gas with gamma = 5/3, rho = 1 and P_0 = 1e-6 on a hexagonal lattice, run to
//! t = 0.1, when the exact shock radius R_s = xi_0 (E t^2 / rho)^(1/4) = 1.1538 sqrt(0.1) = 0.365 is well
//! inside the box (its nearest edge is at 0.5). The ambient sound speed, 1.3e-3, is negligible against the
//! shock speed R_s / (2t) = 1.8, so the blast is a strong shock throughout, as the similarity solution assumes.
//!
//! Measured at t = 0.1, per scheme and resolution (particles across the box):
//!
//! - The azimuthally averaged density profile: the mean SPH density of the particles in annuli of half the
//!   lattice spacing, 0.5 / N, about the centre.
//! - `shock_radius_relative_error`: |R - R_s| / R_s with R the mid radius of the profile's densest annulus
//!   (so R is known to a quarter of the lattice spacing, 0.7 % of R_s at N = 100). The exact profile is a
//!   thin shell whose density maximum is the shock itself (the density halves within 9 % of R_s behind it);
//!   kernel smoothing over a shell about as thick as the kernel support 2h keeps the maximum near the shell,
//!   while the outer flank spreads outward by about h. The outer half-height point of the density excess,
//!   the usual position of a smeared step, is reported as `half_height_radius_relative_error`
//!   (information). Threshold 3 % at the finest resolution of the mode (the issue's target: "within 3 % of
//!   the similarity solution at the finest resolution"), information at the others.
//! - `energy_relative_change`: |E(t) - E(0)| / E(0) of the total (kinetic + internal) energy, at most 1e-3
//!   (issue target).
//! - `non_finite_values`: positions, velocities, densities, pressures, internal energies and smoothing lengths
//!   that are not finite at the end, none allowed (a non-finite value stops a run, so this guards the
//!   measurement rather than the solver).
//! - `end_time_reached`: the fraction of t = 0.1 the run reached, at least 1. A run the solver stops (a
//!   non-finite value, or a time step below a tenth of the healthy first step: see [`time_step_floor`]; the
//!   message is in the metric's reference) gives only this metric, and the finer resolutions of its scheme
//!   are not run: they would stop too, at the highest cost.
//! - `peak_density_over_jump`: the profile's peak over the strong-shock jump (gamma + 1) / (gamma - 1) = 4,
//!   information (a smoothed shock does not reach it).
//!
//! Every metric name carries the viscosity setting in brackets, e.g. `shock_radius_relative_error[monaghan]`.
//!
//! Files: `profile_<scheme>_<resolution>_<viscosity>.csv` (r, mean density, particles, exact density per
//! annulus), `shock_radii_<scheme>_<viscosity>.csv` (the radii per resolution), `density.png` (particles,
//! the averaged profile and the similarity solution; a row per scheme, a column per resolution), and each
//! run's output folder.

use crate::configuration::SchemeConfig;
use crate::csv;
use crate::exact::sedov::{Geometry, SedovTaylor};
use crate::metric::{Cost, Metric, Row};
use crate::plot::{write_png, Panel, Series, Style};
use crate::problem::{Context, Mode, Problem, ProblemError};
use crate::problems::centred_box::{case_name, BoxRun, Plan, GAMMA};
use crate::problems::viscosity::{ViscositySetting, MONAGHAN};
use feather::run::{run_scene_observed, RunFailure};
use feather::scene::Scene;
use std::time::Instant;

/// The 2D Sedov–Taylor blast.
pub struct Sedov;

const NAME: &str = "sedov";

const ENERGY: f64 = 1.0;
const DENSITY: f64 = 1.0;
const PRESSURE: f64 = 1e-6;
/// Measurement time: R_s = 0.365, 73 % of the way to the nearest box edge.
const END: f64 = 0.1;

/// SPH's first time step at 64 particles across, 1.09e-4 (measured; the smallest of the run is 3 % less): the
/// heated particles set it, and cool as the blast grows. It scales as N^-2 (2.65e-5 at N = 128): their
/// internal energy goes as 1 / mass ~ N^2, so their sound speed as N, and h as 1 / N.
const FIRST_STEP_AT_64: f64 = 1.09e-4;

/// A run whose time step falls below a tenth of the first step has gone wrong (rpSPH's energy grows without
/// bound in the blast); the scene's `time.dt_min` stops it there instead of at the solver's default floor,
/// 1e-9 of the end time, which such a run takes many times the cost of a healthy one to reach.
fn time_step_floor(resolution: usize) -> f64 {
    0.1 * FIRST_STEP_AT_64 * (64.0 / resolution as f64).powi(2)
}

/// Issue target: the shock radius within 3 % of the similarity solution at the finest resolution.
const SHOCK_RADIUS_TOLERANCE: f64 = 0.03;
/// Issue target: total energy conserved to 1e-3.
const ENERGY_TOLERANCE: f64 = 1e-3;

impl Problem for Sedov {
    fn name(&self) -> &'static str {
        NAME
    }

    fn headline(&self) -> &'static str {
        "shock_radius_relative_error[monaghan]"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        run_plan(&plan(context.mode), context)
    }
}

/// What `mode` runs.
fn plan(mode: Mode) -> Plan {
    let resolutions = match mode {
        Mode::Quick => vec![50, 100],
        Mode::Full => vec![64, 128, 256],
    };
    Plan { resolutions, viscosities: vec![MONAGHAN] }
}

/// The validated scene of one run.
fn scene(scheme: &SchemeConfig, resolution: usize, viscosity: &ViscositySetting) -> Result<Scene, ProblemError> {
    let run = BoxRun {
        problem: NAME,
        kind: "sedov_blast",
        initial_conditions: &format!("density = {DENSITY:?}\npressure = {PRESSURE:?}\nenergy = {ENERGY:?}"),
        time: &format!("dt_min = {:e}", time_step_floor(resolution)),
        end: END,
    };
    run.scene(scheme, resolution, viscosity)
}

/// The end state of one finished run: (radius, density) per particle, and what the run gives besides.
struct BlastRun {
    particles: Vec<(f64, f64)>,
    non_finite: usize,
    energy_change: f64,
}

/// How a run ended: finished, or stopped by the solver (a non-finite value, a collapsing time step, ...)
/// at `time`, with the solver's message.
enum Outcome {
    Finished(BlastRun),
    Stopped { time: f64, message: String },
}

/// Runs one case and keeps the particles at the end time.
fn run_case(
    scheme: &SchemeConfig,
    resolution: usize,
    viscosity: &ViscositySetting,
    context: &Context,
) -> Result<(Outcome, Cost), ProblemError> {
    let mut scene = scene(scheme, resolution, viscosity)?;
    context.apply_time_steps(&mut scene);
    let name = case_name(scheme, resolution, viscosity);
    let options = context.run_options(&name);
    let started = Instant::now();
    let mut particles = Vec::new();
    let mut non_finite = 0;
    let mut last = (0.0, 0, 0);
    let result = run_scene_observed(&scene, &options, &mut |o| {
        last = (o.time, o.step, o.particles.len());
        if o.snapshot && (o.time - END).abs() < 1e-12 * END {
            let p = o.particles;
            particles = (0..p.len()).map(|i| (p.position[i].norm(), p.density[i])).collect();
            non_finite = (0..p.len())
                .flat_map(|i| {
                    let (x, v) = (p.position[i], p.velocity[i]);
                    [x.x, x.y, v.x, v.y, p.density[i], p.pressure[i], p.internal_energy[i], p.h[i]]
                })
                .filter(|value| !value.is_finite())
                .count();
        }
    });
    match result {
        Ok(summary) => {
            let (initial, end) = (summary.initial.total_energy, summary.last.total_energy);
            let run = BlastRun { particles, non_finite, energy_change: (end - initial).abs() / initial };
            let cost = Cost { wall_s: summary.wall_seconds, steps: summary.steps, particles: summary.particles };
            Ok((Outcome::Finished(run), cost))
        }
        Err(RunFailure::Stopped { error, .. }) => {
            let (time, steps, particles) = last;
            let cost = Cost { wall_s: started.elapsed().as_secs_f64(), steps, particles };
            Ok((Outcome::Stopped { time, message: error.to_string() }, cost))
        }
        Err(e) => Err(ProblemError(format!("{NAME}: {name}: {e}"))),
    }
}

/// One annulus of the azimuthally averaged profile.
#[derive(Debug, Clone, Copy)]
struct Annulus {
    /// Mid radius.
    radius: f64,
    /// Mean SPH density of the particles in it.
    density: f64,
    particles: usize,
}

/// Mean density in annuli of width `width` from the centre out to 0.5 (the inscribed circle); empty annuli
/// (in the evacuated centre) are left out.
fn radial_profile(particles: &[(f64, f64)], width: f64) -> Vec<Annulus> {
    let count = (0.5 / width).floor() as usize;
    let mut sums = vec![(0.0, 0usize); count];
    for &(r, density) in particles {
        let k = (r / width).floor() as usize;
        if k < count {
            sums[k].0 += density;
            sums[k].1 += 1;
        }
    }
    sums.iter()
        .enumerate()
        .filter(|(_, &(_, n))| n > 0)
        .map(|(k, &(sum, n))| Annulus { radius: (k as f64 + 0.5) * width, density: sum / n as f64, particles: n })
        .collect()
}

/// What the profile says about the shock.
#[derive(Debug, Clone, Copy)]
struct Shock {
    /// Mid radius of the densest annulus.
    peak_radius: f64,
    peak_density: f64,
    /// Where the density excess has fallen to half its peak, outside the peak (NaN if it never does).
    half_height_radius: f64,
}

/// Finds the peak of the profile and its outer half-height point.
fn locate_shock(profile: &[Annulus]) -> Shock {
    let Some(peak) = (0..profile.len()).max_by(|&a, &b| profile[a].density.total_cmp(&profile[b].density)) else {
        return Shock { half_height_radius: f64::NAN, peak_radius: f64::NAN, peak_density: f64::NAN };
    };
    let half = DENSITY + 0.5 * (profile[peak].density - DENSITY);
    let half_height_radius = (peak + 1..profile.len())
        .find(|&k| profile[k].density < half)
        .map(|k| {
            let (a, b) = (profile[k - 1], profile[k]);
            a.radius + (b.radius - a.radius) * (a.density - half) / (a.density - b.density)
        })
        .unwrap_or(f64::NAN);
    Shock { half_height_radius, peak_radius: profile[peak].radius, peak_density: profile[peak].density }
}

/// Runs every scheme, viscosity and resolution of the plan, writes the files and returns the metrics.
fn run_plan(plan: &Plan, context: &Context) -> Result<Vec<Metric>, ProblemError> {
    std::fs::create_dir_all(&context.out_dir)?;
    let exact = SedovTaylor::new(GAMMA, Geometry::Cylindrical);
    let exact_radius = exact.shock_radius(ENERGY, DENSITY, END);
    let reference = format!(
        "Sedov-Taylor similarity solution, R_s = {:.5} (E t^2/rho)^(1/4) = {exact_radius:.4} at t = {END}",
        exact.xi0()
    );
    let finest = *plan.resolutions.last().expect("a plan has resolutions");
    let mut metrics = Vec::new();
    let mut panels = Vec::new();
    for scheme in &context.schemes {
        let label = scheme.name();
        for viscosity in &plan.viscosities {
            let mut radii = Vec::new();
            for &resolution in &plan.resolutions {
                let (outcome, cost) = run_case(scheme, resolution, viscosity, context)?;
                let row = Row { problem: NAME, scheme: &label, resolution, cost };
                let name = |metric: &str| format!("{metric}[{}]", viscosity.label);
                let run = match outcome {
                    Outcome::Finished(run) => run,
                    Outcome::Stopped { time, message } => {
                        metrics.push(Metric::at_least(
                            &row,
                            &name("end_time_reached"),
                            time / END,
                            1.0,
                            &format!("the run must reach t = {END}; it stopped: {message}"),
                        ));
                        // Finer runs of this scheme would stop too, and cost the most.
                        break;
                    }
                };
                let reached = format!("the run must reach t = {END}");
                metrics.push(Metric::at_least(&row, &name("end_time_reached"), 1.0, 1.0, &reached));
                let profile = radial_profile(&run.particles, 0.5 / resolution as f64);
                let shock = locate_shock(&profile);
                let relative_error = |radius: f64| (radius - exact_radius).abs() / exact_radius;
                let radius_error = relative_error(shock.peak_radius);
                metrics.push(if resolution == finest {
                    Metric::at_most(
                        &row,
                        &name("shock_radius_relative_error"),
                        radius_error,
                        SHOCK_RADIUS_TOLERANCE,
                        &format!("{reference}; issue target: within 3 % at the finest resolution"),
                    )
                } else {
                    Metric::info(&row, &name("shock_radius_relative_error"), radius_error, &reference)
                });
                metrics.push(Metric::info(
                    &row,
                    &name("half_height_radius_relative_error"),
                    relative_error(shock.half_height_radius),
                    &reference,
                ));
                metrics.push(Metric::at_most(
                    &row,
                    &name("energy_relative_change"),
                    run.energy_change,
                    ENERGY_TOLERANCE,
                    "exact conservation of total energy; issue target 1e-3",
                ));
                metrics.push(Metric::at_most(
                    &row,
                    &name("non_finite_values"),
                    run.non_finite as f64,
                    0.0,
                    "every value finite",
                ));
                metrics.push(Metric::info(
                    &row,
                    &name("peak_density_over_jump"),
                    shock.peak_density / exact.density_jump(),
                    "strong-shock density jump (gamma + 1)/(gamma - 1)",
                ));
                let case = case_name(scheme, resolution, viscosity);
                let rows: Vec<Vec<f64>> = profile
                    .iter()
                    .map(|a| {
                        vec![a.radius, a.density, a.particles as f64, DENSITY * exact.density(a.radius / exact_radius)]
                    })
                    .collect();
                csv::write(
                    &context.out_dir.join(format!("profile_{case}.csv")),
                    &["radius", "mean_density", "particles", "exact_density"],
                    &rows,
                )?;
                radii.push((resolution, shock));
                panels.push(panel(&case, &run.particles, &profile, &exact, exact_radius));
            }
            write_radii(context, scheme, viscosity, &radii, exact_radius)?;
        }
    }
    let figure = context.out_dir.join("density.png");
    if !panels.is_empty() {
        write_png(&figure, &panels, plan.resolutions.len())
            .map_err(|e| ProblemError(format!("{NAME}: cannot write {}: {e}", figure.display())))?;
    }
    Ok(metrics)
}

/// `shock_radii_<scheme>_<viscosity>.csv`: the radii (signed, not relative errors) of each resolution.
fn write_radii(
    context: &Context,
    scheme: &SchemeConfig,
    viscosity: &ViscositySetting,
    radii: &[(usize, Shock)],
    exact_radius: f64,
) -> Result<(), ProblemError> {
    let rows: Vec<Vec<f64>> = radii
        .iter()
        .map(|(resolution, s)| {
            vec![*resolution as f64, exact_radius, s.peak_radius, s.half_height_radius, s.peak_density]
        })
        .collect();
    csv::write(
        &context.out_dir.join(format!("shock_radii_{scheme}_{}.csv", viscosity.label)),
        &["resolution", "exact_radius", "peak_radius", "half_height_radius", "peak_density"],
        &rows,
    )?;
    Ok(())
}

/// Density against radius: the particles within r < 0.5, their azimuthal average and the similarity solution.
fn panel(case: &str, particles: &[(f64, f64)], profile: &[Annulus], exact: &SedovTaylor, exact_radius: f64) -> Panel {
    let similarity = (0..=1000)
        .map(|k| {
            let r = 0.5 * k as f64 / 1000.0;
            (r, DENSITY * exact.density(r / exact_radius))
        })
        .collect();
    Panel {
        title: format!("{NAME} {case}, t = {END}"),
        x_label: "radius".to_string(),
        y_label: "density".to_string(),
        log_x: false,
        log_y: false,
        series: vec![
            Series {
                label: "particles".to_string(),
                points: particles.iter().copied().filter(|&(r, _)| r < 0.5).collect(),
                style: Style::Markers,
            },
            Series {
                label: "azimuthal mean".to_string(),
                points: profile.iter().map(|a| (a.radius, a.density)).collect(),
                style: Style::Line,
            },
            Series { label: "similarity solution".to_string(), points: similarity, style: Style::Dashed },
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smoothed step from 4 to 1 at r = 0.3: the half-height point is at the step, the peak inside it.
    #[test]
    fn half_height_point_of_a_smoothed_jump() {
        let width = 0.005;
        let particles: Vec<(f64, f64)> = (0..100)
            .map(|k| {
                let r = (k as f64 + 0.5) * width;
                let step = 0.5 * (1.0 - ((r - 0.3) / 0.02).tanh());
                (r, 1.0 + 3.0 * step * (r / 0.3).powi(4))
            })
            .collect();
        let shock = locate_shock(&radial_profile(&particles, width));
        assert!((shock.half_height_radius - 0.3).abs() < 0.01, "{shock:?}");
        assert!(shock.peak_radius < 0.3 && shock.peak_density < 4.0, "{shock:?}");
    }
}
