//! The `lie-bodies` program's subcommands, run as a user would.
#![cfg(feature = "app")]

mod common;

use common::octahedron;
use lie_shapes::{DeformationTemplate, Encoding, ShapeModel, geodesic_distance, io};
use lie_stats::ComponentCount;
use std::path::Path;

/// `|a - b|` within `relative` of the larger magnitude (and of 1e-300).
fn close(a: f64, b: f64, relative: f64) -> bool {
    (a - b).abs() <= relative * a.abs().max(b.abs()).max(1e-300)
}
use std::process::Command;

fn lie_bodies(args: &[&str]) -> (bool, String, String) {
    let output = Command::new(env!("CARGO_BIN_EXE_lie-bodies"))
        .args(args)
        .env_remove("LIE_SHAPES_DATA")
        .output()
        .unwrap();
    (
        output.status.success(),
        String::from_utf8_lossy(&output.stdout).into(),
        String::from_utf8_lossy(&output.stderr).into(),
    )
}

#[test]
fn missing_assets_are_one_line_and_a_failure() {
    let dir = common::Scratch::new("cli-empty");
    let (ok, _, err) = lie_bodies(&[
        "reproduce",
        "--data",
        dir.to_str().unwrap(),
        "--bodies",
        "20",
    ]);
    assert!(!ok);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("scripts/fetch-assets.sh"), "{err}");
}

