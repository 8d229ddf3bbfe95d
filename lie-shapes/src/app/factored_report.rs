//! The factored part of `reproduce --posed`: pose composed away from shape
//! (docs/math.md, section 21) on the posed MakeHuman population. The parts
//! are the rig's bones (each triangle labelled by its vertices' skinning
//! weights), the known pose is each bone's rotation from its rest frame to
//! its posed one (the posing kinematics), the estimated one is the per-part
//! Kabsch fit of the template's vertices to the posed body's.
//!
//! Measured: Table 1 of the factored PGA and PCA (Lie matrices) on held-out
//! bodies (unpose, project, synthesize, repose with the body's own pose),
//! against the models fitted on the same bodies unposed (the rest bodies of
//! the same shape parameters); pose transfer (body A's shape in body B's
//! pose) against the rig's ground truth; both with the known and with the
//! estimated pose of the bodies at hand.

use super::experiment::{ExperimentError, ExperimentOptions, ExperimentSummary, Stopwatch};
use super::makehuman::{Assets, BodyParameters, MakeHumanError, Pose as RigPose, Rig};
use super::reproduce::ReproduceError;
use super::sheet;
use crate::{
    Blend, Encoding, FactoredModel, Mesh, MeshEncoder, MeshError, ModelOptions, PartLabels, Pose,
    ShapeModel, TrianglePose, estimate_pose, repose_mesh, rms_edge_error_on, unpose,
};
use lie_groups::LieGroupExt;
use lie_stats::ComponentCount;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::path::Path;

/// Training bodies the section's models are fitted on (at most; the first
/// of the run's): with every training body the run's peak memory passes
/// 4 GB (4,950 MB measured; the per-triangle poses of the fitting bodies
/// alone are 1.9 MB each).
pub(crate) const FIT_BODIES: usize = 250;
/// Pose transfers measured (pairs of held-out bodies).
pub(crate) const TRANSFER_PAIRS: usize = 20;
/// Transfers shown in the sheet.
const SHEET_PAIRS: usize = 3;
/// How each triangle's rotation comes from its bones': the skinning blend,
/// as linear blend skinning moves a vertex by its bones' blend.
const BLEND: Blend = Blend::Skinning;

/// The posed population as the rig made it: per body its shape parameters
/// and its pose, and the meshes of the bodies the section looks at (see
/// [`measured_bodies`]).
pub(crate) struct PosedPopulation<'a> {
    pub(crate) assets: &'a Assets,
    pub(crate) rig: &'a Rig,
    pub(crate) parameters: &'a [BodyParameters],
    pub(crate) poses: &'a [RigPose],
    /// The meshes of [`measured_bodies`]' two runs.
    pub(crate) bodies: [&'a [Mesh]; 2],
}

impl PosedPopulation<'_> {
    /// The population's size.
    fn len(&self) -> usize {
        self.parameters.len()
    }

    /// Body `i`'s mesh, `i` in one of [`measured_bodies`]' runs.
    fn body(&self, i: usize, held: &[usize]) -> &Mesh {
        match held.first() {
            Some(&first) if i >= first => &self.bodies[1][i - first],
            _ => &self.bodies[0][i],
        }
    }
}

/// The bodies the section looks at, two runs of a population of `count`:
/// the first training bodies it fits on, and the main Table 1's held-out
/// ones it measures.
pub(crate) fn measured_bodies(
    count: usize,
    options: &ExperimentOptions,
) -> [std::ops::Range<usize>; 2] {
    let (n_train, n_test) = super::experiment::split(count, options.test_fraction);
    let main_table_bodies = match options.table_bodies {
        0 => n_test,
        t => n_test.min(t),
    };
    [
        0..n_train.min(FIT_BODIES),
        n_train..n_train + main_table_bodies,
    ]
}

/// The columns of the factored Table 1, in order.
const COLUMNS: [&str; 6] = [
    "factored PGA, known pose",
    "factored PCA (Lie matrices), known pose",
    "factored PGA, Kabsch pose",
    "factored PCA (Lie matrices), Kabsch pose",
    "PGA fitted unposed (rest bodies)",
    "PCA (Lie matrices) fitted unposed (rest bodies)",
];

/// The transfer methods, in order.
const TRANSFERS: [&str; 4] = [
    "B's own body (the wrong shape: reference)",
    "A's shape part reposed (no model)",
    "factored PGA",
    "factored PCA (Lie matrices)",
];

/// Mean vertex error and edge RMS (mm) of a transfer against the truth.
type Errors = (f64, f64);

