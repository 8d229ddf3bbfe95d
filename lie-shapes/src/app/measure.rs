//! Body measurements from a mesh: stature, lengths between landmark
//! vertices, and circumferences of horizontal plane slices.
//!
//! Landmarks are vertex indices chosen once on the template by geometric
//! rules (documented on [`Landmarks::from_template`]); since registered meshes
//! share the topology, the same vertices measure every body.

use crate::{Mesh, MeshError};
use nalgebra::{Vector2, Vector3};

/// The landmark vertices of a body template.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Landmarks {
    /// The highest vertex (top of the head).
    pub top: u32,
    /// The lowest vertex (the sole).
    pub sole: u32,
    /// The vertices furthest to +x and -x (fingertips in the A-pose).
    pub hands: [u32; 2],
    /// The lowest vertex of the median plane (the crotch).
    pub crotch: u32,
    /// The front median vertices at chest, waist and hip height, where the
    /// circumferences are sliced.
    pub girths: [u32; 3],
}

/// The names of [`Measurements::values`], in order.
pub const MEASUREMENT_NAMES: [&str; 7] = [
    "stature",
    "arm span",
    "crotch height",
    "hip breadth",
    "chest girth",
    "waist girth",
    "hip girth",
];

/// One body's measurements, in the mesh's units.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurements {
    /// In the order of [`MEASUREMENT_NAMES`].
    pub values: [f64; 7],
}

impl Landmarks {
    /// Chooses landmarks on a template in a Y-up pose facing +z (MakeHuman's):
    /// `top`/`sole` the extreme vertices in y, `hands` in x; the median plane
    /// is `|x - x_c| < 1%` of the span (`x_c` the centroid's x); `crotch` its
    /// lowest vertex below the centroid; `girths` its front-most (largest z)
    /// vertices within 1% of stature of 72%, 61% and 52% of stature above the
    /// sole.
    ///
    /// # Panics
    /// Never for a mesh with a median plane; for one without (no vertex near
    /// the centroid's x), the first vertex stands in.
    pub fn from_template(mesh: &Mesh) -> Landmarks {
        let v = mesh.vertices();
        let arg =
            |key: &dyn Fn(&Vector3<f64>) -> f64, keep: &dyn Fn(&Vector3<f64>) -> bool| -> u32 {
                v.iter()
                    .enumerate()
                    .filter(|(_, p)| keep(p))
                    .fold(None, |best: Option<(usize, f64)>, (i, p)| match best {
                        Some((_, b)) if b >= key(p) => best,
                        _ => Some((i, key(p))),
                    })
                    .map_or(0, |(i, _)| i as u32)
            };
        let all = |_: &Vector3<f64>| true;
        let top = arg(&|p| p.y, &all);
        let sole = arg(&|p| -p.y, &all);
        let hands = [arg(&|p| p.x, &all), arg(&|p| -p.x, &all)];
        let centre = mesh.centroid();
        let span = v[hands[0] as usize].x - v[hands[1] as usize].x;
        let stature = v[top as usize].y - v[sole as usize].y;
        let median = move |p: &Vector3<f64>| (p.x - centre.x).abs() < 0.01 * span;
        let crotch = arg(&|p| -p.y, &|p| median(p) && p.y < centre.y);
        let base = v[sole as usize].y;
        let girth = |fraction: f64| {
            arg(&|p| p.z, &|p| {
                median(p) && (p.y - (base + fraction * stature)).abs() < 0.01 * stature
            })
        };
        Landmarks {
            top,
            sole,
            hands,
            crotch,
            girths: [girth(0.72), girth(0.61), girth(0.52)],
        }
    }

