//! The `lie-bodies` program under hostile use. One table of refusals, run in
//! a scene folder of crafted inputs: each command line must end with its exit
//! code (2 for a command line that does not parse, 1 for a run that failed),
//! no panic or abort, a message that holds the given parts and no
//! placeholder (a `mesh N:` index, `line 0`, NaN, a staging name, a
//! byte-order mark, a 30-digit number), one line, and every file of the
//! scene exactly as before. Then the scenarios a table cannot hold: signals,
//! killed runs, two runs at once, memory limits, and hostile input that must
//! be accepted.
#![cfg(feature = "app")]

mod common;
mod model_file;

use common::{grid, octahedron, warps};
use lie_shapes::io;
use lie_shapes::testing::scene::{Entry, snapshot, write_crafted_inputs, write_raw_obj};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A scene: a folder of crafted inputs and the outputs of earlier good runs.
struct Scene {
    dir: PathBuf,
}

/// A folder of `n` registered octahedra (`m00.obj`...), mesh `k` scaled by
/// `scale(k)`.
fn mesh_folder(dir: &Path, n: usize, scale: impl Fn(usize) -> f64) {
    std::fs::create_dir_all(dir).unwrap();
    for k in 0..n {
        let stretch = 1.0 + 0.1 * k as f64 + 0.03 * ((k * k) % 5) as f64;
        let mesh = octahedron(stretch);
        let s = scale(k);
        let vertices: Vec<_> = mesh
            .vertices()
            .iter()
            .map(|v| {
                let wobble = nalgebra::Vector3::new(1.0, 1.0 + 0.05 * (k as f64).sin(), 1.0);
                v.component_mul(&wobble) * s
            })
            .collect();
        write_raw_obj(
            &dir.join(format!("m{k:02}.obj")),
            &vertices,
            mesh.triangles(),
        )
        .unwrap();
    }
}

#[cfg(unix)]
fn link(target: &str, at: &Path) {
    std::os::unix::fs::symlink(target, at).unwrap();
}

