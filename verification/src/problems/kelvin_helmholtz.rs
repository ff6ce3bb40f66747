//! Kelvin–Helmholtz growth rates against linear theory: the thesis's question of
//! whether SPH and rpSPH resolve the instability behind spiral-arm wiggles.
//!
//! Two problems share the code here:
//! - `kelvin_helmholtz`: the set-up of McNally, Lyra & Passy (2012, ApJS 201, 18,
//!   sec. 2): ideal gas gamma = 5/3 at P = 2.5 in the periodic unit box, density 1
//!   outside and 2 in the middle band, U = +-0.5, smooth transitions of width
//!   L = 0.025, seed v_y = 0.01 sin(4 pi x);
//! - `kh_isothermal`: the two-fluid isothermal set-up of the thesis's fig. 2.2
//!   (density contrast 2, each fluid at its own temperature in pressure balance,
//!   seeds 0.01 c_s and 0.1 c_s of the outer gas), as locally isothermal gas at
//!   P = 1 (outer c_s = 1) with U = +-0.5. The thesis's layers are sharp, which has
//!   no resolved linear growth rate (sigma grows with k without bound); the same
//!   L = 0.025 transitions as McNally et al. give one.
//!
//! Measured: the mode amplitude of McNally et al. (2012, eqs. 6–9) after every step,
//! with E_i = exp(-4 pi |y_i - 1/4|) for y_i < 1/2 and exp(-4 pi |(1 - y_i) - 1/4|)
//! otherwise, s = sum v_y,i V_i sin(4 pi x_i) E_i, c the same with cos,
//! d = sum V_i E_i, M = 2 sqrt((s/d)^2 + (c/d)^2) and V_i = m_i / rho_i; and the
//! growth rate sigma_fit, the least-squares slope of ln M against t over the linear
//! phase: from the first time M >= 1.5 M(0) to the last time before M first exceeds
//! 0.06 (the issue's window). The seed is not an eigenmode: M first falls (to
//! ~0.008 by t ~ 0.4) while the growing mode separates, so the window opens late
//! (t ~ 0.6); a run in which M never reaches 1.5 M(0) (constant alpha = 1 damps the
//! mode at low resolution) has no growth rate, and reports its peak M / M(0). The reference is sigma_lin of the same profile from
//! [`crate::linear_stability`] at k = 4 pi.
//!
//! Settings: each scheme with constant Monaghan viscosity (alpha = 1, beta = 2, the
//! thesis standard) and with the Balsara (1995) shear switch on it. Quick runs 32
//! and 64 particles across to t = 1.5 (M reaches 0.06 by t ~ 1.1); Full runs
//! 64, 128 and 256 to t = 2 with density maps at t = 1, 1.5 and 2 of the finest
//! resolution.
//!
//! Metrics per scheme, viscosity and resolution: `peak_amplitude_ratio[...]`, and
//! when a linear phase was fitted `growth_rate[...]`, `growth_rate_error[...]` =
//! |sigma_fit / sigma_lin - 1| and the window (information); per
//! resolution over all schemes and viscosities, `best_growth_rate_error` with the
//! issue's targets (<= 0.15 at 128 particles across, <= 0.05 at 256; information at
//! other resolutions) and `best_error_ratio`, the best error over the previous
//! resolution's (<= 1: "the error does not grow with resolution"); and the linear
//! theory's `linear_growth_rate[modes=M]` with its convergence in modes. For
//! McNally et al.'s set-up also `amplitude_error[...]` = max over t = 1 and 1.5 of
//! |M(t) / M_ref(t) - 1| against their 4096^2 reference run (fig. 4), and per
//! resolution `best_amplitude_error` with the modern-schemes issue's targets
//! (<= 0.10 at 128, <= 0.05 at 256).
//!
//! Files: `mode_<case>.csv` (time, amplitude) per run, `linear_convergence.csv`,
//! `mode_amplitude.png` (log M against t, one panel per scheme and viscosity, with
//! the linear-theory slope and the reference run's points),
//! `density_<case>_t<time>.png`, and each run's folder.

