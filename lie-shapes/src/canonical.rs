//! The canonical position of a triangle (Definition 4 of the paper).

use nalgebra::{Matrix3, Vector3};

/// Below this width relative to its longest edge (the height over the first
/// edge, or the first edge's length relative to the second) a triangle
/// counts as degenerate: its frame would be determined by rounding alone.
pub const DEGENERACY_TOLERANCE: f64 = 1e-12;

/// Edges (and heights) shorter than this are degenerate: near the subnormal
/// range (below 2.2e-308) coordinates carry too few significant bits for a
/// frame.
pub const SMALLEST_EDGE: f64 = 1e-290;

/// `|v|`, rescaled by its largest coordinate where `|v|^2` would lose
/// precision (below about 1e-140 or above 1e140); the plain norm elsewhere.
fn robust_norm(v: &Vector3<f64>) -> f64 {
    let largest = v.amax();
    if (1e-140..=1e140).contains(&largest) || largest == 0.0 || !largest.is_finite() {
        v.norm()
    } else {
        (v / largest).norm() * largest
    }
}

/// The edges' cross product `e1 x e2` and its length, or `None` when a
/// coordinate is not finite or the triangle is degenerate (the sine of the
/// edges' angle at most [`DEGENERACY_TOLERANCE`]).
pub(crate) fn area_normal(e1: &Vector3<f64>, e2: &Vector3<f64>) -> Option<(Vector3<f64>, f64)> {
    let cross = e1.cross(e2);
    let length = cross.norm();
    let scale = e1.norm() * e2.norm();
    let valid = length.is_finite() && scale.is_finite() && length > DEGENERACY_TOLERANCE * scale;
    valid.then_some((cross, length))
}

/// Why a Euclidean frame of a triangle (its edges, their cross product, their
/// products in a Gram matrix) could not be made: non-finite edges, edges so
/// long that their products leave the floating-point range (about 1e154 and
/// up), or (otherwise) zero area.
pub(crate) fn frame_failure(e1: &Vector3<f64>, e2: &Vector3<f64>) -> &'static str {
    let scale = e1.norm() * e2.norm();
    if !(e1.iter().chain(e2.iter()).all(|x| x.is_finite())) {
        "non-finite coordinate"
    } else if !(scale * scale).is_finite() {
        "edges so long that their products leave the floating-point range"
    } else {
        "zero area"
    }
}

/// A triangle in canonical position: the rotation `R_X` that puts its first
/// edge on the positive x axis and its second edge in the upper half of the
/// xy plane, and the canonical edge coordinates `R_X (x1 - x0) = (a, 0, 0)`,
/// `R_X (x2 - x0) = (b, c, 0)` with `a > 0`, `c > 0`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::CanonicalTriangle;
/// use nalgebra::Vector3;
///
/// let edges = [Vector3::new(0.0, 2.0, 0.0), Vector3::new(0.0, 1.0, 3.0)];
/// let canonical = CanonicalTriangle::new(edges).unwrap();
/// assert_relative_eq!(canonical.rotation() * edges[0], Vector3::new(2.0, 0.0, 0.0), epsilon = 1e-15);
/// assert_relative_eq!(canonical.rotation() * edges[1], Vector3::new(1.0, 3.0, 0.0), epsilon = 1e-15);
/// assert_eq!((canonical.a(), canonical.b(), canonical.c()), (2.0, 1.0, 3.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CanonicalTriangle {
    rotation: Matrix3<f64>,
    a: f64,
    b: f64,
    c: f64,
}

/// Why a triangle has no canonical position.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Degeneracy {
    /// A coordinate is NaN or infinite.
    NonFinite,
    /// The first edge has (relatively) zero length.
    ZeroFirstEdge,
    /// The edges are (nearly) collinear: zero area.
    ZeroArea,
    /// The deformation's scale or stretch is outside the floating-point
    /// range (target and template differ by more than about 1e300 in size).
    OutOfRange,
}

impl Degeneracy {
    /// A short description, for error messages.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_shapes::Degeneracy::ZeroArea.describe(), "zero area");
    /// ```
    pub fn describe(self) -> &'static str {
        match self {
            Degeneracy::NonFinite => "non-finite coordinate",
            Degeneracy::ZeroFirstEdge => "zero-length first edge",
            Degeneracy::ZeroArea => "zero area",
            Degeneracy::OutOfRange => "scale outside the floating-point range",
        }
    }
}

