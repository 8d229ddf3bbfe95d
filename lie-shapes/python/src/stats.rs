//! The statistics of `lie-stats` on batches of any group: the Karcher mean
//! (optionally per factor of a power group), principal geodesic analysis and
//! distance matrices.

use crate::arrays::{Float, Floats, array};
use crate::groups::batch::{Batch, Wrap, metric};
use crate::groups::class::Typed;
use crate::groups::{PyGA, PyGS, PyGT, PySE2, PySE3, PySE23, PySO2, PySO3, PySim3};
use lie_groups::prelude::*;
use lie_groups::{Power, Real, TangentVector};
use lie_stats::{
    ComponentCount, MeanOptions, MeanResult, MeanStart, MeanStep, Pga, PgaOptions, PgaRoute,
    ScalarKernels, StatsError, Synthesis, TangentStorage, karcher_mean, karcher_mean_of_power,
    pairwise_distances,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Runs `$body` with `$b` bound to the batch held by `$object`, whichever
/// group class and scalar type it has (`$G` names its element type).
macro_rules! with_batch {
    ($object:expr, $b:ident => $body:expr) => {{
        let object = $object;
        with_batch!(@try object, $b, $body, PySO2, PySE2, PySO3, PySE3, PySim3, PySE23, PyGA, PyGS, PyGT)
    }};
    (@try $object:ident, $b:ident, $body:expr, $($Class:ident),*) => {{
        $(
            if let Ok(class) = $object.cast::<$Class>() {
                return match &class.get().inner {
                    Typed::F32($b) => $body,
                    Typed::F64($b) => $body,
                };
            }
        )*
        Err(PyTypeError::new_err(format!(
            "expected a batch of group elements (SO3, SE3, ...), found {}",
            $object.get_type().name()?
        )))
    }};
}

/// The Python exception for a statistics error: `ValueError`, except the
/// mean's non-convergence (`lie_shapes.NotConvergedError`, a `ValueError`
/// that carries the last estimate).
fn stats_error<G: Wrap>(py: Python<'_>, error: StatsError<G>) -> PyErr {
    stats_error_with(py, error, |g| {
        Batch::<G>::from_elements(std::slice::from_ref(&g), true)
    })
}

fn stats_error_with<G: std::fmt::Debug, H: Wrap>(
    py: Python<'_>,
    error: StatsError<G>,
    estimate: impl FnOnce(G) -> Batch<H>,
) -> PyErr {
    let message = error.to_string();
    if let StatsError::NotConverged {
        estimate: last,
        iterations,
        worst_update,
        worst_factor,
    } = error
    {
        let raised = (|| -> PyResult<PyErr> {
            let class = py
                .import("lie_shapes._errors")?
                .getattr("NotConvergedError")?;
            let estimate = H::wrap(py, estimate(*last))?;
            let exception = class.call1((
                message.clone(),
                estimate,
                iterations,
                worst_update,
                worst_factor,
            ))?;
            Ok(PyErr::from_value(exception))
        })();
        return raised.unwrap_or_else(|e| e);
    }
    PyValueError::new_err(message)
}

/// The mean options of the keyword arguments (any may be absent).
fn mean_options<G: Wrap>(
    options: Option<&Bound<'_, PyDict>>,
    dim: usize,
) -> PyResult<MeanOptions<G>> {
    let mut result = MeanOptions::<G>::default();
    let Some(options) = options else {
        return Ok(result);
    };
    if let Some(tolerance) = options.get_item("tolerance")?.filter(|v| !v.is_none()) {
        result.tolerance = G::Scalar::constant(tolerance.extract()?);
    }
    if let Some(iterations) = options.get_item("max_iterations")?.filter(|v| !v.is_none()) {
        result.max_iterations = iterations.extract()?;
    }
    if let Some(margin) = options.get_item("spread_margin")?.filter(|v| !v.is_none()) {
        result.spread_margin = G::Scalar::constant(margin.extract()?);
    }
    if let Some(step) = options.get_item("step")?.filter(|v| !v.is_none()) {
        result.step = mean_step(&step.extract::<String>()?)?;
    }
    result.metric = metric(options.get_item("metric")?.as_ref(), dim)?;
    if let Some(start) = options.get_item("start")?.filter(|v| !v.is_none()) {
        result.start = match start.extract::<String>() {
            Ok(name) if name == "first" => MeanStart::FirstSample,
            Ok(name) if name == "exp_of_mean_log" => MeanStart::ExpOfMeanLog,
            Ok(other) => {
                return Err(PyValueError::new_err(format!(
                    "start '{other}': use 'first', 'exp_of_mean_log' or an element"
                )));
            }
            Err(_) => {
                let start = G::unwrap(&start)?;
                if start.batch().is_some() {
                    return Err(PyValueError::new_err("start: a single element is needed"));
                }
                MeanStart::Given(start.first(options.py())?)
            }
        };
    }
    Ok(result)
}

/// A mean step by its name: "fixed" or "newton".
pub(crate) fn mean_step(name: &str) -> PyResult<MeanStep> {
    match name {
        "fixed" => Ok(MeanStep::Fixed),
        "newton" => Ok(MeanStep::Newton),
        other => Err(PyValueError::new_err(format!(
            "step '{other}': use 'fixed' or 'newton'"
        ))),
    }
}

/// The weights, one per sample, as an owned vector.
fn weights<S: Float>(weights: Option<&Bound<'_, PyAny>>, count: usize) -> PyResult<Option<Vec<S>>> {
    let Some(weights) = weights.filter(|w| !w.is_none()) else {
        return Ok(None);
    };
    let floats = Floats::<S>::read(weights, "weights")?;
    if floats.shape() != [count] {
        return Err(PyValueError::new_err(format!(
            "weights: one per sample needed ({count}), shape {:?} given",
            floats.shape()
        )));
    }
    Ok(Some(floats.slice().to_vec()))
}

/// The report of a converged mean, as a dict for `lie_shapes.MeanReport`.
fn report<'py, G: LieGroupExt + Factored>(
    py: Python<'py>,
    mean: Bound<'py, PyAny>,
    result: &MeanResult<G>,
) -> PyResult<Bound<'py, PyAny>> {
    let dict = PyDict::new(py);
    dict.set_item("mean", mean)?;
    dict.set_item("iterations", result.iterations)?;
    let updates: Vec<f64> = result.factor_updates.iter().map(|u| u.as_f64()).collect();
    dict.set_item(
        "factor_updates",
        array(py, updates, Some(result.factor_updates.len()), &[])?,
    )?;
    dict.set_item(
        "worst_update",
        (result.worst_update.0, result.worst_update.1.as_f64()),
    )?;
    let warnings: Vec<(usize, usize, f64)> = result
        .spread_warnings
        .iter()
        .map(|w| (w.sample, w.factor, w.margin))
        .collect();
    dict.set_item("spread_warnings", warnings)?;
    dict.set_item("spread_warning_count", result.spread_warning_count)?;
    Ok(dict.into_any())
}

