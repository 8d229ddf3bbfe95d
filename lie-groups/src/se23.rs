//! SE_2(3), the extended poses (rotation, position, velocity): SO(3) acting
//! on two copies of R^3.

use crate::error::{check_finite, check_tangent_finite};
use crate::se3::{apply_left_jacobian, apply_left_jacobian_inverse, q_block};
use crate::{
    ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real, SE3, SO3,
};
use nalgebra::{Matrix3, Matrix5, SMatrix, SVector, Vector3};

/// The tangent coordinates of SE_2(3): `(rho, theta, nu)`.
type Vector9<T> = SVector<T, 9>;
/// The adjoints and Jacobians of SE_2(3).
type Matrix9<T> = SMatrix<T, 9, 9>;

/// An extended pose: a rotation `R`, a position `p` and a velocity `v`, with
/// the 5x5 matrix `[[R, p, v], [0, 1, 0], [0, 0, 1]]` (the group of inertial
/// navigation; Barrau and Bonnabel).
///
/// Tangent coordinates are manif's `(rho, theta, nu)`: `exp` gives
/// `R = exp(theta)`, `p = J_l(theta) rho` and `v = J_l(theta) nu`; `log`
/// inverts it with `|theta| <= pi`. The group acts on points as its pose
/// `(R, p)` does: `x -> R x + p`. The Jacobians are SE(3)'s, one `Q` block
/// per translation-like part (`docs/math.md`), right perturbations.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SE23};
/// use nalgebra::SVector;
///
/// let x = SVector::<f64, 9>::from_column_slice(&[1.0, -2.0, 0.5, 0.1, 0.2, 0.3, 0.0, 3.0, -1.0]);
/// let g = SE23::exp(&x);
/// assert_relative_eq!(g.matrix(), SE23::hat(&x).exp(), epsilon = 1e-14);
/// assert_relative_eq!(g.log(), x, epsilon = 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct SE23<T: Real = f64> {
    rotation: SO3<T>,
    position: Vector3<T>,
    velocity: Vector3<T>,
}

/// # Construction and parts
impl<T: Real> SE23<T> {
    /// The extended pose with this rotation, position and velocity, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`] error; [`LieError::NonFinite`]
    /// for a non-finite position or velocity coordinate.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23, SO3};
    /// use nalgebra::Vector3;
    /// let g = SE23::new(SO3::identity(), Vector3::new(1.0, 2.0, 3.0), Vector3::zeros())?;
    /// assert_eq!(g.position().y, 2.0);
    /// assert!(SE23::new(SO3::identity(), Vector3::zeros(), Vector3::new(0.0, f64::INFINITY, 0.0)).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn new(
        rotation: SO3<T>,
        position: Vector3<T>,
        velocity: Vector3<T>,
    ) -> Result<Self, LieError> {
        let g = SE23 {
            rotation,
            position,
            velocity,
        };
        g.validate()?;
        Ok(g)
    }

    /// The extended pose with these parts, unchecked.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23, SO3};
    /// use nalgebra::Vector3;
    /// let g = SE23::new_unchecked(SO3::identity(), Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0));
    /// assert_eq!(g.velocity().x, 1.0);
    /// ```
    pub fn new_unchecked(rotation: SO3<T>, position: Vector3<T>, velocity: Vector3<T>) -> Self {
        SE23 {
            rotation,
            position,
            velocity,
        }
    }

    /// The rotation `R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23, SO3};
    /// assert_eq!(*SE23::<f64>::identity().rotation(), SO3::identity());
    /// ```
    pub fn rotation(&self) -> &SO3<T> {
        &self.rotation
    }

    /// The position `p`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23};
    /// assert_eq!(*SE23::<f64>::identity().position(), nalgebra::Vector3::zeros());
    /// ```
    pub fn position(&self) -> &Vector3<T> {
        &self.position
    }

    /// The velocity `v`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23};
    /// assert_eq!(*SE23::<f64>::identity().velocity(), nalgebra::Vector3::zeros());
    /// ```
    pub fn velocity(&self) -> &Vector3<T> {
        &self.velocity
    }

    /// The pose `(R, p)`, dropping the velocity.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, LieGroup, SE23, SO3};
    /// use nalgebra::Vector3;
    /// let g = SE23::new_unchecked(SO3::identity(), Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.0, 5.0, 0.0));
    /// assert_eq!(g.pose().act(&Vector3::zeros()), Vector3::new(1.0, 0.0, 0.0));
    /// ```
    pub fn pose(&self) -> SE3<T> {
        SE3::new_unchecked(self.rotation, self.position)
    }
}

