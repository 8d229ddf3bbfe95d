//! The `lie-bodies` program on argument vectors drawn from its subcommands'
//! real options, hostile values and small crafted meshes, run in-process in
//! a scratch folder: no panic, no abort, and a failed run leaves every file
//! of the folder as it was (no half-written, overwritten or left-over output).

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::app::cli::{CliError, run};
use lie_shapes::io;
use lie_shapes::testing::octahedron;
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

const SUBCOMMANDS: [&str; 9] = [
    "fit",
    "project",
    "synthesize",
    "distance",
    "interpolate",
    "population",
    "reproduce",
    "--help",
    "experiment",
];

const OPTIONS: [&str; 21] = [
    "--components",
    "--steps",
    "--extrapolate",
    "--coefficients",
    "-o",
    "--output",
    "--out",
    "--force",
    "--template",
    "--model",
    "--data",
    "--bodies",
    "--test-fraction",
    "--table-bodies",
    "--n",
    "--seed",
    "--encoding",
    "--methods",
    "--targets",
    "--unit",
    "--parameters",
];

const VALUES: [&str; 49] = [
    "meshes",
    "meshes/m0.obj",
    "meshes/m1.obj",
    "meshes/m2.obj",
    "degenerate.obj",
    "seven.obj",
    "garbage.obj",
    "missing.obj",
    "model.lsm",
    "old",
    "old/report.md",
    "old.obj",
    "new.obj",
    "new.ply",
    "new.stl",
    "newdir",
    ".",
    "old/..",
    "assets",
    "nowhere",
    "",
    "0",
    "1",
    "2",
    "3",
    "-1",
    "-5",
    "0.5",
    "0.001",
    "1e308",
    "nan",
    "inf",
    "-inf",
    "1,,2",
    "-1,0.5",
    ",",
    "1000000",
    "10001",
    "18446744073709551616",
    "lie",
    "sumner-popovic",
    "regularized",
    "lie-matrices",
    "--",
    "lie,lie",
    "metre",
    "furlong",
    "targets.csv",
    "1,2",
];

/// The scratch folder, made once: registered octahedra, a degenerate mesh,
/// one with a vertex too many, a garbage file, a fitted model, an earlier
/// run's output folder and file, and a crafted (incomplete) asset folder.
fn scene() -> &'static Path {
    static SCENE: OnceLock<PathBuf> = OnceLock::new();
    SCENE.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("lie-fuzz-cli-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("meshes")).unwrap();
        for k in 0..6 {
            io::write_mesh(
                &dir.join(format!("meshes/m{k}.obj")),
                &octahedron(1.0 + 0.3 * k as f64),
            )
            .unwrap();
        }
        let base = octahedron(1.0);
        let mut v = base.vertices().to_vec();
        v[2] = v[0];
        std::fs::write(dir.join("degenerate.obj"), obj(&v, base.triangles())).unwrap();
        let mut v = base.vertices().to_vec();
        v.push(Vector3::new(5.0, 5.0, 5.0));
        std::fs::write(dir.join("seven.obj"), obj(&v, base.triangles())).unwrap();
        std::fs::write(dir.join("garbage.obj"), "v 1 2\nf 1 2 3\n").unwrap();
        std::fs::write(dir.join("targets.csv"), "file,size\nm0.obj,1\nm1.obj,2\n").unwrap();
        std::fs::create_dir_all(dir.join("old")).unwrap();
        std::fs::write(dir.join("old/report.md"), "an earlier run").unwrap();
        std::fs::write(dir.join("old.obj"), "an earlier mesh").unwrap();
        std::fs::create_dir_all(dir.join("assets")).unwrap();
        io::write_mesh(&dir.join("assets/base.obj"), &base).unwrap();
        // Only the crafted assets may be found: the real ones (named by the
        // environment) would make `reproduce` run for minutes.
        // SAFETY: the setup runs once, before any other thread of this process
        // reads the environment.
        unsafe { std::env::remove_var("LIE_SHAPES_DATA") };
        // Outputs a command writes by default (`lie-bodies-out`, say) land
        // here too, not in the folder the fuzzer was started from.
        std::env::set_current_dir(&dir).unwrap();
        let at = |name: &str| dir.join(name).to_string_lossy().into_owned();
        run(
            [
                "lie-bodies",
                "fit",
                &at("meshes"),
                "--components",
                "2",
                "-o",
                &at("model.lsm"),
            ],
            &mut std::io::sink(),
        )
        .unwrap();
        dir
    })
}

