//! Scheme configurations: an SPH formulation with the ingredients of SPEC.md
//! section 8 chosen on top of it, as `feather verify --schemes` and the reports
//! name them: the formulation first, then the ingredients joined by `+`
//! (`sph`, `rpsph`, `sph+wendland_c4`, `sph+wendland_c4+n48`,
//! `sph+conductivity`, `sph+viscosity_switch`, `sph+density_h`,
//! `sph+viscosity_switch+conductivity_switch`).

use crate::problem::ProblemError;
use feather::kernel::SceneKernel;
use feather::scene::{EosChoice, Scene, SchemeChoice, ViscosityChoice};
use feather::scheme::{ConductionSignal, Conductivity, ConductivitySwitch, TimeDependentViscosity};
use feather::smoothing::{SmoothingKind, SmoothingRule};
use std::fmt;

/// What `modern` stands for: the combination that met the most quick-suite
/// thresholds among those measured (17 of 32 against standard SPH's 12:
/// Kelvin–Helmholtz, Gresho and Sod's order met; `results/README.md`, "The
/// modern configuration").
pub const MODERN: &str = "sph+wendland_c4+n56+viscosity_switch+density_h";

/// Which artificial conductivity a configuration adds (SPEC.md section 8.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConductivityIngredient {
    /// `conductivity`: Price's (2008) alpha_u = 1 with his signal speed.
    Price,
    /// `conductivity_velocity`: alpha_u = 1 with |v_ij . r_hat_ij|.
    Velocity,
    /// `conductivity_switch`: SPHENIX's coefficient per particle (maximum 1,
    /// default switch) with the mean of the two signal speeds (Borrow et al.
    /// 2022, sec. 2.6); it needs `viscosity_switch`, whose coefficients its
    /// limiter reads.
    Switched,
}

impl ConductivityIngredient {
    const ALL: [Self; 3] = [Self::Price, Self::Velocity, Self::Switched];

    fn name(self) -> &'static str {
        match self {
            Self::Price => "conductivity",
            Self::Velocity => "conductivity_velocity",
            Self::Switched => "conductivity_switch",
        }
    }

    fn conductivity(self) -> Conductivity {
        match self {
            Self::Price => Conductivity::constant(1.0, ConductionSignal::Pressure),
            Self::Velocity => Conductivity::constant(1.0, ConductionSignal::Velocity),
            Self::Switched => Conductivity {
                alpha: 1.0,
                signal: ConductionSignal::Combined,
                switch: Some(ConductivitySwitch::default()),
            },
        }
    }
}

/// A formulation and the ingredients added to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SchemeConfig {
    pub scheme: SchemeChoice,
    pub kernel: SceneKernel,
    /// The target neighbour number N_av (`n<N>`), or the problem's own.
    pub neighbours: Option<u32>,
    /// An artificial conductivity.
    pub conductivity: Option<ConductivityIngredient>,
    /// The time-dependent viscosity coefficient (`viscosity_switch`) with its
    /// default parameters, on top of the problem's Monaghan viscosity (whose
    /// alpha and beta become the maxima).
    pub viscosity_switch: bool,
    /// The smoothing length from the density with the grad-h terms
    /// (`density_h`), aiming at the same neighbour number N_av.
    pub density_h: bool,
}

impl SchemeConfig {
    /// The formulation alone, with the thesis's kernel and the problem's neighbour number.
    pub const fn plain(scheme: SchemeChoice) -> Self {
        Self {
            scheme,
            kernel: SceneKernel::CubicSpline,
            neighbours: None,
            conductivity: None,
            viscosity_switch: false,
            density_h: false,
        }
    }

