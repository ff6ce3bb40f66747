//! The verdict first: one row per problem and scheme with the thresholds met,
//! the headline error at the finest resolution and the cost. The report's
//! README, `feather verify`'s console output and the project README open with it.

use crate::metric::{Metric, MetricKind};
use crate::plot::{write_png, Panel, Series, Style};
use crate::problems::all;
use crate::report::ReportMetrics;
use crate::verify::ProblemFailure;
use std::fmt::Write as _;
use std::path::Path;

/// The lines that enclose the generated table in a Markdown file.
pub const BLOCK_START: &str = "<!-- summary:start -->";
pub const BLOCK_END: &str = "<!-- summary:end -->";

/// One problem run with one scheme.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    pub problem: String,
    pub scheme: String,
    pub met: usize,
    pub checked: usize,
    /// The problem's headline metric, its value and resolution at the finest
    /// resolution that has it; `None` where this scheme has no such row.
    pub headline: Option<(String, f64, usize)>,
    /// Wall time of this scheme's runs of the problem (each run counted once).
    pub wall_s: f64,
    /// Particle-steps per second of the headline's run.
    pub particle_steps_per_s: Option<f64>,
}

impl SummaryRow {
    /// "all 4", "3 of 5", or "-" with no thresholds.
    pub fn verdict(&self) -> String {
        match (self.met, self.checked) {
            (_, 0) => "-".to_string(),
            (m, c) if m == c => format!("all {c}"),
            (m, c) => format!("{m} of {c}"),
        }
    }
}

/// The headline metric of a problem, as the problem declares it.
fn headline_metric(problem: &str) -> Option<&'static str> {
    all().iter().find(|p| p.name() == problem).map(|p| p.headline())
}

/// The rows of `results`, in the order problems and schemes first appear;
/// a scheme with neither a threshold nor the headline metric (the linear-theory
/// rows, say) is left out.
pub fn rows(results: &[Metric]) -> Vec<SummaryRow> {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for m in results {
        if !keys.contains(&(m.problem.as_str(), m.scheme.as_str())) {
            keys.push((&m.problem, &m.scheme));
        }
    }
    keys.into_iter()
        .filter_map(|(problem, scheme)| {
            let of: Vec<&Metric> = results.iter().filter(|m| m.problem == problem && m.scheme == scheme).collect();
            let checked: Vec<&&Metric> = of.iter().filter(|m| m.kind == MetricKind::Accuracy).collect();
            let wanted = headline_metric(problem);
            let headline = of
                .iter()
                .filter(|m| Some(m.metric.as_str()) == wanted)
                .max_by_key(|m| m.resolution)
                .map(|m| (m.metric.clone(), m.value, m.resolution, m.particle_steps_per_s));
            if checked.is_empty() && headline.is_none() {
                return None;
            }
            let mut runs: Vec<(usize, u64, usize, u64)> =
                of.iter().map(|m| (m.resolution, m.wall_s.to_bits(), m.particles, m.steps)).collect();
            runs.sort_unstable();
            runs.dedup();
            Some(SummaryRow {
                problem: problem.to_string(),
                scheme: scheme.to_string(),
                met: checked.iter().filter(|m| m.pass).count(),
                checked: checked.len(),
                particle_steps_per_s: headline.as_ref().map(|h| h.3).filter(|&r| r > 0.0),
                headline: headline.map(|(name, value, resolution, _)| (name, value, resolution)),
                wall_s: runs.iter().map(|r| f64::from_bits(r.1)).sum(),
            })
        })
        .collect()
}

/// A value as the tables print it: `n/a` where it could not be measured.
fn value_text(value: f64) -> String {
    if value.is_finite() {
        format!("{value:.3e}")
    } else {
        "n/a".to_string()
    }
}

