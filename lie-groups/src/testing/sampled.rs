//! The samples a law suite draws for each group of the crate.

use super::samples::SampleSet;
use super::strategies;
use crate::{
    Factored, FixedLieGroup, GA, GS, LieGroup, LieGroupExt, Power, Product, Real, Rigid, Rn, SE2,
    SO2, SO3, Sim3, TangentVector,
};
use nalgebra::{SVector, Vector1, Vector2, Vector3};
use proptest::prelude::*;

/// How to sample a group for [`LawSuite::for_group`](super::LawSuite::for_group).
///
/// # Example
///
/// ```
/// use lie_groups::GA;
/// use lie_groups::testing::Sampled;
/// // v = 0, each side of the series thresholds, each side of |v| = 1, ...
/// assert!(GA::<f64>::hard_tangents().len() > 20);
/// assert!(GA::<f64>::sample_set(lie_groups::testing::SampleSet::Thresholds).len() > 20);
/// ```
pub trait Sampled: LieGroupExt + Factored + 'static {
    /// Random elements spread over a bounded part of the group.
    fn uniform() -> BoxedStrategy<Self>;
    /// Points the group acts on.
    fn points() -> BoxedStrategy<Self::Point>;
    /// The tangent dimension of the sampled elements.
    fn sample_dim() -> usize;
    /// Tangents at the numerically hard places of `exp` and `log` of one
    /// named set (empty where the group has no such place).
    fn sample_set(set: SampleSet) -> Vec<Self::Tangent>;
    /// Tangents at all the numerically hard places: every [`SampleSet`].
    fn hard_tangents() -> Vec<Self::Tangent> {
        SampleSet::ALL
            .iter()
            .flat_map(|&set| Self::sample_set(set))
            .collect()
    }
    /// Whether `x` is inside the injectivity domain of `exp`, so that
    /// `log(exp x) = x` must hold.
    fn in_injectivity_domain(_x: &Self::Tangent) -> bool {
        true
    }
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|c| c / n)
}

impl<T: Real> Sampled for SO3<T> {
    fn uniform() -> BoxedStrategy<Self> {
        strategies::so3()
    }
    fn points() -> BoxedStrategy<Vector3<T>> {
        strategies::point3()
    }
    fn sample_dim() -> usize {
        3
    }
    /// Angles about several axes. Near zero: 0, subnormal, tiny. Near pi:
    /// within `1e-6`, `1e-9`, `1e-12` of `pi`, and `pi`. Thresholds: each side
    /// of `T::SMALL_ANGLE` (exp's series) and of `2 atan(T::SMALL_ANGLE / 2)`
    /// (the log's series in `tan(theta/2)`), of `T::JACOBIAN_SERIES_ANGLE`, of
    /// `pi / 2` and `2 pi / 3` (where the log's pivot leaves the trace about
    /// the coordinate axes and about `(-1, 1, -1)`; `pi / 2` is also its half
    /// angle's octant), and of the angles where the log's arctangent changes
    /// its reduction (`tan(theta/2)` or `cot(theta/2)` at `7/16` and `11/16`).
    fn sample_set(set: SampleSet) -> Vec<Vector3<T>> {
        let pi = std::f64::consts::PI;
        let small = T::SMALL_ANGLE.as_f64();
        let series = T::JACOBIAN_SERIES_ANGLE.as_f64();
        let sides = |a: f64, d: f64| [a * (1.0 - d), a * (1.0 + d)];
        let angles: Vec<f64> = match set {
            SampleSet::NearZero => vec![0.0, 1e-310, 1e-200, 1e-12],
            SampleSet::NearPi => vec![pi - 1e-6, pi - 1e-9, pi - 1e-12, pi],
            SampleSet::Thresholds => [
                sides(small, 1e-6),
                sides(series, 1e-6),
                [pi / 2.0 - 1e-9, pi / 2.0 + 1e-9],
                [2.0 * pi / 3.0 - 1e-9, 2.0 * pi / 3.0 + 1e-9],
                sides(2.0 * (small / 2.0).atan(), 1e-6),
                sides(2.0 * (7.0f64 / 16.0).atan(), 1e-6),
                sides(2.0 * (11.0f64 / 16.0).atan(), 1e-6),
                sides(pi - 2.0 * (11.0f64 / 16.0).atan(), 1e-6),
                sides(pi - 2.0 * (7.0f64 / 16.0).atan(), 1e-6),
            ]
            .concat(),
            SampleSet::Large => vec![],
        };
        let axes = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, -1.0],
            unit([1.0, 2.0, 3.0]),
            unit([-1.0, 1.0, -1.0]),
            unit([1e-3, -1.0, 2e-3]),
        ];
        angles
            .iter()
            .flat_map(|&angle| {
                axes.iter()
                    .map(move |axis| Vector3::from(axis.map(|c| T::constant(c * angle))))
            })
            .collect()
    }
    /// `|w| < pi - sqrt(eps)`: at `pi` itself `w` and `-w` are both logs.
    fn in_injectivity_domain(w: &Vector3<T>) -> bool {
        w.norm() < T::pi() - T::EPSILON.sqrt()
    }
}

