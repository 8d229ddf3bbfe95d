//! Exact triangle deformations: round trips at the hard places, and errors.

mod common;

use approx::assert_relative_eq;
use lie_groups::prelude::*;
use lie_groups::{GA, GS, GT, SO3};
use lie_shapes::{
    CanonicalTriangle, DeformationError, DeformationTemplate, Degeneracy, Mesh, deformation_matrix,
    encode_triangle,
};
use nalgebra::{Matrix3, Vector3, Vector6};
use proptest::prelude::*;

fn vector(scale: f64) -> impl Strategy<Value = Vector3<f64>> {
    proptest::array::uniform3(-1.0f64..1.0).prop_map(move |v| Vector3::from(v) * scale)
}

/// Relative round-trip error of encode then decode on one triangle pair.
fn round_trip_error(x: [Vector3<f64>; 2], y: [Vector3<f64>; 2]) -> f64 {
    let template = CanonicalTriangle::new(x).expect("template");
    let g = encode_triangle(&template, y).expect("target");
    let q = deformation_matrix(&template, &g);
    // Relative to the largest coordinate first, so that no square overflows at 1e300.
    let scale = y[0].amax().max(y[1].amax());
    ((q * x[0] - y[0]) / scale)
        .norm()
        .max(((q * x[1] - y[1]) / scale).norm())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn random_triangles_round_trip(x0 in vector(1.0), x1 in vector(1.0), y0 in vector(2.0), y1 in vector(2.0)) {
        prop_assume!(x0.cross(&x1).norm() > 1e-3 && y0.cross(&y1).norm() > 1e-3);
        prop_assert!(round_trip_error([x0, x1], [y0, y1]) < 1e-12);
    }

    #[test]
    fn tiny_and_huge_scales_round_trip(x0 in vector(1.0), x1 in vector(1.0), exponent in -280i32..300) {
        prop_assume!(x0.cross(&x1).norm() > 1e-3);
        let s = 10f64.powi(exponent);
        let unit = [Vector3::new(x1.y, -x0.z, x0.x), Vector3::new(x0.z, x1.x, -x1.y)];
        prop_assume!(unit[0].cross(&unit[1]).norm() > 1e-3);
        let y = [unit[0] * s, unit[1] * s];
        prop_assert!(round_trip_error([x0, x1], y) < 1e-12);
    }

    #[test]
    fn sliver_targets_round_trip_exactly(x0 in vector(1.0), x1 in vector(1.0), thinness in 1e-12f64..1e-2) {
        prop_assume!(x0.norm() > 0.1 && x1.norm() > 0.1 && x0.cross(&x1).norm() > 1e-2);
        let target = [x1, x1 * 0.3 + x0 * thinness];
        prop_assert!(round_trip_error([x0, x1], target) < 1e-12);
    }

    #[test]
    fn sliver_templates_round_trip_as_well_as_their_conditioning_allows(
        x0 in vector(1.0), x1 in vector(1.0), thinness in 1e-9f64..1e-2,
    ) {
        prop_assume!(x0.norm() > 0.1 && x1.norm() > 0.1 && x0.cross(&x1).norm() > 1e-2);
        // A template of relative width `w = |e1 x e2| / max |e_i|^2` has a
        // condition number of about 1/w: any Q mapping it onto a fat triangle
        // has |Q| of that order, and Q X carries rounding of eps |Q| |X|. The
        // width is `thinness |x0 x x1| / |x0|^2`, which is `thinness` only
        // for perpendicular unit edges (nearly parallel `x0`, `x1` make the
        // sliver far thinner).
        let sliver = [x0, x0 * 0.5 + x1 * thinness];
        let error = round_trip_error(sliver, [x0, x1]);
        let width = sliver[0].cross(&sliver[1]).norm()
            / sliver[0].norm_squared().max(sliver[1].norm_squared());
        let conditioning = f64::EPSILON / width;
        prop_assert!(error < 1e-13_f64.max(100.0 * conditioning), "error {error:e} at thinness {thinness:e}");
    }

    /// Rotations of every angle up to within 1e-9 of `pi` (both branches of
    /// the log) and scales `S = e^s` from 1e-9 to 1e9.
    ///
    /// The decoded `Q` is exact to the kernels' accuracy (1e-13 relative, the
    /// lie-groups sweep; `|Q x|` within 1e-13 |Q| |x|) and the products
    /// `Q x_i` add 3 eps |Q| |x_i| each, so the target's edges are within
    /// `edge = (1e-13 + 3 eps) |Q|_F |x|` of the exact image, whose encoding
    /// is `g` (it is the unique inverse); `encoding_rounding_bound` carries
    /// that through the encoding (`4 sqrt(2) edge / s_min(Y)`, plus its own
    /// rounding at both triangles' conditioning).
    #[test]
    fn encoding_is_the_unique_inverse_of_decoding(
        (theta, phi) in (0.0f64..std::f64::consts::PI, 0.0f64..6.3),
        angle in prop_oneof![
            0.0f64..3.0,
            (1e-9f64..0.15).prop_map(|gap| std::f64::consts::PI - gap),
        ],
        u in -3.0f64..3.0, v in -2.0f64..2.0, s in -20.7f64..20.7,
        x0 in vector(1.0), x1 in vector(1.0),
    ) {
        prop_assume!(x0.cross(&x1).norm() > 1e-2);
        let w = Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()) * angle;
        let template = CanonicalTriangle::new([x0, x1]).unwrap();
        let g = GT::exp(&Vector6::new(w.x, w.y, w.z, u, v, s));
        let q = deformation_matrix(&template, &g);
        let back = encode_triangle(&template, [q * x0, q * x1]).unwrap();
        let corners = |a: Vector3<f64>, b: Vector3<f64>| {
            Mesh::new(vec![Vector3::zeros(), a, b], vec![[0, 1, 2]]).unwrap()
        };
        let edge = (1e-13 + 3.0 * f64::EPSILON) * q.norm() * x0.norm().max(x1.norm());
        let bound = common::encoding_rounding_bound(
            &corners(x0, x1), &corners(q * x0, q * x1), 0, edge,
        );
        let d = back.distance(&g);
        prop_assert!(d <= bound, "distance {:e} > {:e}", d, bound);
        // And its log is the tangent (the log's symmetric-part branch near
        // pi): the log moves by at most its differential's norm, below
        // (t/2)/sin(t/2) < pi/2 for angles t < pi, times the distance (in
        // the metric: sqrt(2) on the angle), plus its own rounding.
        let tangent = Vector6::new(w.x, w.y, w.z, u, v, s);
        let difference = back.log() - tangent;
        let weighted = (2.0 * difference.fixed_rows::<3>(0).norm_squared()
            + difference.fixed_rows::<3>(3).norm_squared())
        .sqrt();
        let log_bound = std::f64::consts::FRAC_PI_2 * d + 1e-13 * 2f64.sqrt() * tangent.norm();
        prop_assert!(weighted <= log_bound, "log off by {:e} > {:e}", weighted, log_bound);
    }
}

