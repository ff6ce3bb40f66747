//! Speed against error: for each verification problem, every error metric against the wall time and
//! the particle count of the run that produced it, for each scheme and resolution;
//! in the manner of the work–precision diagrams of Hairer & Wanner (Solving ODEs II,
//! 1996), so that the cheapest way to a given accuracy can be read off.

use crate::metric::{Metric, MetricKind};
use crate::plot::{write_png, Panel, Series, Style};
use std::fmt::Write as _;
use std::path::Path;

/// Whether a metric measures an error against its reference: by name, an L1
/// norm (`l1_*`), an `*error*`, a `*drift*`, an energy `*relative_change*` or the
/// lattice's `peak_specific_kinetic_energy*` (kinetic energy from rest), but not
/// a ratio or an order of convergence made from errors.
fn is_error(name: &str) -> bool {
    let derived = name.contains("ratio") || name.contains("order");
    let error = name.starts_with("l1_")
        || name.contains("error")
        || name.contains("drift")
        || name.contains("relative_change")
        || name.starts_with("peak_specific_kinetic_energy");
    error && !derived
}

/// The error metrics of `problem`, in the order first reported.
fn error_metrics<'a>(metrics: &'a [Metric], problem: &str) -> Vec<&'a Metric> {
    metrics.iter().filter(|m| m.problem == problem && m.kind != MetricKind::Cost && is_error(&m.metric)).collect()
}

/// Problem names in the order first reported.
pub fn problems(metrics: &[Metric]) -> Vec<String> {
    distinct(metrics.iter().map(|m| m.problem.as_str())).into_iter().map(String::from).collect()
}

/// Names in order of first appearance.
pub(crate) fn distinct<'a>(items: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut seen = Vec::new();
    for item in items {
        if !seen.contains(&item) {
            seen.push(item);
        }
    }
    seen
}

/// Writes `<problem>.csv` and, when some error is positive, `<problem>.png`
/// (a row per error metric: error against wall time, and against particles) in
/// `dir`; returns the figure's file name if one was drawn.
pub fn write_problem(dir: &Path, metrics: &[Metric], problem: &str) -> Result<Option<String>, String> {
    let errors = error_metrics(metrics, problem);
    let rows: Vec<Vec<String>> = errors
        .iter()
        .map(|m| {
            vec![
                m.metric.clone(),
                m.scheme.clone(),
                m.resolution.to_string(),
                m.particles.to_string(),
                m.steps.to_string(),
                m.wall_s.to_string(),
                m.value.to_string(),
                m.threshold.map(|t| t.to_string()).unwrap_or_default(),
            ]
        })
        .collect();
    let mut text = String::from("metric,scheme,resolution,particles,steps,wall_s,value,threshold\n");
    for row in rows {
        let quoted: Vec<String> =
            row.iter().map(|f| if f.contains(',') { format!("\"{f}\"") } else { f.clone() }).collect();
        text.push_str(&quoted.join(","));
        text.push('\n');
    }
    let csv_path = dir.join(format!("{problem}.csv"));
    std::fs::write(&csv_path, text).map_err(|e| format!("cannot write {}: {e}", csv_path.display()))?;

    let mut panels = Vec::new();
    for name in distinct(errors.iter().map(|m| m.metric.as_str())) {
        let of_metric: Vec<&&Metric> = errors.iter().filter(|m| m.metric == name).collect();
        let schemes = distinct(of_metric.iter().map(|m| m.scheme.as_str()));
        let series = |x: fn(&Metric) -> f64| -> Vec<Series> {
            schemes
                .iter()
                .map(|&scheme| {
                    let mut points: Vec<(f64, f64)> = of_metric
                        .iter()
                        .filter(|m| m.scheme == scheme && m.value > 0.0 && m.value.is_finite() && x(m) > 0.0)
                        .map(|m| (x(m), m.value))
                        .collect();
                    points.sort_by(|a, b| a.0.total_cmp(&b.0));
                    Series { label: scheme.to_string(), points, style: Style::Markers }
                })
                .filter(|s| !s.points.is_empty())
                .collect()
        };
        let (by_wall, by_particles) = (series(|m| m.wall_s), series(|m| m.particles as f64));
        if by_wall.is_empty() {
            continue;
        }
        let panel = |x_label: &str, series: Vec<Series>| Panel {
            title: format!("{problem}: {name}"),
            x_label: x_label.to_string(),
            y_label: name.to_string(),
            log_x: true,
            log_y: true,
            series,
        };
        panels.push(panel("wall time (s)", by_wall));
        panels.push(panel("particles", by_particles));
    }
    if panels.is_empty() {
        return Ok(None);
    }
    let file = format!("{problem}.png");
    write_png(&dir.join(&file), &panels, 2).map_err(|e| format!("cannot draw {file}: {e}"))?;
    Ok(Some(file))
}

