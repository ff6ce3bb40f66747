//! The thesis's reported trends judged against the measured studies.
//!
//! `reference_data/thesis/trends.toml` lists the claims of the thesis (SPEC.md
//! section 7), each with a `criterion`: our objective reading of it, fixed before
//! the studies were run. [`judge`] applies those criteria to the summaries that
//! `feather sweep` writes for `sweeps/temperature*.toml`, `sweeps/strength*.toml`
//! and `sweeps/resolution*.toml` (and to the `result.json` of a standard-scene and
//! a 5000 K galaxy run for the spur geometry), and [`markdown`] writes the
//! side-by-side table: thesis claim, measured numbers, agree or not.
//!
//! Trends are judged with Spearman's rank correlation and its exact permutation
//! p-value, so a claimed monotone trend over six values is accepted only when at
//! most 5 % of orderings would correlate as strongly by chance.

use crate::sweep::numeric_fields;
use feather::analysis::{quiescent_disk_noise_floor, StructureConfig};
use feather::ic::disk::Placement;
use serde::Deserialize;
use std::path::Path;

/// The quantity the structure claims are judged on: the interarm statistic at the
/// comparison time (74.8 Myr).
const STRUCTURE: &str = "comparison.interarm_variance";
/// dv/dx across the arm at the comparison time.
const SHEAR: &str = "comparison.shear_slope";
/// L(end) / L(0); the runs end at 180 Myr.
const L_END: &str = "l_end_over_l0";

/// One claim of `trends.toml`.
#[derive(Debug, Clone, Deserialize)]
pub struct Claim {
    pub id: String,
    pub claim: String,
    pub expected: String,
    pub criterion: String,
}

#[derive(Deserialize)]
struct TrendsFile {
    claim: Vec<Claim>,
}

/// Reads the claims of a `trends.toml`.
pub fn read_claims(path: &Path) -> Result<Vec<Claim>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let file: TrendsFile = toml::from_str(&text).map_err(|e| format!("{}: {}", path.display(), e.message().trim()))?;
    Ok(file.claim)
}

/// One finished run: its sweep settings (parsed from the case name,
/// `key-value_key-value`) and its numeric results.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct CaseResult {
    pub settings: Vec<(String, String)>,
    pub values: Vec<(String, f64)>,
}

impl CaseResult {
    fn setting(&self, key: &str) -> Option<&str> {
        self.settings.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    fn value(&self, key: &str) -> Option<f64> {
        self.values.iter().find(|(k, _)| k == key).map(|(_, v)| *v).filter(|v| v.is_finite())
    }
}

/// The cases of a sweep's `summary.csv`; empty cells (unfinished cases) are left out.
pub fn read_summary(path: &Path) -> Result<Vec<CaseResult>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().ok_or_else(|| format!("{}: empty file", path.display()))?.split(',').collect();
    if header.first() != Some(&"case") {
        return Err(format!("{}: the first column must be `case`", path.display()));
    }
    lines
        .enumerate()
        .map(|(row, line)| {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != header.len() {
                return Err(format!(
                    "{}: row {}: {} cells, expected {}",
                    path.display(),
                    row + 2,
                    cells.len(),
                    header.len()
                ));
            }
            let settings = cells[0]
                .split('_')
                .map(|kv| match kv.split_once('-') {
                    Some((k, v)) => Ok((k.to_string(), v.to_string())),
                    None => Err(format!(
                        "{}: row {}: case `{}` is not key-value_key-value",
                        path.display(),
                        row + 2,
                        cells[0]
                    )),
                })
                .collect::<Result<_, _>>()?;
            let mut values = Vec::new();
            for (name, cell) in header.iter().zip(&cells).skip(1) {
                if cell.is_empty() {
                    continue;
                }
                let v = cell.parse::<f64>().map_err(|e| format!("{}: row {}: {name}: {e}", path.display(), row + 2))?;
                values.push((name.to_string(), v));
            }
            Ok(CaseResult { settings, values })
        })
        .collect()
}

/// A single run's `result.json` (`feather run` on a galaxy scene), without settings.
pub fn read_result(path: &Path) -> Result<CaseResult, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut values = Vec::new();
    numeric_fields(&value, "", &mut values);
    Ok(CaseResult { settings: Vec::new(), values })
}

