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

use super::error::{ExperimentError, ReproduceError};
use super::experiment::Stopwatch;
use super::makehuman::{Assets, BodyParameters, MakeHumanError, Pose as RigPose, Rig};
use super::plan::Plan;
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
    /// Body `i`'s mesh, `i` in one of [`measured_bodies`]' runs.
    fn body(&self, i: usize, held: &[usize]) -> &Mesh {
        match held.first() {
            Some(&first) if i >= first => &self.bodies[1][i - first],
            _ => &self.bodies[0][i],
        }
    }
}

/// The bodies the section looks at, two runs of the plan's population:
/// the first training bodies it fits on, and the main Table 1's held-out
/// ones it measures.
pub(crate) fn measured_bodies(plan: &Plan) -> [std::ops::Range<usize>; 2] {
    [
        0..plan.split.train.min(FIT_BODIES),
        plan.table_bodies[1].clone(),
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

/// The bodies the section looks at, with their known poses: the fitting
/// bodies `0..n_fit`, then the held-out ones `held`.
struct Looked<'p, 'a> {
    population: &'p PosedPopulation<'a>,
    held: Vec<usize>,
    n_fit: usize,
    /// The known poses of the fitting bodies, then of the held-out ones.
    known: Vec<Pose>,
}

impl Looked<'_, '_> {
    /// Body `i`'s mesh.
    fn body(&self, i: usize) -> &Mesh {
        self.population.body(i, &self.held)
    }

    /// Body `i`'s known pose.
    fn known_of(&self, i: usize) -> &Pose {
        if i < self.n_fit {
            &self.known[i]
        } else {
            &self.known[self.n_fit + i - self.held[0]]
        }
    }
}

/// Table 1 of the section: per k, each column's mean held-out edge RMS
/// (mm), filled a column at a time from its cells' errors.
struct Columns {
    ks: Vec<usize>,
    /// Every (held-out body, k), by k first, so that a synthesis batch's
    /// lists have one length and its product uses only the directions they
    /// use.
    cells: Vec<(usize, usize)>,
    table: Vec<[f64; 6]>,
    /// Millimetres per unit.
    mm: f64,
}

impl Columns {
    fn add(&mut self, column: usize, errors: Vec<f64>) {
        for (cell, e) in self.cells.iter().zip(errors) {
            let row = self.ks.iter().position(|&k| k == cell.1).unwrap_or(0);
            self.table[row][column] += e * self.mm / self.cells_per_k() as f64;
        }
    }

    /// The held-out bodies (the cells of one k).
    fn cells_per_k(&self) -> usize {
        self.cells.len() / self.ks.len().max(1)
    }

    /// The cells' coefficient prefixes of per-body coefficients `c`.
    fn prefixes<'c>(&self, c: &'c [Vec<f64>]) -> Vec<&'c [f64]> {
        self.cells.iter().map(|&(j, k)| &c[j][..k]).collect()
    }
}

/// The factored PGA and PCA (Lie matrices) fitted on the fitting bodies with
/// their known poses.
fn fit_factored(
    looked: &Looked<'_, '_>,
    parts: &PartLabels,
    k_max: usize,
    clock: &mut Stopwatch,
) -> Result<[FactoredModel; 2], ReproduceError> {
    let fit_poses: Vec<TrianglePose> = looked.known[..looked.n_fit]
        .par_iter()
        .map(|pose| TrianglePose::new(parts, pose, BLEND))
        .collect::<Result<_, _>>()?;
    let population = looked.population;
    let fit = |encoding| {
        FactoredModel::fit(
            population.assets.base(),
            population.bodies[0],
            &fit_poses,
            &ModelOptions::new(encoding, ComponentCount::Count(k_max)),
        )
    };
    let factored_pga = fit(Encoding::Lie)?;
    clock.lap("factored: fit PGA");
    let factored_pca = fit(Encoding::LieMatrices)?;
    clock.lap("factored: fit PCA");
    Ok([factored_pga, factored_pca])
}

/// The held-out bodies' Kabsch poses, with how far they are from the known
/// ones.
struct Kabsch {
    estimated: Vec<Pose>,
    /// The bones that label triangles.
    labelled: usize,
    /// The mean and largest angle (degrees) between the Kabsch and the
    /// known rotations of those bones.
    pose_angle: (f64, f64),
}

