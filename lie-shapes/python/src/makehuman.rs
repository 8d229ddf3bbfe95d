//! The MakeHuman population and poser of `lie_shapes::app`, for test data:
//! the bodies of the `lie-bodies` program, posed or not.

use crate::errors;
use crate::groups::batch::{Batch, Wrap};
use crate::meshes::PyMesh;
use crate::model::PyPartLabels;
use lie_groups::SO3;
use lie_shapes::PartLabels;
use lie_shapes::app::makehuman::{Assets, Rig, posed_population, sample_parameters, sample_poses};
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// The CC0 MakeHuman assets: the base mesh and the targets that morph it
/// into bodies.
#[pyclass(module = "lie_shapes.makehuman", name = "MakeHumanAssets", frozen)]
pub(crate) struct PyAssets {
    assets: Arc<Assets>,
}

#[pymethods]
impl PyAssets {
    /// Loads the assets from a MakeHuman 1.x or MPFB2 asset folder.
    /// OSError when a file cannot be read, ValueError when one is malformed.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let assets = py.detach(|| Assets::load(&path)).map_err(errors::value)?;
        Ok(PyAssets {
            assets: Arc::new(assets),
        })
    }

    /// The base mesh (the template of every body), 13,380 vertices and
    /// 26,756 triangles.
    #[getter]
    fn base(&self) -> PyMesh {
        PyMesh::new(self.assets.base().clone())
    }

    /// The measurement modifiers' names.
    #[getter]
    fn measure_names(&self) -> Vec<String> {
        self.assets.measure_names()
    }

    /// The population of lie-bodies reproduce --bodies n --seed seed: n
    /// bodies (in decimetres), the same meshes as the program's, in order.
    #[pyo3(signature = (n, seed = 1))]
    fn population(&self, py: Python<'_>, n: usize, seed: u64) -> PyResult<Vec<PyMesh>> {
        let assets = Arc::clone(&self.assets);
        let meshes = py
            .detach(|| {
                let parameters = sample_parameters(n, seed, &assets.measure_names());
                assets.population(&parameters)
            })
            .map_err(errors::value)?;
        Ok(meshes.into_iter().map(PyMesh::new).collect())
    }
}

/// The MPFB2 rig: bones, skinning weights, forward kinematics and linear
/// blend skinning.
#[pyclass(module = "lie_shapes.makehuman", name = "MakeHumanRig", frozen)]
pub(crate) struct PyRig {
    rig: Arc<Rig>,
}

#[pymethods]
impl PyRig {
    /// Loads the rig from the asset folder.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let rig = py.detach(|| Rig::load(&path)).map_err(errors::value)?;
        Ok(PyRig { rig: Arc::new(rig) })
    }

    /// The bones' names, in the order of the part indices.
    #[getter]
    fn bone_names(&self) -> Vec<String> {
        self.rig.bone_names().map(str::to_string).collect()
    }

    /// The base mesh's triangles labelled by bone (the bone of the largest
    /// summed skinning weight of the triangle's vertices), one part per bone.
    fn part_labels(&self, mesh: PyRef<'_, PyMesh>) -> PyResult<PyPartLabels> {
        let parts =
            PartLabels::from_vertex_weights(&mesh.mesh, &self.rig.body_weights(), self.rig.len())
                .map_err(errors::factoring)?;
        Ok(PyPartLabels::new(parts))
    }

    /// The population of lie-bodies reproduce --posed --pose-spread spread:
    /// n bodies, each in a random anatomical pose, with each body's bone
    /// rotations (a list of SO3 batches, one rotation per bone).
    #[pyo3(signature = (assets, n, seed = 1, spread = 0.5))]
    fn posed_population(
        &self,
        py: Python<'_>,
        assets: PyRef<'_, PyAssets>,
        n: usize,
        seed: u64,
        spread: f64,
    ) -> PyResult<(Vec<PyMesh>, Vec<Py<PyAny>>)> {
        let (rig, assets) = (Arc::clone(&self.rig), Arc::clone(&assets.assets));
        let (meshes, rotations) = py.detach(|| {
            let parameters = sample_parameters(n, seed, &assets.measure_names());
            let poses = sample_poses(n, seed, spread).map_err(errors::value)?;
            let meshes =
                posed_population(&assets, &rig, &parameters, &poses).map_err(errors::value)?;
            let rotations = (0..n)
                .map(|i| {
                    let vertices = assets
                        .full_vertices(&parameters[i], i)
                        .map_err(errors::value)?;
                    rig.bone_rotations(&vertices, &poses[i])
                        .map_err(errors::value)
                })
                .collect::<PyResult<Vec<Vec<SO3>>>>()?;
            Ok::<_, PyErr>((meshes, rotations))
        })?;
        let rotations = rotations
            .iter()
            .map(|r| Ok(<SO3<f64> as Wrap>::wrap(py, Batch::from_elements(r, false))?.unbind()))
            .collect::<PyResult<Vec<_>>>()?;
        Ok((meshes.into_iter().map(PyMesh::new).collect(), rotations))
    }
}

/// Adds the MakeHuman classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAssets>()?;
    m.add_class::<PyRig>()?;
    Ok(())
}
