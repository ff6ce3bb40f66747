//! The report's `README.md` (the summary first, then provenance, speed against
//! error, every problem's figures, the galaxy runs, the hot loops and the
//! final-state hashes) and `verification.md` (every metric), in Markdown that
//! renders on any Git host.

use super::{scaling, Report, SUMMARY_FIGURE};
use crate::metric::Goal;
use crate::summary;
use std::fmt::Write as _;
use std::path::Path;

/// A table cell: `|` escaped, line breaks removed.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// The PNG files directly in `dir`, sorted.
fn pngs(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .filter(|n| n.ends_with(".png"))
                .collect()
        })
        .unwrap_or_default();
    names.sort();
    names
}

/// The README of the report in `out`: the verdict first (the summary table and
/// figure), then provenance, speed against error, figures, galaxy runs, studies,
/// hot loops and hashes. The long per-metric table is [`verification_table`].
pub fn markdown(report: &Report, out: &Path) -> String {
    let mut md = String::new();
    let m = &report.metrics;
    let v = &m.verification;
    let checked = v.results.iter().filter(|r| r.threshold.is_some()).count();
    let passed = v.results.iter().filter(|r| r.threshold.is_some() && r.pass).count();
    let _ = writeln!(md, "# feather report ({})\n", report.plan_name);
    if let Some(p) = &m.provenance {
        let _ = writeln!(
            md,
            "Commit `{}`{}, {}, {:.0} s wall on {} threads: {passed} of {checked} verification thresholds met; \
             {} problem(s) and {} galaxy run(s) did not run.\n",
            p.commit,
            if p.dirty { " (with uncommitted changes)" } else { "" },
            p.date,
            p.wall_s,
            p.threads,
            v.failures.len(),
            m.galaxy_failures.len()
        );
    }
    md.push_str("## Summary\n\n");
    md.push_str(&summary::markdown(&v.results, &v.failures));
    md.push_str(
        "\nEvery metric with its threshold and the threshold's source: [`verification.md`](verification.md).\n\n",
    );
    if out.join(SUMMARY_FIGURE).exists() {
        let _ = writeln!(md, "![every problem's headline error against wall time]({SUMMARY_FIGURE})\n");
    }
    md.push_str(&galaxy_summary(report));

    if let Some(p) = &m.provenance {
        md.push_str("## Provenance\n\n");
        let _ = writeln!(
            md,
            "Regenerate it with `cargo run --release -- report --{} --threads {}` at that commit; every number \
             is in `metrics.json`, which `feather compare` reads. Runs are bit-identical for any thread count, \
             so a rerun's final-state hashes (below) must match these exactly; timings differ.\n",
            report.plan_name, p.threads
        );
        md.push_str("| | |\n| --- | --- |\n");
        for (key, value) in [
            ("commit", format!("`{}`", p.commit)),
            ("uncommitted changes", if p.dirty { "yes".to_string() } else { "no".to_string() }),
            ("compiler", p.rustc.clone()),
            ("build", format!("profile `{}`, opt-level {}, target {}", p.profile, p.opt_level, p.target)),
            ("RUSTFLAGS", if p.rustflags.is_empty() { "(none)".to_string() } else { format!("`{}`", p.rustflags) }),
            ("CPU", p.cpu.clone()),
            ("cores / threads used", format!("{} / {}", p.cores, p.threads)),
            ("OS", p.os.clone()),
            ("date (UTC)", p.date.clone()),
            ("wall time", format!("{:.1} s", p.wall_s)),
        ] {
            let _ = writeln!(md, "| {key} | {} |", cell(&value));
        }
        md.push('\n');
    }

    md.push_str("## Speed against error\n\n");
    md.push_str(
        "For each problem, every error metric against the wall time and the particle count of its run, by \
                 scheme and resolution (both axes logarithmic; non-positive errors are left out of the figure). Data: \
                 `work_precision/<problem>.csv`.\n\n",
    );
    for (problem, figure) in &report.work_precision {
        let _ = writeln!(md, "### {problem}\n");
        if let Some(file) = figure {
            let _ = writeln!(md, "![{problem}: error against cost](work_precision/{file})\n");
        }
        md.push_str(&super::work_precision::markdown(&v.results, problem));
        md.push('\n');
    }

    md.push_str("## Figures of each problem\n\n");
    for (problem, _) in &report.work_precision {
        let dir = out.join("verification").join(problem);
        let figures = pngs(&dir);
        if figures.is_empty() {
            continue;
        }
        let _ = writeln!(md, "### {problem}\n");
        for figure in figures {
            let _ = writeln!(md, "![{problem}: {figure}](verification/{problem}/{figure})\n");
        }
    }

    md.push_str("## Galaxy\n\n");
    for run in &report.galaxy_runs {
        let r = &run.result;
        let _ = writeln!(
            md,
            "### `{}` ({}, N = {})\n\n{} steps, {:.1} s wall, {:.3e} particle-steps/s; L(end)/L(0) = {:.4}. \
             Resolved scene: `{}/run/used_scene.toml`; per-snapshot analysis: `{}/analysis.csv`.\n",
            r.name,
            run.scheme,
            r.particles,
            r.steps,
            r.wall_seconds,
            r.particle_steps_per_second,
            r.l_end_over_l0,
            run.folder,
            run.folder
        );
        md.push_str("| | comparison | end |\n| --- | ---: | ---: |\n");
        for (label, a, b) in [
            ("time (Myr)", r.comparison.time_myr, r.end.time_myr),
            ("L/L0", r.comparison.l_over_l0, r.end.l_over_l0),
            ("interarm statistic", r.comparison.interarm_variance, r.end.interarm_variance),
            ("arm contrast", r.comparison.arm_contrast, r.end.arm_contrast),
            ("shear slope ((km/s)/kpc)", r.comparison.shear_slope, r.end.shear_slope),
            ("spur spacing (pc)", r.comparison.spur_spacing_pc, r.end.spur_spacing_pc),
            ("spur pitch (deg)", r.comparison.spur_pitch_deg, r.end.spur_pitch_deg),
        ] {
            let _ = writeln!(md, "| {label} | {a:.4} | {b:.4} |");
        }
        md.push_str("\nConserved quantities over the whole run (`run/conserved.csv`):\n\n");
        md.push_str("| quantity | value | threshold | pass | source |\n| --- | ---: | ---: | --- | --- |\n");
        for d in &run.drift {
            let threshold = match (d.threshold, d.goal) {
                (Some(t), Goal::AtMost) => format!("<= {t:.4e}"),
                (Some(t), Goal::AtLeast) => format!(">= {t:.4e}"),
                (None, _) => String::new(),
            };
            let pass = if d.threshold.is_none() {
                ""
            } else if d.pass {
                "yes"
            } else {
                "**no**"
            };
            let _ = writeln!(md, "| {} | {:.4e} | {threshold} | {pass} | {} |", d.metric, d.value, cell(&d.reference));
        }
        md.push('\n');
        for (index, when) in [(r.comparison.index, "comparison"), (r.end.index, "end")] {
            for kind in ["map", "shear"] {
                let file = format!("{kind}_{index:04}.png");
                if out.join(&run.folder).join(&file).exists() {
                    let _ = writeln!(md, "![{kind} at the {when} time]({}/{file})\n", run.folder);
                }
            }
        }
        for file in ["angular_momentum.png", "time_step.png"] {
            if out.join(&run.folder).join(file).exists() {
                let _ = writeln!(md, "![{file}]({}/{file})\n", run.folder);
            }
        }
    }
    for f in &m.galaxy_failures {
        let _ = writeln!(md, "**{} did not run**: {}\n", f.problem, cell(&f.error));
    }

    md.push_str("## Parameter studies\n\n");
    for sweep in &report.sweeps {
        let _ = writeln!(
            md,
            "### {}\n\nEvery field of each case's `result.json`: `{}/summary.csv` (and `summary.md`); each case's \
             maps and analysis in `{}/<case>/`, its resolved scene in `{}/<case>/run/used_scene.toml`.\n",
            sweep.name, sweep.folder, sweep.folder, sweep.folder
        );
        md.push_str("| case | particles | steps | wall s | time (Myr) | interarm statistic | arm contrast | L/L0 |\n");
        md.push_str("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n");
        for case in &sweep.cases {
            match &case.result {
                Some(r) => {
                    let c = &r.comparison;
                    let _ = writeln!(
                        md,
                        "| {} | {} | {} | {:.1} | {:.1} | {:.4} | {:.3} | {:.4} |",
                        case.name,
                        r.particles,
                        r.steps,
                        r.wall_seconds,
                        c.time_myr,
                        c.interarm_variance,
                        c.arm_contrast,
                        c.l_over_l0
                    );
                }
                None => {
                    let _ = writeln!(md, "| {} | | | | | did not run | | |", case.name);
                }
            }
        }
        md.push('\n');
        if sweep.montage {
            let _ = writeln!(md, "![{}: maps at the comparison time]({}/montage.png)\n", sweep.name, sweep.folder);
        }
        if sweep.structure_plot {
            let _ =
                writeln!(md, "![{}: interarm statistic against time]({}/structure.png)\n", sweep.name, sweep.folder);
        }
    }

    if !report.sweeps.is_empty() {
        let _ = writeln!(
            md,
            "### The thesis's trends\n\nThe claims of `reference_data/thesis/trends.toml` judged on these studies \
             (`{}`, as `feather thesis` writes it; claims whose study the report does not run are listed as not run):\n",
            super::THESIS_TABLE
        );
        md.push_str(&report.thesis_table);
        md.push('\n');
    }

    md.push_str("## Hot loops\n\n");
    md.push_str(
        "Median wall time per particle on a uniform periodic box (~32 neighbours), on the threads above; \
                 `cargo bench -p feather-benchmarks` measures the same loops with criterion's statistics.\n\n",
    );
    md.push_str("| loop | scheme | particles | ns per particle | calls |\n| --- | --- | ---: | ---: | ---: |\n");
    for b in m.benchmarks.iter().filter(|b| b.problem == "hot_loops") {
        let loop_name = b.metric.trim_end_matches("_ns_per_particle");
        let _ = writeln!(md, "| {loop_name} | {} | {} | {:.1} | {} |", b.scheme, b.resolution, b.value, b.steps);
    }
    md.push('\n');

    md.push_str(&cost_at_scale(report));
    md.push_str("## Final-state hashes\n\n");
    md.push_str(
        "FNV-1a over the bits of time, step and each particle's id, position, velocity, mass, h, density, \
                 pressure and internal energy at the run's last snapshot, in order of id. The snapshots themselves \
                 are not kept (rerun to regenerate them).\n\n",
    );
    md.push_str("| run | snapshot | particles | hash |\n| --- | --- | ---: | --- |\n");
    for h in &m.state_hashes {
        let _ = writeln!(md, "| `{}` | {} | {} | `{}` |", h.run, h.snapshot, h.particles, h.hash);
    }
    md.push('\n');
    md.push_str(FILES);
    md
}

