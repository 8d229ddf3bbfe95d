//! A batch of group elements and every operation on it, generic over the
//! group and its scalar type; the Python classes (`class.rs`) only dispatch
//! here.

use super::kinds::{Group, PointIo};
use crate::arrays::{Float, Floats, Numbers, Rows, broadcast, shaped};
use crate::parallel;
use crate::parallel::Output;
use lie_groups::prelude::*;
use lie_groups::{DenseMatrix, Metric, Real, SquareMatrix, TangentVector};
use numpy::{Element, PyArray1};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyInt, PyTuple};
use std::sync::Arc;

/// `N` elements of `G` (or a single one), stored as `G::PARAMETERS` numbers
/// each, in one flat buffer: an array numpy allocated for large computed
/// batches (with its huge-page hint, so that filling it does not fault on
/// every 4 KiB page), a Rust vector for small ones and for batches gathered
/// from others. Immutable: operations make new batches, clones share the
/// numbers, and the buffer is never handed out (`parameters()` copies it).
pub(crate) struct Batch<G: Group> {
    parameters: Arc<Storage<G::Scalar>>,
    /// `None` for a single element, `Some(n)` for a batch of `n`.
    batch: Option<usize>,
}

impl<G: Group> Clone for Batch<G> {
    fn clone(&self) -> Self {
        Batch {
            parameters: Arc::clone(&self.parameters),
            batch: self.batch,
        }
    }
}

/// A batch's numbers: a Rust vector (small batches, and those gathered from
/// others), or an array numpy allocated (large computed batches).
enum Storage<T: Element> {
    Vec(Vec<T>),
    Numpy(Py<PyArray1<T>>),
}

/// Converting batches to and from their Python class (implemented by the
/// class macro for both scalar types).
pub(crate) trait Wrap: Group + 'static {
    /// The batch as a Python object of its class.
    fn wrap(py: Python<'_>, batch: Batch<Self>) -> PyResult<Bound<'_, PyAny>>;
    /// The batch held by `object`, which must be of this class and scalar
    /// type (a `TypeError` otherwise).
    fn unwrap(object: &Bound<'_, PyAny>) -> PyResult<Batch<Self>>;
}

type T<G> = <G as LieGroup>::Scalar;

/// A failure at one element, as `(index, what was wrong)`.
type Failure = (usize, String);

/// The tangent with coordinates `x`.
fn tangent<G: Group>(x: &[T<G>]) -> G::Tangent {
    <G::Tangent as TangentVector<T<G>>>::from_slice(x)
}

/// Writes a square matrix row-major.
fn write_square<S: Float, M: SquareMatrix<S>>(m: &M, out: &mut [S]) {
    let n = m.size();
    for i in 0..n {
        for j in 0..n {
            out[n * i + j] = m.entry(i, j);
        }
    }
}

/// Writes a rectangular matrix row-major.
fn write_dense<S: Float, M: DenseMatrix<S>>(m: &M, out: &mut [S]) {
    let dense = m.to_dense();
    let columns = dense.ncols();
    for i in 0..dense.nrows() {
        for j in 0..columns {
            out[columns * i + j] = dense[(i, j)];
        }
    }
}

fn finite_or<S: Float>(values: &[S], what: &str) -> Result<(), String> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(k) => Err(format!(
            "{what} coordinate {k} is not finite (found {}): the result leaves the floating-point range",
            values[k]
        )),
    }
}

/// The `ValueError` for a failure at element `index` of an operation.
fn failed(operation: &str, noun: &str, batch: Option<usize>, (index, message): Failure) -> PyErr {
    match batch {
        Some(_) => PyValueError::new_err(format!("{operation}: {noun} {index}: {message}")),
        None => PyValueError::new_err(format!("{operation}: {message}")),
    }
}

/// `value`, or, when `asked`, the tuple of `value` and the Jacobians, each
/// shaped `(n, *shape)` (or `shape` for a single element).
fn with_jacobians<'py, S: Float, const K: usize>(
    py: Python<'py>,
    value: Bound<'py, PyAny>,
    batch: Option<usize>,
    asked: bool,
    jacobians: [(Output<'py, S>, &[usize]); K],
) -> PyResult<Bound<'py, PyAny>> {
    if !asked {
        return Ok(value);
    }
    let mut items = vec![value];
    for (jacobian, shape) in jacobians {
        items.push(jacobian.shaped(py, batch, shape)?);
    }
    Ok(PyTuple::new(py, items)?.into_any())
}

