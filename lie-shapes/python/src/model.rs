//! The shape model of `lie-shapes` (fit, project, synthesize, reconstruct,
//! save and load, the program's file format) and the factored pose/shape
//! model (unpose, repose, Kabsch pose).

use crate::arrays::{Floats, array};
use crate::errors;
use crate::groups::batch::{Batch, Wrap};
use crate::meshes::{PyMesh, gt_batch, mesh_list, power};
use lie_groups::{GT, Power, SO3};
use lie_shapes::{
    Blend, DeformationTemplate, Encoding, FactoredModel, FactoringError, FitRoute, MeshEncoder,
    MeshSynthesis, ModelOptions, PartLabels, Pose, Reconstructor, Samples, ShapeModel,
    TrianglePose, estimate_pose, repose, repose_mesh, unpose,
};
use lie_stats::{ComponentCount, SketchOptions};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::path::PathBuf;
use std::sync::Arc;

/// The encoding named `name`: "lie" (GT^N, Karcher mean and PGA),
/// "sumner-popovic", "regularized" or "lie-matrices" (R^(9N), PCA).
pub(crate) fn encoding(name: &str) -> PyResult<Encoding> {
    Encoding::from_key(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "encoding '{name}': use 'lie', 'sumner-popovic', 'regularized' or 'lie-matrices'"
        ))
    })
}

/// A component count: None (all), an integer, or a variance fraction.
pub(crate) fn components(object: Option<&Bound<'_, PyAny>>) -> PyResult<ComponentCount> {
    match object.filter(|c| !c.is_none()) {
        None => Ok(ComponentCount::All),
        Some(c) => match c.extract::<usize>() {
            Ok(count) => Ok(ComponentCount::Count(count)),
            Err(_) => Ok(ComponentCount::VarianceFraction(c.extract::<f64>()?)),
        },
    }
}

/// Coefficient lists `(M, k)` or one list `(k,)`, with whether it was one.
fn coefficient_lists(object: &Bound<'_, PyAny>) -> PyResult<(Vec<Vec<f64>>, bool)> {
    let floats = Floats::<f64>::read(object, "coefficients")?;
    match *floats.shape() {
        [_] => Ok((vec![floats.slice().to_vec()], true)),
        [m, k] => Ok((
            (0..m)
                .map(|i| floats.slice()[i * k..(i + 1) * k].to_vec())
                .collect(),
            false,
        )),
        _ => Err(PyValueError::new_err(format!(
            "coefficients: expected shape (k,) or (M, k), found {}",
            crate::arrays::shape_text(floats.shape())
        ))),
    }
}

/// A statistical shape model of registered meshes (Section 3 of the
/// paper): each mesh encoded against the template (per-triangle (R, A, S) in
/// GT^N for "lie", 3x3 matrices for the Euclidean encodings), the mean and
/// principal directions, and meshes from coefficients by reconstruction.
/// Saved models are the files of the lie-bodies program, byte for byte.
#[pyclass(module = "lie_shapes", name = "ShapeModel", frozen)]
pub(crate) struct PyShapeModel {
    model: Arc<ShapeModel>,
}

impl PyShapeModel {
    /// The Python object of a model.
    pub(crate) fn new(model: ShapeModel) -> Self {
        PyShapeModel {
            model: Arc::new(model),
        }
    }

    /// The streamed fit and its coefficients.
    fn fit_streamed(
        py: Python<'_>,
        template: &PyMesh,
        meshes: &Bound<'_, PyAny>,
        encoding: &str,
        components: Option<&Bound<'_, PyAny>>,
        route: &str,
        sketch: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<(Self, Vec<Vec<f64>>)> {
        // The mean takes the step its route takes best (Newton's for the
        // sketched route's passes), as the program's and the Dask fit's.
        let options = ModelOptions {
            coefficients: true,
            ..ModelOptions::new(self::encoding(encoding)?, self::components(components)?)
                .with_route(fit_route(route, sketch)?)
        };
        let meshes = mesh_list(meshes)?;
        let template = Arc::clone(&template.mesh);
        let (model, coefficients) = py
            .detach(|| {
                let encoder = MeshEncoder::new(&template, options.encoding)?;
                let fit = ShapeModel::fit(encoder, Samples::streamed(&meshes), &options)?;
                Ok::<_, lie_shapes::ModelError>((fit.model, fit.coefficients.unwrap_or_default()))
            })
            .map_err(errors::model)?;
        Ok((
            PyShapeModel {
                model: Arc::new(model),
            },
            coefficients,
        ))
    }

    fn run<R: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&ShapeModel) -> Result<R, lie_shapes::ModelError> + Send,
    ) -> PyResult<R> {
        let model = Arc::clone(&self.model);
        py.detach(move || f(&model)).map_err(errors::model)
    }
}

