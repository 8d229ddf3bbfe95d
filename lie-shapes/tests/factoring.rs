//! Pose and shape factored by group composition: unposing, reposing, the
//! Kabsch estimate, the skinning blend and the factored model, on the real
//! MakeHuman body with a synthetic part labelling and on random elements.

mod common;

use lie_groups::prelude::*;
use lie_groups::testing::strategies::{ga, gs, power, so3};
use lie_groups::{GT, Power, Rn, SO3};
use lie_shapes::{
    Blend, DeformationTemplate, EncodedMeshes, Encoding, FactoredModel, FactoringError, Mesh,
    MeshEncoder, MeshKernels, ModelOptions, PartLabels, Pose, Reconstructor, ShapeModel,
    TrianglePose, encode_triangle, estimate_pose, repose, repose_mesh, rms_edge_error, unpose,
};
use lie_stats::{ComponentCount, MeanOptions, karcher_mean, karcher_mean_of_power};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::f64::consts::PI;

/// Two 3x3 products of rotations: 3 eps per entry each, so 9 eps in the
/// Frobenius norm, which bounds the distance they move a rotation.
const TWO_PRODUCTS: f64 = 18.0 * f64::EPSILON;

/// Eight parts by position: four slabs of height, left and right.
const PARTS: usize = 8;

fn vertex_part(body: &Mesh, p: &Vector3<f64>) -> usize {
    let (low, high) = body
        .vertices()
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v.y), h.max(v.y))
        });
    let slab = (((p.y - low) / (high - low) * 4.0) as usize).min(3);
    2 * slab + usize::from(p.x > 0.0)
}

/// One-hot skinning weights by [`vertex_part`]: the triangles with all three
/// vertices in one part have one blend weight, the others two or three.
fn position_weights(body: &Mesh) -> Vec<Vec<(usize, f64)>> {
    body.vertices()
        .iter()
        .map(|p| vec![(vertex_part(body, p), 1.0)])
        .collect()
}

/// A rotation per part, four of them at or near pi (where the log branches).
fn hard_pose() -> Pose {
    let angles = [0.3, 1.0, 2.0, PI - 1e-6, PI - 1e-9, PI, 3.0, 1e-9];
    let rotations = angles
        .iter()
        .enumerate()
        .map(|(k, &angle)| {
            let axis = Vector3::new(1.0, k as f64 - 3.0, 0.5 * k as f64);
            SO3::from_axis_angle(&axis, angle).unwrap()
        })
        .collect();
    Pose::new(rotations).unwrap()
}

fn largest_factor_distance(a: &Power<GT>, b: &Power<GT>) -> f64 {
    a.factors()
        .iter()
        .zip(b.factors())
        .map(|(x, y)| x.distance(y))
        .fold(0.0, f64::max)
}

fn turned(mesh: &Mesh, rotation: &SO3) -> Mesh {
    mesh.with_vertices(mesh.vertices().iter().map(|v| rotation.act(v)).collect())
        .unwrap()
}

/// The posed triangle soup: every triangle's edges of `shape` turned by its
/// own rotation, encoded against the template (no blend, no shared vertex).
fn rigid_soup(template: &DeformationTemplate, shape: &Mesh, pose: &TrianglePose) -> Power<GT> {
    let factors = (0..shape.triangle_count())
        .map(|t| {
            let r = pose.rotations()[t];
            let edges = shape.triangle_edges(t).map(|e| r.act(&e));
            encode_triangle(&template.canonical()[t], edges).unwrap()
        })
        .collect();
    Power::new(factors)
}

#[test]
fn rigidly_posed_body_unposes_to_its_shape_exactly() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let shape_mesh = common::warped(&body);
    let template = DeformationTemplate::new(&body).unwrap();
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    let pose = TrianglePose::new(&parts, &hard_pose(), Blend::Rigid).unwrap();
    let shape = template.encode(&shape_mesh).unwrap();
    let posed = rigid_soup(&template, &shape_mesh, &pose);
    // Encoding the turned edges gives (R_b R, A, S) up to the rounding of the
    // turn (each turned edge within 3 sqrt(3) eps |e|) and of the encoding
    // (both in `encoding_rounding_bound`); unposing adds one 3x3 product of
    // rotations, 9 eps in the Frobenius norm, which bounds the distance.
    let unposed = unpose(&posed, &pose).unwrap();
    for t in 0..body.triangle_count() {
        let longest = shape_mesh.triangle_edges(t).map(|e| e.norm());
        let turn = 3.0 * 3f64.sqrt() * f64::EPSILON * longest[0].max(longest[1]);
        let bound =
            common::encoding_rounding_bound(&body, &shape_mesh, t, turn) + 9.0 * f64::EPSILON;
        let d = unposed.factors()[t].distance(&shape.factors()[t]);
        assert!(d <= bound, "triangle {t}: {d:e} > {bound:e}");
    }
    // The mutant: right composition (R R_b^T) does not unpose.
    let right: Power<GT> = Power::new(
        posed
            .factors()
            .iter()
            .zip(pose.rotations())
            .map(|(g, r)| {
                GT::from_parts(g.rotation().compose(&r.inverse()), *g.affine(), *g.scale())
            })
            .collect(),
    );
    assert!(largest_factor_distance(&right, &shape) > 0.1);
}

