//! Smoothing kernels behind one small trait.
//!
//! The default is the 2D cubic spline of Monaghan (1992, ARA&A 30, 543), eq. (2.5)
//! in its 2D normalisation, as written in SPEC.md section 2. A Wendland kernel
//! (Dehnen & Aly 2012) can be added as another type implementing [`Kernel`].
//!
//! A kernel is its dimensionless shape f(q), q = r/h, with `W(r, h) = NORM f(q) / h^2`.
//! The hot loops call the `_inv` forms, which take 1/h so that a pair costs no
//! division.

/// A radially symmetric 2D smoothing kernel with compact support `SUPPORT * h`.
pub trait Kernel: Sync + Send + Copy + 'static {
    /// Support radius in units of h (W = 0 for r >= SUPPORT h).
    const SUPPORT: f64;
    /// Short name used in scenes and reports.
    const NAME: &'static str;
    /// Normalisation: W(r, h) = NORM f(r/h) / h^2 integrates to 1 over the plane.
    const NORM: f64;
    /// The shape f(q), zero for q >= SUPPORT.
    fn shape(&self, q: f64) -> f64;
    /// df/dq.
    fn shape_derivative(&self, q: f64) -> f64;
    /// W(r, h) from `inv_h` = 1/h.
    #[inline]
    fn w_inv(&self, r: f64, inv_h: f64) -> f64 {
        Self::NORM * inv_h * inv_h * self.shape(r * inv_h)
    }
    /// dW/dr at fixed h, from `inv_h` = 1/h.
    #[inline]
    fn dw_dr_inv(&self, r: f64, inv_h: f64) -> f64 {
        Self::NORM * inv_h * inv_h * inv_h * self.shape_derivative(r * inv_h)
    }
    /// W(r, h).
    #[inline]
    fn w(&self, r: f64, h: f64) -> f64 {
        self.w_inv(r, 1.0 / h)
    }
    /// dW/dr at fixed h.
    #[inline]
    fn dw_dr(&self, r: f64, h: f64) -> f64 {
        self.dw_dr_inv(r, 1.0 / h)
    }
    /// dW/dh at fixed r; in 2D, dW/dh = -(2 W + r dW/dr) / h.
    fn dw_dh(&self, r: f64, h: f64) -> f64 {
        -(2.0 * self.w(r, h) + r * self.dw_dr(r, h)) / h
    }
}

/// The 2D cubic spline (M4) kernel of Monaghan (1992), sigma = 10 / (7 pi), support 2h.
///
/// Its piecewise cubic `f = 1 - 1.5 q^2 + 0.75 q^3` (q < 1), `0.25 (2 - q)^3`
/// (1 <= q < 2) is written as `0.25 max(2 - q, 0)^3 - max(1 - q, 0)^3`, the same
/// polynomial on each piece, so that evaluating it needs no branch.
#[derive(Debug, Clone, Copy, Default)]
pub struct CubicSpline2D;

impl Kernel for CubicSpline2D {
    const SUPPORT: f64 = 2.0;
    const NAME: &'static str = "cubic_spline";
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
    use std::f64::consts::PI;

    /// Normalisation: the integral of W over the plane is 1 (SPEC.md section 2).
    /// Composite Simpson in r with 20 000 intervals is exact to ~1e-12 for a
    /// piecewise cubic with breakpoints on the grid, so 1e-6 leaves a wide margin.
    #[test]
    fn integrates_to_one() {
        let k = CubicSpline2D;
        for &h in &[0.1, 1.0, 3.7] {
            let n = 20_000;
            let dr = 2.0 * h / n as f64;
            let f = |r: f64| 2.0 * PI * r * k.w(r, h);
            let mut sum = f(0.0) + f(2.0 * h);
            for i in 1..n {
                let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
                sum += weight * f(i as f64 * dr);
            }
            let integral = sum * dr / 3.0;
            assert!((integral - 1.0).abs() < 1e-6, "h = {h}: {integral}");
        }
    }

    /// Derivatives agree with central finite differences. Step 1e-6 h gives a
    /// truncation error ~1e-12 relative, round-off ~1e-10; tolerance 1e-6.
    #[test]
    fn derivatives_match_finite_differences() {
        let k = CubicSpline2D;
        let h = 0.7;
        for i in 1..200 {
            let r = i as f64 * 0.01 * h;
            if (r / h - 1.0).abs() < 1e-3 || (r / h - 2.0).abs() < 1e-3 {
                continue;
            }
            let e = 1e-6 * h;
            let fd_r = (k.w(r + e, h) - k.w(r - e, h)) / (2.0 * e);
            let fd_h = (k.w(r, h + e) - k.w(r, h - e)) / (2.0 * e);
            let scale = k.w(0.0, h) / h;
            assert!((fd_r - k.dw_dr(r, h)).abs() < 1e-6 * scale, "dW/dr at r = {r}");
            assert!((fd_h - k.dw_dh(r, h)).abs() < 1e-6 * scale, "dW/dh at r = {r}");
        }
    }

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

    #[test]
    fn compact_support() {
        let k = CubicSpline2D;
        let h = 1.3;
        for r in [2.0 * h, 2.0 * h + 1e-12, 3.0 * h, 100.0] {
            assert_eq!(k.w(r, h), 0.0);
            assert_eq!(k.dw_dr(r, h), 0.0);
        }
        assert!(k.w(2.0 * h * (1.0 - 1e-9), h) > 0.0);
    }
}
