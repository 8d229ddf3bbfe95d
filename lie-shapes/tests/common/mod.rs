//! Shared helpers of the integration tests: the real MakeHuman body and
//! synthetic families of meshes.

#![allow(dead_code)]

use lie_groups::testing::SplitMix64;
use lie_shapes::Mesh;
use lie_shapes::io::{ObjOptions, read_obj_with};
use nalgebra::Vector3;
use std::path::PathBuf;

// Not every test file uses every builder.
#[allow(unused_imports)]
pub use lie_shapes::testing::{grid, octahedron, octahedron_family};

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

/// The largest absolute coordinate of the points: the size their rounding
/// is relative to.
pub fn largest_coordinate(points: &[Vector3<f64>]) -> f64 {
    points.iter().map(|p| p.amax()).fold(0.0, f64::max)
}

/// A first-order bound of the rotation distance between the Kabsch estimate
/// of `template -> posed` (points of one part) and the rotation that moved
/// them rigidly, from the rounding of the inputs and of the estimate itself.
///
/// With centred points `x_i`, `y_i` and `H = sum x_i y_i^T`, the polar
/// factor of `H + dH` is off by `|dR|_F <= 2 |dH|_F / (s_2 + s_3)`, `s_k`
/// the singular values of `H` (those of the scatter `sum x_i x_i^T`), and the
/// distance `|log(R^T R')|` (weighted, `sqrt(2)` times the angle) is at most
/// `|dR|_F`. `dH` has three parts:
/// - each point's rounding, at most `2 eps` of the larger coordinates
///   (`c`: the posing's and the centring's; the centroid's own rounding is
///   common to all points and cancels in `H`, whose rows sum to zero),
///   times the other mesh's centred lengths: `2 eps c sqrt(3) sum(|x_i| + |y_i|)`;
/// - the sum of `n` outer products: `n eps sum |x_i| |y_i|`;
/// - the SVD's backward error and the product `V U^T`: about `10 eps |H|_F`,
///   `|H|_F <= sum |x_i| |y_i|`.
pub fn kabsch_rounding_bound(template: &[Vector3<f64>], posed: &[Vector3<f64>]) -> f64 {
    let eps = f64::EPSILON;
    let centred = |points: &[Vector3<f64>]| {
        let centre = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
        points.iter().map(|p| p - centre).collect::<Vec<_>>()
    };
    let (x, y) = (centred(template), centred(posed));
    let coordinates = largest_coordinate(template).max(largest_coordinate(posed));
    let lengths: f64 = x.iter().chain(&y).map(|v| v.norm()).sum();
    let products: f64 = x.iter().zip(&y).map(|(a, b)| a.norm() * b.norm()).sum();
    let n = x.len() as f64;
    let dh = 2.0 * eps * coordinates * 3f64.sqrt() * lengths + (n + 10.0) * eps * products;
    let scatter = x
        .iter()
        .fold(nalgebra::Matrix3::zeros(), |m, p| m + p * p.transpose());
    let mut s = scatter.symmetric_eigenvalues();
    s.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    2.0 * dh / (s[1] + s[2])
}

/// The smallest singular value of triangle `t`'s edge matrix `[e_1 e_2]`
/// (3x2) and its condition number: how far the triangle is from flat.
pub fn edge_matrix_conditioning(mesh: &Mesh, t: usize) -> (f64, f64) {
    let [e1, e2] = mesh.triangle_edges(t);
    let s = nalgebra::Matrix3x2::from_columns(&[e1, e2]).singular_values();
    let (large, small) = (s[0].max(s[1]), s[0].min(s[1]));
    (small, large / small)
}

/// A first-order bound of the G_T distance between triangle `t`'s encoding
/// against `template` of `target` and of `target` with its edges moved by
/// at most `edge_error` each (Euclidean).
///
/// The deformation's linear part `Q = Y X^+` (edges `X`, `Y`) changes by
/// `dY X^+`, which is `Q (Y^+ dY)`: a relative change of at most
/// `|dY|_F / s_min(Y)`, `|dY|_F <= sqrt(2) edge_error`. Each log coordinate
/// (the rotation's angle, the stretch and shear, the log scale) moves by at
/// most about twice that, and the distance `sqrt(2 theta^2 + u^2 + v^2 +
/// s^2)` by at most 4 times it. The encoding's own rounding (canonical
/// frames by Gram-Schmidt, length ratios: about 20 operations) adds
/// `20 eps` times each triangle's condition number.
pub fn encoding_rounding_bound(template: &Mesh, target: &Mesh, t: usize, edge_error: f64) -> f64 {
    let (_, template_condition) = edge_matrix_conditioning(template, t);
    let (smallest, target_condition) = edge_matrix_conditioning(target, t);
    4.0 * 2f64.sqrt() * edge_error / smallest
        + 20.0 * f64::EPSILON * (template_condition + target_condition)
}

