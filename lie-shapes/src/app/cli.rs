//! The `lie-bodies` program: its options, checked before any work, and its
//! subcommands. Outputs are all or nothing (see [`super::output`]): an existing
//! output is replaced only with `--force`, and only when the run succeeded.

use super::experiment::{self, ExperimentOptions, ExperimentSummary, Population};
use super::limits::{fits_in_memory, fits_on_disk, times};
use super::makehuman::{
    Assets, BodyParameters, Rig, read_parameters, sample_parameters, sample_poses,
};
use super::output::{StagedFolder, check_output_file, refuse_overwriting_inputs};
use super::pose_sweep::{SWEEP_SPREADS, pose_spread_sweep};
use super::reproduce::{ReproduceOptions, reproduce, write_population, write_posed_population};
use crate::{
    DeformationTemplate, Encoding, GeodesicPath, LengthUnit, Mesh, MeshError, ModelError,
    Reconstructor, ShapeModel, geodesic_distance, io,
};
use clap::{Parser, Subcommand};
use lie_stats::{ComponentCount, TangentStorage};
use std::ffi::OsString;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The most meshes `interpolate` writes: a path is for looking at, and more
/// steps than this is a mistyped command line, not a wish for that many files.
pub const MAX_STEPS: usize = 10_000;

/// Bodies made at once by `population` before they are
/// written (memory stays bounded however many are asked for).
pub(crate) const CHUNK: usize = 16;

#[derive(Parser)]
#[command(
    name = "lie-bodies",
    version,
    about = "Lie Bodies: manifold statistics of 3D body shape",
    after_help = "Outputs are all or nothing: a run writes into a hidden folder (or file) beside its output and \
                  moves it into place only when everything succeeded. An existing output file or non-empty output \
                  folder is refused unless --force is given; with --force it is replaced whole, and only by a run \
                  that succeeded. An output that is (or holds) one of the inputs is always refused."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// An encoding named on the command line (`Encoding::key`).
fn parse_encoding(key: &str) -> Result<Encoding, String> {
    Encoding::from_key(key).ok_or_else(|| {
        let keys: Vec<&str> = Encoding::ALL.iter().map(|e| e.key()).collect();
        format!("unknown encoding `{key}` (one of: {})", keys.join(", "))
    })
}

/// A length unit named on the command line.
fn parse_unit(name: &str) -> Result<LengthUnit, String> {
    LengthUnit::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = LengthUnit::ALL.iter().map(|u| u.name()).collect();
        format!("unknown unit `{name}` (one of: {})", names.join(", "))
    })
}

fn parse_storage(name: &str) -> Result<TangentStorage, String> {
    match name {
        "f64" => Ok(TangentStorage::F64),
        "f32" => Ok(TangentStorage::F32),
        _ => Err(format!(
            "unknown tangent storage `{name}` (one of: f64, f32)"
        )),
    }
}

/// The options of the experiment, shared by `reproduce` and `experiment`
/// (defaults from `ExperimentOptions::default()`).
#[derive(clap::Args)]
struct ExperimentArgs {
    /// The output folder [default: lie-bodies-out].
    #[arg(long)]
    out: Option<PathBuf>,
    /// The share of meshes held out from fitting, in (0, 1).
    #[arg(long, default_value_t = ExperimentOptions::default().test_fraction, value_parser = open_unit_interval)]
    test_fraction: f64,
    /// Table 1's component counts, comma-separated (each at least 1).
    #[arg(long, value_delimiter = ',', default_values_t = ExperimentOptions::default().components, value_parser = whole_number(1, usize::MAX))]
    components: Vec<usize>,
    /// Meshes per split on which Table 1 is measured (0: all).
    #[arg(long, default_value_t = ExperimentOptions::default().table_bodies, value_parser = whole_number(0, usize::MAX))]
    table_bodies: usize,
    /// The compared methods, comma-separated (lie, sumner-popovic, regularized, lie-matrices).
    #[arg(long, value_delimiter = ',', value_parser = parse_encoding,
          default_value = "regularized,sumner-popovic,lie-matrices,lie")]
    methods: Vec<Encoding>,
    /// How the fits store the samples' tangent data: f64, or f32 (half the fits' memory).
    #[arg(long, value_parser = parse_storage, default_value = "f64")]
    tangent_storage: TangentStorage,
    /// Replace a non-empty output folder (whole, when the run succeeds).
    #[arg(long)]
    force: bool,
}

