//! The SIMD mesh encoder against the scalar reference (`encode_triangle`
//! triangle by triangle): equal bit for bit on every backend the processor
//! has, over the whole input range, and the same error naming the same
//! (lowest) triangle wherever in a register block it lies.

mod common;

use lie_groups::GT;
use lie_groups::batch::Backend;
use lie_shapes::{
    CanonicalTriangle, DEGENERACY_TOLERANCE, DeformationError, DeformationTemplate, Mesh,
    SMALLEST_EDGE,
};
use nalgebra::{Rotation3, Vector3};
use proptest::prelude::*;

/// Every number of a factor, as bits (so that `-0.0` differs from `0.0`).
fn bits(g: &GT) -> Vec<u64> {
    let rotation = g.rotation().as_matrix().iter().copied();
    let rest = [g.affine().u(), g.affine().v(), g.scale().scale()];
    rotation.chain(rest).map(f64::to_bits).collect()
}

/// Whether two encodings are the same: equal factors bit for bit, or the
/// same error.
fn same(
    a: &Result<lie_groups::Power<GT>, DeformationError>,
    b: &Result<lie_groups::Power<GT>, DeformationError>,
) -> bool {
    match (a, b) {
        (Ok(a), Ok(b)) => {
            a.len() == b.len()
                && a.factors()
                    .iter()
                    .zip(b.factors())
                    .all(|(x, y)| bits(x) == bits(y))
        }
        (Err(a), Err(b)) => a == b,
        _ => false,
    }
}

/// Every backend's encoding of `target` equals the scalar one.
fn assert_backends_agree(template: &DeformationTemplate, target: &Mesh) {
    let reference = template.encode_with(Backend::Scalar, target);
    for backend in Backend::available() {
        let encoded = template.encode_with(backend, target);
        assert!(
            same(&encoded, &reference),
            "{backend:?}: {:?}\nscalar: {:?}",
            encoded.as_ref().err(),
            reference.as_ref().err()
        );
    }
    let best = template.encode(target);
    assert!(
        same(&best, &reference),
        "encode differs from the scalar code"
    );
}

/// A mesh of separate triangles (vertices `3t, 3t + 1, 3t + 2`).
fn soup(corners: &[[Vector3<f64>; 3]]) -> Mesh {
    let vertices = corners.iter().flatten().copied().collect();
    let triangles = (0..corners.len() as u32)
        .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
        .collect();
    Mesh::new(vertices, triangles).expect("a valid soup")
}

fn vector() -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(-1.0f64..1.0).prop_map(Vector3::from)
}

fn triangle() -> impl Strategy<Value = [Vector3<f64>; 3]> {
    [vector(), vector(), vector()]
}

/// A template triangle: random (near unit size, or at any scale from 1e-300
/// to 1e300), or a fixed well-shaped one where the random one is degenerate.
fn template_triangle() -> impl Strategy<Value = [Vector3<f64>; 3]> {
    (triangle(), prop_oneof![-3i32..3, -300i32..300]).prop_map(|(t, exponent)| {
        let t = t.map(|p| p * 10f64.powi(exponent));
        if CanonicalTriangle::new([t[1] - t[0], t[2] - t[0]]).is_ok() {
            t
        } else {
            [Vector3::zeros(), Vector3::x(), Vector3::y()]
        }
    })
}

/// A target triangle from the template's: one of the hard cases.
fn target_triangle(template: [Vector3<f64>; 3]) -> impl Strategy<Value = [Vector3<f64>; 3]> {
    let base = template;
    prop_oneof![
        // Random, at scales across the whole range (1e-300 to 1e300) and
        // around the fast path's bounds (1e-140 and 1e140).
        (
            triangle(),
            prop_oneof![-300i32..300, -142i32..-138, 138i32..142]
        )
            .prop_map(|(t, e)| t.map(|p| p * 10f64.powi(e))),
        // Rotations of the template near 0 and near pi (and exactly 0).
        (
            vector(),
            prop_oneof![
                Just(0.0),
                0.0f64..1e-7,
                (0.0f64..1e-7).prop_map(|d| std::f64::consts::PI - d)
            ]
        )
            .prop_map(move |(axis, angle)| {
                let r = Rotation3::new((axis + Vector3::x() * 3.0).normalize() * angle);
                base.map(|p| r * p)
            }),
        // Slivers with a height just above and below the degeneracy tolerance.
        (triangle(), 0.5f64..2.0).prop_map(|(t, factor)| {
            let e1 = t[1] - t[0];
            let normal = e1.cross(&(t[2] - t[0])).cross(&e1).normalize();
            let apex = t[0] + e1 * 0.3 + normal * (factor * DEGENERACY_TOLERANCE * e1.norm());
            [t[0], t[1], apex]
        }),
        // A first edge vanishing relative to the second.
        (triangle(), 0.5f64..2.0).prop_map(|(t, factor)| {
            let e1 =
                (t[1] - t[0]).normalize() * (factor * DEGENERACY_TOLERANCE * (t[2] - t[0]).norm());
            [t[0], t[0] + e1, t[2]]
        }),
        // Edges near the smallest edge, 1e-290.
        (triangle(), 0.1f64..10.0).prop_map(|(t, factor)| t.map(|p| p * (factor * SMALLEST_EDGE))),
        // Edges that overflow to infinity (non-finite).
        (
            triangle(),
            prop_oneof![Just(1.7e308), Just(1e308), Just(1e307)]
        )
            .prop_map(|(t, big)| [
                t[0] - Vector3::x() * big,
                t[1] + Vector3::x() * big,
                t[2]
            ]),
        // Collinear and coincident corners.
        triangle().prop_map(|t| [t[0], t[1], t[0] + (t[1] - t[0]) * 2.0]),
        triangle().prop_map(|t| [t[0], t[0], t[2]]),
    ]
}