/// Elements read with broadcasting.
#[derive(Clone, Copy)]
struct Elements<'a, G: Group> {
    rows: Rows<'a, T<G>>,
    _group: std::marker::PhantomData<G>,
}

impl<'a, G: Group> Elements<'a, G> {
    /// The `batch` elements stored in `numbers`.
    fn new(numbers: &'a [T<G>], batch: Option<usize>) -> Self {
        Elements {
            rows: Rows::new(numbers, G::PARAMETERS, batch),
            _group: std::marker::PhantomData,
        }
    }

    #[inline]
    fn get(&self, i: usize) -> G {
        G::from_parameters(self.rows.row(i))
    }
}

impl<G: Wrap> Batch<G> {
    const D: usize = G::DIM;
    const N: usize = G::MATRIX_SIZE;
    const P: usize = G::PARAMETERS;

    /// A batch of these numbers (`P` per element), unchecked.
    fn new(parameters: Output<'_, T<G>>, batch: Option<usize>) -> Self {
        let storage = match parameters {
            Output::Small(numbers) => Storage::Vec(numbers),
            Output::Large(array) => Storage::Numpy(array.unbind()),
        };
        Batch {
            parameters: Arc::new(storage),
            batch,
        }
    }

    /// A batch of these numbers (`P` per element), unchecked.
    fn from_vec(parameters: Vec<T<G>>, batch: Option<usize>) -> Self {
        Self::new(Output::Small(parameters), batch)
    }

