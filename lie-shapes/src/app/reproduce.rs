//! The MakeHuman side of a run: the options of `reproduce`, the population
//! synthesized from the CC0 assets, its bodies measured (landmarks and plane
//! slices) for Figure 6, the memory and disk a run would take, and the
//! population folders `lie-bodies population` writes. The run itself is
//! [`super::pipeline`]'s.

use super::error::{ExperimentError, ReproduceError};
use super::experiment::{self, ExperimentSummary, Population, PopulationMeshes, Targets};
use super::makehuman::{
    Assets, BODY_TRIANGLES, BodyParameters, CHUNK, GeneratedBodies, MakeHumanError, Pose, Rig,
    posed_population, sample_parameters, sample_posing, write_parameters, write_pose_table,
};
use super::plan::{ExperimentOptions, Plan, PopulationSource, Route, Split, largest_components};
use super::{Landmarks, MEASUREMENT_NAMES};
use crate::{LengthUnit, Mesh};
use rayon::prelude::*;
use std::borrow::Cow;
use std::path::PathBuf;
use std::sync::Arc;

/// What `reproduce` does: the population, then the experiment's options.
#[derive(Clone, Debug, PartialEq)]
pub struct ReproduceOptions {
    /// The MakeHuman or MPFB2 asset folder.
    pub data: PathBuf,
    /// The population size (the paper: 986).
    pub bodies: usize,
    /// The population's seed.
    pub seed: u64,
    /// Posed bodies: each body in a random anatomical pose of this spread
    /// (`None`: the shapes at rest).
    pub pose_spread: Option<f64>,
    /// The experiment on the population (outputs, split, components, ...).
    pub experiment: ExperimentOptions,
}

impl Default for ReproduceOptions {
    fn default() -> Self {
        ReproduceOptions {
            data: PathBuf::from("../shared/data/makehuman"),
            bodies: 986,
            seed: 1,
            pose_spread: None,
            experiment: ExperimentOptions::default(),
        }
    }
}

/// The headline numbers of a run.
pub type ReproduceSummary = ExperimentSummary;

/// The MakeHuman population of a plan ([`PopulationSource::MakeHuman`]:
/// the parameter table written to `population.csv`, and for posed bodies
/// the pose table), made on demand, and the population view of it the
/// experiment reads (held when the plan's route is).
///
/// # Errors
/// The [`ReproduceError`] of loading the assets or the rig, writing the
/// tables, or making a body (held); [`ExperimentError::Option`] for a plan
/// of another source.
pub(crate) fn generated_population(
    plan: &Plan,
) -> Result<(Arc<GeneratedBodies>, Population), ReproduceError> {
    let PopulationSource::MakeHuman {
        data,
        bodies,
        seed,
        pose_spread,
    } = &plan.source
    else {
        let why = "a plan of given meshes has no MakeHuman population".to_string();
        return Err(ExperimentError::Option(why).into());
    };
    let (bodies, seed, out) = (*bodies, *seed, &plan.options.out);
    // The assets first: a run that cannot read them makes nothing.
    let assets = Assets::load(data)?;
    std::fs::create_dir_all(out).map_err(|source| crate::MeshError::Io {
        path: out.clone(),
        source,
    })?;
    let parameters = sample_parameters(bodies, seed, &assets.measure_names());
    write_parameters(&out.join("population.csv"), &parameters)?;
    let (posing, posed) = match *pose_spread {
        Some(spread) => {
            let posing = sample_posing(data, bodies, seed, spread)?;
            write_pose_table(&out.join(POSE_TABLE), &posing.1).map_err(MakeHumanError::from)?;
            let posed = format!(
                ", posed with spread {spread} (poses: `{POSE_TABLE}`; Figure 6's targets measured on each body at rest, the shape its coefficients should predict)"
            );
            (Some(posing), posed)
        }
        None => (None, String::new()),
    };
    let template = assets.base().clone();
    let generated = Arc::new(GeneratedBodies::new(assets, parameters, posing)?);
    let population = Population {
        template,
        names: body_file_names(bodies, crate::io::MeshFormat::Obj),
        meshes: PopulationMeshes::Generated(Arc::clone(&generated)),
        targets: None,
        unit: LengthUnit::Decimetre,
        template_name: format!("the base mesh of {}", data.display()),
        files: Vec::new(),
        source: format!(
            "a MakeHuman population from `{}` ({}), seed {seed} (parameters: `population.csv`){posed}",
            data.display(),
            super::data::asset_source(data),
        ),
    };
    let held = plan.options.route == Route::Held;
    let population = if held { population.hold()? } else { population };
    Ok((generated, population))
}

/// Figure 6's targets of a generated population: a posed body is measured
/// at rest (folded arms would make its arm span a measure of pose).
///
/// # Errors
/// The [`ReproduceError`] of a body that cannot be made or measured.
pub(crate) fn generated_targets(
    generated: &GeneratedBodies,
    population: &Population,
) -> Result<Targets, ReproduceError> {
    match generated.posing() {
        Some(_) => measured_targets(&population.template, generated.parameters(), |range| {
            Ok(Cow::Owned(generated.rest_bodies(range)?))
        }),
        None => body_targets(population, generated.parameters()),
    }
}

