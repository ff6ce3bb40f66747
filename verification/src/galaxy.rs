//! Galaxy runs with their analysis: [`run_galaxy`] runs a scene with the spiral
//! galaxy potential and, at every snapshot, computes the thesis's chapter 3
//! quantities in the pattern frame (`feather::analysis`): the surface-density map,
//! L/L0, the interarm-structure statistic, the shear across the arm, and the spur
//! spacing and pitch.
//!
//! Output folder:
//! - `run/`: the run's own output (scene, conserved quantities, snapshots);
//! - `map_NNNN.png`, `map_NNNN.npz`: the map (log colour scale, potential minima
//!   and the shear box drawn over it) and its values (`sigma`, shape (ny, nx), row 0
//!   at y_min; `extent` = [x_min, x_max, y_min, y_max] kpc; `time_myr`);
//! - `shear_NNNN.png` and `.csv`: velocity along the arm against distance from the minimum;
//! - `analysis.csv`: one row per snapshot (this file and the angular-momentum
//!   series are rewritten at every snapshot, so a killed run keeps them);
//! - `angular_momentum.csv`, `angular_momentum.png`: L/L0 at every step;
//! - `time_step.png`: the time-step criterion's global step against time, from
//!   the rows of `run/conserved.csv`, with the floor below which the run stops;
//! - `result.json`: the [`GalaxyResult`].

use crate::csv;
use crate::plot::{write_map_png, write_png, MapImage, Panel, Series, Style};
use feather::analysis::{
    angular_momentum, interarm_structure_of_map, minimum_curves, shear_profile, spur_pitch_of_map, spur_spacing_of_map,
    surface_density, MapGrid, PitchConfig, ShearBox, ShearProfile, SpacingConfig, StructureConfig, SurfaceDensityMap,
};
use feather::io::npz::NpzWriter;
use feather::particles::Particles;
use feather::potential::SpiralGalaxy;
use feather::run::{run_scene_observed, Observation, Observer, RunFailure, RunOptions};
use feather::scene::{PotentialChoice, Scene, ViscosityChoice};
use serde::Serialize;
use std::path::Path;

/// One Myr in time units, kpc/(km/s) (SPEC.md section 1).
pub const MYR: f64 = 1.02271e-3;

/// The thesis's comparison time (figs. 3.3–3.4, 3.13–3.14), Myr.
pub const COMPARISON_MYR: f64 = 74.8;

/// The analysis of one snapshot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SnapshotAnalysis {
    /// Snapshot number (0 at t = 0).
    pub index: usize,
    pub time_myr: f64,
    /// Total angular momentum over its value at t = 0.
    pub l_over_l0: f64,
    /// The interarm-structure statistic (`feather::analysis::interarm_structure`).
    pub interarm_variance: f64,
    /// Mean Sigma in the arm half over the interarm half.
    pub arm_contrast: f64,
    /// dv/dx across the arm in the shear box, (km/s)/kpc.
    pub shear_slope: f64,
    /// Particles in the shear box.
    pub shear_particles: usize,
    /// Dominant along-arm wavelength of the interarm density, pc.
    pub spur_spacing_pc: f64,
    /// Its spectral peak over the fitted red continuum (below ~5: noise).
    pub spur_spacing_peak_to_continuum: f64,
    /// Pitch of the interarm structure from the circular direction, degrees.
    pub spur_pitch_deg: f64,
    /// Coherence of that orientation (0 isotropic, 1 stripes).
    pub spur_pitch_coherence: f64,
}

/// Per-particle time steps at the end of the run, in powers of two of the global
/// step.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeStepHistogram {
    /// The global step `min_i dt_i` (capped by `dt_max`), kpc/(km/s).
    pub global_dt: f64,
    /// `counts[k]`: particles with `2^k dt <= dt_i < 2^(k+1) dt`.
    pub counts: Vec<u64>,
    /// Ideal saving of power-of-two block steps: `N / sum_i 2^(-k_i)`, the factor
    /// fewer particle updates per unit time (ignores the cost of synchronising and
    /// of inactive neighbours' density and forces).
    pub block_speedup: f64,
}

