//! The Gresho–Chan vortex (Gresho & Chan 1990, Int. J. Numer. Meth. Fluids 11, 621; the set-up of Liska &
//! Wendroff 2003, SIAM J. Sci. Comput. 25, 995, sec. 4.9; [`feather::ic::vortex`]): a rotating flow at
//! uniform density whose pressure gradient balances the centrifugal force, so the exact solution is the
//! initial state forever. Artificial viscosity, which also acts on the shear, damps it; particle noise
//! disorders it.
//!
//! Set-up: rho = 1, ideal gas with gamma = 5/3, the periodic box [-0.5, 0.5]^2 on a hexagonal lattice, run to
//! t = 1 (the end time; the vortex peak at r = 0.2 turns 1.6 times by then).
//!
//! Measured at t = 1, per scheme and resolution (particles across the box):
//!
//! - `l1_v_phi`: the L1 error of the azimuthal velocity v_phi = (x v_y - y v_x) / r about the box centre,
//!   against the exact v_phi(r), over the disc r < 0.5 (the vortex and a ring of gas at rest around it,
//!   clear of the box edges but for the four points where it touches them), weighted by particle area:
//!   `sum_i V_i |v_phi,i - v_phi(r_i)| / sum_i V_i` with V_i = m_i / rho_i, the quadrature of the mean of
//!   |error| over the disc. Information.
//! - `order_l1_v_phi`: log(L1_coarse / L1_fine) / log(N_fine / N_coarse) between successive resolutions,
//!   at least 0 (issue target: "L1(v_phi) decreases with resolution; report the order").
//! - `angular_momentum_drift`: |L_z(1) - L_z(0)| / L_z(0), L_z = sum m (x v_y - y v_x) about the centre.
//!   Information. Central pair forces conserve L_z, but not across the edges of a periodic box (a pair
//!   there is separated by its minimum image, not by the positions' difference) nor when a particle is
//!   wrapped: the drift measures how much of the vortex's angular momentum the scheme spreads out to the
//!   edges, where the gas starts at rest, and for rpSPH also its pair forces, which are not antisymmetric.
//!
//! Every metric name carries the viscosity setting in brackets, e.g. `l1_v_phi[monaghan]`.
//!
//! Files: `v_phi_<scheme>_<resolution>_<viscosity>.csv` (per annulus of one lattice spacing: r, mean v_phi,
//! particles, exact v_phi), `v_phi.png` (particles within r < 0.5 over the exact curve; a row per scheme, a
//! column per resolution), and each run's output folder.

use crate::configuration::SchemeConfig;
use crate::csv;
use crate::metric::{Cost, Metric, Row};
use crate::plot::{write_png, Panel, Series, Style};
use crate::problem::{Context, Mode, Problem, ProblemError};
use crate::problems::centred_box::{case_name, BoxRun, Plan};
use crate::problems::viscosity::{ViscositySetting, BALSARA, MONAGHAN};
use feather::ic::vortex::gresho_velocity;
use feather::particles::Particles;
use feather::run::run_scene_observed;
use feather::scene::Scene;

/// The Gresho–Chan vortex.
pub struct Gresho;

const NAME: &str = "gresho";

/// The end time.
const END: f64 = 1.0;
/// Radius of the disc the error is measured over: the vortex (r < 0.4) and the gas at rest around it.
const MEASURED_RADIUS: f64 = 0.5;

impl Problem for Gresho {
    fn name(&self) -> &'static str {
        NAME
    }

    fn headline(&self) -> &'static str {
        "l1_v_phi[balsara]"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        run_plan(&plan(context.mode), context)
    }
}

/// What `mode` runs.
fn plan(mode: Mode) -> Plan {
    let resolutions = match mode {
        Mode::Quick => vec![32, 64],
        Mode::Full => vec![64, 128, 256],
    };
    Plan { resolutions, viscosities: vec![MONAGHAN, BALSARA] }
}