/// `verification.md`: every metric against its exact solution or publication.
pub fn verification_table(report: &Report) -> String {
    let v = &report.metrics.verification;
    let mut md = String::from("# Verification: every metric\n\n");
    md.push_str(
        "Each metric against its exact solution or publication (`reference`, which also names the source of \
         the threshold). Figures and CSVs of each problem are in `verification/<problem>/`; the summary is in \
         [`README.md`](README.md).\n\n",
    );
    md.push_str("| problem | scheme | resolution | metric | value | threshold | reference | pass |\n");
    md.push_str("| --- | --- | ---: | --- | ---: | ---: | --- | --- |\n");
    for r in &v.results {
        let threshold = match (r.threshold, r.goal) {
            (Some(t), Goal::AtMost) => format!("≤ {t:.3e}"),
            (Some(t), Goal::AtLeast) => format!("≥ {t:.3e}"),
            (None, _) => String::new(),
        };
        let pass = match (r.threshold, r.pass) {
            (None, _) => "",
            (Some(_), true) => "yes",
            (Some(_), false) => "**no**",
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | `{}` | {:.4e} | {threshold} | {} | {pass} |",
            r.problem,
            r.scheme,
            r.resolution,
            cell(&r.metric),
            r.value,
            cell(&r.reference)
        );
    }
    for f in &v.failures {
        let _ = writeln!(md, "\n**{} did not run**: {}", f.problem, cell(&f.error));
    }
    md
}

