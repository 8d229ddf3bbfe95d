//! The paper's Section 4 on any population of registered meshes: the
//! variance comparison, Table 1 (reconstruction error against the number of
//! components, on training and held-out meshes), Figure 6 (predicting target
//! quantities from the coefficients), Figure 4 (the mean and the first
//! principal geodesic directions) and a geodesic between two meshes, written
//! with a report. [`crate::app::reproduce`] is its MakeHuman driver.
//!
//! The training meshes are encoded twice per encoding, batch by batch (or,
//! for the Lie mean, a block of triangles at a time), so that their
//! encodings are never all held: once for the mean (and the variance), once
//! for the fit, which returns their coefficients. The held-out meshes are
//! encoded once, batch by batch, for the variance and their projection.

mod meshes;
mod report;
mod targets;
mod variance;

pub(crate) use meshes::{KEPT_MESH_BYTES, KeptMeshes, Training};
pub use meshes::{PopulationMeshes, Route};
pub use targets::{Targets, parse_targets, read_targets, write_targets};
pub use variance::VarianceAccumulator;

use super::{Panel, Scale, Series, panel_chart, sheet};
use crate::{
    EncodedMeshes, Encoding, FitRoute, LengthUnit, Mesh, MeshEncoder, MeshError, ModelError,
    ModelOptions, Reconstructor, ShapeModel, rms_edge_error_on,
};
use indicatif::{ProgressBar, ProgressStyle};
use lie_stats::{ComponentCount, SketchOptions, TangentStorage};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;
use thiserror::Error;

/// A population of registered meshes of one topology, with what the report
/// says of it.
#[derive(Clone, Debug)]
pub struct Population {
    /// The template every mesh is encoded against.
    pub template: Mesh,
    /// The meshes (held, or made when asked for): the first
    /// `(1 - test_fraction)` share fit the models, the rest are held out.
    pub meshes: PopulationMeshes,
    /// A name per mesh (its file name), for the report and errors.
    pub names: Vec<String>,
    /// Quantities to predict for Figure 6, if any.
    pub targets: Option<Targets>,
    /// The meshes' length unit (Table 1 is in millimetres).
    pub unit: LengthUnit,
    /// Where the meshes come from, one line for the report.
    pub source: String,
    /// The template's file (or what it is), for messages.
    pub template_name: String,
    /// Every file the population was read from (meshes, template, unit and
    /// targets files), so that no output is written over one of them.
    pub files: Vec<PathBuf>,
}

/// The file in a population folder that names its length unit (`metre`,
/// `decimetre`, ...), as `lie-bodies population` writes it.
pub const UNIT_FILE: &str = "unit.txt";
/// The subfolder of a population folder that holds its template mesh.
pub const TEMPLATE_FOLDER: &str = "template";

