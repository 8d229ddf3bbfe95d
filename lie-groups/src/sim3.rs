//! Sim(3), the similarities of space: rotation, translation and positive
//! scale.

use crate::error::{check_finite, check_positive};
use crate::rigid::{compose_parts, homogeneous, inverse_parts};
use crate::so3::scaled_norm;
use crate::{
    ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup, LinearAction, Real,
    SO3,
};
use nalgebra::{Complex, Matrix3, Matrix4, SMatrix, SVector, Similarity3, Translation3, Vector3};

/// The tangent coordinates of Sim(3): `(rho, theta, sigma)`.
type Vector7<T> = SVector<T, 7>;
/// The adjoints and Jacobians of Sim(3).
type Matrix7<T> = SMatrix<T, 7, 7>;

/// A similarity of space `p -> s R p + t` (`s > 0`), with matrix
/// `[[s R, t], [0, 1]]`.
///
/// Tangent coordinates are Sophus's `(rho, theta, sigma)`: the algebra
/// element `[[sigma I + [theta]x, rho], [0, 0]]`. `exp` gives
/// `R = exp(theta)`, `s = e^sigma` and `t = W rho` with
/// `W = integral_0^1 e^(u sigma) R(u theta) du`, in closed form through one
/// complex `(e^z - 1)/z`, `z = sigma + i |theta|` (`docs/math.md`); `log`
/// inverts it with `|theta| <= pi`.
///
/// The Jacobians are not in closed form here: `J_r(x) = integral_0^1
/// Ad(exp(-u x)) du` by 16-point Gauss-Legendre quadrature, exact to rounding
/// for `|sigma| + |theta|` up to about 10 and within `1e-12` relative up to
/// about 20 (the integrand is entire; the error bound is in `docs/math.md`).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{LieGroup, Sim3};
/// use nalgebra::SVector;
///
/// let x = SVector::<f64, 7>::from_column_slice(&[1.0, -2.0, 0.5, 0.1, 0.2, 0.3, 0.7]);
/// let g = Sim3::exp(&x);
/// assert_relative_eq!(g.scale(), 0.7f64.exp(), epsilon = 1e-15);
/// assert_relative_eq!(g.matrix(), Sim3::hat(&x).exp(), epsilon = 1e-14);
/// assert_relative_eq!(g.log(), x, epsilon = 1e-14);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sim3<T: Real = f64> {
    rotation: SO3<T>,
    translation: Vector3<T>,
    scale: T,
}

/// # Construction and parts
impl<T: Real> Sim3<T> {
    /// The similarity with this rotation, translation and scale, checked.
    ///
    /// # Errors
    /// The rotation's [`LieGroup::validate`] error; [`LieError::NonFinite`]
    /// for a non-finite translation; [`LieError::NotPositive`] for a scale
    /// that is not finite and positive.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, Sim3, SO3};
    /// use nalgebra::Vector3;
    /// assert_eq!(Sim3::new(SO3::identity(), Vector3::zeros(), 2.0)?.scale(), 2.0);
    /// assert!(Sim3::new(SO3::identity(), Vector3::zeros(), 0.0).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn new(rotation: SO3<T>, translation: Vector3<T>, scale: T) -> Result<Self, LieError> {
        let g = Sim3 {
            rotation,
            translation,
            scale,
        };
        g.validate()?;
        Ok(g)
    }

    /// The similarity with these parts, unchecked.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, Sim3, SO3};
    /// let g = Sim3::new_unchecked(SO3::identity(), nalgebra::Vector3::zeros(), 3.0);
    /// assert_eq!(g.scale(), 3.0);
    /// ```
    pub fn new_unchecked(rotation: SO3<T>, translation: Vector3<T>, scale: T) -> Self {
        Sim3 {
            rotation,
            translation,
            scale,
        }
    }

    /// The rotation `R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, Sim3, SO3};
    /// assert_eq!(*Sim3::<f64>::identity().rotation(), SO3::identity());
    /// ```
    pub fn rotation(&self) -> &SO3<T> {
        &self.rotation
    }

    /// The translation `t`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, Sim3};
    /// assert_eq!(*Sim3::<f64>::identity().translation(), nalgebra::Vector3::zeros());
    /// ```
    pub fn translation(&self) -> &Vector3<T> {
        &self.translation
    }

    /// The scale `s`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, Sim3};
    /// assert_eq!(Sim3::<f64>::identity().scale(), 1.0);
    /// ```
    pub fn scale(&self) -> T {
        self.scale
    }

    /// The similarity as nalgebra's `Similarity3`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, Sim3};
    /// let g = Sim3::exp(&nalgebra::SVector::<f64, 7>::from_column_slice(&[1.0, 2.0, 3.0, 0.3, -0.2, 0.1, 0.5]));
    /// assert_relative_eq!(g.to_similarity3().to_homogeneous(), g.matrix(), epsilon = 1e-14);
    /// ```
    pub fn to_similarity3(&self) -> Similarity3<T> {
        Similarity3::from_parts(
            Translation3::from(self.translation),
            self.rotation.to_unit_quaternion(),
            self.scale,
        )
    }

    /// The similarity of nalgebra's `Similarity3`, checked.
    ///
    /// # Errors
    /// As [`SO3::from_unit_quaternion`] and [`Sim3::new`].
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::{LieGroup, Sim3};
    /// use nalgebra::Vector3;
    /// let s = nalgebra::Similarity3::new(Vector3::new(1.0, 2.0, 3.0), Vector3::new(0.1, 0.2, 0.3), 2.5);
    /// assert_relative_eq!(Sim3::from_similarity3(&s)?.matrix(), s.to_homogeneous(), epsilon = 1e-14);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn from_similarity3(similarity: &Similarity3<T>) -> Result<Self, LieError> {
        Self::new(
            SO3::from_unit_quaternion(&similarity.isometry.rotation)?,
            similarity.isometry.translation.vector,
            similarity.scaling(),
        )
    }
}

