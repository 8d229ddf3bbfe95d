//! numpy arrays in and out: dtype and shape checks, C-, Fortran-ordered and
//! strided input, outputs handed to numpy without a copy.

use lie_groups::Real;
use numpy::{
    Element, PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArray1,
    PyReadonlyArrayDyn, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The scalar types the package computes in.
pub(crate) trait Float: Real + Element + Default {
    /// numpy's name of the type.
    const DTYPE: &'static str;
}

impl Float for f32 {
    const DTYPE: &'static str = "float32";
}

impl Float for f64 {
    const DTYPE: &'static str = "float64";
}

/// Which of the two float types an input is (numpy float32 arrays are f32;
/// everything else, float64 arrays, integers and Python lists, is f64).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Dtype {
    /// `float32`.
    F32,
    /// `float64`.
    F64,
}

impl Dtype {
    /// The dtype an input computes in, without converting it.
    pub(crate) fn of(object: &Bound<'_, PyAny>) -> Dtype {
        match object.cast::<PyUntypedArray>() {
            Ok(array) if array.dtype().kind() == b'f' && array.dtype().itemsize() == 4 => {
                Dtype::F32
            }
            _ => Dtype::F64,
        }
    }

    /// A dtype named by a numpy dtype, a type or a string (`None`: float64).
    pub(crate) fn named(object: Option<&Bound<'_, PyAny>>) -> PyResult<Dtype> {
        let Some(object) = object else {
            return Ok(Dtype::F64);
        };
        if object.is_none() {
            return Ok(Dtype::F64);
        }
        let numpy = object.py().import("numpy")?;
        let dtype = numpy.getattr("dtype")?.call1((object,))?;
        let name: String = dtype.getattr("name")?.extract()?;
        match name.as_str() {
            "float32" => Ok(Dtype::F32),
            "float64" => Ok(Dtype::F64),
            other => Err(PyTypeError::new_err(format!(
                "dtype {other} is not supported: use float32 or float64"
            ))),
        }
    }
}

/// A numpy array's numbers in C order, borrowed when the array is
/// C-contiguous and copied otherwise.
pub(crate) struct Floats<'py, T: Float> {
    data: Data<'py, T>,
    shape: Vec<usize>,
}

enum Data<'py, T: Float> {
    Borrowed(PyReadonlyArrayDyn<'py, T>),
    Owned(Vec<T>),
}

impl<'py, T: Float> Floats<'py, T> {
    /// Reads `object` as an array of `T`: an array of exactly `T` as it is,
    /// integer and boolean arrays, Python numbers and (nested) lists
    /// converted; an array of the other float type, or of any other dtype, is
    /// a `TypeError` naming `what`.
    pub(crate) fn read(object: &Bound<'py, PyAny>, what: &str) -> PyResult<Self> {
        if let Ok(array) = object.cast::<PyArrayDyn<T>>() {
            return Self::from_array(array, what);
        }
        if let Ok(array) = object.cast::<PyUntypedArray>() {
            let dtype = array.dtype();
            let (kind, size) = (dtype.kind(), dtype.itemsize());
            let float_of_the_size = kind == b'f' && size == std::mem::size_of::<T>();
            if kind == b'f' && !float_of_the_size {
                let found: String = dtype.getattr("name")?.extract()?;
                return Err(PyTypeError::new_err(format!(
                    "{what}: dtype {found} given, these elements compute in {}; convert with astype",
                    T::DTYPE
                )));
            }
            if !(float_of_the_size || matches!(kind, b'i' | b'u' | b'b')) {
                let found: String = dtype.getattr("name")?.extract()?;
                return Err(PyTypeError::new_err(format!(
                    "{what}: dtype {found} is not supported (use float32 or float64)"
                )));
            }
        }
        let numpy = object.py().import("numpy")?;
        let kwargs = PyDict::new(object.py());
        kwargs.set_item("dtype", T::DTYPE)?;
        let converted = numpy
            .getattr("asarray")?
            .call((object,), Some(&kwargs))
            .map_err(|e| PyTypeError::new_err(format!("{what}: not an array of numbers ({e})")))?;
        let array = converted
            .cast_into::<PyArrayDyn<T>>()
            .map_err(|_| PyTypeError::new_err(format!("{what}: not an array of numbers")))?;
        Self::from_array(&array, what)
    }

