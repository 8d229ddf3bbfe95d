//! The paper's Section 4 on posed populations of growing pose spread: where
//! (if anywhere) one representation overtakes another as rotations grow.
//! The sweep is one plan per spread, run one after another, and the sweep
//! report of their summaries.

use super::error::ReproduceError;
use super::experiment::ExperimentSummary;
use super::pipeline::{reproduce, reproduce_plan};
use super::reproduce::ReproduceOptions;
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
    reproduce_plan(
        &spread_run(options, spreads.first().copied().unwrap_or(0.5), &out),
        spreads,
    )?;
    let mut runs = Vec::with_capacity(spreads.len());
    for &spread in spreads {
        let mut run = spread_run(options, spread, &out);
        run.experiment.out = out.join(format!("spread-{spread}"));
        runs.push((spread, reproduce(&run)?));
    }
    let report =
        super::report::write_sweep(&options.experiment.command, options.bodies, &runs, &out)?;
    Ok((runs, report))
}

/// `options` posed with `spread`, its outputs in `out`.
fn spread_run(options: &ReproduceOptions, spread: f64, out: &std::path::Path) -> ReproduceOptions {
    let mut run = options.clone();
    run.pose_spread = Some(spread);
    run.experiment.out = out.to_path_buf();
    run
}
