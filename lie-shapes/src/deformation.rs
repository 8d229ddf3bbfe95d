//! Exact triangle deformations in G_T (Section 3.2 of the paper).

use crate::batch_encode::{MAX_LANES, TemplateLanes, encode_mesh};
use crate::canonical::CanonicalTriangle;
use crate::parallel::try_map;
use crate::triangle_deformation::{
    deformation_matrix, encode_triangle, target_error, template_error,
};
use crate::{DeformationError, Mesh};
use lie_groups::batch::Backend;
use lie_groups::{GT, LieGroup, Power};
use nalgebra::Matrix3;

/// A template mesh prepared for encoding: every triangle's canonical position,
/// computed once.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::{DeformationTemplate, Mesh};
/// use nalgebra::Vector3;
///
/// let template = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let target = template.with_vertices(vec![Vector3::zeros(), Vector3::x() * 2.0, Vector3::new(0.5, 1.0, 0.0)])?;
/// let prepared = DeformationTemplate::new(&template)?;
/// let g = prepared.encode(&target)?;
/// let q = prepared.decode(&g)?;
/// assert_relative_eq!(q[0] * Vector3::y(), Vector3::new(0.5, 1.0, 0.0), epsilon = 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct DeformationTemplate {
    mesh: Mesh,
    canonical: Vec<CanonicalTriangle>,
    /// What encoding needs of `canonical`, in SIMD-ready columns.
    lanes: TemplateLanes,
}

impl DeformationTemplate {
    /// Prepares a template mesh.
    ///
    /// # Errors
    /// [`DeformationError::DegenerateTemplate`] naming the first triangle
    /// without a canonical position (zero area or edge), or
    /// [`DeformationError::NonFinite`].
    pub fn new(mesh: &Mesh) -> Result<Self, DeformationError> {
        let canonical = try_map(mesh.triangle_count(), |t| {
            CanonicalTriangle::new(mesh.triangle_edges(t)).map_err(|d| template_error(t, d))
        })?;
        Ok(DeformationTemplate {
            mesh: mesh.clone(),
            lanes: TemplateLanes::new(&canonical),
            canonical,
        })
    }

    /// The template mesh.
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_shapes::{DeformationTemplate, Mesh};
    /// # let mesh = Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(DeformationTemplate::new(&mesh).unwrap().mesh(), &mesh);
    /// ```
    pub fn mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// Every triangle's canonical position.
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_shapes::{DeformationTemplate, Mesh};
    /// # let mesh = Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(DeformationTemplate::new(&mesh).unwrap().canonical()[0].a(), 1.0);
    /// ```
    pub fn canonical(&self) -> &[CanonicalTriangle] {
        &self.canonical
    }

    /// The deformation from the template to `target`, a point of the mesh
    /// group `GT^N_t` (parallel over blocks of triangles, each a register of
    /// triangles at a time on [`Backend::best`]): [`encode_triangle`] of
    /// every triangle, bit for bit.
    ///
    /// # Errors
    /// [`DeformationError::SizeMismatch`] when `target`'s topology differs,
    /// [`DeformationError::DegenerateTarget`] naming the first degenerate
    /// target triangle (`S` or `V` would be 0, its log infinite), or
    /// [`DeformationError::NonFinite`] naming the first with a non-finite
    /// coordinate.
    pub fn encode(&self, target: &Mesh) -> Result<Power<GT>, DeformationError> {
        self.encode_with(Backend::best(), target)
    }

