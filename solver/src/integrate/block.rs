//! Individual time steps: one block of hierarchical power-of-two bins
//! (`crate::timebins`), each particle taking the kick–drift–kick step of the
//! global integrator on its own step (Springel 2005, section 5).
//!
//! At the start of a block every particle gets the bin of its own criterion
//! (with the limiter: within `LIMITER_RATIO` of its neighbours') and its opening half kick.
//! Then, until all particles meet at the end of the block, each substep drifts
//! every particle to the next end of a step; the particles whose steps end there
//! (the active ones) get new smoothing lengths, densities and forces (their
//! neighbours, active or not, enter with their drifted positions, their
//! velocities and energies predicted to the same time, and the density and
//! pressure of their own last step), their closing half kick, a new bin and,
//! unless the block ends, the opening half kick of their next step.
//!
//! The limiter of Saitoh & Makino (2009, ApJ 697, L99) also wakes a particle whose
//! neighbour has just taken a step more than `LIMITER_RATIO` times shorter than its own: its step is
//! cut short to end with that neighbour's, and its opening kick and its drift
//! so far are corrected at once to the shortened step (the kick as in Durier &
//! Dalla Vecchia 2012, MNRAS 419, 465).
//!
//! Times of kicks are kept in half ticks, so every kick, drift and prediction is
//! an exact multiple of the block step's tick: with every particle in bin 0 a
//! block is, bit for bit, the global step.

use super::{RunError, Simulation, TimeStep};
use crate::active::Active;
use crate::eos::EquationOfState;
use crate::kernel::Kernel;
use crate::potential::ExternalPotential;
use crate::scheme::{Scheme, Viscosity};
#[cfg(doc)]
use crate::timebins::LIMITER_RATIO;
use crate::timebins::{bin_for, length, next_bin, power_of_two_at_most, LIMITER_BINS, MAX_DEPTH, TICKS};
use rayon::prelude::*;

/// The particles' steps within the current block.
#[derive(Debug, Clone)]
pub(super) struct Timeline {
    /// Length of the block.
    base: f64,
    /// The current tick.
    tick: u64,
    bin: Vec<u8>,
    /// Tick at which the current step began.
    start: Vec<u64>,
    /// Tick at which it ends (earlier than `start + length(bin)` when woken).
    end: Vec<u64>,
    /// Half tick of the time of the velocity and the internal energy.
    kicked: Vec<u64>,
}

impl Timeline {
    /// Whether particle `i`'s step ends at the current tick.
    #[inline]
    pub(super) fn is_active(&self, i: usize) -> bool {
        self.end[i] == self.tick
    }

    /// The active particles, in index order.
    pub(super) fn active(&self) -> Vec<usize> {
        (0..self.end.len()).into_par_iter().filter(|&i| self.is_active(i)).collect()
    }

    /// Time from particle `i`'s last kick to the current tick.
    #[inline]
    pub(super) fn since_kick(&self, i: usize) -> f64 {
        (2 * self.tick) as f64 * self.half_tick() - self.kicked[i] as f64 * self.half_tick()
    }

    #[inline]
    fn half_tick(&self) -> f64 {
        self.base / (2 * TICKS) as f64
    }

    /// Reorders the particles' entries as [`crate::particles::Particles::permute`] does.
    pub(super) fn permute(&mut self, order: &[u32]) {
        let reorder = |field: &mut Vec<u64>| *field = order.iter().map(|&k| field[k as usize]).collect();
        reorder(&mut self.start);
        reorder(&mut self.end);
        reorder(&mut self.kicked);
        self.bin = order.iter().map(|&k| self.bin[k as usize]).collect();
    }
}