    fn from_array(array: &Bound<'py, PyArrayDyn<T>>, what: &str) -> PyResult<Self> {
        // An array whose numbers are not aligned (a view at an odd offset
        // into a buffer, as Dask's deserialization gives) cannot be read in
        // place: its copy is (before, such an array read as no numbers).
        let aligned: bool = array.getattr("flags")?.getattr("aligned")?.extract()?;
        if !aligned {
            let copy = array
                .call_method1("copy", ("C",))?
                .cast_into::<PyArrayDyn<T>>()?;
            return Self::from_array(&copy, what);
        }
        let readonly = array.try_readonly().map_err(|e| {
            PyValueError::new_err(format!(
                "{what}: the array is being written elsewhere ({e})"
            ))
        })?;
        let shape = readonly.shape().to_vec();
        if readonly.is_c_contiguous() {
            return Ok(Floats {
                data: Data::Borrowed(readonly),
                shape,
            });
        }
        let owned: Vec<T> = readonly.as_array().iter().copied().collect();
        Ok(Floats {
            data: Data::Owned(owned),
            shape,
        })
    }

    /// The numbers in C order.
    pub(crate) fn slice(&self) -> &[T] {
        match &self.data {
            // Borrowed only when C-contiguous and aligned (`from_array`).
            Data::Borrowed(array) => array.as_slice().unwrap_or(&[]),
            Data::Owned(values) => values,
        }
    }

    /// The array's shape.
    pub(crate) fn shape(&self) -> &[usize] {
        &self.shape
    }

    /// The batch length for items of shape `inner`: `None` for a single
    /// item (the array's shape is `inner`), `Some(n)` for `(n, *inner)`;
    /// any other shape is a `ValueError` naming `what` and the shapes.
    pub(crate) fn batch(&self, inner: &[usize], what: &str) -> PyResult<Option<usize>> {
        let shape = &self.shape;
        if shape.as_slice() == inner {
            return Ok(None);
        }
        if shape.len() == inner.len() + 1 && shape[1..] == *inner {
            return Ok(Some(shape[0]));
        }
        Err(PyValueError::new_err(format!(
            "{what}: expected shape {} or (N, {}), found {}",
            shape_text(inner),
            inner
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", "),
            shape_text(shape)
        )))
    }

    /// The index and value of the first non-finite number, if any.
    pub(crate) fn first_non_finite(&self) -> Option<(usize, T)> {
        self.slice()
            .iter()
            .enumerate()
            .find(|(_, v)| !v.is_finite())
            .map(|(i, v)| (i, *v))
    }

    /// Reads `object` as items of shape `inner` with every number finite:
    /// the numbers and the batch length, or a `ValueError` naming the first
    /// non-finite item.
    pub(crate) fn read_finite(
        object: &Bound<'py, PyAny>,
        inner: &[usize],
        what: &str,
    ) -> PyResult<(Self, Option<usize>)> {
        let floats = Self::read(object, what)?;
        let batch = floats.batch(inner, what)?;
        let width: usize = inner.iter().product();
        if let Some((index, value)) = floats.first_non_finite() {
            let item = if batch.is_some() {
                format!("{what} {}", index / width.max(1))
            } else {
                what.to_string()
            };
            return Err(PyValueError::new_err(format!(
                "{item}: coordinate {} is not finite (found {value})",
                index % width.max(1)
            )));
        }
        Ok((floats, batch))
    }
}

/// `(2, 3)`, as numpy prints shapes.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Items read with broadcasting: row `i`, or the one row for every `i`.
#[derive(Clone, Copy)]
pub(crate) struct Rows<'a, T> {
    data: &'a [T],
    width: usize,
    broadcast: bool,
}

