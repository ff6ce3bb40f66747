//! Kick–drift–kick leapfrog with the signal-speed and acceleration time-step
//! criteria (SPEC.md section 5; Monaghan 1989 for the signal speed).
//!
//! One step: half kick, drift, smoothing-length update (SPEC.md section 3),
//! re-sort and neighbour lists, density, pressure from the predicted internal
//! energy, forces with the viscosity at the predicted velocity `v + dt a`, half kick.
//!
//! With individual time steps the same step runs per particle in power-of-two
//! bins within a block ([`block`]).
//!
//! Test particles ([`Simulation::new_test_particles`]) take the same step with the
//! middle replaced by the external acceleration `a_ext(r, t)` alone, at a fixed step.

mod block;

use crate::active::Active;
use crate::domain::Domain;
use crate::eos::EquationOfState;
use crate::hydro::{apply_equation_of_state, compute_density, compute_forces, ForceModel, PairReciprocals};
use crate::io::output::Checkpoint;
use crate::kernel::{with_shape, Kernel};
use crate::neighbour_tree::NeighbourTree;
use crate::neighbours::{NeighbourGrid, NeighbourLists};
use crate::particles::{Particles, PermuteScratch};
use crate::potential::ExternalPotential;
use crate::scheme::conductivity_switch::{compute_conduction_coefficients, ConductionCoefficients, SwitchInputs};
use crate::scheme::pressure_energy::compute_smoothed_pressure;
use crate::scheme::viscosity_factor::{compute_viscosity_factors, ViscosityFactors};
use crate::scheme::{Scheme, Viscosity};
use crate::smoothing::SmoothingRule;
use nalgebra::Vector2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A substep lists only its active particles, through [`NeighbourTree`]
/// without re-sorting, when fewer than 1 / `ACTIVE_SEARCH_FRACTION` of all are
/// active; otherwise it re-sorts and lists every particle, cheaper per particle.
/// 2 was the fastest of 1, 2 and 4 on the galaxy standard scene (44.3 s against
/// 47.9 s with 4 and 51.8 s with 1 over 7.5 Myr, one thread, side by side).
const ACTIVE_SEARCH_FRACTION: usize = 2;

/// Time-step parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeStepping {
    /// Courant factor C of the signal-speed criterion (0.3).
    pub courant: f64,
    /// Factor C_a of the acceleration criterion (0.25).
    pub acceleration_factor: f64,
    /// Cap on the step, if any.
    pub dt_max: Option<f64>,
    /// Floor: a step below it stops the run.
    pub dt_min: f64,
    /// Individual time steps in power-of-two bins ([`block`]); `None`: one global step.
    pub individual: Option<IndividualSteps>,
}

impl Default for TimeStepping {
    fn default() -> Self {
        Self { courant: 0.3, acceleration_factor: 0.25, dt_max: None, dt_min: 1e-12, individual: None }
    }
}

/// Options of individual time steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndividualSteps {
    /// The Saitoh & Makino (2009) limiter: steps within
    /// `crate::timebins::LIMITER_RATIO` of the neighbours',
    /// and neighbours of a particle on a much shorter step woken at once.
    pub limiter: bool,
}

/// Why a run stopped early. Each names the particle (stable id), what went wrong
/// and the simulated time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    #[error("particle {id}: {field} is not finite at t = {time}")]
    NonFinite { id: u64, field: &'static str, time: f64 },
    #[error("time step {dt:e} fell below the floor {floor:e} at t = {time} (limited by particle {id}, {criterion})")]
    TimeStepCollapsed { dt: f64, floor: f64, id: u64, criterion: &'static str, time: f64 },
    #[error("particle {id} left the domain at t = {time}: position ({x}, {y})")]
    LostFromDomain { id: u64, x: f64, y: f64, time: f64 },
    #[error("particle {id}: neighbour count {count} could not be brought within [{min}, {max}] at t = {time}")]
    NeighbourCountStuck { id: u64, count: u32, min: u32, max: u32, time: f64 },
    #[error("particle {id}: the smoothing length from the density did not converge (last h {h}) at t = {time}")]
    DensitySmoothingStuck { id: u64, h: f64, time: f64 },
    #[error(
        "particle {id}: smoothing length {h} needs a kernel support wider than half the periodic box at t = {time}"
    )]
    SmoothingTooLarge { id: u64, h: f64, time: f64 },
}