fn mean_of<'py, G: Wrap>(
    py: Python<'py>,
    samples: &Batch<G>,
    weights_object: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
    factors: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    let options_one = mean_options::<G>(options, G::DIM)?;
    let Some(factors) = factors else {
        let elements = samples.elements_vec(py)?;
        let weights = weights::<G::Scalar>(weights_object, elements.len())?;
        let result = py
            .detach(|| karcher_mean(&elements, weights.as_deref(), &options_one))
            .map_err(|e| stats_error(py, e))?;
        let mean = G::wrap(py, Batch::from_elements(&[result.mean], true))?;
        return report(py, mean, &result);
    };
    let elements = samples.elements_vec(py)?;
    if factors == 0 || !elements.len().is_multiple_of(factors) {
        return Err(PyValueError::new_err(format!(
            "factors={factors}: the {} elements are not whole samples of {factors} factors",
            elements.len()
        )));
    }
    let power: Vec<Power<G>> = elements
        .chunks(factors)
        .map(|c| Power::new(c.to_vec()))
        .collect();
    let weights = weights::<G::Scalar>(weights_object, power.len())?;
    let options = MeanOptions::<Power<G>> {
        start: match options_one.start {
            MeanStart::FirstSample => MeanStart::FirstSample,
            MeanStart::ExpOfMeanLog => MeanStart::ExpOfMeanLog,
            MeanStart::Given(_) => {
                return Err(PyValueError::new_err(
                    "start: a given start is for samples of one factor; use 'first' or 'exp_of_mean_log'",
                ));
            }
        },
        tolerance: options_one.tolerance,
        max_iterations: options_one.max_iterations,
        metric: options_one.metric,
        spread_margin: options_one.spread_margin,
        step: options_one.step,
    };
    let result = py
        .detach(|| karcher_mean_of_power(&power, weights.as_deref(), &options, &ScalarKernels))
        .map_err(|e| {
            stats_error_with(py, e, |g: Power<G>| {
                Batch::<G>::from_elements(g.factors(), false)
            })
        })?;
    let mean = G::wrap(py, Batch::from_elements(result.mean.factors(), false))?;
    report(py, mean, &result)
}

