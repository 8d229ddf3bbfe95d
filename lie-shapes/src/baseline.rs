//! The Euclidean baseline: Sumner-Popovic deformation gradients.

use crate::canonical::{area_normal, frame_failure};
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
    check_topology(template, target)?;
    SumnerPopovicGradients::new(template)?.gradients(target)
}

/// [`sumner_popovic_gradients`] against one template whose frames are
/// inverted once, for encoding many targets: each target then costs its own
/// frames and one matrix product per triangle.
///
/// # Example
///
/// ```
/// use lie_shapes::{Mesh, SumnerPopovicGradients, sumner_popovic_gradients};
/// use nalgebra::Vector3;
/// let template = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let target = template.with_vertices(vec![Vector3::zeros(), Vector3::x() * 2.0, Vector3::new(0.3, 1.0, 0.2)])?;
/// let prepared = SumnerPopovicGradients::new(&template)?;
/// assert_eq!(prepared.gradients(&target)?, sumner_popovic_gradients(&template, &target)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct SumnerPopovicGradients {
    template: Mesh,
    /// Each template triangle's `V_X^-1`.
    inverses: Vec<Matrix3<f64>>,
}

impl SumnerPopovicGradients {
    /// Inverts the template's frames.
    ///
    /// # Errors
    /// [`DeformationError::DegenerateTemplate`] naming the first zero-area
    /// template triangle.
    pub fn new(template: &Mesh) -> Result<Self, DeformationError> {
        let inverses = try_map(template.triangle_count(), |t| {
            let edges = template.triangle_edges(t);
            frame(edges).and_then(|x| x.try_inverse()).ok_or_else(|| {
                DeformationError::DegenerateTemplate {
                    triangle: t,
                    reason: frame_failure(&edges[0], &edges[1]),
                }
            })
        })?;
        Ok(SumnerPopovicGradients {
            template: template.clone(),
            inverses,
        })
    }

    /// The gradients `Q_t = V_Y V_X^-1` of a target (as
    /// [`sumner_popovic_gradients`], bit for bit).
    ///
    /// # Errors
    /// [`DeformationError::SizeMismatch`] when the topologies differ.
    pub fn gradients(&self, target: &Mesh) -> Result<Vec<Matrix3<f64>>, DeformationError> {
        check_topology(&self.template, target)?;
        try_map(self.inverses.len(), |t| {
            let [f1, f2] = target.triangle_edges(t);
            let cross = f1.cross(&f2);
            let length = cross.norm();
            let normal = if length > 0.0 {
                cross / length.sqrt()
            } else {
                Vector3::zeros()
            };
            Ok(Matrix3::from_columns(&[f1, f2, normal]) * self.inverses[t])
        })
    }
}

/// That `target` has `template`'s topology.
fn check_topology(template: &Mesh, target: &Mesh) -> Result<(), DeformationError> {
    if template.same_topology(target) {
        return Ok(());
    }
    Err(DeformationError::SizeMismatch {
        what: "target mesh (same vertex count and triangles as the template)",
        expected: template.triangle_count(),
        found: target.triangle_count(),
    })
}
