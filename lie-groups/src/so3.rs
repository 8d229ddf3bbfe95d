//! SO(3), the rotations of R^3, stored as rotation matrices.

use crate::error::{check_finite, check_tangent_finite};
use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real};
use nalgebra::{Matrix3, Vector3};
use std::ops::{Add, Mul, Sub};

/// A rotation of R^3: an orthonormal 3x3 matrix with determinant +1.
///
/// Tangent coordinates are the rotation vector `w = theta n` (axis `n`,
/// angle `theta`), with algebra element the skew matrix `[w]_x`. `exp` is
/// Rodrigues' formula and `log` its atan2-based inverse, accurate to a few ulps
/// at every angle (see `docs/math.md`).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SO3};
/// use nalgebra::Vector3;
/// use std::f64::consts::FRAC_PI_2;
///
/// let r = SO3::exp(&Vector3::new(0.0, 0.0, FRAC_PI_2));
/// assert_relative_eq!(r.act(&Vector3::x()), Vector3::y(), epsilon = 1e-15);
/// assert_relative_eq!(r.log(), Vector3::new(0.0, 0.0, FRAC_PI_2), epsilon = 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SO3<T: Real = f64> {
    matrix: Matrix3<T>,
}

/// # Construction
impl<T: Real> SO3<T> {
    /// The rotation with this matrix, checked: finite entries, orthonormal to
    /// `T::ORTHONORMAL_TOLERANCE` in `|R^T R - I|_F`, and determinant +1. The
    /// accepted matrix is projected onto the nearest rotation.
    ///
    /// # Errors
    /// [`LieError::NonFinite`], [`LieError::NotOrthonormal`] or
    /// [`LieError::NotProperRotation`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieError, SO3};
    /// use nalgebra::Matrix3;
    /// assert!(SO3::from_matrix(Matrix3::<f64>::identity()).is_ok());
    /// let reflection = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
    /// assert!(matches!(SO3::from_matrix(reflection), Err(LieError::NotProperRotation { .. })));
    /// ```
    pub fn from_matrix(matrix: Matrix3<T>) -> Result<Self, LieError> {
        Self::from_matrix_with_tolerance(matrix, T::ORTHONORMAL_TOLERANCE)
    }

    /// As [`SO3::from_matrix`], with an explicit tolerance on `|R^T R - I|_F`.
    ///
    /// # Errors
    /// As [`SO3::from_matrix`]; [`LieError::NonFinite`] for a non-finite
    /// tolerance.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO3;
    /// use nalgebra::Matrix3;
    /// let noisy = Matrix3::identity() * 1.001;
    /// assert!(SO3::from_matrix(noisy).is_err());
    /// let r = SO3::from_matrix_with_tolerance(noisy, 1e-2).unwrap();
    /// assert!(r.orthogonality_error() < 1e-14);
    /// ```
    pub fn from_matrix_with_tolerance(matrix: Matrix3<T>, tolerance: T) -> Result<Self, LieError> {
        check_finite("orthonormality tolerance", tolerance)?;
        for &entry in matrix.iter() {
            check_finite("rotation matrix entry", entry)?;
        }
        let error = orthogonality_error(&matrix);
        let within = error <= tolerance; // false for NaN, too
        if !within {
            return Err(LieError::NotOrthonormal {
                error: error.as_f64(),
                tolerance: tolerance.as_f64(),
            });
        }
        let determinant = matrix.determinant();
        if determinant <= T::zero() {
            return Err(LieError::NotProperRotation {
                determinant: determinant.as_f64(),
            });
        }
        Ok(SO3 { matrix }.renormalized())
    }

    /// The rotation with this matrix, unchecked: the caller promises a rotation.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO3;
    /// use nalgebra::Matrix3;
    /// let r = SO3::from_matrix_unchecked(Matrix3::<f64>::identity());
    /// assert_eq!(*r.as_matrix(), Matrix3::identity());
    /// ```
    pub fn from_matrix_unchecked(matrix: Matrix3<T>) -> Self {
        SO3 { matrix }
    }

