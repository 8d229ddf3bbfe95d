//! Pose and shape factored on real posed MakeHuman bodies: the rig's bones as
//! parts, its kinematics as the known pose, against what the algebra says
//! (docs/math.md, section 21).
#![cfg(feature = "app")]

mod common;

use lie_groups::SO3;
use lie_groups::prelude::*;
use lie_shapes::app::makehuman::{
    Assets, BODY_VERTICES, Pose as RigPose, Rig, posed_population, sample_parameters, sample_poses,
};
use lie_shapes::{
    Blend, DeformationTemplate, Encoding, FactoredModel, Mesh, ModelOptions, PartLabels, Pose,
    Reconstructor, TrianglePose, estimate_pose, mean_vertex_error, repose_mesh, rms_edge_error,
    unpose,
};
use lie_stats::ComponentCount;

struct Setup {
    assets: Assets,
    rig: Rig,
    parts: PartLabels,
}

fn setup() -> Option<Setup> {
    let dir = common::makehuman_dir()?;
    let assets = Assets::load(&dir).unwrap();
    let rig = Rig::load(&dir).unwrap();
    let parts =
        PartLabels::from_vertex_weights(assets.base(), &rig.body_weights(), rig.len()).unwrap();
    Some(Setup { assets, rig, parts })
}

/// `count` random shapes and random poses of `spread`.
fn shapes_and_poses(
    s: &Setup,
    count: usize,
    seed: u64,
    spread: f64,
) -> (
    Vec<lie_shapes::app::makehuman::BodyParameters>,
    Vec<RigPose>,
) {
    (
        sample_parameters(count, seed, &s.assets.measure_names()),
        sample_poses(count, seed, spread).unwrap(),
    )
}

/// A body's known part pose, from all its base-mesh vertices.
fn known_pose(rig: &Rig, vertices: &[nalgebra::Vector3<f64>], pose: &RigPose) -> Pose {
    Pose::new(rig.bone_rotations(vertices, pose).unwrap()).unwrap()
}

/// `count` bodies of random shapes in random poses of spread 0.5, with their
/// shapes at rest and their known poses.
fn population(s: &Setup, count: usize, seed: u64) -> (Vec<Mesh>, Vec<Mesh>, Vec<Pose>) {
    let (parameters, poses) = shapes_and_poses(s, count, seed, 0.5);
    let posed = posed_population(&s.assets, &s.rig, &parameters, &poses).unwrap();
    let rest = s.assets.population(&parameters).unwrap();
    let known = parameters
        .iter()
        .zip(&poses)
        .enumerate()
        .map(|(i, (p, pose))| known_pose(&s.rig, &s.assets.full_vertices(p, i).unwrap(), pose))
        .collect();
    (posed, rest, known)
}

/// Per triangle, the bone that alone moves all three of its vertices (weight
/// 1 each), if one does: linear blend skinning moves such a triangle
/// rigidly by that bone's transform.
fn single_bones(s: &Setup) -> Vec<Option<usize>> {
    let weights = s.rig.body_weights();
    s.assets
        .base()
        .triangles()
        .iter()
        .map(|tri| {
            let [a, b, c] = tri.map(|v| &weights[v as usize]);
            let one = a.len() == 1 && b.len() == 1 && c.len() == 1;
            (one && a[0].0 == b[0].0 && b[0].0 == c[0].0).then_some(a[0].0)
        })
        .collect()
}

/// Mean vertex distance after moving the vertex means together (a
/// reconstruction fixes no translation).
fn centred_error(a: &Mesh, b: &Mesh) -> f64 {
    let shift = b.centroid() - a.centroid();
    let moved = a
        .with_vertices(a.vertices().iter().map(|v| v + shift).collect())
        .unwrap();
    mean_vertex_error(&moved, b).unwrap()
}

