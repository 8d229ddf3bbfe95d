//! G_A, the group of 2x2 matrices `[[1, U], [0, V]]` with `V > 0`.

use crate::error::{check_finite, check_positive, check_tangent_finite};
use crate::so3::series;
use crate::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, Real};
use nalgebra::{Matrix2, Matrix3, Vector2};

/// An element `[[1, U], [0, V]]`, `V > 0`, of the group G_A of Definition 5
/// of the paper: the in-plane shear `U` and stretch `V` of a triangle.
///
/// Tangent coordinates `(u, v)` stand for the algebra element `[[0, u], [0, v]]`;
/// `exp(u, v) = (u (e^v - 1)/v, e^v)` and `log(U, V) = (U ln V/(V - 1), ln V)`,
/// each with its series at `v = 0` (`V = 1`). The group acts on the plane by
/// its matrix: `(x, y) -> (x + U y, V y)`.
///
/// The distance `d(a, b) = |log(a^-1 b)|` is symmetric and left-invariant
/// here, but not right-invariant, and the triangle inequality fails (G_A has
/// no bi-invariant metric; see the table in `docs/math.md`, checked in
/// `tests/metric.rs`).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GA, LieGroup};
/// use nalgebra::Vector2;
///
/// let a = GA::new(0.5, 2.0)?;
/// let b = GA::new(-1.0, 0.25)?;
/// let ab = a.compose(&b);
/// assert_relative_eq!(ab.matrix(), a.matrix() * b.matrix(), epsilon = 1e-15);
/// assert_relative_eq!(GA::exp(&a.log()).matrix(), a.matrix(), epsilon = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GA<T: Real = f64> {
    u: T,
    v: T,
}

/// # Construction and parts
impl<T: Real> GA<T> {
    /// The element `[[1, u], [0, v]]`, checked.
    ///
    /// # Errors
    /// [`LieError::NonFinite`] for a non-finite entry, [`LieError::NotPositive`]
    /// for `v <= 0`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{GA, LieError};
    /// assert!(GA::new(1.0, 0.5).is_ok());
    /// assert!(matches!(GA::new(1.0, 0.0), Err(LieError::NotPositive { .. })));
    /// assert!(matches!(GA::new(f64::NAN, 1.0), Err(LieError::NonFinite { .. })));
    /// ```
    pub fn new(u: T, v: T) -> Result<Self, LieError> {
        check_finite("G_A entry U", u)?;
        check_positive("G_A entry V", v)?;
        Ok(GA { u, v })
    }

    /// The element `[[1, u], [0, v]]`, unchecked: the caller promises a finite
    /// `u` and a finite `v > 0`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GA;
    /// assert_eq!(GA::new_unchecked(1.0, 2.0).v(), 2.0);
    /// ```
    pub fn new_unchecked(u: T, v: T) -> Self {
        GA { u, v }
    }

    /// The shear entry `U`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::GA::new(3.0, 2.0).unwrap().u(), 3.0);
    /// ```
    pub fn u(&self) -> T {
        self.u
    }

    /// The stretch entry `V > 0`.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::GA::new(3.0, 2.0).unwrap().v(), 2.0);
    /// ```
    pub fn v(&self) -> T {
        self.v
    }

    /// The 3x3 embedding of the paper, `[[1, U, 0], [0, V, 0], [0, 0, 1]]`,
    /// which acts on a triangle's canonical (xy-plane) coordinates.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::GA;
    /// let m = GA::new(3.0, 2.0).unwrap().matrix3();
    /// assert_eq!(m, nalgebra::Matrix3::new(1.0, 3.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0));
    /// ```
    pub fn matrix3(&self) -> Matrix3<T> {
        let (zero, one) = (T::zero(), T::one());
        Matrix3::new(one, self.u, zero, zero, self.v, zero, zero, zero, one)
    }
}

