//! The shape part of a mesh deformation, `(R_t^T R, A, S)` per triangle, and
//! back.

use super::parts::check_count;
use super::{FactoringError, TrianglePose};
use crate::parallel::try_map;
use crate::{DeformationTemplate, Mesh, Reconstructor};
use lie_groups::{GT, LieGroup, Power, SO3};

/// The shape part of a deformation: each triangle's `(R, A, S)` becomes
/// `(R_t^T R, A, S)`, the left composition with the inverse of its pose
/// rotation `R_t`. Since `Y = R R_X^T A S R_X X`, a triangle turned as a
/// whole by `R_t` (`R_t Y`) has rotation `R_t R` and the same `A`, `S`: its
/// shape part is the unturned triangle's deformation.
///
/// # Errors
/// [`FactoringError::SizeMismatch`] when the pose has not one rotation per
/// factor.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::prelude::*;
/// use lie_groups::{GA, GS, GT, Power, SO3};
/// use lie_shapes::{TrianglePose, repose, unpose};
/// use nalgebra::Vector3;
///
/// let g = GT::from_parts(SO3::exp(&Vector3::new(0.1, 0.2, 0.3)), GA::new(0.5, 2.0)?, GS::new(1.5)?);
/// let turn = SO3::exp(&Vector3::new(-0.4, 0.0, 1.0));
/// let posed = Power::new(vec![GT::from_parts(turn.compose(g.rotation()), *g.affine(), *g.scale())]);
/// let pose = TrianglePose::from_rotations(vec![turn])?;
/// let shape = unpose(&posed, &pose)?;
/// assert!(shape.factors()[0].distance(&g) < 1e-15);
/// assert!(repose(&shape, &pose)?.distance(&posed) < 1e-15);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn unpose(deformation: &Power<GT>, pose: &TrianglePose) -> Result<Power<GT>, FactoringError> {
    turn(deformation, pose, true)
}

/// A deformation from its shape part and a pose: each triangle's
/// `(R, A, S)` becomes `(R_t R, A, S)` (the inverse of [`unpose`]).
///
/// # Errors
/// As [`unpose`].
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GT, LieGroup, Power, SO3};
/// use lie_shapes::{TrianglePose, repose};
/// use nalgebra::Vector3;
///
/// let turn = SO3::exp(&Vector3::new(0.0, 0.0, 0.5));
/// let posed = repose(&Power::<GT>::identity(1), &TrianglePose::from_rotations(vec![turn])?)?;
/// assert_relative_eq!(posed.factors()[0].rotation().log(), Vector3::new(0.0, 0.0, 0.5), epsilon = 1e-15);
/// assert!(repose(&Power::<GT>::identity(2), &TrianglePose::from_rotations(vec![turn])?).is_err());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn repose(shape: &Power<GT>, pose: &TrianglePose) -> Result<Power<GT>, FactoringError> {
    turn(shape, pose, false)
}

/// The mesh of a shape part in a pose: [`repose`], decoded against the
/// template, then the least-squares reconstruction (centred on the
/// template's centroid).
///
/// # Errors
/// As [`repose`]; [`FactoringError::Deformation`] when a factor is not a
/// valid element or its matrix overflows, [`FactoringError::Reconstruction`]
/// when the reconstructor's template differs.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{FixedLieGroup, SO3};
/// use lie_shapes::{DeformationTemplate, Mesh, Reconstructor, TrianglePose, repose_mesh};
/// use nalgebra::Vector3;
///
/// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
/// let template = DeformationTemplate::new(&mesh)?;
/// let turned = SO3::from_axis_angle(&Vector3::z(), std::f64::consts::FRAC_PI_2)?;
/// let shape = template.encode(&mesh)?; // the identity
/// let posed = repose_mesh(&template, &Reconstructor::new(&mesh)?, &shape, &TrianglePose::from_rotations(vec![turned])?)?;
/// let edge = posed.vertices()[1] - posed.vertices()[0];
/// assert_relative_eq!(edge, Vector3::y(), epsilon = 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn repose_mesh(
    template: &DeformationTemplate,
    reconstructor: &Reconstructor,
    shape: &Power<GT>,
    pose: &TrianglePose,
) -> Result<Mesh, FactoringError> {
    let matrices = template.decode(&repose(shape, pose)?)?;
    Ok(reconstructor.reconstruct(&matrices)?)
}

fn turn(
    deformation: &Power<GT>,
    pose: &TrianglePose,
    inverse: bool,
) -> Result<Power<GT>, FactoringError> {
    let rotations = pose.rotations();
    check_count(
        "pose rotations (one per triangle)",
        deformation.len(),
        rotations.len(),
    )?;
    let factors = deformation.factors();
    let turned = try_map(factors.len(), |t| {
        Ok::<_, FactoringError>(turned(&factors[t], &rotations[t], inverse))
    })?;
    Ok(Power::new(turned))
}

/// A triangle's deformation turned by its pose rotation `r`: `(r^T R, A, S)`
/// when unposing (`inverse`), `(r R, A, S)` when reposing.
pub(super) fn turned(g: &GT, r: &SO3, inverse: bool) -> GT {
    let by = if inverse { r.inverse() } else { *r };
    GT::from_parts(by.compose(g.rotation()), *g.affine(), *g.scale())
}