/// The validated scene of one run.
fn scene(scheme: &SchemeConfig, resolution: usize, viscosity: &ViscositySetting) -> Result<Scene, ProblemError> {
    let run = BoxRun { problem: NAME, kind: "gresho_vortex", initial_conditions: "", time: "", end: END };
    run.scene(scheme, resolution, viscosity)
}

/// A particle at the end time: radius, azimuthal velocity and area m / rho.
#[derive(Debug, Clone, Copy)]
struct Sample {
    r: f64,
    v_phi: f64,
    area: f64,
}

/// The end state of one run, the angular momentum at the start and end, and the cost.
struct VortexRun {
    samples: Vec<Sample>,
    angular_momentum: [f64; 2],
    cost: Cost,
}

/// L_z = sum m (x v_y - y v_x) about the box centre (the origin), summed in storage order.
fn angular_momentum(p: &Particles) -> f64 {
    (0..p.len()).map(|i| p.mass[i] * p.position[i].perp(&p.velocity[i])).sum()
}

/// Runs one case and keeps the particles at the end time.
fn run_case(
    scheme: &SchemeConfig,
    resolution: usize,
    viscosity: &ViscositySetting,
    context: &Context,
) -> Result<VortexRun, ProblemError> {
    let mut scene = scene(scheme, resolution, viscosity)?;
    context.apply_time_steps(&mut scene);
    let name = case_name(scheme, resolution, viscosity);
    let options = context.run_options(&name);
    let mut samples = Vec::new();
    let mut angular = [f64::NAN; 2];
    let summary = run_scene_observed(&scene, &options, &mut |o| {
        if o.step == 0 {
            angular[0] = angular_momentum(o.particles);
        }
        if o.snapshot && (o.time - END).abs() < 1e-12 * END {
            let p = o.particles;
            angular[1] = angular_momentum(p);
            samples = (0..p.len())
                .map(|i| {
                    let (x, v) = (p.position[i], p.velocity[i]);
                    let r = x.norm();
                    let v_phi = if r > 0.0 { x.perp(&v) / r } else { 0.0 };
                    Sample { r, v_phi, area: p.mass[i] / p.density[i] }
                })
                .collect();
        }
    })
    .map_err(|e| ProblemError(format!("{NAME}: {name}: {e}")))?;
    let cost = Cost { wall_s: summary.wall_seconds, steps: summary.steps, particles: summary.particles };
    Ok(VortexRun { samples, angular_momentum: angular, cost })
}

/// Area-weighted L1 error of v_phi over the particles with r < [`MEASURED_RADIUS`].
fn l1_v_phi(samples: &[Sample]) -> f64 {
    let (error, area) = samples
        .iter()
        .filter(|s| s.r < MEASURED_RADIUS)
        .fold((0.0, 0.0), |(e, a), s| (e + s.area * (s.v_phi - gresho_velocity(s.r)).abs(), a + s.area));
    error / area
}

/// Runs every scheme, viscosity and resolution of the plan, writes the files and returns the metrics.
fn run_plan(plan: &Plan, context: &Context) -> Result<Vec<Metric>, ProblemError> {
    std::fs::create_dir_all(&context.out_dir)?;
    let reference = "exact steady state: the initial v_phi(r) (Gresho & Chan 1990)";
    let mut metrics = Vec::new();
    let mut panels = Vec::new();
    for scheme in &context.schemes {
        let label = scheme.name();
        for viscosity in &plan.viscosities {
            let mut previous: Option<(usize, f64)> = None;
            for &resolution in &plan.resolutions {
                let run = run_case(scheme, resolution, viscosity, context)?;
                let row = Row { problem: NAME, scheme: &label, resolution, cost: run.cost };
                let name = |metric: &str| format!("{metric}[{}]", viscosity.label);
                let l1 = l1_v_phi(&run.samples);
                metrics.push(Metric::info(&row, &name("l1_v_phi"), l1, reference));
                if let Some((coarse_resolution, coarse_l1)) = previous {
                    let order = (coarse_l1 / l1).ln() / (resolution as f64 / coarse_resolution as f64).ln();
                    metrics.push(Metric::at_least(
                        &row,
                        &name("order_l1_v_phi"),
                        order,
                        0.0,
                        "issue target: L1(v_phi) decreases with resolution (order >= 0)",
                    ));
                }
                previous = Some((resolution, l1));
                let [l0, l1_end] = run.angular_momentum;
                metrics.push(Metric::info(
                    &row,
                    &name("angular_momentum_drift"),
                    (l1_end - l0).abs() / l0.abs(),
                    "L_z about the centre; conserved up to torques across the periodic edges",
                ));
                let case = case_name(scheme, resolution, viscosity);
                write_profile(context, &case, &run.samples, 1.0 / resolution as f64)?;
                panels.push(panel(&case, &run.samples));
            }
        }
    }
    let figure = context.out_dir.join("v_phi.png");
    write_png(&figure, &panels, plan.resolutions.len())
        .map_err(|e| ProblemError(format!("{NAME}: cannot write {}: {e}", figure.display())))?;
    Ok(metrics)
}

