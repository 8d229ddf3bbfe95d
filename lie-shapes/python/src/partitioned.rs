//! The partitioned (Dask) fit of `lie-shapes`: the client's state
//! (`PartitionedFit`) and a worker's task (`partition_sums`), every pass's
//! task and partial sums as bytes; the heavy work (encoding a partition's
//! files, the client's merge, QR and small SVD) runs with the GIL released.
//! The driver is the pure-Python `lie_shapes.dask`.

use crate::arrays::array;
use crate::errors;
use crate::makehuman::PyGeneratedBodies;
use crate::meshes::{PyMesh, gt_batch};
use crate::model::{PyShapeModel, components, encoding, fit_route};
use lie_shapes::app::experiment::PopulationMeshes;
use lie_shapes::app::makehuman::GeneratedBodies;
use lie_shapes::{
    Mesh, MeshEncoder, ModelError, ModelOptions, PartialSums, PartitionedFit, PassTask,
};
use lie_stats::StatsError;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::Arc;

/// The options of a partitioned fit from the keyword arguments (the same
/// on the client and every worker): the sketched route always, its mean
/// taking Newton steps (as the program's and `ShapeModel.fit`'s sketched
/// route), and the mean's `max_iterations`, `tolerance` and `step` from
/// `mean`.
fn options(
    encoding_name: &str,
    count: Option<&Bound<'_, PyAny>>,
    sketch: Option<&Bound<'_, PyDict>>,
    mean: Option<&Bound<'_, PyDict>>,
) -> PyResult<ModelOptions> {
    let mut options = ModelOptions::new(encoding(encoding_name)?, components(count)?)
        .with_route(fit_route("sketched", sketch)?);
    if let Some(mean) = mean {
        for (key, value) in mean.iter() {
            let key: String = key.extract()?;
            match key.as_str() {
                "max_iterations" => options.mean.max_iterations = value.extract()?,
                "tolerance" => options.mean.tolerance = value.extract()?,
                "step" => options.mean.step = crate::stats::mean_step(&value.extract::<String>()?)?,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "mean: unknown option '{other}' (max_iterations, tolerance, step)"
                    )));
                }
            }
        }
    }
    Ok(options)
}

/// The exception of a partitioned fit's error: the mean's non-convergence
/// is `lie_shapes.NotConvergedError` (its estimate a GT batch, one element
/// per triangle), the rest as the model's errors.
fn error(py: Python<'_>, error: ModelError) -> PyErr {
    let message = error.to_string();
    match error {
        ModelError::LieStatistics(StatsError::NotConverged {
            estimate,
            iterations,
            worst_update,
            worst_factor,
        }) => {
            let raised = (|| -> PyResult<PyErr> {
                let class = py
                    .import("lie_shapes._errors")?
                    .getattr("NotConvergedError")?;
                let estimate = gt_batch(py, &estimate)?;
                let exception =
                    class.call1((message, estimate, iterations, worst_update, worst_factor))?;
                Ok(PyErr::from_value(exception))
            })();
            raised.unwrap_or_else(|e| e)
        }
        other => errors::model(other),
    }
}

/// The merged sums of partitions' bytes, in the list's order.
fn merged(parts: &[Vec<u8>], into: PartialSums) -> Result<PartialSums, ModelError> {
    let mut sums = into;
    for part in parts {
        sums.merge(PartialSums::from_bytes(part)?);
    }
    Ok(sums)
}

/// A partitioned fit's population: mesh files, or generated bodies.
enum Population {
    Files(Vec<PathBuf>),
    Generated(Arc<GeneratedBodies>),
}

impl Population {
    /// A list of paths, or a `GeneratedBodies`.
    fn of(object: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(bodies) = object.cast::<PyGeneratedBodies>() {
            return Ok(Population::Generated(Arc::clone(&bodies.get().bodies)));
        }
        Ok(Population::Files(object.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "population: a list of mesh files or a makehuman.GeneratedBodies",
            )
        })?))
    }
}