#[test]
fn vertex_posed_body_is_exact_inside_parts_and_leaves_a_residual_at_their_seams() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let shape_mesh = common::warped(&body);
    let template = DeformationTemplate::new(&body).unwrap();
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    let part_pose = hard_pose();
    // Every vertex turned by its own part's rotation about the origin: the
    // triangles across a seam are torn and sheared.
    let posed_mesh = shape_mesh
        .with_vertices(
            shape_mesh
                .vertices()
                .iter()
                .zip(body.vertices())
                .map(|(v, rest)| part_pose.rotations()[vertex_part(&body, rest)].act(v))
                .collect(),
        )
        .unwrap();
    let pose = TrianglePose::new(&parts, &part_pose, Blend::Rigid).unwrap();
    // The seams tear and shear their triangles, but none folds flat (a fold
    // would be a typed error, and this check would have nothing to say).
    let posed = template
        .encode(&posed_mesh)
        .expect("no seam triangle of the vertex-posed body folds flat");
    let unposed = unpose(&posed, &pose).unwrap();
    let shape = template.encode(&shape_mesh).unwrap();
    // Inside a part each vertex is turned by the same rotation, within
    // 3 sqrt(3) eps of the largest coordinate, so each edge within twice
    // that; unposing adds 9 eps (one 3x3 product of rotations).
    let turn = 6.0 * 3f64.sqrt() * f64::EPSILON * common::largest_coordinate(shape_mesh.vertices());
    let mut seam = 0.0f64;
    for t in 0..body.triangle_count() {
        let d = unposed.factors()[t].distance(&shape.factors()[t]);
        if parts.blend(t).len() == 1 {
            let bound =
                common::encoding_rounding_bound(&body, &shape_mesh, t, turn) + 9.0 * f64::EPSILON;
            assert!(d <= bound, "triangle {t} inside a part: {d:e} > {bound:e}");
        } else {
            seam = seam.max(d);
        }
    }
    assert!(seam > 0.1, "at the seams: {seam}");
}

#[test]
fn unpose_then_repose_is_the_identity_on_the_body_with_the_skinning_blend() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let template = DeformationTemplate::new(&body).unwrap();
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    let pose = TrianglePose::new(&parts, &hard_pose(), Blend::Skinning).unwrap();
    let g = template.encode(&common::warped(&body)).unwrap();
    // R_t (R_t^T R) is R up to two 3x3 products of rotations, each within
    // 9 eps in the Frobenius norm (3 eps per entry), which bounds the
    // distance; A and S pass through untouched.
    let back = repose(&unpose(&g, &pose).unwrap(), &pose).unwrap();
    assert!(largest_factor_distance(&back, &g) <= TWO_PRODUCTS);
    // And the mesh: the reconstruction of matrices within 18 eps of the
    // body's own, so within 18 eps of the longest edge of the rebuilding
    // floor (twice it: the solve's rounding is of the floor's size).
    let warped = common::warped(&body);
    let bound = 2.0 * common::reconstruction_floor(&body, &warped)
        + 18.0 * f64::EPSILON * common::longest_edge(&warped);
    let mesh = repose_mesh(
        &template,
        &Reconstructor::new(&body).unwrap(),
        &unpose(&g, &pose).unwrap(),
        &pose,
    )
    .unwrap();
    let error = rms_edge_error(&mesh, &warped).unwrap();
    assert!(error <= bound, "{error:e} > {bound:e}");
}

