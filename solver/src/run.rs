//! Runs a scene: builds the particles, picks the concrete scheme, viscosity and
//! equation-of-state types once (the compiler removes what a scene does not use),
//! steps to the end time, and writes the output folder as it goes.

use crate::diagnostics::Totals;
use crate::domain::Domain;
use crate::eos::{EquationOfState, IdealGas, Isothermal, IsothermalGas, LocallyIsothermal};
use crate::hydro::ForceModel;
use crate::ic::blast::SedovBlast;
use crate::ic::disk::Disk;
use crate::ic::lattice::Lattice;
use crate::ic::shear_layers::ShearLayers;
use crate::ic::shock_tube::{ShockTube, Side};
use crate::ic::vortex::GreshoVortex;
use crate::integrate::{RunError, Simulation};
use crate::io::output::{read_checkpoint, read_snapshot, RunOutput};
use crate::kernel::Kernel;
use crate::particles::Particles;
use crate::potential::{ExternalPotential, ScenePotential};
use crate::scene::{
    EosChoice, IdealGasParameters, InitialConditions, LatticeConditions, MonaghanParameters, PotentialChoice, Scene,
    SchemeChoice, SideConditions, ViscosityChoice,
};
use crate::scheme::{
    MonaghanViscosity, NoViscosity, PressureEnergySph, RelativePressureSph, Scheme, StandardSph, SwitchedViscosity,
    Viscosity, ViscositySwitches,
};
use indicatif::{ProgressBar, ProgressStyle};
use nalgebra::Vector2;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// How to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Show a progress bar on standard error; when standard error is not a
    /// terminal (a batch job's log), print one line per snapshot instead.
    pub progress: bool,
    /// Continue from `out/checkpoint.npz` when there is one (see [`run_scene_observed`]).
    pub resume: bool,
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub particles: usize,
    /// Steps from t = 0 (including those before a resume).
    pub steps: u64,
    /// Steps this invocation took (`steps` less the checkpoint's on a resume).
    pub steps_run: u64,
    /// Particle updates this invocation made: `particles x steps_run` with one
    /// global step, fewer with individual steps.
    pub particle_updates: u64,
    /// This invocation's particle updates by time bin (index: bin; all in bin 0
    /// with one global step).
    pub updates_by_bin: Vec<u64>,
    /// Wall time of this invocation.
    pub wall_seconds: f64,
    pub initial: Totals,
    pub last: Totals,
    /// Sum of m |v| at the start and end (scale for the momentum drift).
    pub momentum_scale: f64,
    /// Sum of m |r| |v| at the start and end (scale for the angular-momentum drift).
    pub angular_momentum_scale: f64,
    /// Whether any axis is periodic (angular momentum is then undefined).
    pub periodic: bool,
    /// Whether the internal energy was evolved (total energy then conserved).
    pub evolves_energy: bool,
    /// Whether the SPH terms ran (false: test particles).
    pub hydro: bool,
    pub out: PathBuf,
}

impl RunSummary {
    /// Particle updates per second of wall time.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particle_updates as f64 / self.wall_seconds
    }

    /// One paragraph for the terminal.
    pub fn paragraph(&self, threads: usize) -> String {
        let (a, b) = (&self.initial, &self.last);
        let relative = |change: f64, scale: f64| if scale > 0.0 { change / scale } else { change };
        let momentum = Vector2::new(b.momentum_x - a.momentum_x, b.momentum_y - a.momentum_y).norm();
        let angular = if self.periodic {
            "angular momentum is not defined in a periodic box".to_string()
        } else {
            format!(
                "angular momentum changed by {:.2e} (relative to sum m|r||v|)",
                relative(b.angular_momentum - a.angular_momentum, self.angular_momentum_scale)
            )
        };
        format!(
            "Ran {} particles for {} steps to t = {} in {:.2} s wall on {} thread{} ({:.3e} particle-steps/s). \
             Since t = {}: mass changed by {:.1e} (relative); total energy went from {:.6e} to {:.6e} \
             ({}); momentum changed by {:.2e} (relative to sum m|v|); {}. Output in {}.",
            self.particles,
            self.steps,
            b.time,
            self.wall_seconds,
            threads,
            if threads == 1 { "" } else { "s" },
            self.particle_steps_per_second(),
            a.time,
            relative(b.mass - a.mass, a.mass),
            a.total_energy,
            b.total_energy,
            if !self.hydro {
                format!(
                    "relative change {:.2e}; test particles: conserved only in a static potential",
                    relative(b.total_energy - a.total_energy, a.total_energy.abs())
                )
            } else if self.evolves_energy {
                format!("relative change {:.2e}", relative(b.total_energy - a.total_energy, a.total_energy.abs()))
            } else {
                "isothermal gas: viscous heating is radiated, so it is not conserved".to_string()
            },
            relative(momentum, self.momentum_scale),
            angular,
            self.out.display()
        )
    }
}

