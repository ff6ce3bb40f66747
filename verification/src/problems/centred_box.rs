//! What the ideal-gas problems centred in the periodic box [-0.5, 0.5]^2 (the
//! Gresho vortex and the Sedov blast) share: their plan, run names and scene.

use crate::configuration::SchemeConfig;
use crate::problem::{scheme_name, ProblemError};
use crate::problems::viscosity::ViscositySetting;
use feather::scene::Scene;

/// Adiabatic index of both problems.
pub const GAMMA: f64 = 5.0 / 3.0;

/// What one mode runs: resolutions (particles across the box, increasing) and viscosity settings.
#[derive(Debug, Clone)]
pub struct Plan {
    pub resolutions: Vec<usize>,
    pub viscosities: Vec<ViscositySetting>,
}

/// `sph_64_monaghan`: names a run's folder and files.
pub fn case_name(scheme: &SchemeConfig, resolution: usize, viscosity: &ViscositySetting) -> String {
    format!("{scheme}_{resolution}_{}", viscosity.label)
}

/// One run of `problem`: the initial conditions `kind` on a hexagonal lattice of `resolution`
/// particles across with the further keys `initial_conditions`, ideal gas with [`GAMMA`], run
/// to `end` (one snapshot there) with the further `[time]` keys `time`.
pub struct BoxRun<'a> {
    pub problem: &'a str,
    pub kind: &'a str,
    pub initial_conditions: &'a str,
    pub time: &'a str,
    pub end: f64,
}

impl BoxRun<'_> {
    /// The validated scene for `scheme`, `resolution` and `viscosity`.
    pub fn scene(
        &self,
        scheme: &SchemeConfig,
        resolution: usize,
        viscosity: &ViscositySetting,
    ) -> Result<Scene, ProblemError> {
        let name = case_name(scheme, resolution, viscosity);
        let text = format!(
            r#"name = "{problem}_{name}"

[domain]
min = [-0.5, -0.5]
max = [0.5, 0.5]
periodic = [true, true]

[initial_conditions]
kind = "{kind}"
lattice = "hexagonal"
particles_across = {resolution}
{initial_conditions}

[hydro]
scheme = "{scheme}"

[viscosity]
{viscosity}

[eos]
kind = "ideal_gas"
gamma = {GAMMA:?}

[time]
end = {end:?}
{time}

[output]
snapshot_interval = {end:?}
"#,
            problem = self.problem,
            kind = self.kind,
            initial_conditions = self.initial_conditions,
            scheme = scheme_name(scheme.scheme),
            viscosity = viscosity.toml,
            end = self.end,
            time = self.time,
        );
        let scene = Scene::from_toml_str(&text, &name)
            .map_err(|e| ProblemError(format!("{}: bad scene: {e}", self.problem)))?;
        scheme.configure(scene)
    }
}