#[test]
fn karcher_mean_of_the_shape_parts_is_the_unposed_mean() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let template = DeformationTemplate::new(&body).unwrap();
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    let pose = TrianglePose::new(&parts, &hard_pose(), Blend::Skinning).unwrap();
    let shapes: Vec<Power<GT>> = (0..4)
        .map(|k| template.encode(&bent(&body, k)).unwrap())
        .collect();
    let posed: Vec<Power<GT>> = shapes.iter().map(|s| repose(s, &pose).unwrap()).collect();
    let options = MeanOptions::default();
    let shape_mean = karcher_mean_of_power(&shapes, None, &options, &MeshKernels)
        .unwrap()
        .mean;
    let posed_mean = karcher_mean_of_power(&posed, None, &options, &MeshKernels)
        .unwrap()
        .mean;
    // From the first sample the iterates are left-equivariant, rounding
    // aside; at most one iteration more or less (an update below the 1e-10
    // tolerance) separates the two: 1e-9 bounds that.
    let unposed_mean = unpose(&posed_mean, &pose).unwrap();
    assert!(largest_factor_distance(&unposed_mean, &shape_mean) < 1e-9);
}

/// The body bent and grown by an amount `k`: a family of shapes.
fn bent(body: &Mesh, k: usize) -> Mesh {
    let a = 0.05 * k as f64;
    body.with_vertices(
        body.vertices()
            .iter()
            .map(|p| {
                Vector3::new(
                    p.x * (1.0 + a * p.y.sin()),
                    p.y * (1.0 + 0.5 * a) + a * p.x * p.x,
                    p.z * (1.0 + a * p.x.cos()),
                )
            })
            .collect(),
    )
    .unwrap()
}

fn element() -> BoxedStrategy<GT> {
    (so3::<f64>(), ga::<f64>(), gs::<f64>())
        .prop_map(|(r, a, s)| GT::from_parts(r, a, s))
        .boxed()
}

fn rotations(n: usize) -> impl Strategy<Value = TrianglePose> {
    proptest::collection::vec(so3::<f64>(), n)
        .prop_map(|r| TrianglePose::from_rotations(r).unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn unpose_and_repose_are_inverse(g in power(element(), 6), pose in rotations(6)) {
        let back = repose(&unpose(&g, &pose).unwrap(), &pose).unwrap();
        prop_assert!(largest_factor_distance(&back, &g) <= TWO_PRODUCTS);
        let forth = unpose(&repose(&g, &pose).unwrap(), &pose).unwrap();
        prop_assert!(largest_factor_distance(&forth, &g) <= TWO_PRODUCTS);
    }

    #[test]
    fn a_common_left_rotation_keeps_distances(
        a in power(element(), 6), b in power(element(), 6), pose in rotations(6)
    ) {
        // d(R^T a, R^T b) = |log(a^-1 R R^T b)|: per factor the relative
        // rotation is a^-1 b's up to two more 3x3 products (18 eps, Frobenius),
        // and the angle's atan2 is well conditioned: each factor's distance
        // moves by at most that, and the power's root-sum-square of 6
        // factors by at most sqrt(6) times it.
        let (ua, ub) = (unpose(&a, &pose).unwrap(), unpose(&b, &pose).unwrap());
        let d = a.distance(&b);
        prop_assert!((ua.distance(&ub) - d).abs() <= 6f64.sqrt() * TWO_PRODUCTS * (1.0 + d));
    }
}

/// A mesh of the points, fanned from the first.
fn fan(points: Vec<Vector3<f64>>) -> Mesh {
    let triangles = (1..points.len() as u32 - 1)
        .map(|i| [0, i, i + 1])
        .collect();
    Mesh::new(points, triangles).unwrap()
}

/// The rotation by `angle` about a unit axis given by two spherical angles.
fn rotation(theta: f64, phi: f64, angle: f64) -> SO3 {
    let axis = Vector3::new(
        theta.sin() * phi.cos(),
        theta.sin() * phi.sin(),
        theta.cos(),
    );
    SO3::from_axis_angle(&axis, angle).unwrap()
}

fn points() -> impl Strategy<Value = Vec<Vector3<f64>>> {
    proptest::collection::vec(proptest::array::uniform3(-1.0f64..1.0), 4..20)
        .prop_map(|p| p.into_iter().map(Vector3::from).collect())
}

/// The ratio of the second to the first singular value of the points'
/// scatter: how far from collinear they are.
fn spread(points: &[Vector3<f64>]) -> f64 {
    let c = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let m = points.iter().fold(nalgebra::Matrix3::zeros(), |m, p| {
        m + (p - c) * (p - c).transpose()
    });
    let mut s = m.symmetric_eigenvalues();
    s.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    s[1] / s[0]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn kabsch_recovers_a_rotation(
        p in points(), theta in 0.0f64..PI, phi in 0.0f64..6.3, angle in 0.0f64..PI,
        shift in proptest::array::uniform3(-10.0f64..10.0),
    ) {
        prop_assume!(spread(&p) > 1e-2);
        check_kabsch(p, rotation(theta, phi, angle), Vector3::from(shift))?;
    }

    #[test]
    fn kabsch_recovers_a_rotation_near_pi(
        p in points(), theta in 0.0f64..PI, phi in 0.0f64..6.3, exponent in 0i32..16,
    ) {
        prop_assume!(spread(&p) > 1e-2);
        check_kabsch(p, rotation(theta, phi, PI - 10f64.powi(-exponent)), Vector3::zeros())?;
    }
}

fn check_kabsch(p: Vec<Vector3<f64>>, r: SO3, shift: Vector3<f64>) -> Result<(), TestCaseError> {
    let template = fan(p);
    let posed = template
        .with_vertices(
            template
                .vertices()
                .iter()
                .map(|v| r.act(v) + shift)
                .collect(),
        )
        .unwrap();
    let parts = PartLabels::from_labels(&template, vec![0; template.triangle_count()], 1).unwrap();
    let estimate = estimate_pose(&template, &posed, &parts).unwrap();
    // The rotation of an exact rigid motion, up to the rounding that
    // `kabsch_rounding_bound` derives (seen at most 140 eps, 1/40 of it).
    let d = estimate.rotations()[0].distance(&r);
    let bound = common::kabsch_rounding_bound(template.vertices(), posed.vertices());
    prop_assert!(d <= bound, "{:e} > {:e}", d, bound);
    Ok(())
}

#[test]
fn kabsch_recovers_the_turned_body_in_every_part() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    for angle in [0.0, 1e-9, 1.0, PI - 1e-9, PI] {
        let r = rotation(1.0, 2.0, angle);
        let posed = turned(&body, &r);
        let estimate = estimate_pose(&body, &posed, &parts).unwrap();
        for (part, rb) in estimate.rotations().iter().enumerate() {
            let indices = parts.part_vertices(part);
            let pick = |mesh: &Mesh| -> Vec<Vector3<f64>> {
                indices
                    .iter()
                    .map(|&i| mesh.vertices()[i as usize])
                    .collect()
            };
            let bound = common::kabsch_rounding_bound(&pick(&body), &pick(&posed));
            let d = rb.distance(&r);
            assert!(d <= bound, "angle {angle}, part {part}: {d:e} > {bound:e}");
        }
    }
}