impl CanonicalTriangle {
    /// The canonical position of the triangle with edges `(x1 - x0, x2 - x0)`,
    /// in closed form by Gram-Schmidt: `r1 = e1/|e1|`, `r2` the unit part of
    /// `e2` orthogonal to `r1` (orthogonalized twice, so that `R_X` is
    /// orthonormal to rounding even for slivers), `r3 = r1 x r2` (the normal
    /// `e1 x e2` direction). Lengths are taken with rescaling where squares
    /// would underflow or overflow, so every finite scale keeps full
    /// precision (edges of 1e-300 and of 1e300 alike).
    ///
    /// # Errors
    /// The [`Degeneracy`] when an edge or the area vanishes relative to
    /// [`DEGENERACY_TOLERANCE`], or a coordinate is not finite.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{CanonicalTriangle, Degeneracy};
    /// use nalgebra::Vector3;
    /// let collinear = [Vector3::x(), Vector3::x() * 2.0];
    /// assert_eq!(CanonicalTriangle::new(collinear), Err(Degeneracy::ZeroArea));
    /// ```
    #[inline]
    pub fn new([e1, e2]: [Vector3<f64>; 2]) -> Result<Self, Degeneracy> {
        if !(e1.iter().chain(e2.iter()).all(|c| c.is_finite())) {
            return Err(Degeneracy::NonFinite);
        }
        let a = robust_norm(&e1);
        let length2 = robust_norm(&e2);
        if !(a.is_finite() && length2.is_finite()) {
            return Err(Degeneracy::NonFinite); // |e| itself overflows (coordinates near f64::MAX)
        }
        // Edges near the subnormal range have lost significant bits: degenerate too.
        if a <= DEGENERACY_TOLERANCE * length2 || a < SMALLEST_EDGE {
            return Err(Degeneracy::ZeroFirstEdge);
        }
        let r1 = e1 / a;
        let b = r1.dot(&e2);
        let perpendicular = e2 - r1 * b;
        let c = robust_norm(&perpendicular);
        // Thin relative to the longest edge: its frame is rounding alone.
        if c <= DEGENERACY_TOLERANCE * a.max(length2) || c < SMALLEST_EDGE {
            return Err(Degeneracy::ZeroArea);
        }
        let r2 = perpendicular / c;
        let r2 = r2 - r1 * r1.dot(&r2);
        let r2 = r2 / r2.norm();
        let r3 = r1.cross(&r2);
        let rotation = Matrix3::from_rows(&[r1.transpose(), r2.transpose(), r3.transpose()]);
        Ok(CanonicalTriangle { rotation, a, b, c })
    }

    /// The rotation `R_X` into canonical position.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::CanonicalTriangle;
    /// use nalgebra::{Matrix3, Vector3};
    /// let c = CanonicalTriangle::new([Vector3::x(), Vector3::y()]).unwrap();
    /// assert_eq!(*c.rotation(), Matrix3::identity());
    /// ```
    pub fn rotation(&self) -> &Matrix3<f64> {
        &self.rotation
    }

    /// The length `a` of the first edge.
    ///
    /// # Example
    ///
    /// ```
    /// let c = lie_shapes::CanonicalTriangle::new([nalgebra::Vector3::x() * 3.0, nalgebra::Vector3::y()]).unwrap();
    /// assert_eq!(c.a(), 3.0);
    /// ```
    pub fn a(&self) -> f64 {
        self.a
    }

    /// The canonical x coordinate `b` of the second edge.
    ///
    /// # Example
    ///
    /// ```
    /// let c = lie_shapes::CanonicalTriangle::new([nalgebra::Vector3::x(), nalgebra::Vector3::new(-1.0, 1.0, 0.0)]).unwrap();
    /// assert_eq!(c.b(), -1.0);
    /// ```
    pub fn b(&self) -> f64 {
        self.b
    }

    /// The canonical y coordinate `c > 0` of the second edge (twice the area
    /// over `a`).
    ///
    /// # Example
    ///
    /// ```
    /// let c = lie_shapes::CanonicalTriangle::new([nalgebra::Vector3::x(), nalgebra::Vector3::new(-1.0, 2.0, 0.0)]).unwrap();
    /// assert_eq!(c.c(), 2.0);
    /// ```
    pub fn c(&self) -> f64 {
        self.c
    }
}