/// Sim(3)'s linear part `s R`, through which it shares the rigid motions'
/// product, inverse and action ([`LinearAction`]).
#[derive(Clone, Copy)]
struct ScaledRotation<T: Real> {
    rotation: SO3<T>,
    scale: T,
}

impl<T: Real> LinearAction<T, 3> for ScaledRotation<T> {
    #[inline]
    fn then(&self, other: &Self) -> Self {
        ScaledRotation {
            rotation: self.rotation.compose(&other.rotation),
            scale: self.scale * other.scale,
        }
    }

    #[inline]
    fn inverted(&self) -> Self {
        ScaledRotation {
            rotation: self.rotation.inverse(),
            scale: T::one() / self.scale,
        }
    }

    #[inline]
    fn apply(&self, v: &Vector3<T>) -> Vector3<T> {
        self.rotation.act(v) * self.scale
    }
}

impl<T: Real> Sim3<T> {
    #[inline]
    fn linear(&self) -> ScaledRotation<T> {
        ScaledRotation {
            rotation: self.rotation,
            scale: self.scale,
        }
    }

    #[inline]
    fn of_linear(linear: ScaledRotation<T>, translation: Vector3<T>) -> Self {
        Sim3 {
            rotation: linear.rotation,
            translation,
            scale: linear.scale,
        }
    }
}

/// `phi(z) = (e^z - 1)/z = integral_0^1 e^(u z) du` for `z = sigma + i theta`:
/// `e^z - 1 = expm1(sigma) - 2 e^sigma sin^2(theta/2) + i e^sigma sin(theta)`
/// (no cancellation beyond the rounding of the result), with its Taylor
/// series below `|z| < T::SMALL_ANGLE`.
fn phi<T: Real>(sigma: T, theta: T) -> Complex<T> {
    let z = Complex::new(sigma, theta);
    if z.norm_sqr() < T::SMALL_ANGLE * T::SMALL_ANGLE {
        let coefficients = [1.0, 1.0 / 2.0, 1.0 / 6.0, 1.0 / 24.0, 1.0 / 120.0];
        return coefficients
            .iter()
            .rev()
            .fold(Complex::new(T::zero(), T::zero()), |acc, &c| {
                acc * z + Complex::new(T::constant(c), T::zero())
            });
    }
    let growth = sigma.exp();
    let (sin_half, cos_half) = (theta * T::constant(0.5)).sin_and_cos();
    let numerator = Complex::new(
        sigma.exp_m1() - T::constant(2.0) * growth * sin_half * sin_half,
        T::constant(2.0) * growth * sin_half * cos_half,
    );
    numerator / z
}

/// The unit rotation axis of `w` and its angle (`x` axis at `w = 0`, where
/// every use multiplies it by zero).
fn axis_angle<T: Real>(w: &Vector3<T>) -> (Vector3<T>, T) {
    let theta = scaled_norm(w);
    if theta > T::zero() {
        (w / theta, theta)
    } else {
        (Vector3::x(), T::zero())
    }
}

