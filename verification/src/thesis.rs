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
//!
//! A study's cases are averaged over their seeds (`crate::study_points`), and
//! the interarm statistic is read as its excess over the case's control
//! (eps0 = 0). When every point has two or more seeds, a structure verdict
//! whose deciding difference is below [`NOISE_SIGMAS`] times the largest seed
//! scatter is "undecided (within noise)" instead of yes or no.

use crate::study_points::{excess_points, points, seed_noise, Point};
use crate::sweep::numeric_fields;
use feather::analysis::{quiescent_disk_noise_floor, StructureConfig};
use feather::ic::disk::Placement;
use serde::Deserialize;
use std::path::Path;

/// The quantity the structure claims are judged on: the interarm statistic at the
/// comparison time (74.8 Myr).
pub const STRUCTURE: &str = "comparison.interarm_variance";
/// dv/dx across the arm at the comparison time.
const SHEAR: &str = "comparison.shear_slope";
/// L(end) / L(0); the runs end at 180 Myr.
const L_END: &str = "l_end_over_l0";
/// A difference of the statistic decides a verdict when it exceeds this many
/// seed scatters (two: about 95 % for a normal scatter).
pub const NOISE_SIGMAS: f64 = 2.0;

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

/// The project's `reference_data/thesis/trends.toml`, built in.
const SHIPPED_TRENDS: &str = include_str!("../../reference_data/thesis/trends.toml");

