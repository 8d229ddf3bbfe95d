//! proptest strategies for elements, tangents and points of the groups.

use crate::{FixedLieGroup, GA, GS, LieGroup, Power, Real, SO3, TangentVector};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;

/// A standard normal number (Box-Muller).
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let x = lie_groups::testing::strategies::standard_normal().new_tree(&mut runner).unwrap().current();
/// assert!(x.is_finite());
/// ```
pub fn standard_normal() -> impl Strategy<Value = f64> + Clone {
    (1e-12f64..1.0, 0.0f64..1.0)
        .prop_map(|(a, b)| (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos())
}

/// Tangents with `dim` independent `N(0, scale^2)` coordinates.
///
/// # Example
///
/// ```
/// use nalgebra::Vector3;
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let strategy = lie_groups::testing::strategies::gaussian_tangent::<f64, Vector3<f64>>(3, 1e-7);
/// let x = strategy.new_tree(&mut runner).unwrap().current();
/// assert!(x.norm() < 1e-5);
/// ```
pub fn gaussian_tangent<T: Real, V: TangentVector<T> + 'static>(
    dim: usize,
    scale: f64,
) -> BoxedStrategy<V> {
    proptest::collection::vec(standard_normal(), dim)
        .prop_map(move |c| {
            let coordinates: Vec<T> = c.iter().map(|&x| T::constant(x * scale)).collect();
            V::from_slice(&coordinates)
        })
        .boxed()
}

/// Rotations uniform (Haar) on SO(3), by Shoemake's construction of a
/// uniform unit quaternion from three uniform numbers.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let r = lie_groups::testing::strategies::so3::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(r.orthogonality_error() < 1e-14);
/// ```
pub fn so3<T: Real>() -> BoxedStrategy<SO3<T>> {
    (0.0f64..1.0, 0.0f64..1.0, 0.0f64..1.0)
        .prop_map(|(u1, u2, u3)| {
            let tau = std::f64::consts::TAU;
            let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
            let (x, y) = (a * (tau * u2).sin(), a * (tau * u2).cos());
            let (z, w) = (b * (tau * u3).sin(), b * (tau * u3).cos());
            let m = rotation_from_quaternion(w, x, y, z);
            SO3::from_matrix_unchecked(m.map(T::constant)).renormalized()
        })
        .boxed()
}

/// The rotation matrix of the unit quaternion `w + x i + y j + z k`.
///
/// # Example
///
/// ```
/// use lie_groups::testing::strategies::rotation_from_quaternion;
/// let half = std::f64::consts::FRAC_1_SQRT_2;
/// let r = rotation_from_quaternion(half, 0.0, 0.0, half); // 90 degrees about z
/// approx::assert_relative_eq!(r * nalgebra::Vector3::x(), nalgebra::Vector3::y(), epsilon = 1e-15);
/// ```
pub fn rotation_from_quaternion(w: f64, x: f64, y: f64, z: f64) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// G_A elements with `U` uniform in `[-5, 5]` and `ln V` uniform in `[-3, 3]`.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let a = lie_groups::testing::strategies::ga::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(a.v() > 0.0);
/// ```
pub fn ga<T: Real>() -> BoxedStrategy<GA<T>> {
    (-5.0f64..5.0, -3.0f64..3.0)
        .prop_map(|(u, log_v)| GA::new_unchecked(T::constant(u), T::constant(log_v.exp())))
        .boxed()
}

/// Scales with `ln s` uniform in `[-5, 5]`.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let s = lie_groups::testing::strategies::gs::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(s.scale() > 0.0);
/// ```
pub fn gs<T: Real>() -> BoxedStrategy<GS<T>> {
    (-5.0f64..5.0)
        .prop_map(|log_s| GS::new_unchecked(T::constant(log_s.exp())))
        .boxed()
}

/// Powers of `len` factors drawn from `factor`.
///
/// # Example
///
/// ```
/// use lie_groups::testing::strategies::{power, so3};
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let p = power(so3::<f64>(), 4).new_tree(&mut runner).unwrap().current();
/// assert_eq!(p.len(), 4);
/// ```
pub fn power<G: FixedLieGroup + 'static>(
    factor: BoxedStrategy<G>,
    len: usize,
) -> BoxedStrategy<Power<G>> {
    proptest::collection::vec(factor, len)
        .prop_map(Power::new)
        .boxed()
}