    fn wrap_new<'py>(
        py: Python<'py>,
        parameters: Output<'py, T<G>>,
        batch: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        G::wrap(py, Self::new(parameters, batch))
    }

    /// The stored numbers, for reading.
    fn numbers<'a, 'py>(&'a self, py: Python<'py>) -> PyResult<Numbers<'a, 'py, T<G>>> {
        match &*self.parameters {
            Storage::Vec(numbers) => Ok(Numbers::Slice(numbers)),
            Storage::Numpy(array) => Numbers::of(array.bind(py), G::NAME),
        }
    }

    /// The elements whose numbers `numbers` holds (this batch's).
    fn elements<'a>(&self, numbers: &'a Numbers<'_, '_, T<G>>) -> PyResult<Elements<'a, G>> {
        Ok(Elements::new(numbers.as_slice()?, self.batch))
    }

    /// `None` for a single element, else the number of elements.
    pub(crate) fn batch(&self) -> Option<usize> {
        self.batch
    }

    /// The number of elements (1 for a single one).
    pub(crate) fn len(&self) -> usize {
        self.batch.unwrap_or(1)
    }

    /// The first element.
    pub(crate) fn first(&self, py: Python<'_>) -> PyResult<G> {
        let numbers = self.numbers(py)?;
        Ok(self.elements(&numbers)?.get(0))
    }

    /// Every element, in order.
    pub(crate) fn elements_vec(&self, py: Python<'_>) -> PyResult<Vec<G>> {
        let numbers = self.numbers(py)?;
        let elements = self.elements(&numbers)?;
        Ok((0..self.len()).map(|i| elements.get(i)).collect())
    }

    /// A batch of these elements (`single`: one element, not a batch of one).
    pub(crate) fn from_elements(elements: &[G], single: bool) -> Self {
        let mut parameters = vec![T::<G>::default(); elements.len() * Self::P];
        for (g, out) in elements.iter().zip(parameters.chunks_exact_mut(Self::P)) {
            g.write_parameters(out);
        }
        let batch = if single { None } else { Some(elements.len()) };
        Self::from_vec(parameters, batch)
    }

    fn operation(name: &str) -> String {
        format!("{}.{name}", G::NAME)
    }

    // Construction.

    /// `exp(x)` of tangents `(N, d)` or `(d,)`, optionally with `J_r(x)`.
    pub(crate) fn exp<'py>(
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        jacobian: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (x, n) = Floats::<T<G>>::read_finite(x, &[Self::D], "tangent")?;
        let rows = Rows::new(x.slice(), Self::D, n);
        let len = n.unwrap_or(1);
        let (d, p) = (Self::D, Self::P);
        let [parameters, jacobians] = parallel::fill_arrays(
            py,
            len,
            [p, if jacobian { d * d } else { 0 }],
            |i, [out, j]| {
                let x = tangent::<G>(rows.row(i));
                let g = if jacobian {
                    let (g, jr) = G::exp_with_jacobian(&x);
                    write_square(&jr, j);
                    g
                } else {
                    G::exp(&x)
                };
                g.validate_computed().map_err(|e| e.to_string())?;
                g.write_parameters(out);
                Ok(())
            },
        )
        .map_err(|f| failed(&Self::operation("exp"), "tangent", n, f))?;
        let g = Self::wrap_new(py, parameters, n)?;
        with_jacobians(py, g, n, jacobian, [(jacobians, &[d, d])])
    }

    /// The elements with these matrices `(N, n, n)` or `(n, n)`, checked.
    pub(crate) fn from_matrix<'py>(
        py: Python<'py>,
        m: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let floats = Floats::<T<G>>::read(m, "matrix")?;
        let n = floats.batch(&[Self::N, Self::N], "matrix")?;
        let rows = Rows::new(floats.slice(), Self::N * Self::N, n);
        let [parameters] = parallel::fill_arrays(py, n.unwrap_or(1), [Self::P], |i, [out]| {
            G::from_matrix(rows.row(i))?.write_parameters(out);
            Ok(())
        })
        .map_err(|f| failed(&Self::operation("from_matrix"), "matrix", n, f))?;
        Self::wrap_new(py, parameters, n)
    }

    /// The elements stored as these numbers `(N, P)` or `(P,)`, validated.
    pub(crate) fn from_parameters<'py>(
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let floats = Floats::<T<G>>::read(p, "parameters")?;
        let n = floats.batch(&[Self::P], "parameters")?;
        let rows = Rows::new(floats.slice(), Self::P, n);
        let [parameters] = parallel::fill_arrays(py, n.unwrap_or(1), [Self::P], |i, [out]| {
            let row = rows.row(i);
            G::from_parameters(row)
                .validate()
                .map_err(|e| e.to_string())?;
            out.copy_from_slice(row);
            Ok(())
        })
        .map_err(|f| failed(&Self::operation("from_parameters"), "element", n, f))?;
        Self::wrap_new(py, parameters, n)
    }

    /// `n` identities (`None`: a single one).
    pub(crate) fn identity<'py>(py: Python<'py>, n: Option<usize>) -> PyResult<Bound<'py, PyAny>> {
        let [parameters] = parallel::fill_arrays(py, n.unwrap_or(1), [Self::P], |_, [out]| {
            G::identity().write_parameters(out);
            Ok::<(), String>(())
        })
        .map_err(|f| failed(&Self::operation("identity"), "element", n, f))?;
        Self::wrap_new(py, parameters, n)
    }

    /// The batches one after another.
    pub(crate) fn concatenate<'py>(
        py: Python<'py>,
        batches: &[Self],
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut parameters = Vec::with_capacity(batches.iter().map(|b| b.len() * Self::P).sum());
        for b in batches {
            parameters.extend_from_slice(b.numbers(py)?.as_slice()?);
        }
        let n = parameters.len() / Self::P;
        G::wrap(py, Self::from_vec(parameters, Some(n)))
    }

    /// A copy in scalar type `H` (the same group): the same numbers for the
    /// same type; rounded (or widened) for the other, with every rotation
    /// projected onto the nearest rotation there (a float32 rotation is
    /// orthonormal only to float32's rounding), and validated.
    pub(crate) fn convert<'py, H: Wrap>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let same = std::any::TypeId::of::<T<G>>() == std::any::TypeId::of::<T<H>>();
        let mut converted: Vec<T<H>> = self
            .numbers(py)?
            .as_slice()?
            .iter()
            .map(|v| T::<H>::constant(v.as_f64()))
            .collect();
        let p = H::PARAMETERS;
        for (i, row) in converted.chunks_exact_mut(p).enumerate() {
            let element = H::from_parameters(row);
            let element = if same { element } else { element.projected() };
            element.validate().map_err(|e| {
                failed(
                    &format!("{}.astype", G::NAME),
                    "element",
                    self.batch,
                    (i, e.to_string()),
                )
            })?;
            element.write_parameters(row);
        }
        H::wrap(py, Batch::<H>::from_vec(converted, self.batch))
    }

    /// The numbers of the first element.
    pub(crate) fn first_parameters(&self, py: Python<'_>) -> PyResult<Vec<T<G>>> {
        Ok(self.numbers(py)?.as_slice()?[..Self::P].to_vec())
    }

    // Reading.

    /// The numbers that store the elements, `(N, P)` or `(P,)` (a copy).
    pub(crate) fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let copy = PyArray1::from_slice(py, self.numbers(py)?.as_slice()?);
        shaped(copy, self.batch, &[Self::P])
    }

    /// The matrices, `(N, n, n)` or `(n, n)`.
    pub(crate) fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let numbers = self.numbers(py)?;
        let n = Self::N;
        if G::PARAMETERS_ARE_MATRIX {
            // A copy, element by element on the pool (one thread's memcpy
            // of 1,000,000 rotations takes 6 ms; two take 4).
            let stored = numbers.as_slice()?;
            let [out] = parallel::fill_arrays(py, self.len(), [n * n], |i, [out]| {
                out.copy_from_slice(&stored[i * n * n..(i + 1) * n * n]);
                Ok::<(), String>(())
            })
            .map_err(|f| failed(&Self::operation("matrix"), "element", self.batch, f))?;
            return out.shaped(py, self.batch, &[n, n]);
        }
        let elements = self.elements(&numbers)?;
        let [out] = parallel::fill_arrays(py, self.len(), [n * n], |i, [out]| {
            write_square(&elements.get(i).matrix(), out);
            Ok::<(), String>(())
        })
        .map_err(|f| failed(&Self::operation("matrix"), "element", self.batch, f))?;
        out.shaped(py, self.batch, &[n, n])
    }

    /// Element `index` (an integer) or a batch of the selected elements
    /// (a slice, an integer array or a boolean mask, as numpy indexes).
    pub(crate) fn get_item<'py>(
        &self,
        py: Python<'py>,
        index: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let Some(len) = self.batch else {
            return Err(PyTypeError::new_err(format!(
                "a single {} element cannot be indexed",
                G::NAME
            )));
        };
        let p = Self::P;
        if index.is_instance_of::<PyInt>()
            || index.hasattr("__index__")? && !index.hasattr("shape")?
        {
            let i: isize = index.extract()?;
            let position = if i < 0 { i + len as isize } else { i };
            if position < 0 || position >= len as isize {
                return Err(PyIndexError::new_err(format!(
                    "index {i} is out of range for {len} elements"
                )));
            }
            let k = position as usize;
            let one = self.numbers(py)?.as_slice()?[k * p..(k + 1) * p].to_vec();
            return G::wrap(py, Self::from_vec(one, None));
        }
        let numpy = py.import("numpy")?;
        let positions = numpy.getattr("arange")?.call1((len,))?.get_item(index)?;
        let positions: Vec<i64> = numpy
            .getattr("atleast_1d")?
            .call1((positions,))?
            .call_method1("astype", ("int64",))?
            .call_method0("tolist")?
            .extract()?;
        let numbers = self.numbers(py)?;
        let numbers = numbers.as_slice()?;
        let mut parameters = Vec::with_capacity(positions.len() * p);
        for &k in &positions {
            let k = k as usize;
            parameters.extend_from_slice(&numbers[k * p..(k + 1) * p]);
        }
        G::wrap(py, Self::from_vec(parameters, Some(positions.len())))
    }

    // Maps of one batch.

    /// `log(g)`, optionally with `J_r^-1(log g)`.
    pub(crate) fn log<'py>(&self, py: Python<'py>, jacobian: bool) -> PyResult<Bound<'py, PyAny>> {
        let numbers = self.numbers(py)?;
        let elements = self.elements(&numbers)?;
        let d = Self::D;
        let [x, j] = parallel::fill_arrays(
            py,
            self.len(),
            [d, if jacobian { d * d } else { 0 }],
            |i, [x, j]| {
                let g = elements.get(i);
                let value = if jacobian {
                    let (value, jacobian) = g.log_with_jacobian().map_err(|e| e.to_string())?;
                    write_square(&jacobian, j);
                    value
                } else {
                    g.log()
                };
                x.copy_from_slice(value.as_slice());
                finite_or(x, "log")
            },
        )
        .map_err(|f| failed(&Self::operation("log"), "element", self.batch, f))?;
        let x = x.shaped(py, self.batch, &[d])?;
        with_jacobians(py, x, self.batch, jacobian, [(j, &[d, d])])
    }

    /// `g^-1`, optionally with its Jacobian `-Ad(g)`.
    pub(crate) fn inverse<'py>(
        &self,
        py: Python<'py>,
        jacobian: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let numbers = self.numbers(py)?;
        let elements = self.elements(&numbers)?;
        let (d, p) = (Self::D, Self::P);
        let [out, j] = parallel::fill_arrays(
            py,
            self.len(),
            [p, if jacobian { d * d } else { 0 }],
            |i, [out, j]| {
                let g = elements.get(i);
                let inverse = if jacobian {
                    let (inverse, jacobian) = g.inverse_with_jacobian();
                    write_square(&jacobian, j);
                    inverse
                } else {
                    g.inverse()
                };
                inverse.validate_computed().map_err(|e| e.to_string())?;
                inverse.write_parameters(out);
                Ok(())
            },
        )
        .map_err(|f| failed(&Self::operation("inverse"), "element", self.batch, f))?;
        let g = Self::wrap_new(py, out, self.batch)?;
        with_jacobians(py, g, self.batch, jacobian, [(j, &[d, d])])
    }

    /// The adjoint matrices `Ad(g)`, `(N, d, d)`.
    pub(crate) fn adjoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let numbers = self.numbers(py)?;
        let elements = self.elements(&numbers)?;
        let d = Self::D;
        let [out] = parallel::fill_arrays(py, self.len(), [d * d], |i, [out]| {
            write_square(&elements.get(i).adjoint(), out);
            finite_or(out, "adjoint")
        })
        .map_err(|f| failed(&Self::operation("adjoint"), "element", self.batch, f))?;
        out.shaped(py, self.batch, &[d, d])
    }

    // Operations of two batches.

    /// An operation of `self` and `other` (broadcast) that gives elements and,
    /// when `jacobians`, the Jacobians with respect to both.
    fn binary<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        name: &str,
        jacobians: bool,
        f: impl Fn(&G, &G) -> (G, Option<(G::Jacobian, G::Jacobian)>) + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let other = G::unwrap(other)?;
        let batch = broadcast(self.batch, other.batch, &Self::operation(name))?;
        let (first, second) = (self.numbers(py)?, other.numbers(py)?);
        let (a, b) = (self.elements(&first)?, other.elements(&second)?);
        Self::elements_of(py, name, batch, jacobians, |i| f(&a.get(i), &b.get(i)))
    }

    /// The elements `f(i)` of a result of `batch` elements (broadcast) and,
    /// when `jacobians`, the two Jacobians `f` gives with each; an element
    /// out of range is an error of the operation `name` naming its index.
    fn elements_of<'py>(
        py: Python<'py>,
        name: &str,
        batch: Option<usize>,
        jacobians: bool,
        f: impl Fn(usize) -> (G, Option<(G::Jacobian, G::Jacobian)>) + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (d, p) = (Self::D, Self::P);
        let width = if jacobians { d * d } else { 0 };
        let [out, j_first, j_second] = parallel::fill_arrays(
            py,
            batch.unwrap_or(1),
            [p, width, width],
            |i, [out, j_first, j_second]| {
                let (value, js) = f(i);
                if let Some((first, second)) = js {
                    write_square(&first, j_first);
                    write_square(&second, j_second);
                }
                value.validate_computed().map_err(|e| e.to_string())?;
                value.write_parameters(out);
                Ok(())
            },
        )
        .map_err(|f| failed(&Self::operation(name), "element", batch, f))?;
        let g = Self::wrap_new(py, out, batch)?;
        with_jacobians(
            py,
            g,
            batch,
            jacobians,
            [(j_first, &[d, d]), (j_second, &[d, d])],
        )
    }

    /// `self other`, optionally with `(J_self, J_other)`.
    pub(crate) fn compose<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        jacobians: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.binary(py, other, "compose", jacobians, |a, b| {
            if jacobians {
                let (c, ja, jb) = a.compose_with_jacobians(b);
                (c, Some((ja, jb)))
            } else {
                (a.compose(b), None)
            }
        })
    }

    /// `self^-1 other`, optionally with `(J_self, J_other)`.
    pub(crate) fn between<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        jacobians: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.binary(py, other, "between", jacobians, |a, b| {
            if jacobians {
                let (c, ja, jb) = a.between_with_jacobians(b);
                (c, Some((ja, jb)))
            } else {
                (a.between(b), None)
            }
        })
    }

    /// A map of elements and tangents (broadcast) to elements, optionally
    /// with the Jacobians with respect to the element and the tangent.
    fn with_tangent<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        name: &str,
        jacobians: bool,
        f: impl Fn(&G, &G::Tangent) -> (G, Option<(G::Jacobian, G::Jacobian)>) + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (x, n) = Floats::<T<G>>::read_finite(x, &[Self::D], "tangent")?;
        let batch = broadcast(self.batch, n, &Self::operation(name))?;
        let numbers = self.numbers(py)?;
        let (a, rows) = (self.elements(&numbers)?, Rows::new(x.slice(), Self::D, n));
        Self::elements_of(py, name, batch, jacobians, |i| {
            f(&a.get(i), &tangent::<G>(rows.row(i)))
        })
    }

    /// `self exp(x)`, optionally with `(J_self, J_x)`.
    pub(crate) fn rplus<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        jacobians: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.with_tangent(py, x, "rplus", jacobians, |a, x| {
            if jacobians {
                let (c, ja, jx) = a.rplus_with_jacobians(x);
                (c, Some((ja, jx)))
            } else {
                (a.rplus(x), None)
            }
        })
    }

    /// `exp(x) self`.
    pub(crate) fn lplus<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.with_tangent(py, x, "lplus", false, |a, x| (a.lplus(x), None))
    }

    /// A map of two batches (broadcast) to tangents, optionally with the
    /// Jacobians with respect to both.
    fn to_tangent<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        name: &str,
        jacobians: bool,
        f: impl Fn(&G, &G) -> Result<(G::Tangent, Option<(G::Jacobian, G::Jacobian)>), String> + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let other = G::unwrap(other)?;
        let batch = broadcast(self.batch, other.batch, &Self::operation(name))?;
        let (first, second) = (self.numbers(py)?, other.numbers(py)?);
        let (a, b) = (self.elements(&first)?, other.elements(&second)?);
        let d = Self::D;
        let width = if jacobians { d * d } else { 0 };
        let [out, ja, jb] = parallel::fill_arrays(
            py,
            batch.unwrap_or(1),
            [d, width, width],
            |i, [out, ja, jb]| {
                let (value, js) = f(&a.get(i), &b.get(i))?;
                if let Some((j_a, j_b)) = js {
                    write_square(&j_a, ja);
                    write_square(&j_b, jb);
                }
                out.copy_from_slice(value.as_slice());
                finite_or(out, "tangent")
            },
        )
        .map_err(|f| failed(&Self::operation(name), "element", batch, f))?;
        let x = out.shaped(py, batch, &[d])?;
        with_jacobians(py, x, batch, jacobians, [(ja, &[d, d]), (jb, &[d, d])])
    }

    /// `self (-) other = log(other^-1 self)`, optionally with `(J_self, J_other)`.
    pub(crate) fn rminus<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        jacobians: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.to_tangent(py, other, "rminus", jacobians, |a, b| {
            if jacobians {
                let (d, ja, jb) = a.rminus_with_jacobians(b).map_err(|e| e.to_string())?;
                Ok((d, Some((ja, jb))))
            } else {
                Ok((a.rminus(b), None))
            }
        })
    }

    /// `log(self other^-1)`.
    pub(crate) fn lminus<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.to_tangent(py, other, "lminus", false, |a, b| Ok((a.lminus(b), None)))
    }

    /// `self exp(t log(self^-1 other))` for scalar or per-element `t`.
    pub(crate) fn interpolate<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        t: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let other = G::unwrap(other)?;
        let (t, n) = Floats::<T<G>>::read_finite(t, &[], "t")?;
        let operation = Self::operation("interpolate");
        let batch = broadcast(
            broadcast(self.batch, other.batch, &operation)?,
            n,
            &operation,
        )?;
        let (first, second) = (self.numbers(py)?, other.numbers(py)?);
        let (a, b, ts) = (
            self.elements(&first)?,
            other.elements(&second)?,
            Rows::new(t.slice(), 1, n),
        );
        Self::elements_of(py, "interpolate", batch, false, |i| {
            (a.get(i).interpolate(&b.get(i), ts.row(i)[0]), None)
        })
    }

    /// `|log(self^-1 other)|` in `metric`, `(N,)` or a float.
    pub(crate) fn distance<'py>(
        &self,
        py: Python<'py>,
        other: &Bound<'py, PyAny>,
        metric: &Metric<T<G>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let other = G::unwrap(other)?;
        let batch = broadcast(self.batch, other.batch, &Self::operation("distance"))?;
        let (first, second) = (self.numbers(py)?, other.numbers(py)?);
        let (a, b) = (self.elements(&first)?, other.elements(&second)?);
        let [out] = parallel::fill_arrays(py, batch.unwrap_or(1), [1], |i, [out]| {
            out[0] = a.get(i).distance_with(&b.get(i), metric);
            finite_or(out, "distance")
        })
        .map_err(|f| failed(&Self::operation("distance"), "element", batch, f))?;
        match batch {
            Some(_) => out.shaped(py, batch, &[]),
            None => Ok(out.first().as_f64().into_pyobject(py)?.into_any()),
        }
    }

    /// The action on points `(N, k)` or `(k,)` (broadcast), optionally with
    /// `(J_g, J_p)`, `(N, k, d)` and `(N, k, k)`.
    pub(crate) fn act<'py>(
        &self,
        py: Python<'py>,
        points: &Bound<'py, PyAny>,
        jacobians: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = <G::Point as PointIo<T<G>>>::DIM;
        let (points, n) = Floats::<T<G>>::read_finite(points, &[k], "point")?;
        let batch = broadcast(self.batch, n, &Self::operation("act"))?;
        let numbers = self.numbers(py)?;
        let (a, rows) = (self.elements(&numbers)?, Rows::new(points.slice(), k, n));
        let d = Self::D;
        let (wg, wp) = if jacobians { (k * d, k * k) } else { (0, 0) };
        let [out, jg, jp] =
            parallel::fill_arrays(py, batch.unwrap_or(1), [k, wg, wp], |i, [out, jg, jp]| {
                let (g, p) = (a.get(i), <G::Point as PointIo<T<G>>>::read(rows.row(i)));
                let q = if jacobians {
                    let (q, j_g, j_p) = g.act_with_jacobians(&p);
                    write_dense(&j_g, jg);
                    write_dense(&j_p, jp);
                    q
                } else {
                    g.act(&p)
                };
                q.write(out);
                finite_or(out, "point")
            })
            .map_err(|f| failed(&Self::operation("act"), "element", batch, f))?;
        let q = out.shaped(py, batch, &[k])?;
        with_jacobians(py, q, batch, jacobians, [(jg, &[k, d]), (jp, &[k, k])])
    }

    // Maps of tangents (static).

    /// A map of tangents to matrices (`hat`, the Jacobians of `exp`).
    fn of_tangents<'py>(
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        name: &str,
        width: usize,
        f: impl Fn(&G::Tangent, &mut [T<G>]) -> Result<(), String> + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (x, n) = Floats::<T<G>>::read_finite(x, &[Self::D], "tangent")?;
        let rows = Rows::new(x.slice(), Self::D, n);
        let [out] = parallel::fill_arrays(py, n.unwrap_or(1), [width * width], |i, [out]| {
            f(&tangent::<G>(rows.row(i)), out)?;
            finite_or(out, "matrix")
        })
        .map_err(|f| failed(&Self::operation(name), "tangent", n, f))?;
        out.shaped(py, n, &[width, width])
    }

    /// The algebra matrices `hat(x)`.
    pub(crate) fn hat<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        Self::of_tangents(py, x, "hat", Self::N, |x, out| {
            write_square(&G::hat(x), out);
            Ok(())
        })
    }

    /// `J_r(x)`, `J_l(x)` or their inverses (`which`: right, left, right
    /// inverse, left inverse).
    pub(crate) fn jacobian<'py>(
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        which: Jacobian,
    ) -> PyResult<Bound<'py, PyAny>> {
        Self::of_tangents(py, x, which.name(), Self::D, |x, out| {
            let j = match which {
                Jacobian::Right => G::right_jacobian(x),
                Jacobian::Left => G::left_jacobian(x),
                Jacobian::RightInverse => {
                    G::right_jacobian_inverse(x).map_err(|e| e.to_string())?
                }
                Jacobian::LeftInverse => G::left_jacobian_inverse(x).map_err(|e| e.to_string())?,
            };
            write_square(&j, out);
            Ok(())
        })
    }

    /// The tangent coordinates `vee(m)` of algebra matrices `(N, n, n)`.
    pub(crate) fn vee<'py>(py: Python<'py>, m: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (floats, n) = Floats::<T<G>>::read_finite(m, &[Self::N, Self::N], "matrix")?;
        let rows = Rows::new(floats.slice(), Self::N * Self::N, n);
        let size = Self::N;
        let [out] = parallel::fill_arrays(py, n.unwrap_or(1), [Self::D], |i, [out]| {
            let row = rows.row(i);
            let mut m = G::Matrix::zeros(size);
            for r in 0..size {
                for c in 0..size {
                    m.set_entry(r, c, row[size * r + c]);
                }
            }
            out.copy_from_slice(G::vee(&m).as_slice());
            Ok::<(), String>(())
        })
        .map_err(|f| failed(&Self::operation("vee"), "matrix", n, f))?;
        out.shaped(py, n, &[Self::D])
    }
}