#[test]
fn orientation_flips_and_rotations_near_pi_round_trip() {
    let x = [Vector3::new(1.0, 0.2, 0.0), Vector3::new(0.1, 1.0, 0.3)];
    // Mirror the target through a plane: its normal flips relative to the template.
    let mirror = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    let flipped = [mirror * x[0] * 0.8, mirror * x[1] * 1.1];
    assert!(round_trip_error(x, flipped) < 1e-12);
    let template = CanonicalTriangle::new(x).unwrap();
    let swapped = [x[1], x[0]]; // the same triangle, traversed the other way
    let g = encode_triangle(&template, swapped).unwrap();
    assert!(g.rotation().angle() > 1.0, "a flip is a large rotation");
    for delta in [0.0, 1e-6, 1e-9, 1e-12] {
        let r =
            SO3::exp(&(Vector3::new(0.3, -0.5, 1.0).normalize() * (std::f64::consts::PI - delta)));
        let y = [r.act(&x[0]), r.act(&x[1])];
        let g = encode_triangle(&template, y).unwrap();
        assert!(round_trip_error(x, y) < 1e-12, "delta {delta}");
        assert_relative_eq!(g.rotation().matrix(), r.matrix(), epsilon = 1e-12);
        assert_relative_eq!(g.scale().scale(), 1.0, epsilon = 1e-14);
        assert_relative_eq!(g.affine().v(), 1.0, epsilon = 1e-14);
    }
}

