//! Triangle meshes.

use crate::MeshError;
use nalgebra::Vector3;
use std::sync::Arc;

/// A triangle mesh: vertex positions and triangles of vertex indices.
///
/// Always valid: at least one triangle, every index in range, three distinct
/// indices per triangle, finite coordinates. Meshes made from one another by
/// [`Mesh::with_vertices`] share one triangle list (a population of
/// registered meshes holds its topology once).
///
/// # Example
///
/// ```
/// use lie_shapes::Mesh;
/// use nalgebra::Vector3;
///
/// let mesh = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y()],
///     vec![[0, 1, 2]],
/// )?;
/// assert_eq!(mesh.triangle_count(), 1);
/// assert_eq!(mesh.triangle_vertices(0), [Vector3::zeros(), Vector3::x(), Vector3::y()]);
/// # Ok::<(), lie_shapes::MeshError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    vertices: Vec<Vector3<f64>>,
    triangles: Arc<[[u32; 3]]>,
}

/// # Construction
impl Mesh {
    /// A mesh, checked.
    ///
    /// # Errors
    /// [`MeshError::Invalid`] naming the first problem: no triangles, more
    /// than `u32::MAX` vertices, a non-finite coordinate, an index out of
    /// range, or a repeated index within a triangle.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::Mesh;
    /// use nalgebra::Vector3;
    /// let err = Mesh::new(vec![Vector3::zeros(); 3], vec![[0, 1, 3]]).unwrap_err();
    /// assert_eq!(err.to_string(), "invalid mesh: triangle 0 has vertex index 3, but there are 3 vertices");
    /// ```
    pub fn new(vertices: Vec<Vector3<f64>>, triangles: Vec<[u32; 3]>) -> Result<Self, MeshError> {
        if triangles.is_empty() {
            return Err(MeshError::Invalid("the mesh has no triangles".into()));
        }
        if u32::try_from(vertices.len()).is_err() {
            return Err(MeshError::Invalid(format!(
                "{} vertices exceed u32 indices",
                vertices.len()
            )));
        }
        if let Some(i) = vertices
            .iter()
            .position(|v| !v.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::Invalid(format!(
                "vertex {i} has a non-finite coordinate"
            )));
        }
        for (t, triangle) in triangles.iter().enumerate() {
            if let Some(&index) = triangle.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(MeshError::Invalid(format!(
                    "triangle {t} has vertex index {index}, but there are {} vertices",
                    vertices.len()
                )));
            }
            let [a, b, c] = *triangle;
            if a == b || b == c || a == c {
                return Err(MeshError::Invalid(format!(
                    "triangle {t} repeats a vertex: {triangle:?}"
                )));
            }
        }
        Ok(Mesh {
            vertices,
            triangles: triangles.into(),
        })
    }

    /// The same triangles with other vertex positions.
    ///
    /// # Errors
    /// [`MeshError::Invalid`] when the count differs or a coordinate is not finite.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::Mesh;
    /// use nalgebra::Vector3;
    /// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// let moved = mesh.with_vertices(mesh.vertices().iter().map(|v| v * 2.0).collect())?;
    /// assert_eq!(moved.vertices()[1], Vector3::new(2.0, 0.0, 0.0));
    /// # Ok::<(), lie_shapes::MeshError>(())
    /// ```
    pub fn with_vertices(&self, vertices: Vec<Vector3<f64>>) -> Result<Self, MeshError> {
        if vertices.len() != self.vertices.len() {
            return Err(MeshError::Invalid(format!(
                "{} vertices given for a mesh of {}",
                vertices.len(),
                self.vertices.len()
            )));
        }
        if let Some(i) = vertices
            .iter()
            .position(|v| !v.iter().all(|c| c.is_finite()))
        {
            return Err(MeshError::Invalid(format!(
                "vertex {i} has a non-finite coordinate"
            )));
        }
        Ok(Mesh {
            vertices,
            triangles: Arc::clone(&self.triangles),
        })
    }
}

/// # Access and measures
impl Mesh {
    /// The vertex positions.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.vertices().len(), 3);
    /// ```
    pub fn vertices(&self) -> &[Vector3<f64>] {
        &self.vertices
    }

    /// The triangles, as vertex indices.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.triangles(), &[[0, 1, 2]]);
    /// ```
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The number of vertices.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.vertex_count(), 3);
    /// ```
    pub fn vertex_count(&self) -> usize {
        self.vertices.len()
    }

    /// The number of triangles.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.triangle_count(), 1);
    /// ```
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// The three corners of triangle `t`.
    ///
    /// # Panics
    /// When `t >= self.triangle_count()`.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.triangle_vertices(0)[1], nalgebra::Vector3::x());
    /// ```
    pub fn triangle_vertices(&self, t: usize) -> [Vector3<f64>; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// The two edge vectors `(v1 - v0, v2 - v0)` of triangle `t`.
    ///
    /// # Panics
    /// When `t >= self.triangle_count()`.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.triangle_edges(0), [nalgebra::Vector3::x(), nalgebra::Vector3::y()]);
    /// ```
    pub fn triangle_edges(&self, t: usize) -> [Vector3<f64>; 2] {
        let [a, b, c] = self.triangle_vertices(t);
        [b - a, c - a]
    }

    /// The unique undirected edges `(i, j)`, `i < j`, sorted.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(mesh.edges(), vec![(0, 1), (0, 2), (1, 2)]);
    /// ```
    pub fn edges(&self) -> Vec<(u32, u32)> {
        let mut edges: Vec<(u32, u32)> = self
            .triangles
            .iter()
            .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
            .map(|(i, j)| (i.min(j), i.max(j)))
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges
    }

    /// The mean of the vertex positions.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// approx::assert_relative_eq!(mesh.centroid(), nalgebra::Vector3::new(1.0 / 3.0, 1.0 / 3.0, 0.0));
    /// ```
    pub fn centroid(&self) -> Vector3<f64> {
        self.vertices.iter().sum::<Vector3<f64>>() / self.vertices.len() as f64
    }

    /// The length of the bounding box's diagonal: the mesh's size.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// approx::assert_relative_eq!(mesh.size(), 2f64.sqrt());
    /// ```
    pub fn size(&self) -> f64 {
        let first = self.vertices[0];
        let (low, high) = self
            .vertices
            .iter()
            .fold((first, first), |(lo, hi), v| (lo.inf(v), hi.sup(v)));
        (high - low).norm()
    }

    /// Whether `other` has the same vertex count and triangles.
    ///
    /// # Example
    ///
    /// ```
    /// # let mesh = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert!(mesh.same_topology(&mesh.clone()));
    /// ```
    pub fn same_topology(&self, other: &Mesh) -> bool {
        self.vertices.len() == other.vertices.len()
            && (Arc::ptr_eq(&self.triangles, &other.triangles) || self.triangles == other.triangles)
    }

    /// How `other`'s topology differs from this mesh's, or `None`.
    pub(crate) fn topology_difference(&self, other: &Mesh) -> Option<String> {
        if self.vertices.len() != other.vertices.len() {
            return Some(format!(
                "it has {} vertices, the template {}",
                other.vertices.len(),
                self.vertices.len()
            ));
        }
        if self.triangles.len() != other.triangles.len() {
            return Some(format!(
                "it has {} triangles, the template {}",
                other.triangles.len(),
                self.triangles.len()
            ));
        }
        let t = self
            .triangles
            .iter()
            .zip(other.triangles.iter())
            .position(|(a, b)| a != b)?;
        Some(format!(
            "triangle {t} is {:?}, in the template {:?}",
            other.triangles[t], self.triangles[t]
        ))
    }
}