/// What [`judge`] is given; a study that was not run is `None`.
#[derive(Debug, Clone, Default)]
pub struct Studies {
    pub temperature: Option<Vec<CaseResult>>,
    pub strength: Option<Vec<CaseResult>>,
    pub resolution: Option<Vec<CaseResult>>,
    /// The standard scene (25 000 K, eps0 = 0.1): spur pitch.
    pub standard: Option<CaseResult>,
    /// The 5000 K, eps0 = 0.05 scene: spur spacing.
    pub spurs: Option<CaseResult>,
}

/// One row of the comparison: a claim for one scheme (or "both"/"-").
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub claim: String,
    pub scheme: String,
    pub measured: String,
    /// `None` when the study was not run or its cases are missing.
    pub agrees: Option<bool>,
}

/// Ranks (1-based; ties share their mean rank).
fn ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut rank = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let mean = (start + end + 1) as f64 / 2.0;
        for &k in &order[start..end] {
            rank[k] = mean;
        }
        start = end;
    }
    rank
}

fn pearson(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        sxy += (a - mx) * (b - my);
        sxx += (a - mx) * (a - mx);
        syy += (b - my) * (b - my);
    }
    sxy / (sxx * syy).sqrt()
}

/// Spearman's rho of (x, y) and its exact one-sided permutation p-value in the
/// direction of `increasing` (the fraction of the n! orderings of y whose rho is
/// at least as extreme). At most 9 points.
pub fn spearman(x: &[f64], y: &[f64], increasing: bool) -> (f64, f64) {
    assert!(x.len() == y.len() && (3..=9).contains(&x.len()), "spearman: 3 to 9 paired values");
    let (rx, mut ry) = (ranks(x), ranks(y));
    let rho = pearson(&rx, &ry);
    let sign = if increasing { 1.0 } else { -1.0 };
    let (mut extreme, mut total) = (0u64, 0u64);
    // Heap's algorithm over all orderings of ry.
    let n = ry.len();
    let mut c = vec![0usize; n];
    let mut count = |ry: &[f64]| {
        total += 1;
        if sign * pearson(&rx, ry) >= sign * rho - 1e-12 {
            extreme += 1;
        }
    };
    count(&ry);
    let mut i = 0;
    while i < n {
        if c[i] < i {
            if i % 2 == 0 {
                ry.swap(0, i);
            } else {
                ry.swap(c[i], i);
            }
            count(&ry);
            c[i] += 1;
            i = 0;
        } else {
            c[i] = 0;
            i += 1;
        }
    }
    (rho, extreme as f64 / total as f64)
}

/// (x, y) over the cases of `scheme`, x from setting `x_key`, sorted by x.
fn series(cases: &[CaseResult], scheme: &str, x_key: &str, y: impl Fn(&CaseResult) -> Option<f64>) -> Vec<(f64, f64)> {
    let mut points: Vec<(f64, f64)> = cases
        .iter()
        .filter(|c| c.setting("scheme") == Some(scheme))
        .filter_map(|c| Some((c.setting(x_key)?.parse::<f64>().ok()?, y(c)?)))
        .collect();
    points.sort_by(|a, b| a.0.total_cmp(&b.0));
    points
}

fn listing(points: &[(f64, f64)], x_label: &str) -> String {
    points.iter().map(|(x, y)| format!("{x_label} {x}: {y:.3}")).collect::<Vec<_>>().join(", ")
}

fn missing(claim: &str, scheme: &str, what: &str) -> Verdict {
    Verdict { claim: claim.to_string(), scheme: scheme.to_string(), measured: what.to_string(), agrees: None }
}

/// A monotone trend of y in x at one-sided p <= 0.05, with the description.
fn trend(points: &[(f64, f64)], increasing: bool) -> Option<(bool, String)> {
    if points.len() < 3 {
        return None;
    }
    let (x, y): (Vec<f64>, Vec<f64>) = points.iter().copied().unzip();
    let (rho, p) = spearman(&x, &y, increasing);
    Some((p <= 0.05, format!("Spearman rho {rho:.2} (p = {p:.3})")))
}

const SCHEMES: [&str; 2] = ["sph", "rpsph"];

