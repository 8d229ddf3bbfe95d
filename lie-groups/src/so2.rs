//! SO(2), the rotations of the plane, stored as a unit complex number.

use crate::error::{check_finite, check_tangent_finite};
use crate::so3::{angle_of, series};
use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real};
use nalgebra::{Matrix1, Matrix2, Matrix2x1, Rotation2, UnitComplex, Vector1, Vector2};

/// A rotation of the plane, stored as `(cos theta, sin theta)`.
///
/// The tangent coordinate is the angle `theta`, with algebra element
/// `[[0, -theta], [theta, 0]]`. The group is commutative: the adjoint and both
/// Jacobians are the 1x1 identity. `log` returns the angle in `[-pi, pi]`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SO2};
/// use nalgebra::{Vector1, Vector2};
/// use std::f64::consts::FRAC_PI_2;
///
/// let r = SO2::exp(&Vector1::new(FRAC_PI_2));
/// assert_relative_eq!(r.act(&Vector2::x()), Vector2::y(), epsilon = 1e-15);
/// assert_relative_eq!(r.compose(&r).log()[0], std::f64::consts::PI, epsilon = 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SO2<T: Real = f64> {
    cos: T,
    sin: T,
}

/// # Construction and parts
impl<T: Real> SO2<T> {
    /// The rotation by `angle`, checked.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite angle.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// assert_eq!(SO2::from_angle(0.0)?.cos_sin(), (1.0, 0.0));
    /// assert!(SO2::from_angle(f64::NAN).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_angle(angle: T) -> Result<Self, LieError> {
        check_finite("SO(2) angle", angle)?;
        let (sin, cos) = angle.sin_and_cos();
        Ok(SO2 { cos, sin })
    }

    /// The rotation with this cosine and sine, checked: finite, and
    /// `|cos^2 + sin^2 - 1| <= T::ORTHONORMAL_TOLERANCE`. The accepted pair is
    /// normalized.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite entry, [`LieError::NotOrthonormal`]
    /// for a pair off the unit circle.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieError, SO2};
    /// assert!(SO2::from_cos_sin(0.6, 0.8).is_ok());
    /// assert!(matches!(SO2::from_cos_sin(1.0, 1.0), Err(LieError::NotOrthonormal { .. })));
    /// ```
    pub fn from_cos_sin(cos: T, sin: T) -> Result<Self, LieError> {
        check_finite("SO(2) cosine", cos)?;
        check_finite("SO(2) sine", sin)?;
        let error = unit_error(cos, sin);
        let within = error <= T::ORTHONORMAL_TOLERANCE; // false for NaN
        if !within {
            return Err(LieError::NotOrthonormal {
                error: error.as_f64(),
                tolerance: T::ORTHONORMAL_TOLERANCE.as_f64(),
            });
        }
        let norm = (cos * cos + sin * sin).sqrt();
        Ok(SO2 {
            cos: cos / norm,
            sin: sin / norm,
        })
    }

    /// The rotation with this cosine and sine, unchecked: the caller promises
    /// a unit pair.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// assert_eq!(SO2::from_cos_sin_unchecked(0.0, 1.0).cos_sin(), (0.0, 1.0));
    /// ```
    pub fn from_cos_sin_unchecked(cos: T, sin: T) -> Self {
        SO2 { cos, sin }
    }

    /// `(cos theta, sin theta)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO2};
    /// assert_eq!(SO2::<f64>::identity().cos_sin(), (1.0, 0.0));
    /// ```
    pub fn cos_sin(&self) -> (T, T) {
        (self.cos, self.sin)
    }

    /// The angle in `[-pi, pi]`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// approx::assert_relative_eq!(SO2::from_angle(-2.0)?.angle(), -2.0, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn angle(&self) -> T {
        let magnitude = angle_of(self.sin.abs(), self.cos);
        if self.sin < T::zero() {
            -magnitude
        } else {
            magnitude
        }
    }

    /// The 2x2 rotation matrix.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO2};
    /// assert_eq!(SO2::<f64>::identity().rotation_matrix(), nalgebra::Matrix2::identity());
    /// ```
    pub fn rotation_matrix(&self) -> Matrix2<T> {
        Matrix2::new(self.cos, -self.sin, self.sin, self.cos)
    }

    /// The rotation as nalgebra's `UnitComplex`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// let r = SO2::from_angle(0.3)?;
    /// approx::assert_relative_eq!(r.to_unit_complex().angle(), 0.3, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn to_unit_complex(&self) -> UnitComplex<T> {
        UnitComplex::from_cos_sin_unchecked(self.cos, self.sin)
    }

    /// The rotation of nalgebra's `UnitComplex` (already unit: no check
    /// beyond finiteness is needed).
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite entry.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// let r = SO2::from_unit_complex(&nalgebra::UnitComplex::new(0.3))?;
    /// approx::assert_relative_eq!(r.angle(), 0.3, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_unit_complex(rotation: &UnitComplex<T>) -> Result<Self, LieError> {
        Self::from_cos_sin(rotation.cos_angle(), rotation.sin_angle())
    }

    /// The rotation as nalgebra's `Rotation2`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// let r = SO2::from_angle(0.3)?;
    /// assert_eq!(*r.to_rotation2().matrix(), r.rotation_matrix());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn to_rotation2(&self) -> Rotation2<T> {
        Rotation2::from_matrix_unchecked(self.rotation_matrix())
    }

    /// The rotation of nalgebra's `Rotation2`, checked as
    /// [`SO2::from_cos_sin`] (and for the matrix being a rotation).
    ///
    /// # Errors
    /// As [`SO2::from_cos_sin`]; [`LieError::NotOrthonormal`] when the matrix
    /// is not of the form `[[c, -s], [s, c]]`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO2;
    /// let r = SO2::from_rotation2(&nalgebra::Rotation2::new(-1.0))?;
    /// approx::assert_relative_eq!(r.angle(), -1.0, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_rotation2(rotation: &Rotation2<T>) -> Result<Self, LieError> {
        let m = rotation.matrix();
        for &entry in m.iter() {
            check_finite("rotation matrix entry", entry)?;
        }
        let error = (m.transpose() * m - Matrix2::identity()).norm();
        let within = error <= T::ORTHONORMAL_TOLERANCE; // false for NaN
        if !within || m.determinant() <= T::zero() {
            return Err(LieError::NotOrthonormal {
                error: error.as_f64(),
                tolerance: T::ORTHONORMAL_TOLERANCE.as_f64(),
            });
        }
        let half = T::constant(0.5);
        Self::from_cos_sin(
            (m[(0, 0)] + m[(1, 1)]) * half,
            (m[(1, 0)] - m[(0, 1)]) * half,
        )
    }

    /// Rotates a vector (the linear part of every group acting through SO(2)).
    #[inline]
    pub(crate) fn rotate(&self, p: &Vector2<T>) -> Vector2<T> {
        Vector2::new(
            self.cos * p[0] - self.sin * p[1],
            self.sin * p[0] + self.cos * p[1],
        )
    }
}

