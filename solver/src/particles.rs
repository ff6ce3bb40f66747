//! Structure-of-arrays particle store.
//!
//! Particles are reordered by neighbour-grid cell every step so that the hot loops
//! walk memory in order; `id` is the stable identity that survives the reordering.

use nalgebra::Vector2;

/// All per-particle fields, one array per field.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Particles {
    /// Stable identity (index in the initial conditions).
    pub id: Vec<u64>,
    pub position: Vec<Vector2<f64>>,
    pub velocity: Vec<Vector2<f64>>,
    /// Acceleration from the last force evaluation.
    pub acceleration: Vec<Vector2<f64>>,
    pub mass: Vec<f64>,
    /// Smoothing length h (kernel support 2h).
    pub h: Vec<f64>,
    pub density: Vec<f64>,
    pub pressure: Vec<f64>,
    pub sound_speed: Vec<f64>,
    /// Specific internal energy u (evolved only with an ideal-gas equation of state).
    pub internal_energy: Vec<f64>,
    /// du/dt from the last force evaluation.
    pub internal_energy_rate: Vec<f64>,
    /// Number of particles within 2 h_i, self included.
    pub neighbour_count: Vec<u32>,
    /// max_j |mu_ij| of the Monaghan viscosity, for the signal-speed time step.
    pub max_mu: Vec<f64>,
    /// The grad-h factor Omega_i (`crate::smoothing::density`); 1 under the count rule.
    pub omega: Vec<f64>,
}

impl Particles {
    /// Particles at the given positions, velocities, masses, smoothing lengths and
    /// internal energies; derived fields start at zero.
    pub fn new(
        position: Vec<Vector2<f64>>,
        velocity: Vec<Vector2<f64>>,
        mass: Vec<f64>,
        h: Vec<f64>,
        internal_energy: Vec<f64>,
    ) -> Self {
        let n = position.len();
        assert!(
            velocity.len() == n && mass.len() == n && h.len() == n && internal_energy.len() == n,
            "particle arrays must have equal length"
        );
        Self {
            id: (0..n as u64).collect(),
            position,
            velocity,
            acceleration: vec![Vector2::zeros(); n],
            mass,
            h,
            density: vec![0.0; n],
            pressure: vec![0.0; n],
            sound_speed: vec![0.0; n],
            internal_energy,
            internal_energy_rate: vec![0.0; n],
            neighbour_count: vec![0; n],
            max_mu: vec![0.0; n],
            omega: vec![1.0; n],
        }
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Reorders every field so that new index k holds old index `order[k]`,
    /// in place, one cycle of the permutation at a time and every field
    /// along it, so that no second copy of a field is needed and particles
    /// that keep their place cost one comparison. `scratch` is reused between
    /// calls so the step does not allocate.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        let done = &mut scratch.done;
        done.clear();
        done.resize(order.len(), false);
        for start in 0..order.len() {
            if done[start] || order[start] as usize == start {
                continue;
            }
            let first = self.record(start);
            let mut k = start;
            loop {
                done[k] = true;
                let source = order[k] as usize;
                if source == start {
                    self.set_record(k, first);
                    break;
                }
                let moved = self.record(source);
                self.set_record(k, moved);
                k = source;
            }
        }
    }

    /// Every field of particle k (the pattern names every field, so a new
    /// field must be added here and to [`Self::set_record`]).
    #[inline]
    fn record(&self, k: usize) -> Record {
        let Particles {
            id,
            position,
            velocity,
            acceleration,
            mass,
            h,
            density,
            pressure,
            sound_speed,
            internal_energy,
            internal_energy_rate,
            neighbour_count,
            max_mu,
            omega,
        } = self;
        Record {
            id: id[k],
            vectors: [position[k], velocity[k], acceleration[k]],
            scalars: [
                mass[k],
                h[k],
                density[k],
                pressure[k],
                sound_speed[k],
                internal_energy[k],
                internal_energy_rate[k],
                max_mu[k],
                omega[k],
            ],
            neighbour_count: neighbour_count[k],
        }
    }

    /// Sets every field of particle k.
    #[inline]
    fn set_record(&mut self, k: usize, r: Record) {
        self.id[k] = r.id;
        [self.position[k], self.velocity[k], self.acceleration[k]] = r.vectors;
        [
            self.mass[k],
            self.h[k],
            self.density[k],
            self.pressure[k],
            self.sound_speed[k],
            self.internal_energy[k],
            self.internal_energy_rate[k],
            self.max_mu[k],
            self.omega[k],
        ] = r.scalars;
        self.neighbour_count[k] = r.neighbour_count;
    }
}

/// Every field of one particle, as [`Particles::permute`] moves it.
#[derive(Debug, Clone, Copy)]
struct Record {
    id: u64,
    vectors: [Vector2<f64>; 3],
    scalars: [f64; 9],
    neighbour_count: u32,
}

/// Reusable buffer for [`Particles::permute`]: which places a cycle has filled.
#[derive(Debug, Default)]
pub struct PermuteScratch {
    done: Vec<bool>,
}

/// Reorders each of `fields` that holds one value per particle so that new index
/// k holds old index `order[k]`, and leaves the empty ones (a per-particle state
/// that is not in use) as they are.
pub fn permute_per_particle<'a>(fields: impl IntoIterator<Item = &'a mut Vec<f64>>, order: &[u32]) {
    for field in fields {
        if field.len() == order.len() {
            *field = order.iter().map(|&k| field[k as usize]).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The in-place permutation gives every field as a gather by `order` would.
    #[test]
    fn permute_moves_every_field_with_its_particle() {
        let n = 40;
        let value = |i: usize, field: usize| (i * 31 + field) as f64;
        let vector = |i: usize, field: usize| Vector2::new(value(i, field), -value(i, field));
        let mut particles = Particles::new(
            (0..n).map(|i| vector(i, 0)).collect(),
            (0..n).map(|i| vector(i, 1)).collect(),
            (0..n).map(|i| value(i, 2)).collect(),
            (0..n).map(|i| value(i, 3)).collect(),
            (0..n).map(|i| value(i, 4)).collect(),
        );
        particles.acceleration = (0..n).map(|i| vector(i, 5)).collect();
        for (field, values) in [
            &mut particles.density,
            &mut particles.pressure,
            &mut particles.sound_speed,
            &mut particles.internal_energy_rate,
            &mut particles.max_mu,
            &mut particles.omega,
        ]
        .into_iter()
        .enumerate()
        {
            *values = (0..n).map(|i| value(i, 6 + field)).collect();
        }
        particles.neighbour_count = (0..n as u32).map(|i| 3 * i).collect();
        // Fixed points, a long cycle and short ones.
        let order: Vec<u32> = (0..n as u32).map(|k| if k % 5 == 0 { k } else { (k * 7) % n as u32 }).collect();
        let mut sorted = order.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), n, "the test order must be a permutation");
        let gathered = {
            let mut expected = particles.clone();
            let p = &particles;
            let gather = |k: usize| p.record(order[k] as usize);
            for k in 0..n {
                expected.set_record(k, gather(k));
            }
            expected
        };
        particles.permute(&order, &mut PermuteScratch::default());
        assert_eq!(particles, gathered);
        assert_eq!(particles.id[1], 7);
    }
}