/// `Some(metadata)` of an optional input, `None` only when it is not there:
/// any other failure to look at it is an error naming it.
fn optional(path: &std::path::Path) -> Result<Option<std::fs::Metadata>, ExperimentError> {
    match std::fs::metadata(path) {
        Ok(meta) => Ok(Some(meta)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // A dangling link is there, and broken.
            match std::fs::symlink_metadata(path) {
                Ok(_) => Err(ExperimentError::Read {
                    path: path.to_path_buf(),
                    source: std::io::Error::new(e.kind(), "a symbolic link to nothing"),
                }),
                Err(_) => Ok(None),
            }
        }
        Err(source) => Err(ExperimentError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// The template named by a population folder's `template/` subfolder (the
/// one mesh in it), if the folder has one.
fn template_in_folder(dir: &std::path::Path) -> Result<Option<PathBuf>, ExperimentError> {
    let folder = dir.join(TEMPLATE_FOLDER);
    match optional(&folder)? {
        None => Ok(None),
        Some(meta) if !meta.is_dir() => Err(ExperimentError::Input(format!(
            "{}: is not a folder (expected the folder holding the template mesh, or nothing)",
            folder.display()
        ))),
        Some(_) => {
            let inner = crate::io::read_registered(&folder)?;
            if inner.paths.len() != 1 {
                return Err(ExperimentError::Input(format!(
                    "{}: {} meshes, the template folder needs exactly one",
                    folder.display(),
                    inner.paths.len()
                )));
            }
            Ok(inner.paths.into_iter().next())
        }
    }
}

/// The unit named by a population folder's `unit.txt`, if it has one.
fn unit_in_folder(dir: &std::path::Path) -> Result<Option<LengthUnit>, ExperimentError> {
    let path = dir.join(UNIT_FILE);
    if optional(&path)?.is_none() {
        return Ok(None);
    }
    let read = |source| ExperimentError::Read {
        path: path.clone(),
        source,
    };
    let bytes = std::fs::read(&path).map_err(read)?;
    let text = String::from_utf8(bytes).map_err(|e| {
        read(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        ))
    })?;
    let name = crate::io::strip_byte_order_mark(&text).trim();
    LengthUnit::from_name(name).map(Some).ok_or_else(|| {
        ExperimentError::Input(format!(
            "{}: `{}` is not a unit (expected one of metre, decimetre, centimetre, millimetre)",
            path.display(),
            name.escape_debug()
        ))
    })
}

impl Population {
    /// The registered `.obj`/`.ply` meshes of a folder (sorted by file name).
    /// The template is `template` if given, else the one mesh in the folder's
    /// `template/` subfolder, else the first mesh; the targets come from
    /// `targets` (see [`read_targets`]); the unit is `unit` if given, else the
    /// one named in the folder's `unit.txt`, else metres. Only an optional
    /// input that is not there means the default: one that cannot be read
    /// is an error naming it.
    ///
    /// # Errors
    /// The [`MeshError`] of a mesh that does not read or differs in topology
    /// (naming its file; the template too), [`ExperimentError::Template`] for
    /// a template that cannot carry deformations, [`ExperimentError::Targets`]
    /// for a bad targets table, [`ExperimentError::Read`] for a `unit.txt`
    /// or `template` that cannot be read, [`ExperimentError::Input`] for an
    /// unknown unit name or a `template/` folder without exactly one mesh.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{LengthUnit, Mesh, io};
    /// use lie_shapes::app::experiment::Population;
    /// use nalgebra::Vector3;
    /// let dir = std::env::temp_dir().join(format!("lie-shapes-population-doc-{}", std::process::id()));
    /// std::fs::create_dir_all(&dir)?;
    /// let a = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// io::write_mesh(&dir.join("a.obj"), &a)?;
    /// io::write_mesh(&dir.join("b.ply"), &a)?;
    /// std::fs::write(dir.join("unit.txt"), "centimetre\n")?;
    /// let population = Population::from_directory(&dir, None, None, None)?;
    /// assert_eq!(population.names, ["a.obj", "b.ply"]);
    /// assert_eq!(population.unit, LengthUnit::Centimetre);
    /// std::fs::write(dir.join("unit.txt"), [0xff, 0xfe])?; // not text: an error, not metres
    /// assert!(Population::from_directory(&dir, None, None, None).is_err());
    /// std::fs::remove_dir_all(&dir)?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn from_directory(
        dir: &std::path::Path,
        template: Option<&std::path::Path>,
        targets: Option<&std::path::Path>,
        unit: Option<LengthUnit>,
    ) -> Result<Population, ExperimentError> {
        Self::from_directory_unread(dir, template, targets, unit)?.hold()
    }

    /// [`Population::from_directory`] with the meshes listed but not read
    /// (but the template, or the first mesh when it is the template): each
    /// is read, and checked against the template's topology, whenever a
    /// step needs it ([`PopulationMeshes::Files`]).
    ///
    /// # Errors
    /// As [`Population::from_directory`], for what it reads.
    ///
    /// # Panics
    /// Never.
    pub fn from_directory_unread(
        dir: &std::path::Path,
        template: Option<&std::path::Path>,
        targets: Option<&std::path::Path>,
        unit: Option<LengthUnit>,
    ) -> Result<Population, ExperimentError> {
        let paths = crate::io::registered_paths(dir)?;
        let names: Vec<String> = paths
            .iter()
            .map(|p| {
                p.file_name()
                    .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
            })
            .collect();
        let mut files = paths.clone();
        let template_path = match template {
            Some(path) => Some(path.to_path_buf()),
            None => template_in_folder(dir)?,
        };
        let template_name = template_path.clone().unwrap_or_else(|| paths[0].clone());
        let template_mesh = crate::io::read_mesh(&template_name)?;
        if let Some(path) = &template_path {
            files.push(path.clone());
        }
        crate::DeformationTemplate::new(&template_mesh).map_err(|source| {
            ExperimentError::Template {
                template: template_name.display().to_string(),
                source,
            }
        })?;
        let unit = match unit {
            Some(unit) => unit,
            None => {
                files.push(dir.join(UNIT_FILE));
                unit_in_folder(dir)?.unwrap_or(LengthUnit::Metre)
            }
        };
        let targets = match targets {
            Some(path) => {
                files.push(path.to_path_buf());
                Some(read_targets(path, &names)?)
            }
            None => None,
        };
        Ok(Population {
            source: format!(
                "the meshes of `{}` (template: `{}`)",
                dir.display(),
                template_path.map_or_else(|| names[0].clone(), |p| p.display().to_string())
            ),
            template: template_mesh,
            meshes: PopulationMeshes::Files {
                paths,
                template: template_name.clone(),
            },
            names,
            targets,
            unit,
            template_name: template_name.display().to_string(),
            files,
        })
    }

    /// The population with its meshes in memory (read or generated now, in
    /// order: the first that fails is the error).
    ///
    /// # Errors
    /// The [`MeshError`] of a file that does not read or differs in topology
    /// (naming it), the error of a body that cannot be generated.
    ///
    /// # Panics
    /// Never.
    pub fn hold(mut self) -> Result<Population, ExperimentError> {
        if !self.meshes.is_held() {
            let all = self.meshes.get(&self.template, 0..self.meshes.len());
            let meshes = all.map_err(|e| name_meshes(e, &self))?.into_owned();
            self.meshes = PopulationMeshes::Held(meshes);
        }
        Ok(self)
    }
}

/// What the experiment does.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentOptions {
    /// Where the outputs go.
    pub out: PathBuf,
    /// The share of meshes held out (not used for fitting).
    pub test_fraction: f64,
    /// Table 1's component counts.
    pub components: Vec<usize>,
    /// Meshes per split on which Table 1 is measured (0: all).
    pub table_bodies: usize,
    /// Figure 6's largest coefficient count.
    pub regression_components: usize,
    /// Figure 4's multiple of the standard deviation.
    pub sigmas: f64,
    /// The compared methods, in the tables' order.
    pub methods: Vec<Encoding>,
    /// How the fits store the tangent data (f32 halves their memory).
    pub storage: TangentStorage,
    /// How the fits hold the population: a population whose meshes are not
    /// held is always streamed.
    pub route: Route,
    /// Why the route was chosen, for the report (empty: the route's name).
    pub route_note: String,
    /// The command line, for the report.
    pub command: String,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        ExperimentOptions {
            out: PathBuf::from("lie-bodies-out"),
            test_fraction: 0.5,
            components: vec![5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 100],
            table_bodies: 100,
            regression_components: 40,
            sigmas: 3.0,
            methods: Encoding::ALL.to_vec(),
            storage: TangentStorage::F64,
            route: Route::Auto,
            route_note: String::new(),
            command: String::new(),
        }
    }
}