/// The client's state of a fit over partitions of a population (a list of
/// mesh files, in this order, or a `makehuman.GeneratedBodies`): each pass, `task()` is shipped to the workers, each
/// returns `partition_sums(...)` of its files, and `end_pass(sums)` (or,
/// after the last pass, `finish(sums)`) merges them in the order given.
/// The Lie encoding, with the sketched route: the model of
/// `ShapeModel.fit(..., route="sketched")` on the same meshes (bit for bit
/// with one partition; within the merge's rounding with several).
#[pyclass(module = "lie_shapes", name = "PartitionedFit")]
pub(crate) struct PyPartitionedFit {
    fit: Option<PartitionedFit>,
}

impl PyPartitionedFit {
    fn fit(&mut self) -> PyResult<&mut PartitionedFit> {
        self.fit
            .as_mut()
            .ok_or_else(|| PyValueError::new_err("the fit has finished"))
    }
}

#[pymethods]
impl PyPartitionedFit {
    /// A fit of the meshes in `files` (the client reads the first, for the
    /// mean's start). encoding "lie"; components a count; sketch as in
    /// ShapeModel.fit; mean: {"max_iterations": 100, "tolerance": 1e-10}.
    #[new]
    #[pyo3(signature = (template, population, encoding = "lie", components = None, sketch = None, mean = None))]
    fn new(
        py: Python<'_>,
        template: PyRef<'_, PyMesh>,
        population: &Bound<'_, PyAny>,
        encoding: &str,
        components: Option<&Bound<'_, PyAny>>,
        sketch: Option<&Bound<'_, PyDict>>,
        mean: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let options = self::options(encoding, components, sketch, mean)?;
        let template = Arc::clone(&template.mesh);
        let population = Population::of(population)?;
        let fit = py
            .detach(|| {
                let encoder = MeshEncoder::new(&template, options.encoding)?;
                match &population {
                    Population::Files(files) => PartitionedFit::for_files(encoder, files, &options),
                    Population::Generated(bodies) => {
                        let bodies = PopulationMeshes::Generated(Arc::clone(bodies));
                        PartitionedFit::for_population(encoder, &bodies, &options)
                    }
                }
            })
            .map_err(|e| error(py, e))?;
        Ok(PyPartitionedFit { fit: Some(fit) })
    }

    /// The pass's task for the workers, as bytes (the mean and, after the
    /// sketch's first pass, the basis Q: 8 d (k + p) bytes).
    fn task<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let fit = self.fit()?;
        let bytes = py.detach(|| fit.task().to_bytes());
        Ok(PyBytes::new(py, &bytes))
    }

    /// The number of meshes.
    #[getter]
    fn count(&mut self) -> PyResult<usize> {
        Ok(self.fit()?.count())
    }

    /// The pass under way, in words ("mean iteration 3", "sketch pass 2 of 4").
    #[getter]
    fn pass_name(&mut self) -> PyResult<String> {
        Ok(self.fit()?.pass_name())
    }

    /// Whether the pass under way is the last (its sums go to finish()).
    #[getter]
    fn is_final_pass(&mut self) -> PyResult<bool> {
        Ok(self.fit()?.is_final_pass())
    }

    /// Ends the pass with the partitions' sums (a list of bytes), merged in
    /// the list's order. ValueError for sums that miss or repeat a mesh or
    /// are of another pass; NotConvergedError when the mean's pass budget
    /// runs out.
    fn end_pass(&mut self, py: Python<'_>, sums: Vec<Vec<u8>>) -> PyResult<()> {
        let fit = self.fit()?;
        py.detach(|| fit.end_pass(merged(&sums, fit.sums())?))
            .map_err(|e| error(py, e))
    }

    /// The model and the meshes' coefficients (M, k) from the final pass's
    /// sums (a list of bytes, merged in order).
    fn finish<'py>(
        &mut self,
        py: Python<'py>,
        sums: Vec<Vec<u8>>,
    ) -> PyResult<(PyShapeModel, Bound<'py, PyAny>)> {
        let fit = self
            .fit
            .take()
            .ok_or_else(|| PyValueError::new_err("the fit has finished"))?;
        let (model, coefficients) = py
            .detach(|| {
                let sums = merged(&sums, fit.sums())?;
                fit.finish(sums)
            })
            .map_err(|e| error(py, e))?;
        let (m, k) = (coefficients.len(), model.component_count());
        let flat = coefficients.into_iter().flatten().collect();
        Ok((PyShapeModel::new(model), array(py, flat, Some(m), &[k])?))
    }
}

