//! Standard SPH momentum equation of Wada & Koda (2004, MNRAS 349, 270), thesis
//! eq. (2.9), SPEC.md section 4:
//! `dv_i/dt = - sum_j m_j (P_i/rho_i^2 + P_j/rho_j^2 + Pi_ij) gW_ij`; with h from
//! the density, the grad-h form of Springel & Hernquist (2002, MNRAS 333, 649, eq. 8)
//! (SPEC.md section 8.2).

use super::Scheme;

/// Symmetric-pressure SPH (WK04); conserves linear and angular momentum exactly.
#[derive(Debug, Clone, Copy, Default)]
pub struct StandardSph;

impl Scheme for StandardSph {
    const NAME: &'static str = "sph";
    const CONSERVES_MOMENTUM: bool = true;

    #[inline]
    fn pressure_term(&self, p_i: f64, inv_rho2_i: f64, p_j: f64, inv_rho2_j: f64) -> f64 {
        p_i * inv_rho2_i + p_j * inv_rho2_j
    }

    /// Springel & Hernquist (2002, eq. 8): P_i/(Omega_i rho_i^2) at h_i, P_j/(Omega_j rho_j^2) at h_j.
    #[inline]
    fn pressure_terms(&self, p_i: f64, inv_rho2_i: f64, p_j: f64, inv_rho2_j: f64) -> (f64, f64) {
        (p_i * inv_rho2_i, p_j * inv_rho2_j)
    }
}
