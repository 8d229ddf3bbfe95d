//! Struct-of-arrays storage: one `Vec<f64>` per coordinate or matrix entry,
//! so that a register holds the same quantity of consecutive elements.

use super::dispatch::{Backend, map_columns};
use super::scaling::{GaExp, GaLog, GsExp, GsLog};
use super::{gt, so3};
use crate::power::check_len;
use crate::{GA, GS, GT, LieError, LieGroup, Power, SO3};
use nalgebra::{DVector, Matrix3, SVector};

/// Tangent coordinates of many elements, one column per coordinate: `D = 3`
/// for SO(3), 2 for G_A, 1 for G_S and 6 for G_T (`w_x, w_y, w_z, u, v, log S`).
///
/// # Example
///
/// ```
/// use lie_groups::batch::TangentBatch;
/// let x = TangentBatch::<2>::from_interleaved(&[1.0, 2.0, 3.0, 4.0])?;
/// assert_eq!(x.len(), 2);
/// assert_eq!(x.column(1), &[2.0, 4.0]);
/// assert_eq!(x.to_interleaved(), vec![1.0, 2.0, 3.0, 4.0]);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct TangentBatch<const D: usize> {
    columns: [Vec<f64>; D],
}

impl<const D: usize> Default for TangentBatch<D> {
    fn default() -> Self {
        TangentBatch {
            columns: std::array::from_fn(|_| Vec::new()),
        }
    }
}

impl<const D: usize> TangentBatch<D> {
    /// `len` zero tangents.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::TangentBatch;
    /// assert_eq!(TangentBatch::<6>::zeros(3).column(5), &[0.0; 3]);
    /// ```
    pub fn zeros(len: usize) -> Self {
        TangentBatch {
            columns: std::array::from_fn(|_| vec![0.0; len]),
        }
    }

    /// The tangents with these columns.
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when the columns' lengths differ.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::TangentBatch;
    /// assert!(TangentBatch::from_columns([vec![1.0], vec![2.0]]).is_ok());
    /// assert!(TangentBatch::from_columns([vec![1.0], vec![]]).is_err());
    /// ```
    pub fn from_columns(columns: [Vec<f64>; D]) -> Result<Self, LieError> {
        let len = columns.first().map_or(0, Vec::len);
        if let Some(bad) = columns.iter().find(|c| c.len() != len) {
            return Err(LieError::DimensionMismatch {
                what: "tangent batch column length",
                expected: len,
                found: bad.len(),
            });
        }
        Ok(TangentBatch { columns })
    }

    /// The tangents of consecutive `D`-long chunks of `coordinates` (the
    /// layout of a [`Power`] tangent).
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when the length is not a multiple of `D`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::TangentBatch;
    /// assert!(TangentBatch::<6>::from_interleaved(&[0.0; 12]).is_ok());
    /// assert!(TangentBatch::<6>::from_interleaved(&[0.0; 7]).is_err());
    /// ```
    pub fn from_interleaved(coordinates: &[f64]) -> Result<Self, LieError> {
        if D == 0 || !coordinates.len().is_multiple_of(D) {
            return Err(LieError::DimensionMismatch {
                what: "interleaved tangent length (a multiple of the dimension)",
                expected: (coordinates.len() / D.max(1) + 1) * D,
                found: coordinates.len(),
            });
        }
        let mut x = TangentBatch::default();
        x.fill_from_interleaved(coordinates);
        Ok(x)
    }

    /// Overwrites (and resizes) with consecutive `D`-long chunks; a partial
    /// last chunk is ignored.
    pub(crate) fn fill_from_interleaved(&mut self, coordinates: &[f64]) {
        let len = coordinates.len() / D;
        for (k, column) in self.columns_mut(len).into_iter().enumerate() {
            for (value, chunk) in column.iter_mut().zip(coordinates.chunks_exact(D)) {
                *value = chunk[k];
            }
        }
    }

    /// Writes the coordinates element after element into `out`, which holds
    /// `D * len` numbers.
    pub(crate) fn write_interleaved(&self, out: &mut [f64]) {
        for (k, column) in self.columns.iter().enumerate() {
            for (chunk, &value) in out.chunks_exact_mut(D).zip(column) {
                chunk[k] = value;
            }
        }
    }