/// Reads the claims of a `trends.toml`.
pub fn read_claims(path: &Path) -> Result<Vec<Claim>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    claims_of(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The claims of the shipped `reference_data/thesis/trends.toml`.
pub fn shipped_claims() -> Vec<Claim> {
    claims_of(SHIPPED_TRENDS).expect("the shipped trends.toml is valid (tested)")
}

fn claims_of(text: &str) -> Result<Vec<Claim>, String> {
    let file: TrendsFile = toml::from_str(text).map_err(|e| e.message().trim().to_string())?;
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
    /// The value of setting `key`, as in the case name.
    pub fn setting(&self, key: &str) -> Option<&str> {
        self.settings.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The finite value of result field `key`.
    pub fn value(&self, key: &str) -> Option<f64> {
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

/// Whether a measurement agrees with a claim.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Agreement {
    Agrees,
    Disagrees,
    /// The difference the verdict rests on is within [`NOISE_SIGMAS`] seed scatters.
    WithinNoise,
    /// The study was not run or its cases are missing.
    NotRun,
}

impl Agreement {
    fn of(agrees: bool) -> Self {
        if agrees {
            Agreement::Agrees
        } else {
            Agreement::Disagrees
        }
    }

    /// [`Self::of`], or [`Agreement::WithinNoise`] when the deciding
    /// difference `margin` is below [`NOISE_SIGMAS`] times the seed `noise`.
    fn decided(agrees: bool, margin: f64, noise: Option<f64>) -> Self {
        match noise {
            Some(noise) if margin.abs() < NOISE_SIGMAS * noise => Agreement::WithinNoise,
            _ => Self::of(agrees),
        }
    }
}

/// One row of the comparison: a claim for one scheme (or "both"/"-").
#[derive(Debug, Clone, PartialEq)]
pub struct Verdict {
    pub claim: String,
    pub scheme: String,
    pub measured: String,
    pub agrees: Agreement,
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

/// (x, seed-mean y) over the cases of `scheme`, x from setting `x_key`, sorted by x.
fn series(cases: &[CaseResult], scheme: &str, x_key: &str, y: impl Fn(&CaseResult) -> Option<f64>) -> Vec<(f64, f64)> {
    xy(&points(cases, scheme, x_key, y))
}

fn xy(points: &[Point]) -> Vec<(f64, f64)> {
    points.iter().map(|p| (p.x, p.y)).collect()
}

/// The interarm statistic's points of `scheme`: the excess over the controls.
fn structure(cases: &[CaseResult], scheme: &str, x_key: &str) -> Vec<Point> {
    excess_points(cases, scheme, x_key, |c| c.value(STRUCTURE))
}

fn listing(points: &[(f64, f64)], x_label: &str) -> String {
    points.iter().map(|(x, y)| format!("{x_label} {x}: {y:.3}")).collect::<Vec<_>>().join(", ")
}

/// Each point as `x: y +- scatter (control c)`, the parts known.
fn structure_listing(points: &[Point], x_label: &str) -> String {
    let one = |p: &Point| {
        let scatter = p.scatter.map(|s| format!(" +- {s:.3}")).unwrap_or_default();
        let control = p.control.map(|c| format!(" (control {c:.2e})")).unwrap_or_default();
        format!("{x_label} {}: {:.3}{scatter}{control}", p.x, p.y)
    };
    points.iter().map(one).collect::<Vec<_>>().join(", ")
}

/// What the structure numbers are: the excess over the controls when every
/// point has one, the number of seeds when above one.
fn structure_heading(points: &[Point]) -> String {
    let excess = !points.is_empty() && points.iter().all(|p| p.control.is_some());
    let seeds = points.iter().map(|p| p.seeds).min().unwrap_or(1);
    let what = if excess { "statistic minus its control" } else { "statistic" };
    if seeds > 1 {
        format!("{what}, mean +- scatter of {seeds} seeds: ")
    } else {
        format!("{what}: ")
    }
}

fn range(points: &[(f64, f64)]) -> (f64, f64) {
    points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)))
}

fn missing(claim: &str, scheme: &str, what: &str) -> Verdict {
    Verdict {
        claim: claim.to_string(),
        scheme: scheme.to_string(),
        measured: what.to_string(),
        agrees: Agreement::NotRun,
    }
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

/// The thesis's two formulations, which a study without scheme settings is taken to hold.
const SCHEMES: [&str; 2] = ["sph", "rpsph"];

/// The schemes of `cases`: sph and rpsph first, then others such as
/// modern in order of first appearance; [`SCHEMES`] when none is named.
pub fn schemes(cases: &[CaseResult]) -> Vec<String> {
    let named: Vec<&str> = cases.iter().filter_map(|c| c.setting("scheme")).collect();
    if named.is_empty() {
        return SCHEMES.map(String::from).to_vec();
    }
    let mut found: Vec<&str> = Vec::new();
    for scheme in SCHEMES.into_iter().chain(named.iter().copied()) {
        if named.contains(&scheme) && !found.contains(&scheme) {
            found.push(scheme);
        }
    }
    found.into_iter().map(String::from).collect()
}

fn loss(c: &CaseResult) -> Option<f64> {
    c.value(L_END).map(|l| 1.0 - l)
}

fn judge_temperature(cases: &[CaseResult], out: &mut Vec<Verdict>) {
    let names = schemes(cases);
    for scheme in names.iter().map(String::as_str) {
        let measured = structure(cases, scheme, "temperature");
        let points = xy(&measured);
        let verdict = trend(&points, false).map(|(falls, text)| {
            let lowest = points.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map(|p| p.0);
            let smallest_at_top = lowest == points.last().map(|p| p.0);
            let (lo, hi) = range(&points);
            Verdict {
                claim: "temperature_transition".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "{}{}; {text}; smallest at {} K",
                    structure_heading(&measured),
                    structure_listing(&measured, "T"),
                    lowest.unwrap_or(f64::NAN)
                ),
                agrees: Agreement::decided(falls && smallest_at_top, hi - lo, seed_noise(&measured)),
            }
        });
        out.push(verdict.unwrap_or_else(|| missing("temperature_transition", scheme, "fewer than 3 cases")));
    }
    for scheme in names.iter().map(String::as_str) {
        let points = series(cases, scheme, "temperature", loss);
        out.push(if points.len() < 2 {
            missing("angular_momentum_temperature", scheme, "fewer than 2 cases")
        } else {
            let (lo, hi) = range(&points);
            Verdict {
                claim: "angular_momentum_temperature".to_string(),
                scheme: scheme.to_string(),
                measured: format!("loss {}; range {:.3}", listing(&points, "T"), hi - lo),
                agrees: Agreement::of(hi - lo <= 0.10),
            }
        });
    }
}

fn judge_strength(cases: &[CaseResult], out: &mut Vec<Verdict>) {
    let names = schemes(cases);
    for scheme in names.iter().map(String::as_str) {
        let measured = structure(cases, scheme, "strength");
        let points = xy(&measured);
        out.push(if points.len() < 3 {
            missing("strength_peak", scheme, "fewer than 3 cases")
        } else {
            let agrees_at = |k: usize| k > 0 && k + 1 < points.len() && (points[k].0 - 0.10).abs() <= 0.05 + 1e-12;
            let peak = points.iter().enumerate().max_by(|a, b| a.1 .1.total_cmp(&b.1 .1)).map_or(0, |(k, _)| k);
            // The margin: the peak over the largest value where a peak would give the other verdict.
            let rival = (0..points.len())
                .filter(|&k| agrees_at(k) != agrees_at(peak))
                .map(|k| points[k].1)
                .fold(f64::NEG_INFINITY, f64::max);
            Verdict {
                claim: "strength_peak".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "{}{}; largest at eps0 = {}",
                    structure_heading(&measured),
                    structure_listing(&measured, "eps0"),
                    points[peak].0
                ),
                agrees: Agreement::decided(agrees_at(peak), points[peak].1 - rival, seed_noise(&measured)),
            }
        });
    }
    for scheme in &names {
        let points = series(cases, scheme, "strength", loss);
        let at = |e: f64| points.iter().find(|p| (p.0 - e).abs() < 1e-9).map(|p| p.1);
        out.push(match (at(0.025), at(0.10), at(0.15), at(0.20)) {
            (Some(weak), Some(standard), Some(strong), Some(strongest)) => Verdict {
                claim: "angular_momentum_loss".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "loss {:.3} at 0.025 (thesis 0.10), {:.3} at 0.10 (thesis 0.70), {:.3} at 0.15, {:.3} at 0.20",
                    weak, standard, strong, strongest
                ),
                agrees: Agreement::of(
                    (weak - 0.10).abs() <= 0.10 && (standard - 0.70).abs() <= 0.10 && strongest - strong <= 0.10,
                ),
            },
            _ => missing("angular_momentum_loss", scheme, "eps0 = 0.025, 0.10, 0.15 or 0.20 missing"),
        });
    }
    let (sph, rpsph) = (series(cases, "sph", "strength", loss), series(cases, "rpsph", "strength", loss));
    let pairs: Vec<(f64, f64, f64)> =
        sph.iter().filter_map(|&(e, sph)| rpsph.iter().find(|p| p.0 == e).map(|p| (e, sph, p.1))).collect();
    out.push(if pairs.is_empty() {
        missing("angular_momentum_loss", "rpsph vs sph", "no eps0 run with both schemes")
    } else {
        let more = pairs.iter().filter(|(_, sph, rp)| rp > sph).count();
        Verdict {
            claim: "angular_momentum_loss".to_string(),
            scheme: "rpsph vs sph".to_string(),
            measured: format!("rpSPH loses more at {more} of {} eps0", pairs.len()),
            agrees: Agreement::of(2 * more > pairs.len()),
        }
    });
}

