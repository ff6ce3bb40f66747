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

    /// Reorders every field so that new index k holds old index `order[k]`.
    /// `scratch` is reused between calls so the step does not allocate.
    pub fn permute(&mut self, order: &[u32], scratch: &mut PermuteScratch) {
        permute_field(&mut self.id, order, &mut scratch.u64s);
        permute_field(&mut self.position, order, &mut scratch.vectors);
        permute_field(&mut self.velocity, order, &mut scratch.vectors);
        permute_field(&mut self.acceleration, order, &mut scratch.vectors);
        permute_field(&mut self.mass, order, &mut scratch.floats);
        permute_field(&mut self.h, order, &mut scratch.floats);
        permute_field(&mut self.density, order, &mut scratch.floats);
        permute_field(&mut self.pressure, order, &mut scratch.floats);
        permute_field(&mut self.sound_speed, order, &mut scratch.floats);
        permute_field(&mut self.internal_energy, order, &mut scratch.floats);
        permute_field(&mut self.internal_energy_rate, order, &mut scratch.floats);
        permute_field(&mut self.neighbour_count, order, &mut scratch.u32s);
        permute_field(&mut self.max_mu, order, &mut scratch.floats);
        permute_field(&mut self.omega, order, &mut scratch.floats);
    }
}

/// Reusable buffers for [`Particles::permute`].
#[derive(Debug, Default)]
pub struct PermuteScratch {
    u64s: Vec<u64>,
    u32s: Vec<u32>,
    floats: Vec<f64>,
    vectors: Vec<Vector2<f64>>,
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

fn permute_field<T: Copy>(field: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(order.iter().map(|&k| field[k as usize]));
    std::mem::swap(field, scratch);
}