fn loss(c: &CaseResult) -> Option<f64> {
    c.value(L_END).map(|l| 1.0 - l)
}

fn judge_temperature(cases: &[CaseResult], out: &mut Vec<Verdict>) {
    for scheme in SCHEMES {
        let points = series(cases, scheme, "temperature", |c| c.value(STRUCTURE));
        let verdict = trend(&points, false).map(|(falls, text)| {
            let lowest = points.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map(|p| p.0);
            let smallest_at_top = lowest == points.last().map(|p| p.0);
            Verdict {
                claim: "temperature_transition".to_string(),
                scheme: scheme.to_string(),
                measured: format!("{}; {text}; smallest at {} K", listing(&points, "T"), lowest.unwrap_or(f64::NAN)),
                agrees: Some(falls && smallest_at_top),
            }
        });
        out.push(verdict.unwrap_or_else(|| missing("temperature_transition", scheme, "fewer than 3 cases")));
    }
    for scheme in SCHEMES {
        let points = series(cases, scheme, "temperature", loss);
        out.push(if points.len() < 2 {
            missing("angular_momentum_temperature", scheme, "fewer than 2 cases")
        } else {
            let (lo, hi) =
                points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
            Verdict {
                claim: "angular_momentum_temperature".to_string(),
                scheme: scheme.to_string(),
                measured: format!("loss {}; range {:.3}", listing(&points, "T"), hi - lo),
                agrees: Some(hi - lo <= 0.10),
            }
        });
    }
}

fn judge_strength(cases: &[CaseResult], out: &mut Vec<Verdict>) {
    for scheme in SCHEMES {
        let points = series(cases, scheme, "strength", |c| c.value(STRUCTURE));
        out.push(if points.len() < 3 {
            missing("strength_peak", scheme, "fewer than 3 cases")
        } else {
            let peak = points.iter().enumerate().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map_or(0, |(k, _)| k);
            let interior = peak > 0 && peak + 1 < points.len();
            let near = (points[peak].0 - 0.10).abs() <= 0.05 + 1e-12;
            Verdict {
                claim: "strength_peak".to_string(),
                scheme: scheme.to_string(),
                measured: format!("{}; largest at eps0 = {}", listing(&points, "eps0"), points[peak].0),
                agrees: Some(interior && near),
            }
        });
    }
    let losses: Vec<Vec<(f64, f64)>> = SCHEMES.iter().map(|s| series(cases, s, "strength", loss)).collect();
    for (scheme, points) in SCHEMES.iter().zip(&losses) {
        let at = |e: f64| points.iter().find(|p| (p.0 - e).abs() < 1e-9).map(|p| p.1);
        out.push(match (at(0.025), at(0.10), at(0.15), at(0.20)) {
            (Some(weak), Some(standard), Some(strong), Some(strongest)) => Verdict {
                claim: "angular_momentum_loss".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "loss {:.3} at 0.025 (thesis 0.10), {:.3} at 0.10 (thesis 0.70), {:.3} at 0.15, {:.3} at 0.20",
                    weak, standard, strong, strongest
                ),
                agrees: Some(
                    (weak - 0.10).abs() <= 0.10 && (standard - 0.70).abs() <= 0.10 && strongest - strong <= 0.10,
                ),
            },
            _ => missing("angular_momentum_loss", scheme, "eps0 = 0.025, 0.10, 0.15 or 0.20 missing"),
        });
    }
    let pairs: Vec<(f64, f64, f64)> =
        losses[0].iter().filter_map(|&(e, sph)| losses[1].iter().find(|p| p.0 == e).map(|p| (e, sph, p.1))).collect();
    out.push(if pairs.is_empty() {
        missing("angular_momentum_loss", "rpsph vs sph", "no eps0 run with both schemes")
    } else {
        let more = pairs.iter().filter(|(_, sph, rp)| rp > sph).count();
        Verdict {
            claim: "angular_momentum_loss".to_string(),
            scheme: "rpsph vs sph".to_string(),
            measured: format!("rpSPH loses more at {more} of {} eps0", pairs.len()),
            agrees: Some(2 * more > pairs.len()),
        }
    });
}

