//! A fixed workload for instruction counting under callgrind
//! (`scripts/callgrind_check.sh`): 20 000 particles in the uniform box, set-up
//! plus three SPH steps, on one thread, so the count is the same on every run.

use feather::kernel::SceneKernel;
use feather::scheme::StandardSph;
use feather_benchmarks::box_simulation;

fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("one thread");
    let pairs = pool.install(|| {
        let mut sim = box_simulation(20_000, SceneKernel::CubicSpline, StandardSph);
        let dt = sim.time_step().dt;
        for _ in 0..3 {
            sim.step(dt).expect("step");
        }
        sim.lists().total_pairs()
    });
    println!("{pairs} neighbour pairs after 3 steps");
}