    /// Parses a name such as `sph+wendland_c4+n48`, or `modern` ([`MODERN`]);
    /// the error says what is wrong in one line.
    pub fn parse(name: &str) -> Result<Self, String> {
        if name == "modern" {
            return Self::parse(MODERN);
        }
        let mut parts = name.split('+');
        let scheme = match parts.next().unwrap_or_default() {
            "sph" => SchemeChoice::Sph,
            "rpsph" => SchemeChoice::Rpsph,
            "pesph" => SchemeChoice::Pesph,
            other => {
                return Err(format!("`{name}`: unknown scheme `{other}`, expected `sph`, `rpsph` or `pesph` first"))
            }
        };
        let mut config = Self::plain(scheme);
        let (mut kernel_set, mut neighbours_set) = (false, false);
        for part in parts {
            let conductivity = ConductivityIngredient::ALL.into_iter().find(|c| c.name() == part);
            if part == "density_h" {
                if config.density_h {
                    return Err(format!("`{name}`: more than one density_h"));
                }
                config.density_h = true;
            } else if part == "viscosity_switch" {
                if config.viscosity_switch {
                    return Err(format!("`{name}`: more than one viscosity_switch"));
                }
                config.viscosity_switch = true;
            } else if let Some(conductivity) = conductivity {
                if config.conductivity.is_some() {
                    return Err(format!("`{name}`: more than one conductivity"));
                }
                config.conductivity = Some(conductivity);
            } else if let Some(kernel) = SceneKernel::ALL.into_iter().find(|k| k.name() == part) {
                if kernel_set {
                    return Err(format!("`{name}`: more than one kernel"));
                }
                (config.kernel, kernel_set) = (kernel, true);
            } else if let Some(n) = part.strip_prefix('n').and_then(|n| n.parse::<u32>().ok()) {
                if neighbours_set {
                    return Err(format!("`{name}`: more than one neighbour number"));
                }
                if !(8..=400).contains(&n) {
                    return Err(format!("`{name}`: neighbour number {n} outside 8..=400"));
                }
                (config.neighbours, neighbours_set) = (Some(n), true);
            } else {
                let kernels: Vec<&str> = SceneKernel::ALL.iter().map(|k| k.name()).collect();
                return Err(format!(
                    "`{name}`: unknown ingredient `{part}`, expected a kernel ({}), a neighbour number such as n48, \
                     conductivity, conductivity_velocity, conductivity_switch, viscosity_switch or density_h",
                    kernels.join(", ")
                ));
            }
        }
        if config.conductivity == Some(ConductivityIngredient::Switched) && !config.viscosity_switch {
            return Err(format!(
                "`{name}`: conductivity_switch needs viscosity_switch (its limiter reads the viscosity coefficients)"
            ));
        }
        Ok(config)
    }

    /// Whether this is the formulation alone (as the thesis ran it).
    pub fn is_plain(&self) -> bool {
        *self == Self::plain(self.scheme)
    }

    /// The configuration with the problem's own neighbour number (for a problem
    /// that varies it itself).
    pub fn without_neighbours(self) -> Self {
        Self { neighbours: None, ..self }
    }

    /// The configuration's name: the formulation, then its ingredients in a fixed order.
    pub fn name(&self) -> String {
        self.to_string()
    }

    /// The name in case names and tables: `modern` for [`MODERN`], [`Self::name`] otherwise.
    pub fn label(&self) -> String {
        if Self::parse(MODERN).is_ok_and(|modern| modern == *self) {
            "modern".to_string()
        } else {
            self.name()
        }
    }

    /// The configuration a `scene` runs: what [`Self::configure`] would have set
    /// to give its formulation, kernel, N_av, conductivity, viscosity switch and
    /// smoothing rule.
    pub fn of_scene(scene: &Scene) -> Self {
        let n_av = scene.smoothing.n_av;
        let time_dependent = match &scene.viscosity {
            ViscosityChoice::Monaghan(parameters) => parameters.time_dependent,
            _ => None,
        };
        Self {
            scheme: scene.hydro.scheme,
            kernel: scene.hydro.kernel,
            neighbours: (n_av != SmoothingRule::default().n_av).then_some(n_av.round() as u32),
            conductivity: ConductivityIngredient::ALL
                .into_iter()
                .find(|c| scene.conductivity == Some(c.conductivity())),
            viscosity_switch: time_dependent == Some(TimeDependentViscosity::default()),
            density_h: scene.smoothing.rule == SmoothingKind::Density,
        }
    }

    /// Sets the configuration on a problem's `scene` and validates it again.
    ///
    /// A neighbour number N replaces the smoothing rule by WK04's with N_av = N and
    /// the window [22, 42] of N_av = 32 scaled to it (the same fractions of N_av).
    /// The conductivity is set on an ideal gas only: an isothermal gas has no
    /// internal energy to conduct, so there the configuration runs without it.
    /// The viscosity switch acts on a Monaghan viscosity (with or without the
    /// Balsara factor); a problem without viscosity stays without.
    pub fn configure(&self, mut scene: Scene) -> Result<Scene, ProblemError> {
        scene.hydro.scheme = self.scheme;
        scene.hydro.kernel = self.kernel;
        if let (true, ViscosityChoice::Monaghan(parameters)) = (self.viscosity_switch, &mut scene.viscosity) {
            parameters.time_dependent = Some(TimeDependentViscosity::default());
        }
        if matches!(scene.eos, EosChoice::IdealGas(_)) {
            scene.conductivity = self.conductivity.map(ConductivityIngredient::conductivity);
        }
        if let Some(n) = self.neighbours {
            scene.smoothing = scaled_count_rule(n);
        }
        if self.density_h {
            scene.smoothing.rule = SmoothingKind::Density;
        }
        Scene::from_toml_str(&scene.to_toml(), &scene.name)
            .map_err(|e| ProblemError(format!("{}: scheme `{self}`: {e}", scene.name)))
    }
}

