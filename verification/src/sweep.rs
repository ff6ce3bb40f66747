//! `feather sweep`: a base galaxy scene and lists of overrides (temperature,
//! spiral strength, particle number, scheme, seed, time stepping); every
//! combination is one case. A case with strength 0 (no spiral) is the control
//! of the cases that differ from it in strength alone. Cases run in parallel jobs or, with `--emit-jobs`, as one
//! self-contained shell command each (for GNU parallel or a Slurm job array),
//! and a summary step gathers each case's `result.json` into a CSV and a
//! Markdown table, and a montage of the cases' maps at the comparison time.

use crate::configuration::SchemeConfig;
use crate::kept_case::comparison_map;
use crate::plot::{write_map_montage_png, write_png, MapImage, Panel, Series, Style};
use feather::analysis::minimum_curves;
use feather::scene::{EosChoice, InitialConditions, PotentialChoice, Scene, Steps};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// A sweep file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Names the output folder.
    pub name: String,
    /// The base scene, relative to the sweep file.
    pub base: PathBuf,
    #[serde(default)]
    pub overrides: Overrides,
}

/// Lists of values; an empty list keeps the base scene's value.
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overrides {
    /// Gas temperature, K.
    #[serde(default)]
    pub temperature: Vec<f64>,
    /// Spiral strength eps0.
    #[serde(default)]
    pub strength: Vec<f64>,
    /// Number of particles.
    #[serde(default)]
    pub particles: Vec<usize>,
    /// Scheme configurations (`crate::configuration`), each setting the
    /// formulation, kernel, neighbour number and switches as `feather verify
    /// --schemes` does: `sph`, `rpsph`, `modern`, or any other whose name has
    /// no `_` or `-`, which case names use between and within settings.
    #[serde(default)]
    pub scheme: Vec<String>,
    #[serde(default)]
    pub seed: Vec<u64>,
    /// Global or individual time steps.
    #[serde(default)]
    pub steps: Vec<Steps>,
}

/// One override value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Setting {
    Temperature(f64),
    Strength(f64),
    Particles(usize),
    Scheme(SchemeConfig),
    Seed(u64),
    Steps(Steps),
}

impl Setting {
    /// `key-value`, for folder names and tables.
    pub fn label(&self) -> String {
        match self {
            Setting::Temperature(t) => format!("temperature-{t}"),
            Setting::Strength(e) => format!("strength-{e}"),
            Setting::Particles(n) => format!("particles-{n}"),
            Setting::Scheme(s) => format!("scheme-{}", s.label()),
            Setting::Seed(s) => format!("seed-{s}"),
            Setting::Steps(Steps::Global) => "steps-global".to_string(),
            Setting::Steps(Steps::Individual) => "steps-individual".to_string(),
        }
    }

    fn apply(&self, scene: &mut Scene) -> Result<(), String> {
        match (self, &mut scene.eos, &mut scene.potential, &mut scene.initial_conditions) {
            (Setting::Temperature(t), EosChoice::Isothermal(p), _, _) => {
                p.temperature = Some(*t);
                p.sound_speed = None;
            }
            (Setting::Strength(e), _, PotentialChoice::SpiralGalaxy(g), _) => g.strength = *e,
            (Setting::Particles(n), _, _, InitialConditions::Disk(d)) => d.particles = *n,
            (Setting::Seed(s), _, _, InitialConditions::Disk(d)) => d.seed = *s,
            (Setting::Scheme(s), _, _, _) => *scene = s.configure(scene.clone()).map_err(|e| e.to_string())?,
            (Setting::Steps(s), _, _, _) => scene.time.steps = *s,
            _ => return Err(format!("override {} does not apply to this base scene", self.label())),
        }
        Ok(())
    }
}

/// The setting of a `scheme` override, or why it cannot name a case.
fn scheme_setting(name: &str) -> Result<Setting, String> {
    let config = SchemeConfig::parse(name).map_err(|e| format!("overrides.scheme: {e}"))?;
    let label = config.label();
    if label.contains(['_', '-']) {
        return Err(format!(
            "overrides.scheme: `{name}` would name its cases `scheme-{label}`, but case names use `_` and `-` \
             between and within settings; use sph, rpsph, pesph, modern or a configuration without them"
        ));
    }
    Ok(Setting::Scheme(config))
}