/// Why a run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunFailure {
    #[error("cannot write output: {0}")]
    Io(#[from] std::io::Error),
    #[error("{error}; last good state written to {}", last_good.display())]
    Stopped { error: RunError, last_good: PathBuf },
    #[error("cannot resume: {0}")]
    Resume(String),
}

/// The scene's initial particles.
pub fn initial_particles(scene: &Scene) -> Particles {
    match &scene.initial_conditions {
        InitialConditions::Lattice(LatticeConditions {
            lattice,
            particles_across,
            density,
            velocity,
            jitter,
            seed,
            pressure,
        }) => {
            let mut p =
                Lattice { kind: *lattice, nx: *particles_across, density: *density, jitter: *jitter, seed: *seed }
                    .build(scene.domain.min, scene.domain.max, scene.smoothing.n_av);
            p.velocity.fill(Vector2::new(velocity[0], velocity[1]));
            p.internal_energy.fill(scene.eos.internal_energy(*density, *pressure));
            p
        }
        InitialConditions::ShockTube(tube) => {
            let side = |s: &SideConditions| Side {
                density: s.density,
                velocity: s.velocity,
                internal_energy: scene.eos.internal_energy(s.density, s.pressure),
            };
            let d = &scene.domain;
            ShockTube {
                left: side(&tube.left),
                right: side(&tube.right),
                interface: tube.interface,
                extent: tube.extent.unwrap_or([d.min[0], d.max[0]]),
                resolution: tube.resolution,
            }
            .build([d.min[1], d.max[1]], scene.smoothing.n_av)
        }
        InitialConditions::Disk(disk) => {
            let galaxy = match scene.potential {
                PotentialChoice::SpiralGalaxy(g) => g.potential(),
                PotentialChoice::None => unreachable!("validated: a disk needs the galaxy potential"),
            };
            Disk {
                particles: disk.particles,
                radius: disk.radius,
                total_mass: disk.total_mass,
                placement: disk.placement,
                seed: disk.seed,
            }
            .build(&galaxy, scene.smoothing.n_av)
        }
        InitialConditions::ShearLayers(layers) => {
            let d = &scene.domain;
            ShearLayers {
                particles_across: layers.particles_across,
                outer: layers.outer,
                inner: layers.inner,
                transition_width: layers.transition_width,
                perturbation: layers.perturbation,
                mode: layers.mode,
            }
            .build(d.min, d.max, scene.smoothing.n_av, |rho| scene.eos.internal_energy(rho, layers.pressure))
        }
        InitialConditions::GreshoVortex(vortex) => {
            let d = &scene.domain;
            GreshoVortex { lattice: vortex.lattice, particles_across: vortex.particles_across }.build(
                d.min,
                d.max,
                scene.smoothing.n_av,
                |rho, p| scene.eos.internal_energy(rho, Some(p)),
            )
        }
        InitialConditions::SedovBlast(blast) => {
            let d = &scene.domain;
            SedovBlast {
                lattice: blast.lattice,
                particles_across: blast.particles_across,
                density: blast.density,
                pressure: blast.pressure,
                energy: blast.energy,
            }
            .build(d.min, d.max, scene.smoothing.n_av, |rho, p| scene.eos.internal_energy(rho, Some(p)))
        }
        InitialConditions::TestParticles(tp) => {
            let n = tp.positions.len();
            Particles::new(
                tp.positions.iter().map(|x| Vector2::new(x[0], x[1])).collect(),
                tp.velocities.iter().map(|v| Vector2::new(v[0], v[1])).collect(),
                vec![1.0; n],
                vec![0.0; n],
                vec![0.0; n],
            )
        }
    }
}

