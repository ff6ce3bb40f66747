//! The resolution trend of the interarm structure: does the structure converge
//! with the particle number N (physical) or fall as the particle noise does
//! (numerical)? For each scheme, every seed's excess of the statistic over its
//! control (eps0 = 0) and every control are fitted by power laws
//! y = A (N / 10^5)^slope, by least squares on log y against log N, with the
//! slope's standard error from the residuals.
//!
//! The rule, fixed before the resolution studies were run: the structure
//! converges when the excess's slope is within [`NOISE_SIGMAS`] standard errors
//! of 0 and more than that above the controls' slope; it follows the noise when
//! its slope is within that of the controls' and more than that below 0;
//! otherwise the trend is undecided. The controls' slope is the particle
//! noise's own, measured (about -0.5: `results/noise_floor`).

use crate::plot::{write_png, Panel, Series, Style};
use crate::study_points::{control_of, is_control};
use crate::thesis::{schemes, CaseResult, NOISE_SIGMAS, STRUCTURE};
use std::fmt::Write as _;
use std::path::Path;

/// The N the fitted amplitude is quoted at.
const PIVOT_N: f64 = 1e5;

/// y = amplitude (N / [`PIVOT_N`])^slope.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    pub amplitude: f64,
    pub slope: f64,
    /// None with two points or fewer, or all at one N.
    pub slope_error: Option<f64>,
    /// The values fitted.
    pub values: usize,
}

impl PowerLaw {
    /// The least-squares line through (log N, log y); None with fewer than two
    /// values, a non-positive value, or a single N.
    pub fn fit(samples: &[(f64, f64)]) -> Option<Self> {
        if samples.len() < 2 || samples.iter().any(|&(n, y)| n <= 0.0 || y <= 0.0 || !y.is_finite()) {
            return None;
        }
        let logs: Vec<(f64, f64)> = samples.iter().map(|&(n, y)| ((n / PIVOT_N).ln(), y.ln())).collect();
        let count = logs.len() as f64;
        let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / count, logs.iter().map(|p| p.1).sum::<f64>() / count);
        let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
        if sxx <= 0.0 {
            return None;
        }
        let slope = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / sxx;
        let intercept = my - slope * mx;
        let residuals: f64 = logs.iter().map(|p| (p.1 - intercept - slope * p.0).powi(2)).sum();
        let slope_error = (logs.len() > 2).then(|| (residuals / (count - 2.0) / sxx).sqrt());
        Some(Self { amplitude: intercept.exp(), slope, slope_error, values: logs.len() })
    }

    pub fn at(&self, n: f64) -> f64 {
        self.amplitude * (n / PIVOT_N).powf(self.slope)
    }

    fn describe(&self) -> String {
        let error = self.slope_error.map(|e| format!(" ± {e:.2}")).unwrap_or_default();
        format!("{:.3e} (N / 1e5)^({:.2}{error}), {} values", self.amplitude, self.slope, self.values)
    }
}

/// The answer of one scheme's resolution study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Convergence {
    /// The excess does not fall with N: physical structure.
    Converges,
    /// The excess falls as the controls do: particle noise.
    FollowsNoise,
    /// Neither, or not enough values to say.
    Undecided,
}

/// One scheme's resolution trend.
#[derive(Debug, Clone, PartialEq)]
pub struct Trend {
    pub scheme: String,
    /// (N, case minus its control), one per seed.
    pub excess: Vec<(f64, f64)>,
    /// (N, control), one per seed.
    pub controls: Vec<(f64, f64)>,
    pub excess_fit: Option<PowerLaw>,
    pub control_fit: Option<PowerLaw>,
    pub convergence: Convergence,
}

/// The rule of the module documentation, on two fits.
pub fn convergence(excess: Option<&PowerLaw>, control: Option<&PowerLaw>) -> Convergence {
    let (Some(e), Some(c)) = (excess, control) else { return Convergence::Undecided };
    let (Some(se), Some(sc)) = (e.slope_error, c.slope_error) else { return Convergence::Undecided };
    let flat = e.slope.abs() <= NOISE_SIGMAS * se;
    let difference_error = se.hypot(sc);
    let like_noise = (e.slope - c.slope).abs() <= NOISE_SIGMAS * difference_error;
    match (flat, like_noise) {
        (true, false) => Convergence::Converges,
        (false, true) if e.slope < 0.0 => Convergence::FollowsNoise,
        _ => Convergence::Undecided,
    }
}

