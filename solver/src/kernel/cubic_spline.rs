//! The 2D cubic-spline (M4) kernel of Monaghan (1992, ARA&A 30, 543), eq. (2.5)
//! in its 2D normalisation, as written in SPEC.md section 2: the thesis's kernel.

use super::{KernelShape, SceneKernel};

/// The 2D cubic spline (M4) kernel of Monaghan (1992), sigma = 10 / (7 pi), support 2h.
///
/// Its piecewise cubic `f = 1 - 1.5 q^2 + 0.75 q^3` (q < 1), `0.25 (2 - q)^3`
/// (1 <= q < 2) is written as `0.25 max(2 - q, 0)^3 - max(1 - q, 0)^3`, the same
/// polynomial on each piece, so that evaluating it needs no branch.
#[derive(Debug, Clone, Copy, Default)]
pub struct CubicSpline2D;

impl KernelShape for CubicSpline2D {
    const SCENE_KERNEL: SceneKernel = SceneKernel::CubicSpline;
    const NORM: f64 = 10.0 / (7.0 * std::f64::consts::PI);

    #[inline]
    fn shape(&self, q: f64) -> f64 {
        let (outer, inner) = ((2.0 - q).max(0.0), (1.0 - q).max(0.0));
        0.25 * outer * outer * outer - inner * inner * inner
    }

    #[inline]
    fn shape_derivative(&self, q: f64) -> f64 {
        let (outer, inner) = ((2.0 - q).max(0.0), (1.0 - q).max(0.0));
        -0.75 * outer * outer + 3.0 * inner * inner
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free shape is Monaghan's piecewise cubic and its derivative: the
    /// same polynomials, so only rounding (a few ulp of values ~1) separates them.
    #[test]
    fn shape_is_the_piecewise_cubic() {
        let k = CubicSpline2D;
        for i in 0..=2500 {
            let q = i as f64 * 1e-3;
            let (f, df) = if q < 1.0 {
                (1.0 - 1.5 * q * q + 0.75 * q * q * q, -3.0 * q + 2.25 * q * q)
            } else if q < 2.0 {
                (0.25 * (2.0 - q).powi(3), -0.75 * (2.0 - q).powi(2))
            } else {
                (0.0, 0.0)
            };
            assert!((k.shape(q) - f).abs() < 1e-14, "f at q = {q}");
            assert!((k.shape_derivative(q) - df).abs() < 1e-14, "df/dq at q = {q}");
        }
    }
}
