//! The power group `G^N` of runtime length `N`: a mesh is a point of `GT^N`.

use crate::linear::{dense_block_diagonal, put_diagonal_block, take_diagonal_block};
use crate::{
    ClosedForms, DenseMatrix, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup,
    SquareMatrix, TangentVector,
};
use nalgebra::{DMatrix, DVector};

/// Below this many factors the per-factor work runs on one thread.
#[cfg(feature = "parallel")]
const PARALLEL_MIN_FACTORS: usize = 2048;

/// `N` elements of a fixed-size group `G`, composed factor by factor.
///
/// Tangents are the `N * G::DIM` coordinates of the factors one after
/// another; matrices, adjoints and Jacobians are block-diagonal `DMatrix`es
/// (dense, so meant for small `N`: a mesh's statistics work on the factors).
/// With the `parallel` feature (on by default), maps over many factors run
/// on rayon's thread pool.
///
/// Sizes must match: combining powers of different lengths panics in the
/// trait methods; [`Power::try_compose`] and [`Power::try_exp`] return errors
/// instead.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GT, LieGroup, LieGroupExt, Power};
/// use nalgebra::DVector;
///
/// let x = DVector::from_fn(12, |i, _| 0.05 * i as f64);
/// let mesh = Power::<GT>::exp(&x);
/// assert_eq!(mesh.len(), 2);
/// assert_relative_eq!(mesh.log(), x, epsilon = 1e-14);
/// assert!(mesh.compose(&mesh.inverse()).distance(&Power::identity(2)) < 1e-14);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Power<G> {
    factors: Vec<G>,
}

/// # Construction and access
impl<G: FixedLieGroup> Power<G> {
    /// The power with these factors.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GS, Power};
    /// let p = Power::new(vec![GS::new(2.0).unwrap(), GS::identity()]);
    /// assert_eq!(p.len(), 2);
    /// ```
    pub fn new(factors: Vec<G>) -> Self {
        Power { factors }
    }

    /// The identity of `G^len`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, Power};
    /// assert!(Power::<GT>::identity(3).factors().iter().all(|g| *g == GT::identity()));
    /// ```
    pub fn identity(len: usize) -> Self {
        Power {
            factors: vec![G::identity(); len],
        }
    }

    /// The number of factors `N`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::Power::<lie_groups::GT>::identity(4).len(), 4);
    /// ```
    pub fn len(&self) -> usize {
        self.factors.len()
    }

    /// Whether there are no factors.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::Power::<lie_groups::GT>::identity(0).is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.factors.is_empty()
    }

    /// The factors.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GS, Power};
    /// assert_eq!(Power::<GS>::identity(2).factors(), &[GS::identity(), GS::identity()]);
    /// ```
    pub fn factors(&self) -> &[G] {
        &self.factors
    }

    /// The factors, by value.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, Power};
    /// assert_eq!(Power::<GS>::identity(2).into_factors().len(), 2);
    /// ```
    pub fn into_factors(self) -> Vec<G> {
        self.factors
    }

    /// The tangent coordinates of factor `index` within a tangent of this power.
    ///
    /// # Panics
    /// When `x` has fewer than `(index + 1) * G::DIM` coordinates.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, Power};
    /// let x = nalgebra::DVector::from_vec(vec![1.0, 2.0, 3.0]);
    /// assert_eq!(Power::<GS>::factor_tangent(&x, 1)[0], 2.0);
    /// ```
    pub fn factor_tangent(x: &DVector<G::Scalar>, index: usize) -> G::Tangent {
        G::Tangent::from_slice(&x.as_slice()[index * G::DIM..(index + 1) * G::DIM])
    }

    /// The product `self * other`, checked.
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when the lengths differ.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, Power};
    /// assert!(Power::<GS>::identity(2).try_compose(&Power::identity(3)).is_err());
    /// ```
    pub fn try_compose(&self, other: &Self) -> Result<Self, LieError> {
        check_len("factors of the other power", self.len(), other.len())?;
        Ok(self.compose(other))
    }

    /// The factor count of a tangent, checked.
    fn factors_in(x: &DVector<G::Scalar>) -> Result<usize, LieError> {
        if x.len() % G::DIM == 0 {
            Ok(x.len() / G::DIM)
        } else {
            Err(LieError::DimensionMismatch {
                what: "power tangent length (a multiple of the factor dimension)",
                expected: (x.len() / G::DIM + 1) * G::DIM,
                found: x.len(),
            })
        }
    }

    fn expect_factors_in(x: &DVector<G::Scalar>) -> usize {
        match Self::factors_in(x) {
            Ok(n) => n,
            Err(e) => panic!("{e}"),
        }
    }

    fn block_diagonal<Q: SquareMatrix<G::Scalar>>(
        blocks: impl Iterator<Item = Q>,
        block: usize,
        n: usize,
    ) -> DMatrix<G::Scalar> {
        let mut m = DMatrix::zeros(n * block, n * block);
        for (i, b) in blocks.enumerate() {
            put_diagonal_block(&mut m, i * block, &b);
        }
        m
    }

    fn blocks<Q: SquareMatrix<G::Scalar>>(
        m: &DMatrix<G::Scalar>,
        block: usize,
    ) -> impl Iterator<Item = Q> + '_ {
        let n = m.nrows() / block;
        assert_eq!(
            n * block,
            m.nrows(),
            "matrix size {} is not a multiple of {block}",
            m.nrows()
        );
        (0..n).map(move |i| take_diagonal_block(m, i * block, block))
    }
}

