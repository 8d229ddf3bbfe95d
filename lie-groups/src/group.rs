//! The [`LieGroup`] trait: one vocabulary for every group of the crate.

use crate::error::check_tangent_finite;
use crate::{DenseMatrix, LieError, Metric, PointCoordinates, Real, SquareMatrix, TangentVector};
use nalgebra::DMatrix;
use num_traits::{One, Zero};
use std::fmt::Debug;

/// A matrix Lie group with closed-form exponential and logarithm.
///
/// Tangent vectors are coordinates in the Lie algebra (the vee form); `hat`
/// maps them to algebra matrices and `vee` back. Perturbations are taken on
/// the right, as in manif: `a (+) x = a exp(x)`, `b (-) a = log(a^-1 b)`.
///
/// Implementors provide the few methods the group's algebra needs; everything
/// else (`between`, `distance`, `interpolate`, the adjoint, left Jacobians, the
/// inverse Jacobians, checked maps, manif's `rplus`/`rminus`/`lplus`/`lminus`
/// and the Jacobians of every operation) is derived, and may be overridden by
/// a faster closed form. The one group-specific Jacobian without a generic
/// derivation is the action's, [`LieGroup::act_with_jacobians`].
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
/// For all elements `a`, `b`, `c`, all tangents `x`, `y` and scalars `s`
/// (equalities up to rounding), with `e = a.identity_like()`:
///
/// 1. associativity: `(a b) c = a (b c)`;
/// 2. identity: `e a = a e = a`;
/// 3. inverse: `a a^-1 = a^-1 a = e`;
/// 4. `exp(log a) = a`;
/// 5. `log(exp x) = x` for `x` inside the injectivity domain of `exp`;
/// 6. `hat` is linear, `vee(hat x) = x`, and `matrix(exp x) = expm(hat x)`,
///    the matrix exponential of the algebra element;
/// 7. `matrix` is a homomorphism: `matrix(a b) = matrix(a) matrix(b)`;
/// 8. adjoint: `a exp(x) a^-1 = exp(Ad_a x)`, and `hat(Ad_a x) = A hat(x) A^-1`
///    with `A = matrix(a)`;
/// 9. right Jacobian: `exp(x + d) = exp(x) exp(J_r(x) d + O(|d|^2))`; left
///    Jacobian: `exp(x + d) = exp(J_l(x) d + O(|d|^2)) exp(x)`; the inverse
///    Jacobians are their matrix inverses;
/// 10. action: `act(a b, p) = act(a, act(b, p))` and `act(e, p) = p`;
/// 11. metric: the hat basis is orthogonal in the Frobenius inner product, and
///     `|hat x|_F^2 = sum_i frobenius_weight(i) x_i^2`;
/// 12. distance `d(a, b) = |log(a^-1 b)|` is symmetric, zero exactly on
///     `a = b`, and left-invariant: `d(g a, g b) = d(a, b)`;
/// 13. vocabulary: `a.rplus(x) = a exp(x)`, `a.lplus(x) = exp(x) a`,
///     `a.rminus(b) = log(b^-1 a)`, `a.lminus(b) = log(a b^-1)`, so
///     `a.rplus(x).rminus(a) = x` and `a.lplus(x).lminus(a) = x` for `x` in the
///     injectivity domain;
/// 14. operation Jacobians: each `*_with_jacobian(s)` method returns the plain
///     operation's value, and its Jacobians satisfy the right-perturbation
///     expansion of [Jacobians](#jacobians) with respect to every argument;
///     for the action, `act(a exp(t), p) = act(a, p) + J_a t + O(|t|^2)` and
///     `act(a, p + d) = act(a, p) + J_p d + O(|d|^2)`.
///
/// [`testing::LawSuite`](crate::testing) checks every one of these laws
/// (behind the `testing` feature).
///
/// Elements own their data (`'static`), so that generic code can route a
/// group with batch kernels (meshes of [`GT`](crate::GT)) to them by type.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, SO3};
/// use nalgebra::Vector3;
///
/// let a = SO3::exp(&Vector3::new(0.1, 0.2, 0.3));
/// let b = SO3::exp(&Vector3::new(-0.4, 0.0, 0.5));
/// let halfway = a.interpolate(&b, 0.5);
/// assert_relative_eq!(a.distance(&halfway), 0.5 * a.distance(&b), epsilon = 1e-12);
/// assert_relative_eq!(a.compose(&a.between(&b)).matrix(), b.matrix(), epsilon = 1e-12);
/// ```
pub trait LieGroup: Clone + Debug + PartialEq + Send + Sync + Sized + 'static {
    /// The scalar type (`f32` or `f64`).
    type Scalar: Real;
    /// Tangent vectors in coordinates.
    type Tangent: TangentVector<Self::Scalar>;
    /// The group's matrix representation, which is also the type of its
    /// algebra elements.
    type Matrix: SquareMatrix<Self::Scalar>;
    /// Linear maps of the tangent space: adjoints and Jacobians.
    type Jacobian: SquareMatrix<Self::Scalar>;
    /// The points the group naturally acts on.
    type Point: PointCoordinates<Self::Scalar>;
    /// The Jacobian of [`LieGroup::act`] with respect to the element: point
    /// dimension by group dimension.
    type ActElementJacobian: DenseMatrix<Self::Scalar>;
    /// The Jacobian of [`LieGroup::act`] with respect to the point: point
    /// dimension by point dimension.
    type ActPointJacobian: DenseMatrix<Self::Scalar>;

    // Required methods.

    /// The manifold dimension (the number of tangent coordinates).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, LieGroup, Power};
    /// assert_eq!(Power::<GT>::identity(10).dim(), 60);
    /// ```
    fn dim(&self) -> usize;
    /// The group product `self * other`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup};
    /// let ab = GA::new(1.0, 2.0)?.compose(&GA::new(3.0, 4.0)?);
    /// assert_eq!((ab.u(), ab.v()), (3.0 + 1.0 * 4.0, 8.0));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// Only for groups of runtime size (`Power`), when the sizes differ.
    fn compose(&self, other: &Self) -> Self;
    /// The group inverse.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup};
    /// assert_eq!(GS::new(4.0)?.inverse().scale(), 0.25);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn inverse(&self) -> Self;
    /// The exponential map, in closed form. It does not check its input: a
    /// non-finite tangent, or one whose exponential overflows, gives a
    /// non-finite element; [`LieGroup::try_exp`] checks.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup};
    /// assert_eq!(GS::exp(&nalgebra::Vector1::new(0.0)).scale(), 1.0);
    /// ```
    ///
    /// # Panics
    /// Only for groups of runtime size, when `x` fits no element.
    fn exp(x: &Self::Tangent) -> Self;
    /// The logarithm, in closed form, inverse of `exp` on its injectivity
    /// domain.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// let w = nalgebra::Vector3::new(0.0, 3.0, 0.0);
    /// assert_relative_eq!(SO3::exp(&w).log(), w, epsilon = 1e-15);
    /// ```
    fn log(&self) -> Self::Tangent;
    /// The algebra matrix of tangent coordinates `x`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup};
    /// assert_eq!(GA::hat(&nalgebra::Vector2::new(1.0, 2.0)), nalgebra::Matrix2::new(0.0, 1.0, 0.0, 2.0));
    /// ```
    ///
    /// # Panics
    /// Only for groups of runtime size, when `x` fits no element.
    fn hat(x: &Self::Tangent) -> Self::Matrix;
    /// The tangent coordinates of an algebra matrix (entries outside the
    /// algebra's pattern are ignored).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// let w = nalgebra::Vector3::new(1.0, 2.0, 3.0);
    /// assert_eq!(SO3::vee(&SO3::hat(&w)), w);
    /// ```
    ///
    /// # Panics
    /// Only for groups of runtime size, when `m` fits no element.
    fn vee(m: &Self::Matrix) -> Self::Tangent;
    /// The matrix of this element.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup};
    /// assert_eq!(GS::new(2.0)?.matrix()[(0, 0)], 2.0);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn matrix(&self) -> Self::Matrix;
    /// This element acting on a point.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup};
    /// let a = GA::new(1.0, 2.0)?;
    /// assert_eq!(a.act(&nalgebra::Vector2::new(0.0, 1.0)), nalgebra::Vector2::new(1.0, 2.0));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// Only for groups of runtime size, when the point's size differs.
    fn act(&self, point: &Self::Point) -> Self::Point;
    /// The right Jacobian `J_r(x)` of `exp`, in closed form.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// assert_eq!(SO3::right_jacobian(&nalgebra::Vector3::<f64>::zeros()), nalgebra::Matrix3::identity());
    /// ```
    ///
    /// # Panics
    /// Only for groups of runtime size, when `x` fits no element.
    fn right_jacobian(x: &Self::Tangent) -> Self::Jacobian;
    /// Checks that the element is valid: finite, and inside the group (for
    /// example `V > 0` in G_A).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup};
    /// assert!(GA::new_unchecked(0.0, -1.0).validate().is_err());
    /// assert!(GA::new_unchecked(0.0, 1.0).validate().is_ok());
    /// ```
    ///
    /// # Errors
    /// [`LieError`] naming the first invalid part.
    fn validate(&self) -> Result<(), LieError>;

    /// [`LieGroup::validate`] of an element this group's own closed forms
    /// computed (`exp`, `compose` of valid elements), whose structure holds
    /// by construction (up to rounding), so that only the floating-point
    /// range can fail: non-finite entries, and a `V` or scale that
    /// underflowed to 0. By default all of `validate`; SO(3) (and every
    /// product and power holding it) skips the orthogonality test.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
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
    /// `act(self, p)` with its Jacobians with respect to the element (right
    /// perturbation: `act(a exp(t), p) = act(a, p) + J_a t + O(|t|^2)`) and
    /// to the point.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// use nalgebra::Vector3;
    /// let r = SO3::exp(&Vector3::new(0.1, -0.2, 0.3));
    /// let p = Vector3::new(1.0, 2.0, 3.0);
    /// let (q, j_r, j_p) = r.act_with_jacobians(&p);
    /// assert_eq!(q, r.act(&p));
    /// assert_eq!(j_p, r.matrix());
    /// assert_relative_eq!(j_r, -r.matrix() * p.cross_matrix(), epsilon = 1e-15);
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::act`].
    fn act_with_jacobians(
        &self,
        point: &Self::Point,
    ) -> (
        Self::Point,
        Self::ActElementJacobian,
        Self::ActPointJacobian,
    );

    // Provided methods.

    /// The identity element of the same size as `self`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GT, LieGroup, Power};
    /// let mesh = Power::<GT>::exp(&nalgebra::DVector::from_element(18, 0.1));
    /// assert_eq!(mesh.identity_like(), Power::identity(3));
    /// ```
    fn identity_like(&self) -> Self {
        Self::exp(&Self::Tangent::zeros(self.dim()))
    }

    /// The Frobenius weight of tangent coordinate `coordinate`: `|hat(e_i)|_F^2`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, LieGroup};
    /// let weights: Vec<f64> = (0..6).map(|i| GT::identity().frobenius_weight(i)).collect();
    /// assert_eq!(weights, [2.0, 2.0, 2.0, 1.0, 1.0, 1.0]);
    /// ```
    ///
    /// # Panics
    /// When `coordinate >= self.dim()`.
    fn frobenius_weight(&self, coordinate: usize) -> Self::Scalar {
        let mut basis = Self::Tangent::zeros(self.dim());
        basis.as_mut_slice()[coordinate] = Self::Scalar::one();
        let m = Self::hat(&basis).to_dmatrix();
        m.norm_squared()
    }

    /// The coordinate ranges of the group's independent factors: one range
    /// for a simple group, the flattened factors of a [`Product`](crate::Product)
    /// (three for G_T), one range per element of a [`Power`](crate::Power)
    /// (per triangle of a mesh). Statistics measure convergence per factor.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, LieGroup, Power};
    /// assert_eq!(GT::<f64>::identity().factor_ranges(), vec![0..3, 3..5, 5..6]);
    /// assert_eq!(Power::<GT>::identity(2).factor_ranges(), vec![0..6, 6..12]);
    /// ```
    #[allow(clippy::single_range_in_vec_init)] // one factor's range, as intended
    fn factor_ranges(&self) -> Vec<std::ops::Range<usize>> {
        vec![0..self.dim()]
    }

    /// How far this element is from the cut locus of `log` (where `log` stops
    /// being unique), with the factor that is closest: `None` for groups whose
    /// `exp` is a bijection (G_A, G_S). For SO(3) it is `pi - angle`, so a
    /// relative rotation with a small margin is about half a turn: `w` and
    /// `-w` nearly both qualify as its log.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup, SO3};
    /// let r = SO3::exp(&nalgebra::Vector3::new(0.0, 0.0, 3.0));
    /// let (factor, margin) = r.log_margin().unwrap();
    /// assert_eq!(factor, 0);
    /// approx::assert_relative_eq!(margin, std::f64::consts::PI - 3.0, epsilon = 1e-14);
    /// assert_eq!(GA::new(1.0, 2.0).unwrap().log_margin(), None);
    /// ```
    fn log_margin(&self) -> Option<(usize, Self::Scalar)> {
        None
    }

    /// The adjoint matrix `Ad_a`, with `a exp(x) a^-1 = exp(Ad_a x)`.
    ///
    /// The default derives it from the matrix representation,
    /// `Ad_a e_i = vee(A hat(e_i) A^-1)`; the groups of this crate override it
    /// with closed forms.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GA, LieGroup};
    /// use nalgebra::Vector2;
    /// let a = GA::new(0.5, 2.0)?;
    /// let x = Vector2::new(0.3, -0.1);
    /// let conjugated = a.compose(&GA::exp(&x)).compose(&a.inverse());
    /// assert_relative_eq!(conjugated.matrix(), GA::exp(&(a.adjoint() * x)).matrix(), epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn adjoint(&self) -> Self::Jacobian {
        let n = self.dim();
        let a = self.matrix().to_dmatrix();
        let a_inverse = self.inverse().matrix().to_dmatrix();
        let mut adjoint = Self::Jacobian::zeros(n);
        let mut basis = Self::Tangent::zeros(n);
        for j in 0..n {
            basis.as_mut_slice()[j] = Self::Scalar::one();
            let conjugated: DMatrix<Self::Scalar> =
                &a * Self::hat(&basis).to_dmatrix() * &a_inverse;
            let column = Self::vee(&matrix_from_dmatrix::<Self>(&conjugated));
            for (i, &value) in column.as_slice().iter().enumerate() {
                adjoint.set_entry(i, j, value);
            }
            basis.as_mut_slice()[j] = Self::Scalar::zero();
        }
        adjoint
    }

    /// The left Jacobian `J_l(x) = J_r(-x)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// let w = nalgebra::Vector3::new(0.1, 0.2, 0.3);
    /// assert_eq!(SO3::left_jacobian(&w), SO3::right_jacobian(&-w));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::right_jacobian`].
    fn left_jacobian(x: &Self::Tangent) -> Self::Jacobian {
        Self::right_jacobian(&-x.clone())
    }

    /// The inverse of the right Jacobian.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GT, LieGroup};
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

    /// The inverse of the left Jacobian, `J_l^-1(x) = J_r^-1(-x)`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SO3};
    /// let w = nalgebra::Vector3::new(1.0, -2.0, 0.5);
    /// assert_relative_eq!(SO3::left_jacobian_inverse(&w)?, SO3::right_jacobian_inverse(&-w)?, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// As [`LieGroup::right_jacobian_inverse`].
    fn left_jacobian_inverse(x: &Self::Tangent) -> Result<Self::Jacobian, LieError> {
        check_tangent_finite(x)?;
        invert_jacobian(Self::left_jacobian(x), "left")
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
    /// use lie_groups::{GT, LieGroup, Power};
    /// let x = nalgebra::DVector::from_fn(12, |i, _| 0.01 * i as f64);
    /// let (a, b) = (Power::<GT>::exp(&x), Power::<GT>::exp(&(x.clone() * -0.5)));
    /// assert_eq!(a.compose_log(&b), a.compose(&b).log());
    /// ```
    fn compose_log(&self, other: &Self) -> Self::Tangent {
        self.compose(other).log()
    }

    /// The relative element `self^-1 other`: what takes `self` to `other`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GA, LieGroup};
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
    /// use lie_groups::{GS, LieGroup};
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
    /// use lie_groups::{LieGroup, Metric, SO3};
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
    /// use lie_groups::{GS, LieGroup};
    /// let (a, b) = (GS::new(1.0)?, GS::new(4.0)?);
    /// assert_relative_eq!(a.interpolate(&b, 0.5).scale(), 2.0, epsilon = 1e-15);
    /// assert_relative_eq!(a.interpolate(&b, 1.5).scale(), 8.0, epsilon = 1e-14);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn interpolate(&self, other: &Self, t: Self::Scalar) -> Self {
        self.compose(&Self::exp(&(self.between(other).log() * t)))
    }

    /// The geodesic of [`LieGroup::interpolate`], checked: `t` must be
    /// finite, both ends valid, and the point reached a valid element.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite `t` or a point beyond the
    /// floating-point range; the ends' [`LieGroup::validate`] errors; the
    /// errors of [`LieGroup::try_exp`].
    ///
    /// # Panics
    /// As [`LieGroup::compose`] (power groups of different lengths).
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{GS, LieError, LieGroup};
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
    /// use lie_groups::{GA, LieError, LieGroup};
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

    /// The logarithm, checked: the element must be valid.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GS, LieGroup};
    /// assert!(GS::new_unchecked(-1.0).try_log().is_err());
    /// assert_eq!(GS::new(1.0)?.try_log()?[0], 0.0);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// The element's [`LieGroup::validate`] error.
    fn try_log(&self) -> Result<Self::Tangent, LieError> {
        self.validate()?;
        let x = self.log();
        check_tangent_finite(&x)?;
        Ok(x)
    }

    // manif's vocabulary (right-perturbation convention).

    /// `self (+) x = self exp(x)`: the element reached from `self` along `x`
    /// in the local frame of `self`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// let (a, x) = (SO3::exp(&nalgebra::Vector3::new(0.1, 0.2, 0.3)), nalgebra::Vector3::new(0.0, 0.5, 0.0));
    /// assert_eq!(a.rplus(&x), a.compose(&SO3::exp(&x)));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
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
    /// use lie_groups::{GA, LieGroup};
    /// let (a, x) = (GA::new(1.0, 2.0)?, nalgebra::Vector2::new(0.3, -0.4));
    /// assert_relative_eq!(a.rplus(&x).rminus(&a), x, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
    fn rminus(&self, other: &Self) -> Self::Tangent {
        other.inverse().compose_log(self)
    }

    /// `exp(x) self`: the element reached from `self` along `x` in the global
    /// frame.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// let (a, x) = (SO3::exp(&nalgebra::Vector3::new(0.1, 0.2, 0.3)), nalgebra::Vector3::new(0.0, 0.5, 0.0));
    /// assert_eq!(a.lplus(&x), SO3::exp(&x).compose(&a));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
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
    /// use lie_groups::{GA, LieGroup};
    /// let (a, x) = (GA::new(1.0, 2.0)?, nalgebra::Vector2::new(0.3, -0.4));
    /// assert_relative_eq!(a.lplus(&x).lminus(&a), x, epsilon = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
    fn lminus(&self, other: &Self) -> Self::Tangent {
        self.compose_log(&other.inverse())
    }

    /// `self other` with its Jacobians `(J_self, J_other) = (Ad(other^-1), I)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
    /// use nalgebra::{Matrix3, Vector3};
    /// let (a, b) = (SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), SO3::exp(&Vector3::new(-0.3, 0.0, 0.2)));
    /// let (ab, j_a, j_b) = a.compose_with_jacobians(&b);
    /// assert_eq!(ab, a.compose(&b));
    /// assert_eq!((j_a, j_b), (b.inverse().adjoint(), Matrix3::identity()));
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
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
    /// use lie_groups::{GA, LieGroup};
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
    /// use lie_groups::{LieGroup, SO3};
    /// let r = SO3::exp(&nalgebra::Vector3::new(0.5, -1.0, 2.0));
    /// let (w, j) = r.log_with_jacobian()?;
    /// assert_eq!((w, j), (r.log(), SO3::right_jacobian_inverse(&r.log())?));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// As [`LieGroup::right_jacobian_inverse`] at `log(self)` (a non-finite
    /// log, a singular Jacobian).
    fn log_with_jacobian(&self) -> Result<(Self::Tangent, Self::Jacobian), LieError> {
        let x = self.log();
        let jacobian = Self::right_jacobian_inverse(&x)?;
        Ok((x, jacobian))
    }

    /// `exp(x)` with its Jacobian `J_r(x)`; groups override it to share the
    /// work of the two.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{LieGroup, SO3};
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

    /// `self^-1 other` with its Jacobians `(-Ad(other^-1 self), I)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup};
    /// use nalgebra::Matrix2;
    /// let (a, b) = (GA::new(1.0, 2.0)?, GA::new(-0.5, 0.25)?);
    /// let (c, j_a, j_b) = a.between_with_jacobians(&b);
    /// assert_eq!(c, a.between(&b));
    /// assert_eq!((j_a, j_b), (-c.inverse().adjoint(), Matrix2::identity()));
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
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
    /// use lie_groups::{LieGroup, SO3};
    /// use nalgebra::Vector3;
    /// let (a, x) = (SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), Vector3::new(0.0, 0.5, 0.0));
    /// let (b, j_a, j_x) = a.rplus_with_jacobians(&x);
    /// assert_eq!(b, a.rplus(&x));
    /// assert_eq!(j_a, SO3::exp(&x).inverse().adjoint());
    /// approx::assert_relative_eq!(j_x, SO3::right_jacobian(&x), epsilon = 1e-15);
    /// ```
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
    fn rplus_with_jacobians(&self, x: &Self::Tangent) -> (Self, Self::Jacobian, Self::Jacobian) {
        let (step, j_x) = Self::exp_with_jacobian(x);
        (self.compose(&step), step.inverse().adjoint(), j_x)
    }

    /// `d = self (-) other` with its Jacobians `(J_r^-1(d), -J_l^-1(d))`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieGroup};
    /// let (a, b) = (GA::new(1.0, 2.0)?, GA::new(-0.5, 0.25)?);
    /// let (d, j_a, j_b) = a.rminus_with_jacobians(&b)?;
    /// assert_eq!(d, a.rminus(&b));
    /// assert_eq!(j_a, GA::right_jacobian_inverse(&d)?);
    /// assert_eq!(j_b, -GA::left_jacobian_inverse(&d)?);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    ///
    /// # Errors
    /// As [`LieGroup::right_jacobian_inverse`] at `d`.
    ///
    /// # Panics
    /// As [`LieGroup::compose`].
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

