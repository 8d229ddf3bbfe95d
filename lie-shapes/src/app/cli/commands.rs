//! The subcommands of `lie-bodies`. Each checks, in this order and before
//! any work: its options, that no output would destroy an input, the output
//! path, the memory and disk the run would need; then it reads, works into
//! a staged output and commits it (see [`crate::app::output`]).

use super::{Command, ExperimentArgs};
use crate::app::experiment::{self, ExperimentSummary, Population};
use crate::app::limits::{fits_in_memory, fits_on_disk, times};
use crate::app::makehuman::{
    Assets, BodyParameters, read_parameters, sample_parameters, sample_posing,
};
use crate::app::output::{
    StagedFile, StagedFolder, check_output_file, check_output_folder, folder_inputs,
    refuse_overwriting_inputs,
};
use crate::app::pipeline::{reproduce_plan, run_experiment, run_reproduce};
use crate::app::plan::{ExperimentOptions, Plan, Route, Split, check_options, largest_components};
use crate::app::pose_sweep::{SWEEP_SPREADS, pose_spread_sweep};
use crate::app::reproduce::{ReproduceOptions, write_population, write_posed_population};
use crate::app::sizes;
use crate::{
    DeformationTemplate, Encoding, GeodesicPath, Mesh, MeshEncoder, MeshError, ModelError,
    ModelOptions, Reconstructor, ShapeModel, geodesic_distance, io,
};
use lie_stats::{ComponentCount, StatsError};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Paths as the `&Path`s [`refuse_overwriting_inputs`] takes.
fn refs(paths: &[PathBuf]) -> Vec<&Path> {
    paths.iter().map(PathBuf::as_path).collect()
}

fn text(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn find_assets(explicit: Option<PathBuf>) -> Result<PathBuf, String> {
    crate::app::data::makehuman_assets(explicit.as_deref())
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

/// Runs one parsed subcommand, printing its results to `out`.
pub(super) fn execute(
    command: Command,
    command_line: &str,
    out: &mut String,
) -> Result<(), String> {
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
            let experiment = args.options(command_line);
            let population = (bodies, seed, posed.then_some(pose_spread));
            reproduce_arguments(data, population, experiment, (pose_sweep, args.force), out)
        }
        Command::Experiment {
            dir,
            template,
            targets,
            unit,
            experiment: args,
        } => experiment_command(
            &dir,
            template.as_deref(),
            targets.as_deref(),
            unit,
            &args,
            command_line,
            out,
        ),
        Command::Fit {
            dir,
            components,
            output,
            encoding,
            template,
            force,
        } => fit_command(
            &dir,
            components,
            &output,
            encoding,
            template.as_deref(),
            force,
            out,
        ),
        Command::Project { model, meshes } => project_command(&model, &meshes, out),
        Command::Synthesize {
            model,
            coefficients,
            output,
            force,
        } => synthesize_command(&model, &coefficients, &output, force, out),
        Command::Distance { a, b, template } => distance_command(&a, &b, template.as_deref(), out),
        Command::Interpolate {
            a,
            b,
            steps,
            extrapolate,
            output,
            template,
            force,
        } => {
            let ends = [a.as_path(), b.as_path()];
            interpolate_arguments(
                ends,
                template.as_deref(),
                (steps, extrapolate),
                &output,
                force,
                out,
            )
        }
        Command::Population {
            posed,
            pose_spread,
            n,
            parameters,
            seed,
            format,
            output,
            data,
            force,
        } => {
            let data = find_assets(data)?;
            let body = PopulationBody {
                data: &data,
                posed: posed.then_some(pose_spread),
                seed,
                format,
            };
            population_arguments(&body, (n, parameters.as_deref()), &output, force, out)
        }
    }
}

/// `interpolate`'s checks (no output over an input, the output folder),
/// the two meshes read, then the path written.
fn interpolate_arguments(
    [a, b]: [&Path; 2],
    template: Option<&Path>,
    path: (usize, f64),
    output: &Path,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    let mut inputs: Vec<&Path> = vec![a, b];
    inputs.extend(template);
    refuse_overwriting_inputs(output, &inputs)?;
    check_output_folder(output, force)?;
    let pair = read_pair(a, b, template)?;
    interpolate_command(&pair, [a, b], path, output, force, out)
}