#[test]
fn kabsch_of_a_degenerate_part_is_an_error() {
    let tetrahedron = common::octahedron(1.0);
    let parts = PartLabels::from_labels(&tetrahedron, vec![0, 0, 0, 0, 1, 1, 1, 1], 2).unwrap();
    // Part 1's posed vertices on a line, part 0's on one point.
    for collapse in [
        (|v: &Vector3<f64>| Vector3::new(v.x + v.y + v.z, 0.0, 0.0))
            as fn(&Vector3<f64>) -> Vector3<f64>,
        |_| Vector3::new(1.0, 2.0, 3.0),
    ] {
        let posed = tetrahedron
            .with_vertices(tetrahedron.vertices().iter().map(collapse).collect())
            .unwrap();
        assert!(matches!(
            estimate_pose(&tetrahedron, &posed, &parts),
            Err(FactoringError::DegeneratePart {
                part: 0,
                vertices: 5
            })
        ));
    }
    // A template part on a line: the rotation about it is free.
    let line = Mesh::new(
        vec![
            Vector3::zeros(),
            Vector3::x(),
            Vector3::x() * 2.0,
            Vector3::y(),
        ],
        vec![[0, 1, 2], [0, 1, 3]],
    )
    .unwrap();
    let parts = PartLabels::from_labels(&line, vec![1, 0], 2).unwrap();
    let turned_line = turned(&line, &rotation(0.3, 0.2, 1.0));
    assert!(matches!(
        estimate_pose(&line, &turned_line, &parts),
        Err(FactoringError::DegeneratePart {
            part: 1,
            vertices: 3
        })
    ));
    // Part 0 alone is fine, and is recovered.
    let parts = PartLabels::from_labels(&line, vec![0, 0], 1).unwrap();
    let pose = estimate_pose(&line, &turned_line, &parts).unwrap();
    assert!(pose.rotations()[0].distance(&rotation(0.3, 0.2, 1.0)) < 1e-12);
}