fn split<T: Real>(x: &Vector9<T>) -> (Vector3<T>, Vector3<T>, Vector3<T>) {
    (
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
        Vector3::new(x[6], x[7], x[8]),
    )
}

fn join<T: Real>(a: &Vector3<T>, b: &Vector3<T>, c: &Vector3<T>) -> Vector9<T> {
    Vector9::from_column_slice(&[a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]])
}

/// `[[d, u, 0], [0, d, 0], [0, l, d]]`, the shape of the SE_2(3) adjoint and
/// Jacobians in `(rho, theta, nu)` order.
fn blocks<T: Real>(d: &Matrix3<T>, u: &Matrix3<T>, l: &Matrix3<T>) -> Matrix9<T> {
    let mut m = Matrix9::zeros();
    for k in 0..3 {
        m.fixed_view_mut::<3, 3>(3 * k, 3 * k).copy_from(d);
    }
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(u);
    m.fixed_view_mut::<3, 3>(6, 3).copy_from(l);
    m
}

/// `[[J, Q(rho), 0], [0, J, 0], [0, Q(nu), J]]` at `sign x` (`-1`: right,
/// `1`: left).
fn jacobian<T: Real>(x: &Vector9<T>, sign: T) -> Matrix9<T> {
    let (rho, w, nu) = split(x);
    let q_rho = q_block(&(rho * sign), &(w * sign));
    let q_nu = q_block(&(nu * sign), &(w * sign));
    blocks(&SO3::jacobian(&w, sign), &q_rho, &q_nu)
}

/// The inverse of [`jacobian`]: each `Q` block becomes `-J^-1 Q J^-1`.
fn jacobian_inverse<T: Real>(
    x: &Vector9<T>,
    sign: T,
    which: &'static str,
) -> Result<Matrix9<T>, LieError> {
    check_tangent_finite(x)?;
    let (rho, w, nu) = split(x);
    let j = SO3::jacobian_inverse(&w, -sign, which)?;
    let q_rho = q_block(&(rho * sign), &(w * sign));
    let q_nu = q_block(&(nu * sign), &(w * sign));
    Ok(blocks(&j, &(-(j * q_rho * j)), &(-(j * q_nu * j))))
}

impl<T: Real> LieGroup for SE23<T> {
    type Scalar = T;
    type Tangent = Vector9<T>;
    type Matrix = Matrix5<T>;
    type Jacobian = Matrix9<T>;
    type Point = Vector3<T>;
    type ActElementJacobian = SMatrix<T, 3, 9>;
    type ActPointJacobian = Matrix3<T>;