#[test]
fn the_bones_label_every_body_triangle_and_the_identity_pose_unposes_nothing() {
    let Some(s) = setup() else {
        return;
    };
    assert_eq!(s.parts.triangle_count(), 26_756);
    assert_eq!(s.rig.body_weights().len(), BODY_VERTICES);
    let labelled = (0..s.parts.part_count())
        .filter(|&b| !s.parts.part_vertices(b).is_empty())
        .count();
    // The body's skin is carried by many of the 163 bones (spine, limbs,
    // fingers, face), not by one.
    assert!(
        labelled > 50 && labelled <= 163,
        "{labelled} bones label triangles"
    );
    // The identity pose turns no bone (the kinematics compose rest frames
    // with their inverses: rounding only) and unposes a body to itself.
    let parameters = sample_parameters(1, 5, &s.assets.measure_names());
    let vertices = s.assets.full_vertices(&parameters[0], 0).unwrap();
    let identity = known_pose(&s.rig, &vertices, &RigPose::default());
    for (b, r) in identity.rotations().iter().enumerate() {
        // A product of about ten rotation matrices along a bone chain: a
        // few ulps each.
        assert!(r.distance(&SO3::identity()) < 1e-13, "bone {b}");
    }
    let body = s.assets.body(&parameters[0], 0).unwrap();
    let template = DeformationTemplate::new(s.assets.base()).unwrap();
    let encoded = template.encode(&body).unwrap();
    let pose = TrianglePose::new(&s.parts, &identity, Blend::Skinning).unwrap();
    let unposed = unpose(&encoded, &pose).unwrap();
    assert!(unposed.distance(&encoded) < 1e-11);
}

#[test]
fn a_triangle_moved_by_one_bone_alone_unposes_to_its_rest_deformation() {
    let Some(s) = setup() else {
        return;
    };
    let (parameters, poses) = shapes_and_poses(&s, 3, 11, 1.0);
    let template = DeformationTemplate::new(s.assets.base()).unwrap();
    let bones = single_bones(&s);
    let single: Vec<usize> = (0..bones.len()).filter(|&t| bones[t].is_some()).collect();
    assert!(single.len() > 3_000, "{} rigid triangles", single.len());
    for (i, (p, pose)) in parameters.iter().zip(&poses).enumerate() {
        let vertices = s.assets.full_vertices(p, i).unwrap();
        let rest = template.encode(&s.assets.body(p, i).unwrap()).unwrap();
        let posed = template
            .encode(&s.rig.pose_body(&s.assets, p, pose, i).unwrap())
            .unwrap();
        let known = known_pose(&s.rig, &vertices, pose);
        let unposed = unpose(
            &posed,
            &TrianglePose::new(&s.parts, &known, Blend::Rigid).unwrap(),
        )
        .unwrap();
        // The rigid triangles' label is their bone; the shape part must be
        // the rest deformation. Such a triangle's vertices move by one
        // skinning transform `v' = R v + t`, and unposing turns back by the
        // same `R`, so only rounding is left: each posed coordinate is within
        // `(3 sqrt(3) + 2) eps X` (a 3-term product with `R`, the sum with
        // `t`; `X` the largest coordinate), each posed edge within twice
        // that, which `encoding_rounding_bound` carries into the deformation
        // of both encodings; unposing adds one 3x3 product, 9 eps.
        let rest_mesh = s.assets.body(p, i).unwrap();
        let posed_mesh = s.rig.pose_body(&s.assets, p, pose, i).unwrap();
        let largest = common::largest_coordinate(rest_mesh.vertices())
            .max(common::largest_coordinate(posed_mesh.vertices()));
        let edge_error = 2.0 * (3.0 * 3f64.sqrt() + 2.0) * f64::EPSILON * largest;
        for &t in &single {
            assert_eq!(Some(s.parts.label(t)), bones[t]);
            let bound =
                common::encoding_rounding_bound(s.assets.base(), &posed_mesh, t, edge_error)
                    + common::encoding_rounding_bound(s.assets.base(), &rest_mesh, t, 0.0)
                    + 9.0 * f64::EPSILON;
            let d = unposed.factors()[t].distance(&rest.factors()[t]);
            assert!(d <= bound, "body {i}, triangle {t}: {d:e} > {bound:e}");
        }
        // And the pose is not the identity there (the test is not empty).
        let turned = single
            .iter()
            .filter(|&&t| posed.factors()[t].distance(&rest.factors()[t]) > 0.1)
            .count();
        assert!(turned > 500, "body {i}: {turned} turned triangles");
    }
}

