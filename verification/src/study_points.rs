//! The points of a study: at each value of the swept parameter, one scheme's
//! cases averaged over the seeds of the initial placement, with the seed
//! scatter as the error bar. For the interarm statistic, each case's control
//! (the same case with eps0 = 0: the disk without the spiral, evolved alike)
//! is subtracted seed by seed, so a point is structure above the particle noise.

use crate::thesis::CaseResult;

/// The spiral strength setting of a control.
const CONTROL_STRENGTH: &str = "0";

/// Whether `case` is a control (eps0 = 0) rather than a point of a study.
pub fn is_control(case: &CaseResult) -> bool {
    case.setting("strength") == Some(CONTROL_STRENGTH)
}

/// The control of `case` among `cases`: the case whose settings are the same
/// but for strength 0. None for a control, or a case without a strength setting.
pub fn control_of<'a>(case: &CaseResult, cases: &'a [CaseResult]) -> Option<&'a CaseResult> {
    if is_control(case) || case.setting("strength").is_none() {
        return None;
    }
    let wanted = |key: &str, value: &str| if key == "strength" { CONTROL_STRENGTH } else { value }.to_string();
    cases.iter().find(|c| {
        c.settings.len() == case.settings.len()
            && c.settings.iter().zip(&case.settings).all(|((k, v), (key, value))| k == key && *v == wanted(key, value))
    })
}

/// One value of the swept parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub x: f64,
    /// Mean over the seeds.
    pub y: f64,
    /// Sample standard deviation over the seeds; None with one seed.
    pub scatter: Option<f64>,
    /// Mean of the controls' values, when every seed has its control
    /// (only for [`excess_points`]).
    pub control: Option<f64>,
    pub seeds: usize,
}

/// `y` of the cases of `scheme` (controls left out) against setting `x_key`,
/// one point per value, averaged over the seeds, sorted by x.
pub fn points(cases: &[CaseResult], scheme: &str, x_key: &str, y: impl Fn(&CaseResult) -> Option<f64>) -> Vec<Point> {
    gather(cases, scheme, x_key, |c| Some((y(c)?, None)))
}

/// [`points`] of `y` minus the control's `y`, seed by seed (and the controls'
/// mean in [`Point::control`]); a case without a finished control enters with
/// its own `y`, and its point then has no control.
pub fn excess_points(
    cases: &[CaseResult],
    scheme: &str,
    x_key: &str,
    y: impl Fn(&CaseResult) -> Option<f64>,
) -> Vec<Point> {
    gather(cases, scheme, x_key, |c| {
        let own = y(c)?;
        Some(match control_of(c, cases).and_then(&y) {
            Some(control) => (own - control, Some(control)),
            None => (own, None),
        })
    })
}

/// Points of `value(case) = (y, control)`, grouped by x.
fn gather(
    cases: &[CaseResult],
    scheme: &str,
    x_key: &str,
    value: impl Fn(&CaseResult) -> Option<(f64, Option<f64>)>,
) -> Vec<Point> {
    let mut samples: Vec<(f64, f64, Option<f64>)> = cases
        .iter()
        .filter(|c| c.setting("scheme") == Some(scheme) && !is_control(c))
        .filter_map(|c| {
            let x = c.setting(x_key)?.parse::<f64>().ok()?;
            let (y, control) = value(c)?;
            Some((x, y, control))
        })
        .collect();
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    samples
        .chunk_by(|a, b| a.0 == b.0)
        .map(|group| {
            let n = group.len();
            let mean = group.iter().map(|s| s.1).sum::<f64>() / n as f64;
            let scatter =
                (n > 1).then(|| (group.iter().map(|s| (s.1 - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
            let controls: Option<Vec<f64>> = group.iter().map(|s| s.2).collect();
            let control = controls.map(|c| c.iter().sum::<f64>() / n as f64);
            Point { x: group[0].0, y: mean, scatter, control, seeds: n }
        })
        .collect()
}

/// The noise of a study: the largest seed scatter of its points; None unless
/// every point has at least two seeds.
pub fn seed_noise(points: &[Point]) -> Option<f64> {
    let scatters: Option<Vec<f64>> = points.iter().map(|p| p.scatter).collect();
    scatters.filter(|s| !s.is_empty()).map(|s| s.into_iter().fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(settings: &[(&str, &str)], s: f64) -> CaseResult {
        CaseResult {
            settings: settings.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect(),
            values: vec![("s".to_string(), s)],
        }
    }

    fn s(c: &CaseResult) -> Option<f64> {
        c.values.first().map(|v| v.1)
    }

    /// Two temperatures, two seeds, each case with its control.
    fn study() -> Vec<CaseResult> {
        let mut cases = Vec::new();
        for (t, seed, case_s, control_s) in
            [("5", "1", 0.5, 0.01), ("5", "2", 0.7, 0.03), ("6", "1", 0.2, 0.02), ("6", "2", 0.2, 0.02)]
        {
            for (strength, value) in [("0.1", case_s), ("0", control_s)] {
                let settings = [("temperature", t), ("strength", strength), ("scheme", "sph"), ("seed", seed)];
                cases.push(case(&settings, value));
            }
        }
        cases
    }

    #[test]
    fn each_case_finds_its_own_control() {
        let cases = study();
        assert!(is_control(&cases[1]) && !is_control(&cases[0]));
        assert_eq!(control_of(&cases[2], &cases), Some(&cases[3]));
        assert_eq!(control_of(&cases[1], &cases), None, "a control has no control");
        let without_strength = case(&[("temperature", "5"), ("scheme", "sph")], 1.0);
        assert_eq!(control_of(&without_strength, &cases), None);
    }

    #[test]
    fn points_average_the_seeds_and_subtract_the_controls() {
        let cases = study();
        let raw = points(&cases, "sph", "temperature", s);
        assert_eq!(raw.len(), 2);
        assert!((raw[0].y - 0.6).abs() < 1e-12 && raw[0].seeds == 2 && raw[0].control.is_none());
        let excess = excess_points(&cases, "sph", "temperature", s);
        // (0.49 + 0.67) / 2, their standard deviation 0.18 / sqrt(2), the controls' mean 0.02.
        assert!((excess[0].y - 0.58).abs() < 1e-12, "{excess:?}");
        assert!((excess[0].scatter.unwrap() - 0.18 / 2f64.sqrt()).abs() < 1e-12);
        assert!((excess[0].control.unwrap() - 0.02).abs() < 1e-12);
        assert_eq!(excess[1].scatter, Some(0.0));
        assert!((seed_noise(&excess).unwrap() - 0.18 / 2f64.sqrt()).abs() < 1e-12);
        assert!(points(&cases, "rpsph", "temperature", s).is_empty());
    }

    #[test]
    fn one_seed_has_no_scatter_and_a_missing_control_no_control() {
        let mut cases = study();
        cases.retain(|c| c.setting("seed") == Some("1"));
        cases.remove(1);
        let excess = excess_points(&cases, "sph", "temperature", s);
        assert_eq!((excess[0].y, excess[0].control, excess[0].scatter), (0.5, None, None));
        assert!((excess[1].y - 0.18).abs() < 1e-12);
        assert_eq!(seed_noise(&excess), None);
    }
}
