//! The rigid motions written once: [`Rigid`], a rotation group acting on `K`
//! translation-like columns (SE(2), SE(3), SE_2(3) and every SE_K(3) are
//! instances), and [`LinearAction`], the product law that Sim(3) shares.

use crate::error::{check_finite, check_tangent_finite};
use crate::{
    ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real, SquareMatrix,
    TangentVector,
};
use nalgebra::{AbstractRotation, Isometry, Rotation, SMatrix, SVector, Translation};
use num_traits::{One, Zero};
use std::ops::Index;

/// An invertible linear map of `R^N` that composes: the part of a motion
/// that acts on its columns (a rotation; Sim(3)'s scaled rotation).
///
/// The semidirect product's law is written once over it:
/// `(A, c) (B, d) = (A B, A d + c)`, `(A, c)^-1 = (A^-1, -A^-1 c)` and
/// `(A, c) p = A p + c`.
///
/// # Laws
///
/// `a.then(b).apply(v) = a.apply(b.apply(v))` and
/// `a.inverted().apply(a.apply(v)) = v`, up to rounding.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, LinearAction, SO3};
/// use nalgebra::Vector3;
/// let a = SO3::exp(&Vector3::new(0.1, 0.2, 0.3));
/// let b = SO3::exp(&Vector3::new(-0.3, 0.0, 0.5));
/// let v = Vector3::new(1.0, 2.0, 3.0);
/// assert_relative_eq!(a.then(&b).apply(&v), a.apply(&b.apply(&v)), epsilon = 1e-14);
/// assert_relative_eq!(a.inverted().apply(&a.apply(&v)), v, epsilon = 1e-14);
/// ```
pub trait LinearAction<T: Real, const N: usize>: Copy {
    /// The composite map `self after other`.
    fn then(&self, other: &Self) -> Self;
    /// The inverse map.
    fn inverted(&self) -> Self;
    /// The map applied to a vector.
    fn apply(&self, v: &SVector<T, N>) -> SVector<T, N>;
}

/// `(A B, A d + c)`: the product of `(A, c)` and `(B, d)`.
#[inline]
pub(crate) fn compose_parts<L: LinearAction<T, N>, T: Real, const N: usize, const K: usize>(
    a: &L,
    c: &[SVector<T, N>; K],
    b: &L,
    d: &[SVector<T, N>; K],
) -> (L, [SVector<T, N>; K]) {
    (a.then(b), std::array::from_fn(|k| a.apply(&d[k]) + c[k]))
}

/// `(A^-1, -A^-1 c)`: the inverse of `(A, c)`.
#[inline]
pub(crate) fn inverse_parts<L: LinearAction<T, N>, T: Real, const N: usize, const K: usize>(
    a: &L,
    c: &[SVector<T, N>; K],
) -> (L, [SVector<T, N>; K]) {
    let inverse = a.inverted();
    let columns = std::array::from_fn(|k| -inverse.apply(&c[k]));
    (inverse, columns)
}

/// The names a motion group shows in `Debug`, serde and its errors.
///
/// # Example
///
/// ```
/// use lie_groups::{RotationGroup, SO3};
/// assert_eq!(<SO3 as RotationGroup<3>>::NAMED_MOTIONS[1].fields, ["rotation", "position", "velocity"]);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct MotionNames {
    /// The group's name (`"SE3"`).
    pub group: &'static str,
    /// The serialized fields: `"rotation"`, then one per column.
    pub fields: &'static [&'static str],
    /// What [`LieGroup::validate`] calls a column's coordinate, one per column.
    pub coordinates: &'static [&'static str],
}

