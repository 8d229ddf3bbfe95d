//! SE(2), the rigid motions of the plane: SO(2) acting on R^2, as a
//! [`Rigid`] motion; SO(2)'s closed forms for it.

use crate::rigid::{MotionNames, RotationGroup};
use crate::so2::v_coefficients;
use crate::so3::{one_minus_cos_over_square, theta_minus_sin_over_cube};
use crate::{LieError, LieGroup, Real, Rigid, SO2};
use nalgebra::{Isometry2, Matrix1, Matrix2, Matrix2x1, UnitComplex, Vector1, Vector2};

/// A rigid motion of the plane `p -> R p + t`, with matrix `[[R, t], [0, 1]]`.
///
/// Tangent coordinates are manif's `(rho_x, rho_y, theta)`: the algebra
/// element `[[0, -theta, rho_x], [theta, 0, rho_y], [0, 0, 0]]`. `exp` gives
/// `R = R(theta)` and `t = V(theta) rho` with `V = integral_0^1 R(s theta) ds`
/// (closed form through the half angle); `log` inverts it with `theta` in
/// `[-pi, pi]`. Jacobians in closed form, right perturbations (`docs/math.md`).
/// One instance of [`Rigid`], which holds the constructors and the group's
/// operations.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SE2};
/// use nalgebra::{Vector2, Vector3};
///
/// let g = SE2::exp(&Vector3::new(1.0, 2.0, 0.5));
/// assert_relative_eq!(g.matrix(), SE2::hat(&Vector3::new(1.0, 2.0, 0.5)).exp(), epsilon = 1e-14);
/// assert_relative_eq!(g.log(), Vector3::new(1.0, 2.0, 0.5), epsilon = 1e-15);
/// assert_relative_eq!(g.act(&Vector2::zeros()), *g.translation(), epsilon = 0.0);
/// ```
pub type SE2<T = f64> = Rigid<SO2<T>, 2, 1, 3, 3>;

/// # Conversions
impl<T: Real> SE2<T> {
    /// The motion as nalgebra's `Isometry2` ([`Rigid::to_isometry`]).
    pub fn to_isometry2(&self) -> Isometry2<T> {
        self.to_isometry()
    }

    /// The motion of nalgebra's `Isometry2`, checked ([`Rigid::from_isometry`]).
    ///
    /// # Errors
    /// As [`SE2::new`].
    pub fn from_isometry2(isometry: &Isometry2<T>) -> Result<Self, LieError> {
        Self::from_isometry(isometry)
    }
}

/// `V(theta) = a I + b [1]x` with `a = sin(theta)/theta`,
/// `b = (1 - cos theta)/theta`; the right Jacobian is
/// `[[V(-theta), c], [0, 1]]` with `c = s1 rho - c1 [1]x rho`,
/// `s1 = (theta - sin theta)/theta^2`, `c1 = (1 - cos theta)/theta^2`
/// (`docs/math.md`).
impl<T: Real> RotationGroup<2> for SO2<T> {
    /// `(a, b)` of `V`.
    type ExpCoefficients = (T, T);
    /// `(a, b, 1/(a^2 + b^2))` of `V^-1 = (a I - b [1]x)/(a^2 + b^2)`.
    type LogCoefficients = (T, T, T);
    type Coupling = Matrix2x1<T>;
    type Unit = UnitComplex<T>;
    const NAMED_MOTIONS: &'static [MotionNames] = &[MotionNames::new(
        "SE2",
        &["rotation", "translation"],
        &["SE(2) translation coordinate"],
    )];

    #[inline(always)]
    fn from_unit(unit: &UnitComplex<T>) -> Result<Self, LieError> {
        SO2::from_unit_complex(unit)
    }

    #[inline(always)]
    fn exp_with_coefficients(w: &Vector1<T>) -> (Self, (T, T)) {
        (SO2::exp(w), v_coefficients(w[0]))
    }

    #[inline(always)]
    fn translation_map(_w: &Vector1<T>, &(a, b): &(T, T), v: &Vector2<T>) -> Vector2<T> {
        Vector2::new(a * v[0] - b * v[1], b * v[0] + a * v[1])
    }

    /// `a^2 + b^2 >= 4/pi^2` on `[-pi, pi]`: `V` is invertible there.
    #[inline(always)]
    fn log_with_coefficients(&self) -> (Vector1<T>, (T, T, T)) {
        let theta = self.angle();
        let (a, b) = v_coefficients(theta);
        (Vector1::new(theta), (a, b, T::one() / (a * a + b * b)))
    }

    #[inline(always)]
    fn translation_map_inverse(
        _w: &Vector1<T>,
        &(a, b, scale): &(T, T, T),
        t: &Vector2<T>,
    ) -> Vector2<T> {
        Vector2::new((a * t[0] + b * t[1]) * scale, (a * t[1] - b * t[0]) * scale)
    }

    #[inline(always)]
    fn right_jacobian_blocks(w: &Vector1<T>) -> (Matrix2<T>, Matrix1<T>) {
        Self::right_jacobian_blocks_with(w, &v_coefficients(w[0]))
    }

    /// `V(-theta) = [[a, b], [-b, a]]`; SO(2)'s own Jacobian is 1.
    #[inline(always)]
    fn right_jacobian_blocks_with(_w: &Vector1<T>, &(a, b): &(T, T)) -> (Matrix2<T>, Matrix1<T>) {
        (Matrix2::new(a, b, -b, a), Matrix1::identity())
    }

    #[inline(always)]
    fn right_coupling(rho: &Vector2<T>, w: &Vector1<T>) -> Matrix2x1<T> {
        let theta = w[0];
        let c1 = one_minus_cos_over_square(theta.abs());
        let s1 = theta * theta_minus_sin_over_cube(theta.abs());
        Matrix2x1::new(s1 * rho[0] - c1 * rho[1], c1 * rho[0] + s1 * rho[1])
    }

    #[inline(always)]
    fn right_coupling_with(rho: &Vector2<T>, w: &Vector1<T>, _: &(T, T)) -> Matrix2x1<T> {
        Self::right_coupling(rho, w)
    }

    /// `[[a, b], [-b, a]]^-1 = [[a, -b], [b, a]]/(a^2 + b^2)`, refused where
    /// `|V^-1| = 1/sqrt(det)` exceeds `1/sqrt(eps)`, as SO(3) does.
    #[inline(always)]
    fn right_jacobian_inverse_blocks(w: &Vector1<T>) -> Result<(Matrix2<T>, Matrix1<T>), LieError> {
        let (a, b) = v_coefficients(w[0]);
        let determinant = a * a + b * b;
        let invertible = determinant >= T::EPSILON; // false for NaN
        if !invertible {
            return Err(LieError::SingularJacobian { which: "right" });
        }
        Ok((Matrix2::new(a, -b, b, a) / determinant, Matrix1::identity()))
    }

    #[inline(always)]
    fn coupling_inverse(v_inverse: &Matrix2<T>, c: &Matrix2x1<T>, _: &Matrix1<T>) -> Matrix2x1<T> {
        -(v_inverse * c)
    }

    /// `perp(c) = (c_y, -c_x) = -[1]x c`.
    #[inline(always)]
    fn adjoint_coupling(&self, c: &Vector2<T>) -> Matrix2x1<T> {
        Matrix2x1::new(c[1], -c[0])
    }
}