impl<K, S, V, E, P> Simulation<K, S, V, E, P>
where
    K: Kernel,
    S: Scheme,
    V: Viscosity,
    E: EquationOfState,
    P: ExternalPotential,
{
    /// The length of the next block: the longest step any particle's criterion
    /// allows, capped by `dt_max`, rounded down to a power of two (in the code's
    /// unit of time), with the particle that allows it. The power of two puts
    /// the bins' edges at fixed steps, 2^k, rather than at the longest step, so
    /// that particles whose steps differ by round-off alone (those of a uniform
    /// state) share a bin.
    pub(super) fn block_step(&self) -> TimeStep {
        let p = &self.particles;
        let (dt, i, criterion) = (0..p.len())
            .into_par_iter()
            .map(|i| {
                let (dt, criterion) = self.particle_time_step(i);
                (dt, i, criterion)
            })
            .reduce(|| (0.0, usize::MAX, "none"), |a, b| if (b.0, a.1) > (a.0, b.1) { b } else { a });
        let id = p.id.get(i).copied().unwrap_or(0);
        match self.stepping.dt_max {
            Some(cap) if cap < dt || i == usize::MAX => {
                TimeStep { dt: power_of_two_at_most(cap), id, criterion: "dt_max" }
            }
            _ => TimeStep { dt: power_of_two_at_most(dt), id, criterion },
        }
    }

    /// Advances every particle by `base` in individual steps (module documentation).
    pub(super) fn advance_block(&mut self, base: f64) -> Result<(), RunError> {
        let limiter = self.stepping.individual.is_some_and(|o| o.limiter);
        let n = self.particles.len();
        let all: Vec<usize> = (0..n).collect();
        let wanted = self.wanted_bins(base, &all)?;
        let bin = if limiter { self.limited_bins(&wanted, &all, &wanted).0 } else { wanted };
        let end = bin.iter().map(|&b| length(b)).collect();
        self.timeline = Some(Timeline { base, tick: 0, bin, start: vec![0; n], end, kicked: vec![0; n] });
        self.kick_to(&all, |t, i| 2 * t.start[i] + length(t.bin[i]));
        let start_time = self.time;
        loop {
            let t = self.timeline.as_mut().expect("set above");
            let next = t.end.par_iter().copied().min().unwrap_or(TICKS);
            let dt = (next - t.tick) as f64 * (base / TICKS as f64);
            t.tick = next;
            self.drift(dt);
            self.time =
                if next == TICKS { start_time + base } else { start_time + next as f64 * (base / TICKS as f64) };
            self.check_in_domain()?;
            let active = self.hydro_forces(0.0)?.expect("individual steps");
            self.kick_to(&active, |t, _| 2 * t.tick);
            if E::EVOLVES_ENERGY {
                self.apply_internal_energy(Active::Only(&active));
            }
            self.steps += 1;
            let t = self.timeline.as_ref().expect("set above");
            let mut by_bin = [0u64; MAX_DEPTH as usize + 1];
            for &i in &active {
                by_bin[usize::from(t.bin[i])] += 1;
            }
            for (bin, &count) in by_bin.iter().enumerate().filter(|(_, &c)| c > 0) {
                self.count_updates(bin as u8, count);
            }
            self.check_finite(Active::Only(&active))?;
            if next == TICKS {
                break;
            }
            self.start_next_steps(&active, limiter)?;
        }
        self.timeline = None;
        Ok(())
    }

    /// New bins for the `active` particles at the current tick, the wake-up of
    /// their neighbours on steps more than [`LIMITER_RATIO`] times longer (with the limiter), and
    /// their opening kicks.
    fn start_next_steps(&mut self, active: &[usize], limiter: bool) -> Result<(), RunError> {
        let t = self.timeline.as_ref().expect("inside a block");
        let (base, tick) = (t.base, t.tick);
        let wanted = self.wanted_bins(base, active)?;
        let t = self.timeline.as_ref().expect("inside a block");
        let (bins, wake) = if limiter {
            self.limited_bins(&wanted, active, &t.bin)
        } else {
            (active.iter().zip(&wanted).map(|(&i, &w)| next_bin(w, t.bin[i], tick, None)).collect(), Vec::new())
        };
        let t = self.timeline.as_mut().expect("inside a block");
        for (&i, &b) in active.iter().zip(&bins) {
            t.bin[i] = b;
            t.start[i] = tick;
            t.end[i] = tick + length(b);
        }
        // Applied in any order: the earliest wake-up wins.
        let mut woken = Vec::with_capacity(wake.len());
        for (j, end) in wake {
            if end < t.end[j] {
                t.end[j] = end;
                woken.push(j);
            }
        }
        woken.sort_unstable();
        woken.dedup();
        self.shorten_steps(&woken);
        self.kick_to(active, |t, i| 2 * t.start[i] + length(t.bin[i]));
        Ok(())
    }

    /// Brings each of the `woken` particles' opening kick, made for a longer
    /// step, to the middle of its shortened step (Durier & Dalla Vecchia 2012),
    /// and its position to where the drift since the step began would have
    /// taken it with that velocity: the position moves by the change of the
    /// velocity times the time since the step began. Without the position's
    /// correction a woken particle keeps the displacement of the longer kick,
    /// along its acceleration (in a disk, inward), and the disk loses angular
    /// momentum (`results/README.md`).
    fn shorten_steps(&mut self, woken: &[usize]) {
        let t = self.timeline.as_ref().expect("inside a block");
        let half_tick = t.half_tick();
        let (p, domain) = (&self.particles, self.domain);
        let moved: Vec<_> = woken
            .par_iter()
            .map(|&j| {
                let kick = (t.start[j] + t.end[j]) as f64 * half_tick - t.kicked[j] as f64 * half_tick;
                let since_start = (2 * (t.tick - t.start[j])) as f64 * half_tick;
                let mut x = p.position[j] + p.acceleration[j] * kick * since_start;
                domain.wrap(&mut x);
                x
            })
            .collect();
        for (&j, x) in woken.iter().zip(moved) {
            self.particles.position[j] = x;
        }
        self.kick_to(woken, |t, j| t.start[j] + t.end[j]);
    }

    /// The bin of each of the `particles`' own criteria within a block of length
    /// `base`, or the error of the first whose step falls below the floor or
    /// below the deepest bin.
    fn wanted_bins(&self, base: f64, particles: &[usize]) -> Result<Vec<u8>, RunError> {
        let floor = self.stepping.dt_min;
        let bins: Vec<Result<u8, RunError>> = particles
            .par_iter()
            .map(|&i| {
                let (dt, criterion) = self.particle_time_step(i);
                match bin_for(dt, base) {
                    Some(bin) if dt >= floor => Ok(bin),
                    _ => Err(RunError::TimeStepCollapsed {
                        dt,
                        floor: floor.max(base / TICKS as f64),
                        id: self.particles.id[i],
                        criterion,
                        time: self.time,
                    }),
                }
            })
            .collect();
        bins.into_iter().collect()
    }

    /// The limiter's bins for the `particles` (at the current tick, or the
    /// block's start): each wants `wanted`, and is held within [`LIMITER_BINS`]
    /// of its neighbours' bins: `wanted` for those among `particles`, `bin`
    /// for the rest (whose steps continue). Also the neighbours still on their
    /// steps that must be woken, each with the tick to wake at: those whose
    /// bins lie more than [`LIMITER_BINS`] above the new bin of one of the
    /// `particles` (none at the block's start, when every particle starts a step).
    fn limited_bins(&self, wanted: &[u8], particles: &[usize], bin: &[u8]) -> (Vec<u8>, Vec<(usize, u64)>) {
        let timeline = self.timeline.as_ref();
        let tick = timeline.map_or(0, |t| t.tick);
        // Each particle's bin for its neighbours: `wanted` for the `particles`,
        // `bin` with the flag CONTINUING for the rest.
        const CONTINUING: u8 = 0x80;
        let mut neighbour_bin: Vec<u8> = bin.par_iter().map(|&b| b | CONTINUING).collect();
        for (&i, &w) in particles.iter().zip(wanted) {
            neighbour_bin[i] = w;
        }
        let lists = &self.lists;
        let choices: Vec<(u8, Vec<(usize, u64)>)> = particles
            .par_iter()
            .zip(wanted)
            .map(|(&i, &w)| {
                // The shortest step among the neighbours, and the longest of those that continue.
                let (mut shortest, mut longest_continuing) = (0, u8::MAX);
                for part in [lists.own(i), lists.extra(i)] {
                    for &j in part {
                        let b = neighbour_bin[j as usize];
                        shortest = shortest.max(b & !CONTINUING);
                        longest_continuing =
                            longest_continuing.min(if b & CONTINUING != 0 { b & !CONTINUING } else { u8::MAX });
                    }
                }
                let last = timeline.map_or(w, |t| t.bin[i]);
                let b = next_bin(w, last, tick, Some(shortest));
                let wake = if longest_continuing != u8::MAX && b > longest_continuing + LIMITER_BINS {
                    let at = tick + length(b);
                    lists
                        .all(i)
                        .filter(|&j| neighbour_bin[j] & CONTINUING != 0 && b > bin[j] + LIMITER_BINS)
                        .map(|j| (j, at))
                        .collect()
                } else {
                    Vec::new()
                };
                (b, wake)
            })
            .collect();
        let mut bins = Vec::with_capacity(choices.len());
        let mut wake = Vec::new();
        for (b, woken) in choices {
            bins.push(b);
            wake.extend(woken);
        }
        (bins, wake)
    }

    /// Kicks the velocity and internal energy of each of the `particles` from
    /// its last kick to the half tick `target(timeline, i)`, with its current
    /// acceleration and du/dt.
    fn kick_to(&mut self, particles: &[usize], target: impl Fn(&Timeline, usize) -> u64 + Sync) {
        let t = self.timeline.as_ref().expect("inside a block");
        let half_tick = t.half_tick();
        let p = &self.particles;
        let kick = |i: usize| {
            let to = target(t, i);
            let dt = to as f64 * half_tick - t.kicked[i] as f64 * half_tick;
            (to, p.velocity[i] + p.acceleration[i] * dt, p.internal_energy[i] + p.internal_energy_rate[i] * dt)
        };
        let kicks: Vec<_> = particles.par_iter().map(|&i| kick(i)).collect();
        let (p, t) = (&mut self.particles, self.timeline.as_mut().expect("inside a block"));
        for (&i, (to, v, u)) in particles.iter().zip(kicks) {
            p.velocity[i] = v;
            if E::EVOLVES_ENERGY {
                p.internal_energy[i] = u;
            }
            t.kicked[i] = to;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::eos::Isothermal;
    use crate::hydro::ForceModel;
    use crate::integrate::TimeStepping;
    use crate::kernel::CubicSpline2D;
    use crate::particles::Particles;
    use crate::potential::SpiralGalaxy;
    use crate::scheme::{NoViscosity, StandardSph};
    use nalgebra::Vector2;

    /// A particle planned for a step of a quarter block, drifted a sixteenth of
    /// the block with the opening kick of that step, then woken to end its step
    /// at an eighth: afterwards its velocity and position are those of the
    /// kick–drift–kick step of an eighth, at a sixteenth.
    #[test]
    fn a_woken_particle_is_where_the_kick_drift_kick_of_its_shortened_step_puts_it() {
        let (x0, v0, a) = (Vector2::new(4.0, 0.5), Vector2::new(-10.0, 170.0), Vector2::new(-3000.0, 400.0));
        let model = ForceModel {
            kernel: CubicSpline2D,
            scheme: StandardSph,
            viscosity: NoViscosity,
            eos: Isothermal { sound_speed: 1.0 },
            potential: SpiralGalaxy::standard(),
            conductivity: None,
        };
        let particles = Particles::new(vec![x0], vec![v0], vec![1.0], vec![0.0], vec![0.0]);
        let domain = Domain::open_box([-20.0, -20.0], [20.0, 20.0]);
        let base = 1.0 / 1024.0;
        let stepping = TimeStepping { dt_max: Some(base), ..TimeStepping::default() };
        let mut sim = Simulation::new_test_particles(particles, domain, model, stepping, 0.25).unwrap();
        let (planned, drifted, shortened) = (TICKS / 4, TICKS / 16, TICKS / 8);
        let seconds = |ticks: u64| ticks as f64 * base / TICKS as f64;
        sim.particles.acceleration[0] = a;
        sim.particles.velocity[0] = v0 + a * (0.5 * seconds(planned));
        sim.particles.position[0] = x0 + sim.particles.velocity[0] * seconds(drifted);
        sim.timeline = Some(Timeline {
            base,
            tick: drifted,
            bin: vec![2],
            start: vec![0],
            end: vec![shortened],
            kicked: vec![planned],
        });
        sim.shorten_steps(&[0]);
        let v_half = v0 + a * (0.5 * seconds(shortened));
        let x = x0 + v_half * seconds(drifted);
        // Equal up to round-off: 1e-12 relative.
        assert!((sim.particles.velocity[0] - v_half).norm() < 1e-12 * v_half.norm(), "{}", sim.particles.velocity[0]);
        assert!((sim.particles.position[0] - x).norm() < 1e-12 * x.norm(), "{} against {x}", sim.particles.position[0]);
        assert_eq!(sim.timeline.as_ref().map(|t| t.kicked[0]), Some(shortened));
    }
}