/// What the factored section measured.
pub(crate) struct Factored {
    fit_bodies: usize,
    train_bodies: usize,
    table_bodies: usize,
    /// Held-out bodies of the main Table 1.
    main_table_bodies: usize,
    ks: Vec<usize>,
    /// Per k, the mean held-out edge RMS (mm) of each of [`COLUMNS`].
    table: Vec<[f64; 6]>,
    /// Per transfer method of [`TRANSFERS`], known then Kabsch pose.
    transfers: Vec<(Errors, Errors)>,
    pairs: usize,
    transfer_k: usize,
    /// Mean and largest angle (degrees) between the Kabsch and the known
    /// rotation of the bones that label triangles, over the held-out bodies.
    pose_angle: (f64, f64),
    parts: usize,
}

/// A body's known pose: each bone's rotation from its rest frame to its
/// posed one.
fn known_pose(population: &PosedPopulation<'_>, body: usize) -> Result<Pose, ReproduceError> {
    let vertices = population
        .assets
        .full_vertices(&population.parameters[body], body)?;
    let rotations = population
        .rig
        .bone_rotations(&vertices, &population.poses[body])
        .map_err(MakeHumanError::from)?;
    Ok(Pose::new(rotations)?)
}

/// Mean of `errors` (rows of equal length) over the rows.
fn column_means<const N: usize>(rows: &[[f64; N]]) -> [f64; N] {
    let mut sum = [0.0; N];
    for row in rows {
        for (s, x) in sum.iter_mut().zip(row) {
            *s += x;
        }
    }
    sum.map(|s| s / rows.len().max(1) as f64)
}

/// Mean vertex distance after moving both meshes' vertex means together
/// (the reconstruction fixes no translation), and the edge RMS.
fn transfer_errors(edges: &[(u32, u32)], mesh: &Mesh, truth: &Mesh) -> Result<Errors, MeshError> {
    let shift = truth.centroid() - mesh.centroid();
    let moved = mesh.with_vertices(mesh.vertices().iter().map(|v| v + shift).collect())?;
    Ok((
        crate::mean_vertex_error(&moved, truth)?,
        rms_edge_error_on(edges, mesh, truth)?,
    ))
}