fn obj(vertices: &[Vector3<f64>], triangles: &[[u32; 3]]) -> String {
    let mut text = String::new();
    for v in vertices {
        text.push_str(&format!("v {} {} {}\n", v.x, v.y, v.z));
    }
    for t in triangles {
        text.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    text
}

/// Every file and folder under `dir` (hidden ones too), files with their bytes.
fn files(dir: &Path) -> BTreeMap<PathBuf, Option<Vec<u8>>> {
    let mut all = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(folder) = stack.pop() {
        for entry in std::fs::read_dir(&folder).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                all.insert(path.clone(), None);
                stack.push(path);
            } else {
                let bytes = std::fs::read(&path).unwrap();
                all.insert(path, Some(bytes));
            }
        }
    }
    all
}

/// Puts the folder back as `before` was (after a run that succeeded).
fn restore(dir: &Path, before: &BTreeMap<PathBuf, Option<Vec<u8>>>) {
    let now = files(dir);
    for path in now.keys().rev() {
        if !before.contains_key(path) {
            if path.is_dir() {
                let _ = std::fs::remove_dir_all(path);
            } else {
                let _ = std::fs::remove_file(path);
            }
        }
    }
    for (path, bytes) in before {
        match bytes {
            None => std::fs::create_dir_all(path).unwrap(),
            Some(b) if now.get(path) != Some(&Some(b.clone())) => {
                let _ = std::fs::remove_dir_all(path);
                std::fs::write(path, b).unwrap();
            }
            Some(_) => {}
        }
    }
}

/// The values that are paths: they are made absolute, inside the scratch
/// folder (the fuzzer's own working folder is not touched).
const PATHS: [&str; 21] = [
    "meshes",
    "meshes/m0.obj",
    "meshes/m1.obj",
    "meshes/m2.obj",
    "degenerate.obj",
    "seven.obj",
    "garbage.obj",
    "missing.obj",
    "model.lsm",
    "old",
    "old/report.md",
    "old.obj",
    "new.obj",
    "new.ply",
    "new.stl",
    "newdir",
    ".",
    "old/..",
    "assets",
    "nowhere",
    "targets.csv",
];

/// The argument vector (every path in it inside the scratch folder): the first byte picks the subcommand, then each byte
/// an option (high bit clear) or a value (high bit set), a byte of 255
/// taking the next bytes up to a 0 as raw text.
fn arguments(data: &[u8], dir: &Path) -> Vec<String> {
    let inside = |name: &str| dir.join(name).to_string_lossy().into_owned();
    let mut args = vec!["lie-bodies".to_string()];
    let Some((&first, mut rest)) = data.split_first() else {
        return args;
    };
    args.push(SUBCOMMANDS[first as usize % SUBCOMMANDS.len()].to_string());
    while let Some((&b, tail)) = rest.split_first() {
        rest = tail;
        if b == 255 {
            let end = rest.iter().position(|&c| c == 0).unwrap_or(rest.len());
            // Raw text stays a name inside the scratch folder: with --force an
            // output folder is replaced whole, and "/home" must never be one.
            let raw = String::from_utf8_lossy(&rest[..end.min(64)]).replace(['/', '\\'], "_");
            args.push(inside(if raw == ".." { "_" } else { &raw }));
            rest = &rest[end.min(rest.len())..];
        } else if b & 0x80 == 0 {
            args.push(OPTIONS[b as usize % OPTIONS.len()].to_string());
        } else {
            let value = VALUES[(b & 0x7f) as usize % VALUES.len()];
            let path_like = PATHS.contains(&value);
            args.push(if path_like {
                inside(value)
            } else {
                value.to_string()
            });
        }
        if args.len() > 16 {
            break;
        }
    }
    args
}

fuzz_target!(|data: &[u8]| {
    let dir = scene();
    let args = arguments(data, dir);
    let before = files(dir);
    let outcome = run(&args, &mut std::io::sink());
    let after = files(dir);
    let leftovers: Vec<&PathBuf> = after
        .keys()
        .filter(|p| p.to_string_lossy().contains(".lie-"))
        .collect();
    assert!(leftovers.is_empty(), "{args:?} left {leftovers:?}");
    match outcome {
        Err(CliError::Usage(_) | CliError::Failed(_)) => {
            assert!(after == before, "{args:?} failed but changed the folder");
        }
        Ok(()) => {
            // Only synthesize may write a mesh over a non-input (with --force);
            // no run that succeeded may change the meshes it read.
            if args[1] != "synthesize" {
                let meshes = dir.join("meshes");
                let inputs = |m: &BTreeMap<PathBuf, Option<Vec<u8>>>| {
                    m.iter()
                        .filter(|(p, _)| p.starts_with(&meshes))
                        .map(|(p, b)| (p.clone(), b.clone()))
                        .collect::<Vec<_>>()
                };
                assert!(
                    inputs(&after) == inputs(&before),
                    "{args:?} changed its inputs"
                );
            }
            restore(dir, &before);
        }
    }
});