impl Scene {
    fn new(name: &str) -> Scene {
        let dir = std::env::temp_dir().join(format!("lie-hostile-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // The shared inputs: meshes/, degenerate.obj (a zero edge),
        // seven.obj (a vertex more), garbage.obj, old/, old.obj, assets/.
        write_crafted_inputs(&dir, 4, 0.2).unwrap();
        let at = |name: &str| dir.join(name);
        let base = octahedron(1.0);
        // The same vertices, one triangle's corners in another order.
        let mut t = base.triangles().to_vec();
        t[0] = [t[0][1], t[0][2], t[0][0]];
        write_raw_obj(&at("othertopo.obj"), base.vertices(), &t).unwrap();
        std::fs::write(at("bomgarbage.obj"), "\u{feff}v 1 2\nf 1 2 3\n").unwrap();
        std::fs::write(at("afile"), "a plain file").unwrap();
        std::fs::write(at("old/step00000_t+0.000.obj"), "old mesh").unwrap();
        std::fs::create_dir_all(at("empty")).unwrap();
        // Population folders for `experiment`.
        mesh_folder(&at("scans"), 8, |_| 1.0);
        std::fs::create_dir_all(at("scans/template")).unwrap();
        std::fs::copy(at("scans/m00.obj"), at("scans/template/base.obj")).unwrap();
        std::fs::write(at("scans/unit.txt"), "decimetre\n").unwrap();
        mesh_folder(&at("huge"), 8, |k| if k == 7 { 1e200 } else { 1.0 });
        mesh_folder(&at("same"), 8, |_| 1.0);
        for k in 0..8 {
            std::fs::copy(at("scans/m00.obj"), at(&format!("same/m{k:02}.obj"))).unwrap();
        }
        mesh_folder(&at("degmesh"), 8, |_| 1.0);
        std::fs::copy(at("degenerate.obj"), at("degmesh/m04.obj")).unwrap();
        mesh_folder(&at("degtemplate"), 8, |_| 1.0);
        std::fs::create_dir_all(at("degtemplate/template")).unwrap();
        std::fs::copy(at("degenerate.obj"), at("degtemplate/template/t.obj")).unwrap();
        mesh_folder(&at("badunit"), 8, |_| 1.0);
        std::fs::write(at("badunit/unit.txt"), [0xff, 0xfe, b'm']).unwrap();
        mesh_folder(&at("unitdir"), 8, |_| 1.0);
        std::fs::create_dir_all(at("unitdir/unit.txt")).unwrap();
        mesh_folder(&at("furlong"), 8, |_| 1.0);
        std::fs::write(at("furlong/unit.txt"), "\u{feff}furlong\n").unwrap();
        mesh_folder(&at("templatefile"), 8, |_| 1.0);
        std::fs::write(at("templatefile/template"), "not a folder").unwrap();
        std::fs::write(at("norow.csv"), "\u{feff}file,h\nm00.obj,1\n").unwrap();
        #[cfg(unix)]
        {
            link("nowhere.obj", &at("dangling.obj"));
            mesh_folder(&at("danglingmesh"), 8, |_| 1.0);
            link("nowhere.obj", &at("danglingmesh/m99.obj"));
            mesh_folder(&at("danglingtemplate"), 8, |_| 1.0);
            link("nowhere", &at("danglingtemplate/template"));
            // A mesh read through a link into a folder with other files.
            mesh_folder(&at("linked"), 8, |_| 1.0);
            std::fs::create_dir_all(at("keep")).unwrap();
            std::fs::rename(at("linked/m07.obj"), at("keep/m07.obj")).unwrap();
            std::fs::write(at("keep/precious.txt"), "kept").unwrap();
            link("../keep/m07.obj", &at("linked/m07.obj"));
            link("empty", &at("emptylink"));
        }
        let scene = Scene { dir: dir.clone() };
        let fitted = scene.run(&["fit", "meshes", "--components", "2", "-o", "model.lsm"]);
        assert_eq!(fitted.code, 0, "{}", fitted.stderr);
        // A model whose diagonal metric has 5 weights, which do not divide
        // its 48 tangent coordinates: a valid checksum, refused by the reader.
        let bytes = std::fs::read(at("model.lsm")).unwrap();
        let layout = model_file::Layout::of(&bytes);
        let diagonal = model_file::diagonal_metric(&[1.0; 5]);
        let crafted = model_file::spliced(&bytes, layout.metric, 1, &diagonal);
        std::fs::write(at("diag5.lsm"), crafted).unwrap();
        scene
    }

    /// Runs the program in the scene's folder.
    fn run(&self, args: &[&str]) -> Outcome {
        self.run_with(args, &[])
    }

    /// Runs the program in the scene's folder after `setup` shell words
    /// (`ulimit -v N`, say) in a shell.
    fn run_with(&self, args: &[&str], limits: &[&str]) -> Outcome {
        let binary = env!("CARGO_BIN_EXE_lie-bodies");
        let mut command = if limits.is_empty() {
            let mut c = Command::new(binary);
            c.args(args);
            c
        } else {
            let mut c = Command::new("sh");
            c.arg("-c")
                .arg(format!("{}; exec \"$0\" \"$@\"", limits.join("; ")))
                .arg(binary)
                .args(args);
            c
        };
        let output = bounded(
            command
                .current_dir(&self.dir)
                .env_remove("LIE_SHAPES_DATA")
                .env_remove("RUST_BACKTRACE"),
            args,
        );
        let outcome = Outcome {
            code: output.status.code().unwrap_or(-1),
            stdout: String::from_utf8_lossy(&output.stdout).into(),
            stderr: String::from_utf8_lossy(&output.stderr).into(),
        };
        assert!(
            !outcome.stderr.contains("panicked") && ![101, 134, -1].contains(&outcome.code),
            "{args:?} crashed ({}): {}",
            outcome.code,
            outcome.stderr
        );
        outcome
    }

    /// Runs a refusal: `Err` saying what went wrong when the exit code, the
    /// message or the scene's files are not as the case says.
    fn check(&self, case: &Refusal, data: Option<&str>) -> Result<(), String> {
        let words: Vec<&str> = case
            .args
            .split(' ')
            .map(|w| if w == "''" { "" } else { w })
            .collect();
        let mut runs = vec![words.clone()];
        if case.forced {
            runs.push([&words[..], &["--force"]].concat());
        }
        for args in runs {
            let args: Vec<String> = args
                .iter()
                .map(|a| a.replace("{data}", data.unwrap_or("")))
                .collect();
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let before = files(&self.dir);
            let outcome = self.run(&args);
            let err = &outcome.stderr;
            let fail = |what: String| Err(format!("{args:?}: {what}\n  stderr: {err}"));
            if outcome.code != case.code {
                return fail(format!("exit {} (expected {})", outcome.code, case.code));
            }
            if let Some(part) = case.says.iter().find(|p| !err.contains(*p)) {
                return fail(format!("no '{part}' in the message"));
            }
            if let Some(bad) = placeholder(err) {
                return fail(format!("the message holds {bad}"));
            }
            if case.code == 1 && err.lines().count() != 1 {
                return fail("the message is not one line".into());
            }
            if files(&self.dir) != before {
                return fail("the scene's files changed".into());
            }
        }
        Ok(())
    }
}

/// The longest a run of the scene may take: every case is small or refused
/// before any work, so a run still going after this has lost a guard (the
/// disk check, say, would otherwise let `population --n 10000000` fill the
/// disk).
const RUN_LIMIT: std::time::Duration = std::time::Duration::from_secs(120);

/// Runs `command` to its end, killed (and the test failed) after
/// [`RUN_LIMIT`].
fn bounded(command: &mut Command, args: &[&str]) -> std::process::Output {
    let child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id().to_string();
    let (send, receive) = std::sync::mpsc::channel();
    std::thread::spawn(move || send.send(child.wait_with_output()));
    match receive.recv_timeout(RUN_LIMIT) {
        Ok(output) => output.unwrap(),
        Err(_) => {
            let _ = Command::new("kill").args(["-9", &pid]).status();
            panic!(
                "{args:?} still ran after {RUN_LIMIT:?} (a guard that refuses it before any work is gone?)"
            );
        }
    }
}

/// What a message must never hold: an index where a file name belongs, a
/// placeholder line, NaN, a staging or temporary name, a byte-order mark, a
/// number of 30 digits or more.
fn placeholder(message: &str) -> Option<String> {
    let words = [
        "18446744073709551615",
        "NaN",
        ".lie-",
        ".tmp",
        "line 0",
        "\u{feff}",
    ];
    if let Some(word) = words.iter().find(|w| message.contains(*w)) {
        return Some(format!("'{}'", word.escape_debug()));
    }
    let bytes = message.as_bytes();
    for (i, window) in bytes.windows(6).enumerate() {
        if window.starts_with(b"mesh ") && window[5].is_ascii_digit() {
            return Some(format!("an index '{}'", &message[i..i + 6]));
        }
    }
    let mut run = 0;
    for &b in bytes {
        run = if b.is_ascii_digit() { run + 1 } else { 0 };
        if run >= 30 {
            return Some("a 30-digit number".into());
        }
    }
    None
}

impl Drop for Scene {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

struct Outcome {
    code: i32,
    stdout: String,
    stderr: String,
}

/// Every entry under `dir` (the shared kit's snapshot).
fn files(dir: &Path) -> BTreeMap<PathBuf, Entry> {
    snapshot(dir).unwrap()
}

/// A command line that must fail: its words (split at spaces; `''` is an
/// empty word), its exit code, the parts its message must hold, and whether
/// it must fail the same way with `--force` too.
struct Refusal {
    args: &'static str,
    code: i32,
    says: &'static [&'static str],
    forced: bool,
}

const fn usage(args: &'static str, says: &'static [&'static str]) -> Refusal {
    Refusal {
        args,
        code: 2,
        says,
        forced: false,
    }
}

const fn failed(args: &'static str, says: &'static [&'static str]) -> Refusal {
    Refusal {
        args,
        code: 1,
        says,
        forced: false,
    }
}

/// Fails the same way with `--force`.
const fn always(args: &'static str, says: &'static [&'static str]) -> Refusal {
    Refusal {
        args,
        code: 1,
        says,
        forced: true,
    }
}

const M0: &str = "meshes/m0.obj";
const M1: &str = "meshes/m1.obj";

/// Every refusal without the real assets (the kind of each is in its comment).
const REFUSALS: &[Refusal] = &[
    // Options: checked by their parsers before any file is read (exit 2).
    usage(
        "fit meshes --components 0 -o x.lsm",
        &["expected a whole number >= 1, found '0'"],
    ),
    usage("fit meshes --components -3 -o x.lsm", &["found '-3'"]),
    usage(
        "experiment meshes --route fast",
        &["route `fast`: expected auto, held or streamed"],
    ),
    usage("fit meshes --components -inf -o x.lsm", &["found '-inf'"]),
    usage("fit meshes --components 1.5 -o x.lsm", &["found '1.5'"]),
    usage(
        "fit meshes --components 2 -o x.lsm --encoding pca",
        &["'pca'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --steps 1",
        &["from 2 to 10000, found '1'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --steps 1000000",
        &["from 2 to 10000"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --steps -2",
        &["found '-2'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate -5",
        &["expected a finite number >= 0, found '-5'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate=-5",
        &["found '-5'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate -inf",
        &["found '-inf'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate nan",
        &["found 'nan'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate inf",
        &["found 'inf'"],
    ),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate ''",
        &["--extrapolate"],
    ),
    usage(
        "reproduce --test-fraction 0",
        &["strictly between 0 and 1, found '0'"],
    ),
    usage("reproduce --test-fraction 1", &["found '1'"]),
    usage("reproduce --test-fraction -0.5", &["found '-0.5'"]),
    usage("reproduce --test-fraction nan", &["found 'nan'"]),
    usage("reproduce --test-fraction 1e300", &["found '1e300'"]),
    usage(
        "reproduce --posed --pose-spread -inf",
        &["expected a number from 0 to 1, found '-inf'"],
    ),
    usage("reproduce --bodies 0", &["expected a whole number >= 1"]),
    usage("reproduce --bodies 18446744073709551616", &["--bodies"]),
    usage(
        "reproduce --seed -1",
        &["expected a whole number from 0 to"],
    ),
    usage("population --n 0 -o pop", &["found '0'"]),
    usage("population --n -1 -o pop", &["found '-1'"]),
    usage("population --n 3", &["--output"]),
    usage("project --model model.lsm", &["<MESHES>"]),
    usage("synthesize --model model.lsm", &["--output"]),
    usage("unknown-command", &["unrecognized subcommand"]),
    usage("", &["Usage"]),
    usage(
        "experiment meshes --components 0",
        &["expected a whole number >= 1, found '0'"],
    ),
    usage("experiment meshes --components 1,,2", &["found ''"]),
    usage("experiment meshes --components -1", &["found '-1'"]),
    usage(
        "experiment meshes --methods lie,,regularized",
        &["unknown encoding ``"],
    ),
    usage(
        "experiment meshes --unit furlong",
        &["unknown unit `furlong`"],
    ),
    usage("experiment meshes --test-fraction -0.5", &["found '-0.5'"]),
    usage("experiment meshes --table-bodies -1", &["found '-1'"]),
    usage(
        "experiment scans --components 1,2,2",
        &["--components names `2` twice"],
    ),
    usage(
        "experiment scans --methods lie,regularized,lie",
        &["--methods names `lie` twice"],
    ),
    usage("experiment meshes --out ''", &["a value is required"]),
    usage(
        "interpolate meshes/m0.obj meshes/m1.obj -o ''",
        &["a value is required"],
    ),
    usage(
        "synthesize --model model.lsm -o ''",
        &["a value is required"],
    ),
    usage("fit meshes --components 1 -o ''", &["a value is required"]),
    // Coefficients: one list, each item a finite number, at most the model's count.
    failed(
        "synthesize --model model.lsm --coefficients 1,,2 -o n.obj",
        &["item 1 is empty"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients ,1 -o n.obj",
        &["item 0 is empty"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients 1, -o n.obj",
        &["item 1 is empty"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients x -o n.obj",
        &["'x' is not a number"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients 1;2 -o n.obj",
        &["'1;2' is not a number"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients nan,0 -o n.obj",
        &["is not finite"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients 1e309 -o n.obj",
        &["is not finite"],
    ),
    failed(
        "synthesize --model model.lsm --coefficients 1,2,3 -o n.obj",
        &["3 given, the model model.lsm has 2 components"],
    ),
    // Outputs that are, hold or lie inside an input: refused even with --force.
    always(
        "fit meshes --components 2 -o meshes/m1.obj",
        &["the output meshes/m1.obj would overwrite the input"],
    ),
    always(
        "fit meshes --components 2 -o meshes/../meshes/m0.obj",
        &["would overwrite the input"],
    ),
    always(
        "fit meshes --components 2 -o meshes/new.lsm",
        &["lies inside the input folder meshes"],
    ),
    always(
        "interpolate meshes/m0.obj meshes/m1.obj -o meshes",
        &["the output meshes would replace the folder holding the input meshes/m0.obj"],
    ),
    always(
        "interpolate meshes/m0.obj meshes/m1.obj -o meshes/m0.obj",
        &["would overwrite the input"],
    ),
    always(
        "interpolate meshes/m0.obj meshes/m1.obj -o .",
        &["would replace the folder holding the input"],
    ),
    always(
        "reproduce --data assets --bodies 20 --out assets",
        &["the output assets would overwrite the input assets"],
    ),
    always(
        "reproduce --data assets --bodies 20 --out assets/sub",
        &["the output assets/sub lies inside the input folder assets"],
    ),
    always(
        "population --data assets --n 2 -o .",
        &["would replace the folder holding the input assets"],
    ),
    always(
        "population --data assets --n 2 -o assets/targets",
        &["lies inside the input folder assets"],
    ),
    always(
        "experiment meshes --out meshes",
        &["the output meshes would overwrite the input meshes"],
    ),
    always(
        "experiment scans --out scans/template",
        &["the output scans/template would overwrite the input scans/template"],
    ),
    always(
        "experiment scans --out scans/unit.txt",
        &["the output scans/unit.txt would overwrite the input scans/unit.txt"],
    ),
    always(
        "experiment meshes --template old/report.md --out old",
        &["would replace the folder holding the input old/report.md"],
    ),
    // Output paths that name no place of their own, or whose place is a file.
    always(
        "experiment meshes --out .",
        &["would replace the folder holding the input meshes"],
    ),
    always(
        "interpolate meshes/m0.obj meshes/m1.obj -o afile/sub",
        &["afile/sub: afile is a file, not a folder"],
    ),
    always(
        "synthesize --model model.lsm -o afile/x.obj",
        &["afile/x.obj: afile is a file, not a folder"],
    ),
    always(
        "synthesize --model model.lsm -o no/such/dir/new.obj",
        &["no/such/dir/new.obj: the folder no/such/dir does not exist"],
    ),
    always(
        "fit meshes --components 2 -o no/such/dir/m.lsm",
        &["no/such/dir/m.lsm"],
    ),
    always("fit meshes --components 2 -o old", &["old: is a folder"]),
    always(
        "interpolate meshes/m0.obj meshes/m1.obj -o model.lsm",
        &["model.lsm: exists and is not a folder"],
    ),
    // Existing outputs without --force.
    failed(
        "interpolate meshes/m0.obj meshes/m1.obj -o old",
        &["old: the output folder is not empty; pass --force"],
    ),
    failed(
        "fit meshes --components 2 -o model.lsm",
        &["model.lsm: exists; pass --force"],
    ),
    // Failures after the staging exists: the old output stays as it was.
    failed(
        "interpolate meshes/m0.obj degenerate.obj -o old --force",
        &["degenerate.obj: target triangle 0 is degenerate"],
    ),
    failed(
        "interpolate meshes/m0.obj meshes/m1.obj --extrapolate 1e308 -o old --force",
        &[
            "--extrapolate 1e308",
            "leaves the floating-point range",
            "expected a smaller --extrapolate",
        ],
    ),
    failed(
        "synthesize --model model.lsm --coefficients 1e300 -o old.obj --force",
        &["--coefficients '1e300'", "leaves the floating-point range"],
    ),
    // A model file whose fields disagree behind a valid checksum.
    failed(
        "project --model diag5.lsm meshes/m1.obj",
        &["diag5.lsm: 5 metric weights do not divide the tangent dimension 48"],
    ),
    always(
        "synthesize --model diag5.lsm -o new.obj",
        &["diag5.lsm: 5 metric weights do not divide"],
    ),
    failed(
        "project --model meshes/m0.obj meshes/m1.obj",
        &["meshes/m0.obj: not a lie-shapes model file"],
    ),
    failed(
        "project --model missing.lsm meshes/m1.obj",
        &["missing.lsm"],
    ),
    // Messages name the file (and line or triangle), never an index.
    failed(
        "distance degenerate.obj meshes/m0.obj",
        &["template degenerate.obj: template triangle 0 is degenerate"],
    ),
    failed(
        "fit meshes --components 2 -o x.lsm --template degenerate.obj",
        &["template degenerate.obj: template triangle 0 is degenerate"],
    ),
    failed(
        "fit meshes --components 2 -o x.lsm --template seven.obj",
        &[
            "meshes/m0.obj: topology differs from the template seven.obj: it has 6 vertices, the template 7",
        ],
    ),
    failed(
        "project --model model.lsm seven.obj",
        &[
            "seven.obj: topology differs from the template model.lsm: it has 7 vertices, the template 6",
        ],
    ),
    failed(
        "distance meshes/m0.obj seven.obj",
        &["seven.obj: topology differs", "7 vertices"],
    ),
    failed(
        "distance meshes/m0.obj degenerate.obj",
        &["degenerate.obj: target triangle 0 is degenerate"],
    ),
    failed(
        "interpolate meshes/m0.obj seven.obj -o p",
        &["seven.obj: topology differs"],
    ),
    failed(
        "distance garbage.obj meshes/m0.obj",
        &["garbage.obj, line 1"],
    ),
    failed(
        "distance bomgarbage.obj meshes/m0.obj",
        &["bomgarbage.obj, line 1: a vertex needs three coordinates"],
    ),
    failed("distance missing.obj meshes/m0.obj", &["missing.obj"]),
    failed(
        "distance meshes/m0.obj model.lsm",
        &["model.lsm", ".obj or .ply"],
    ),
    failed(
        "project --model model.lsm meshes/m1.obj garbage.obj",
        &["garbage.obj, line 1"],
    ),
    failed(
        "fit empty --components 2 -o x.lsm",
        &["empty: no .obj or .ply files"],
    ),
    failed("fit missing --components 2 -o x.lsm", &["missing"]),
    failed(
        "fit meshes --components 9 -o x.lsm",
        &["--components 9 on 4 meshes", "9 components requested"],
    ),
    failed(
        "synthesize --model model.lsm -o new.stl",
        &["new.stl: unknown mesh format (expected a name ending in .obj or .ply)"],
    ),
    failed(
        "experiment degmesh --out new --components 1,2",
        &["m04.obj: target triangle 0 is degenerate"],
    ),
    failed(
        "fit degmesh --components 2 -o x.lsm",
        &["degmesh/m04.obj: target triangle 0 is degenerate"],
    ),
    failed(
        "experiment degtemplate --out new --components 1,2",
        &["template degtemplate/template/t.obj: template triangle 0 is degenerate"],
    ),
    failed(
        "experiment scans --template othertopo.obj --out new",
        &["topology differs from the template othertopo.obj"],
    ),
    failed(
        "experiment same --out new --components 1,2",
        &[
            "the training meshes span 0 shape directions",
            "do not differ in shape",
        ],
    ),
    failed(
        "fit same --components 1 -o x.lsm",
        &["--components 1 on 8 meshes", "do not differ in shape"],
    ),
    failed(
        "experiment scans --targets norow.csv --out new",
        &["norow.csv: no row for `m01.obj`"],
    ),
    failed("experiment missing --out new", &["missing"]),
    failed(
        "experiment meshes --targets garbage.obj --out new",
        &["garbage.obj"],
    ),
    // Read errors of optional inputs are errors, not the defaults.
    failed(
        "experiment badunit --out new --components 1,2",
        &["badunit/unit.txt: not UTF-8 text"],
    ),
    failed(
        "experiment unitdir --out new --components 1,2",
        &["unitdir/unit.txt"],
    ),
    failed(
        "experiment furlong --out new --components 1,2",
        &["furlong/unit.txt: `furlong` is not a unit"],
    ),
    failed(
        "experiment templatefile --out new --components 1,2",
        &["templatefile/template: is not a folder"],
    ),
    // Overflow: an error naming the mesh, never inf or NaN in a report.
    failed(
        "experiment huge --out new --components 1,2 --methods lie",
        &[
            "Table 1 (k = ",
            ", PGA (Lie)): the edge error of m07.obj's reconstruction leaves the floating-point range",
        ],
    ),
    failed(
        "experiment huge --out new --components 1,2 --methods lie-matrices",
        &["m07.obj: its PCA (Lie matrices) deformation matrices leave the floating-point range"],
    ),
    failed(
        "experiment huge --out new --components 1,2 --methods sumner-popovic",
        &["m07.obj: its PCA (Sumner-Popovic) deformation matrices leave"],
    ),
    failed(
        "fit huge --components 2 --encoding regularized -o x.lsm",
        &["huge/m07.obj: its PCA (regularized) deformation matrices leave"],
    ),
    // Degenerate experiment sizes, before the assets are read.
    always(
        "reproduce --bodies 8 --test-fraction 0.1 --out old",
        &["give 7 for fitting and 1 held out"],
    ),
    failed(
        "reproduce --bodies 986 --test-fraction 0.001 --out old",
        &["give 985 for fitting and 1 held out"],
    ),
    failed(
        "reproduce --bodies 9 --out old",
        &[
            "give 4 for fitting: a model of them has at most 3 components, fewer than Table 1's smallest count 5",
        ],
    ),
    failed(
        "reproduce --bodies 1 --out old",
        &["the geodesic path runs between 2 held-out meshes"],
    ),
    failed(
        "reproduce --bodies 20 --test-fraction 0.9 --out old",
        &["give 2 for fitting and 18 held out"],
    ),
    failed(
        "experiment meshes --out old --force",
        &[
            "meshes: invalid option: 4 meshes with test fraction 0.5 give 2 for fitting and 2 held out",
        ],
    ),
    failed(
        "reproduce --data nowhere --bodies 20",
        &["no MakeHuman assets", "nowhere"],
    ),
    failed(
        "reproduce --data assets --bodies 20 --out old",
        &["old: the output folder is not empty"],
    ),
    // Crafted assets that are found but incomplete: refused, the old run kept.
    failed(
        "reproduce --data assets --bodies 20 --out old --force",
        &["assets/base.obj: group 'body' has no faces"],
    ),
    failed(
        "population --data assets --n 2 -o old --force",
        &["assets/base.obj: group 'body' has no faces"],
    ),
    // Sizes that cannot fit, refused before any work with the size needed.
    failed(
        "reproduce --data assets --bodies 1000000000000 --out new",
        &["--bodies 1000000000000", "would need", "of disk space"],
    ),
    failed(
        "reproduce --data assets --bodies 3000000 --out new",
        &[
            "--bodies 3000000: the streamed route would need",
            "of memory",
        ],
    ),
];

/// Refusals that need symbolic links.
#[cfg(unix)]
const UNIX_REFUSALS: &[Refusal] = &[
    always(
        "experiment linked --out keep",
        &["the output keep would replace the folder holding the input linked/m07.obj"],
    ),
    always(
        "fit linked --components 2 -o keep/m07.obj",
        &["would overwrite the input linked/m07.obj"],
    ),
    always(
        "interpolate meshes/m0.obj meshes/m1.obj -o emptylink",
        &["emptylink: is a symbolic link"],
    ),
    failed(
        "synthesize --model model.lsm -o dangling.obj",
        &["dangling.obj: exists (a symbolic link); pass --force"],
    ),
    failed(
        "experiment danglingtemplate --out new --components 1,2",
        &["danglingtemplate/template: a symbolic link to nothing"],
    ),
    failed(
        "fit danglingmesh --components 2 -o x.lsm",
        &["danglingmesh/m99.obj: a symbolic link to nothing"],
    ),
];
#[cfg(not(unix))]
const UNIX_REFUSALS: &[Refusal] = &[];

#[test]
fn every_refusal_of_the_table() {
    let s = Scene::new("table");
    let cases: Vec<&Refusal> = REFUSALS.iter().chain(UNIX_REFUSALS).collect();
    let failures: Vec<String> = cases
        .iter()
        .filter_map(|case| s.check(case, None).err())
        .collect();
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// Refusals that need the real assets (`{data}` is their folder).
const DATA_REFUSALS: &[Refusal] = &[
    failed(
        "population --data {data} --n 1000000000000 -o pop",
        &["1000000000000 bodies", "would need", "of memory"],
    ),
    failed(
        "population --data {data} --n 10000000 -o pop",
        &["10000000 bodies of about", "of disk space"],
    ),
    always(
        "population --data {data} --n 2 -o {data}/rigs/new",
        &["lies inside the input folder"],
    ),
    failed(
        "population --data {data} --parameters bad.csv -o pop",
        &["bad.csv: body 0: weight = 1e300 is outside [0, 1]"],
    ),
];

/// Copies the folder `from` to `to` (files copied, never linked), leaving out
/// the entries of `from` named in `skip`.
fn copy_tree(from: &Path, to: &Path, skip: &[&str]) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if skip.iter().any(|n| entry.file_name() == *n) {
            continue;
        }
        let (source, copy) = (entry.path(), to.join(entry.file_name()));
        if entry.file_type().unwrap().is_dir() {
            copy_tree(&source, &copy, &[]);
        } else {
            std::fs::copy(&source, &copy).unwrap();
        }
    }
}

#[test]
fn refusals_with_the_real_assets() {
    let Some(data) = common::makehuman_dir() else {
        return;
    };
    let s = Scene::new("data");
    // A copy of the assets inside the scene: a broken guard can only damage
    // the copy, and the scene's byte-for-byte check after each case covers it.
    let copy = s.dir.join("makehuman");
    copy_tree(&data, &copy, &["reference"]);
    let data = copy.to_str().unwrap();
    let ok = s.run(&["population", "--data", data, "--n", "1", "-o", "one"]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    // A table with a BOM and a weight of 1e300 (refused naming the table).
    let table = std::fs::read_to_string(s.dir.join("one/parameters.csv")).unwrap();
    let mut lines: Vec<String> = table.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let column = header.iter().position(|&h| h == "weight").unwrap();
    let mut row: Vec<String> = lines[1].split(',').map(String::from).collect();
    row[column] = "1e300".into();
    lines[1] = row.join(",");
    std::fs::write(
        s.dir.join("bad.csv"),
        format!("\u{feff}{}\n", lines.join("\n")),
    )
    .unwrap();
    let failures: Vec<String> = DATA_REFUSALS
        .iter()
        .filter_map(|case| s.check(case, Some(data)).err())
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn help_and_version_exit_0_and_document_force() {
    let s = Scene::new("help");
    let help = s.run(&["--help"]);
    assert_eq!(help.code, 0);
    assert!(help.stdout.contains("--force"), "{}", help.stdout);
    assert_eq!(s.run(&["--version"]).code, 0);
    let fit = s.run(&["fit", "--help"]);
    assert!(
        fit.code == 0 && fit.stdout.contains("--force"),
        "{}",
        fit.stdout
    );
}

/// The names of the entries of `dir` that are staging entries.
fn staging(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".lie-"))
        .collect()
}

#[test]
fn existing_outputs_need_force_and_are_replaced_whole() {
    let s = Scene::new("force");
    // An empty folder takes output without --force.
    let ok = s.run(&["interpolate", M0, M1, "--steps", "3", "-o", "empty"]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert_eq!(std::fs::read_dir(s.dir.join("empty")).unwrap().count(), 3);
    // --force replaces the old folder whole: no stale output is mixed in.
    let ok = s.run(&[
        "interpolate",
        M0,
        M1,
        "--steps",
        "2",
        "-o",
        "old",
        "--force",
    ]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    let mut names: Vec<String> = std::fs::read_dir(s.dir.join("old"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["step00000_t+0.000.obj", "step00001_t+1.000.obj"]);
    // t = 0 is the first mesh, to the reconstruction's rounding.
    let first = io::read_mesh(&s.dir.join("old/step00000_t+0.000.obj")).unwrap();
    let m0 = io::read_mesh(&s.dir.join(M0)).unwrap();
    let off = first
        .vertices()
        .iter()
        .zip(m0.vertices())
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(off < 1e-12, "{off:e}");
    let ok = s.run(&[
        "fit",
        "meshes",
        "--components",
        "1",
        "-o",
        "model.lsm",
        "--force",
    ]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    // A dangling link given as the output is replaced by a file with --force.
    #[cfg(unix)]
    {
        let ok = s.run(&[
            "synthesize",
            "--model",
            "model.lsm",
            "-o",
            "dangling.obj",
            "--force",
        ]);
        assert_eq!(ok.code, 0, "{}", ok.stderr);
        let meta = std::fs::symlink_metadata(s.dir.join("dangling.obj")).unwrap();
        assert!(meta.is_file());
    }
    // Missing parent folders are made for a folder output.
    let ok = s.run(&["interpolate", M0, M1, "--steps", "2", "-o", "new/a/b"]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    for folder in [&s.dir, &s.dir.join("new/a")] {
        assert!(staging(folder).is_empty(), "{:?}", staging(folder));
    }
    // A failed run removes the parent folders it made.
    let refused = s.run(&["interpolate", M0, "degenerate.obj", "-o", "newer/a/b"]);
    assert_eq!(refused.code, 1, "{}", refused.stderr);
    assert!(!s.dir.join("newer").exists());
}

#[test]
fn long_file_names_work() {
    let s = Scene::new("long");
    // 250 bytes: legal on every common file system (the limit is 255).
    let file = format!("{}.obj", "x".repeat(246));
    let ok = s.run(&["synthesize", "--model", "model.lsm", "-o", &file]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert!(io::read_mesh(&s.dir.join(&file)).is_ok());
    let folder = "y".repeat(250);
    let ok = s.run(&["interpolate", M0, M1, "--steps", "3", "-o", &folder]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert_eq!(std::fs::read_dir(s.dir.join(&folder)).unwrap().count(), 3);
    let model = format!("{}.lsm", "z".repeat(246));
    let ok = s.run(&["fit", "meshes", "--components", "1", "-o", &model]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    // One byte over the limit: refused, naming the file.
    let too_long = format!("{}.obj", "w".repeat(252));
    let before = files(&s.dir);
    let refused = s.run(&["synthesize", "--model", "model.lsm", "-o", &too_long]);
    assert_eq!(refused.code, 1, "{}", refused.stderr);
    assert!(
        refused.stderr.contains(&too_long[..40]),
        "{}",
        refused.stderr
    );
    assert_eq!(files(&s.dir), before);
}

#[test]
fn hostile_input_that_is_valid_is_accepted() {
    let s = Scene::new("accepted");
    for (i, list) in ["-1", "-1,-0.5", " 0.5 , -0.25", ""].iter().enumerate() {
        let out = format!("s{i}.obj");
        let ok = s.run(&[
            "synthesize",
            "--model",
            "model.lsm",
            "--coefficients",
            list,
            "-o",
            &out,
        ]);
        assert_eq!(ok.code, 0, "{list}: {}", ok.stderr);
    }
    // A byte-order mark where text formats allow one, and a PLY whose face
    // element comes before its vertex element: the same mesh.
    let base = octahedron(1.0);
    let mut text = String::from(
        "ply\nformat ascii 1.0\nelement face 8\nproperty list uchar int vertex_indices\nelement vertex 6\nproperty double x\nproperty double y\nproperty double z\nend_header\n",
    );
    for t in base.triangles() {
        text.push_str(&format!("3 {} {} {}\n", t[0], t[1], t[2]));
    }
    for v in base.vertices() {
        text.push_str(&format!("{} {} {}\n", v.x, v.y, v.z));
    }
    std::fs::write(s.dir.join("facefirst.ply"), &text).unwrap();
    std::fs::write(s.dir.join("bom.ply"), format!("\u{feff}{text}")).unwrap();
    let obj = std::fs::read_to_string(s.dir.join(M0)).unwrap();
    std::fs::write(s.dir.join("bom.obj"), format!("\u{feff}{obj}")).unwrap();
    for file in ["facefirst.ply", "bom.ply", "bom.obj"] {
        let mesh = io::read_mesh(&s.dir.join(file)).unwrap();
        let expected = if file == "bom.obj" {
            io::read_mesh(&s.dir.join(M0)).unwrap()
        } else {
            base.clone()
        };
        assert_eq!(mesh, expected, "{file}");
        let ok = s.run(&["distance", file, M0]);
        assert_eq!(ok.code, 0, "{file}: {}", ok.stderr);
    }
    std::fs::write(s.dir.join("scans/unit.txt"), "\u{feff}centimetre\r\n").unwrap();
    std::fs::write(s.dir.join("scans/t.csv"), {
        let mut t = String::from("\u{feff}file,big\n");
        for k in 0..8 {
            t.push_str(&format!(
                "m{k:02}.obj,{:e}\n",
                1e301 * (1.0 + 0.1 * (k * k) as f64)
            ));
        }
        t
    })
    .unwrap();
    // Targets near 1e301 and a count above what the model can have: a
    // finite report that says what it left out.
    let ok = s.run(&[
        "experiment",
        "scans",
        "--targets",
        "scans/t.csv",
        "--components",
        "1,2,100",
        "--methods",
        "lie",
        "--out",
        "report",
    ]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    let report = std::fs::read_to_string(s.dir.join("report/report.md")).unwrap();
    assert!(report.contains("unit: centimetre"), "{report}");
    assert!(report.contains("Left out: one of the requested counts (100), more than the 3 directions that 4 training meshes give."), "{report}");
    assert!(
        report.contains("along the first 3 PGA directions"),
        "{report}"
    );
    let big = report
        .lines()
        .find(|l| l.starts_with("| big |"))
        .expect("the Figure 6 row");
    assert!(big.contains("e301"), "{big}");
    for word in report.split(|c: char| !c.is_ascii_alphanumeric()) {
        assert!(word != "inf" && word != "NaN", "{word} in the report");
    }
}

/// A grid of `side x side` vertices and its warps written as `a.obj` and
/// `b.obj` in `dir` (an interpolation between them takes a while).
fn big_pair(dir: &Path, side: usize) {
    let template = grid(side);
    let ends = warps(&template, 2);
    io::write_mesh(&dir.join("a.obj"), &ends[0]).unwrap();
    io::write_mesh(&dir.join("b.obj"), &ends[1]).unwrap();
}

/// Starts `lie-bodies args` in `dir` and waits until a staging folder
/// appears there.
#[cfg(unix)]
fn start_until_staging(dir: &Path, args: &[&str]) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_lie-bodies"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while staging(dir).is_empty() {
        assert!(start.elapsed().as_secs() < 60, "no staging folder appeared");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child
}

#[cfg(unix)]
#[test]
fn signals_remove_the_staging_and_a_killed_runs_leftovers_are_removed_next_time() {
    use std::os::unix::process::ExitStatusExt;
    let s = Scene::new("signals");
    big_pair(&s.dir, 60);
    let long = [
        "interpolate",
        "a.obj",
        "b.obj",
        "--steps",
        "10000",
        "-o",
        "path",
    ];
    for (signal, name) in [(2, "INT"), (15, "TERM"), (1, "HUP")] {
        let mut child = start_until_staging(&s.dir, &long);
        let sent = Command::new("kill")
            .args([&format!("-{name}"), &child.id().to_string()])
            .status()
            .unwrap();
        assert!(sent.success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(signal), "SIG{name}: {status:?}");
        assert!(
            staging(&s.dir).is_empty(),
            "SIG{name} left {:?}",
            staging(&s.dir)
        );
        assert!(!s.dir.join("path").exists());
    }
    // kill -9 leaves the staging folder; the next run removes it, and its
    // output folder is not taken for a non-empty one.
    let mut child = start_until_staging(&s.dir, &long);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(staging(&s.dir).len(), 1);
    let ok = s.run(&["interpolate", M0, M1, "--steps", "2", "-o", "path"]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert!(staging(&s.dir).is_empty(), "{:?}", staging(&s.dir));
    // A live run's staging is another run's to keep: a run beside it leaves
    // it, and the live run still commits.
    let mut live = start_until_staging(
        &s.dir,
        &[
            "interpolate",
            "a.obj",
            "b.obj",
            "--steps",
            "40",
            "-o",
            "slow",
        ],
    );
    let ok = s.run(&["interpolate", M0, M1, "--steps", "2", "-o", "beside"]);
    assert_eq!(ok.code, 0, "{}", ok.stderr);
    assert!(
        !staging(&s.dir).is_empty(),
        "the live run's staging was removed"
    );
    assert!(live.wait().unwrap().success());
    assert_eq!(std::fs::read_dir(s.dir.join("slow")).unwrap().count(), 40);
    assert!(staging(&s.dir).is_empty());
}

/// Runs the command lines together in the scene, each held at its commit by
/// the test-only barrier (`LIE_SHAPES_TEST_COMMIT_BARRIER`) until every one
/// has done its work and passed its checks, then released at once; their
/// outputs in order. A run that ends before its commit fails the test (the
/// race would not have been run).
fn at_once(s: &Scene, runs: &[&[&str]]) -> Vec<std::process::Output> {
    let barrier = s.dir.join("barrier");
    let _ = std::fs::remove_dir_all(&barrier);
    std::fs::create_dir_all(&barrier).unwrap();
    let mut children: Vec<_> = runs
        .iter()
        .map(|args| {
            Command::new(env!("CARGO_BIN_EXE_lie-bodies"))
                .args(*args)
                .current_dir(&s.dir)
                .env("LIE_SHAPES_TEST_COMMIT_BARRIER", &barrier)
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let start = std::time::Instant::now();
    while std::fs::read_dir(&barrier).unwrap().count() < runs.len() {
        for (k, child) in children.iter_mut().enumerate() {
            assert!(
                child.try_wait().unwrap().is_none(),
                "{:?} ended before its commit",
                runs[k]
            );
        }
        assert!(
            start.elapsed().as_secs() < 120,
            "the runs never reached the commit"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::fs::write(barrier.join("go"), "").unwrap();
    let outputs = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    std::fs::remove_dir_all(&barrier).unwrap();
    outputs
}

/// Of runs that reached the commit together, exactly one wrote; the other
/// was refused at the commit (never at the start: the target did not exist
/// then). Returns the index of the one that wrote.
fn one_wins(what: &str, outputs: &[std::process::Output]) -> usize {
    let messages: Vec<_> = outputs
        .iter()
        .map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
        .collect();
    let won: Vec<usize> = (0..outputs.len())
        .filter(|&k| outputs[k].status.success())
        .collect();
    assert_eq!(
        won.len(),
        1,
        "{what}: {} runs exited 0: {messages:?}",
        won.len()
    );
    for (k, message) in messages.iter().enumerate() {
        if k != won[0] {
            assert!(
                message.contains("appeared while this run worked")
                    && message.contains("nothing was written"),
                "{what}: the loser's message: {message}"
            );
        }
    }
    won[0]
}

#[test]
fn two_runs_at_once_never_both_write_one_output() {
    let s = Scene::new("twice");
    // Two fits of one file, of 2 and 3 components: the file is the winner's.
    let fits: [&[&str]; 2] = [
        &["fit", "scans", "--components", "2", "-o", "m.lsm"],
        &["fit", "scans", "--components", "3", "-o", "m.lsm"],
    ];
    let winner = one_wins("fit -o m.lsm", &at_once(&s, &fits));
    let model = lie_shapes::ShapeModel::load(&s.dir.join("m.lsm")).unwrap();
    assert_eq!(model.component_count(), 2 + winner);
    // Two experiments into one folder: the folder is one run's, whole.
    let experiments: [&[&str]; 2] = [
        &["experiment", "scans", "--components", "1", "--out", "new"],
        &["experiment", "scans", "--components", "1,2", "--out", "new"],
    ];
    one_wins("experiment --out new", &at_once(&s, &experiments));
    assert!(s.dir.join("new/report.md").is_file());
    assert!(staging(&s.dir).is_empty(), "{:?}", staging(&s.dir));
}

#[cfg(target_os = "linux")]
#[test]
fn an_address_space_limit_is_refused_before_any_work() {
    let s = Scene::new("limits");
    let before = files(&s.dir);
    // 120 MB of address space: less than the two or more worker threads'
    // allocator arenas (64 MiB each) alone, so refused whatever the process
    // maps already when it looks. (At 200 MB the outcome depended on whether
    // the threads had made their arenas yet: refused, or, rarely under load,
    // an abort allocating 64 MiB; see docs/robustness.md.)
    let limited = s.run_with(
        &["experiment", "scans", "--components", "1,2", "--out", "new"],
        &["ulimit -v 120000"],
    );
    assert_eq!(limited.code, 1, "{}", limited.stderr);
    assert!(
        limited.stderr.contains("would need")
            && limited
                .stderr
                .contains("under the address-space limit (ulimit -v)"),
        "{}",
        limited.stderr
    );
    let limited = s.run_with(
        &["fit", "scans", "--components", "2", "-o", "x.lsm"],
        &["ulimit -v 120000"],
    );
    assert_eq!(limited.code, 1, "{}", limited.stderr);
    assert!(
        limited.stderr.contains("under the address-space limit"),
        "{}",
        limited.stderr
    );
    assert_eq!(files(&s.dir), before);
}