/// The state a run shows its observer: after set-up and after every step.
pub struct Observation<'a> {
    pub particles: &'a Particles,
    pub time: f64,
    pub step: u64,
    /// Whether a snapshot was written at this time.
    pub snapshot: bool,
}

/// Something that looks at a run as it goes (a verification problem's probe).
pub type Observer<'a> = &'a mut (dyn FnMut(&Observation<'_>) + Send);

/// Runs a validated scene to its end time.
pub fn run_scene(scene: &Scene, options: &RunOptions) -> Result<RunSummary, RunFailure> {
    run_scene_observed(scene, options, &mut |_| {})
}

/// Runs a validated scene, showing every state to `observer`.
///
/// With `options.resume` and a `checkpoint.npz` in `options.out`, the run continues
/// from it (bit for bit as if it had not stopped) instead of starting again; the
/// scene may differ from the interrupted one only in its end time, which may be
/// later. The observer is first shown the snapshots already written (read back
/// from their files; between them it misses the intermediate steps).
///
/// The run itself goes on a thread of the current rayon pool (at once if the
/// caller is on one), so that each of its parallel loops starts there instead
/// of waking a worker from outside and waiting for it: a substep of individual
/// time steps has dozens of short loops.
pub fn run_scene_observed(
    scene: &Scene,
    options: &RunOptions,
    observer: Observer<'_>,
) -> Result<RunSummary, RunFailure> {
    let kernel = scene.hydro.kernel;
    rayon::scope(|_| match scene.hydro.scheme {
        SchemeChoice::Sph => with_scheme(scene, options, observer, kernel, StandardSph),
        SchemeChoice::Rpsph => with_scheme(scene, options, observer, kernel, RelativePressureSph),
        SchemeChoice::Pesph => with_scheme(scene, options, observer, kernel, PressureEnergySph),
    })
}

fn with_scheme<K: Kernel, S: Scheme>(
    scene: &Scene,
    options: &RunOptions,
    observer: Observer<'_>,
    kernel: K,
    scheme: S,
) -> Result<RunSummary, RunFailure> {
    match scene.viscosity {
        ViscosityChoice::Monaghan(MonaghanParameters { alpha, beta, balsara: false, time_dependent: None }) => {
            with_viscosity(scene, options, observer, kernel, scheme, MonaghanViscosity { alpha, beta })
        }
        ViscosityChoice::Monaghan(MonaghanParameters { alpha, beta, balsara, time_dependent }) => {
            let switches = ViscositySwitches { balsara, time_dependent };
            let viscosity = SwitchedViscosity { viscosity: MonaghanViscosity { alpha, beta }, switches };
            with_viscosity(scene, options, observer, kernel, scheme, viscosity)
        }
        ViscosityChoice::None => with_viscosity(scene, options, observer, kernel, scheme, NoViscosity),
    }
}

fn with_viscosity<K: Kernel, S: Scheme, V: Viscosity>(
    scene: &Scene,
    options: &RunOptions,
    observer: Observer<'_>,
    kernel: K,
    scheme: S,
    viscosity: V,
) -> Result<RunSummary, RunFailure> {
    let potential = match scene.potential {
        PotentialChoice::None => ScenePotential::None,
        PotentialChoice::SpiralGalaxy(g) => ScenePotential::SpiralGalaxy(g.potential()),
    };
    with_potential(scene, options, observer, kernel, scheme, viscosity, potential)
}

fn with_potential<K: Kernel, S: Scheme, V: Viscosity>(
    scene: &Scene,
    options: &RunOptions,
    observer: Observer<'_>,
    kernel: K,
    scheme: S,
    viscosity: V,
    potential: ScenePotential,
) -> Result<RunSummary, RunFailure> {
    let conductivity = scene.conductivity;
    match scene.eos {
        EosChoice::Isothermal(p) => {
            let eos = IsothermalGas::Uniform(Isothermal { sound_speed: p.sound_speed() });
            drive(scene, options, observer, ForceModel { kernel, scheme, viscosity, eos, potential, conductivity })
        }
        EosChoice::LocallyIsothermal => {
            let eos = IsothermalGas::Local(LocallyIsothermal);
            drive(scene, options, observer, ForceModel { kernel, scheme, viscosity, eos, potential, conductivity })
        }
        EosChoice::IdealGas(IdealGasParameters { gamma }) => {
            let eos = IdealGas { gamma };
            drive(scene, options, observer, ForceModel { kernel, scheme, viscosity, eos, potential, conductivity })
        }
    }
}

/// Steps to the end time, landing exactly on every snapshot time (a step is
/// shortened to end on the next snapshot). With `[hydro] enabled = false` the
/// particles are test particles ([`Simulation::new_test_particles`]) at the fixed
/// step `time.dt_max`: choose the snapshot interval (and end time) as whole
/// multiples of it, so that landing on snapshots changes the step only by
/// round-off (the time is then set to the snapshot time exactly).
fn drive<K, S, V, E, P>(
    scene: &Scene,
    options: &RunOptions,
    observer: Observer<'_>,
    model: ForceModel<K, S, V, E, P>,
) -> Result<RunSummary, RunFailure>
where
    K: Kernel,
    S: Scheme,
    V: Viscosity,
    E: EquationOfState,
    P: ExternalPotential,
{
    let start = Instant::now();
    let checkpoint_path = options.out.join("checkpoint.npz");
    let resuming = options.resume && checkpoint_path.exists();
    let domain: Domain = scene.domain;
    let end = scene.time.end;
    let snapshot_interval = scene.output.snapshot_interval.unwrap_or(end);
    let diagnostics_interval = scene.output.diagnostics_interval.unwrap_or(end);
    let totals = |p: &Particles, potential: &P, time: f64| Totals::of(p, potential, time, E::EVOLVES_ENERGY);
    let unreadable = |e: std::io::Error| RunFailure::Resume(e.to_string());
    let (mut output, mut sim, initial, mut momentum_scale) = if resuming {
        check_resumable(&options.out, scene)?;
        let checkpoint = read_checkpoint(&checkpoint_path).map_err(unreadable)?;
        let first = read_snapshot(&options.out.join("snapshot_0000.npz")).map_err(unreadable)?.0;
        let (initial, scale) = (totals(&first, &model.potential, 0.0), momentum_scales(&first));
        for k in 0..checkpoint.snapshots.saturating_sub(1) {
            let path = options.out.join(format!("snapshot_{k:04}.npz"));
            let (particles, time, step) = read_snapshot(&path).map_err(unreadable)?;
            observer(&Observation { particles: &particles, time, step, snapshot: true });
        }
        let output = RunOutput::resume(
            &options.out,
            &scene.to_toml(),
            E::EVOLVES_ENERGY,
            checkpoint.step,
            checkpoint.snapshots,
        )?;
        let (time, step) = (checkpoint.time, checkpoint.step);
        let sim =
            Simulation::resume(checkpoint, domain, model, scene.smoothing, scene.time_stepping(), scene.hydro.enabled)
                .map_err(|error| RunFailure::Resume(format!("the checkpoint at t = {time} (step {step}): {error}")))?;
        (output, sim, initial, scale)
    } else {
        let mut output = RunOutput::create(&options.out, &scene.to_toml(), E::EVOLVES_ENERGY)?;
        let particles = initial_particles(scene);
        let initial_copy = particles.clone();
        let started = if scene.hydro.enabled {
            Simulation::new(particles, domain, model, scene.smoothing, scene.time_stepping(), 0.0)
        } else {
            Simulation::new_test_particles(particles, domain, model, scene.time_stepping(), 0.0)
        };
        let sim = match started {
            Ok(sim) => sim,
            Err(error) => return Err(stopped(&output, &initial_copy, 0.0, 0, error)),
        };
        drop(initial_copy);
        let initial = totals(&sim.particles, &sim.model.potential, 0.0);
        output.write_totals(&initial, 0, 0.0, 0.0)?;
        output.write_snapshot(&sim.particles, sim.time, 0)?;
        output.write_checkpoint(&sim.particles, sim.viscosity_factors(), sim.conduction(), sim.time, 0)?;
        let scale = momentum_scales(&sim.particles);
        (output, sim, initial, scale)
    };
    let steps_before = sim.steps;
    observer(&Observation { particles: &sim.particles, time: sim.time, step: sim.steps, snapshot: true });
    let mut snapshots_written = output.snapshots() as u64;
    let next_snapshot_time = |k: u64| (k as f64 * snapshot_interval).min(end);
    let mut next_diagnostics = (sim.time / diagnostics_interval).floor() * diagnostics_interval + diagnostics_interval;

    let bar = progress_bar(options.progress);
    let log_lines = options.progress && !std::io::stderr().is_terminal();
    let time_at_start = sim.time;
    let mut backup = sim.particles.clone();
    while sim.time < end {
        let step = sim.time_step();
        if let Err(error) = sim.check_time_step(&step) {
            return Err(stopped(&output, &sim.particles, sim.time, sim.steps, error));
        }
        let next_snapshot = next_snapshot_time(snapshots_written);
        let dt = step.dt.min(next_snapshot - sim.time);
        let (time_before, steps_before) = (sim.time, sim.steps);
        backup.clone_from(&sim.particles);
        if let Err(error) = sim.step(dt) {
            return Err(stopped(&output, &backup, time_before, steps_before, error));
        }
        let at_snapshot = next_snapshot - sim.time <= 1e-12 * end;
        if at_snapshot {
            sim.time = next_snapshot;
        }
        if sim.time >= next_diagnostics || sim.time >= end {
            output.write_totals(&totals(&sim.particles, &sim.model.potential, sim.time), sim.steps, dt, step.dt)?;
            next_diagnostics = (sim.time / diagnostics_interval).floor() * diagnostics_interval + diagnostics_interval;
        }
        if at_snapshot {
            output.write_snapshot(&sim.particles, sim.time, sim.steps)?;
            output.write_checkpoint(&sim.particles, sim.viscosity_factors(), sim.conduction(), sim.time, sim.steps)?;
            snapshots_written += 1;
            if log_lines {
                eprintln!("{}", progress_line(time_at_start, sim.time, end, sim.steps, start.elapsed().as_secs_f64()));
            }
        }
        observer(&Observation { particles: &sim.particles, time: sim.time, step: sim.steps, snapshot: at_snapshot });
        bar.set_position((1000.0 * sim.time / end) as u64);
        bar.set_message(format!("t = {:.4e}  step {}  dt = {:.3e}", sim.time, sim.steps, dt));
    }
    bar.finish_and_clear();
    let last = totals(&sim.particles, &sim.model.potential, sim.time);
    let final_scales = momentum_scales(&sim.particles);
    momentum_scale = (momentum_scale.0.max(final_scales.0), momentum_scale.1.max(final_scales.1));
    Ok(RunSummary {
        particles: sim.particles.len(),
        steps: sim.steps,
        steps_run: sim.steps - steps_before,
        particle_updates: sim.particle_updates,
        updates_by_bin: sim.updates_by_bin.clone(),
        wall_seconds: start.elapsed().as_secs_f64(),
        initial,
        last,
        momentum_scale: momentum_scale.0,
        angular_momentum_scale: momentum_scale.1,
        periodic: domain.periodic.iter().any(|&p| p),
        evolves_energy: E::EVOLVES_ENERGY,
        hydro: sim.hydro(),
        out: output.dir().to_path_buf(),
    })
}

/// Keys a resume may change: the end time, and what only checks or reports the
/// run (the time-step floor and the diagnostics cadence, whose defaults scale
/// with the end time). Anything else would change the trajectory.
const RESUMABLE_CHANGES: [&str; 3] = ["time.end", "time.dt_min", "output.diagnostics_interval"];

/// The bounds of a domain open on both axes, which a resume may widen: there they
/// only check that no particle is lost (the neighbour search spans the particles).
const OPEN_DOMAIN_BOUNDS: [&str; 2] = ["domain.min", "domain.max"];

/// Whether the run in `out` can continue as `scene`: the same scene but for the
/// [`RESUMABLE_CHANGES`] and a wider open domain, with an end no earlier than before.
fn check_resumable(out: &Path, scene: &Scene) -> Result<(), RunFailure> {
    let path = out.join("used_scene.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| RunFailure::Resume(format!("{}: {e}", path.display())))?;
    let parse = |text: &str| -> Result<Vec<(String, toml::Value)>, RunFailure> {
        let table = text.parse::<toml::Table>().map_err(|e| RunFailure::Resume(format!("{}: {e}", path.display())))?;
        let mut flat = Vec::new();
        flatten(&table, "", &mut flat);
        Ok(flat)
    };
    let (old, new) = (parse(&text)?, parse(&scene.to_toml())?);
    let value = |flat: &[(String, toml::Value)], key: &str| flat.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone());
    let mut keys: Vec<&String> = old.iter().chain(&new).map(|(k, _)| k).collect();
    keys.sort();
    keys.dedup();
    let bounds = |flat: &[(String, toml::Value)]| -> Option<[f64; 4]> {
        let open = value(flat, "domain.periodic")?.as_array()?.iter().all(|p| p.as_bool() == Some(false));
        let axis = |key: &str, k: usize| value(flat, key)?.as_array()?.get(k)?.as_float();
        let b = [axis("domain.min", 0)?, axis("domain.min", 1)?, axis("domain.max", 0)?, axis("domain.max", 1)?];
        open.then_some(b)
    };
    let widened = match (bounds(&old), bounds(&new)) {
        (Some(a), Some(b)) => b[0] <= a[0] && b[1] <= a[1] && b[2] >= a[2] && b[3] >= a[3],
        _ => false,
    };
    let may_change = |k: &str| RESUMABLE_CHANGES.contains(&k) || (widened && OPEN_DOMAIN_BOUNDS.contains(&k));
    let changed: Vec<&str> = keys
        .into_iter()
        .filter(|k| !may_change(k.as_str()) && value(&old, k) != value(&new, k))
        .map(String::as_str)
        .collect();
    if !changed.is_empty() {
        return Err(RunFailure::Resume(format!(
            "{} holds a run of a different scene: {} changed (a resume may change only [time] end, \
             and widen an open domain)",
            path.display(),
            changed.join(", ")
        )));
    }
    let end = |flat: &[(String, toml::Value)]| value(flat, "time.end").and_then(|v| v.as_float());
    match (end(&old), end(&new)) {
        (Some(a), Some(b)) if b < a => Err(RunFailure::Resume(format!(
            "the scene ends at {b}, before the interrupted run's end {a}; a resume may only extend a run"
        ))),
        _ => Ok(()),
    }
}

/// The leaves of a TOML table as (`a.b.c`, value).
fn flatten(table: &toml::Table, prefix: &str, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(t, &key, out),
            _ => out.push((key, v.clone())),
        }
    }
}