/// The Markdown table of `problem`'s errors with their costs, and for each error
/// metric with a threshold, the cheapest run that met it.
pub fn markdown(metrics: &[Metric], problem: &str) -> String {
    let errors = error_metrics(metrics, problem);
    let mut out = String::from("| metric | scheme | resolution | particles | steps | wall s | error | threshold |\n");
    out.push_str("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n");
    for m in &errors {
        let threshold = m.threshold.map(|t| format!("{t:.3e}")).unwrap_or_default();
        let _ = writeln!(
            out,
            "| `{}` | {} | {} | {} | {} | {:.3} | {:.4e} | {threshold} |",
            m.metric, m.scheme, m.resolution, m.particles, m.steps, m.wall_s, m.value
        );
    }
    let mut cheapest = String::new();
    for name in distinct(errors.iter().map(|m| m.metric.as_str())) {
        if errors.iter().all(|m| m.metric != name || m.threshold.is_none()) {
            continue;
        }
        let passing = errors.iter().filter(|m| m.metric == name && m.pass).min_by(|a, b| a.wall_s.total_cmp(&b.wall_s));
        let sentence = match passing {
            Some(m) => format!("{} at resolution {} ({:.3} s)", m.scheme, m.resolution, m.wall_s),
            None => "none of the runs meets the threshold".to_string(),
        };
        let _ = writeln!(cheapest, "- `{name}`: {sentence}");
    }
    if !cheapest.is_empty() {
        out.push_str("\nCheapest run that meets each threshold:\n\n");
        out.push_str(&cheapest);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metric::{Cost, Row};

    fn metric(scheme: &str, resolution: usize, wall_s: f64, value: f64) -> Metric {
        let cost = Cost { wall_s, steps: 10, particles: resolution * resolution };
        let row = Row { problem: "tube", scheme, resolution, cost };
        Metric::at_most(&row, "l1_density", value, 0.05, "exact")
    }

    #[test]
    fn errors_are_told_from_ratios_and_orders_by_name() {
        for name in [
            "l1_density",
            "growth_rate_error[balsara]",
            "angular_momentum_drift[monaghan]",
            "peak_specific_kinetic_energy[exact,n_av=32,alpha=0]",
        ] {
            assert!(is_error(name), "{name}");
        }
        for name in ["order_l1_density", "best_error_ratio", "growth_rate[balsara]", "rpsph_to_sph_peak_ratio[exact]"] {
            assert!(!is_error(name), "{name}");
        }
    }

    #[test]
    fn the_cheapest_passing_run_is_named_and_misses_are_said() {
        let metrics = vec![
            metric("sph", 10, 0.5, 0.08),
            metric("sph", 20, 2.0, 0.04),
            metric("rpsph", 10, 0.6, 0.03),
            metric("rpsph", 20, 2.5, 0.01),
        ];
        let table = markdown(&metrics, "tube");
        assert!(table.contains("- `l1_density`: rpsph at resolution 10 (0.600 s)"), "{table}");
        let failing = vec![metric("sph", 10, 0.5, 0.08)];
        assert!(markdown(&failing, "tube").contains("none of the runs meets the threshold"));
    }
}
