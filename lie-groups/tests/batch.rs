//! The batch kernels against the scalar closed forms, over the whole input
//! range and at the hard places: angles near 0, pi/2 multiples and pi, the
//! SO(3) log's pivot switch at 2 pi/3 about diagonal axes, `V` near 1, huge
//! and tiny scales, every branch threshold plus or minus a few ulps, and
//! inputs past the kernels' domain (which run the scalar code).
//!
//! `Backend::Scalar` is the crate's scalar code itself, so each test compares
//! every SIMD backend this processor has against it.

use lie_groups::batch::{Backend, GaBatch, GsBatch, GtBatch, So3Batch, TangentBatch};
use lie_groups::testing::SplitMix64;
use lie_groups::testing::strategies::so3;
use lie_groups::{
    ClosedForms, FixedLieGroup, GT, LieError, LieGroup, LieGroupExt, Power, Real, SO3,
};
use nalgebra::{DVector, Matrix3, Vector3};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Each kernel's elementary functions are within about 1 ulp of the true
/// value (`docs/math.md`), and so is the platform libm under the scalar code;
/// the closed forms' own operations are the same in both, and amplify the
/// difference by at most about 2 (`1 + e^v` and `e^v - 1` near `v = 1`, the
/// division of `theta` by `sin theta`): `2 * 2 ulp = 4 * 2^-53 = 4.4e-16` per
/// result, within the required 1e-15 (4.5 ulp) with room for a second
/// rounding.
const TOLERANCE: f64 = 1e-15;

fn simd_backends() -> Vec<Backend> {
    Backend::available()
        .into_iter()
        .filter(|&b| b != Backend::Scalar)
        .collect()
}

/// `|a - b| / |b|` (`|b|` at least the smallest normal), 0 where both agree
/// exactly (infinities) or are both NaN.
fn relative(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        0.0
    } else {
        (a - b).abs() / b.abs().max(f64::MIN_POSITIVE)
    }
}

/// The largest normwise relative difference of two vectors of coordinates.
fn normwise(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .map(|(&x, &y)| {
            relative(x, y) * y.abs().max(f64::MIN_POSITIVE) / scale.max(f64::MIN_POSITIVE)
        })
        .fold(0.0, f64::max)
}

/// The worst error of a batch result against the scalar one, with where.
#[derive(Debug, Default)]
struct Worst {
    error: f64,
    index: usize,
}

impl Worst {
    fn see(&mut self, error: f64, index: usize) {
        if error > self.error || error.is_nan() {
            *self = Worst { error, index };
        }
    }
}

/// Rotation matrices (the first nine columns of a batch, row by row)
/// compared entry by entry (their norm is 1, so the absolute difference is
/// the normwise relative one).
fn rotation_error<E: lie_groups::batch::Stored<C>, const C: usize>(
    a: &lie_groups::batch::Batch<E, C>,
    b: &lie_groups::batch::Batch<E, C>,
) -> Worst {
    let mut worst = Worst::default();
    for i in 0..b.len() {
        for k in 0..9 {
            let (x, y) = (a.column(k)[i], b.column(k)[i]);
            worst.see(
                if x == y || (x.is_nan() && y.is_nan()) {
                    0.0
                } else {
                    (x - y).abs()
                },
                i,
            );
        }
    }
    worst
}

fn columns_error<const D: usize>(
    a: &TangentBatch<D>,
    b: &TangentBatch<D>,
    split: &[usize],
) -> Worst {
    // Coordinates in one group of `split` are compared normwise together.
    let mut worst = Worst::default();
    for i in 0..b.len() {
        let (x, y) = (a.get(i).unwrap(), b.get(i).unwrap());
        let mut start = 0;
        for &end in split {
            worst.see(
                normwise(&x.as_slice()[start..end], &y.as_slice()[start..end]),
                i,
            );
            start = end;
        }
    }
    worst
}

fn slice_error(a: &[f64], b: &[f64]) -> Worst {
    let mut worst = Worst::default();
    for (i, (&x, &y)) in a.iter().zip(b).enumerate() {
        worst.see(relative(x, y), i);
    }
    worst
}

