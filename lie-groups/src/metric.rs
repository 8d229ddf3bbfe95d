//! The inner product on tangent spaces that distances and statistics share:
//! the [`FrobeniusMetric`] weights a group gives, and the [`Metric`] chosen
//! from them.

use crate::{LieError, LieGroup, Real, SquareMatrix, TangentVector};
use num_traits::One;

/// The weights of the Frobenius inner product of algebra matrices in a
/// group's tangent coordinates: the paper's metric (Eq. 6-7).
///
/// The default derives each weight from `hat`; groups whose weights are
/// constants (or, for powers, their factors') give them directly, which
/// matters for a mesh group, whose `hat` is a matrix of thousands of rows.
/// `impl FrobeniusMetric for MyGroup {}` takes the derivation.
///
/// # Laws
///
/// The hat basis is orthogonal in the Frobenius inner product, and
/// `|hat x|_F^2 = sum_i frobenius_weight(i) x_i^2` for every tangent `x`.
pub trait FrobeniusMetric: LieGroup {
    /// The Frobenius weight of tangent coordinate `coordinate`: `|hat(e_i)|_F^2`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, FrobeniusMetric, GT};
    /// let weights: Vec<f64> = (0..6).map(|i| GT::identity().frobenius_weight(i)).collect();
    /// assert_eq!(weights, [2.0, 2.0, 2.0, 1.0, 1.0, 1.0]);
    /// ```
    ///
    /// # Panics
    /// When `coordinate >= self.dim()`.
    fn frobenius_weight(&self, coordinate: usize) -> Self::Scalar {
        let mut basis = Self::Tangent::zeros(self.dim());
        basis.as_mut_slice()[coordinate] = Self::Scalar::one();
        let m = Self::hat(&basis).to_dmatrix();
        m.norm_squared()
    }
}

/// A diagonal inner product on tangent coordinates.
///
/// - [`Metric::frobenius`] (the default) is the paper's metric (Eq. 6-7): the
///   Frobenius inner product of algebra matrices, `<hat x, hat y>_F`. For SO(3)
///   it weighs each coordinate by 2 (so `|w|_F = sqrt(2) |w|`), for G_A and
///   G_S by 1.
/// - [`Metric::coordinate`] is the plain Euclidean norm of the coordinates.
/// - [`Metric::diagonal`] takes positive weights; when they are fewer than the
///   tangent's coordinates they repeat, so the six weights of one G_T factor
///   serve a whole mesh group `Power<GT>`.
///
/// Statistics (means, PGA) must use the same metric as the distances they
/// are compared with: pass the same value to both.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, LieGroupExt, Metric, SO3};
/// use nalgebra::Vector3;
///
/// let r = SO3::exp(&Vector3::new(0.0, 0.0, 0.5));
/// let e = SO3::identity_like(&r);
/// assert_relative_eq!(e.distance(&r), 0.5 * 2f64.sqrt(), epsilon = 1e-15);
/// assert_relative_eq!(e.distance_with(&r, &Metric::coordinate()), 0.5, epsilon = 1e-15);
/// let weighted = Metric::diagonal(vec![1.0, 1.0, 4.0])?;
/// assert_relative_eq!(e.distance_with(&r, &weighted), 1.0, epsilon = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Metric<T> {
    kind: MetricKind<T>,
}

#[derive(Clone, Debug, PartialEq, Default)]
enum MetricKind<T> {
    #[default]
    Frobenius,
    Coordinate,
    Diagonal(Vec<T>),
}

impl<T: Real> Metric<T> {
    /// The Frobenius metric of the algebra matrices (the paper's).
    pub fn frobenius() -> Self {
        Metric {
            kind: MetricKind::Frobenius,
        }
    }

    /// The plain Euclidean norm of tangent coordinates.
    pub fn coordinate() -> Self {
        Metric {
            kind: MetricKind::Coordinate,
        }
    }

    /// Explicit positive weights, one per coordinate (repeating when fewer).
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] for no weights, [`LieError::NonFinite`]
    /// or [`LieError::NotPositive`] for a bad weight.
    pub fn diagonal(weights: Vec<T>) -> Result<Self, LieError> {
        if weights.is_empty() {
            return Err(LieError::DimensionMismatch {
                what: "metric weights",
                expected: 1,
                found: 0,
            });
        }
        for &w in &weights {
            crate::error::check_positive("metric weight", w)?;
        }
        Ok(Metric {
            kind: MetricKind::Diagonal(weights),
        })
    }

    /// Which metric this is: `"frobenius"`, `"coordinate"` or `"diagonal"`
    /// (for files and reports).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::Metric;
    /// assert_eq!(Metric::<f64>::coordinate().kind_name(), "coordinate");
    /// ```
    pub fn kind_name(&self) -> &'static str {
        match &self.kind {
            MetricKind::Frobenius => "frobenius",
            MetricKind::Coordinate => "coordinate",
            MetricKind::Diagonal(_) => "diagonal",
        }
    }

    /// The explicit weights of a diagonal metric, `None` for the others.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::Metric;
    /// assert_eq!(Metric::diagonal(vec![1.0, 2.0])?.diagonal_weights(), Some(&[1.0, 2.0][..]));
    /// assert_eq!(Metric::<f64>::frobenius().diagonal_weights(), None);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn diagonal_weights(&self) -> Option<&[T]> {
        match &self.kind {
            MetricKind::Diagonal(weights) => Some(weights),
            _ => None,
        }
    }

    /// The weight of coordinate `coordinate` of the tangent space at `group`.
    ///
    /// # Panics
    /// For a diagonal metric whose weight count does not divide `group.dim()`,
    /// or when `coordinate >= group.dim()` for the Frobenius metric.
    #[inline]
    pub fn weight<G: FrobeniusMetric<Scalar = T>>(&self, group: &G, coordinate: usize) -> T {
        match &self.kind {
            MetricKind::Frobenius => group.frobenius_weight(coordinate),
            MetricKind::Coordinate => T::one(),
            MetricKind::Diagonal(weights) => {
                assert!(
                    group.dim().is_multiple_of(weights.len()),
                    "{} metric weights do not divide the dimension {}",
                    weights.len(),
                    group.dim()
                );
                weights[coordinate % weights.len()]
            }
        }
    }

    /// The inner product `<x, y>` of two tangents at `group`.
    ///
    /// # Panics
    /// As [`Metric::weight`], and when `x` and `y` differ in length.
    pub fn inner<G: FrobeniusMetric<Scalar = T>>(
        &self,
        group: &G,
        x: &G::Tangent,
        y: &G::Tangent,
    ) -> T {
        let (xs, ys) = (x.as_slice(), y.as_slice());
        assert_eq!(
            xs.len(),
            ys.len(),
            "inner product of tangents of different lengths"
        );
        xs.iter()
            .zip(ys)
            .enumerate()
            .fold(T::zero(), |acc, (i, (&a, &b))| {
                acc + self.weight(group, i) * a * b
            })
    }

    /// The squared norm `<x, x>`.
    ///
    /// # Panics
    /// As [`Metric::weight`].
    pub fn norm_squared<G: FrobeniusMetric<Scalar = T>>(&self, group: &G, x: &G::Tangent) -> T {
        self.inner(group, x, x)
    }

    /// The norm `sqrt(<x, x>)`.
    ///
    /// # Panics
    /// As [`Metric::weight`].
    pub fn norm<G: FrobeniusMetric<Scalar = T>>(&self, group: &G, x: &G::Tangent) -> T {
        self.norm_squared(group, x).sqrt()
    }
}
