//! SE(2), the rigid motions of the plane: SO(2) acting on R^2.

use crate::error::{check_finite, check_tangent_finite};
use crate::so2::v_coefficients;
use crate::so3::{one_minus_cos_over_square, theta_minus_sin_over_cube};
use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real, SO2};
use nalgebra::{Isometry2, Matrix2, Matrix2x3, Matrix3, Translation2, Vector2, Vector3};

/// A rigid motion of the plane `p -> R p + t`, with matrix `[[R, t], [0, 1]]`.
///
/// Tangent coordinates are manif's `(rho_x, rho_y, theta)`: the algebra
/// element `[[0, -theta, rho_x], [theta, 0, rho_y], [0, 0, 0]]`. `exp` gives
/// `R = R(theta)` and `t = V(theta) rho` with `V = integral_0^1 R(s theta) ds`
/// (closed form through the half angle); `log` inverts it with `theta` in
/// `[-pi, pi]`. Jacobians in closed form, right perturbations (`docs/math.md`).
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
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SE2<T: Real = f64> {
    rotation: SO2<T>,
    translation: Vector2<T>,
}

/// # Construction and parts
impl<T: Real> SE2<T> {
    /// The motion with this rotation and translation, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`] error; [`LieError::NonFinite`]
    /// for a non-finite translation.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{SE2, SO2};
    /// let g = SE2::new(SO2::from_angle(0.5)?, nalgebra::Vector2::new(1.0, 2.0))?;
    /// assert_eq!(g.translation().x, 1.0);
    /// assert!(SE2::new(SO2::from_cos_sin_unchecked(2.0, 0.0), nalgebra::Vector2::zeros()).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn new(rotation: SO2<T>, translation: Vector2<T>) -> Result<Self, LieError> {
        let g = SE2 {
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
    /// use lie_groups::{FixedLieGroup, SE2, SO2};
    /// let g = SE2::new_unchecked(SO2::identity(), nalgebra::Vector2::new(1.0, 0.0));
    /// assert_eq!(g.translation().x, 1.0);
    /// ```
    pub fn new_unchecked(rotation: SO2<T>, translation: Vector2<T>) -> Self {
        SE2 {
            rotation,
            translation,
        }
    }

    /// The rotation `R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE2, SO2};
    /// assert_eq!(*SE2::<f64>::identity().rotation(), SO2::identity());
    /// ```
    pub fn rotation(&self) -> &SO2<T> {
        &self.rotation
    }

    /// The translation `t`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE2};
    /// assert_eq!(*SE2::<f64>::identity().translation(), nalgebra::Vector2::zeros());
    /// ```
    pub fn translation(&self) -> &Vector2<T> {
        &self.translation
    }

    /// The motion as nalgebra's `Isometry2`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SE2};
    /// let g = SE2::exp(&nalgebra::Vector3::new(1.0, -2.0, 0.7));
    /// let p = nalgebra::Point2::new(0.5, 0.25);
    /// assert_relative_eq!((g.to_isometry2() * p).coords, g.act(&p.coords), epsilon = 1e-15);
    /// ```
    pub fn to_isometry2(&self) -> Isometry2<T> {
        Isometry2::from_parts(
            Translation2::from(self.translation),
            self.rotation.to_unit_complex(),
        )
    }

    /// The motion of nalgebra's `Isometry2`, checked.
    ///
    /// # Errors
    /// As [`SE2::new`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SE2;
    /// let iso = nalgebra::Isometry2::new(nalgebra::Vector2::new(1.0, 2.0), 0.3);
    /// assert_eq!(SE2::from_isometry2(&iso)?.to_isometry2(), iso);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_isometry2(isometry: &Isometry2<T>) -> Result<Self, LieError> {
        Self::new(
            SO2::from_unit_complex(&isometry.rotation)?,
            isometry.translation.vector,
        )
    }
}

/// `(y, -x)`: the rotation column of the SE(2) adjoint, `-[1]x t`.
#[inline]
fn perp<T: Real>(t: &Vector2<T>) -> Vector2<T> {
    Vector2::new(t[1], -t[0])
}

impl<T: Real> SE2<T> {
    /// `J_r` (`sign = 1`) or `J_l` (`sign = -1`): `[[V(-s theta), c], [0, 1]]`
    /// with `c = s1 rho - s c1 perp(rho)` (see `docs/math.md`).
    fn jacobian(x: &Vector3<T>, sign: T) -> Matrix3<T> {
        let theta = x[2];
        let (a, b) = v_coefficients(theta);
        let c1 = one_minus_cos_over_square(theta.abs());
        let s1 = theta * theta_minus_sin_over_cube(theta.abs());
        let (rx, ry) = (x[0], x[1]);
        Matrix3::new(
            a,
            b * sign,
            s1 * rx - c1 * ry * sign,
            -b * sign,
            a,
            c1 * rx * sign + s1 * ry,
            T::zero(),
            T::zero(),
            T::one(),
        )
    }

    fn jacobian_inverse(
        x: &Vector3<T>,
        sign: T,
        which: &'static str,
    ) -> Result<Matrix3<T>, LieError> {
        check_tangent_finite(x)?;
        let j = Self::jacobian(x, sign);
        // [[V, c], [0, 1]]^-1 = [[V^-1, -V^-1 c], [0, 1]], V = a I + b' [1]x.
        let determinant = j[(0, 0)] * j[(0, 0)] + j[(0, 1)] * j[(0, 1)];
        // |V^-1| = 1/sqrt(det): refuse beyond 1/sqrt(eps), as SO(3) does.
        let invertible = determinant >= T::EPSILON; // false for NaN
        if !invertible {
            return Err(LieError::SingularJacobian { which });
        }
        let v_inverse = Matrix2::new(j[(0, 0)], -j[(0, 1)], -j[(1, 0)], j[(1, 1)]) / determinant;
        let c = -(v_inverse * Vector2::new(j[(0, 2)], j[(1, 2)]));
        Ok(Matrix3::new(
            v_inverse[(0, 0)],
            v_inverse[(0, 1)],
            c[0],
            v_inverse[(1, 0)],
            v_inverse[(1, 1)],
            c[1],
            T::zero(),
            T::zero(),
            T::one(),
        ))
    }
}

