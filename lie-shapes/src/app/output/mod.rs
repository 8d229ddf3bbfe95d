//! All-or-nothing outputs: a run writes into a locked staging entry beside
//! its target and moves it into place only when everything succeeded,
//! atomically and without replacing what appeared meanwhile unless `--force`;
//! an output that would destroy one of the run's inputs is refused; stale
//! staging left by a dead run is removed by the next. `docs/robustness.md`
//! ("The program's outputs") has the design and what each failure leaves.

mod checks;
mod inputs;
mod staging;
mod stale;

pub use checks::{check_output_file, check_output_folder};
pub use inputs::{folder_inputs, refuse_overwriting_inputs};
pub use staging::{StagedFile, StagedFolder, remove_staging_on_signals};
pub use stale::remove_stale_staging;

#[cfg(test)]
mod tests;
