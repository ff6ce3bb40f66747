//! Static-lattice velocity noise: Abel (2011, MNRAS 413, 271; arXiv:1003.0937), its test on an isobaric
//! uniform-density particle distribution, whose figure of total kinetic energy against time for 50^2
//! particles set at rest on a regular lattice the thesis reproduces as fig. 2.1 (SPH and rpSPH for several
//! neighbour numbers and viscosity parameters alpha).
//!
//! Set-up: 50 x 50 equal-mass particles on a square lattice in the periodic unit box, isothermal gas with
//! c_s = 1 and density 1 (so pressure is uniform), all at rest. The exact solution is rest forever. Every
//! run starts once from the exact lattice and once from a lattice displaced at random by up to ±0.5 % of the
//! spacing per axis (jitter 0.01 of the spacing, fixed seed, the same for both schemes): the noise a real
//! run starts from.
//!
//! Measured: the specific kinetic energy `sum 0.5 m v^2 / sum m` (in units of c_s^2) after every step, and
//! its peak over the run. On the exact lattice every pressure force cancels by symmetry, so any motion
//! starts from floating-point round-off; rpSPH's force vanishes term by term at uniform pressure (Abel 2011),
//! so it should stay at round-off, while standard SPH's square lattice is not a stable equilibrium of its
//! pair forces and its round-off noise may grow. On the perturbed lattice both schemes move; Abel reports
//! rpSPH's noise "several orders of magnitude" below SPH's (thesis sec. 2.1), and the ratio of the peaks
//! measures it.
//!
//! Choices: alpha = 1 is the Monaghan viscosity with beta = 2 alpha = 2 (the thesis standard); alpha = 0
//! is viscosity kind `none`, which has the same forces and time step as Monaghan with alpha = beta = 0 and
//! says plainly that the term is off. Neighbour bounds are N_av ± 30 % rounded (the default 32 within
//! 22–42). Quick runs N_av = 32 with alpha = 0 and 1 to t = 3 (three sound-crossing times of the box; SPH's
//! exact-lattice noise at N_av = 32 has grown to saturation by then); Full runs N_av = 20, 32, 48 with
//! alpha = 0 and 1 to t = 10, since at N_av = 48 without viscosity the growth from round-off to saturation
//! takes about 5 time units. A scheme configuration's own neighbour number (`+n<N>`) gives way to the
//! setting's N_av here; its kernel and formulation are kept.
//!
//! Metrics per scheme, lattice (exact or perturbed), N_av and alpha: `peak_specific_kinetic_energy` (a
//! threshold of 1e-20 for rpSPH on the exact lattice, information otherwise), and, when both schemes run,
//! `rpsph_to_sph_peak_ratio` (information). The metric name carries the setting in brackets, e.g.
//! `peak_specific_kinetic_energy[exact,n_av=32,alpha=1]`.
//!
//! Files: `ke_<scheme>_<lattice>_nav<N_av>_alpha<alpha>.csv` (time, specific_kinetic_energy) per run,
//! `kinetic_energy.png` (one panel per setting, log y axis: a row per lattice and N_av, a column per alpha),
//! and each run's output folder.

use crate::configuration::SchemeConfig;
use crate::csv;
use crate::metric::{Cost, Metric, Row};
use crate::plot::{write_png, Panel, Series, Style};
use crate::problem::{scheme_name, Context, Mode, Problem, ProblemError};
use feather::run::run_scene_observed;
use feather::scene::{Scene, SchemeChoice};

/// The static-lattice velocity-noise problem.
pub struct LatticeNoise;

const NAME: &str = "lattice_noise";

/// Random displacement of the perturbed lattice, as a fraction of the spacing.
const JITTER: f64 = 0.01;

/// Seed of the perturbed lattice.
const SEED: u64 = 2010;

/// Round-off level that rpSPH's specific kinetic energy must stay below on the exact lattice (issue target).
const ROUND_OFF: f64 = 1e-20;

/// Relative width of the accepted neighbour-count range around N_av.
const NEIGHBOUR_TOLERANCE: f64 = 0.3;