use crate::configuration::SchemeConfig;
use crate::csv;
use crate::linear_stability::{convergence, Gas, ShearFlow};
use crate::metric::{Cost, Metric, Row};
use crate::plot::{write_map_png, write_png, MapImage, Panel, Series, Style};
use crate::problem::{scheme_name, Context, Mode, Problem, ProblemError};
use crate::problems::viscosity::{ViscositySetting, BALSARA, MONAGHAN};
use feather::analysis::{surface_density_of_points, MapGrid};
use feather::ic::shear_layers::{Layer, ShearLayers};
use feather::particles::Particles;
use feather::run::{run_scene_observed, Observation};
use feather::scene::Scene;
use nalgebra::Vector2;
use std::f64::consts::PI;

/// The McNally et al. (2012) problem.
pub struct McNallyKh;

/// The thesis's two-fluid isothermal problem.
pub struct IsothermalKh;

/// Wavenumber of the seed mode, 4 pi (two wavelengths across the unit box).
const WAVENUMBER: f64 = 4.0 * PI;

/// Transition width L of McNally et al. (2012).
const TRANSITION_WIDTH: f64 = 0.025;

/// Upper end of the fitted linear phase (issue: 1.5 M(0) <= M <= 0.06).
const LINEAR_PHASE_END: f64 = 0.06;

/// Lower end of the fitted linear phase, in units of M(0).
const LINEAR_PHASE_START: f64 = 1.5;

/// Issue targets for the better scheme: |sigma_fit / sigma_lin - 1| at 128 and 256
/// particles across (published KH growth-rate checks use 10–15 %).
const TARGETS: [(usize, f64); 2] = [(128, 0.15), (256, 0.05)];

/// McNally et al. (2012) fig. 4, the reference run at 4096^2 (as the
/// modern-schemes issue reads it): (t, M).
const MCNALLY_REFERENCE_AMPLITUDE: [(f64, f64); 2] = [(1.0, 0.0475), (1.5, 0.148)];

/// Issue targets for `best_amplitude_error`, max_t |M(t) / M_ref(t) - 1| at the
/// reference times, at 128 and 256 particles across (a grid code, AthenaK, is
/// within 5.9 % at 128^2).
const AMPLITUDE_TARGETS: [(usize, f64); 2] = [(128, 0.10), (256, 0.05)];

/// Constant alpha = 1 viscosity damps the mode; the Balsara switch is the remedy to compare.
const VISCOSITIES: [ViscositySetting; 2] = [MONAGHAN, BALSARA];

/// Modes of the linear-theory convergence table; the last is the reference.
const LINEAR_MODES: [usize; 4] = [128, 256, 512, 1024];

impl Problem for McNallyKh {
    fn name(&self) -> &'static str {
        "kelvin_helmholtz"
    }

    fn headline(&self) -> &'static str {
        "growth_rate_error[balsara]"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        run_problem(&Setup::mcnally(), context)
    }
}

impl Problem for IsothermalKh {
    fn name(&self) -> &'static str {
        "kh_isothermal"
    }

    fn headline(&self) -> &'static str {
        "growth_rate_error[balsara]"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        run_problem(&Setup::isothermal(), context)
    }
}

/// The gas of one problem.
#[derive(Debug, Clone)]
struct Setup {
    name: &'static str,
    /// The `[eos]` section.
    eos: &'static str,
    pressure: f64,
    /// (density, velocity) outside and inside the middle band.
    outer: (f64, f64),
    inner: (f64, f64),
    /// Seed amplitudes; the growth rate is fitted for the first at every
    /// resolution, the others run at the finest for their maps and amplitude curves.
    seeds: Vec<f64>,
    gas: Gas,
    /// A published M(t) of the same set-up at these times, if any.
    reference_amplitude: &'static [(f64, f64)],
}

