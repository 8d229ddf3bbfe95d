//! The `lie-bodies` program on argument vectors drawn from its subcommands'
//! real options, hostile values and small crafted meshes, run in-process in
//! a scratch folder: no panic, no abort, and a failed run leaves every file
//! of the folder as it was (no half-written, overwritten or left-over output).

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_shapes::app::cli::{CliError, run};
use lie_shapes::testing::scene::{Entry, snapshot, write_crafted_inputs};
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
        write_crafted_inputs(&dir, 6, 0.3).unwrap();
        std::fs::write(dir.join("targets.csv"), "file,size\nm0.obj,1\nm1.obj,2\n").unwrap();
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

/// Puts the folder back as `before` was (after a run that succeeded).
fn restore(dir: &Path, before: &BTreeMap<PathBuf, Entry>) {
    let now = snapshot(dir).unwrap();
    for path in now.keys().rev() {
        if !before.contains_key(path) {
            if path.is_dir() {
                let _ = std::fs::remove_dir_all(path);
            } else {
                let _ = std::fs::remove_file(path);
            }
        }
    }
    for (path, entry) in before {
        match entry {
            Entry::Folder => std::fs::create_dir_all(path).unwrap(),
            Entry::File(b) if now.get(path) != Some(entry) => {
                let _ = std::fs::remove_dir_all(path);
                std::fs::write(path, b).unwrap();
            }
            Entry::File(_) | Entry::Link(_) => {}
        }
    }
}

/// The first values of [`VALUES`] are paths (so is the targets table): they
/// are made absolute, inside the scratch folder (the fuzzer's own working
/// folder is not touched).
const PATH_VALUES: usize = 20;

fn is_path(index: usize) -> bool {
    index < PATH_VALUES || VALUES[index].ends_with(".csv")
}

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
            let index = (b & 0x7f) as usize % VALUES.len();
            let value = VALUES[index];
            args.push(if is_path(index) {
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
    let before = snapshot(dir).unwrap();
    let outcome = run(&args, &mut std::io::sink());
    let after = snapshot(dir).unwrap();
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
                let inputs = |m: &BTreeMap<PathBuf, Entry>| {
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