/// The trend of every scheme present (in `thesis::schemes` order) over the
/// cases of one or more resolution sweeps (their `particles` setting); a case
/// without a finished control enters neither list.
pub fn trends(cases: &[CaseResult]) -> Vec<Trend> {
    let structure = |c: &CaseResult| c.value(STRUCTURE);
    let particles = |c: &CaseResult| c.setting("particles")?.parse::<f64>().ok();
    schemes(cases)
        .into_iter()
        .map(|scheme| {
            let (mut excess, mut controls) = (Vec::new(), Vec::new());
            for case in cases.iter().filter(|c| c.setting("scheme") == Some(&scheme) && !is_control(c)) {
                let Some(control) = control_of(case, cases) else { continue };
                let (Some(n), Some(own), Some(noise)) = (particles(case), structure(case), structure(control)) else {
                    continue;
                };
                excess.push((n, own - noise));
                controls.push((n, noise));
            }
            let (excess_fit, control_fit) = (PowerLaw::fit(&excess), PowerLaw::fit(&controls));
            let convergence = convergence(excess_fit.as_ref(), control_fit.as_ref());
            Trend { scheme, excess, controls, excess_fit, control_fit, convergence }
        })
        .collect()
}

/// The trend table: per scheme and N, the seeds' excess and controls, then the
/// fits and the answer, with the rule below.
pub fn markdown(trends: &[Trend]) -> String {
    let mut md = String::from(
        "| scheme | N | excess over the control (each seed) | control (each seed) | excess / control |\n\
         |---|---:|---|---|---:|\n",
    );
    for trend in trends {
        let mut ns: Vec<f64> = trend.excess.iter().map(|p| p.0).collect();
        ns.sort_by(f64::total_cmp);
        ns.dedup();
        for n in ns {
            let at = |values: &[(f64, f64)]| -> Vec<f64> { values.iter().filter(|p| p.0 == n).map(|p| p.1).collect() };
            let (excess, controls) = (at(&trend.excess), at(&trend.controls));
            let list = |v: &[f64]| v.iter().map(|x| format!("{x:.3e}")).collect::<Vec<_>>().join(", ");
            let ratio = excess.iter().sum::<f64>() / controls.iter().sum::<f64>();
            let _ =
                writeln!(md, "| {} | {n:.0} | {} | {} | {ratio:.0} |", trend.scheme, list(&excess), list(&controls));
        }
    }
    md.push('\n');
    for trend in trends {
        let fit = |f: &Option<PowerLaw>| f.as_ref().map_or("no fit (fewer than two N)".to_string(), PowerLaw::describe);
        let answer = match trend.convergence {
            Convergence::Converges => "**converges with N (physical)**",
            Convergence::FollowsNoise => "**follows the particle noise (numerical)**",
            Convergence::Undecided => "undecided",
        };
        let _ = writeln!(
            md,
            "- {}: excess {}; control {}; {answer}.",
            trend.scheme,
            fit(&trend.excess_fit),
            fit(&trend.control_fit)
        );
    }
    let _ = writeln!(
        md,
        "\nRule (fixed before the studies were run): least squares on log y against log N over every seed; \
         the structure converges when the excess's slope is within {NOISE_SIGMAS} standard errors of 0 and \
         further than that from the controls' slope, and follows the noise when it is within that of the \
         controls' slope and below 0."
    );
    md
}

