//! One triangle's deformation in G_T (Section 3.2 of the paper): the closed
//! form of `(R, A, S)` from a template triangle in canonical position to a
//! target, its 3x3 matrix, and the errors that name a degenerate triangle.
//! The mesh-wide encoders ([`crate::DeformationTemplate`] and the batch
//! lanes) are built on these.

use crate::DeformationError;
use crate::canonical::{CanonicalTriangle, Degeneracy};
use lie_groups::{GA, GS, GT, SO3};
use nalgebra::Matrix3;

/// The unique `(R, A, S)` in G_T with `Y = R R_X^T A S R_X X`, for template
/// edges `X` in canonical position `template` and target edges `target`.
///
/// With the target's own canonical position `R_Y Y = [[a', b'], [0, c'], [0, 0]]`:
/// `R = R_Y^T R_X`, `S = a'/a`, `U = (b'/S - b)/c`, `V = c'/(S c)`; `V > 0`
/// because both triangles' `c` are positive (an orientation flip is a
/// rotation by about `pi`, absorbed in `R`).
///
/// # Errors
/// [`Degeneracy`] of the target triangle, or [`Degeneracy::OutOfRange`] when
/// the size ratio `S` or the stretch `V` is not a normal floating-point
/// number (the two triangles differ by more than about 1e300 in size).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::{CanonicalTriangle, deformation_matrix, encode_triangle};
/// use nalgebra::Vector3;
///
/// let x = [Vector3::new(1.0, 0.0, 0.0), Vector3::new(0.3, 1.0, 0.2)];
/// let y = [Vector3::new(0.0, 2.0, 1.0), Vector3::new(-1.0, 0.5, 0.0)];
/// let template = CanonicalTriangle::new(x).unwrap();
/// let g = encode_triangle(&template, y).unwrap();
/// let q = deformation_matrix(&template, &g);
/// assert_relative_eq!(q * x[0], y[0], epsilon = 1e-14);
/// assert_relative_eq!(q * x[1], y[1], epsilon = 1e-14);
/// ```
#[inline]
pub fn encode_triangle(
    template: &CanonicalTriangle,
    target: [nalgebra::Vector3<f64>; 2],
) -> Result<GT, Degeneracy> {
    let deformed = CanonicalTriangle::new(target)?;
    let s = deformed.a() / template.a();
    // Through the scale-free shapes (b/a, c/a) of both triangles, so that no
    // intermediate under- or overflows when the two differ hugely in size.
    let (beta, gamma) = (template.b() / template.a(), template.c() / template.a());
    let (beta_target, gamma_target) = (deformed.b() / deformed.a(), deformed.c() / deformed.a());
    let u = (beta_target - beta) / gamma;
    let v = gamma_target / gamma;
    if !(s.is_normal() && u.is_finite() && v.is_normal() && v > 0.0) {
        return Err(Degeneracy::OutOfRange);
    }
    let rotation =
        SO3::from_matrix_unchecked(deformed.rotation().transpose() * template.rotation());
    Ok(GT::from_parts(
        rotation,
        GA::new_unchecked(u, v),
        GS::new_unchecked(s),
    ))
}

/// The 3x3 deformation matrix `Q = R R_X^T A S R_X` of an element of G_T
/// for a template triangle: `Q X = Y` on the template's edges, and `Q`
/// scales the template's normal by `S`. Its entries are of the order of
/// `S (1 + |U| + V)`: beyond about 1e308 they overflow to infinity
/// ([`crate::DeformationTemplate::decode`] reports that as an error).
///
/// # Example
///
/// ```
/// use lie_groups::{FixedLieGroup, GT};
/// use lie_shapes::{CanonicalTriangle, deformation_matrix};
/// use nalgebra::{Matrix3, Vector3};
/// let template = CanonicalTriangle::new([Vector3::x(), Vector3::y()]).unwrap();
/// assert_eq!(deformation_matrix(&template, &GT::identity()), Matrix3::identity());
/// ```
#[inline]
pub fn deformation_matrix(template: &CanonicalTriangle, g: &GT) -> Matrix3<f64> {
    let r_x = template.rotation();
    let back = g.rotation().as_matrix() * r_x.transpose();
    back * (g.affine().matrix3() * g.scale().scale()) * r_x
}

pub(crate) fn template_error(triangle: usize, degeneracy: Degeneracy) -> DeformationError {
    match degeneracy {
        Degeneracy::NonFinite => DeformationError::NonFinite { triangle },
        d => DeformationError::DegenerateTemplate {
            triangle,
            reason: d.describe(),
        },
    }
}

pub(crate) fn target_error(triangle: usize, degeneracy: Degeneracy) -> DeformationError {
    match degeneracy {
        Degeneracy::NonFinite => DeformationError::NonFinite { triangle },
        d => DeformationError::DegenerateTarget {
            triangle,
            reason: d.describe(),
        },
    }
}
