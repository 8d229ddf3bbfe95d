//! SE(3), the rigid motions of space: SO(3) acting on R^3.

use crate::error::{check_finite, check_tangent_finite};
use crate::so3::theta_minus_sin_over_cube;
use crate::so3::{inverse_jacobian_gamma, one_minus_cos_over_square, series};
use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real, SO3};
use nalgebra::{Isometry3, Matrix3, Matrix3x6, Matrix4, Matrix6, Translation3, Vector3, Vector6};

/// A rigid motion of space `p -> R p + t`, with matrix `[[R, t], [0, 1]]`.
///
/// Tangent coordinates are manif's and Sophus's `(rho, theta)`: the algebra
/// element `[[[theta]x, rho], [0, 0]]`. `exp` gives `R = exp(theta)` and
/// `t = J_l(theta) rho` (the SO(3) left Jacobian); `log` inverts it with
/// `|theta| <= pi`. The Jacobians are the closed forms of Barfoot
/// (`[[J(theta), Q], [0, J(theta)]]`, `docs/math.md`), right perturbations.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SE3};
/// use nalgebra::{Vector3, Vector6};
///
/// let x = Vector6::new(1.0, -2.0, 0.5, 0.1, 0.2, 0.3);
/// let g = SE3::exp(&x);
/// assert_relative_eq!(g.matrix(), SE3::hat(&x).exp(), epsilon = 1e-14);
/// assert_relative_eq!(g.log(), x, epsilon = 1e-15);
/// assert_relative_eq!(g.act(&Vector3::zeros()), *g.translation(), epsilon = 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SE3<T: Real = f64> {
    rotation: SO3<T>,
    translation: Vector3<T>,
}

/// # Construction and parts
impl<T: Real> SE3<T> {
    /// The motion with this rotation and translation, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`] error; [`LieError::NonFinite`]
    /// for a non-finite translation.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE3, SO3};
    /// let g = SE3::new(SO3::identity(), nalgebra::Vector3::new(1.0, 2.0, 3.0))?;
    /// assert_eq!(g.translation().z, 3.0);
    /// assert!(SE3::new(SO3::identity(), nalgebra::Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn new(rotation: SO3<T>, translation: Vector3<T>) -> Result<Self, LieError> {
        let g = SE3 {
            rotation,
            translation,
        };
        g.validate()?;
        Ok(g)
    }

    /// The motion with this rotation and translation, unchecked.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE3, SO3};
    /// let g = SE3::new_unchecked(SO3::identity(), nalgebra::Vector3::new(1.0, 0.0, 0.0));
    /// assert_eq!(g.translation().x, 1.0);
    /// ```
    pub fn new_unchecked(rotation: SO3<T>, translation: Vector3<T>) -> Self {
        SE3 {
            rotation,
            translation,
        }
    }

    /// The rotation `R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE3, SO3};
    /// assert_eq!(*SE3::<f64>::identity().rotation(), SO3::identity());
    /// ```
    pub fn rotation(&self) -> &SO3<T> {
        &self.rotation
    }

    /// The translation `t`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE3};
    /// assert_eq!(*SE3::<f64>::identity().translation(), nalgebra::Vector3::zeros());
    /// ```
    pub fn translation(&self) -> &Vector3<T> {
        &self.translation
    }

    /// The motion as nalgebra's `Isometry3`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SE3};
    /// let g = SE3::exp(&nalgebra::Vector6::new(1.0, -2.0, 0.5, 0.3, -0.2, 0.7));
    /// let p = nalgebra::Point3::new(0.5, 0.25, -1.0);
    /// assert_relative_eq!((g.to_isometry3() * p).coords, g.act(&p.coords), epsilon = 1e-15);
    /// ```
    pub fn to_isometry3(&self) -> Isometry3<T> {
        Isometry3::from_parts(
            Translation3::from(self.translation),
            self.rotation.to_unit_quaternion(),
        )
    }

    /// The motion of nalgebra's `Isometry3`, checked.
    ///
    /// # Errors
    /// As [`SO3::from_unit_quaternion`] and [`SE3::new`].
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SE3};
    /// use nalgebra::Vector3;
    /// let iso = nalgebra::Isometry3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.2, 0.3));
    /// let g = SE3::from_isometry3(&iso)?;
    /// assert_relative_eq!(g.matrix(), iso.to_homogeneous(), epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_isometry3(isometry: &Isometry3<T>) -> Result<Self, LieError> {
        Self::new(
            SO3::from_unit_quaternion(&isometry.rotation)?,
            isometry.translation.vector,
        )
    }
}

