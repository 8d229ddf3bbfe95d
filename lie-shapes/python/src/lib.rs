//! The native module of the `lie_shapes` Python package: the groups of
//! `lie-groups` as batched classes over numpy arrays, the statistics of
//! `lie-stats`, and meshes and shape models of `lie-shapes`.
//!
//! Every batch operation runs with the GIL released, on rayon's pool above a
//! size threshold; every error is a Python exception (`ValueError` naming the
//! first bad element, `TypeError` for wrong types, `OSError` for files).
//! The Python-facing documentation is `docs/python.md`.

mod arrays;
mod bench;
mod errors;
mod groups;
mod makehuman;
mod meshes;
mod model;
mod parallel;
mod partitioned;
mod stats;

use pyo3::prelude::*;

/// Batches of at least `elements` elements run on several threads (rayon's
/// pool); below, on the calling thread. Returns the previous threshold.
#[pyfunction]
fn set_parallel_threshold(elements: usize) -> usize {
    let previous = parallel::threshold();
    parallel::set_threshold(elements);
    previous
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // As the lie-bodies program does: faer's parallel kernels spin in their
    // workers after they finish, which starves rayon's pool that the batch
    // operations run on.
    faer::set_global_parallelism(faer::Par::Seq);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_PARALLEL_THRESHOLD", parallel::DEFAULT_THRESHOLD)?;
    m.add_function(wrap_pyfunction!(set_parallel_threshold, m)?)?;
    groups::register(m)?;
    stats::register(m)?;
    meshes::register(m)?;
    model::register(m)?;
    makehuman::register(m)?;
    partitioned::register(m)?;
    bench::register(m)?;
    Ok(())
}