impl ExperimentArgs {
    fn options(&self, command_line: &str) -> ExperimentOptions {
        let defaults = ExperimentOptions::default();
        ExperimentOptions {
            out: self.out.clone().unwrap_or(defaults.out.clone()),
            test_fraction: self.test_fraction,
            components: self.components.clone(),
            table_bodies: self.table_bodies,
            methods: self.methods.clone(),
            storage: self.tangent_storage,
            command: command_line.to_string(),
            ..defaults
        }
    }
}

#[derive(Subcommand)]
enum Command {
    /// The paper's Section 4 on a MakeHuman population, with a report.
    #[command(allow_negative_numbers = true)]
    Reproduce {
        /// The MakeHuman/MPFB2 asset folder (default: $LIE_SHAPES_DATA, then ../shared/data/makehuman, then .cache/makehuman-assets).
        #[arg(long)]
        data: Option<PathBuf>,
        /// The number of bodies.
        #[arg(long, default_value_t = ReproduceOptions::default().bodies, value_parser = whole_number(1, usize::MAX))]
        bodies: usize,
        /// The population's seed.
        #[arg(long, default_value_t = ReproduceOptions::default().seed)]
        seed: u64,
        /// Poses each body with the default MPFB2 rig in a random anatomical pose (and adds the halfway comparison and pose and shape factored by group composition).
        #[arg(long)]
        posed: bool,
        /// How far the poses go: 0 the rest pose, 1 the full ranges of motion.
        #[arg(long, default_value_t = 0.5, requires = "posed", value_parser = fraction_closed)]
        pose_spread: f64,
        /// Runs the experiment at the spreads 0, 0.25, 0.5 and 1 (into OUT/spread-S/), with sweep.md and sweep.png.
        #[arg(long, requires = "posed", conflicts_with = "pose_spread")]
        pose_sweep: bool,
        #[command(flatten)]
        experiment: ExperimentArgs,
    },
    /// The paper's Section 4 on a folder of registered .obj/.ply meshes (e.g. what `population` writes), with a report.
    #[command(allow_negative_numbers = true)]
    Experiment {
        /// The folder of meshes of one topology.
        dir: PathBuf,
        /// The template (default: the one mesh in DIR/template/, else DIR's first mesh).
        #[arg(long)]
        template: Option<PathBuf>,
        /// A table of quantities to predict (Figure 6): header `file,NAME,...`, one row per mesh file.
        #[arg(long)]
        targets: Option<PathBuf>,
        /// The meshes' length unit (default: the one in DIR/unit.txt, else metre).
        #[arg(long, value_parser = parse_unit)]
        unit: Option<LengthUnit>,
        #[command(flatten)]
        experiment: ExperimentArgs,
    },
    /// Fits a shape model to a directory of registered meshes (the first, or --template, is the template).
    #[command(allow_negative_numbers = true)]
    Fit {
        /// The directory of .obj/.ply meshes.
        dir: PathBuf,
        /// The number of principal directions (at least 1).
        #[arg(long, value_parser = whole_number(1, usize::MAX))]
        components: usize,
        /// The output model file.
        #[arg(short, long)]
        output: PathBuf,
        /// The encoding (lie, sumner-popovic, regularized, lie-matrices).
        #[arg(long, value_parser = parse_encoding, default_value = "lie")]
        encoding: Encoding,
        /// A template mesh other than the directory's first.
        #[arg(long)]
        template: Option<PathBuf>,
        /// Replace an existing output file.
        #[arg(long)]
        force: bool,
    },
    /// Prints meshes' coefficients under a model.
    Project {
        /// The model file.
        #[arg(long)]
        model: PathBuf,
        /// The meshes (at least one).
        #[arg(required = true)]
        meshes: Vec<PathBuf>,
    },
    /// Writes the mesh of given coefficients.
    Synthesize {
        /// The model file.
        #[arg(long)]
        model: PathBuf,
        /// Comma-separated coefficients, negative ones too (`-1.5,0.2`); empty: the mean.
        #[arg(long, default_value = "", allow_hyphen_values = true)]
        coefficients: String,
        /// The output mesh (.obj or .ply).
        #[arg(short, long)]
        output: PathBuf,
        /// Replace an existing output file.
        #[arg(long)]
        force: bool,
    },
    /// Prints the geodesic distance between two meshes (in GT^N, from the template).
    Distance {
        /// The first mesh.
        a: PathBuf,
        /// The second mesh.
        b: PathBuf,
        /// The template (default: the first mesh).
        #[arg(long)]
        template: Option<PathBuf>,
    },
    /// Writes the geodesic interpolation between two meshes, one mesh at a time.
    #[command(allow_negative_numbers = true)]
    Interpolate {
        /// The first mesh.
        a: PathBuf,
        /// The second mesh.
        b: PathBuf,
        /// The number of meshes from a (t = 0) to b (t = 1), 2 to 10000.
        #[arg(long, default_value_t = 5, value_parser = whole_number(2, MAX_STEPS))]
        steps: usize,
        /// How far to extrapolate beyond both ends (t from -e to 1 + e), >= 0.
        #[arg(long, default_value_t = 0.0, value_parser = non_negative_finite)]
        extrapolate: f64,
        /// The output folder.
        #[arg(short, long, default_value = "interpolation")]
        output: PathBuf,
        /// The template (default: the first mesh).
        #[arg(long)]
        template: Option<PathBuf>,
        /// Replace a non-empty output folder (whole, when the run succeeds).
        #[arg(long)]
        force: bool,
    },
    /// Writes a MakeHuman population: the bodies, parameters.csv, targets.csv, unit.txt and template/base.obj (posed: and poses.csv).
    #[command(allow_negative_numbers = true)]
    Population {
        /// Poses each body with the default MPFB2 rig in a random anatomical pose.
        #[arg(long)]
        posed: bool,
        /// How far the poses go: 0 the rest pose, 1 the full ranges of motion.
        #[arg(long, default_value_t = 0.5, requires = "posed", value_parser = fraction_closed)]
        pose_spread: f64,
        /// The number of bodies, at least 1 (of a random population; or give --parameters).
        #[arg(
            long,
            required_unless_present = "parameters",
            conflicts_with = "parameters",
            value_parser = whole_number(1, usize::MAX)
        )]
        n: Option<usize>,
        /// Rebuild the bodies of a parameter table (as `population` and the reference data write them).
        #[arg(long)]
        parameters: Option<PathBuf>,
        /// The seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The output folder.
        #[arg(short, long)]
        output: PathBuf,
        /// The asset folder (as for reproduce).
        #[arg(long)]
        data: Option<PathBuf>,
        /// Replace a non-empty output folder (whole, when the run succeeds).
        #[arg(long)]
        force: bool,
    },
}

