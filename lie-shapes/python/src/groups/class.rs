//! The Python class of each group: one macro writes the methods every group
//! has, each a dispatch on the scalar type into [`Batch`].

/// Elements of one of the two scalar types.
pub(crate) enum Typed<A, B> {
    /// `float32` elements.
    F32(A),
    /// `float64` elements.
    F64(B),
}

/// Runs `$body` with `$b` bound to the batch, whichever its scalar type.
macro_rules! each {
    ($typed:expr, $b:ident => $body:expr) => {
        match $typed {
            $crate::groups::class::Typed::F32($b) => $body,
            $crate::groups::class::Typed::F64($b) => $body,
        }
    };
}
pub(crate) use each;

/// Calls `Batch::<$Group<S>>::$f` with `S` the scalar type `$dtype` (an
/// [`arrays::Dtype`](crate::arrays::Dtype)) names.
macro_rules! by_scalar {
    ($dtype:expr, $Group:ident :: $f:ident($($arg:expr),*)) => {
        match $dtype {
            $crate::arrays::Dtype::F32 => $crate::groups::batch::Batch::<$Group<f32>>::$f($($arg),*),
            $crate::arrays::Dtype::F64 => $crate::groups::batch::Batch::<$Group<f64>>::$f($($arg),*),
        }
    };
}
pub(crate) use by_scalar;

