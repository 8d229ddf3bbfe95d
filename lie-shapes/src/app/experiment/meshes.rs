//! Where a population's meshes are, and how the fits hold them: all in
//! memory (the held route, the exact PGA), or made when a step asks for them
//! (read from their files or generated again on every pass, the first of
//! them kept within a budget: the streamed route, whose fits' memory does
//! not grow with the population).

use crate::app::makehuman::GeneratedBodies;
use crate::model::{EncodedMeshes, MeshEncoder, ModelError, SampleSource};
use crate::{Mesh, io};
use lie_groups::GT;
use std::borrow::Cow;
use std::ops::Range;
use std::path::PathBuf;
use std::sync::Arc;

/// A population's meshes: held, or made when asked for.
#[derive(Clone, Debug)]
pub enum PopulationMeshes {
    /// The meshes, in memory.
    Held(Vec<Mesh>),
    /// Mesh files, read whenever a step needs them and checked then against
    /// the template's topology.
    Files {
        /// The files, in the population's order.
        paths: Vec<PathBuf>,
        /// The template's file (or name), for a topology mismatch.
        template: PathBuf,
    },
    /// MakeHuman bodies, generated whenever a step needs them.
    Generated(Arc<GeneratedBodies>),
}

impl PopulationMeshes {
    /// The number of meshes.
    pub fn len(&self) -> usize {
        match self {
            PopulationMeshes::Held(meshes) => meshes.len(),
            PopulationMeshes::Files { paths, .. } => paths.len(),
            PopulationMeshes::Generated(bodies) => bodies.len(),
        }
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the meshes are in memory.
    pub fn is_held(&self) -> bool {
        matches!(self, PopulationMeshes::Held(_))
    }

    /// The meshes, if they are held.
    pub fn held(&self) -> Option<&[Mesh]> {
        match self {
            PopulationMeshes::Held(meshes) => Some(meshes),
            _ => None,
        }
    }

    /// Meshes `range`: borrowed when held, else read or generated now (in
    /// parallel).
    ///
    /// # Errors
    /// [`ModelError::Mesh`] for a file that does not read or whose topology
    /// is not `template`'s (naming the file), [`ModelError::Source`] for a
    /// body that cannot be generated, [`ModelError::Source`] too for a range
    /// beyond the meshes.
    ///
    /// # Panics
    /// Never.
    pub fn get(&self, template: &Mesh, range: Range<usize>) -> Result<Cow<'_, [Mesh]>, ModelError> {
        if range.end > self.len() || range.start > range.end {
            return Err(ModelError::Source {
                mesh: range.start,
                source: format!("meshes {range:?} of a population of {}", self.len()).into(),
            });
        }
        match self {
            PopulationMeshes::Held(meshes) => Ok(Cow::Borrowed(&meshes[range])),
            PopulationMeshes::Files {
                paths,
                template: name,
            } => {
                let read = |k: usize| io::read_registered_mesh(&paths[k], template, name);
                let meshes =
                    crate::parallel::try_map_indices(range.len(), |k| read(range.start + k))?;
                Ok(Cow::Owned(meshes))
            }
            PopulationMeshes::Generated(bodies) => {
                let made =
                    bodies
                        .bodies_named(range)
                        .map_err(|(mesh, source)| ModelError::Source {
                            mesh,
                            source: Box::new(source),
                        })?;
                Ok(Cow::Owned(made))
            }
        }
    }
}

/// Bytes of meshes the streamed route keeps in memory (the population's
/// first, as many as fit): on a population this small or smaller, only the
/// first pass makes or reads a mesh.
pub(crate) const KEPT_MESH_BYTES: usize = 512 << 20;

/// A population's meshes with the first of them kept in memory within a
/// budget (made or read once), the others made or read when asked for.
pub(crate) struct KeptMeshes<'a> {
    meshes: &'a PopulationMeshes,
    template: &'a Mesh,
    /// The first meshes, made or read once.
    kept: Cow<'a, [Mesh]>,
}

impl<'a> KeptMeshes<'a> {
    /// None kept: each mesh made or read whenever asked for.
    pub(crate) fn none(meshes: &'a PopulationMeshes, template: &'a Mesh) -> Self {
        KeptMeshes {
            meshes,
            template,
            kept: Cow::Borrowed(&[]),
        }
    }

    /// The first meshes (as many as `budget` bytes of vertices hold) made
    /// or read now and kept; a held population's are only borrowed.
    ///
    /// # Errors
    /// As [`PopulationMeshes::get`].
    pub(crate) fn new(
        meshes: &'a PopulationMeshes,
        template: &'a Mesh,
        budget: usize,
    ) -> Result<Self, ModelError> {
        let mesh = (template.vertex_count() * std::mem::size_of::<nalgebra::Vector3<f64>>()).max(1);
        let keep = match meshes.is_held() {
            true => 0,
            false => meshes.len().min(budget / mesh),
        };
        Ok(KeptMeshes {
            kept: meshes.get(template, 0..keep)?,
            ..Self::none(meshes, template)
        })
    }

    /// How many meshes are kept that would otherwise be made or read again.
    pub(crate) fn kept(&self) -> usize {
        self.kept.len()
    }

    /// Meshes `range`: borrowed when kept or held, else made or read now.
    ///
    /// # Errors
    /// As [`PopulationMeshes::get`].
    pub(crate) fn get(&self, range: Range<usize>) -> Result<Cow<'_, [Mesh]>, ModelError> {
        let kept = self.kept.len();
        if range.end <= kept {
            return Ok(Cow::Borrowed(&self.kept[range]));
        }
        if range.start >= kept {
            return self.meshes.get(self.template, range);
        }
        let mut joined = self.kept[range.start..].to_vec();
        joined.extend_from_slice(&self.meshes.get(self.template, kept..range.end)?);
        Ok(Cow::Owned(joined))
    }
}

/// The first `count` meshes of a population as a fit's samples.
pub(crate) struct Training<'a> {
    pub(crate) meshes: &'a KeptMeshes<'a>,
    pub(crate) count: usize,
}

impl SampleSource for Training<'_> {
    fn len(&self) -> usize {
        self.count
    }

    fn triangles(
        &self,
        encoder: &MeshEncoder,
        mesh: usize,
        triangles: Range<usize>,
    ) -> Result<Vec<GT>, ModelError> {
        let meshes = self.meshes.get(mesh..mesh + 1)?;
        encoder.triangles_of(&meshes[0], mesh, triangles)
    }

    fn batch(
        &self,
        encoder: &MeshEncoder,
        range: Range<usize>,
    ) -> Result<EncodedMeshes, ModelError> {
        let meshes = self.meshes.get(range.clone())?;
        encoder.encode_from(&meshes, range.start)
    }
}