    /// The rotation by `angle` about `axis` (normalized here), checked.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for non-finite input, [`LieError::NotPositive`]
    /// for a zero axis.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::SO3;
    /// use nalgebra::Vector3;
    /// let r = SO3::from_axis_angle(&Vector3::new(0.0, 0.0, 2.0), 0.25).unwrap();
    /// assert_relative_eq!(r.angle(), 0.25, epsilon = 1e-15);
    /// ```
    pub fn from_axis_angle(axis: &Vector3<T>, angle: T) -> Result<Self, LieError> {
        for &c in axis.iter() {
            check_finite("rotation axis coordinate", c)?;
        }
        check_finite("rotation angle", angle)?;
        let length = scaled_norm(axis);
        crate::error::check_positive("rotation axis length", length)?;
        Ok(Self::exp(&(axis * (angle / length))))
    }
}

/// # Properties and repair
impl<T: Real> SO3<T> {
    /// The rotation matrix.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO3};
    /// assert_eq!(*SO3::<f64>::identity().as_matrix(), nalgebra::Matrix3::identity());
    /// ```
    pub fn as_matrix(&self) -> &Matrix3<T> {
        &self.matrix
    }

    /// The rotation angle in `[0, pi]`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// use nalgebra::Vector3;
    /// assert_relative_eq!(SO3::exp(&Vector3::new(0.3, 0.0, 0.4)).angle(), 0.5, epsilon = 1e-15);
    /// ```
    pub fn angle(&self) -> T {
        let (sine_axis, cosine) = sine_axis_and_cosine(&self.matrix);
        angle_of(scaled_norm(&sine_axis), cosine)
    }

    /// `|R^T R - I|_F`, the drift of the matrix away from orthonormality.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SO3};
    /// assert_eq!(SO3::<f64>::identity().orthogonality_error(), 0.0);
    /// ```
    pub fn orthogonality_error(&self) -> T {
        orthogonality_error(&self.matrix)
    }

    /// The nearest rotation (the orthonormal polar factor), by Newton's
    /// iteration `R <- (R + R^-T) / 2`, which converges quadratically for the
    /// small drift that long products accumulate.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO3;
    /// use nalgebra::Matrix3;
    /// let drifted = SO3::from_matrix_unchecked(Matrix3::<f64>::identity() * (1.0 + 1e-8));
    /// assert!(drifted.renormalized().orthogonality_error() < 1e-15);
    /// ```
    #[must_use]
    pub fn renormalized(&self) -> Self {
        let mut matrix = self.matrix;
        let target = T::EPSILON * T::constant(8.0);
        for _ in 0..8 {
            if orthogonality_error(&matrix) <= target {
                break;
            }
            match matrix.try_inverse() {
                Some(inverse) => matrix = (matrix + inverse.transpose()) * T::constant(0.5),
                None => break,
            }
        }
        SO3 { matrix }
    }

    /// Renormalizes in place when the drift exceeds `T::RENORMALIZE_DRIFT`;
    /// returns whether it did.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO3;
    /// use nalgebra::Matrix3;
    /// let mut r = SO3::from_matrix_unchecked(Matrix3::<f64>::identity() * (1.0 + 1e-9));
    /// assert!(r.renormalize_if_drifted());
    /// assert!(!r.renormalize_if_drifted());
    /// ```
    pub fn renormalize_if_drifted(&mut self) -> bool {
        if self.orthogonality_error() > T::RENORMALIZE_DRIFT {
            *self = self.renormalized();
            true
        } else {
            false
        }
    }
}

/// # The Jacobians' closed forms
impl<T: Real> SO3<T> {
    /// `J_r(w) = I - alpha [w]x + beta [w]x^2` and `J_l` with `+alpha`, where
    /// `alpha = (1 - cos t)/t^2`, `beta = (t - sin t)/t^3`.
    pub(crate) fn jacobian(w: &Vector3<T>, sign: T) -> Matrix3<T> {
        let theta = w.norm();
        let alpha = one_minus_cos_over_square(theta);
        let beta = theta_minus_sin_over_cube(theta);
        let skew = w.cross_matrix();
        Matrix3::identity() + skew * (alpha * sign) + skew * skew * beta
    }

