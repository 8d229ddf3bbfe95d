//! The direct product `A x B` of two fixed-size groups, nestable.

use crate::linear::{dense_block_diagonal, put_diagonal_block, take_diagonal_block};
use crate::{
    ClosedForms, DenseMatrix, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup,
    SquareMatrix, TangentVector,
};
use nalgebra::{DMatrix, SMatrix, SVector};

/// The direct product `A x B`: pairs composed factor by factor.
///
/// `D` is the product's dimension and `M` its matrix size; they must equal
/// `A::DIM + B::DIM` and `A::MATRIX_SIZE + B::MATRIX_SIZE` (checked at compile
/// time). Tangents are the concatenation `(x_A, x_B)`, matrices, adjoints and
/// Jacobians are block-diagonal, and the action is on pairs of points. Nest it
/// for more factors: [`GT`](crate::GT) is `Product<Product<SO3, GA, 5, 5>, GS, 6, 6>`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GA, GS, LieGroup, Product};
/// use nalgebra::SVector;
///
/// type Similarity = Product<GA, GS, 3, 3>;
/// let x = SVector::<f64, 3>::new(0.5, -0.2, 0.3);
/// let g = Similarity::exp(&x);
/// assert_relative_eq!(g.second().scale(), 0.3f64.exp(), epsilon = 1e-15);
/// assert_relative_eq!(g.log(), x, epsilon = 1e-15);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Product<A, B, const D: usize, const M: usize> {
    first: A,
    second: B,
}

impl<A, B, const D: usize, const M: usize> Product<A, B, D, M>
where
    A: FixedLieGroup,
    B: FixedLieGroup<Scalar = A::Scalar>,
{
    const SIZES_MATCH: () = assert!(
        D == A::DIM + B::DIM && M == A::MATRIX_SIZE + B::MATRIX_SIZE,
        "Product<A, B, D, M> needs D = A::DIM + B::DIM and M = A::MATRIX_SIZE + B::MATRIX_SIZE"
    );

    /// The pair `(first, second)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GA, GS, Product};
    /// let g = Product::<GA, GS, 3, 3>::new(GA::identity(), GS::new(2.0).unwrap());
    /// assert_eq!(g.second().scale(), 2.0);
    /// ```
    pub fn new(first: A, second: B) -> Self {
        let () = Self::SIZES_MATCH;
        Product { first, second }
    }

    /// The first factor.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GA, GS, Product};
    /// let g = Product::<GA, GS, 3, 3>::identity();
    /// assert_eq!(*g.first(), GA::identity());
    /// ```
    pub fn first(&self) -> &A {
        &self.first
    }

    /// The second factor.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GA, GS, Product};
    /// let g = Product::<GA, GS, 3, 3>::identity();
    /// assert_eq!(*g.second(), GS::identity());
    /// ```
    pub fn second(&self) -> &B {
        &self.second
    }

    /// The factors' tangents of a product tangent.
    #[inline]
    fn split(x: &SVector<A::Scalar, D>) -> (A::Tangent, B::Tangent) {
        let () = Self::SIZES_MATCH;
        let coordinates = x.as_slice();
        (
            A::Tangent::from_slice(&coordinates[..A::DIM]),
            B::Tangent::from_slice(&coordinates[A::DIM..]),
        )
    }

    /// The product tangent of the factors' tangents.
    #[inline]
    fn join(a: &A::Tangent, b: &B::Tangent) -> SVector<A::Scalar, D> {
        let mut x = SVector::<A::Scalar, D>::zeros();
        let coordinates = TangentVector::as_mut_slice(&mut x);
        coordinates[..A::DIM].copy_from_slice(a.as_slice());
        coordinates[A::DIM..].copy_from_slice(b.as_slice());
        x
    }

    fn block_diagonal<
        Q: SquareMatrix<A::Scalar>,
        P: SquareMatrix<A::Scalar>,
        R: SquareMatrix<A::Scalar>,
    >(
        a: &P,
        b: &R,
    ) -> Q {
        let mut m = Q::zeros(a.size() + b.size());
        put_diagonal_block(&mut m, 0, a);
        put_diagonal_block(&mut m, a.size(), b);
        m
    }
}