    /// Measures a body of the template's topology.
    ///
    /// # Errors
    /// [`MeshError::Invalid`] when a landmark is out of range for `mesh`
    /// (a mesh of another topology).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::Mesh;
    /// use lie_shapes::app::Landmarks;
    /// use nalgebra::Vector3;
    /// let tetrahedron = Mesh::new(
    ///     vec![Vector3::zeros(), Vector3::x(), Vector3::z(), Vector3::y() * 2.0],
    ///     vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]],
    /// )?;
    /// let landmarks = Landmarks::from_template(&tetrahedron);
    /// assert_eq!(landmarks.top, 3);
    /// assert!((landmarks.measure(&tetrahedron)?.values[0] - 2.0).abs() < 1e-12); // stature
    /// let triangle = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// assert!(landmarks.measure(&triangle).is_err()); // it has no vertex 3
    /// # Ok::<(), lie_shapes::MeshError>(())
    /// ```
    pub fn measure(&self, mesh: &Mesh) -> Result<Measurements, MeshError> {
        let v = mesh.vertices();
        let landmarks = [
            self.top,
            self.sole,
            self.hands[0],
            self.hands[1],
            self.crotch,
        ];
        if let Some(&i) = landmarks
            .iter()
            .chain(&self.girths)
            .find(|&&i| i as usize >= v.len())
        {
            return Err(MeshError::Invalid(format!(
                "landmark vertex {i} is out of range for a mesh of {} vertices",
                v.len()
            )));
        }
        let at = |i: u32| v[i as usize];
        let stature = at(self.top).y - at(self.sole).y;
        let span = (at(self.hands[0]) - at(self.hands[1])).norm();
        let crotch_height = at(self.crotch).y - at(self.sole).y;
        let loops: Vec<Vec<Vector2<f64>>> = self
            .girths
            .iter()
            .map(|&g| slice_loop(mesh, g, stature))
            .collect();
        let breadth = loops[2].iter().map(|p| p.x).fold(f64::MIN, f64::max)
            - loops[2].iter().map(|p| p.x).fold(f64::MAX, f64::min);
        let girths: Vec<f64> = loops.iter().map(|l| hull_perimeter(l)).collect();
        Ok(Measurements {
            values: [
                stature,
                span,
                crotch_height,
                breadth.max(0.0),
                girths[0],
                girths[1],
                girths[2],
            ],
        })
    }
}

/// The (x, z) points where the plane `y = y(landmark) + tiny` cuts the mesh,
/// restricted to the connected loop nearest the landmark (the torso, not an
/// arm cut by the same plane).
fn slice_loop(mesh: &Mesh, landmark: u32, stature: f64) -> Vec<Vector2<f64>> {
    let v = mesh.vertices();
    let height = v[landmark as usize].y + 1e-6 * stature;
    let mut points: Vec<(u64, Vector3<f64>)> = Vec::new();
    let mut links: Vec<(u64, u64)> = Vec::new();
    let key = |a: u32, b: u32| (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
    for &[a, b, c] in mesh.triangles() {
        // On the stack: with a heap buffer per triangle, malloc and free
        // were about 40% of the measurements stage in a profile.
        let mut crossing = [0u64; 3];
        let mut crossings = 0;
        for (i, j) in [(a, b), (b, c), (c, a)] {
            let (p, q) = (v[i as usize], v[j as usize]);
            if (p.y - height) * (q.y - height) < 0.0 {
                let t = (height - p.y) / (q.y - p.y);
                points.push((key(i, j), p + (q - p) * t));
                crossing[crossings] = key(i, j);
                crossings += 1;
            }
        }
        if crossings == 2 {
            links.push((crossing[0], crossing[1]));
        }
    }
    points.sort_by_key(|p| p.0);
    points.dedup_by_key(|p| p.0);
    if points.is_empty() {
        return Vec::new();
    }
    let index = |k: u64| points.binary_search_by_key(&k, |p| p.0).unwrap_or(0);
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (a, b) in links {
        let (ra, rb) = (root(&mut parent, index(a)), root(&mut parent, index(b)));
        parent[ra] = rb;
    }
    let target = v[landmark as usize];
    let nearest = (0..points.len())
        .min_by(|&i, &j| {
            (points[i].1 - target)
                .norm()
                .total_cmp(&(points[j].1 - target).norm())
        })
        .unwrap_or(0);
    let component = root(&mut parent, nearest);
    (0..points.len())
        .filter(|&i| root(&mut parent, i) == component)
        .map(|i| Vector2::new(points[i].1.x, points[i].1.z))
        .collect()
}

/// The perimeter of the convex hull (a tape measure's path).
fn hull_perimeter(points: &[Vector2<f64>]) -> f64 {
    let mut p: Vec<Vector2<f64>> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return 0.0;
    }
    let cross = |o: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>| (a - o).perp(&(b - o));
    let mut hull: Vec<Vector2<f64>> = Vec::new();
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vector2<f64>>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    (0..hull.len())
        .map(|i| (hull[(i + 1) % hull.len()] - hull[i]).norm())
        .sum()
}
