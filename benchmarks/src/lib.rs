//! Workloads shared by the criterion benches (`benches/kernels.rs`) and the
//! instruction-count workload (`examples/workload.rs`): a uniform periodic box
//! with ~32 neighbours per particle, and a galaxy disk after some spiral
//! evolution, with its wide range of smoothing lengths.

use feather::active::Active;
use feather::domain::Domain;
use feather::eos::{IdealGas, Isothermal};
use feather::hydro::{compute_density, compute_forces, ForceModel};
use feather::ic::lattice::{Lattice, LatticeKind};
use feather::integrate::{Simulation, TimeStepping};
use feather::kernel::{Kernel, SceneKernel};
use feather::neighbours::{NeighbourGrid, NeighbourLists};
use feather::particles::Particles;
use feather::potential::{NoPotential, SpiralGalaxy};
use feather::run::{run_scene_observed, RunOptions};
use feather::scene::Scene;
use feather::scheme::{
    MonaghanViscosity, RelativePressureSph, Scheme, StandardSph, SwitchedViscosity, TimeDependentViscosity,
    ViscositySwitches,
};
use feather::smoothing::{SmoothingKind, SmoothingRule};
use std::path::Path;

/// The thesis-standard viscosity.
pub const VISCOSITY: MonaghanViscosity = MonaghanViscosity { alpha: 1.0, beta: 2.0 };

/// About `n` particles on a hexagonal lattice in the periodic unit box, displaced
/// at random by up to 15 % of the spacing, moving at random below the sound
/// speed (so the viscosity is active), with h for 32 neighbours.
pub fn uniform_box(n: usize) -> (Particles, Domain) {
    let across = (n as f64).sqrt().round() as usize;
    let lattice = Lattice { kind: LatticeKind::Hexagonal, nx: across, density: 1.0, jitter: 0.3, seed: 11 };
    let mut particles = lattice.build([0.0, 0.0], [1.0, 1.0], 32.0);
    for (i, v) in particles.velocity.iter_mut().enumerate() {
        let phase = i as f64 * 0.618_033_988_749_895;
        *v = nalgebra::Vector2::new((phase * 12.9898).sin(), (phase * 78.233).cos()) * 0.1;
    }
    (particles, Domain::periodic_box([0.0, 0.0], [1.0, 1.0]))
}

/// The uniform box's force model with `kernel` and `scheme`: isothermal c_s = 1,
/// Monaghan viscosity, no potential.
pub fn box_model<S: Scheme>(
    kernel: SceneKernel,
    scheme: S,
) -> ForceModel<SceneKernel, S, MonaghanViscosity, Isothermal, NoPotential> {
    ForceModel {
        kernel,
        scheme,
        viscosity: VISCOSITY,
        eos: Isothermal { sound_speed: 1.0 },
        potential: NoPotential,
        conductivity: None,
    }
}

/// A simulation of the uniform box with `kernel` and `scheme`, isothermal c_s = 1.
pub fn box_simulation<S: Scheme>(
    n: usize,
    kernel: SceneKernel,
    scheme: S,
) -> Simulation<SceneKernel, S, MonaghanViscosity, Isothermal, NoPotential> {
    let (particles, domain) = uniform_box(n);
    Simulation::new(
        particles,
        domain,
        box_model(kernel, scheme),
        SmoothingRule::default(),
        TimeStepping::default(),
        0.0,
    )
    .expect("the benchmark box is a valid initial state")
}

/// The uniform box under the `modern` configuration (feather-verify's
/// `configuration::MODERN`): the Wendland C4 kernel, h from the density for
/// N_av = 56 with the grad-h terms, and the time-dependent viscosity
/// coefficient on the thesis-standard viscosity; isothermal c_s = 1.
pub fn modern_box_simulation(
    n: usize,
) -> Simulation<SceneKernel, StandardSph, SwitchedViscosity<MonaghanViscosity>, Isothermal, NoPotential> {
    let (particles, domain) = uniform_box(n);
    let viscosity = SwitchedViscosity {
        viscosity: VISCOSITY,
        switches: ViscositySwitches { balsara: false, time_dependent: Some(TimeDependentViscosity::default()) },
    };
    let model = ForceModel {
        kernel: SceneKernel::WendlandC4,
        scheme: StandardSph,
        viscosity,
        eos: Isothermal { sound_speed: 1.0 },
        potential: NoPotential,
        conductivity: None,
    };
    let smoothing = SmoothingRule { rule: SmoothingKind::Density, n_av: 56.0, n_min: 39, n_max: 74 };
    Simulation::new(particles, domain, model, smoothing, TimeStepping::default(), 0.0)
        .expect("the benchmark box is a valid initial state")
}

