//! What a run will need, estimated before any work from the sizes of its
//! inputs, so that [`super::limits`] can refuse a run that cannot fit.
//!
//! Memory is an estimate (the allocator and the thread pool make it
//! inexact): the terms below are the large buffers of each step, with
//! constants measured on MakeHuman bodies (13,380 vertices, 26,756
//! triangles): `experiment` on 60 and 200 bodies peaked at 494 and 518 MB
//! against estimates of 560 and 690 MB, `reproduce --bodies 60` at 590 MB
//! against 720 MB, `population --n 200` at 178 MB against 230 MB. Disk is an
//! upper bound: meshes are bounded by [`crate::io::obj_size_bound`], images
//! by their pixels.

use crate::io::{MAX_NUMBER_TEXT, obj_size_bound};
use std::path::Path;

/// The program itself: code, thread stacks, the allocator's pools.
const BASE_MEMORY: u128 = 32 << 20;

/// Per template triangle, what a run keeps once: the reconstruction's sparse
/// factor, the encoders' prepared frames, the renders' buffers.
const PER_TRIANGLE: u128 = 4096;

/// The meshes encoded at a time by the streamed fits and projections.
const BATCH: u128 = 64;

/// The size of a mesh in memory: its vertices and triangles.
fn mesh_bytes(vertices: usize, triangles: usize) -> u128 {
    24 * vertices as u128 + 12 * triangles as u128
}

/// One mesh's encoding in the widest encoding (nine `f64` a triangle).
fn encoding_bytes(triangles: usize) -> u128 {
    72 * triangles as u128
}

/// The memory of an experiment on `meshes` meshes of `vertices` and
/// `triangles`, with models of `components` directions: the meshes (held),
/// two batches of encodings (the batch and the fit's copy), two models (the
/// Lie model kept for Figure 4 and the one being fitted), the per-triangle
/// structures and the program.
pub(crate) fn experiment_memory(
    meshes: usize,
    vertices: usize,
    triangles: usize,
    components: usize,
) -> u128 {
    let models = 2 * (components as u128 + 1);
    (meshes as u128)
        .saturating_mul(mesh_bytes(vertices, triangles))
        .saturating_add((2 * BATCH + models).saturating_mul(encoding_bytes(triangles)))
        .saturating_add(PER_TRIANGLE.saturating_mul(triangles as u128))
        .saturating_add(BASE_MEMORY)
}

/// The bytes of a sheet of `columns` x `rows` meshes rendered at 150 pixels
/// (front and side), as an upper bound of its PNG (raw RGB and a margin).
fn sheet_bytes(columns: u128, rows: u128) -> u128 {
    let (width, height) = (90 + columns * 300, 24 + rows * 150);
    chart_bytes(width, height)
}

/// An upper bound of a PNG of `width` x `height` RGB pixels.
fn chart_bytes(width: u128, height: u128) -> u128 {
    width * height * 3 + height + (64 << 10)
}

/// The disk an experiment's outputs take at most: the 18 meshes of Figure 4
/// and the geodesic, four images, and a report of `report_rows` rows.
pub(crate) fn experiment_disk(vertices: usize, triangles: usize, report_rows: usize) -> u128 {
    let meshes = 18 * obj_size_bound(vertices, triangles);
    let images =
        chart_bytes(960, 440) + chart_bytes(720, 440) + sheet_bytes(3, 5) + sheet_bytes(7, 1);
    meshes + images + (report_rows as u128 + 200) * 512
}

/// The memory of a (streamed) fit of `meshes` meshes: the meshes, two
/// batches of encodings, the Gram matrix and coefficients, the model and the
/// per-triangle structures.
pub(crate) fn fit_memory(
    meshes: usize,
    vertices: usize,
    triangles: usize,
    components: usize,
) -> u128 {
    let n = meshes as u128;
    n.saturating_mul(mesh_bytes(vertices, triangles))
        .saturating_add(n.saturating_mul(n + components as u128).saturating_mul(8))
        .saturating_add(
            (2 * BATCH + components as u128 + 1).saturating_mul(encoding_bytes(triangles)),
        )
        .saturating_add(PER_TRIANGLE.saturating_mul(triangles as u128))
        .saturating_add(BASE_MEMORY)
}