/// Points of R^3 with coordinates uniform in `[-10, 10]`.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let p = lie_groups::testing::strategies::point3::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(p.amax() <= 10.0);
/// ```
pub fn point3<T: Real>() -> BoxedStrategy<Vector3<T>> {
    proptest::array::uniform3(-10.0f64..10.0)
        .prop_map(|p| Vector3::from(p.map(T::constant)))
        .boxed()
}

/// Points of R^2 with coordinates uniform in `[-10, 10]`.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let p = lie_groups::testing::strategies::point2::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(p.amax() <= 10.0);
/// ```
pub fn point2<T: Real>() -> BoxedStrategy<Vector2<T>> {
    proptest::array::uniform2(-10.0f64..10.0)
        .prop_map(|p| Vector2::from(p.map(T::constant)))
        .boxed()
}

/// Scalars uniform in `[-10, 10]`.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let x = lie_groups::testing::strategies::scalar::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(x.abs() <= 10.0);
/// ```
pub fn scalar<T: Real>() -> BoxedStrategy<T> {
    (-10.0f64..10.0).prop_map(T::constant).boxed()
}

/// A number that is not finite: NaN, `+inf` or `-inf`, to feed into an
/// argument that must be checked.
///
/// # Example
///
/// ```
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let x = lie_groups::testing::strategies::non_finite::<f64>().new_tree(&mut runner).unwrap().current();
/// assert!(!x.is_finite());
/// ```
pub fn non_finite<T: Real>() -> BoxedStrategy<T> {
    prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)]
        .prop_map(T::constant)
        .boxed()
}

/// `x` with coordinate `index % x.dim()` replaced by `value`: one poisoned
/// argument position at a time.
///
/// # Example
///
/// ```
/// use lie_groups::testing::strategies::poisoned;
/// let x = poisoned(nalgebra::Vector3::new(1.0, 2.0, 3.0), 4, f64::NAN);
/// assert!(x[1].is_nan() && x[0] == 1.0 && x[2] == 3.0);
/// ```
pub fn poisoned<T: Real, V: TangentVector<T>>(mut x: V, index: usize, value: T) -> V {
    let n = x.dim();
    x.as_mut_slice()[index % n] = value;
    x
}

/// The element strategy of the four kinds a law suite samples: `uniform`
/// elements, `exp` of `N(0, 1)` tangents, `exp` of `N(0, 1e-14)` tangents
/// (near the identity) and `exp` of the `hard` tangents.
///
/// # Example
///
/// ```
/// use lie_groups::SO3;
/// use lie_groups::testing::strategies::{four_kinds, so3};
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let r = four_kinds(so3::<f64>(), 3, vec![]).new_tree(&mut runner).unwrap().current();
/// assert!(r.orthogonality_error() < 1e-12);
/// ```
pub fn four_kinds<G: LieGroup + 'static>(
    uniform: BoxedStrategy<G>,
    dim: usize,
    hard: Vec<G::Tangent>,
) -> BoxedStrategy<G>
where
    G::Tangent: 'static,
{
    let mut kinds = vec![
        uniform,
        gaussian_tangent::<G::Scalar, G::Tangent>(dim, 1.0)
            .prop_map(|x| G::exp(&x))
            .boxed(),
        gaussian_tangent::<G::Scalar, G::Tangent>(dim, 1e-7)
            .prop_map(|x| G::exp(&x))
            .boxed(),
    ];
    if !hard.is_empty() {
        kinds.push(
            proptest::sample::select(hard)
                .prop_map(|x| G::exp(&x))
                .boxed(),
        );
    }
    proptest::strategy::Union::new(kinds).boxed()
}

/// Tangents of three kinds: `N(0, 1)`, `N(0, 1e-14)` and the `hard` ones.
///
/// # Example
///
/// ```
/// use nalgebra::Vector2;
/// use lie_groups::testing::strategies::tangents;
/// use proptest::strategy::{Strategy, ValueTree};
/// use proptest::test_runner::TestRunner;
/// let mut runner = TestRunner::deterministic();
/// let x: Vector2<f64> = tangents(2, vec![Vector2::zeros()]).new_tree(&mut runner).unwrap().current();
/// assert!(x.norm().is_finite());
/// ```
pub fn tangents<T: Real, V: TangentVector<T> + 'static>(
    dim: usize,
    hard: Vec<V>,
) -> BoxedStrategy<V> {
    let mut kinds = vec![
        gaussian_tangent::<T, V>(dim, 1.0),
        gaussian_tangent::<T, V>(dim, 1e-7),
    ];
    if !hard.is_empty() {
        kinds.push(proptest::sample::select(hard).boxed());
    }
    proptest::strategy::Union::new(kinds).boxed()
}