/// The Karcher mean of a batch (the samples), with the report's fields as a
/// dict (`lie_shapes.karcher_mean` makes its `MeanReport`). With `factors`,
/// the batch holds `S * factors` elements, sample after sample, and the mean
/// is taken in the power group, converged per factor.
#[pyfunction]
#[pyo3(signature = (samples, weights = None, options = None, factors = None))]
fn _karcher_mean<'py>(
    py: Python<'py>,
    samples: &Bound<'py, PyAny>,
    weights: Option<&Bound<'py, PyAny>>,
    options: Option<&Bound<'py, PyDict>>,
    factors: Option<usize>,
) -> PyResult<Bound<'py, PyAny>> {
    with_batch!(samples, b => mean_of(py, b, weights, options, factors))
}

fn distances_of<'py, G: Wrap>(
    py: Python<'py>,
    a: &Batch<G>,
    b: Option<&Bound<'py, PyAny>>,
    metric_object: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let metric = metric::<G::Scalar>(metric_object, G::DIM)?;
    let first = a.elements_vec(py)?;
    let Some(b) = b.filter(|b| !b.is_none()) else {
        let matrix = py
            .detach(|| pairwise_distances(&first, &metric))
            .map_err(|e| stats_error(py, e))?;
        let n = first.len();
        let rows: Vec<G::Scalar> = (0..n * n).map(|k| matrix[(k / n, k % n)]).collect();
        return array(py, rows, Some(n), &[n]);
    };
    let second = G::unwrap(b)?.elements_vec(py)?;
    let m = second.len();
    let [out] = py
        .detach(|| {
            crate::parallel::fill(first.len(), [m], |i, [row]| {
                for (d, other) in row.iter_mut().zip(&second) {
                    *d = first[i].distance_with(other, &metric);
                }
                match row.iter().position(|d| !d.as_f64().is_finite()) {
                    None => Ok(()),
                    Some(j) => Err(format!("the distance to element {j} overflows")),
                }
            })
        })
        .map_err(|(i, e)| PyValueError::new_err(format!("distance_matrix: element {i}: {e}")))?;
    array(py, out, Some(first.len()), &[m])
}

/// The geodesic distances between every two elements of `a` (`(N, N)`,
/// symmetric, zero diagonal) or between `a` and `b` (`(N, M)`).
#[pyfunction]
#[pyo3(signature = (a, b = None, metric = None))]
fn distance_matrix<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: Option<&Bound<'py, PyAny>>,
    metric: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    with_batch!(a, batch => distances_of(py, batch, b, metric))
}

/// A fitted PGA of one group, behind the one Python class.
trait AnyPga: Send + Sync {
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
    fn components<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
    fn eigenvalues<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>>;
    fn total_variance(&self) -> f64;
    fn project<'py>(
        &self,
        py: Python<'py>,
        elements: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>>;
    fn synthesize<'py>(
        &self,
        py: Python<'py>,
        coefficients: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>>;
    fn group(&self) -> &'static str;
    fn component_count(&self) -> usize;
}

struct Fitted<G: Wrap>(Pga<G>);

impl<G: Wrap> AnyPga for Fitted<G> {
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        G::wrap(
            py,
            Batch::from_elements(std::slice::from_ref(self.0.mean()), true),
        )
    }
    fn components<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let k = self.0.components().len();
        let values: Vec<G::Scalar> = self
            .0
            .components()
            .iter()
            .flat_map(|c| c.as_slice().to_vec())
            .collect();
        array(py, values, Some(k), &[G::DIM])
    }
    fn eigenvalues<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = self.0.eigenvalues().to_vec();
        array(py, values.clone(), Some(values.len()), &[])
    }
    fn total_variance(&self) -> f64 {
        self.0.total_variance().as_f64()
    }
    fn project<'py>(
        &self,
        py: Python<'py>,
        elements: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let batch = G::unwrap(elements)?;
        let elements = batch.elements_vec(py)?;
        let k = self.0.components().len();
        let rows = py
            .detach(|| self.0.batch().project(&elements))
            .map_err(|e| stats_error(py, e))?;
        let flat: Vec<G::Scalar> = rows.into_iter().flatten().collect();
        array(py, flat, batch.batch(), &[k])
    }
    fn synthesize<'py>(
        &self,
        py: Python<'py>,
        coefficients: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let floats = Floats::<G::Scalar>::read(coefficients, "coefficients")?;
        let (batch, k) = match floats.shape() {
            [k] => (None, *k),
            [n, k] => (Some(*n), *k),
            other => {
                return Err(PyValueError::new_err(format!(
                    "coefficients: expected shape (k,) or (N, k), found {other:?}"
                )));
            }
        };
        let lists: Vec<&[G::Scalar]> = if k == 0 {
            vec![&[]; batch.unwrap_or(1)]
        } else {
            floats.slice().chunks(k).collect()
        };
        let elements = py
            .detach(|| self.0.batch().synthesize(&lists, Synthesis::elements()))
            .map_err(|e| stats_error(py, e))?;
        G::wrap(py, Batch::from_elements(&elements, batch.is_none()))
    }
    fn group(&self) -> &'static str {
        G::NAME
    }
    fn component_count(&self) -> usize {
        self.0.components().len()
    }
}