/// (sum m |v|, sum m |r| |v|).
fn momentum_scales(p: &Particles) -> (f64, f64) {
    (0..p.len()).fold((0.0, 0.0), |(a, b), i| {
        let mv = p.mass[i] * p.velocity[i].norm();
        (a + mv, b + mv * p.position[i].norm())
    })
}

fn stopped(output: &RunOutput, particles: &Particles, time: f64, step: u64, error: RunError) -> RunFailure {
    match output.write_last_good(particles, time, step) {
        Ok(last_good) => RunFailure::Stopped { error, last_good },
        Err(e) => RunFailure::Io(e),
    }
}

/// One progress line for a log: how far the run is, its step, and the wall time
/// of this invocation (which began at `time_at_start`) with a linear estimate of
/// what remains.
fn progress_line(time_at_start: f64, time: f64, end: f64, step: u64, elapsed: f64) -> String {
    let done = (time - time_at_start) / (end - time_at_start);
    let remaining = elapsed * (1.0 - done) / done;
    format!(
        "t = {time:.6e} of {end:.6e} ({:.1} %)  step {step}  elapsed {elapsed:.0} s  remaining ~{remaining:.0} s",
        100.0 * time / end
    )
}

fn progress_bar(show: bool) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(1000);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {percent:>3}%  {msg}  [{elapsed_precise} elapsed, ETA {eta}]")
            .expect("valid progress template"),
    );
    bar
}

/// Where a scene's output goes by default: `out/<scene name>`.
pub fn default_out_dir(scene: &Scene) -> PathBuf {
    Path::new("out").join(&scene.name)
}

#[cfg(test)]
mod tests {
    use super::progress_line;

    #[test]
    fn progress_line_estimates_the_rest_from_this_invocation_only() {
        // Resumed at a quarter of the run, now at five eighths: half of this
        // invocation's stretch is done, so what remains takes as long again.
        let line = progress_line(0.25, 0.625, 1.0, 4000, 120.0);
        assert_eq!(line, "t = 6.250000e-1 of 1.000000e0 (62.5 %)  step 4000  elapsed 120 s  remaining ~120 s");
    }
}