/// The rounding floor of rebuilding `target` from its deformations against
/// `template`: the edge RMS error of reconstructing it from its own decoded
/// Lie encoding. The solve's rounding is backward stable, so it is of this
/// size for every right-hand side of this size on this template (it depends
/// on `|L| |v|` and `|b|` only); a rebuild whose deformations carry an extra
/// relative error `delta` is off by at most `delta` more per edge (the
/// least-squares edges are the orthogonal projection of the deformations'
/// edges).
pub fn reconstruction_floor(template: &Mesh, target: &Mesh) -> f64 {
    let lie = lie_shapes::DeformationTemplate::new(template).expect("a valid template");
    let matrices = lie
        .decode(&lie.encode(target).expect("the target encodes"))
        .expect("the encoding decodes");
    let rebuilt = lie_shapes::Reconstructor::new(template)
        .expect("a valid template")
        .reconstruct(&matrices)
        .expect("the deformations rebuild");
    lie_shapes::rms_edge_error(&rebuilt, target).expect("same topology")
}

/// The longest edge of the mesh.
pub fn longest_edge(mesh: &Mesh) -> f64 {
    (0..mesh.triangle_count())
        .flat_map(|t| {
            let [a, b] = mesh.triangle_edges(t);
            [a.norm(), b.norm(), (b - a).norm()]
        })
        .fold(0.0, f64::max)
}

/// A scratch folder `lie-shapes-NAME-PID` in the system's temporary folder,
/// made empty when created and removed with everything in it when dropped,
/// also when the test fails (a panic unwinds through the drop).
pub struct Scratch(PathBuf);

impl Scratch {
    /// An empty scratch folder for `name`.
    pub fn new(name: &str) -> Scratch {
        let dir = std::env::temp_dir().join(format!("lie-shapes-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
}

impl std::ops::Deref for Scratch {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

impl AsRef<std::path::Path> for Scratch {
    fn as_ref(&self) -> &std::path::Path {
        &self.0
    }
}

/// `ShapeModel::fit` of held meshes with the default options of `encoding`
/// and `components` (the encoder made from `template`).
pub fn fit_meshes(
    template: &Mesh,
    meshes: &[Mesh],
    encoding: lie_shapes::Encoding,
    components: lie_stats::ComponentCount,
) -> Result<lie_shapes::ShapeModel, lie_shapes::ModelError> {
    fit_with(
        template,
        meshes,
        &lie_shapes::ModelOptions::new(encoding, components),
    )
}

/// `ShapeModel::fit` of held meshes with `options` (the encoder made from
/// `template`).
pub fn fit_with(
    template: &Mesh,
    meshes: &[Mesh],
    options: &lie_shapes::ModelOptions,
) -> Result<lie_shapes::ShapeModel, lie_shapes::ModelError> {
    let encoder = lie_shapes::MeshEncoder::new(template, options.encoding)?;
    Ok(lie_shapes::ShapeModel::fit(encoder, meshes, options)?.model)
}

/// `ShapeModel::fit` of `samples` with every mesh's coefficients.
pub fn fit_and_project<'a>(
    encoder: lie_shapes::MeshEncoder,
    samples: impl Into<lie_shapes::Samples<'a>>,
    options: &lie_shapes::ModelOptions,
) -> Result<(lie_shapes::ShapeModel, Vec<Vec<f64>>), lie_shapes::ModelError> {
    let options = lie_shapes::ModelOptions {
        coefficients: true,
        ..options.clone()
    };
    let fit = lie_shapes::ShapeModel::fit(encoder, samples, &options)?;
    Ok((
        fit.model,
        fit.coefficients.expect("coefficients were asked for"),
    ))
}

/// [`fit_and_project`] of meshes streamed (encoded a batch at a time),
/// each batch's encodings shown to `each_batch`.
pub fn fit_streamed(
    encoder: lie_shapes::MeshEncoder,
    meshes: &[Mesh],
    options: &lie_shapes::ModelOptions,
    mut each_batch: impl FnMut(&lie_shapes::EncodedMeshes),
) -> Result<(lie_shapes::ShapeModel, Vec<Vec<f64>>), lie_shapes::ModelError> {
    let samples = lie_shapes::Samples::Streamed {
        meshes,
        each_batch: Some(&mut each_batch),
    };
    fit_and_project(encoder, samples, options)
}