#[test]
fn a_rigid_motion_is_pure_rotation_and_a_scaling_pure_scale() {
    let x = [Vector3::new(1.0, 0.2, 0.0), Vector3::new(0.1, 1.0, 0.3)];
    let template = CanonicalTriangle::new(x).unwrap();
    let r = SO3::exp(&Vector3::new(0.4, -0.2, 0.9));
    let g = encode_triangle(&template, [r.act(&x[0]) * 2.5, r.act(&x[1]) * 2.5]).unwrap();
    assert_relative_eq!(g.rotation().matrix(), r.matrix(), epsilon = 1e-14);
    assert_relative_eq!(g.scale().scale(), 2.5, epsilon = 1e-14);
    assert_relative_eq!(
        g.affine().matrix(),
        GA::new(0.0, 1.0).unwrap().matrix(),
        epsilon = 1e-14
    );
    let _ = GS::new(1.0);
}

#[test]
fn degenerate_triangles_are_errors_never_nan() {
    let x = [Vector3::x(), Vector3::y()];
    assert_eq!(
        CanonicalTriangle::new([Vector3::zeros(), Vector3::y()]),
        Err(Degeneracy::ZeroFirstEdge)
    );
    assert_eq!(
        CanonicalTriangle::new([Vector3::x(), Vector3::x() * -3.0]),
        Err(Degeneracy::ZeroArea)
    );
    assert_eq!(
        CanonicalTriangle::new([Vector3::x(), Vector3::new(1.0, 1e-13, 0.0)]),
        Err(Degeneracy::ZeroArea)
    );
    assert!(CanonicalTriangle::new([Vector3::x(), Vector3::new(1.0, 1e-11, 0.0)]).is_ok());
    assert_eq!(
        CanonicalTriangle::new([Vector3::new(f64::NAN, 0.0, 0.0), Vector3::y()]),
        Err(Degeneracy::NonFinite)
    );
    let template = CanonicalTriangle::new(x).unwrap();
    assert_eq!(
        encode_triangle(&template, [Vector3::zeros(), Vector3::y()]),
        Err(Degeneracy::ZeroFirstEdge)
    );
    assert_eq!(
        encode_triangle(&template, [Vector3::x(), Vector3::x()]),
        Err(Degeneracy::ZeroArea)
    );
    assert_eq!(
        encode_triangle(
            &template,
            [Vector3::x(), Vector3::new(f64::INFINITY, 0.0, 0.0)]
        ),
        Err(Degeneracy::NonFinite)
    );
}

fn strip() -> Mesh {
    Mesh::new(
        vec![
            Vector3::zeros(),
            Vector3::x(),
            Vector3::y(),
            Vector3::new(1.0, 1.0, 0.2),
            Vector3::new(2.0, 0.5, 0.0),
        ],
        vec![[0, 1, 2], [1, 3, 2], [1, 4, 3]],
    )
    .unwrap()
}

#[test]
fn mesh_errors_name_the_triangle() {
    let mesh = strip();
    let mut vertices = mesh.vertices().to_vec();
    vertices[3] = vertices[1]; // triangle 1 loses its area... and 2 its first edge
    let collapsed = mesh.with_vertices(vertices.clone()).unwrap();
    let template = DeformationTemplate::new(&mesh).unwrap();
    assert_eq!(
        template.encode(&collapsed).unwrap_err(),
        DeformationError::DegenerateTarget {
            triangle: 1,
            reason: "zero-length first edge"
        }
    );
    assert!(matches!(
        DeformationTemplate::new(&collapsed).unwrap_err(),
        DeformationError::DegenerateTemplate { triangle: 1, .. }
    ));
    let err = template
        .encode(&Mesh::new(vertices[..3].to_vec(), vec![[0, 1, 2]]).unwrap())
        .unwrap_err();
    assert!(matches!(err, DeformationError::SizeMismatch { .. }));
    assert!(matches!(
        template
            .decode(&lie_groups::Power::identity(2))
            .unwrap_err(),
        DeformationError::SizeMismatch {
            expected: 3,
            found: 2,
            ..
        }
    ));
    assert_eq!(
        template.encode(&collapsed).unwrap_err().to_string(),
        "target triangle 1 is degenerate (zero-length first edge)"
    );
}