impl<G: FixedLieGroup> LieGroup for Power<G> {
    type Scalar = G::Scalar;

    type Tangent = DVector<G::Scalar>;

    type Matrix = DMatrix<G::Scalar>;

    type Jacobian = DMatrix<G::Scalar>;

    type Point = Vec<G::Point>;

    type ActElementJacobian = DMatrix<G::Scalar>;

    type ActPointJacobian = DMatrix<G::Scalar>;

    fn dim(&self) -> usize {
        self.len() * G::DIM
    }

    fn compose(&self, other: &Self) -> Self {
        assert_eq!(
            self.len(),
            other.len(),
            "composing powers of different lengths"
        );
        Power {
            factors: map_indexed(self.len(), |i| self.factors[i].compose(&other.factors[i])),
        }
    }

    fn inverse(&self) -> Self {
        Power {
            factors: map_indexed(self.len(), |i| self.factors[i].inverse()),
        }
    }

    fn exp(x: &DVector<G::Scalar>) -> Self {
        Self::expect_factors_in(x);
        Power {
            factors: map_chunks(x.as_slice(), G::DIM, |chunk| {
                G::exp(&G::Tangent::from_slice(chunk))
            }),
        }
    }

    fn log(&self) -> DVector<G::Scalar> {
        let mut x = DVector::zeros(self.dim());
        for_each_chunk(x.as_mut_slice(), G::DIM, |i, chunk| {
            chunk.copy_from_slice(self.factors[i].log().as_slice());
        });
        x
    }

    fn hat(x: &DVector<G::Scalar>) -> DMatrix<G::Scalar> {
        let n = Self::expect_factors_in(x);
        Self::block_diagonal(
            (0..n).map(|i| G::hat(&Self::factor_tangent(x, i))),
            G::MATRIX_SIZE,
            n,
        )
    }

    fn vee(m: &DMatrix<G::Scalar>) -> DVector<G::Scalar> {
        let parts: Vec<G::Tangent> = Self::blocks(m, G::MATRIX_SIZE)
            .map(|b| G::vee(&b))
            .collect();
        DVector::from_iterator(
            parts.len() * G::DIM,
            parts.iter().flat_map(|t| t.as_slice().iter().copied()),
        )
    }

    fn matrix(&self) -> DMatrix<G::Scalar> {
        Self::block_diagonal(
            self.factors.iter().map(G::matrix),
            G::MATRIX_SIZE,
            self.len(),
        )
    }