/// `(e^v - 1)/v` and `e^v` with one transcendental call: `exp_m1` where
/// `e^v` is near 1 (so `1 + expm1` keeps full relative precision), `exp`
/// elsewhere (where `e^v - 1` does not cancel); the series below `T::SMALL_V`.
#[inline]
fn phi_and_exp<T: Real>(v: T) -> (T, T) {
    let one = T::one();
    if v.abs() < T::SMALL_V {
        (
            one + v * (T::constant(0.5) + v / T::constant(6.0)),
            one + v * (one + v * T::constant(0.5)),
        )
    } else if v.abs() <= one {
        let expm1 = v.exp_m1();
        (expm1 / v, one + expm1)
    } else {
        let e = v.exp();
        ((e - one) / v, e)
    }
}

/// `(e^v - 1 - v)/v^2`, the G_A Jacobians' off-diagonal coefficient.
fn psi<T: Real>(v: T) -> T {
    if v.abs() < T::JACOBIAN_SERIES_V {
        // sum_k v^k / (k + 2)!
        series(
            v,
            &[
                1.0 / 2.0,
                1.0 / 6.0,
                1.0 / 24.0,
                1.0 / 120.0,
                1.0 / 720.0,
                1.0 / 5040.0,
                1.0 / 40_320.0,
                1.0 / 362_880.0,
                1.0 / 3_628_800.0,
            ],
        )
    } else {
        (v.exp_m1() - v) / (v * v)
    }
}

/// `psi(v)/phi(v) = 1/v - 1/(e^v - 1)`, between 0 and 1 for every `v`.
fn psi_over_phi<T: Real>(v: T) -> T {
    if v.abs() < T::JACOBIAN_SERIES_V {
        // 1/2 - sum_k B_2k v^(2k-1) / (2k)!, the Bernoulli numbers' series.
        series(
            v,
            &[
                1.0 / 2.0,
                -1.0 / 12.0,
                0.0,
                1.0 / 720.0,
                0.0,
                -1.0 / 30_240.0,
                0.0,
                1.0 / 1_209_600.0,
                0.0,
                -1.0 / 47_900_160.0,
            ],
        )
    } else {
        T::one() / v - T::one() / v.exp_m1()
    }
}

impl<T: Real> LieGroup for GA<T> {
    type Scalar = T;
    type Tangent = Vector2<T>;
    type Matrix = Matrix2<T>;
    type Jacobian = Matrix2<T>;
    type Point = Vector2<T>;
    type ActElementJacobian = Matrix2<T>;
    type ActPointJacobian = Matrix2<T>;

    #[inline]
    fn dim(&self) -> usize {
        2
    }

    /// `(U1, V1)(U2, V2) = (U2 + U1 V2, V1 V2)`.
    #[inline]
    fn compose(&self, other: &Self) -> Self {
        GA {
            u: other.u + self.u * other.v,
            v: self.v * other.v,
        }
    }

    /// `(U, V)^-1 = (-U/V, 1/V)`.
    #[inline]
    fn inverse(&self) -> Self {
        let inverse_v = T::one() / self.v;
        GA {
            u: -self.u * inverse_v,
            v: inverse_v,
        }
    }

    #[inline]
    fn exp(x: &Vector2<T>) -> Self {
        let (phi, e) = phi_and_exp(x[1]);
        GA {
            u: x[0] * phi,
            v: e,
        }
    }

    /// `v = ln V`, `u = U v/(V - 1)`; `V - 1` is exact near `V = 1`, so the
    /// ratio `ln(1 + d)/d` is taken with `ln_1p` there, by series below
    /// `T::SMALL_V`.
    #[inline]
    fn log(&self) -> Vector2<T> {
        let one = T::one();
        let d = self.v - one;
        let (log_v, ratio) = if d.abs() < T::SMALL_V {
            let ratio = one - d * (T::constant(0.5) - d / T::constant(3.0));
            (d * ratio, ratio)
        } else {
            let log_v = if d.abs() <= T::constant(0.5) {
                d.ln_1p()
            } else {
                self.v.ln()
            };
            (log_v, log_v / d)
        };
        Vector2::new(self.u * ratio, log_v)
    }

