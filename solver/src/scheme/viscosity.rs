//! Monaghan artificial viscosity (Monaghan & Gingold 1983; Monaghan 1992, eq. 4.1),
//! thesis eq. (2.12)–(2.13) in the corrected form of SPEC.md section 4:
//!
//! ```text
//! if v_ij . r_ij < 0:  mu_ij = h_ij (v_ij . r_ij) / (r_ij^2 + eta^2),  eta^2 = 0.01 h_ij^2
//!                      Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij
//! else                 Pi_ij = 0
//! ```
//! with arithmetic means h_ij, c_ij, rho_ij. Taking `min(v_ij . r_ij, 0)` in mu_ij
//! gives mu_ij = Pi_ij = 0 for receding pairs without a branch.

use crate::scheme::viscosity_factor::ViscositySwitches;

/// The pair viscosity term Pi_ij and |mu_ij| (for the signal-speed time step).
pub trait Viscosity: Sync + Send + Copy + 'static {
    const NAME: &'static str;
    /// Whether the force loop scales the pair term by the particles' factors
    /// (f_i + f_j)/2 (`crate::scheme::viscosity_factor`).
    const SWITCHED: bool = false;
    /// (alpha, beta), the maxima under a time-dependent coefficient, for the
    /// time-step criterion; zero when off.
    fn coefficients(&self) -> (f64, f64);
    /// The factors that scale the pair term, when [`Self::SWITCHED`].
    fn switches(&self) -> ViscositySwitches {
        ViscositySwitches::default()
    }
    /// Returns (Pi_ij, |mu_ij|) for separation `r_dot_v = v_ij . r_ij`, `r2 = r_ij^2`.
    fn pair(&self, r_dot_v: f64, r2: f64, h_ij: f64, c_ij: f64, rho_ij: f64) -> (f64, f64);
}

/// Monaghan viscosity with constant alpha and beta (thesis standard: 1 and 2).
#[derive(Debug, Clone, Copy)]
pub struct MonaghanViscosity {
    pub alpha: f64,
    pub beta: f64,
}

impl Viscosity for MonaghanViscosity {
    const NAME: &'static str = "monaghan";

    fn coefficients(&self) -> (f64, f64) {
        (self.alpha, self.beta)
    }

    #[inline]
    fn pair(&self, r_dot_v: f64, r2: f64, h_ij: f64, c_ij: f64, rho_ij: f64) -> (f64, f64) {
        let mu = h_ij * r_dot_v.min(0.0) / (r2 + 0.01 * h_ij * h_ij);
        (mu * (self.beta * mu - self.alpha * c_ij) / rho_ij, -mu)
    }
}

/// No artificial viscosity: the compiler removes the term.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoViscosity;

impl Viscosity for NoViscosity {
    const NAME: &'static str = "none";

    fn coefficients(&self) -> (f64, f64) {
        (0.0, 0.0)
    }

    #[inline]
    fn pair(&self, _: f64, _: f64, _: f64, _: f64, _: f64) -> (f64, f64) {
        (0.0, 0.0)
    }
}