    fn act(&self, points: &Vec<G::Point>) -> Vec<G::Point> {
        assert_eq!(
            self.len(),
            points.len(),
            "acting on a different number of points"
        );
        self.factors
            .iter()
            .zip(points)
            .map(|(g, p)| g.act(p))
            .collect()
    }

    /// The factors' action Jacobians, block-diagonally.
    fn act_with_jacobians(
        &self,
        points: &Vec<G::Point>,
    ) -> (Vec<G::Point>, DMatrix<G::Scalar>, DMatrix<G::Scalar>) {
        assert_eq!(
            self.len(),
            points.len(),
            "acting on a different number of points"
        );
        let mut images = Vec::with_capacity(self.len());
        let mut element_blocks = Vec::with_capacity(self.len());
        let mut point_blocks = Vec::with_capacity(self.len());
        for (g, p) in self.factors.iter().zip(points) {
            let (image, je, jp) = g.act_with_jacobians(p);
            images.push(image);
            element_blocks.push(je.to_dense());
            point_blocks.push(jp.to_dense());
        }
        (
            images,
            dense_block_diagonal(&element_blocks),
            dense_block_diagonal(&point_blocks),
        )
    }

    fn right_jacobian(x: &DVector<G::Scalar>) -> DMatrix<G::Scalar> {
        let n = Self::expect_factors_in(x);
        Self::block_diagonal(
            (0..n).map(|i| G::right_jacobian(&Self::factor_tangent(x, i))),
            G::DIM,
            n,
        )
    }

    fn adjoint(&self) -> DMatrix<G::Scalar> {
        Self::block_diagonal(self.factors.iter().map(G::adjoint), G::DIM, self.len())
    }

    fn validate(&self) -> Result<(), LieError> {
        self.factors
            .iter()
            .enumerate()
            .try_for_each(|(i, g)| g.validate().map_err(|e| e.in_factor(i)))
    }
}

impl<G: FixedLieGroup + ClosedForms> ClosedForms for Power<G> {
    fn compose_log(&self, other: &Self) -> DVector<G::Scalar> {
        assert_eq!(
            self.len(),
            other.len(),
            "composing powers of different lengths"
        );
        let mut x = DVector::zeros(self.dim());
        for_each_chunk(x.as_mut_slice(), G::DIM, |i, chunk| {
            chunk.copy_from_slice(self.factors[i].compose(&other.factors[i]).log().as_slice());
        });
        x
    }

