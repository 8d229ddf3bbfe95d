//! SE(3), the rigid motions of space: SO(3) acting on R^3, as a [`Rigid`]
//! motion; SO(3)'s closed forms for every motion over it (SE_K(3)).

use crate::rigid::{MotionNames, RotationGroup};
use crate::so3::theta_minus_sin_over_cube;
use crate::so3::{inverse_jacobian_gamma, one_minus_cos_over_square, series};
use crate::{LieError, Real, Rigid, SO3};
use nalgebra::{Isometry3, Matrix3, UnitQuaternion, Vector3};

/// A rigid motion of space `p -> R p + t`, with matrix `[[R, t], [0, 1]]`.
///
/// Tangent coordinates are manif's and Sophus's `(rho, theta)`: the algebra
/// element `[[[theta]x, rho], [0, 0]]`. `exp` gives `R = exp(theta)` and
/// `t = J_l(theta) rho` (the SO(3) left Jacobian); `log` inverts it with
/// `|theta| <= pi`. The Jacobians are the closed forms of Barfoot
/// (`[[J(theta), Q], [0, J(theta)]]`, `docs/math.md`), right perturbations.
/// One instance of [`Rigid`], which holds the constructors and the group's
/// operations.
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
pub type SE3<T = f64> = Rigid<SO3<T>, 3, 1, 6, 4>;

/// # Conversions
impl<T: Real> SE3<T> {
    /// The motion as nalgebra's `Isometry3` ([`Rigid::to_isometry`]).
    pub fn to_isometry3(&self) -> Isometry3<T> {
        self.to_isometry()
    }

    /// The motion of nalgebra's `Isometry3`, checked ([`Rigid::from_isometry`]).
    ///
    /// # Errors
    /// As [`SO3::from_unit_quaternion`] and [`Rigid::new`].
    pub fn from_isometry3(isometry: &Isometry3<T>) -> Result<Self, LieError> {
        Self::from_isometry(isometry)
    }
}

/// `J_l(w) v = v + alpha w x v + beta w x (w x v)`.
#[inline]
fn apply_left_jacobian<T: Real>(w: &Vector3<T>, alpha: T, beta: T, v: &Vector3<T>) -> Vector3<T> {
    let wv = w.cross(v);
    v + wv * alpha + w.cross(&wv) * beta
}