impl<'a, T> Rows<'a, T> {
    /// Rows of `width` numbers; a batch of one (or a single item) broadcasts.
    pub(crate) fn new(data: &'a [T], width: usize, batch: Option<usize>) -> Self {
        Rows {
            data,
            width,
            broadcast: batch.is_none_or(|n| n == 1),
        }
    }

    /// Item `i`.
    #[inline]
    pub(crate) fn row(&self, i: usize) -> &'a [T] {
        let i = if self.broadcast { 0 } else { i };
        &self.data[i * self.width..(i + 1) * self.width]
    }
}

/// The batch length of an operation on two operands: single with single is
/// single; a single item or a batch of one broadcasts; otherwise the lengths
/// must agree (a `ValueError` naming both).
pub(crate) fn broadcast(a: Option<usize>, b: Option<usize>, what: &str) -> PyResult<Option<usize>> {
    match (a, b) {
        (None, other) | (other, None) => Ok(other),
        (Some(n), Some(m)) if n == m => Ok(Some(n)),
        (Some(1), Some(m)) => Ok(Some(m)),
        (Some(n), Some(1)) => Ok(Some(n)),
        (Some(n), Some(m)) => Err(PyValueError::new_err(format!(
            "{what}: batch sizes {n} and {m} differ (one of them may be a single element or a batch of one)"
        ))),
    }
}

/// `data` as a numpy array of shape `(n, *inner)`, or `inner` for a single
/// item, without a copy.
pub(crate) fn array<'py, T: Float>(
    py: Python<'py>,
    data: Vec<T>,
    batch: Option<usize>,
    inner: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    shaped(PyArray1::from_vec(py, data), batch, inner)
}

/// Outputs of at most this many numbers are Rust vectors (handed to numpy
/// without a copy when returned): below it, numpy's allocation and
/// rust-numpy's borrow check cost more than the numbers (together they
/// doubled a single-element compose).
pub(crate) const SMALL: usize = 1024;

/// Numbers for reading: a slice of a Rust vector, or a numpy array borrowed
/// through rust-numpy's borrow check.
pub(crate) enum Numbers<'a, 'py, T: Element> {
    /// A Rust vector's numbers.
    Slice(&'a [T]),
    /// A numpy array, borrowed for reading.
    Borrowed(PyReadonlyArray1<'py, T>),
}

impl<'a, 'py, T: Float> Numbers<'a, 'py, T> {
    /// The numbers of `array`, borrowed (`what` names it in errors).
    pub(crate) fn of(array: &Bound<'py, PyArray1<T>>, what: &str) -> PyResult<Self> {
        let borrowed = array.try_readonly().map_err(|e| {
            PyValueError::new_err(format!(
                "{what}: the numbers are being written elsewhere ({e})"
            ))
        })?;
        Ok(Numbers::Borrowed(borrowed))
    }

    /// The numbers, in order.
    pub(crate) fn as_slice(&self) -> PyResult<&[T]> {
        match self {
            Numbers::Slice(numbers) => Ok(numbers),
            Numbers::Borrowed(array) => Ok(array.as_slice()?),
        }
    }
}

/// The flat array `data` shaped `(n, *inner)`, or `inner` for a single
/// item (a view, no copy).
pub(crate) fn shaped<'py, T: Float>(
    data: Bound<'py, PyArray1<T>>,
    batch: Option<usize>,
    inner: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let mut shape: Vec<usize> = batch.into_iter().collect();
    shape.extend_from_slice(inner);
    Ok(data.reshape(shape)?.into_any())
}

/// The parameters `ts` of a path between meshes, each finite, or the error
/// naming the first that is not (the library's own refusal names no index).
pub(crate) fn check_path_parameters(ts: &[f64]) -> PyResult<()> {
    match ts.iter().position(|t| !t.is_finite()) {
        Some(k) => Err(PyValueError::new_err(format!("ts: t {k} is not finite"))),
        None => Ok(()),
    }
}
