//! Shared helpers of the integration tests: the real MakeHuman body and
//! synthetic families of meshes.

#![allow(dead_code)]

use lie_groups::testing::SplitMix64;
use lie_shapes::Mesh;
use lie_shapes::io::{ObjOptions, read_obj_with};
use nalgebra::Vector3;
use std::path::PathBuf;

/// The MakeHuman asset directory, or `None` (with a clear message) when it is
/// missing. Under `LIE_SHAPES_REQUIRE_DATA` (see [`data_required`]; `.ci/run`
/// sets it) a missing directory fails the test instead.
pub fn makehuman_dir() -> Option<PathBuf> {
    // Read (and so checked) even when the data is there.
    let required = data_required();
    let workspace = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let explicit = std::env::var_os("LIE_SHAPES_DATA").map(PathBuf::from);
    let default = workspace.join("../shared/data/makehuman");
    let dir = explicit.unwrap_or(default);
    match base_mesh(&dir) {
        Some(_) => Some(dir),
        None => missing(
            required,
            &format!(
                "the MakeHuman data: no base.obj or 3dobjs/base.obj in {}",
                dir.display()
            ),
        ),
    }
}

/// The asset set that `scripts/fetch-assets.sh` assembles from the package
/// index (`LIE_SHAPES_FETCHED_DATA`, else its default place in the
/// workspace), or `None` as [`makehuman_dir`] (and a failure under
/// `LIE_SHAPES_REQUIRE_DATA`).
#[cfg(feature = "app")]
pub fn fetched_assets_dir() -> Option<PathBuf> {
    let required = data_required();
    let dir = std::env::var_os("LIE_SHAPES_FETCHED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR"))
                .join("..")
                .join(lie_shapes::app::data::FETCHED_ASSETS)
        });
    if lie_shapes::app::data::is_asset_folder(&dir) {
        Some(dir)
    } else {
        missing(
            required,
            &format!(
                "the fetched assets: none in {} (run `bash scripts/fetch-assets.sh` to assemble them)",
                dir.display()
            ),
        )
    }
}

/// A test's missing data: a failure under `LIE_SHAPES_REQUIRE_DATA`, else
/// `SKIPPED` on stderr and `None`.
fn missing<T>(required: bool, what: &str) -> Option<T> {
    if required {
        panic!("LIE_SHAPES_REQUIRE_DATA is set, and this test needs {what}");
    }
    eprintln!("SKIPPED: this test needs {what}");
    None
}

/// Whether `LIE_SHAPES_REQUIRE_DATA` asks for the data: unset or one of the
/// spellings of "no" is `false`, a spelling of "yes" is `true`, anything else
/// fails the test (a typo must not turn the requirement off).
pub fn data_required() -> bool {
    let value = match std::env::var("LIE_SHAPES_REQUIRE_DATA") {
        Ok(value) => value,
        Err(std::env::VarError::NotPresent) => return false,
        Err(std::env::VarError::NotUnicode(value)) => {
            panic!(
                "LIE_SHAPES_REQUIRE_DATA={value:?} is not text; expected 1, true or yes (or 0, false, no)"
            )
        }
    };
    parse_switch(&value).unwrap_or_else(|message| panic!("LIE_SHAPES_REQUIRE_DATA: {message}"))
}

/// A yes/no switch's value: `1`, `true`, `yes`, `on` (any case, surrounding
/// blanks ignored) are yes; empty, `0`, `false`, `no`, `off` are no.
///
/// # Errors
/// Any other text, named in the message.
pub fn parse_switch(value: &str) -> Result<bool, String> {
    match value.trim().to_ascii_lowercase().as_str() {
        "1" | "true" | "yes" | "on" => Ok(true),
        "" | "0" | "false" | "no" | "off" => Ok(false),
        _ => Err(format!(
            "{value:?} is neither yes (1, true, yes, on) nor no (0, false, no, off, empty)"
        )),
    }
}