    /// The coordinates element after element (the layout of a [`Power`] tangent).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::TangentBatch;
    /// let x = TangentBatch::from_columns([vec![1.0, 2.0], vec![3.0, 4.0]])?;
    /// assert_eq!(x.to_interleaved(), vec![1.0, 3.0, 2.0, 4.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn to_interleaved(&self) -> Vec<f64> {
        let mut out = vec![0.0; D * self.len()];
        self.write_interleaved(&mut out);
        out
    }

    /// The number of tangents.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::batch::TangentBatch::<3>::zeros(4).len(), 4);
    /// ```
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether there are no tangents.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::TangentBatch::<3>::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Coordinate `k` of every tangent.
    ///
    /// # Panics
    /// When `k >= D`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::TangentBatch;
    /// let x = TangentBatch::from_columns([vec![1.0, 2.0]])?;
    /// assert_eq!(x.column(0), &[1.0, 2.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn column(&self, k: usize) -> &[f64] {
        &self.columns[k]
    }

    /// Tangent `i`, if there is one.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::TangentBatch;
    /// let x = TangentBatch::from_columns([vec![1.0, 2.0], vec![3.0, 4.0]])?;
    /// assert_eq!(x.get(1), Some(nalgebra::Vector2::new(2.0, 4.0)));
    /// assert_eq!(x.get(2), None);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn get(&self, i: usize) -> Option<SVector<f64, D>> {
        (i < self.len()).then(|| SVector::from_fn(|k, _| self.columns[k][i]))
    }

    pub(crate) fn columns(&self) -> [&[f64]; D] {
        self.columns.each_ref().map(Vec::as_slice)
    }

    /// The columns, resized to `len` for writing.
    pub(crate) fn columns_mut(&mut self, len: usize) -> [&mut [f64]; D] {
        self.columns.each_mut().map(|c| {
            c.resize(len, 0.0);
            c.as_mut_slice()
        })
    }
}

/// Rotations stored as their nine matrix entries, row by row, one column each.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{So3Batch, TangentBatch};
/// use lie_groups::{LieGroup, SO3};
/// use nalgebra::Vector3;
///
/// let w = TangentBatch::from_columns([vec![0.1, 3.0], vec![0.2, 0.0], vec![0.3, 0.1]])?;
/// let rotations = So3Batch::exp(&w);
/// let scalar = SO3::exp(&Vector3::new(3.0, 0.0, 0.1));
/// assert_relative_eq!(rotations.get(1).unwrap().as_matrix(), scalar.as_matrix(), epsilon = 1e-15);
/// assert_relative_eq!(rotations.log().get(1).unwrap(), scalar.log(), epsilon = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct So3Batch {
    entries: TangentBatch<9>,
}

impl So3Batch {
    /// The rotations of these elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO3};
    /// let r = lie_groups::batch::So3Batch::from_elements(&[SO3::identity()]);
    /// assert_eq!(r.get(0), Some(SO3::identity()));
    /// ```
    pub fn from_elements(elements: &[SO3]) -> Self {
        let mut entries = TangentBatch::<9>::default();
        let columns = entries.columns_mut(elements.len());
        for (k, column) in columns.into_iter().enumerate() {
            for (entry, r) in column.iter_mut().zip(elements) {
                *entry = r.as_matrix()[(k / 3, k % 3)];
            }
        }
        So3Batch { entries }
    }

    /// The rotations as elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO3};
    /// let r = lie_groups::batch::So3Batch::from_elements(&[SO3::identity()]);
    /// assert_eq!(r.to_elements(), vec![SO3::identity()]);
    /// ```
    pub fn to_elements(&self) -> Vec<SO3> {
        (0..self.len()).filter_map(|i| self.get(i)).collect()
    }

    /// Rotation `i`, if there is one.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::batch::So3Batch::default().get(0), None);
    /// ```
    pub fn get(&self, i: usize) -> Option<SO3> {
        let entries = self.entries.get(i)?;
        Some(SO3::from_matrix_unchecked(Matrix3::from_row_slice(
            entries.as_slice(),
        )))
    }

    /// The number of rotations.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{So3Batch, TangentBatch};
    /// assert_eq!(So3Batch::exp(&TangentBatch::zeros(5)).len(), 5);
    /// ```
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are no rotations.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::So3Batch::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The nine entry columns, row by row.
    pub(crate) fn columns(&self) -> [&[f64]; 9] {
        self.entries.columns()
    }

