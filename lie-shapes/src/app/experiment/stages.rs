//! The experiment's stages, run in order by [`super::measure`]: per method
//! the fit, the projections and Table 1; the variance of the encodings no
//! method covered; Figure 6; Figure 4; the geodesic; the plots. Each returns
//! typed results, which the report builder reads (`crate::app::report`).

use super::report::Variance;
use super::{
    ENCODE_BATCH, ExperimentError, KeptMeshes, Population, Stopwatch, Training, VARIANCE_ENCODINGS,
    VarianceAccumulator, accumulate, bar,
};
use crate::app::plan::Plan;
use crate::app::{Panel, Scale, Series, panel_chart, sheet};
use crate::{
    Encoding, Mesh, MeshEncoder, MeshSynthesis, ModelError, ModelOptions, Reconstructor,
    ShapeModel, rms_edge_error_on,
};
use lie_stats::ComponentCount;
use std::borrow::Cow;

/// Flipped triangles and triangles looked at.
pub(crate) type Flips = (usize, usize);

/// One method's Table 1: per component count the mean edge RMS (mm) of the
/// training and the held-out meshes, and the held-out flips.
type Table1Rows = (Vec<(f64, f64)>, Vec<Flips>);

/// What one method's pass over the population leaves.
pub(crate) struct MethodResult {
    pub(crate) encoding: Encoding,
    /// Every mesh's coefficients: training, then held out.
    pub(crate) coefficients: Vec<Vec<f64>>,
    /// Per Table 1 count, the mean edge RMS (mm), training and held out.
    pub(crate) rows: Vec<(f64, f64)>,
    /// Per Table 1 count, the held-out reconstructions' flipped triangles.
    pub(crate) flips: Vec<Flips>,
    /// The variance share of the first ten directions.
    pub(crate) eigen_share: f64,
    /// The model, kept for the Lie encoding only (Figure 4, the geodesic).
    pub(crate) model: Option<ShapeModel>,
}

/// What every stage reads: the population, the plan, the meshes kept from
/// their first making and Table 1's meshes (each split's, made once).
pub(crate) struct Stage<'a> {
    pub(crate) population: &'a Population,
    pub(crate) plan: &'a Plan,
    pub(crate) kept: &'a KeptMeshes<'a>,
    pub(crate) table_meshes: [Cow<'a, [Mesh]>; 2],
}

impl Stage<'_> {
    /// Table 1's mesh `i` (of either split).
    fn table_mesh(&self, i: usize) -> &Mesh {
        match i.checked_sub(self.plan.split.train) {
            Some(held_out) => &self.table_meshes[1][held_out],
            None => &self.table_meshes[0][i],
        }
    }

    /// The population's meshes `first..` in batches of [`ENCODE_BATCH`],
    /// encoded by `encoder`, each shown to `visit` with its first index.
    fn encode_batches(
        &self,
        encoder: &MeshEncoder,
        first: usize,
        mut visit: impl FnMut(usize, &crate::EncodedMeshes) -> Result<(), ExperimentError>,
    ) -> Result<(), ExperimentError> {
        let n = self.plan.meshes;
        for start in (first..n).step_by(ENCODE_BATCH) {
            let chunk = self.kept.get(start..n.min(start + ENCODE_BATCH))?;
            let encoded = encoder.encode_from(&chunk, start)?;
            visit(start, &encoded)?;
        }
        Ok(())
    }
}

/// Stage 1-3 for one method: encode and fit the training meshes, project
/// the held-out ones, measure Table 1; the method's matrices added to its
/// variance if one is kept for it.
pub(crate) fn measure_method(
    stage: &Stage<'_>,
    encoding: Encoding,
    variances: &mut Vec<(Encoding, VarianceAccumulator)>,
    clock: &mut Stopwatch,
) -> Result<MethodResult, ExperimentError> {
    let name = encoding.name();
    let mut variance = VARIANCE_ENCODINGS
        .contains(&encoding)
        .then(VarianceAccumulator::default);
    let (model, mut coefficients) = fit_training(stage, encoding, &mut variance)?;
    clock.lap(&format!("fit {name}"));
    let (population, split) = (stage.population, stage.plan.split);
    let progress = bar(split.test, &format!("projecting on {name}"));
    stage.encode_batches(model.encoder(), split.train, |first, encoded| {
        accumulate(&mut variance, encoded, first, population, encoding)?;
        coefficients.extend(model.batch().project(encoded)?);
        progress.inc(encoded.len() as u64);
        Ok(())
    })?;
    progress.finish_and_clear();
    clock.lap(&format!("project {name}"));
    if let Some(v) = variance {
        variances.push((encoding, v));
    }
    let (rows, flips) = table1(stage, &model, &coefficients)?;
    clock.lap(&format!("Table 1 {name}"));
    let eigen_share = model.eigenvalues().iter().take(10).sum::<f64>() / model.total_variance();
    Ok(MethodResult {
        encoding,
        coefficients,
        rows,
        flips,
        eigen_share,
        model: (encoding == Encoding::Lie).then_some(model),
    })
}