/// The route of a run (of the pose spreads `spreads`: one, or a sweep's),
/// `options.experiment.route` resolved by the held route's memory, with the
/// report's sentence on it; refuses a run that cannot fit in memory or on
/// the output's disk by that route, from the asset folder's files alone
/// (before anything is loaded): see [`super::sizes`].
///
/// # Errors
/// [`ExperimentError::Option`] saying what would need how much, and how
/// much there is.
pub(crate) fn check_sizes(
    options: &ReproduceOptions,
    spreads: &[f64],
) -> Result<(Route, String), ReproduceError> {
    let refuse = |m: String| ReproduceError::Experiment(ExperimentError::Option(m));
    let experiment = &options.experiment;
    let split = Split::of(options.bodies, experiment.test_fraction);
    let (train, components) = (split.train, largest_components(experiment, split));
    let posed = options.pose_spread.is_some();
    let measures =
        std::fs::read_dir(options.data.join("targets/measure")).map_or(0, Iterator::count);
    let disk = super::sizes::reproduce_disk(options.bodies, measures, posed, spreads.len());
    super::limits::fits_on_disk(
        &format!(
            "--bodies {}: the report, meshes, images and tables",
            options.bodies
        ),
        Some(disk),
        &experiment.out,
    )
    .map_err(refuse)?;
    let held = super::sizes::reproduce_memory(&options.data, options.bodies, components, posed)
        .saturating_add(super::sizes::held_tangents(
            train,
            BODY_TRIANGLES,
            experiment.storage,
        ));
    let route = experiment.route.resolve(Some(held));
    let (what, memory) = match route.0 {
        Route::Streamed => (
            "the streamed route",
            super::sizes::reproduce_streamed_memory(
                &options.data,
                options.bodies,
                components,
                experiment.table_bodies,
                posed,
            ),
        ),
        _ => ("the bodies, their encodings and the models", held),
    };
    super::limits::fits_in_memory(
        &format!("--bodies {}: {what}", options.bodies),
        Some(memory),
    )
    .map_err(refuse)?;
    Ok(route)
}

/// Figure 6's targets of MakeHuman bodies: the landmark measurements (mm) and
/// four generation parameters (weight, muscle, height, age), the bodies
/// measured a chunk at a time (made then, if the population is not held).
///
/// # Errors
/// The [`ReproduceError`] of a body that cannot be made or measured (another
/// topology than the template's).
///
/// # Panics
/// Never.
pub fn body_targets(
    population: &Population,
    parameters: &[BodyParameters],
) -> Result<Targets, ReproduceError> {
    measured_targets(&population.template, parameters, |range| {
        let meshes = population.meshes.get(&population.template, range);
        Ok(meshes.map_err(ExperimentError::from)?)
    })
}

/// [`body_targets`] of the bodies `meshes(range)` makes, one per parameter
/// row, a chunk at a time.
fn measured_targets<'a>(
    template: &Mesh,
    parameters: &[BodyParameters],
    meshes: impl Fn(std::ops::Range<usize>) -> Result<Cow<'a, [Mesh]>, ReproduceError>,
) -> Result<Targets, ReproduceError> {
    let count = parameters.len();
    let mut values: Vec<Vec<f64>> = Vec::with_capacity(count);
    for first in (0..count).step_by(CHUNK) {
        let range = first..count.min(first + CHUNK);
        let bodies = meshes(range.clone())?;
        values.extend(measure_bodies(template, &bodies, &parameters[range])?);
    }
    Ok(Targets {
        names: target_names(),
        values,
    })
}

/// The names of [`body_targets`]' columns.
fn target_names() -> Vec<String> {
    MEASUREMENT_NAMES
        .iter()
        .map(|s| format!("{s} (mm)"))
        .chain(["weight", "muscle", "height", "age"].map(String::from))
        .collect()
}

/// [`body_targets`]' rows of bodies and their parameters, in parallel.
fn measure_bodies(
    template: &Mesh,
    bodies: &[Mesh],
    parameters: &[BodyParameters],
) -> Result<Vec<Vec<f64>>, crate::MeshError> {
    let mm = LengthUnit::Decimetre.millimetres_per_unit();
    let landmarks = Landmarks::from_template(template);
    bodies
        .par_iter()
        .zip(parameters)
        .map(|(b, p)| {
            let mut v: Vec<f64> = landmarks
                .measure(b)?
                .values
                .iter()
                .map(|x| x * mm)
                .collect();
            v.extend([p.weight, p.muscle, p.height, p.age]);
            Ok(v)
        })
        .collect()
}

