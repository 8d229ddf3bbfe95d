//! Unposing and reposing the 26,756-triangle MakeHuman body, with a known
//! pose and with the per-part Kabsch estimate, on one thread and on all.
//! Two part labellings: `grid`, synthetic (32 parts on a grid of height and
//! width, each vertex weighted on its nearest parts, so that seams blend as
//! skinning weights do), and `rig`, the MPFB2 rig's bones by their skinning
//! weights with a body posed by the rig and its known pose (what `reproduce
//! --posed` unposes). Needs the MakeHuman data (`LIE_SHAPES_DATA`); without
//! it, says so and measures nothing.

use criterion::{Criterion, criterion_group, criterion_main};
use lie_groups::{LieGroup, SO3};
use lie_shapes::{
    Blend, DeformationTemplate, Mesh, PartLabels, Pose, Reconstructor, TrianglePose, estimate_pose,
    repose, repose_mesh, unpose,
};
use nalgebra::Vector3;
use std::hint::black_box;

#[path = "../tests/common/mod.rs"]
mod common;

const ROWS: usize = 8;
const COLUMNS: usize = 4;

/// Each vertex weighted on the grid cells whose centres are within one and a
/// half cells of it, by a linear falloff.
fn grid_weights(body: &Mesh) -> Vec<Vec<(usize, f64)>> {
    let (low, high) = body.vertices().iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(l, h), v| (l.inf(v), h.sup(v)),
    );
    let size = high - low;
    body.vertices()
        .iter()
        .map(|v| {
            let row = (v.y - low.y) / size.y * ROWS as f64 - 0.5;
            let column = (v.x - low.x) / size.x * COLUMNS as f64 - 0.5;
            let mut list = Vec::new();
            for r in 0..ROWS {
                for c in 0..COLUMNS {
                    let distance = (row - r as f64).abs().max((column - c as f64).abs());
                    if distance < 1.5 {
                        list.push((r * COLUMNS + c, 1.5 - distance));
                    }
                }
            }
            list
        })
        .collect()
}

/// The body's labelling, a pose of it, and the body in that pose.
struct Case {
    name: &'static str,
    body: Mesh,
    parts: PartLabels,
    pose: Pose,
    posed_mesh: Mesh,
}

/// The synthetic grid: the posed body is the warp's shape part reposed
/// blended.
fn grid_case(body: &Mesh) -> Case {
    let parts = PartLabels::from_vertex_weights(body, &grid_weights(body), ROWS * COLUMNS).unwrap();
    let pose = Pose::new(
        (0..ROWS * COLUMNS)
            .map(|b| SO3::exp(&Vector3::new(0.1 * b as f64, -0.05 * b as f64, 0.3)))
            .collect(),
    )
    .unwrap();
    let template = DeformationTemplate::new(body).unwrap();
    let reconstructor = Reconstructor::new(body).unwrap();
    let shape = template.encode(&common::warped(body)).unwrap();
    let blended = TrianglePose::new(&parts, &pose, Blend::Skinning).unwrap();
    let posed_mesh = repose_mesh(&template, &reconstructor, &shape, &blended).unwrap();
    Case {
        name: "grid",
        body: body.clone(),
        parts,
        pose,
        posed_mesh,
    }
}

/// The MPFB2 rig's bones as parts (163, by the skinning weights), a body of
/// random shape in a random pose of spread 0.5 and its known pose: what
/// `reproduce --posed` unposes. `None` without the rig files, or without
/// the application (the `app` feature) that poses the body.
#[cfg(feature = "app")]
fn rig_case() -> Option<Case> {
    use lie_shapes::app::makehuman::{Assets, Rig, sample_parameters, sample_poses};
    let dir = common::makehuman_dir()?;
    let (assets, rig) = (Assets::load(&dir).ok()?, Rig::load(&dir).ok()?);
    let body = assets.base().clone();
    let parts = PartLabels::from_vertex_weights(&body, &rig.body_weights(), rig.len()).unwrap();
    let parameters = sample_parameters(1, 7, &assets.measure_names()).remove(0);
    let rig_pose = sample_poses(1, 7, 0.5).unwrap().remove(0);
    let vertices = assets.full_vertices(&parameters, 0).unwrap();
    let pose = Pose::new(rig.bone_rotations(&vertices, &rig_pose).unwrap()).unwrap();
    let posed_mesh = rig.pose_body(&assets, &parameters, &rig_pose, 0).unwrap();
    Some(Case {
        name: "rig",
        body,
        parts,
        pose,
        posed_mesh,
    })
}

#[cfg(not(feature = "app"))]
fn rig_case() -> Option<Case> {
    None
}

fn factoring(c: &mut Criterion) {
    // As the lie-bodies program does: faer's parallel workers spin and
    // starve rayon's pool, on which the per-triangle maps run.
    faer::set_global_parallelism(faer::Par::Seq);
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let cases: Vec<Case> = std::iter::once(grid_case(&body))
        .chain(rig_case())
        .collect();
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut group = c.benchmark_group("factoring_makehuman_body_26756");
    for case in &cases {
        let (body, parts, pose, posed_mesh) =
            (&case.body, &case.parts, &case.pose, &case.posed_mesh);
        let template = DeformationTemplate::new(body).unwrap();
        let reconstructor = Reconstructor::new(body).unwrap();
        let posed = template.encode(posed_mesh).unwrap();
        let blended = TrianglePose::new(parts, pose, Blend::Skinning).unwrap();
        let shape = unpose(&posed, &blended).unwrap();
        for threads in [1, all] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut bench = |name: &str, f: &(dyn Fn() + Sync)| {
                group.bench_function(format!("{}/{name}/{threads}_threads", case.name), |b| {
                    pool.install(|| b.iter(f))
                });
            };
            // A per-triangle map of the same size, for the ratio on a noisy machine.
            bench("decode_reference", &|| {
                black_box(template.decode(black_box(&posed)).unwrap());
            });
            for (name, blend) in [("rigid", Blend::Rigid), ("skinning", Blend::Skinning)] {
                bench(&format!("unpose_known_{name}"), &|| {
                    let p = TrianglePose::new(parts, pose, blend).unwrap();
                    black_box(unpose(black_box(&posed), &p).unwrap());
                });
                bench(&format!("repose_known_{name}"), &|| {
                    let p = TrianglePose::new(parts, pose, blend).unwrap();
                    black_box(repose(black_box(&shape), &p).unwrap());
                });
                bench(&format!("unpose_kabsch_{name}"), &|| {
                    let estimate = estimate_pose(body, black_box(posed_mesh), parts).unwrap();
                    let p = TrianglePose::new(parts, &estimate, blend).unwrap();
                    black_box(unpose(black_box(&posed), &p).unwrap());
                });
            }
            bench("kabsch_estimate", &|| {
                black_box(estimate_pose(body, black_box(posed_mesh), parts).unwrap());
            });
            bench("repose_mesh_skinning", &|| {
                black_box(
                    repose_mesh(&template, &reconstructor, black_box(&shape), &blended).unwrap(),
                );
            });
        }
    }
    group.finish();
}

criterion_group!(benches, factoring);
criterion_main!(benches);