/// The model of the training meshes and their coefficients. The fit encodes
/// the meshes as it goes (never all held) and shows each batch to the
/// variance; a mesh whose encoding overflows is named (the fit would only
/// say which sample failed, or nothing).
fn fit_training(
    stage: &Stage<'_>,
    encoding: Encoding,
    variance: &mut Option<VarianceAccumulator>,
) -> Result<(ShapeModel, Vec<Vec<f64>>), ExperimentError> {
    let plan = stage.plan;
    let encoder = MeshEncoder::new(&stage.population.template, encoding)?;
    let model_options = ModelOptions {
        storage: plan.options.storage,
        ..ModelOptions::new(encoding, ComponentCount::Count(plan.largest_components))
            .with_route(plan.fit_route)
    };
    let progress = bar(1, &format!("encoding and fitting {}", encoding.name()));
    let (mut seen, mut overflow) = (0, None);
    let training = Training {
        meshes: stage.kept,
        count: plan.split.train,
    };
    let fitted = ShapeModel::fit_and_project_source(encoder, &training, &model_options, |batch| {
        if overflow.is_none() {
            overflow = accumulate(variance, batch, seen, stage.population, encoding).err();
        }
        seen += batch.len();
    });
    if let Some(e) = overflow {
        return Err(e);
    }
    let fitted = fitted?;
    progress.finish_and_clear();
    Ok(fitted)
}

/// Table 1's rows of one model (per count, the mean edge RMS in mm of the
/// training and the held-out meshes) and the held-out flips.
///
/// Every cell (k, split) of a split in one synthesis, k by k (one tangent
/// buffer for all, and each block of lists uses about one k's directions):
/// list `j` of split `s` is mesh `lists[s][j].1`'s first `ks[lists[s][j].0]`
/// coefficients, reconstructed and measured against the original. Held-out
/// meshes are also checked for triangles that flip orientation (det Q <= 0
/// or a reversed normal) from the same synthesized matrices; training meshes
/// need no matrices (a linear model then makes none).
fn table1(
    stage: &Stage<'_>,
    model: &ShapeModel,
    coefficients: &[Vec<f64>],
) -> Result<Table1Rows, ExperimentError> {
    let (population, plan) = (stage.population, stage.plan);
    let ks = &plan.table_components;
    let name = model.encoding().name();
    let edges = population.template.edges();
    let lists: Vec<Vec<(usize, usize)>> = (plan.table_bodies.iter())
        .map(|split| {
            (0..ks.len())
                .flat_map(|c| split.clone().map(move |i| (c, i)))
                .collect()
        })
        .collect();
    let prefixes = |lists: &[(usize, usize)]| -> Vec<&[f64]> {
        lists
            .iter()
            .map(|&(c, i)| &coefficients[i][..ks[c]])
            .collect()
    };
    let progress = bar(
        lists[0].len() + lists[1].len(),
        &format!("Table 1 of {name}"),
    );
    // A cell's error, refused when it leaves the floating-point range.
    let cell_error = |(c, i): (usize, usize), mesh: &Mesh| {
        let error = rms_edge_error_on(&edges, mesh, stage.table_mesh(i))?;
        if !error.is_finite() {
            return Err(ExperimentError::NonFinite(format!(
                "Table 1 (k = {}, {name}): the edge error of {}'s reconstruction leaves the floating-point range",
                ks[c], population.names[i]
            )));
        }
        progress.inc(1);
        Ok(error)
    };
    let train_errors = model.batch().synthesize(
        &prefixes(&lists[0]),
        MeshSynthesis::Each(&|j, mesh| {
            Ok::<_, ExperimentError>((cell_error(lists[0][j], &mesh)?, (0, 0)))
        }),
    )?;
    let test_errors = model.batch().synthesize(
        &prefixes(&lists[1]),
        MeshSynthesis::WithMatrices(&|j, q, mesh| {
            let original = stage.table_mesh(lists[1][j].1);
            let flips = crate::app::orientation_flips(original, &mesh, Some(q))?;
            let error = cell_error(lists[1][j], &mesh)?;
            Ok::<_, ExperimentError>((error, (flips.flipped, flips.triangles)))
        }),
    )?;
    progress.finish_and_clear();
    let splits = [plan.table_bodies[0].len(), plan.table_bodies[1].len()];
    Ok(table1_rows(
        ks.len(),
        splits,
        &train_errors,
        &test_errors,
        population.unit.millimetres_per_unit(),
    ))
}

