//! `reproduce` and the generic experiment end to end on a small MakeHuman
//! population: every output exists, every number is finite, the numbers obey
//! relations that catch wrong units or splits, and the experiment on the
//! population's files (OBJ, and PLY) gives reproduce's numbers.
#![cfg(feature = "app")]

mod common;

use lie_shapes::app::error::ReproduceError;
use lie_shapes::app::experiment::{self, Population};
use lie_shapes::app::makehuman::{Assets, read_parameters};
use lie_shapes::app::pipeline::{reproduce, run_experiment};
use lie_shapes::app::plan::{ExperimentOptions, Route};
use lie_shapes::app::reproduce::{ReproduceOptions, write_population};
use lie_shapes::io::MeshFormat;
use lie_shapes::{Encoding, LengthUnit, MeshEncoder, io};
use nalgebra::Matrix3;

fn small_experiment(out: std::path::PathBuf) -> ExperimentOptions {
    ExperimentOptions {
        out,
        components: vec![2, 4, 6],
        regression_components: 4,
        table_bodies: 0,
        command: "test".into(),
        ..ExperimentOptions::default()
    }
}

/// `(1/n) sum |Q_i - mean|_F^2` computed directly, in two passes.
fn direct_variance(matrices: &[Vec<Matrix3<f64>>]) -> f64 {
    let n = matrices.len() as f64;
    let mean: Vec<Matrix3<f64>> = (0..matrices[0].len())
        .map(|t| matrices.iter().map(|q| q[t]).sum::<Matrix3<f64>>() / n)
        .collect();
    matrices
        .iter()
        .map(|q| {
            q.iter()
                .zip(&mean)
                .map(|(a, b)| (a - b).norm_squared())
                .sum::<f64>()
        })
        .sum::<f64>()
        / n
}

