//! Geodesic distances and paths between meshes in `GT^N`.

use super::ModelError;
use crate::{DeformationTemplate, Mesh, Reconstructor};
use lie_groups::{GT, LieGroupExt, Power};

/// The geodesic distance between two meshes of the template's topology: the
/// distance of their Lie encodings in `GT^N_t`.
///
/// # Errors
/// [`ModelError::Deformation`] with `mesh` 0 (`a`) or 1 (`b`) when a mesh
/// cannot be encoded.
///
/// # Example
///
/// ```
/// use lie_shapes::{DeformationTemplate, Mesh, geodesic_distance};
/// use nalgebra::Vector3;
/// let a = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let b = a.with_vertices(a.vertices().iter().map(|v| v * 2f64.exp()).collect())?;
/// let template = DeformationTemplate::new(&a)?;
/// // A uniform scale by e^2 is log S = 2 alone: the distance is 2 times the
/// // norm of the scale coordinate's algebra element.
/// use lie_groups::prelude::*;
/// use lie_groups::GT;
/// let unit_scale = GT::exp(&nalgebra::Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0));
/// let weight = unit_scale.distance(&GT::identity());
/// assert!((geodesic_distance(&template, &a, &b)? - 2.0 * weight).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn geodesic_distance(
    template: &DeformationTemplate,
    a: &Mesh,
    b: &Mesh,
) -> Result<f64, ModelError> {
    let (ga, gb) = encode_pair(template, a, b)?;
    Ok(ga.distance(&gb))
}

fn encode_pair(
    template: &DeformationTemplate,
    a: &Mesh,
    b: &Mesh,
) -> Result<(Power<GT>, Power<GT>), ModelError> {
    let wrap = |mesh| move |source| ModelError::Deformation { mesh, source };
    Ok((
        template.encode(a).map_err(wrap(0))?,
        template.encode(b).map_err(wrap(1))?,
    ))
}

/// The geodesic from `a` to `b` in `GT^N`, `a exp(t log(a^-1 b))`, whose
/// meshes are made one at a time (so a long path can be written as it goes).
///
/// # Example
///
/// ```
/// use lie_shapes::{DeformationTemplate, GeodesicPath, Mesh, Reconstructor, rms_edge_error};
/// use nalgebra::Vector3;
/// let a = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let b = a.with_vertices(a.vertices().iter().map(|v| 3.0 * v).collect())?;
/// let template = DeformationTemplate::new(&a)?;
/// let path = GeodesicPath::new(&template, &a, &b)?;
/// let end = path.mesh_at(1.0, &Reconstructor::new(&a)?)?;
/// assert!(rms_edge_error(&end, &b)? < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct GeodesicPath<'a> {
    template: &'a DeformationTemplate,
    start: Power<GT>,
    end: Power<GT>,
    centroid: nalgebra::Vector3<f64>,
}

impl<'a> GeodesicPath<'a> {
    /// The geodesic between two meshes of `template`'s topology.
    ///
    /// # Errors
    /// As [`geodesic_distance`].
    pub fn new(template: &'a DeformationTemplate, a: &Mesh, b: &Mesh) -> Result<Self, ModelError> {
        let (start, end) = encode_pair(template, a, b)?;
        Ok(GeodesicPath {
            template,
            start,
            end,
            // Every mesh of the path keeps the first mesh's placement.
            centroid: a.centroid(),
        })
    }

    /// The mesh at `t` (0 is `a`, 1 is `b`; outside `[0, 1]` extrapolates).
    ///
    /// # Errors
    /// [`ModelError::LieStatistics`] for a non-finite `t` or one that
    /// extrapolates beyond the floating-point range; the reconstruction's.
    pub fn mesh_at(&self, t: f64, reconstructor: &Reconstructor) -> Result<Mesh, ModelError> {
        let g = lie_stats::geodesic_path(&self.start, &self.end, &[t])?
            .pop()
            .ok_or(ModelError::Decode(crate::DeformationError::SizeMismatch {
                what: "path points",
                expected: 1,
                found: 0,
            }))?;
        let q = self.template.decode(&g).map_err(ModelError::Decode)?;
        Ok(reconstructor.reconstruct_at(&q, self.centroid)?)
    }
}

/// The geodesic interpolation (and, outside `[0, 1]`, extrapolation) between
/// two meshes, `a exp(t log(a^-1 b))` in `GT^N_t`, as meshes.
///
/// # Errors
/// As [`geodesic_distance`] and [`GeodesicPath::mesh_at`].
///
/// # Example
///
/// ```
/// use lie_shapes::{DeformationTemplate, Mesh, Reconstructor, interpolate_meshes};
/// use nalgebra::Vector3;
/// let a = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let b = a.with_vertices(a.vertices().iter().map(|v| 4.0 * v).collect())?;
/// let path = interpolate_meshes(&DeformationTemplate::new(&a)?, &Reconstructor::new(&a)?, &a, &b, &[0.5])?;
/// // Halfway along the geodesic of scales: the geometric mean, 2.
/// assert!((path[0].size() / a.size() - 2.0).abs() < 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn interpolate_meshes(
    template: &DeformationTemplate,
    reconstructor: &Reconstructor,
    a: &Mesh,
    b: &Mesh,
    ts: &[f64],
) -> Result<Vec<Mesh>, ModelError> {
    let path = GeodesicPath::new(template, a, b)?;
    ts.iter().map(|&t| path.mesh_at(t, reconstructor)).collect()
}
