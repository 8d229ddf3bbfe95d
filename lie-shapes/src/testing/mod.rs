//! Meshes for tests, benchmarks and fuzz targets (feature `testing`): small
//! families whose shapes are known, so that a test of this crate, of a
//! crate built on it, or a fuzz target starts from the same scenes; and
//! ([`scene`]) the crafted input folders the program's hostile tests and its
//! command-line fuzz target both run in.
//!
//! # Example
//!
//! ```
//! use lie_shapes::testing::{octahedron, octahedron_family};
//! let family = octahedron_family(4);
//! assert_eq!(family.len(), 4);
//! assert_eq!(family[0], octahedron(1.0));
//! ```

pub mod scene;

use crate::Mesh;
use nalgebra::Vector3;

/// An octahedron (a small closed mesh) with its +x vertex at `stretch` and
/// its -y vertex at `1 + 0.3 (stretch - 1)` (`octahedron(1.0)` is regular).
///
/// # Panics
/// If `stretch` is not finite (the mesh would not be).
///
/// # Example
///
/// ```
/// let mesh = lie_shapes::testing::octahedron(2.0);
/// assert_eq!((mesh.vertices().len(), mesh.triangle_count()), (6, 8));
/// assert_eq!(mesh.vertices()[0].x, 2.0);
/// ```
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

/// `n` meshes of one smooth family: the regular octahedron stretched along
/// x, sheared and bent in z and turned, by `a = k / n` for `k` in `0..n`.
///
/// # Panics
/// Never: every member is finite and of the octahedron's topology.
///
/// # Example
///
/// ```
/// let family = lie_shapes::testing::octahedron_family(3);
/// assert!(family.iter().all(|m| m.triangle_count() == 8));
/// assert_ne!(family[1], family[2]);
/// ```
pub fn octahedron_family(n: usize) -> Vec<Mesh> {
    let t = octahedron(1.0);
    (0..n)
        .map(|k| {
            let a = k as f64 / n as f64;
            let r = nalgebra::Rotation3::from_euler_angles(0.3 * a, -0.2 * a, 0.5 * a);
            let moved = t
                .vertices()
                .iter()
                .map(|v| {
                    r * Vector3::new(
                        v.x * (1.0 + a),
                        v.y,
                        v.z * (1.0 - 0.4 * a * a) + 0.1 * a * v.x,
                    )
                })
                .collect();
            t.with_vertices(moved).expect("a finite octahedron")
        })
        .collect()
}

/// A bumpy `side x side` grid: `2 (side - 1)^2` triangles (4,050 for 46,
/// so that the Lie mean runs in two blocks of triangles, 2,048 and 2,002).
///
/// # Panics
/// If `side < 2` (no triangle).
///
/// # Example
///
/// ```
/// let grid = lie_shapes::testing::grid(46);
/// assert_eq!(grid.triangle_count(), 4_050);
/// ```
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

/// The template and target edges a fuzz input of numbers gives (12 numbers:
/// the template's two edges, then the target's; a missing number is 1), as
/// the `deformation` fuzz target reads its inputs and its regression tests
/// replay them.
///
/// # Example
///
/// ```
/// use nalgebra::Vector3;
/// let (template, target) = lie_shapes::testing::edge_pairs(&[2.0, 0.0, 0.0]);
/// assert_eq!(template[0], Vector3::new(2.0, 0.0, 0.0));
/// assert_eq!(target[1], Vector3::new(1.0, 1.0, 1.0));
/// ```
///
/// # Panics
/// Never.
pub fn edge_pairs(x: &[f64]) -> ([Vector3<f64>; 2], [Vector3<f64>; 2]) {
    let at = |i: usize| x.get(i).copied().unwrap_or(1.0);
    let edge = |first: usize| Vector3::new(at(first), at(first + 1), at(first + 2));
    ([edge(0), edge(3)], [edge(6), edge(9)])
}