/// WK04's count rule with N_av = `n` and the window of N_av = 32 (22 to 42) in proportion.
fn scaled_count_rule(n: u32) -> SmoothingRule {
    let default = SmoothingRule::default();
    let scale = f64::from(n) / default.n_av;
    SmoothingRule {
        n_av: f64::from(n),
        n_min: (f64::from(default.n_min) * scale).round() as u32,
        n_max: (f64::from(default.n_max) * scale).round() as u32,
        ..default
    }
}

impl fmt::Display for SchemeConfig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self.scheme {
            SchemeChoice::Sph => "sph",
            SchemeChoice::Rpsph => "rpsph",
            SchemeChoice::Pesph => "pesph",
        })?;
        if self.kernel != SceneKernel::CubicSpline {
            write!(f, "+{}", self.kernel.name())?;
        }
        if let Some(n) = self.neighbours {
            write!(f, "+n{n}")?;
        }
        if let Some(conductivity @ (ConductivityIngredient::Price | ConductivityIngredient::Velocity)) =
            self.conductivity
        {
            write!(f, "+{}", conductivity.name())?;
        }
        if self.viscosity_switch {
            f.write_str("+viscosity_switch")?;
        }
        if self.conductivity == Some(ConductivityIngredient::Switched) {
            f.write_str("+conductivity_switch")?;
        }
        if self.density_h {
            f.write_str("+density_h")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for name in [
            "sph",
            "rpsph",
            "sph+wendland_c4",
            "rpsph+wendland_c2+n40",
            "sph+n24",
            "sph+conductivity",
            "sph+wendland_c4+n48+conductivity_velocity",
            "sph+viscosity_switch",
            "rpsph+wendland_c4+n56+conductivity+viscosity_switch",
            "sph+density_h",
            "sph+wendland_c6+n72+viscosity_switch+density_h",
            "sph+wendland_c4+n56+viscosity_switch+conductivity_switch+density_h",
        ] {
            assert_eq!(SchemeConfig::parse(name).unwrap().name(), name);
        }
        assert_eq!(SchemeConfig::parse("modern").unwrap().name(), MODERN);
        let reordered = SchemeConfig::parse("sph+n48+wendland_c6").unwrap();
        assert_eq!(reordered.name(), "sph+wendland_c6+n48");
    }

    #[test]
    fn bad_names_are_one_line_errors() {
        for (name, expected) in [
            ("gadget", "unknown scheme `gadget`"),
            ("wendland_c4+sph", "unknown scheme `wendland_c4`"),
            ("sph+wendland_c8", "unknown ingredient `wendland_c8`"),
            ("sph+wendland_c2+wendland_c4", "more than one kernel"),
            ("sph+n40+n48", "more than one neighbour number"),
            ("sph+conductivity+conductivity_velocity", "more than one conductivity"),
            ("sph+n4", "outside 8..=400"),
            ("sph+viscosity_switch+viscosity_switch", "more than one viscosity_switch"),
            ("sph+conductivity_switch", "conductivity_switch needs viscosity_switch"),
            ("sph+viscosity_switch+conductivity_switch+conductivity", "more than one conductivity"),
            ("sph+", "unknown ingredient ``"),
        ] {
            let error = SchemeConfig::parse(name).unwrap_err();
            assert!(error.contains(expected) && !error.contains('\n'), "{name}: {error}");
        }
    }

    #[test]
    fn a_configured_scene_names_its_configuration() {
        let base =
            Scene::from_file(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/sod.toml"))).unwrap();
        for name in [
            "sph",
            "rpsph+wendland_c2+n40",
            "sph+conductivity",
            "modern",
            "pesph+wendland_c4",
            "sph+viscosity_switch+conductivity_switch",
        ] {
            let config = SchemeConfig::parse(name).unwrap();
            let scene = config.configure(base.clone()).unwrap();
            assert_eq!(SchemeConfig::of_scene(&scene), config, "{name}");
            assert_eq!(SchemeConfig::of_scene(&scene).label(), name);
        }
    }

    /// The scaled window keeps WK04's fractions: N_av = 64 gives [44, 84].
    #[test]
    fn neighbour_number_scales_the_window() {
        let rule = scaled_count_rule(64);
        assert_eq!((rule.n_av, rule.n_min, rule.n_max), (64.0, 44, 84));
        assert_eq!(scaled_count_rule(32), SmoothingRule::default());
    }
}
