//! A run's plan: what an experiment will do, computed once from its options
//! and the population's size before any work. Every stage reads the split,
//! the component counts, the measured bodies and the fits' route from here
//! (they used to be recomputed by each layer that needed them).

use super::error::ExperimentError;
use crate::{Encoding, FitRoute};
use lie_stats::{SketchOptions, TangentStorage};
use std::ops::Range;
use std::path::PathBuf;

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

/// How the fits hold their population.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Route {
    /// Held when the held route's estimated memory fits the machine, else
    /// streamed.
    #[default]
    Auto,
    /// Every mesh and the fits' tangent data in memory: the exact PGA.
    Held,
    /// The meshes made or read again on every pass (the first of them, up
    /// to 512 MB, kept from the first), and fits of bounded memory
    /// ([`crate::FitRoute::bounded`]): exact in blocks for populations small
    /// enough, else the sketched PGA
    /// ([`lie_stats::PgaRoute::Sketched`]) and the Karcher mean
    /// by passes. Nothing that grows with the population is held but the
    /// coefficients (and, for small populations, the Gram matrix).
    Streamed,
}

impl Route {
    /// The route's name on the command line (`auto`, `held`, `streamed`).
    pub fn key(self) -> &'static str {
        match self {
            Route::Auto => "auto",
            Route::Held => "held",
            Route::Streamed => "streamed",
        }
    }

    /// The route of a name on the command line.
    ///
    /// # Errors
    /// [`ExperimentError::Option`] naming the three routes.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::plan::Route;
    /// assert_eq!(Route::parse("streamed")?, Route::Streamed);
    /// assert!(Route::parse("fast").is_err());
    /// # Ok::<(), lie_shapes::app::error::ExperimentError>(())
    /// ```
    pub fn parse(key: &str) -> Result<Route, ExperimentError> {
        [Route::Auto, Route::Held, Route::Streamed]
            .into_iter()
            .find(|r| r.key() == key)
            .ok_or_else(|| {
                ExperimentError::Option(format!("route `{key}`: expected auto, held or streamed"))
            })
    }

    /// `Auto` resolved by the held route's memory (`held_bytes`, an
    /// estimate): streamed when that does not fit the machine's memory (see
    /// [`crate::app::limits::fits_in_memory`]), with the sentence the report
    /// gives for the choice.
    ///
    /// # Panics
    /// Never.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::plan::Route;
    /// assert_eq!(Route::Auto.resolve(Some(u128::MAX)).0, Route::Streamed);
    /// assert_eq!(Route::Auto.resolve(Some(1 << 20)).0, Route::Held);
    /// assert_eq!(Route::Held.resolve(Some(u128::MAX)).0, Route::Held);
    /// ```
    pub fn resolve(self, held_bytes: Option<u128>) -> (Route, String) {
        let estimate = held_bytes.map_or_else(
            || "more than this machine can count".to_string(),
            crate::app::limits::show_bytes,
        );
        match self {
            Route::Held => (Route::Held, "held (asked for with --route held)".into()),
            Route::Streamed => (
                Route::Streamed,
                format!(
                    "streamed (asked for with --route streamed; the held route would need about {estimate})"
                ),
            ),
            Route::Auto => match crate::app::limits::fits_in_memory("the held route", held_bytes) {
                Ok(()) => (
                    Route::Held,
                    format!("held (chosen: it needs about {estimate}, which fits)"),
                ),
                Err(why) => (Route::Streamed, format!("streamed (chosen: {why})")),
            },
        }
    }
}

/// Checks the options against the population size, before any work.
///
/// # Errors
/// [`ExperimentError::Option`] saying which option is out of range and why.
///
/// # Example
///
/// ```
/// use lie_shapes::app::plan::{ExperimentOptions, check_options};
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
    let Split { train, test } = Split::of(meshes, options.test_fraction);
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

/// The training and held-out meshes of a population: the first `train`
/// fit the models, the `test` after them are held out.
///
/// # Example
///
/// ```
/// use lie_shapes::app::plan::Split;
/// let split = Split::of(986, 0.5);
/// assert_eq!((split.train, split.test), (493, 493));
/// assert_eq!((Split::of(7, 0.5).train, Split::of(7, 0.5).test), (3, 4)); // 3.5 rounds up
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    /// Meshes that fit the models (the first ones).
    pub train: usize,
    /// Meshes held out (the rest).
    pub test: usize,
}