    /// `J_r^-1(w) = I + [w]x / 2 + gamma [w]x^2` (`-` for `J_l^-1`), with
    /// `gamma = 1/t^2 - cos(t/2) / (2 t sin(t/2))`; an error where
    /// `|gamma| t^2 > 1/sqrt(eps)` (within about `2 pi sqrt(eps)` of a nonzero
    /// multiple of `2 pi`).
    pub(crate) fn jacobian_inverse(
        w: &Vector3<T>,
        sign: T,
        which: &'static str,
    ) -> Result<Matrix3<T>, LieError> {
        check_tangent_finite(w)?;
        let theta2 = w.norm_squared();
        let theta = theta2.sqrt();
        let gamma = inverse_jacobian_gamma(theta);
        // Near nonzero multiples of 2 pi, J is singular: refuse once |J^-1|
        // would exceed 1/sqrt(eps), where its entries carry no correct digits.
        let invertible = gamma.abs() * theta2 <= T::one() / T::EPSILON.sqrt(); // false for NaN
        if !invertible {
            return Err(LieError::SingularJacobian { which });
        }
        let skew = w.cross_matrix();
        Ok(Matrix3::identity() + skew * (T::constant(0.5) * sign) + skew * skew * gamma)
    }
}

/// # Rodrigues' formula with the left-Jacobian coefficients
impl<T: Real> SO3<T> {
    /// `exp(w)` with `alpha = (1 - cos t)/t^2` and `beta = (t - sin t)/t^3`, the
    /// coefficients of `J_l(w) = I + alpha [w]x + beta [w]x^2` (which maps a
    /// rigid motion's `rho` to its translation), from the same sines.
    #[inline]
    pub(crate) fn exp_with_coefficients(w: &Vector3<T>) -> (Self, T, T) {
        let theta2 = w.norm_squared();
        let one = T::one();
        if theta2 < T::SMALL_ANGLE * T::SMALL_ANGLE {
            // R = I + a [w]x + b (w w^T - t^2 I), a = sin t / t, b = (1 - cos t)/t^2.
            let a = one - theta2 / T::constant(6.0) + theta2 * theta2 / T::constant(120.0);
            let b = T::constant(0.5) - theta2 / T::constant(24.0)
                + theta2 * theta2 / T::constant(720.0);
            let beta = T::constant(1.0 / 6.0) - theta2 / T::constant(120.0)
                + theta2 * theta2 / T::constant(5040.0);
            let rotation = SO3 {
                matrix: rodrigues(w, a, b, one - b * theta2),
            };
            return (rotation, b, beta);
        }
        let theta = if theta2.is_finite() {
            theta2.sqrt()
        } else {
            scaled_norm(w)
        };
        let axis = w * (one / theta);
        let (sin_half, cos_half) = (theta * T::constant(0.5)).sin_and_cos();
        let sine = T::constant(2.0) * sin_half * cos_half;
        let one_minus_cosine = T::constant(2.0) * sin_half * sin_half;
        let rotation = SO3 {
            matrix: rodrigues(&axis, sine, one_minus_cosine, one - one_minus_cosine),
        };
        let beta = if theta < T::JACOBIAN_SERIES_ANGLE {
            theta_minus_sin_over_cube(theta)
        } else {
            (theta - sine) / (theta2 * theta)
        };
        (rotation, one_minus_cosine / theta2, beta)
    }

