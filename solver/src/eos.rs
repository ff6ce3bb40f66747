//! Equations of state (SPEC.md section 4).

/// Pressure and sound speed from density and specific internal energy.
pub trait EquationOfState: Sync + Send + Copy + 'static {
    /// Whether the internal energy is evolved by the energy equation.
    const EVOLVES_ENERGY: bool;
    const NAME: &'static str;
    fn pressure(&self, density: f64, internal_energy: f64) -> f64;
    fn sound_speed(&self, density: f64, internal_energy: f64) -> f64;
}

/// Isothermal gas, P = c_s^2 rho, with a fixed sound speed (the galaxy scenes).
#[derive(Debug, Clone, Copy)]
pub struct Isothermal {
    pub sound_speed: f64,
}

impl EquationOfState for Isothermal {
    const EVOLVES_ENERGY: bool = false;
    const NAME: &'static str = "isothermal";

    #[inline]
    fn pressure(&self, density: f64, _: f64) -> f64 {
        self.sound_speed * self.sound_speed * density
    }

    #[inline]
    fn sound_speed(&self, _: f64, _: f64) -> f64 {
        self.sound_speed
    }
}

/// Locally isothermal gas: each particle keeps the sound speed it starts with,
/// P_i = c_i^2 rho_i, so layers of different temperature can sit in pressure
/// balance (the two-fluid Kelvin–Helmholtz test of the thesis's fig. 2.2). The
/// particle field `internal_energy` holds the fixed c_i^2 = P/rho and is not
/// evolved; linear perturbations of this gas behave as an ideal gas with gamma = 1.
#[derive(Debug, Clone, Copy)]
pub struct LocallyIsothermal;

impl EquationOfState for LocallyIsothermal {
    const EVOLVES_ENERGY: bool = false;
    const NAME: &'static str = "locally_isothermal";

    #[inline]
    fn pressure(&self, density: f64, sound_speed_squared: f64) -> f64 {
        density * sound_speed_squared
    }

    #[inline]
    fn sound_speed(&self, _: f64, sound_speed_squared: f64) -> f64 {
        sound_speed_squared.max(0.0).sqrt()
    }
}

/// Ideal gas, P = (gamma - 1) rho u, c = sqrt(gamma P / rho).
#[derive(Debug, Clone, Copy)]
pub struct IdealGas {
    pub gamma: f64,
}

impl EquationOfState for IdealGas {
    const EVOLVES_ENERGY: bool = true;
    const NAME: &'static str = "ideal_gas";

    #[inline]
    fn pressure(&self, density: f64, internal_energy: f64) -> f64 {
        (self.gamma - 1.0) * density * internal_energy
    }

    #[inline]
    fn sound_speed(&self, _: f64, internal_energy: f64) -> f64 {
        (self.gamma * (self.gamma - 1.0) * internal_energy.max(0.0)).sqrt()
    }
}

/// An isothermal gas with one sound speed or with each particle's own, chosen
/// when the scene is read: one type, so that one build of the integrator serves both.
#[derive(Debug, Clone, Copy)]
pub enum IsothermalGas {
    Uniform(Isothermal),
    Local(LocallyIsothermal),
}

impl EquationOfState for IsothermalGas {
    const EVOLVES_ENERGY: bool = false;
    const NAME: &'static str = "isothermal_gas";

    #[inline]
    fn pressure(&self, density: f64, internal_energy: f64) -> f64 {
        match self {
            Self::Uniform(gas) => gas.pressure(density, internal_energy),
            Self::Local(gas) => gas.pressure(density, internal_energy),
        }
    }

    #[inline]
    fn sound_speed(&self, density: f64, internal_energy: f64) -> f64 {
        match self {
            Self::Uniform(gas) => gas.sound_speed(density, internal_energy),
            Self::Local(gas) => gas.sound_speed(density, internal_energy),
        }
    }
}

/// Boltzmann constant over the hydrogen-atom mass, m^2 s^-2 K^-1 (CODATA 2018
/// k_B = 1.380649e-23 J/K; m_H = 1.6735575e-27 kg).
const BOLTZMANN_OVER_HYDROGEN_MASS: f64 = 1.380649e-23 / 1.6735575e-27;

/// Isothermal sound speed in km/s of gas at temperature T (K), by SPEC.md
/// section 1's convention c_s = sqrt(gamma k_B T / (mu m_H)), gamma = 5/3,
/// mu = 1.4, which pairs T = 5000 K with c_s = 7.0 km/s as the thesis does.
pub fn sound_speed_of_temperature(temperature: f64) -> f64 {
    (5.0 / 3.0 * BOLTZMANN_OVER_HYDROGEN_MASS * temperature / 1.4).sqrt() / 1000.0
}

#[cfg(test)]
mod tests {
    /// The thesis's pairing: 5000 K is 7 km/s (to the 0.1 km/s it quotes).
    #[test]
    fn thesis_temperature_pairing() {
        assert!((super::sound_speed_of_temperature(5000.0) - 7.0).abs() < 0.05);
    }
}
