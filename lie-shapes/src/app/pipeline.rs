//! The application as one pipeline: a [`Plan`] computed once from the
//! options, the stages run in order (the population, the factored models of
//! a posed population, Figure 6's targets, the experiment, the halfway
//! comparison), each returning typed results, and one report builder
//! (`report.rs`) that writes `report.md` from all of them. `reproduce`
//! and `experiment` are plans on a generated population and on a folder;
//! the sweep ([`super::pose_sweep`]) is one plan per spread.

use super::error::{ExperimentError, ReproduceError};
use super::experiment::{self, ExperimentSummary, Population, Stopwatch};
use super::factored_report::{self, Factored, PosedPopulation};
use super::makehuman::GeneratedBodies;
use super::plan::{ExperimentOptions, Plan, PopulationSource, Route, check_options};
use super::posed_report::measure_halfway;
use super::report::{self, Posed};
use super::reproduce::{
    ReproduceOptions, ReproduceSummary, check_sizes, generated_population, generated_targets,
};

/// Runs the experiment on a population (read from a folder, say) and writes
/// every output into `options.out`.
///
/// # Errors
/// [`ExperimentError`] naming the step and the input that failed; the
/// options are checked against the population before any work.
pub fn run_experiment(
    population: &Population,
    options: &ExperimentOptions,
) -> Result<ExperimentSummary, ExperimentError> {
    let held = population.meshes.is_held();
    let plan = Plan::new(options.clone(), population.meshes.len(), held)?;
    let mut clock = Stopwatch::new();
    let measured = experiment::measure(population, &plan, &mut clock)?;
    report::write(&plan, population, &measured, None, clock)
}

/// The plan of `reproduce` by `options`: the options checked, the route
/// resolved by the memory and disk the run of `spreads` (one, or a
/// sweep's) would need.
///
/// # Errors
/// [`ReproduceError::Experiment`] for options out of range or a run that
/// would not fit, before anything is loaded.
pub(crate) fn reproduce_plan(
    options: &ReproduceOptions,
    spreads: &[f64],
) -> Result<Plan, ReproduceError> {
    check_options(&options.experiment, options.bodies)?;
    let (route, route_note) = check_sizes(options, spreads)?;
    let experiment = ExperimentOptions {
        route,
        route_note,
        ..options.experiment.clone()
    };
    let plan = Plan::new(experiment, options.bodies, route == Route::Held)?;
    Ok(Plan {
        source: PopulationSource::MakeHuman {
            data: options.data.clone(),
            bodies: options.bodies,
            seed: options.seed,
            pose_spread: options.pose_spread,
        },
        ..plan
    })
}

/// Runs the whole reproduction and writes every output into
/// `options.experiment.out`.
///
/// # Errors
/// [`ReproduceError`] naming the step and the input that failed; the options
/// are checked before any work.
pub fn reproduce(options: &ReproduceOptions) -> Result<ReproduceSummary, ReproduceError> {
    run_reproduce(&reproduce_plan(options, &[1.0])?)
}

/// Runs a reproduction by its plan (of [`reproduce_plan`]; the plan's
/// output folder is the one written): the stages in order, then the report.
///
/// # Errors
/// As [`reproduce`].
pub(crate) fn run_reproduce(plan: &Plan) -> Result<ReproduceSummary, ReproduceError> {
    let mut clock = Stopwatch::new();
    let (generated, mut population) = generated_population(plan)?;
    clock.lap("population");
    let factored = measure_factored(&generated, &population, plan, &mut clock)?;
    population.targets = Some(generated_targets(&generated, &population)?);
    clock.lap("measurements");
    // A held population no longer needs the assets (about 350 MB of
    // targets) and the rig; a streamed one makes its bodies of them.
    drop(generated);
    let measured = experiment::measure(&population, plan, &mut clock)?;
    let posed = match factored {
        Some(factored) => {
            let halfway = measure_halfway(&population, &plan.options.out)?;
            clock.lap("halfway");
            Some(Posed { halfway, factored })
        }
        None => None,
    };
    Ok(report::write(
        plan,
        &population,
        &measured,
        posed.as_ref(),
        clock,
    )?)
}

/// The factored section's measures of a posed population (none at rest), on
/// the bodies it looks at (made now if the population is not held).
fn measure_factored(
    generated: &GeneratedBodies,
    population: &Population,
    plan: &Plan,
    clock: &mut Stopwatch,
) -> Result<Option<Factored>, ReproduceError> {
    let Some((rig, poses)) = generated.posing() else {
        return Ok(None);
    };
    let runs = factored_report::measured_bodies(plan);
    let [first, held] = runs.map(|run| population.meshes.get(&population.template, run));
    let posed = PosedPopulation {
        assets: generated.assets(),
        rig,
        parameters: generated.parameters(),
        poses,
        bodies: [
            &first.map_err(ExperimentError::from)?,
            &held.map_err(ExperimentError::from)?,
        ],
    };
    Ok(Some(factored_report::measure(&posed, plan, clock)?))
}