#[test]
fn a_small_reproduction_obeys_the_relations_and_the_experiment_on_its_files_matches() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    let tmp = common::Scratch::new("reproduce");
    let out = tmp.join("reproduce");
    let options = ReproduceOptions {
        data: data.clone(),
        bodies: 16,
        seed: 5,
        pose_spread: None,
        experiment: small_experiment(out.clone()),
    };
    let summary = reproduce(&options).unwrap();
    for file in [
        "report.md",
        "population.csv",
        "table1.png",
        "figure6.png",
        "figure4_directions.png",
        "geodesic_path.png",
        "meshes/mean.obj",
        "meshes/geodesic_t+1.50.obj",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        !report
            .to_lowercase()
            .split(|c: char| !c.is_alphanumeric())
            .any(|w| w == "nan" || w == "inf"),
        "{report}"
    );
    assert_eq!(summary.methods, Encoding::ALL);
    assert_eq!(summary.table.len(), 3);

    // Units: the errors are in millimetres. Each is below the template's mean
    // edge length (a reconstruction off by a whole edge would be no model),
    // and above a thousandth of it (these bodies differ by far more than
    // that with 6 of 7 directions left out); metres or decimetres taken for
    // millimetres would put them 100-1000x outside.
    let assets = Assets::load(&data).unwrap();
    let template = assets.base();
    let edges = template.edges();
    let mean_edge_mm = edges
        .iter()
        .map(|&(a, b)| (template.vertices()[a as usize] - template.vertices()[b as usize]).norm())
        .sum::<f64>()
        / edges.len() as f64
        * LengthUnit::Decimetre.millimetres_per_unit();
    for (k, row) in &summary.table {
        for (m, (train, test)) in row.iter().enumerate() {
            for e in [train, test] {
                assert!(
                    *e > 1e-3 * mean_edge_mm && *e < mean_edge_mm,
                    "k = {k}, method {m}: {e} mm against a mean edge of {mean_edge_mm} mm"
                );
            }
        }
    }
    // Orientation flips are counted over every triangle of the 8 held-out bodies.
    assert!(report.contains("whose orientation flips"), "{report}");
    assert_eq!(summary.flips.len(), summary.table.len());
    for (k, row) in &summary.flips {
        assert_eq!(row.len(), 4);
        for &(flipped, triangles) in row {
            assert_eq!(triangles, 8 * template.triangle_count(), "k = {k}");
            assert!(flipped <= triangles);
        }
    }
    // More components reconstruct the training bodies better, for every method.
    for m in 0..4 {
        assert!(
            summary.table[2].1[m].0 < summary.table[0].1[m].0,
            "method {m}"
        );
    }
    // Held-out bodies are not reconstructed better than the training ones, on
    // average (a swapped split would reverse this).
    let gap: f64 = summary
        .table
        .iter()
        .flat_map(|(_, row)| row.iter().map(|(train, test)| test - train))
        .sum();
    assert!(gap > 0.0, "held out minus training, summed: {gap}");

    // The variance ratio is the one computed directly from the bodies.
    let parameters = read_parameters(&out.join("population.csv")).unwrap();
    let bodies = assets.population(&parameters).unwrap();
    let variance = |encoding| {
        let encoder = MeshEncoder::new(template, encoding).unwrap();
        let matrices: Vec<_> = bodies
            .iter()
            .map(|b| encoder.matrices(b).unwrap())
            .collect();
        direct_variance(&matrices)
    };
    let lie = variance(Encoding::LieMatrices);
    for (encoding, ratio) in &summary.variance_ratios {
        let direct = variance(*encoding) / lie;
        // Both sum the same ~10^5 squares in another order: a few ulp per term.
        assert!(
            (ratio - direct).abs() <= 1e-12 * direct,
            "{encoding:?}: {ratio} against {direct}"
        );
    }

    // The experiment on the population's files gives the same numbers.
    let folder = tmp.join("population-files");
    std::fs::create_dir_all(&folder).unwrap();
    write_population(&assets, &parameters, &folder, MeshFormat::Obj).unwrap();
    let population =
        Population::from_directory(&folder, None, Some(&folder.join("targets.csv")), None).unwrap();
    assert_eq!(population.unit, LengthUnit::Decimetre);
    assert_eq!(&population.template, template);
    let from_files =
        run_experiment(&population, &small_experiment(tmp.join("experiment-obj"))).unwrap();
    assert_eq!(from_files.table, summary.table);
    assert_eq!(from_files.variance_ratios, summary.variance_ratios);

    // And as PLY files.
    let ply = tmp.join("population-ply");
    std::fs::create_dir_all(&ply).unwrap();
    for (name, mesh) in population
        .names
        .iter()
        .zip(population.meshes.held().unwrap())
    {
        io::write_mesh(&ply.join(name.replace(".obj", ".ply")), mesh).unwrap();
    }
    let population = Population::from_directory(
        &ply,
        Some(&folder.join("template/base.obj")),
        None,
        Some(LengthUnit::Decimetre),
    )
    .unwrap();
    let from_ply =
        run_experiment(&population, &small_experiment(tmp.join("experiment-ply"))).unwrap();
    assert_eq!(from_ply.table, summary.table);

    // The files never held (read again on every pass, or kept from the
    // first read within the budget; the blocked exact fit): the held
    // numbers to rounding, as derived in the posed test below.
    let unread =
        Population::from_directory_unread(&folder, None, Some(&folder.join("targets.csv")), None)
            .unwrap();
    assert!(!unread.meshes.is_held());
    let streamed = ExperimentOptions {
        route: Route::Streamed,
        ..small_experiment(tmp.join("experiment-streamed"))
    };
    tables_agree(&summary, &run_experiment(&unread, &streamed).unwrap(), 1e-8);

    // A file that goes bad between passes is named, never skipped.
    std::fs::write(folder.join("body0003.obj"), "v 0 0 0\nf 1 1 1\n").unwrap();
    let error = run_experiment(&unread, &streamed).unwrap_err().to_string();
    assert!(error.contains("body0003.obj"), "{error}");
}

