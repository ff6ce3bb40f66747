//! One measured number of a verification problem, with its threshold, its
//! reference and the cost of the run that produced it.

use serde::{Deserialize, Serialize};

/// Whether a smaller or a larger value is better.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Goal {
    /// Passes when value <= threshold (errors).
    AtMost,
    /// Passes when value >= threshold (convergence orders).
    AtLeast,
}

/// What a metric measures: `feather compare` judges accuracy and cost apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MetricKind {
    Accuracy,
    /// A number reported for reading, with no threshold.
    Info,
    /// A cost (time per particle, say): smaller is better, no threshold.
    Cost,
}

/// Cost of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Cost {
    pub wall_s: f64,
    pub steps: u64,
    pub particles: usize,
}

impl Cost {
    pub fn particle_steps_per_s(&self) -> f64 {
        if self.wall_s > 0.0 {
            self.particles as f64 * self.steps as f64 / self.wall_s
        } else {
            0.0
        }
    }
}

/// One row of `feather verify` (the `feather-verify/1` JSON shape).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metric {
    pub problem: String,
    pub scheme: String,
    /// The problem's resolution parameter (particles per unit length, or across).
    pub resolution: usize,
    pub metric: String,
    /// NaN (a quantity that could not be measured) is written as JSON `null`.
    #[serde(deserialize_with = "nan_from_null")]
    pub value: f64,
    /// None for information-only metrics.
    pub threshold: Option<f64>,
    pub goal: Goal,
    pub kind: MetricKind,
    pub pass: bool,
    /// The exact solution or publication the value is measured against, and the
    /// source of the threshold.
    pub reference: String,
    pub wall_s: f64,
    pub steps: u64,
    pub particles: usize,
    pub particle_steps_per_s: f64,
}

impl Metric {
    /// A metric that must be at most `threshold` (NaN values fail).
    pub fn at_most(row: &Row<'_>, metric: &str, value: f64, threshold: f64, reference: &str) -> Self {
        Self::new(row, metric, value, Some(threshold), Goal::AtMost, reference)
    }

    /// A metric that must be at least `threshold` (NaN values fail).
    pub fn at_least(row: &Row<'_>, metric: &str, value: f64, threshold: f64, reference: &str) -> Self {
        Self::new(row, metric, value, Some(threshold), Goal::AtLeast, reference)
    }

    /// A number reported without a threshold.
    pub fn info(row: &Row<'_>, metric: &str, value: f64, reference: &str) -> Self {
        Self::new(row, metric, value, None, Goal::AtMost, reference)
    }

    /// A cost measured for its own sake (smaller is better), with no threshold.
    pub fn cost(row: &Row<'_>, metric: &str, value: f64, reference: &str) -> Self {
        Self { kind: MetricKind::Cost, ..Self::new(row, metric, value, None, Goal::AtMost, reference) }
    }

    fn new(row: &Row<'_>, metric: &str, value: f64, threshold: Option<f64>, goal: Goal, reference: &str) -> Self {
        let pass = match (threshold, goal) {
            (None, _) => true,
            (Some(t), Goal::AtMost) => value <= t,
            (Some(t), Goal::AtLeast) => value >= t,
        };
        Self {
            problem: row.problem.to_string(),
            scheme: row.scheme.to_string(),
            resolution: row.resolution,
            metric: metric.to_string(),
            value,
            threshold,
            goal,
            kind: if threshold.is_some() { MetricKind::Accuracy } else { MetricKind::Info },
            pass,
            reference: reference.to_string(),
            wall_s: row.cost.wall_s,
            steps: row.cost.steps,
            particles: row.cost.particles,
            particle_steps_per_s: row.cost.particle_steps_per_s(),
        }
    }
}

/// Reads JSON `null` as NaN: JSON has no NaN, and serde_json writes it as `null`.
fn nan_from_null<'de, D: serde::Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::NAN))
}

/// What the metrics of one run share: problem, scheme, resolution and cost.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    pub problem: &'a str,
    pub scheme: &'a str,
    pub resolution: usize,
    pub cost: Cost,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_nan_value_survives_json() {
        let row = Row { problem: "p", scheme: "sph", resolution: 1, cost: Cost::default() };
        let text = serde_json::to_string(&Metric::info(&row, "m", f64::NAN, "r")).unwrap();
        assert!(text.contains(r#""value":null"#), "{text}");
        let back: Metric = serde_json::from_str(&text).unwrap();
        assert!(back.value.is_nan());
    }
}