    /// The logarithm with the half angle `h = theta/2` and
    /// `(c, s) = k (cos h, sin h)`, `k > 0`: the rotation's unit quaternion
    /// scaled by `k` (the rigid groups' logs take `J_l^-1`'s coefficient from
    /// it, `gamma = (1 - h cot h)/(4 h^2)` with `cot h = c/s`).
    ///
    /// Shepperd's largest pivot: of `1 + tr R = 4 q_w^2` and
    /// `1 + 2 R_ii - tr R = 4 q_i^2`, the largest (at least 1) picks the row
    /// of `4 q_p q`, read off `R` without a square root, e.g.
    /// `4 q_w q = (1 + tr R, R_21 - R_12, R_02 - R_20, R_10 - R_01)`. With
    /// `c >= 0` (the sign flipped otherwise), `h = atan2(s, c)` by one `atan`
    /// of a ratio in `[0, 1]` ([`atan_of_ratio`]), and `w = v (2h / s)`, `v`
    /// the vector part and `s = |v|`; `2h / s = (2/c)(1 - r^2/3 + r^4/5)` with
    /// `r = s/c = tan h` below `r = SMALL_ANGLE / 2`.
    #[inline]
    pub(crate) fn log_with_half_angle(&self) -> (Vector3<T>, (T, T, T)) {
        let m = &self.matrix;
        let one = T::one();
        let (m00, m11, m22) = (m[(0, 0)], m[(1, 1)], m[(2, 2)]);
        let trace = m00 + m11 + m22;
        let skew = Vector3::new(
            m[(2, 1)] - m[(1, 2)],
            m[(0, 2)] - m[(2, 0)],
            m[(1, 0)] - m[(0, 1)],
        );
        let (c, v) = if trace >= m00 && trace >= m11 && trace >= m22 {
            (one + trace, skew)
        } else {
            let (s01, s02, s12) = (
                m[(0, 1)] + m[(1, 0)],
                m[(0, 2)] + m[(2, 0)],
                m[(1, 2)] + m[(2, 1)],
            );
            let (c, v) = if m00 >= m11 && m00 >= m22 {
                (skew[0], Vector3::new(one + m00 - m11 - m22, s01, s02))
            } else if m11 >= m22 {
                (skew[1], Vector3::new(s01, one + m11 - m00 - m22, s12))
            } else {
                (skew[2], Vector3::new(s02, s12, one + m22 - m00 - m11))
            };
            // q and -q are the same rotation: the one with q_w >= 0 has
            // theta <= pi (at exactly pi, c = 0 keeps the pivot positive).
            if c < T::zero() { (-c, -v) } else { (c, v) }
        };
        let s2 = v.norm_squared();
        let small = T::SMALL_ANGLE * T::constant(0.5);
        if s2 < small * small * (c * c) {
            // 2 atan(r)/(r c), r = s/c below SMALL_ANGLE/2: the first omitted
            // term, r^6/7, is below 3e-21 (f64) and 3e-15 (f32).
            let inverse = one / c;
            let r2 = s2 * (inverse * inverse);
            let factor =
                (inverse + inverse) * (one - r2 / T::constant(3.0) + r2 * r2 / T::constant(5.0));
            let s = s2.sqrt();
            return (v * factor, (s * factor * T::constant(0.5), c, s));
        }
        let s = s2.sqrt();
        let half_angle = if c >= s {
            atan_of_ratio(s, c)
        } else {
            T::frac_pi_2() - atan_of_ratio(c, s)
        };
        (v * ((half_angle + half_angle) / s), (half_angle, c, s))
    }

    /// The rotation as nalgebra's `Rotation3`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// let r = SO3::exp(&nalgebra::Vector3::new(0.1, 0.2, 0.3));
    /// assert_eq!(r.to_rotation3().matrix(), r.as_matrix());
    /// ```
    pub fn to_rotation3(&self) -> nalgebra::Rotation3<T> {
        nalgebra::Rotation3::from_matrix_unchecked(self.matrix)
    }

    /// The rotation of nalgebra's `Rotation3`, checked as [`SO3::from_matrix`].
    ///
    /// # Errors
    /// As [`SO3::from_matrix`].
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// let r = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::new(0.1, 0.2, 0.3));
    /// assert_relative_eq!(SO3::from_rotation3(&r)?.log(), r.scaled_axis(), epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_rotation3(rotation: &nalgebra::Rotation3<T>) -> Result<Self, LieError> {
        Self::from_matrix(*rotation.matrix())
    }

    /// The rotation as nalgebra's `UnitQuaternion`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// let w = nalgebra::Vector3::new(0.1, 0.2, 0.3);
    /// assert_relative_eq!(SO3::exp(&w).to_unit_quaternion().scaled_axis(), w, epsilon = 1e-15);
    /// ```
    pub fn to_unit_quaternion(&self) -> nalgebra::UnitQuaternion<T> {
        nalgebra::UnitQuaternion::from_rotation_matrix(&self.to_rotation3())
    }

    /// The rotation of nalgebra's `UnitQuaternion`, checked for finite
    /// entries (the quaternion is renormalized, so any nonzero one works).
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite entry, [`LieError::NotPositive`]
    /// for a zero quaternion.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// let q = nalgebra::UnitQuaternion::from_scaled_axis(nalgebra::Vector3::new(0.1, 0.2, 0.3));
    /// assert_relative_eq!(SO3::from_unit_quaternion(&q)?.log(), q.scaled_axis(), epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_unit_quaternion(rotation: &nalgebra::UnitQuaternion<T>) -> Result<Self, LieError> {
        for &c in rotation.coords.iter() {
            check_finite("quaternion coordinate", c)?;
        }
        let norm = rotation.coords.norm();
        crate::error::check_positive("quaternion norm", norm)?;
        let q = nalgebra::UnitQuaternion::new_unchecked(nalgebra::Quaternion::from(
            rotation.coords / norm,
        ));
        Ok(SO3 {
            matrix: *q.to_rotation_matrix().matrix(),
        })
    }
}

