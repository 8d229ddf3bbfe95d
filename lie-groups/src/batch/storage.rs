//! Struct-of-arrays storage, written once for every kind of value: one
//! `Vec<f64>` per number of the value (a coordinate, a matrix entry), so
//! that a register holds the same quantity of consecutive values.

use super::dispatch::{Backend, LaneKernel, map_columns};
use crate::{GA, GS, GT, LieError, SO3};
use nalgebra::{Matrix3, SVector};
use std::marker::PhantomData;

/// A value stored as `C` numbers, one per column of a [`Batch`]: the
/// rotation's entries row by row, `U` and `V`, a scale, a tangent's
/// coordinates. Reading the numbers back is unchecked, as storing them was.
pub trait Stored<const C: usize>: Sized {
    /// The value's numbers, in column order.
    fn to_numbers(&self) -> [f64; C];
    /// The value of stored numbers (unchecked).
    fn from_numbers(numbers: [f64; C]) -> Self;
}

impl Stored<9> for SO3 {
    fn to_numbers(&self) -> [f64; 9] {
        let m = self.as_matrix();
        std::array::from_fn(|k| m[(k / 3, k % 3)])
    }

    fn from_numbers(v: [f64; 9]) -> Self {
        SO3::from_matrix_unchecked(Matrix3::from_row_slice(&v))
    }
}

impl Stored<2> for GA {
    fn to_numbers(&self) -> [f64; 2] {
        [self.u(), self.v()]
    }

    fn from_numbers([u, v]: [f64; 2]) -> Self {
        GA::new_unchecked(u, v)
    }
}

impl Stored<1> for GS {
    fn to_numbers(&self) -> [f64; 1] {
        [self.scale()]
    }

    fn from_numbers([s]: [f64; 1]) -> Self {
        GS::new_unchecked(s)
    }
}

/// The rotation row by row, `U`, `V`, `s`.
impl Stored<12> for GT {
    fn to_numbers(&self) -> [f64; 12] {
        let r = self.rotation().to_numbers();
        let [u, v] = self.affine().to_numbers();
        std::array::from_fn(|k| match k {
            0..9 => r[k],
            9 => u,
            10 => v,
            _ => self.scale().scale(),
        })
    }

    fn from_numbers(v: [f64; 12]) -> Self {
        GT::from_parts(
            SO3::from_numbers(std::array::from_fn(|k| v[k])),
            GA::new_unchecked(v[9], v[10]),
            GS::new_unchecked(v[11]),
        )
    }
}

impl<const D: usize> Stored<D> for SVector<f64, D> {
    fn to_numbers(&self) -> [f64; D] {
        std::array::from_fn(|k| self[k])
    }

    fn from_numbers(v: [f64; D]) -> Self {
        SVector::from(v)
    }
}

/// Many values of type `E`, stored column by column: column `k` holds
/// number `k` of every value (see [`Stored`]). The groups' batches
/// ([`So3Batch`](super::So3Batch), [`GaBatch`](super::GaBatch),
/// [`GsBatch`](super::GsBatch), [`GtBatch`](super::GtBatch)) and
/// [`TangentBatch`] are this type; their kernels are in `batch::groups`.
///
/// # Example
///
/// ```
/// use lie_groups::batch::{GaBatch, TangentBatch};
/// use lie_groups::GA;
/// let g = GaBatch::from_elements(&[GA::new(1.0, 2.0)?, GA::new(3.0, 4.0)?]);
/// assert_eq!((g.len(), g.column(1)), (2, &[2.0, 4.0][..]));
/// assert_eq!(g.get(1), Some(GA::new(3.0, 4.0)?));
/// let x = TangentBatch::<2>::from_interleaved(&[1.0, 2.0, 3.0, 4.0])?;
/// assert_eq!(x.column(1), &[2.0, 4.0]);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Batch<E, const C: usize> {
    columns: [Vec<f64>; C],
    values: PhantomData<fn() -> E>,
}

/// Tangent coordinates of many elements, one column per coordinate: `D = 3`
/// for SO(3), 2 for G_A, 1 for G_S and 6 for G_T (`w_x, w_y, w_z, u, v, log S`).
pub type TangentBatch<const D: usize> = Batch<SVector<f64, D>, D>;

impl<E, const C: usize> Default for Batch<E, C> {
    fn default() -> Self {
        Batch {
            columns: std::array::from_fn(|_| Vec::new()),
            values: PhantomData,
        }
    }
}

