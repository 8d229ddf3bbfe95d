//! The groups of `lie-groups` as batched Python classes.

pub(crate) mod batch;
pub(crate) mod class;
mod classes;
pub(crate) mod kinds;

pub(crate) use classes::{PyGA, PyGS, PyGT, PySE2, PySE3, PySE23, PySO2, PySO3, PySim3};
use pyo3::prelude::*;

/// Adds every group class to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySO2>()?;
    m.add_class::<PySE2>()?;
    m.add_class::<PySO3>()?;
    m.add_class::<PySE3>()?;
    m.add_class::<PySim3>()?;
    m.add_class::<PySE23>()?;
    m.add_class::<PyGA>()?;
    m.add_class::<PyGS>()?;
    m.add_class::<PyGT>()?;
    Ok(())
}