    /// Entry `(row, col)` of every rotation matrix.
    ///
    /// # Panics
    /// When `row` or `col` exceeds 2.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{So3Batch, TangentBatch};
    /// assert_eq!(So3Batch::exp(&TangentBatch::zeros(2)).entry(1, 1), &[1.0, 1.0]);
    /// ```
    pub fn entry(&self, row: usize, col: usize) -> &[f64] {
        assert!(
            row < 3 && col < 3,
            "rotation entry ({row}, {col}) out of range"
        );
        self.entries.column(3 * row + col)
    }

    /// `exp` of every rotation vector, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{So3Batch, TangentBatch};
    /// let r = So3Batch::exp(&TangentBatch::from_columns([vec![0.0], vec![0.0], vec![0.5]])?);
    /// assert_eq!(r.entry(2, 2), &[1.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp(w: &TangentBatch<3>) -> Self {
        let mut r = So3Batch::default();
        r.exp_into(w, Backend::best());
        r
    }

    /// `exp` of every rotation vector into `self` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, So3Batch, TangentBatch};
    /// let w = TangentBatch::from_columns([vec![0.3], vec![-0.2], vec![2.5]])?;
    /// let mut fast = So3Batch::default();
    /// let mut reference = So3Batch::default();
    /// fast.exp_into(&w, Backend::best());
    /// reference.exp_into(&w, Backend::Scalar);
    /// for k in 0..9 {
    ///     assert!((fast.entry(k / 3, k % 3)[0] - reference.entry(k / 3, k % 3)[0]).abs() < 1e-15);
    /// }
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp_into(&mut self, w: &TangentBatch<3>, backend: Backend) {
        let outputs = self.entries.columns_mut(w.len());
        map_columns(backend, w.columns(), outputs, &so3::Exp);
    }

    /// `log` of every rotation, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{So3Batch, TangentBatch};
    /// let w = TangentBatch::from_columns([vec![0.0], vec![3.0], vec![0.0]])?;
    /// assert!((So3Batch::exp(&w).log().column(1)[0] - 3.0).abs() < 1e-14);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log(&self) -> TangentBatch<3> {
        let mut w = TangentBatch::default();
        self.log_into(&mut w, Backend::best());
        w
    }

    /// `log` of every rotation into `w` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, So3Batch, TangentBatch};
    /// let r = So3Batch::exp(&TangentBatch::from_columns([vec![1.0], vec![2.0], vec![-0.5]])?);
    /// let mut w = TangentBatch::default();
    /// r.log_into(&mut w, Backend::Scalar);
    /// assert!((w.column(1)[0] - 2.0).abs() < 1e-14);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log_into(&self, w: &mut TangentBatch<3>, backend: Backend) {
        let outputs = w.columns_mut(self.len());
        map_columns(backend, self.entries.columns(), outputs, &so3::Log);
    }
}

/// Elements `[[1, U], [0, V]]` of G_A, stored as the columns `U` and `V`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{GaBatch, TangentBatch};
/// use lie_groups::{GA, LieGroup};
/// use nalgebra::Vector2;
///
/// let x = TangentBatch::from_columns([vec![0.5, -1.0], vec![1e-9, 2.0]])?;
/// let g = GaBatch::exp(&x);
/// assert_relative_eq!(g.v()[1], GA::exp(&Vector2::new(-1.0, 2.0)).v(), max_relative = 1e-15);
/// assert_relative_eq!(g.log().column(1)[0], 1e-9, max_relative = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GaBatch {
    entries: TangentBatch<2>,
}