/// One case: its settings and the resolved scene.
#[derive(Debug, Clone)]
pub struct Case {
    pub name: String,
    pub settings: Vec<Setting>,
    pub scene: Scene,
}

impl SweepFile {
    /// Reads a sweep file; errors are one line naming the file and the key.
    pub fn from_file(path: &Path) -> Result<Self, String> {
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read sweep file: {e}", path.display()))?;
        let deserializer =
            toml::Deserializer::parse(&text).map_err(|e| format!("{}: {}", path.display(), e.message().trim()))?;
        let mut sweep: SweepFile = serde_path_to_error::deserialize(deserializer).map_err(|e| {
            let key = e.path().to_string();
            format!("{}: {key}: {}", path.display(), e.into_inner().message().trim().replace('\n', " "))
        })?;
        if let Some(dir) = path.parent() {
            sweep.base = dir.join(&sweep.base);
        }
        Ok(sweep)
    }

    /// Every combination of the override lists, in a fixed order.
    pub fn cases(&self) -> Result<Vec<Case>, String> {
        let base = Scene::from_file(&self.base).map_err(|e| e.to_string())?;
        let o = &self.overrides;
        let axes: Vec<Vec<Setting>> = [
            o.temperature.iter().map(|&t| Setting::Temperature(t)).collect::<Vec<_>>(),
            o.strength.iter().map(|&e| Setting::Strength(e)).collect(),
            o.particles.iter().map(|&n| Setting::Particles(n)).collect(),
            o.scheme.iter().map(|name| scheme_setting(name)).collect::<Result<Vec<_>, _>>()?,
            o.seed.iter().map(|&s| Setting::Seed(s)).collect(),
            o.steps.iter().map(|&s| Setting::Steps(s)).collect(),
        ]
        .into_iter()
        .filter(|axis| !axis.is_empty())
        .collect();
        let mut combinations: Vec<Vec<Setting>> = vec![Vec::new()];
        for axis in &axes {
            combinations =
                combinations.iter().flat_map(|c| axis.iter().map(move |s| [c.clone(), vec![*s]].concat())).collect();
        }
        combinations
            .into_iter()
            .map(|settings| {
                let mut scene = base.clone();
                for s in &settings {
                    s.apply(&mut scene)?;
                }
                let name = if settings.is_empty() {
                    "base".to_string()
                } else {
                    settings.iter().map(Setting::label).collect::<Vec<_>>().join("_")
                };
                scene.name = format!("{}-{name}", self.name);
                // Re-validate the changed scene, with temperatures resolved to sound speeds.
                let scene = Scene::from_toml_str(&scene.to_toml(), &name).map_err(|e| e.to_string())?;
                Ok(Case { name, settings, scene })
            })
            .collect()
    }
}

/// Every numeric field of a JSON value, flattened to `a.b.c` keys in order.
pub fn numeric_fields(value: &serde_json::Value, prefix: &str, out: &mut Vec<(String, f64)>) {
    match value {
        serde_json::Value::Number(n) => out.push((prefix.to_string(), n.as_f64().unwrap_or(f64::NAN))),
        serde_json::Value::Object(map) => {
            for (k, v) in map {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                numeric_fields(v, &key, out);
            }
        }
        _ => {}
    }
}