/// The file names of a population's bodies in `format`, `body0000.obj`
/// on: numbered with as many digits as the last needs (four at least), so
/// that the names sort in body order.
///
/// # Example
///
/// ```
/// use lie_shapes::app::reproduce::body_file_names;
/// use lie_shapes::io::MeshFormat;
/// assert_eq!(body_file_names(2, MeshFormat::Obj), ["body0000.obj", "body0001.obj"]);
/// let many = body_file_names(10_001, MeshFormat::Ply);
/// assert_eq!((many[9_999].as_str(), many[10_000].as_str()), ("body09999.ply", "body10000.ply"));
/// ```
///
/// # Panics
/// Never.
pub fn body_file_names(count: usize, format: crate::io::MeshFormat) -> Vec<String> {
    let width = count.saturating_sub(1).to_string().len().max(4);
    let extension = format.extension();
    (0..count)
        .map(|i| format!("body{i:0width$}.{extension}"))
        .collect()
}

/// Writes a MakeHuman population as a folder that
/// [`Population::from_directory`] reads: the bodies (`body0000.obj`, ...,
/// in `format`),
/// `parameters.csv`, `targets.csv` (Figure 6's targets), `unit.txt`
/// (decimetre) and the template in `template/base.obj`.
///
/// # Errors
/// The [`ReproduceError`] of building, measuring or writing a body.
pub fn write_population(
    assets: &Assets,
    parameters: &[BodyParameters],
    dir: &std::path::Path,
    format: crate::io::MeshFormat,
) -> Result<usize, ReproduceError> {
    write_bodies(assets, parameters, (dir, format), false, |first, rows| {
        Ok(rows
            .par_iter()
            .enumerate()
            .map(|(j, p)| assets.body(p, first + j))
            .collect::<Result<Vec<_>, _>>()?)
    })
}

/// [`write_population`] of posed bodies (body `i` in `poses[i]`), with the
/// pose table `poses.csv`; `targets.csv` holds the measurements of each body
/// at rest (the shape, which Figure 6 predicts), so it is the table of the
/// same parameters unposed.
///
/// # Errors
/// As [`write_population`], and the pose table's; a pose count other than
/// the parameter rows'.
pub fn write_posed_population(
    assets: &Assets,
    rig: &Rig,
    parameters: &[BodyParameters],
    poses: &[Pose],
    dir: &std::path::Path,
    format: crate::io::MeshFormat,
) -> Result<usize, ReproduceError> {
    if poses.len() != parameters.len() {
        return Err(ReproduceError::Experiment(ExperimentError::Option(
            format!(
                "{} shapes but {} poses: a posed population pairs them",
                parameters.len(),
                poses.len()
            ),
        )));
    }
    write_pose_table(&dir.join(POSE_TABLE), poses).map_err(MakeHumanError::from)?;
    write_bodies(assets, parameters, (dir, format), true, |first, rows| {
        Ok(posed_population(
            assets,
            rig,
            rows,
            &poses[first..first + rows.len()],
        )?)
    })
}

/// The pose table's file name in a posed population's folder.
pub const POSE_TABLE: &str = "poses.csv";

/// Writes the bodies that `make(first, rows)` builds for the parameter rows
/// starting at `first`, a few at a time (memory stays bounded however many
/// are written), into the folder in the format of `output`, with the
/// tables, the unit and the template; the targets are measured on the
/// bodies at rest when they are `posed`.
fn write_bodies(
    assets: &Assets,
    parameters: &[BodyParameters],
    (dir, format): (&std::path::Path, crate::io::MeshFormat),
    posed: bool,
    make: impl Fn(usize, &[BodyParameters]) -> Result<Vec<Mesh>, ReproduceError>,
) -> Result<usize, ReproduceError> {
    let template = assets.base();
    let files = body_file_names(parameters.len(), format);
    let template_dir = dir.join(experiment::TEMPLATE_FOLDER);
    std::fs::create_dir_all(&template_dir).map_err(|source| crate::MeshError::Io {
        path: template_dir.clone(),
        source,
    })?;
    crate::io::write_mesh(&template_dir.join("base.obj"), template)?;
    write_parameters(&dir.join("parameters.csv"), parameters)?;
    let mut targets = Targets {
        names: target_names(),
        values: Vec::with_capacity(parameters.len()),
    };
    for (chunk, rows) in parameters.chunks(CHUNK).enumerate() {
        let first = chunk * CHUNK;
        let bodies = make(first, rows)?;
        let rest = match posed {
            true => Cow::Owned(
                rows.par_iter()
                    .enumerate()
                    .map(|(j, p)| assets.body(p, first + j))
                    .collect::<Result<Vec<_>, _>>()?,
            ),
            false => Cow::Borrowed(&bodies[..]),
        };
        targets
            .values
            .extend(measure_bodies(template, &rest, rows)?);
        for (file, body) in files[first..].iter().zip(&bodies) {
            crate::io::write_mesh(&dir.join(file), body)?;
        }
    }
    if !parameters.is_empty() {
        experiment::write_targets(&dir.join("targets.csv"), &files, &targets)?;
    }
    crate::io::write_atomically(
        &dir.join(experiment::UNIT_FILE),
        format!("{}\n", LengthUnit::Decimetre.name()).as_bytes(),
    )?;
    Ok(parameters.len())
}