/// The time step and what limits it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStep {
    pub dt: f64,
    /// Stable id of the limiting particle.
    pub id: u64,
    pub criterion: &'static str,
}

/// A particle set advancing under one SPH model.
pub struct Simulation<K, S, V, E, P> {
    pub particles: Particles,
    pub domain: Domain,
    pub model: ForceModel<K, S, V, E, P>,
    pub smoothing: SmoothingRule,
    pub stepping: TimeStepping,
    pub time: f64,
    /// Steps taken: global steps, or substeps of individual steps.
    pub steps: u64,
    /// Particle updates (force evaluations of one particle) over all steps.
    pub particle_updates: u64,
    /// The particle updates by time bin of the step they ended (index: bin;
    /// one global step counts in bin 0), trailing empty bins left out.
    pub updates_by_bin: Vec<u64>,
    /// Whether the SPH terms run (false: test particles).
    hydro: bool,
    grid: NeighbourGrid,
    /// The search of substeps in which only some particles are active.
    tree: NeighbourTree,
    lists: NeighbourLists,
    permute_scratch: PermuteScratch,
    predicted_velocity: Vec<Vector2<f64>>,
    /// The viscosity factors f_i and their history, in the particles' current
    /// order (switched viscosities only).
    viscosity_factors: ViscosityFactors,
    /// The conductivity coefficients and when each was set, in the particles'
    /// current order (switched conductivity only).
    conduction: ConductionCoefficients,
    predicted_energy: Vec<f64>,
    /// The force loop's 1/h and 1/rho^2 (`crate::hydro::compute_forces`).
    pair_reciprocals: PairReciprocals,
    /// The particles' steps within the current block (individual time steps only).
    timeline: Option<block::Timeline>,
}

