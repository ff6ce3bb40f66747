//! Shock tubes against exact Riemann solutions (Toro 2009, chapter 4), as 2D
//! slabs periodic in y: Sod (1978, J. Comput. Phys. 27, 1), an isothermal tube,
//! and colliding isothermal flows at Mach 30 and 100, which match the coldest
//! galaxy runs (the thesis's T = 50 K gas meets the arms at Mach ~100).
//!
//! Errors are L1 norms, the mean over particles of |q_i - q_exact(x_i)|, over
//! the region the waves have reached at the measurement time (from the slowest
//! to the fastest wave of the exact solution); convergence orders compare
//! successive resolutions (each twice the last). Resolution is the number of
//! particles per unit length on the denser side.

use crate::configuration::SchemeConfig;
use crate::csv;
use crate::exact::ideal::IdealGasRiemann;
use crate::exact::isothermal::IsothermalRiemann;
use crate::exact::{State1D, WavePattern};
use crate::metric::{Cost, Metric, Row};
use crate::plot::{self, Panel, Series, Style};
use crate::problem::{scheme_name, Context, Mode, Problem, ProblemError};
use feather::run::{run_scene_observed, Observation};
use feather::scene::Scene;
use std::collections::HashMap;

/// The exact solution of a tube.
enum Exact {
    Ideal(IdealGasRiemann),
    Isothermal(IsothermalRiemann),
}

impl Exact {
    fn sample(&self, xi: f64) -> State1D {
        match self {
            Exact::Ideal(r) => r.sample(xi),
            Exact::Isothermal(r) => r.sample(xi),
        }
    }

    fn waves(&self) -> WavePattern {
        match self {
            Exact::Ideal(r) => r.waves(),
            Exact::Isothermal(r) => r.waves(),
        }
    }
}

/// A particle's state at a measurement time, in 1D.
#[derive(Debug, Clone, Copy)]
struct Sample {
    x: f64,
    density: f64,
    velocity: f64,
    pressure: f64,
    h: f64,
    /// Whether the particle started left of the interface.
    from_left: bool,
}

/// The particles at each measurement time of one run, and its cost.
struct TubeRun {
    states: Vec<(f64, Vec<Sample>)>,
    cost: Cost,
}

impl TubeRun {
    /// The particles at a kept time.
    fn at(&self, time: f64) -> &[Sample] {
        &self.states.iter().find(|(t, _)| (t - time).abs() < 1e-12).expect("measurement time kept").1
    }
}

/// Runs `scene`, keeping the particle states at the snapshot times in `times`.
fn run_tube(scene: &Scene, context: &Context, label: &str, times: &[f64]) -> Result<TubeRun, ProblemError> {
    let options = context.run_options(label);
    let interface = match &scene.initial_conditions {
        feather::scene::InitialConditions::ShockTube(t) => t.interface,
        _ => unreachable!("shock-tube problems build shock-tube scenes"),
    };
    let mut started_left: HashMap<u64, bool> = HashMap::new();
    let mut states = Vec::new();
    let mut observe = |o: &Observation<'_>| {
        let p = o.particles;
        if o.step == 0 {
            started_left = (0..p.len()).map(|i| (p.id[i], p.position[i].x < interface)).collect();
        }
        if o.snapshot && times.iter().any(|&t| (t - o.time).abs() < 1e-12) {
            let samples = (0..p.len())
                .map(|i| Sample {
                    x: p.position[i].x,
                    density: p.density[i],
                    velocity: p.velocity[i].x,
                    pressure: p.pressure[i],
                    h: p.h[i],
                    from_left: started_left[&p.id[i]],
                })
                .collect();
            states.push((o.time, samples));
        }
    };
    let summary = run_scene_observed(scene, &options, &mut observe)
        .map_err(|e| ProblemError(format!("{label}: run failed: {e}")))?;
    let cost = Cost { wall_s: summary.wall_seconds, steps: summary.steps, particles: summary.particles };
    Ok(TubeRun { states, cost })
}

/// L1 errors of density, velocity and pressure over particles with x in `window`.
fn l1_errors(samples: &[Sample], exact: &Exact, time: f64, interface: f64, window: [f64; 2]) -> [f64; 3] {
    let mut sum = [0.0; 3];
    let mut n = 0usize;
    for s in samples.iter().filter(|s| s.x >= window[0] && s.x <= window[1]) {
        let e = exact.sample((s.x - interface) / time);
        sum[0] += (s.density - e.density).abs();
        sum[1] += (s.velocity - e.velocity).abs();
        sum[2] += (s.pressure - e.pressure).abs();
        n += 1;
    }
    if n == 0 {
        return [f64::NAN; 3];
    }
    sum.map(|s| s / n as f64)
}

