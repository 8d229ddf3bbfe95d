//! [`Factored`]: how a group splits into the independent factors that
//! statistics converge and report on.

use crate::{ClosedForms, LieError, SquareMatrix};
use std::ops::Range;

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
///    index into `factor_ranges` and `margin >= 0`;
/// 3. the factors are independent: `J_l^-1(x)` is block-diagonal on
///    `factor_ranges`, and `add_left_jacobian_inverse_blocks` adds `weight`
///    times its diagonal blocks (`Err` exactly where
///    [`LieGroupExt::left_jacobian_inverse`](crate::LieGroupExt::left_jacobian_inverse) is).
pub trait Factored: ClosedForms {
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

    /// Adds `weight` times the diagonal blocks of the left Jacobian inverse
    /// `J_l^-1(x)` on the factors `factors` (indices into
    /// [`Factored::factor_ranges`]) to `blocks`: factor after factor, each
    /// `m x m` block of an `m`-coordinate factor row-major, so `blocks`
    /// holds the sum of the factors' `m^2`. The Newton step of a mean
    /// (`lie_stats::MeanStep::Newton`) sums them over the samples' logs.
    /// The default takes the whole `J_l^-1(x) = J_r^-1(-x)` of
    /// [`ClosedForms::right_jacobian_inverse`]; a group with many factors
    /// ([`Power`](crate::Power)) gives each factor's block alone.
    ///
    /// # Errors
    /// As `J_r^-1(-x)`: [`LieError::NonFinite`] for a non-finite `x`,
    /// [`LieError::SingularJacobian`] (of the left Jacobian) where it is
    /// not invertible; `blocks` is then partly added to.
    ///
    /// # Panics
    /// When `x` is not of this element's dimension, a factor index is out
    /// of range or `blocks` is shorter than the factors' blocks.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{Factored, FixedLieGroup, GT, LieGroupExt, Power};
    /// let x = nalgebra::Vector6::new(0.3, -0.2, 0.5, 0.1, 0.2, -0.4);
    /// let dense = GT::left_jacobian_inverse(&x)?;
    /// let mut blocks = vec![0.0; 9 + 4 + 1];
    /// GT::identity().add_left_jacobian_inverse_blocks(&x, 2.0, 0..3, &mut blocks)?;
    /// assert_eq!(blocks[1], 2.0 * dense[(0, 1)]); // the rotation's block, row 0
    /// assert_eq!(blocks[9 + 2], 2.0 * dense[(4, 3)]); // G_A's block, row 1
    /// assert_eq!(blocks[13], 2.0 * dense[(5, 5)]); // G_S's
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    fn add_left_jacobian_inverse_blocks(
        &self,
        x: &Self::Tangent,
        weight: Self::Scalar,
        factors: Range<usize>,
        blocks: &mut [Self::Scalar],
    ) -> Result<(), LieError> {
        let dense = Self::right_jacobian_inverse(&-x.clone()).map_err(LieError::mirrored)?;
        let mut k = 0;
        for range in &self.factor_ranges()[factors] {
            for i in range.clone() {
                for j in range.clone() {
                    blocks[k] += weight * dense.entry(i, j);
                    k += 1;
                }
            }
        }
        Ok(())
    }
}
