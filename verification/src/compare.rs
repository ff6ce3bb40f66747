//! `feather compare BASE NEW`: every metric of two reports side by side, accuracy
//! and cost apart, with the regressions beyond a tolerance marked — the check a
//! scheme change must pass.

use crate::metric::{Goal, Metric, MetricKind};
use crate::report::ReportMetrics;
use std::fmt::Write as _;

/// How far a metric may move the wrong way before it counts as a regression,
/// relative to its base value.
#[derive(Debug, Clone, PartialEq)]
pub struct Tolerances {
    /// Accuracy metrics. Runs are deterministic, so any change comes from the
    /// code; the default, 5 %, is a policy that lets a change trade a little
    /// accuracy in one metric without failing, and is meant to be set per study.
    pub accuracy: f64,
    /// Wall time of a run and hot-loop timings. Default 25 %: two quick reports
    /// of the same code (commit df4f6a7) on the project's idle 2-core machine
    /// differed by up to 15 % in the wall time of runs of 1 s or more; use
    /// criterion (`scripts/bench.sh compare`) for finer speed claims.
    pub cost: f64,
    /// Information metrics (no direction is better): a move beyond this is
    /// marked as a change, never as a regression. Default 5 %.
    pub info: f64,
    /// Runs whose base wall time is below this many seconds are shown but not
    /// judged on cost (timer and start-up noise dominate). Default 1 s.
    pub cost_floor_s: f64,
    /// Whether cost is judged at all.
    pub judge_cost: bool,
    /// Per-metric tolerances (by metric name), overriding the kind's.
    pub by_metric: Vec<(String, f64)>,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self { accuracy: 0.05, cost: 0.25, info: 0.05, cost_floor_s: 1.0, judge_cost: true, by_metric: Vec::new() }
    }
}

impl Tolerances {
    /// Applies `NAME=REL`, where NAME is `accuracy`, `cost`, `info` or a metric name.
    pub fn set(&mut self, assignment: &str) -> Result<(), String> {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| format!("--tolerance: expected NAME=VALUE, got `{assignment}`"))?;
        let value: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| format!("--tolerance {name}: expected a number >= 0, got `{value}`"))?;
        match name.trim() {
            "accuracy" => self.accuracy = value,
            "cost" => self.cost = value,
            "info" => self.info = value,
            metric => self.by_metric.push((metric.to_string(), value)),
        }
        Ok(())
    }

    fn for_metric(&self, metric: &str, kind_default: f64) -> f64 {
        self.by_metric.iter().rev().find(|(name, _)| name == metric).map_or(kind_default, |&(_, t)| t)
    }
}

/// Which table a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    Accuracy,
    Cost,
    Info,
}

/// The judgement of one row.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Within the tolerance.
    Same,
    Better,
    /// Worse beyond the tolerance (a regression).
    Worse {
        tolerance: f64,
    },
    /// Passed its threshold in BASE, fails it in NEW (a regression).
    NowFails,
    /// Failed in BASE, passes in NEW.
    NowPasses,
    /// An information metric moved beyond the tolerance.
    Changed,
    /// Only in NEW.
    Added,
    /// Only in BASE (a regression: a metric was lost).
    Missing,
    /// Cost of a run too short to judge.
    BelowFloor,
    /// Cost, with cost judging turned off (`--no-cost`).
    NotJudged,
}

impl Verdict {
    pub fn is_regression(&self) -> bool {
        matches!(self, Verdict::Worse { .. } | Verdict::NowFails | Verdict::Missing)
    }

    fn text(&self) -> String {
        match self {
            Verdict::Same => "same".to_string(),
            Verdict::Better => "better".to_string(),
            Verdict::Worse { tolerance } => format!("**REGRESSION** (worse beyond {:.0} %)", tolerance * 100.0),
            Verdict::NowFails => "**REGRESSION** (now misses its threshold)".to_string(),
            Verdict::NowPasses => "now meets its threshold".to_string(),
            Verdict::Changed => "changed".to_string(),
            Verdict::Added => "new".to_string(),
            Verdict::Missing => "**REGRESSION** (missing in NEW)".to_string(),
            Verdict::BelowFloor => "not judged (short run)".to_string(),
            Verdict::NotJudged => "not judged".to_string(),
        }
    }
}

/// One line of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareRow {
    pub section: Section,
    /// problem, scheme, resolution and metric (or `wall_s` for a run's cost).
    pub problem: String,
    pub scheme: String,
    pub resolution: usize,
    pub metric: String,
    pub base: Option<f64>,
    pub new: Option<f64>,
    pub verdict: Verdict,
}

