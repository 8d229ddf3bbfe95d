//! The MakeHuman population and poser of `lie_shapes::app`, for test data:
//! the bodies of the `lie-bodies` program, posed or not.

use crate::errors;
use crate::groups::batch::{Batch, Wrap};
use crate::meshes::PyMesh;
use crate::model::PyPartLabels;
use lie_groups::SO3;
use lie_shapes::PartLabels;
use lie_shapes::app::makehuman::{
    Assets, GeneratedBodies, Rig, posed_population, sample_parameters, sample_poses,
};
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

/// The population of lie-bodies reproduce --bodies count --seed seed
/// (with spread: --posed --pose-spread spread) made on demand: body i is
/// made whenever it is asked for, bit for bit the same each time, and never
/// kept (what it holds is the assets, the rig and the parameter tables).
/// Pickled as its arguments: where it is unpickled (a Dask worker), the
/// asset folder must be at the same path.
#[pyclass(module = "lie_shapes.makehuman", name = "GeneratedBodies", frozen)]
pub(crate) struct PyGeneratedBodies {
    pub(crate) bodies: Arc<GeneratedBodies>,
    arguments: (PathBuf, usize, u64, Option<f64>),
}

#[pymethods]
impl PyGeneratedBodies {
    /// The count bodies of seed seed of the asset folder data, posed with
    /// the folder's rig when spread (in [0, 1]) is given. OSError or
    /// ValueError when the assets or the rig do not load.
    #[new]
    #[pyo3(signature = (data, count, seed = 1, spread = None))]
    fn new(
        py: Python<'_>,
        data: PathBuf,
        count: usize,
        seed: u64,
        spread: Option<f64>,
    ) -> PyResult<Self> {
        let bodies = py
            .detach(|| GeneratedBodies::sample(&data, count, seed, spread))
            .map_err(errors::value)?;
        Ok(PyGeneratedBodies {
            bodies: Arc::new(bodies),
            arguments: (data, count, seed, spread),
        })
    }

    fn __len__(&self) -> usize {
        self.bodies.len()
    }

    /// The template of every body (the assets' base mesh).
    #[getter]
    fn template(&self) -> PyMesh {
        PyMesh::new(self.bodies.assets().base().clone())
    }

    /// Body index, made now (ValueError beyond the population).
    fn body(&self, py: Python<'_>, index: usize) -> PyResult<PyMesh> {
        let bodies = Arc::clone(&self.bodies);
        py.detach(|| bodies.body(index))
            .map(PyMesh::new)
            .map_err(errors::value)
    }

    /// Bodies start..stop, made now, in parallel.
    fn bodies(&self, py: Python<'_>, start: usize, stop: usize) -> PyResult<Vec<PyMesh>> {
        let bodies = Arc::clone(&self.bodies);
        let meshes = py
            .detach(|| bodies.bodies(start..stop.max(start)))
            .map_err(errors::value)?;
        Ok(meshes.into_iter().map(PyMesh::new).collect())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        Ok((slf.get_type(), slf.get().arguments.clone())
            .into_pyobject(py)?
            .into_any())
    }

    fn __repr__(&self) -> String {
        let (_, count, seed, spread) = &self.arguments;
        format!("GeneratedBodies(count={count}, seed={seed}, spread={spread:?})")
    }
}

/// Adds the MakeHuman classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyAssets>()?;
    m.add_class::<PyRig>()?;
    m.add_class::<PyGeneratedBodies>()?;
    Ok(())
}
