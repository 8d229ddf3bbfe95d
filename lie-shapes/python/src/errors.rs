//! The Python exceptions of the mesh and model errors: `OSError` (its
//! `FileNotFoundError` and `PermissionError` where they apply) for a file
//! that cannot be read or written, `ValueError` for everything else (a
//! malformed file, a bad mesh, a failed statistic), each with the Rust
//! error's message (which names the file, line, triangle or mesh).

use lie_shapes::{FactoringError, MeshError, ModelError};
use pyo3::PyErr;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use std::io::ErrorKind;

/// The exception of an I/O error, by its kind.
fn io_error(kind: ErrorKind, message: String) -> PyErr {
    match kind {
        ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// The exception of a mesh error.
pub(crate) fn mesh(error: MeshError) -> PyErr {
    match &error {
        MeshError::Io { source, .. } => io_error(source.kind(), error.to_string()),
        _ => PyValueError::new_err(error.to_string()),
    }
}

/// The exception of a model error.
pub(crate) fn model(error: ModelError) -> PyErr {
    match error {
        ModelError::Mesh(e) => mesh(e),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// The exception of a factoring error.
pub(crate) fn factoring(error: FactoringError) -> PyErr {
    match error {
        FactoringError::Model(e) => model(e),
        other => PyValueError::new_err(other.to_string()),
    }
}

/// A `ValueError` with the error's message.
pub(crate) fn value<E: std::fmt::Display>(error: E) -> PyErr {
    PyValueError::new_err(error.to_string())
}