#[test]
fn bad_options_are_typed_errors() {
    let tmp = common::Scratch::new("reproduce-options");
    let options = ReproduceOptions {
        bodies: 3,
        ..ReproduceOptions::default()
    };
    assert!(matches!(
        reproduce(&options),
        Err(ReproduceError::Experiment(_))
    ));
    let mut options = ReproduceOptions::default();
    options.experiment.test_fraction = 1.5;
    assert!(matches!(
        reproduce(&options),
        Err(ReproduceError::Experiment(_))
    ));
    let options = ReproduceOptions {
        data: "/nonexistent".into(),
        bodies: 20,
        experiment: ExperimentOptions {
            out: tmp.join("none"),
            ..ExperimentOptions::default()
        },
        ..ReproduceOptions::default()
    };
    assert!(matches!(
        reproduce(&options),
        Err(ReproduceError::MakeHuman(_))
    ));
    // The assets are read before anything is made: a failure leaves nothing.
    assert!(!options.experiment.out.exists());
}

#[test]
fn a_small_posed_reproduction_writes_its_poses_the_halfway_comparison_and_the_factored_section() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    let tmp = common::Scratch::new("reproduce-posed");
    let out = tmp.join("reproduce-posed");
    let options = ReproduceOptions {
        data,
        bodies: 12,
        seed: 3,
        pose_spread: Some(0.5),
        experiment: small_experiment(out.clone()),
    };
    let summary = reproduce(&options).unwrap();
    let poses = lie_shapes::app::makehuman::read_pose_table(&out.join("poses.csv")).unwrap();
    assert_eq!(poses.len(), 12);
    assert!(out.join("halfway.png").is_file());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("posed with spread 0.5"), "{report}");
    let halfway = &report[report.find("## Posed bodies").expect("the halfway section")..];
    for method in [
        "PGA (Lie)",
        "PCA (Lie matrices)",
        "PCA (Sumner-Popovic)",
        "PCA (regularized)",
    ] {
        assert!(
            halfway.contains(&format!("| {method} |")),
            "{method}: {halfway}"
        );
    }
    assert!(!halfway.to_lowercase().contains("nan"), "{halfway}");
    factored_section_holds(&report, &summary, &out);
    // One report builder: every section in one file, the timings last (with
    // the posed stages' rows), written once.
    let sections: Vec<&str> = report.lines().filter(|l| l.starts_with("## ")).collect();
    assert_eq!(sections.last(), Some(&"## Timings"), "{sections:?}");
    assert_eq!(sections.iter().filter(|s| **s == "## Timings").count(), 1);
    let timings = &report[report.find("## Timings").unwrap()..];
    for stage in ["| population |", "| factored: fit PGA |", "| halfway |"] {
        assert!(timings.contains(stage), "{stage}: {timings}");
    }

    // The streamed route on the same population: the bodies made once and
    // kept (12 fit the budget), and, 6 training bodies being few, the
    // blocked exact fit: the held route's Lie mean bit for bit, and the PGA
    // of a Gram matrix whose entries are the same dot products summed in
    // another order (d = 160,536 terms: gamma_d = 3.6e-11 of their size).
    // A cell, an RMS of reconstructions, moves with the directions and
    // coefficients by a few gamma_d of the tangents' size (below 1):
    // 1e-9 relative bounds it with a margin. The halfway section does not
    // depend on the fits.
    let streamed_out = tmp.join("reproduce-posed-streamed");
    let streamed = reproduce(&ReproduceOptions {
        experiment: ExperimentOptions {
            route: Route::Streamed,
            ..small_experiment(streamed_out.clone())
        },
        ..options.clone()
    })
    .unwrap();
    tables_agree(&summary, &streamed, 1e-9);
    let streamed_report = std::fs::read_to_string(streamed_out.join("report.md")).unwrap();
    assert!(
        streamed_report.contains("Fits: streamed") && report.contains("Fits: held"),
        "{streamed_report}"
    );
    assert!(
        streamed_report.contains("the exact fit in bounded memory")
            && streamed_report.contains("the first 12 meshes kept in memory"),
        "{streamed_report}"
    );
    let section = |text: &str| {
        let start = text.find("## Posed bodies: halfway").unwrap();
        let end = text.find("## Posed bodies: pose and shape").unwrap();
        text[start..end].to_string()
    };
    assert_eq!(section(&streamed_report), section(&report));

    // A posed folder's targets are its bodies' measurements at rest: the
    // unposed folder's, byte for byte.
    let assets = lie_shapes::app::makehuman::Assets::load(&options.data).unwrap();
    let rig = lie_shapes::app::makehuman::Rig::load(&options.data).unwrap();
    let parameters = read_parameters(&out.join("population.csv")).unwrap();
    let (rest_folder, posed_folder) = (tmp.join("rest"), tmp.join("posed"));
    for folder in [&rest_folder, &posed_folder] {
        std::fs::create_dir_all(folder).unwrap();
    }
    write_population(&assets, &parameters, &rest_folder, MeshFormat::Obj).unwrap();
    lie_shapes::app::reproduce::write_posed_population(
        &assets,
        &rig,
        &parameters,
        &poses,
        &posed_folder,
        MeshFormat::Ply,
    )
    .unwrap();
    let targets =
        |folder: &std::path::Path| std::fs::read_to_string(folder.join("targets.csv")).unwrap();
    // The same rows, the files named in each folder's format.
    assert_eq!(
        targets(&posed_folder).replace(".ply,", ".obj,"),
        targets(&rest_folder)
    );
    // The posed folder is binary PLY: the same meshes a folder reader gives
    // back, bit for bit, as the OBJ of the rest folder's are.
    let posed = io::read_mesh(&posed_folder.join("body0001.ply")).unwrap();
    let rest = io::read_mesh(&rest_folder.join("body0001.obj")).unwrap();
    assert_ne!(posed, rest);
    let listed = Population::from_directory(&posed_folder, None, None, None).unwrap();
    assert_eq!(listed.names[1], "body0001.ply");
    assert_eq!(listed.meshes.get(&listed.template, 1..2).unwrap()[0], posed);
    std::fs::remove_dir_all(&out).unwrap();
    std::fs::remove_dir_all(&streamed_out).unwrap();
}

