//! A viscosity coefficient alpha_i per particle that rises in shocks and decays
//! elsewhere (SPEC.md section 8.4): the simplified form (Borrow et al. 2022,
//! MNRAS 511, 2367, sec. 2.5, SPHENIX) of Cullen & Dehnen's (2010, MNRAS 408,
//! 669, sec. 3) shock indicator, after Morris & Monaghan (1997, J. Comput. Phys.
//! 136, 41). With H_i = S h_i the kernel's support radius:
//!
//! ```text
//! A_i       = H_i^2 max(0, -d(div v_i)/dt)   where div v_i < 0, else 0
//! alpha_loc = alpha_max A_i / (c_i^2 + A_i)
//! alpha_i   = alpha_loc                       if alpha_loc > alpha_i,
//!             else relaxes to alpha_loc over tau_i = H_i / (l c_i),
//! alpha_i   = max(alpha_i, alpha_min)
//! ```
//!
//! d(div v)/dt is the change of div v between a particle's last two force
//! evaluations over the time between them (SPHENIX's simplification of Cullen
//! & Dehnen's, which needs the velocity-gradient matrix). The relaxation is
//! taken implicitly, `alpha <- (alpha + alpha_loc dt/tau) / (1 + dt/tau)`
//! (Price et al. 2018, sec. 2.2.9), so it is stable for any step. A converging
//! flow that steepens (the gas ahead of a shock) raises alpha at once; steady
//! compression, rotation and shear (a Gresho vortex, a KH layer, a galactic
//! disk) let it decay to alpha_min.
//!
//! The scene's viscosity alpha and beta are the maxima: the pair term is
//! scaled by alpha_i / alpha_max (and by the Balsara factor if it is on), so
//! beta follows alpha in proportion as in Morris & Monaghan (beta = 2 alpha).

use serde::{Deserialize, Serialize};

/// The switch's parameters: the `time_dependent` table of a Monaghan viscosity
/// (defaults SPHENIX's: alpha_min = 0, l = 0.05).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TimeDependentViscosity {
    /// The floor of alpha_i.
    pub alpha_min: f64,
    /// The decay length l: alpha relaxes over 1/l sound-crossing times of the support.
    pub length: f64,
}

impl Default for TimeDependentViscosity {
    fn default() -> Self {
        Self { alpha_min: 0.0, length: 0.05 }
    }
}

/// What the switch reads of one particle at a force evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShockState {
    /// div v_i now.
    pub divergence: f64,
    /// d(div v_i)/dt since the last evaluation (0 at the first).
    pub divergence_rate: f64,
    pub sound_speed: f64,
    /// The support radius H_i = S h_i.
    pub support: f64,
    /// The time since the last evaluation.
    pub dt: f64,
}

impl TimeDependentViscosity {
    /// alpha_i after an evaluation, from its value `alpha` at the last one.
    pub fn evolve(&self, alpha: f64, alpha_max: f64, s: ShockState) -> f64 {
        let indicator = if s.divergence < 0.0 { s.support * s.support * (-s.divergence_rate).max(0.0) } else { 0.0 };
        let local = alpha_max * indicator / (s.sound_speed * s.sound_speed + indicator);
        let alpha = if local > alpha {
            local
        } else {
            let ratio = s.dt * self.length * s.sound_speed / s.support;
            (alpha + local * ratio) / (1.0 + ratio)
        };
        alpha.max(self.alpha_min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SWITCH: TimeDependentViscosity = TimeDependentViscosity { alpha_min: 0.1, length: 0.05 };

    fn state(divergence: f64, divergence_rate: f64, dt: f64) -> ShockState {
        ShockState { divergence, divergence_rate, sound_speed: 1.0, support: 0.1, dt }
    }

    /// Steepening compression raises alpha at once to alpha_loc; with A = c^2
    /// that is alpha_max / 2.
    #[test]
    fn a_steepening_compression_raises_alpha_to_its_local_value_at_once() {
        let indicator_equal_to_c2 = state(-1.0, -100.0, 1e-3);
        assert!((SWITCH.evolve(0.1, 2.0, indicator_equal_to_c2) - 1.0).abs() < 1e-12);
        assert!(SWITCH.evolve(0.1, 2.0, state(-1.0, -1e8, 1e-3)) > 1.99);
    }

    /// Expansion, steady compression and a compression that eases leave no
    /// indicator: alpha decays towards 0 over tau = H / (l c) = 2 here, and
    /// e-folds in about tau.
    #[test]
    fn without_a_steepening_compression_alpha_decays_over_tau() {
        for s in [state(1.0, -100.0, 0.01), state(-1.0, 0.0, 0.01), state(-1.0, 5.0, 0.01)] {
            let mut alpha = 2.0;
            for _ in 0..200 {
                alpha = SWITCH.evolve(alpha, 2.0, s);
            }
            let expected = 2.0 * (-1.0_f64).exp();
            assert!((alpha - 2.0 * (1.0f64 + 0.01 / 2.0).powi(-200)).abs() < 1e-12, "{s:?}: {alpha}");
            assert!((alpha - expected).abs() < 0.01 * expected, "{s:?}: {alpha} against {expected}");
        }
    }

    /// The implicit relaxation never overshoots alpha_loc or the floor, however
    /// long the step.
    #[test]
    fn a_long_step_relaxes_to_the_floor_without_overshooting() {
        assert_eq!(SWITCH.evolve(2.0, 2.0, state(1.0, 0.0, 1e12)), 0.1);
        let alpha = SWITCH.evolve(2.0, 2.0, state(-1.0, -50.0, 1e5));
        let local = 2.0 * 0.5 / 1.5;
        assert!(alpha >= local && alpha - local < 1e-3, "{alpha} against alpha_loc {local}");
    }
}