#[test]
fn the_makehuman_body_round_trips_exactly() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let target = common::warped(&body);
    let template = DeformationTemplate::new(&body).unwrap();
    let deformation = template.encode(&target).unwrap();
    assert_eq!(deformation.len(), 26_756);
    let matrices = template.decode(&deformation).unwrap();
    let mut worst: f64 = 0.0;
    for (t, q) in matrices.iter().enumerate() {
        let [x0, x1] = body.triangle_edges(t);
        let [y0, y1] = target.triangle_edges(t);
        let scale = y0.norm().max(y1.norm());
        worst = worst
            .max((q * x0 - y0).norm() / scale)
            .max((q * x1 - y1).norm() / scale);
    }
    assert!(worst < 1e-12, "worst relative edge error {worst:e}");
    // The identity deformation of the body is the identity of GT^N.
    let identity = template.encode(&body).unwrap();
    assert!(identity.distance(&lie_groups::Power::identity(26_756)) < 1e-9);
}

/// Found by the `deformation` fuzz target: a template of edges about
/// 3.4e-161 long (squared lengths underflow to subnormals) encoded to a
/// non-orthonormal rotation before lengths were rescaled.
#[test]
fn fuzz_regression_tiny_template_gives_a_valid_rotation() {
    use lie_groups::LieGroup;
    // The crash input, kept in the fuzz target's seed corpus.
    let input: &[u8] = include_bytes!("../../fuzz/corpus/deformation/crash_tiny_template");
    let x: Vec<f64> = input
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let (template, target) = lie_shapes::testing::edge_pairs(&x);
    match CanonicalTriangle::new(template) {
        Ok(canonical) => {
            let r = canonical.rotation();
            assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
            if let Ok(g) = encode_triangle(&canonical, target) {
                assert_eq!(g.validate(), Ok(()));
            }
        }
        Err(d) => assert_ne!(d, Degeneracy::NonFinite),
    }
}

/// Found by the `deformation` fuzz target: a target 1e-267 times the
/// template's size made `V = c'/(S c)` overflow to infinity.
#[test]
fn fuzz_regression_hugely_different_sizes_stay_finite_or_are_errors() {
    let x = [Vector3::new(1.0, 0.2, 0.0), Vector3::new(0.1, 1.0, 0.3)];
    let template = CanonicalTriangle::new(x).unwrap();
    for scale in [1e-267, 1e-285, 1e267, 1e300] {
        let g = encode_triangle(&template, [x[0] * scale, x[1] * scale]).unwrap();
        assert_relative_eq!(g.affine().v(), 1.0, epsilon = 1e-12);
        assert_relative_eq!(g.affine().u(), 0.0, epsilon = 1e-12);
        assert_relative_eq!(g.scale().scale() / scale, 1.0, epsilon = 1e-12);
    }
    let tiny = CanonicalTriangle::new([x[0] * 1e-285, x[1] * 1e-285]).unwrap();
    assert_eq!(
        encode_triangle(&tiny, [x[0] * 1e300, x[1] * 1e300]),
        Err(Degeneracy::OutOfRange)
    );
    // Found by the fuzz target as well: subnormal edges (1e-321) are degenerate.
    let subnormal = [
        Vector3::new(1.107e-321, 4.7e-322, 0.0),
        Vector3::new(0.0, 0.0, 2.396_052_4e-317),
    ];
    assert_eq!(
        CanonicalTriangle::new(subnormal),
        Err(Degeneracy::ZeroFirstEdge)
    );
}
