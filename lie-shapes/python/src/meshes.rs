//! Meshes as numpy arrays, their files, their deformations in `GT^N`, the
//! least-squares reconstruction and geodesics between meshes.

use crate::arrays::{Floats, array};
use crate::errors;
use crate::groups::batch::{Batch, Wrap};
use lie_groups::{GT, Power};
use lie_shapes::{DeformationTemplate, Mesh, Reconstructor, io};
use nalgebra::{Matrix3, Vector3};
use numpy::{
    PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A triangle mesh: vertices (V, 3) float64 and triangles (F, 3) of vertex
/// indices, checked (indices in range, no repeated vertex in a triangle, every
/// coordinate finite). Immutable; equal meshes compare equal.
#[pyclass(module = "lie_shapes", name = "Mesh", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyMesh {
    pub(crate) mesh: Arc<Mesh>,
}

impl PyMesh {
    pub(crate) fn new(mesh: Mesh) -> Self {
        PyMesh {
            mesh: Arc::new(mesh),
        }
    }
}

/// Vertex indices `(F, 3)` of any integer dtype, as `u32` (a `ValueError`
/// naming the first index out of `0..vertex_count`).
fn triangles(faces: &Bound<'_, PyAny>, vertex_count: usize) -> PyResult<Vec<[u32; 3]>> {
    let py = faces.py();
    let numpy = py.import("numpy")?;
    let array = numpy.getattr("asarray")?.call1((faces,))?;
    let untyped = array.cast::<PyUntypedArray>()?;
    let kind = untyped.dtype().kind();
    if !(matches!(kind, b'i' | b'u') || (kind == b'f' && untyped.len() == 0)) {
        let name: String = untyped.dtype().getattr("name")?.extract()?;
        return Err(PyTypeError::new_err(format!(
            "faces: vertex indices must be integers, dtype {name} given"
        )));
    }
    if !(untyped.ndim() == 2 && untyped.shape()[1] == 3) {
        return Err(PyValueError::new_err(format!(
            "faces: expected shape (F, 3), found {}",
            crate::arrays::shape_text(untyped.shape())
        )));
    }
    let converted = array.call_method1("astype", ("int64",))?;
    let indices = converted.cast::<PyArrayDyn<i64>>()?.try_readonly()?;
    let flat: Vec<i64> = indices.as_array().iter().copied().collect();
    flat.chunks_exact(3)
        .enumerate()
        .map(|(t, c)| {
            let mut triangle = [0u32; 3];
            for (k, &index) in c.iter().enumerate() {
                if index < 0 || index as u64 >= vertex_count as u64 {
                    return Err(PyValueError::new_err(format!(
                        "faces: triangle {t} has vertex index {index}, outside 0..{vertex_count}"
                    )));
                }
                triangle[k] = index as u32;
            }
            Ok(triangle)
        })
        .collect()
}

/// Vertices `(V, 3)`, every coordinate finite.
fn vertices(object: &Bound<'_, PyAny>) -> PyResult<Vec<Vector3<f64>>> {
    let floats = match crate::arrays::Dtype::of(object) {
        // float32 vertices are exact in float64.
        crate::arrays::Dtype::F32 => {
            let converted = object.call_method1("astype", ("float64",))?;
            return vertices(&converted);
        }
        crate::arrays::Dtype::F64 => Floats::<f64>::read(object, "vertices")?,
    };
    if !(floats.shape().len() == 2 && floats.shape()[1] == 3) {
        return Err(PyValueError::new_err(format!(
            "vertices: expected shape (V, 3), found {}",
            crate::arrays::shape_text(floats.shape())
        )));
    }
    if let Some((k, value)) = floats.first_non_finite() {
        return Err(PyValueError::new_err(format!(
            "vertices: vertex {} coordinate {} is not finite (found {value})",
            k / 3,
            k % 3
        )));
    }
    Ok(floats
        .slice()
        .chunks_exact(3)
        .map(|v| Vector3::new(v[0], v[1], v[2]))
        .collect())
}

/// Meshes of a Python list.
pub(crate) fn mesh_list(meshes: &Bound<'_, PyAny>) -> PyResult<Vec<Mesh>> {
    meshes
        .try_iter()?
        .enumerate()
        .map(|(i, m)| {
            let m = m?;
            let mesh = m
                .cast::<PyMesh>()
                .map_err(|_| PyTypeError::new_err(format!("meshes: item {i} is not a Mesh")))?;
            Ok(Mesh::clone(&mesh.get().mesh))
        })
        .collect()
}