/// The corners of a triangle soup.
type Triangles = Vec<[Vector3<f64>; 3]>;

/// A template soup of up to `max_triangles - 1` triangles and a target.
fn template_and_target(max_triangles: usize) -> impl Strategy<Value = (Triangles, Triangles)> {
    proptest::collection::vec(template_triangle(), 1..max_triangles).prop_flat_map(|template| {
        let targets: Vec<_> = template.iter().map(|&t| target_triangle(t)).collect();
        (Just(template), targets)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]

    /// Single triangles: every hard case against the scalar reference.
    #[test]
    fn one_triangle_matches_scalar((template, target) in template_and_target(2)) {
        let prepared = DeformationTemplate::new(&soup(&template)).unwrap();
        assert_backends_agree(&prepared, &soup(&target));
    }

    /// Meshes over several registers and a tail, the hard cases mixed in.
    #[test]
    fn meshes_match_scalar((template, target) in template_and_target(40)) {
        let prepared = DeformationTemplate::new(&soup(&template)).unwrap();
        assert_backends_agree(&prepared, &soup(&target));
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Meshes of well-shaped targets only (most proptest meshes above hold
    /// an error somewhere): every triangle through the lanes.
    #[test]
    fn valid_meshes_match_scalar(
        template in proptest::collection::vec(template_triangle(), 1..40),
        seed in proptest::collection::vec((triangle(), -300i32..300), 40),
    ) {
        let target: Vec<_> = seed[..template.len()]
            .iter()
            .map(|(t, e)| t.map(|p| p * 10f64.powi(*e)))
            .collect();
        let prepared = DeformationTemplate::new(&soup(&template)).unwrap();
        assert_backends_agree(&prepared, &soup(&target));
    }
}

/// A grid of `count` well-shaped triangles, each a little different.
fn grid(count: usize) -> Vec<[Vector3<f64>; 3]> {
    (0..count)
        .map(|t| {
            let f = t as f64;
            [
                Vector3::new(f, 0.1 * (f * 0.7).sin(), 0.0),
                Vector3::new(f + 1.0, 0.2, 0.3 * (f * 1.3).cos()),
                Vector3::new(f + 0.4, 1.0 + 0.1 * (f * 0.3).sin(), 0.5),
            ]
        })
        .collect()
}

/// Triangle `t` made degenerate (`collinear`) or its edge overflowing.
fn break_triangle(targets: &mut [[Vector3<f64>; 3]], t: usize, collinear: bool) {
    let c = targets[t];
    targets[t] = if collinear {
        [c[0], c[1], c[0] + (c[1] - c[0]) * 3.0]
    } else {
        [
            c[0] - Vector3::x() * 1e308,
            c[1] + Vector3::x() * 1e308,
            c[2],
        ]
    };
}

fn expected_error(t: usize, collinear: bool) -> DeformationError {
    if collinear {
        DeformationError::DegenerateTarget {
            triangle: t,
            reason: "zero area",
        }
    } else {
        DeformationError::NonFinite { triangle: t }
    }
}

/// An error at every position of a register block (first, middle, last
/// lane, and the scalar tail: 29 triangles are 3 AVX-512 registers and 5,
/// or 7 AVX2 registers and 1), with a second error after it: every backend
/// names the first.
#[test]
fn errors_name_the_lowest_triangle_at_every_lane() {
    let count = 29;
    let template = grid(count);
    let prepared = DeformationTemplate::new(&soup(&template)).unwrap();
    for collinear in [true, false] {
        for t in 0..count {
            let mut target = template.clone();
            break_triangle(&mut target, t, collinear);
            if t + 3 < count {
                break_triangle(&mut target, t + 3, !collinear);
            }
            for backend in Backend::available() {
                let error = prepared.encode_with(backend, &soup(&target)).unwrap_err();
                assert_eq!(error, expected_error(t, collinear), "{backend:?}");
            }
        }
    }
}

/// Large meshes run in parallel blocks: the error is still the lowest
/// triangle's, wherever the blocks split, on one thread and on several.
#[test]
fn parallel_blocks_name_the_lowest_triangle() {
    let count = 5000;
    let template = grid(count);
    let prepared = DeformationTemplate::new(&soup(&template)).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    for (first, second) in [
        (0, 4999),
        (2047, 2048),
        (2048, 10),
        (4095, 4096),
        (4999, 4998),
    ] {
        let mut target = template.clone();
        break_triangle(&mut target, first, true);
        break_triangle(&mut target, second, false);
        let lowest = first.min(second);
        let expected = expected_error(lowest, lowest == first);
        for backend in Backend::available() {
            let sequential = prepared.encode_with(backend, &soup(&target)).unwrap_err();
            let parallel =
                pool.install(|| prepared.encode_with(backend, &soup(&target)).unwrap_err());
            assert_eq!(sequential, expected, "{backend:?}");
            assert_eq!(parallel, expected, "{backend:?} in parallel");
        }
    }
    let target = soup(
        &template
            .iter()
            .map(|t| t.map(|p| p * 2.5))
            .collect::<Vec<_>>(),
    );
    pool.install(|| assert_backends_agree(&prepared, &target));
}

/// The MakeHuman body and its warp (when the data is there).
#[test]
fn makehuman_body_matches_scalar() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let prepared = DeformationTemplate::new(&body).unwrap();
    assert_backends_agree(&prepared, &common::warped(&body));
    assert_backends_agree(&prepared, &body);
}
