//! The Euclidean baseline: Sumner-Popovic deformation gradients.

use crate::canonical::area_normal;
use crate::parallel::try_map;
use crate::{DeformationError, Mesh};
use nalgebra::{Matrix3, Vector3};

/// The Sumner-Popovic frame of a triangle: its two edges and a fourth,
/// virtual vertex along the normal, `n = (e1 x e2)/sqrt(|e1 x e2|)` (the
/// scaling of Sumner & Popovic 2004, which makes `n` scale like an edge).
fn frame([e1, e2]: [Vector3<f64>; 2]) -> Option<Matrix3<f64>> {
    let (cross, length) = area_normal(&e1, &e2)?;
    Some(Matrix3::from_columns(&[e1, e2, cross / length.sqrt()]))
}

/// The deformation gradients `Q_t = V_Y V_X^-1` of Sumner & Popovic from a
/// template to a target of the same topology, with `V = [e1, e2, n]` (see
/// the frame above); parallel over triangles. `Q_t` maps the template's
/// edges exactly onto the target's.
///
/// # Errors
/// [`DeformationError::SizeMismatch`] when the topologies differ,
/// [`DeformationError::DegenerateTemplate`] naming a zero-area template
/// triangle (its frame is singular). A degenerate target triangle is fine
/// here (its `Q` is singular, not undefined).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::{Mesh, sumner_popovic_gradients};
/// use nalgebra::{Matrix3, Vector3};
/// let template = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let target = template.with_vertices(template.vertices().iter().map(|v| v * 3.0).collect())?;
/// let q = sumner_popovic_gradients(&template, &target)?;
/// // Edges scale by 3, and so does the virtual normal (it scales like sqrt(area)).
/// assert_relative_eq!(q[0], Matrix3::identity() * 3.0, epsilon = 1e-14);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn sumner_popovic_gradients(
    template: &Mesh,
    target: &Mesh,
) -> Result<Vec<Matrix3<f64>>, DeformationError> {
    if !template.same_topology(target) {
        return Err(DeformationError::SizeMismatch {
            what: "target mesh (same vertex count and triangles as the template)",
            expected: template.triangle_count(),
            found: target.triangle_count(),
        });
    }
    try_map(template.triangle_count(), |t| {
        let degenerate = || DeformationError::DegenerateTemplate {
            triangle: t,
            reason: "zero area",
        };
        let x = frame(template.triangle_edges(t)).ok_or_else(degenerate)?;
        let inverse = x.try_inverse().ok_or_else(degenerate)?;
        let [f1, f2] = target.triangle_edges(t);
        let cross = f1.cross(&f2);
        let length = cross.norm();
        let normal = if length > 0.0 {
            cross / length.sqrt()
        } else {
            Vector3::zeros()
        };
        Ok(Matrix3::from_columns(&[f1, f2, normal]) * inverse)
    })
}