/// `exp` on `backend` against the scalar code: the worst error of the
/// rotations, the G_A entries and the scales.
fn exp_errors(x: &TangentBatch<6>, backend: Backend) -> [Worst; 4] {
    let (mut fast, mut reference) = (GtBatch::default(), GtBatch::default());
    fast.exp_into(x, backend);
    reference.exp_into(x, Backend::Scalar);
    [
        rotation_error(&fast, &reference),
        slice_error(fast.column(9), reference.column(9)),
        slice_error(fast.column(10), reference.column(10)),
        slice_error(fast.column(11), reference.column(11)),
    ]
}

/// `log` on `backend` against the scalar code: the rotation vectors
/// (normwise), `u`, `v` and `log s`.
fn log_errors(g: &GtBatch, backend: Backend) -> Worst {
    let (mut fast, mut reference) = (TangentBatch::default(), TangentBatch::default());
    g.log_into(&mut fast, backend);
    g.log_into(&mut reference, Backend::Scalar);
    columns_error(&fast, &reference, &[3, 4, 5, 6])
}

fn assert_within(what: &str, worst: &Worst, backend: Backend, inputs: &dyn Fn(usize) -> String) {
    assert!(
        worst.error <= TOLERANCE,
        "{what} on {backend:?}: relative error {:e} at element {}: {}",
        worst.error,
        worst.index,
        inputs(worst.index)
    );
}

/// Every coordinate `2^e` times a mantissa in [1, 2): `e` in `range`, either sign.
fn log_uniform(range: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
    (range, any::<bool>()).prop_map(|(e, negative)| {
        let x = 10f64.powf(e);
        if negative { -x } else { x }
    })
}

/// `x` moved by `k` ulps.
fn ulps(x: f64, k: i64) -> f64 {
    let bits = x.to_bits() as i64 + k;
    f64::from_bits(bits as u64)
}

fn angle() -> impl Strategy<Value = f64> {
    prop_oneof![
        0.0..PI,
        log_uniform(-320.0..-2.0).prop_map(f64::abs),
        log_uniform(-16.5..-1.0).prop_map(|d| PI - d.abs()),
        (-8i64..8).prop_map(|k| ulps(f64::SMALL_ANGLE, k)),
        (-8i64..8).prop_map(|k| ulps(PI, k)),
        log_uniform(-12.0..-1.0).prop_map(|d| 2.0 * PI / 3.0 + d),
        (1u32..64, -4i64..4).prop_map(|(n, k)| ulps(f64::from(n) * PI / 2.0, k)),
        log_uniform(0.0..6.5).prop_map(f64::abs),
        (-8i64..8).prop_map(|k| ulps(2.0e5, k)),
    ]
}

fn axis() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, 0usize..4).prop_map(|(x, y, z, pick)| {
        let random = Vector3::new(x, y, z);
        let coordinate = Vector3::ith(pick % 3, 1.0);
        if pick == 3 || random.norm() < 1e-3 {
            coordinate
        } else {
            random.normalize()
        }
    })
}

/// `v` of G_A: the whole range, tiny, at the series, expm1 and overflow
/// thresholds, and past the kernel's domain.
fn stretch() -> impl Strategy<Value = f64> {
    prop_oneof![
        -5.0..5.0f64,
        log_uniform(-320.0..0.0),
        (-8i64..8, any::<bool>())
            .prop_map(|(k, n)| ulps(if n { -f64::SMALL_V } else { f64::SMALL_V }, k)),
        (-8i64..8, any::<bool>()).prop_map(|(k, n)| ulps(if n { -1.0 } else { 1.0 }, k)),
        log_uniform(2.83..2.86),
        -750.0..750.0f64,
    ]
}

fn shear() -> impl Strategy<Value = f64> {
    prop_oneof![Just(0.0), log_uniform(-300.0..300.0), -3.0..3.0f64]
}

/// A tangent of G_T from the strategies above, as `[w, u, v, log s]`.
fn gt_tangent() -> impl Strategy<Value = [f64; 6]> {
    (axis(), angle(), shear(), stretch(), stretch()).prop_map(|(n, t, u, v, s)| {
        let w = n * t;
        [w[0], w[1], w[2], u, v, s]
    })
}

fn batch_of(tangents: &[[f64; 6]]) -> TangentBatch<6> {
    TangentBatch::from_interleaved(&tangents.concat()).unwrap()
}