#[pymethods]
impl PyShapeModel {
    /// Fits a model: the model of `lie-bodies fit` on the same meshes, byte
    /// for byte (meshes: a list of Mesh of the template's topology; encoding
    /// "lie" (default), "sumner-popovic", "regularized" or "lie-matrices";
    /// components None (all with nonzero variance), a count, or a variance
    /// fraction). The meshes are encoded a batch at a time (the streamed fit
    /// of `lie-bodies reproduce`), never all held encoded. route "held"
    /// (default, exact) or "sketched" (the mean by passes with Newton steps, then a randomized
    /// range finder: memory independent of the mesh count; components must
    /// be a count; sketch: {"oversampling": 30, "power_iterations": 2,
    /// "seed": int}, each optional).
    #[staticmethod]
    #[pyo3(signature = (template, meshes, encoding = "lie", components = None, route = "held", sketch = None))]
    fn fit(
        py: Python<'_>,
        template: PyRef<'_, PyMesh>,
        meshes: &Bound<'_, PyAny>,
        encoding: &str,
        components: Option<&Bound<'_, PyAny>>,
        route: &str,
        sketch: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        Ok(Self::fit_streamed(py, &template, meshes, encoding, components, route, sketch)?.0)
    }

    /// fit() with the training meshes' coefficients, (M, k), from the same
    /// pass.
    #[staticmethod]
    #[pyo3(signature = (template, meshes, encoding = "lie", components = None, route = "held", sketch = None))]
    fn fit_and_project<'py>(
        py: Python<'py>,
        template: PyRef<'py, PyMesh>,
        meshes: &Bound<'py, PyAny>,
        encoding: &str,
        components: Option<&Bound<'py, PyAny>>,
        route: &str,
        sketch: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<(Self, Bound<'py, PyAny>)> {
        let (model, coefficients) =
            Self::fit_streamed(py, &template, meshes, encoding, components, route, sketch)?;
        let (m, k) = (coefficients.len(), model.model.component_count());
        let flat = coefficients.into_iter().flatten().collect();
        Ok((model, array(py, flat, Some(m), &[k])?))
    }