impl GaBatch {
    /// The batch of these elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, batch::GaBatch};
    /// let g = GaBatch::from_elements(&[GA::new(1.0, 2.0)?]);
    /// assert_eq!(g.u(), &[1.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_elements(elements: &[GA]) -> Self {
        let entries = TangentBatch {
            columns: [
                elements.iter().map(GA::u).collect(),
                elements.iter().map(GA::v).collect(),
            ],
        };
        GaBatch { entries }
    }

    /// The elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, batch::GaBatch};
    /// let g = [GA::new(1.0, 2.0)?];
    /// assert_eq!(GaBatch::from_elements(&g).to_elements(), g.to_vec());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn to_elements(&self) -> Vec<GA> {
        self.u()
            .iter()
            .zip(self.v())
            .map(|(&u, &v)| GA::new_unchecked(u, v))
            .collect()
    }

    /// The shear entries `U`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GaBatch, TangentBatch};
    /// assert_eq!(GaBatch::exp(&TangentBatch::zeros(1)).u(), &[0.0]);
    /// ```
    pub fn u(&self) -> &[f64] {
        self.entries.column(0)
    }

    /// The stretch entries `V`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GaBatch, TangentBatch};
    /// assert_eq!(GaBatch::exp(&TangentBatch::zeros(1)).v(), &[1.0]);
    /// ```
    pub fn v(&self) -> &[f64] {
        self.entries.column(1)
    }

    /// The number of elements.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::batch::GaBatch::default().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are no elements.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::GaBatch::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// `exp` of every `(u, v)`, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GaBatch, TangentBatch};
    /// let g = GaBatch::exp(&TangentBatch::from_columns([vec![2.0], vec![0.0]])?);
    /// assert_eq!((g.u()[0], g.v()[0]), (2.0, 1.0));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp(x: &TangentBatch<2>) -> Self {
        let mut g = GaBatch::default();
        g.exp_into(x, Backend::best());
        g
    }

    /// `exp` of every `(u, v)` into `self` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, GaBatch, TangentBatch};
    /// let mut g = GaBatch::default();
    /// g.exp_into(&TangentBatch::from_columns([vec![1.0], vec![0.0]])?, Backend::Scalar);
    /// assert_eq!(g.v(), &[1.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp_into(&mut self, x: &TangentBatch<2>, backend: Backend) {
        let outputs = self.entries.columns_mut(x.len());
        map_columns(backend, x.columns(), outputs, &GaExp);
    }

    /// `log` of every element, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, batch::GaBatch};
    /// let x = GaBatch::from_elements(&[GA::new(3.0, 1.0)?]).log();
    /// assert_eq!((x.column(0)[0], x.column(1)[0]), (3.0, 0.0));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log(&self) -> TangentBatch<2> {
        let mut x = TangentBatch::default();
        self.log_into(&mut x, Backend::best());
        x
    }

    /// `log` of every element into `x` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, batch::{Backend, GaBatch, TangentBatch}};
    /// let mut x = TangentBatch::default();
    /// GaBatch::from_elements(&[GA::new(0.0, 1.0)?]).log_into(&mut x, Backend::Scalar);
    /// assert_eq!(x.column(1), &[0.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log_into(&self, x: &mut TangentBatch<2>, backend: Backend) {
        let outputs = x.columns_mut(self.len());
        map_columns(backend, self.entries.columns(), outputs, &GaLog);
    }
}

/// Positive scales (G_S), one column.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{GsBatch, TangentBatch};
///
/// let s = GsBatch::exp(&TangentBatch::from_columns([vec![0.0, 2.0, -300.0]])?);
/// assert_relative_eq!(s.scale()[1], 2f64.exp(), max_relative = 1e-15);
/// assert_relative_eq!(s.log().column(0)[2], -300.0, max_relative = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GsBatch {
    entries: TangentBatch<1>,
}