fn describe(tangents: &[[f64; 6]]) -> impl Fn(usize) -> String + '_ {
    move |i| format!("{:?}", tangents[i])
}

/// Elements to take the log of: `V` and `s` near 1, at 1/2 and 3/2 (where
/// the scalar code switches between ln_1p and ln), huge and tiny (subnormal
/// ones run the scalar code).
fn positive_entry() -> impl Strategy<Value = f64> {
    prop_oneof![
        log_uniform(-17.0..-0.3).prop_map(|d| 1.0 + d),
        (
            -8i64..8,
            prop::sample::select(vec![0.5, 1.5, 1.0, 1.0 + f64::SMALL_V, 1.0 - f64::SMALL_V])
        )
            .prop_map(|(k, x)| ulps(x, k)),
        log_uniform(-320.0..308.0).prop_map(f64::abs),
        0.01..100.0f64,
    ]
}

fn gt_element() -> impl Strategy<Value = GT> {
    (so3::<f64>(), shear(), positive_entry(), positive_entry()).prop_map(|(r, u, v, s)| {
        GT::from_parts(
            r,
            lie_groups::GA::new_unchecked(u, v),
            lie_groups::GS::new_unchecked(s),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn exp_matches_the_scalar_code(tangents in prop::collection::vec(gt_tangent(), 1..40)) {
        let x = batch_of(&tangents);
        for backend in simd_backends() {
            for (what, worst) in ["rotation", "U", "V", "scale"].iter().zip(exp_errors(&x, backend)) {
                assert_within(what, &worst, backend, &describe(&tangents));
            }
        }
    }

    #[test]
    fn log_of_exp_matches_the_scalar_code(tangents in prop::collection::vec(gt_tangent(), 1..40)) {
        let mut g = GtBatch::default();
        g.exp_into(&batch_of(&tangents), Backend::Scalar);
        for backend in simd_backends() {
            assert_within("log", &log_errors(&g, backend), backend, &describe(&tangents));
        }
    }

    #[test]
    fn log_matches_the_scalar_code(elements in prop::collection::vec(gt_element(), 1..40)) {
        let g = GtBatch::from_elements(&elements);
        for backend in simd_backends() {
            let inputs = |i: usize| format!("{:?}", elements[i]);
            assert_within("log", &log_errors(&g, backend), backend, &inputs);
        }
    }

    /// Within the kernels' domain no register runs the scalar code, so the
    /// lane count cannot matter: 1 lane (portable), 8 (AVX2, two registers
    /// a step; AVX-512, one) give the same bits.
    #[test]
    fn simd_backends_agree_bit_for_bit(tangents in prop::collection::vec(gt_tangent().prop_map(in_domain), 1..40)) {
        let x = batch_of(&tangents);
        let results: Vec<(GtBatch, TangentBatch<6>)> = simd_backends()
            .into_iter()
            .map(|backend| {
                let mut g = GtBatch::default();
                g.exp_into(&x, backend);
                let mut back = TangentBatch::default();
                g.log_into(&mut back, backend);
                (g, back)
            })
            .collect();
        for pair in results.windows(2) {
            prop_assert!(bits_equal(&pair[0].1.to_interleaved(), &pair[1].1.to_interleaved()));
            prop_assert!(bits_equal(&flat(&pair[0].0), &flat(&pair[1].0)));
        }
    }
}

/// The tangent moved into the kernels' domain: angle at most 2e5, |v| and
/// |log s| at most 700.
fn in_domain(mut t: [f64; 6]) -> [f64; 6] {
    let angle = Vector3::new(t[0], t[1], t[2]).norm();
    if angle > 1.9e5 {
        t[..3].iter_mut().for_each(|w| *w *= 1.9e5 / angle);
    }
    t[4] = t[4].clamp(-700.0, 700.0);
    t[5] = t[5].clamp(-700.0, 700.0);
    t
}

/// The rotations row by row, `U`, `V`, `s`: every column in turn.
fn flat(g: &GtBatch) -> Vec<f64> {
    (0..12).flat_map(|k| g.column(k).to_vec()).collect()
}

/// Equal where either is not finite (NaN where the scalar code gives NaN),
/// within the tolerance elsewhere.
fn agree(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len()
        && a.iter().zip(b).all(|(&x, &y)| {
            if x.is_finite() && y.is_finite() {
                relative(x, y) <= TOLERANCE
            } else {
                x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())
            }
        })
}

fn bits_equal(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn rotations_at_exactly_pi_and_with_drift_match() {
    let mut rotations = vec![
        SO3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))),
        SO3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, -1.0))),
        SO3::from_matrix_unchecked(Matrix3::from_diagonal(&Vector3::new(-1.0, -1.0, 1.0))),
        SO3::identity(),
    ];
    for k in 0..40 {
        let n = Vector3::new(1.0, 0.1 * f64::from(k), -0.3).normalize();
        rotations.push(SO3::exp(&(n * (PI - 1e-15 * f64::from(k)))));
        let drifted = SO3::exp(&(n * 2.0)).as_matrix() * (1.0 + 1e-10);
        rotations.push(SO3::from_matrix_unchecked(drifted));
    }
    let batch = So3Batch::from_elements(&rotations);
    let mut reference = TangentBatch::default();
    batch.log_into(&mut reference, Backend::Scalar);
    for backend in simd_backends() {
        let mut fast = TangentBatch::default();
        batch.log_into(&mut fast, backend);
        let worst = columns_error(&fast, &reference, &[3]);
        assert!(worst.error <= TOLERANCE, "{backend:?}: {worst:?}");
    }
}

