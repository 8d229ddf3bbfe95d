//! G_S, the positive reals under multiplication.

use crate::error::{check_positive, check_tangent_finite};
use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real};
use nalgebra::{Matrix1, Vector1};

/// A positive scale `s > 0` (the group G_S of the paper), with tangent
/// coordinate `log s`. It acts on scalars by multiplication.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GS, LieGroup};
///
/// let s = GS::new(4.0)?;
/// assert_relative_eq!(s.log()[0], 4f64.ln(), epsilon = 1e-15);
/// assert_eq!(s.compose(&GS::new(0.5)?).scale(), 2.0);
/// assert_eq!(s.act(&3.0), 12.0);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GS<T: Real = f64> {
    scale: T,
}

/// # Construction and parts
impl<T: Real> GS<T> {
    /// The scale `s`, checked.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] or [`LieError::NotPositive`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GS;
    /// assert!(GS::new(2.0).is_ok());
    /// assert!(GS::new(-2.0).is_err());
    /// assert!(GS::new(f64::INFINITY).is_err());
    /// ```
    pub fn new(scale: T) -> Result<Self, LieError> {
        check_positive("scale", scale)?;
        Ok(GS { scale })
    }

    /// The scale `s`, unchecked: the caller promises a finite `s > 0`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::GS::new_unchecked(2.0).scale(), 2.0);
    /// ```
    pub fn new_unchecked(scale: T) -> Self {
        GS { scale }
    }

    /// The scale `s`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::GS::new(3.0).unwrap().scale(), 3.0);
    /// ```
    pub fn scale(&self) -> T {
        self.scale
    }
}

impl<T: Real> LieGroup for GS<T> {
    type Scalar = T;
    type Tangent = Vector1<T>;
    type Matrix = Matrix1<T>;
    type Jacobian = Matrix1<T>;
    type Point = T;
    type ActElementJacobian = Matrix1<T>;
    type ActPointJacobian = Matrix1<T>;

    #[inline]
    fn dim(&self) -> usize {
        1
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        GS {
            scale: self.scale * other.scale,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        GS {
            scale: T::one() / self.scale,
        }
    }

    #[inline]
    fn exp(x: &Vector1<T>) -> Self {
        GS { scale: x[0].exp() }
    }

    #[inline]
    fn log(&self) -> Vector1<T> {
        Vector1::new(self.scale.ln())
    }

    #[inline]
    fn hat(x: &Vector1<T>) -> Matrix1<T> {
        Matrix1::new(x[0])
    }

    #[inline]
    fn vee(m: &Matrix1<T>) -> Vector1<T> {
        Vector1::new(m[(0, 0)])
    }

    #[inline]
    fn matrix(&self) -> Matrix1<T> {
        Matrix1::new(self.scale)
    }

    #[inline]
    fn act(&self, point: &T) -> T {
        self.scale * *point
    }

    /// `(s p, [s p], [s])`: `s e^t p = s p + s p t` to first order.
    #[inline]
    fn act_with_jacobians(&self, point: &T) -> (T, Matrix1<T>, Matrix1<T>) {
        let image = self.scale * *point;
        (image, Matrix1::new(image), Matrix1::new(self.scale))
    }

    #[inline]
    fn right_jacobian(_x: &Vector1<T>) -> Matrix1<T> {
        Matrix1::identity()
    }

    #[inline]
    fn adjoint(&self) -> Matrix1<T> {
        Matrix1::identity()
    }

    fn validate(&self) -> Result<(), LieError> {
        check_positive("scale", self.scale)
    }
}

impl<T: Real> ClosedForms for GS<T> {
    /// The identity (after the finiteness check of every group).
    fn right_jacobian_inverse(x: &Vector1<T>) -> Result<Matrix1<T>, LieError> {
        check_tangent_finite(x)?;
        Ok(Matrix1::identity())
    }
}

impl<T: Real> FrobeniusMetric for GS<T> {
    #[inline]
    fn frobenius_weight(&self, _coordinate: usize) -> T {
        T::one()
    }
}

impl<T: Real> Factored for GS<T> {}

impl<T: Real> FixedLieGroup for GS<T> {
    const DIM: usize = 1;
    const MATRIX_SIZE: usize = 1;

    #[inline]
    fn identity() -> Self {
        GS { scale: T::one() }
    }
}