/// The box of the scaling measurements (`examples/scaling.rs`): about `n`
/// particles on a square lattice in the periodic unit box, jittered by 1e-3 of
/// the spacing, at rest, ideal gas (gamma = 5/3) with c_s = 1, standard SPH
/// with the thesis-standard viscosity and h for 32 neighbours.
pub fn scaling_simulation(n: usize) -> Simulation<SceneKernel, StandardSph, MonaghanViscosity, IdealGas, NoPotential> {
    let across = (n as f64).sqrt().round() as usize;
    let lattice = Lattice { kind: LatticeKind::Square, nx: across, density: 1.0, jitter: 1e-3, seed: 7 };
    let mut particles = lattice.build([0.0, 0.0], [1.0, 1.0], 32.0);
    let gamma = 5.0 / 3.0;
    particles.internal_energy.fill(1.0 / (gamma * (gamma - 1.0)));
    let model = ForceModel {
        kernel: SceneKernel::CubicSpline,
        scheme: StandardSph,
        viscosity: VISCOSITY,
        eos: IdealGas { gamma },
        potential: NoPotential,
        conductivity: None,
    };
    let domain = Domain::periodic_box([0.0, 0.0], [1.0, 1.0]);
    Simulation::new(particles, domain, model, SmoothingRule::default(), TimeStepping::default(), 0.0)
        .expect("the scaling box is a valid initial state")
}

/// Steps of [`measure_scaling`] left out of its timing (caches, allocations,
/// the first re-sorts).
pub const SCALING_WARM_STEPS: usize = 5;

/// One point of the scaling measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScalingPoint {
    pub particles: usize,
    pub timed_steps: usize,
    /// Wall time per particle-step of the timed steps.
    pub us_per_particle_step: f64,
    /// Peak resident memory of the process ([`peak_resident_bytes`]) at the end.
    pub peak_bytes: u64,
}

/// Sets up [`scaling_simulation`] with about `n` particles and takes `steps`
/// global steps on the current thread pool, timing steps
/// `SCALING_WARM_STEPS + 1..=steps` (as differencing a `steps`-step and a
/// 5-step run would). The peak memory is the process's, so one measurement
/// per process.
pub fn measure_scaling(n: usize, steps: usize) -> ScalingPoint {
    assert!(steps > SCALING_WARM_STEPS, "the scaling measurement needs more than {SCALING_WARM_STEPS} steps");
    let mut sim = scaling_simulation(n);
    let mut seconds = 0.0;
    for step in 0..steps {
        let dt = sim.time_step().dt;
        let start = std::time::Instant::now();
        sim.step(dt).expect("the scaling box steps");
        if step >= SCALING_WARM_STEPS {
            seconds += start.elapsed().as_secs_f64();
        }
    }
    let particles = sim.particles.len();
    let timed_steps = steps - SCALING_WARM_STEPS;
    ScalingPoint {
        particles,
        timed_steps,
        us_per_particle_step: seconds * 1e6 / (timed_steps * particles) as f64,
        peak_bytes: peak_resident_bytes(),
    }
}

/// The peak resident memory of this process so far (`VmHWM` of
/// /proc/self/status), in bytes; 0 where it is not available.
pub fn peak_resident_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|line| line.strip_prefix("VmHWM:"))
        .and_then(|rest| rest.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(0, |kib| kib * 1024)
}

/// The neighbour search of every step: grid build and pair lists; returns the pair count.
pub fn neighbour_search(
    grid: &mut NeighbourGrid,
    lists: &mut NeighbourLists,
    particles: &Particles,
    domain: &Domain,
) -> usize {
    grid.build(&particles.position, &particles.h, SceneKernel::SUPPORT, domain);
    lists.build(grid, &particles.position, &particles.h, SceneKernel::SUPPORT);
    lists.total_pairs()
}

/// The median wall time per particle of one hot loop on the uniform box.
#[derive(Debug, Clone, PartialEq)]
pub struct KernelTiming {
    /// `neighbour_search`, `density`, `force` or `kdk_step`.
    pub kernel: &'static str,
    /// `sph`, `rpsph`, or `-` where the scheme does not enter.
    pub scheme: &'static str,
    pub particles: usize,
    pub repeats: usize,
    pub ns_per_particle: f64,
}