impl Split {
    /// The split of `n` meshes with a share `test_fraction` held out
    /// (rounded to the nearest count).
    ///
    /// # Panics
    /// Never.
    pub fn of(n: usize, test_fraction: f64) -> Split {
        let test = ((n as f64) * test_fraction).round().clamp(0.0, n as f64) as usize;
        Split {
            train: n - test,
            test,
        }
    }
}

/// Where a run's population comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum PopulationSource {
    /// `bodies` MakeHuman bodies of seed `seed`, made from the asset folder
    /// `data`, each in a random pose of spread `pose_spread` if one is given
    /// (`lie-bodies reproduce`).
    MakeHuman {
        /// The MakeHuman or MPFB2 asset folder.
        data: PathBuf,
        /// The population size.
        bodies: usize,
        /// The population's seed (of the shapes and of the poses).
        seed: u64,
        /// How far the poses go (`None`: the shapes at rest).
        pose_spread: Option<f64>,
    },
    /// A population handed to the run (a folder's meshes: `lie-bodies
    /// experiment`).
    Meshes,
}

/// What an experiment on a population will do, fixed before any work.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Where the population comes from (and, for MakeHuman bodies, how they
    /// are posed).
    pub source: PopulationSource,
    /// The options the plan was made from (outputs, sigmas, storage, the
    /// command line; `route` is the resolved one).
    pub options: ExperimentOptions,
    /// The population's size.
    pub meshes: usize,
    /// Training and held-out meshes.
    pub split: Split,
    /// The components every fit keeps: the largest of Table 1's counts and
    /// Figure 6's, at most one fewer than the training meshes.
    pub largest_components: usize,
    /// Table 1's component counts that a model of the training meshes has.
    pub table_components: Vec<usize>,
    /// Figure 6's coefficient counts, 1 to its largest.
    pub regression_components: Vec<usize>,
    /// The meshes Table 1 measures: training, then held out
    /// (`--table-bodies` of each).
    pub table_bodies: [Range<usize>; 2],
    /// How the fits hold the population.
    pub fit_route: FitRoute,
}

impl Plan {
    /// The plan of `options` on a population of `meshes` meshes handed to
    /// the run ([`PopulationSource::Meshes`]), held in memory or not
    /// (`held`: a population that is not held is streamed).
    ///
    /// # Errors
    /// [`ExperimentError::Option`] for options out of range for the
    /// population ([`check_options`]).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::plan::{ExperimentOptions, Plan};
    /// let plan = Plan::new(ExperimentOptions::default(), 60, true)?;
    /// assert_eq!(plan.largest_components, 29); // 30 training meshes
    /// assert_eq!(plan.table_components, [5, 10, 15, 20, 25]);
    /// assert_eq!(plan.table_bodies, [0..30, 30..60]);
    /// # Ok::<(), lie_shapes::app::error::ExperimentError>(())
    /// ```
    pub fn new(
        options: ExperimentOptions,
        meshes: usize,
        held: bool,
    ) -> Result<Plan, ExperimentError> {
        check_options(&options, meshes)?;
        let split = Split::of(meshes, options.test_fraction);
        let largest_components = largest_components(&options, split);
        let fit_route = match (held, options.route) {
            (true, Route::Held | Route::Auto) => FitRoute::Held,
            _ => FitRoute::bounded(split.train, largest_components, &SketchOptions::default()),
        };
        let limit = |len: usize| match options.table_bodies {
            0 => len,
            t => len.min(t),
        };
        Ok(Plan {
            source: PopulationSource::Meshes,
            table_components: (options.components.iter().copied())
                .filter(|&k| k <= largest_components)
                .collect(),
            regression_components: (1..=options.regression_components.min(largest_components))
                .collect(),
            table_bodies: [
                0..limit(split.train),
                split.train..split.train + limit(split.test),
            ],
            meshes,
            split,
            largest_components,
            fit_route,
            options,
        })
    }
}

/// The components a run's fits keep: the largest of Table 1's counts and
/// Figure 6's, at most one fewer than the training meshes (what the
/// memory estimates before a run assume too).
pub(crate) fn largest_components(options: &ExperimentOptions, split: Split) -> usize {
    (options.components.iter().copied())
        .max()
        .unwrap_or(1)
        .max(options.regression_components)
        .min(split.train.saturating_sub(1))
}
