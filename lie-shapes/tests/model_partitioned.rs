//! The partitioned fit (`PartitionedFit`, `PassTask`, `PartialSums`) that a
//! client drives over partitions of mesh files (or generated MakeHuman
//! bodies), against the one-process streamed fit
//! `ShapeModel::fit_and_project_files` on the same files (or meshes).

mod common;

use lie_groups::testing::SplitMix64;
use lie_shapes::testing::octahedron;
use lie_shapes::{
    Encoding, FitRoute, MeshEncoder, ModelError, ModelOptions, PartialSums, PartitionedFit,
    PassTask, ShapeModel,
};
use lie_stats::{ComponentCount, SketchOptions, StatsError};
use nalgebra::Vector3;
use std::path::PathBuf;

/// `n` octahedra with every vertex moved by up to 0.15 in each coordinate
/// (a population of full rank), written to files in a fresh folder.
fn files(n: usize, name: &str) -> (PathBuf, Vec<PathBuf>) {
    let folder = std::env::temp_dir().join(format!(
        "lie-shapes-partitioned-{name}-{}",
        std::process::id()
    ));
    std::fs::create_dir_all(&folder).unwrap();
    let template = octahedron(1.0);
    let mut numbers = SplitMix64(11);
    let paths = (0..n)
        .map(|k| {
            let moved = template
                .vertices()
                .iter()
                .map(|v| v + Vector3::from_fn(|_, _| 0.15 * numbers.next_signed()))
                .collect();
            let path = folder.join(format!("body{k:03}.obj"));
            lie_shapes::io::write_mesh(&path, &template.with_vertices(moved).unwrap()).unwrap();
            path
        })
        .collect();
    (folder, paths)
}

fn options() -> ModelOptions {
    ModelOptions {
        route: FitRoute::Sketched(SketchOptions::default()),
        ..ModelOptions::new(Encoding::Lie, ComponentCount::Count(4))
    }
}

/// The fit driven over the partitions `cuts` of `paths`, every task and
/// partial result through bytes, the partitions merged in `order`.
fn partitioned(
    paths: &[PathBuf],
    cuts: &[usize],
    options: &ModelOptions,
) -> Result<(ShapeModel, Vec<Vec<f64>>), ModelError> {
    let encoder = MeshEncoder::new(&octahedron(1.0), Encoding::Lie)?;
    let mut fit = PartitionedFit::for_files(encoder.clone(), paths, options)?;
    loop {
        let task = fit.task().to_bytes();
        let mut merged = fit.sums();
        for w in cuts.windows(2) {
            let task = PassTask::from_bytes(&task)?;
            let sums = task.sums_of_files(&encoder, options, w[0], &paths[w[0]..w[1]])?;
            merged.merge(PartialSums::from_bytes(&sums.to_bytes())?);
        }
        if fit.is_final_pass() {
            return fit.finish(merged);
        }
        fit.end_pass(merged)?;
    }
}

/// One partition: the one-process fit bit for bit. Three (not aligned on
/// the one-process batches of 64): within 1e-12 relative, eigenvalues and
/// each component's coefficients (relative to the component's largest);
/// the merge's rounding (a few eps of sums of 150 terms of unit size) moves
/// them by about 1e-15 here.
#[test]
fn partitions_fit_as_one_process() {
    let (folder, paths) = files(150, "equal");
    let options = options();
    let encoder = MeshEncoder::new(&octahedron(1.0), Encoding::Lie).unwrap();
    let (whole, whole_c) =
        common::fit_and_project(encoder, lie_shapes::Samples::Files(&paths), &options).unwrap();
    let (one, one_c) = partitioned(&paths, &[0, 150], &options).unwrap();
    assert_eq!(one.to_bytes(), whole.to_bytes());
    assert_eq!(one_c, whole_c);
    let (three, three_c) = partitioned(&paths, &[0, 40, 111, 150], &options).unwrap();
    for (a, b) in three.eigenvalues().iter().zip(whole.eigenvalues()) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} {b}");
    }
    for k in 0..4 {
        let largest = whole_c.iter().map(|c| c[k].abs()).fold(0.0, f64::max);
        for (a, b) in three_c.iter().zip(&whole_c) {
            assert!(
                (a[k] - b[k]).abs() <= 1e-12 * largest,
                "{k}: {} {}",
                a[k],
                b[k]
            );
        }
    }
    std::fs::remove_dir_all(&folder).unwrap();
}