    /// [`DeformationTemplate::encode`] on a chosen backend: the SIMD lanes
    /// of [`Backend::Avx512`] or [`Backend::Avx2`], one lane of the same
    /// code on [`Backend::Portable`], or [`encode_triangle`] triangle by
    /// triangle on [`Backend::Scalar`] (the reference). Every backend gives
    /// the same result bit for bit: the lanes perform the scalar code's
    /// operations in its order, and hand every triangle outside their fast
    /// range (non-finite, degenerate, coordinates below 1e-140 or above
    /// 1e140, `S` or `V` not a normal number) to [`encode_triangle`].
    ///
    /// # Errors
    /// As [`DeformationTemplate::encode`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::Backend;
    /// use lie_shapes::{DeformationTemplate, Mesh};
    /// use nalgebra::Vector3;
    ///
    /// let template = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// let target = template.with_vertices(vec![Vector3::zeros(), Vector3::x() * 2.0, Vector3::new(0.5, 1.0, 0.0)])?;
    /// let prepared = DeformationTemplate::new(&template)?;
    /// let reference = prepared.encode_with(Backend::Scalar, &target)?;
    /// assert_eq!(prepared.encode_with(Backend::best(), &target)?, reference);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn encode_with(
        &self,
        backend: Backend,
        target: &Mesh,
    ) -> Result<Power<GT>, DeformationError> {
        let factors = self.encode_triangles(backend, target, 0..self.canonical.len())?;
        Ok(Power::new(factors))
    }

    /// The factors of `target`'s triangles `triangles` (those of
    /// [`DeformationTemplate::encode_with`], bit for bit): for fits that hold
    /// one block of triangles of many meshes at a time.
    ///
    /// # Errors
    /// As [`DeformationTemplate::encode`];
    /// [`DeformationError::SizeMismatch`] also for a range past the last
    /// triangle.
    pub(crate) fn encode_triangles(
        &self,
        backend: Backend,
        target: &Mesh,
        triangles: std::ops::Range<usize>,
    ) -> Result<Vec<GT>, DeformationError> {
        let count = self.canonical.len();
        if !self.mesh.same_topology(target) {
            return Err(DeformationError::SizeMismatch {
                what: "target mesh (same vertex count and triangles as the template)",
                expected: count,
                found: target.triangle_count(),
            });
        }
        if triangles.end > count {
            return Err(DeformationError::SizeMismatch {
                what: "end of the triangle range (at most the triangle count)",
                expected: count,
                found: triangles.end,
            });
        }
        // The lanes start at whole registers of the template's columns.
        if backend == Backend::Scalar || !triangles.start.is_multiple_of(MAX_LANES) {
            try_map(triangles.len(), |k| {
                let t = triangles.start + k;
                encode_triangle(&self.canonical[t], target.triangle_edges(t))
                    .map_err(|d| target_error(t, d))
            })
        } else {
            encode_mesh(backend, &self.canonical, &self.lanes, target, triangles)
        }
    }

    /// The per-triangle matrices `Q_t = R R_X^T A S R_X` of a mesh deformation
    /// (parallel over triangles).
    ///
    /// # Errors
    /// [`DeformationError::SizeMismatch`] when the factor count differs from
    /// the template's triangle count, [`DeformationError::InvalidElement`]
    /// naming a triangle whose element has a non-finite entry or a `V` or
    /// `S` that is not positive (a finite rotation matrix is trusted to be
    /// one, as [`lie_groups::SO3::from_matrix_unchecked`] promises),
    /// [`DeformationError::NonFinite`] naming one whose matrix overflows.
    pub fn decode(&self, deformation: &Power<GT>) -> Result<Vec<Matrix3<f64>>, DeformationError> {
        if deformation.len() != self.canonical.len() {
            return Err(DeformationError::SizeMismatch {
                what: "deformation factors (one per template triangle)",
                expected: self.canonical.len(),
                found: deformation.len(),
            });
        }
        let factors = deformation.factors();
        try_map(factors.len(), |t| {
            let g = &factors[t];
            let q = deformation_matrix(&self.canonical[t], g);
            // Non-finite factors give non-finite matrices, and V or S of 0 is
            // the other way an element goes wrong: a cheap test on the good
            // path, the element's full check only to name what failed.
            let positive = g.affine().v() > 0.0 && g.scale().scale() > 0.0;
            if positive && q.iter().all(|v| v.is_finite()) {
                return Ok(q);
            }
            match g.validate() {
                Err(source) => Err(DeformationError::InvalidElement {
                    triangle: t,
                    source,
                }),
                Ok(()) => Err(DeformationError::NonFinite { triangle: t }),
            }
        })
    }

    /// The encoded deformation's tangent at the identity, `log` of
    /// [`DeformationTemplate::encode`] (what statistics work on).
    ///
    /// # Errors
    /// As [`DeformationTemplate::encode`].
    pub fn encode_log(&self, target: &Mesh) -> Result<nalgebra::DVector<f64>, DeformationError> {
        Ok(self.encode(target)?.log())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A bumpy 12 x 12 grid (242 triangles) and a warp of it.
    fn grid_and_warp() -> (Mesh, Mesh) {
        let side = 12;
        let point = |k: usize| {
            let (x, y) = ((k % side) as f64 * 0.1, (k / side) as f64 * 0.1);
            Vector3::new(x, y, 0.1 * (3.0 * x).sin() * y)
        };
        let mut triangles = Vec::new();
        for r in 0..side - 1 {
            for c in 0..side - 1 {
                let (v, s) = ((r * side + c) as u32, side as u32);
                triangles.push([v, v + 1, v + s]);
                triangles.push([v + 1, v + s + 1, v + s]);
            }
        }
        let grid = Mesh::new((0..side * side).map(point).collect(), triangles).unwrap();
        let warp = grid
            .vertices()
            .iter()
            .map(|p| Vector3::new(p.x * (1.0 + p.y), p.y + 0.2 * p.x * p.x, p.z - 0.3 * p.x))
            .collect();
        let warped = grid.with_vertices(warp).unwrap();
        (grid, warped)
    }

    /// Any range, at whole registers or not, gives the whole encoding's
    /// factors bit for bit, and names a failing triangle by its index in
    /// the mesh.
    #[test]
    fn a_range_of_triangles_encodes_as_the_whole_mesh() {
        let (grid, warped) = grid_and_warp();
        let template = DeformationTemplate::new(&grid).unwrap();
        for backend in [Backend::best(), Backend::Scalar] {
            let whole = template.encode_with(backend, &warped).unwrap();
            for range in [0..242, 8..40, 5..37, 240..242, 17..17] {
                let part = template
                    .encode_triangles(backend, &warped, range.clone())
                    .unwrap();
                assert_eq!(
                    part,
                    whole.factors()[range.clone()],
                    "{backend:?} {range:?}"
                );
            }
        }
        let mut collapsed = warped.vertices().to_vec();
        let [a, b, _] = grid.triangles()[30];
        collapsed[b as usize] = collapsed[a as usize];
        let collapsed = grid.with_vertices(collapsed).unwrap();
        let first = grid
            .triangles()
            .iter()
            .position(|t| t.contains(&a) && t.contains(&b))
            .unwrap();
        for range in [5..37, 8..40] {
            let error = template
                .encode_triangles(Backend::best(), &collapsed, range)
                .unwrap_err();
            assert!(
                error.to_string().contains(&format!("triangle {first} ")),
                "{error}"
            );
        }
        assert!(matches!(
            template.encode_triangles(Backend::best(), &warped, 200..243),
            Err(DeformationError::SizeMismatch { found: 243, .. })
        ));
    }
}