/// A parser of whole numbers in `min..=max` whose message says what was expected.
fn whole_number(min: usize, max: usize) -> impl Fn(&str) -> Result<usize, String> + Clone {
    move |text| {
        let expected = if max == usize::MAX {
            format!("a whole number >= {min}")
        } else {
            format!("a whole number from {min} to {max}")
        };
        match text.trim().parse::<usize>() {
            Ok(n) if (min..=max).contains(&n) => Ok(n),
            _ => Err(format!("expected {expected}, found '{text}'")),
        }
    }
}

fn open_unit_interval(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x > 0.0 && x < 1.0 => Ok(x),
        _ => Err(format!(
            "expected a number strictly between 0 and 1, found '{text}'"
        )),
    }
}

/// A pose spread: a number from 0 (the rest pose) to 1 (the full ranges).
fn fraction_closed(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if (0.0..=1.0).contains(&x) => Ok(x),
        _ => Err(format!("expected a number from 0 to 1, found '{text}'")),
    }
}

fn non_negative_finite(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("expected a finite number >= 0, found '{text}'")),
    }
}

/// Comma-separated numbers: the empty text is none, an empty item is refused.
///
/// # Errors
/// A message naming the item (by position when it is empty).
///
/// # Example
///
/// ```
/// use lie_shapes::app::cli::parse_number_list;
/// assert_eq!(parse_number_list("1, -2.5,3e-1").unwrap(), vec![1.0, -2.5, 0.3]);
/// assert_eq!(parse_number_list("").unwrap(), Vec::<f64>::new());
/// assert!(parse_number_list("1,,2").unwrap_err().contains("item 2 is empty"));
/// assert!(parse_number_list("1,x").unwrap_err().contains("'x' is not a number"));
/// ```
pub fn parse_number_list(text: &str) -> Result<Vec<f64>, String> {
    if text.trim().is_empty() {
        return Ok(Vec::new());
    }
    text.split(',')
        .enumerate()
        .map(|(i, item)| {
            let item = item.trim();
            if item.is_empty() {
                return Err(format!(
                    "'{text}': item {} is empty (expected comma-separated numbers)",
                    i + 1
                ));
            }
            item.parse::<f64>()
                .map_err(|_| format!("'{item}' is not a number"))
        })
        .collect()
}

