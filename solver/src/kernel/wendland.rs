//! Wendland (1995) C2, C4 and C6 kernels in 2D, as tabulated by Dehnen & Aly
//! (2012, MNRAS 425, 1068, table 1), SPEC.md section 8.1.
//!
//! With support H = 2h and q = r/H, W = C/(pi H^2) g(q): C2 has C = 7 and
//! g = (1-q)^4 (1 + 4q), C4 has C = 9 and g = (1-q)^6 (1 + 6q + 35/3 q^2), C6 has
//! C = 78/7 and g = (1-q)^8 (1 + 8q + 25q^2 + 32q^3). Here each is written in
//! feather's s = r/h, f(s) = g(s/2), NORM = C/(4 pi), with t = max(1 - s/2, 0) so
//! that evaluating it needs no branch. Unlike the cubic spline they have no
//! pairing instability at any neighbour number (Dehnen & Aly, sec. 3).

use super::{KernelShape, SceneKernel};
use std::f64::consts::PI;

/// 1 - s/2 inside the support, 0 outside.
#[inline]
fn t(s: f64) -> f64 {
    (1.0 - 0.5 * s).max(0.0)
}

/// Wendland C2: f = t^4 (1 + 2s), df/ds = -5 s t^3.
#[derive(Debug, Clone, Copy, Default)]
pub struct WendlandC2;

impl KernelShape for WendlandC2 {
    const SCENE_KERNEL: SceneKernel = SceneKernel::WendlandC2;
    const NORM: f64 = 7.0 / (4.0 * PI);

    #[inline]
    fn shape(&self, s: f64) -> f64 {
        let t = t(s);
        let t2 = t * t;
        t2 * t2 * (1.0 + 2.0 * s)
    }

    #[inline]
    fn shape_derivative(&self, s: f64) -> f64 {
        let t = t(s);
        -5.0 * s * t * t * t
    }
}

/// Wendland C4: f = t^6 (1 + 3s + 35/12 s^2), df/ds = -14/3 s t^5 (1 + 5/2 s).
#[derive(Debug, Clone, Copy, Default)]
pub struct WendlandC4;

impl KernelShape for WendlandC4 {
    const SCENE_KERNEL: SceneKernel = SceneKernel::WendlandC4;
    const NORM: f64 = 9.0 / (4.0 * PI);

    #[inline]
    fn shape(&self, s: f64) -> f64 {
        let t = t(s);
        let t3 = t * t * t;
        t3 * t3 * (1.0 + s * (3.0 + s * (35.0 / 12.0)))
    }

    #[inline]
    fn shape_derivative(&self, s: f64) -> f64 {
        let t = t(s);
        let t2 = t * t;
        -(14.0 / 3.0) * s * (t2 * t2 * t) * (1.0 + 2.5 * s)
    }
}

/// Wendland C6: f = t^8 (1 + 4s + 25/4 s^2 + 4 s^3), df/ds = -11/2 s t^7 (1 + 7/2 s + 4 s^2).
#[derive(Debug, Clone, Copy, Default)]
pub struct WendlandC6;

impl KernelShape for WendlandC6 {
    const SCENE_KERNEL: SceneKernel = SceneKernel::WendlandC6;
    const NORM: f64 = 39.0 / (14.0 * PI);

    #[inline]
    fn shape(&self, s: f64) -> f64 {
        let t = t(s);
        let t2 = t * t;
        let t4 = t2 * t2;
        t4 * t4 * (1.0 + s * (4.0 + s * (6.25 + s * 4.0)))
    }

    #[inline]
    fn shape_derivative(&self, s: f64) -> f64 {
        let t = t(s);
        let t2 = t * t;
        let t4 = t2 * t2;
        -5.5 * s * (t4 * t2 * t) * (1.0 + s * (3.5 + s * 4.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Kernel;

    /// `kernel` is `c / (pi H^2) g(r / H)` with H = 2h, to rounding.
    fn check(kernel: impl Kernel, c: f64, g: fn(f64) -> f64) {
        let h = 0.8;
        let support = 2.0 * h;
        for i in 0..=1000 {
            let r = i as f64 * 1e-3 * support;
            let expected = c / (PI * support * support) * g(r / support);
            let w = kernel.w(r, h);
            assert!((w - expected).abs() < 1e-13 * kernel.w(0.0, h), "r = {r}: {w} vs {expected}");
        }
    }

    /// Each kernel is Dehnen & Aly's table-1 entry written in q = r/H, H = 2h.
    #[test]
    fn kernels_are_dehnen_and_aly_table_1() {
        check(WendlandC2, 7.0, |q| (1.0 - q).powi(4) * (1.0 + 4.0 * q));
        check(WendlandC4, 9.0, |q| (1.0 - q).powi(6) * (1.0 + 6.0 * q + 35.0 / 3.0 * q * q));
        check(WendlandC6, 78.0 / 7.0, |q| (1.0 - q).powi(8) * (1.0 + 8.0 * q + 25.0 * q * q + 32.0 * q * q * q));
    }
}