/// What went wrong in an experiment.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A model step failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Reading a mesh or writing an output failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// An option is out of range.
    #[error("invalid option: {0}")]
    Option(String),
    /// An input file or folder holds what the run cannot use (a unit that is
    /// none, a template folder without exactly one mesh).
    #[error("{0}")]
    Input(String),
    /// The targets table is malformed.
    #[error("{}{}: {message}", path.display(), location.after_name())]
    Targets {
        /// The table.
        path: PathBuf,
        /// Where in the table (a 1-based line, or the table as a whole).
        location: crate::error::Location,
        /// What is wrong.
        message: String,
    },
    /// The template cannot carry deformations (a degenerate triangle).
    #[error("template {template}: {source}")]
    Template {
        /// The template's file (or name).
        template: String,
        /// Why.
        #[source]
        source: crate::DeformationError,
    },
    /// A mesh cannot be encoded (a degenerate triangle, say).
    #[error("{mesh}: {source}")]
    Deformation {
        /// The mesh's file name.
        mesh: String,
        /// Why.
        #[source]
        source: crate::DeformationError,
    },
    /// A mesh of a population made when asked for (a generated body) could
    /// not be made.
    #[error("{mesh}: {source}")]
    Made {
        /// The mesh's file name.
        mesh: String,
        /// Why.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A number of the run leaves the floating-point range; the message
    /// names the mesh or the column and the quantity.
    #[error("{0}")]
    NonFinite(String),
    /// A file cannot be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Figure 6's least-squares fit has no finite solution.
    #[error("Figure 6: no finite least-squares fit of {target} from {k} coefficients of {method}")]
    Regression {
        /// The target quantity.
        target: String,
        /// The coefficient count.
        k: usize,
        /// The method.
        method: &'static str,
    },
}

/// The headline numbers of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentSummary {
    /// Total variance of each Euclidean encoding's matrices over that of the
    /// Lie-encoded ones: regularized (the paper's 1.68), then Sumner-Popovic.
    pub variance_ratios: Vec<(Encoding, f64)>,
    /// The methods of the table's columns, in order.
    pub methods: Vec<Encoding>,
    /// Table 1: per component count, mean edge RMS (mm) per method, training
    /// then held out.
    pub table: Vec<(usize, Vec<(f64, f64)>)>,
    /// Per component count and method (as in `table`), the triangles of the
    /// held-out reconstructions whose orientation flips (`det Q <= 0` or a
    /// normal reversed against the original's), and the triangles looked at.
    pub flips: Vec<(usize, Vec<(usize, usize)>)>,
    /// The report's path.
    pub report: PathBuf,
    /// Seconds per stage.
    pub timings: Vec<(String, f64)>,
    /// Peak resident memory in MB (Linux), if known.
    pub peak_memory_mb: Option<f64>,
}

/// Peak resident memory (`VmHWM`) in MB, on Linux.
///
/// # Example
///
/// ```
/// if let Some(mb) = lie_shapes::app::experiment::peak_memory_mb() {
///     assert!(mb > 0.0);
/// }
/// ```
pub fn peak_memory_mb() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find_map(|l| l.strip_prefix("VmHWM:"))?;
    line.trim()
        .trim_end_matches("kB")
        .trim()
        .parse::<f64>()
        .ok()
        .map(|kb| kb / 1024.0)
}