#[test]
fn non_finite_inputs_give_the_scalar_results() {
    let specials = [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        1e200,
        -1e300,
        0.0,
        -0.0,
    ];
    let mut tangents = Vec::new();
    for (i, &bad) in specials.iter().enumerate() {
        for k in 0..6 {
            let mut t = [0.1, -0.2, 0.3, 0.4, 0.5, 0.6];
            t[k] = bad;
            t[(k + i) % 6] += 0.25;
            tangents.push(t);
        }
    }
    let x = batch_of(&tangents);
    let mut reference = GtBatch::default();
    reference.exp_into(&x, Backend::Scalar);
    for backend in simd_backends() {
        let mut fast = GtBatch::default();
        fast.exp_into(&x, backend);
        assert!(agree(&flat(&fast), &flat(&reference)), "exp on {backend:?}");
        let (mut a, mut b) = (TangentBatch::default(), TangentBatch::default());
        reference.log_into(&mut a, backend);
        reference.log_into(&mut b, Backend::Scalar);
        assert!(
            agree(&a.to_interleaved(), &b.to_interleaved()),
            "log on {backend:?}"
        );
    }
    // Non-positive and non-finite entries V and s, which only unchecked
    // construction admits: the scalar code's answers, NaN included.
    let entries = [0.0, -1.0, f64::NAN, f64::INFINITY, 5e-324, 2.0];
    let ga = GaBatch::from_elements(
        &entries
            .iter()
            .map(|&v| lie_groups::GA::new_unchecked(1.0, v))
            .collect::<Vec<_>>(),
    );
    let gs = GsBatch::from_elements(
        &entries
            .iter()
            .map(|&s| lie_groups::GS::new_unchecked(s))
            .collect::<Vec<_>>(),
    );
    for backend in simd_backends() {
        let (mut a, mut b) = (TangentBatch::default(), TangentBatch::default());
        ga.log_into(&mut a, backend);
        ga.log_into(&mut b, Backend::Scalar);
        assert!(
            agree(&a.to_interleaved(), &b.to_interleaved()),
            "G_A log on {backend:?}"
        );
        let (mut a, mut b) = (TangentBatch::default(), TangentBatch::default());
        gs.log_into(&mut a, backend);
        gs.log_into(&mut b, Backend::Scalar);
        assert!(
            agree(&a.to_interleaved(), &b.to_interleaved()),
            "G_S log on {backend:?}"
        );
    }
}

/// Draws one G_T tangent from a random stream.
type TangentSource = dyn FnMut(&mut SplitMix64) -> [f64; 6];