impl GsBatch {
    /// The batch of these scales.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, batch::GsBatch};
    /// assert_eq!(GsBatch::from_elements(&[GS::new(2.0)?]).scale(), &[2.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_elements(elements: &[GS]) -> Self {
        GsBatch {
            entries: TangentBatch {
                columns: [elements.iter().map(GS::scale).collect()],
            },
        }
    }

    /// The scales as elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, batch::GsBatch};
    /// let s = [GS::new(2.0)?];
    /// assert_eq!(GsBatch::from_elements(&s).to_elements(), s.to_vec());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn to_elements(&self) -> Vec<GS> {
        self.scale().iter().map(|&s| GS::new_unchecked(s)).collect()
    }

    /// The scales `s`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GsBatch, TangentBatch};
    /// assert_eq!(GsBatch::exp(&TangentBatch::zeros(2)).scale(), &[1.0, 1.0]);
    /// ```
    pub fn scale(&self) -> &[f64] {
        self.entries.column(0)
    }

    /// The number of scales.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::batch::GsBatch::default().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are no scales.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::GsBatch::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// `exp` of every `log s`, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GsBatch, TangentBatch};
    /// let s = GsBatch::exp(&TangentBatch::from_columns([vec![1.0]])?);
    /// assert!((s.scale()[0] - std::f64::consts::E).abs() < 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp(x: &TangentBatch<1>) -> Self {
        let mut s = GsBatch::default();
        s.exp_into(x, Backend::best());
        s
    }

    /// `exp` of every `log s` into `self` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, GsBatch, TangentBatch};
    /// let mut s = GsBatch::default();
    /// s.exp_into(&TangentBatch::zeros(1), Backend::Scalar);
    /// assert_eq!(s.scale(), &[1.0]);
    /// ```
    pub fn exp_into(&mut self, x: &TangentBatch<1>, backend: Backend) {
        let outputs = self.entries.columns_mut(x.len());
        map_columns(backend, x.columns(), outputs, &GsExp);
    }

    /// `log` of every scale, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, batch::GsBatch};
    /// let x = GsBatch::from_elements(&[GS::new(1.0)?]).log();
    /// assert_eq!(x.column(0), &[0.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log(&self) -> TangentBatch<1> {
        let mut x = TangentBatch::default();
        self.log_into(&mut x, Backend::best());
        x
    }

    /// `log` of every scale into `x` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, batch::{Backend, GsBatch, TangentBatch}};
    /// let mut x = TangentBatch::default();
    /// GsBatch::from_elements(&[GS::new(1.0)?]).log_into(&mut x, Backend::Scalar);
    /// assert_eq!(x.column(0), &[0.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log_into(&self, x: &mut TangentBatch<1>, backend: Backend) {
        let outputs = x.columns_mut(self.len());
        map_columns(backend, self.entries.columns(), outputs, &GsLog);
    }
}

/// A mesh of triangle deformations (G_T elements) as struct-of-arrays: its
/// rotations, affine parts and scales, each a batch of its own.
///
/// Converts to and from [`Power<GT>`] and flat tangents; `exp` and `log` run
/// the SIMD kernels of [`Backend::best`].
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{GtBatch, TangentBatch};
/// use lie_groups::{GT, LieGroup, LieGroupExt, Power};
/// use nalgebra::DVector;
///
/// let x = DVector::from_fn(6 * 100, |i, _| ((i * 37) % 101) as f64 / 40.0 - 1.2);
/// let mesh = GtBatch::exp(&TangentBatch::from_interleaved(x.as_slice())?);
/// let scalar = Power::<GT>::exp(&x);
/// assert!(mesh.to_power().distance(&scalar) < 1e-14);
/// assert_relative_eq!(
///     DVector::from_vec(mesh.log().to_interleaved()),
///     scalar.log(),
///     max_relative = 1e-15
/// );
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GtBatch {
    rotation: So3Batch,
    affine: GaBatch,
    scale: GsBatch,
}

impl GtBatch {
    /// The batch of these elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, batch::GtBatch};
    /// assert_eq!(GtBatch::from_elements(&[GT::identity()]).len(), 1);
    /// ```
    pub fn from_elements(elements: &[GT]) -> Self {
        let mut g = GtBatch::default();
        g.fill_from_elements(elements.iter());
        g
    }