/// The region the waves have reached at `time`.
fn wave_region(exact: &Exact, time: f64, interface: f64) -> [f64; 2] {
    let w = exact.waves();
    [interface + w.leftmost() * time, interface + w.rightmost() * time]
}

/// Writes the profile CSV of one run.
fn write_profile(
    context: &Context,
    label: &str,
    samples: &[Sample],
    exact: &Exact,
    time: f64,
    interface: f64,
) -> Result<(), ProblemError> {
    let rows: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| {
            let e = exact.sample((s.x - interface) / time);
            vec![s.x, s.density, s.velocity, s.pressure, s.h, e.density, e.velocity, e.pressure]
        })
        .collect();
    csv::write(
        &context.out_dir.join(format!("profile_{label}.csv")),
        &["x", "density", "velocity", "pressure", "h", "exact_density", "exact_velocity", "exact_pressure"],
        &rows,
    )?;
    Ok(())
}

/// A plotted quantity: name, its value on a particle and in the exact solution.
type Quantity = (&'static str, fn(&Sample) -> f64, fn(&State1D) -> f64);

/// Three panels (density, velocity, pressure): particles over the exact solution.
fn profile_panels(
    title: &str,
    samples: &[Sample],
    exact: &Exact,
    time: f64,
    interface: f64,
    x_range: [f64; 2],
) -> Vec<Panel> {
    let shown: Vec<&Sample> = samples.iter().filter(|s| s.x >= x_range[0] && s.x <= x_range[1]).collect();
    let exact_curve = |f: fn(&State1D) -> f64| -> Vec<(f64, f64)> {
        (0..=2000)
            .map(|k| {
                let x = x_range[0] + (x_range[1] - x_range[0]) * k as f64 / 2000.0;
                (x, f(&exact.sample((x - interface) / time)))
            })
            .collect()
    };
    let quantities: [Quantity; 3] = [
        ("density", |s| s.density, |e| e.density),
        ("velocity", |s| s.velocity, |e| e.velocity),
        ("pressure", |s| s.pressure, |e| e.pressure),
    ];
    quantities
        .iter()
        .map(|(name, numerical, exact_value)| Panel {
            title: format!("{title}: {name} at t = {time:.4}"),
            x_label: "x".to_string(),
            y_label: name.to_string(),
            log_x: false,
            log_y: false,
            series: vec![
                Series {
                    label: "particles".to_string(),
                    points: shown.iter().map(|s| (s.x, numerical(s))).collect(),
                    style: Style::Markers,
                },
                Series { label: "exact".to_string(), points: exact_curve(*exact_value), style: Style::Line },
            ],
        })
        .collect()
}

/// Observed order of convergence between successive resolutions (factor 2).
fn order(coarse: f64, fine: f64) -> f64 {
    (coarse / fine).log2()
}

/// Everything that defines one tube problem.
struct TubeSpec {
    problem: &'static str,
    /// TOML inline tables of the two states, and the `[eos]` body.
    left: String,
    right: String,
    eos: &'static str,
    /// Particle rows across the slab on the denser side.
    dense_rows: usize,
    domain_x: [f64; 2],
    periodic_x: bool,
    extent: Option<[f64; 2]>,
    /// Measurement time; `extra_times` are kept as well for problem-specific metrics.
    end: f64,
    extra_times: Vec<f64>,
    snapshot_interval: f64,
    exact: Exact,
    resolutions: Vec<usize>,
    /// Threshold on the density convergence order, with its source.
    min_density_order: Option<(f64, &'static str)>,
    plot_range: [f64; 2],
}

impl TubeSpec {
    fn scene(&self, scheme: &SchemeConfig, resolution: usize) -> Result<Scene, ProblemError> {
        let height = self.dense_rows as f64 / resolution as f64;
        let extent = self.extent.map(|[a, b]| format!("extent = [{a:?}, {b:?}]\n")).unwrap_or_default();
        let text = format!(
            r#"name = "{name}"
[domain]
min = [{x0:?}, 0.0]
max = [{x1:?}, {height:?}]
periodic = [{periodic}, true]
[initial_conditions]
kind = "shock_tube"
resolution = {resolution}
{extent}left = {left}
right = {right}
[hydro]
scheme = "{scheme}"
[eos]
{eos}
[time]
end = {end:?}
[output]
snapshot_interval = {interval:?}
"#,
            name = self.problem,
            x0 = self.domain_x[0],
            x1 = self.domain_x[1],
            periodic = self.periodic_x,
            left = self.left,
            right = self.right,
            scheme = scheme_name(scheme.scheme),
            eos = self.eos,
            end = self.end,
            interval = self.snapshot_interval,
        );
        scheme.configure(Scene::from_toml_str(&text, self.problem).map_err(|e| ProblemError(e.to_string()))?)
    }

    /// Runs every scheme and resolution: L1 errors over the wave region, their
    /// convergence orders, profiles (CSV and PNG) and an error-against-resolution
    /// plot. `extra` adds problem-specific metrics for each run.
    fn run(
        &self,
        context: &Context,
        mut extra: impl FnMut(&Row<'_>, &TubeRun, &mut Vec<Metric>),
    ) -> Result<Vec<Metric>, ProblemError> {
        let reference = "exact Riemann solution (Toro 2009)";
        let mut times = self.extra_times.clone();
        times.push(self.end);
        let mut metrics = Vec::new();
        let mut panels = Vec::new();
        let mut convergence = Vec::new();
        for scheme in &context.schemes {
            let name = scheme.name();
            let mut previous: Option<[f64; 3]> = None;
            let mut errors = Vec::new();
            for &resolution in &self.resolutions {
                let mut scene = self.scene(scheme, resolution)?;
                context.apply_time_steps(&mut scene);
                let label = format!("{name}_{resolution}");
                let run = run_tube(&scene, context, &label, &times)?;
                let row = Row { problem: self.problem, scheme: &name, resolution, cost: run.cost };
                let final_state = run.at(self.end);
                let l1 = l1_errors(final_state, &self.exact, self.end, 0.0, wave_region(&self.exact, self.end, 0.0));
                for (k, name) in ["l1_density", "l1_velocity", "l1_pressure"].iter().enumerate() {
                    metrics.push(Metric::info(&row, name, l1[k], reference));
                }
                if let Some(prev) = previous {
                    let density_order = order(prev[0], l1[0]);
                    metrics.push(match self.min_density_order {
                        Some((threshold, source)) => {
                            Metric::at_least(&row, "order_l1_density", density_order, threshold, source)
                        }
                        None => Metric::info(&row, "order_l1_density", density_order, reference),
                    });
                    metrics.push(Metric::info(&row, "order_l1_velocity", order(prev[1], l1[1]), reference));
                    metrics.push(Metric::info(&row, "order_l1_pressure", order(prev[2], l1[2]), reference));
                }
                previous = Some(l1);
                errors.push((resolution as f64, l1[0]));
                extra(&row, &run, &mut metrics);
                write_profile(context, &label, final_state, &self.exact, self.end, 0.0)?;
                if Some(&resolution) == self.resolutions.last() {
                    let title = format!("{}, {name} at {resolution}/unit length", self.problem);
                    panels.extend(profile_panels(&title, final_state, &self.exact, self.end, 0.0, self.plot_range));
                }
            }
            convergence.push(Series { label: name.clone(), points: errors, style: Style::Markers });
        }
        let plot_error = |e: plot::PlotError| ProblemError(e.to_string());
        plot::write_png(&context.out_dir.join("profiles.png"), &panels, 3).map_err(plot_error)?;
        let convergence_panel = Panel {
            title: format!("{}: L1 density error at t = {:.4}", self.problem, self.end),
            x_label: "particles per unit length (dense side)".to_string(),
            y_label: "L1(density)".to_string(),
            log_x: true,
            log_y: true,
            series: convergence,
        };
        plot::write_png(&context.out_dir.join("convergence.png"), &[convergence_panel], 1).map_err(plot_error)?;
        Ok(metrics)
    }
}

/// Sod (1978): rho, P = 1, 1 | 0.125, 0.1, gamma = 1.4, measured at t = 0.2 over
/// the wave region, and at t = 0.15 over |x| < 0.4 for the PySPH anchor. Periodic
/// in x too: the mirror interface at x = +-1 stays outside |x| < 0.5 until t = 0.2.
pub struct Sod;

/// PySPH's default 1D Sod run (examples/gas_dynamics/sod_shocktube.py: 320
/// particles on [-0.5, 0], dx_left = 1/640) has L1(density) = 2.4e-3 at t = 0.15
/// over |x| < 0.4 (measured on this machine; the issue's anchor). The matched
/// resolution is the same left spacing: 640 particles per unit length.
const PYSPH_SOD_L1_DENSITY: f64 = 2.4e-3;
const PYSPH_MATCHED_RESOLUTION: usize = 640;

impl Problem for Sod {
    fn name(&self) -> &'static str {
        "sod"
    }

    fn headline(&self) -> &'static str {
        "l1_density"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        let state = |density, pressure| State1D { density, velocity: 0.0, pressure };
        let exact =
            IdealGasRiemann::new(state(1.0, 1.0), state(0.125, 0.1), 1.4).map_err(|e| ProblemError(e.to_string()))?;
        let spec = TubeSpec {
            problem: "sod",
            left: "{ density = 1.0, pressure = 1.0 }".to_string(),
            right: "{ density = 0.125, pressure = 0.1 }".to_string(),
            eos: "kind = \"ideal_gas\"\ngamma = 1.4",
            // 34 dense and 12 light rows: spacing ratio 2.83 ~ sqrt(8), and the light
            // side's kernel support stays below half the slab height.
            dense_rows: 34,
            domain_x: [-1.0, 1.0],
            periodic_x: true,
            extent: None,
            end: 0.2,
            extra_times: vec![0.15],
            snapshot_interval: 0.05,
            exact: Exact::Ideal(exact),
            resolutions: match context.mode {
                Mode::Quick => vec![160, 320, 640],
                Mode::Full => vec![160, 320, 640, 1280],
            },
            min_density_order: Some((0.8, "issue target: order >= 0.8 between successive resolutions")),
            plot_range: [-0.5, 0.5],
        };
        let anchor_exact = Exact::Ideal(exact);
        spec.run(context, |row, run, metrics| {
            let l1 = l1_errors(run.at(0.15), &anchor_exact, 0.15, 0.0, [-0.4, 0.4])[0];
            let name = "l1_density_pysph_window";
            metrics.push(if row.resolution == PYSPH_MATCHED_RESOLUTION {
                let source = "PySPH default 1D Sod, same left spacing (1/640): 2.4e-3 at t = 0.15, |x| < 0.4";
                Metric::at_most(row, name, l1, PYSPH_SOD_L1_DENSITY, source)
            } else {
                Metric::info(row, name, l1, "exact Riemann solution (Toro 2009), t = 0.15, |x| < 0.4")
            });
        })
    }
}

/// An isothermal tube, c_s = 1, rho = 1 | 0.25 at rest (left rarefaction, right
/// shock), measured at t = 0.2.
pub struct IsothermalTube;

impl Problem for IsothermalTube {
    fn name(&self) -> &'static str {
        "isothermal_tube"
    }

    fn headline(&self) -> &'static str {
        "l1_density"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        let exact = IsothermalRiemann::new(1.0, 0.0, 0.25, 0.0, 1.0).map_err(|e| ProblemError(e.to_string()))?;
        let spec = TubeSpec {
            problem: "isothermal_tube",
            left: "{ density = 1.0 }".to_string(),
            right: "{ density = 0.25 }".to_string(),
            eos: "kind = \"isothermal\"\nsound_speed = 1.0",
            // 32 dense and 16 light rows: spacing ratio 2 = sqrt(4), equal masses.
            dense_rows: 32,
            domain_x: [-1.0, 1.0],
            periodic_x: true,
            extent: None,
            end: 0.2,
            extra_times: Vec::new(),
            snapshot_interval: 0.05,
            exact: Exact::Isothermal(exact),
            resolutions: match context.mode {
                Mode::Quick => vec![100, 200, 400],
                Mode::Full => vec![100, 200, 400, 800],
            },
            min_density_order: Some((0.8, "the issue's Sod target (order >= 0.8), applied to the isothermal tube")),
            plot_range: [-0.5, 0.5],
        };
        spec.run(context, |_, _, _| {})
    }
}

