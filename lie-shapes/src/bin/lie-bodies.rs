//! `lie-bodies`: the Lie Bodies experiments on MakeHuman bodies, and shape
//! models of one's own registered meshes (see `lie_shapes::app::cli`).

use lie_shapes::app::cli::{CliError, run};
use std::process::ExitCode;

/// mimalloc rather than glibc's allocator, which keeps freed blocks of a few
/// MB resident (the meshes' encodings, dropped one by one as a fit stores
/// their tangents), so that the peak memory falls with the live data.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