    /// Overwrites (and resizes) with these elements, reusing the storage.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, batch::GtBatch};
    /// let mut g = GtBatch::default();
    /// let elements = [GT::identity(), GT::identity()];
    /// g.fill_from_elements(elements.iter());
    /// assert_eq!(g.to_elements(), elements.to_vec());
    /// ```
    pub fn fill_from_elements<'a>(&mut self, elements: impl ExactSizeIterator<Item = &'a GT>) {
        let mut columns = self.columns_mut(elements.len());
        for (i, g) in elements.enumerate() {
            for (column, value) in columns.iter_mut().zip(gt::values(g)) {
                column[i] = value;
            }
        }
    }

    /// Resizes to `len` elements (new ones all zero, to be [`GtBatch::set`]).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, batch::GtBatch};
    /// let mut g = GtBatch::default();
    /// g.resize(2);
    /// g.set(1, &GT::identity());
    /// assert_eq!(g.to_elements()[1], GT::identity());
    /// assert_eq!(g.scale().scale(), &[0.0, 1.0]);
    /// ```
    pub fn resize(&mut self, len: usize) {
        self.columns_mut(len);
    }

    /// Overwrites element `i` (gathering the elements of many sources, such
    /// as factor `t` of many meshes, one source at a time).
    ///
    /// # Panics
    /// When `i >= self.len()`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, GS, GT, SO3, FixedLieGroup, batch::GtBatch};
    /// let mut g = GtBatch::from_elements(&[GT::identity()]);
    /// g.set(0, &GT::from_parts(SO3::identity(), GA::new(2.0, 3.0)?, GS::identity()));
    /// assert_eq!(g.affine().v(), &[3.0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn set(&mut self, i: usize, g: &GT) {
        let columns = (self.rotation.entries.columns.iter_mut())
            .chain(&mut self.affine.entries.columns)
            .chain(&mut self.scale.entries.columns);
        for (column, value) in columns.zip(gt::values(g)) {
            column[i] = value;
        }
    }

    /// Appends the elements to `out`.
    pub(crate) fn extend_elements(&self, out: &mut Vec<GT>) {
        let columns = self.columns();
        out.extend((0..self.len()).map(|i| gt::element(columns.map(|c| c[i]))));
    }

    /// The twelve columns: the rotation entries row by row, `U`, `V`, `s`.
    pub(crate) fn columns(&self) -> [&[f64]; 12] {
        let [r00, r01, r02, r10, r11, r12, r20, r21, r22] = self.rotation.entries.columns();
        let [u, v] = self.affine.entries.columns();
        let [s] = self.scale.entries.columns();
        [r00, r01, r02, r10, r11, r12, r20, r21, r22, u, v, s]
    }

    /// The twelve columns, resized to `len` for writing.
    fn columns_mut(&mut self, len: usize) -> [&mut [f64]; 12] {
        let [r00, r01, r02, r10, r11, r12, r20, r21, r22] = self.rotation.entries.columns_mut(len);
        let [u, v] = self.affine.entries.columns_mut(len);
        let [s] = self.scale.entries.columns_mut(len);
        [r00, r01, r02, r10, r11, r12, r20, r21, r22, u, v, s]
    }

    /// The elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, batch::GtBatch};
    /// let g = vec![GT::identity(); 2];
    /// assert_eq!(GtBatch::from_elements(&g).to_elements(), g);
    /// ```
    pub fn to_elements(&self) -> Vec<GT> {
        let mut out = Vec::with_capacity(self.len());
        self.extend_elements(&mut out);
        out
    }

    /// The mesh as a [`Power<GT>`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, Power, batch::GtBatch};
    /// let mesh = Power::<GT>::identity(3);
    /// assert_eq!(GtBatch::from(&mesh).to_power(), mesh);
    /// ```
    pub fn to_power(&self) -> Power<GT> {
        Power::new(self.to_elements())
    }

    /// The number of elements.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, Power, batch::GtBatch};
    /// assert_eq!(GtBatch::from(&Power::<GT>::identity(3)).len(), 3);
    /// ```
    pub fn len(&self) -> usize {
        self.rotation.len()
    }

    /// Whether there are no elements.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::GtBatch::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.rotation.is_empty()
    }

    /// The rotations.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, Power, batch::GtBatch};
    /// assert_eq!(GtBatch::from(&Power::<GT>::identity(1)).rotation().entry(0, 0), &[1.0]);
    /// ```
    pub fn rotation(&self) -> &So3Batch {
        &self.rotation
    }

    /// The in-plane affine parts.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, Power, batch::GtBatch};
    /// assert_eq!(GtBatch::from(&Power::<GT>::identity(1)).affine().v(), &[1.0]);
    /// ```
    pub fn affine(&self) -> &GaBatch {
        &self.affine
    }

    /// The scales.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, Power, batch::GtBatch};
    /// assert_eq!(GtBatch::from(&Power::<GT>::identity(1)).scale().scale(), &[1.0]);
    /// ```
    pub fn scale(&self) -> &GsBatch {
        &self.scale
    }

    /// `exp` of every tangent `(w, u, v, log S)`, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GtBatch, TangentBatch};
    /// let g = GtBatch::exp(&TangentBatch::zeros(4));
    /// assert_eq!(g.scale().scale(), &[1.0; 4]);
    /// ```
    pub fn exp(x: &TangentBatch<6>) -> Self {
        let mut g = GtBatch::default();
        g.exp_into(x, Backend::best());
        g
    }

    /// `exp` of every tangent into `self` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, GtBatch, TangentBatch};
    /// let x = TangentBatch::<6>::from_interleaved(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])?;
    /// let (mut a, mut b) = (GtBatch::default(), GtBatch::default());
    /// a.exp_into(&x, Backend::best());
    /// b.exp_into(&x, Backend::Scalar);
    /// assert!((a.affine().u()[0] - b.affine().u()[0]).abs() <= 1e-15 * b.affine().u()[0]);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp_into(&mut self, x: &TangentBatch<6>, backend: Backend) {
        map_columns(backend, x.columns(), self.columns_mut(x.len()), &gt::Exp);
    }

    /// `log` of every element, on [`Backend::best`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, Power, batch::GtBatch};
    /// let x = GtBatch::from(&Power::<GT>::identity(2)).log();
    /// assert_eq!(x.to_interleaved(), vec![0.0; 12]);
    /// ```
    pub fn log(&self) -> TangentBatch<6> {
        let mut x = TangentBatch::default();
        self.log_into(&mut x, Backend::best());
        x
    }

    /// `log` of every element into `x` (resized), on `backend`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, GtBatch, TangentBatch};
    /// let g = GtBatch::exp(&TangentBatch::<6>::from_interleaved(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])?);
    /// let mut x = TangentBatch::default();
    /// g.log_into(&mut x, Backend::Scalar);
    /// assert!((x.column(5)[0] - 0.6).abs() < 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn log_into(&self, x: &mut TangentBatch<6>, backend: Backend) {
        map_columns(backend, self.columns(), x.columns_mut(self.len()), &gt::Log);
    }

    /// `log(left g_i)` of every element `g_i` into `x` (resized), on
    /// `backend`: the relative logs of a sample column about one element, as
    /// in a mean's iteration (`left` the inverse of the estimate). The
    /// product is formed in the kernel, operation for operation as
    /// `left.compose(g_i)`, and never stored.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::batch::{Backend, GtBatch, TangentBatch};
    /// use lie_groups::{ClosedForms, GT, LieGroup};
    /// use nalgebra::Vector6;
    /// let a = GT::exp(&Vector6::new(0.3, -0.2, 2.5, 0.4, -0.5, 0.6));
    /// let g = GT::exp(&Vector6::new(-1.0, 0.2, 0.1, 0.0, 0.3, -0.2));
    /// let mut x = TangentBatch::default();
    /// GtBatch::from_elements(&[g]).left_compose_log_into(&a, &mut x, Backend::best());
    /// assert_relative_eq!(x.get(0).unwrap(), a.compose_log(&g), max_relative = 1e-15);
    /// ```
    pub fn left_compose_log_into(&self, left: &GT, x: &mut TangentBatch<6>, backend: Backend) {
        let kernel = gt::LeftComposeLog(gt::values(left));
        map_columns(backend, self.columns(), x.columns_mut(self.len()), &kernel);
    }

    /// `log(a_i r_i)` of this batch's elements `a_i` and the factors `r_i`
    /// of `right`, written factor after factor into `out` (the layout of
    /// [`Power::compose_log`](crate::LieGroup::compose_log)), block by block
    /// on `backend`; on rayon's pool for large meshes (feature `parallel`).
    /// Keeping `a` in this storage saves converting it for every `right`
    /// (the relative logs of many samples about one mean).
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when `right` has another length or
    /// `out` is not 6 times as long.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::batch::{Backend, GtBatch};
    /// use lie_groups::{ClosedForms, GT, LieGroup, Power};
    /// use nalgebra::DVector;
    /// let a = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin()));
    /// let b = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 1.3).cos()));
    /// let mut out = DVector::zeros(600);
    /// GtBatch::from(&a).compose_log_mesh_into(&b, out.as_mut_slice(), Backend::best())?;
    /// assert_relative_eq!(out, a.compose_log(&b), max_relative = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn compose_log_mesh_into(
        &self,
        right: &Power<GT>,
        out: &mut [f64],
        backend: Backend,
    ) -> Result<(), LieError> {
        check_len("factors of the right mesh", self.len(), right.len())?;
        check_len(
            "output coordinates (6 per factor)",
            6 * self.len(),
            out.len(),
        )?;
        let left = self.columns();
        let block = |(b, out): (usize, &mut [f64]), scratch: &mut (GtBatch, TangentBatch<6>)| {
            let (right_block, x) = scratch;
            let range = b * MESH_BLOCK..(b * MESH_BLOCK + out.len() / 6);
            right_block.fill_from_elements(right.factors()[range.clone()].iter());
            let right_columns = right_block.columns();
            let inputs: [&[f64]; 24] = std::array::from_fn(|k| {
                if k < 12 {
                    &left[k][range.clone()]
                } else {
                    right_columns[k - 12]
                }
            });
            map_columns(backend, inputs, x.columns_mut(range.len()), &gt::ComposeLog);
            x.write_interleaved(out);
        };
        #[cfg(feature = "parallel")]
        if self.len() >= PARALLEL_MESH && rayon::current_num_threads() > 1 {
            use rayon::prelude::*;
            out.par_chunks_mut(6 * MESH_BLOCK)
                .enumerate()
                .with_min_len(PARALLEL_MESH / MESH_BLOCK / 2)
                .for_each_init(Default::default, |scratch, item| block(item, scratch));
            return Ok(());
        }
        let mut scratch = Default::default();
        out.chunks_mut(6 * MESH_BLOCK)
            .enumerate()
            .for_each(|item| block(item, &mut scratch));
        Ok(())
    }
}