/// `rho` and `theta` of a 6-vector `(rho, theta)`.
#[inline]
pub(crate) fn split<T: Real>(x: &Vector6<T>) -> (Vector3<T>, Vector3<T>) {
    (
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

/// `J_l(w) v = v + alpha w x v + beta w x (w x v)`.
#[inline]
pub(crate) fn apply_left_jacobian<T: Real>(
    w: &Vector3<T>,
    alpha: T,
    beta: T,
    v: &Vector3<T>,
) -> Vector3<T> {
    let wv = w.cross(v);
    v + wv * alpha + w.cross(&wv) * beta
}

/// `J_l(w)^-1 v = v - w x v / 2 + gamma w x (w x v)`, for `|w| <= pi`, with
/// `gamma = 1/t^2 - cot(t/2)/(2t)` from the log's own `sin t` and `cos t`,
/// by its series below `T::JACOBIAN_SERIES_ANGLE`.
#[inline]
pub(crate) fn apply_left_jacobian_inverse<T: Real>(
    w: &Vector3<T>,
    sine: T,
    cosine: T,
    v: &Vector3<T>,
) -> Vector3<T> {
    let theta2 = w.norm_squared();
    let gamma = if theta2 < T::JACOBIAN_SERIES_ANGLE * T::JACOBIAN_SERIES_ANGLE {
        inverse_jacobian_gamma(theta2.sqrt())
    } else {
        // cot(t/2) = (1 + cos t)/sin t = sin t/(1 - cos t): the form without
        // cancellation on each side of pi/2.
        let cot_half = if cosine >= T::zero() {
            (T::one() + cosine) / sine
        } else {
            sine / (T::one() - cosine)
        };
        (T::one() - theta2.sqrt() * T::constant(0.5) * cot_half) / theta2
    };
    let wv = w.cross(v);
    v - wv * T::constant(0.5) + w.cross(&wv) * gamma
}

/// Barfoot's `Q(rho, theta)`, the upper-right block of the SE(3) left
/// Jacobian `[[J_l(theta), Q], [0, J_l(theta)]]`:
/// `Q = P/2 + c2 (W P + P W + W P W) + c3 (W^2 P + P W^2 - 3 W P W)
///  + c4 (W P W^2 + W^2 P W)`, `P = [rho]x`, `W = [theta]x` (evaluated
/// without matrix products, by the identities of `q_block_with`), with
/// `c2 = (t - sin t)/t^3`, `c3 = (1/2 - (1 - cos t)/t^2)/t^2`,
/// `c4 = (3 c2 - (1 - cos t)/t^2)/(2 t^2)`; `c3`, `c4` by their series below
/// `T::JACOBIAN_SERIES_ANGLE` (their closed forms cancel). The right
/// Jacobian's block is `Q(-rho, -theta)`.
pub(crate) fn q_block<T: Real>(rho: &Vector3<T>, w: &Vector3<T>) -> Matrix3<T> {
    let theta = w.norm();
    q_block_with(
        rho,
        w,
        one_minus_cos_over_square(theta),
        theta_minus_sin_over_cube(theta),
    )
}

/// [`q_block`] from the already computed `alpha = (1 - cos t)/t^2` and
/// `c2 = beta = (t - sin t)/t^3`.
pub(crate) fn q_block_with<T: Real>(
    rho: &Vector3<T>,
    w: &Vector3<T>,
    alpha: T,
    c2: T,
) -> Matrix3<T> {
    let t2 = w.norm_squared();
    let (c3, c4) = if t2 < T::JACOBIAN_SERIES_ANGLE * T::JACOBIAN_SERIES_ANGLE {
        // c3 = sum_k>=2 (-1)^k t^(2k-4)/(2k)!, c4 = sum_k>=2 (-1)^k (k-1) t^(2k-4)/(2k+1)!.
        (
            series(
                t2,
                &[
                    1.0 / 24.0,
                    -1.0 / 720.0,
                    1.0 / 40_320.0,
                    -1.0 / 3_628_800.0,
                    1.0 / 479_001_600.0,
                ],
            ),
            series(
                t2,
                &[
                    1.0 / 120.0,
                    -2.0 / 5040.0,
                    3.0 / 362_880.0,
                    -4.0 / 39_916_800.0,
                    5.0 / 6_227_020_800.0,
                ],
            ),
        )
    } else {
        (
            (T::constant(0.5) - alpha) / t2,
            (T::constant(3.0) * c2 - alpha) / (T::constant(2.0) * t2),
        )
    };
    // With d = w . rho and [a]x [b]x = b a^T - (a . b) I, [a]x [b]x [a]x =
    // -(a . b) [a]x, the products reduce to (docs/math.md):
    // W P + P W + W P W = rho w^T + w rho^T - 2d I - d W,
    // W^2 P + P W^2 - 3 W P W = 2d W - t^2 P, W P W^2 + W^2 P W = -2d W^2,
    // and P/2 - c3 t^2 P = alpha P.
    let d = w.dot(rho);
    let two = T::constant(2.0);
    let outer = rho * w.transpose() + w * rho.transpose();
    let identity_coefficient = two * d * (c4 * t2 - c2);
    rho.cross_matrix() * alpha + w.cross_matrix() * (d * (two * c3 - c2)) + outer * c2
        - w * w.transpose() * (two * c4 * d)
        + Matrix3::identity() * identity_coefficient
}

/// The SO(3)-family Jacobian `[[J, Q], [0, J]]` (`sign = -1`: right, with
/// `Q(-rho, -theta)`; `sign = 1`: left).
fn jacobian<T: Real>(x: &Vector6<T>, sign: T) -> Matrix6<T> {
    let (rho, w) = split(x);
    let j = SO3::jacobian(&w, sign);
    let q = q_block(&(rho * sign), &(w * sign));
    block_upper_triangular(&j, &q)
}

/// `[[J^-1, -J^-1 Q J^-1], [0, J^-1]]`, the inverse of `[[J, Q], [0, J]]`.
fn jacobian_inverse<T: Real>(
    x: &Vector6<T>,
    sign: T,
    which: &'static str,
) -> Result<Matrix6<T>, LieError> {
    check_tangent_finite(x)?;
    let (rho, w) = split(x);
    let j_inverse = SO3::jacobian_inverse(&w, -sign, which)?;
    let q = q_block(&(rho * sign), &(w * sign));
    Ok(block_upper_triangular(
        &j_inverse,
        &(-(j_inverse * q * j_inverse)),
    ))
}

/// `[[d, u], [0, d]]`.
pub(crate) fn block_upper_triangular<T: Real>(d: &Matrix3<T>, u: &Matrix3<T>) -> Matrix6<T> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(d);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(d);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(u);
    m
}

impl<T: Real> LieGroup for SE3<T> {
    type Scalar = T;
    type Tangent = Vector6<T>;
    type Matrix = Matrix4<T>;
    type Jacobian = Matrix6<T>;
    type Point = Vector3<T>;
    type ActElementJacobian = Matrix3x6<T>;
    type ActPointJacobian = Matrix3<T>;

    #[inline]
    fn dim(&self) -> usize {
        6
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        SE3 {
            rotation: self.rotation.compose(&other.rotation),
            translation: self.rotation.act(&other.translation) + self.translation,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        SE3 {
            translation: -rotation.act(&self.translation),
            rotation,
        }
    }

    #[inline]
    fn exp(x: &Vector6<T>) -> Self {
        let (rho, w) = split(x);
        let (rotation, alpha, beta) = SO3::exp_with_coefficients(&w);
        SE3 {
            rotation,
            translation: apply_left_jacobian(&w, alpha, beta, &rho),
        }
    }

    /// `theta = log R` and `rho = J_l(theta)^-1 t`.
    #[inline]
    fn log(&self) -> Vector6<T> {
        let (w, sine, cosine) = self.rotation.log_with_sine_cosine();
        let rho = apply_left_jacobian_inverse(&w, sine, cosine, &self.translation);
        Vector6::new(rho[0], rho[1], rho[2], w[0], w[1], w[2])
    }

    #[inline]
    fn hat(x: &Vector6<T>) -> Matrix4<T> {
        let (rho, w) = split(x);
        homogeneous(&w.cross_matrix(), &rho, T::zero())
    }

    #[inline]
    fn vee(m: &Matrix4<T>) -> Vector6<T> {
        let half = T::constant(0.5);
        Vector6::new(
            m[(0, 3)],
            m[(1, 3)],
            m[(2, 3)],
            (m[(2, 1)] - m[(1, 2)]) * half,
            (m[(0, 2)] - m[(2, 0)]) * half,
            (m[(1, 0)] - m[(0, 1)]) * half,
        )
    }

    #[inline]
    fn matrix(&self) -> Matrix4<T> {
        homogeneous(self.rotation.as_matrix(), &self.translation, T::one())
    }

    #[inline]
    fn act(&self, point: &Vector3<T>) -> Vector3<T> {
        self.rotation.act(point) + self.translation
    }

    /// `(R p + t, [R, -R [p]x], R)`: `g exp(rho, theta) p = g p + R (rho +
    /// theta x p)` to first order.
    #[inline]
    fn act_with_jacobians(&self, point: &Vector3<T>) -> (Vector3<T>, Matrix3x6<T>, Matrix3<T>) {
        let r = *self.rotation.as_matrix();
        let mut j_element = Matrix3x6::zeros();
        j_element.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        j_element
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(r * point.cross_matrix())));
        (self.act(point), j_element, r)
    }

    fn right_jacobian(x: &Vector6<T>) -> Matrix6<T> {
        jacobian(x, -T::one())
    }

    /// `[[R, [t]x R], [0, R]]`.
    #[inline]
    fn adjoint(&self) -> Matrix6<T> {
        let r = self.rotation.as_matrix();
        block_upper_triangular(r, &(self.translation.cross_matrix() * r))
    }

    fn validate(&self) -> Result<(), LieError> {
        self.rotation.validate()?;
        for &c in self.translation.iter() {
            check_finite("SE(3) translation coordinate", c)?;
        }
        Ok(())
    }
}

