//! The paper's own Euclidean baseline (Balan's method): per-triangle 3x3
//! deformations whose free direction is chosen for smoothness across the mesh.

use crate::canonical::area_normal;
use crate::sparse::SpdFactor;
use crate::{DeformationError, Mesh, ReconstructionError};
use faer::Mat;
use nalgebra::{Matrix2x3, Matrix3, Vector3};

/// The ridge added to the smoothness system so that it is positive definite
/// even where neighbouring normals are parallel (a planar patch leaves the
/// normal component free); relative to a triangle's unit diagonal.
pub const SMOOTHNESS_RIDGE: f64 = 1e-8;

/// Smoothness-regularized deformation gradients, prepared for one template.
///
/// Every `Q_t` with `Q_t X_t = Y_t` (template edges `X_t`, target edges
/// `Y_t`) is `Q_t = Y_t X_t^+ + c_t n_t^T`, `n_t` the template's unit normal
/// and `X_t^+` the pseudo-inverse; the free vectors `c_t` minimize
/// `sum_(i,j) ||Q_i - Q_j||_F^2` over pairs of triangles sharing an edge
/// (unit weights), plus `SMOOTHNESS_RIDGE sum_t |c_t|^2`. Row `r` of all the
/// `Q_t` involves only the scalars `c_t[r]`, so each row is one sparse
/// symmetric positive definite system over the triangles, with the same
/// matrix for the three rows and every target: it is factored here once.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::{Mesh, RegularizedGradients};
/// use nalgebra::{Rotation3, Vector3};
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
/// )?;
/// let r = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
/// let target = template.with_vertices(template.vertices().iter().map(|v| r * v).collect())?;
/// let q = RegularizedGradients::new(&template)?.gradients(&target)?;
/// assert_relative_eq!(q[2], *r.matrix(), epsilon = 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct RegularizedGradients {
    template: Mesh,
    pseudo_inverses: Vec<Matrix2x3<f64>>,
    normals: Vec<Vector3<f64>>,
    neighbours: Vec<(usize, usize)>,
    factor: SpdFactor,
}

/// What can fail preparing the regularized gradients.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RegularizedError {
    /// A template triangle is degenerate.
    #[error(transparent)]
    Deformation(#[from] DeformationError),
    /// The smoothness system could not be factored.
    #[error(transparent)]
    Factorization(#[from] ReconstructionError),
}

impl RegularizedGradients {
    /// Prepares a template: pseudo-inverses, normals, adjacency, and the
    /// factored smoothness system.
    ///
    /// # Errors
    /// [`RegularizedError::Deformation`] naming a degenerate template
    /// triangle; [`RegularizedError::Factorization`] if the system cannot be
    /// factored.
    pub fn new(template: &Mesh) -> Result<Self, RegularizedError> {
        let n = template.triangle_count();
        let mut pseudo_inverses = Vec::with_capacity(n);
        let mut normals = Vec::with_capacity(n);
        for t in 0..n {
            let [e1, e2] = template.triangle_edges(t);
            let degenerate = DeformationError::DegenerateTemplate {
                triangle: t,
                reason: crate::canonical::frame_failure(&e1, &e2),
            };
            let Some((cross, _)) = area_normal(&e1, &e2) else {
                return Err(degenerate.into());
            };
            let x = nalgebra::Matrix3x2::from_columns(&[e1, e2]);
            let gram = (x.transpose() * x).try_inverse().ok_or(degenerate)?;
            pseudo_inverses.push(gram * x.transpose());
            normals.push(cross.normalize());
        }
        // Pairs of triangles sharing an edge.
        let mut edge_triangles: Vec<((u32, u32), usize)> = template
            .triangles()
            .iter()
            .enumerate()
            .flat_map(|(t, &[a, b, c])| {
                [(a, b), (b, c), (c, a)].map(|(i, j)| ((i.min(j), i.max(j)), t))
            })
            .collect();
        edge_triangles.sort_unstable();
        let neighbours: Vec<(usize, usize)> = edge_triangles
            .windows(2)
            .filter(|w| w[0].0 == w[1].0 && w[0].1 != w[1].1)
            .map(|w| (w[0].1.min(w[1].1), w[0].1.max(w[1].1)))
            .collect();
        let mut lower: Vec<(usize, usize, f64)> =
            (0..n).map(|t| (t, t, SMOOTHNESS_RIDGE)).collect();
        for &(i, j) in &neighbours {
            lower.push((i, i, 1.0));
            lower.push((j, j, 1.0));
            lower.push((j, i, -normals[i].dot(&normals[j])));
        }
        let factor = SpdFactor::new(n, &lower)?;
        Ok(RegularizedGradients {
            template: template.clone(),
            pseudo_inverses,
            normals,
            neighbours,
            factor,
        })
    }

    /// The regularized gradients from the template to `target` (one sparse
    /// solve with three right-hand sides).
    ///
    /// # Errors
    /// [`DeformationError::SizeMismatch`] when the topology differs,
    /// [`DeformationError::NonFinite`] for a non-finite result.
    pub fn gradients(&self, target: &Mesh) -> Result<Vec<Matrix3<f64>>, DeformationError> {
        if !self.template.same_topology(target) {
            return Err(DeformationError::SizeMismatch {
                what: "target mesh (same vertex count and triangles as the template)",
                expected: self.template.triangle_count(),
                found: target.triangle_count(),
            });
        }
        let n = self.normals.len();
        let exact: Vec<Matrix3<f64>> = (0..n)
            .map(|t| {
                let [f1, f2] = target.triangle_edges(t);
                nalgebra::Matrix3x2::from_columns(&[f1, f2]) * self.pseudo_inverses[t]
            })
            .collect();
        // Right-hand side of row r: -sum_j (a_i - a_j) . n_i over neighbours.
        let mut rhs = Mat::<f64>::zeros(n, 3);
        for &(i, j) in &self.neighbours {
            let difference = exact[i] - exact[j];
            let (across_i, across_j) = (difference * self.normals[i], difference * self.normals[j]);
            for r in 0..3 {
                rhs[(i, r)] -= across_i[r];
                rhs[(j, r)] += across_j[r];
            }
        }
        self.factor.solve_in_place(&mut rhs);
        (0..n)
            .map(|t| {
                let c = Vector3::new(rhs[(t, 0)], rhs[(t, 1)], rhs[(t, 2)]);
                let q = exact[t] + c * self.normals[t].transpose();
                if q.iter().all(|v| v.is_finite()) {
                    Ok(q)
                } else {
                    Err(DeformationError::NonFinite { triangle: t })
                }
            })
            .collect()
    }

    /// The sum over neighbouring pairs of `||Q_i - Q_j||_F^2`: the energy the
    /// regularization minimizes (for comparing encodings' smoothness).
    ///
    /// # Errors
    /// [`DeformationError::SizeMismatch`] unless there is one matrix per
    /// triangle, [`DeformationError::NonFinite`] naming the first triangle
    /// whose matrix is not finite.
    pub fn roughness(&self, matrices: &[Matrix3<f64>]) -> Result<f64, DeformationError> {
        if matrices.len() != self.normals.len() {
            return Err(DeformationError::SizeMismatch {
                what: "deformation matrices (one per triangle)",
                expected: self.normals.len(),
                found: matrices.len(),
            });
        }
        if let Some(triangle) = matrices
            .iter()
            .position(|q| !q.iter().all(|v| v.is_finite()))
        {
            return Err(DeformationError::NonFinite { triangle });
        }
        Ok(self
            .neighbours
            .iter()
            .map(|&(i, j)| (matrices[i] - matrices[j]).norm_squared())
            .sum())
    }
}