/// `distance`: the geodesic distance of two meshes.
fn distance_command(
    a: &Path,
    b: &Path,
    template: Option<&Path>,
    out: &mut String,
) -> Result<(), String> {
    let pair = read_pair(a, b, template)?;
    let d = geodesic_distance(&pair.prepared, &pair.a, &pair.b)
        .map_err(|e| name_files(e, &[a, b], &pair.template_path))?;
    let _ = writeln!(out, "{d}");
    Ok(())
}

/// `population`'s checks before the assets are read: no output over an
/// input, the output folder, the parameter table (if given) and the count
/// (`--n`, or the table's rows).
fn population_arguments(
    body: &PopulationBody<'_>,
    (n, parameters): (Option<usize>, Option<&Path>),
    output: &Path,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    let mut inputs = folder_inputs(body.data);
    inputs.extend(parameters.map(Path::to_path_buf));
    refuse_overwriting_inputs(output, &refs(&inputs))?;
    check_output_folder(output, force)?;
    let given = parameters.map(checked_parameters).transpose()?;
    let count = given.as_ref().map_or(n.unwrap_or(0), Vec::len);
    if count == 0 {
        return Err(
            "no bodies to write (expected --n of at least 1, or a parameter table with rows)"
                .into(),
        );
    }
    population_command(body, given, count, output, force, out)
}

/// `project`: each mesh's coefficients in the model, one line per mesh.
fn project_command(model: &Path, meshes: &[PathBuf], out: &mut String) -> Result<(), String> {
    let loaded = load_model(model)?;
    for path in meshes {
        let mesh = io::read_mesh(path).map_err(text)?;
        same_topology(loaded.template(), model, &mesh, path)?;
        let c = loaded
            .project(&mesh)
            .map_err(|e| name_files(e, &[path], model))?;
        let shown: Vec<String> = c.iter().map(|x| format!("{x:.6}")).collect();
        let _ = writeln!(out, "{}: {}", path.display(), shown.join(","));
    }
    Ok(())
}