/// `J_l(w)^-1 v = v - w x v / 2 + gamma w x (w x v)`, for `|w| <= pi`, with
/// `gamma = (1 - h cot h)/(4 h^2) = (s - h c)/(4 h^2 s)` from the log's own
/// half angle `h = t/2` and multiple `(c, s)` of `(cos h, sin h)` (one
/// division), by its series below `T::JACOBIAN_SERIES_ANGLE`.
#[inline]
fn apply_left_jacobian_inverse<T: Real>(
    w: &Vector3<T>,
    (h, c, s): (T, T, T),
    v: &Vector3<T>,
) -> Vector3<T> {
    let theta = h + h;
    let gamma = if theta < T::JACOBIAN_SERIES_ANGLE {
        inverse_jacobian_gamma(theta)
    } else {
        (s - h * c) / (theta * theta * s)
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
fn q_block<T: Real>(rho: &Vector3<T>, w: &Vector3<T>) -> Matrix3<T> {
    let theta = w.norm();
    q_block_with(
        rho,
        w,
        one_minus_cos_over_square(theta),
        theta_minus_sin_over_cube(theta),
    )
}

/// [`q_block`] from the already computed `alpha = (1 - cos t)/t^2` and
/// `c2 = beta = (t - sin t)/t^3`. (Inlined: as a call it cost SE(3)'s
/// `exp_with_jacobian` 14 % more instructions.)
#[inline(always)]
fn q_block_with<T: Real>(rho: &Vector3<T>, w: &Vector3<T>, alpha: T, c2: T) -> Matrix3<T> {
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

/// SO(3)'s translation map is its left Jacobian, `V(w) = J_l(w)`, so the
/// right Jacobian's column blocks equal its own, `J_l(-w) = J_r(w)`.
impl<T: Real> RotationGroup<3> for SO3<T> {
    /// `alpha = (1 - cos t)/t^2`, `beta = (t - sin t)/t^3`.
    type ExpCoefficients = (T, T);
    /// `t/2`, and `k cos(t/2)`, `k sin(t/2)` for some `k > 0` (a multiple of
    /// the rotation's quaternion, `SO3::log_with_half_angle`).
    type LogCoefficients = (T, T, T);
    type Coupling = Matrix3<T>;
    type Unit = UnitQuaternion<T>;
    const NAMED_MOTIONS: &'static [MotionNames] = &[
        MotionNames::new(
            "SE3",
            &["rotation", "translation"],
            &["SE(3) translation coordinate"],
        ),
        MotionNames::new(
            "SE23",
            &["rotation", "position", "velocity"],
            &["SE_2(3) position coordinate", "SE_2(3) velocity coordinate"],
        ),
    ];

    #[inline(always)]
    fn from_unit(unit: &UnitQuaternion<T>) -> Result<Self, LieError> {
        SO3::from_unit_quaternion(unit)
    }

    #[inline(always)]
    fn exp_with_coefficients(w: &Vector3<T>) -> (Self, (T, T)) {
        let (rotation, alpha, beta) = SO3::exp_with_coefficients(w);
        (rotation, (alpha, beta))
    }

    #[inline(always)]
    fn translation_map(w: &Vector3<T>, &(alpha, beta): &(T, T), v: &Vector3<T>) -> Vector3<T> {
        apply_left_jacobian(w, alpha, beta, v)
    }

    #[inline(always)]
    fn log_with_coefficients(&self) -> (Vector3<T>, (T, T, T)) {
        self.log_with_half_angle()
    }

    #[inline(always)]
    fn translation_map_inverse(
        w: &Vector3<T>,
        &half_angle: &(T, T, T),
        v: &Vector3<T>,
    ) -> Vector3<T> {
        apply_left_jacobian_inverse(w, half_angle, v)
    }

    #[inline(always)]
    fn right_jacobian_blocks(w: &Vector3<T>) -> (Matrix3<T>, Matrix3<T>) {
        let j = SO3::jacobian(w, -T::one());
        (j, j)
    }

    /// `J_r = I - alpha [w]x + beta [w]x^2` from exp's own coefficients.
    #[inline(always)]
    fn right_jacobian_blocks_with(
        w: &Vector3<T>,
        &(alpha, beta): &(T, T),
    ) -> (Matrix3<T>, Matrix3<T>) {
        let skew = w.cross_matrix();
        let j = Matrix3::identity() - skew * alpha + skew * skew * beta;
        (j, j)
    }

    /// `Q(-rho, -w)`.
    #[inline(always)]
    fn right_coupling(rho: &Vector3<T>, w: &Vector3<T>) -> Matrix3<T> {
        q_block(&-rho, &-w)
    }

    #[inline(always)]
    fn right_coupling_with(
        rho: &Vector3<T>,
        w: &Vector3<T>,
        &(alpha, beta): &(T, T),
    ) -> Matrix3<T> {
        q_block_with(&-rho, &-w, alpha, beta)
    }

    #[inline(always)]
    fn right_jacobian_inverse_blocks(w: &Vector3<T>) -> Result<(Matrix3<T>, Matrix3<T>), LieError> {
        let j = SO3::jacobian_inverse(w, T::one(), "right")?;
        Ok((j, j))
    }

    #[inline(always)]
    fn coupling_inverse(
        v_inverse: &Matrix3<T>,
        q: &Matrix3<T>,
        j_inverse: &Matrix3<T>,
    ) -> Matrix3<T> {
        -(v_inverse * q * j_inverse)
    }

    /// `[c]x R`.
    #[inline(always)]
    fn adjoint_coupling(&self, c: &Vector3<T>) -> Matrix3<T> {
        c.cross_matrix() * self.as_matrix()
    }
}
