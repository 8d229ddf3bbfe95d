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
mod stages;
mod targets;
mod variance;

pub use meshes::PopulationMeshes;
pub(crate) use meshes::{KEPT_MESH_BYTES, KeptMeshes, Training};
pub(crate) use report::{ReportData, Variance, sections as report_sections, timings_section};
use stages::{Flips, MethodResult, Stage};
pub use targets::{Targets, parse_targets, read_targets, write_targets};
pub use variance::VarianceAccumulator;

use crate::app::error::ExperimentError;
use crate::app::plan::{ExperimentOptions, Plan};
use crate::{EncodedMeshes, Encoding, LengthUnit, Mesh, MeshError, ModelError, ShapeModel};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::PathBuf;
use std::time::Instant;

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

/// What the experiment's stages measured, for the report builder.
pub(crate) struct Measured {
    /// Per method, in the tables' order.
    pub(crate) results: Vec<MethodResult>,
    /// The methods of the tables' columns, in order.
    pub(crate) methods: Vec<Encoding>,
    /// Table 1: per component count, the mean edge RMS (mm) per method,
    /// training then held out.
    pub(crate) table: Vec<(usize, Vec<(f64, f64)>)>,
    /// Per component count and method, the held-out flips.
    pub(crate) flips: Vec<(usize, Vec<Flips>)>,
    /// The three encodings' total variances.
    pub(crate) variance: Variance,
    /// Figure 6's errors, `[method][k - 1][target]`, with targets.
    pub(crate) regression: Option<Vec<Vec<Vec<f64>>>>,
    /// Meshes the streamed route kept in memory from their first making.
    pub(crate) kept_meshes: usize,
}

impl Measured {
    /// The methods' results gathered into the tables, by Table 1's counts
    /// (`ks`), once.
    fn new(
        results: Vec<MethodResult>,
        ks: &[usize],
        variance: Variance,
        regression: Option<Vec<Vec<Vec<f64>>>>,
        kept_meshes: usize,
    ) -> Measured {
        let table = by_count(&results, ks, |r| &r.rows);
        let flips = by_count(&results, ks, |r| &r.flips);
        Measured {
            methods: results.iter().map(|r| r.encoding).collect(),
            table,
            flips,
            results,
            variance,
            regression,
            kept_meshes,
        }
    }

    /// The Lie model, if PGA (Lie) is among the methods.
    pub(crate) fn lie(&self) -> Option<&ShapeModel> {
        self.results.iter().find_map(|r| r.model.as_ref())
    }

    /// The headline numbers, with the report's path and the run's timings.
    pub(crate) fn summary(
        &self,
        report: PathBuf,
        timings: Vec<(String, f64)>,
        peak_memory_mb: Option<f64>,
    ) -> ExperimentSummary {
        let v = self.variance;
        ExperimentSummary {
            variance_ratios: vec![
                (Encoding::Regularized, v.regularized / v.lie),
                (Encoding::SumnerPopovic, v.sumner_popovic / v.lie),
            ],
            methods: self.methods.clone(),
            table: self.table.clone(),
            flips: self.flips.clone(),
            report,
            timings,
            peak_memory_mb,
        }
    }
}

/// Per Table 1 count `ks[row]`, every method's `row`-th cell of `cells`.
fn by_count<T: Copy>(
    results: &[MethodResult],
    ks: &[usize],
    cells: impl Fn(&MethodResult) -> &[T],
) -> Vec<(usize, Vec<T>)> {
    (ks.iter().enumerate())
        .map(|(row, &k)| (k, results.iter().map(|r| cells(r)[row]).collect()))
        .collect()
}

/// Runs the experiment's stages on a population by `plan`, writing their
/// meshes and pictures into the plan's output folder (the report is the
/// report builder's); model errors that give a mesh's index are given its
/// file name instead.
///
/// # Errors
/// [`ExperimentError`] naming the step and the input that failed.
pub(crate) fn measure(
    population: &Population,
    plan: &Plan,
    clock: &mut Stopwatch,
) -> Result<Measured, ExperimentError> {
    measure_stages(population, plan, clock).map_err(|e| match e {
        ExperimentError::Model(e) => name_meshes(e, population),
        other => other,
    })
}

/// A model error with the mesh it names by index named by its file, the
/// template by its file, and too few shape directions explained.
pub(crate) fn name_meshes(e: ModelError, population: &Population) -> ExperimentError {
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

/// The stages in order: per method (fit, project, Table 1), the remaining
/// variances, Figure 6, Figure 4, the geodesic, the plots.
fn measure_stages(
    population: &Population,
    plan: &Plan,
    clock: &mut Stopwatch,
) -> Result<Measured, ExperimentError> {
    if population.names.len() != population.meshes.len() || plan.meshes != population.meshes.len() {
        return Err(ExperimentError::Option(format!(
            "{} names for {} meshes (a plan of {})",
            population.names.len(),
            population.meshes.len(),
            plan.meshes
        )));
    }
    let out = &plan.options.out;
    std::fs::create_dir_all(out.join("meshes")).map_err(|e| MeshError::Io {
        path: out.clone(),
        source: e,
    })?;
    // The streamed route keeps what it can of the population from the
    // first making or reading (a held population is only borrowed).
    let kept = KeptMeshes::new(&population.meshes, &population.template, KEPT_MESH_BYTES)?;
    if kept.kept() > 0 {
        clock.lap("meshes kept in memory");
    }
    let stage = Stage {
        population,
        plan,
        kept: &kept,
        table_meshes: [
            kept.get(plan.table_bodies[0].clone())?,
            kept.get(plan.table_bodies[1].clone())?,
        ],
    };
    let mut variances: Vec<(Encoding, VarianceAccumulator)> = Vec::new();
    let results = (plan.options.methods.iter())
        .map(|&encoding| stages::measure_method(&stage, encoding, &mut variances, clock))
        .collect::<Result<Vec<_>, _>>()?;
    let variance = stages::remaining_variances(&stage, variances, clock)?;
    let regression = (population.targets.as_ref())
        .map(|targets| regression_errors(targets, &results, plan))
        .transpose()?;
    clock.lap("Figure 6");
    let ks = &plan.table_components;
    let measured = Measured::new(results, ks, variance, regression, kept.kept());
    if let Some(lie) = measured.lie() {
        stages::figure4(lie, plan)?;
    }
    clock.lap("Figure 4");
    stages::geodesic(&stage, measured.lie())?;
    clock.lap("geodesic path");
    let methods = &measured.methods;
    stages::plot_table(&measured.table, methods, out)?;
    if let (Some(errors), Some(targets)) = (&measured.regression, &population.targets) {
        stages::plot_regression(errors, methods, plan, &targets.names)?;
    }
    clock.lap("plots");
    Ok(measured)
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
    plan: &Plan,
) -> Result<Vec<Vec<Vec<f64>>>, ExperimentError> {
    let (n, n_train) = (targets.values.len(), plan.split.train);
    let regression_ks = &plan.regression_components;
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