impl Setup {
    fn mcnally() -> Self {
        Setup {
            name: "kelvin_helmholtz",
            eos: "kind = \"ideal_gas\"\ngamma = 1.6666666666666667",
            pressure: 2.5,
            outer: (1.0, 0.5),
            inner: (2.0, -0.5),
            seeds: vec![0.01],
            gas: Gas::Adiabatic { gamma: 5.0 / 3.0 },
            reference_amplitude: &MCNALLY_REFERENCE_AMPLITUDE,
        }
    }

    fn isothermal() -> Self {
        Setup {
            name: "kh_isothermal",
            eos: "kind = \"locally_isothermal\"",
            pressure: 1.0,
            outer: (1.0, 0.5),
            inner: (2.0, -0.5),
            seeds: vec![0.01, 0.1],
            gas: Gas::Isothermal,
            reference_amplitude: &[],
        }
    }

    /// The profile as the linear-stability solver takes it.
    fn flow(&self) -> ShearFlow {
        let layers = ShearLayers {
            particles_across: 2,
            outer: Layer { density: self.outer.0, velocity: self.outer.1 },
            inner: Layer { density: self.inner.0, velocity: self.inner.1 },
            transition_width: TRANSITION_WIDTH,
            perturbation: 0.0,
            mode: 2,
        };
        ShearFlow::of_layers(layers, 1.0, self.pressure)
    }
}

/// What one mode runs.
#[derive(Debug, Clone)]
struct Plan {
    resolutions: Vec<usize>,
    end: f64,
    /// Times of the density maps (finest resolution only).
    map_times: Vec<f64>,
}

impl Plan {
    fn for_mode(mode: Mode) -> Self {
        match mode {
            Mode::Quick => Plan { resolutions: vec![32, 64], end: 1.5, map_times: vec![1.5] },
            Mode::Full => Plan { resolutions: vec![64, 128, 256], end: 2.0, map_times: vec![1.0, 1.5, 2.0] },
        }
    }
}

/// One run: scheme, viscosity, resolution and seed.
#[derive(Debug, Clone, Copy)]
struct Case {
    scheme: SchemeConfig,
    viscosity: ViscositySetting,
    resolution: usize,
    seed: f64,
}

impl Case {
    fn name(&self) -> String {
        format!("{}_{}_n{}_seed{}", self.scheme, self.viscosity.label, self.resolution, self.seed)
    }