impl<K, S, V, E, P> Simulation<K, S, V, E, P>
where
    K: Kernel,
    S: Scheme,
    V: Viscosity,
    E: EquationOfState,
    P: ExternalPotential,
{
    /// Sets up neighbours, smoothing lengths, densities and the first forces.
    pub fn new(
        particles: Particles,
        domain: Domain,
        model: ForceModel<K, S, V, E, P>,
        smoothing: SmoothingRule,
        stepping: TimeStepping,
        time: f64,
    ) -> Result<Self, RunError> {
        let mut sim = Self::unstarted(particles, domain, model, smoothing, stepping, time, true)?;
        sim.update_neighbours()?;
        compute_density(&mut sim.particles, &sim.lists, sim.model.kernel, sim.smoothing.from_density(), Active::All);
        sim.apply_internal_energy(Active::All);
        sim.predicted_velocity.clone_from(&sim.particles.velocity);
        sim.predicted_energy.clone_from(&sim.particles.internal_energy);
        sim.forces(Active::All);
        sim.check_finite(Active::All)?;
        Ok(sim)
    }

    /// Continues an interrupted run from its checkpoint: the particles carry every
    /// field as the last step left them ([`crate::io::output::read_checkpoint`]).
    /// Nothing is recomputed, so the next step is bit for bit the one the
    /// interrupted run would have taken. With individual steps the neighbour
    /// lists are listed again (in place) for the limiter of the first block,
    /// and the checkpoint's viscosity factors are what the inactive particles
    /// of its first substeps show their active neighbours.
    pub fn resume(
        checkpoint: Checkpoint,
        domain: Domain,
        model: ForceModel<K, S, V, E, P>,
        smoothing: SmoothingRule,
        stepping: TimeStepping,
        hydro: bool,
    ) -> Result<Self, RunError> {
        let Checkpoint { particles, time, step, viscosity_factors, conduction, .. } = checkpoint;
        let mut sim = Self::unstarted(particles, domain, model, smoothing, stepping, time, hydro)?;
        sim.steps = step;
        if V::SWITCHED && viscosity_factors.fits(sim.particles.len()) {
            sim.viscosity_factors = viscosity_factors;
        }
        if conduction.fits(sim.particles.len()) {
            sim.conduction = conduction;
        }
        if hydro && stepping.individual.is_some() {
            sim.list_every_particle_in_place();
        }
        Ok(sim)
    }

    /// The neighbour lists of every particle for its current position and
    /// smoothing length, without re-sorting: what the limiter reads at the start
    /// of a block (the last substep's lists hold the same pairs).
    fn list_every_particle_in_place(&mut self) {
        let p = &self.particles;
        let all: Vec<usize> = (0..p.len()).collect();
        self.tree.build(&p.position, &p.h, K::SUPPORT, &self.domain);
        self.lists.build_active(&all, &self.tree, &p.position, &p.h, K::SUPPORT);
    }

    /// Test particles: no neighbour search, density or SPH forces; every step is the
    /// same kick–drift–kick as [`Simulation::step`] with `a = a_ext(r, t)` of the
    /// model's potential, and [`Simulation::time_step`] is the fixed `stepping.dt_max`.
    /// Smoothing lengths are not used (zero is allowed).
    ///
    /// # Panics
    /// If `stepping.dt_max` is `None`.
    pub fn new_test_particles(
        particles: Particles,
        domain: Domain,
        model: ForceModel<K, S, V, E, P>,
        stepping: TimeStepping,
        time: f64,
    ) -> Result<Self, RunError> {
        assert!(stepping.dt_max.is_some(), "test particles need the fixed step stepping.dt_max");
        let mut sim = Self::unstarted(particles, domain, model, SmoothingRule::default(), stepping, time, false)?;
        sim.external_forces();
        sim.check_finite(Active::All)?;
        Ok(sim)
    }

    /// The state before the first force evaluation, wrapped into the domain and checked.
    fn unstarted(
        particles: Particles,
        domain: Domain,
        model: ForceModel<K, S, V, E, P>,
        smoothing: SmoothingRule,
        stepping: TimeStepping,
        time: f64,
        hydro: bool,
    ) -> Result<Self, RunError> {
        let mut sim = Self {
            particles,
            domain,
            model,
            smoothing,
            stepping,
            time,
            steps: 0,
            particle_updates: 0,
            updates_by_bin: Vec::new(),
            hydro,
            grid: NeighbourGrid::default(),
            tree: NeighbourTree::default(),
            lists: NeighbourLists::default(),
            permute_scratch: PermuteScratch::default(),
            predicted_velocity: Vec::new(),
            viscosity_factors: ViscosityFactors::default(),
            conduction: ConductionCoefficients::default(),
            predicted_energy: Vec::new(),
            pair_reciprocals: PairReciprocals::default(),
            timeline: None,
        };
        for p in sim.particles.position.iter_mut() {
            sim.domain.wrap(p);
        }
        sim.check_in_domain()?;
        sim.check_finite(Active::All)?;
        Ok(sim)
    }

    /// Whether the SPH terms run (false for test particles).
    pub fn hydro(&self) -> bool {
        self.hydro
    }

    /// The neighbour lists of the current state.
    pub fn lists(&self) -> &NeighbourLists {
        &self.lists
    }

    /// `dt = min_i min(C h_i / (c_i + 1.2 (alpha c_i + beta max_j |mu_ij|)), C_a sqrt(h_i / |a_i|))`,
    /// capped by `dt_max`; for test particles `dt_max` itself.
    /// With individual steps, the length of the next block instead: the longest
    /// step any particle may take.
    pub fn time_step(&self) -> TimeStep {
        if self.stepping.individual.is_some() && self.hydro {
            return self.block_step();
        }
        if !self.hydro {
            let dt = self.stepping.dt_max.expect("checked in new_test_particles");
            return TimeStep { dt, id: self.particles.id.first().copied().unwrap_or(0), criterion: "fixed step" };
        }
        let p = &self.particles;
        let best = (0..p.len())
            .into_par_iter()
            .map(|i| {
                let (dt, criterion) = self.particle_time_step(i);
                (dt, i, criterion)
            })
            .reduce(
                || (f64::INFINITY, usize::MAX, "none"),
                |a, b| if (b.0, b.1) < (a.0, a.1) || a.0.is_nan() { b } else { a },
            );
        match self.stepping.dt_max {
            Some(cap) if cap < best.0 || best.1 == usize::MAX => {
                TimeStep { dt: cap, id: p.id.get(best.1).copied().unwrap_or(0), criterion: "dt_max" }
            }
            _ => TimeStep { dt: best.0, id: p.id.get(best.1).copied().unwrap_or(0), criterion: best.2 },
        }
    }

    /// The step particle `i`'s own criteria allow, and which of them limits it:
    /// `min(C h_i / (c_i + 1.2 (alpha c_i + beta max_j |mu_ij|)), C_a sqrt(h_i / |a_i|))`.
    fn particle_time_step(&self, i: usize) -> (f64, &'static str) {
        let (alpha, beta) = self.model.viscosity.coefficients();
        let (st, p) = (&self.stepping, &self.particles);
        let h = p.h[i];
        let c = p.sound_speed[i];
        let signal = st.courant * h / (c + 1.2 * (alpha * c + beta * p.max_mu[i]));
        let accel = st.acceleration_factor * (h / p.acceleration[i].norm()).sqrt();
        if accel < signal {
            (accel, "acceleration")
        } else {
            (signal, "signal speed")
        }
    }

    /// Checks a proposed step against the floor.
    pub fn check_time_step(&self, step: &TimeStep) -> Result<(), RunError> {
        if step.dt.is_finite() && step.dt >= self.stepping.dt_min {
            Ok(())
        } else {
            Err(RunError::TimeStepCollapsed {
                dt: step.dt,
                floor: self.stepping.dt_min,
                id: step.id,
                criterion: step.criterion,
                time: self.time,
            })
        }
    }

    /// Advances by `dt` with one kick–drift–kick step.
    pub fn step(&mut self, dt: f64) -> Result<(), RunError> {
        if self.stepping.individual.is_some() && self.hydro {
            return self.advance_block(dt);
        }
        let half = 0.5 * dt;
        self.kick(half);
        self.drift(dt);
        self.time += dt;
        self.check_in_domain()?;
        if self.hydro {
            self.hydro_forces(half)?;
        } else {
            self.external_forces();
        }
        self.kick(half);
        self.count_updates(0, self.particles.len() as u64);
        if E::EVOLVES_ENERGY && self.hydro {
            self.apply_internal_energy(Active::All);
        }
        self.steps += 1;
        self.check_finite(Active::All)
    }

    /// Counts `updates` particle updates in time bin `bin`.
    fn count_updates(&mut self, bin: u8, updates: u64) {
        let bin = usize::from(bin);
        if self.updates_by_bin.len() <= bin {
            self.updates_by_bin.resize(bin + 1, 0);
        }
        self.updates_by_bin[bin] += updates;
        self.particle_updates += updates;
    }

    /// Moves every particle by `v dt`.
    fn drift(&mut self, dt: f64) {
        let domain = self.domain;
        self.particles.position.par_iter_mut().zip(self.particles.velocity.par_iter()).for_each(|(x, v)| {
            *x += v * dt;
            domain.wrap(x);
        });
    }

    /// Pressure and sound speed of the `active` particles from their own
    /// internal energy; pressure–energy SPH keeps its smoothed pressure, which
    /// the next force evaluation of the particle's neighbours reads.
    fn apply_internal_energy(&mut self, active: Active<'_>) {
        let energy = std::mem::take(&mut self.particles.internal_energy);
        let smoothed = S::SMOOTHED_PRESSURE.then(|| self.particles.pressure.clone());
        apply_equation_of_state(&mut self.particles, &energy, self.model.eos, active);
        self.particles.internal_energy = energy;
        if let Some(pressure) = smoothed {
            self.particles.pressure = pressure;
        }
    }

    /// The middle of an SPH step, after the drift: smoothing lengths, neighbours,
    /// density, pressure from the predicted internal energy, and forces with the
    /// viscosity at the predicted velocity, for every particle (`half` is half the
    /// step) or, with individual steps, for the active ones (each predicted over the
    /// time from its last kick). Returns the active particles, in their order
    /// after any re-sort, with individual steps.
    fn hydro_forces(&mut self, half: f64) -> Result<Option<Vec<usize>>, RunError> {
        let rule = self.smoothing;
        let mut active_indices = self.timeline.as_ref().map(block::Timeline::active);
        let p = &mut self.particles;
        match &active_indices {
            // h from the density starts its solve from the last h.
            _ if rule.from_density() => {}
            Some(active) => {
                let adapted: Vec<f64> = active.par_iter().map(|&i| rule.adapt(p.h[i], p.neighbour_count[i])).collect();
                for (&i, h) in active.iter().zip(adapted) {
                    p.h[i] = h;
                }
            }
            None => p.h.par_iter_mut().zip(p.neighbour_count.par_iter()).for_each(|(h, &n)| *h = rule.adapt(*h, n)),
        }
        let n = self.particles.len();
        match &active_indices {
            Some(indices) if indices.len() * ACTIVE_SEARCH_FRACTION < n => self.update_active_neighbours(indices)?,
            _ => {
                self.update_neighbours()?;
                // The re-sort has moved the active particles.
                active_indices = self.timeline.as_ref().map(block::Timeline::active);
            }
        }
        let active = match &active_indices {
            Some(indices) if indices.len() < n => Active::Only(indices),
            _ => Active::All,
        };
        compute_density(&mut self.particles, &self.lists, self.model.kernel, self.smoothing.from_density(), active);

        let p = &self.particles;
        let timeline = &self.timeline;
        let ahead = |i: usize| timeline.as_ref().map_or(half, |t| t.since_kick(i));
        self.predicted_velocity.clear();
        self.predicted_velocity.par_extend(
            p.velocity.par_iter().zip(p.acceleration.par_iter()).enumerate().map(|(i, (v, a))| v + a * ahead(i)),
        );
        self.predicted_energy.clear();
        if E::EVOLVES_ENERGY {
            self.predicted_energy.par_extend(
                p.internal_energy
                    .par_iter()
                    .zip(p.internal_energy_rate.par_iter())
                    .enumerate()
                    .map(|(i, (u, du))| u + du * ahead(i)),
            );
        } else {
            self.predicted_energy.extend_from_slice(&p.internal_energy);
        }
        apply_equation_of_state(&mut self.particles, &self.predicted_energy, self.model.eos, active);
        self.forces(active);
        Ok(active_indices)
    }

    /// The viscosity factors (when the viscosity is switched, from the
    /// predicted velocities) and the forces of the `active` particles, with the
    /// viscosity at the predicted velocity.
    fn forces(&mut self, active: Active<'_>) {
        if S::SMOOTHED_PRESSURE {
            let p = &mut self.particles;
            compute_smoothed_pressure(
                p,
                &self.predicted_energy,
                &self.lists,
                self.model.kernel,
                self.model.eos,
                active,
            );
        }
        if V::SWITCHED {
            compute_viscosity_factors(
                &mut self.viscosity_factors,
                &self.particles,
                &self.predicted_velocity,
                &self.lists,
                &self.domain,
                self.model.kernel,
                self.model.viscosity.switches(),
                self.model.viscosity.coefficients().0,
                self.time,
                active,
            );
        }
        if let (true, Some(conductivity)) = (E::EVOLVES_ENERGY, self.model.conductivity) {
            if let Some(switch) = conductivity.switch {
                let inputs = SwitchInputs {
                    internal_energy: &self.predicted_energy,
                    viscosity_alpha: &self.viscosity_factors.alpha,
                    viscosity_alpha_max: self.model.viscosity.coefficients().0,
                    alpha_max: conductivity.alpha,
                };
                compute_conduction_coefficients(
                    &mut self.conduction,
                    &self.particles,
                    inputs,
                    &self.lists,
                    &self.domain,
                    self.model.kernel,
                    switch,
                    self.time,
                    active,
                );
            }
        }
        compute_forces(
            &mut self.particles,
            &self.predicted_velocity,
            &self.viscosity_factors.factor,
            &self.predicted_energy,
            &self.conduction.alpha,
            &mut self.pair_reciprocals,
            &self.lists,
            &self.domain,
            &self.model,
            self.smoothing.from_density(),
            self.time,
            active,
        );
    }

    /// The viscosity factors of the last force evaluations (empty without a
    /// switched viscosity).
    pub fn viscosity_factors(&self) -> &ViscosityFactors {
        &self.viscosity_factors
    }

    /// The conductivity coefficients of the last force evaluations (empty
    /// without a switched conductivity).
    pub fn conduction(&self) -> &ConductionCoefficients {
        &self.conduction
    }

    /// Test-particle accelerations: `a_i = a_ext(r_i, t)`, the external term of
    /// [`compute_forces`] alone.
    fn external_forces(&mut self) {
        let (potential, time) = (&self.model.potential, self.time);
        let p = &mut self.particles;
        p.acceleration
            .par_iter_mut()
            .zip(p.position.par_iter())
            .for_each(|(a, x)| *a = potential.acceleration(x, time));
    }

    fn kick(&mut self, dt: f64) {
        let p = &mut self.particles;
        p.velocity.par_iter_mut().zip(p.acceleration.par_iter()).for_each(|(v, a)| *v += a * dt);
        if E::EVOLVES_ENERGY {
            p.internal_energy.par_iter_mut().zip(p.internal_energy_rate.par_iter()).for_each(|(u, du)| *u += du * dt);
        }
    }

    /// Re-sorts particles by cell, brings every neighbour count within the rule's
    /// bounds, and builds the neighbour lists. Only the particles whose count
    /// falls outside are counted again and listed again; with individual steps,
    /// only the active ones among them (the others keep the h of their last step).
    fn update_neighbours(&mut self) -> Result<(), RunError> {
        let support = K::SUPPORT;
        self.sort_by_cell();
        if self.smoothing.from_density() {
            let timeline = &self.timeline;
            let solved: Vec<usize> =
                (0..self.particles.len()).filter(|&i| timeline.as_ref().is_none_or(|t| t.is_active(i))).collect();
            let grid = &self.grid;
            solve_density_h(
                &mut self.particles,
                self.smoothing,
                self.model.kernel,
                self.time,
                &solved,
                |x, r, p, found| {
                    grid.for_each_within(x, r, p, |j, _, r2| found.push((j, r2)));
                },
            )?;
            self.check_periodic_reach()?;
            self.lists.build_own(&self.grid, &self.particles.position, &self.particles.h, support);
            self.lists.build_extra(&self.particles.h, support);
            return Ok(());
        }
        self.lists.build_own(&self.grid, &self.particles.position, &self.particles.h, support);
        let rule = self.smoothing;
        let (lists, timeline) = (&self.lists, &self.timeline);
        let outside: Vec<usize> = (0..self.particles.len())
            .into_par_iter()
            .filter(|&i| !rule.accepts(lists.own(i).len() as u32) && timeline.as_ref().is_none_or(|t| t.is_active(i)))
            .collect();
        let grid = &self.grid;
        settle(&mut self.particles, rule, K::SUPPORT, self.time, &outside, |x, radius, positions| {
            grid.count_within(x, radius, positions)
        })?;
        self.check_periodic_reach()?;
        if !outside.is_empty() {
            self.lists.relist_own(&outside, &self.grid, &self.particles.position, &self.particles.h, support);
        }
        self.lists.build_extra(&self.particles.h, support);
        Ok(())
    }

    /// Grids the particles and reorders them by cell; with individual steps
    /// also splits them into a new tree for the active-only substeps that
    /// follow (late in a galaxy run, where blocks are long, 6 % less time than
    /// refitting one split per block: `results/README.md`). The last substep
    /// of a block re-sorts, so its tree also serves the next block.
    fn sort_by_cell(&mut self) {
        let order = self.grid.build(&self.particles.position, &self.particles.h, K::SUPPORT, &self.domain);
        self.particles.permute(order, &mut self.permute_scratch);
        if let Some(timeline) = &mut self.timeline {
            timeline.permute(order);
        }
        if self.stepping.individual.is_some() {
            let p = &self.particles;
            self.tree.build(&p.position, &p.h, K::SUPPORT, &self.domain);
        }
        // Inactive particles keep their factors from their last step.
        self.viscosity_factors.permute(order);
        self.conduction.permute(order);
    }

    /// The neighbour search of a substep with only the `active` particles (sorted)
    /// to list: the particles keep their order; the tree of the last re-sort
    /// is refitted to the drifted positions, the
    /// active particles whose neighbour counts fall outside the rule's bounds
    /// are settled, and the active particles listed.
    fn update_active_neighbours(&mut self, active: &[usize]) -> Result<(), RunError> {
        let support = K::SUPPORT;
        let p = &self.particles;
        self.tree.refit(&p.position, &p.h, support, &self.domain);
        if self.smoothing.from_density() {
            let tree = &self.tree;
            solve_density_h(
                &mut self.particles,
                self.smoothing,
                self.model.kernel,
                self.time,
                active,
                |x, r, _, found| {
                    tree.for_each_within(x, r, |j, r2| found.push((j, r2)));
                },
            )?;
            self.check_periodic_reach()?;
            let p = &self.particles;
            self.tree.refit(&p.position, &p.h, support, &self.domain);
            self.lists.build_active(active, &self.tree, &p.position, &p.h, support);
            return Ok(());
        }
        let (rule, tree) = (self.smoothing, &self.tree);
        let outside: Vec<usize> = active
            .par_iter()
            .copied()
            .filter(|&i| !rule.accepts(tree.count_within(&p.position[i], support * p.h[i])))
            .collect();
        settle(&mut self.particles, rule, support, self.time, &outside, |x, radius, _| tree.count_within(x, radius))?;
        self.check_periodic_reach()?;
        let p = &self.particles;
        if !outside.is_empty() {
            self.tree.refit(&p.position, &p.h, support, &self.domain);
        }
        self.lists.build_active(active, &self.tree, &p.position, &p.h, support);
        Ok(())
    }

    /// Minimum-image separations need every kernel support within half the box.
    fn check_periodic_reach(&self) -> Result<(), RunError> {
        let half_box = (0..2)
            .filter(|&a| self.domain.periodic[a])
            .map(|a| 0.5 * self.domain.size(a))
            .fold(f64::INFINITY, f64::min);
        let p = &self.particles;
        match (0..p.len()).find(|&i| K::SUPPORT * p.h[i] > half_box) {
            Some(i) => Err(RunError::SmoothingTooLarge { id: p.id[i], h: p.h[i], time: self.time }),
            None => Ok(()),
        }
    }

    fn check_in_domain(&self) -> Result<(), RunError> {
        let p = &self.particles;
        match first_failing(p.len(), |i| self.domain.contains(&p.position[i])) {
            Some(i) => {
                Err(RunError::LostFromDomain { id: p.id[i], x: p.position[i].x, y: p.position[i].y, time: self.time })
            }
            None => Ok(()),
        }
    }

    /// The first non-finite field of the first offending particle, if any,
    /// looking at every field of the `checked` particles and at the position
    /// of every particle: with individual steps only the active particles'
    /// other fields change.
    fn check_finite(&self, checked: Active<'_>) -> Result<(), RunError> {
        let p = &self.particles;
        let vector_ok = |v: &Vector2<f64>| v.x.is_finite() & v.y.is_finite();
        let fields = |i: usize| -> [(&'static str, bool); 7] {
            [
                ("position", vector_ok(&p.position[i])),
                ("velocity", vector_ok(&p.velocity[i])),
                ("acceleration", vector_ok(&p.acceleration[i])),
                ("smoothing length", p.h[i].is_finite() & (p.h[i] > 0.0 || !self.hydro)),
                ("density", p.density[i].is_finite()),
                ("pressure", p.pressure[i].is_finite()),
                ("internal energy", p.internal_energy[i].is_finite()),
            ]
        };
        let particle_ok = |i: usize| fields(i).iter().fold(true, |all, &(_, ok)| all & ok);
        let failing = match checked {
            Active::All => first_failing(p.len(), particle_ok),
            Active::Only(indices) => {
                let moved = first_failing(p.len(), |i| vector_ok(&p.position[i]));
                let updated = first_failing(indices.len(), |k| particle_ok(indices[k])).map(|k| indices[k]);
                moved.into_iter().chain(updated).min()
            }
        };
        match failing {
            Some(i) => {
                let field = fields(i).iter().find(|(_, ok)| !ok).map_or("", |&(field, _)| field);
                Err(RunError::NonFinite { id: p.id[i], field, time: self.time })
            }
            None => Ok(()),
        }
    }
}

/// The first of the indices 0..n for which `ok` is false. Chunks are tested
/// in parallel, each with a fold that does not stop early (a loop without
/// branches, as cheap as a pass over the fields), and only a failing chunk is
/// searched particle by particle.
fn first_failing(n: usize, ok: impl Fn(usize) -> bool + Sync) -> Option<usize> {
    const CHECK_CHUNK: usize = 4096;
    (0..n.div_ceil(CHECK_CHUNK)).into_par_iter().find_map_first(|c| {
        let chunk = c * CHECK_CHUNK..((c + 1) * CHECK_CHUNK).min(n);
        if chunk.clone().fold(true, |all, i| all & ok(i)) {
            None
        } else {
            chunk.into_iter().find(|&i| !ok(i))
        }
    })
}

/// Smoothing lengths from the density for the `solved` particles, each solved
/// from its last h with `gather(x, radius, positions, found)` appending
/// (j, r_ij^2) of every particle within `radius` of x to `found`.
fn solve_density_h<K: Kernel>(
    particles: &mut Particles,
    rule: SmoothingRule,
    kernel: K,
    time: f64,
    solved: &[usize],
    gather: impl Fn(&Vector2<f64>, f64, &[Vector2<f64>], &mut Vec<(usize, f64)>) + Sync,
) -> Result<(), RunError> {
    let p = &*particles;
    let results: Vec<Result<f64, f64>> = solved
        .par_iter()
        .map_init(
            || (Vec::new(), Vec::new()),
            |(found, neighbours), &i| {
                let gather = |radius: f64, out: &mut Vec<(f64, f64)>| {
                    found.clear();
                    gather(&p.position[i], radius, &p.position, found);
                    out.clear();
                    out.extend(found.iter().map(|&(j, r2)| (r2, p.mass[j])));
                };
                with_shape!(kernel, |shape| rule.solve_density_h(shape, p.mass[i], p.h[i], neighbours, gather))
            },
        )
        .collect();
    for (&i, result) in solved.iter().zip(results) {
        match result {
            Ok(h) => particles.h[i] = h,
            Err(h) => return Err(RunError::DensitySmoothingStuck { id: particles.id[i], h, time }),
        }
    }
    Ok(())
}

/// New smoothing lengths for the `outside` particles that bring their neighbour
/// counts, `count(x, radius, positions)` within the support `support h`, inside
/// the rule's bounds.
fn settle(
    particles: &mut Particles,
    rule: SmoothingRule,
    support: f64,
    time: f64,
    outside: &[usize],
    count: impl Fn(&Vector2<f64>, f64, &[Vector2<f64>]) -> u32 + Sync,
) -> Result<(), RunError> {
    let positions = &particles.position;
    let settled: Vec<Result<f64, u32>> = outside
        .par_iter()
        .map(|&i| rule.settle(particles.h[i], |trial| count(&positions[i], support * trial, positions)))
        .collect();
    for (&i, result) in outside.iter().zip(&settled) {
        match *result {
            Ok(h) => particles.h[i] = h,
            Err(count) => {
                return Err(RunError::NeighbourCountStuck {
                    id: particles.id[i],
                    count,
                    min: rule.n_min,
                    max: rule.n_max,
                    time,
                })
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eos::Isothermal;
    use crate::kernel::CubicSpline2D;
    use crate::potential::SpiralGalaxy;
    use crate::scheme::{NoViscosity, StandardSph};

    /// Test particles take exactly the kick–drift–kick step with `a = a_ext(r, t)`, at the fixed step.
    #[test]
    fn test_particles_take_the_kdk_step_with_the_external_force_alone() {
        let galaxy = SpiralGalaxy::standard();
        let x0 = Vector2::new(4.0, 0.5);
        let v0 = Vector2::new(-10.0, 170.0);
        let particles = Particles::new(vec![x0], vec![v0], vec![1.0], vec![0.0], vec![0.0]);
        let model = ForceModel {
            kernel: CubicSpline2D,
            scheme: StandardSph,
            viscosity: NoViscosity,
            eos: Isothermal { sound_speed: 1.0 },
            potential: galaxy,
            conductivity: None,
        };
        let dt = 1e-3;
        let stepping = TimeStepping { dt_max: Some(dt), ..TimeStepping::default() };
        let domain = Domain::open_box([-20.0, -20.0], [20.0, 20.0]);
        let mut sim = Simulation::new_test_particles(particles, domain, model, stepping, 0.25).unwrap();
        assert!(!sim.hydro());
        let step = sim.time_step();
        assert_eq!((step.dt, step.criterion), (dt, "fixed step"));
        sim.step(dt).unwrap();
        let half = 0.5 * dt;
        let v_half = v0 + galaxy.acceleration(&x0, 0.25) * half;
        let x1 = x0 + v_half * dt;
        let v1 = v_half + galaxy.acceleration(&x1, 0.25 + dt) * half;
        assert_eq!(sim.particles.position[0], x1);
        assert_eq!(sim.particles.velocity[0], v1);
        assert_eq!(sim.time, 0.25 + dt);
    }
}
