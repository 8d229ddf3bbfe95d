//! The plain Rust batch loops that the benchmark script compares the
//! bindings with, timed here so that both run in one process and one run.

use lie_groups::SE3;
use lie_groups::prelude::*;
use nalgebra::Vector6;
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::hint::black_box;
use std::time::Instant;

/// The best of `repeats` times (seconds) of `f`.
fn best(repeats: usize, mut f: impl FnMut()) -> f64 {
    (0..repeats.max(1))
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The seconds (best of `repeats`) of the single-threaded Rust loops over
/// the SE(3) tangents `x` (N, 6) and `y` (N, 6): `exp` of every row of `x`
/// into a `Vec<SE3>`, `log` of those elements, and `compose` of them with the
/// elements of `y`: first each writing into a buffer allocated once (only
/// the operations timed), then each collecting into a new vector (as a
/// caller's `map(..).collect()` does, with the new vector's page faults).
#[pyfunction]
#[pyo3(signature = (x, y, repeats = 5))]
fn _rust_se3_loop_seconds(
    py: Python<'_>,
    x: PyReadonlyArray2<'_, f64>,
    y: PyReadonlyArray2<'_, f64>,
    repeats: usize,
) -> PyResult<(f64, f64, f64, f64, f64, f64)> {
    let rows = |a: &PyReadonlyArray2<'_, f64>| -> PyResult<Vec<Vector6<f64>>> {
        if a.shape()[1] != 6 {
            return Err(PyValueError::new_err("tangents of shape (N, 6) are needed"));
        }
        Ok(a.as_array()
            .rows()
            .into_iter()
            .map(|r| Vector6::from_iterator(r.iter().copied()))
            .collect())
    };
    let (x, y) = (rows(&x)?, rows(&y)?);
    Ok(py.detach(|| {
        let a: Vec<SE3> = x.iter().map(SE3::exp).collect();
        let b: Vec<SE3> = y.iter().map(SE3::exp).collect();
        // Written into buffers allocated once: no allocation or page fault
        // is timed, only the operations (the strictest baseline).
        let mut elements = a.clone();
        let mut tangents = vec![Vector6::zeros(); x.len()];
        let exp = best(repeats, || {
            for (out, x) in elements.iter_mut().zip(&x) {
                *out = SE3::exp(x);
            }
            black_box(&elements);
        });
        let log = best(repeats, || {
            for (out, g) in tangents.iter_mut().zip(&a) {
                *out = g.log();
            }
            black_box(&tangents);
        });
        let compose = best(repeats, || {
            for ((out, g), h) in elements.iter_mut().zip(&a).zip(&b) {
                *out = g.compose(h);
            }
            black_box(&elements);
        });
        let exp_collected = best(repeats, || {
            black_box(x.iter().map(SE3::exp).collect::<Vec<SE3>>());
        });
        let log_collected = best(repeats, || {
            black_box(a.iter().map(|g| g.log()).collect::<Vec<Vector6<f64>>>());
        });
        let compose_collected = best(repeats, || {
            black_box(
                a.iter()
                    .zip(&b)
                    .map(|(g, h)| g.compose(h))
                    .collect::<Vec<SE3>>(),
            );
        });
        (
            exp,
            log,
            compose,
            exp_collected,
            log_collected,
            compose_collected,
        )
    }))
}

/// Adds the benchmark's Rust loops to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_rust_se3_loop_seconds, m)?)
}