    fn scene(&self, setup: &Setup, plan: &Plan) -> Result<Scene, ProblemError> {
        let pressure = format!("pressure = {:?}", setup.pressure);
        let text = format!(
            r#"name = "{problem}_{case}"

[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
periodic = [true, true]

[initial_conditions]
kind = "shear_layers"
particles_across = {resolution}
outer = {{ density = {rho_out:?}, velocity = {u_out:?} }}
inner = {{ density = {rho_in:?}, velocity = {u_in:?} }}
transition_width = {TRANSITION_WIDTH:?}
perturbation = {seed:?}
mode = 2
{pressure}

[hydro]
scheme = "{scheme}"

[viscosity]
{viscosity}

[eos]
{eos}

[time]
end = {end:?}

[output]
snapshot_interval = 0.5
"#,
            problem = setup.name,
            case = self.name(),
            resolution = self.resolution,
            rho_out = setup.outer.0,
            u_out = setup.outer.1,
            rho_in = setup.inner.0,
            u_in = setup.inner.1,
            seed = self.seed,
            scheme = scheme_name(self.scheme.scheme),
            viscosity = self.viscosity.toml,
            eos = setup.eos,
            end = plan.end,
        );
        let scene = Scene::from_toml_str(&text, &self.name())
            .map_err(|e| ProblemError(format!("{}: bad scene: {e}", setup.name)))?;
        self.scheme.configure(scene)
    }
}

/// A finished run: M(t) after every step, and its cost.
struct Growth {
    case: Case,
    amplitude: Vec<(f64, f64)>,
    cost: Cost,
}

/// The fitted growth rate and its window.
#[derive(Debug, Clone, Copy)]
struct Fit {
    sigma: f64,
    start: f64,
    end: f64,
}

/// Mode amplitude M of McNally et al. (2012, eqs. 6–9) for the unit box.
fn mode_amplitude(particles: &Particles) -> f64 {
    let (mut s, mut c, mut d) = (0.0, 0.0, 0.0);
    for i in 0..particles.len() {
        let x = particles.position[i];
        let volume = particles.mass[i] / particles.density[i];
        let weight = if x.y < 0.5 {
            (-4.0 * PI * (x.y - 0.25).abs()).exp()
        } else {
            (-4.0 * PI * ((1.0 - x.y) - 0.25).abs()).exp()
        };
        let v = particles.velocity[i].y * volume * weight;
        s += v * (WAVENUMBER * x.x).sin();
        c += v * (WAVENUMBER * x.x).cos();
        d += volume * weight;
    }
    2.0 * ((s / d).powi(2) + (c / d).powi(2)).sqrt()
}

/// max_k |M(t_k) / M_k - 1| over the `reference` points (t_k, M_k), with M
/// interpolated linearly between the samples around t_k; `None` with no
/// reference or when the run ended before a reference time.
fn amplitude_error(amplitude: &[(f64, f64)], reference: &[(f64, f64)]) -> Option<f64> {
    if reference.is_empty() {
        return None;
    }
    let mut worst: f64 = 0.0;
    for &(t, reference_m) in reference {
        let after = amplitude.iter().position(|&(ta, _)| ta >= t)?;
        let (t1, m1) = amplitude[after];
        let m = match after.checked_sub(1).map(|k| amplitude[k]) {
            Some((t0, m0)) if t1 > t => m0 + (m1 - m0) * (t - t0) / (t1 - t0),
            _ => m1,
        };
        worst = worst.max((m / reference_m - 1.0).abs());
    }
    Some(worst)
}

/// Least-squares slope of ln M over the linear phase (see the module docs); `None`
/// when fewer than 5 samples lie in it.
fn fit_growth(amplitude: &[(f64, f64)]) -> Option<Fit> {
    let m0 = amplitude.first()?.1;
    let first = amplitude.iter().position(|&(_, m)| m >= LINEAR_PHASE_START * m0)?;
    let last =
        amplitude[first..].iter().position(|&(_, m)| m > LINEAR_PHASE_END).map_or(amplitude.len(), |k| first + k);
    let window = &amplitude[first..last];
    if window.len() < 5 {
        return None;
    }
    let n = window.len() as f64;
    let (mean_t, mean_y) = window.iter().fold((0.0, 0.0), |(a, b), &(t, m)| (a + t / n, b + m.ln() / n));
    let (mut num, mut den) = (0.0, 0.0);
    for &(t, m) in window {
        num += (t - mean_t) * (m.ln() - mean_y);
        den += (t - mean_t) * (t - mean_t);
    }
    Some(Fit { sigma: num / den, start: window[0].0, end: window[window.len() - 1].0 })
}

/// Density map of the unit box by kernel interpolation, with the particles' periodic
/// images near the edges so the map is right up to the boundary.
fn density_map(particles: &Particles, pixels: usize) -> MapImage {
    let (mut position, mut mass, mut h) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..particles.len() {
        let x = particles.position[i];
        let reach = 2.0 * particles.h[i];
        for sx in [-1.0, 0.0, 1.0] {
            for sy in [-1.0, 0.0, 1.0] {
                let image = x + Vector2::new(sx, sy);
                if image.x > -reach && image.x < 1.0 + reach && image.y > -reach && image.y < 1.0 + reach {
                    position.push(image);
                    mass.push(particles.mass[i]);
                    h.push(particles.h[i]);
                }
            }
        }
    }
    let grid = MapGrid { x_min: 0.0, x_max: 1.0, y_min: 0.0, y_max: 1.0, nx: pixels, ny: pixels };
    let map = surface_density_of_points(&position, &mass, &h, &grid);
    MapImage {
        extent: [0.0, 1.0, 0.0, 1.0],
        length_unit: String::new(),
        nx: pixels,
        ny: pixels,
        values: (0..pixels * pixels).map(|k| map.at(k % pixels, k / pixels)).collect(),
        label: "density".to_string(),
        range: Some((0.8, 2.4)),
    }
}

/// Runs one case, recording M(t) and writing the density maps at `map_times`.
fn run_case(
    case: Case,
    setup: &Setup,
    plan: &Plan,
    map_times: &[f64],
    context: &Context,
) -> Result<Growth, ProblemError> {
    let mut scene = case.scene(setup, plan)?;
    context.apply_time_steps(&mut scene);
    let name = case.name();
    let options = context.run_options(&name);
    let mut amplitude = Vec::new();
    let mut maps = Vec::new();
    let summary = run_scene_observed(&scene, &options, &mut |o: &Observation<'_>| {
        amplitude.push((o.time, mode_amplitude(o.particles)));
        if o.snapshot && map_times.iter().any(|&t| (t - o.time).abs() < 1e-9) {
            maps.push((o.time, density_map(o.particles, 256)));
        }
    })
    .map_err(|e| ProblemError(format!("{}: {name}: {e}", setup.name)))?;
    let rows: Vec<Vec<f64>> = amplitude.iter().map(|&(t, m)| vec![t, m]).collect();
    csv::write(&context.out_dir.join(format!("mode_{name}.csv")), &["time", "amplitude"], &rows)?;
    for (time, map) in &maps {
        let title =
            format!("{}: {} {} N = {}^2, t = {time}", setup.name, case.scheme, case.viscosity.label, case.resolution);
        write_map_png(&context.out_dir.join(format!("density_{name}_t{time}.png")), map, &[], &title)
            .map_err(|e| ProblemError(format!("{}: {e}", setup.name)))?;
    }
    let cost = Cost { wall_s: summary.wall_seconds, steps: summary.steps, particles: summary.particles };
    Ok(Growth { case, amplitude, cost })
}