/// Runs the factored section's measurements, timing each stage on `clock`.
///
/// # Errors
/// The [`ReproduceError`] of a body that cannot be rebuilt, posed, unposed
/// or fitted, naming it.
pub(crate) fn measure(
    population: &PosedPopulation<'_>,
    options: &ExperimentOptions,
    clock: &mut Stopwatch,
) -> Result<Factored, ReproduceError> {
    let assets = population.assets;
    let template = assets.base();
    let mm = crate::LengthUnit::Decimetre.millimetres_per_unit();
    let (n_train, _) = super::experiment::split(population.len(), options.test_fraction);
    let [fitted, measured] = measured_bodies(population.len(), options);
    let main_table_bodies = measured.len();
    // Measured on the main Table 1's held-out bodies.
    let held: Vec<usize> = measured.collect();
    let n_fit = fitted.len();
    let body = |i: usize| population.body(i, &held);
    let ks: Vec<usize> = options
        .components
        .iter()
        .copied()
        .filter(|&k| k < n_fit)
        .collect();
    let k_max = ks.iter().copied().max().unwrap_or(1);
    let parts = PartLabels::from_vertex_weights(
        template,
        &population.rig.body_weights(),
        population.rig.len(),
    )?;
    let triangle_pose = |pose: &Pose| TrianglePose::new(&parts, pose, BLEND);
    let known: Vec<Pose> = (0..n_fit)
        .chain(held.iter().copied())
        .collect::<Vec<_>>()
        .par_iter()
        .map(|&i| known_pose(population, i))
        .collect::<Result<_, _>>()?;
    let known_of = |i: usize| {
        if i < n_fit {
            &known[i]
        } else {
            &known[n_fit + i - held[0]]
        }
    };
    clock.lap("factored: known poses");

    let fit_poses: Vec<TrianglePose> = known[..n_fit]
        .par_iter()
        .map(triangle_pose)
        .collect::<Result<_, _>>()?;
    let fit = |encoding| {
        FactoredModel::fit(
            template,
            population.bodies[0],
            &fit_poses,
            &ModelOptions::new(encoding, ComponentCount::Count(k_max)),
        )
    };
    let factored_pga = fit(Encoding::Lie)?;
    clock.lap("factored: fit PGA");
    let factored_pca = fit(Encoding::LieMatrices)?;
    drop(fit_poses);
    clock.lap("factored: fit PCA");

    // Held-out bodies: the estimated poses, then every column's errors per k.
    let estimated: Vec<Pose> = held
        .par_iter()
        .map(|&i| estimate_pose(template, body(i), &parts))
        .collect::<Result<_, _>>()?;
    let labelled: Vec<usize> = (0..parts.part_count())
        .filter(|&b| !parts.part_vertices(b).is_empty())
        .collect();
    let angles: Vec<f64> = held
        .iter()
        .zip(&estimated)
        .flat_map(|(&i, e)| {
            labelled
                .iter()
                .map(move |&b| e.rotations()[b].distance(&known_of(i).rotations()[b]))
        })
        .collect::<Vec<_>>();
    let pose_angle = (
        angles.iter().sum::<f64>() / angles.len().max(1) as f64 * 180.0 / std::f64::consts::PI,
        angles.iter().copied().fold(0.0, f64::max) * 180.0 / std::f64::consts::PI,
    );
    clock.lap("factored: Kabsch poses");
    let edges = template.edges();
    // Every (body, k) of a column at once, so that synthesis is batched; by
    // k first, so that a batch's lists have one length and its product
    // uses only the directions they use.
    let cells: Vec<(usize, usize)> = ks
        .iter()
        .flat_map(|&k| (0..held.len()).map(move |j| (j, k)))
        .collect();
    let mut table = vec![[0.0; 6]; ks.len()];
    let mut add_column = |column: usize, errors: Vec<f64>| {
        for (cell, e) in cells.iter().zip(errors) {
            let row = ks.iter().position(|&k| k == cell.1).unwrap_or(0);
            table[row][column] += e * mm / held.len() as f64;
        }
    };
    // Pose transfer: A = held[j] in B = held[j + 1]'s pose, at the largest k.
    let pairs = TRANSFER_PAIRS.min(held.len().saturating_sub(1));
    // Per pose source (known, Kabsch): each held-out body's triangle pose,
    // its coefficients on the factored PGA and PCA and their Table 1
    // columns (2 s + m); then only the poses the transfers use are kept.
    let mut poses: Vec<Vec<TrianglePose>> = Vec::with_capacity(2);
    let mut coefficients: Vec<Vec<Vec<f64>>> = Vec::with_capacity(4);
    for (s, source) in [
        held.iter().map(|&i| known_of(i)).collect::<Vec<_>>(),
        estimated.iter().collect(),
    ]
    .into_iter()
    .enumerate()
    {
        let mut triangle_poses: Vec<TrianglePose> = source
            .into_par_iter()
            .map(triangle_pose)
            .collect::<Result<_, _>>()?;
        // A batch of shape parts at a time (as the projections batch them).
        let (mut on_pga, mut on_pca) = (Vec::new(), Vec::new());
        for (bodies_of, poses_of) in held
            .chunks(crate::model::BATCH)
            .zip(triangle_poses.chunks(crate::model::BATCH))
        {
            let shapes: Vec<_> = bodies_of
                .par_iter()
                .zip(poses_of)
                .map(|(&i, pose)| factored_pga.shape_part(body(i), pose))
                .collect::<Result<_, _>>()?;
            on_pga.extend(factored_pga.project_shapes(&shapes)?);
            on_pca.extend(factored_pca.project_shapes(&shapes)?);
        }
        clock.lap("factored: project");
        let own: Vec<&TrianglePose> = cells.iter().map(|&(j, _)| &triangle_poses[j]).collect();
        for (m, (model, c)) in [(&factored_pga, &on_pga), (&factored_pca, &on_pca)]
            .into_iter()
            .enumerate()
        {
            let prefixes: Vec<&[f64]> = cells.iter().map(|&(j, k)| &c[j][..k]).collect();
            add_column(
                2 * s + m,
                model.synthesize_many_with(&prefixes, &own, |cell, mesh| {
                    Ok::<_, ReproduceError>(rms_edge_error_on(
                        &edges,
                        &mesh,
                        body(held[cells[cell].0]),
                    )?)
                })?,
            );
        }
        clock.lap("factored: Table 1");
        coefficients.extend([on_pga, on_pca]);
        triangle_poses.truncate(pairs + 1);
        poses.push(triangle_poses);
    }
    let deformation = factored_pga.shape_model().encoder().deformation();
    let reconstructor = factored_pga.shape_model().reconstructor();
    let truths: Vec<Mesh> = (0..pairs)
        .into_par_iter()
        .map(|j| {
            let (a, b) = (held[j], held[j + 1]);
            population
                .rig
                .pose_body(assets, &population.parameters[a], &population.poses[b], a)
        })
        .collect::<Result<_, _>>()?;
    // Per pose source: B's body, A's shape part reposed, the factored PGA's and PCA's.
    let mut transfers = vec![((0.0, 0.0), (0.0, 0.0)); TRANSFERS.len()];
    let mut shown: Vec<Vec<Mesh>> = vec![Vec::new(); pairs.min(SHEET_PAIRS)];
    for (s, source) in poses.iter().enumerate() {
        let into: Vec<&TrianglePose> = (0..pairs).map(|j| &source[j + 1]).collect();
        let mut candidates: Vec<Vec<Mesh>> = vec![
            (0..pairs).map(|j| body(held[j + 1]).clone()).collect(),
            (0..pairs)
                .into_par_iter()
                .map(|j| {
                    let encoded = deformation
                        .encode(body(held[j]))
                        .map_err(crate::FactoringError::from)?;
                    repose_mesh(
                        deformation,
                        reconstructor,
                        &unpose(&encoded, &source[j])?,
                        into[j],
                    )
                })
                .collect::<Result<_, _>>()?,
        ];
        for (m, model) in [&factored_pga, &factored_pca].into_iter().enumerate() {
            let full: Vec<&[f64]> = (0..pairs)
                .map(|j| &coefficients[2 * s + m][j][..])
                .collect();
            candidates.push(model.synthesize_many_with(&full, &into, |_, mesh| {
                Ok::<_, crate::FactoringError>(mesh)
            })?);
        }
        for (m, meshes) in candidates.iter().enumerate() {
            let errors: Vec<Errors> = meshes
                .iter()
                .zip(&truths)
                .map(|(mesh, truth)| transfer_errors(&edges, mesh, truth))
                .collect::<Result<_, _>>()?;
            let mean = column_means(
                &errors
                    .iter()
                    .map(|e| [e.0 * mm, e.1 * mm])
                    .collect::<Vec<_>>(),
            );
            let cell = (mean[0], mean[1]);
            if s == 0 {
                transfers[m].0 = cell;
            } else {
                transfers[m].1 = cell;
            }
        }
        for (j, row) in shown.iter_mut().enumerate() {
            if s == 0 {
                row.extend([
                    body(held[j]).clone(),
                    body(held[j + 1]).clone(),
                    truths[j].clone(),
                    candidates[1][j].clone(),
                ]);
            }
            row.push(candidates[2][j].clone());
        }
    }
    let rows: Vec<(String, Vec<Mesh>)> = shown
        .into_iter()
        .enumerate()
        .map(|(j, row)| (format!("{} to {}", held[j], held[j + 1]), row))
        .collect();
    if !rows.is_empty() {
        let labels = [
            "A",
            "B",
            "A posed as B (rig)",
            "reposed, known",
            "PGA, known",
            "PGA, Kabsch",
        ]
        .map(String::from);
        sheet(&rows, &labels, 150)
            .save_png(&options.out.join("factored_transfer.png"))
            .map_err(ExperimentError::from)?;
    }
    let transfer_k = factored_pga.shape_model().component_count();
    clock.lap("factored: pose transfer");
    drop((factored_pga, factored_pca, poses));

    // The models fitted unposed, one at a time (each dropped once its column
    // is measured): on the training bodies' rest shapes, measured on the
    // held-out ones'.
    let rest_of = |i: usize| assets.body(&population.parameters[i], i);
    let rest_fit: Vec<Mesh> = (0..n_fit)
        .into_par_iter()
        .map(rest_of)
        .collect::<Result<_, _>>()?;
    let rest: Vec<Mesh> = held
        .par_iter()
        .map(|&i| rest_of(i))
        .collect::<Result<_, _>>()?;
    clock.lap("factored: rest bodies");
    for (column, encoding, stage) in [
        (4, Encoding::Lie, "factored: PGA unposed"),
        (5, Encoding::LieMatrices, "factored: PCA unposed"),
    ] {
        let options = ModelOptions::new(encoding, ComponentCount::Count(k_max));
        let encoder = MeshEncoder::new(template, encoding).map_err(ExperimentError::from)?;
        let (model, _) = ShapeModel::fit_and_project_meshes(encoder, &rest_fit, &options, |_| {})
            .map_err(ExperimentError::from)?;
        let c = model.project_many(&rest).map_err(ExperimentError::from)?;
        let prefixes: Vec<&[f64]> = cells.iter().map(|&(j, k)| &c[j][..k]).collect();
        add_column(
            column,
            model.synthesize_many_with(&prefixes, |cell, _, mesh| {
                Ok::<_, ExperimentError>(rms_edge_error_on(&edges, &mesh, &rest[cells[cell].0])?)
            })?,
        );
        clock.lap(stage);
    }
    Ok(Factored {
        fit_bodies: n_fit,
        train_bodies: n_train,
        table_bodies: held.len(),
        main_table_bodies,
        ks,
        table,
        transfers,
        pairs,
        transfer_k,
        pose_angle,
        parts: labelled.len(),
    })
}