/// The global time step the criterion allowed over the whole run, sampled at the
/// rows of `run/conserved.csv`: shows whether it collapses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeStepHistory {
    /// Rows sampled.
    pub samples: usize,
    /// Smallest sampled step, kpc/(km/s), and when, Myr.
    pub smallest: f64,
    pub smallest_at_myr: f64,
    pub median: f64,
    /// The step over the last tenth of the run's rows, median.
    pub median_last_tenth: f64,
    /// The run stops if the step falls below this (`[time] dt_min`).
    pub floor: f64,
}

/// What [`run_galaxy`] reports; serialised to `result.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GalaxyResult {
    pub name: String,
    pub particles: usize,
    /// Steps from t = 0.
    pub steps: u64,
    /// Steps of this invocation (fewer than `steps` after a resume).
    pub steps_run: u64,
    /// Wall time of this invocation.
    pub wall_seconds: f64,
    /// Particle updates (force evaluations of one particle) of this invocation.
    pub particle_updates_run: u64,
    /// Those updates by time bin (index: bin; all in bin 0 with one global step).
    pub updates_by_bin_run: Vec<u64>,
    pub particle_steps_per_second: f64,
    pub snapshots: usize,
    /// The snapshot nearest 74.8 Myr.
    pub comparison: SnapshotAnalysis,
    /// The last snapshot (at the end time).
    pub end: SnapshotAnalysis,
    /// L at the end over L at t = 0.
    pub l_end_over_l0: f64,
    /// Per-particle time steps at the end.
    pub time_steps: TimeStepHistogram,
    /// The global time step over the run (`None` when `conserved.csv` has no
    /// `dt_criterion` column, as in runs by older versions).
    pub time_step_history: Option<TimeStepHistory>,
}

/// Why [`run_galaxy`] failed.
#[derive(Debug, thiserror::Error)]
pub enum GalaxyError {
    /// The run itself (bad resume, stopped on an error, output not written).
    #[error("run failed: {0}")]
    Run(#[from] RunFailure),
    /// The scene is not a galaxy, or the analysis could not be written.
    #[error("{0}")]
    Analysis(String),
}

impl From<String> for GalaxyError {
    fn from(message: String) -> Self {
        GalaxyError::Analysis(message)
    }
}

/// Runs a galaxy scene (it must use `PotentialChoice::SpiralGalaxy`) and analyses
/// every snapshot, writing the files listed in the module documentation to `out`.
/// With `resume`, an interrupted run in `out/run/` continues from its checkpoint
/// (`feather::run::run_scene_observed`); the snapshots before it are analysed
/// again from their files, and `angular_momentum.csv` then has one point per
/// snapshot over that stretch.
pub fn run_galaxy(scene: &Scene, out: &Path, progress: bool, resume: bool) -> Result<GalaxyResult, GalaxyError> {
    run_galaxy_observed(scene, out, progress, resume, &mut |_| {})
}

/// [`run_galaxy`], showing every state also to `also` (after the analysis has seen it).
pub fn run_galaxy_observed(
    scene: &Scene,
    out: &Path,
    progress: bool,
    resume: bool,
    also: Observer<'_>,
) -> Result<GalaxyResult, GalaxyError> {
    let PotentialChoice::SpiralGalaxy(parameters) = scene.potential else {
        return Err(format!("scene `{}` has no spiral galaxy potential", scene.name).into());
    };
    let galaxy = parameters.potential();
    std::fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let mut analysis = Analysis::new(scene, galaxy, out);
    let options = RunOptions { out: out.join("run"), progress, resume };
    let summary = run_scene_observed(scene, &options, &mut |o| {
        analysis.observe(o);
        also(o)
    })?;
    if let Some(error) = analysis.error.take() {
        return Err(error.into());
    }
    let time_step_history = write_time_step_history(&options.out, out, &scene.name, scene.time_stepping().dt_min)?;
    let rows = &analysis.rows;
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return Err("the run produced no snapshots".to_string().into());
    };
    let comparison = *rows
        .iter()
        .min_by(|a, b| (a.time_myr - COMPARISON_MYR).abs().total_cmp(&(b.time_myr - COMPARISON_MYR).abs()))
        .unwrap_or(first);
    let result = GalaxyResult {
        name: scene.name.clone(),
        particles: summary.particles,
        steps: summary.steps,
        steps_run: summary.steps_run,
        wall_seconds: summary.wall_seconds,
        particle_updates_run: summary.particle_updates,
        updates_by_bin_run: summary.updates_by_bin.clone(),
        particle_steps_per_second: summary.particle_steps_per_second(),
        snapshots: rows.len(),
        comparison,
        end: *last,
        l_end_over_l0: last.l_over_l0,
        time_steps: analysis.time_steps.clone().unwrap_or(TimeStepHistogram {
            global_dt: f64::NAN,
            counts: Vec::new(),
            block_speedup: f64::NAN,
        }),
        time_step_history,
    };
    let json = serde_json::to_string_pretty(&result).map_err(|e| format!("cannot serialise the result: {e}"))?;
    let path = out.join("result.json");
    std::fs::write(&path, json).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    Ok(result)
}