/// The closed forms of a rotation group that a rigid motion over it needs:
/// the translation map `V(w)` of `exp` (`t = V(w) rho`) and its inverse, and
/// the blocks of the motion's right Jacobian and adjoint. SO(2) and SO(3)
/// implement it; [`Rigid`] is written once over it.
///
/// With `V(w)` the translation map, the right Jacobian of a motion with
/// columns `rho_k` has `V(-w)` on each column's diagonal block, the
/// rotation's own `J_r(w)` on its block, and a coupling block
/// `Q(-rho_k, -w)` (Barfoot's `Q` for SO(3), `docs/math.md`) from each
/// column to the rotation; the adjoint has `R`, `Ad_R` and the coupling
/// `[c_k]x R` (`SO(3)`) in the same places.
///
/// # Laws
///
/// The laws of the motion groups over it, which the law suite checks on
/// SE(2), SE(3), SE_2(3) and SE_3(3): `exp` is `(exp w, V(w) rho_k)`, `log`
/// its inverse, and the Jacobian and adjoint blocks are those of the
/// motion's closed forms.
pub trait RotationGroup<const N: usize>:
    FixedLieGroup<
        Point = SVector<<Self as LieGroup>::Scalar, N>,
        Matrix = SMatrix<<Self as LieGroup>::Scalar, N, N>,
        ActPointJacobian = SMatrix<<Self as LieGroup>::Scalar, N, N>,
        ActElementJacobian = <Self as RotationGroup<N>>::Coupling,
    > + ClosedForms
    + FrobeniusMetric
    + Factored
    + Copy
{
    /// The names of the motions over this group with one column, two, ...
    /// (`SE3`, `SE23`); beyond them, numbered columns.
    const NAMED_MOTIONS: &'static [MotionNames];
    /// nalgebra's unit rotation of this group (`UnitComplex`, `UnitQuaternion`).
    type Unit: AbstractRotation<Self::Scalar, N> + From<Rotation<Self::Scalar, N>>;

    /// The rotation of nalgebra's unit rotation, checked.
    ///
    /// # Errors
    /// [`LieError`] for a non-finite or degenerate rotation.
    fn from_unit(unit: &Self::Unit) -> Result<Self, LieError>;
    /// What `exp` computes on the way that `V(w)` reuses.
    type ExpCoefficients: Copy;
    /// What `log` computes on the way that `V(w)^-1` reuses.
    type LogCoefficients: Copy;
    /// An `N x dim` block coupling a column to the rotation.
    type Coupling: Copy + Index<(usize, usize), Output = <Self as LieGroup>::Scalar>;

    /// `exp(w)` with the coefficients of `V(w)`.
    fn exp_with_coefficients(w: &Self::Tangent) -> (Self, Self::ExpCoefficients);
    /// `V(w) v`.
    fn translation_map(
        w: &Self::Tangent,
        coefficients: &Self::ExpCoefficients,
        v: &Self::Point,
    ) -> Self::Point;
    /// `log` with the coefficients of `V(w)^-1`.
    fn log_with_coefficients(&self) -> (Self::Tangent, Self::LogCoefficients);
    /// `V(w)^-1 v`, `w` the log.
    fn translation_map_inverse(
        w: &Self::Tangent,
        coefficients: &Self::LogCoefficients,
        v: &Self::Point,
    ) -> Self::Point;
    /// The diagonal blocks of the motion's right Jacobian: `V(-w)` and `J_r(w)`.
    fn right_jacobian_blocks(w: &Self::Tangent) -> (SMatrix<Self::Scalar, N, N>, Self::Jacobian);
    /// [`RotationGroup::right_jacobian_blocks`] from `exp`'s coefficients.
    fn right_jacobian_blocks_with(
        w: &Self::Tangent,
        coefficients: &Self::ExpCoefficients,
    ) -> (SMatrix<Self::Scalar, N, N>, Self::Jacobian);
    /// The right Jacobian's coupling block of column `rho`.
    fn right_coupling(rho: &Self::Point, w: &Self::Tangent) -> Self::Coupling;
    /// [`RotationGroup::right_coupling`] from `exp`'s coefficients.
    fn right_coupling_with(
        rho: &Self::Point,
        w: &Self::Tangent,
        coefficients: &Self::ExpCoefficients,
    ) -> Self::Coupling;
    /// The inverses of the diagonal blocks, `V(-w)^-1` and `J_r(w)^-1`.
    ///
    /// # Errors
    /// [`LieError::SingularJacobian`] where they are not invertible.
    fn right_jacobian_inverse_blocks(
        w: &Self::Tangent,
    ) -> Result<(SMatrix<Self::Scalar, N, N>, Self::Jacobian), LieError>;
    /// `-V^-1 Q J^-1`, the coupling block of the inverse Jacobian.
    fn coupling_inverse(
        v_inverse: &SMatrix<Self::Scalar, N, N>,
        coupling: &Self::Coupling,
        j_inverse: &Self::Jacobian,
    ) -> Self::Coupling;
    /// The adjoint's coupling block of column `c`.
    fn adjoint_coupling(&self, c: &Self::Point) -> Self::Coupling;
}