/// A GT batch (one element per triangle) as a point of `GT^N`.
pub(crate) fn power(object: &Bound<'_, PyAny>) -> PyResult<Power<GT>> {
    let batch = <GT<f64> as Wrap>::unwrap(object)?;
    if batch.batch().is_none() {
        return Err(PyValueError::new_err(
            "a deformation is a batch of GT elements, one per triangle",
        ));
    }
    Ok(Power::new(batch.elements_vec(object.py())?))
}

/// A point of `GT^N` as a GT batch.
pub(crate) fn gt_batch<'py>(
    py: Python<'py>,
    deformation: &Power<GT>,
) -> PyResult<Bound<'py, PyAny>> {
    <GT<f64> as Wrap>::wrap(py, Batch::from_elements(deformation.factors(), false))
}

/// Rotation matrices `(F, 3, 3)` as nalgebra matrices.
pub(crate) fn matrices_of(object: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<Matrix3<f64>>> {
    let (floats, n) = Floats::<f64>::read_finite(object, &[3, 3], what)?;
    if n.is_none() {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape (F, 3, 3)"
        )));
    }
    Ok(floats
        .slice()
        .chunks_exact(9)
        .map(Matrix3::from_row_slice)
        .collect())
}

fn matrices_array<'py>(py: Python<'py>, matrices: &[Matrix3<f64>]) -> PyResult<Bound<'py, PyAny>> {
    let mut flat = Vec::with_capacity(9 * matrices.len());
    for m in matrices {
        for i in 0..3 {
            for j in 0..3 {
                flat.push(m[(i, j)]);
            }
        }
    }
    array(py, flat, Some(matrices.len()), &[3, 3])
}

#[pymethods]
impl PyMesh {
    /// A mesh of vertices (V, 3) (float64; float32 converted exactly) and
    /// triangles (F, 3) of vertex indices (any integer dtype).
    #[new]
    fn py_new(vertices_object: &Bound<'_, PyAny>, faces: &Bound<'_, PyAny>) -> PyResult<Self> {
        let vertices = vertices(vertices_object)?;
        let triangles = triangles(faces, vertices.len())?;
        Mesh::new(vertices, triangles)
            .map(PyMesh::new)
            .map_err(errors::mesh)
    }

    /// Reads an OBJ or PLY file (by its extension). OSError when it cannot
    /// be read, ValueError (naming the file and line) when it is malformed.
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| io::read_mesh(&path))
            .map(PyMesh::new)
            .map_err(errors::mesh)
    }

    /// Writes an OBJ or PLY (binary little-endian) file, by the extension,
    /// through a temporary file: a failed write leaves no partial file.
    fn write(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let mesh = Arc::clone(&self.mesh);
        py.detach(|| io::write_mesh(&path, &mesh))
            .map_err(errors::mesh)
    }

    /// The vertices, (V, 3) float64 (a copy).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self
            .mesh
            .vertices()
            .iter()
            .flat_map(|v| [v.x, v.y, v.z])
            .collect();
        array(py, flat, Some(self.mesh.vertex_count()), &[3])
    }

    /// The triangles, (F, 3) int64 vertex indices.
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<i64> = self
            .mesh
            .triangles()
            .iter()
            .flat_map(|t| t.map(i64::from))
            .collect();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([self.mesh.triangle_count(), 3])?
            .into_any())
    }

    /// The number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.mesh.vertex_count()
    }

    /// The number of triangles.
    #[getter]
    fn triangle_count(&self) -> usize {
        self.mesh.triangle_count()
    }

    /// The same triangles with other vertices (V, 3).
    fn with_vertices(&self, vertices_object: &Bound<'_, PyAny>) -> PyResult<Self> {
        let vertices = vertices(vertices_object)?;
        self.mesh
            .with_vertices(vertices)
            .map(PyMesh::new)
            .map_err(errors::mesh)
    }

    fn __repr__(&self) -> String {
        format!(
            "Mesh(<{} vertices, {} triangles>)",
            self.mesh.vertex_count(),
            self.mesh.triangle_count()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let this = slf.get();
        Ok((slf.get_type(), (this.vertices(py)?, this.faces(py)?))
            .into_pyobject(py)?
            .into_any())
    }
}

/// A template mesh prepared for deformations: each triangle's canonical
/// frame (Definition 4 of the paper) for encoding meshes of its topology as
/// points of GT^N (one GT element (R, A, S) per triangle, Eq. 2), decoding
/// them to 3x3 matrices R R_X^T A S R_X, and the least-squares
/// reconstruction of vertices from such matrices (factored once).
#[pyclass(module = "lie_shapes", name = "Deformations", frozen)]
pub(crate) struct PyDeformations {
    template: Arc<DeformationTemplate>,
    reconstructor: Arc<Reconstructor>,
}

