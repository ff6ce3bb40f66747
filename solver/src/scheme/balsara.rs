//! The Balsara (1995, J. Comput. Phys. 121, 357, eq. 4.1) shear switch: the
//! pair viscosity Pi_ij is multiplied by f_ij = (f_i + f_j)/2 with
//!
//! ```text
//! f_i = |div v|_i / (|div v|_i + |curl v|_i + 1e-4 c_i / h_i)
//! ```
//!
//! so that viscosity acts in compression (f -> 1) and not in pure shear (f -> 0),
//! where constant-alpha viscosity damps Kelvin–Helmholtz modes and shears rotating
//! disks. The velocity derivatives are those of `crate::scheme::viscosity_factor`.

/// f_i from div v_i, curl v_i, the sound speed and the smoothing length.
#[inline]
pub fn balsara_factor(divergence: f64, curl: f64, sound_speed: f64, h: f64) -> f64 {
    let (divergence, curl) = (divergence.abs(), curl.abs());
    divergence / (divergence + curl + 1e-4 * sound_speed / h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f is 1 without shear, 0 without compression, 1/2 where they are equal,
    /// whatever their signs.
    #[test]
    fn factor_weighs_compression_against_shear() {
        assert!((balsara_factor(-2.0, 0.0, 1e-9, 1.0) - 1.0).abs() < 1e-12);
        assert_eq!(balsara_factor(0.0, 3.0, 1.0, 0.1), 0.0);
        assert!((balsara_factor(-1.0, 1.0, 1e-9, 1.0) - 0.5).abs() < 1e-12);
        assert_eq!(balsara_factor(1.0, -1.0, 1.0, 1.0), balsara_factor(-1.0, 1.0, 1.0, 1.0));
    }
}