    #[inline]
    fn hat(x: &Vector2<T>) -> Matrix2<T> {
        Matrix2::new(T::zero(), x[0], T::zero(), x[1])
    }

    #[inline]
    fn vee(m: &Matrix2<T>) -> Vector2<T> {
        Vector2::new(m[(0, 1)], m[(1, 1)])
    }

    #[inline]
    fn matrix(&self) -> Matrix2<T> {
        Matrix2::new(T::one(), self.u, T::zero(), self.v)
    }

    #[inline]
    fn act(&self, point: &Vector2<T>) -> Vector2<T> {
        Vector2::new(point[0] + self.u * point[1], self.v * point[1])
    }

    /// `(A p, [[y, U y], [0, V y]], A)` for `p = (x, y)`: `A exp(t) p = A p +
    /// A hat(t) p` to first order, and `hat(t) p = (t_u y, t_v y)`.
    #[inline]
    fn act_with_jacobians(&self, point: &Vector2<T>) -> (Vector2<T>, Matrix2<T>, Matrix2<T>) {
        let y = point[1];
        let j_element = Matrix2::new(y, self.u * y, T::zero(), self.v * y);
        (self.act(point), j_element, self.matrix())
    }

    /// `J_r(u, v) = [[phi(v), -u psi(v)], [0, 1]]`, `phi = (e^v - 1)/v`,
    /// `psi = (e^v - 1 - v)/v^2`.
    fn right_jacobian(x: &Vector2<T>) -> Matrix2<T> {
        let (phi, _) = phi_and_exp(x[1]);
        Matrix2::new(phi, -x[0] * psi(x[1]), T::zero(), T::one())
    }

    /// `Ad_(U, V) = [[1/V, U/V], [0, 1]]`.
    #[inline]
    fn adjoint(&self) -> Matrix2<T> {
        let inverse_v = T::one() / self.v;
        Matrix2::new(inverse_v, self.u * inverse_v, T::zero(), T::one())
    }

    fn validate(&self) -> Result<(), LieError> {
        check_finite("G_A entry U", self.u)?;
        check_positive("G_A entry V", self.v)
    }
}

impl<T: Real> ClosedForms for GA<T> {
    /// `J_r^-1 = [[1/phi, u psi/phi], [0, 1]]` (never singular: `phi > 0`),
    /// finite for every finite tangent: `1/phi = v/(e^v - 1)` and `psi/phi`
    /// are taken in forms that do not overflow.
    fn right_jacobian_inverse(x: &Vector2<T>) -> Result<Matrix2<T>, LieError> {
        check_tangent_finite(x)?;
        let v = x[1];
        let inverse_phi = if v.abs() < T::SMALL_V {
            T::one() / phi_and_exp(v).0
        } else {
            v / v.exp_m1()
        };
        Ok(Matrix2::new(
            inverse_phi,
            x[0] * psi_over_phi(v),
            T::zero(),
            T::one(),
        ))
    }

    /// exp and `J_r` sharing `phi(v) = (e^v - 1)/v`.
    #[inline]
    fn exp_with_jacobian(x: &Vector2<T>) -> (Self, Matrix2<T>) {
        let (phi, e) = phi_and_exp(x[1]);
        let jacobian = Matrix2::new(phi, -x[0] * psi(x[1]), T::zero(), T::one());
        (
            GA {
                u: x[0] * phi,
                v: e,
            },
            jacobian,
        )
    }
}

impl<T: Real> FrobeniusMetric for GA<T> {
    #[inline]
    fn frobenius_weight(&self, _coordinate: usize) -> T {
        T::one()
    }
}

impl<T: Real> Factored for GA<T> {}

impl<T: Real> FixedLieGroup for GA<T> {
    const DIM: usize = 2;
    const MATRIX_SIZE: usize = 2;

    #[inline]
    fn identity() -> Self {
        GA {
            u: T::zero(),
            v: T::one(),
        }
    }
}