impl<T: Real> LieGroup for SO3<T> {
    type Scalar = T;
    type Tangent = Vector3<T>;
    type Matrix = Matrix3<T>;
    type Jacobian = Matrix3<T>;
    type Point = Vector3<T>;
    type ActElementJacobian = Matrix3<T>;
    type ActPointJacobian = Matrix3<T>;

    #[inline]
    fn dim(&self) -> usize {
        3
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        SO3 {
            matrix: self.matrix * other.matrix,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        SO3 {
            matrix: self.matrix.transpose(),
        }
    }

    /// Rodrigues' formula `R = I + sin t [n]x + (1 - cos t) [n]x^2` with the
    /// half-angle form `1 - cos t = 2 sin^2(t/2)` (no cancellation), and its
    /// Taylor series below `T::SMALL_ANGLE`.
    #[inline]
    fn exp(w: &Vector3<T>) -> Self {
        // The coefficients are dead code here, removed once inlined.
        Self::exp_with_coefficients(w).0
    }

    /// By the rotation's quaternion: Shepperd's largest pivot gives a
    /// multiple `(c, v)` of it without a square root, `theta/2 = atan2(|v|, c)`
    /// and `w = v (theta / |v|)`. At exactly `pi` the axis has its pivot
    /// coordinate, the largest in magnitude, positive.
    #[inline]
    fn log(&self) -> Vector3<T> {
        self.log_with_half_angle().0
    }

    #[inline]
    fn hat(w: &Vector3<T>) -> Matrix3<T> {
        w.cross_matrix()
    }

    #[inline]
    fn vee(m: &Matrix3<T>) -> Vector3<T> {
        skew_part(m)
    }

    #[inline]
    fn matrix(&self) -> Matrix3<T> {
        self.matrix
    }

    #[inline]
    fn act(&self, point: &Vector3<T>) -> Vector3<T> {
        self.matrix * point
    }

    /// `(R p, -R [p]x, R)`: `R exp(t) p = R p + R (t x p)` to first order.
    #[inline]
    fn act_with_jacobians(&self, point: &Vector3<T>) -> (Vector3<T>, Matrix3<T>, Matrix3<T>) {
        (
            self.matrix * point,
            -(self.matrix * point.cross_matrix()),
            self.matrix,
        )
    }

    fn right_jacobian(w: &Vector3<T>) -> Matrix3<T> {
        Self::jacobian(w, -T::one())
    }

    #[inline]
    fn adjoint(&self) -> Matrix3<T> {
        self.matrix
    }

    fn validate(&self) -> Result<(), LieError> {
        self.validate_computed()?;
        let error = self.orthogonality_error();
        if error > T::ORTHONORMAL_TOLERANCE {
            return Err(LieError::NotOrthonormal {
                error: error.as_f64(),
                tolerance: T::ORTHONORMAL_TOLERANCE.as_f64(),
            });
        }
        Ok(())
    }
}

impl<T: Real> ClosedForms for SO3<T> {
    /// Rodrigues' formula and `J_r` from one `sin_and_cos` of the half
    /// angle: `alpha = (1 - cos t)/t^2` and `beta = (t - sin t)/t^3` reuse
    /// exp's `sin t` and `1 - cos t` above `T::JACOBIAN_SERIES_ANGLE`; below,
    /// the two series paths as in `exp` and `right_jacobian`.
    #[inline]
    fn exp_with_jacobian(w: &Vector3<T>) -> (Self, Matrix3<T>) {
        let theta2 = w.norm_squared();
        let series_angle = T::JACOBIAN_SERIES_ANGLE;
        if theta2 < series_angle * series_angle || !theta2.is_finite() {
            return (Self::exp(w), Self::right_jacobian(w));
        }
        let one = T::one();
        let theta = theta2.sqrt();
        let (sin_half, cos_half) = (theta * T::constant(0.5)).sin_and_cos();
        let sine = T::constant(2.0) * sin_half * cos_half;
        let one_minus_cosine = T::constant(2.0) * sin_half * sin_half;
        let axis = w * (one / theta);
        let rotation = SO3 {
            matrix: rodrigues(&axis, sine, one_minus_cosine, one - one_minus_cosine),
        };
        let alpha = one_minus_cosine / theta2;
        let beta = (theta - sine) / (theta2 * theta);
        let skew = w.cross_matrix();
        let jacobian = Matrix3::identity() - skew * alpha + skew * skew * beta;
        (rotation, jacobian)
    }