/// A bad file is named; partitions that miss or repeat files are refused
/// (never a smaller population); a mean that needs more passes than its
/// budget says so; bytes cut short are an error.
#[test]
fn no_silent_partitioned_fit() {
    let (folder, mut paths) = files(30, "faults");
    let options = options();
    let bad = folder.join("bad.obj");
    std::fs::write(&bad, "v 0 0 0\nf 1 2 3\n").unwrap();
    let good = std::mem::replace(&mut paths[17], bad.clone());
    let error = partitioned(&paths, &[0, 10, 30], &options).unwrap_err();
    assert!(error.to_string().contains("bad.obj"), "{error}");
    paths[17] = good;
    let other = lie_shapes::testing::octahedron_family(2)[0].clone();
    let wrong = folder.join("wrong.obj");
    let triangle = lie_shapes::Mesh::new(other.vertices()[..3].to_vec(), vec![[0, 1, 2]]).unwrap();
    lie_shapes::io::write_mesh(&wrong, &triangle).unwrap();
    let good = std::mem::replace(&mut paths[23], wrong);
    let error = partitioned(&paths, &[0, 10, 30], &options).unwrap_err();
    assert!(error.to_string().contains("wrong.obj"), "{error}");
    paths[23] = good;

    let encoder = MeshEncoder::new(&octahedron(1.0), Encoding::Lie).unwrap();
    let fit = PartitionedFit::for_files(encoder.clone(), &paths, &options).unwrap();
    let task = fit.task();
    let sums = |first: usize, end: usize| {
        task.sums_of_files(&encoder, &options, first, &paths[first..end])
            .unwrap()
    };
    for parts in [[(0, 10), (20, 30)], [(0, 20), (10, 30)]] {
        let mut merged = fit.sums();
        for (a, b) in parts {
            merged.merge(sums(a, b));
        }
        let mut fit = PartitionedFit::for_files(encoder.clone(), &paths, &options).unwrap();
        let error = fit.end_pass(merged).unwrap_err();
        assert!(error.to_string().contains("miss or repeat"), "{error}");
    }

    let budget = ModelOptions {
        mean: lie_stats::MeanOptions {
            max_iterations: 1,
            ..lie_stats::MeanOptions::default()
        },
        ..options.clone()
    };
    let error = partitioned(&paths, &[0, 30], &budget).unwrap_err();
    assert!(
        matches!(
            error,
            ModelError::LieStatistics(StatsError::NotConverged { iterations: 1, .. })
        ),
        "{error}"
    );

    let bytes = task.to_bytes();
    for end in [0, 3, 8, 20, bytes.len() - 1] {
        assert!(matches!(
            PassTask::from_bytes(&bytes[..end]),
            Err(ModelError::PartialResult(_))
        ));
    }
    let sums = sums(0, 30).to_bytes();
    assert!(PartialSums::from_bytes(&sums[..sums.len() - 8]).is_err());
    assert!(PartialSums::from_bytes(b"garbage").is_err());
    std::fs::remove_dir_all(&folder).unwrap();
}

/// Generated bodies (posed, so every pass makes them again with the rig),
/// in partitions of index ranges: one partition is the one-process fit of
/// the same bodies made and held, bit for bit; two are within the merge's
/// rounding (1e-12 relative, as for files).
#[cfg(feature = "app")]
#[test]
fn generated_bodies_fit_as_one_process() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    let bodies =
        lie_shapes::app::makehuman::GeneratedBodies::sample(&data, 10, 3, Some(0.5)).unwrap();
    let template = bodies.assets().base().clone();
    let encoder = MeshEncoder::new(&template, Encoding::Lie).unwrap();
    let options = ModelOptions {
        route: FitRoute::Sketched(SketchOptions::default()),
        ..ModelOptions::new(Encoding::Lie, ComponentCount::Count(3))
    };
    let meshes = bodies.bodies(0..10).unwrap();
    let bodies =
        lie_shapes::app::experiment::PopulationMeshes::Generated(std::sync::Arc::new(bodies));
    let (whole, whole_c) =
        common::fit_streamed(encoder.clone(), &meshes, &options, |_| {}).unwrap();
    let fit_in = |cuts: &[usize]| {
        let mut fit = PartitionedFit::for_population(encoder.clone(), &bodies, &options).unwrap();
        loop {
            let task = PassTask::from_bytes(&fit.task().to_bytes()).unwrap();
            let mut merged = fit.sums();
            for w in cuts.windows(2) {
                merged.merge(
                    task.sums_of_population(&encoder, &options, &bodies, w[0]..w[1])
                        .unwrap(),
                );
            }
            if fit.is_final_pass() {
                return fit.finish(merged).unwrap();
            }
            fit.end_pass(merged).unwrap();
        }
    };
    let (one, one_c) = fit_in(&[0, 10]);
    assert_eq!(one.to_bytes(), whole.to_bytes());
    assert_eq!(one_c, whole_c);
    let (two, two_c) = fit_in(&[0, 4, 10]);
    for (a, b) in two.eigenvalues().iter().zip(whole.eigenvalues()) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} {b}");
    }
    for k in 0..3 {
        let largest = whole_c.iter().map(|c| c[k].abs()).fold(0.0, f64::max);
        for (a, b) in two_c.iter().zip(&whole_c) {
            assert!((a[k] - b[k]).abs() <= 1e-12 * largest);
        }
    }
    let task = PartitionedFit::for_population(encoder.clone(), &bodies, &options)
        .unwrap()
        .task();
    let beyond = task
        .sums_of_population(&encoder, &options, &bodies, 8..11)
        .unwrap_err();
    assert!(
        matches!(beyond, ModelError::Source { mesh: 8, .. }),
        "{beyond}"
    );
}
