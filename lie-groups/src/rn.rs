//! R^n under addition: the group of plain vectors, so that Euclidean
//! statistics run through the same code as the Lie ones.

use crate::error::check_tangent_finite;
use crate::{ClosedForms, Factored, FrobeniusMetric, LieError, LieGroup, Real};
use nalgebra::{DMatrix, DVector};

/// A vector of R^n as an element of the translation group (`compose` is
/// `+`, `exp` and `log` are the identity map), with `n` known at run time.
///
/// Its matrix is the `(n+1) x (n+1)` homogeneous translation
/// `[[I, x], [0, 1]]`; it acts on points of R^n by translation. Means,
/// principal geodesic analysis and distances on `Rn` are the arithmetic
/// mean, PCA and Euclidean distances.
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, LieGroupExt, Rn};
/// use nalgebra::DVector;
/// let a = Rn::new(DVector::from_vec(vec![1.0, 2.0]));
/// let b = Rn::new(DVector::from_vec(vec![4.0, 6.0]));
/// assert_eq!(a.compose(&b).vector(), &DVector::from_vec(vec![5.0, 8.0]));
/// assert_eq!(a.distance(&b), 5.0);
/// ```
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Rn<T: Real = f64> {
    vector: DVector<T>,
}

/// # Construction and parts
impl<T: Real> Rn<T> {
    /// The element `x`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::Rn::new(nalgebra::DVector::from_vec(vec![1.0])).vector()[0], 1.0);
    /// ```
    pub fn new(vector: DVector<T>) -> Self {
        Rn { vector }
    }

    /// The vector.
    ///
    /// # Example
    ///
    /// ```
    /// let x = nalgebra::DVector::from_vec(vec![1.0, 2.0]);
    /// assert_eq!(lie_groups::Rn::new(x.clone()).vector(), &x);
    /// ```
    pub fn vector(&self) -> &DVector<T> {
        &self.vector
    }

    /// The vector, by value.
    ///
    /// # Example
    ///
    /// ```
    /// let x = nalgebra::DVector::from_vec(vec![1.0, 2.0]);
    /// assert_eq!(lie_groups::Rn::new(x.clone()).into_vector(), x);
    /// ```
    pub fn into_vector(self) -> DVector<T> {
        self.vector
    }
}

impl<T: Real> LieGroup for Rn<T> {
    type Scalar = T;
    type Tangent = DVector<T>;
    type Matrix = DMatrix<T>;
    type Jacobian = DMatrix<T>;
    type Point = DVector<T>;
    type ActElementJacobian = DMatrix<T>;
    type ActPointJacobian = DMatrix<T>;

    fn dim(&self) -> usize {
        self.vector.len()
    }

    fn compose(&self, other: &Self) -> Self {
        assert_eq!(
            self.dim(),
            other.dim(),
            "composing vectors of different lengths"
        );
        Rn {
            vector: &self.vector + &other.vector,
        }
    }

    fn inverse(&self) -> Self {
        Rn {
            vector: -&self.vector,
        }
    }

    fn exp(x: &DVector<T>) -> Self {
        Rn { vector: x.clone() }
    }

    fn log(&self) -> DVector<T> {
        self.vector.clone()
    }

    fn hat(x: &DVector<T>) -> DMatrix<T> {
        let n = x.len();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, n), (n, 1)).copy_from(x);
        m
    }

    fn vee(m: &DMatrix<T>) -> DVector<T> {
        let n = m.nrows().saturating_sub(1);
        m.view((0, n), (n, 1)).column(0).into_owned()
    }

    fn matrix(&self) -> DMatrix<T> {
        let n = self.dim();
        let mut m = Self::hat(&self.vector);
        m.view_mut((0, 0), (n + 1, n + 1)).fill_diagonal(T::one());
        m
    }

    fn act(&self, point: &DVector<T>) -> DVector<T> {
        assert_eq!(
            self.dim(),
            point.len(),
            "translating a point of another dimension"
        );
        point + &self.vector
    }

    /// `(p + x, I, I)`.
    ///
    /// # Panics
    /// As [`LieGroup::act`].
    fn act_with_jacobians(&self, point: &DVector<T>) -> (DVector<T>, DMatrix<T>, DMatrix<T>) {
        let n = self.dim();
        (
            self.act(point),
            DMatrix::identity(n, n),
            DMatrix::identity(n, n),
        )
    }

    fn right_jacobian(x: &DVector<T>) -> DMatrix<T> {
        DMatrix::identity(x.len(), x.len())
    }

    fn adjoint(&self) -> DMatrix<T> {
        DMatrix::identity(self.dim(), self.dim())
    }

    fn validate(&self) -> Result<(), LieError> {
        // A branch-free pass over the slice first (it vectorizes; nalgebra's
        // own iterator does not); the search only to name the coordinate.
        if self
            .vector
            .as_slice()
            .iter()
            .fold(true, |finite, c| finite & c.is_finite())
        {
            return Ok(());
        }
        match self.vector.iter().find(|c| !c.is_finite()) {
            Some(c) => Err(LieError::NonFinite {
                what: "vector coordinate",
                value: c.as_f64(),
            }),
            None => Ok(()),
        }
    }
}

impl<T: Real> ClosedForms for Rn<T> {
    /// The identity (after the finiteness check of every group).
    fn right_jacobian_inverse(x: &DVector<T>) -> Result<DMatrix<T>, LieError> {
        check_tangent_finite(x)?;
        Ok(DMatrix::identity(x.len(), x.len()))
    }
}

impl<T: Real> FrobeniusMetric for Rn<T> {
    fn frobenius_weight(&self, _coordinate: usize) -> T {
        T::one()
    }
}

impl<T: Real> Factored for Rn<T> {}