#[pymethods]
impl PyDeformations {
    /// Prepares the template. ValueError naming the first degenerate
    /// triangle.
    #[new]
    fn py_new(py: Python<'_>, template: PyRef<'_, PyMesh>) -> PyResult<Self> {
        let mesh = Arc::clone(&template.mesh);
        let (template, reconstructor) = py.detach(|| {
            let template = DeformationTemplate::new(&mesh).map_err(errors::value)?;
            let reconstructor = Reconstructor::new(&mesh).map_err(errors::value)?;
            Ok::<_, PyErr>((template, reconstructor))
        })?;
        Ok(PyDeformations {
            template: Arc::new(template),
            reconstructor: Arc::new(reconstructor),
        })
    }

    /// The template mesh.
    #[getter]
    fn template(&self) -> PyMesh {
        PyMesh::new(self.template.mesh().clone())
    }

    /// The deformation of the template onto a mesh of its topology: a GT
    /// batch, one element per triangle. ValueError naming the first triangle
    /// that cannot be encoded.
    fn encode<'py>(
        &self,
        py: Python<'py>,
        mesh: PyRef<'py, PyMesh>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (template, target) = (Arc::clone(&self.template), Arc::clone(&mesh.mesh));
        let deformation = py
            .detach(|| template.encode(&target))
            .map_err(errors::value)?;
        gt_batch(py, &deformation)
    }

    /// The 3x3 matrices Q_t = R R_X^T A S R_X of a deformation (a GT batch of
    /// one element per triangle), (F, 3, 3).
    fn decode<'py>(
        &self,
        py: Python<'py>,
        deformation: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let deformation = power(deformation)?;
        let template = Arc::clone(&self.template);
        let matrices = py
            .detach(|| template.decode(&deformation))
            .map_err(errors::value)?;
        matrices_array(py, &matrices)
    }

    /// The least-squares mesh whose triangles' edges best match Q_t times the
    /// template's (matrices (F, 3, 3)), each connected part placed at its
    /// template centroid.
    fn reconstruct(&self, py: Python<'_>, matrices: &Bound<'_, PyAny>) -> PyResult<PyMesh> {
        let matrices = matrices_of(matrices, "matrices")?;
        let reconstructor = Arc::clone(&self.reconstructor);
        py.detach(|| reconstructor.reconstruct(&matrices))
            .map(PyMesh::new)
            .map_err(errors::value)
    }

    /// The mesh of a deformation: decode, then reconstruct.
    fn mesh(&self, py: Python<'_>, deformation: &Bound<'_, PyAny>) -> PyResult<PyMesh> {
        let deformation = power(deformation)?;
        let (template, reconstructor) =
            (Arc::clone(&self.template), Arc::clone(&self.reconstructor));
        py.detach(|| {
            let matrices = template.decode(&deformation).map_err(errors::value)?;
            reconstructor.reconstruct(&matrices).map_err(errors::value)
        })
        .map(PyMesh::new)
    }

    /// The geodesic distance between two meshes' deformations in GT^N (the
    /// Frobenius metric, triangle by triangle).
    fn geodesic_distance(
        &self,
        py: Python<'_>,
        a: PyRef<'_, PyMesh>,
        b: PyRef<'_, PyMesh>,
    ) -> PyResult<f64> {
        let (template, a, b) = (
            Arc::clone(&self.template),
            Arc::clone(&a.mesh),
            Arc::clone(&b.mesh),
        );
        py.detach(|| lie_shapes::geodesic_distance(&template, &a, &b))
            .map_err(errors::model)
    }

    /// The meshes along the geodesic from a (t = 0) to b (t = 1) in GT^N, at
    /// each t (extrapolation outside [0, 1]), reconstructed.
    fn interpolate(
        &self,
        py: Python<'_>,
        a: PyRef<'_, PyMesh>,
        b: PyRef<'_, PyMesh>,
        ts: Vec<f64>,
    ) -> PyResult<Vec<PyMesh>> {
        let (template, reconstructor) =
            (Arc::clone(&self.template), Arc::clone(&self.reconstructor));
        let (a, b) = (Arc::clone(&a.mesh), Arc::clone(&b.mesh));
        crate::arrays::check_path_parameters(&ts)?;
        let meshes = py
            .detach(|| lie_shapes::interpolate_meshes(&template, &reconstructor, &a, &b, &ts))
            .map_err(errors::model)?;
        Ok(meshes.into_iter().map(PyMesh::new).collect())
    }
}

/// Adds the mesh classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyMesh>()?;
    m.add_class::<PyDeformations>()?;
    Ok(())
}
