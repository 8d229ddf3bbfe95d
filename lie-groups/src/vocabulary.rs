//! [`LieGroupExt`]: manif's vocabulary, derived for every group.

use crate::error::check_tangent_finite;
use crate::{ClosedForms, FrobeniusMetric, LieError, Metric, SquareMatrix, TangentVector};

/// The operations every group has once it has the core [`LieGroup`](crate::LieGroup), its
/// [`ClosedForms`] and its [`FrobeniusMetric`]: manif's vocabulary
/// (`rplus`/`rminus`/`lplus`/`lminus`, `between`), geodesics and distances,
/// the left Jacobians, the checked forms, and the value of every operation
/// together with its right-perturbation Jacobians. Implemented for every
/// such group by a blanket impl; nothing here is meant to be replaced (a
/// faster closed form belongs in [`ClosedForms`]).
///
/// # Jacobians
///
/// The `*_with_jacobian(s)` methods return the value of an operation together
/// with its Jacobians, in manif's right-perturbation convention: for
/// `Y = f(X)`, `J^Y_X` is the matrix with
/// `f(X (+) t) = f(X) (+) (J^Y_X t + O(|t|^2))`, where `(+)` is `rplus` on an
/// element and `+` on a tangent vector or a point. Plain `compose`, `log`, ...
/// compute no Jacobian, so code that does not ask for them pays nothing. The
/// derivations from `Ad` and `J_r` are in `docs/math.md`.
///
/// # Laws
///
/// For all elements `a`, `b` and tangents `x`, `d` (up to rounding):
///
/// 1. vocabulary: `a.rplus(x) = a exp(x)`, `a.lplus(x) = exp(x) a`,
///    `a.rminus(b) = log(b^-1 a)`, `a.lminus(b) = log(a b^-1)`,
///    `a.between(b) = a^-1 b`, so `a.rplus(x).rminus(a) = x` and
///    `a.lplus(x).lminus(a) = x` for `x` in the injectivity domain;
/// 2. left Jacobian: `J_l(x) = J_r(-x)`, and
///    `exp(x + d) = exp(J_l(x) d + O(|d|^2)) exp(x)`; the inverse Jacobians
///    are the matrix inverses;
/// 3. geodesics: `a.interpolate(b, 0) = a`, `a.interpolate(b, 1) = b`;
/// 4. distance: `d(a, b) = |log(a^-1 b)|` is symmetric, zero exactly on
///    `a = b`, and left-invariant: `d(g a, g b) = d(a, b)`;
/// 5. operation Jacobians: each `*_with_jacobian(s)` method returns the plain
///    operation's value, and its Jacobians satisfy the right-perturbation
///    expansion of [Jacobians](#jacobians) with respect to every argument.
///
/// # Example
///
/// ```
/// use lie_groups::{LieGroup, LieGroupExt, SO3};
/// use nalgebra::Vector3;
///
/// let (a, x) = (SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), Vector3::new(0.0, 0.5, 0.0));
/// assert_eq!(a.rplus(&x), a.compose(&SO3::exp(&x)));
/// approx::assert_relative_eq!(a.rplus(&x).rminus(&a), x, epsilon = 1e-15);
/// ```
pub trait LieGroupExt: ClosedForms + FrobeniusMetric {
    /// The identity element of the same size as `self`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, LieGroup, LieGroupExt, Power};
    /// let mesh = Power::<GT>::exp(&nalgebra::DVector::from_element(18, 0.1));
    /// assert_eq!(mesh.identity_like(), Power::identity(3));
    /// ```
    fn identity_like(&self) -> Self {
        Self::exp(&Self::Tangent::zeros(self.dim()))
    }

    /// The left Jacobian `J_l(x) = J_r(-x)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, LieGroupExt, SO3};
    /// let w = nalgebra::Vector3::new(0.1, 0.2, 0.3);
    /// assert_eq!(SO3::left_jacobian(&w), SO3::right_jacobian(&-w));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::right_jacobian`](crate::LieGroup::right_jacobian).
    fn left_jacobian(x: &Self::Tangent) -> Self::Jacobian {
        Self::right_jacobian(&-x.clone())
    }