/// The summary as a Markdown table, with a line per problem that did not run.
pub fn markdown(results: &[Metric], failures: &[ProblemFailure]) -> String {
    let mut md = String::from(
        "| problem | scheme | thresholds met | headline error (resolution) | value | wall s | particle-steps/s |\n\
         | --- | --- | --- | --- | ---: | ---: | ---: |\n",
    );
    for r in rows(results) {
        let (name, value) = match &r.headline {
            Some((name, value, resolution)) => (format!("`{name}` ({resolution})"), value_text(*value)),
            None => (String::new(), String::new()),
        };
        let verdict = if r.met < r.checked { format!("**{}**", r.verdict()) } else { r.verdict() };
        let speed = r.particle_steps_per_s.map(|s| format!("{s:.2e}")).unwrap_or_default();
        let _ = writeln!(
            md,
            "| `{}` | {} | {verdict} | {name} | {value} | {:.1} | {speed} |",
            r.problem, r.scheme, r.wall_s
        );
    }
    for f in failures {
        let _ = writeln!(md, "| `{}` | | **did not run** | {} | | | |", f.problem, f.error.replace('|', "\\|"));
    }
    md
}

/// The summary as fixed-width text for a terminal.
pub fn console(results: &[Metric], failures: &[ProblemFailure]) -> String {
    let mut out = String::new();
    let rows = rows(results);
    let width = rows.iter().map(|r| r.scheme.len()).chain([6]).max().unwrap_or(6);
    let _ = writeln!(
        out,
        "{:<18} {:<width$} {:>8}  {:<62} {:>10} {:>8}",
        "problem", "scheme", "met", "headline error (resolution)", "value", "wall s"
    );
    for r in rows {
        let (name, value) = match &r.headline {
            Some((name, value, resolution)) => (format!("{name} ({resolution})"), value_text(*value)),
            None => (String::new(), String::new()),
        };
        let _ = writeln!(
            out,
            "{:<18} {:<width$} {:>8}  {:<62} {:>10} {:>8.1}",
            r.problem,
            r.scheme,
            r.verdict(),
            name,
            value,
            r.wall_s
        );
    }
    for f in failures {
        let _ = writeln!(out, "{:<18} did not run: {}", f.problem, f.error);
    }
    out
}

/// The block a README carries for a report's `metrics.json`: which commit and
/// mode it is, the thresholds met, and the summary table.
pub fn readme_block(metrics: &ReportMetrics) -> String {
    let v = &metrics.verification;
    let checked = v.results.iter().filter(|m| m.kind == MetricKind::Accuracy).count();
    let met = v.results.iter().filter(|m| m.kind == MetricKind::Accuracy && m.pass).count();
    let commit = metrics.provenance.as_ref().map_or(v.commit.as_str(), |p| p.commit.as_str());
    let short = &commit[..commit.len().min(7)];
    format!(
        "The {} suite at commit `{short}`, {} threads, {} time steps: {met} of {checked} thresholds met.\n\n{}",
        v.mode,
        v.threads,
        v.time_steps,
        markdown(&v.results, &v.failures)
    )
}

/// `text` with the lines between [`BLOCK_START`] and [`BLOCK_END`] replaced by `block`.
pub fn replace_block(text: &str, block: &str) -> Result<String, String> {
    let start = text.find(BLOCK_START).ok_or(format!("no `{BLOCK_START}` line"))? + BLOCK_START.len();
    let end = text[start..].find(BLOCK_END).ok_or(format!("no `{BLOCK_END}` line after `{BLOCK_START}`"))? + start;
    Ok(format!("{}\n{}{}", &text[..start], block, &text[end..]))
}

/// The lines between [`BLOCK_START`] and [`BLOCK_END`] of `text`, if both are there.
pub fn block_of(text: &str) -> Option<&str> {
    let start = text.find(BLOCK_START)? + BLOCK_START.len();
    let end = text[start..].find(BLOCK_END)? + start;
    Some(text[start..end].trim_start_matches('\n'))
}