impl CompareRow {
    /// (new - base) / |base|, when both exist and base is not zero.
    pub fn relative_change(&self) -> Option<f64> {
        match (self.base, self.new) {
            (Some(b), Some(n)) if b != 0.0 => Some((n - b) / b.abs()),
            _ => None,
        }
    }
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    pub base_commit: String,
    pub new_commit: String,
    pub rows: Vec<CompareRow>,
}

impl Comparison {
    pub fn regressions(&self) -> usize {
        self.rows.iter().filter(|r| r.verdict.is_regression()).count()
    }

    /// The tables, accuracy, cost and information apart; `changed_only` leaves
    /// out rows judged the same and costs not judged.
    pub fn markdown(&self, changed_only: bool) -> String {
        let mut out =
            format!("# feather compare\n\nBASE `{}` against NEW `{}`.\n\n", self.base_commit, self.new_commit);
        for (section, title) in [
            (Section::Accuracy, "Accuracy"),
            (Section::Cost, "Cost (wall s per run; hot loops in ns per particle)"),
            (Section::Info, "Information"),
        ] {
            let rows: Vec<&CompareRow> = self.rows.iter().filter(|r| r.section == section).collect();
            let regressions = rows.iter().filter(|r| r.verdict.is_regression()).count();
            let _ = writeln!(out, "## {title}: {} rows, {regressions} regression(s)\n", rows.len());
            out.push_str("| problem | scheme | resolution | metric | BASE | NEW | change | verdict |\n");
            out.push_str("| --- | --- | ---: | --- | ---: | ---: | ---: | --- |\n");
            let shown = |r: &&&CompareRow| !changed_only || !matches!(r.verdict, Verdict::Same | Verdict::NotJudged);
            for r in rows.iter().filter(shown) {
                let value = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4e}"));
                let change = r.relative_change().map_or("-".to_string(), |c| format!("{:+.1} %", 100.0 * c));
                let _ = writeln!(
                    out,
                    "| {} | {} | {} | `{}` | {} | {} | {change} | {} |",
                    r.problem,
                    r.scheme,
                    r.resolution,
                    r.metric,
                    value(r.base),
                    value(r.new),
                    r.verdict.text()
                );
            }
            out.push('\n');
        }
        let _ = writeln!(out, "{} regression(s).", self.regressions());
        out
    }
}

/// The key a metric is matched by.
fn key(m: &Metric) -> (&str, &str, usize, &str) {
    (&m.problem, &m.scheme, m.resolution, &m.metric)
}

/// Judges an accuracy metric with a threshold. Worse means larger for an error
/// (`at_most`) and smaller for an order (`at_least`); a move counts relative to
/// the larger of |BASE| and 1e-3 of the threshold, so that values a thousand
/// times inside their threshold (round-off) are not judged by their digits.
fn judge_accuracy(base: &Metric, new: &Metric, tolerance: f64) -> Verdict {
    if base.pass && !new.pass {
        return Verdict::NowFails;
    }
    if !base.pass && new.pass {
        return Verdict::NowPasses;
    }
    match (base.value.is_nan(), new.value.is_nan()) {
        (true, true) => return Verdict::Same,
        (true, false) => return Verdict::Better,
        (false, true) => return Verdict::Worse { tolerance },
        (false, false) => {}
    }
    let worse = match base.goal {
        Goal::AtMost => new.value - base.value,
        Goal::AtLeast => base.value - new.value,
    };
    let scale = base.value.abs().max(1e-3 * base.threshold.unwrap_or(0.0).abs());
    if worse.abs() <= tolerance * scale || worse == 0.0 {
        Verdict::Same
    } else if worse < 0.0 {
        Verdict::Better
    } else {
        Verdict::Worse { tolerance }
    }
}

/// Judges a cost (smaller is better).
fn judge_cost(base: f64, new: f64, tolerance: f64) -> Verdict {
    if new > base * (1.0 + tolerance) {
        Verdict::Worse { tolerance }
    } else if new < base * (1.0 - tolerance) {
        Verdict::Better
    } else {
        Verdict::Same
    }
}

/// A run's problem, scheme and resolution.
type RunKey = (String, String, usize);

/// The runs that gave metrics to one [`RunKey`], told apart by (steps,
/// particles, wall-time bits), and their summed wall time.
struct RunGroup {
    key: RunKey,
    runs: Vec<(u64, usize, u64)>,
    wall_s: f64,
}