/// One line per galaxy run: its conserved-quantity thresholds met, L/L0 at the end and its cost.
fn galaxy_summary(report: &Report) -> String {
    if report.galaxy_runs.is_empty() && report.metrics.galaxy_failures.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "| galaxy run | scheme | N | conserved quantities | L(end)/L0 | wall s | particle-steps/s |\n\
         | --- | --- | ---: | --- | ---: | ---: | ---: |\n",
    );
    for run in &report.galaxy_runs {
        let r = &run.result;
        let checked = run.drift.iter().filter(|d| d.threshold.is_some()).count();
        let met = run.drift.iter().filter(|d| d.threshold.is_some() && d.pass).count();
        let verdict = if met == checked { format!("all {checked} met") } else { format!("**{met} of {checked} met**") };
        let _ = writeln!(
            md,
            "| `{}` | {} | {} | {verdict} | {:.4} | {:.1} | {:.2e} |",
            r.name, run.scheme, r.particles, r.l_end_over_l0, r.wall_seconds, r.particle_steps_per_second
        );
    }
    for f in &report.metrics.galaxy_failures {
        let _ = writeln!(md, "| `{}` | | | **did not run** | | | |", f.problem);
    }
    md.push('\n');
    md
}

/// The closing section: what is where.
const FILES: &str = "## Files\n\n\
- `verification.md`: every verification metric with its threshold and source;\n\
- `summary.png`: every problem's headline error against wall time;\n\
- `metrics.json`: every number above (`feather-verify/1` fields at the top level; `galaxy`, `benchmarks`, \
`state_hashes` and `provenance` besides);\n\
- `verification/<problem>/`: each problem's figures and CSVs, and per run its resolved scene \
(`used_scene.toml`) and `conserved.csv`; `verification/verification.json`: the verification alone;\n\
- `work_precision/`: the speed-against-error figures and their CSVs;\n\
- `galaxy/<scene>_<scheme>/`: maps (PNG, and their values as `.npz`), shear profiles, `analysis.csv`, \
`angular_momentum.csv`, `result.json`, and the run's own files in `run/`;\n\
- `sweeps/<study>/`: the study's base scene (`base.toml`), summary table, montage and structure plot, and a folder per case;\n\
- `thesis_comparison.md`: the thesis's trends judged on the studies.\n";

