//! One sampled case of the law suite, with what every law's check shares:
//! the factor layout, the tolerances, the elements' condition numbers and
//! comparisons block by block.

use super::Tolerance;
use super::failure::Failure;
use super::layout::{
    Layout, close_blocks, one_column, point_column, scaled, tangent_column, to_f64,
};
use crate::{Factored, LieGroup, LieGroupExt, SquareMatrix};
use nalgebra::DMatrix;

/// The sampled inputs of one case: three elements, two tangents, a point.
pub(super) type Inputs<G> = (
    G,
    G,
    G,
    <G as LieGroup>::Tangent,
    <G as LieGroup>::Tangent,
    <G as LieGroup>::Point,
);

/// One case, ready to be checked.
pub(super) struct Case<'a, G: LieGroupExt + Factored> {
    pub(super) a: &'a G,
    pub(super) b: &'a G,
    pub(super) c: &'a G,
    pub(super) x: &'a G::Tangent,
    pub(super) y: &'a G::Tangent,
    pub(super) p: &'a G::Point,
    /// `exp(x)`, which most laws use.
    pub(super) exp_x: G,
    /// The factors' condition numbers of `a`, `b`, `c` and `exp(x)`.
    pub(super) ka: Vec<f64>,
    pub(super) kb: Vec<f64>,
    pub(super) kc: Vec<f64>,
    pub(super) kx: Vec<f64>,
    /// Whether `x` lies where `log(exp x) = x` must hold.
    pub(super) x_in_domain: bool,
    pub(super) layout: &'a Layout,
    pub(super) tolerance: &'a Tolerance,
}

impl<'a, G: LieGroupExt + Factored> Case<'a, G> {
    pub(super) fn new(
        (a, b, c, x, y, p): &'a Inputs<G>,
        layout: &'a Layout,
        tolerance: &'a Tolerance,
        in_domain: fn(&G::Tangent) -> bool,
    ) -> Self {
        let exp_x = G::exp(x);
        Case {
            ka: layout.conditions(a),
            kb: layout.conditions(b),
            kc: layout.conditions(c),
            kx: layout.conditions(&exp_x),
            exp_x,
            x_in_domain: in_domain(x),
            a,
            b,
            c,
            x,
            y,
            p,
            layout,
            tolerance,
        }
    }

    /// The exact laws' tolerance, once per factor.
    pub(super) fn plain(&self) -> Vec<f64> {
        vec![self.tolerance.relative; self.layout.len()]
    }

    /// The exact laws' tolerance scaled by per-factor numbers.
    pub(super) fn exact(&self, conditions: &[f64]) -> Vec<f64> {
        scaled(conditions, self.tolerance.relative)
    }

    /// An element's matrix, in `f64`.
    pub(super) fn matrix(&self, g: &G) -> DMatrix<f64> {
        to_f64(&g.matrix().to_dmatrix())
    }

    /// Two matrices of the group's size agree factor block by factor block.
    pub(super) fn same_matrices(
        &self,
        lhs: &DMatrix<f64>,
        rhs: &DMatrix<f64>,
        tolerances: &[f64],
        law: &str,
    ) -> Result<(), Failure> {
        let m = &self.layout.matrix;
        close_blocks(lhs, rhs, m, m, tolerances, law)
    }

    /// Two elements' matrices agree, to the exact tolerance scaled by the
    /// condition of `rhs`.
    pub(super) fn same_elements(&self, lhs: &G, rhs: &G, law: &str) -> Result<(), Failure> {
        let tolerances = self.exact(&self.layout.conditions(rhs));
        self.same_matrices(&self.matrix(lhs), &self.matrix(rhs), &tolerances, law)
    }

    /// Two tangents agree factor by factor.
    pub(super) fn same_tangents(
        &self,
        lhs: &G::Tangent,
        rhs: &G::Tangent,
        tolerances: &[f64],
        law: &str,
    ) -> Result<(), Failure> {
        close_blocks(
            &tangent_column(lhs),
            &tangent_column(rhs),
            &self.layout.tangent,
            &one_column(self.layout.len()),
            tolerances,
            law,
        )
    }

    /// Two points agree factor by factor.
    pub(super) fn same_points(
        &self,
        lhs: &G::Point,
        rhs: &G::Point,
        tolerances: &[f64],
        law: &str,
    ) -> Result<(), Failure> {
        close_blocks(
            &point_column(lhs),
            &point_column(rhs),
            &self.layout.point,
            &one_column(self.layout.len()),
            tolerances,
            law,
        )
    }

    /// The Frobenius norms of a matrix's factor blocks.
    pub(super) fn block_norms(&self, m: &DMatrix<f64>) -> Vec<f64> {
        self.layout
            .matrix
            .iter()
            .map(|i| m.select_rows(i).select_columns(i).norm())
            .collect()
    }
}