/// The memory of a loaded model file of `file_bytes` bytes: its bytes, the
/// parsed model (as large) and its solver (bounded by the file's template).
pub(crate) fn model_memory(file_bytes: u64) -> u128 {
    3 * u128::from(file_bytes) + BASE_MEMORY
}

/// The memory of a MakeHuman asset folder once loaded: its targets' text
/// (the sizes the gzip trailers give, or the plain files') held as parsed
/// offsets (about as large), the base mesh, and one target's text at a
/// time being parsed.
pub(crate) fn assets_memory(data: &Path) -> u128 {
    let mut total = 0u128;
    let mut largest = 0u128;
    let mut stack = vec![data.join("targets")];
    while let Some(folder) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        for entry in entries.flatten() {
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let name = path.to_string_lossy();
            let text = if name.ends_with(".target.gz") {
                gzip_text_size(&path)
            } else if name.ends_with(".target") {
                entry.metadata().map_or(0, |m| u128::from(m.len()))
            } else {
                0
            };
            total += text;
            largest = largest.max(text);
        }
    }
    let base = crate::app::data::base_mesh_path(data)
        .and_then(|p| std::fs::metadata(p).ok())
        .map_or(0, |m| u128::from(m.len()));
    total + total / 3 + 2 * largest + 4 * base
}

/// The uncompressed size a gzip file's trailer gives (its last four bytes,
/// the size modulo 2^32; the targets are far smaller).
fn gzip_text_size(path: &Path) -> u128 {
    use std::io::{Read, Seek, SeekFrom};
    let mut trailer = [0u8; 4];
    let read = std::fs::File::open(path).and_then(|mut file| {
        file.seek(SeekFrom::End(-4))?;
        file.read_exact(&mut trailer)
    });
    match read {
        Ok(()) => u128::from(u32::from_le_bytes(trailer)),
        Err(_) => 0,
    }
}

/// The memory of `population` writing `count` bodies of an asset folder,
/// `row_bytes` per row of its parameter table: the assets, the table, and a
/// chunk of bodies being made (all base-mesh vertices, three copies while
/// morphed) and written (their OBJ text).
pub(crate) fn population_memory(data: &Path, count: usize, row_bytes: usize, chunk: usize) -> u128 {
    use super::makehuman::{BASE_VERTICES, BODY_TRIANGLES, BODY_VERTICES};
    let body = 3 * 24 * BASE_VERTICES as u128 + obj_size_bound(BODY_VERTICES, BODY_TRIANGLES);
    assets_memory(data)
        .saturating_add((count as u128).saturating_mul(row_bytes as u128))
        .saturating_add(chunk as u128 * body)
        .saturating_add(BASE_MEMORY)
}

/// The memory of `reproduce` on `bodies` MakeHuman bodies with models of
/// `components` directions: the assets, the experiment, and per body its
/// parameters, measurements and the bodies' copies while they are made
/// (posed: the rest bodies too).
pub(crate) fn reproduce_memory(data: &Path, bodies: usize, components: usize, posed: bool) -> u128 {
    use super::makehuman::{BODY_TRIANGLES, BODY_VERTICES};
    let extra = mesh_bytes(BODY_VERTICES, BODY_TRIANGLES) * if posed { 3 } else { 2 } / 2;
    assets_memory(data)
        .saturating_add(experiment_memory(
            bodies,
            BODY_VERTICES,
            BODY_TRIANGLES,
            components,
        ))
        .saturating_add((bodies as u128).saturating_mul(extra))
}

/// The tangent data the held route's fits hold: every training mesh's
/// tangent in the widest encoding (nine numbers a triangle), in `storage`.
pub(crate) fn held_tangents(
    train: usize,
    triangles: usize,
    storage: lie_stats::TangentStorage,
) -> u128 {
    let number = match storage {
        lie_stats::TangentStorage::F32 => 4,
        _ => 8,
    };
    (train as u128).saturating_mul(9 * triangles as u128 * number)
}