    #[inline]
    fn dim(&self) -> usize {
        9
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        SE23 {
            rotation: self.rotation.compose(&other.rotation),
            position: self.rotation.act(&other.position) + self.position,
            velocity: self.rotation.act(&other.velocity) + self.velocity,
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        SE23 {
            position: -rotation.act(&self.position),
            velocity: -rotation.act(&self.velocity),
            rotation,
        }
    }

    #[inline]
    fn exp(x: &Vector9<T>) -> Self {
        let (rho, w, nu) = split(x);
        let (rotation, alpha, beta) = SO3::exp_with_coefficients(&w);
        SE23 {
            rotation,
            position: apply_left_jacobian(&w, alpha, beta, &rho),
            velocity: apply_left_jacobian(&w, alpha, beta, &nu),
        }
    }

    /// `theta = log R`, `rho = J_l(theta)^-1 p`, `nu = J_l(theta)^-1 v`.
    #[inline]
    fn log(&self) -> Vector9<T> {
        let (w, sine, cosine) = self.rotation.log_with_sine_cosine();
        join(
            &apply_left_jacobian_inverse(&w, sine, cosine, &self.position),
            &w,
            &apply_left_jacobian_inverse(&w, sine, cosine, &self.velocity),
        )
    }

    fn hat(x: &Vector9<T>) -> Matrix5<T> {
        let (rho, w, nu) = split(x);
        let mut m = Matrix5::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w.cross_matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&rho);
        m.fixed_view_mut::<3, 1>(0, 4).copy_from(&nu);
        m
    }

    fn vee(m: &Matrix5<T>) -> Vector9<T> {
        let half = T::constant(0.5);
        join(
            &Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
            &Vector3::new(
                (m[(2, 1)] - m[(1, 2)]) * half,
                (m[(0, 2)] - m[(2, 0)]) * half,
                (m[(1, 0)] - m[(0, 1)]) * half,
            ),
            &Vector3::new(m[(0, 4)], m[(1, 4)], m[(2, 4)]),
        )
    }

    fn matrix(&self) -> Matrix5<T> {
        let mut m = Matrix5::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(self.rotation.as_matrix());
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.position);
        m.fixed_view_mut::<3, 1>(0, 4).copy_from(&self.velocity);
        m
    }

    #[inline]
    fn act(&self, point: &Vector3<T>) -> Vector3<T> {
        self.rotation.act(point) + self.position
    }

    /// `(R x + p, [R, -R [x]x, 0], R)`.
    fn act_with_jacobians(&self, point: &Vector3<T>) -> (Vector3<T>, SMatrix<T, 3, 9>, Matrix3<T>) {
        let r = *self.rotation.as_matrix();
        let mut j_element = SMatrix::<T, 3, 9>::zeros();
        j_element.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
        j_element
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(r * point.cross_matrix())));
        (self.act(point), j_element, r)
    }

    fn right_jacobian(x: &Vector9<T>) -> Matrix9<T> {
        jacobian(x, -T::one())
    }

    /// `[[R, [p]x R, 0], [0, R, 0], [0, [v]x R, R]]`.
    fn adjoint(&self) -> Matrix9<T> {
        let r = self.rotation.as_matrix();
        blocks(
            r,
            &(self.position.cross_matrix() * r),
            &(self.velocity.cross_matrix() * r),
        )
    }

    fn validate(&self) -> Result<(), LieError> {
        self.rotation.validate()?;
        for &c in self.position.iter() {
            check_finite("SE_2(3) position coordinate", c)?;
        }
        for &c in self.velocity.iter() {
            check_finite("SE_2(3) velocity coordinate", c)?;
        }
        Ok(())
    }
}

impl<T: Real> ClosedForms for SE23<T> {
    fn right_jacobian_inverse(x: &Vector9<T>) -> Result<Matrix9<T>, LieError> {
        jacobian_inverse(x, -T::one(), "right")
    }
}

impl<T: Real> FrobeniusMetric for SE23<T> {
    #[inline]
    fn frobenius_weight(&self, coordinate: usize) -> T {
        if (3..6).contains(&coordinate) {
            T::constant(2.0)
        } else {
            T::one()
        }
    }
}

impl<T: Real> Factored for SE23<T> {
    fn log_margin(&self) -> Option<(usize, T)> {
        self.rotation.log_margin()
    }
}

impl<T: Real> FixedLieGroup for SE23<T> {
    const DIM: usize = 9;
    const MATRIX_SIZE: usize = 5;

    #[inline]
    fn identity() -> Self {
        SE23 {
            rotation: SO3::identity(),
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
        }
    }
}
