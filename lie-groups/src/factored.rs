//! [`Factored`]: how a group splits into the independent factors that
//! statistics converge and report on.

use crate::LieGroup;

/// What statistics need to know of a group beyond its algebra: its
/// independent factors (the triangles of a mesh, the three groups of G_T),
/// on which means converge and tolerances are measured one at a time, and
/// how close an element is to the cut locus of `log`.
///
/// The defaults describe a simple group with a bijective `exp` (one factor,
/// no cut locus): `impl Factored for MyGroup {}` is right for such a group.
///
/// # Laws
///
/// 1. `factor_ranges` partitions `0..dim()` into consecutive, non-empty
///    ranges, in order;
/// 2. `log_margin` is `None` or `Some((factor, margin))` with `factor` an
///    index into `factor_ranges` and `margin >= 0`.
pub trait Factored: LieGroup {
    /// The coordinate ranges of the group's independent factors: one range
    /// for a simple group, the flattened factors of a [`Product`](crate::Product)
    /// (three for G_T), one range per element of a [`Power`](crate::Power)
    /// (per triangle of a mesh). Statistics measure convergence per factor.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{Factored, FixedLieGroup, GT, Power};
    /// assert_eq!(GT::<f64>::identity().factor_ranges(), vec![0..3, 3..5, 5..6]);
    /// assert_eq!(Power::<GT>::identity(2).factor_ranges(), vec![0..6, 6..12]);
    /// ```
    #[allow(clippy::single_range_in_vec_init)] // one factor's range, as intended
    fn factor_ranges(&self) -> Vec<std::ops::Range<usize>> {
        vec![0..self.dim()]
    }

    /// How far this element is from the cut locus of `log` (where `log` stops
    /// being unique), with the factor that is closest: `None` for groups whose
    /// `exp` is a bijection (G_A, G_S). For SO(3) it is `pi - angle`, so a
    /// relative rotation with a small margin is about half a turn: `w` and
    /// `-w` nearly both qualify as its log.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{Factored, GA, LieGroup, SO3};
    /// let r = SO3::exp(&nalgebra::Vector3::new(0.0, 0.0, 3.0));
    /// let (factor, margin) = r.log_margin().unwrap();
    /// assert_eq!(factor, 0);
    /// approx::assert_relative_eq!(margin, std::f64::consts::PI - 3.0, epsilon = 1e-14);
    /// assert_eq!(GA::new(1.0, 2.0).unwrap().log_margin(), None);
    /// ```
    fn log_margin(&self) -> Option<(usize, Self::Scalar)> {
        None
    }
}