/// `a n (n . v) + Re(z) (v - n (n . v)) + Im(z) n x v`: the map that scales
/// the axis `n` by `a` and multiplies the plane normal to it by the complex
/// number `z` (with `n x` as `i`).
fn axis_plane_map<T: Real>(n: &Vector3<T>, a: T, z: Complex<T>, v: &Vector3<T>) -> Vector3<T> {
    let along = n * n.dot(v);
    along * a + (v - along) * z.re + n.cross(v) * z.im
}

/// The nodes (in `(0, 1/2)`) and weights of 16-point Gauss-Legendre on
/// `[0, 1]`; the other eight nodes are `1 - u` with the same weights.
const GAUSS_LEGENDRE_16: [(f64, f64); 8] = [
    (0.005299532504175031, 0.013576229705877029),
    (0.0277124884633837, 0.031126761969323888),
    (0.06718439880608412, 0.04757925584124645),
    (0.1222977958224985, 0.06231448562776697),
    (0.19106187779867811, 0.07479799440828841),
    (0.2709916111713863, 0.08457825969750128),
    (0.35919822461037054, 0.0913017075224618),
    (0.4524937450811813, 0.09472530522753424),
];

/// `integral_0^1 Ad(exp(u x)) du`, which is `J_l(x)` (and `J_r(-x)`).
fn integrated_adjoint<T: Real>(x: &Vector7<T>) -> Matrix7<T> {
    let mut sum = Matrix7::zeros();
    for &(u, weight) in &GAUSS_LEGENDRE_16 {
        for node in [u, 1.0 - u] {
            sum += Sim3::exp(&(x * T::constant(node))).adjoint() * T::constant(weight);
        }
    }
    sum
}

fn split<T: Real>(x: &Vector7<T>) -> (Vector3<T>, Vector3<T>, T) {
    (
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
        x[6],
    )
}

impl<T: Real> LieGroup for Sim3<T> {
    type Scalar = T;
    type Tangent = Vector7<T>;
    type Matrix = Matrix4<T>;
    type Jacobian = Matrix7<T>;
    type Point = Vector3<T>;
    type ActElementJacobian = SMatrix<T, 3, 7>;
    type ActPointJacobian = Matrix3<T>;

    #[inline]
    fn dim(&self) -> usize {
        7
    }

    #[inline]
    fn compose(&self, other: &Self) -> Self {
        let (linear, [translation]) = compose_parts(
            &self.linear(),
            &[self.translation],
            &other.linear(),
            &[other.translation],
        );
        Sim3::of_linear(linear, translation)
    }

    #[inline]
    fn inverse(&self) -> Self {
        let (linear, [translation]) = inverse_parts(&self.linear(), &[self.translation]);
        Sim3::of_linear(linear, translation)
    }

    /// `R = exp(theta)`, `s = e^sigma`, `t = W rho` with `W` scaling the axis
    /// by `phi(sigma)` and the normal plane by `phi(sigma + i |theta|)`.
    fn exp(x: &Vector7<T>) -> Self {
        let (rho, w, sigma) = split(x);
        let (axis, theta) = axis_angle(&w);
        let along = phi(sigma, T::zero()).re;
        let translation = axis_plane_map(&axis, along, phi(sigma, theta), &rho);
        Sim3 {
            rotation: SO3::exp(&w),
            translation,
            scale: sigma.exp(),
        }
    }

    /// `theta = log R`, `sigma = ln s`, `rho = W^-1 t` (the axis scaled by
    /// `1/phi(sigma)`, the plane multiplied by `1/phi(sigma + i |theta|)`,
    /// which is finite for `|theta| <= pi`).
    fn log(&self) -> Vector7<T> {
        let w = self.rotation.log();
        let sigma = self.scale.ln();
        let (axis, theta) = axis_angle(&w);
        let along = T::one() / phi(sigma, T::zero()).re;
        let plane = Complex::new(T::one(), T::zero()) / phi(sigma, theta);
        let rho = axis_plane_map(&axis, along, plane, &self.translation);
        Vector7::from_column_slice(&[rho[0], rho[1], rho[2], w[0], w[1], w[2], sigma])
    }

    fn hat(x: &Vector7<T>) -> Matrix4<T> {
        let (rho, w, sigma) = split(x);
        homogeneous(
            &(w.cross_matrix() + Matrix3::identity() * sigma),
            &[rho],
            T::zero(),
        )
    }