fn judge_shear(studies: &Studies, out: &mut Vec<Verdict>) {
    let magnitude = |c: &CaseResult| c.value(SHEAR).map(f64::abs);
    let both: Vec<CaseResult> =
        studies.strength.iter().chain(studies.temperature.iter()).flat_map(|c| c.iter().cloned()).collect();
    for scheme in schemes(&both).iter().map(String::as_str) {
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
                agrees: Agreement::of(rises && falls),
            },
            _ => missing("shear_trends", scheme, "the strength or temperature study is missing"),
        });
    }
}

/// With controls, their values are the noise floor beside each N; without,
/// `noise_floor(N)`, the random-placement quiescent disk's.
fn judge_resolution(cases: &[CaseResult], noise_floor: &dyn Fn(usize) -> f64, out: &mut Vec<Verdict>) {
    for scheme in schemes(cases).iter().map(String::as_str) {
        let measured = structure(cases, scheme, "particles");
        let points = xy(&measured);
        out.push(if points.len() < 2 {
            missing("resolution_independence", scheme, "fewer than 2 cases")
        } else {
            let (lo, hi) = range(&points);
            let floors = if measured.iter().all(|p| p.control.is_some()) {
                String::new()
            } else {
                let floors: Vec<String> = points.iter().map(|p| format!("{:.3}", noise_floor(p.0 as usize))).collect();
                format!("; random-disk noise floor {}", floors.join(", "))
            };
            Verdict {
                claim: "resolution_independence".to_string(),
                scheme: scheme.to_string(),
                measured: format!(
                    "{}{}; largest / smallest {:.2}{floors}",
                    structure_heading(&measured),
                    structure_listing(&measured, "N"),
                    hi / lo
                ),
                agrees: Agreement::decided(lo > 0.0 && hi / lo <= 1.5, hi - 1.5 * lo, seed_noise(&measured)),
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
            agrees: Agreement::of((40.0..=60.0).contains(&p)),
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
            agrees: Agreement::of((200.0..=300.0).contains(&s) && peak >= 5.0),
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
                Agreement::Agrees => "yes",
                Agreement::Disagrees => "**no**",
                Agreement::WithinNoise => "undecided (within noise)",
                Agreement::NotRun => "not run",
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
        assert!(transition.iter().all(|v| v.agrees == Agreement::Agrees), "{transition:?}");
        let constant_loss = verdicts.iter().find(|v| v.claim == "angular_momentum_temperature").unwrap();
        assert_eq!(constant_loss.agrees, Agreement::Agrees);

        let rising = Studies { temperature: Some(temperature_study(|t| t / 1e5)), ..Studies::default() };
        let verdicts = judge(&rising, &|_| 0.1);
        assert!(verdicts
            .iter()
            .filter(|v| v.claim == "temperature_transition")
            .all(|v| v.agrees == Agreement::Disagrees));
        // Without the strength study the shear claim is not judged.
        assert!(verdicts.iter().filter(|v| v.claim == "shear_trends").all(|v| v.agrees == Agreement::NotRun));
    }

    /// Two seeds a temperature, each case with its control: the statistic is
    /// `s(T)` plus `seed_offset` times (-1, +1) for seeds 1 and 2, its control 0.01.
    fn seeded_temperature_study(s: impl Fn(f64) -> f64, seed_offset: f64) -> Vec<CaseResult> {
        let mut cases = Vec::new();
        for t in [50000.0, 55000.0, 60000.0, 65000.0, 70000.0, 75000.0] {
            for scheme in SCHEMES {
                for (seed, sign) in [("1", -1.0), ("2", 1.0)] {
                    let temperature = format!("{t}");
                    let settings = |strength| {
                        [
                            ("temperature", temperature.as_str()),
                            ("strength", strength),
                            ("scheme", scheme),
                            ("seed", seed),
                        ]
                    };
                    let value = s(t) + sign * seed_offset;
                    cases.push(case(&settings("0.1"), &[(STRUCTURE, value), (L_END, 0.5), (SHEAR, -1.0e5 / t)]));
                    cases.push(case(&settings("0"), &[(STRUCTURE, 0.01), (L_END, 0.9), (SHEAR, -1.0)]));
                }
            }
        }
        cases
    }

    #[test]
    fn a_trend_within_the_seed_scatter_is_undecided() {
        let transition = |cases| {
            let verdicts = judge(&Studies { temperature: Some(cases), ..Studies::default() }, &|_| 0.1);
            verdicts.into_iter().find(|v| v.claim == "temperature_transition").unwrap()
        };
        // A fall of 0.67 against a scatter of 0.014: decided, on the excess over the controls.
        let clear = transition(seeded_temperature_study(|t| 1e5 / t - 1.0, 0.01));
        assert_eq!(clear.agrees, Agreement::Agrees, "{clear:?}");
        assert!(clear.measured.contains("statistic minus its control, mean +- scatter of 2 seeds"), "{clear:?}");
        assert!(clear.measured.contains("T 50000: 0.990 +- 0.014 (control 1.00e-2)"), "{clear:?}");
        // The same fall under a scatter of 0.35 (0.25 each side), 2 x 0.35 > 0.67: undecided.
        let noisy = transition(seeded_temperature_study(|t| 1e5 / t - 1.0, 0.25));
        assert_eq!(noisy.agrees, Agreement::WithinNoise, "{noisy:?}");
        let claim = Claim {
            id: "temperature_transition".to_string(),
            claim: String::new(),
            expected: "falling".to_string(),
            criterion: String::new(),
        };
        assert!(markdown(&[claim], &[noisy]).contains("| undecided (within noise) |"));
    }

    #[test]
    fn a_third_scheme_gets_its_own_rows() {
        let mut cases = temperature_study(|t| 1e5 / t);
        for mut c in temperature_study(|t| t / 1e5) {
            if c.setting("scheme") == Some("sph") {
                c.settings.iter_mut().find(|(k, _)| k == "scheme").unwrap().1 = "modern".to_string();
                cases.push(c);
            }
        }
        assert_eq!(schemes(&cases), ["sph", "rpsph", "modern"]);
        let verdicts = judge(&Studies { temperature: Some(cases), ..Studies::default() }, &|_| 0.1);
        let modern = verdicts.iter().find(|v| v.claim == "temperature_transition" && v.scheme == "modern").unwrap();
        assert_eq!(modern.agrees, Agreement::Disagrees, "{modern:?}");
        assert_eq!(schemes(&[]), ["sph", "rpsph"]);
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
        assert_eq!(get("strength_peak", "sph"), Agreement::Agrees);
        assert_eq!(get("angular_momentum_loss", "sph"), Agreement::Agrees);
        assert_eq!(get("angular_momentum_loss", "rpsph vs sph"), Agreement::Agrees);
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
        assert_eq!(get("strength_peak", "rpsph"), Agreement::Disagrees);
        assert_eq!(get("angular_momentum_loss", "sph"), Agreement::Disagrees);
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
        assert_eq!(agrees([0.5, 0.6, 0.55, 0.7]), Agreement::Agrees);
        assert_eq!(agrees([0.4, 0.6, 0.8, 1.0]), Agreement::Disagrees);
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
        assert_eq!(shipped_claims().len(), claims.len());
    }
}