    /// Loads a model file (written by save() or by lie-bodies fit). OSError
    /// when it cannot be read, ValueError when it is not a valid model.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let model = py
            .detach(|| ShapeModel::load(&path))
            .map_err(errors::model)?;
        Ok(PyShapeModel {
            model: Arc::new(model),
        })
    }

    /// The model from the bytes of a model file.
    #[staticmethod]
    fn from_bytes(py: Python<'_>, data: Vec<u8>) -> PyResult<Self> {
        let model = py
            .detach(|| ShapeModel::from_bytes(&data))
            .map_err(errors::model)?;
        Ok(PyShapeModel {
            model: Arc::new(model),
        })
    }

    /// Saves the model (the lie-bodies file format) through a temporary
    /// file: a failed save leaves whatever was at path as it was.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        self.run(py, |m| m.save(&path))
    }

    /// The bytes of the model file.
    fn to_bytes<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.model.to_bytes())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        let constructor = slf.get_type().getattr("from_bytes")?;
        Ok((constructor, (slf.get().to_bytes(py),))
            .into_pyobject(py)?
            .into_any())
    }

    /// The coefficients of a mesh, (k,), or of a list of meshes, (M, k).
    fn project<'py>(
        &self,
        py: Python<'py>,
        meshes: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = self.model.component_count();
        if let Ok(mesh) = meshes.cast::<PyMesh>() {
            let mesh = Arc::clone(&mesh.get().mesh);
            let coefficients = self.run(py, move |m| m.project(&mesh))?;
            return array(py, coefficients, None, &[k]);
        }
        let meshes = mesh_list(meshes)?;
        let count = meshes.len();
        let lists = self.run(py, move |m| m.batch().project(&meshes))?;
        array(py, lists.into_iter().flatten().collect(), Some(count), &[k])
    }

    /// The mesh of coefficients (k',), k' <= k (the rest 0), or the meshes of
    /// coefficient lists (M, k').
    fn synthesize(&self, py: Python<'_>, coefficients: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let (lists, one) = coefficient_lists(coefficients)?;
        let meshes = self.run(py, move |m| {
            let slices: Vec<&[f64]> = lists.iter().map(Vec::as_slice).collect();
            if one {
                Ok(vec![m.synthesize(slices[0])?])
            } else {
                m.batch().synthesize(&slices, MeshSynthesis::meshes())
            }
        })?;
        let mut meshes: Vec<PyMesh> = meshes.into_iter().map(PyMesh::new).collect();
        if one {
            return Ok(Py::new(py, meshes.remove(0))?.into_any());
        }
        Ok(meshes.into_pyobject(py)?.into_any().unbind())
    }

    /// The mesh synthesized from the first k coefficients of a mesh.
    fn reconstruct(&self, py: Python<'_>, mesh: PyRef<'_, PyMesh>, k: usize) -> PyResult<PyMesh> {
        let mesh = Arc::clone(&mesh.mesh);
        self.run(py, move |m| m.reconstruct(&mesh, k))
            .map(PyMesh::new)
    }

    /// The mean mesh (all coefficients 0).
    fn mean_mesh(&self, py: Python<'_>) -> PyResult<PyMesh> {
        self.run(py, |m| m.mean_mesh()).map(PyMesh::new)
    }

    /// The geodesic distance between two meshes in the model's encoding.
    fn geodesic_distance(
        &self,
        py: Python<'_>,
        a: PyRef<'_, PyMesh>,
        b: PyRef<'_, PyMesh>,
    ) -> PyResult<f64> {
        let (a, b) = (Arc::clone(&a.mesh), Arc::clone(&b.mesh));
        self.run(py, move |m| m.geodesic_distance(&a, &b))
    }

    /// The meshes along the geodesic from a to b, at each t.
    fn interpolate(
        &self,
        py: Python<'_>,
        a: PyRef<'_, PyMesh>,
        b: PyRef<'_, PyMesh>,
        ts: Vec<f64>,
    ) -> PyResult<Vec<PyMesh>> {
        crate::arrays::check_path_parameters(&ts)?;
        let (a, b) = (Arc::clone(&a.mesh), Arc::clone(&b.mesh));
        let meshes = self.run(py, move |m| m.interpolate(&a, &b, &ts))?;
        Ok(meshes.into_iter().map(PyMesh::new).collect())
    }

    /// The template mesh.
    #[getter]
    fn template(&self) -> PyMesh {
        PyMesh::new(self.model.template().clone())
    }

    /// "lie", "sumner-popovic", "regularized" or "lie-matrices".
    #[getter]
    fn encoding(&self) -> &'static str {
        self.model.encoding().key()
    }

    /// The number of principal directions k.
    #[getter]
    fn component_count(&self) -> usize {
        self.model.component_count()
    }

    /// The variances of the directions, (k,).
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = self.model.eigenvalues();
        let k = values.len();
        array(py, values, Some(k), &[])
    }

    /// Their square roots, (k,).
    #[getter]
    fn standard_deviations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let values = self.model.standard_deviations();
        let k = values.len();
        array(py, values, Some(k), &[])
    }

    /// The total variance of the training meshes about the mean.
    #[getter]
    fn total_variance(&self) -> f64 {
        self.model.total_variance()
    }

    fn __repr__(&self) -> String {
        format!(
            "ShapeModel(encoding={:?}, components={}, triangles={})",
            self.model.encoding().key(),
            self.model.component_count(),
            self.model.template().triangle_count()
        )
    }
}

/// The fit route named by `route`, with the sketch's options from `sketch`.
pub(crate) fn fit_route(route: &str, sketch: Option<&Bound<'_, PyDict>>) -> PyResult<FitRoute> {
    let mut options = SketchOptions::default();
    if let Some(sketch) = sketch {
        for (key, value) in sketch.iter() {
            let key: String = key.extract()?;
            match key.as_str() {
                "oversampling" => options.oversampling = value.extract()?,
                "power_iterations" => options.power_iterations = value.extract()?,
                "seed" => options.seed = value.extract()?,
                other => {
                    return Err(PyValueError::new_err(format!(
                        "sketch: unknown option '{other}' (oversampling, power_iterations, seed)"
                    )));
                }
            }
        }
    }
    match (route, sketch) {
        ("sketched", _) => Ok(FitRoute::Sketched(options)),
        ("held", None) => Ok(FitRoute::Held),
        ("held", Some(_)) => Err(PyValueError::new_err(
            "sketch options are for route='sketched'",
        )),
        (other, _) => Err(PyValueError::new_err(format!(
            "route '{other}': use 'held' or 'sketched'"
        ))),
    }
}

/// One rotation per triangle from an SO3 batch.
fn triangle_pose(rotations: &Bound<'_, PyAny>) -> PyResult<TrianglePose> {
    let batch = <SO3<f64> as Wrap>::unwrap(rotations)?;
    TrianglePose::from_rotations(batch.elements_vec(rotations.py())?).map_err(errors::factoring)
}