    fn vee(m: &Matrix4<T>) -> Vector7<T> {
        let half = T::constant(0.5);
        Vector7::from_column_slice(&[
            m[(0, 3)],
            m[(1, 3)],
            m[(2, 3)],
            (m[(2, 1)] - m[(1, 2)]) * half,
            (m[(0, 2)] - m[(2, 0)]) * half,
            (m[(1, 0)] - m[(0, 1)]) * half,
            (m[(0, 0)] + m[(1, 1)] + m[(2, 2)]) / T::constant(3.0),
        ])
    }

    fn matrix(&self) -> Matrix4<T> {
        homogeneous(
            &(self.rotation.as_matrix() * self.scale),
            &[self.translation],
            T::one(),
        )
    }

    #[inline]
    fn act(&self, point: &Vector3<T>) -> Vector3<T> {
        self.linear().apply(point) + self.translation
    }

    /// `(s R p + t, s R [I, -[p]x, p], s R)`: `exp(rho, theta, sigma) p =
    /// p + rho + theta x p + sigma p` to first order.
    fn act_with_jacobians(&self, point: &Vector3<T>) -> (Vector3<T>, SMatrix<T, 3, 7>, Matrix3<T>) {
        let linear = self.rotation.as_matrix() * self.scale;
        let mut j_element = SMatrix::<T, 3, 7>::zeros();
        j_element.fixed_view_mut::<3, 3>(0, 0).copy_from(&linear);
        j_element
            .fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-(linear * point.cross_matrix())));
        j_element
            .fixed_view_mut::<3, 1>(0, 6)
            .copy_from(&(linear * point));
        (self.act(point), j_element, linear)
    }

    fn right_jacobian(x: &Vector7<T>) -> Matrix7<T> {
        integrated_adjoint(&-x)
    }

    /// `[[s R, [t]x R, -t], [0, R, 0], [0, 0, 1]]`.
    fn adjoint(&self) -> Matrix7<T> {
        let r = self.rotation.as_matrix();
        let mut m = Matrix7::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&(r * self.scale));
        m.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(self.translation.cross_matrix() * r));
        m.fixed_view_mut::<3, 1>(0, 6).copy_from(&-self.translation);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
        m[(6, 6)] = T::one();
        m
    }

    fn validate(&self) -> Result<(), LieError> {
        self.rotation.validate()?;
        for &c in self.translation.iter() {
            check_finite("Sim(3) translation coordinate", c)?;
        }
        check_positive("Sim(3) scale", self.scale)
    }
}

impl<T: Real> ClosedForms for Sim3<T> {
    /// The rotation's finiteness (no orthogonality test, as SO(3)'s), the
    /// translation's, and a scale that is still positive and finite.
    fn validate_computed(&self) -> Result<(), LieError> {
        self.rotation.validate_computed()?;
        for &c in self.translation.iter() {
            check_finite("Sim(3) translation coordinate", c)?;
        }
        check_positive("Sim(3) scale", self.scale)
    }
}

impl<T: Real> FrobeniusMetric for Sim3<T> {
    #[inline]
    fn frobenius_weight(&self, coordinate: usize) -> T {
        match coordinate {
            0..=2 => T::one(),
            3..=5 => T::constant(2.0),
            _ => T::constant(3.0),
        }
    }
}

impl<T: Real> Factored for Sim3<T> {
    fn log_margin(&self) -> Option<(usize, T)> {
        self.rotation.log_margin()
    }
}

/// The identity is `exp(0)`, exactly (`I`, `0`, `e^0 = 1`).
impl<T: Real> FixedLieGroup for Sim3<T> {
    const DIM: usize = 7;
    const MATRIX_SIZE: usize = 4;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::LieGroupExt;

    /// The quadrature against the series `sum_k ad^k/(k+1)!`, summed far
    /// past convergence, at a moderate tangent.
    #[test]
    fn quadrature_matches_the_series() {
        let x = Vector7::from_column_slice(&[0.7, -1.2, 0.4, 0.9, -0.3, 1.5, 0.8]);
        let h = |v: &Vector7<f64>| Sim3::<f64>::hat(v);
        // ad_x e_j = vee([hat x, hat e_j]).
        let mut ad = Matrix7::zeros();
        for j in 0..7 {
            let mut e = Vector7::zeros();
            e[j] = 1.0;
            let bracket = h(&x) * h(&e) - h(&e) * h(&x);
            ad.set_column(j, &Sim3::vee(&bracket));
        }
        let mut term = Matrix7::identity();
        let mut sum = Matrix7::identity();
        for k in 1..60 {
            term = term * ad / (k as f64 + 1.0);
            sum += term;
        }
        let quadrature = Sim3::left_jacobian(&x);
        assert!((quadrature - sum).norm() <= 1e-14 * sum.norm());
    }
}
