//! G_T = SO(3) x G_A x G_S, the group of triangle deformations.

use crate::{GA, GS, Product, Real, SO3};

/// The triangle-deformation group G_T = SO(3) x G_A x G_S of Definition 7 of
/// the paper, as the nested [`Product`].
///
/// Tangent coordinates are `(w_x, w_y, w_z, u, v, log S)` in this order, and
/// [`matrix`](crate::LieGroup::matrix) is the 6x6 block-diagonal embedding
/// `diag(R, A, S)` of Eq. (5). A mesh of `N_t` triangles is a point of
/// [`Power<GT>`](crate::Power).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GT, LieGroup};
/// use nalgebra::Vector6;
///
/// let x = Vector6::new(0.1, -0.2, 0.3, 0.4, -0.5, 0.6);
/// let g = GT::exp(&x);
/// assert_relative_eq!(g.scale().scale(), 0.6f64.exp(), epsilon = 1e-15);
/// assert_relative_eq!(g.log(), x, epsilon = 1e-14);
/// assert_relative_eq!(g.matrix(), GT::hat(&x).exp(), epsilon = 1e-13);
/// ```
pub type GT<T = f64> = Product<Product<SO3<T>, GA<T>, 5, 5>, GS<T>, 6, 6>;

/// # The three parts of a triangle deformation
impl<T: Real> Product<Product<SO3<T>, GA<T>, 5, 5>, GS<T>, 6, 6> {
    /// The deformation with rotation `R`, in-plane affine part `A` and scale `S`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GA, GS, GT, SO3};
    /// let g = GT::from_parts(SO3::identity(), GA::new(0.5, 2.0).unwrap(), GS::new(3.0).unwrap());
    /// assert_eq!(g.affine().u(), 0.5);
    /// assert_eq!(g.scale().scale(), 3.0);
    /// ```
    pub fn from_parts(rotation: SO3<T>, affine: GA<T>, scale: GS<T>) -> Self {
        Product::new(Product::new(rotation, affine), scale)
    }

    /// The rotation `R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, SO3};
    /// assert_eq!(*GT::<f64>::identity().rotation(), SO3::identity());
    /// ```
    pub fn rotation(&self) -> &SO3<T> {
        self.first().first()
    }

    /// The in-plane affine part `A`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GA, GT};
    /// assert_eq!(*GT::<f64>::identity().affine(), GA::identity());
    /// ```
    pub fn affine(&self) -> &GA<T> {
        self.first().second()
    }

    /// The scale `S`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GS, GT};
    /// assert_eq!(*GT::<f64>::identity().scale(), GS::identity());
    /// ```
    pub fn scale(&self) -> &GS<T> {
        self.second()
    }
}