/// A worker's sums of one pass over its partition: the files `files`,
/// meshes `first..first + len(files)` of the population, read and encoded
/// against `template` 64 at a time with the GIL released. The options must
/// be the client's (PartitionedFit's). ValueError naming a file that cannot
/// be parsed or encoded, OSError for one that cannot be read.
#[pyfunction]
#[pyo3(signature = (template, task, first, files, encoding = "lie", components = None, sketch = None, mean = None))]
#[allow(clippy::too_many_arguments)]
fn partition_sums<'py>(
    py: Python<'py>,
    template: PyRef<'py, PyMesh>,
    task: &Bound<'py, PyBytes>,
    first: usize,
    files: Vec<PathBuf>,
    encoding: &str,
    components: Option<&Bound<'py, PyAny>>,
    sketch: Option<&Bound<'py, PyDict>>,
    mean: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let options = self::options(encoding, components, sketch, mean)?;
    worker_sums(py, &template, task, &options, |task, encoder| {
        task.sums_of_files(encoder, &options, first, &files)
    })
}

/// A worker's sums of one pass over the generated bodies start..stop (each
/// made and encoded, 64 at a time, with the GIL released), as
/// partition_sums. ValueError naming a body that cannot be made.
#[pyfunction]
#[pyo3(signature = (template, task, bodies, start, stop, encoding = "lie", components = None, sketch = None, mean = None))]
#[allow(clippy::too_many_arguments)]
fn generated_partition_sums<'py>(
    py: Python<'py>,
    template: PyRef<'py, PyMesh>,
    task: &Bound<'py, PyBytes>,
    bodies: PyRef<'py, PyGeneratedBodies>,
    start: usize,
    stop: usize,
    encoding: &str,
    components: Option<&Bound<'py, PyAny>>,
    sketch: Option<&Bound<'py, PyDict>>,
    mean: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let options = self::options(encoding, components, sketch, mean)?;
    let bodies = PopulationMeshes::Generated(Arc::clone(&bodies.bodies));
    worker_sums(py, &template, task, &options, |task, encoder| {
        task.sums_of_population(encoder, &options, &bodies, start..stop.max(start))
    })
}

/// A worker's sums as bytes: the task decoded, the template's encoder made
/// and `sums` run with the GIL released.
fn worker_sums<'py>(
    py: Python<'py>,
    template: &PyMesh,
    task: &Bound<'py, PyBytes>,
    options: &ModelOptions,
    sums: impl FnOnce(&PassTask, &MeshEncoder) -> Result<PartialSums, ModelError> + Send,
) -> PyResult<Bound<'py, PyBytes>> {
    let template: Arc<Mesh> = Arc::clone(&template.mesh);
    let task = task.as_bytes();
    let bytes = py
        .detach(|| {
            let encoder = MeshEncoder::new(&template, options.encoding)?;
            let task = PassTask::from_bytes(task)?;
            Ok::<_, ModelError>(sums(&task, &encoder)?.to_bytes())
        })
        .map_err(|e| error(py, e))?;
    Ok(PyBytes::new(py, &bytes))
}

/// Partitions' sums (a list of bytes) merged in order into one (for a tree
/// of merges on the workers); refusals are kept for end_pass.
#[pyfunction]
fn merge_sums<'py>(py: Python<'py>, sums: Vec<Vec<u8>>) -> PyResult<Bound<'py, PyBytes>> {
    let bytes = py.detach(|| {
        let (first, rest) = sums
            .split_first()
            .ok_or_else(|| PyValueError::new_err("merge_sums: no sums"))?;
        let first = PartialSums::from_bytes(first).map_err(errors::model)?;
        merged(rest, first)
            .map(|s| s.to_bytes())
            .map_err(errors::model)
    })?;
    Ok(PyBytes::new(py, &bytes))
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPartitionedFit>()?;
    m.add_function(wrap_pyfunction!(partition_sums, m)?)?;
    m.add_function(wrap_pyfunction!(generated_partition_sums, m)?)?;
    m.add_function(wrap_pyfunction!(merge_sums, m)?)?;
    Ok(())
}