/// The summary of finished cases: (CSV, Markdown), columns `case` then the union
/// of numeric result fields in first-seen order. A case without `result.json`
/// is listed with empty cells.
pub fn summarize(out_dir: &Path, cases: &[Case]) -> Result<(String, String), String> {
    let mut rows: Vec<(String, Vec<(String, f64)>)> = Vec::new();
    let mut columns: Vec<String> = Vec::new();
    for case in cases {
        let path = out_dir.join(&case.name).join("result.json");
        let mut fields = Vec::new();
        if let Ok(text) = std::fs::read_to_string(&path) {
            let value: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            numeric_fields(&value, "", &mut fields);
        }
        for (k, _) in &fields {
            if !columns.contains(k) {
                columns.push(k.clone());
            }
        }
        rows.push((case.name.clone(), fields));
    }
    let cell = |fields: &[(String, f64)], column: &str| {
        fields.iter().find(|(k, _)| k == column).map(|(_, v)| format!("{v}")).unwrap_or_default()
    };
    let mut csv = format!("case,{}\n", columns.join(","));
    let mut md = format!("| case | {} |\n|---|{}\n", columns.join(" | "), "---|".repeat(columns.len()));
    for (name, fields) in &rows {
        let cells: Vec<String> = columns.iter().map(|c| cell(fields, c)).collect();
        csv.push_str(&format!("{name},{}\n", cells.join(",")));
        let short: Vec<String> = columns
            .iter()
            .map(|c| fields.iter().find(|(k, _)| k == c).map(|(_, v)| short_number(*v)).unwrap_or_default())
            .collect();
        md.push_str(&format!("| {name} | {} |\n", short.join(" | ")));
    }
    Ok((csv, md))
}

/// Four decimals, or four significant digits in exponent form for magnitudes
/// below 1e-3 (time steps), which four decimals would show as 0.
fn short_number(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-3 {
        format!("{v:.3e}")
    } else {
        format!("{v:.4}")
    }
}

/// The setting positions whose value differs between cases (a case's title in
/// the montage names only these; every case has the same settings in order).
fn varying_settings(cases: &[Case]) -> Vec<usize> {
    let axes = cases.first().map_or(0, |c| c.settings.len());
    (0..axes)
        .filter(|&axis| {
            let first = cases[0].settings[axis].label();
            cases.iter().any(|c| c.settings[axis].label() != first)
        })
        .collect()
}

/// Grid columns of the montage: the length of the last override list with more
/// than one value (the fastest-varying setting, so each row holds one value of
/// the others), or a near-square grid when that is longer than six.
pub fn montage_columns(cases: &[Case]) -> usize {
    let columns = varying_settings(cases).last().map_or(1, |&axis| {
        let mut labels: Vec<String> = cases.iter().map(|c| c.settings[axis].label()).collect();
        labels.sort();
        labels.dedup();
        labels.len()
    });
    if columns > 6 {
        (cases.len() as f64).sqrt().ceil() as usize
    } else {
        columns
    }
}

/// The cases a montage draws, one panel per setting of the study: with several
/// seeds the first seed's only, and with controls (eps0 = 0) beside cases with
/// the spiral on, not the controls.
pub fn montage_cases(cases: &[Case]) -> Vec<Case> {
    let seed = |c: &Case| c.settings.iter().find_map(|s| if let Setting::Seed(k) = s { Some(*k) } else { None });
    let first_seed = cases.first().and_then(seed);
    let control = |c: &Case| c.settings.contains(&Setting::Strength(0.0));
    let with_spiral = cases.iter().any(|c| !control(c));
    cases.iter().filter(|c| seed(c) == first_seed && !(with_spiral && control(c))).cloned().collect()
}