/// Why the program stopped.
#[derive(Debug)]
pub enum CliError {
    /// The command line does not parse (or asked for help or the version,
    /// which clap prints).
    Usage(clap::Error),
    /// A run failed; the message says what and where.
    Failed(String),
}

impl From<String> for CliError {
    fn from(message: String) -> Self {
        CliError::Failed(message)
    }
}

/// Runs `lie-bodies` on a command line (`args[0]` is the program's name),
/// printing results to `out`.
///
/// # Errors
/// [`CliError::Usage`] for a command line that does not parse (clap's
/// message), [`CliError::Failed`] for a run that failed; no output is then
/// left changed.
///
/// # Example
///
/// ```
/// use lie_shapes::app::cli::{CliError, run};
/// let mut out = Vec::new();
/// let refused = run(["lie-bodies", "fit", "meshes", "--components", "0", "-o", "m.lsm"], &mut out);
/// assert!(matches!(refused, Err(CliError::Usage(_))));
/// let missing = run(["lie-bodies", "distance", "/nonexistent/a.obj", "b.obj"], &mut out);
/// assert!(matches!(missing, Err(CliError::Failed(m)) if m.contains("/nonexistent/a.obj")));
/// ```
pub fn run<I, T>(args: I, out: &mut dyn Write) -> Result<(), CliError>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    // The program parallelizes over meshes and triangles on rayon's pool;
    // faer's own parallel kernels (products, sparse solves) spin-wait in
    // their worker threads, which starves that pool (a mesh's logs ran 15x
    // slower after one parallel product): faer runs on one thread here.
    faer::set_global_parallelism(faer::Par::Seq);
    let args: Vec<OsString> = args.into_iter().map(Into::into).collect();
    let cli = Cli::try_parse_from(&args).map_err(CliError::Usage)?;
    let command_line = args
        .iter()
        .map(|a| a.to_string_lossy())
        .collect::<Vec<_>>()
        .join(" ");
    let mut printed = String::new();
    execute(cli.command, &command_line, &mut printed)?;
    out.write_all(printed.as_bytes())
        .map_err(|e| CliError::Failed(format!("standard output: {e}")))
}

fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn find_assets(explicit: Option<PathBuf>) -> Result<PathBuf, String> {
    super::data::makehuman_assets(explicit.as_deref())
}

/// A mesh file's extension must be one the writers know.
fn mesh_output_format(path: &Path) -> Result<(), String> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
    {
        Some(e) if e == "obj" || e == "ply" => Ok(()),
        _ => Err(format!(
            "{}: unknown mesh format (expected a name ending in .obj or .ply)",
            path.display()
        )),
    }
}

/// A template read from `path` and prepared for encoding, its errors naming the file.
fn prepare_template(mesh: &Mesh, path: &Path) -> Result<DeformationTemplate, String> {
    DeformationTemplate::new(mesh).map_err(|e| format!("template {}: {e}", path.display()))
}

/// Refuses a mesh whose topology differs from the template's, naming both files.
fn same_topology(
    template: &Mesh,
    template_path: &Path,
    mesh: &Mesh,
    path: &Path,
) -> Result<(), String> {
    match template.topology_difference(mesh) {
        None => Ok(()),
        Some(reason) => Err(MeshError::TopologyMismatch {
            path: path.to_path_buf(),
            template: template_path.to_path_buf(),
            reason,
        }
        .to_string()),
    }
}

/// A model error with its mesh index replaced by the file it came from
/// (`files[i]` for mesh `i`; any other index is the template's).
fn name_files(e: ModelError, files: &[&Path], template: &Path) -> String {
    match e {
        ModelError::Deformation { mesh, source } => {
            let file = files.get(mesh).copied().unwrap_or(template);
            format!("{}: {source}", file.display())
        }
        ModelError::Encode(source) if files.len() == 1 => {
            format!("{}: {source}", files[0].display())
        }
        ModelError::Template(source) => format!("template {}: {source}", template.display()),
        other => other.to_string(),
    }
}