/// A rotation acts on columns as a linear map, through its own group law.
impl<R: RotationGroup<N>, const N: usize> LinearAction<R::Scalar, N> for R {
    #[inline]
    fn then(&self, other: &Self) -> Self {
        self.compose(other)
    }

    #[inline]
    fn inverted(&self) -> Self {
        self.inverse()
    }

    #[inline]
    fn apply(&self, v: &SVector<R::Scalar, N>) -> SVector<R::Scalar, N> {
        self.act(v)
    }
}

/// The names of the motion over `R` with `columns` columns.
pub(crate) fn motion_names<R: RotationGroup<N>, const N: usize>(columns: usize) -> MotionNames {
    match R::NAMED_MOTIONS.get(columns - 1) {
        Some(names) => *names,
        None => numbered_names(columns),
    }
}

/// A rotation `R` of `R^N` with `K` translation-like columns `c_k`, the
/// matrix `[[R, c_1 .. c_K], [0, I]]`: the semidirect product of the rotation
/// group with `(R^N)^K`. `D = dim R + N K` is the dimension and `M = N + K`
/// the matrix size (stable Rust cannot compute them from `K`; a wrong pair
/// fails to compile).
///
/// [`SE2`](crate::SE2), [`SE3`](crate::SE3) and [`SE23`](crate::SE23) are
/// its instances `Rigid<SO2, 2, 1, 3, 3>`, `Rigid<SO3, 3, 1, 6, 4>` and
/// `Rigid<SO3, 3, 2, 9, 5>`; SE_K(3) is `Rigid<SO3, 3, K, 3 K + 3, K + 3>`
/// (`K <= 16`). Tangent coordinates are manif's: the first column's `rho`,
/// the rotation's `w`, then the other columns' (`(rho, theta, nu)` for
/// SE_2(3)). `exp` gives `R = exp(w)` and `c_k = V(w) rho_k`; the group acts
/// on points through its first column, `p -> R p + c_1`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, Rigid, SO3};
/// use nalgebra::SVector;
///
/// // SE_3(3): a rotation with three columns.
/// type SE33 = Rigid<SO3, 3, 3, 12, 6>;
/// let x = SVector::<f64, 12>::from_fn(|i, _| 0.1 * i as f64 - 0.5);
/// let g = SE33::exp(&x);
/// assert_relative_eq!(g.matrix(), SE33::hat(&x).exp(), epsilon = 1e-13);
/// assert_relative_eq!(g.log(), x, epsilon = 1e-14);
/// ```
#[derive(Clone, Copy, PartialEq)]
pub struct Rigid<
    R: RotationGroup<N>,
    const N: usize,
    const K: usize,
    const D: usize,
    const M: usize,
> {
    rotation: R,
    columns: [SVector<R::Scalar, N>; K],
}

impl MotionNames {
    /// The names of a group, its fields and its columns' coordinates.
    pub const fn new(
        group: &'static str,
        fields: &'static [&'static str],
        coordinates: &'static [&'static str],
    ) -> Self {
        MotionNames {
            group,
            fields,
            coordinates,
        }
    }
}

/// The largest `K` the names (and so `Debug`, serde) support.
pub(crate) const MAX_COLUMNS: usize = 16;

/// The fields of a motion without names of its own: the rotation, then
/// `column_k`.
static COLUMN_FIELDS: [&str; MAX_COLUMNS + 1] = [
    "rotation",
    "column_1",
    "column_2",
    "column_3",
    "column_4",
    "column_5",
    "column_6",
    "column_7",
    "column_8",
    "column_9",
    "column_10",
    "column_11",
    "column_12",
    "column_13",
    "column_14",
    "column_15",
    "column_16",
];
/// What validate calls such a motion's column coordinates.
static COLUMN_COORDINATES: [&str; MAX_COLUMNS] = ["rigid motion column coordinate"; MAX_COLUMNS];

/// The names of a motion with `columns` unnamed columns (`SE_K(3)`, `K >= 3`).
pub(crate) fn numbered_names(columns: usize) -> MotionNames {
    MotionNames {
        group: "Rigid",
        fields: &COLUMN_FIELDS[..=columns],
        coordinates: &COLUMN_COORDINATES[..columns],
    }
}