/// `path`: the excess and the controls against N on logarithmic axes, with
/// their fits, one panel per scheme. Ok(false) when no scheme has a value.
pub fn write_plot(path: &Path, trends: &[Trend]) -> Result<bool, String> {
    let panels: Vec<Panel> = trends
        .iter()
        .filter(|t| !t.excess.is_empty())
        .map(|t| {
            let mut series = vec![
                Series {
                    label: "excess over the control".to_string(),
                    points: t.excess.clone(),
                    style: Style::Markers,
                },
                Series { label: "control (eps0 = 0)".to_string(), points: t.controls.clone(), style: Style::Markers },
            ];
            let (lo, hi) = t.excess.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), p| (lo.min(p.0), hi.max(p.0)));
            for (name, fit) in [("excess", &t.excess_fit), ("control", &t.control_fit)] {
                if let Some(f) = fit {
                    series.push(Series {
                        label: format!("{name} fit: slope {:.2}", f.slope),
                        points: vec![(lo, f.at(lo)), (hi, f.at(hi))],
                        style: Style::Dashed,
                    });
                }
            }
            Panel {
                title: format!("Interarm structure at 74.8 Myr against N: {}", t.scheme),
                x_label: "particles N".to_string(),
                y_label: "interarm statistic".to_string(),
                log_x: true,
                log_y: true,
                series,
            }
        })
        .collect();
    if panels.is_empty() {
        return Ok(false);
    }
    let columns = panels.len();
    write_png(path, &panels, columns).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(particles: usize, strength: &str, scheme: &str, seed: u64, value: f64) -> CaseResult {
        let settings = [
            ("strength", strength.to_string()),
            ("particles", particles.to_string()),
            ("scheme", scheme.to_string()),
            ("seed", seed.to_string()),
        ];
        CaseResult {
            settings: settings.iter().map(|(k, v)| (k.to_string(), v.clone())).collect(),
            values: vec![(STRUCTURE.to_string(), value)],
        }
    }

    /// Controls falling as N^-0.5 and an excess `excess(N)`, two seeds a few
    /// per cent apart.
    fn study(scheme: &str, excess: impl Fn(f64) -> f64) -> Vec<CaseResult> {
        let mut cases = Vec::new();
        for n in [25_000, 50_000, 100_000, 200_000, 400_000] {
            for (seed, wobble) in [(1, 1.03), (2, 0.97)] {
                let control = 8e-4 * (n as f64 / 5e4).powf(-0.5) * wobble;
                cases.push(case(n, "0.1", scheme, seed, control + excess(n as f64) / wobble));
                cases.push(case(n, "0", scheme, seed, control));
            }
        }
        cases
    }

    #[test]
    fn a_power_law_is_recovered_with_a_small_error_and_its_noise_grows_the_error() {
        let exact: Vec<(f64, f64)> = [1e4, 1e5, 1e6f64].iter().map(|&n| (n, 3e-3 * (n / 1e5).powf(-0.5))).collect();
        let fit = PowerLaw::fit(&exact).unwrap();
        assert!((fit.slope + 0.5).abs() < 1e-12 && (fit.amplitude - 3e-3).abs() < 1e-15);
        assert!(fit.slope_error.unwrap() < 1e-9);
        let noisy: Vec<(f64, f64)> = exact.iter().zip([1.1, 0.9, 1.1]).map(|(&(n, y), w)| (n, y * w)).collect();
        assert!(PowerLaw::fit(&noisy).unwrap().slope_error.unwrap() > 0.01);
        assert_eq!(PowerLaw::fit(&exact[..2]).unwrap().slope_error, None);
        assert!(PowerLaw::fit(&[(1e4, 1.0), (1e4, 2.0)]).is_none(), "one N has no slope");
        assert!(PowerLaw::fit(&[(1e4, 1.0), (1e5, -2.0)]).is_none(), "no logarithm of a negative excess");
    }

    #[test]
    fn constant_structure_converges_and_structure_like_the_noise_follows_it() {
        let physical = trends(&study("sph", |_| 0.3));
        assert_eq!(physical.len(), 1);
        assert_eq!(physical[0].convergence, Convergence::Converges, "{physical:?}");
        assert_eq!(physical[0].excess.len(), 10);
        assert!((physical[0].control_fit.unwrap().slope + 0.5).abs() < 0.05);
        let numerical = trends(&study("rpsph", |n| 0.02 * (n / 5e4).powf(-0.5)));
        assert_eq!(numerical[0].convergence, Convergence::FollowsNoise, "{numerical:?}");
        let between = trends(&study("modern", |n| 0.3 * (n / 5e4).powf(-0.25)));
        assert_eq!(between[0].convergence, Convergence::Undecided, "{between:?}");
    }

    #[test]
    fn cases_without_controls_are_left_out_and_the_table_says_why() {
        let mut cases = study("sph", |_| 0.3);
        cases.retain(|c| c.setting("particles") == Some("25000") || is_control(c));
        cases.retain(|c| !(is_control(c) && c.setting("seed") == Some("2")));
        let trend = &trends(&cases)[0];
        assert_eq!(trend.excess.len(), 1, "only seed 1 at 25 000 has its control");
        assert_eq!(trend.convergence, Convergence::Undecided);
        let md = markdown(std::slice::from_ref(trend));
        assert!(md.contains("| sph | 25000 |") && md.contains("no fit") && md.contains("undecided"), "{md}");
    }

    #[test]
    fn the_plot_draws_a_panel_per_scheme_with_values() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trend.png");
        assert!(!write_plot(&path, &[]).unwrap());
        let mut cases = study("sph", |_| 0.3);
        cases.extend(study("modern", |_| 0.2));
        assert!(write_plot(&path, &trends(&cases)).unwrap());
        assert!(path.exists());
    }
}