/// `v_phi_<case>.csv`: mean v_phi in annuli of width `width` out to [`MEASURED_RADIUS`], and the exact value
/// at the annulus's mid radius.
fn write_profile(context: &Context, case: &str, samples: &[Sample], width: f64) -> Result<(), ProblemError> {
    let count = (MEASURED_RADIUS / width).floor() as usize;
    let mut sums = vec![(0.0, 0usize); count];
    for s in samples {
        let k = (s.r / width).floor() as usize;
        if k < count {
            sums[k].0 += s.v_phi;
            sums[k].1 += 1;
        }
    }
    let rows: Vec<Vec<f64>> = sums
        .iter()
        .enumerate()
        .filter(|(_, &(_, n))| n > 0)
        .map(|(k, &(sum, n))| {
            let r = (k as f64 + 0.5) * width;
            vec![r, sum / n as f64, n as f64, gresho_velocity(r)]
        })
        .collect();
    csv::write(
        &context.out_dir.join(format!("v_phi_{case}.csv")),
        &["radius", "mean_v_phi", "particles", "exact_v_phi"],
        &rows,
    )?;
    Ok(())
}

/// v_phi against radius: the particles within r < [`MEASURED_RADIUS`] over the exact curve.
fn panel(case: &str, samples: &[Sample]) -> Panel {
    let exact = (0..=1000)
        .map(|k| {
            let r = MEASURED_RADIUS * k as f64 / 1000.0;
            (r, gresho_velocity(r))
        })
        .collect();
    Panel {
        title: format!("{NAME} {case}, t = {END}"),
        x_label: "radius".to_string(),
        y_label: "v_phi".to_string(),
        log_x: false,
        log_y: false,
        series: vec![
            Series {
                label: "particles".to_string(),
                points: samples.iter().filter(|s| s.r < MEASURED_RADIUS).map(|s| (s.r, s.v_phi)).collect(),
                style: Style::Markers,
            },
            Series { label: "exact".to_string(), points: exact, style: Style::Line },
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The exact vortex has no error; one slowed by 10 % everywhere has L1 = 0.1 x the mean v_phi over the
    /// disc, 0.1 x (2 pi 0.04) / (pi 0.25) = 0.032 (to the quadrature error of a 400^2 grid).
    #[test]
    fn l1_of_the_exact_and_a_slowed_vortex() {
        let n = 400;
        let samples: Vec<Sample> = (0..n * n)
            .map(|k| {
                let (x, y) = (-0.5 + ((k % n) as f64 + 0.5) / n as f64, -0.5 + ((k / n) as f64 + 0.5) / n as f64);
                let r = (x * x + y * y).sqrt();
                Sample { r, v_phi: gresho_velocity(r), area: 1.0 / (n * n) as f64 }
            })
            .collect();
        assert_eq!(l1_v_phi(&samples), 0.0);
        let slowed: Vec<Sample> = samples.iter().map(|s| Sample { v_phi: 0.9 * s.v_phi, ..*s }).collect();
        assert!((l1_v_phi(&slowed) - 0.032).abs() < 1e-4, "{}", l1_v_phi(&slowed));
    }
}