/// Colliding isothermal flows, rho = 1, u = +-M c_s, c_s = 1: two shocks move out
/// from x = 0 and leave gas at rest with rho* / rho = s^2, s = (M + sqrt(M^2 + 4)) / 2
/// (about M^2). Open in x. The problem is self-similar, so the end time is fixed
/// and the resolutions differ in how many upstream columns each shock has swept
/// by then: 5 at the coarsest Quick resolution, 10 at the coarsest Full one
/// (doubling with each resolution). Each stream is 2 M t + 16 spacings long, so
/// it still flows in at the end.
///
/// Post-shock density is the median over particles inside the exact shocked layer
/// |x| < S t, or over the 16 particles nearest x = 0 (one per row) where the layer
/// holds fewer: at Mach 100 it is thinner than a particle spacing until thousands
/// of columns have been swept.
pub struct CollidingFlows {
    pub mach: f64,
}

/// The issue's targets for the strong shocks.
const POST_SHOCK_DENSITY_TOLERANCE: f64 = 0.05;
const SHOCK_POSITION_TOLERANCE_H: f64 = 2.0;

impl Problem for CollidingFlows {
    fn name(&self) -> &'static str {
        if self.mach == 30.0 {
            "colliding_mach30"
        } else {
            "colliding_mach100"
        }
    }

    fn headline(&self) -> &'static str {
        "post_shock_density_relative_error"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        let m = self.mach;
        let exact = IsothermalRiemann::new(1.0, m, 1.0, -m, 1.0).map_err(|e| ProblemError(e.to_string()))?;
        let star = exact.star_density();
        let shock_speed = exact.waves().rightmost();
        let (resolutions, coarsest_columns) = match context.mode {
            Mode::Quick => (vec![25, 50, 100], 5.0),
            Mode::Full => (vec![50, 100, 200, 400], 10.0),
        };
        let end = coarsest_columns / (m * resolutions[0] as f64);
        let half_length = 2.0 * m * end + 16.0 / resolutions[0] as f64;
        let shock_x = shock_speed * end;
        let margin = 10.0 / resolutions[0] as f64;
        let spec = TubeSpec {
            problem: self.name(),
            left: format!("{{ density = 1.0, velocity = {m:?} }}"),
            right: format!("{{ density = 1.0, velocity = {:?} }}", -m),
            eos: "kind = \"isothermal\"\nsound_speed = 1.0",
            dense_rows: 16,
            domain_x: [-3.0, 3.0],
            periodic_x: false,
            extent: Some([-half_length, half_length]),
            end,
            extra_times: Vec::new(),
            snapshot_interval: end / 4.0,
            exact: Exact::Isothermal(exact),
            resolutions,
            min_density_order: None,
            plot_range: [-3.0 * shock_x - margin, 3.0 * shock_x + margin],
        };
        let reference = "exact isothermal Riemann solution; issue targets (5 %, 2 h, none)";
        spec.run(context, |row, run, metrics| {
            let samples = run.at(end);
            let mut inner: Vec<f64> = samples.iter().filter(|s| s.x.abs() < shock_x).map(|s| s.density).collect();
            if inner.len() < 16 {
                let mut nearest: Vec<&Sample> = samples.iter().collect();
                nearest.sort_by(|a, b| a.x.abs().total_cmp(&b.x.abs()));
                inner = nearest.iter().take(16).map(|s| s.density).collect();
            }
            inner.sort_by(f64::total_cmp);
            let median = inner.get(inner.len() / 2).copied().unwrap_or(f64::NAN);
            metrics.push(Metric::at_most(
                row,
                "post_shock_density_relative_error",
                (median / star - 1.0).abs(),
                POST_SHOCK_DENSITY_TOLERANCE,
                reference,
            ));
            let threshold = star.sqrt();
            let front = |sign: f64| {
                samples
                    .iter()
                    .filter(|s| s.density > threshold && s.x * sign > 0.0)
                    .max_by(|a, b| (a.x * sign).total_cmp(&(b.x * sign)))
                    .map(|s| (s.x * sign - shock_x).abs() / s.h)
                    .unwrap_or(f64::INFINITY)
            };
            let position_error = front(1.0).max(front(-1.0));
            metrics.push(Metric::at_most(
                row,
                "shock_position_error_in_h",
                position_error,
                SHOCK_POSITION_TOLERANCE_H,
                reference,
            ));
            let crossed = samples.iter().filter(|s| (s.x > 0.0) == s.from_left).count();
            metrics.push(Metric::at_most(row, "interpenetrating_particles", crossed as f64, 0.0, reference));
        })
    }
}