impl Problem for LatticeNoise {
    fn name(&self) -> &'static str {
        NAME
    }

    fn headline(&self) -> &'static str {
        "peak_specific_kinetic_energy[perturbed,n_av=32,alpha=1]"
    }

    fn run(&self, context: &Context) -> Result<Vec<Metric>, ProblemError> {
        run_plan(&Plan::for_mode(context.mode), context)
    }
}

/// What one mode runs.
#[derive(Debug, Clone)]
struct Plan {
    particles_across: usize,
    end: f64,
    neighbour_numbers: Vec<f64>,
    alphas: Vec<f64>,
}

impl Plan {
    fn for_mode(mode: Mode) -> Self {
        match mode {
            Mode::Quick => {
                Plan { particles_across: 50, end: 3.0, neighbour_numbers: vec![32.0], alphas: vec![0.0, 1.0] }
            }
            Mode::Full => Plan {
                particles_across: 50,
                end: 10.0,
                neighbour_numbers: vec![20.0, 32.0, 48.0],
                alphas: vec![0.0, 1.0],
            },
        }
    }
}

/// Where the particles start.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Start {
    Exact,
    Perturbed,
}

impl Start {
    fn name(self) -> &'static str {
        match self {
            Start::Exact => "exact",
            Start::Perturbed => "perturbed",
        }
    }

    fn jitter(self) -> f64 {
        match self {
            Start::Exact => 0.0,
            Start::Perturbed => JITTER,
        }
    }
}

/// One comparison of SPH and rpSPH: a starting lattice, a neighbour number and a viscosity.
#[derive(Debug, Clone, Copy)]
struct Setting {
    start: Start,
    n_av: f64,
    alpha: f64,
}

impl Setting {
    /// `exact,n_av=32,alpha=1`: the suffix of the metric names.
    fn label(&self) -> String {
        format!("{},n_av={},alpha={}", self.start.name(), self.n_av, self.alpha)
    }

    /// `sph_exact_nav32_alpha1`: names the run's folder and CSV file.
    fn case_name(&self, scheme: &SchemeConfig) -> String {
        format!("{}_{}_nav{}_alpha{}", scheme.without_neighbours(), self.start.name(), self.n_av, self.alpha)
    }

    /// The validated scene of this setting for `scheme`, whose neighbour number,
    /// if it sets one, gives way to the setting's.
    fn scene(&self, scheme: &SchemeConfig, plan: &Plan) -> Result<Scene, ProblemError> {
        let name = self.case_name(scheme);
        let viscosity = if self.alpha == 0.0 {
            "kind = \"none\"".to_string()
        } else {
            format!("kind = \"monaghan\"\nalpha = {:?}\nbeta = {:?}", self.alpha, 2.0 * self.alpha)
        };
        let n_min = ((1.0 - NEIGHBOUR_TOLERANCE) * self.n_av).round();
        let n_max = ((1.0 + NEIGHBOUR_TOLERANCE) * self.n_av).round();
        let text = format!(
            r#"name = "{NAME}_{name}"

[domain]
min = [0.0, 0.0]
max = [1.0, 1.0]
periodic = [true, true]

[initial_conditions]
kind = "lattice"
lattice = "square"
particles_across = {particles_across}
density = 1.0
jitter = {jitter:?}
seed = {SEED}

[hydro]
scheme = "{scheme}"

[viscosity]
{viscosity}

[eos]
kind = "isothermal"
sound_speed = 1.0

[smoothing]
n_av = {n_av:?}
n_min = {n_min}
n_max = {n_max}

[time]
end = {end:?}

[output]
snapshot_interval = {end:?}
"#,
            particles_across = plan.particles_across,
            jitter = self.start.jitter(),
            scheme = scheme_name(scheme.scheme),
            n_av = self.n_av,
            end = plan.end,
        );
        let scene = Scene::from_toml_str(&text, &name).map_err(|e| ProblemError(format!("{NAME}: bad scene: {e}")))?;
        scheme.without_neighbours().configure(scene)
    }
}

/// One finished run: the specific kinetic energy after every step, and what the run cost.
struct Curve {
    points: Vec<(f64, f64)>,
    cost: Cost,
}

impl Curve {
    fn peak(&self) -> f64 {
        self.points.iter().map(|&(_, e)| e).fold(0.0, f64::max)
    }
}