/// Defines the Python class `$Class` (named `$name`) of the group `$Group`
/// in both scalar types, with the group's own `$extra` methods.
macro_rules! group_class {
    ($Class:ident, $Group:ident, $name:literal, $doc:literal, { $($extra:tt)* }) => {
        #[doc = $doc]
        #[pyclass(module = "lie_shapes", name = $name, frozen, sequence)]
        pub struct $Class {
            pub(crate) inner: $crate::groups::class::Typed<
                $crate::groups::batch::Batch<$Group<f32>>,
                $crate::groups::batch::Batch<$Group<f64>>,
            >,
        }

        impl $crate::groups::batch::Wrap for $Group<f32> {
            fn wrap(py: Python<'_>, batch: $crate::groups::batch::Batch<Self>) -> PyResult<Bound<'_, PyAny>> {
                Ok(Bound::new(py, $Class { inner: $crate::groups::class::Typed::F32(batch) })?.into_any())
            }
            fn unwrap(object: &Bound<'_, PyAny>) -> PyResult<$crate::groups::batch::Batch<Self>> {
                match &$Class::of(object)?.get().inner {
                    $crate::groups::class::Typed::F32(b) => Ok(b.clone()),
                    $crate::groups::class::Typed::F64(_) => Err($crate::groups::class::mixed(stringify!($name))),
                }
            }
        }

        impl $crate::groups::batch::Wrap for $Group<f64> {
            fn wrap(py: Python<'_>, batch: $crate::groups::batch::Batch<Self>) -> PyResult<Bound<'_, PyAny>> {
                Ok(Bound::new(py, $Class { inner: $crate::groups::class::Typed::F64(batch) })?.into_any())
            }
            fn unwrap(object: &Bound<'_, PyAny>) -> PyResult<$crate::groups::batch::Batch<Self>> {
                match &$Class::of(object)?.get().inner {
                    $crate::groups::class::Typed::F64(b) => Ok(b.clone()),
                    $crate::groups::class::Typed::F32(_) => Err($crate::groups::class::mixed(stringify!($name))),
                }
            }
        }

        impl $Class {
            /// `object` as this class, or a `TypeError` naming what it is.
            pub(crate) fn of<'a, 'py>(object: &'a Bound<'py, PyAny>) -> PyResult<&'a Bound<'py, $Class>> {
                object.cast::<$Class>().map_err(|_| {
                    let found = object
                        .get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_else(|_| "?".to_string());
                    pyo3::exceptions::PyTypeError::new_err(format!(
                        "expected {} elements, found {found}",
                        $name
                    ))
                })
            }
        }

        #[pymethods]
        impl $Class {
            $($extra)*

            /// The manifold dimension d (the number of tangent coordinates).
            #[classattr]
            fn dim() -> usize {
                <$Group<f64> as lie_groups::FixedLieGroup>::DIM
            }

            /// The size n of the square matrices of the elements.
            #[classattr]
            fn matrix_size() -> usize {
                <$Group<f64> as lie_groups::FixedLieGroup>::MATRIX_SIZE
            }

            /// The number of coordinates of the points the group acts on.
            #[classattr]
            fn point_dim() -> usize {
                <<$Group<f64> as lie_groups::LieGroup>::Point as $crate::groups::kinds::PointIo<f64>>::DIM
            }

            /// The number of numbers that store one element (see parameters()).
            #[classattr]
            fn parameter_count() -> usize {
                <$Group<f64> as $crate::groups::kinds::Group>::PARAMETERS
            }

            /// exp(x) of tangents x, shape (N, d) or (d,) for one element:
            /// float32 tangents give float32 elements, anything else float64.
            /// With jacobian=True, returns (elements, J_r(x)) with J_r of
            /// shape (N, d, d): exp(x + t) = exp(x) exp(J_r(x) t + O(|t|^2)).
            /// Raises ValueError naming the first non-finite tangent or one
            /// whose exponential leaves the floating-point range.
            #[staticmethod]
            #[pyo3(signature = (x, jacobian = false))]
            fn exp<'py>(py: Python<'py>, x: &Bound<'py, PyAny>, jacobian: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::of(x), $Group::exp(py, x, jacobian))
            }

            /// The elements with matrices m, shape (N, n, n) or (n, n),
            /// checked: rotation blocks orthonormal within 1e-9 (float64) or
            /// 1e-4 (float32) in |R^T R - I|_F with determinant +1 (then
            /// projected onto the nearest rotation), fixed entries (zeros, ones)
            /// within the same tolerance. Raises ValueError naming the first
            /// bad matrix and what is wrong with it.
            #[staticmethod]
            fn from_matrix<'py>(py: Python<'py>, m: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::of(m), $Group::from_matrix(py, m))
            }

            /// The elements stored as these numbers, shape (N, parameter_count)
            /// or (parameter_count,) (the layout of parameters()), validated
            /// without changing a bit: pickling goes through it.
            #[staticmethod]
            fn from_parameters<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::of(p), $Group::from_parameters(py, p))
            }

            /// n identity elements (n=None: one element), of dtype float64
            /// (default) or float32.
            #[staticmethod]
            #[pyo3(signature = (n = None, dtype = None))]
            fn identity<'py>(py: Python<'py>, n: Option<usize>, dtype: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::named(dtype)?, $Group::identity(py, n))
            }

            /// One batch of the elements of every batch (or single element)
            /// given, in order; all of one dtype.
            #[staticmethod]
            fn concatenate<'py>(py: Python<'py>, batches: Vec<Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
                let first = batches.first().ok_or_else(|| {
                    pyo3::exceptions::PyValueError::new_err("concatenate: no batches given")
                })?;
                match &$Class::of(first)?.get().inner {
                    $crate::groups::class::Typed::F32(_) => {
                        let all = batches.iter().map(|b| <$Group<f32> as $crate::groups::batch::Wrap>::unwrap(b)).collect::<PyResult<Vec<_>>>()?;
                        $crate::groups::batch::Batch::concatenate(py, &all)
                    }
                    $crate::groups::class::Typed::F64(_) => {
                        let all = batches.iter().map(|b| <$Group<f64> as $crate::groups::batch::Wrap>::unwrap(b)).collect::<PyResult<Vec<_>>>()?;
                        $crate::groups::batch::Batch::concatenate(py, &all)
                    }
                }
            }

            /// The algebra matrices hat(x), (N, n, n), of tangents (N, d).
            #[staticmethod]
            fn hat<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::of(x), $Group::hat(py, x))
            }

            /// The tangent coordinates vee(m), (N, d), of algebra matrices
            /// (N, n, n) (entries outside the algebra's pattern are ignored).
            #[staticmethod]
            fn vee<'py>(py: Python<'py>, m: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::of(m), $Group::vee(py, m))
            }

            /// The right Jacobians J_r(x), (N, d, d):
            /// exp(x + t) = exp(x) exp(J_r(x) t + O(|t|^2)).
            #[staticmethod]
            fn right_jacobian<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                Self::jacobian_of(py, x, $crate::groups::batch::Jacobian::Right)
            }

            /// The left Jacobians J_l(x) = J_r(-x), (N, d, d):
            /// exp(x + t) = exp(J_l(x) t + O(|t|^2)) exp(x).
            #[staticmethod]
            fn left_jacobian<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                Self::jacobian_of(py, x, $crate::groups::batch::Jacobian::Left)
            }

            /// J_r(x)^-1, (N, d, d); ValueError naming the first tangent where
            /// J_r is singular (rotation angles at nonzero multiples of 2 pi).
            #[staticmethod]
            fn right_jacobian_inverse<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                Self::jacobian_of(py, x, $crate::groups::batch::Jacobian::RightInverse)
            }

            /// J_l(x)^-1, (N, d, d); ValueError where J_l is singular.
            #[staticmethod]
            fn left_jacobian_inverse<'py>(py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                Self::jacobian_of(py, x, $crate::groups::batch::Jacobian::LeftInverse)
            }

            /// "float32" or "float64": the type the elements are stored and
            /// computed in.
            #[getter]
            fn dtype(&self) -> &'static str {
                match &self.inner {
                    $crate::groups::class::Typed::F32(_) => "float32",
                    $crate::groups::class::Typed::F64(_) => "float64",
                }
            }

            /// (N,) for a batch of N elements, () for a single element.
            #[getter]
            fn shape(&self) -> Vec<usize> {
                $crate::groups::class::each!(&self.inner, b => b.batch().into_iter().collect())
            }

            /// False for a batch, True for a single element.
            #[getter]
            fn single(&self) -> bool {
                $crate::groups::class::each!(&self.inner, b => b.batch().is_none())
            }

            fn __len__(&self) -> PyResult<usize> {
                $crate::groups::class::each!(&self.inner, b => b.batch().ok_or_else(|| {
                    pyo3::exceptions::PyTypeError::new_err(concat!("len() of a single ", $name, " element"))
                }))
            }

            /// Element i (an integer), or a batch of the elements a slice,
            /// an integer array or a boolean mask selects (as numpy does).
            fn __getitem__<'py>(&self, py: Python<'py>, index: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.get_item(py, index))
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                $crate::groups::class::each!(&self.inner, b => Ok(match b.batch() {
                    Some(n) => format!("{}(<{n} elements, {}>)", $name, self.dtype()),
                    None => format!("{}(parameters={:?}, dtype={})", $name, b.first_parameters(py)?, self.dtype()),
                }))
            }

            fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
                let py = slf.py();
                let constructor = slf.get_type().getattr("from_parameters")?;
                let parameters = slf.get().parameters(py)?;
                Ok((constructor, (parameters,)).into_pyobject(py)?.into_any())
            }

            /// The numbers that store the elements, (N, parameter_count) or
            /// (parameter_count,): see docs/python.md for each group's layout.
            fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.parameters(py))
            }

            /// A copy in dtype "float32" or "float64" (validated there).
            fn astype<'py>(&self, py: Python<'py>, dtype: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                let target = $crate::arrays::Dtype::named(Some(dtype))?;
                match (&self.inner, target) {
                    ($crate::groups::class::Typed::F32(b), $crate::arrays::Dtype::F32) => b.convert::<$Group<f32>>(py),
                    ($crate::groups::class::Typed::F32(b), $crate::arrays::Dtype::F64) => b.convert::<$Group<f64>>(py),
                    ($crate::groups::class::Typed::F64(b), $crate::arrays::Dtype::F32) => b.convert::<$Group<f32>>(py),
                    ($crate::groups::class::Typed::F64(b), $crate::arrays::Dtype::F64) => b.convert::<$Group<f64>>(py),
                }
            }

            /// The matrices of the elements, (N, n, n) or (n, n).
            fn matrix<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.matrix(py))
            }

            /// The tangents log(g), (N, d) or (d,). With jacobian=True,
            /// returns (x, J_r^-1(x)), ValueError where it is singular.
            #[pyo3(signature = (jacobian = false))]
            fn log<'py>(&self, py: Python<'py>, jacobian: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.log(py, jacobian))
            }

            /// The inverses g^-1. With jacobian=True, returns (g^-1, -Ad(g)).
            #[pyo3(signature = (jacobian = false))]
            fn inverse<'py>(&self, py: Python<'py>, jacobian: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.inverse(py, jacobian))
            }

            /// The products self other (element by element; a single element or a
            /// batch of one broadcasts). With jacobians=True, returns
            /// (c, J_self, J_other) = (c, Ad(other^-1), I), right perturbations:
            /// f(X exp(t)) = f(X) exp(J t + O(|t|^2)).
            #[pyo3(signature = (other, jacobians = false))]
            fn compose<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.compose(py, other, jacobians))
            }

            /// self @ other is self.compose(other).
            fn __matmul__<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.compose(py, other, false))
            }

            /// self^-1 other, what takes self to other. With jacobians=True,
            /// returns (c, -Ad(c^-1), I).
            #[pyo3(signature = (other, jacobians = false))]
            fn between<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.between(py, other, jacobians))
            }

            /// self (+) x = self exp(x), tangents x (N, d) or (d,) in self's
            /// frame. With jacobians=True, returns (c, Ad(exp(x)^-1), J_r(x)).
            #[pyo3(signature = (x, jacobians = false))]
            fn rplus<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.rplus(py, x, jacobians))
            }

            /// self (-) other = log(other^-1 self), the tangent in other's
            /// frame that takes other to self (manif's X.rminus(Y)). With
            /// jacobians=True, returns (d, J_r^-1(d), -J_l^-1(d)).
            #[pyo3(signature = (other, jacobians = false))]
            fn rminus<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.rminus(py, other, jacobians))
            }

            /// exp(x) self: moving along x in the global frame.
            fn lplus<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.lplus(py, x))
            }

            /// log(self other^-1): the tangent in the global frame that takes
            /// other to self.
            fn lminus<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.lminus(py, other))
            }

            /// The group geodesic self exp(t log(self^-1 other)): self at t = 0,
            /// other at t = 1; t a number or one per element (N,).
            fn interpolate<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>, t: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.interpolate(py, other, t))
            }

            /// The geodesic distances |log(self^-1 other)| in the metric:
            /// None or "frobenius" (the paper's: the Frobenius norm of the
            /// algebra matrix), "coordinate", or d positive weights. A float
            /// for single elements, else (N,).
            #[pyo3(signature = (other, metric = None))]
            fn distance<'py>(&self, py: Python<'py>, other: &Bound<'py, PyAny>, metric: Option<&Bound<'py, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
                let dim = Self::dim();
                $crate::groups::class::each!(&self.inner, b => b.distance(py, other, &$crate::groups::batch::metric(metric, dim)?))
            }

            /// The action on points (N, point_dim) or (point_dim,) (a single
            /// element acts on every point; N elements act on N points, one
            /// each). With jacobians=True, returns (q, J_g, J_p) of shapes
            /// (N, point_dim, d) and (N, point_dim, point_dim), with
            /// act(g exp(t), p) = act(g, p) + J_g t + O(|t|^2).
            #[pyo3(signature = (points, jacobians = false))]
            fn act<'py>(&self, py: Python<'py>, points: &Bound<'py, PyAny>, jacobians: bool) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.act(py, points, jacobians))
            }

            /// The adjoint matrices Ad(g), (N, d, d): g exp(x) g^-1 = exp(Ad(g) x).
            fn adjoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::each!(&self.inner, b => b.adjoint(py))
            }
        }

        impl $Class {
            fn jacobian_of<'py>(py: Python<'py>, x: &Bound<'py, PyAny>, which: $crate::groups::batch::Jacobian) -> PyResult<Bound<'py, PyAny>> {
                $crate::groups::class::by_scalar!($crate::arrays::Dtype::of(x), $Group::jacobian(py, x, which))
            }
        }
    };
}
pub(crate) use group_class;

/// The `TypeError` for operands of different scalar types.
pub(crate) fn mixed(group: &str) -> pyo3::PyErr {
    pyo3::exceptions::PyTypeError::new_err(format!(
        "{group}: float32 and float64 elements mixed; convert one with astype"
    ))
}