    fn right_jacobian_inverse(x: &DVector<G::Scalar>) -> Result<DMatrix<G::Scalar>, LieError> {
        let n = Self::factors_in(x)?;
        let blocks = (0..n)
            .map(|i| {
                G::right_jacobian_inverse(&Self::factor_tangent(x, i)).map_err(|e| e.in_factor(i))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self::block_diagonal(blocks.into_iter(), G::DIM, n))
    }

    /// The factors' `exp_with_jacobian`, block-diagonally.
    fn exp_with_jacobian(x: &DVector<G::Scalar>) -> (Self, DMatrix<G::Scalar>) {
        let n = Self::expect_factors_in(x);
        let (factors, blocks): (Vec<G>, Vec<G::Jacobian>) = (0..n)
            .map(|i| G::exp_with_jacobian(&Self::factor_tangent(x, i)))
            .unzip();
        (
            Power { factors },
            Self::block_diagonal(blocks.into_iter(), G::DIM, n),
        )
    }

    fn validate_computed(&self) -> Result<(), LieError> {
        self.factors
            .iter()
            .enumerate()
            .try_for_each(|(i, g)| g.validate_computed().map_err(|e| e.in_factor(i)))
    }

    /// Checked per factor: an error names the factor (the triangle of a mesh).
    fn try_exp(x: &DVector<G::Scalar>) -> Result<Self, LieError> {
        let n = Self::factors_in(x)?;
        let factors = (0..n)
            .map(|i| G::try_exp(&Self::factor_tangent(x, i)).map_err(|e| e.in_factor(i)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Power { factors })
    }
}

impl<G: FixedLieGroup + FrobeniusMetric> FrobeniusMetric for Power<G> {
    fn frobenius_weight(&self, coordinate: usize) -> G::Scalar {
        self.factors[coordinate / G::DIM].frobenius_weight(coordinate % G::DIM)
    }
}

impl<G: FixedLieGroup + Factored> Factored for Power<G> {
    fn factor_ranges(&self) -> Vec<std::ops::Range<usize>> {
        (0..self.len())
            .map(|i| i * G::DIM..(i + 1) * G::DIM)
            .collect()
    }

    /// Each factor's block alone: the factor's own `J_l^-1`.
    fn add_left_jacobian_inverse_blocks(
        &self,
        x: &DVector<G::Scalar>,
        weight: G::Scalar,
        factors: std::ops::Range<usize>,
        blocks: &mut [G::Scalar],
    ) -> Result<(), LieError> {
        let size = G::DIM * G::DIM;
        for (k, factor) in factors.enumerate() {
            let mirrored = -Self::factor_tangent(x, factor);
            let block =
                G::right_jacobian_inverse(&mirrored).map_err(|e| e.mirrored().in_factor(factor))?;
            let out = &mut blocks[k * size..(k + 1) * size];
            for i in 0..G::DIM {
                for j in 0..G::DIM {
                    out[i * G::DIM + j] += weight * block.entry(i, j);
                }
            }
        }
        Ok(())
    }

    fn log_margin(&self) -> Option<(usize, G::Scalar)> {
        self.factors
            .iter()
            .enumerate()
            .filter_map(|(i, g)| g.log_margin().map(|(_, m)| (i, m)))
            .fold(None, |worst, (i, m)| match worst {
                Some((_, w)) if w <= m => worst,
                _ => Some((i, m)),
            })
    }
}

pub(crate) fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), LieError> {
    if expected == found {
        Ok(())
    } else {
        Err(LieError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

/// Whether `n` factors are worth spreading over rayon's pool (which must
/// have more than one thread: on one, the split is pure overhead).
#[cfg(feature = "parallel")]
fn in_parallel(n: usize) -> bool {
    n >= PARALLEL_MIN_FACTORS && rayon::current_num_threads() > 1
}

/// Rayon jobs hold at least this many factors, so that splitting stays cheap.
#[cfg(feature = "parallel")]
const FACTORS_PER_JOB: usize = 512;

/// `(0..n).map(f).collect()`, on rayon's pool for many factors.
fn map_indexed<R: Send>(n: usize, f: impl Fn(usize) -> R + Sync + Send) -> Vec<R> {
    #[cfg(feature = "parallel")]
    if in_parallel(n) {
        use rayon::prelude::*;
        return (0..n)
            .into_par_iter()
            .with_min_len(FACTORS_PER_JOB)
            .map(f)
            .collect();
    }
    (0..n).map(f).collect()
}

/// `f` of each consecutive `size`-long chunk of `data`, on rayon's pool for many.
fn map_chunks<T: Sync, R: Send>(
    data: &[T],
    size: usize,
    f: impl Fn(&[T]) -> R + Sync + Send,
) -> Vec<R> {
    #[cfg(feature = "parallel")]
    if in_parallel(data.len() / size) {
        use rayon::prelude::*;
        return data
            .par_chunks_exact(size)
            .with_min_len(FACTORS_PER_JOB)
            .map(f)
            .collect();
    }
    data.chunks_exact(size).map(f).collect()
}

/// Calls `f(i, chunk)` on consecutive `size`-long chunks, on rayon's pool for many.
fn for_each_chunk<T: Send>(data: &mut [T], size: usize, f: impl Fn(usize, &mut [T]) + Sync + Send) {
    #[cfg(feature = "parallel")]
    if in_parallel(data.len() / size) {
        use rayon::prelude::*;
        data.par_chunks_mut(size)
            .with_min_len(FACTORS_PER_JOB)
            .enumerate()
            .for_each(|(i, c)| f(i, c));
        return;
    }
    data.chunks_mut(size).enumerate().for_each(|(i, c)| f(i, c));
}