/// Principal geodesic analysis of a batch of group elements: the mean mu,
/// directions V_k orthonormal in the metric, their variances; coefficients
/// a_k = <log(mu^-1 g), V_k>, synthesis mu exp(sum_k a_k V_k).
#[pyclass(module = "lie_shapes", name = "Pga", frozen)]
pub(crate) struct PyPga {
    inner: Box<dyn AnyPga>,
}

fn fit_of<G: Wrap>(
    py: Python<'_>,
    samples: &Batch<G>,
    components: Option<&Bound<'_, PyAny>>,
    mean: Option<&Bound<'_, PyAny>>,
    storage: &str,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyPga> {
    let mean_options = mean_options::<G>(options, G::DIM)?;
    let components = match components.filter(|c| !c.is_none()) {
        None => ComponentCount::All,
        Some(c) => match c.extract::<usize>() {
            Ok(count) => ComponentCount::Count(count),
            Err(_) => ComponentCount::VarianceFraction(c.extract::<f64>()?),
        },
    };
    let mean = match mean.filter(|m| !m.is_none()) {
        None => None,
        Some(m) => {
            let batch = G::unwrap(m)?;
            if batch.batch().is_some() {
                return Err(PyValueError::new_err("mean: a single element is needed"));
            }
            Some(batch.first(py)?)
        }
    };
    let storage = match storage {
        "float64" => TangentStorage::F64,
        "float32" => TangentStorage::F32,
        other => {
            return Err(PyValueError::new_err(format!(
                "storage '{other}': use 'float64' or 'float32'"
            )));
        }
    };
    let pga_options = PgaOptions {
        components,
        metric: mean_options.metric.clone(),
        mean,
        mean_options,
        storage,
        kernels: ScalarKernels,
        route: PgaRoute::Exact,
        coefficients: false,
    };
    let elements = samples.elements_vec(py)?;
    let pga = py
        .detach(|| Pga::fit(&elements, &pga_options).map(|fit| fit.pga))
        .map_err(|e| stats_error(py, e))?;
    Ok(PyPga {
        inner: Box::new(Fitted(pga)),
    })
}

#[pymethods]
impl PyPga {
    /// Fits the analysis to a batch of samples: components None (all with
    /// nonzero variance), a count, or a fraction in (0, 1] of the variance;
    /// the mean given or the samples' Karcher mean (options: tolerance,
    /// max_iterations, start, spread_margin, metric); storage "float64" or
    /// "float32" (the tangent data held during the fit).
    #[staticmethod]
    #[pyo3(signature = (samples, components = None, mean = None, storage = "float64", **options))]
    fn fit(
        py: Python<'_>,
        samples: &Bound<'_, PyAny>,
        components: Option<&Bound<'_, PyAny>>,
        mean: Option<&Bound<'_, PyAny>>,
        storage: &str,
        options: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PyPga> {
        with_batch!(samples, b => fit_of(py, b, components, mean, storage, options))
    }

    /// The mean, a single element.
    #[getter]
    fn mean<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.inner.mean(py)
    }

    /// The directions V_k, (k, d).
    #[getter]
    fn components<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.inner.components(py)
    }

    /// Their variances (population variances, decreasing), (k,).
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.inner.eigenvalues(py)
    }

    /// The total variance (1/n) sum_i d(mu, p_i)^2.
    #[getter]
    fn total_variance(&self) -> f64 {
        self.inner.total_variance()
    }

    /// The coefficients of elements, (N, k) (or (k,) for one element).
    fn project<'py>(
        &self,
        py: Python<'py>,
        elements: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.inner.project(py, elements)
    }

    /// The elements mu exp(sum_k a_k V_k) of coefficients (N, k') or (k',),
    /// k' <= k.
    fn synthesize<'py>(
        &self,
        py: Python<'py>,
        coefficients: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.inner.synthesize(py, coefficients)
    }

    fn __repr__(&self) -> String {
        format!(
            "Pga(group={}, components={})",
            self.inner.group(),
            self.inner.component_count()
        )
    }
}

/// Adds the statistics to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_karcher_mean, m)?)?;
    m.add_function(wrap_pyfunction!(distance_matrix, m)?)?;
    m.add_class::<PyPga>()?;
    Ok(())
}
