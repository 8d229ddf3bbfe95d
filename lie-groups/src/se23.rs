//! SE_2(3), the extended poses (rotation, position, velocity): SO(3) acting
//! on two copies of R^3, as a [`Rigid`] motion with two columns.

use crate::{LieError, Real, Rigid, SE3, SO3};
use nalgebra::Vector3;

/// An extended pose: a rotation `R`, a position `p` and a velocity `v`, with
/// the 5x5 matrix `[[R, p, v], [0, 1, 0], [0, 0, 1]]` (the group of inertial
/// navigation; Barrau and Bonnabel).
///
/// Tangent coordinates are manif's `(rho, theta, nu)`: `exp` gives
/// `R = exp(theta)`, `p = J_l(theta) rho` and `v = J_l(theta) nu`; `log`
/// inverts it with `|theta| <= pi`. The group acts on points as its pose
/// `(R, p)` does: `x -> R x + p`. The Jacobians are SE(3)'s, one `Q` block
/// per translation-like part (`docs/math.md`), right perturbations. One
/// instance of [`Rigid`], which holds the group's operations.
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
pub type SE23<T = f64> = Rigid<SO3<T>, 3, 2, 9, 5>;

/// # Construction and parts
impl<T: Real> SE23<T> {
    /// The extended pose with this rotation, position and velocity, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`](crate::LieGroup::validate)
    /// error; [`LieError::NonFinite`] for a non-finite position or velocity
    /// coordinate.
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
        Self::from_parts(rotation, [position, velocity])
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
        Self::from_parts_unchecked(rotation, [position, velocity])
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
        &self.columns()[0]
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
        &self.columns()[1]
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
        SE3::new_unchecked(*self.rotation(), *self.position())
    }
}