/// A Lie group whose dimension and matrix size are known at compile time.
///
/// # Example
///
/// ```
/// use lie_groups::{FixedLieGroup, LieGroup, GT, SO3};
/// assert_eq!(SO3::<f64>::DIM, 3);
/// assert_eq!(GT::<f64>::DIM, 6);
/// assert_eq!(SO3::<f64>::identity().matrix(), nalgebra::Matrix3::identity());
/// ```
pub trait FixedLieGroup: LieGroup {
    /// The manifold dimension.
    const DIM: usize;
    /// The size of the square matrix representation.
    const MATRIX_SIZE: usize;

    /// The identity element.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GA};
    /// assert_eq!(GA::<f64>::identity(), GA::new(0.0, 1.0).unwrap());
    /// ```
    fn identity() -> Self {
        Self::exp(&Self::Tangent::zeros(Self::DIM))
    }
}

fn invert_jacobian<J: SquareMatrix<T>, T: Real>(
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

fn matrix_from_dmatrix<G: LieGroup>(m: &DMatrix<G::Scalar>) -> G::Matrix {
    let n = m.nrows();
    let mut out = G::Matrix::zeros(n);
    for i in 0..n {
        for j in 0..n {
            out.set_entry(i, j, m[(i, j)]);
        }
    }
    out
}