/// Runs the setting with `scheme` and writes its CSV file.
fn run_case(setting: &Setting, scheme: &SchemeConfig, plan: &Plan, context: &Context) -> Result<Curve, ProblemError> {
    let mut scene = setting.scene(scheme, plan)?;
    context.apply_time_steps(&mut scene);
    let name = setting.case_name(scheme);
    let options = context.run_options(&name);
    let mut points = Vec::new();
    let summary = run_scene_observed(&scene, &options, &mut |observation| {
        points.push((observation.time, specific_kinetic_energy(observation.particles)));
    })
    .map_err(|e| ProblemError(format!("{NAME}: {name}: {e}")))?;
    let rows: Vec<Vec<f64>> = points.iter().map(|&(t, e)| vec![t, e]).collect();
    csv::write(&context.out_dir.join(format!("ke_{name}.csv")), &["time", "specific_kinetic_energy"], &rows)?;
    let cost = Cost { wall_s: summary.wall_seconds, steps: summary.steps, particles: summary.particles };
    Ok(Curve { points, cost })
}

/// `sum 0.5 m v^2 / sum m`, summed in storage order.
fn specific_kinetic_energy(p: &feather::particles::Particles) -> f64 {
    let (kinetic, mass) =
        (0..p.len()).fold((0.0, 0.0), |(k, m), i| (k + 0.5 * p.mass[i] * p.velocity[i].norm_squared(), m + p.mass[i]));
    kinetic / mass
}

/// Runs every setting of the plan with the context's schemes, writes the CSV files and the figure, and
/// returns the metrics.
fn run_plan(plan: &Plan, context: &Context) -> Result<Vec<Metric>, ProblemError> {
    std::fs::create_dir_all(&context.out_dir)?;
    let mut metrics = Vec::new();
    let mut panels = Vec::new();
    for start in [Start::Exact, Start::Perturbed] {
        for &n_av in &plan.neighbour_numbers {
            for &alpha in &plan.alphas {
                let setting = Setting { start, n_av, alpha };
                let mut peaks = Vec::new();
                let mut series = Vec::new();
                for scheme in &context.schemes {
                    let curve = run_case(&setting, scheme, plan, context)?;
                    let name = scheme.name();
                    let row = Row { problem: NAME, scheme: &name, resolution: plan.particles_across, cost: curve.cost };
                    metrics.push(peak_metric(&row, &setting, scheme, curve.peak()));
                    peaks.push((*scheme, curve.peak(), curve.cost));
                    series.push(Series {
                        label: scheme_label(scheme),
                        points: curve.points,
                        style: match scheme.scheme {
                            SchemeChoice::Sph | SchemeChoice::Pesph => Style::Line,
                            SchemeChoice::Rpsph => Style::Dashed,
                        },
                    });
                }
                let find = |wanted| peaks.iter().find(|(s, _, _)| *s == SchemeConfig::plain(wanted));
                if let (Some(&(_, sph, sph_cost)), Some(&(_, rpsph, rpsph_cost))) =
                    (find(SchemeChoice::Sph), find(SchemeChoice::Rpsph))
                {
                    let cost = Cost {
                        wall_s: sph_cost.wall_s + rpsph_cost.wall_s,
                        steps: sph_cost.steps + rpsph_cost.steps,
                        particles: sph_cost.particles,
                    };
                    let row = Row { problem: NAME, scheme: "rpsph", resolution: plan.particles_across, cost };
                    metrics.push(Metric::info(
                        &row,
                        &format!("rpsph_to_sph_peak_ratio[{}]", setting.label()),
                        rpsph / sph,
                        "Abel 2011 (thesis sec. 2.1): rpSPH's lattice noise 'several orders of magnitude' below SPH's",
                    ));
                }
                panels.push(panel(&setting, series));
            }
        }
    }
    let figure = context.out_dir.join("kinetic_energy.png");
    write_png(&figure, &panels, plan.alphas.len())
        .map_err(|e| ProblemError(format!("{NAME}: cannot write {}: {e}", figure.display())))?;
    Ok(metrics)
}