/// `montage.png` in `out_dir`: the surface-density map at the comparison time
/// (`crate::kept_case::comparison_map`: the full map, else a kept case's coarse
/// copy) of each finished case of [`montage_cases`], on one colour scale,
/// titled by its settings, with the potential minima over it. Cases without a
/// result or a map are left out; Ok(false) when none is left.
pub fn write_montage(out_dir: &Path, sweep_name: &str, cases: &[Case]) -> Result<bool, String> {
    let cases = &montage_cases(cases)[..];
    let mut maps = Vec::new();
    let mut comparison_myr = f64::NAN;
    let varying = varying_settings(cases);
    for case in cases {
        let Some(map) = comparison_map(&out_dir.join(&case.name))? else { continue };
        comparison_myr = map.time_myr;
        let title = varying.iter().map(|&axis| case.settings[axis].label()).collect::<Vec<_>>().join(", ");
        let image = MapImage {
            extent: map.extent,
            length_unit: "kpc".to_string(),
            nx: map.nx,
            ny: map.ny,
            values: map.sigma,
            label: "surface density (disk mass / kpc^2)".to_string(),
            range: None,
        };
        maps.push((title, image));
    }
    let Some(first) = cases.first() else { return Ok(false) };
    if maps.is_empty() {
        return Ok(false);
    }
    let PotentialChoice::SpiralGalaxy(parameters) = first.scene.potential else {
        return Err(format!("sweep `{sweep_name}` has no spiral galaxy potential"));
    };
    let overlays = minimum_curves(&parameters.potential(), 0.3, 6.0, 400);
    let fixed: Vec<String> = (0..first.settings.len())
        .filter(|axis| !varying.contains(axis))
        .map(|axis| first.settings[axis].label())
        .collect();
    let fixed = if fixed.is_empty() { String::new() } else { format!(" ({})", fixed.join(", ")) };
    let title = format!("{sweep_name}{fixed}: surface density at t = {comparison_myr:.1} Myr, pattern frame");
    let path = out_dir.join("montage.png");
    write_map_montage_png(&path, &maps, &overlays, montage_columns(cases), &title)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(true)
}