/// The held-out bodies' [`Kabsch`] poses.
fn kabsch_poses(looked: &Looked<'_, '_>, parts: &PartLabels) -> Result<Kabsch, ReproduceError> {
    let template = looked.population.assets.base();
    let estimated: Vec<Pose> = (looked.held.par_iter())
        .map(|&i| estimate_pose(template, looked.body(i), parts))
        .collect::<Result<_, _>>()?;
    let labelled: Vec<usize> = (0..parts.part_count())
        .filter(|&b| !parts.part_vertices(b).is_empty())
        .collect();
    let angles: Vec<f64> = (looked.held.iter().zip(&estimated))
        .flat_map(|(&i, e)| {
            (labelled.iter())
                .map(move |&b| e.rotations()[b].distance(&looked.known_of(i).rotations()[b]))
        })
        .collect::<Vec<_>>();
    let pose_angle = (
        angles.iter().sum::<f64>() / angles.len().max(1) as f64 * 180.0 / std::f64::consts::PI,
        angles.iter().copied().fold(0.0, f64::max) * 180.0 / std::f64::consts::PI,
    );
    Ok(Kabsch {
        estimated,
        labelled: labelled.len(),
        pose_angle,
    })
}

/// Per pose source, the triangle poses the transfers use, and the
/// held-out bodies' coefficients (PGA's then PCA's per source).
type PerSource = (Vec<Vec<TrianglePose>>, Vec<Vec<Vec<f64>>>);

/// Per pose source (known, Kabsch): each held-out body's triangle pose, its
/// coefficients on the factored PGA and PCA and their Table 1 columns
/// (2 s + m). Returns, per source, the first `keep` triangle poses (the
/// ones the transfers use) and the coefficients (PGA then PCA per source).
fn factored_columns(
    looked: &Looked<'_, '_>,
    models: &[FactoredModel; 2],
    sources: [Vec<&Pose>; 2],
    (parts, keep): (&PartLabels, usize),
    columns: &mut Columns,
    clock: &mut Stopwatch,
) -> Result<PerSource, ReproduceError> {
    let edges = looked.population.assets.base().edges();
    let mut poses: Vec<Vec<TrianglePose>> = Vec::with_capacity(2);
    let mut coefficients: Vec<Vec<Vec<f64>>> = Vec::with_capacity(4);
    for (s, source) in sources.into_iter().enumerate() {
        let mut triangle_poses: Vec<TrianglePose> = (source.into_par_iter())
            .map(|pose| TrianglePose::new(parts, pose, BLEND))
            .collect::<Result<_, _>>()?;
        let on = project_shapes(looked, models, &triangle_poses)?;
        clock.lap("factored: project");
        let own: Vec<&TrianglePose> = (columns.cells.iter())
            .map(|&(j, _)| &triangle_poses[j])
            .collect();
        for (m, (model, c)) in models.iter().zip(&on).enumerate() {
            let errors = model.synthesize_many_with(&columns.prefixes(c), &own, |cell, mesh| {
                let truth = looked.body(looked.held[columns.cells[cell].0]);
                Ok::<_, ReproduceError>(rms_edge_error_on(&edges, &mesh, truth)?)
            })?;
            columns.add(2 * s + m, errors);
        }
        clock.lap("factored: Table 1");
        coefficients.extend(on);
        triangle_poses.truncate(keep);
        poses.push(triangle_poses);
    }
    Ok((poses, coefficients))
}

/// The held-out bodies' coefficients on both factored models, a batch of
/// shape parts at a time (as the projections batch them).
fn project_shapes(
    looked: &Looked<'_, '_>,
    [pga, pca]: &[FactoredModel; 2],
    triangle_poses: &[TrianglePose],
) -> Result<[Vec<Vec<f64>>; 2], ReproduceError> {
    let (mut on_pga, mut on_pca) = (Vec::new(), Vec::new());
    for (bodies_of, poses_of) in
        (looked.held.chunks(crate::model::BATCH)).zip(triangle_poses.chunks(crate::model::BATCH))
    {
        let shapes: Vec<_> = (bodies_of.par_iter().zip(poses_of))
            .map(|(&i, pose)| pga.shape_part(looked.body(i), pose))
            .collect::<Result<_, _>>()?;
        on_pga.extend(pga.project_shapes(&shapes)?);
        on_pca.extend(pca.project_shapes(&shapes)?);
    }
    Ok([on_pga, on_pca])
}