impl<T: Real> Sampled for GA<T> {
    fn uniform() -> BoxedStrategy<Self> {
        strategies::ga()
    }
    fn points() -> BoxedStrategy<Vector2<T>> {
        strategies::point2()
    }
    fn sample_dim() -> usize {
        2
    }
    /// `v` (with both signs, each with `u` at 0, 1 and -3). Near zero: 0,
    /// subnormal, tiny, within `1e-9` of 0. Thresholds: each side of
    /// `T::SMALL_V` (in `v` for exp, in `V - 1` for log), of
    /// `T::JACOBIAN_SERIES_V`, of `|v| = 1` (exp's branch) and of
    /// `|V - 1| = 1/2` (log's branch).
    fn sample_set(set: SampleSet) -> Vec<Vector2<T>> {
        let small = T::SMALL_V.as_f64();
        let series = T::JACOBIAN_SERIES_V.as_f64();
        let vs = match set {
            SampleSet::NearZero => vec![0.0, 1e-310, 1e-12, 1e-9],
            SampleSet::Thresholds => {
                let mut vs = vec![1.0 - 1e-12, 1.0 + 1e-12];
                for side in [1.0 - 1e-3, 1.0 + 1e-3] {
                    vs.push(small * side);
                    vs.push((small * side).ln_1p());
                    vs.push((-small * side).ln_1p());
                }
                for side in [1.0 - 1e-6, 1.0 + 1e-6] {
                    vs.push(series * side);
                }
                for d in [0.5f64 - 1e-9, 0.5 + 1e-9] {
                    vs.push(d.ln_1p());
                    vs.push((-d).ln_1p());
                }
                vs
            }
            SampleSet::NearPi | SampleSet::Large => vec![],
        };
        let vs: Vec<f64> = vs.iter().flat_map(|&v| [v, -v]).collect();
        vs.iter()
            .flat_map(|&v| [0.0, 1.0, -3.0].map(|u| Vector2::new(T::constant(u), T::constant(v))))
            .collect()
    }
}

impl<T: Real> Sampled for GS<T> {
    fn uniform() -> BoxedStrategy<Self> {
        strategies::gs()
    }
    fn points() -> BoxedStrategy<T> {
        strategies::scalar()
    }
    fn sample_dim() -> usize {
        1
    }
    /// Log-scales near zero (0, subnormal, tiny) and large enough to be far
    /// from 1 but not overflow; `exp` and `log` have no branches.
    fn sample_set(set: SampleSet) -> Vec<Vector1<T>> {
        let large = if T::EPSILON.as_f64() < 1e-10 {
            300.0
        } else {
            40.0
        };
        let xs = match set {
            SampleSet::NearZero => vec![0.0, 1e-310, 1e-12, -1e-12],
            SampleSet::Large => vec![large, -large],
            SampleSet::NearPi | SampleSet::Thresholds => vec![],
        };
        xs.into_iter()
            .map(|x| Vector1::new(T::constant(x)))
            .collect()
    }
}