#[test]
fn fit_project_synthesize_distance_interpolate() {
    let dir = common::Scratch::new("cli");
    let meshes = dir.join("meshes");
    std::fs::create_dir_all(&meshes).unwrap();
    for k in 0..6 {
        io::write_mesh(
            &meshes.join(format!("m{k}.obj")),
            &octahedron(1.0 + 0.2 * k as f64),
        )
        .unwrap();
    }
    let model = dir.join("model.lsm");
    let p = |path: &Path| path.to_str().unwrap().to_string();
    let (ok, out, err) = lie_bodies(&["fit", &p(&meshes), "--components", "2", "-o", &p(&model)]);
    assert!(ok, "{err}");
    assert!(out.contains("2 components"), "{out}");
    // The program's model is the library's fit of the same meshes (the
    // program streams its fit: the same sums in another order, so equal to
    // rounding, 1e-9 relative).
    let read: Vec<_> = (0..6)
        .map(|k| io::read_mesh(&meshes.join(format!("m{k}.obj"))).unwrap())
        .collect();
    let saved = ShapeModel::load(&model).unwrap();
    let library =
        common::fit_meshes(&read[0], &read, Encoding::Lie, ComponentCount::Count(2)).unwrap();
    assert_eq!(saved.template(), library.template());
    assert_eq!(saved.component_count(), 2);
    for (a, b) in saved.eigenvalues().iter().zip(library.eigenvalues()) {
        assert!(
            close(*a, b, 1e-9),
            "eigenvalue {a:e} against the library's {b:e}"
        );
    }
    assert!(close(
        saved.total_variance(),
        library.total_variance(),
        1e-9
    ));
    let (ok, out, err) =
        lie_bodies(&["project", "--model", &p(&model), &p(&meshes.join("m3.obj"))]);
    assert!(ok, "{err}");
    // The printed coefficients (6 decimals) are the library's projection.
    let printed: Vec<f64> = out
        .trim()
        .rsplit(": ")
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let projected = saved.project(&read[3]).unwrap();
    assert_eq!(printed.len(), 2, "{out}");
    for (a, b) in printed.iter().zip(&projected) {
        assert!((a - b).abs() <= 5e-7, "printed {a}, the library {b}");
    }
    // The octahedra differ only in size (k = 3 is 1.6 times m0): a model of
    // them has a non-zero first coefficient for m3.
    assert!(projected[0].abs() > 1e-3, "{projected:?}");
    let synthesized = dir.join("new.ply");
    let (ok, _, err) = lie_bodies(&[
        "synthesize",
        "--model",
        &p(&model),
        "--coefficients",
        "0.1,-0.05",
        "-o",
        &p(&synthesized),
    ]);
    assert!(ok, "{err}");
    // The written mesh is the library's synthesis (binary PLY: bit for bit).
    assert_eq!(
        io::read_mesh(&synthesized).unwrap(),
        saved.synthesize(&[0.1, -0.05]).unwrap()
    );
    let (ok, out, _) = lie_bodies(&[
        "distance",
        &p(&meshes.join("m0.obj")),
        &p(&meshes.join("m5.obj")),
    ]);
    assert!(ok);
    // The printed distance is the library's, exactly (printed to round-trip),
    // and for octahedra scaled by 1 and 2 it is the scale's log times the
    // Frobenius norm's factor: not zero.
    let printed: f64 = out.trim().parse().unwrap();
    let template = DeformationTemplate::new(&read[0]).unwrap();
    let library = geodesic_distance(&template, &read[0], &read[5]).unwrap();
    assert_eq!(
        printed.to_bits(),
        library.to_bits(),
        "{printed} against {library}"
    );
    assert!(printed > 0.1, "{printed}");
    let path = dir.join("path");
    let (ok, out, err) = lie_bodies(&[
        "interpolate",
        &p(&meshes.join("m0.obj")),
        &p(&meshes.join("m5.obj")),
        "--steps",
        "4",
        "--extrapolate",
        "0.5",
        "-o",
        &p(&path),
    ]);
    assert!(ok, "{err}");
    assert!(out.starts_with("4 meshes"), "{out}");
    // The ends of the path (t = -0.5 and 1.5) are the library's.
    let ts = [-0.5, 1.5];
    let solver = lie_shapes::Reconstructor::new(&read[0]).unwrap();
    let ends = lie_shapes::interpolate_meshes(&template, &solver, &read[0], &read[5], &ts).unwrap();
    let mut written: Vec<_> = std::fs::read_dir(&path)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    written.sort();
    assert_eq!(written.len(), 4);
    for (file, expected) in [&written[0], &written[3]].into_iter().zip(&ends) {
        let mesh = io::read_mesh(file).unwrap();
        let off = mesh
            .vertices()
            .iter()
            .zip(expected.vertices())
            .map(|(a, b)| (a - b).amax())
            .fold(0.0, f64::max);
        assert!(off < 1e-12, "{}: {off:e}", file.display());
    }
    let (ok, _, err) = lie_bodies(&[
        "synthesize",
        "--model",
        &p(&model),
        "--coefficients",
        "x",
        "-o",
        &p(&synthesized),
    ]);
    assert!(!ok && err.contains("'x' is not a number"), "{err}");
    // Rust parses "nan" and "inf" as numbers: the library refuses them.
    for bad in ["nan,0", "0.1,inf", "-inf"] {
        let (ok, _, err) = lie_bodies(&[
            "synthesize",
            "--model",
            &p(&model),
            &format!("--coefficients={bad}"),
            "-o",
            &p(&dir.join("refused.obj")),
        ]);
        assert!(!ok && err.contains("is not finite"), "{bad}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(!dir.join("refused.obj").exists());
    }
    for bad in ["nan", "inf", "1e308"] {
        let (ok, _, err) = lie_bodies(&[
            "interpolate",
            &p(&meshes.join("m0.obj")),
            &p(&meshes.join("m5.obj")),
            "--extrapolate",
            bad,
            "-o",
            &p(&dir.join("refused")),
        ]);
        let expected = if bad == "1e308" {
            "leaves the floating-point range"
        } else {
            "expected a finite number >= 0"
        };
        assert!(!ok && err.contains(expected), "{bad}: {err}");
        assert!(!dir.join("refused").exists());
    }
    let (ok, _, err) = lie_bodies(&[
        "project",
        "--model",
        &p(&meshes.join("m0.obj")),
        &p(&meshes.join("m0.obj")),
    ]);
    assert!(!ok && err.contains("LIESHAPE"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_posed_population_is_reproducible_from_its_files() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    use lie_shapes::app::makehuman::{Assets, Rig, read_parameters, read_pose_table};
    let dir = common::Scratch::new("cli-posed");
    let p = |path: &Path| path.to_str().unwrap().to_string();
    let (ok, out, err) = lie_bodies(&[
        "population",
        "--n",
        "3",
        "--seed",
        "4",
        "-o",
        &p(&dir),
        "--data",
        &p(&data),
        "--posed",
        "--pose-spread",
        "0.3",
    ]);
    assert!(ok, "{err}");
    assert!(out.contains("poses.csv"), "{out}");
    let assets = Assets::load(&data).unwrap();
    let rig = Rig::load(&data).unwrap();
    let parameters = read_parameters(&dir.join("parameters.csv")).unwrap();
    let poses = read_pose_table(&dir.join("poses.csv")).unwrap();
    assert_eq!((parameters.len(), poses.len()), (3, 3));
    let written = io::read_mesh(&dir.join("body0002.obj")).unwrap();
    let rebuilt = rig
        .pose_body(&assets, &parameters[2], &poses[2], 2)
        .unwrap();
    // The parameter table holds 6 decimals: a parameter moves by up to 5e-7,
    // a vertex by at most (its targets' offsets, < 1 dm) x that.
    let error = written
        .vertices()
        .iter()
        .zip(rebuilt.vertices())
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(error < 1e-5, "{error:e} dm");
    let (ok, _, err) = lie_bodies(&[
        "population",
        "--n",
        "1",
        "-o",
        &p(&dir),
        "--data",
        &p(&data),
        "--posed",
        "--pose-spread",
        "2",
    ]);
    assert!(!ok && err.contains("spread"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn experiment_on_a_folder_of_meshes_writes_the_report() {
    let dir = common::Scratch::new("cli-experiment");
    let meshes = dir.join("scans");
    std::fs::create_dir_all(&meshes).unwrap();
    let mut targets = String::from("file,stretch\n");
    for k in 0..8 {
        let stretch = 1.0 + 0.1 * k as f64 + 0.03 * (k * k % 5) as f64;
        let name = format!("s{k}.{}", if k % 2 == 0 { "obj" } else { "ply" });
        io::write_mesh(&meshes.join(&name), &octahedron(stretch)).unwrap();
        targets.push_str(&format!("{name},{stretch}\n"));
    }
    let table = dir.join("targets.csv");
    std::fs::write(&table, targets).unwrap();
    let out = dir.join("out");
    let p = |path: &Path| path.to_str().unwrap().to_string();
    let (ok, stdout, err) = lie_bodies(&[
        "experiment",
        &p(&meshes),
        "--targets",
        &p(&table),
        "--components",
        "1,2",
        "--methods",
        "lie,sumner-popovic",
        "--out",
        &p(&out),
    ]);
    assert!(ok, "{err}");
    assert!(stdout.contains("PGA (Lie)"), "{stdout}");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("Ratio Euclidean / Lie"), "{report}");
    assert!(report.contains("| stretch | PGA (Lie) |"), "{report}");
    assert!(report.contains("unit: metre"), "{report}");
    for file in [
        "table1.png",
        "figure6.png",
        "figure4_directions.png",
        "meshes/mean.obj",
    ] {
        assert!(out.join(file).is_file(), "{file} missing");
    }
    // A table that misses a mesh is refused, naming the table and the mesh.
    std::fs::write(&table, "file,stretch\ns0.obj,1\n").unwrap();
    let (ok, _, err) = lie_bodies(&["experiment", &p(&meshes), "--targets", &p(&table)]);
    assert!(!ok);
    assert!(
        err.contains("targets.csv") && err.contains("no row for `s1.ply`"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