/// The cells' errors back in the order (k, split, mesh), averaged per k and
/// split (in mm), with the held-out flips summed per k.
fn table1_rows(
    counts: usize,
    [n0, n1]: [usize; 2],
    train_errors: &[(f64, Flips)],
    test_errors: &[(f64, Flips)],
    mm: f64,
) -> Table1Rows {
    let per_list: Vec<(f64, Flips)> = (0..counts)
        .flat_map(|c| {
            let train = train_errors[c * n0..(c + 1) * n0].iter();
            train.chain(&test_errors[c * n1..(c + 1) * n1]).copied()
        })
        .collect();
    let mut rows = Vec::with_capacity(counts);
    let mut flips = Vec::with_capacity(counts);
    // Both splits hold at least one mesh (`check_options`).
    for cell in per_list.chunks((n0 + n1).max(1)) {
        let (train, test) = cell.split_at(n0);
        let mean =
            |part: &[(f64, Flips)]| part.iter().map(|m| m.0).sum::<f64>() / part.len() as f64 * mm;
        rows.push((mean(train), mean(test)));
        flips.push(test.iter().fold((0, 0), |(f, t), m| (f + m.1.0, t + m.1.1)));
    }
    (rows, flips)
}

/// The variance of the encodings the methods did not cover, alone; then
/// the three totals the report compares.
pub(crate) fn remaining_variances(
    stage: &Stage<'_>,
    mut variances: Vec<(Encoding, VarianceAccumulator)>,
    clock: &mut Stopwatch,
) -> Result<Variance, ExperimentError> {
    let population = stage.population;
    for encoding in VARIANCE_ENCODINGS {
        if variances.iter().any(|(e, _)| *e == encoding) {
            continue;
        }
        let encoder = MeshEncoder::new(&population.template, encoding)?;
        let mut variance = Some(VarianceAccumulator::default());
        let progress = bar(
            stage.plan.meshes,
            &format!("variance of {}", encoding.name()),
        );
        stage.encode_batches(&encoder, 0, |first, encoded| {
            accumulate(&mut variance, encoded, first, population, encoding)?;
            progress.inc(encoded.len() as u64);
            Ok(())
        })?;
        progress.finish_and_clear();
        variances.extend(variance.map(|v| (encoding, v)));
        clock.lap(&format!("variance {}", encoding.name()));
    }
    let variance_of = |encoding| {
        variances
            .iter()
            .find(|(e, _)| *e == encoding)
            .and_then(|(_, v)| v.total_variance())
            .unwrap_or(f64::NAN)
    };
    Ok(Variance {
        lie: variance_of(Encoding::LieMatrices),
        regularized: variance_of(Encoding::Regularized),
        sumner_popovic: variance_of(Encoding::SumnerPopovic),
    })
}

/// Figure 4: the mean and `+-sigmas` standard deviations along the first
/// five directions of the Lie model, as meshes and a sheet.
pub(crate) fn figure4(lie: &ShapeModel, plan: &Plan) -> Result<(), ExperimentError> {
    let (out, sigmas) = (&plan.options.out, plan.options.sigmas);
    let sd = lie.standard_deviations();
    let mean_mesh = lie.mean_mesh()?;
    crate::io::write_obj(&out.join("meshes/mean.obj"), &mean_mesh)?;
    let mut rows = Vec::new();
    for d in 0..5.min(sd.len()) {
        let mut row = Vec::new();
        for sign in [-1.0, 1.0] {
            let mut a = vec![0.0; d + 1];
            a[d] = sign * sigmas * sd[d];
            let mesh = lie.synthesize(&a)?;
            let name = format!(
                "direction{}_{}{}sigma.obj",
                d + 1,
                if sign < 0.0 { "minus" } else { "plus" },
                sigmas
            );
            crate::io::write_obj(&out.join("meshes").join(name), &mesh)?;
            row.push(mesh);
        }
        row.insert(1, mean_mesh.clone());
        rows.push((format!("PGA {}", d + 1), row));
    }
    let labels = [
        format!("-{sigmas}sd"),
        "mean".to_string(),
        format!("+{sigmas}sd"),
    ];
    sheet(&rows, &labels, 150).save_png(&out.join("figure4_directions.png"))?;
    Ok(())
}