/// The state the observer keeps between steps.
struct Analysis<'a> {
    name: String,
    galaxy: SpiralGalaxy,
    out: &'a Path,
    grid: MapGrid,
    structure: StructureConfig,
    spacing: SpacingConfig,
    pitch: PitchConfig,
    shear_box: ShearBox,
    /// (C, C_a, alpha, beta, dt_max) of the time-step criterion.
    stepping: (f64, f64, f64, f64, Option<f64>),
    l0: Option<f64>,
    /// (time in Myr, L / L0) at every step.
    angular: Vec<(f64, f64)>,
    rows: Vec<SnapshotAnalysis>,
    colour_range: Option<(f64, f64)>,
    time_steps: Option<TimeStepHistogram>,
    error: Option<String>,
}

impl<'a> Analysis<'a> {
    fn new(scene: &Scene, galaxy: SpiralGalaxy, out: &'a Path) -> Self {
        let (alpha, beta) = match scene.viscosity {
            ViscosityChoice::Monaghan(m) => (m.alpha, m.beta),
            ViscosityChoice::None => (0.0, 0.0),
        };
        let grid = MapGrid::default();
        let structure = StructureConfig { grid, ..StructureConfig::default() };
        Self {
            name: scene.name.clone(),
            galaxy,
            out,
            grid,
            structure,
            spacing: SpacingConfig { structure, ..SpacingConfig::default() },
            pitch: PitchConfig { structure, ..PitchConfig::default() },
            shear_box: ShearBox::default(),
            stepping: (scene.time.courant, scene.time.acceleration_factor, alpha, beta, scene.time.dt_max),
            l0: None,
            angular: Vec::new(),
            rows: Vec::new(),
            colour_range: None,
            time_steps: None,
            error: None,
        }
    }

    fn observe(&mut self, o: &Observation<'_>) {
        if self.error.is_some() {
            return;
        }
        let l = angular_momentum(o.particles);
        let l0 = *self.l0.get_or_insert(l);
        self.angular.push((o.time / MYR, l / l0));
        if o.snapshot {
            if let Err(e) = self.snapshot(o.particles, o.time, l / l0) {
                self.error = Some(e);
            }
        }
    }

    fn snapshot(&mut self, particles: &Particles, time: f64, l_over_l0: f64) -> Result<(), String> {
        let index = self.rows.len();
        let g = &self.galaxy;
        let map = surface_density(particles, g, time, &self.grid);
        let structure = interarm_structure_of_map(&map, g, &self.structure);
        let spacing = spur_spacing_of_map(&map, g, &self.spacing);
        let pitch = spur_pitch_of_map(&map, g, &self.pitch);
        let shear = shear_profile(particles, g, time, &self.shear_box);
        let time_myr = time / MYR;
        self.rows.push(SnapshotAnalysis {
            index,
            time_myr,
            l_over_l0,
            interarm_variance: structure.variance,
            arm_contrast: structure.arm_contrast,
            shear_slope: shear.slope,
            shear_particles: shear.points.len(),
            spur_spacing_pc: spacing.wavelength_pc,
            spur_spacing_peak_to_continuum: spacing.peak_to_continuum,
            spur_pitch_deg: pitch.pitch_deg,
            spur_pitch_coherence: pitch.coherence,
        });
        // One colour scale for the whole run: two decades either side of the mean
        // surface density of the first map's analysis annulus (the initial disk).
        let range = *self.colour_range.get_or_insert_with(|| {
            let mean = annulus_mean(&map, self.structure.r_min, self.structure.r_max);
            if mean > 0.0 {
                (mean / 100.0, mean * 100.0)
            } else {
                (1e-4, 1.0)
            }
        });
        self.write_map(&map, &shear, index, time_myr, range)?;
        self.write_shear(&shear, index, time_myr)?;
        self.time_steps = Some(time_step_histogram(particles, self.stepping));
        self.write_series()
    }