fn judge_shear(studies: &Studies, out: &mut Vec<Verdict>) {
    let magnitude = |c: &CaseResult| c.value(SHEAR).map(f64::abs);
    for scheme in SCHEMES {
        let strength = studies.strength.as_deref().map(|c| series(c, scheme, "strength", magnitude));
        let temperature = studies.temperature.as_deref().map(|c| series(c, scheme, "temperature", magnitude));
        let rises = strength.as_deref().and_then(|p| trend(p, true));
        let falls = temperature.as_deref().and_then(|p| trend(p, false));
        out.push(match (rises, falls) {
            (Some((rises, a)), Some((falls, b))) => Verdict {
                claim: "shear_trends".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "|dv/dx| against eps0: {}, {a}; against T: {}, {b}",
                    listing(strength.as_deref().unwrap_or_default(), "eps0"),
                    listing(temperature.as_deref().unwrap_or_default(), "T")
                ),
                agrees: Some(rises && falls),
            },
            _ => missing("shear_trends", scheme, "the strength or temperature study is missing"),
        });
    }
}

fn judge_resolution(cases: &[CaseResult], noise_floor: &dyn Fn(usize) -> f64, out: &mut Vec<Verdict>) {
    for scheme in SCHEMES {
        let points = series(cases, scheme, "particles", |c| c.value(STRUCTURE));
        out.push(if points.len() < 2 {
            missing("resolution_independence", scheme, "fewer than 2 cases")
        } else {
            let (lo, hi) =
                points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
            let floors: Vec<String> = points.iter().map(|p| format!("{:.3}", noise_floor(p.0 as usize))).collect();
            Verdict {
                claim: "resolution_independence".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "{}; largest / smallest {:.2}; noise floor {}",
                    listing(&points, "N"),
                    hi / lo,
                    floors.join(", ")
                ),
                agrees: Some(lo > 0.0 && hi / lo <= 1.5),
            }
        });
    }
}

fn judge_spurs(studies: &Studies, out: &mut Vec<Verdict>) {
    let pitch = studies.standard.as_ref().and_then(|r| r.value("comparison.spur_pitch_deg"));
    out.push(match pitch {
        Some(p) => Verdict {
            claim: "spur_geometry".to_string(),
            scheme: "sph".to_string(),
            measured: format!("pitch {p:.1} deg (standard scene, 74.8 Myr)"),
            agrees: Some((40.0..=60.0).contains(&p)),
        },
        None => missing("spur_geometry", "sph", "standard scene not run"),
    });
    let spacing = studies.spurs.as_ref().and_then(|r| {
        Some((r.value("comparison.spur_spacing_pc")?, r.value("comparison.spur_spacing_peak_to_continuum")?))
    });
    out.push(match spacing {
        Some((s, peak)) => Verdict {
            claim: "spur_geometry".to_string(),
            scheme: "sph".to_string(),
            measured: format!("spacing {s:.0} pc, peak / continuum {peak:.1} (5000 K run, 74.8 Myr)"),
            agrees: Some((200.0..=300.0).contains(&s) && peak >= 5.0),
        },
        None => missing("spur_geometry", "sph", "5000 K run not run"),
    });
}

/// Every claim's verdicts, in the order of `trends.toml`'s claims.
/// `noise_floor(N)` is the interarm statistic of a quiescent N-particle disk.
pub fn judge(studies: &Studies, noise_floor: &dyn Fn(usize) -> f64) -> Vec<Verdict> {
    let mut out = Vec::new();
    match &studies.temperature {
        Some(cases) => judge_temperature(cases, &mut out),
        None => {
            for claim in ["temperature_transition", "angular_momentum_temperature"] {
                out.push(missing(claim, "both", "temperature study not run"));
            }
        }
    }
    match &studies.strength {
        Some(cases) => judge_strength(cases, &mut out),
        None => {
            for claim in ["strength_peak", "angular_momentum_loss"] {
                out.push(missing(claim, "both", "strength study not run"));
            }
        }
    }
    judge_shear(studies, &mut out);
    match &studies.resolution {
        Some(cases) => judge_resolution(cases, noise_floor, &mut out),
        None => out.push(missing("resolution_independence", "both", "resolution study not run")),
    }
    judge_spurs(studies, &mut out);
    out
}