/// Appends the factored section to the report, beside the unfactored PGA
/// and PCA (Lie matrices) held-out numbers of the main Table 1.
///
/// # Errors
/// The [`ExperimentError`] of reading or writing the report.
pub(crate) fn append(
    factored: &Factored,
    summary: &ExperimentSummary,
    report: &Path,
) -> Result<(), ExperimentError> {
    let column = |e: Encoding| summary.methods.iter().position(|&m| m == e);
    let main = |k: usize, e: Encoding| -> String {
        let cell = summary
            .table
            .iter()
            .find(|(row_k, _)| *row_k == k)
            .zip(column(e))
            .map(|((_, row), c)| row[c].1);
        cell.map_or("-".into(), |x| format!("{x:.3}"))
    };
    let f = factored;
    let mut text = format!(
        "\n## Posed bodies: pose and shape factored by group composition\n\n\
         Each triangle's deformation `(R, A, S)` loses the rotation of its part, `(R_t^T R, A, S)`: the \
         parts are the rig's {} bones that label triangles (a triangle's bone: the largest sum of its \
         vertices' skinning weights), `R_t` the skinning-weighted quaternion blend of its bones' \
         rotations. Known pose: each bone's rotation from its rest frame to its posed one (the posing \
         kinematics). Kabsch pose: per bone, the rotation that best turns the template's vertices of \
         its triangles onto the posed body's. The factored models (PGA of the shape parts; PCA of the \
         unposed Lie matrices `R_t^T Q`, the Euclidean encoding the factored model supports) are fitted \
         on the first {} of the {} training bodies (to keep the section within a minute) with their \
         known poses; the Kabsch pose replaces the known one for the \
         bodies at hand (unposing, reposing), so its columns measure the cost of not knowing a new \
         body's pose. The unposed models are fitted on the rest bodies of the same shape parameters: \
         the bound a perfect factoring would reach.\n\n\
         Kabsch against known bone rotations on the held-out bodies: mean {:.2} degrees, largest {:.2}.\n\n\
         ### Table 1 of shape reconstruction: mean held-out edge RMS (mm)\n\n\
         {} held-out posed bodies: unpose, project, synthesize the first k, repose with the body's own \
         pose; the unposed models rebuild the same bodies at rest. PGA and PCA posed: the main Table 1's \
         held-out columns ({} bodies, models fitted on all {} training bodies: the comparison favours \
         them).\n\n\
         | k | PGA posed | PCA (Lie matrices) posed |",
        f.parts,
        f.fit_bodies,
        f.train_bodies,
        f.pose_angle.0,
        f.pose_angle.1,
        f.table_bodies,
        f.main_table_bodies,
        f.train_bodies
    );
    for name in COLUMNS {
        let _ = write!(text, " {name} |");
    }
    text.push_str("\n|---|---|---|");
    text.push_str(&"---|".repeat(COLUMNS.len()));
    text.push('\n');
    for (k, row) in f.ks.iter().zip(&f.table) {
        let _ = write!(
            text,
            "| {k} | {} | {} |",
            main(*k, Encoding::Lie),
            main(*k, Encoding::LieMatrices)
        );
        for x in row {
            let _ = write!(text, " {x:.3} |");
        }
        text.push('\n');
    }
    let _ = write!(
        text,
        "\n### Pose transfer: body A's shape in body B's pose\n\n\
         {} pairs of held-out bodies (A, B) = (i, i + 1), against the rig's ground truth (A's shape \
         parameters posed with B's pose). The models at k = {}; mean vertex error after matching the \
         vertex means (the reconstruction fixes no translation), and edge RMS, mm.\n\n\
         | transfer | known pose: mean vertex | known pose: edge RMS | Kabsch pose: mean vertex | Kabsch pose: edge RMS |\n\
         |---|---|---|---|---|\n",
        f.pairs, f.transfer_k
    );
    for (name, (known, kabsch)) in TRANSFERS.iter().zip(&f.transfers) {
        let _ = writeln!(
            text,
            "| {name} | {:.3} | {:.3} | {:.3} | {:.3} |",
            known.0, known.1, kabsch.0, kabsch.1
        );
    }
    text.push_str(
        "\n![pose transfers: A, B, the rig's A in B's pose, A's shape part reposed, factored PGA with the known and the Kabsch pose](factored_transfer.png)\n",
    );
    super::posed_report::append_to_report(report, &text)
}