    fn right_jacobian_inverse(w: &Vector3<T>) -> Result<Matrix3<T>, LieError> {
        Self::jacobian_inverse(w, T::one(), "right")
    }

    /// The entries' finiteness only.
    fn validate_computed(&self) -> Result<(), LieError> {
        for &entry in self.matrix.iter() {
            check_finite("rotation matrix entry", entry)?;
        }
        Ok(())
    }
}

impl<T: Real> FrobeniusMetric for SO3<T> {
    #[inline]
    fn frobenius_weight(&self, _coordinate: usize) -> T {
        T::constant(2.0)
    }
}

impl<T: Real> Factored for SO3<T> {
    fn log_margin(&self) -> Option<(usize, T)> {
        Some((0, T::pi() - self.angle()))
    }
}

impl<T: Real> FixedLieGroup for SO3<T> {
    const DIM: usize = 3;
    const MATRIX_SIZE: usize = 3;

    #[inline]
    fn identity() -> Self {
        SO3 {
            matrix: Matrix3::identity(),
        }
    }
}

/// `atan2(sine, cosine)` for `sine >= 0`, by one `atan` of a ratio in
/// `[-1, 1]` per octant (each within an ulp or two; glibc's `atan2` costs 1.6x
/// as much). Cosine and sine need not be normalized.
#[inline]
pub(crate) fn angle_of<T: Real>(sine: T, cosine: T) -> T {
    if cosine >= sine {
        (sine / cosine).atan()
    } else if cosine >= -sine {
        T::frac_pi_2() - (cosine / sine).atan()
    } else {
        T::pi() + (sine / cosine).atan()
    }
}

/// `atan(y / x)` for `0 <= y <= x`, `x > 0`, within about an ulp: fdlibm's
/// `atan` (`s_atan.c`), its reduction of the ratio to `|t| < 7/16` about 0,
/// 1/2 or 1 and its degree-11 odd polynomial, with the reduced argument
/// formed from `y` and `x` directly (`(2y - x)/(2x + y)`, `(y - x)/(y + x)`,
/// exact numerators by Sterbenz's lemma), so that one division serves the
/// ratio and the reduction: the batch kernels' `atan_of_ratio` without fused
/// multiply-adds. About 30 instructions where glibc's `atan` (correctly
/// rounded, with its rounding-mode save and restore) costs 58 and the ratio's
/// division. NaN for NaN input.
#[inline]
pub(crate) fn atan_of_ratio<T: Real>(y: T, x: T) -> T {
    use crate::batch::elementary::{ATAN_EVEN, ATAN_HALF, ATAN_ODD, ATAN_ONE};
    let c = T::constant;
    let (t, (base_hi, base_lo)) = if y < x * c(7.0 / 16.0) {
        (y / x, (0.0, 0.0))
    } else if y < x * c(11.0 / 16.0) {
        (((y + y) - x) / ((x + x) + y), ATAN_HALF)
    } else {
        ((y - x) / (y + x), ATAN_ONE)
    };
    let z = t * t;
    let w = z * z;
    let horner = |coefficients: &[f64]| {
        let (last, rest) = coefficients.split_last().expect("coefficients");
        rest.iter().rev().fold(c(*last), |acc, &k| acc * w + c(k))
    };
    let tail = z * horner(&ATAN_EVEN) + w * horner(&ATAN_ODD);
    c(base_hi) - ((t * tail - c(base_lo)) - t)
}

/// `R = c I + s [n]x + d n n^T`, written out (for a unit `n` this is
/// Rodrigues' formula with `c = cos`, `s = sin`, `d = 1 - cos`).
#[inline]
pub(crate) fn rodrigues<T: Real>(n: &Vector3<T>, s: T, d: T, c: T) -> Matrix3<T> {
    let e = rodrigues_entries([n[0], n[1], n[2]], s, d, c);
    Matrix3::new(e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8])
}

