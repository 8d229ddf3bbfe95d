//! The paper's Section 4 on posed populations of growing pose spread: where
//! (if anywhere) one representation overtakes another as rotations grow.

use super::experiment::ExperimentSummary;
use super::reproduce::{ReproduceError, ReproduceOptions, reproduce};
use super::{Series, line_chart};
use std::fmt::Write as _;
use std::path::PathBuf;

/// The spreads of the sweep.
pub const SWEEP_SPREADS: [f64; 4] = [0.0, 0.25, 0.5, 1.0];

/// Runs [`reproduce`] on the same shapes posed with each spread (into
/// `OUT/spread-S/`), then writes `OUT/sweep.md` (Table 1 per spread) and
/// `OUT/sweep.png` (the held-out error against the spread, per method and
/// component count). Returns each spread's summary and the sweep report.
///
/// # Errors
/// The first failing run's [`ReproduceError`].
pub fn pose_spread_sweep(
    options: &ReproduceOptions,
    spreads: &[f64],
) -> Result<(Vec<(f64, ExperimentSummary)>, PathBuf), ReproduceError> {
    let out = options.experiment.out.clone();
    // Every run's disk, and one run's memory, before the first starts.
    let mut first = options.clone();
    first.pose_spread = Some(spreads.first().copied().unwrap_or(0.5));
    super::reproduce::check_sizes(&first, spreads)?;
    let mut runs = Vec::with_capacity(spreads.len());
    for &spread in spreads {
        let mut run = options.clone();
        run.pose_spread = Some(spread);
        run.experiment.out = out.join(format!("spread-{spread}"));
        runs.push((spread, reproduce(&run)?));
    }
    let mut text = format!(
        "# Section 4 against the pose spread\n\nCommand: `{}`\n\nMean edge RMS reconstruction error (mm), training / held out, the same {} shapes posed with each spread (0: at rest, 1: the full ranges of motion; `docs/posing.md`). Each spread's full report: `spread-S/report.md`.\n\n| spread | k |",
        options.experiment.command, options.bodies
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
                points: runs
                    .iter()
                    .map(|(spread, s)| (*spread, s.table[row].1[m].1))
                    .collect(),
            });
        }
    }
    for (spread, summary) in &runs {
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
    Ok((runs, report))
}
