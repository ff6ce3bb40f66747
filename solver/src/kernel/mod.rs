//! Smoothing kernels: the [`Kernel`] trait, the kernels' shapes, and the scene's
//! choice among them ([`SceneKernel`]).
//!
//! A kernel shape is its dimensionless profile f(q), q = r/h, with
//! `W(r, h) = NORM f(q) / h^2` and support 2h (SPEC.md sections 2 and 8.1). The hot
//! loops call the `_inv` forms, which take 1/h so that a pair costs no division.

pub mod cubic_spline;
pub mod wendland;

pub use cubic_spline::CubicSpline2D;
pub use wendland::{WendlandC2, WendlandC4, WendlandC6};

use serde::{Deserialize, Serialize};

/// Support radius of every kernel in units of h (W = 0 for r >= 2h).
pub const SUPPORT: f64 = 2.0;

/// A radially symmetric 2D smoothing kernel with compact support `SUPPORT * h`.
pub trait Kernel: Sync + Send + Copy + 'static {
    /// Support radius in units of h.
    const SUPPORT: f64 = SUPPORT;
    /// Which of the scene's kernels this is, so that a hot loop can be compiled
    /// for the kernel's shape rather than dispatch on it pair by pair.
    fn scene_kernel(&self) -> SceneKernel;
    /// W(r, h) from `inv_h` = 1/h.
    fn w_inv(&self, r: f64, inv_h: f64) -> f64;
    /// dW/dr at fixed h, from `inv_h` = 1/h.
    fn dw_dr_inv(&self, r: f64, inv_h: f64) -> f64;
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

/// A kernel given by its normalisation and shape; every shape is a [`Kernel`].
pub trait KernelShape: Sync + Send + Copy + 'static {
    /// The scene's name for this kernel.
    const SCENE_KERNEL: SceneKernel;
    /// W(r, h) = NORM f(r/h) / h^2 integrates to 1 over the plane.
    const NORM: f64;
    /// The shape f(q), zero for q >= 2.
    fn shape(&self, q: f64) -> f64;
    /// df/dq.
    fn shape_derivative(&self, q: f64) -> f64;
}

impl<T: KernelShape> Kernel for T {
    #[inline]
    fn scene_kernel(&self) -> SceneKernel {
        T::SCENE_KERNEL
    }
    #[inline]
    fn w_inv(&self, r: f64, inv_h: f64) -> f64 {
        T::NORM * inv_h * inv_h * self.shape(r * inv_h)
    }
    #[inline]
    fn dw_dr_inv(&self, r: f64, inv_h: f64) -> f64 {
        T::NORM * inv_h * inv_h * inv_h * self.shape_derivative(r * inv_h)
    }
}

/// The kernel a scene chooses (`[hydro] kernel`), dispatched at run time so that
/// the integrator is built once for all kernels; the pair loops (density, forces,
/// the Balsara switch) are built once per kernel shape ([`with_shape`]), since a
/// choice made pair by pair keeps the force loop from vectorising (2.2x its
/// time, criterion).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SceneKernel {
    /// Monaghan's (1992) cubic spline, the thesis's kernel.
    #[default]
    CubicSpline,
    /// Wendland C2 (Dehnen & Aly 2012).
    WendlandC2,
    /// Wendland C4 (Dehnen & Aly 2012).
    WendlandC4,
    /// Wendland C6 (Dehnen & Aly 2012).
    WendlandC6,
}

impl SceneKernel {
    /// Every kernel, in the order reports list them.
    pub const ALL: [SceneKernel; 4] =
        [SceneKernel::CubicSpline, SceneKernel::WendlandC2, SceneKernel::WendlandC4, SceneKernel::WendlandC6];

    /// The name scenes and reports use.
    pub fn name(self) -> &'static str {
        match self {
            SceneKernel::CubicSpline => "cubic_spline",
            SceneKernel::WendlandC2 => "wendland_c2",
            SceneKernel::WendlandC4 => "wendland_c4",
            SceneKernel::WendlandC6 => "wendland_c6",
        }
    }
}

/// Evaluates `$body` with `$shape` bound to the concrete kernel type behind
/// `$kernel` (any [`Kernel`]), so that a hot loop in `$body` is compiled once per
/// kernel shape instead of choosing the shape pair by pair.
macro_rules! with_shape {
    ($kernel:expr, |$shape:ident| $body:expr) => {
        match $crate::kernel::Kernel::scene_kernel(&$kernel) {
            $crate::kernel::SceneKernel::CubicSpline => {
                let $shape = $crate::kernel::CubicSpline2D;
                $body
            }
            $crate::kernel::SceneKernel::WendlandC2 => {
                let $shape = $crate::kernel::WendlandC2;
                $body
            }
            $crate::kernel::SceneKernel::WendlandC4 => {
                let $shape = $crate::kernel::WendlandC4;
                $body
            }
            $crate::kernel::SceneKernel::WendlandC6 => {
                let $shape = $crate::kernel::WendlandC6;
                $body
            }
        }
    };
}
pub(crate) use with_shape;