/// Triangle 0 weighted `w` on bone 0 and `1 - w` on bone 1 at every vertex;
/// triangles 1 and 2 wholly on bone 0 and bone 1, so that both bones label a
/// triangle (a bone labelling none takes no part in the blend).
fn two_bone_triangle(w: f64) -> (Mesh, PartLabels) {
    let corners = [Vector3::zeros(), Vector3::x(), Vector3::y()];
    let vertices = (0..3)
        .flat_map(|k| corners.map(|c| c + Vector3::z() * k as f64))
        .collect();
    let mesh = Mesh::new(vertices, vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]]).unwrap();
    let mut weights = vec![vec![(0, w), (1, 1.0 - w)]; 3];
    weights.extend(vec![vec![(0, 1.0)]; 3]);
    weights.extend(vec![vec![(1, 1.0)]; 3]);
    let parts = PartLabels::from_vertex_weights(&mesh, &weights, 2).unwrap();
    (mesh, parts)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn skinning_blend_about_one_axis_is_the_quaternion_mean(
        w in 0.05f64..0.95, first in -3.0f64..3.0, step in -3.0f64..3.0,
        theta in 0.0f64..PI, phi in 0.0f64..6.3,
    ) {
        let (_, parts) = two_bone_triangle(w);
        let pose = Pose::new(vec![rotation(theta, phi, first), rotation(theta, phi, first + step)]).unwrap();
        let blended = TrianglePose::new(&parts, &pose, Blend::Skinning).unwrap().rotations()[0];
        // The heaviest bone's quaternion q_h and the other's at half angle
        // step/2 from it: the normalized sum lies at half angle
        // atan2(w_o sin(step/2), w_h + w_o cos(step/2)) from q_h.
        let (heavy, other, signed) = if w >= 0.5 { (w, 1.0 - w, step) } else { (1.0 - w, w, -step) };
        let start = if w >= 0.5 { first } else { first + step };
        let half = (other * (signed / 2.0).sin()).atan2(heavy + other * (signed / 2.0).cos());
        let expected = rotation(theta, phi, start + 2.0 * half);
        prop_assert!(blended.distance(&expected) < 1e-12);
    }

    #[test]
    fn skinning_blend_agrees_with_the_karcher_mean_to_third_order(
        w in 0.05f64..0.95, a in proptest::array::uniform3(-1.0f64..1.0),
        b in proptest::array::uniform3(-1.0f64..1.0), spread in 1e-3f64..0.3,
    ) {
        let (_, parts) = two_bone_triangle(w);
        let r0 = SO3::exp(&Vector3::from(a));
        let step = Vector3::from(b) * spread;
        let r1 = r0.compose(&SO3::exp(&step));
        let pose = Pose::new(vec![r0, r1]).unwrap();
        let blended = TrianglePose::new(&parts, &pose, Blend::Skinning).unwrap().rotations()[0];
        let karcher = karcher_mean(&[r0, r1], Some(&[w, 1.0 - w]), &MeanOptions {
            tolerance: 1e-14,
            ..MeanOptions::default()
        }).unwrap().mean;
        // Both lie on the geodesic r0 exp(s step) (the quaternion sum of two
        // rotations about one axis, and the weighted mean of two points of a
        // geodesic), at s = 2 atan2((1-w) sin(t/2), w + (1-w) cos(t/2)) / t
        // and s = 1 - w. Expanding their difference (sympy) in t = |step|:
        // c t^3 (1 - (12w^2 - 12w + 1) t^2 / 80 + O(t^4)) with
        // c = w(2w - 1)(w - 1)/24, where |12w^2 - 12w + 1| <= 2 and the
        // further terms (at most 6.4e-4 t^4, 1.7e-5 t^6, ... relative for w
        // in [0, 1]) stay below t^4/1000 for t <= |b| spread <= 0.52.
        // The distance is sqrt(2) times the angle; its rounding (the
        // blend's normalization, the mean's exp and log, the distance's
        // log) stays below 32 eps.
        let t = step.norm();
        let third = (w * (2.0 * w - 1.0) * (w - 1.0)).abs() * t.powi(3) / 24.0;
        let d = blended.distance(&karcher) / 2f64.sqrt();
        let bound = third * (t * t / 40.0 + t.powi(4) / 1000.0) + 32.0 * f64::EPSILON;
        prop_assert!((d - third).abs() <= bound, "{:e} against {:e} (bound {:e})", d, third, bound);
    }
}

