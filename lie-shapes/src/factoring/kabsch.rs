//! The pose of a posed mesh estimated without knowing it: per part, the
//! rotation that best turns the template's vertices onto the posed ones
//! (Kabsch 1976; the orthogonal Procrustes problem).

use super::{FactoringError, PartLabels, Pose};
use crate::{DEGENERACY_TOLERANCE, Mesh};
use lie_groups::{FixedLieGroup, SO3};
use nalgebra::{Matrix3, Vector3};

/// Each part's rotation `R_b` minimizing `sum_i |(y_i - y_c) - R_b (x_i - x_c)|^2`
/// over its vertices ([`PartLabels::part_vertices`]), `x` in the template
/// and `y` in the posed mesh, centred on the part's centroids. With the
/// cross-covariance `H = sum_i (x_i - x_c)(y_i - y_c)^T = U Sigma V^T`,
/// `R_b = V diag(1, 1, d) U^T`, `d = sign det(V U^T)` (no reflection). Parts
/// without triangles get the identity: no triangle refers to them, neither by
/// label nor by blend weight.
///
/// # Errors
/// [`FactoringError::SizeMismatch`] when the meshes' or the labelling's sizes
/// differ, [`FactoringError::DegeneratePart`] naming the first part whose
/// vertices do not fix a rotation: fewer than three, or (numerically)
/// collinear in either mesh (`H`'s second singular value at most 1e-12 of
/// its first).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::prelude::*;
/// use lie_groups::SO3;
/// use lie_shapes::{Mesh, PartLabels, estimate_pose};
/// use nalgebra::Vector3;
///
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
/// )?;
/// let turn = SO3::exp(&Vector3::new(0.3, -1.0, 2.5));
/// let posed = template.with_vertices(
///     template.vertices().iter().map(|v| turn.act(v) + Vector3::new(5.0, 0.0, 0.0)).collect(),
/// )?;
/// let parts = PartLabels::from_labels(&template, vec![0; 4], 1)?;
/// let pose = estimate_pose(&template, &posed, &parts)?;
/// assert!(pose.rotations()[0].distance(&turn) < 1e-14);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn estimate_pose(
    template: &Mesh,
    posed: &Mesh,
    parts: &PartLabels,
) -> Result<Pose, FactoringError> {
    if !template.same_topology(posed) {
        return Err(FactoringError::SizeMismatch {
            what: "posed mesh (same vertices and triangles as the template)",
            expected: template.vertex_count(),
            found: posed.vertex_count(),
        });
    }
    super::parts::check_count(
        "part labels (one per triangle)",
        template.triangle_count(),
        parts.triangle_count(),
    )?;
    let rotations = (0..parts.part_count())
        .map(|part| {
            let vertices = parts.part_vertices(part);
            if vertices.is_empty() {
                return Ok(SO3::identity());
            }
            kabsch(template.vertices(), posed.vertices(), vertices).ok_or(
                FactoringError::DegeneratePart {
                    part,
                    vertices: vertices.len(),
                },
            )
        })
        .collect::<Result<Vec<_>, _>>()?;
    Pose::new(rotations)
}

/// The Kabsch rotation of the points `indices` of `from` onto `to`, or
/// `None` when they do not fix one.
fn kabsch(from: &[Vector3<f64>], to: &[Vector3<f64>], indices: &[u32]) -> Option<SO3> {
    if indices.len() < 3 {
        return None;
    }
    let n = indices.len() as f64;
    let (mut from_sum, mut to_sum) = (Vector3::zeros(), Vector3::zeros());
    for &i in indices {
        from_sum += from[i as usize];
        to_sum += to[i as usize];
    }
    let (from_centre, to_centre) = (from_sum / n, to_sum / n);
    let mut covariance = Matrix3::zeros();
    for &i in indices {
        let (x, y) = (from[i as usize] - from_centre, to[i as usize] - to_centre);
        covariance += x * y.transpose();
    }
    let svd = covariance.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let mut sigma = svd.singular_values;
    sigma.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    // Rank 2 at least, or the rotation about the points' line is free. Also
    // false for NaN.
    if !(sigma[1] > DEGENERACY_TOLERANCE * sigma[0] && sigma[0].is_finite()) {
        return None;
    }
    let mut rotation = v_t.transpose() * u.transpose();
    if rotation.determinant() < 0.0 {
        // Flip the axis of the smallest singular value: the nearest proper
        // rotation (the reflection would be the unconstrained optimum).
        let smallest = svd
            .singular_values
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .map(|(k, _)| k)?;
        let mut d = Matrix3::identity();
        d[(smallest, smallest)] = -1.0;
        rotation = v_t.transpose() * d * u.transpose();
    }
    SO3::from_matrix(rotation).ok()
}