/// A parameter table of `population --parameters`, each row checked now,
/// naming the table (body `i` is row `i`, `body{i:04}.obj`).
fn checked_parameters(path: &Path) -> Result<Vec<BodyParameters>, String> {
    let table = read_parameters(path).map_err(text)?;
    for (i, row) in table.iter().enumerate() {
        row.check(i)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(table)
}

/// `reproduce`'s options: the sizes checked before the assets are looked
/// for, then the run.
fn reproduce_arguments(
    data: Option<PathBuf>,
    (bodies, seed, pose_spread): (usize, u64, Option<f64>),
    experiment: ExperimentOptions,
    (pose_sweep, force): (bool, bool),
    out: &mut String,
) -> Result<(), String> {
    check_options(&experiment, bodies).map_err(text)?;
    let options = ReproduceOptions {
        data: find_assets(data)?,
        bodies,
        seed,
        experiment,
        pose_spread,
    };
    reproduce_command(options, pose_sweep, force, out)
}

/// `reproduce`: the output checks, the plan (which checks the options, the
/// memory and the disk), then the plan (or the sweep's) run staged.
fn reproduce_command(
    options: ReproduceOptions,
    pose_sweep: bool,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    let target = options.experiment.out.clone();
    let inputs = folder_inputs(&options.data);
    refuse_overwriting_inputs(&target, &refs(&inputs))?;
    check_output_folder(&target, force)?;
    let spreads: &[f64] = if pose_sweep { &SWEEP_SPREADS } else { &[1.0] };
    let plan = reproduce_plan(&options, spreads).map_err(text)?;
    if !pose_sweep {
        return staged_experiment(plan.options.clone(), force, &refs(&inputs), out, |staged| {
            let staged_plan = Plan {
                options: staged.clone(),
                ..plan
            };
            run_reproduce(&staged_plan).map_err(text)
        });
    }
    let staged = StagedFolder::new(&target, force)?;
    let mut staged_options = options;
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
    Ok(())
}

/// `experiment`: the checks, the population read, its own checks, then the
/// experiment staged.
fn experiment_command(
    dir: &Path,
    template: Option<&Path>,
    targets: Option<&Path>,
    unit: Option<crate::LengthUnit>,
    args: &ExperimentArgs,
    command_line: &str,
    out: &mut String,
) -> Result<(), String> {
    let options = args.options(command_line);
    let mut named: Vec<PathBuf> = template
        .into_iter()
        .chain(targets)
        .map(Path::to_path_buf)
        .collect();
    named.extend(folder_inputs(dir));
    refuse_overwriting_inputs(&options.out, &refs(&named))?;
    check_output_folder(&options.out, args.force)?;
    let population =
        Population::from_directory_unread(dir, template, targets, unit).map_err(text)?;
    // The files read first, so that a message names the file the user has
    // (a link) before what it points to.
    let mut inputs = population.files.clone();
    inputs.extend(folder_inputs(dir));
    refuse_overwriting_inputs(&options.out, &refs(&inputs))?;
    let n = population.meshes.len();
    let (vertices, triangles) = (
        population.template.vertex_count(),
        population.template.triangle_count(),
    );
    let split = Split::of(n, options.test_fraction);
    let (train, components) = (split.train, largest_components(&options, split));
    let held = sizes::experiment_memory(n, vertices, triangles, components)
        .saturating_add(sizes::held_tangents(train, triangles, options.storage));
    let (route, route_note) = options.route.resolve(Some(held));
    let (what, memory) = match route {
        Route::Streamed => (
            "the streamed route",
            sizes::experiment_streamed_memory(
                n,
                vertices,
                triangles,
                components,
                options.table_bodies,
            ),
        ),
        _ => ("their encodings and the models", held),
    };
    fits_in_memory(
        &format!("{}: {n} meshes, {what}", dir.display()),
        Some(memory),
    )?;
    // A held population is read whole now, so a bad file is named before
    // the options are checked against the meshes.
    let population = match route {
        Route::Streamed => population,
        _ => population.hold().map_err(text)?,
    };
    check_options(&options, n).map_err(|e| format!("{}: {e}", dir.display()))?;
    let options = ExperimentOptions {
        route,
        route_note,
        ..options
    };
    let rows = population.targets.as_ref().map_or(0, |t| t.names.len());
    fits_on_disk(
        &format!("{}: the report, meshes and images", dir.display()),
        Some(sizes::experiment_disk(vertices, triangles, rows * 4 + 100)),
        &options.out,
    )?;
    staged_experiment(options, args.force, &refs(&inputs), out, |staged| {
        run_experiment(&population, staged).map_err(text)
    })
}

/// `fit`: the registered meshes, the checks, the fit, the model staged.
fn fit_command(
    dir: &Path,
    components: usize,
    output: &Path,
    encoding: Encoding,
    template: Option<&Path>,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    let mut inputs: Vec<PathBuf> = template.into_iter().map(Path::to_path_buf).collect();
    inputs.extend(folder_inputs(dir));
    refuse_overwriting_inputs(output, &refs(&inputs))?;
    check_output_file(output, force)?;
    let set = io::read_registered(dir).map_err(text)?;
    let template_path = template.map_or_else(|| set.paths[0].clone(), Path::to_path_buf);
    let template_mesh = match template {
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
    let n = set.meshes.len();
    if n < 2 {
        return Err(format!(
            "{}: {n} mesh, a model needs at least 2",
            dir.display()
        ));
    }
    let (vertices, triangles) = (template_mesh.vertex_count(), template_mesh.triangle_count());
    fits_in_memory(
        &format!("fitting {n} meshes of {triangles} triangles"),
        Some(sizes::fit_memory(n, vertices, triangles, components)),
    )?;
    fits_on_disk(
        &format!("a model of {components} components"),
        Some(ShapeModel::saved_size(
            encoding,
            &lie_groups::Metric::frobenius(),
            vertices,
            triangles,
            components,
        )),
        &crate::io::temporary::parent_folder(output),
    )?;
    let path_refs = refs(&set.paths);
    let failed = |e: ModelError| match e {
        ModelError::LieStatistics(StatsError::TooManyComponents { available: 0, .. })
        | ModelError::EuclideanStatistics(StatsError::TooManyComponents { available: 0, .. }) => {
            format!(
                "--components {components} on {n} meshes: {e}: the meshes do not differ in shape (copies of one mesh, moved or turned?)"
            )
        }
        e if e.is_statistics() => format!("--components {components} on {n} meshes: {e}"),
        other => name_files(other, &path_refs, &template_path),
    };
    let encoder = MeshEncoder::new(&template_mesh, encoding).map_err(failed)?;
    let options = ModelOptions::new(encoding, ComponentCount::Count(components));
    // Streamed (the encodings are never all held), each batch checked for
    // values out of range, so that the mesh is named.
    let (mut seen, mut overflow) = (0, None);
    let samples = crate::Samples::Streamed {
        meshes: &set.meshes,
        each_batch: Some(&mut |batch| {
            if overflow.is_none() {
                overflow = experiment::first_overflow(batch).map(|i| seen + i);
            }
            seen += batch.len();
        }),
    };
    let fitted = ShapeModel::fit(encoder, samples, &options);
    if let Some(i) = overflow {
        return Err(experiment::overflow_message(
            &set.paths[i].display().to_string(),
            encoding,
        ));
    }
    let model = fitted.map_err(failed)?.model;
    let mut staged = StagedFile::new(output, force)?;
    staged.write(&model.to_bytes())?;
    staged.commit()?;
    let _ = writeln!(
        out,
        "fitted {} on {n} meshes, {} components: {}",
        model.encoding().name(),
        model.component_count(),
        output.display()
    );
    Ok(())
}

/// A saved model, after checking that loading it fits in memory; its errors
/// name the file.
fn load_model(path: &Path) -> Result<ShapeModel, String> {
    let bytes = std::fs::metadata(path).map_or(0, |m| m.len());
    fits_in_memory(
        &format!("the model {}", path.display()),
        Some(sizes::model_memory(bytes)),
    )?;
    ShapeModel::load(path).map_err(text)
}

/// `synthesize`: the checks, the mesh of the coefficients, written staged.
fn synthesize_command(
    model: &Path,
    coefficients: &str,
    output: &Path,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    let a = super::parse_number_list(coefficients).map_err(|e| format!("--coefficients {e}"))?;
    mesh_output_format(output)?;
    refuse_overwriting_inputs(output, &[model])?;
    check_output_file(output, force)?;
    let loaded = load_model(model)?;
    if a.len() > loaded.component_count() {
        return Err(format!(
            "--coefficients: {} given, the model {} has {} components (expected at most that many)",
            a.len(),
            model.display(),
            loaded.component_count()
        ));
    }
    let template = loaded.template();
    fits_on_disk(
        &format!("{}", output.display()),
        Some(io::obj_size_bound(
            template.vertex_count(),
            template.triangle_count(),
        )),
        &crate::io::temporary::parent_folder(output),
    )?;
    let mesh = loaded
        .synthesize(&a)
        .map_err(|e| format!("--coefficients '{coefficients}': {e}"))?;
    let mut staged = StagedFile::new(output, force)?;
    staged.write(&io::mesh_bytes(output, &mesh).map_err(text)?)?;
    staged.commit()?;
    let _ = writeln!(out, "{}", output.display());
    Ok(())
}

/// `interpolate`: the meshes along the geodesic, made, written and dropped
/// one at a time into a staged folder.
fn interpolate_command(
    pair: &Pair,
    [a, b]: [&Path; 2],
    (steps, extrapolate): (usize, f64),
    output: &Path,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    let template = &pair.template;
    fits_on_disk(
        &format!("{steps} meshes of {} vertices", template.vertex_count()),
        io::obj_size_bound(template.vertex_count(), template.triangle_count())
            .checked_mul(steps as u128),
        output,
    )?;
    let solver = Reconstructor::new(template)
        .map_err(|e| format!("template {}: {e}", pair.template_path.display()))?;
    // t from -e to 1 + e, as a blend of the ends so that no intermediate
    // (1 + 2e) overflows for huge e.
    let ts: Vec<f64> = (0..steps)
        .map(|i| {
            let s = i as f64 / (steps - 1) as f64;
            (1.0 - s) * -extrapolate + s * (1.0 + extrapolate)
        })
        .collect();
    let path = GeodesicPath::new(&pair.prepared, &pair.a, &pair.b)
        .map_err(|e| name_files(e, &[a, b], &pair.template_path))?;
    let staged = StagedFolder::new(output, force)?;
    // One mesh at a time: made, written, dropped.
    for (i, &t) in ts.iter().enumerate() {
        let mesh = path.mesh_at(t, &solver).map_err(|e| {
            if e.is_statistics() || matches!(e, ModelError::Decode(_)) {
                // A t so far out that the path leaves the floating-point range.
                format!(
                    "--extrapolate {extrapolate:e}: the geodesic has no valid point at t = {t:e} (it leaves the floating-point range); expected a smaller --extrapolate"
                )
            } else {
                name_files(e, &[a, b], &pair.template_path)
            }
        })?;
        let file = staged.path().join(format!("step{i:05}_t{t:+.3}.obj"));
        io::write_mesh(&file, &mesh).map_err(|e| staged.name_target(e))?;
    }
    let target = staged.commit()?;
    let _ = writeln!(out, "{steps} meshes in {}", target.display());
    Ok(())
}

/// What makes a population's bodies: the assets, the poses' spread (posed)
/// and the seed.
struct PopulationBody<'a> {
    data: &'a Path,
    posed: Option<f64>,
    seed: u64,
    format: io::MeshFormat,
}

/// `population`: the memory check, the assets, the disk check from one
/// body, then the bodies written a chunk at a time into a staged folder.
fn population_command(
    body: &PopulationBody<'_>,
    given: Option<Vec<BodyParameters>>,
    count: usize,
    output: &Path,
    force: bool,
    out: &mut String,
) -> Result<(), String> {
    // The measurement modifiers (incr and decr files) a row will hold.
    let measures =
        std::fs::read_dir(body.data.join("targets/measure")).map_or(0, Iterator::count) / 2;
    let row_bytes = std::mem::size_of::<BodyParameters>()
        + measures * (32 + std::mem::size_of::<(String, f64)>());
    fits_in_memory(
        &format!("{count} bodies: the assets, the parameter table and the bodies being made"),
        Some(sizes::population_memory(
            body.data,
            count,
            row_bytes,
            crate::app::makehuman::CHUNK,
        )),
    )?;
    let assets = Assets::load(body.data).map_err(text)?;
    let names = assets.measure_names();
    // The disk a body takes, from one body (before the whole table is drawn).
    let probe = match &given {
        Some(table) => table[0].clone(),
        None => sample_parameters(1, body.seed, &names).remove(0),
    };
    let probe_body = assets.body(&probe, 0).map_err(text)?;
    let probe_name = format!("probe.{}", body.format.extension());
    let file_bytes = io::mesh_bytes(Path::new(&probe_name), &probe_body)
        .map_err(text)?
        .len();
    let tables = sizes::table_row_bytes(13 + names.len())
        + sizes::table_row_bytes(24)
        + body.posed.map_or(0, |_| sizes::table_row_bytes(54));
    let template = io::obj_text(assets.base()).len() as u128;
    fits_on_disk(
        &format!("{count} bodies of about {file_bytes} bytes, their tables and the template"),
        times(count, file_bytes)
            .and_then(|b| b.checked_add(tables.checked_mul(count as u128)?))
            .and_then(|b| b.checked_add(template)),
        output,
    )?;
    let table = given.unwrap_or_else(|| sample_parameters(count, body.seed, &names));
    let staged = StagedFolder::new(output, force)?;
    match body.posed {
        Some(spread) => {
            let (rig, poses) =
                sample_posing(body.data, table.len(), body.seed, spread).map_err(text)?;
            write_posed_population(&assets, &rig, &table, &poses, staged.path(), body.format)
        }
        None => write_population(&assets, &table, staged.path(), body.format),
    }
    .map_err(|e| staged.name_target(e))?;
    let target = staged.commit()?;
    let _ = writeln!(
        out,
        "{count} bodies, parameters.csv, {}targets.csv, unit.txt and template/base.obj in {}",
        if body.posed.is_some() {
            "poses.csv, "
        } else {
            ""
        },
        target.display()
    );
    Ok(())
}