#[test]
fn factored_models_of_turned_bodies_are_the_models_of_the_unturned_ones() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    let shapes: Vec<Mesh> = (0..5).map(|k| bent(&body, k)).collect();
    let part_poses: Vec<Pose> = (0..5)
        .map(|k| Pose::new(vec![rotation(0.5 * k as f64, 1.0, 0.7 * k as f64); PARTS]).unwrap())
        .collect();
    let posed: Vec<Mesh> = shapes
        .iter()
        .zip(&part_poses)
        .map(|(s, p)| turned(s, &p.rotations()[0]))
        .collect();
    let poses: Vec<TrianglePose> = part_poses
        .iter()
        .map(|p| TrianglePose::new(&parts, p, Blend::Skinning).unwrap())
        .collect();
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let options = ModelOptions::new(encoding, ComponentCount::All);
        let model = FactoredModel::fit(&body, &posed, &poses, &options).unwrap();
        let reference = common::fit_with(&body, &shapes, &options).unwrap();
        let factored = model.shape_model().encoding();
        assert_eq!(factored, encoding);
        // The same samples up to a few eps of rounding per triangle: the
        // spectra and coefficients agree to 1e-9 relative (the Karcher
        // tolerance 1e-10 bounds the means' difference).
        let (ours, theirs) = (model.shape_model().eigenvalues(), reference.eigenvalues());
        assert_eq!(ours.len(), theirs.len());
        for (a, b) in ours.iter().zip(&theirs) {
            assert!(
                (a - b).abs() <= 1e-9 * theirs[0],
                "{factored:?}: {a} against {b}"
            );
        }
        let scale = theirs[0].sqrt();
        let mut lists: Vec<Vec<f64>> = Vec::new();
        for k in 0..5 {
            let c = model.project(&posed[k], &poses[k]).unwrap();
            let d = reference.project(&shapes[k]).unwrap();
            for (x, y) in c.iter().zip(&d) {
                assert!(
                    (x - y).abs() <= 1e-8 * scale,
                    "{factored:?} body {k}: {x} against {y}"
                );
            }
            // Body k's shape in body j's pose: body j's turn of shape k.
            let j = (k + 2) % 5;
            let transferred = model.synthesize(&c, &poses[j]).unwrap();
            let truth = turned(&shapes[k], &part_poses[j].rotations()[0]);
            assert!(rms_edge_error(&transferred, &truth).unwrap() < 1e-8 * body.size());
            let rebuilt = model.reconstruct(&posed[k], &poses[k], c.len()).unwrap();
            assert!(rms_edge_error(&rebuilt, &posed[k]).unwrap() < 1e-8 * body.size());
            lists.push(c);
        }
        // Batched synthesis (the shape model's tangents in one product,
        // meshes four side by side, each in its own pose) is the single
        // synthesis of each list: they differ only in the order of the
        // coefficient sums (at most 4 terms), a few eps relative, which the
        // exponential and the solve carry over: seen under 1e-16 of the
        // body's size, so 1e-13 leaves the solve's conditioning a factor of
        // 1000 (a wrong pose is off by 5e-3 of it).
        let slices: Vec<&[f64]> = (0..7)
            .map(|i| &lists[i % 5][..i.min(lists[0].len())])
            .collect();
        let into: Vec<&TrianglePose> = (0..7).map(|i| &poses[(i + 1) % 5]).collect();
        let batched = model
            .synthesize_many_with(&slices, &into, |i, mesh| Ok::<_, FactoringError>((i, mesh)))
            .unwrap();
        assert_eq!(batched.len(), slices.len());
        for (i, (index, mesh)) in batched.iter().enumerate() {
            assert_eq!(*index, i);
            let one = model.synthesize(slices[i], into[i]).unwrap();
            let error = rms_edge_error(mesh, &one).unwrap();
            assert!(
                error < 1e-13 * body.size(),
                "{factored:?} list {i}: {error}"
            );
        }
    }
}