/// A mesh's triangles labelled with body parts, for unposing by parts.
#[pyclass(module = "lie_shapes", name = "PartLabels", frozen)]
pub(crate) struct PyPartLabels {
    parts: Arc<PartLabels>,
}

impl PyPartLabels {
    pub(crate) fn new(parts: PartLabels) -> Self {
        PyPartLabels {
            parts: Arc::new(parts),
        }
    }
}

#[pymethods]
impl PyPartLabels {
    /// Parts from one label in 0..part_count per triangle of the mesh.
    #[staticmethod]
    fn from_labels(
        mesh: PyRef<'_, PyMesh>,
        labels: Vec<usize>,
        part_count: usize,
    ) -> PyResult<Self> {
        let parts =
            PartLabels::from_labels(&mesh.mesh, labels, part_count).map_err(errors::factoring)?;
        Ok(PyPartLabels {
            parts: Arc::new(parts),
        })
    }

    /// Parts from skinning weights: for each vertex a list of (part, weight);
    /// a triangle's label is the part of the largest summed weight.
    #[staticmethod]
    fn from_vertex_weights(
        mesh: PyRef<'_, PyMesh>,
        weights: Vec<Vec<(usize, f64)>>,
        part_count: usize,
    ) -> PyResult<Self> {
        let parts = PartLabels::from_vertex_weights(&mesh.mesh, &weights, part_count)
            .map_err(errors::factoring)?;
        Ok(PyPartLabels {
            parts: Arc::new(parts),
        })
    }

    /// The label of each triangle.
    #[getter]
    fn labels(&self) -> Vec<usize> {
        self.parts.labels().to_vec()
    }

    /// The number of parts.
    #[getter]
    fn part_count(&self) -> usize {
        self.parts.part_count()
    }

    /// One rotation per triangle from one per part (an SO3 batch of
    /// part_count), by the triangle's label ("rigid") or by the blend of its
    /// parts' rotations by its skinning weights ("skinning").
    #[pyo3(signature = (part_rotations, blend = "rigid"))]
    fn triangle_rotations<'py>(
        &self,
        py: Python<'py>,
        part_rotations: &Bound<'py, PyAny>,
        blend: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let blend = match blend {
            "rigid" => Blend::Rigid,
            "skinning" => Blend::Skinning,
            other => {
                return Err(PyValueError::new_err(format!(
                    "blend '{other}': use 'rigid' or 'skinning'"
                )));
            }
        };
        let pose = Pose::new(<SO3<f64> as Wrap>::unwrap(part_rotations)?.elements_vec(py)?)
            .map_err(errors::factoring)?;
        let parts = Arc::clone(&self.parts);
        let rotations = py
            .detach(|| TrianglePose::new(&parts, &pose, blend))
            .map_err(errors::factoring)?;
        <SO3<f64> as Wrap>::wrap(py, Batch::from_elements(rotations.rotations(), false))
    }

    /// Each part's rotation taking the template's vertices of the part onto
    /// the posed mesh's, by Kabsch's least squares: an SO3 batch of
    /// part_count. ValueError naming a part whose vertices do not fix a
    /// rotation (collinear or fewer than three).
    fn estimate_pose<'py>(
        &self,
        py: Python<'py>,
        template: PyRef<'py, PyMesh>,
        posed: PyRef<'py, PyMesh>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (parts, template, posed) = (
            Arc::clone(&self.parts),
            Arc::clone(&template.mesh),
            Arc::clone(&posed.mesh),
        );
        let pose = py
            .detach(|| estimate_pose(&template, &posed, &parts))
            .map_err(errors::factoring)?;
        <SO3<f64> as Wrap>::wrap(py, Batch::from_elements(pose.rotations(), false))
    }
}

/// The shape part of a posed deformation (a GT batch, one element per
/// triangle): (R, A, S) -> (R_t^T R, A, S) with the triangle's pose rotation
/// R_t (an SO3 batch, one per triangle).
#[pyfunction(name = "unpose")]
fn py_unpose<'py>(
    py: Python<'py>,
    deformation: &Bound<'py, PyAny>,
    rotations: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    turned(py, deformation, rotations, unpose)
}

/// The posed deformation of a shape part: (R, A, S) -> (R_t R, A, S).
#[pyfunction(name = "repose")]
fn py_repose<'py>(
    py: Python<'py>,
    shape: &Bound<'py, PyAny>,
    rotations: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    turned(py, shape, rotations, repose)
}