/// Which Jacobian of `exp` to compute.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Jacobian {
    /// `J_r(x)`.
    Right,
    /// `J_l(x)`.
    Left,
    /// `J_r(x)^-1`.
    RightInverse,
    /// `J_l(x)^-1`.
    LeftInverse,
}

impl Jacobian {
    fn name(self) -> &'static str {
        match self {
            Jacobian::Right => "right_jacobian",
            Jacobian::Left => "left_jacobian",
            Jacobian::RightInverse => "right_jacobian_inverse",
            Jacobian::LeftInverse => "left_jacobian_inverse",
        }
    }
}

/// The metric named by `metric`: `None` or `"frobenius"` (the paper's, the
/// default), `"coordinate"`, or `dim` positive weights.
pub(crate) fn metric<S: Float>(
    metric: Option<&Bound<'_, PyAny>>,
    dim: usize,
) -> PyResult<Metric<S>> {
    let Some(metric) = metric.filter(|m| !m.is_none()) else {
        return Ok(Metric::frobenius());
    };
    if let Ok(name) = metric.extract::<String>() {
        return match name.as_str() {
            "frobenius" => Ok(Metric::frobenius()),
            "coordinate" => Ok(Metric::coordinate()),
            other => Err(PyValueError::new_err(format!(
                "metric '{other}': use 'frobenius', 'coordinate' or {dim} weights"
            ))),
        };
    }
    let weights = Floats::<S>::read(metric, "metric weights")?;
    if weights.shape() != [dim] {
        return Err(PyValueError::new_err(format!(
            "metric weights: {dim} needed (one per tangent coordinate), shape {:?} given",
            weights.shape()
        )));
    }
    Metric::diagonal(weights.slice().to_vec())
        .map_err(|e| PyValueError::new_err(format!("metric weights: {e}")))
}

