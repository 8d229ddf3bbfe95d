//! The one report builder: `report.md` written once, at the end of a run,
//! from every stage's typed results (the experiment's sections 1 to 5, the
//! posed halfway and factored sections, the timings), and the sweep's
//! `sweep.md` from its runs' summaries.

use super::error::ExperimentError;
use super::experiment::{self, ExperimentSummary, Measured, Population, ReportData, Stopwatch};
use super::factored_report::{self, Factored};
use super::plan::Plan;
use super::posed_report::{self, Halfway};
use super::{Series, line_chart};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The posed sections' results: the halfway comparison and the factored
/// models.
pub(crate) struct Posed {
    pub(crate) halfway: Halfway,
    pub(crate) factored: Factored,
}

/// Writes `report.md` into the plan's output folder from the run's results
/// and returns the run's headline numbers.
///
/// # Errors
/// [`ExperimentError::NonFinite`] for a number the report would hold that is
/// not finite (nothing is written then), the [`crate::MeshError`] of writing.
pub(crate) fn write(
    plan: &Plan,
    population: &Population,
    measured: &Measured,
    posed: Option<&Posed>,
    clock: Stopwatch,
) -> Result<ExperimentSummary, ExperimentError> {
    let (methods, table) = (&measured.methods, &measured.table);
    let n_train = plan.split.train;
    let data = ReportData {
        population,
        n_train,
        variance: measured.variance,
        methods,
        table,
        flips: &measured.flips,
        splits: (plan.table_bodies[0].len(), plan.table_bodies[1].len()),
        requested_components: &plan.options.components,
        route: plan.fit_route,
        kept_meshes: measured.kept_meshes,
        max_components: plan.largest_components,
        regression: measured.regression.as_deref(),
        regression_ks: &plan.regression_components,
        geodesic_ends: (&population.names[n_train], &population.names[n_train + 1]),
        figure4_directions: measured.lie().map_or(0, |m| m.component_count().min(5)),
        eigen_share: measured.results.iter().map(|r| r.eigen_share).collect(),
    };
    let mut text = experiment::report_sections(&plan.options, &data)?;
    if let Some(posed) = posed {
        text.push_str(&posed_report::halfway_section(&posed.halfway));
        text.push_str(&factored_report::section(&posed.factored, methods, table));
        text.push('\n');
    }
    let peak = experiment::peak_memory_mb();
    text.push_str(&experiment::timings_section(&clock.stages, peak));
    let path = plan.options.out.join("report.md");
    crate::io::write_atomically(&path, text.as_bytes())?;
    Ok(measured.summary(path, clock.stages, peak))
}

/// Writes the sweep's `sweep.md` (Table 1 per spread) and `sweep.png` (the
/// held-out error against the spread, per method and component count) into
/// `out`, from each spread's summary; returns the report's path.
///
/// # Errors
/// The [`crate::MeshError`] of writing either file.
pub(crate) fn write_sweep(
    command: &str,
    bodies: usize,
    runs: &[(f64, ExperimentSummary)],
    out: &Path,
) -> Result<PathBuf, ExperimentError> {
    let mut text = format!(
        "# Section 4 against the pose spread\n\nCommand: `{command}`\n\nMean edge RMS reconstruction error (mm), training / held out, the same {bodies} shapes posed with each spread (0: at rest, 1: the full ranges of motion; `docs/posing.md`). Each spread's full report: `spread-S/report.md`.\n\n| spread | k |",
    );
    let methods = runs
        .first()
        .map(|r| r.1.methods.clone())
        .unwrap_or_default();
    for m in &methods {
        let _ = write!(text, " {} |", m.name());
    }
    text.push_str("\n|---|---|");
    text.push_str(&"---|".repeat(methods.len()));
    text.push('\n');
    let mut series = Vec::new();
    for (m, method) in methods.iter().enumerate() {
        for (row, (k, _)) in runs[0].1.table.iter().enumerate() {
            series.push(Series {
                name: format!("{} k={k}", method.name()),
                points: (runs.iter())
                    .map(|(spread, summary)| (*spread, held_out(summary, row, m)))
                    .collect(),
            });
        }
    }
    for (spread, summary) in runs {
        for (k, row) in &summary.table {
            let _ = write!(text, "| {spread} | {k} |");
            for (train, test) in row {
                let _ = write!(text, " {train:.3} / {test:.3} |");
            }
            text.push('\n');
        }
    }
    text.push_str("\n![held-out error against the spread](sweep.png)\n");
    line_chart(
        "Table 1 (held out) against the pose spread",
        "pose spread",
        "mm",
        &series,
        820,
        480,
    )
    .save_png(&out.join("sweep.png"))?;
    let report = out.join("sweep.md");
    crate::io::write_atomically(&report, text.as_bytes())?;
    Ok(report)
}

/// Table 1's held-out error of a run at row `row` (a component count) and
/// method column `method`.
fn held_out(summary: &ExperimentSummary, row: usize, method: usize) -> f64 {
    let (_, cells) = &summary.table[row];
    cells[method].1
}
