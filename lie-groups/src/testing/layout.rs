//! A group's independent factors as blocks of its tangents, matrices and
//! points, so that each law is checked factor by factor, to a tolerance set
//! by that factor's own condition number (never the whole product's, which
//! grows with the number of factors and mixes their scales).

use super::failure::{Failure, fail};
use crate::{DenseMatrix, Factored, LieGroup, PointCoordinates, Real, SquareMatrix, TangentVector};
use nalgebra::DMatrix;
use num_traits::{One, Zero};

/// The coordinates each factor owns: tangent coordinates (from
/// [`Factored::factor_ranges`]), rows and columns of the matrix (those its
/// `hat` basis touches) and point coordinates (those its tangent moves under
/// the action).
#[derive(Clone, Debug)]
pub(super) struct Layout {
    pub(super) tangent: Vec<Vec<usize>>,
    pub(super) matrix: Vec<Vec<usize>>,
    pub(super) point: Vec<Vec<usize>>,
}

impl Layout {
    /// The layout of groups of `sample`'s size, acting on points like `point`.
    pub(super) fn of<G: Factored>(sample: &G, point: &G::Point) -> Layout {
        let n = sample.dim();
        let tangent: Vec<Vec<usize>> = sample
            .factor_ranges()
            .into_iter()
            .map(|r| r.collect())
            .collect();
        let size = sample.matrix().size();
        let matrix = tangent
            .iter()
            .map(|coordinates| {
                let mut touched = vec![false; size];
                for &i in coordinates {
                    let mut basis = G::Tangent::zeros(n);
                    basis.as_mut_slice()[i] = G::Scalar::one();
                    let m = G::hat(&basis);
                    for r in 0..size {
                        for c in 0..size {
                            if m.entry(r, c) != G::Scalar::zero() {
                                touched[r] = true;
                                touched[c] = true;
                            }
                        }
                    }
                }
                (0..size).filter(|&i| touched[i]).collect()
            })
            .collect();
        // A generic element (no coordinate zero), so that every point
        // coordinate a factor moves shows in its columns of the Jacobian.
        let generic = G::exp(&G::Tangent::from_slice(
            &(0..n)
                .map(|i| G::Scalar::constant(0.3 + 0.01 * i as f64))
                .collect::<Vec<_>>(),
        ));
        let j = to_f64(&generic.act_with_jacobians(point).1.to_dense());
        let point = tangent
            .iter()
            .map(|columns| {
                (0..j.nrows())
                    .filter(|&r| columns.iter().any(|&c| j[(r, c)] != 0.0))
                    .collect()
            })
            .collect();
        Layout {
            tangent,
            matrix,
            point,
        }
    }

    /// The number of factors.
    pub(super) fn len(&self) -> usize {
        self.tangent.len()
    }

    /// Each factor's normalized condition number
    /// `|A_f|_F |A_f^-1|_F / size_f` (1 for the identity and for rotations).
    pub(super) fn conditions<G: LieGroup>(&self, g: &G) -> Vec<f64> {
        let a = to_f64(&g.matrix().to_dmatrix());
        let a_inverse = to_f64(&g.inverse().matrix().to_dmatrix());
        self.matrix
            .iter()
            .map(|indices| {
                let block = |m: &DMatrix<f64>| m.select_rows(indices).select_columns(indices);
                let k = block(&a).norm() * block(&a_inverse).norm() / indices.len().max(1) as f64;
                if k.is_finite() { k.max(1.0) } else { f64::MAX }
            })
            .collect()
    }
}

/// The entrywise product of per-factor numbers.
pub(super) fn times(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x * y).collect()
}

/// Per-factor numbers scaled by `s`.
pub(super) fn scaled(a: &[f64], s: f64) -> Vec<f64> {
    a.iter().map(|x| x * s).collect()
}

/// `lhs` and `rhs` agree block by block: block `f` (rows `rows[f]`, columns
/// `columns[f]`) to `|lhs_f - rhs_f| <= tolerances[f] max(1, |lhs_f|, |rhs_f|)`,
/// and the entries outside every block to the smallest tolerance.
pub(super) fn close_blocks(
    lhs: &DMatrix<f64>,
    rhs: &DMatrix<f64>,
    rows: &[Vec<usize>],
    columns: &[Vec<usize>],
    tolerances: &[f64],
    law: &str,
) -> Result<(), Failure> {
    if lhs.shape() != rhs.shape() {
        return Err(fail(
            law,
            format!("shapes {:?} vs {:?}", lhs.shape(), rhs.shape()),
        ));
    }
    let mut outside = DMatrix::<bool>::from_element(lhs.nrows(), lhs.ncols(), true);
    for (f, (r, c)) in rows.iter().zip(columns).enumerate() {
        let (l, h) = (
            lhs.select_rows(r).select_columns(c),
            rhs.select_rows(r).select_columns(c),
        );
        for &i in r {
            for &j in c {
                outside[(i, j)] = false;
            }
        }
        close(&l, &h, tolerances[f], law).map_err(|e| e.in_factor(f))?;
    }
    let rest = |m: &DMatrix<f64>| {
        DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
            if outside[(i, j)] { m[(i, j)] } else { 0.0 }
        })
    };
    let smallest = tolerances.iter().copied().fold(f64::MAX, f64::min);
    close(&rest(lhs), &rest(rhs), smallest, law).map_err(|e| e.outside_factors())
}

/// `|lhs - rhs| <= tol max(1, |lhs|, |rhs|)` in the Frobenius norm.
pub(super) fn close(
    lhs: &DMatrix<f64>,
    rhs: &DMatrix<f64>,
    tol: f64,
    law: &str,
) -> Result<(), Failure> {
    let difference = (lhs - rhs).norm();
    let scale = 1f64.max(lhs.norm()).max(rhs.norm());
    // Written so that NaN fails.
    if difference <= tol * scale {
        Ok(())
    } else {
        Err(fail(
            law,
            format!("|lhs - rhs| = {difference:e} > {tol:e} x {scale:e}\nlhs = {lhs}rhs = {rhs}"),
        ))
    }
}

/// A column vector of a tangent's coordinates, as `f64`.
pub(super) fn tangent_column<T: Real, V: TangentVector<T>>(x: &V) -> DMatrix<f64> {
    DMatrix::from_iterator(x.dim(), 1, x.as_slice().iter().map(|c| c.as_f64()))
}

/// A column vector of a point's coordinates, as `f64`.
pub(super) fn point_column<T: Real, P: PointCoordinates<T>>(p: &P) -> DMatrix<f64> {
    let c = p.coordinates();
    DMatrix::from_iterator(c.len(), 1, c.iter().map(|c| c.as_f64()))
}

/// The single column `[0]` of vectors, once per factor.
pub(super) fn one_column(factors: usize) -> Vec<Vec<usize>> {
    vec![vec![0]; factors]
}

/// A matrix converted to `f64`.
pub(super) fn to_f64<T: Real>(m: &DMatrix<T>) -> DMatrix<f64> {
    m.map(|x| x.as_f64())
}