/// The work–precision figure of every problem at once: each scheme's headline
/// error against the wall time of its runs, one panel per problem (log–log).
/// Returns false, writing nothing, when no problem has a headline error.
pub fn write_figure(path: &Path, results: &[Metric]) -> Result<bool, String> {
    let mut panels = Vec::new();
    let mut problems: Vec<&str> = Vec::new();
    for m in results {
        if !problems.contains(&m.problem.as_str()) {
            problems.push(&m.problem);
        }
    }
    for problem in problems {
        let Some(wanted) = headline_metric(problem) else { continue };
        let of: Vec<&Metric> = results.iter().filter(|m| m.problem == problem && m.metric == wanted).collect();
        let mut schemes: Vec<&str> = of.iter().map(|m| m.scheme.as_str()).collect();
        schemes.dedup();
        let series: Vec<Series> = schemes
            .iter()
            .map(|scheme| {
                let points: Vec<(f64, f64)> =
                    of.iter().filter(|m| m.scheme == *scheme).map(|m| (m.wall_s, m.value)).collect();
                let style = if points.len() > 1 { Style::Line } else { Style::Markers };
                Series { label: scheme.to_string(), points, style }
            })
            .collect();
        if series.iter().any(|s| s.points.iter().any(|p| p.0 > 0.0 && p.1 > 0.0)) {
            panels.push(Panel {
                title: format!("{problem}: {wanted}"),
                x_label: "wall time (s)".to_string(),
                y_label: "error".to_string(),
                log_x: true,
                log_y: true,
                series,
            });
        }
    }
    if panels.is_empty() {
        return Ok(false);
    }
    write_png(path, &panels, 3).map_err(|e| format!("cannot draw {}: {e}", path.display()))?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metric::{Cost, Row};

    fn row(problem: &'static str, scheme: &'static str, resolution: usize, wall_s: f64) -> Row<'static> {
        Row { problem, scheme, resolution, cost: Cost { wall_s, steps: 10, particles: 100 } }
    }

    #[test]
    fn counts_thresholds_and_takes_the_headline_at_the_finest_resolution() {
        let results = vec![
            Metric::info(&row("sod", "sph", 160, 1.0), "l1_density", 0.02, "exact"),
            Metric::info(&row("sod", "sph", 320, 4.0), "l1_density", 0.01, "exact"),
            Metric::info(&row("sod", "sph", 320, 4.0), "l1_velocity", 0.03, "exact"),
            Metric::at_least(&row("sod", "sph", 320, 4.0), "order_l1_density", 1.0, 0.8, "exact"),
            Metric::at_most(&row("sod", "sph", 320, 4.0), "l1_density_pysph_window", 0.1, 0.01, "PySPH"),
            Metric::info(&row("kelvin_helmholtz", "linear", 128, 0.0), "linear_growth_rate[modes=128]", 2.8, "x"),
        ];
        let rows = rows(&results);
        assert_eq!(rows.len(), 1, "{rows:?}");
        let r = &rows[0];
        assert_eq!((r.met, r.checked, r.verdict().as_str()), (1, 2, "1 of 2"));
        assert_eq!(r.headline, Some(("l1_density".to_string(), 0.01, 320)));
        assert_eq!(r.wall_s, 5.0);
        assert_eq!(r.particle_steps_per_s, Some(250.0));
        assert!(markdown(&results, &[]).contains("| `sod` | sph | **1 of 2** | `l1_density` (320) | 1.000e-2 | 5.0 |"));
    }

    #[test]
    fn the_block_between_the_markers_is_replaced_and_read_back() {
        let text = format!("intro\n{BLOCK_START}\nold\n{BLOCK_END}\nrest\n");
        let new = replace_block(&text, "| a |\n").unwrap();
        assert_eq!(new, format!("intro\n{BLOCK_START}\n| a |\n{BLOCK_END}\nrest\n"));
        assert_eq!(block_of(&new), Some("| a |\n"));
        assert!(replace_block("no markers", "x").is_err());
    }
}