/// Two meshes, the template (the first unless given) and its prepared
/// encoder, with every topology checked against the template.
struct Pair {
    a: Mesh,
    b: Mesh,
    template: Mesh,
    template_path: PathBuf,
    prepared: DeformationTemplate,
}

fn read_pair(a: &Path, b: &Path, template: Option<&Path>) -> Result<Pair, String> {
    let (ma, mb) = (
        io::read_mesh(a).map_err(text)?,
        io::read_mesh(b).map_err(text)?,
    );
    let template_path = template.unwrap_or(a).to_path_buf();
    let t = match template {
        Some(path) => io::read_mesh(path).map_err(text)?,
        None => ma.clone(),
    };
    same_topology(&t, &template_path, &ma, a)?;
    same_topology(&t, &template_path, &mb, b)?;
    let prepared = prepare_template(&t, &template_path)?;
    Ok(Pair {
        a: ma,
        b: mb,
        template: t,
        template_path,
        prepared,
    })
}

/// Runs an experiment into a staged output folder, moved into place only when
/// it succeeded; prints its headline numbers.
fn staged_experiment(
    mut options: ExperimentOptions,
    force: bool,
    inputs: &[&Path],
    out: &mut String,
    run: impl FnOnce(&ExperimentOptions) -> Result<ExperimentSummary, String>,
) -> Result<(), String> {
    refuse_overwriting_inputs(&options.out, inputs)?;
    let staged = StagedFolder::new(&options.out, force)?;
    options.out = staged.path().to_path_buf();
    let summary = run(&options).map_err(|e| staged.name_target(e))?;
    let target = staged.commit()?;
    print_summary(&summary, &target.join("report.md"), out);
    Ok(())
}

/// The headline numbers of an experiment.
fn print_summary(summary: &ExperimentSummary, report: &Path, out: &mut String) {
    use std::fmt::Write as _;
    for (encoding, ratio) in &summary.variance_ratios {
        let _ = writeln!(
            out,
            "variance ratio ({} / Lie matrices): {ratio:.3}",
            encoding.name()
        );
    }
    for (k, row) in &summary.table {
        let cells: Vec<String> = summary
            .methods
            .iter()
            .zip(row)
            .map(|(m, (a, b))| format!("{} {a:.2}/{b:.2}", m.name()))
            .collect();
        let _ = writeln!(
            out,
            "k = {k:3}: edge RMS mm (train/held out) {}",
            cells.join(" | ")
        );
    }
    let total: f64 = summary.timings.iter().map(|t| t.1).sum();
    let _ = writeln!(
        out,
        "total {total:.1} s, peak memory {} MB",
        summary
            .peak_memory_mb
            .map_or("?".into(), |m| format!("{m:.0}"))
    );
    let _ = writeln!(out, "report: {}", report.display());
}