/// The wall time of each run, keyed by (problem, scheme, resolution): the sum
/// over the distinct runs that gave metrics to that key.
fn run_costs(metrics: &[Metric]) -> Vec<(RunKey, f64)> {
    let mut groups: Vec<RunGroup> = Vec::new();
    for m in metrics.iter().filter(|m| m.kind != MetricKind::Cost) {
        let key = (m.problem.clone(), m.scheme.clone(), m.resolution);
        let run = (m.steps, m.particles, m.wall_s.to_bits());
        match groups.iter_mut().find(|g| g.key == key) {
            Some(group) => {
                if !group.runs.contains(&run) {
                    group.runs.push(run);
                    group.wall_s += m.wall_s;
                }
            }
            None => groups.push(RunGroup { key, runs: vec![run], wall_s: m.wall_s }),
        }
    }
    groups.into_iter().map(|g| (g.key, g.wall_s)).collect()
}

/// Compares NEW against BASE.
/// The rows of `metrics` of the scheme configuration `scheme`, relabelled
/// `label`, so that two configurations, of one report or of two, are compared row
/// by row (`feather compare --schemes BASE=NEW`): what an ingredient buys.
pub fn only_scheme(metrics: &ReportMetrics, scheme: &str, label: &str) -> ReportMetrics {
    let select = |rows: &[Metric]| -> Vec<Metric> {
        rows.iter().filter(|m| m.scheme == scheme).map(|m| Metric { scheme: label.to_string(), ..m.clone() }).collect()
    };
    let mut selected = metrics.clone();
    selected.verification.results = select(&metrics.verification.results);
    selected.galaxy = select(&metrics.galaxy);
    selected.benchmarks = select(&metrics.benchmarks);
    selected
}

pub fn compare(base: &ReportMetrics, new: &ReportMetrics, tolerances: &Tolerances) -> Comparison {
    let all = |r: &ReportMetrics| -> Vec<Metric> {
        r.verification.results.iter().chain(&r.galaxy).chain(&r.benchmarks).cloned().collect()
    };
    let (base_metrics, new_metrics) = (all(base), all(new));
    let mut rows = Vec::new();
    let section_of = |m: &Metric| match m.kind {
        MetricKind::Accuracy => Section::Accuracy,
        MetricKind::Cost => Section::Cost,
        MetricKind::Info => Section::Info,
    };
    for b in &base_metrics {
        let n = new_metrics.iter().find(|n| key(n) == key(b));
        let verdict = match n {
            None => Verdict::Missing,
            Some(n) => match b.kind {
                MetricKind::Accuracy => judge_accuracy(b, n, tolerances.for_metric(&b.metric, tolerances.accuracy)),
                MetricKind::Cost if tolerances.judge_cost => {
                    judge_cost(b.value, n.value, tolerances.for_metric(&b.metric, tolerances.cost))
                }
                MetricKind::Cost => Verdict::NotJudged,
                MetricKind::Info => {
                    let t = tolerances.for_metric(&b.metric, tolerances.info);
                    let same = n.value == b.value
                        || (n.value - b.value).abs() <= t * b.value.abs()
                        || (n.value.is_nan() && b.value.is_nan());
                    if same {
                        Verdict::Same
                    } else {
                        Verdict::Changed
                    }
                }
            },
        };
        rows.push(row(section_of(b), b, Some(b.value), n.map(|n| n.value), verdict));
    }
    for n in new_metrics.iter().filter(|n| !base_metrics.iter().any(|b| key(b) == key(n))) {
        rows.push(row(section_of(n), n, None, Some(n.value), Verdict::Added));
    }
    let (base_costs, new_costs) = (run_costs(&base_metrics), run_costs(&new_metrics));
    for ((problem, scheme, resolution), b) in &base_costs {
        let n = new_costs.iter().find(|(k, _)| (&k.0, &k.1, k.2) == (problem, scheme, *resolution)).map(|(_, w)| *w);
        let verdict = match n {
            None => Verdict::Missing,
            Some(_) if !tolerances.judge_cost => Verdict::NotJudged,
            Some(_) if *b < tolerances.cost_floor_s => Verdict::BelowFloor,
            Some(n) => judge_cost(*b, n, tolerances.cost),
        };
        rows.push(CompareRow {
            section: Section::Cost,
            problem: problem.clone(),
            scheme: scheme.clone(),
            resolution: *resolution,
            metric: "wall_s".to_string(),
            base: Some(*b),
            new: n,
            verdict,
        });
    }
    let failed = |r: &ReportMetrics| -> Vec<String> {
        r.verification.failures.iter().chain(&r.galaxy_failures).map(|f| f.problem.clone()).collect()
    };
    let base_failed = failed(base);
    for problem in failed(new).into_iter().filter(|p| !base_failed.contains(p)) {
        rows.push(CompareRow {
            section: Section::Accuracy,
            problem,
            scheme: "-".to_string(),
            resolution: 0,
            metric: "did_not_run".to_string(),
            base: None,
            new: None,
            verdict: Verdict::NowFails,
        });
    }
    Comparison { base_commit: base.verification.commit.clone(), new_commit: new.verification.commit.clone(), rows }
}