    fn write_map(
        &self,
        map: &SurfaceDensityMap,
        shear: &ShearProfile,
        index: usize,
        time_myr: f64,
        range: (f64, f64),
    ) -> Result<(), String> {
        let g = &map.grid;
        let extent = [g.x_min, g.x_max, g.y_min, g.y_max];
        let image = MapImage {
            extent,
            length_unit: "kpc".to_string(),
            nx: g.nx,
            ny: g.ny,
            values: map.values.clone(),
            label: "surface density (disk mass / kpc^2)".to_string(),
            range: Some(range),
        };
        let mut overlays = minimum_curves(&self.galaxy, 0.3, 6.0, 400);
        overlays.push(box_outline(shear, &self.shear_box));
        let title = format!("{}: t = {time_myr:.1} Myr, pattern frame", self.name);
        let png = self.out.join(format!("map_{index:04}.png"));
        write_map_png(&png, &image, &overlays, &title).map_err(|e| format!("{}: {e}", png.display()))?;
        let npz = self.out.join(format!("map_{index:04}.npz"));
        let write = || -> std::io::Result<()> {
            let mut w = NpzWriter::create(&npz)?;
            w.add_f64("sigma", &[g.ny, g.nx], &map.values)?;
            w.add_f64("extent", &[4], &extent)?;
            w.add_f64("time_myr", &[], &[time_myr])?;
            w.finish()
        };
        write().map_err(|e| format!("cannot write {}: {e}", npz.display()))
    }