impl<A, B, const D: usize, const M: usize> Sampled for Product<A, B, D, M>
where
    A: Sampled + FixedLieGroup,
    B: Sampled + FixedLieGroup<Scalar = A::Scalar>,
{
    fn uniform() -> BoxedStrategy<Self> {
        (A::uniform(), B::uniform())
            .prop_map(|(a, b)| Product::new(a, b))
            .boxed()
    }
    fn points() -> BoxedStrategy<Self::Point> {
        (A::points(), B::points()).boxed()
    }
    fn sample_dim() -> usize {
        D
    }
    /// Each factor's tangents of the set with the other factor at 0, and
    /// pairs of them.
    fn sample_set(set: SampleSet) -> Vec<SVector<A::Scalar, D>> {
        let (ha, hb) = (A::sample_set(set), B::sample_set(set));
        let (za, zb) = (A::Tangent::zeros(A::DIM), B::Tangent::zeros(B::DIM));
        let join = |a: &A::Tangent, b: &B::Tangent| {
            let mut c = a.as_slice().to_vec();
            c.extend_from_slice(b.as_slice());
            SVector::from_column_slice(&c)
        };
        let mut all: Vec<_> = ha.iter().map(|a| join(a, &zb)).collect();
        all.extend(hb.iter().map(|b| join(&za, b)));
        all.extend(ha.iter().zip(hb.iter().cycle()).map(|(a, b)| join(a, b)));
        all
    }
    fn in_injectivity_domain(x: &Self::Tangent) -> bool {
        let c = x.as_slice();
        A::in_injectivity_domain(&A::Tangent::from_slice(&c[..A::DIM]))
            && B::in_injectivity_domain(&B::Tangent::from_slice(&c[A::DIM..]))
    }
}

/// The number of factors of the sampled powers.
pub const SAMPLED_POWER_LEN: usize = 3;

impl<G: Sampled + FixedLieGroup> Sampled for Power<G> {
    fn uniform() -> BoxedStrategy<Self> {
        strategies::power(G::uniform(), SAMPLED_POWER_LEN)
    }
    fn points() -> BoxedStrategy<Vec<G::Point>> {
        proptest::collection::vec(G::points(), SAMPLED_POWER_LEN).boxed()
    }
    fn sample_dim() -> usize {
        SAMPLED_POWER_LEN * G::DIM
    }
    /// Each of the factor's tangents of the set in one factor, the others at
    /// 0 or at another tangent of the set.
    fn sample_set(set: SampleSet) -> Vec<nalgebra::DVector<G::Scalar>> {
        let hard = G::sample_set(set);
        let zero = G::Tangent::zeros(G::DIM);
        hard.iter()
            .enumerate()
            .map(|(i, h)| {
                let other = &hard[(i * 7 + 3) % hard.len()];
                let parts = [h, &zero, other];
                let c: Vec<G::Scalar> = parts
                    .iter()
                    .flat_map(|p| p.as_slice().iter().copied())
                    .collect();
                nalgebra::DVector::from_vec(c)
            })
            .collect()
    }
    fn in_injectivity_domain(x: &nalgebra::DVector<G::Scalar>) -> bool {
        (0..x.len() / G::DIM).all(|i| G::in_injectivity_domain(&Power::<G>::factor_tangent(x, i)))
    }
}

/// The dimension of the sampled vectors of [`Rn`].
pub const SAMPLED_RN_DIM: usize = 4;

impl<T: Real> Sampled for Rn<T> {
    fn uniform() -> BoxedStrategy<Self> {
        proptest::collection::vec(-10.0f64..10.0, SAMPLED_RN_DIM)
            .prop_map(|c| {
                Rn::new(nalgebra::DVector::from_iterator(
                    c.len(),
                    c.into_iter().map(T::constant),
                ))
            })
            .boxed()
    }
    fn points() -> BoxedStrategy<nalgebra::DVector<T>> {
        Self::uniform().prop_map(Rn::into_vector).boxed()
    }
    fn sample_dim() -> usize {
        SAMPLED_RN_DIM
    }
    /// Zero and tiny coordinates (near zero), huge ones (large).
    fn sample_set(set: SampleSet) -> Vec<nalgebra::DVector<T>> {
        let xs = match set {
            SampleSet::NearZero => vec![0.0, 1e-300, 1e-12],
            SampleSet::Large => vec![1e12],
            SampleSet::NearPi | SampleSet::Thresholds => vec![],
        };
        xs.iter()
            .map(|&x| nalgebra::DVector::from_element(SAMPLED_RN_DIM, T::constant(x)))
            .collect()
    }
}