    /// The inverse of the left Jacobian, `J_l^-1(x) = J_r^-1(-x)`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{ClosedForms, LieGroup, LieGroupExt, SO3};
    /// let w = nalgebra::Vector3::new(1.0, -2.0, 0.5);
    /// assert_relative_eq!(SO3::left_jacobian_inverse(&w)?, SO3::right_jacobian_inverse(&-w)?, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ClosedForms::right_jacobian_inverse`].
    fn left_jacobian_inverse(x: &Self::Tangent) -> Result<Self::Jacobian, LieError> {
        Self::right_jacobian_inverse(&-x.clone()).map_err(LieError::mirrored)
    }

    /// The relative element `self^-1 other`: what takes `self` to `other`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GA, LieGroup, LieGroupExt};
    /// let (a, b) = (GA::new(1.0, 2.0)?, GA::new(-1.0, 0.5)?);
    /// assert_relative_eq!(a.compose(&a.between(&b)).matrix(), b.matrix(), epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn between(&self, other: &Self) -> Self {
        self.inverse().compose(other)
    }

    /// The geodesic distance of Eq. (6)-(7) of the paper: the Frobenius norm
    /// of the algebra element `log(self^-1 other)`. A true (bi-invariant)
    /// metric on SO(3) and G_S; on G_A, and so on G_T, symmetric and
    /// left-invariant but without the triangle inequality (`docs/math.md`).
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GS, LieGroup, LieGroupExt};
    /// assert_relative_eq!(GS::new(1.0)?.distance(&GS::new(std::f64::consts::E)?), 1.0, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn distance(&self, other: &Self) -> Self::Scalar {
        self.distance_with(other, &Metric::frobenius())
    }

    /// The distance `|log(self^-1 other)|` in the given metric.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, LieGroupExt, Metric, SO3};
    /// let r = SO3::exp(&nalgebra::Vector3::new(0.0, 0.0, 0.5));
    /// assert_relative_eq!(r.identity_like().distance_with(&r, &Metric::coordinate()), 0.5, epsilon = 1e-15);
    /// ```
    ///
    /// # Panics
    /// For a diagonal metric whose weight count does not divide `self.dim()`.
    fn distance_with(&self, other: &Self, metric: &Metric<Self::Scalar>) -> Self::Scalar {
        metric.norm(self, &self.inverse().compose_log(other))
    }

    /// The group geodesic `self exp(t log(self^-1 other))`: `self` at `t = 0`,
    /// `other` at `t = 1`, extrapolation for `t` outside `[0, 1]`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GS, LieGroup, LieGroupExt};
    /// let (a, b) = (GS::new(1.0)?, GS::new(4.0)?);
    /// assert_relative_eq!(a.interpolate(&b, 0.5).scale(), 2.0, epsilon = 1e-15);
    /// assert_relative_eq!(a.interpolate(&b, 1.5).scale(), 8.0, epsilon = 1e-14);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn interpolate(&self, other: &Self, t: Self::Scalar) -> Self {
        self.compose(&Self::exp(&(self.between(other).log() * t)))
    }

    /// The geodesic of [`LieGroupExt::interpolate`], checked: `t` must be
    /// finite, both ends valid, and the point reached a valid element.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite `t` or a point beyond the
    /// floating-point range; the ends' [`LieGroup::validate`](crate::LieGroup::validate) errors; the
    /// errors of [`ClosedForms::try_exp`].
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose) (power groups of different lengths).
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GS, LieError, LieGroup, LieGroupExt};
    /// let (a, b) = (GS::new(1.0)?, GS::new(4.0)?);
    /// assert_relative_eq!(a.try_interpolate(&b, 0.5)?.scale(), 2.0, epsilon = 1e-15);
    /// assert!(matches!(a.try_interpolate(&b, f64::NAN), Err(LieError::NonFinite { .. })));
    /// # Ok::<(), LieError>(())
    /// ```
    fn try_interpolate(&self, other: &Self, t: Self::Scalar) -> Result<Self, LieError> {
        crate::error::check_finite("interpolation parameter t", t)?;
        self.validate()?;
        other.validate()?;
        let point = self.compose(&Self::try_exp(&(self.between(other).try_log()? * t))?);
        point.validate()?;
        Ok(point)
    }

    /// The logarithm, checked: the element must be valid.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup, LieGroupExt};
    /// assert!(GS::new_unchecked(-1.0).try_log().is_err());
    /// assert_eq!(GS::new(1.0)?.try_log()?[0], 0.0);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// The element's [`LieGroup::validate`](crate::LieGroup::validate) error.
    fn try_log(&self) -> Result<Self::Tangent, LieError> {
        self.validate()?;
        let x = self.log();
        check_tangent_finite(&x)?;
        Ok(x)
    }

    /// `self (+) x = self exp(x)`: the element reached from `self` along `x`
    /// in the local frame of `self`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, LieGroupExt, SO3};
    /// let (a, x) = (SO3::exp(&nalgebra::Vector3::new(0.1, 0.2, 0.3)), nalgebra::Vector3::new(0.0, 0.5, 0.0));
    /// assert_eq!(a.rplus(&x), a.compose(&SO3::exp(&x)));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn rplus(&self, x: &Self::Tangent) -> Self {
        self.compose(&Self::exp(x))
    }

    /// `self (-) other = log(other^-1 self)`: the tangent in the local frame
    /// of `other` that takes `other` to `self` (manif's `X.rminus(Y)`).
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GA, LieGroup, LieGroupExt};
    /// let (a, x) = (GA::new(1.0, 2.0)?, nalgebra::Vector2::new(0.3, -0.4));
    /// assert_relative_eq!(a.rplus(&x).rminus(&a), x, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn rminus(&self, other: &Self) -> Self::Tangent {
        other.inverse().compose_log(self)
    }

    /// `exp(x) self`: the element reached from `self` along `x` in the global
    /// frame.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, LieGroupExt, SO3};
    /// let (a, x) = (SO3::exp(&nalgebra::Vector3::new(0.1, 0.2, 0.3)), nalgebra::Vector3::new(0.0, 0.5, 0.0));
    /// assert_eq!(a.lplus(&x), SO3::exp(&x).compose(&a));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn lplus(&self, x: &Self::Tangent) -> Self {
        Self::exp(x).compose(self)
    }

    /// `log(self other^-1)`: the tangent in the global frame that takes
    /// `other` to `self`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GA, LieGroup, LieGroupExt};
    /// let (a, x) = (GA::new(1.0, 2.0)?, nalgebra::Vector2::new(0.3, -0.4));
    /// assert_relative_eq!(a.lplus(&x).lminus(&a), x, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn lminus(&self, other: &Self) -> Self::Tangent {
        self.compose_log(&other.inverse())
    }

    /// `self other` with its Jacobians `(J_self, J_other) = (Ad(other^-1), I)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, LieGroupExt, SO3};
    /// use nalgebra::{Matrix3, Vector3};
    /// let (a, b) = (SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), SO3::exp(&Vector3::new(-0.3, 0.0, 0.2)));
    /// let (ab, j_a, j_b) = a.compose_with_jacobians(&b);
    /// assert_eq!(ab, a.compose(&b));
    /// assert_eq!((j_a, j_b), (b.inverse().adjoint(), Matrix3::identity()));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn compose_with_jacobians(&self, other: &Self) -> (Self, Self::Jacobian, Self::Jacobian) {
        let n = self.dim();
        (
            self.compose(other),
            other.inverse().adjoint(),
            Self::Jacobian::identity(n),
        )
    }

    /// `self^-1` with its Jacobian `-Ad(self)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup, LieGroupExt};
    /// let a = GA::new(1.0, 2.0)?;
    /// let (inverse, j) = a.inverse_with_jacobian();
    /// assert_eq!((inverse, j), (a.inverse(), -a.adjoint()));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn inverse_with_jacobian(&self) -> (Self, Self::Jacobian) {
        (self.inverse(), self.adjoint().negated())
    }

    /// `log(self)` with its Jacobian `J_r^-1(log self)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{ClosedForms, LieGroup, LieGroupExt, SO3};
    /// let r = SO3::exp(&nalgebra::Vector3::new(0.5, -1.0, 2.0));
    /// let (w, j) = r.log_with_jacobian()?;
    /// assert_eq!((w, j), (r.log(), SO3::right_jacobian_inverse(&r.log())?));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ClosedForms::right_jacobian_inverse`] at `log(self)` (a non-finite
    /// log, a singular Jacobian).
    fn log_with_jacobian(&self) -> Result<(Self::Tangent, Self::Jacobian), LieError> {
        let x = self.log();
        let jacobian = Self::right_jacobian_inverse(&x)?;
        Ok((x, jacobian))
    }

    /// `self^-1 other` with its Jacobians `(-Ad(other^-1 self), I)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup, LieGroupExt};
    /// use nalgebra::Matrix2;
    /// let (a, b) = (GA::new(1.0, 2.0)?, GA::new(-0.5, 0.25)?);
    /// let (c, j_a, j_b) = a.between_with_jacobians(&b);
    /// assert_eq!(c, a.between(&b));
    /// assert_eq!((j_a, j_b), (-c.inverse().adjoint(), Matrix2::identity()));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn between_with_jacobians(&self, other: &Self) -> (Self, Self::Jacobian, Self::Jacobian) {
        let n = self.dim();
        let between = self.between(other);
        let j_self = between.inverse().adjoint().negated();
        (between, j_self, Self::Jacobian::identity(n))
    }

    /// `self (+) x` with its Jacobians `(Ad(exp(x)^-1), J_r(x))`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, LieGroupExt, SO3};
    /// use nalgebra::Vector3;
    /// let (a, x) = (SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), Vector3::new(0.0, 0.5, 0.0));
    /// let (b, j_a, j_x) = a.rplus_with_jacobians(&x);
    /// assert_eq!(b, a.rplus(&x));
    /// assert_eq!(j_a, SO3::exp(&x).inverse().adjoint());
    /// approx::assert_relative_eq!(j_x, SO3::right_jacobian(&x), epsilon = 1e-15);
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    fn rplus_with_jacobians(&self, x: &Self::Tangent) -> (Self, Self::Jacobian, Self::Jacobian) {
        let (step, j_x) = Self::exp_with_jacobian(x);
        (self.compose(&step), step.inverse().adjoint(), j_x)
    }

    /// `d = self (-) other` with its Jacobians `(J_r^-1(d), -J_l^-1(d))`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{ClosedForms, GA, LieGroup, LieGroupExt};
    /// let (a, b) = (GA::new(1.0, 2.0)?, GA::new(-0.5, 0.25)?);
    /// let (d, j_a, j_b) = a.rminus_with_jacobians(&b)?;
    /// assert_eq!(d, a.rminus(&b));
    /// assert_eq!(j_a, GA::right_jacobian_inverse(&d)?);
    /// assert_eq!(j_b, -GA::left_jacobian_inverse(&d)?);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// As [`ClosedForms::right_jacobian_inverse`] at `d`.
    ///
    /// # Panics
    /// As [`LieGroup::compose`](crate::LieGroup::compose).
    #[allow(clippy::type_complexity)] // the value and its two Jacobians, as manif returns them
    fn rminus_with_jacobians(
        &self,
        other: &Self,
    ) -> Result<(Self::Tangent, Self::Jacobian, Self::Jacobian), LieError> {
        let d = self.rminus(other);
        let j_self = Self::right_jacobian_inverse(&d)?;
        let j_other = Self::left_jacobian_inverse(&d)?.negated();
        Ok((d, j_self, j_other))
    }
}

impl<G: ClosedForms + FrobeniusMetric> LieGroupExt for G {}