/// [`rodrigues`]' entries, row by row, for any number type with `+ - *`:
/// the scalar code and the SIMD lanes (`batch::so3`) share them, and so
/// their order of operations (the lanes match the scalar code bit for bit).
#[inline(always)]
pub(crate) fn rodrigues_entries<X>(n: [X; 3], s: X, d: X, c: X) -> [X; 9]
where
    X: Copy + Add<Output = X> + Sub<Output = X> + Mul<Output = X>,
{
    let [x, y, z] = n;
    let (dx, dy, dz) = (d * x, d * y, d * z);
    let (sx, sy, sz) = (s * x, s * y, s * z);
    [
        c + dx * x,
        dx * y - sz,
        dx * z + sy,
        dx * y + sz,
        c + dy * y,
        dy * z - sx,
        dx * z - sy,
        dy * z + sx,
        c + dz * z,
    ]
}

/// The skew part `s = sin(theta) n` and `cos(theta) = (tr R - 1)/2`.
#[inline]
fn sine_axis_and_cosine<T: Real>(m: &Matrix3<T>) -> (Vector3<T>, T) {
    let half = T::constant(0.5);
    let cosine = (m[(0, 0)] + m[(1, 1)] + m[(2, 2)] - T::one()) * half;
    (skew_part(m), cosine)
}

#[inline]
fn skew_part<T: Real>(m: &Matrix3<T>) -> Vector3<T> {
    let half = T::constant(0.5);
    Vector3::new(
        (m[(2, 1)] - m[(1, 2)]) * half,
        (m[(0, 2)] - m[(2, 0)]) * half,
        (m[(1, 0)] - m[(0, 1)]) * half,
    )
}

fn orthogonality_error<T: Real>(m: &Matrix3<T>) -> T {
    (m.transpose() * m - Matrix3::identity()).norm()
}

/// `|w|` without overflow or underflow of `|w|^2`.
pub(crate) fn scaled_norm<T: Real>(w: &Vector3<T>) -> T {
    let largest = w.amax();
    if largest == T::zero() || !largest.is_finite() {
        return largest;
    }
    (w / largest).norm() * largest
}

/// `(1 - cos t)/t^2 = (sin(t/2)/(t/2))^2 / 2`, with its series near 0.
pub(crate) fn one_minus_cos_over_square<T: Real>(theta: T) -> T {
    if theta < T::SMALL_ANGLE {
        let t2 = theta * theta;
        T::constant(0.5) - t2 / T::constant(24.0) + t2 * t2 / T::constant(720.0)
    } else {
        let half = theta * T::constant(0.5);
        let ratio = half.sin() / half;
        ratio * ratio * T::constant(0.5)
    }
}

/// `sum_k coefficients[k] x^k`, by Horner's rule.
pub(crate) fn series<T: Real>(x: T, coefficients: &[f64]) -> T {
    coefficients
        .iter()
        .rev()
        .fold(T::zero(), |acc, &c| acc * x + T::constant(c))
}

/// `(t - sin t)/t^3`, the `[w]x^2` coefficient of the SO(3) Jacobians, with
/// its series below `T::JACOBIAN_SERIES_ANGLE` (the closed form cancels).
pub(crate) fn theta_minus_sin_over_cube<T: Real>(theta: T) -> T {
    if theta < T::JACOBIAN_SERIES_ANGLE {
        series(
            theta * theta,
            &[
                1.0 / 6.0,
                -1.0 / 120.0,
                1.0 / 5040.0,
                -1.0 / 362_880.0,
                1.0 / 39_916_800.0,
            ],
        )
    } else {
        (theta - theta.sin()) / (theta * theta * theta)
    }
}

/// `1/t^2 - cos(t/2) / (2 t sin(t/2))`, the `[w]x^2` coefficient of the
/// inverse SO(3) Jacobians, with its series below `T::JACOBIAN_SERIES_ANGLE`.
pub(crate) fn inverse_jacobian_gamma<T: Real>(theta: T) -> T {
    if theta < T::JACOBIAN_SERIES_ANGLE {
        series(
            theta * theta,
            &[
                1.0 / 12.0,
                1.0 / 720.0,
                1.0 / 30_240.0,
                1.0 / 1_209_600.0,
                1.0 / 47_900_160.0,
            ],
        )
    } else {
        let (sin_half, cos_half) = (theta * T::constant(0.5)).sin_and_cos();
        T::one() / (theta * theta) - cos_half / (T::constant(2.0) * theta * sin_half)
    }
}