/// Deterministic sweeps over each input range, 200,000 elements each: the
/// largest error seen, printed (run with `--nocapture`) and checked.
#[test]
fn sweeps_stay_within_the_tolerance() {
    const N: usize = 200_000;
    let mut numbers = SplitMix64(15);
    let mut sweep = |name: &str, mut tangent: Box<TangentSource>| {
        let tangents: Vec<[f64; 6]> = (0..N).map(|_| tangent(&mut numbers)).collect();
        let x = batch_of(&tangents);
        let mut g = GtBatch::default();
        g.exp_into(&x, Backend::Scalar);
        for backend in simd_backends() {
            let exp = exp_errors(&x, backend);
            let log = log_errors(&g, backend);
            println!(
                "{name:>28} {backend:?}: exp R {:.2e}, U {:.2e}, V {:.2e}, S {:.2e}; log {:.2e}",
                exp[0].error, exp[1].error, exp[2].error, exp[3].error, log.error
            );
            for (what, worst) in ["exp R", "exp U", "exp V", "exp S"].iter().zip(&exp) {
                assert_within(
                    &format!("{name}: {what}"),
                    worst,
                    backend,
                    &describe(&tangents),
                );
            }
            assert_within(&format!("{name}: log"), &log, backend, &describe(&tangents));
        }
    };
    let direction = |n: &mut SplitMix64| {
        let v = Vector3::new(n.next_signed(), n.next_signed(), n.next_signed());
        if v.norm() < 1e-6 {
            Vector3::x()
        } else {
            v.normalize()
        }
    };
    sweep(
        "angles in [0, pi], |v| <= 5",
        Box::new(move |n| {
            let w = direction(n) * (PI * n.next_f64());
            [
                w[0],
                w[1],
                w[2],
                3.0 * n.next_signed(),
                5.0 * n.next_signed(),
                5.0 * n.next_signed(),
            ]
        }),
    );
    sweep(
        "angles near pi, |v| <= 1",
        Box::new(move |n| {
            let w = direction(n) * (PI - 10f64.powf(-16.0 * n.next_f64()));
            [
                w[0],
                w[1],
                w[2],
                n.next_signed(),
                n.next_signed(),
                n.next_signed(),
            ]
        }),
    );
    sweep(
        "angles up to 2e5, |v| <= 700",
        Box::new(move |n| {
            let w = direction(n) * 10f64.powf(5.3 * n.next_f64());
            [
                w[0],
                w[1],
                w[2],
                1e3 * n.next_signed(),
                700.0 * n.next_signed(),
                700.0 * n.next_signed(),
            ]
        }),
    );
    sweep(
        "tiny angles and v",
        Box::new(move |n| {
            let w = direction(n) * 10f64.powf(-12.0 * n.next_f64());
            let v = 10f64.powf(-20.0 * n.next_f64()) * n.next_signed().signum();
            [w[0], w[1], w[2], n.next_signed(), v, v * 0.5]
        }),
    );
}

#[test]
fn mesh_conversions_round_trip() {
    let x = DVector::from_fn(6 * 37, |i, _| ((i * 7919) % 1000) as f64 / 300.0 - 1.6);
    let mesh = Power::<GT>::exp(&x);
    let batch = GtBatch::from(&mesh);
    assert_eq!(batch.to_power(), mesh);
    let tangents = TangentBatch::<6>::from_interleaved(x.as_slice()).unwrap();
    assert_eq!(DVector::from_vec(tangents.to_interleaved()), x);
    let through_batch = lie_groups::batch::exp_mesh(&x).unwrap();
    assert!(through_batch.distance(&mesh) < 1e-14);
    let back = lie_groups::batch::log_mesh(&mesh);
    for (a, b) in back.iter().zip(mesh.log().iter()) {
        assert!(relative(*a, *b) <= TOLERANCE, "{a} vs {b}");
    }
    assert!(lie_groups::batch::exp_mesh(&DVector::zeros(7)).is_err());
}

#[test]
fn best_backend_is_simd_where_the_processor_has_it() {
    let best = Backend::best();
    assert!(best.is_available());
    if Backend::Avx2.is_available() {
        assert_ne!(best, Backend::Scalar);
    }
}