fn row(section: Section, m: &Metric, base: Option<f64>, new: Option<f64>, verdict: Verdict) -> CompareRow {
    CompareRow {
        section,
        problem: m.problem.clone(),
        scheme: m.scheme.clone(),
        resolution: m.resolution,
        metric: m.metric.clone(),
        base,
        new,
        verdict,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metric::{Cost, Row};

    fn error(value: f64, threshold: f64) -> Metric {
        let row = Row {
            problem: "sod",
            scheme: "sph",
            resolution: 160,
            cost: Cost { wall_s: 2.0, steps: 100, particles: 500 },
        };
        Metric::at_most(&row, "l1_density", value, threshold, "exact")
    }

    #[test]
    fn accuracy_is_judged_by_direction_tolerance_and_threshold() {
        let t = 0.05;
        assert_eq!(judge_accuracy(&error(1.0e-2, 2e-2), &error(1.04e-2, 2e-2), t), Verdict::Same);
        assert_eq!(judge_accuracy(&error(1.0e-2, 2e-2), &error(1.1e-2, 2e-2), t), Verdict::Worse { tolerance: t });
        assert_eq!(judge_accuracy(&error(1.0e-2, 2e-2), &error(0.5e-2, 2e-2), t), Verdict::Better);
        assert_eq!(judge_accuracy(&error(1.5e-2, 2e-2), &error(2.5e-2, 2e-2), t), Verdict::NowFails);
        assert_eq!(judge_accuracy(&error(2.5e-2, 2e-2), &error(1.5e-2, 2e-2), t), Verdict::NowPasses);
        // A quantity that could not be measured in either is the same; one that now can is better.
        assert_eq!(judge_accuracy(&error(f64::NAN, 2e-2), &error(f64::NAN, 2e-2), t), Verdict::Same);
        assert_eq!(judge_accuracy(&error(f64::NAN, 2e-2), &error(3e-2, 2e-2), t), Verdict::Better);
        // Round-off far inside the threshold is not judged by its digits.
        assert_eq!(judge_accuracy(&error(3e-29, 1e-20), &error(9e-29, 1e-20), t), Verdict::Same);
    }

    #[test]
    fn tolerances_parse_kinds_and_metric_names() {
        let mut t = Tolerances::default();
        t.set("cost=0.5").unwrap();
        t.set("l1_density=0.2").unwrap();
        assert_eq!(t.cost, 0.5);
        assert_eq!(t.for_metric("l1_density", t.accuracy), 0.2);
        assert_eq!(t.for_metric("l1_pressure", t.accuracy), 0.05);
        assert!(t.set("cost").is_err());
        assert!(t.set("cost=-1").is_err());
    }

    /// Two configurations of one report, compared row by row: the new one's
    /// worse error is a regression, and rows of other schemes are left out.
    #[test]
    fn one_configuration_is_compared_with_another() {
        let with_scheme = |scheme: &str, value: f64| Metric { scheme: scheme.to_string(), ..error(value, 1.0) };
        let report = ReportMetrics {
            verification: crate::verify::VerifyReport {
                schema: "feather-verify/1".to_string(),
                mode: "quick".to_string(),
                threads: 1,
                time_steps: "global".to_string(),
                commit: "x".to_string(),
                results: vec![with_scheme("sph", 0.1), with_scheme("sph+wendland_c4", 0.2), with_scheme("rpsph", 9.0)],
                failures: Vec::new(),
                wall_s: 1.0,
            },
            report: String::new(),
            galaxy: Vec::new(),
            benchmarks: Vec::new(),
            galaxy_failures: Vec::new(),
            state_hashes: Vec::new(),
            provenance: None,
        };
        let base = only_scheme(&report, "sph", "c4 vs sph");
        let new = only_scheme(&report, "sph+wendland_c4", "c4 vs sph");
        assert_eq!(base.verification.results.len(), 1);
        let comparison = compare(&base, &new, &Tolerances::default());
        assert_eq!(comparison.regressions(), 1);
        assert!(comparison.rows.iter().all(|r| r.scheme == "c4 vs sph"));
    }
}