/// Times the loops the criterion benches measure (`benches/kernels.rs`) on the
/// uniform box of about `n` particles: the median of `repeats` calls each, after
/// one call to warm the caches. A summary for reports; criterion's statistics
/// are in the benches.
pub fn time_kernels(n: usize, repeats: usize) -> Vec<KernelTiming> {
    let mut sim = box_simulation(n, SceneKernel::CubicSpline, StandardSph);
    let particles_len = sim.particles.len();
    let timing = |kernel, scheme, f: &mut dyn FnMut()| {
        f();
        let mut seconds: Vec<f64> = (0..repeats.max(1))
            .map(|_| {
                let start = std::time::Instant::now();
                f();
                start.elapsed().as_secs_f64()
            })
            .collect();
        seconds.sort_by(f64::total_cmp);
        let median = seconds[seconds.len() / 2];
        KernelTiming {
            kernel,
            scheme,
            particles: particles_len,
            repeats: seconds.len(),
            ns_per_particle: median * 1e9 / particles_len as f64,
        }
    };
    let (mut grid, mut lists) = (NeighbourGrid::default(), NeighbourLists::default());
    let mut particles = sim.particles.clone();
    let velocity = sim.particles.velocity.clone();
    let mut reciprocals = feather::hydro::PairReciprocals::default();
    let (sph, rpsph) =
        (box_model(SceneKernel::CubicSpline, StandardSph), box_model(SceneKernel::CubicSpline, RelativePressureSph));
    let mut timings = vec![
        timing("neighbour_search", "-", &mut || {
            neighbour_search(&mut grid, &mut lists, &sim.particles, &sim.domain);
        }),
        timing("density", "-", &mut || {
            compute_density(&mut particles, sim.lists(), SceneKernel::CubicSpline, false, Active::All)
        }),
        timing("force", "sph", &mut || {
            compute_forces(
                &mut particles,
                &velocity,
                &[],
                &[],
                &[],
                &mut reciprocals,
                sim.lists(),
                &sim.domain,
                &sph,
                false,
                0.0,
                Active::All,
            )
        }),
        timing("force", "rpsph", &mut || {
            compute_forces(
                &mut particles,
                &velocity,
                &[],
                &[],
                &[],
                &mut reciprocals,
                sim.lists(),
                &sim.domain,
                &rpsph,
                false,
                0.0,
                Active::All,
            )
        }),
    ];
    let dt = sim.time_step().dt;
    timings.push(timing("kdk_step", "sph", &mut || sim.step(dt).expect("the benchmark box steps")));
    timings
}

/// The galaxy disk of `scenes/galaxy_standard.toml` with `n` particles after
/// `myr` Myr of spiral evolution (run on the spot; a minute at N = 5e4).
pub fn evolved_disk(n: usize, myr: f64) -> (Particles, Domain, SpiralGalaxy, f64) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/galaxy_standard.toml");
    let mut scene = Scene::from_file(&path).expect("standard galaxy scene");
    if let feather::scene::InitialConditions::Disk(d) = &mut scene.initial_conditions {
        d.particles = n;
    }
    scene.time.end = myr * 1.022_71e-3;
    scene.output.snapshot_interval = Some(scene.time.end);
    let scene = Scene::from_toml_str(&scene.to_toml(), "benchmark disk").expect("valid scene");
    let galaxy = match scene.potential {
        feather::scene::PotentialChoice::SpiralGalaxy(g) => g.potential(),
        feather::scene::PotentialChoice::None => unreachable!("the standard scene has the galaxy potential"),
    };
    let out = std::env::temp_dir().join(format!("feather-bench-disk-{n}"));
    let mut last = None;
    run_scene_observed(&scene, &RunOptions { out, progress: false, resume: false }, &mut |o| {
        if o.time >= scene.time.end {
            last = Some(o.particles.clone());
        }
    })
    .expect("benchmark disk runs");
    (last.expect("final state observed"), scene.domain, galaxy, scene.time.end)
}

/// The density sum of `feather::hydro::compute_density` in single precision
/// (positions relative to the box origin, 2D cubic spline of Monaghan 1992 in the
/// branch-free form of `feather::kernel::CubicSpline2D`), to
/// measure what f32 would gain in the density loop; f64 stays the solver's type.
/// `lists` are the f64 run's own lists, so both loops sum the same pairs; this
/// one computes the separations in f32, where the f64 loop reads the r_ij^2
/// stored with the lists.
pub fn density_f32(
    position: &[[f32; 2]],
    mass: &[f32],
    h: &[f32],
    lists: &feather::neighbours::NeighbourLists,
    box_size: f32,
) -> Vec<f32> {
    use rayon::prelude::*;
    const SIGMA: f32 = 10.0 / (7.0 * std::f32::consts::PI);
    let half = 0.5 * box_size;
    (0..position.len())
        .into_par_iter()
        .map(|i| {
            let inv_h = 1.0 / h[i];
            let norm = SIGMA * inv_h * inv_h;
            let [xi, yi] = position[i];
            let mut sum = 0.0f32;
            for &j in lists.own(i) {
                let [xj, yj] = position[j as usize];
                let min_image = |d: f32| {
                    if d > half {
                        d - box_size
                    } else if d < -half {
                        d + box_size
                    } else {
                        d
                    }
                };
                let (dx, dy) = (min_image(xi - xj), min_image(yi - yj));
                let q = (dx * dx + dy * dy).sqrt() * inv_h;
                let (outer, inner) = ((2.0 - q).max(0.0), (1.0 - q).max(0.0));
                let w = 0.25 * outer * outer * outer - inner * inner * inner;
                sum += mass[j as usize] * norm * w;
            }
            sum
        })
        .collect()
}
