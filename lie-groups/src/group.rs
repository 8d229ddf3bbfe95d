//! The core [`LieGroup`] trait: what every group must define.
//!
//! The rest of the vocabulary is layered on top, in traits of their own:
//! [`ClosedForms`](crate::ClosedForms) (derived operations a group may give in
//! closed form), [`LieGroupExt`](crate::LieGroupExt) (manif's vocabulary,
//! derived for every group), [`FrobeniusMetric`](crate::FrobeniusMetric) (the
//! metric's weights) and [`Factored`](crate::Factored) (what statistics need).

use crate::{DenseMatrix, LieError, PointCoordinates, Real, SquareMatrix, TangentVector};
use nalgebra::DMatrix;
use num_traits::{One, Zero};
use std::fmt::Debug;

/// A matrix Lie group with closed-form exponential and logarithm: the
/// methods a group must define, and nothing that can be derived from them.
///
/// Tangent vectors are coordinates in the Lie algebra (the vee form); `hat`
/// maps them to algebra matrices and `vee` back. Perturbations are taken on
/// the right, as in manif: `a (+) x = a exp(x)`, `b (-) a = log(a^-1 b)`.
///
/// A new group implements this trait (twelve methods; [`LieGroup::adjoint`]
/// has a generic default) and, usually with empty bodies,
/// [`ClosedForms`](crate::ClosedForms), [`FrobeniusMetric`](crate::FrobeniusMetric)
/// and [`Factored`](crate::Factored); it then has the whole vocabulary of
/// [`LieGroupExt`](crate::LieGroupExt) (`rplus`, `rminus`, `between`,
/// `interpolate`, `distance`, the Jacobians of every operation, the checked
/// forms) and can be checked by the law suite (as `lie-groups/tests/law_suite_detects.rs`
/// checks a group of its own).
///
/// # Laws
///
/// For all elements `a`, `b`, `c`, all tangents `x`, `d` and points `p`
/// (equalities up to rounding), with `e = exp(0)`:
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
/// 9. right Jacobian: `exp(x + d) = exp(x) exp(J_r(x) d + O(|d|^2))`;
/// 10. action: `act(a b, p) = act(a, act(b, p))` and `act(e, p) = p`, with
///     the Jacobians of [`LieGroup::act_with_jacobians`]:
///     `act(a exp(t), p) = act(a, p) + J_a t + O(|t|^2)` and
///     `act(a, p + d) = act(a, p) + J_p d + O(|d|^2)`;
/// 11. `validate` accepts every element the closed forms compute from
///     tangents whose exponentials are finite and in range.
///
/// [`testing::LawSuite`](crate::testing) checks these laws and those of the
/// layered traits (behind the `testing` feature).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, LieGroupExt, SO3};
/// use nalgebra::Vector3;
///
/// let a = SO3::exp(&Vector3::new(0.1, 0.2, 0.3));
/// let b = SO3::exp(&Vector3::new(-0.4, 0.0, 0.5));
/// let halfway = a.interpolate(&b, 0.5);
/// assert_relative_eq!(a.distance(&halfway), 0.5 * a.distance(&b), epsilon = 1e-12);
/// assert_relative_eq!(a.compose(&a.between(&b)).matrix(), b.matrix(), epsilon = 1e-12);
/// ```
pub trait LieGroup: Clone + Debug + PartialEq + Send + Sync + Sized {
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
    /// non-finite element; [`ClosedForms::try_exp`](crate::ClosedForms::try_exp) checks.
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