    fn write_shear(&self, shear: &ShearProfile, index: usize, time_myr: f64) -> Result<(), String> {
        let half = 0.5 * self.shear_box.width;
        let mut series =
            vec![Series { label: "particles".to_string(), points: shear.points.clone(), style: Style::Markers }];
        if shear.slope.is_finite() {
            series.push(Series {
                label: format!("least squares: {:.0} (km/s)/kpc", shear.slope),
                points: [-half, half].iter().map(|&x| (x, shear.intercept + shear.slope * x)).collect(),
                style: Style::Dashed,
            });
        }
        let panel = Panel {
            title: format!("Shear at R = {} kpc, t = {time_myr:.1} Myr", self.shear_box.radius),
            x_label: "distance from the potential minimum (kpc, downstream > 0)".to_string(),
            y_label: "velocity along the arm (km/s)".to_string(),
            log_x: false,
            log_y: false,
            series,
        };
        let data = self.out.join(format!("shear_{index:04}.csv"));
        let rows: Vec<Vec<f64>> = shear.points.iter().map(|&(x, v)| vec![x, v]).collect();
        crate::csv::write(&data, &["distance_kpc", "velocity_km_s"], &rows)
            .map_err(|e| format!("cannot write {}: {e}", data.display()))?;
        let path = self.out.join(format!("shear_{index:04}.png"));
        write_png(&path, &[panel], 1).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// `analysis.csv`, `angular_momentum.csv` and `angular_momentum.png`, rewritten
    /// at every snapshot so that a run that is killed keeps its analysis so far.
    fn write_series(&self) -> Result<(), String> {
        let rows: Vec<Vec<f64>> = self
            .rows
            .iter()
            .map(|r| {
                vec![
                    r.time_myr,
                    r.l_over_l0,
                    r.interarm_variance,
                    r.shear_slope,
                    r.spur_spacing_pc,
                    r.spur_pitch_deg,
                    r.arm_contrast,
                    r.shear_particles as f64,
                    r.spur_spacing_peak_to_continuum,
                    r.spur_pitch_coherence,
                ]
            })
            .collect();
        let header = [
            "time_myr",
            "l_over_l0",
            "interarm_variance",
            "shear_slope_km_s_kpc",
            "spur_spacing_pc",
            "spur_pitch_deg",
            "arm_contrast",
            "shear_particles",
            "spur_spacing_peak_to_continuum",
            "spur_pitch_coherence",
        ];
        let path = self.out.join("analysis.csv");
        csv::write(&path, &header, &rows).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let series: Vec<Vec<f64>> = self.angular.iter().map(|&(t, l)| vec![t, l]).collect();
        let path = self.out.join("angular_momentum.csv");
        csv::write(&path, &["time_myr", "l_over_l0"], &series)
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        let panel = Panel {
            title: format!("{}: total angular momentum", self.name),
            x_label: "time (Myr)".to_string(),
            y_label: "L / L0".to_string(),
            log_x: false,
            log_y: false,
            series: vec![Series { label: String::new(), points: self.angular.clone(), style: Style::Line }],
        };
        let path = self.out.join("angular_momentum.png");
        write_png(&path, &[panel], 1).map_err(|e| format!("{}: {e}", path.display()))
    }
}

/// Reads (time, dt_criterion) from `run_dir/conserved.csv`, plots the step
/// against time to `out/time_step.png` with the floor `dt_min`, and summarises
/// it. Rows without the column (written by an older version before a resume)
/// are left out; with none left, there is no history.
fn write_time_step_history(
    run_dir: &Path,
    out: &Path,
    name: &str,
    dt_min: f64,
) -> Result<Option<TimeStepHistory>, String> {
    let path = run_dir.join("conserved.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let column = |name: &str| {
        header.iter().position(|h| *h == name).ok_or_else(|| format!("{}: no `{name}` column", path.display()))
    };
    let time = column("time")?;
    let Ok(dt) = column("dt_criterion") else {
        return Ok(None);
    };
    let mut points = Vec::new();
    for (k, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() <= dt {
            continue;
        }
        let number = |i: usize| fields[i].parse::<f64>().ok();
        let (Some(t), Some(step)) = (number(time), number(dt)) else {
            return Err(format!("{} row {}: unreadable time or dt_criterion", path.display(), k + 2));
        };
        // Row 1 is t = 0, before any step (dt = 0).
        if step > 0.0 {
            points.push((t / MYR, step));
        }
    }
    let Some(&(smallest_at_myr, smallest)) = points.iter().min_by(|a, b| a.1.total_cmp(&b.1)) else {
        return Ok(None);
    };
    let median = |values: &[(f64, f64)]| {
        let mut v: Vec<f64> = values.iter().map(|p| p.1).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let history = TimeStepHistory {
        samples: points.len(),
        smallest,
        smallest_at_myr,
        median: median(&points),
        median_last_tenth: median(&points[points.len() - points.len().div_ceil(10)..]),
        floor: dt_min,
    };
    let (t_first, t_last) = (points[0].0, points[points.len() - 1].0);
    let panel = Panel {
        title: format!("{name}: global time step (criterion)"),
        x_label: "time (Myr)".to_string(),
        y_label: "dt (kpc / (km/s))".to_string(),
        log_x: false,
        log_y: true,
        series: vec![
            Series { label: "dt".to_string(), points, style: Style::Line },
            Series {
                label: "floor (run stops below)".to_string(),
                points: vec![(t_first, dt_min), (t_last, dt_min)],
                style: Style::Dashed,
            },
        ],
    };
    let path = out.join("time_step.png");
    write_png(&path, &[panel], 1).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Some(history))
}

/// Mean of the map over the pixels with `r_min <= R < r_max`.
fn annulus_mean(map: &SurfaceDensityMap, r_min: f64, r_max: f64) -> f64 {
    let g = &map.grid;
    let (mut sum, mut n) = (0.0, 0usize);
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            let r = g.centre(ix, iy).norm();
            if r >= r_min && r < r_max {
                sum += map.at(ix, iy);
                n += 1;
            }
        }
    }
    if n > 0 {
        sum / n as f64
    } else {
        0.0
    }
}

/// The shear box's outline, closed, in the pattern frame.
fn box_outline(shear: &ShearProfile, shear_box: &ShearBox) -> Vec<(f64, f64)> {
    let [cx, cy] = shear.centre;
    let [ax, ay] = shear.along;
    let (nx, ny) = (ay, -ax);
    let (l, w) = (0.5 * shear_box.length, 0.5 * shear_box.width);
    [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (1.0, 1.0)]
        .iter()
        .map(|&(a, b)| (cx + a * l * ax + b * w * nx, cy + a * l * ay + b * w * ny))
        .collect()
}