/// `structure.png` in `out_dir`: every finished case's interarm statistic
/// against time (from its `analysis.csv`) on a logarithmic axis, controls
/// (eps0 = 0) dashed, one panel per scheme when the scheme varies. It reads only
/// what a sweep kept in `results/` holds, so it can be drawn again there.
/// Ok(false) when no case has an analysis.
pub fn write_structure_plot(out_dir: &Path, sweep_name: &str, cases: &[Case]) -> Result<bool, String> {
    let varying = varying_settings(cases);
    let is_scheme = |axis: usize| matches!(cases[0].settings[axis], Setting::Scheme(_));
    let mut panels: Vec<Panel> = Vec::new();
    for case in cases {
        let path = out_dir.join(&case.name).join("analysis.csv");
        if !path.exists() {
            continue;
        }
        let columns = crate::csv::read_columns(&path, &["time_myr", "interarm_variance"])?;
        let scheme = varying.iter().find(|&&a| is_scheme(a)).map(|&a| case.settings[a].label()).unwrap_or_default();
        let label = varying.iter().filter(|&&a| !is_scheme(a)).map(|&a| case.settings[a].label()).collect::<Vec<_>>();
        let control = case.settings.contains(&Setting::Strength(0.0));
        let series = Series {
            label: label.join(", "),
            points: columns[0].iter().copied().zip(columns[1].iter().copied()).collect(),
            style: if control { Style::Dashed } else { Style::Line },
        };
        let title = if scheme.is_empty() { sweep_name.to_string() } else { format!("{sweep_name}: {scheme}") };
        match panels.iter_mut().find(|p| p.title == title) {
            Some(panel) => panel.series.push(series),
            None => panels.push(Panel {
                title,
                x_label: "time (Myr)".to_string(),
                y_label: "interarm statistic (controls dashed)".to_string(),
                log_x: false,
                log_y: true,
                series: vec![series],
            }),
        }
    }
    if panels.is_empty() {
        return Ok(false);
    }
    let path = out_dir.join("structure.png");
    let columns = panels.len();
    write_png(&path, &panels, columns).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use feather::kernel::SceneKernel;
    use feather::scene::SchemeChoice;
    use feather::smoothing::SmoothingKind;

    fn sweep(overrides: &str) -> SweepFile {
        let dir = tempfile::tempdir().unwrap().keep();
        let path = dir.join("s.toml");
        let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/galaxy_standard.toml");
        std::fs::write(
            &path,
            format!("name = \"t\"\nbase = {:?}\n[overrides]\n{overrides}", base.display().to_string()),
        )
        .unwrap();
        SweepFile::from_file(&path).unwrap()
    }

    #[test]
    fn cases_are_the_product_of_the_override_lists() {
        let cases =
            sweep("temperature = [5e4, 6e4]\nscheme = [\"sph\", \"rpsph\"]\nstrength = [0.05]").cases().unwrap();
        let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "temperature-50000_strength-0.05_scheme-sph",
                "temperature-50000_strength-0.05_scheme-rpsph",
                "temperature-60000_strength-0.05_scheme-sph",
                "temperature-60000_strength-0.05_scheme-rpsph"
            ]
        );
        let last = &cases[3].scene;
        assert_eq!(last.hydro.scheme, SchemeChoice::Rpsph);
        assert_eq!(last.time.steps, Steps::Global);
        let individual = sweep("steps = [\"individual\"]").cases().unwrap();
        assert_eq!(individual[0].name, "steps-individual");
        assert_eq!(individual[0].scene.time.steps, Steps::Individual);
        let EosChoice::Isothermal(eos) = last.eos else { panic!("isothermal base") };
        assert_eq!(eos.temperature, Some(6e4));
        assert!((eos.sound_speed() - feather::eos::sound_speed_of_temperature(6e4)).abs() < 1e-12);
        let PotentialChoice::SpiralGalaxy(g) = last.potential else { panic!("galaxy base") };
        assert_eq!(g.strength, 0.05);
    }

    #[test]
    fn a_scheme_override_sets_a_whole_configuration() {
        let cases = sweep("scheme = [\"sph\", \"modern\"]").cases().unwrap();
        assert_eq!(cases[0].name, "scheme-sph");
        assert_eq!(cases[1].name, "scheme-modern");
        let modern = &cases[1].scene;
        assert_eq!((modern.hydro.scheme, modern.hydro.kernel), (SchemeChoice::Sph, SceneKernel::WendlandC4));
        assert_eq!(modern.smoothing.rule, SmoothingKind::Density);
        let e = sweep("scheme = [\"sph+wendland_c4\"]").cases().unwrap_err();
        assert!(e.contains("scheme-sph+wendland_c4") && !e.contains('\n'), "{e}");
        let e = sweep("scheme = [\"sph+colour\"]").cases().unwrap_err();
        assert!(e.contains("overrides.scheme") && e.contains("colour"), "{e}");
    }

    #[test]
    fn unknown_override_is_a_one_line_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("s.toml");
        std::fs::write(&path, "name = \"t\"\nbase = \"x.toml\"\n[overrides]\ncolour = [1]\n").unwrap();
        let e = SweepFile::from_file(&path).unwrap_err();
        assert!(e.contains("overrides.colour") && !e.contains('\n'), "{e}");
    }

    #[test]
    fn montage_has_a_column_per_value_of_the_fastest_setting() {
        let cases = sweep("temperature = [5e4, 6e4, 7e4]\nscheme = [\"sph\", \"rpsph\"]").cases().unwrap();
        assert_eq!(montage_columns(&cases), 2);
        let cases = sweep("strength = [0.05, 0.1, 0.15]\nscheme = [\"sph\"]").cases().unwrap();
        assert_eq!(montage_columns(&cases), 3);
    }

    #[test]
    fn montage_draws_the_first_seed_with_the_spiral_on() {
        let cases = sweep("temperature = [5e4, 6e4]\nstrength = [0.1, 0.0]\nseed = [2, 1]").cases().unwrap();
        let names: Vec<String> = montage_cases(&cases).into_iter().map(|c| c.name).collect();
        assert_eq!(names, ["temperature-50000_strength-0.1_seed-2", "temperature-60000_strength-0.1_seed-2"]);
        let controls = sweep("strength = [0.0]\nseed = [1, 2]").cases().unwrap();
        let names: Vec<String> = montage_cases(&controls).into_iter().map(|c| c.name).collect();
        assert_eq!(names, ["strength-0_seed-1"], "a study of controls alone draws them");
        assert_eq!(montage_cases(&sweep("").cases().unwrap()).len(), 1);
    }

    #[test]
    fn short_numbers_keep_small_values_visible() {
        assert_eq!(short_number(74.8), "74.8000");
        assert_eq!(short_number(0.0), "0.0000");
        assert_eq!(short_number(2.093e-7), "2.093e-7");
        assert_eq!(short_number(-0.5), "-0.5000");
    }

    #[test]
    fn montage_reads_each_cases_map_at_the_comparison_time() {
        let s = sweep("temperature = [5e4, 6e4, 7e4]");
        let cases = s.cases().unwrap();
        let out = tempfile::tempdir().unwrap();
        assert!(!write_montage(out.path(), "t", &cases).unwrap(), "no finished case, no montage");
        for case in &cases[..2] {
            let dir = out.path().join(&case.name);
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join("result.json"), r#"{"comparison": {"index": 3}}"#).unwrap();
            std::fs::write(dir.join("analysis.csv"), "time_myr\n22.4\n").unwrap();
            let mut w = feather::io::npz::NpzWriter::create(&dir.join("map_0003.npz")).unwrap();
            let values: Vec<f64> = (0..64 * 64).map(|k| 1.0 + (k % 7) as f64).collect();
            w.add_f64("sigma", &[64, 64], &values).unwrap();
            w.add_f64("extent", &[4], &[-6.0, 6.0, -6.0, 6.0]).unwrap();
            w.add_f64("time_myr", &[], &[22.4]).unwrap();
            w.finish().unwrap();
        }
        assert!(write_montage(out.path(), "t", &cases).unwrap());
        assert!(out.path().join("montage.png").exists());
        std::fs::remove_file(out.path().join(&cases[1].name).join("map_0003.npz")).unwrap();
        assert!(write_montage(out.path(), "t", &cases).unwrap(), "the case that kept its map");
        let dir = out.path().join(&cases[0].name);
        crate::kept_case::keep_case(&dir, &out.path().join("kept").join(&cases[0].name), true).unwrap();
        assert!(write_montage(&out.path().join("kept"), "t", &cases).unwrap(), "a kept case's coarse map");
        std::fs::remove_file(dir.join("map_0003.npz")).unwrap();
        assert!(!write_montage(out.path(), "t", &cases).unwrap(), "no map left, no montage");
        std::fs::write(out.path().join(&cases[0].name).join("map_0003.npz"), "not an npz").unwrap();
        let e = write_montage(out.path(), "t", &cases).unwrap_err();
        assert!(e.contains("map_0003.npz"), "{e}");
    }

    #[test]
    fn structure_plot_reads_each_cases_analysis() {
        let cases = sweep("strength = [0.1, 0.0]\nscheme = [\"sph\", \"rpsph\"]").cases().unwrap();
        let out = tempfile::tempdir().unwrap();
        assert!(!write_structure_plot(out.path(), "t", &cases).unwrap(), "no analysis, no plot");
        for (k, case) in cases.iter().enumerate() {
            let dir = out.path().join(&case.name);
            std::fs::create_dir_all(&dir).unwrap();
            let rows = [vec![0.0, 0.1, 1.0], vec![7.48, 0.01 * (k + 1) as f64, 0.9]];
            crate::csv::write(&dir.join("analysis.csv"), &["time_myr", "interarm_variance", "l_over_l0"], &rows)
                .unwrap();
        }
        assert!(write_structure_plot(out.path(), "t", &cases).unwrap());
        assert!(out.path().join("structure.png").exists());
        std::fs::write(out.path().join(&cases[0].name).join("analysis.csv"), "time_myr\n1\n").unwrap();
        let e = write_structure_plot(out.path(), "t", &cases).unwrap_err();
        assert!(e.contains("interarm_variance"), "{e}");
    }

    #[test]
    fn summary_gathers_numeric_fields_of_each_result() {
        let s = sweep("seed = [1, 2]");
        let cases = s.cases().unwrap();
        let out = tempfile::tempdir().unwrap();
        std::fs::create_dir_all(out.path().join(&cases[0].name)).unwrap();
        std::fs::write(out.path().join(&cases[0].name).join("result.json"), r#"{"a": 1.5, "b": {"c": 2}, "s": "x"}"#)
            .unwrap();
        let (csv, md) = summarize(out.path(), &cases).unwrap();
        assert_eq!(csv, "case,a,b.c\nseed-1,1.5,2\nseed-2,,\n");
        assert!(md.starts_with("| case | a | b.c |"));
    }
}