fn execute(command: Command, command_line: &str, out: &mut String) -> Result<(), String> {
    use std::fmt::Write as _;
    match command {
        Command::Reproduce {
            data,
            bodies,
            seed,
            posed,
            pose_spread,
            pose_sweep,
            experiment: args,
        } => {
            let experiment_options = args.options(command_line);
            experiment::check_options(&experiment_options, bodies).map_err(text)?;
            let data = find_assets(data)?;
            let options = ReproduceOptions {
                data: data.clone(),
                bodies,
                seed,
                experiment: experiment_options.clone(),
                pose_spread: posed.then_some(pose_spread),
            };
            if pose_sweep {
                refuse_overwriting_inputs(&experiment_options.out, &[&data])?;
                let staged = StagedFolder::new(&experiment_options.out, args.force)?;
                let mut staged_options = options.clone();
                staged_options.experiment.out = staged.path().to_path_buf();
                let (runs, _) = pose_spread_sweep(&staged_options, &SWEEP_SPREADS)
                    .map_err(|e| staged.name_target(text(e)))?;
                let target = staged.commit()?;
                for (spread, summary) in &runs {
                    let _ = writeln!(out, "spread {spread}:");
                    let folder = target.join(format!("spread-{spread}"));
                    print_summary(summary, &folder.join("report.md"), out);
                }
                let _ = writeln!(out, "sweep: {}", target.join("sweep.md").display());
                return Ok(());
            }
            staged_experiment(experiment_options, args.force, &[&data], out, |staged| {
                let options = ReproduceOptions {
                    experiment: staged.clone(),
                    ..options
                };
                reproduce(&options).map_err(text)
            })?;
        }
        Command::Experiment {
            dir,
            template,
            targets,
            unit,
            experiment: args,
        } => {
            let options = args.options(command_line);
            let mut inputs: Vec<&Path> = vec![&dir];
            inputs.extend(template.as_deref());
            inputs.extend(targets.as_deref());
            refuse_overwriting_inputs(&options.out, &inputs)?;
            let population =
                Population::from_directory(&dir, template.as_deref(), targets.as_deref(), unit)
                    .map_err(text)?;
            experiment::check_options(&options, population.meshes.len())
                .map_err(|e| format!("{}: {e}", dir.display()))?;
            staged_experiment(options, args.force, &inputs, out, |staged| {
                experiment::run(&population, staged).map_err(text)
            })?;
        }
        Command::Fit {
            dir,
            components,
            output,
            encoding,
            template,
            force,
        } => {
            let set = io::read_registered(&dir).map_err(text)?;
            let template_path = template.clone().unwrap_or_else(|| set.paths[0].clone());
            let mut inputs: Vec<&Path> = set.paths.iter().map(PathBuf::as_path).collect();
            inputs.push(&template_path);
            refuse_overwriting_inputs(&output, &inputs)?;
            check_output_file(&output, force)?;
            let template_mesh = match &template {
                Some(t) => {
                    let mesh = io::read_mesh(t).map_err(text)?;
                    for (m, path) in set.meshes.iter().zip(&set.paths) {
                        same_topology(&mesh, t, m, path)?;
                    }
                    mesh
                }
                None => set.meshes[0].clone(),
            };
            prepare_template(&template_mesh, &template_path)?;
            if set.meshes.len() < 2 {
                return Err(format!(
                    "{}: {} mesh, a model needs at least 2",
                    dir.display(),
                    set.meshes.len()
                ));
            }
            let model = ShapeModel::fit(
                &template_mesh,
                &set.meshes,
                encoding,
                ComponentCount::Count(components),
            )
            .map_err(|e| match e {
                e if e.is_statistics() => format!(
                    "--components {components} on {} meshes: {e}",
                    set.meshes.len()
                ),
                other => name_files(other, &inputs, &template_path),
            })?;
            model.save(&output).map_err(text)?;
            let _ = writeln!(
                out,
                "fitted {} on {} meshes, {} components: {}",
                model.encoding().name(),
                set.meshes.len(),
                model.component_count(),
                output.display()
            );
        }
        Command::Project { model, meshes } => {
            let model_path = model;
            let model = ShapeModel::load(&model_path).map_err(text)?;
            for path in meshes {
                let mesh = io::read_mesh(&path).map_err(text)?;
                same_topology(model.template(), &model_path, &mesh, &path)?;
                let c = model
                    .project(&mesh)
                    .map_err(|e| name_files(e, &[&path], &model_path))?;
                let shown: Vec<String> = c.iter().map(|x| format!("{x:.6}")).collect();
                let _ = writeln!(out, "{}: {}", path.display(), shown.join(","));
            }
        }
        Command::Synthesize {
            model,
            coefficients,
            output,
            force,
        } => {
            let a = parse_number_list(&coefficients).map_err(|e| format!("--coefficients {e}"))?;
            mesh_output_format(&output)?;
            refuse_overwriting_inputs(&output, &[&model])?;
            check_output_file(&output, force)?;
            let loaded = ShapeModel::load(&model).map_err(text)?;
            if a.len() > loaded.component_count() {
                return Err(format!(
                    "--coefficients: {} given, the model {} has {} components (expected at most that many)",
                    a.len(),
                    model.display(),
                    loaded.component_count()
                ));
            }
            let mesh = loaded
                .synthesize(&a)
                .map_err(|e| format!("--coefficients '{coefficients}': {e}"))?;
            io::write_mesh(&output, &mesh).map_err(text)?;
            let _ = writeln!(out, "{}", output.display());
        }
        Command::Distance { a, b, template } => {
            let pair = read_pair(&a, &b, template.as_deref())?;
            let d = geodesic_distance(&pair.prepared, &pair.a, &pair.b)
                .map_err(|e| name_files(e, &[&a, &b], &pair.template_path))?;
            let _ = writeln!(out, "{d}");
        }
        Command::Interpolate {
            a,
            b,
            steps,
            extrapolate,
            output,
            template,
            force,
        } => {
            let mut inputs: Vec<&Path> = vec![&a, &b];
            inputs.extend(template.as_deref());
            refuse_overwriting_inputs(&output, &inputs)?;
            let staged = StagedFolder::new(&output, force)?;
            let pair = read_pair(&a, &b, template.as_deref())?;
            let file_bytes = io::obj_text(&pair.a).len();
            fits_on_disk(
                &format!("{steps} meshes of about {file_bytes} bytes"),
                times(steps, file_bytes),
                &output,
            )?;
            let solver = Reconstructor::new(&pair.template)
                .map_err(|e| format!("template {}: {e}", pair.template_path.display()))?;
            // t from -e to 1 + e, as a blend of the ends so that no
            // intermediate (1 + 2e) overflows for huge e.
            let ts: Vec<f64> = (0..steps)
                .map(|i| {
                    let s = i as f64 / (steps - 1) as f64;
                    (1.0 - s) * -extrapolate + s * (1.0 + extrapolate)
                })
                .collect();
            let path = GeodesicPath::new(&pair.prepared, &pair.a, &pair.b)
                .map_err(|e| name_files(e, &[&a, &b], &pair.template_path))?;
            // One mesh at a time: made, written, dropped.
            for (i, &t) in ts.iter().enumerate() {
                let mesh = path.mesh_at(t, &solver).map_err(|e| {
                    if e.is_statistics() || matches!(e, ModelError::Decode(_)) {
                        // A t so far out that the path leaves the floating-point range.
                        format!(
                            "--extrapolate {extrapolate:e}: the geodesic has no valid point at t = {t:e} (it leaves the floating-point range); expected a smaller --extrapolate"
                        )
                    } else {
                        name_files(e, &[&a, &b], &pair.template_path)
                    }
                })?;
                let file = staged.path().join(format!("step{i:05}_t{t:+.3}.obj"));
                io::write_mesh(&file, &mesh).map_err(|e| staged.name_target(e))?;
            }
            let target = staged.commit()?;
            let _ = writeln!(out, "{steps} meshes in {}", target.display());
        }
        Command::Population {
            posed,
            pose_spread,
            n,
            parameters,
            seed,
            output,
            data,
            force,
        } => {
            let data = find_assets(data)?;
            let mut inputs: Vec<&Path> = vec![&data];
            inputs.extend(parameters.as_deref());
            refuse_overwriting_inputs(&output, &inputs)?;
            let staged = StagedFolder::new(&output, force)?;
            let assets = Assets::load(&data).map_err(text)?;
            let names = assets.measure_names();
            let given = parameters
                .map(|path| read_parameters(&path).map_err(text))
                .transpose()?;
            let count = given.as_ref().map_or(n.unwrap_or(0), Vec::len);
            if count == 0 {
                return Err("no bodies to write (expected --n of at least 1, or a parameter table with rows)".into());
            }
            let row_bytes = std::mem::size_of::<BodyParameters>()
                + names
                    .iter()
                    .map(|m| m.len() + std::mem::size_of::<(String, f64)>())
                    .sum::<usize>();
            fits_in_memory(
                &format!("{count} bodies: the parameter table"),
                times(count, row_bytes),
            )?;
            // The disk a body takes, from one body (before the whole table is drawn).
            let probe = match &given {
                Some(table) => table[0].clone(),
                None => sample_parameters(1, seed, &names).remove(0),
            };
            let file_bytes = io::obj_text(&assets.body(&probe, 0).map_err(text)?).len();
            fits_on_disk(
                &format!("{count} bodies of about {file_bytes} bytes"),
                times(count, file_bytes),
                &output,
            )?;
            let table = given.unwrap_or_else(|| sample_parameters(count, seed, &names));
            if posed {
                let rig = Rig::load(&data).map_err(text)?;
                let poses = sample_poses(table.len(), seed, pose_spread).map_err(text)?;
                write_posed_population(&assets, &rig, &table, &poses, staged.path())
            } else {
                write_population(&assets, &table, staged.path())
            }
            .map_err(|e| staged.name_target(e))?;
            let target = staged.commit()?;
            let _ = writeln!(
                out,
                "{count} bodies, parameters.csv, {}targets.csv, unit.txt and template/base.obj in {}",
                if posed { "poses.csv, " } else { "" },
                target.display()
            );
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_command_line_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