impl Kernel for SceneKernel {
    #[inline]
    fn scene_kernel(&self) -> SceneKernel {
        *self
    }
    #[inline]
    fn w_inv(&self, r: f64, inv_h: f64) -> f64 {
        match self {
            SceneKernel::CubicSpline => CubicSpline2D.w_inv(r, inv_h),
            SceneKernel::WendlandC2 => WendlandC2.w_inv(r, inv_h),
            SceneKernel::WendlandC4 => WendlandC4.w_inv(r, inv_h),
            SceneKernel::WendlandC6 => WendlandC6.w_inv(r, inv_h),
        }
    }
    #[inline]
    fn dw_dr_inv(&self, r: f64, inv_h: f64) -> f64 {
        match self {
            SceneKernel::CubicSpline => CubicSpline2D.dw_dr_inv(r, inv_h),
            SceneKernel::WendlandC2 => WendlandC2.dw_dr_inv(r, inv_h),
            SceneKernel::WendlandC4 => WendlandC4.dw_dr_inv(r, inv_h),
            SceneKernel::WendlandC6 => WendlandC6.dw_dr_inv(r, inv_h),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// Normalisation: the integral of W over the plane is 1 (SPEC.md sections 2
    /// and 8.1). Composite Simpson in r with 20 000 intervals is exact to ~1e-12
    /// for piecewise polynomials with breakpoints on the grid; 1e-6 leaves margin.
    #[test]
    fn every_kernel_integrates_to_one() {
        for k in SceneKernel::ALL {
            for &h in &[0.1, 1.0, 3.7] {
                let n = 20_000;
                let dr = SUPPORT * h / n as f64;
                let f = |r: f64| 2.0 * PI * r * k.w(r, h);
                let mut sum = f(0.0) + f(SUPPORT * h);
                for i in 1..n {
                    let weight = if i % 2 == 1 { 4.0 } else { 2.0 };
                    sum += weight * f(i as f64 * dr);
                }
                let integral = sum * dr / 3.0;
                assert!((integral - 1.0).abs() < 1e-6, "{}, h = {h}: {integral}", k.name());
            }
        }
    }

    /// Derivatives agree with central finite differences. Step 1e-6 h gives a
    /// truncation error ~1e-12 relative, round-off ~1e-10; tolerance 1e-6 of W(0)/h.
    #[test]
    fn derivatives_match_finite_differences() {
        for k in SceneKernel::ALL {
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
                assert!((fd_r - k.dw_dr(r, h)).abs() < 1e-6 * scale, "{}: dW/dr at r = {r}", k.name());
                assert!((fd_h - k.dw_dh(r, h)).abs() < 1e-6 * scale, "{}: dW/dh at r = {r}", k.name());
            }
        }
    }

    #[test]
    fn every_kernel_has_compact_support() {
        for k in SceneKernel::ALL {
            let h = 1.3;
            for r in [2.0 * h, 2.0 * h + 1e-12, 3.0 * h, 100.0] {
                assert_eq!(k.w(r, h), 0.0, "{}", k.name());
                assert_eq!(k.dw_dr(r, h), 0.0, "{}", k.name());
            }
            assert!(k.w(2.0 * h * (1.0 - 1e-9), h) > 0.0, "{}", k.name());
        }
    }

    /// A kernel that decreases monotonically (dW/dr <= 0 everywhere) gives a
    /// repulsive pressure force at every separation.
    #[test]
    fn every_kernel_decreases_monotonically() {
        for k in SceneKernel::ALL {
            for i in 0..=2000 {
                let r = i as f64 * 1e-3;
                assert!(k.dw_dr(r, 1.0) <= 0.0, "{} at r = {r}", k.name());
            }
        }
    }

    /// The run-time choice `scene` gives the same bits as the kernel type it names.
    fn same_bits(scene: SceneKernel, kernel: impl Kernel) {
        for i in 0..100 {
            let r = i as f64 * 0.02;
            assert_eq!(scene.w(r, 0.9).to_bits(), kernel.w(r, 0.9).to_bits(), "{}", scene.name());
            assert_eq!(scene.dw_dr(r, 0.9).to_bits(), kernel.dw_dr(r, 0.9).to_bits(), "{}", scene.name());
        }
    }

    #[test]
    fn scene_kernel_is_its_kernel_bit_for_bit() {
        same_bits(SceneKernel::CubicSpline, CubicSpline2D);
        same_bits(SceneKernel::WendlandC2, WendlandC2);
        same_bits(SceneKernel::WendlandC4, WendlandC4);
        same_bits(SceneKernel::WendlandC6, WendlandC6);
    }
}
