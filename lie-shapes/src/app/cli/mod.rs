//! The `lie-bodies` program: its options, checked before any work, and its
//! subcommands (`commands`). Outputs are all or nothing (see
//! [`super::output`]): an existing output is replaced only with `--force`,
//! and only when the run succeeded.

mod commands;

use super::plan::{ExperimentOptions, Route};
use super::reproduce::ReproduceOptions;
use crate::{Encoding, LengthUnit};
use clap::{CommandFactory, Parser, Subcommand};
use lie_stats::TangentStorage;
use std::ffi::OsString;
use std::io::Write;
use std::path::PathBuf;

/// The most meshes `interpolate` writes: a path is for looking at, and more
/// steps than this is a mistyped command line, not a wish for that many files.
pub const MAX_STEPS: usize = 10_000;

#[derive(Parser)]
#[command(
    name = "lie-bodies",
    version,
    about = "Lie Bodies: manifold statistics of 3D body shape",
    after_help = "Outputs are all or nothing: a run writes into a hidden folder (or file) beside its output and \
                  moves it into place only when everything succeeded. An existing output file or non-empty output \
                  folder is refused unless --force is given; with --force it is replaced whole, and only by a run \
                  that succeeded. An output that is, holds or lies inside anything the run reads is always refused."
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
    #[arg(long, default_value_t = ExperimentOptions::default().test_fraction, value_parser = open_unit_interval, allow_hyphen_values = true)]
    test_fraction: f64,
    /// Table 1's component counts, comma-separated (each at least 1).
    #[arg(long, value_delimiter = ',', default_values_t = ExperimentOptions::default().components, value_parser = whole_number(1, usize::MAX), allow_hyphen_values = true)]
    components: Vec<usize>,
    /// Meshes per split on which Table 1 is measured (0: all).
    #[arg(long, default_value_t = ExperimentOptions::default().table_bodies, value_parser = whole_number(0, usize::MAX), allow_hyphen_values = true)]
    table_bodies: usize,
    /// The compared methods, comma-separated (lie, sumner-popovic, regularized, lie-matrices).
    #[arg(long, value_delimiter = ',', value_parser = parse_encoding,
          default_value = "regularized,sumner-popovic,lie-matrices,lie")]
    methods: Vec<Encoding>,
    /// How the fits store the samples' tangent data: f64, or f32 (half the fits' memory).
    #[arg(long, value_parser = parse_storage, default_value = "f64")]
    tangent_storage: TangentStorage,
    /// How the fits hold the population: held (every mesh and the tangent data in memory, the exact PGA), streamed (the meshes made or read again on every pass, the first 512 MB of them kept; fits in bounded memory: exact a block of tangents at a time for small populations, else the sketched PGA; memory that does not grow with the population), or auto (held when it fits this machine's memory).
    #[arg(long, value_parser = parse_route, default_value = "auto")]
    route: Route,
    /// Replace a non-empty output folder (whole, when the run succeeds).
    #[arg(long)]
    force: bool,
}

/// A `--route` value.
fn parse_route(text: &str) -> Result<Route, String> {
    Route::parse(text).map_err(|e| e.to_string())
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
            route: self.route,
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
        #[arg(long, default_value_t = ReproduceOptions::default().bodies, value_parser = whole_number(1, usize::MAX), allow_hyphen_values = true)]
        bodies: usize,
        /// The population's seed.
        #[arg(long, default_value_t = ReproduceOptions::default().seed, value_parser = seed, allow_hyphen_values = true)]
        seed: u64,
        /// Poses each body with the default MPFB2 rig in a random anatomical pose (and adds the halfway comparison and pose and shape factored by group composition).
        #[arg(long)]
        posed: bool,
        /// How far the poses go: 0 the rest pose, 1 the full ranges of motion.
        #[arg(long, default_value_t = 0.5, requires = "posed", value_parser = fraction_closed, allow_hyphen_values = true)]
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
        #[arg(long, value_parser = whole_number(1, usize::MAX), allow_hyphen_values = true)]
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
        #[arg(long, default_value_t = 5, value_parser = whole_number(2, MAX_STEPS), allow_hyphen_values = true)]
        steps: usize,
        /// How far to extrapolate beyond both ends (t from -e to 1 + e), >= 0.
        #[arg(long, default_value_t = 0.0, value_parser = non_negative_finite, allow_hyphen_values = true)]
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
        #[arg(long, default_value_t = 0.5, requires = "posed", value_parser = fraction_closed, allow_hyphen_values = true)]
        pose_spread: f64,
        /// The number of bodies, at least 1 (of a random population; or give --parameters).
        #[arg(
            long,
            required_unless_present = "parameters",
            conflicts_with = "parameters",
            value_parser = whole_number(1, usize::MAX),
            allow_hyphen_values = true
        )]
        n: Option<usize>,
        /// Rebuild the bodies of a parameter table (as `population` and the reference data write them).
        #[arg(long)]
        parameters: Option<PathBuf>,
        /// The seed.
        #[arg(long, default_value_t = 1, value_parser = seed, allow_hyphen_values = true)]
        seed: u64,
        /// The bodies' file format: obj (text) or ply (binary, about half the bytes; both exact).
        #[arg(long, default_value = "obj", value_parser = mesh_format)]
        format: crate::io::MeshFormat,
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

/// A mesh format's name, as [`crate::io::MeshFormat`] parses it.
fn mesh_format(text: &str) -> Result<crate::io::MeshFormat, String> {
    text.parse()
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

/// A seed: any whole number that fits in 64 bits.
fn seed(text: &str) -> Result<u64, String> {
    text.trim()
        .parse::<u64>()
        .map_err(|_| format!("expected a whole number from 0 to 2^64 - 1, found '{text}'"))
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
/// assert!(parse_number_list("1,,2").unwrap_err().contains("item 1 is empty"));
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
                    "'{text}': item {i} is empty (items count from 0; expected comma-separated numbers)"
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
    refuse_repeated_items(&cli.command).map_err(CliError::Usage)?;
    let command_line = args
        .iter()
        .map(|a| a.to_string_lossy())
        .collect::<Vec<_>>()
        .join(" ");
    let mut printed = String::new();
    commands::execute(cli.command, &command_line, &mut printed)?;
    out.write_all(printed.as_bytes())
        .map_err(|e| CliError::Failed(format!("standard output: {e}")))
}

/// Refuses a list option that names an item twice (`--components 5,5`,
/// `--methods lie,lie`): a table with a repeated row or column is a typing
/// slip, not a wish.
fn refuse_repeated_items(command: &Command) -> Result<(), clap::Error> {
    let args = match command {
        Command::Reproduce { experiment, .. } | Command::Experiment { experiment, .. } => {
            experiment
        }
        _ => return Ok(()),
    };
    let repeated = |items: Vec<String>, option: &str| -> Result<(), clap::Error> {
        for (i, item) in items.iter().enumerate() {
            if items[..i].contains(item) {
                return Err(Cli::command().error(
                    clap::error::ErrorKind::ValueValidation,
                    format!("{option} names `{item}` twice (expected each at most once)"),
                ));
            }
        }
        Ok(())
    };
    repeated(
        args.components.iter().map(ToString::to_string).collect(),
        "--components",
    )?;
    repeated(
        args.methods.iter().map(|m| m.key().to_string()).collect(),
        "--methods",
    )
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