pub(crate) fn bar(length: usize, message: &str) -> ProgressBar {
    let bar = ProgressBar::new(length as u64);
    if let Ok(style) = ProgressStyle::with_template("{msg:32} [{bar:40}] {pos}/{len} {elapsed}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(message.to_string());
    bar
}

/// Seconds per named stage.
pub(crate) struct Stopwatch {
    start: Instant,
    pub(crate) stages: Vec<(String, f64)>,
}

impl Stopwatch {
    pub(crate) fn new() -> Self {
        Stopwatch {
            start: Instant::now(),
            stages: Vec::new(),
        }
    }

    pub(crate) fn lap(&mut self, stage: &str) {
        let now = Instant::now();
        let seconds = (now - self.start).as_secs_f64();
        // A stage timed in parts (lapped more than once) is one row.
        match self.stages.iter_mut().find(|(name, _)| name == stage) {
            Some((_, total)) => *total += seconds,
            None => self.stages.push((stage.to_string(), seconds)),
        }
        self.start = now;
    }
}

/// The Euclidean encodings whose matrix variance the comparison reports:
/// the Lie-encoded matrices (the denominator), the regularized baseline and
/// Sumner-Popovic.
const VARIANCE_ENCODINGS: [Encoding; 3] = [
    Encoding::LieMatrices,
    Encoding::Regularized,
    Encoding::SumnerPopovic,
];

/// Held-out meshes encoded at a time (bounds the memory of the encodings).
const ENCODE_BATCH: usize = 64;

/// Checks the options against the population size, before any work.
///
/// # Errors
/// [`ExperimentError::Option`] saying which option is out of range and why.
///
/// # Example
///
/// ```
/// use lie_shapes::app::experiment::{ExperimentOptions, check_options};
/// assert!(check_options(&ExperimentOptions::default(), 986).is_ok());
/// let few = check_options(&ExperimentOptions::default(), 3).unwrap_err();
/// assert!(few.to_string().contains("3 meshes"));
/// ```
pub fn check_options(options: &ExperimentOptions, meshes: usize) -> Result<(), ExperimentError> {
    let bad = |m: String| Err(ExperimentError::Option(m));
    if !(options.test_fraction > 0.0 && options.test_fraction < 1.0) {
        return bad(format!(
            "test fraction {} is not in (0, 1)",
            crate::io::number_text(options.test_fraction)
        ));
    }
    if !(options.sigmas.is_finite() && options.sigmas > 0.0) {
        return bad(format!(
            "sigmas {} must be finite and > 0",
            crate::io::number_text(options.sigmas)
        ));
    }
    if options.methods.is_empty() {
        return bad("no methods to compare".into());
    }
    if options.components.contains(&0) || options.regression_components == 0 {
        return bad("component counts must be at least 1".into());
    }
    let (train, test) = split(meshes, options.test_fraction);
    if train < 3 || test < 2 {
        return bad(format!(
            "{meshes} meshes with test fraction {} give {train} for fitting and {test} held out: at least 3 and 2 are needed (a model needs 3 to fit; the geodesic path runs between 2 held-out meshes)",
            options.test_fraction
        ));
    }
    // Table 1 keeps the counts a model of `train` meshes has (at most train - 1).
    let smallest = options.components.iter().copied().min().unwrap_or(1);
    if smallest > train - 1 {
        return bad(format!(
            "{meshes} meshes with test fraction {} give {train} for fitting: a model of them has at most {} components, fewer than Table 1's smallest count {smallest}, so Table 1 would be empty (expected more meshes or smaller --components)",
            options.test_fraction,
            train - 1
        ));
    }
    Ok(())
}

/// The training and held-out counts of `n` meshes.
pub(crate) fn split(n: usize, test_fraction: f64) -> (usize, usize) {
    let test = ((n as f64) * test_fraction).round().clamp(0.0, n as f64) as usize;
    (n - test, test)
}

/// What one method's pass over the population leaves.
/// Flipped triangles and triangles looked at.
type Flips = (usize, usize);

struct MethodResult {
    encoding: Encoding,
    coefficients: Vec<Vec<f64>>,
    rows: Vec<(f64, f64)>,
    /// Per component count, the held-out reconstructions' flipped triangles.
    flips: Vec<Flips>,
    eigen_share: f64,
    model: Option<ShapeModel>,
}

/// Runs the whole experiment and writes every output into `options.out`.
///
/// # Errors
/// [`ExperimentError`] naming the step and the input that failed.
pub fn run(
    population: &Population,
    options: &ExperimentOptions,
) -> Result<ExperimentSummary, ExperimentError> {
    run_timed(population, options, Stopwatch::new())
}

/// [`run`], continuing a stopwatch that already timed the population; model
/// errors that give a mesh's index are given its file name instead.
pub(crate) fn run_timed(
    population: &Population,
    options: &ExperimentOptions,
    clock: Stopwatch,
) -> Result<ExperimentSummary, ExperimentError> {
    run_steps(population, options, clock).map_err(|e| match e {
        ExperimentError::Model(e) => name_meshes(e, population),
        other => other,
    })
}

/// A model error with the mesh it names by index named by its file, the
/// template by its file, and too few shape directions explained.
fn name_meshes(e: ModelError, population: &Population) -> ExperimentError {
    use lie_stats::StatsError;
    let too_few = |requested: usize, available: usize| {
        ExperimentError::Input(format!(
            "the training meshes span {available} shape directions, fewer than the {requested} the run asks for (Table 1's largest count and Figure 6's coefficients, at most one fewer than the training meshes){}",
            if available == 0 {
                ": they do not differ in shape (copies of one mesh, moved or turned?)"
            } else {
                ": some are copies of others, moved or turned (expected meshes that differ in shape)"
            }
        ))
    };
    let name = |mesh: usize| {
        population
            .names
            .get(mesh)
            .cloned()
            .unwrap_or_else(|| format!("mesh {mesh}"))
    };
    match e {
        ModelError::Deformation { mesh, source } => ExperimentError::Deformation {
            mesh: name(mesh),
            source,
        },
        ModelError::Source { mesh, source } => ExperimentError::Made {
            mesh: name(mesh),
            source,
        },
        ModelError::Mesh(e) => ExperimentError::Mesh(e),
        ModelError::Template(source) => ExperimentError::Template {
            template: population.template_name.clone(),
            source,
        },
        ModelError::LieStatistics(StatsError::TooManyComponents {
            requested,
            available,
        })
        | ModelError::EuclideanStatistics(StatsError::TooManyComponents {
            requested,
            available,
        }) => too_few(requested, available),
        other => ExperimentError::Model(other),
    }
}

fn run_steps(
    population: &Population,
    options: &ExperimentOptions,
    mut clock: Stopwatch,
) -> Result<ExperimentSummary, ExperimentError> {
    let meshes = &population.meshes;
    let template = &population.template;
    check_options(options, meshes.len())?;
    if population.names.len() != meshes.len() {
        return Err(ExperimentError::Option(format!(
            "{} names for {} meshes",
            population.names.len(),
            meshes.len()
        )));
    }
    let out = &options.out;
    std::fs::create_dir_all(out.join("meshes")).map_err(|e| MeshError::Io {
        path: out.clone(),
        source: e,
    })?;
    let (n_train, n_test) = split(meshes.len(), options.test_fraction);
    let max_components = options
        .components
        .iter()
        .copied()
        .max()
        .unwrap_or(1)
        .max(options.regression_components)
        .min(n_train - 1);
    let fit_route = match (meshes.is_held(), options.route) {
        (true, Route::Held | Route::Auto) => FitRoute::Held,
        _ => FitRoute::bounded(n_train, max_components, &SketchOptions::default()),
    };
    let ks: Vec<usize> = options
        .components
        .iter()
        .copied()
        .filter(|&k| k <= max_components)
        .collect();
    let limit = |len: usize| match options.table_bodies {
        0 => len,
        t => len.min(t),
    };
    let splits = [
        (0..limit(n_train)).collect::<Vec<_>>(),
        (n_train..n_train + limit(n_test)).collect::<Vec<_>>(),
    ];
    // The streamed route keeps what it can of the population from the
    // first making or reading (a held population is only borrowed).
    let kept = KeptMeshes::new(meshes, template, KEPT_MESH_BYTES)?;
    if kept.kept() > 0 {
        clock.lap("meshes kept in memory");
    }
    // Table 1's meshes, each split's a run of the population (made once).
    let table_meshes = [
        kept.get(0..splits[0].len())?,
        kept.get(n_train..n_train + splits[1].len())?,
    ];
    let table_mesh = |i: usize| match i.checked_sub(n_train) {
        Some(held_out) => &table_meshes[1][held_out],
        None => &table_meshes[0][i],
    };
    let mm = population.unit.millimetres_per_unit();
    let edges = population.template.edges();
    let mut variances: Vec<(Encoding, VarianceAccumulator)> = Vec::new();

    // 1-3. Per method: encode, fit, project, Table 1.
    let mut results: Vec<MethodResult> = Vec::new();
    for &encoding in &options.methods {
        let name = encoding.name();
        let encoder = MeshEncoder::new(&population.template, encoding)?;
        let mut variance = VARIANCE_ENCODINGS
            .contains(&encoding)
            .then(VarianceAccumulator::default);
        let model_options = ModelOptions {
            storage: options.storage,
            ..ModelOptions::new(encoding, ComponentCount::Count(max_components))
                .with_route(fit_route)
        };
        // The fit encodes the training meshes as it goes (never all held),
        // shows each batch to the variance, and returns the training
        // coefficients with the model.
        let progress = bar(1, &format!("encoding and fitting {name}"));
        // A mesh whose encoding overflows is named (the fit would only
        // say which sample failed, or nothing).
        let (mut seen, mut overflow) = (0, None);
        let training = Training {
            meshes: &kept,
            count: n_train,
        };
        let fitted =
            ShapeModel::fit_and_project_source(encoder, &training, &model_options, |batch| {
                if overflow.is_none() {
                    overflow = accumulate(&mut variance, batch, seen, population, encoding).err();
                }
                seen += batch.len();
            });
        if let Some(e) = overflow {
            return Err(e);
        }
        let (model, mut coefficients) = fitted?;
        progress.finish_and_clear();
        clock.lap(&format!("fit {name}"));
        let progress = bar(n_test, &format!("projecting on {name}"));
        for first in (n_train..meshes.len()).step_by(ENCODE_BATCH) {
            let chunk = kept.get(first..meshes.len().min(first + ENCODE_BATCH))?;
            let encoded = model.encoder().encode_from(&chunk, first)?;
            accumulate(&mut variance, &encoded, first, population, encoding)?;
            coefficients.extend(model.project_encoded(&encoded)?);
            progress.inc(chunk.len() as u64);
        }
        progress.finish_and_clear();
        clock.lap(&format!("project {name}"));
        if let Some(v) = variance {
            variances.push((encoding, v));
        }
        // Every cell (k, split) of a split in one synthesis, k by k (one
        // tangent buffer for all, and each block of lists uses about one
        // k's directions): list `j` of split `s` is mesh `lists[s][j].1`'s
        // first `ks[lists[s][j].0]` coefficients, reconstructed and measured
        // against the original (mean edge error in mm). Held-out meshes are
        // also checked for triangles that flip orientation (det Q <= 0 or a
        // reversed normal) from the same synthesized matrices; training
        // meshes need no matrices (a linear model then makes none).
        let lists: Vec<Vec<(usize, usize)>> = splits
            .iter()
            .map(|split| {
                (0..ks.len())
                    .flat_map(|c| split.iter().map(move |&i| (c, i)))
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
            let error = rms_edge_error_on(&edges, mesh, table_mesh(i))?;
            if !error.is_finite() {
                return Err(ExperimentError::NonFinite(format!(
                    "Table 1 (k = {}, {name}): the edge error of {}'s reconstruction leaves the floating-point range",
                    ks[c], population.names[i]
                )));
            }
            progress.inc(1);
            Ok(error)
        };
        let train_errors = model.synthesize_meshes_with(&prefixes(&lists[0]), |j, mesh| {
            Ok::<_, ExperimentError>((cell_error(lists[0][j], &mesh)?, (0, 0)))
        })?;
        let test_errors = model.synthesize_many_with(&prefixes(&lists[1]), |j, q, mesh| {
            let original = table_mesh(lists[1][j].1);
            let flips = super::orientation_flips(original, &mesh, Some(q))?;
            let error = cell_error(lists[1][j], &mesh)?;
            Ok::<_, ExperimentError>((error, (flips.flipped, flips.triangles)))
        })?;
        // Back in the order (k, split, mesh).
        let (n0, n1) = (splits[0].len(), splits[1].len());
        let per_list: Vec<(f64, Flips)> = (0..ks.len())
            .flat_map(|c| {
                let train = train_errors[c * n0..(c + 1) * n0].iter();
                train.chain(&test_errors[c * n1..(c + 1) * n1]).copied()
            })
            .collect();
        let mut rows = Vec::with_capacity(ks.len());
        let mut flips = Vec::with_capacity(ks.len());
        // Both splits hold at least one mesh (`check_options`).
        for cell in per_list.chunks((splits[0].len() + splits[1].len()).max(1)) {
            let (train, test) = cell.split_at(splits[0].len());
            let mean = |part: &[(f64, Flips)]| {
                part.iter().map(|m| m.0).sum::<f64>() / part.len() as f64 * mm
            };
            rows.push((mean(train), mean(test)));
            flips.push(test.iter().fold((0, 0), |(f, t), m| (f + m.1.0, t + m.1.1)));
        }
        progress.finish_and_clear();
        clock.lap(&format!("Table 1 {name}"));
        let eigen_share = model.eigenvalues().iter().take(10).sum::<f64>() / model.total_variance();
        results.push(MethodResult {
            encoding,
            coefficients,
            rows,
            flips,
            eigen_share,
            model: (encoding == Encoding::Lie).then_some(model),
        });
    }

    // The variance of the encodings the methods did not cover, alone.
    for encoding in VARIANCE_ENCODINGS {
        if variances.iter().any(|(e, _)| *e == encoding) {
            continue;
        }
        let encoder = MeshEncoder::new(&population.template, encoding)?;
        let mut variance = Some(VarianceAccumulator::default());
        let progress = bar(meshes.len(), &format!("variance of {}", encoding.name()));
        for first in (0..meshes.len()).step_by(ENCODE_BATCH) {
            let chunk = kept.get(first..meshes.len().min(first + ENCODE_BATCH))?;
            let encoded = encoder.encode_from(&chunk, first)?;
            accumulate(&mut variance, &encoded, first, population, encoding)?;
            progress.inc(chunk.len() as u64);
        }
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
    let variance = report::Variance {
        lie: variance_of(Encoding::LieMatrices),
        regularized: variance_of(Encoding::Regularized),
        sumner_popovic: variance_of(Encoding::SumnerPopovic),
    };
    let flips: Vec<(usize, Vec<Flips>)> = ks
        .iter()
        .enumerate()
        .map(|(row, &k)| (k, results.iter().map(|r| r.flips[row]).collect()))
        .collect();
    let table: Vec<(usize, Vec<(f64, f64)>)> = ks
        .iter()
        .enumerate()
        .map(|(row, &k)| (k, results.iter().map(|r| r.rows[row]).collect()))
        .collect();

    // 4. Figure 6: regression from coefficients to the targets.
    let regression_ks: Vec<usize> =
        (1..=options.regression_components.min(max_components)).collect();
    let regression = population
        .targets
        .as_ref()
        .map(|targets| regression_errors(targets, &results, &regression_ks, n_train))
        .transpose()?;
    clock.lap("Figure 6");

    // 5. Figure 4: the mean and +-sigmas along the first five Lie directions.
    let lie = results.iter().find_map(|r| r.model.as_ref());
    if let Some(lie) = lie {
        figure4(lie, options)?;
    }
    clock.lap("Figure 4");

    // 6. A geodesic between two held-out meshes, extrapolated both ways.
    let ts = [-0.5, 0.0, 0.25, 0.5, 0.75, 1.0, 1.5];
    let deformation = MeshEncoder::new(&population.template, Encoding::Lie)?;
    let reconstructor = match lie {
        Some(model) => model.reconstructor().clone(),
        None => Reconstructor::new(&population.template).map_err(ModelError::from)?,
    };
    let ends = kept.get(n_train..n_train + 2)?;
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
    clock.lap("geodesic path");

    // Plots.
    plot_table(&table, &results, out)?;
    if let Some(errors) = &regression {
        plot_regression(errors, &results, &regression_ks, population, out)?;
    }
    clock.lap("plots");

    let methods: Vec<Encoding> = results.iter().map(|r| r.encoding).collect();
    let peak = peak_memory_mb();
    let report = report::write(
        options,
        &report::ReportData {
            population,
            n_train,
            variance,
            methods: &methods,
            table: &table,
            flips: &flips,
            splits: (splits[0].len(), splits[1].len()),
            requested_components: &options.components,
            route: fit_route,
            kept_meshes: kept.kept(),
            max_components,
            regression: regression.as_deref(),
            regression_ks: &regression_ks,
            geodesic_ends: (&population.names[n_train], &population.names[n_train + 1]),
            figure4_directions: lie.map_or(0, |m| m.component_count().min(5)),
            timings: &clock.stages,
            peak,
            eigen_share: results.iter().map(|r| r.eigen_share).collect(),
        },
    )?;
    Ok(ExperimentSummary {
        variance_ratios: vec![
            (Encoding::Regularized, variance.regularized / variance.lie),
            (
                Encoding::SumnerPopovic,
                variance.sumner_popovic / variance.lie,
            ),
        ],
        methods,
        table,
        flips,
        report,
        timings: clock.stages,
        peak_memory_mb: peak,
    })
}

/// Checks encoded meshes (meshes `first..` of the population) for values out
/// of the floating-point range, and adds them to a variance, if one is kept
/// for their encoding.
///
/// # Errors
/// [`ExperimentError::NonFinite`] naming the mesh whose encoding (or whose
/// addition to the variance) overflows.
fn accumulate(
    variance: &mut Option<VarianceAccumulator>,
    samples: &EncodedMeshes,
    first: usize,
    population: &Population,
    encoding: Encoding,
) -> Result<(), ExperimentError> {
    let name = |i: usize| population.names.get(first + i).map_or("?", String::as_str);
    if let Some(i) = first_overflow(samples) {
        return Err(ExperimentError::NonFinite(overflow_message(
            name(i),
            encoding,
        )));
    }
    let EncodedMeshes::Euclidean(samples) = samples else {
        return Ok(());
    };
    for (i, x) in samples.iter().enumerate() {
        let name = name(i);
        if let Some(v) = variance {
            v.add(x.vector());
            if !v.total_variance().is_some_and(f64::is_finite) {
                return Err(ExperimentError::NonFinite(format!(
                    "the total variance of the {} matrices overflows at {name} (the meshes differ by more than the floating-point range allows)",
                    encoding.name()
                )));
            }
        }
    }
    Ok(())
}

/// The first of a batch of Euclidean encodings with a non-finite entry, or
/// whose squares overflow (the variance, the fit and the projections would
/// all be inf or NaN); `None` for Lie encodings (logarithms, in range).
pub(crate) fn first_overflow(samples: &EncodedMeshes) -> Option<usize> {
    match samples {
        EncodedMeshes::Euclidean(samples) => samples
            .iter()
            .position(|x| !x.vector().norm_squared().is_finite()),
        _ => None,
    }
}

/// What [`first_overflow`] found, for the mesh `name`.
pub(crate) fn overflow_message(name: &str, encoding: Encoding) -> String {
    format!(
        "{name}: its {} deformation matrices leave the floating-point range (their squares overflow; is the mesh vastly larger or smaller than the template?)",
        encoding.name()
    )
}

/// `errors[method][k - 1][target]`: the RMS error on the held-out meshes of a
/// linear fit (with intercept) on the training meshes' first `k` coefficients.
fn regression_errors(
    targets: &Targets,
    results: &[MethodResult],
    regression_ks: &[usize],
    n_train: usize,
) -> Result<Vec<Vec<Vec<f64>>>, ExperimentError> {
    let n = targets.values.len();
    results
        .iter()
        .map(|result| {
            let failed = |k: usize, t: usize| ExperimentError::Regression {
                target: targets.names[t].clone(),
                k,
                method: result.encoding.name(),
            };
            regression_ks
                .par_iter()
                .map(|&k| {
                    (0..targets.names.len())
                        .map(|t| {
                            let x: Vec<Vec<f64>> = (0..n_train)
                                .map(|i| result.coefficients[i][..k].to_vec())
                                .collect();
                            let y: Vec<f64> = (0..n_train).map(|i| targets.values[i][t]).collect();
                            let b = super::fit_linear(&x, &y).ok_or_else(|| failed(k, t))?;
                            let errors = (n_train..n)
                                .map(|i| {
                                    super::predict_linear(&b, &result.coefficients[i][..k])
                                        .map(|predicted| predicted - targets.values[i][t])
                                        .ok_or_else(|| failed(k, t))
                                })
                                .collect::<Result<Vec<f64>, _>>()?;
                            root_mean_square(&errors).ok_or_else(|| {
                                ExperimentError::NonFinite(format!(
                                    "Figure 6: the prediction error of `{}` from {k} coefficients of {} leaves the floating-point range",
                                    targets.names[t],
                                    result.encoding.name()
                                ))
                            })
                        })
                        .collect::<Result<Vec<f64>, ExperimentError>>()
                })
                .collect()
        })
        .collect()
}

/// `sqrt(mean(x^2))`, `None` for no `x` or when an `x` is out of range. The
/// sum of squares is taken as is (so the usual case keeps its bits) and,
/// only when it overflows, again scaled by the largest `|x|`.
fn root_mean_square(xs: &[f64]) -> Option<f64> {
    let n = xs.len() as f64;
    let plain = (xs.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
    if plain.is_finite() || xs.is_empty() {
        return (!xs.is_empty()).then_some(plain);
    }
    if xs.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let largest = xs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let squares: f64 = xs.iter().map(|x| (x / largest).powi(2)).sum();
    Some(largest * (squares / n).sqrt())
}

/// Figure 4: the mean and `+-sigmas` standard deviations along the first
/// five directions of the Lie model, as meshes and a sheet.
fn figure4(lie: &ShapeModel, options: &ExperimentOptions) -> Result<(), ExperimentError> {
    let out = &options.out;
    let sd = lie.standard_deviations();
    let mean_mesh = lie.mean_mesh()?;
    crate::io::write_obj(&out.join("meshes/mean.obj"), &mean_mesh)?;
    let mut rows = Vec::new();
    for d in 0..5.min(sd.len()) {
        let mut row = Vec::new();
        for sign in [-1.0, 1.0] {
            let mut a = vec![0.0; d + 1];
            a[d] = sign * options.sigmas * sd[d];
            let mesh = lie.synthesize(&a)?;
            let name = format!(
                "direction{}_{}{}sigma.obj",
                d + 1,
                if sign < 0.0 { "minus" } else { "plus" },
                options.sigmas
            );
            crate::io::write_obj(&out.join("meshes").join(name), &mesh)?;
            row.push(mesh);
        }
        row.insert(1, mean_mesh.clone());
        rows.push((format!("PGA {}", d + 1), row));
    }
    let labels = [
        format!("-{}sd", options.sigmas),
        "mean".to_string(),
        format!("+{}sd", options.sigmas),
    ];
    sheet(&rows, &labels, 150).save_png(&out.join("figure4_directions.png"))?;
    Ok(())
}

fn plot_table(
    table: &[(usize, Vec<(f64, f64)>)],
    results: &[MethodResult],
    out: &std::path::Path,
) -> Result<(), ExperimentError> {
    let panel = |split: usize, caption: &str| Panel {
        caption: caption.to_string(),
        series: results
            .iter()
            .enumerate()
            .map(|(m, r)| Series {
                name: r.encoding.name().to_string(),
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

fn plot_regression(
    errors: &[Vec<Vec<f64>>],
    results: &[MethodResult],
    regression_ks: &[usize],
    population: &Population,
    out: &std::path::Path,
) -> Result<(), ExperimentError> {
    let names = &population
        .targets
        .as_ref()
        .map_or(&[][..], |t| &t.names[..]);
    // The mean over the targets in millimetres when there are any, else all.
    let in_mm = names.iter().any(|n| n.ends_with("(mm)"));
    let shown: Vec<usize> = (0..names.len())
        .filter(|&t| !in_mm || names[t].ends_with("(mm)"))
        .collect();
    let series: Vec<Series> = results
        .iter()
        .enumerate()
        .map(|(m, r)| Series {
            name: r.encoding.name().to_string(),
            points: regression_ks
                .iter()
                .enumerate()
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
    .save_png(&out.join("figure6.png"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{Stopwatch, root_mean_square};

    #[test]
    fn the_root_mean_square_overflows_only_with_its_numbers() {
        assert_eq!(root_mean_square(&[3.0, 4.0]), Some(12.5f64.sqrt()));
        // 3e300^2 overflows; the scaled sum does not: sqrt(12.5) 1e300 to an ulp or two.
        let huge = root_mean_square(&[3e300, 4e300]).unwrap();
        assert!(
            (huge / (12.5f64.sqrt() * 1e300) - 1.0).abs() < 4.0 * f64::EPSILON,
            "{huge:e}"
        );
        assert_eq!(root_mean_square(&[1.0, f64::INFINITY]), None);
        assert_eq!(root_mean_square(&[f64::NAN]), None);
        assert_eq!(root_mean_square(&[]), None);
    }

    #[test]
    fn a_stage_lapped_in_parts_is_one_row_with_their_sum() {
        let mut clock = Stopwatch::new();
        clock.lap("a");
        std::thread::sleep(std::time::Duration::from_millis(20));
        clock.lap("b");
        let first_b = clock.stages[1].1;
        clock.lap("a");
        std::thread::sleep(std::time::Duration::from_millis(20));
        clock.lap("b");
        let names: Vec<&str> = clock.stages.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a", "b"]);
        // Each part of b slept 20 ms: the row holds both.
        assert!(first_b >= 0.02 && clock.stages[1].1 >= first_b + 0.02);
    }
}