/// # Construction, access and conversion
impl<E: Stored<C>, const C: usize> Batch<E, C> {
    /// The batch of these values.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO3};
    /// let r = lie_groups::batch::So3Batch::from_elements(&[SO3::identity()]);
    /// assert_eq!(r.to_elements(), vec![SO3::identity()]);
    /// ```
    pub fn from_elements(elements: &[E]) -> Self {
        let mut batch = Self::default();
        batch.fill_from_elements(elements.iter());
        batch
    }

    /// The batch with these columns.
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
    pub fn from_columns(columns: [Vec<f64>; C]) -> Result<Self, LieError> {
        let len = columns.first().map_or(0, Vec::len);
        if let Some(bad) = columns.iter().find(|c| c.len() != len) {
            return Err(LieError::DimensionMismatch {
                what: "batch column length",
                expected: len,
                found: bad.len(),
            });
        }
        Ok(Batch {
            columns,
            values: PhantomData,
        })
    }

    /// Overwrites (and resizes) the batch with these values.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT};
    /// let mut g = lie_groups::batch::GtBatch::default();
    /// g.fill_from_elements([GT::identity(), GT::identity()].iter());
    /// assert_eq!(g.len(), 2);
    /// ```
    pub fn fill_from_elements<'a>(&mut self, elements: impl ExactSizeIterator<Item = &'a E>)
    where
        E: 'a,
    {
        let mut columns = self.columns_mut(elements.len());
        for (i, value) in elements.enumerate() {
            for (column, number) in columns.iter_mut().zip(value.to_numbers()) {
                column[i] = number;
            }
        }
    }

    /// Resizes to `len` values (new ones are all zeros until set).
    ///
    /// # Example
    ///
    /// ```
    /// let mut g = lie_groups::batch::GtBatch::default();
    /// g.resize(3);
    /// assert_eq!(g.len(), 3);
    /// ```
    pub fn resize(&mut self, len: usize) {
        self.columns_mut(len);
    }

    /// Overwrites value `i`.
    ///
    /// # Panics
    /// When `i >= self.len()`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, batch::GaBatch};
    /// let mut g = GaBatch::from_elements(&[GA::new(0.0, 1.0)?]);
    /// g.set(0, &GA::new(5.0, 2.0)?);
    /// assert_eq!(g.get(0), Some(GA::new(5.0, 2.0)?));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn set(&mut self, i: usize, value: &E) {
        for (column, number) in self.columns.iter_mut().zip(value.to_numbers()) {
            column[i] = number;
        }
    }

    /// Value `i`, if there is one.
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
    pub fn get(&self, i: usize) -> Option<E> {
        (i < self.len()).then(|| E::from_numbers(std::array::from_fn(|k| self.columns[k][i])))
    }

    /// The values, in order.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, batch::GsBatch};
    /// let s = [GS::new(2.0)?];
    /// assert_eq!(GsBatch::from_elements(&s).to_elements(), s.to_vec());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn to_elements(&self) -> Vec<E> {
        let mut out = Vec::with_capacity(self.len());
        self.extend_elements(&mut out);
        out
    }

    /// Appends the values to `out`.
    pub(crate) fn extend_elements(&self, out: &mut Vec<E>) {
        let columns = self.columns();
        out.extend((0..self.len()).map(|i| E::from_numbers(columns.map(|c| c[i]))));
    }

    /// The number of values.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::batch::TangentBatch::<3>::zeros(4).len(), 4);
    /// ```
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// Whether there are no values.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::TangentBatch::<3>::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number `k` of every value.
    ///
    /// # Panics
    /// When `k >= C`.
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

    pub(crate) fn columns(&self) -> [&[f64]; C] {
        self.columns.each_ref().map(Vec::as_slice)
    }

    /// The columns, resized to `len` for writing.
    pub(crate) fn columns_mut(&mut self, len: usize) -> [&mut [f64]; C] {
        self.columns.each_mut().map(|c| {
            c.resize(len, 0.0);
            c.as_mut_slice()
        })
    }

    /// Overwrites (and resizes) with a kernel's map of `input`, on `backend`.
    pub(crate) fn map_from<F, const I: usize>(
        &mut self,
        input: &Batch<F, I>,
        kernel: &impl LaneKernel<I, C>,
        backend: Backend,
    ) where
        F: Stored<I>,
    {
        map_columns(
            backend,
            input.columns(),
            self.columns_mut(input.len()),
            kernel,
        );
    }
}

/// # Tangents as flat coordinates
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
        let mut x = Self::default();
        x.resize(len);
        x
    }

    /// The tangents of consecutive `D`-long chunks of `coordinates` (the
    /// layout of a [`Power`](crate::Power) tangent).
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

    /// The coordinates element after element (the layout of a
    /// [`Power`](crate::Power) tangent).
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
}