/// Planar angles of one set, with both signs, at the hard places of SO(2)
/// and SE(2). Near zero: 0, subnormal, tiny. Near pi: within `1e-6`,
/// `1e-9`, `1e-12` of `pi`, and `pi`. Thresholds: each side of
/// `T::SMALL_ANGLE` and `T::JACOBIAN_SERIES_ANGLE`, of `pi / 4` and
/// `3 pi / 4` (where the angle's arctangent changes octant), and 1.
fn hard_angles<T: Real>(set: SampleSet) -> Vec<f64> {
    let pi = std::f64::consts::PI;
    let small = T::SMALL_ANGLE.as_f64();
    let series = T::JACOBIAN_SERIES_ANGLE.as_f64();
    let magnitudes = match set {
        SampleSet::NearZero => vec![0.0, 1e-310, 1e-12],
        SampleSet::NearPi => vec![pi - 1e-6, pi - 1e-9, pi - 1e-12, pi],
        SampleSet::Thresholds => vec![
            small * (1.0 - 1e-6),
            small * (1.0 + 1e-6),
            series * (1.0 - 1e-6),
            series * (1.0 + 1e-6),
            pi / 4.0 * (1.0 - 1e-6),
            pi / 4.0 * (1.0 + 1e-6),
            3.0 * pi / 4.0 * (1.0 - 1e-6),
            3.0 * pi / 4.0 * (1.0 + 1e-6),
            1.0,
        ],
        SampleSet::Large => vec![],
    };
    magnitudes.iter().flat_map(|&a| [a, -a]).collect()
}

/// Translations paired with the hard rotations of the rigid groups: zero,
/// moderate, and spread over orders of magnitude (six in f64; four in f32,
/// where the suite's finite-difference step, 1e-2 times the largest
/// coordinate, would otherwise turn the rotation by whole radians).
fn hard_translations<T: Real>() -> [[f64; 3]; 3] {
    let large = if T::EPSILON.as_f64() < 1e-10 {
        1e3
    } else {
        10.0
    };
    [[0.0, 0.0, 0.0], [1.0, -2.0, 0.5], [large, 1e-3, -1.0]]
}

fn uniform_angle<T: Real>() -> BoxedStrategy<T> {
    (-std::f64::consts::PI..std::f64::consts::PI)
        .prop_map(T::constant)
        .boxed()
}

fn in_planar_domain<T: Real>(theta: T) -> bool {
    theta.abs() < T::pi() - T::EPSILON.sqrt()
}

impl<T: Real> Sampled for SO2<T> {
    fn uniform() -> BoxedStrategy<Self> {
        uniform_angle()
            .prop_map(|a| SO2::exp(&Vector1::new(a)))
            .boxed()
    }
    fn points() -> BoxedStrategy<Vector2<T>> {
        strategies::point2()
    }
    fn sample_dim() -> usize {
        1
    }
    /// The planar hard angles of the set.
    fn sample_set(set: SampleSet) -> Vec<Vector1<T>> {
        hard_angles::<T>(set)
            .into_iter()
            .map(|a| Vector1::new(T::constant(a)))
            .collect()
    }
    /// `|theta| < pi - sqrt(eps)`: at `pi` both `pi` and `-pi` are logs.
    fn in_injectivity_domain(x: &Vector1<T>) -> bool {
        in_planar_domain(x[0])
    }
}

impl<T: Real> Sampled for SE2<T> {
    fn uniform() -> BoxedStrategy<Self> {
        (SO2::uniform(), strategies::point2())
            .prop_map(|(r, t)| SE2::new_unchecked(r, t))
            .boxed()
    }
    fn points() -> BoxedStrategy<Vector2<T>> {
        strategies::point2()
    }
    fn sample_dim() -> usize {
        3
    }
    /// The hard angles of SO(2) of the set, each with several translations.
    fn sample_set(set: SampleSet) -> Vec<Vector3<T>> {
        hard_angles::<T>(set)
            .into_iter()
            .flat_map(|a| {
                hard_translations::<T>().map(|t| Vector3::new(t[0], t[1], a).map(T::constant))
            })
            .collect()
    }
    fn in_injectivity_domain(x: &Vector3<T>) -> bool {
        in_planar_domain(x[2])
    }
}