impl From<&Power<GT>> for GtBatch {
    fn from(mesh: &Power<GT>) -> Self {
        GtBatch::from_elements(mesh.factors())
    }
}

/// Meshes of at least this many elements are split over rayon's pool by
/// [`GtBatch::compose_log_mesh_into`] (in jobs of half as many).
#[cfg(feature = "parallel")]
const PARALLEL_MESH: usize = 4096;

/// Elements per block of [`exp_mesh`] and [`log_mesh`]: the block's 18
/// columns (36 KiB) stay in the L1 cache between the conversions and the kernel.
pub(crate) const MESH_BLOCK: usize = 256;

/// `Power::<GT>::exp(x)` through the batch kernels on [`Backend::best`], block
/// by block (each converted to struct-of-arrays storage and back in cache).
///
/// # Errors
/// [`LieError::DimensionMismatch`] when `x.len()` is not a multiple of 6.
///
/// # Example
///
/// ```
/// use lie_groups::{batch, GT, LieGroup, LieGroupExt, Power};
/// use nalgebra::DVector;
/// let x = DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin());
/// assert!(batch::exp_mesh(&x)?.distance(&Power::<GT>::exp(&x)) < 1e-14);
/// assert!(batch::exp_mesh(&DVector::zeros(7)).is_err());
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub fn exp_mesh(x: &DVector<f64>) -> Result<Power<GT>, LieError> {
    if !x.len().is_multiple_of(6) {
        return Err(LieError::DimensionMismatch {
            what: "mesh tangent length (a multiple of 6)",
            expected: (x.len() / 6 + 1) * 6,
            found: x.len(),
        });
    }
    let backend = Backend::best();
    if backend == Backend::Scalar {
        return Ok(Power::<GT>::exp(x)); // no SIMD: the conversions would only cost
    }
    let (mut tangents, mut block) = (TangentBatch::default(), GtBatch::default());
    let mut factors = Vec::with_capacity(x.len() / 6);
    for chunk in x.as_slice().chunks(6 * MESH_BLOCK) {
        tangents.fill_from_interleaved(chunk);
        block.exp_into(&tangents, backend);
        block.extend_elements(&mut factors);
    }
    Ok(Power::new(factors))
}

/// `mesh.log()` through the batch kernels on [`Backend::best`], block by block.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GT, LieGroup, Power, batch};
/// use nalgebra::DVector;
/// let mesh = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin()));
/// assert_relative_eq!(batch::log_mesh(&mesh), mesh.log(), max_relative = 1e-15);
/// ```
pub fn log_mesh(mesh: &Power<GT>) -> DVector<f64> {
    let backend = Backend::best();
    if backend == Backend::Scalar {
        return mesh.log(); // no SIMD: the conversions would only cost
    }
    let (mut block, mut tangents) = (GtBatch::default(), TangentBatch::default());
    let mut x = DVector::zeros(6 * mesh.len());
    let chunks = x.as_mut_slice().chunks_mut(6 * MESH_BLOCK);
    for (elements, out) in mesh.factors().chunks(MESH_BLOCK).zip(chunks) {
        block.fill_from_elements(elements.iter());
        block.log_into(&mut tangents, backend);
        tangents.write_interleaved(out);
    }
    x
}