/// # Construction and parts
impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize>
    Rigid<R, N, K, D, M>
{
    /// Refuses, at compile time, a dimension or matrix size that does not
    /// fit `K` columns.
    const SHAPE: () = assert!(
        K >= 1 && K <= MAX_COLUMNS && D == R::DIM + N * K && M == N + K,
        "Rigid<R, N, K, D, M> needs D = dim R + N K and M = N + K"
    );

    /// The motion with this rotation and these columns, unchecked.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23, SO3};
    /// use nalgebra::Vector3;
    /// let g = SE23::from_parts_unchecked(SO3::<f64>::identity(), [Vector3::x(), Vector3::y()]);
    /// assert_eq!(*g.velocity(), Vector3::y());
    /// ```
    #[inline]
    pub fn from_parts_unchecked(rotation: R, columns: [SVector<R::Scalar, N>; K]) -> Self {
        let () = Self::SHAPE;
        Rigid { rotation, columns }
    }

    /// The motion with this rotation and these columns, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`] error; [`LieError::NonFinite`]
    /// for a non-finite column coordinate.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE3, SO3};
    /// let t = nalgebra::Vector3::new(1.0, f64::NAN, 0.0);
    /// assert!(SE3::from_parts(SO3::identity(), [t]).is_err());
    /// ```
    pub fn from_parts(rotation: R, columns: [SVector<R::Scalar, N>; K]) -> Result<Self, LieError> {
        let g = Self::from_parts_unchecked(rotation, columns);
        g.validate()?;
        Ok(g)
    }

    /// The rotation `R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE3, SO3};
    /// assert_eq!(*SE3::<f64>::identity().rotation(), SO3::identity());
    /// ```
    #[inline]
    pub fn rotation(&self) -> &R {
        &self.rotation
    }

    /// The columns `c_1 .. c_K`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE23};
    /// assert_eq!(SE23::<f64>::identity().columns().len(), 2);
    /// ```
    #[inline]
    pub fn columns(&self) -> &[SVector<R::Scalar, N>; K] {
        &self.columns
    }

    /// Where column `k`'s coordinates start in a tangent: the first column
    /// before the rotation, the others after it (manif's order).
    #[inline]
    fn offset(k: usize) -> usize {
        if k == 0 { 0 } else { R::DIM + N * k }
    }

    /// The rotation's tangent and the columns' of a motion tangent.
    #[inline]
    fn split(x: &SVector<R::Scalar, D>) -> (R::Tangent, [SVector<R::Scalar, N>; K]) {
        let w = R::Tangent::from_slice(&x.as_slice()[N..N + R::DIM]);
        let columns = each(|k| SVector::from_fn(|i, _| x[Self::offset(k) + i]));
        (w, columns)
    }

    /// The motion tangent of the rotation's and the columns'.
    #[inline]
    fn join(w: &R::Tangent, columns: &[SVector<R::Scalar, N>; K]) -> SVector<R::Scalar, D> {
        let w = w.as_slice();
        // Entry by entry: the branches fold away once unrolled, where a
        // zeroed vector and copies into it would store twice.
        SVector::from_fn(|i, _| match Self::slot(i) {
            Slot::Rotation(j) => w[j],
            Slot::Column(k, j) => columns[k][j],
        })
    }

    /// Which part tangent coordinate `i` belongs to.
    #[inline]
    fn slot(i: usize) -> Slot {
        if i < N {
            Slot::Column(0, i)
        } else if i < N + R::DIM {
            Slot::Rotation(i - N)
        } else {
            let j = i - N - R::DIM;
            Slot::Column(1 + j / N, j % N)
        }
    }

    /// The block matrix of the Jacobians and the adjoint: `diagonal` on each
    /// column's block, `rotation` on the rotation's, `couplings[k]` from
    /// column `k` to the rotation.
    fn blocks(
        diagonal: &SMatrix<R::Scalar, N, N>,
        rotation: &R::Jacobian,
        couplings: &[R::Coupling; K],
    ) -> SMatrix<R::Scalar, D, D> {
        SMatrix::from_fn(|i, j| match (Self::slot(i), Self::slot(j)) {
            (Slot::Rotation(a), Slot::Rotation(b)) => rotation.entry(a, b),
            (Slot::Column(k, a), Slot::Column(l, b)) if k == l => diagonal[(a, b)],
            (Slot::Column(k, a), Slot::Rotation(b)) => couplings[k][(a, b)],
            _ => R::Scalar::zero(),
        })
    }
}