impl<A, B, const D: usize, const M: usize> LieGroup for Product<A, B, D, M>
where
    A: FixedLieGroup,
    B: FixedLieGroup<Scalar = A::Scalar>,
{
    type Scalar = A::Scalar;
    type Tangent = SVector<A::Scalar, D>;
    type Matrix = SMatrix<A::Scalar, M, M>;
    type Jacobian = SMatrix<A::Scalar, D, D>;
    type Point = (A::Point, B::Point);
    type ActElementJacobian = DMatrix<A::Scalar>;
    type ActPointJacobian = DMatrix<A::Scalar>;

    #[inline]
    fn dim(&self) -> usize {
        D
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        Product {
            first: self.first.compose(&other.first),
            second: self.second.compose(&other.second),
        }
    }

    #[inline]
    fn inverse(&self) -> Self {
        Product {
            first: self.first.inverse(),
            second: self.second.inverse(),
        }
    }

    #[inline]
    fn exp(x: &Self::Tangent) -> Self {
        let (a, b) = Self::split(x);
        Product {
            first: A::exp(&a),
            second: B::exp(&b),
        }
    }

    #[inline]
    fn log(&self) -> Self::Tangent {
        Self::join(&self.first.log(), &self.second.log())
    }

    fn hat(x: &Self::Tangent) -> Self::Matrix {
        let (a, b) = Self::split(x);
        Self::block_diagonal(&A::hat(&a), &B::hat(&b))
    }

    fn vee(m: &Self::Matrix) -> Self::Tangent {
        let a: A::Matrix = take_diagonal_block(m, 0, A::MATRIX_SIZE);
        let b: B::Matrix = take_diagonal_block(m, A::MATRIX_SIZE, B::MATRIX_SIZE);
        Self::join(&A::vee(&a), &B::vee(&b))
    }

    fn matrix(&self) -> Self::Matrix {
        Self::block_diagonal(&self.first.matrix(), &self.second.matrix())
    }

    #[inline]
    fn act(&self, point: &Self::Point) -> Self::Point {
        (self.first.act(&point.0), self.second.act(&point.1))
    }

    /// The factors' action Jacobians, block-diagonally.
    fn act_with_jacobians(
        &self,
        point: &Self::Point,
    ) -> (Self::Point, DMatrix<A::Scalar>, DMatrix<A::Scalar>) {
        let (pa, ea, qa) = self.first.act_with_jacobians(&point.0);
        let (pb, eb, qb) = self.second.act_with_jacobians(&point.1);
        (
            (pa, pb),
            dense_block_diagonal(&[ea.to_dense(), eb.to_dense()]),
            dense_block_diagonal(&[qa.to_dense(), qb.to_dense()]),
        )
    }

    fn right_jacobian(x: &Self::Tangent) -> Self::Jacobian {
        let (a, b) = Self::split(x);
        Self::block_diagonal(&A::right_jacobian(&a), &B::right_jacobian(&b))
    }

    fn adjoint(&self) -> Self::Jacobian {
        Self::block_diagonal(&self.first.adjoint(), &self.second.adjoint())
    }

    fn validate(&self) -> Result<(), LieError> {
        self.first.validate()?;
        self.second.validate()
    }
}

impl<A, B, const D: usize, const M: usize> ClosedForms for Product<A, B, D, M>
where
    A: FixedLieGroup + ClosedForms,
    B: FixedLieGroup<Scalar = A::Scalar> + ClosedForms,
{
    fn right_jacobian_inverse(x: &Self::Tangent) -> Result<Self::Jacobian, LieError> {
        let (a, b) = Self::split(x);
        Ok(Self::block_diagonal(
            &A::right_jacobian_inverse(&a)?,
            &B::right_jacobian_inverse(&b)?,
        ))
    }

    /// The factors' `exp_with_jacobian`, block-diagonally.
    fn exp_with_jacobian(x: &Self::Tangent) -> (Self, Self::Jacobian) {
        let (a, b) = Self::split(x);
        let ((ea, ja), (eb, jb)) = (A::exp_with_jacobian(&a), B::exp_with_jacobian(&b));
        (
            Product {
                first: ea,
                second: eb,
            },
            Self::block_diagonal(&ja, &jb),
        )
    }

    fn validate_computed(&self) -> Result<(), LieError> {
        self.first.validate_computed()?;
        self.second.validate_computed()
    }
}

impl<A, B, const D: usize, const M: usize> FrobeniusMetric for Product<A, B, D, M>
where
    A: FixedLieGroup + FrobeniusMetric,
    B: FixedLieGroup<Scalar = A::Scalar> + FrobeniusMetric,
{
    #[inline]
    fn frobenius_weight(&self, coordinate: usize) -> Self::Scalar {
        if coordinate < A::DIM {
            self.first.frobenius_weight(coordinate)
        } else {
            self.second.frobenius_weight(coordinate - A::DIM)
        }
    }
}

impl<A, B, const D: usize, const M: usize> Factored for Product<A, B, D, M>
where
    A: FixedLieGroup + Factored,
    B: FixedLieGroup<Scalar = A::Scalar> + Factored,
{
    fn factor_ranges(&self) -> Vec<std::ops::Range<usize>> {
        let mut ranges = self.first.factor_ranges();
        ranges.extend(
            self.second
                .factor_ranges()
                .into_iter()
                .map(|r| r.start + A::DIM..r.end + A::DIM),
        );
        ranges
    }

    fn log_margin(&self) -> Option<(usize, Self::Scalar)> {
        let first_count = self.first.factor_ranges().len();
        let second = self.second.log_margin().map(|(i, m)| (i + first_count, m));
        match (self.first.log_margin(), second) {
            (Some(a), Some(b)) => Some(if b.1 < a.1 { b } else { a }),
            (a, b) => a.or(b),
        }
    }
}

impl<A, B, const D: usize, const M: usize> FixedLieGroup for Product<A, B, D, M>
where
    A: FixedLieGroup,
    B: FixedLieGroup<Scalar = A::Scalar>,
{
    const DIM: usize = D;
    const MATRIX_SIZE: usize = M;

    #[inline]
    fn identity() -> Self {
        Self::new(A::identity(), B::identity())
    }
}
