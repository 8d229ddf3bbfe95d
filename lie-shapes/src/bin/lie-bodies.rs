//! `lie-bodies`: the Lie Bodies experiments on MakeHuman bodies, and shape
//! models of one's own registered meshes (see `lie_shapes::app::cli`).

use lie_shapes::app::cli::{CliError, run};
use std::process::ExitCode;

fn main() -> ExitCode {
    // SIGINT, SIGTERM and SIGHUP remove this run's staging entries before it
    // dies; without the handler (it cannot fail on Linux) the next run
    // removes them instead.
    let _ = lie_shapes::app::output::remove_staging_on_signals();
    match run(std::env::args_os(), &mut std::io::stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        // Help and --version come this way too; clap prints them and exits 0.
        Err(CliError::Usage(e)) => e.exit(),
        Err(CliError::Failed(message)) => {
            eprintln!("lie-bodies: {message}");
            ExitCode::FAILURE
        }
    }
}
