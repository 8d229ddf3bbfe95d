//! `lie-bodies`: the Lie Bodies experiments on MakeHuman bodies, and shape
//! models of one's own registered meshes (see `lie_shapes::app::cli`).

use lie_shapes::app::cli::{CliError, run};
use std::process::ExitCode;

fn main() -> ExitCode {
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