/// Pose transfer, A = held[j] in B = held[j + 1]'s pose for `pairs` pairs,
/// per pose source: B's body, A's shape part reposed, the factored PGA's
/// and PCA's, each against the rig's truth; and the sheet of the first
/// pairs.
fn transfers(
    looked: &Looked<'_, '_>,
    models: &[FactoredModel; 2],
    (poses, coefficients): (&[Vec<TrianglePose>], &[Vec<Vec<f64>>]),
    pairs: usize,
    out: &Path,
) -> Result<Vec<(Errors, Errors)>, ReproduceError> {
    let (population, held) = (looked.population, &looked.held);
    let edges = population.assets.base().edges();
    let mm = crate::LengthUnit::Decimetre.millimetres_per_unit();
    let truths: Vec<Mesh> = (0..pairs)
        .into_par_iter()
        .map(|j| {
            let (a, b) = (held[j], held[j + 1]);
            let rig = population.rig;
            rig.pose_body(
                population.assets,
                &population.parameters[a],
                &population.poses[b],
                a,
            )
        })
        .collect::<Result<_, _>>()?;
    let mut transfers = vec![((0.0, 0.0), (0.0, 0.0)); TRANSFERS.len()];
    let mut shown: Vec<Vec<Mesh>> = vec![Vec::new(); pairs.min(SHEET_PAIRS)];
    for (s, source) in poses.iter().enumerate() {
        let candidates =
            transfer_candidates(looked, models, source, &coefficients[2 * s..], pairs)?;
        for (m, meshes) in candidates.iter().enumerate() {
            let errors: Vec<Errors> = (meshes.iter().zip(&truths))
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
                    looked.body(held[j]).clone(),
                    looked.body(held[j + 1]).clone(),
                    truths[j].clone(),
                    candidates[1][j].clone(),
                ]);
            }
            row.push(candidates[2][j].clone());
        }
    }
    transfer_sheet(shown, held, out)?;
    Ok(transfers)
}