/// That two runs' Table 1 and variance ratios agree within `relative`.
fn tables_agree(
    a: &experiment::ExperimentSummary,
    b: &experiment::ExperimentSummary,
    relative: f64,
) {
    assert_eq!(a.table.len(), b.table.len());
    for ((k, row), (k_b, row_b)) in a.table.iter().zip(&b.table) {
        assert_eq!(k, k_b);
        for ((train, test), (train_b, test_b)) in row.iter().zip(row_b) {
            for (x, y) in [(train, train_b), (test, test_b)] {
                assert!(
                    (x - y).abs() <= relative * x.abs(),
                    "k = {k}: {x} against {y}"
                );
            }
        }
    }
    assert_eq!(a.variance_ratios, b.variance_ratios);
}

/// The numbers of a markdown table row that starts with `first`, after it.
fn row_numbers(text: &str, first: &str) -> Vec<f64> {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("| {first} |")))
        .unwrap_or_else(|| panic!("no row {first}: {text}"));
    line.split('|')
        .skip(2)
        .filter_map(|c| c.trim().parse::<f64>().ok())
        .collect()
}

/// The factored section of a posed run: its stages timed, its tables
/// complete and finite, and the relations that the factoring must show.
fn factored_section_holds(
    report: &str,
    summary: &lie_shapes::app::reproduce::ReproduceSummary,
    out: &std::path::Path,
) {
    let section = &report[report
        .find("## Posed bodies: pose and shape factored")
        .expect("the factored section")..];
    assert!(out.join("factored_transfer.png").is_file());
    for stage in [
        "factored: fit PGA",
        "factored: Table 1",
        "factored: pose transfer",
    ] {
        assert!(summary.timings.iter().any(|(s, _)| s == stage), "{stage}");
        assert!(
            report.contains(&format!("| {stage} |")),
            "{stage} in the timing table"
        );
    }
    for k in [2, 4] {
        // PGA posed, PCA posed, then the six factored and unposed columns.
        let row = row_numbers(section, &k.to_string());
        assert_eq!(row.len(), 8, "k = {k}: {row:?}");
        assert!(row.iter().all(|x| x.is_finite() && *x > 0.0), "{row:?}");
        // The first two columns are the main Table 1's held-out PGA and PCA
        // (Lie matrices) cells, which the summary holds: the same numbers
        // to the report's three decimals.
        let (_, main) = summary
            .table
            .iter()
            .find(|(row_k, _)| *row_k == k)
            .expect("k in the main table");
        for (column, encoding) in [(0, Encoding::Lie), (1, Encoding::LieMatrices)] {
            let at = summary.methods.iter().position(|&m| m == encoding).unwrap();
            let printed: f64 = format!("{:.3}", main[at].1).parse().unwrap();
            assert_eq!(row[column], printed, "k = {k}, {encoding:?}");
        }
        // Composing the pose away leaves the components to shape: the
        // factored PGA with the known pose beats PGA on the posed bodies, and
        // the unposed bodies' model (the bound) beats it.
        assert!(
            row[2] < row[0],
            "k = {k}: factored {} vs posed {}",
            row[2],
            row[0]
        );
        assert!(
            row[6] < row[2],
            "k = {k}: unposed {} vs factored {}",
            row[6],
            row[2]
        );
    }
    let wrong_shape = row_numbers(section, "B's own body (the wrong shape: reference)");
    let transferred = row_numbers(section, "A's shape part reposed (no model)");
    assert_eq!(transferred.len(), 4);
    // A's shape in B's pose is nearer the rig's truth than B's body is.
    assert!(transferred[0] < wrong_shape[0] && transferred[1] < wrong_shape[1]);
}