/// `(rho_1, theta, rho_2, ...)` coordinates: each hard rotation of SO(3) with
/// each hard translation in the first slot (before the rotation, as manif
/// orders them) and another in each of the `translations - 1` slots after.
pub(crate) fn rigid_hard_tangents<T: Real>(
    rotations: &[Vector3<T>],
    translations: usize,
) -> Vec<Vec<T>> {
    let translations_f64 = hard_translations::<T>();
    let mut all = Vec::new();
    for (i, w) in rotations.iter().enumerate() {
        for (k, t) in translations_f64.iter().enumerate() {
            let t = t.map(T::constant);
            let other = translations_f64[(i + k + 1) % translations_f64.len()].map(T::constant);
            let mut c = t.to_vec();
            c.extend(w.iter().copied());
            for _ in 1..translations {
                c.extend(other);
            }
            all.push(c);
        }
    }
    all
}

/// Every motion over SO(3) (SE(3), SE_2(3), SE_K(3)): a rotation and `K`
/// points as columns.
impl<T: Real, const K: usize, const D: usize, const M: usize> Sampled
    for Rigid<SO3<T>, 3, K, D, M>
{
    fn uniform() -> BoxedStrategy<Self> {
        (
            strategies::so3(),
            proptest::array::uniform::<_, K>(strategies::point3()),
        )
            .prop_map(|(r, columns)| Rigid::from_parts_unchecked(r, columns))
            .boxed()
    }
    fn points() -> BoxedStrategy<Vector3<T>> {
        strategies::point3()
    }
    fn sample_dim() -> usize {
        D
    }
    /// The hard rotations of SO(3) of the set, each with several columns.
    fn sample_set(set: SampleSet) -> Vec<SVector<T, D>> {
        rigid_hard_tangents(&SO3::<T>::sample_set(set), K)
            .into_iter()
            .map(|c| SVector::from_column_slice(&c))
            .collect()
    }
    fn in_injectivity_domain(x: &SVector<T, D>) -> bool {
        SO3::in_injectivity_domain(&Vector3::new(x[3], x[4], x[5]))
    }
}

impl<T: Real> Sampled for Sim3<T> {
    fn uniform() -> BoxedStrategy<Self> {
        (strategies::so3(), strategies::point3(), -3.0f64..3.0)
            .prop_map(|(r, t, log_s)| Sim3::new_unchecked(r, t, T::constant(log_s.exp())))
            .boxed()
    }
    fn points() -> BoxedStrategy<Vector3<T>> {
        strategies::point3()
    }
    fn sample_dim() -> usize {
        7
    }
    /// The hard rotations and translations of SE(3) of the set, each with a
    /// log-scale in turn from: 0, tiny, each side of `T::SMALL_ANGLE` (where
    /// `(e^z - 1)/z`, `z = sigma + i theta`, switches to its series),
    /// moderate and large. The thresholds add pure scalings with those
    /// log-scales, and `z` each side of `|z| = T::SMALL_ANGLE` with both
    /// parts nonzero.
    fn sample_set(set: SampleSet) -> Vec<SVector<T, 7>> {
        let small = T::SMALL_ANGLE.as_f64();
        let sigmas = [
            0.0,
            1e-12,
            small * (1.0 - 1e-6),
            -small * (1.0 + 1e-6),
            0.5,
            -1.0,
            4.0,
        ];
        let mut all: Vec<SVector<T, 7>> = rigid_hard_tangents(&SO3::<T>::sample_set(set), 1)
            .into_iter()
            .enumerate()
            .map(|(i, mut c)| {
                c.push(T::constant(sigmas[i % sigmas.len()]));
                SVector::from_column_slice(&c)
            })
            .collect();
        if set == SampleSet::Thresholds {
            // Pure scalings each side of the threshold, with a translation.
            for &sigma in &sigmas {
                let c = [1.0, -2.0, 0.5, 0.0, 0.0, 0.0, sigma];
                all.push(SVector::from_column_slice(&c.map(T::constant)));
            }
            // |z| each side of the threshold with sigma = +-theta.
            let axis = unit([1.0, 2.0, 3.0]);
            for side in [1.0 - 1e-6, 1.0 + 1e-6] {
                let part = small * side / std::f64::consts::SQRT_2;
                for sigma in [part, -part] {
                    let w = axis.map(|c| c * part);
                    let c = [1.0, -2.0, 0.5, w[0], w[1], w[2], sigma];
                    all.push(SVector::from_column_slice(&c.map(T::constant)));
                }
            }
        }
        all
    }
    fn in_injectivity_domain(x: &SVector<T, 7>) -> bool {
        SO3::in_injectivity_domain(&Vector3::new(x[3], x[4], x[5]))
    }
}