#[test]
fn the_kabsch_pose_of_rigidly_moved_parts_is_the_known_pose() {
    let Some(s) = setup() else {
        return;
    };
    let (parameters, poses) = shapes_and_poses(&s, 2, 23, 1.0);
    // Each triangle moved by one bone alone keeps its bone as its part; every
    // other triangle goes into one extra part, whose rotation is not checked.
    let other = s.rig.len();
    let labels: Vec<usize> = single_bones(&s)
        .into_iter()
        .map(|b| b.unwrap_or(other))
        .collect();
    let rigid_parts = PartLabels::from_labels(s.assets.base(), labels, other + 1).unwrap();
    for (i, (p, pose)) in parameters.iter().zip(&poses).enumerate() {
        let rest = s.assets.body(p, i).unwrap();
        let posed = s.rig.pose_body(&s.assets, p, pose, i).unwrap();
        let known = known_pose(&s.rig, &s.assets.full_vertices(p, i).unwrap(), pose);
        // The body's own rest shape as the template: the parts' vertices are
        // moved rigidly, so Kabsch is exact up to rounding, amplified by the
        // part's spread, which `kabsch_rounding_bound` derives per part.
        let estimated = estimate_pose(&rest, &posed, &rigid_parts).unwrap();
        let mut checked = 0;
        for b in 0..other {
            let indices = rigid_parts.part_vertices(b);
            if indices.is_empty() {
                continue;
            }
            let pick = |mesh: &Mesh| -> Vec<nalgebra::Vector3<f64>> {
                indices
                    .iter()
                    .map(|&v| mesh.vertices()[v as usize])
                    .collect()
            };
            let bound = common::kabsch_rounding_bound(&pick(&rest), &pick(&posed));
            let error = estimated.rotations()[b].distance(&known.rotations()[b]);
            assert!(error <= bound, "body {i}, bone {b}: {error:e} > {bound:e}");
            checked += 1;
        }
        assert!(checked > 20, "{checked} bones checked");
    }
}

#[test]
fn a_shape_transferred_into_its_own_pose_is_the_body_and_the_factored_models_rebuild_training_bodies()
 {
    let Some(s) = setup() else {
        return;
    };
    let (posed, _, known) = population(&s, 6, 31);
    let template = DeformationTemplate::new(s.assets.base()).unwrap();
    let reconstructor = Reconstructor::new(s.assets.base()).unwrap();
    let poses: Vec<TrianglePose> = known
        .iter()
        .map(|k| TrianglePose::new(&s.parts, k, Blend::Skinning).unwrap())
        .collect();
    // A's shape part in A's own pose: the deformation itself up to the two
    // 3x3 products of unposing and reposing (each within 9 eps in the
    // Frobenius norm), whose least-squares mesh is A up to a translation.
    // The solve is backward stable, so its rounding is that of rebuilding A
    // from its own encoding (the floors, in edges and in centred vertices),
    // twice for a margin; the 18 eps relative change of the deformations
    // moves each edge by 18 eps of its length and each vertex by at most
    // that along a path of edges from the centre.
    let shape = unpose(&template.encode(&posed[0]).unwrap(), &poses[0]).unwrap();
    let same = repose_mesh(&template, &reconstructor, &shape, &poses[0]).unwrap();
    let (edge_floor, vertex_floor) = rebuilding_floors(&template, &reconstructor, &posed[0]);
    let longest = common::longest_edge(&posed[0]);
    let two_products = 18.0 * f64::EPSILON;
    let edge_bound = 2.0 * edge_floor + two_products * longest;
    let vertex_bound = 2.0 * vertex_floor + two_products * longest * path_hops(&posed[0]);
    let edges = rms_edge_error(&same, &posed[0]).unwrap();
    let vertices = centred_error(&same, &posed[0]);
    assert!(edges <= edge_bound, "{edges:e} > {edge_bound:e}");
    assert!(vertices <= vertex_bound, "{vertices:e} > {vertex_bound:e}");
    // In another body's pose it is no longer A (the test can fail).
    let moved = repose_mesh(&template, &reconstructor, &shape, &poses[1]).unwrap();
    assert!(centred_error(&moved, &posed[0]) > 0.1);
    // At full rank the training bodies' shape parts are in the span of the
    // directions (PGA: their logs at the mean; PCA: their centred vectors),
    // so each is rebuilt in its own pose exactly, up to rounding of the
    // directions: computed from the n x n Gram matrix, they are orthonormal
    // to eps lambda_1 / lambda_k, which is the relative error of a training
    // body's tangent rebuilt from its coefficients (of norm up to sqrt of
    // n lambda_1 in the metric), hence of each triangle's deformation and
    // so of each edge.
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let model = FactoredModel::fit(
            s.assets.base(),
            &posed,
            &poses,
            &ModelOptions::new(encoding, ComponentCount::All),
        )
        .unwrap();
        assert_eq!(model.shape_model().component_count(), 5);
        let eigenvalues = model.shape_model().eigenvalues();
        let spread = eigenvalues[0] / eigenvalues[4];
        for (i, body) in posed.iter().enumerate() {
            let rebuilt = model.reconstruct(body, &poses[i], 5).unwrap();
            let error = rms_edge_error(&rebuilt, body).unwrap();
            let (floor, _) = rebuilding_floors(&template, &reconstructor, body);
            let bound = 2.0 * floor + 64.0 * f64::EPSILON * spread * common::longest_edge(body);
            assert!(
                error <= bound,
                "{encoding:?}, body {i}: {error:e} > {bound:e}"
            );
        }
    }
}