/// `log(a_i r_i)` of pairs on `backend`, by [`GtBatch::compose_log_mesh_into`],
/// and `log(a_0 r_i)` by [`GtBatch::left_compose_log_into`], against the
/// scalar `Power::compose_log` of the same pairs.
fn compose_log_errors(left: &[GT], right: &[GT], backend: Backend) -> [Worst; 2] {
    let right_mesh = Power::new(right.to_vec());
    let reference = |left: Power<GT>| {
        TangentBatch::<6>::from_interleaved(left.compose_log(&right_mesh).as_slice()).unwrap()
    };
    let mut out = vec![0.0; 6 * right.len()];
    GtBatch::from_elements(left)
        .compose_log_mesh_into(&right_mesh, &mut out, backend)
        .unwrap();
    let pairs = TangentBatch::from_interleaved(&out).unwrap();
    let mut broadcast = TangentBatch::default();
    GtBatch::from_elements(right).left_compose_log_into(&left[0], &mut broadcast, backend);
    [
        columns_error(&pairs, &reference(Power::new(left.to_vec())), &[3, 4, 5, 6]),
        columns_error(
            &broadcast,
            &reference(Power::new(vec![left[0]; right.len()])),
            &[3, 4, 5, 6],
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The fused compose-log kernels form the product exactly as the scalar
    /// `compose` does (bit for bit: the unit test in `batch::gt`), so only
    /// the log differs, within its tolerance.
    #[test]
    fn compose_logs_match_the_scalar_code(
        pairs in prop::collection::vec((gt_element(), gt_element()), 1..40)
    ) {
        let (left, right): (Vec<GT>, Vec<GT>) = pairs.iter().copied().unzip();
        let inputs = |i: usize| format!("{:?}", pairs[i]);
        for backend in simd_backends() {
            let [pairwise, broadcast] = compose_log_errors(&left, &right, backend);
            assert_within("compose_log_mesh_into", &pairwise, backend, &inputs);
            let first = |i: usize| format!("{:?} after {:?}", right[i], left[0]);
            assert_within("left_compose_log_into", &broadcast, backend, &first);
        }
    }
}

/// Meshes past one block and past the parallel split (5,000 factors, not a
/// multiple of the 256 of a block), on every backend including the scalar one.
#[test]
fn compose_log_mesh_covers_every_block() {
    let mesh = |phase: f64| {
        Power::<GT>::exp(&DVector::from_fn(6 * 5000, |i, _| {
            2.0 * (i as f64 * 0.37 + phase).sin()
        }))
    };
    let (a, b) = (mesh(0.0), mesh(1.0));
    let (left, right) = (a.factors(), b.factors());
    for backend in Backend::available() {
        let [pairwise, broadcast] = compose_log_errors(left, right, backend);
        assert!(pairwise.error <= TOLERANCE, "{backend:?}: {pairwise:?}");
        assert!(broadcast.error <= TOLERANCE, "{backend:?}: {broadcast:?}");
    }
}

#[test]
fn compose_log_mesh_names_a_length_mismatch() {
    let left = GtBatch::from(&Power::<GT>::identity(3));
    let mut out = vec![0.0; 18];
    let short = Power::<GT>::identity(2);
    assert!(matches!(
        left.compose_log_mesh_into(&short, &mut out, Backend::best()),
        Err(lie_groups::LieError::DimensionMismatch {
            expected: 3,
            found: 2,
            ..
        })
    ));
    let right = Power::<GT>::identity(3);
    assert!(matches!(
        left.compose_log_mesh_into(&right, &mut out[..17], Backend::best()),
        Err(lie_groups::LieError::DimensionMismatch {
            expected: 18,
            found: 17,
            ..
        })
    ));
}

/// What [`GtBatch::exp_matrices_in_frames_into`] replaces, step by step on one
/// backend: the batch exp, each product with the mean (scalar `compose`),
/// then the matrix in the frame as nalgebra forms it; `None` where the
/// product's `V` or `s` is not positive or the matrix not finite.
fn staged_matrices(
    mean: &[GT],
    x: &TangentBatch<6>,
    frames: &[SO3],
    backend: Backend,
) -> Vec<Option<Matrix3<f64>>> {
    let mut exp = GtBatch::default();
    exp.exp_into(x, backend);
    exp.to_elements()
        .iter()
        .zip(mean)
        .zip(frames)
        .map(|((e, mu), f)| {
            let g = mu.compose(e);
            let f = f.as_matrix();
            let back = g.rotation().as_matrix() * f.transpose();
            let q = back * (g.affine().matrix3() * g.scale().scale()) * f;
            let fine =
                g.affine().v() > 0.0 && g.scale().scale() > 0.0 && q.iter().all(|v| v.is_finite());
            fine.then_some(q)
        })
        .collect()
}

/// The framed matrices equal the staged ones bit for bit, or the error
/// names the first product the staged path finds out of range.
fn assert_framed_is_staged(mean: &[GT], tangents: &[[f64; 6]], frames: &[SO3]) {
    let x = batch_of(tangents);
    let (means, frames_batch) = (
        GtBatch::from_elements(mean),
        So3Batch::from_elements(frames),
    );
    for backend in Backend::available() {
        let staged = staged_matrices(mean, &x, frames, backend);
        let mut out = Vec::new();
        let result =
            means.exp_matrices_in_frames_into(&frames_batch, &tangents.concat(), &mut out, backend);
        let first_bad = staged.iter().position(Option::is_none);
        match (result, first_bad) {
            (Ok(()), None) => {
                assert_eq!(out.len(), staged.len());
                for (i, (q, s)) in out.iter().zip(&staged).enumerate() {
                    let s = s.unwrap();
                    assert!(
                        q.iter()
                            .zip(s.iter())
                            .all(|(a, b)| a.to_bits() == b.to_bits()),
                        "{backend:?}, element {i} of {}: {q} against {s}, tangent {:?}",
                        staged.len(),
                        tangents[i]
                    );
                }
            }
            (Err(LieError::InFactor { index, .. }), Some(bad)) => {
                assert_eq!(index, bad, "{backend:?}");
                assert_eq!(out.len(), bad, "{backend:?}: the matrices before it");
            }
            (result, bad) => panic!("{backend:?}: {result:?}, staged first failure {bad:?}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Over the whole input range (angles near 0 and pi, V and s near 1,
    /// huge and tiny, past the kernels' domain) and about means of every
    /// kind, the fused kernel is the staged path bit for bit on every
    /// backend: the same registers go to the scalar code, and product and
    /// matrix are formed operation for operation as the scalar code forms
    /// them.
    #[test]
    fn framed_matrices_are_the_staged_ones_bit_for_bit(
        elements in prop::collection::vec((gt_element(), gt_tangent(), so3::<f64>()), 1..40)
    ) {
        let mean: Vec<GT> = elements.iter().map(|e| e.0).collect();
        let tangents: Vec<[f64; 6]> = elements.iter().map(|e| e.1).collect();
        let frames: Vec<SO3> = elements.iter().map(|e| e.2).collect();
        assert_framed_is_staged(&mean, &tangents, &frames);
    }
}

/// Past one block of 256 (5,000 elements, not a multiple of it), with an
/// element that overflows in the last block, then without it.
#[test]
fn framed_matrices_cover_every_block_and_name_the_failing_element() {
    let n = 5000;
    let value = |i: usize, phase: f64| 2.0 * (i as f64 * 0.37 + phase).sin();
    let mean: Vec<GT> = (0..n)
        .map(|i| GT::exp(&nalgebra::Vector6::from_fn(|k, _| value(6 * i + k, 0.5))))
        .collect();
    let frames: Vec<SO3> = (0..n)
        .map(|i| SO3::exp(&Vector3::from_fn(|k, _| value(3 * i + k, 2.0))))
        .collect();
    let mut tangents: Vec<[f64; 6]> = (0..n)
        .map(|i| std::array::from_fn(|k| value(6 * i + k, 1.0)))
        .collect();
    assert_framed_is_staged(&mean, &tangents, &frames);
    tangents[4900][5] = 720.0; // s = e^720 times the mean's: the matrix overflows
    assert_framed_is_staged(&mean, &tangents, &frames);
}

#[test]
fn framed_matrices_name_length_mismatches() {
    let mean = GtBatch::from(&Power::<GT>::identity(3));
    assert!(matches!(
        mean.exp_matrices_in_frames_into(
            &So3Batch::from_elements(&[SO3::identity(); 2]),
            &[0.0; 18],
            &mut Vec::new(),
            Backend::best()
        ),
        Err(LieError::DimensionMismatch {
            expected: 3,
            found: 2,
            ..
        })
    ));
    let frames = So3Batch::from_elements(&[SO3::identity(); 3]);
    assert!(matches!(
        mean.exp_matrices_in_frames_into(&frames, &[0.0; 17], &mut Vec::new(), Backend::best()),
        Err(LieError::DimensionMismatch {
            expected: 18,
            found: 17,
            ..
        })
    ));
}
