//! [`ClosedForms`]: the derived operations a group may give in closed form.

use crate::error::check_tangent_finite;
use crate::{LieError, LieGroup, Real, SquareMatrix};

/// Operations derived from the core [`LieGroup`] that a group may replace by
/// a closed form, where one is measurably faster or more exact than the
/// generic derivation (Rust has no specialization, so the replaceable ones
/// live here rather than in the blanket [`LieGroupExt`](crate::LieGroupExt)).
///
/// Every method has the generic derivation as its default: for a group of
/// one's own, `impl ClosedForms for MyGroup {}` is complete. The groups of
/// this crate replace them as follows:
///
/// | method | generic derivation | replaced by |
/// |---|---|---|
/// | `right_jacobian_inverse` | the matrix inverse of `J_r(x)` | closed forms (SO(3), the rigid motions, G_A, G_S); block by block (products, powers) |
/// | `exp_with_jacobian` | `exp(x)` and `J_r(x)` apart | one evaluation of the shared sines (SO(3), SE(3), G_A) |
/// | `compose_log` | `log(a b)` through the product | factor by factor, without the product (powers) |
/// | `try_exp` | finite check, `exp`, `validate` | the length checked and the failing factor named (powers) |
/// | `validate_computed` | `validate` | the range checks only (SO(3), and every group holding it, skips orthogonality) |
///
/// # Laws
///
/// Each method agrees with its generic derivation up to rounding:
///
/// 1. `right_jacobian_inverse(x) J_r(x) = I` wherever it is `Ok`, and it is
///    `Err` for non-finite `x`;
/// 2. `exp_with_jacobian(x) = (exp(x), J_r(x))`;
/// 3. `a.compose_log(b) = log(a b)`;
/// 4. `try_exp(x) = Ok(exp(x))` for finite `x` whose exponential is in
///    range, and an `Err` for a non-finite `x`;
/// 5. `validate_computed` accepts every element `validate` accepts.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{ClosedForms, LieGroup, SO3};
/// use nalgebra::{Matrix3, Vector3};
///
/// let w = Vector3::new(0.5, -1.0, 2.0);
/// let (r, j) = SO3::exp_with_jacobian(&w);
/// assert_eq!(r, SO3::exp(&w));
/// assert_relative_eq!(SO3::right_jacobian_inverse(&w)? * j, Matrix3::identity(), epsilon = 1e-14);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub trait ClosedForms: LieGroup {
    /// The inverse of the right Jacobian.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{ClosedForms, GT, LieGroup};
    /// let x = nalgebra::Vector6::new(0.1, 0.2, 0.3, 0.4, 0.5, 0.6);
    /// let product = GT::right_jacobian_inverse(&x)? * GT::right_jacobian(&x);
    /// assert_relative_eq!(product, nalgebra::Matrix6::identity(), epsilon = 1e-14);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite coordinate of `x`;
    /// [`LieError::SingularJacobian`] where `J_r(x)` is not invertible (SO(3)
    /// at angles that are nonzero multiples of 2 pi).
    fn right_jacobian_inverse(x: &Self::Tangent) -> Result<Self::Jacobian, LieError> {
        check_tangent_finite(x)?;
        invert_jacobian(Self::right_jacobian(x), "right")
    }

    /// `exp(x)` with its Jacobian `J_r(x)`; groups override it to share the
    /// work of the two.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{ClosedForms, LieGroup, SO3};
    /// let w = nalgebra::Vector3::new(0.5, -1.0, 2.0);
    /// let (r, j) = SO3::exp_with_jacobian(&w);
    /// assert_eq!(r, SO3::exp(&w));
    /// approx::assert_relative_eq!(j, SO3::right_jacobian(&w), epsilon = 1e-15);
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::exp`].
    fn exp_with_jacobian(x: &Self::Tangent) -> (Self, Self::Jacobian) {
        (Self::exp(x), Self::right_jacobian(x))
    }

    /// `log(self other)` in one pass: the same as `self.compose(other).log()`,
    /// but power groups compute it factor by factor without building the
    /// product (statistics call it once per sample and iteration).
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{ClosedForms, GT, LieGroup, Power};
    /// let x = nalgebra::DVector::from_fn(12, |i, _| 0.01 * i as f64);
    /// let (a, b) = (Power::<GT>::exp(&x), Power::<GT>::exp(&(x.clone() * -0.5)));
    /// assert_eq!(a.compose_log(&b), a.compose(&b).log());
    /// ```
    fn compose_log(&self, other: &Self) -> Self::Tangent {
        self.compose(other).log()
    }

    /// The exponential map, checked: the tangent must be finite and its
    /// exponential a valid element.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite coordinate or an overflowing
    /// result, [`LieError::NotPositive`] for an underflowing one (e.g. `e^v`
    /// rounding to 0 in G_A), [`LieError::DimensionMismatch`] when `x` fits no
    /// element of a runtime-sized group.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{ClosedForms, GA, LieError};
    /// use nalgebra::Vector2;
    /// assert!(matches!(GA::try_exp(&Vector2::new(0.0, 1000.0)), Err(LieError::NonFinite { .. })));
    /// assert!(GA::try_exp(&Vector2::new(0.0, 1.0)).is_ok());
    /// ```
    fn try_exp(x: &Self::Tangent) -> Result<Self, LieError> {
        check_tangent_finite(x)?;
        let element = Self::exp(x);
        element.validate()?;
        Ok(element)
    }

    /// [`LieGroup::validate`] of an element this group's own closed forms
    /// computed (`exp`, `compose` of valid elements), whose structure holds
    /// by construction (up to rounding), so that only the floating-point
    /// range can fail: non-finite entries, and a `V` or scale that
    /// underflowed to 0. By default all of `validate`; SO(3) (and every
    /// product, power, rigid motion and similarity holding it) skips the
    /// orthogonality test.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{ClosedForms, LieGroup, SO3};
    /// let skewed = SO3::from_matrix_unchecked(nalgebra::Matrix3::identity() * 2.0);
    /// assert!(skewed.validate().is_err()); // not a rotation
    /// assert!(skewed.validate_computed().is_ok()); // but finite
    /// let overflowed = SO3::from_matrix_unchecked(nalgebra::Matrix3::identity() * f64::INFINITY);
    /// assert!(overflowed.validate_computed().is_err());
    /// ```
    ///
    /// # Errors
    /// [`LieError`] naming the first part out of range.
    fn validate_computed(&self) -> Result<(), LieError> {
        self.validate()
    }
}

/// The matrix inverse of a Jacobian, refused where it is singular or its
/// inverse is not finite.
pub(crate) fn invert_jacobian<J: SquareMatrix<T>, T: Real>(
    jacobian: J,
    which: &'static str,
) -> Result<J, LieError> {
    let inverse = jacobian
        .try_inverse()
        .ok_or(LieError::SingularJacobian { which })?;
    let n = inverse.size();
    let finite = (0..n).all(|i| (0..n).all(|j| inverse.entry(i, j).is_finite()));
    if finite {
        Ok(inverse)
    } else {
        Err(LieError::SingularJacobian { which })
    }
}