/// One input of [`Batch::build`]: its numbers, batch length and row width.
pub(crate) struct Part<'py, S: Float> {
    floats: Floats<'py, S>,
    batch: Option<usize>,
    width: usize,
}

impl<'py, S: Float> Part<'py, S> {
    /// Reads `object` as items of shape `inner` (every number finite).
    pub(crate) fn read(object: &Bound<'py, PyAny>, inner: &[usize], what: &str) -> PyResult<Self> {
        let (floats, batch) = Floats::read_finite(object, inner, what)?;
        Ok(Part {
            floats,
            batch,
            width: inner.iter().product(),
        })
    }
}

impl<G: Wrap> Batch<G> {
    /// Elements built from the rows of several inputs (broadcast against
    /// each other) by `f`, which names what is wrong with a bad row.
    pub(crate) fn build<'py>(
        py: Python<'py>,
        name: &str,
        parts: &[Part<'py, T<G>>],
        f: impl Fn(&[&[T<G>]]) -> Result<G, String> + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let operation = Self::operation(name);
        let mut batch = parts.first().and_then(|p| p.batch);
        for part in &parts[1..] {
            batch = broadcast(batch, part.batch, &operation)?;
        }
        let rows: Vec<Rows<'_, T<G>>> = parts
            .iter()
            .map(|p| Rows::new(p.floats.slice(), p.width, p.batch))
            .collect();
        let [out] = parallel::fill_arrays(py, batch.unwrap_or(1), [Self::P], |i, [out]| {
            let items: Vec<&[T<G>]> = rows.iter().map(|r| r.row(i)).collect();
            let g = f(&items)?;
            g.validate().map_err(|e| e.to_string())?;
            g.write_parameters(out);
            Ok(())
        })
        .map_err(|f| failed(&operation, "element", batch, f))?;
        Self::wrap_new(py, out, batch)
    }