/// The random-placement quiescent-disk floor of the interarm statistic (seed 1,
/// default analysis), as the galaxy runs measure it.
pub fn random_disk_noise_floor(particles: usize) -> f64 {
    quiescent_disk_noise_floor(particles, Placement::Random, 1, &StructureConfig::default()).variance
}

/// The side-by-side table (thesis claim, measured, agree) and each claim's
/// criterion below it.
pub fn markdown(claims: &[Claim], verdicts: &[Verdict]) -> String {
    let mut md = String::from("| claim | scheme | thesis | measured | agrees |\n|---|---|---|---|---|\n");
    for claim in claims {
        for v in verdicts.iter().filter(|v| v.claim == claim.id) {
            let agrees = match v.agrees {
                Some(true) => "yes",
                Some(false) => "**no**",
                None => "not run",
            };
            md.push_str(&format!("| {} | {} | {} | {} | {agrees} |\n", claim.id, v.scheme, claim.expected, v.measured));
        }
    }
    md.push_str("\nCriteria (reference_data/thesis/trends.toml):\n\n");
    for claim in claims {
        md.push_str(&format!("- `{}`: {}\n", claim.id, claim.criterion));
    }
    md
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(settings: &[(&str, &str)], values: &[(&str, f64)]) -> CaseResult {
        CaseResult {
            settings: settings.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
            values: values.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        }
    }

    /// Temperature cases for both schemes with the statistic `s(T)` and loss 0.5.
    fn temperature_study(s: impl Fn(f64) -> f64) -> Vec<CaseResult> {
        let mut cases = Vec::new();
        for t in [50000.0, 55000.0, 60000.0, 65000.0, 70000.0, 75000.0] {
            for scheme in SCHEMES {
                let temperature = format!("{t}");
                cases.push(case(
                    &[("temperature", &temperature), ("scheme", scheme)],
                    &[(STRUCTURE, s(t)), (L_END, 0.5), (SHEAR, -1.0e5 / t)],
                ));
            }
        }
        cases
    }

    #[test]
    fn spearman_exact_p_values() {
        // A perfect increasing order of 6 is one of 720 orderings.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let (rho, p) = spearman(&x, &[10.0, 20.0, 30.0, 40.0, 50.0, 60.0], true);
        assert!((rho - 1.0).abs() < 1e-12);
        assert!((p - 1.0 / 720.0).abs() < 1e-12);
        // The same data tested for a decreasing trend: every ordering is at least as low.
        assert_eq!(spearman(&x, &[10.0, 20.0, 30.0, 40.0, 50.0, 60.0], false).1, 1.0);
        // One adjacent swap: rho = 1 - 6 * 2 / (6 * 35) = 0.943; 6 orderings reach it.
        let (rho, p) = spearman(&x, &[20.0, 10.0, 30.0, 40.0, 50.0, 60.0], true);
        assert!((rho - (1.0 - 12.0 / 210.0)).abs() < 1e-12);
        assert!((p - 6.0 / 720.0).abs() < 1e-12, "p = {p}");
    }

    #[test]
    fn a_falling_statistic_agrees_and_a_rising_one_does_not() {
        let falling = Studies { temperature: Some(temperature_study(|t| 1e5 / t)), ..Studies::default() };
        let verdicts = judge(&falling, &|_| 0.1);
        let transition: Vec<&Verdict> = verdicts.iter().filter(|v| v.claim == "temperature_transition").collect();
        assert_eq!(transition.len(), 2);
        assert!(transition.iter().all(|v| v.agrees == Some(true)), "{transition:?}");
        let constant_loss = verdicts.iter().find(|v| v.claim == "angular_momentum_temperature").unwrap();
        assert_eq!(constant_loss.agrees, Some(true));

        let rising = Studies { temperature: Some(temperature_study(|t| t / 1e5)), ..Studies::default() };
        let verdicts = judge(&rising, &|_| 0.1);
        assert!(verdicts.iter().filter(|v| v.claim == "temperature_transition").all(|v| v.agrees == Some(false)));
        // Without the strength study the shear claim is not judged.
        assert!(verdicts.iter().filter(|v| v.claim == "shear_trends").all(|v| v.agrees.is_none()));
    }

    #[test]
    fn strength_peak_and_angular_momentum() {
        let mut cases = Vec::new();
        for (e, s, l) in [
            (0.025, 0.2, 0.9),
            (0.05, 0.4, 0.7),
            (0.075, 0.6, 0.5),
            (0.1, 0.8, 0.3),
            (0.15, 0.5, 0.25),
            (0.2, 0.3, 0.22),
        ] {
            for (scheme, extra) in [("sph", 0.0), ("rpsph", 0.02)] {
                let strength = format!("{e}");
                cases.push(case(&[("strength", &strength), ("scheme", scheme)], &[(STRUCTURE, s), (L_END, l - extra)]));
            }
        }
        let verdicts = judge(&Studies { strength: Some(cases.clone()), ..Studies::default() }, &|_| 0.1);
        let get = |claim: &str, scheme: &str| {
            verdicts.iter().find(|v| v.claim == claim && v.scheme == scheme).unwrap().agrees
        };
        assert_eq!(get("strength_peak", "sph"), Some(true));
        assert_eq!(get("angular_momentum_loss", "sph"), Some(true));
        assert_eq!(get("angular_momentum_loss", "rpsph vs sph"), Some(true));
        // A peak at the end of the range does not agree, nor does a loss of 0.5 at 0.10.
        for c in cases.iter_mut() {
            if c.setting("strength") == Some("0.2") {
                c.values[0].1 = 2.0;
            }
            if c.setting("strength") == Some("0.1") {
                c.values[1].1 = 0.5;
            }
        }
        let verdicts = judge(&Studies { strength: Some(cases), ..Studies::default() }, &|_| 0.1);
        let get = |claim: &str, scheme: &str| {
            verdicts.iter().find(|v| v.claim == claim && v.scheme == scheme).unwrap().agrees
        };
        assert_eq!(get("strength_peak", "rpsph"), Some(false));
        assert_eq!(get("angular_momentum_loss", "sph"), Some(false));
    }

    #[test]
    fn resolution_independence_allows_a_50_percent_change() {
        let study = |s: [f64; 4]| {
            let mut cases = Vec::new();
            for (n, s) in [3000, 6000, 9000, 12000].iter().zip(s) {
                for scheme in SCHEMES {
                    let particles = format!("{n}");
                    cases.push(case(&[("particles", &particles), ("scheme", scheme)], &[(STRUCTURE, s)]));
                }
            }
            Studies { resolution: Some(cases), ..Studies::default() }
        };
        let agrees =
            |s| judge(&study(s), &|_| 0.1).iter().find(|v| v.claim == "resolution_independence").unwrap().agrees;
        assert_eq!(agrees([0.5, 0.6, 0.55, 0.7]), Some(true));
        assert_eq!(agrees([0.4, 0.6, 0.8, 1.0]), Some(false));
    }

    #[test]
    fn summary_csv_round_trip_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.csv");
        std::fs::write(
            &path,
            "case,particles,l_end_over_l0\ntemperature-50000_scheme-sph,6000,0.25\ntemperature-55000_scheme-sph,,\n",
        )
        .unwrap();
        let cases = read_summary(&path).unwrap();
        assert_eq!(cases.len(), 2);
        assert_eq!(cases[0].setting("temperature"), Some("50000"));
        assert_eq!(cases[0].value(L_END), Some(0.25));
        assert_eq!(cases[1].value(L_END), None);
        std::fs::write(&path, "case,x\nnot_a_case,1\n").unwrap();
        let error = read_summary(&path).unwrap_err();
        assert!(error.contains("row 2") && error.contains("not_a_case"), "{error}");
    }

    #[test]
    fn the_shipped_trends_file_has_a_criterion_for_every_judged_claim() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../reference_data/thesis/trends.toml");
        let claims = read_claims(&path).unwrap();
        let verdicts = judge(&Studies::default(), &|_| 0.1);
        for v in &verdicts {
            assert!(claims.iter().any(|c| c.id == v.claim), "no claim `{}` in trends.toml", v.claim);
        }
        for c in &claims {
            assert!(verdicts.iter().any(|v| v.claim == c.id), "claim `{}` is never judged", c.id);
        }
        let md = markdown(&claims, &verdicts);
        assert!(md.contains("not run"));
    }
}
