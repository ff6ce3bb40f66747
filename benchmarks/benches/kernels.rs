//! Criterion benches of the hot loops: neighbour search (grid build and pair
//! lists), density, force (SPH and rpSPH with Monaghan viscosity) and one whole
//! step (standard SPH, and the `modern` configuration for its cost ratio), at N = 1e4, 1e5 and 1e6 in a uniform periodic box (~32 neighbours), and
//! at N = 5e4 on a galaxy disk after 15 Myr of spiral evolution. Throughput is in
//! particles, so criterion prints particles per second. `density/cubic_spline_f32`
//! is the density loop in single precision, a measured option only (f64 stays
//! the solver's type); its largest relative density difference is printed.
//!
//! `FEATHER_BENCH_SIZES=10000,100000` limits the box sizes (default all three).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use feather::active::Active;
use feather::eos::Isothermal;
use feather::hydro::{compute_density, compute_forces, ForceModel};
use feather::integrate::{Simulation, TimeStepping};
use feather::kernel::SceneKernel;
use feather::neighbours::{NeighbourGrid, NeighbourLists};
use feather::scheme::{RelativePressureSph, StandardSph};
use feather::smoothing::SmoothingRule;
use feather_benchmarks::{
    box_model, box_simulation, density_f32, evolved_disk, modern_box_simulation, neighbour_search, VISCOSITY,
};
use std::time::Duration;

fn sizes() -> Vec<usize> {
    std::env::var("FEATHER_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![10_000, 100_000, 1_000_000])
}

fn group_settings<'a>(
    c: &'a mut Criterion,
    name: &str,
    n: usize,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut group = c.benchmark_group(name);
    group.throughput(Throughput::Elements(n as u64));
    if n >= 100_000 {
        group.sample_size(10).measurement_time(Duration::from_secs(20));
    }
    group
}

/// Grid build and pair lists, as every step does them.
fn bench_neighbour_search(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    id: BenchmarkId,
    particles: &feather::particles::Particles,
    domain: &feather::domain::Domain,
) {
    let mut grid = NeighbourGrid::default();
    let mut lists = NeighbourLists::default();
    group.bench_function(id, |b| b.iter(|| neighbour_search(&mut grid, &mut lists, particles, domain)));
}

fn uniform_box(c: &mut Criterion) {
    for n in sizes() {
        let mut sim = box_simulation(n, SceneKernel::CubicSpline, StandardSph);
        let n = sim.particles.len();
        {
            let mut group = group_settings(c, "neighbours", n);
            bench_neighbour_search(&mut group, BenchmarkId::new("grid_and_pairs", n), &sim.particles, &sim.domain);
        }
        let mut particles = sim.particles.clone();
        {
            let mut group = group_settings(c, "density", n);
            group.bench_function(BenchmarkId::new("cubic_spline", n), |b| {
                b.iter(|| compute_density(&mut particles, sim.lists(), SceneKernel::CubicSpline, false, Active::All))
            });
            let position: Vec<[f32; 2]> = particles.position.iter().map(|p| [p.x as f32, p.y as f32]).collect();
            let mass: Vec<f32> = particles.mass.iter().map(|&m| m as f32).collect();
            let h: Vec<f32> = particles.h.iter().map(|&h| h as f32).collect();
            let single = density_f32(&position, &mass, &h, sim.lists(), 1.0);
            let worst =
                single.iter().zip(&particles.density).map(|(&s, &d)| (f64::from(s) - d).abs() / d).fold(0.0, f64::max);
            eprintln!("density f32 vs f64 at N = {n}: largest relative difference {worst:.2e}");
            group.bench_function(BenchmarkId::new("cubic_spline_f32", n), |b| {
                b.iter(|| density_f32(&position, &mass, &h, sim.lists(), 1.0))
            });
        }
        {
            let mut group = group_settings(c, "force", n);
            let velocity = sim.particles.velocity.clone();
            let mut reciprocals = feather::hydro::PairReciprocals::default();
            let (sph, rpsph) = (
                box_model(SceneKernel::CubicSpline, StandardSph),
                box_model(SceneKernel::CubicSpline, RelativePressureSph),
            );
            group.bench_function(BenchmarkId::new("sph_monaghan", n), |b| {
                b.iter(|| {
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
                })
            });
            group.bench_function(BenchmarkId::new("rpsph_monaghan", n), |b| {
                b.iter(|| {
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
                })
            });
        }
        {
            let mut group = group_settings(c, "step", n);
            let dt = sim.time_step().dt;
            group.bench_function(BenchmarkId::new("sph_kdk", n), |b| b.iter(|| sim.step(dt).expect("step")));
            let mut modern = modern_box_simulation(n);
            let dt = modern.time_step().dt;
            group.bench_function(BenchmarkId::new("modern_kdk", n), |b| b.iter(|| modern.step(dt).expect("step")));
        }
    }
}

fn galaxy_disk(c: &mut Criterion) {
    let (particles, domain, galaxy, time) = evolved_disk(50_000, 15.0);
    let n = particles.len();
    let model = ForceModel {
        kernel: SceneKernel::CubicSpline,
        scheme: StandardSph,
        viscosity: VISCOSITY,
        eos: Isothermal { sound_speed: feather::eos::sound_speed_of_temperature(25_000.0) },
        potential: galaxy,
        conductivity: None,
    };
    let mut sim = Simulation::new(particles, domain, model, SmoothingRule::default(), TimeStepping::default(), time)
        .expect("evolved disk is a valid state");
    let mut group = group_settings(c, "galaxy_disk", n);
    bench_neighbour_search(&mut group, BenchmarkId::new("grid_and_pairs", n), &sim.particles, &sim.domain);
    let mut particles = sim.particles.clone();
    group.bench_function(BenchmarkId::new("density", n), |b| {
        b.iter(|| compute_density(&mut particles, sim.lists(), SceneKernel::CubicSpline, false, Active::All))
    });
    let dt = sim.time_step().dt;
    group.bench_function(BenchmarkId::new("sph_kdk_step", n), |b| b.iter(|| sim.step(dt).expect("step")));
}

criterion_group!(benches, uniform_box, galaxy_disk);
criterion_main!(benches);