    /// An array of items of shape `inner` computed from each element.
    pub(crate) fn map_to_array<'py>(
        &self,
        py: Python<'py>,
        inner: &[usize],
        f: impl Fn(&G, &mut [T<G>]) + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let numbers = self.numbers(py)?;
        let elements = self.elements(&numbers)?;
        let [out] = parallel::fill_arrays(py, self.len(), [inner.iter().product()], |i, [out]| {
            f(&elements.get(i), out);
            Ok::<(), String>(())
        })
        .map_err(|f| failed(&Self::operation("map"), "element", self.batch, f))?;
        match (self.batch, inner) {
            (None, []) => Ok(out.first().as_f64().into_pyobject(py)?.into_any()),
            _ => out.shaped(py, self.batch, inner),
        }
    }

    /// Elements of another group computed from each element (its parts).
    pub(crate) fn map_to<'py, H: Wrap<Scalar = T<G>>>(
        &self,
        py: Python<'py>,
        f: impl Fn(&G) -> H + Sync,
    ) -> PyResult<Bound<'py, PyAny>> {
        let numbers = self.numbers(py)?;
        let elements = self.elements(&numbers)?;
        let [out] = parallel::fill_arrays(py, self.len(), [H::PARAMETERS], |i, [out]| {
            f(&elements.get(i)).write_parameters(out);
            Ok::<(), String>(())
        })
        .map_err(|f| failed(&Self::operation("map"), "element", self.batch, f))?;
        H::wrap(py, Batch::<H>::new(out, self.batch))
    }
}