impl<T: Real> LieGroup for SE2<T> {
    type Scalar = T;
    type Tangent = Vector3<T>;
    type Matrix = Matrix3<T>;
    type Jacobian = Matrix3<T>;
    type Point = Vector2<T>;
    type ActElementJacobian = Matrix2x3<T>;
    type ActPointJacobian = Matrix2<T>;

    #[inline]
    fn dim(&self) -> usize {
        3
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        SE2 {
            rotation: self.rotation.compose(&other.rotation),
            translation: self.rotation.rotate(&other.translation) + self.translation,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        SE2 {
            rotation: self.rotation.inverse(),
            translation: -self.rotation.rotate_back(&self.translation),
        }
    }

    #[inline]
    fn exp(x: &Vector3<T>) -> Self {
        let (a, b) = v_coefficients(x[2]);
        SE2 {
            rotation: SO2::exp(&nalgebra::Vector1::new(x[2])),
            translation: Vector2::new(a * x[0] - b * x[1], b * x[0] + a * x[1]),
        }
    }

    /// `theta = atan2(sin, cos)` and `rho = V(theta)^-1 t`, with
    /// `V^-1 = (a I - b [1]x) / (a^2 + b^2)` (`a^2 + b^2 >= 4/pi^2` on `[-pi, pi]`).
    #[inline]
    fn log(&self) -> Vector3<T> {
        let theta = self.rotation.angle();
        let (a, b) = v_coefficients(theta);
        let scale = T::one() / (a * a + b * b);
        let t = &self.translation;
        Vector3::new(
            (a * t[0] + b * t[1]) * scale,
            (a * t[1] - b * t[0]) * scale,
            theta,
        )
    }

    #[inline]
    fn hat(x: &Vector3<T>) -> Matrix3<T> {
        let zero = T::zero();
        Matrix3::new(zero, -x[2], x[0], x[2], zero, x[1], zero, zero, zero)
    }

    #[inline]
    fn vee(m: &Matrix3<T>) -> Vector3<T> {
        Vector3::new(
            m[(0, 2)],
            m[(1, 2)],
            (m[(1, 0)] - m[(0, 1)]) * T::constant(0.5),
        )
    }

    #[inline]
    fn matrix(&self) -> Matrix3<T> {
        let (c, s) = self.rotation.cos_sin();
        let t = &self.translation;
        let (zero, one) = (T::zero(), T::one());
        Matrix3::new(c, -s, t[0], s, c, t[1], zero, zero, one)
    }

    #[inline]
    fn act(&self, point: &Vector2<T>) -> Vector2<T> {
        self.rotation.rotate(point) + self.translation
    }

    /// `(R p + t, [R, R [1]x p], R)`: `g exp(rho, theta) p = g p + R (rho +
    /// theta [1]x p)` to first order.
    #[inline]
    fn act_with_jacobians(&self, point: &Vector2<T>) -> (Vector2<T>, Matrix2x3<T>, Matrix2<T>) {
        let r = self.rotation.rotation_matrix();
        let turned = self.rotation.rotate(&Vector2::new(-point[1], point[0]));
        let j_element = Matrix2x3::new(
            r[(0, 0)],
            r[(0, 1)],
            turned[0],
            r[(1, 0)],
            r[(1, 1)],
            turned[1],
        );
        (self.act(point), j_element, r)
    }

    fn right_jacobian(x: &Vector3<T>) -> Matrix3<T> {
        Self::jacobian(x, T::one())
    }

    /// `[[R, perp(t)], [0, 1]]` with `perp(t) = (t_y, -t_x)`.
    #[inline]
    fn adjoint(&self) -> Matrix3<T> {
        let (c, s) = self.rotation.cos_sin();
        let p = perp(&self.translation);
        let (zero, one) = (T::zero(), T::one());
        Matrix3::new(c, -s, p[0], s, c, p[1], zero, zero, one)
    }

    fn validate(&self) -> Result<(), LieError> {
        self.rotation.validate()?;
        for &c in self.translation.iter() {
            check_finite("SE(2) translation coordinate", c)?;
        }
        Ok(())
    }
}

impl<T: Real> ClosedForms for SE2<T> {
    fn right_jacobian_inverse(x: &Vector3<T>) -> Result<Matrix3<T>, LieError> {
        Self::jacobian_inverse(x, T::one(), "right")
    }
}

impl<T: Real> FrobeniusMetric for SE2<T> {
    #[inline]
    fn frobenius_weight(&self, coordinate: usize) -> T {
        if coordinate == 2 {
            T::constant(2.0)
        } else {
            T::one()
        }
    }
}

impl<T: Real> Factored for SE2<T> {
    fn log_margin(&self) -> Option<(usize, T)> {
        self.rotation.log_margin()
    }
}

impl<T: Real> FixedLieGroup for SE2<T> {
    const DIM: usize = 3;
    const MATRIX_SIZE: usize = 3;

    #[inline]
    fn identity() -> Self {
        SE2 {
            rotation: SO2::identity(),
            translation: Vector2::zeros(),
        }
    }
}