/// Section 5: a geodesic between the first two held-out meshes,
/// extrapolated both ways, as meshes and a strip.
pub(crate) fn geodesic(stage: &Stage<'_>, lie: Option<&ShapeModel>) -> Result<(), ExperimentError> {
    let (population, out) = (stage.population, &stage.plan.options.out);
    let n_train = stage.plan.split.train;
    let ts = [-0.5, 0.0, 0.25, 0.5, 0.75, 1.0, 1.5];
    let deformation = MeshEncoder::new(&population.template, Encoding::Lie)?;
    let reconstructor = match lie {
        Some(model) => model.reconstructor().clone(),
        None => Reconstructor::new(&population.template).map_err(ModelError::from)?,
    };
    let ends = stage.kept.get(n_train..n_train + 2)?;
    let path = crate::GeodesicPath::new(deformation.deformation(), &ends[0], &ends[1]).map_err(
        |e| match e {
            // The path's two meshes are held-out meshes 0 and 1.
            ModelError::Deformation { mesh, source } => ModelError::Deformation {
                mesh: n_train + mesh,
                source,
            },
            other => other,
        },
    )?;
    let mut strip = Vec::with_capacity(ts.len());
    for t in ts {
        let mesh = path.mesh_at(t, &reconstructor)?;
        crate::io::write_obj(&out.join(format!("meshes/geodesic_t{t:+.2}.obj")), &mesh)?;
        strip.push(mesh);
    }
    sheet(
        &[("geodesic".to_string(), strip)],
        &ts.map(|t| format!("t={t}")),
        150,
    )
    .save_png(&out.join("geodesic_path.png"))?;
    Ok(())
}

/// Table 1's chart, `table1.png`.
pub(crate) fn plot_table(
    table: &[(usize, Vec<(f64, f64)>)],
    methods: &[Encoding],
    out: &std::path::Path,
) -> Result<(), ExperimentError> {
    let panel = |split: usize, caption: &str| Panel {
        caption: caption.to_string(),
        series: (methods.iter().enumerate())
            .map(|(m, encoding)| Series {
                name: encoding.name().to_string(),
                points: table
                    .iter()
                    .map(|(k, row)| (*k as f64, if split == 0 { row[m].0 } else { row[m].1 }))
                    .collect(),
            })
            .collect(),
    };
    panel_chart(
        "Table 1: mean edge RMS reconstruction error",
        "components",
        "error (mm, log scale)",
        Scale::Log,
        &[panel(0, "training meshes"), panel(1, "held-out meshes")],
        960,
        440,
    )
    .save_png(&out.join("table1.png"))?;
    Ok(())
}

/// Figure 6's chart, `figure6.png`: per method, the mean over the targets
/// (in millimetres when there are any, else all) of the held-out error.
pub(crate) fn plot_regression(
    errors: &[Vec<Vec<f64>>],
    methods: &[Encoding],
    plan: &Plan,
    target_names: &[String],
) -> Result<(), ExperimentError> {
    let in_mm = target_names.iter().any(|n| n.ends_with("(mm)"));
    let shown: Vec<usize> = (0..target_names.len())
        .filter(|&t| !in_mm || target_names[t].ends_with("(mm)"))
        .collect();
    let series: Vec<Series> = (methods.iter().enumerate())
        .map(|(m, encoding)| Series {
            name: encoding.name().to_string(),
            points: (plan.regression_components.iter().enumerate())
                .map(|(j, &k)| {
                    let mean =
                        shown.iter().map(|&t| errors[m][j][t]).sum::<f64>() / shown.len() as f64;
                    (k as f64, mean)
                })
                .collect(),
        })
        .collect();
    let unit = if in_mm {
        "mean RMS error (mm, log scale)"
    } else {
        "mean RMS error (log scale)"
    };
    panel_chart(
        "Figure 6: prediction error of the targets",
        "coefficients",
        unit,
        Scale::Log,
        &[Panel {
            caption: "held-out meshes".to_string(),
            series,
        }],
        720,
        440,
    )
    .save_png(&plan.options.out.join("figure6.png"))?;
    Ok(())
}