/// The linear-theory growth rate at k = 4 pi and its convergence table.
fn linear_theory(setup: &Setup, context: &Context) -> Result<Vec<(usize, f64)>, ProblemError> {
    let table = convergence(&setup.flow(), setup.gas, WAVENUMBER, &LINEAR_MODES)
        .map_err(|e| ProblemError(format!("{}: linear theory: {e}", setup.name)))?;
    let rows: Vec<Vec<f64>> = table.iter().map(|&(m, s)| vec![m as f64, s]).collect();
    csv::write(&context.out_dir.join("linear_convergence.csv"), &["modes", "growth_rate"], &rows)?;
    Ok(table)
}

fn run_problem(setup: &Setup, context: &Context) -> Result<Vec<Metric>, ProblemError> {
    let plan = Plan::for_mode(context.mode);
    let table = linear_theory(setup, context)?;
    let sigma_lin = table.last().expect("modes listed").1;
    let mut metrics = Vec::new();
    for &(modes, sigma) in &table {
        let row = Row { problem: setup.name, scheme: "linear", resolution: modes, cost: Cost::default() };
        metrics.push(Metric::info(
            &row,
            &format!("linear_growth_rate[modes={modes}]"),
            sigma,
            "Fourier collocation in y, linearised Euler equations",
        ));
    }
    let finest = *plan.resolutions.last().expect("resolutions listed");
    let mut runs = Vec::new();
    for &scheme in &context.schemes {
        for &viscosity in &VISCOSITIES {
            for &resolution in &plan.resolutions {
                // The fitted seed runs at every resolution, the others at the finest only.
                let seeds = if resolution == finest { &setup.seeds[..] } else { &setup.seeds[..1] };
                for &seed in seeds {
                    let case = Case { scheme, viscosity, resolution, seed };
                    let map_times = if resolution == finest { plan.map_times.as_slice() } else { &[] };
                    runs.push(run_case(case, setup, &plan, map_times, context)?);
                }
            }
        }
    }
    let fitted_seed = setup.seeds[0];
    let fitted: Vec<(&Growth, Option<Fit>)> =
        runs.iter().filter(|g| g.case.seed == fitted_seed).map(|g| (g, fit_growth(&g.amplitude))).collect();
    let reference = format!(
        "linear theory sigma = {sigma_lin:.4} at k = 4 pi ({} modes); McNally et al. 2012 window",
        LINEAR_MODES[LINEAR_MODES.len() - 1]
    );
    for (growth, fit) in &fitted {
        let case = growth.case;
        let scheme = case.scheme.name();
        let row = Row { problem: setup.name, scheme: &scheme, resolution: case.resolution, cost: growth.cost };
        let label = case.viscosity.label;
        let m0 = growth.amplitude[0].1;
        let peak = growth.amplitude.iter().map(|&(_, m)| m).fold(0.0, f64::max);
        metrics.push(Metric::info(
            &row,
            &format!("peak_amplitude_ratio[{label}]"),
            peak / m0,
            "max M / M(0) over the run",
        ));
        if let Some(f) = fit {
            metrics.push(Metric::info(&row, &format!("growth_rate[{label}]"), f.sigma, &reference));
            metrics.push(Metric::info(
                &row,
                &format!("growth_rate_error[{label}]"),
                (f.sigma / sigma_lin - 1.0).abs(),
                &reference,
            ));
            metrics.push(Metric::info(
                &row,
                &format!("fit_window_start[{label}]"),
                f.start,
                "first t with M >= 1.5 M(0)",
            ));
            metrics.push(Metric::info(&row, &format!("fit_window_end[{label}]"), f.end, "last t before M > 0.06"));
        }
    }
    let amplitude_source = "McNally et al. 2012 fig. 4, 4096^2: M(1.0) = 0.0475, M(1.5) = 0.148";
    let amplitude_errors: Vec<(&Growth, f64)> = fitted
        .iter()
        .filter_map(|(g, _)| amplitude_error(&g.amplitude, setup.reference_amplitude).map(|e| (*g, e)))
        .collect();
    for &(growth, error) in &amplitude_errors {
        let case = growth.case;
        let scheme = case.scheme.name();
        let row = Row { problem: setup.name, scheme: &scheme, resolution: case.resolution, cost: growth.cost };
        let metric = format!("amplitude_error[{}]", case.viscosity.label);
        metrics.push(Metric::info(&row, &metric, error, amplitude_source));
    }
    for &resolution in &plan.resolutions {
        let best =
            amplitude_errors.iter().filter(|(g, _)| g.case.resolution == resolution).min_by(|a, b| a.1.total_cmp(&b.1));
        let Some(&(growth, error)) = best else { continue };
        let row = Row { problem: setup.name, scheme: "best", resolution, cost: growth.cost };
        let source = format!(
            "{amplitude_source} (best: {} {}); issue target for the modern configuration",
            growth.case.scheme, growth.case.viscosity.label
        );
        metrics.push(targeted(&row, "best_amplitude_error", error, &AMPLITUDE_TARGETS, &source));
    }
    let mut previous_best: Option<f64> = None;
    for &resolution in &plan.resolutions {
        let best = fitted
            .iter()
            .filter(|(g, _)| g.case.resolution == resolution)
            .filter_map(|(g, fit)| fit.map(|f| ((f.sigma / sigma_lin - 1.0).abs(), g)))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let Some((error, growth)) = best else {
            return Err(ProblemError(format!("{}: no run at {resolution} across reached a linear phase", setup.name)));
        };
        let row = Row { problem: setup.name, scheme: "best", resolution, cost: growth.cost };
        let source = format!(
            "{} (best: {} {}); issue target for the better scheme",
            reference, growth.case.scheme, growth.case.viscosity.label
        );
        metrics.push(targeted(&row, "best_growth_rate_error", error, &TARGETS, &source));
        if let Some(previous) = previous_best {
            metrics.push(Metric::at_most(
                &row,
                "best_error_ratio",
                error / previous,
                1.0,
                "issue: the error does not grow with resolution",
            ));
        }
        previous_best = Some(error);
    }
    write_amplitude_plot(setup, context, &runs, sigma_lin)?;
    Ok(metrics)
}