/// The peak metric: a round-off threshold for rpSPH on the exact lattice, information otherwise.
fn peak_metric(row: &Row<'_>, setting: &Setting, scheme: &SchemeConfig, peak: f64) -> Metric {
    let metric = format!("peak_specific_kinetic_energy[{}]", setting.label());
    match (scheme.scheme, setting.start) {
        (SchemeChoice::Rpsph, Start::Exact) => Metric::at_most(
            row,
            &metric,
            peak,
            ROUND_OFF,
            "exact solution: rest; round-off (issue target; Abel 2011, zero force at uniform pressure)",
        ),
        (SchemeChoice::Sph | SchemeChoice::Pesph, Start::Exact) => Metric::info(
            row,
            &metric,
            peak,
            "exact solution: rest; Abel 2011 / thesis fig. 2.1: SPH's lattice noise from round-off",
        ),
        (_, Start::Perturbed) => Metric::info(
            row,
            &metric,
            peak,
            "Abel 2011 / thesis fig. 2.1: noise from a lattice displaced by 1 % of the spacing",
        ),
    }
}

/// "SPH" and "rpSPH" for the plain formulations, the configuration's name otherwise.
fn scheme_label(scheme: &SchemeConfig) -> String {
    match scheme.scheme {
        _ if !scheme.is_plain() => scheme.name(),
        SchemeChoice::Sph => "SPH".to_string(),
        SchemeChoice::Rpsph => "rpSPH".to_string(),
        SchemeChoice::Pesph => "PE-SPH".to_string(),
    }
}

/// Kinetic energy against time on a log axis. The exact zero at t = 0 (and any other) cannot be drawn on
/// it: the plot leaves zeros out, and the title says so.
fn panel(setting: &Setting, series: Vec<Series>) -> Panel {
    Panel {
        title: format!(
            "{} lattice, N_av = {}, alpha = {} (zeros not drawn)",
            setting.start.name(),
            setting.n_av,
            setting.alpha
        ),
        x_label: "time (box lengths / c_s)".to_string(),
        y_label: "specific kinetic energy / c_s^2".to_string(),
        log_x: false,
        log_y: true,
        series,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::problem::TimeSteps;

    /// A 20 x 20 lattice, N_av = 32 without viscosity, to t = 2: the metrics, files and the physics of the
    /// exact lattice (rpSPH at round-off, below SPH).
    #[test]
    fn tiny_lattice_runs_both_schemes() {
        let dir = tempfile::tempdir().expect("temporary directory");
        let context = Context {
            mode: Mode::Quick,
            schemes: vec![SchemeConfig::plain(SchemeChoice::Sph), SchemeConfig::plain(SchemeChoice::Rpsph)],
            out_dir: dir.path().to_path_buf(),
            time_steps: TimeSteps::default(),
            progress: false,
        };
        let plan = Plan { particles_across: 20, end: 2.0, neighbour_numbers: vec![32.0], alphas: vec![0.0] };
        let metrics = run_plan(&plan, &context).expect("the problem runs");
        let value = |scheme: &str, metric: &str| {
            metrics
                .iter()
                .find(|m| m.scheme == scheme && m.metric == metric)
                .unwrap_or_else(|| panic!("metric {metric} of {scheme}"))
                .value
        };
        let exact = "peak_specific_kinetic_energy[exact,n_av=32,alpha=0]";
        let perturbed = "peak_specific_kinetic_energy[perturbed,n_av=32,alpha=0]";
        for scheme in ["sph", "rpsph"] {
            assert!(value(scheme, perturbed) > 0.0, "{scheme} moves on the perturbed lattice");
        }
        let (sph, rpsph) = (value("sph", exact), value("rpsph", exact));
        assert!(rpsph.is_finite() && rpsph < sph, "rpSPH {rpsph:e} should stay below SPH {sph:e}");
        assert!(metrics.iter().filter(|m| m.metric.starts_with("rpsph_to_sph_peak_ratio")).count() == 2);
        assert!(metrics.iter().all(|m| m.resolution == 20 && m.particles == 400));
        for file in ["ke_sph_exact_nav32_alpha0.csv", "ke_rpsph_perturbed_nav32_alpha0.csv", "kinetic_energy.png"] {
            assert!(dir.path().join(file).is_file(), "{file} is written");
        }
    }
}