/// `[[top_left, c_1 .. c_K], [0, corner I]]`, the matrix of a motion
/// (`corner = 1`) or of an algebra element (`corner = 0`), entry by entry.
#[inline]
pub(crate) fn homogeneous<T: Real, const N: usize, const K: usize, const M: usize>(
    top_left: &SMatrix<T, N, N>,
    columns: &[SVector<T, N>; K],
    corner: T,
) -> SMatrix<T, M, M> {
    SMatrix::from_fn(|i, j| match (i < N, j < N) {
        (true, true) => top_left[(i, j)],
        (true, false) => columns[j - N][i],
        (false, _) if i == j => corner,
        (false, _) => T::zero(),
    })
}

/// `[f(0), .., f(K - 1)]` for `K >= 1`, by a plain loop: `array::map` and
/// `array::from_fn` leave `f` out of line here, which costs a tenth of a log.
#[inline(always)]
fn each<V: Copy, const K: usize>(mut f: impl FnMut(usize) -> V) -> [V; K] {
    let mut out = [f(0); K];
    for (k, v) in out.iter_mut().enumerate().skip(1) {
        *v = f(k);
    }
    out
}

/// The part a tangent coordinate belongs to: the rotation's coordinate `j`,
/// or coordinate `j` of column `k`.
#[derive(Clone, Copy)]
enum Slot {
    Rotation(usize),
    Column(usize, usize),
}

/// # The motions with one column: `SE(2)`, `SE(3)`
impl<R: RotationGroup<N>, const N: usize, const D: usize, const M: usize> Rigid<R, N, 1, D, M> {
    /// The motion with this rotation and translation, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`] error; [`LieError::NonFinite`]
    /// for a non-finite translation.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE2, SE3, SO2, SO3};
    /// use nalgebra::{Vector2, Vector3};
    /// let g = SE3::new(SO3::identity(), Vector3::new(1.0, 2.0, 3.0))?;
    /// assert_eq!(g.translation().z, 3.0);
    /// assert!(SE3::new(SO3::identity(), Vector3::new(f64::NAN, 0.0, 0.0)).is_err());
    /// assert_eq!(SE2::new(SO2::from_angle(0.5)?, Vector2::new(1.0, 2.0))?.translation().x, 1.0);
    /// assert!(SE2::new(SO2::from_cos_sin_unchecked(2.0, 0.0), Vector2::zeros()).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn new(rotation: R, translation: SVector<R::Scalar, N>) -> Result<Self, LieError> {
        Self::from_parts(rotation, [translation])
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
    #[inline]
    pub fn new_unchecked(rotation: R, translation: SVector<R::Scalar, N>) -> Self {
        Self::from_parts_unchecked(rotation, [translation])
    }

    /// The translation `t`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, SE2, SE3};
    /// assert_eq!(*SE3::<f64>::identity().translation(), nalgebra::Vector3::zeros());
    /// assert_eq!(*SE2::<f64>::identity().translation(), nalgebra::Vector2::zeros());
    /// ```
    #[inline]
    pub fn translation(&self) -> &SVector<R::Scalar, N> {
        &self.columns[0]
    }

    /// The motion as nalgebra's isometry (`Isometry2`, `Isometry3`).
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, SE3};
    /// let g = SE3::exp(&nalgebra::Vector6::new(1.0, -2.0, 0.5, 0.3, -0.2, 0.7));
    /// let p = nalgebra::Point3::new(0.5, 0.25, -1.0);
    /// assert_relative_eq!((g.to_isometry() * p).coords, g.act(&p.coords), epsilon = 1e-15);
    /// ```
    pub fn to_isometry(&self) -> Isometry<R::Scalar, R::Unit, N> {
        let rotation = Rotation::from_matrix_unchecked(self.rotation.matrix());
        Isometry::from_parts(Translation::from(self.columns[0]), rotation.into())
    }

    /// The motion of nalgebra's isometry, checked.
    ///
    /// # Errors
    /// As [`RotationGroup::from_unit`] and [`Rigid::new`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SE2;
    /// let iso = nalgebra::Isometry2::new(nalgebra::Vector2::new(1.0, 2.0), 0.3);
    /// assert_eq!(SE2::from_isometry(&iso)?.to_isometry(), iso);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_isometry(isometry: &Isometry<R::Scalar, R::Unit, N>) -> Result<Self, LieError> {
        Self::new(
            R::from_unit(&isometry.rotation)?,
            isometry.translation.vector,
        )
    }
}

impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize> LieGroup
    for Rigid<R, N, K, D, M>
{
    type Scalar = R::Scalar;
    type Tangent = SVector<R::Scalar, D>;
    type Matrix = SMatrix<R::Scalar, M, M>;
    type Jacobian = SMatrix<R::Scalar, D, D>;
    type Point = SVector<R::Scalar, N>;
    type ActElementJacobian = SMatrix<R::Scalar, N, D>;
    type ActPointJacobian = SMatrix<R::Scalar, N, N>;

    #[inline]
    fn dim(&self) -> usize {
        D
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        let (rotation, columns) = compose_parts(
            &self.rotation,
            &self.columns,
            &other.rotation,
            &other.columns,
        );
        Rigid { rotation, columns }
    }

    #[inline]
    fn inverse(&self) -> Self {
        let (rotation, columns) = inverse_parts(&self.rotation, &self.columns);
        Rigid { rotation, columns }
    }

    /// `R = exp(w)` and `c_k = V(w) rho_k`, `V` from exp's own sines.
    #[inline]
    fn exp(x: &Self::Tangent) -> Self {
        let (w, rhos) = Self::split(x);
        let (rotation, coefficients) = R::exp_with_coefficients(&w);
        let columns = each(|k| R::translation_map(&w, &coefficients, &rhos[k]));
        Self::from_parts_unchecked(rotation, columns)
    }

    /// `w = log R` and `rho_k = V(w)^-1 c_k`.
    #[inline]
    fn log(&self) -> Self::Tangent {
        let (w, coefficients) = self.rotation.log_with_coefficients();
        let rhos = each(|k| R::translation_map_inverse(&w, &coefficients, &self.columns[k]));
        Self::join(&w, &rhos)
    }

    #[inline]
    fn hat(x: &Self::Tangent) -> Self::Matrix {
        let (w, rhos) = Self::split(x);
        homogeneous(&R::hat(&w), &rhos, R::Scalar::zero())
    }

    #[inline]
    fn vee(m: &Self::Matrix) -> Self::Tangent {
        let w = R::vee(&m.fixed_view::<N, N>(0, 0).into_owned());
        let columns = each(|k| m.fixed_view::<N, 1>(0, N + k).into_owned());
        Self::join(&w, &columns)
    }

    #[inline]
    fn matrix(&self) -> Self::Matrix {
        homogeneous(&self.rotation.matrix(), &self.columns, R::Scalar::one())
    }

    #[inline]
    fn act(&self, point: &Self::Point) -> Self::Point {
        self.rotation.apply(point) + self.columns[0]
    }

    /// `(R p + c_1, [R, J_R, 0], R)` with `J_R` the rotation's own element
    /// Jacobian: `g exp(x) p = g p + R (rho_1 + w x p)` to first order.
    #[inline]
    fn act_with_jacobians(
        &self,
        point: &SVector<R::Scalar, N>,
    ) -> (
        SVector<R::Scalar, N>,
        SMatrix<R::Scalar, N, D>,
        SMatrix<R::Scalar, N, N>,
    ) {
        let (turned, j_rotation, r) = self.rotation.act_with_jacobians(point);
        let j_element = SMatrix::from_fn(|i, j| {
            if j < N {
                r[(i, j)]
            } else if j < N + R::DIM {
                j_rotation[(i, j - N)]
            } else {
                R::Scalar::zero()
            }
        });
        (turned + self.columns[0], j_element, r)
    }

    fn right_jacobian(x: &Self::Tangent) -> Self::Jacobian {
        let (w, rhos) = Self::split(x);
        let (v, j) = R::right_jacobian_blocks(&w);
        Self::blocks(&v, &j, &each(|k| R::right_coupling(&rhos[k], &w)))
    }

    /// `R` on the columns' blocks, `Ad_R` on the rotation's, and the
    /// rotation's coupling of each column (`[c]x R` for SO(3)).
    #[inline]
    fn adjoint(&self) -> Self::Jacobian {
        let couplings = each(|k| self.rotation.adjoint_coupling(&self.columns[k]));
        Self::blocks(
            &self.rotation.matrix(),
            &self.rotation.adjoint(),
            &couplings,
        )
    }

    fn validate(&self) -> Result<(), LieError> {
        self.rotation.validate()?;
        self.check_columns()
    }
}

impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize>
    Rigid<R, N, K, D, M>
{
    /// That every column's coordinates are finite (errors name the
    /// coordinate).
    fn check_columns(&self) -> Result<(), LieError> {
        let names = motion_names::<R, N>(K);
        for (c, what) in self.columns.iter().zip(names.coordinates) {
            for &coordinate in c.iter() {
                check_finite(what, coordinate)?;
            }
        }
        Ok(())
    }
}

impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize>
    ClosedForms for Rigid<R, N, K, D, M>
{
    /// The rotation's own check of a computed element (SO(3)'s skips the
    /// orthogonality test, which was a third of a batched compose) and the
    /// columns' finiteness.
    fn validate_computed(&self) -> Result<(), LieError> {
        self.rotation.validate_computed()?;
        self.check_columns()
    }

    /// `exp(x)` and `J_r(x)` from one evaluation of the rotation's sines.
    fn exp_with_jacobian(x: &Self::Tangent) -> (Self, Self::Jacobian) {
        let (w, rhos) = Self::split(x);
        let (rotation, coefficients) = R::exp_with_coefficients(&w);
        let columns = each(|k| R::translation_map(&w, &coefficients, &rhos[k]));
        let (v, j) = R::right_jacobian_blocks_with(&w, &coefficients);
        let couplings = each(|k| R::right_coupling_with(&rhos[k], &w, &coefficients));
        let g = Self::from_parts_unchecked(rotation, columns);
        (g, Self::blocks(&v, &j, &couplings))
    }

    /// `[[V^-1, -V^-1 Q J^-1], [0, J^-1]]`, the inverse of `[[V, Q], [0, J]]`
    /// block by block.
    fn right_jacobian_inverse(x: &Self::Tangent) -> Result<Self::Jacobian, LieError> {
        check_tangent_finite(x)?;
        let (w, rhos) = Self::split(x);
        let (v_inverse, j_inverse) = R::right_jacobian_inverse_blocks(&w)?;
        let couplings =
            each(|k| R::coupling_inverse(&v_inverse, &R::right_coupling(&rhos[k], &w), &j_inverse));
        Ok(Self::blocks(&v_inverse, &j_inverse, &couplings))
    }
}

impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize>
    FrobeniusMetric for Rigid<R, N, K, D, M>
{
    /// The rotation's weights on its coordinates, 1 on the columns'.
    #[inline]
    fn frobenius_weight(&self, coordinate: usize) -> R::Scalar {
        if (N..N + R::DIM).contains(&coordinate) {
            self.rotation.frobenius_weight(coordinate - N)
        } else {
            R::Scalar::one()
        }
    }
}

impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize> Factored
    for Rigid<R, N, K, D, M>
{
    fn log_margin(&self) -> Option<(usize, R::Scalar)> {
        self.rotation.log_margin()
    }
}

impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize>
    FixedLieGroup for Rigid<R, N, K, D, M>
{
    const DIM: usize = D;
    const MATRIX_SIZE: usize = M;

    #[inline]
    fn identity() -> Self {
        Self::from_parts_unchecked(R::identity(), [SVector::zeros(); K])
    }
}

/// As the derived form of a struct with the fields of
/// [`RotationGroup::NAMED_MOTIONS`] (`SE3 { rotation: .., translation: .. }`).
impl<R: RotationGroup<N>, const N: usize, const K: usize, const D: usize, const M: usize>
    std::fmt::Debug for Rigid<R, N, K, D, M>
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names = motion_names::<R, N>(K);
        let mut s = f.debug_struct(names.group);
        s.field(names.fields[0], &self.rotation);
        for (name, c) in names.fields[1..].iter().zip(&self.columns) {
            s.field(name, c);
        }
        s.finish()
    }
}

#[cfg(feature = "serde")]
mod serde_impl;