/// The factored fit makes each body's shape part as it needs it (by
/// blocks of triangles for the Lie mean, by batches for the tangents): its
/// model is the fit of the held shape parts, bit for bit, for both
/// encodings. The body has 16,218 triangles, so the Lie mean runs over
/// several blocks; every part has its own rotation, some near pi.
#[test]
fn factored_fits_are_the_fits_of_the_held_shape_parts_bit_for_bit() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let parts = PartLabels::from_vertex_weights(&body, &position_weights(&body), PARTS).unwrap();
    // More bodies than a batch (64), so that batches start past body 0.
    let count = 70;
    let posed: Vec<Mesh> = (0..count)
        .map(|k| {
            let shape = bent(&body, k % 7);
            let grown = 1.0 + 0.01 * k as f64;
            turned(
                &shape
                    .with_vertices(shape.vertices().iter().map(|v| v * grown).collect())
                    .unwrap(),
                &hard_pose().rotations()[k % PARTS],
            )
        })
        .collect();
    let poses: Vec<TrianglePose> = (0..count)
        .map(|k| {
            let turn = rotation(0.3 * k as f64, 1.0, 0.04 * k as f64);
            let rotations = hard_pose()
                .rotations()
                .iter()
                .map(|r| r.compose(&turn))
                .collect();
            TrianglePose::new(&parts, &Pose::new(rotations).unwrap(), Blend::Skinning).unwrap()
        })
        .collect();
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let options = ModelOptions::new(encoding, ComponentCount::All);
        let model = FactoredModel::fit(&body, &posed, &poses, &options).unwrap();
        let shapes: Vec<Power<GT>> = posed
            .iter()
            .zip(&poses)
            .map(|(b, p)| model.shape_part(b, p).unwrap())
            .collect();
        let encoder = MeshEncoder::new(&body, encoding).unwrap();
        let samples = if encoding == Encoding::Lie {
            EncodedMeshes::Lie(shapes.clone())
        } else {
            // Each shape part's matrices, flattened row-major.
            let deformation = DeformationTemplate::new(&body).unwrap();
            EncodedMeshes::Euclidean(
                shapes
                    .iter()
                    .map(|s| {
                        let matrices = deformation.decode(s).unwrap();
                        let flat = matrices
                            .iter()
                            .flat_map(|q| (0..9).map(move |e| q[(e / 3, e % 3)]));
                        Rn::new(nalgebra::DVector::from_iterator(9 * matrices.len(), flat))
                    })
                    .collect(),
            )
        };
        let held = ShapeModel::fit(encoder, &samples, &options).unwrap().model;
        assert_eq!(
            model.shape_model().eigenvalues(),
            held.eigenvalues(),
            "{encoding:?}"
        );
        assert_eq!(
            model.project_shapes(&shapes).unwrap(),
            held.batch().project(&samples).unwrap(),
            "{encoding:?}"
        );
        let mean = model.shape_model().matrices(&[]).unwrap();
        assert_eq!(mean, held.matrices(&[]).unwrap(), "{encoding:?}");
    }
    // A body that cannot be encoded is named by its index in the whole,
    // from the Lie mean's blocks and from the Euclidean mean's batches.
    let mut flattened = posed.clone();
    flattened[66] = body
        .with_vertices(vec![Vector3::zeros(); body.vertices().len()])
        .unwrap();
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let options = ModelOptions::new(encoding, ComponentCount::All);
        assert!(
            matches!(
                FactoredModel::fit(&body, &flattened, &poses, &options),
                Err(FactoringError::Model(lie_shapes::ModelError::Deformation {
                    mesh: 66,
                    ..
                }))
            ),
            "{encoding:?}"
        );
    }
    // A pose of the wrong size is refused before any body is encoded.
    let mut short = poses.clone();
    short[3] = TrianglePose::from_rotations(vec![SO3::identity(); 7]).unwrap();
    let options = ModelOptions::new(Encoding::Lie, ComponentCount::All);
    assert!(matches!(
        FactoredModel::fit(&body, &posed, &short, &options),
        Err(FactoringError::SizeMismatch { expected, found: 7, .. }) if expected == body.triangle_count()
    ));
}