impl<T: Real> LieGroup for SO2<T> {
    type Scalar = T;
    type Tangent = Vector1<T>;
    type Matrix = Matrix2<T>;
    type Jacobian = Matrix1<T>;
    type Point = Vector2<T>;
    type ActElementJacobian = Matrix2x1<T>;
    type ActPointJacobian = Matrix2<T>;

    #[inline]
    fn dim(&self) -> usize {
        1
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        SO2 {
            cos: self.cos * other.cos - self.sin * other.sin,
            sin: self.sin * other.cos + self.cos * other.sin,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        SO2 {
            cos: self.cos,
            sin: -self.sin,
        }
    }

    #[inline]
    fn exp(x: &Vector1<T>) -> Self {
        let (sin, cos) = x[0].sin_and_cos();
        SO2 { cos, sin }
    }

    /// `atan2(sin, cos)`, in `[-pi, pi]`.
    #[inline]
    fn log(&self) -> Vector1<T> {
        Vector1::new(self.angle())
    }

    #[inline]
    fn hat(x: &Vector1<T>) -> Matrix2<T> {
        Matrix2::new(T::zero(), -x[0], x[0], T::zero())
    }

    #[inline]
    fn vee(m: &Matrix2<T>) -> Vector1<T> {
        Vector1::new((m[(1, 0)] - m[(0, 1)]) * T::constant(0.5))
    }

    #[inline]
    fn matrix(&self) -> Matrix2<T> {
        self.rotation_matrix()
    }

    #[inline]
    fn act(&self, point: &Vector2<T>) -> Vector2<T> {
        self.rotate(point)
    }

    /// `(q, [1]x q, R)` with `q = R p`: `R exp(t) p = q + t [1]x q` to first
    /// order (planar rotations commute).
    #[inline]
    fn act_with_jacobians(&self, point: &Vector2<T>) -> (Vector2<T>, Matrix2x1<T>, Matrix2<T>) {
        let q = self.rotate(point);
        (q, Matrix2x1::new(-q[1], q[0]), self.rotation_matrix())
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
        check_finite("SO(2) cosine", self.cos)?;
        check_finite("SO(2) sine", self.sin)?;
        let error = unit_error(self.cos, self.sin);
        if error > T::ORTHONORMAL_TOLERANCE {
            return Err(LieError::NotOrthonormal {
                error: error.as_f64(),
                tolerance: T::ORTHONORMAL_TOLERANCE.as_f64(),
            });
        }
        Ok(())
    }
}

impl<T: Real> ClosedForms for SO2<T> {
    fn right_jacobian_inverse(x: &Vector1<T>) -> Result<Matrix1<T>, LieError> {
        check_tangent_finite(x)?;
        Ok(Matrix1::identity())
    }
}

impl<T: Real> FrobeniusMetric for SO2<T> {
    #[inline]
    fn frobenius_weight(&self, _coordinate: usize) -> T {
        T::constant(2.0)
    }
}

impl<T: Real> Factored for SO2<T> {
    fn log_margin(&self) -> Option<(usize, T)> {
        Some((0, T::pi() - self.angle().abs()))
    }
}

impl<T: Real> FixedLieGroup for SO2<T> {
    const DIM: usize = 1;
    const MATRIX_SIZE: usize = 2;

    #[inline]
    fn identity() -> Self {
        SO2 {
            cos: T::one(),
            sin: T::zero(),
        }
    }
}

/// `|R^T R - I|_F = sqrt(2) |cos^2 + sin^2 - 1|`, the measure `SO3` uses.
fn unit_error<T: Real>(cos: T, sin: T) -> T {
    (cos * cos + sin * sin - T::one()).abs() * T::constant(std::f64::consts::SQRT_2)
}

/// The coefficients of `V(theta) = a I + b [1]x = integral_0^1 R(s theta) ds`:
/// `a = sin(theta)/theta`, `b = (1 - cos theta)/theta`, from the half angle
/// (`V = sin(h)/h R(h)`, `h = theta/2`), with their series below
/// `T::SMALL_ANGLE`.
#[inline]
pub(crate) fn v_coefficients<T: Real>(theta: T) -> (T, T) {
    let half = theta * T::constant(0.5);
    let (sin_half, cos_half) = half.sin_and_cos();
    let sinc_half = if theta.abs() < T::SMALL_ANGLE {
        series(half * half, &[1.0, -1.0 / 6.0, 1.0 / 120.0])
    } else {
        sin_half / half
    };
    (sinc_half * cos_half, sinc_half * sin_half)
}