/// The memory of an experiment by the streamed route on `meshes` meshes of
/// `vertices` and `triangles`: per mesh its coefficients (four methods),
/// targets and name, and what does not grow with the meshes: a fit's sketch
/// (the range and its basis, `components + 30` columns of the widest
/// tangent, and a copy while it is orthonormalized; the blocked route's
/// block of tangents is no larger), two batches, the meshes a fit keeps from
/// its first pass, Table 1's meshes (`table_bodies` a split), the models, the
/// per-triangle structures and the program.
pub(crate) fn experiment_streamed_memory(
    meshes: usize,
    vertices: usize,
    triangles: usize,
    components: usize,
    table_bodies: usize,
) -> u128 {
    let mesh = mesh_bytes(vertices, triangles);
    let encoding = encoding_bytes(triangles);
    let width = components as u128 + 30;
    let per_mesh = 8 * (4 * components as u128 + width + 64);
    let table = match table_bodies {
        0 => meshes as u128,
        t => 2 * t as u128,
    };
    (meshes as u128)
        .saturating_mul(per_mesh)
        .saturating_add(3 * width * encoding)
        .saturating_add(2 * BATCH * (mesh + encoding))
        .saturating_add((meshes as u128).saturating_mul(mesh).min(kept_mesh_bytes()))
        .saturating_add(table.saturating_mul(mesh))
        .saturating_add((2 * components as u128 + 2).saturating_mul(encoding))
        .saturating_add(PER_TRIANGLE.saturating_mul(triangles as u128))
        .saturating_add(BASE_MEMORY)
}

/// At most what a streamed fit keeps of its meshes.
fn kept_mesh_bytes() -> u128 {
    super::experiment::KEPT_MESH_BYTES as u128
}

/// The memory of `reproduce` by the streamed route: the assets the bodies
/// are made of (and the rig), per body its parameter and pose rows, the
/// streamed experiment, and for posed bodies the factored section's fitting
/// and measured bodies and their per-triangle poses.
pub(crate) fn reproduce_streamed_memory(
    data: &Path,
    bodies: usize,
    components: usize,
    table_bodies: usize,
    posed: bool,
) -> u128 {
    use super::makehuman::{BODY_TRIANGLES, BODY_VERTICES};
    let mesh = mesh_bytes(BODY_VERTICES, BODY_TRIANGLES);
    let factored = if posed {
        let fitting = super::factored_report::FIT_BODIES as u128;
        let measured = table_bodies.max(1) as u128;
        (64 << 20) + fitting * (2 << 20) + (fitting + measured) * 3 * mesh
    } else {
        0
    };
    assets_memory(data)
        .saturating_add((bodies as u128).saturating_mul(8 << 10))
        .saturating_add(experiment_streamed_memory(
            bodies,
            BODY_VERTICES,
            BODY_TRIANGLES,
            components,
            table_bodies,
        ))
        .saturating_add(factored)
}

/// The disk `reproduce` on `bodies` bodies writes at most: the experiment's
/// outputs, the population table (and the pose table, and the posed
/// sections' sheets), `runs` times for a sweep.
pub(crate) fn reproduce_disk(bodies: usize, measures: usize, posed: bool, runs: usize) -> u128 {
    use super::makehuman::{BODY_TRIANGLES, BODY_VERTICES};
    let mut one = experiment_disk(BODY_VERTICES, BODY_TRIANGLES, 400)
        .saturating_add((bodies as u128).saturating_mul(table_row_bytes(13 + measures)));
    if posed {
        one = one
            .saturating_add((bodies as u128).saturating_mul(table_row_bytes(54)))
            .saturating_add(3 * sheet_bytes(7, 3))
            .saturating_add(12 * obj_size_bound(BODY_VERTICES, BODY_TRIANGLES));
    }
    one.saturating_mul(runs as u128)
}

/// The bytes of one row of a parameter table (13 fields and the measures)
/// or a pose table (three angles of 18 joints), as written at most.
pub(crate) fn table_row_bytes(fields: usize) -> u128 {
    fields as u128 * (MAX_NUMBER_TEXT as u128 + 1) + 64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimates_grow_with_the_run_and_saturate() {
        let small = experiment_memory(60, 13_380, 26_756, 29);
        let large = experiment_memory(200, 13_380, 26_756, 40);
        // The measured peaks (494 and 518 MB) stay below the estimates, and
        // the estimates are within 1.5x of them.
        assert!(small > 494 << 20 && small < 741 << 20, "{small}");
        assert!(large > 518 << 20 && large < 777 << 20, "{large}");
        assert_eq!(
            experiment_memory(usize::MAX, usize::MAX, usize::MAX, 1),
            u128::MAX
        );
        assert!(experiment_disk(13_380, 26_756, 100) > 18 * 13_380 * 24);
    }
}