/// `turn` (unpose or repose) of a GT batch by an SO3 batch of triangle
/// rotations, with the GIL released.
fn turned<'py>(
    py: Python<'py>,
    deformation: &Bound<'py, PyAny>,
    rotations: &Bound<'py, PyAny>,
    turn: fn(&Power<GT>, &TrianglePose) -> Result<Power<GT>, FactoringError>,
) -> PyResult<Bound<'py, PyAny>> {
    let (deformation, pose) = (power(deformation)?, triangle_pose(rotations)?);
    let turned = py
        .detach(|| turn(&deformation, &pose))
        .map_err(errors::factoring)?;
    gt_batch(py, &turned)
}

/// The mesh of a shape part reposed: repose, decode and reconstruct against
/// the template.
#[pyfunction(name = "repose_mesh")]
fn py_repose_mesh(
    py: Python<'_>,
    template: PyRef<'_, PyMesh>,
    shape: &Bound<'_, PyAny>,
    rotations: &Bound<'_, PyAny>,
) -> PyResult<PyMesh> {
    let (shape, pose) = (power(shape)?, triangle_pose(rotations)?);
    let template = Arc::clone(&template.mesh);
    py.detach(|| {
        let deformations = DeformationTemplate::new(&template).map_err(errors::value)?;
        let reconstructor = Reconstructor::new(&template).map_err(errors::value)?;
        repose_mesh(&deformations, &reconstructor, &shape, &pose).map_err(errors::factoring)
    })
    .map(PyMesh::new)
}

/// A shape model of bodies in different poses, fitted to their shape parts
/// (each body unposed by its own pose), so that its statistics are of the
/// shapes alone.
#[pyclass(module = "lie_shapes", name = "FactoredModel", frozen)]
pub(crate) struct PyFactoredModel {
    model: Arc<FactoredModel>,
}

fn poses(rotations: &Bound<'_, PyAny>) -> PyResult<Vec<TrianglePose>> {
    rotations.try_iter()?.map(|r| triangle_pose(&r?)).collect()
}

#[pymethods]
impl PyFactoredModel {
    /// Fits the model: bodies (Mesh list), and for each its triangle
    /// rotations (a list of SO3 batches, one rotation per triangle);
    /// encoding "lie" or "lie-matrices".
    #[staticmethod]
    #[pyo3(signature = (template, bodies, rotations, encoding = "lie", components = None))]
    fn fit(
        py: Python<'_>,
        template: PyRef<'_, PyMesh>,
        bodies: &Bound<'_, PyAny>,
        rotations: &Bound<'_, PyAny>,
        encoding: &str,
        components: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let options = ModelOptions::new(self::encoding(encoding)?, self::components(components)?);
        let (bodies, poses) = (mesh_list(bodies)?, poses(rotations)?);
        let template = Arc::clone(&template.mesh);
        let model = py
            .detach(|| FactoredModel::fit(&template, &bodies, &poses, &options))
            .map_err(errors::factoring)?;
        Ok(PyFactoredModel {
            model: Arc::new(model),
        })
    }

    /// The shape model of the shape parts.
    #[getter]
    fn shape_model(&self) -> PyShapeModel {
        PyShapeModel {
            model: Arc::new(self.model.shape_model().clone()),
        }
    }

    /// The shape coefficients (k,) of a body in its pose (triangle rotations).
    fn project<'py>(
        &self,
        py: Python<'py>,
        body: PyRef<'py, PyMesh>,
        rotations: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (body, pose, model) = (
            Arc::clone(&body.mesh),
            triangle_pose(rotations)?,
            Arc::clone(&self.model),
        );
        let c = py
            .detach(|| model.project(&body, &pose))
            .map_err(errors::factoring)?;
        let k = c.len();
        array(py, c, None, &[k])
    }

    /// The body of shape coefficients in a pose (triangle rotations).
    fn synthesize(
        &self,
        py: Python<'_>,
        coefficients: Vec<f64>,
        rotations: &Bound<'_, PyAny>,
    ) -> PyResult<PyMesh> {
        let (pose, model) = (triangle_pose(rotations)?, Arc::clone(&self.model));
        py.detach(|| model.synthesize(&coefficients, &pose))
            .map(PyMesh::new)
            .map_err(errors::factoring)
    }
}

/// Adds the model classes and functions to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyShapeModel>()?;
    m.add_class::<PyPartLabels>()?;
    m.add_class::<PyFactoredModel>()?;
    m.add_function(wrap_pyfunction!(py_unpose, m)?)?;
    m.add_function(wrap_pyfunction!(py_repose, m)?)?;
    m.add_function(wrap_pyfunction!(py_repose_mesh, m)?)?;
    Ok(())
}