impl<T: Real> ClosedForms for SE3<T> {
    /// `exp(x)` and `J_r(x)` from one evaluation of the SO(3) coefficients.
    fn exp_with_jacobian(x: &Vector6<T>) -> (Self, Matrix6<T>) {
        let (rho, w) = split(x);
        let (rotation, alpha, beta) = SO3::exp_with_coefficients(&w);
        let g = SE3 {
            rotation,
            translation: apply_left_jacobian(&w, alpha, beta, &rho),
        };
        let skew = w.cross_matrix();
        let j = Matrix3::identity() - skew * alpha + skew * skew * beta;
        let q = q_block_with(&-rho, &-w, alpha, beta);
        (g, block_upper_triangular(&j, &q))
    }

    fn right_jacobian_inverse(x: &Vector6<T>) -> Result<Matrix6<T>, LieError> {
        jacobian_inverse(x, -T::one(), "right")
    }
}

impl<T: Real> FrobeniusMetric for SE3<T> {
    #[inline]
    fn frobenius_weight(&self, coordinate: usize) -> T {
        if coordinate < 3 {
            T::one()
        } else {
            T::constant(2.0)
        }
    }
}

impl<T: Real> Factored for SE3<T> {
    fn log_margin(&self) -> Option<(usize, T)> {
        self.rotation.log_margin()
    }
}

impl<T: Real> FixedLieGroup for SE3<T> {
    const DIM: usize = 6;
    const MATRIX_SIZE: usize = 4;

    #[inline]
    fn identity() -> Self {
        SE3 {
            rotation: SO3::identity(),
            translation: Vector3::zeros(),
        }
    }
}

/// `[[a, t], [0, corner]]`.
#[inline]
pub(crate) fn homogeneous<T: Real>(a: &Matrix3<T>, t: &Vector3<T>, corner: T) -> Matrix4<T> {
    let zero = T::zero();
    Matrix4::new(
        a[(0, 0)],
        a[(0, 1)],
        a[(0, 2)],
        t[0],
        a[(1, 0)],
        a[(1, 1)],
        a[(1, 2)],
        t[1],
        a[(2, 0)],
        a[(2, 1)],
        a[(2, 2)],
        t[2],
        zero,
        zero,
        zero,
        corner,
    )
}