/// `value` held to the target of its resolution in `targets`, or information
/// at a resolution without one.
fn targeted(row: &Row<'_>, metric: &str, value: f64, targets: &[(usize, f64)], source: &str) -> Metric {
    match targets.iter().find(|(r, _)| *r == row.resolution) {
        Some(&(_, target)) => Metric::at_most(row, metric, value, target, source),
        None => Metric::info(row, metric, value, source),
    }
}

/// `mode_amplitude.png`: log M against t per scheme and viscosity, with the
/// linear-theory slope through the finest run's amplitude at the start of its window.
fn write_amplitude_plot(setup: &Setup, context: &Context, runs: &[Growth], sigma_lin: f64) -> Result<(), ProblemError> {
    let mut panels = Vec::new();
    for &scheme in &context.schemes {
        for &viscosity in &VISCOSITIES {
            let group: Vec<&Growth> =
                runs.iter().filter(|g| g.case.scheme == scheme && g.case.viscosity == viscosity).collect();
            let mut series: Vec<Series> = group
                .iter()
                .map(|g| Series {
                    label: format!("N = {}^2, seed {}", g.case.resolution, g.case.seed),
                    points: g.amplitude.clone(),
                    style: Style::Line,
                })
                .collect();
            let finest = group.iter().filter(|g| g.case.seed == setup.seeds[0]).max_by_key(|g| g.case.resolution);
            if let Some(fit) = finest.and_then(|g| fit_growth(&g.amplitude)) {
                let m_start =
                    finest.and_then(|g| g.amplitude.iter().find(|(t, _)| *t >= fit.start)).map_or(f64::NAN, |p| p.1);
                let line = (0..=40)
                    .map(|k| fit.start - 0.3 + k as f64 * 0.03)
                    .map(|t| (t, m_start * (sigma_lin * (t - fit.start)).exp()))
                    .collect();
                series.push(Series {
                    label: format!("linear theory, sigma = {sigma_lin:.3}"),
                    points: line,
                    style: Style::Dashed,
                });
            }
            if !setup.reference_amplitude.is_empty() {
                series.push(Series {
                    label: "McNally et al. 2012, 4096^2".to_string(),
                    points: setup.reference_amplitude.to_vec(),
                    style: Style::Markers,
                });
            }
            panels.push(Panel {
                title: format!("{}: {scheme} {}", setup.name, viscosity.label),
                x_label: "t".to_string(),
                y_label: "mode amplitude M".to_string(),
                log_x: false,
                log_y: true,
                series,
            });
        }
    }
    write_png(&context.out_dir.join("mode_amplitude.png"), &panels, 2)
        .map_err(|e| ProblemError(format!("{}: {e}", setup.name)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fit recovers the rate of an exact exponential and keeps to the window.
    #[test]
    fn fit_recovers_an_exponential_inside_the_window() {
        let curve: Vec<(f64, f64)> = (0..200).map(|k| k as f64 * 0.01).map(|t| (t, 0.01 * (2.5 * t).exp())).collect();
        let fit = fit_growth(&curve).unwrap();
        assert!((fit.sigma - 2.5).abs() < 1e-12);
        assert!((0.01 * (2.5 * fit.start).exp()) >= 0.015 && 0.01 * (2.5 * fit.end).exp() <= 0.06);
    }

    /// The amplitude error interpolates between samples, takes the worst
    /// reference time, and has no value for a run that stops short of one.
    #[test]
    fn amplitude_error_interpolates_and_takes_the_worst_time() {
        let curve = [(0.0, 0.01), (0.9, 0.04), (1.1, 0.06), (1.5, 0.16)];
        let error = amplitude_error(&curve, &MCNALLY_REFERENCE_AMPLITUDE).unwrap();
        let at_one = (0.05 / 0.0475 - 1.0_f64).abs();
        let at_one_and_a_half = (0.16 / 0.148 - 1.0_f64).abs();
        assert!((error - at_one.max(at_one_and_a_half)).abs() < 1e-12, "{error}");
        assert_eq!(amplitude_error(&curve[..3], &MCNALLY_REFERENCE_AMPLITUDE), None);
        assert_eq!(amplitude_error(&curve, &[]), None);
    }
}