#[test]
fn a_small_spread_sweep_writes_one_run_per_spread_and_the_sweep() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    let tmp = common::Scratch::new("reproduce-sweep");
    let out = tmp.join("reproduce-sweep");
    let options = ReproduceOptions {
        data,
        bodies: 10,
        seed: 2,
        pose_spread: None,
        experiment: small_experiment(out.clone()),
    };
    let (runs, report) =
        lie_shapes::app::pose_sweep::pose_spread_sweep(&options, &[0.0, 1.0]).unwrap();
    assert_eq!(runs.len(), 2);
    assert!(out.join("spread-0/report.md").is_file() && out.join("spread-1/poses.csv").is_file());
    assert!(out.join("sweep.png").is_file());
    let text = std::fs::read_to_string(report).unwrap();
    // One row per spread and component count.
    let rows = text
        .lines()
        .filter(|l| l.starts_with("| 0 |") || l.starts_with("| 1 |"))
        .count();
    assert_eq!(rows, 2 * runs[0].1.table.len(), "{text}");
    // The same shapes at spread 0 are the rest bodies: the sweep's first run
    // is the unposed experiment, and full poses make every method's
    // held-out error larger (rotations add variation the components must carry).
    for (rest, posed) in runs[0].1.table.iter().zip(&runs[1].1.table) {
        for (m, (a, b)) in rest.1.iter().zip(&posed.1).enumerate() {
            assert!(
                b.1 > a.1,
                "k = {}, method {m}: {} at spread 1 vs {} at rest",
                rest.0,
                b.1,
                a.1
            );
        }
    }
    std::fs::remove_dir_all(&out).unwrap();
}