/// The base mesh of a MakeHuman (`base.obj`) or MPFB2 (`3dobjs/base.obj`)
/// asset folder.
#[cfg(feature = "app")]
fn base_mesh(dir: &std::path::Path) -> Option<PathBuf> {
    lie_shapes::app::data::base_mesh_path(dir)
}

/// The same lookup for the library alone, which has no asset code.
#[cfg(not(feature = "app"))]
fn base_mesh(dir: &std::path::Path) -> Option<PathBuf> {
    [dir.join("base.obj"), dir.join("3dobjs/base.obj")]
        .into_iter()
        .find(|path| path.is_file())
}

/// The MakeHuman hm08 body: group `body` of `base.obj`, quads triangulated.
pub fn makehuman_body() -> Option<Mesh> {
    let dir = makehuman_dir()?;
    let options = ObjOptions {
        group: Some("body".into()),
    };
    let path = base_mesh(&dir)?;
    Some(read_obj_with(&path, &options).expect("base.obj reads"))
}

/// A smooth, non-rigid warp of a mesh: bends, stretches, shears and turns it.
pub fn warped(mesh: &Mesh) -> Mesh {
    let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 2.0);
    let vertices = mesh
        .vertices()
        .iter()
        .map(|p| {
            let q = Vector3::new(
                p.x * (1.0 + 0.1 * (p.y).sin()),
                p.y + 0.05 * p.x * p.x,
                p.z * (1.0 + 0.2 * (p.x).cos()) + 0.1 * p.y,
            );
            rotation * q * 1.3
        })
        .collect();
    mesh.with_vertices(vertices).expect("finite warp")
}

/// An octahedron (a small closed mesh) with its +x vertex at `stretch` and
/// its -y vertex at `1 + 0.3 (stretch - 1)` (`octahedron(1.0)` is regular).
pub fn octahedron(stretch: f64) -> Mesh {
    let vertices = vec![
        Vector3::x() * stretch,
        -Vector3::x(),
        Vector3::y(),
        -Vector3::y() * (1.0 + 0.3 * (stretch - 1.0)),
        Vector3::z(),
        -Vector3::z(),
    ];
    let triangles = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    Mesh::new(vertices, triangles).expect("a valid octahedron")
}

/// A bumpy `side x side` grid: `2 (side - 1)^2` triangles (4,050 for 46,
/// so that the Lie mean runs in two blocks of triangles, 2,048 and 2,002).
pub fn grid(side: usize) -> Mesh {
    let vertices = (0..side * side)
        .map(|k| {
            let (x, y) = ((k % side) as f64 * 0.1, (k / side) as f64 * 0.1);
            Vector3::new(x, y, 0.1 * (3.0 * x).sin() * (2.0 * y).cos())
        })
        .collect();
    let mut triangles = Vec::new();
    for r in 0..side - 1 {
        for c in 0..side - 1 {
            let v = (r * side + c) as u32;
            let s = side as u32;
            triangles.push([v, v + 1, v + s]);
            triangles.push([v + 1, v + s + 1, v + s]);
        }
    }
    Mesh::new(vertices, triangles).expect("a valid grid")
}

/// `n` smooth warps of `template` (bend, stretch, twist) with small noise.
pub fn warps(template: &Mesh, n: usize) -> Vec<Mesh> {
    let mut numbers = SplitMix64(7);
    (0..n)
        .map(|k| {
            let a = 0.2 + k as f64 / n as f64;
            let vertices = template
                .vertices()
                .iter()
                .map(|p| {
                    let twist = nalgebra::Rotation3::from_euler_angles(0.3 * a * p.y, 0.0, 0.2 * a);
                    let noise = Vector3::from_fn(|_, _| 0.002 * numbers.next_signed());
                    twist * Vector3::new(p.x * (1.0 + a), p.y, p.z + 0.2 * a * p.x * p.x) + noise
                })
                .collect();
            template.with_vertices(vertices).expect("finite warp")
        })
        .collect()
}
