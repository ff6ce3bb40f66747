//! Artificial conductivity of Price (2008, J. Comput. Phys. 227, 10040, eq. 28),
//! SPEC.md section 8.3: a diffusion of the specific internal energy,
//!
//! ```text
//! du_i/dt += sum_j (m_j / rho_ij) alpha_u v_sig,u (u_i - u_j) Fbar_ij
//! ```
//!
//! with `grad_i W = r_hat_ij F_ij` (F <= 0), Fbar_ij the mean of F at h_i and h_j
//! (the force loop's kernel-averaged derivative) and rho_ij the mean density, so
//! heat flows from the hotter particle to the cooler one and the pair terms cancel
//! in the total energy. The signal speed is Price's `sqrt(|P_i - P_j| / rho_ij)`,
//! which vanishes at a contact in pressure equilibrium only once the energies
//! there have been smoothed, or `|v_ij . r_hat_ij|` (Wadsley et al. 2008; Price et
//! al. 2018, sec. 2.2.3, their choice for gas in an external potential, where a
//! pressure gradient in equilibrium must not conduct). It acts on an ideal gas
//! only: an isothermal gas has no internal energy to diffuse.

use serde::{Deserialize, Serialize};

/// The signal speed of the conductivity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConductionSignal {
    /// `sqrt(|P_i - P_j| / rho_ij)` (Price 2008, eq. 28).
    #[default]
    Pressure,
    /// `|v_ij . r_hat_ij|` (Wadsley et al. 2008; Price et al. 2018).
    Velocity,
}

/// Price's conductivity with a constant coefficient alpha_u: a scene's
/// `[conductivity]` section (default alpha = 1, Price 2008 sec. 4, and his signal speed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Conductivity {
    pub alpha: f64,
    pub signal: ConductionSignal,
}

impl Default for Conductivity {
    fn default() -> Self {
        Self { alpha: 1.0, signal: ConductionSignal::Pressure }
    }
}

impl Conductivity {
    /// The pair's factor of `m_j Fbar_ij`: `alpha_u v_sig,u (u_i - u_j) / rho_ij`,
    /// from `du = u_i - u_j`, `dp = P_i - P_j`, `v_r = v_ij . r_hat_ij` and the
    /// mean density `rho_ij`.
    #[inline]
    pub fn pair(&self, du: f64, dp: f64, v_r: f64, rho_ij: f64) -> f64 {
        let inv_rho = 1.0 / rho_ij;
        let signal = match self.signal {
            ConductionSignal::Pressure => (dp.abs() * inv_rho).sqrt(),
            ConductionSignal::Velocity => v_r.abs(),
        };
        self.alpha * signal * du * inv_rho
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The factor is antisymmetric in the pair (so the energy exchanged cancels)
    /// and carries the sign of u_i - u_j (so, with F <= 0, the hotter particle cools).
    #[test]
    fn pair_factor_is_antisymmetric_and_follows_the_energy_difference() {
        for signal in [ConductionSignal::Pressure, ConductionSignal::Velocity] {
            let c = Conductivity { alpha: 1.0, signal };
            let forward = c.pair(0.7, 0.3, -0.2, 1.4);
            let backward = c.pair(-0.7, -0.3, 0.2, 1.4);
            assert_eq!(forward, -backward, "{signal:?}");
            assert!(forward > 0.0, "{signal:?}");
            assert_eq!(c.pair(0.0, 0.3, -0.2, 1.4), 0.0, "{signal:?}");
        }
    }

    /// The signal speeds are the papers': sqrt(|dP| / rho) and |v . r_hat|.
    #[test]
    fn signal_speeds_are_the_papers() {
        let pressure = Conductivity { alpha: 1.0, signal: ConductionSignal::Pressure };
        assert!((pressure.pair(1.0, -0.5, 3.0, 2.0) - 0.25_f64.sqrt() / 2.0).abs() < 1e-15);
        let velocity = Conductivity { alpha: 0.5, signal: ConductionSignal::Velocity };
        assert!((velocity.pair(1.0, -0.5, -3.0, 2.0) - 0.5 * 3.0 / 2.0).abs() < 1e-15);
    }
}