/// One pose source's transfers of the pairs: B's body, A's shape part
/// reposed (no model), the factored PGA's and PCA's (from `coefficients`,
/// PGA's then PCA's of this source).
fn transfer_candidates(
    looked: &Looked<'_, '_>,
    models: &[FactoredModel; 2],
    source: &[TrianglePose],
    coefficients: &[Vec<Vec<f64>>],
    pairs: usize,
) -> Result<Vec<Vec<Mesh>>, ReproduceError> {
    let held = &looked.held;
    let deformation = models[0].shape_model().encoder().deformation();
    let reconstructor = models[0].shape_model().reconstructor();
    let into: Vec<&TrianglePose> = (0..pairs).map(|j| &source[j + 1]).collect();
    let mut candidates: Vec<Vec<Mesh>> = vec![
        (0..pairs)
            .map(|j| looked.body(held[j + 1]).clone())
            .collect(),
        (0..pairs)
            .into_par_iter()
            .map(|j| {
                let encoded = (deformation.encode(looked.body(held[j])))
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
    for (m, model) in models.iter().enumerate() {
        let full: Vec<&[f64]> = (0..pairs).map(|j| &coefficients[m][j][..]).collect();
        candidates.push(
            model.synthesize_many_with(&full, &into, |_, mesh| {
                Ok::<_, crate::FactoringError>(mesh)
            })?,
        );
    }
    Ok(candidates)
}

/// The sheet of the first transfers, `factored_transfer.png`.
fn transfer_sheet(shown: Vec<Vec<Mesh>>, held: &[usize], out: &Path) -> Result<(), ReproduceError> {
    let rows: Vec<(String, Vec<Mesh>)> = (shown.into_iter().enumerate())
        .map(|(j, row)| (format!("{} to {}", held[j], held[j + 1]), row))
        .collect();
    if rows.is_empty() {
        return Ok(());
    }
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
        .save_png(&out.join("factored_transfer.png"))
        .map_err(ExperimentError::from)?;
    Ok(())
}

/// Columns 4 and 5: the models fitted unposed, one at a time (each dropped
/// once its column is measured), on the fitting bodies' rest shapes,
/// measured on the held-out ones'.
fn unposed_columns(
    looked: &Looked<'_, '_>,
    k_max: usize,
    columns: &mut Columns,
    clock: &mut Stopwatch,
) -> Result<(), ReproduceError> {
    let population = looked.population;
    let template = population.assets.base();
    let edges = template.edges();
    let rest_of = |i: usize| population.assets.body(&population.parameters[i], i);
    let rest_fit: Vec<Mesh> = (0..looked.n_fit)
        .into_par_iter()
        .map(rest_of)
        .collect::<Result<_, _>>()?;
    let rest: Vec<Mesh> = (looked.held.par_iter())
        .map(|&i| rest_of(i))
        .collect::<Result<_, _>>()?;
    clock.lap("factored: rest bodies");
    for (column, encoding, stage) in [
        (4, Encoding::Lie, "factored: PGA unposed"),
        (5, Encoding::LieMatrices, "factored: PCA unposed"),
    ] {
        let options = ModelOptions::new(encoding, ComponentCount::Count(k_max));
        let encoder = MeshEncoder::new(template, encoding).map_err(ExperimentError::from)?;
        let model = ShapeModel::fit(encoder, crate::Samples::streamed(&rest_fit), &options)
            .map_err(ExperimentError::from)?
            .model;
        let c = (model.batch().project(&rest)).map_err(ExperimentError::from)?;
        let errors = model.batch().synthesize(
            &columns.prefixes(&c),
            crate::MeshSynthesis::WithMatrices(&|cell, _, mesh| {
                let truth = &rest[columns.cells[cell].0];
                Ok::<_, ExperimentError>(rms_edge_error_on(&edges, &mesh, truth)?)
            }),
        )?;
        columns.add(column, errors);
        clock.lap(stage);
    }
    Ok(())
}

/// Runs the factored section's measurements on the plan's bodies, timing
/// each stage on `clock`.
///
/// # Errors
/// The [`ReproduceError`] of a body that cannot be rebuilt, posed, unposed
/// or fitted, naming it.
pub(crate) fn measure(
    population: &PosedPopulation<'_>,
    plan: &Plan,
    clock: &mut Stopwatch,
) -> Result<Factored, ReproduceError> {
    let [fitted, measured] = measured_bodies(plan);
    let held: Vec<usize> = measured.collect();
    let n_fit = fitted.len();
    let ks: Vec<usize> = (plan.options.components.iter().copied())
        .filter(|&k| k < n_fit)
        .collect();
    let k_max = ks.iter().copied().max().unwrap_or(1);
    let rig = population.rig;
    let parts =
        PartLabels::from_vertex_weights(population.assets.base(), &rig.body_weights(), rig.len())?;
    let known: Vec<Pose> = ((0..n_fit).chain(held.iter().copied()))
        .collect::<Vec<_>>()
        .par_iter()
        .map(|&i| known_pose(population, i))
        .collect::<Result<_, _>>()?;
    clock.lap("factored: known poses");
    let looked = Looked {
        population,
        held,
        n_fit,
        known,
    };
    let models = fit_factored(&looked, &parts, k_max, clock)?;
    let Kabsch {
        estimated,
        labelled,
        pose_angle,
    } = kabsch_poses(&looked, &parts)?;
    clock.lap("factored: Kabsch poses");
    let held = &looked.held;
    let mut columns = Columns {
        cells: (ks.iter())
            .flat_map(|&k| (0..held.len()).map(move |j| (j, k)))
            .collect(),
        table: vec![[0.0; 6]; ks.len()],
        mm: crate::LengthUnit::Decimetre.millimetres_per_unit(),
        ks,
    };
    // Pose transfer: A = held[j] in B = held[j + 1]'s pose, at the largest k.
    let pairs = TRANSFER_PAIRS.min(held.len().saturating_sub(1));
    let sources = [
        held.iter().map(|&i| looked.known_of(i)).collect(),
        estimated.iter().collect(),
    ];
    let (poses, coefficients) = factored_columns(
        &looked,
        &models,
        sources,
        (&parts, pairs + 1),
        &mut columns,
        clock,
    )?;
    let transfers = transfers(
        &looked,
        &models,
        (&poses, &coefficients),
        pairs,
        &plan.options.out,
    )?;
    let transfer_k = models[0].shape_model().component_count();
    clock.lap("factored: pose transfer");
    drop((models, poses));
    unposed_columns(&looked, k_max, &mut columns, clock)?;
    Ok(Factored {
        fit_bodies: n_fit,
        train_bodies: plan.split.train,
        table_bodies: held.len(),
        main_table_bodies: held.len(),
        ks: columns.ks,
        table: columns.table,
        transfers,
        pairs,
        transfer_k,
        pose_angle,
        parts: labelled,
    })
}

/// The report's factored section, beside the unfactored PGA and PCA (Lie
/// matrices) held-out numbers of the main Table 1 (`table`, of `methods`).
pub(crate) fn section(
    factored: &Factored,
    methods: &[Encoding],
    table: &[(usize, Vec<(f64, f64)>)],
) -> String {
    let column = |e: Encoding| methods.iter().position(|&m| m == e);
    let main = |k: usize, e: Encoding| -> String {
        let cell = table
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
    text
}