/// The edge RMS and centred vertex errors of rebuilding `body` from its own
/// encoding: the rounding floor of the least-squares solve on this template
/// (see `common::reconstruction_floor`).
fn rebuilding_floors(
    template: &DeformationTemplate,
    reconstructor: &Reconstructor,
    body: &Mesh,
) -> (f64, f64) {
    let matrices = template.decode(&template.encode(body).unwrap()).unwrap();
    let rebuilt = reconstructor.reconstruct(&matrices).unwrap();
    (
        rms_edge_error(&rebuilt, body).unwrap(),
        centred_error(&rebuilt, body),
    )
}

/// Twice the number of edges on the longest shortest path from vertex 0
/// (breadth first): at least the hops from the centre to any vertex.
fn path_hops(mesh: &Mesh) -> f64 {
    let mut neighbours = vec![Vec::new(); mesh.vertices().len()];
    for tri in mesh.triangles() {
        for (a, b) in [(0, 1), (1, 2), (2, 0)] {
            neighbours[tri[a] as usize].push(tri[b] as usize);
            neighbours[tri[b] as usize].push(tri[a] as usize);
        }
    }
    let mut depth = vec![usize::MAX; neighbours.len()];
    let mut queue = std::collections::VecDeque::from([0]);
    depth[0] = 0;
    let mut deepest = 0;
    while let Some(v) = queue.pop_front() {
        deepest = deepest.max(depth[v]);
        for &w in &neighbours[v] {
            if depth[w] == usize::MAX {
                depth[w] = depth[v] + 1;
                queue.push_back(w);
            }
        }
    }
    2.0 * deepest as f64
}

#[test]
fn factoring_beats_the_unfactored_model_on_held_out_posed_bodies() {
    let Some(s) = setup() else {
        return;
    };
    // 10 bodies to fit, 4 held out, k = 5.
    let (posed, rest, known) = population(&s, 14, 41);
    let poses: Vec<TrianglePose> = known
        .iter()
        .map(|k| TrianglePose::new(&s.parts, k, Blend::Skinning).unwrap())
        .collect();
    let options = ModelOptions::new(Encoding::Lie, ComponentCount::Count(5));
    let factored =
        FactoredModel::fit(s.assets.base(), &posed[..10], &poses[..10], &options).unwrap();
    let plain = common::fit_with(s.assets.base(), &posed[..10], &options).unwrap();
    let unposed = common::fit_with(s.assets.base(), &rest[..10], &options).unwrap();
    let (mut f, mut p, mut u) = (0.0, 0.0, 0.0);
    for i in 10..14 {
        f += rms_edge_error(
            &factored.reconstruct(&posed[i], &poses[i], 5).unwrap(),
            &posed[i],
        )
        .unwrap();
        p += rms_edge_error(&plain.reconstruct(&posed[i], 5).unwrap(), &posed[i]).unwrap();
        u += rms_edge_error(&unposed.reconstruct(&rest[i], 5).unwrap(), &rest[i]).unwrap();
    }
    // The pose varies from body to body: 5 components of the posed bodies
    // spend themselves on it, the factored ones on shape. The shape space of
    // the rest bodies bounds the factored one from below, up to the skinning
    // residual near the joints (which the factoring leaves in the shape part).
    assert!(f < 0.8 * p, "factored {f} against unfactored {p}");
    assert!(u < f, "unposed {u} against factored {f}");
}
