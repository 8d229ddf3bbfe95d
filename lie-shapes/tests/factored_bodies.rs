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
        let mut worst: f64 = 0.0;
        for &t in &single {
            // The rigid triangles' label is their bone; the shape part must be
            // the rest deformation. Posed positions carry rounding of ~1e-15
            // relative on ~10 dm coordinates, so ~1e-14 dm on edges of ~0.1 dm:
            // ~1e-13 in the deformation; 1e-10 leaves a margin of 1000.
            assert_eq!(Some(s.parts.label(t)), bones[t]);
            worst = worst.max(unposed.factors()[t].distance(&rest.factors()[t]));
        }
        assert!(worst < 1e-10, "body {i}: {worst:e}");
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
        // thinnest part's spread (a few vertices 0.05 dm apart against
        // coordinates of 10 dm: 1e-15 * 10 / 0.05 ~ 1e-13); 1e-9, as the
        // issue asks.
        let estimated = estimate_pose(&rest, &posed, &rigid_parts).unwrap();
        let mut checked = 0;
        for b in 0..other {
            if rigid_parts.part_vertices(b).is_empty() {
                continue;
            }
            let error = estimated.rotations()[b].distance(&known.rotations()[b]);
            assert!(error < 1e-9, "body {i}, bone {b}: {error:e}");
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
    // A's shape part in A's own pose: the deformation itself, whose
    // least-squares mesh is A up to a translation (the reconstruction of a
    // mesh's own edges is exact to rounding, ~1e-13 dm here).
    let shape = unpose(&template.encode(&posed[0]).unwrap(), &poses[0]).unwrap();
    let same = repose_mesh(&template, &reconstructor, &shape, &poses[0]).unwrap();
    assert!(rms_edge_error(&same, &posed[0]).unwrap() < 1e-9);
    assert!(centred_error(&same, &posed[0]) < 1e-9);
    // In another body's pose it is no longer A (the test can fail).
    let moved = repose_mesh(&template, &reconstructor, &shape, &poses[1]).unwrap();
    assert!(centred_error(&moved, &posed[0]) > 0.1);
    // At full rank the training bodies' shape parts are in the span of the
    // directions (PGA: their logs at the mean; PCA: their centred vectors),
    // so each is rebuilt in its own pose exactly, up to rounding of the
    // eigenvectors: 1e-9 dm of edge RMS against edges of ~0.1 dm.
    for encoding in [Encoding::Lie, Encoding::LieMatrices] {
        let model = FactoredModel::fit(
            s.assets.base(),
            &posed,
            &poses,
            &ModelOptions::new(encoding, ComponentCount::All),
        )
        .unwrap();
        assert_eq!(model.shape_model().component_count(), 5);
        for (i, body) in posed.iter().enumerate() {
            let rebuilt = model.reconstruct(body, &poses[i], 5).unwrap();
            let error = rms_edge_error(&rebuilt, body).unwrap();
            assert!(error < 1e-9, "{encoding:?}, body {i}: {error:e}");
        }
    }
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
    let plain = lie_shapes::ShapeModel::fit_with(s.assets.base(), &posed[..10], &options).unwrap();
    let unposed = lie_shapes::ShapeModel::fit_with(s.assets.base(), &rest[..10], &options).unwrap();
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