#[test]
fn bad_input_is_a_typed_error() {
    let mesh = common::octahedron(1.0);
    assert!(matches!(
        PartLabels::from_labels(&mesh, vec![0; 7], 1),
        Err(FactoringError::SizeMismatch {
            expected: 8,
            found: 7,
            ..
        })
    ));
    assert!(matches!(
        PartLabels::from_labels(&mesh, vec![0, 0, 0, 0, 0, 2, 0, 0], 2),
        Err(FactoringError::LabelOutOfRange {
            triangle: 5,
            label: 2,
            part_count: 2
        })
    ));
    let mut weights = vec![vec![(0, 1.0)]; 6];
    weights[4] = vec![(3, 1.0)];
    assert!(matches!(
        PartLabels::from_vertex_weights(&mesh, &weights, 3),
        Err(FactoringError::BoneOutOfRange {
            vertex: 4,
            bone: 3,
            part_count: 3
        })
    ));
    weights[4] = vec![(1, -0.5)];
    assert!(matches!(
        PartLabels::from_vertex_weights(&mesh, &weights, 3),
        Err(FactoringError::BadWeight {
            vertex: 4,
            bone: 1,
            ..
        })
    ));
    weights[4] = vec![(1, f64::INFINITY)];
    assert!(matches!(
        PartLabels::from_vertex_weights(&mesh, &weights, 3),
        Err(FactoringError::BadWeight { vertex: 4, .. })
    ));
    // Triangle 0 is (0, 2, 4): none of its vertices weighted.
    let mut unweighted = vec![vec![(0, 1.0)]; 6];
    for v in [0, 2, 4] {
        unweighted[v] = vec![(1, 0.0)];
    }
    assert!(matches!(
        PartLabels::from_vertex_weights(&mesh, &unweighted, 3),
        Err(FactoringError::UnweightedTriangle { triangle: 0 })
    ));
    assert!(matches!(
        PartLabels::from_vertex_weights(&mesh, &weights[..5], 3),
        Err(FactoringError::SizeMismatch {
            expected: 6,
            found: 5,
            ..
        })
    ));
    let parts = PartLabels::from_labels(&mesh, vec![0, 1, 0, 1, 0, 1, 0, 1], 2).unwrap();
    assert!(matches!(
        TrianglePose::new(&parts, &Pose::identity(3), Blend::Rigid),
        Err(FactoringError::SizeMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
    let poisoned = SO3::from_matrix_unchecked(nalgebra::Matrix3::from_element(f64::NAN));
    assert!(matches!(
        Pose::new(vec![SO3::exp(&Vector3::x()), poisoned]),
        Err(FactoringError::InvalidRotation { part: 1, .. })
    ));
    assert!(matches!(
        TrianglePose::from_rotations(vec![poisoned]),
        Err(FactoringError::InvalidRotation { part: 0, .. })
    ));
    let pose = TrianglePose::new(&parts, &Pose::identity(2), Blend::Rigid).unwrap();
    let g = Power::<GT>::exp(&nalgebra::DVector::from_element(6 * 7, 0.1));
    assert!(matches!(
        unpose(&g, &pose),
        Err(FactoringError::SizeMismatch {
            expected: 7,
            found: 8,
            ..
        })
    ));
    assert!(matches!(
        repose(&g, &pose),
        Err(FactoringError::SizeMismatch { .. })
    ));
    let other = common::octahedron(2.0);
    let fewer = Mesh::new(other.vertices().to_vec(), other.triangles()[..7].to_vec()).unwrap();
    assert!(matches!(
        estimate_pose(&mesh, &fewer, &parts),
        Err(FactoringError::SizeMismatch { .. })
    ));
    let bodies = vec![mesh.clone(), other.clone()];
    assert!(matches!(
        FactoredModel::fit(
            &mesh,
            &bodies,
            std::slice::from_ref(&pose),
            &ModelOptions::new(Encoding::Lie, ComponentCount::All)
        ),
        Err(FactoringError::SizeMismatch {
            expected: 2,
            found: 1,
            ..
        })
    ));
    // A body that cannot be encoded is named.
    let flat = other.with_vertices(vec![Vector3::zeros(); 6]).unwrap();
    let bodies = vec![mesh.clone(), flat];
    assert!(matches!(
        FactoredModel::fit(
            &mesh,
            &bodies,
            &[pose.clone(), pose.clone()],
            &ModelOptions::new(Encoding::Lie, ComponentCount::All)
        ),
        Err(FactoringError::Model(lie_shapes::ModelError::Deformation {
            mesh: 1,
            ..
        }))
    ));
    let model = FactoredModel::fit(
        &mesh,
        &[mesh.clone(), other.clone(), common::octahedron(1.5)],
        &[pose.clone(), pose.clone(), pose.clone()],
        &ModelOptions::new(Encoding::LieMatrices, ComponentCount::All),
    )
    .unwrap();
    assert!(model.synthesize(&[f64::NAN], &pose).is_err());
    let short = TrianglePose::from_rotations(vec![SO3::exp(&Vector3::x()); 3]).unwrap();
    assert!(matches!(
        model.synthesize(&[], &short),
        Err(FactoringError::SizeMismatch {
            expected: 8,
            found: 3,
            ..
        })
    ));
}