/// The distribution of the per-particle time-step criterion of SPEC.md section 5,
/// `dt_i = min(C h_i / (c_i + 1.2 (alpha c_i + beta max_mu_i)), C_a sqrt(h_i / |a_i|))`
/// (what `Simulation::time_step` minimises), in powers of two of the global step.
pub fn time_step_histogram(particles: &Particles, stepping: (f64, f64, f64, f64, Option<f64>)) -> TimeStepHistogram {
    let (courant, acceleration_factor, alpha, beta, dt_max) = stepping;
    let steps: Vec<f64> = (0..particles.len())
        .map(|i| {
            let (h, c) = (particles.h[i], particles.sound_speed[i]);
            let signal = courant * h / (c + 1.2 * (alpha * c + beta * particles.max_mu[i]));
            let accel = acceleration_factor * (h / particles.acceleration[i].norm()).sqrt();
            let dt = signal.min(accel);
            dt_max.map_or(dt, |cap| dt.min(cap))
        })
        .collect();
    let global_dt = steps.iter().copied().fold(f64::INFINITY, f64::min);
    if !(global_dt.is_finite() && global_dt > 0.0) {
        return TimeStepHistogram { global_dt, counts: Vec::new(), block_speedup: f64::NAN };
    }
    let mut counts = Vec::new();
    let mut work = 0.0;
    for dt in &steps {
        // 1e-9 absorbs round-off in ratios that are exact powers of two; level 40
        // (a factor 1e12) is beyond any useful block hierarchy.
        let k = (((dt / global_dt).log2() + 1e-9).floor().max(0.0) as usize).min(40);
        if counts.len() <= k {
            counts.resize(k + 1, 0);
        }
        counts[k] += 1;
        work += 0.5f64.powi(k as i32);
    }
    TimeStepHistogram { global_dt, counts, block_speedup: steps.len() as f64 / work }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn the_series_are_on_disk_after_each_snapshot() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/galaxy_standard.toml");
        let mut scene = Scene::from_file(&path).unwrap();
        let feather::scene::InitialConditions::Disk(disk) = &mut scene.initial_conditions else {
            panic!("the standard galaxy is a disk")
        };
        disk.particles = 500;
        let PotentialChoice::SpiralGalaxy(parameters) = scene.potential else { panic!("a galaxy scene") };
        let particles = feather::run::initial_particles(&scene);
        let dir = tempfile::tempdir().unwrap();
        let mut analysis = Analysis::new(&scene, parameters.potential(), dir.path());
        let rows = || std::fs::read_to_string(dir.path().join("analysis.csv")).map(|t| t.lines().count()).ok();
        for (step, snapshot, expected_rows) in [(0, true, Some(2)), (1, false, Some(2)), (2, true, Some(3))] {
            let time = step as f64 * 1e-4;
            analysis.observe(&Observation { particles: &particles, time, step, snapshot });
            assert!(analysis.error.is_none(), "{:?}", analysis.error);
            assert_eq!(rows(), expected_rows, "after step {step}");
        }
        let angular = std::fs::read_to_string(dir.path().join("angular_momentum.csv")).unwrap();
        assert_eq!(angular.lines().count(), 1 + 3, "every observed step up to the last snapshot");
    }

    #[test]
    fn time_step_levels() {
        let n = 4;
        let mut p = Particles::new(
            vec![Vector2::zeros(); n],
            vec![Vector2::zeros(); n],
            vec![1.0; n],
            vec![1.0; n],
            vec![0.0; n],
        );
        // Signal-speed steps C h / (2.2 c) (alpha = 1, beta = 0, h = 1, no acceleration):
        // the c = 16 particle sets the global step, the others have 16, 8 and 4 times
        // it (levels 4, 3, 2).
        p.sound_speed = vec![1.0, 2.0, 4.0, 16.0];
        let hist = time_step_histogram(&p, (0.3, 0.25, 1.0, 0.0, None));
        assert!((hist.global_dt - 0.3 / (16.0 * 2.2)).abs() < 1e-15);
        assert_eq!(hist.counts, vec![1, 0, 1, 1, 1]);
        // Work 1 + 1/4 + 1/8 + 1/16 = 1.4375 particle updates per global step instead of 4.
        assert!((hist.block_speedup - 4.0 / 1.4375).abs() < 1e-12);
    }
}