/// The scaling table and the benchmark history's trend, where the report has them.
fn cost_at_scale(report: &Report) -> String {
    let mut md = String::new();
    if !report.scaling.is_empty() {
        md.push_str("## Cost at scale\n\n");
        md.push_str(
            "A whole global step of the uniform periodic box (square lattice jittered by 1e-3, ideal gas, \
             standard SPH with Monaghan viscosity, ~32 neighbours; `feather scaling`), steps 6 to 25 timed, \
             and the peak resident memory of the process, one process per point.\n\n",
        );
        md.push_str(&scaling::markdown(&report.scaling));
        md.push('\n');
    }
    if let Some(rows) = &report.bench_history {
        md.push_str("## Benchmark history\n\n");
        let commits = scaling::commits(rows);
        let _ = writeln!(
            md,
            "The criterion medians of the hot loops and the instruction count of the callgrind workload at each \
             of the {} commits recorded in `results/bench_history.csv` (`scripts/bench.sh history`), each over \
             its first recorded value. Commits in order: {}.\n",
            commits.len(),
            commits.iter().map(|c| format!("`{c}`")).collect::<Vec<_>>().join(", ")
        );
        let _ = writeln!(md, "![benchmark history]({})\n", scaling::HISTORY_FIGURE);
    }
    md
}
