//! A sparse symmetric positive definite matrix, factored once (faer's sparse
//! Cholesky with its fill-reducing ordering) and solved many times.
//!
//! faer computes the ordering and the simplicial factor `P A P^T = L L^T`;
//! the solves are our own sweeps over `L`'s compressed columns with the three
//! right-hand sides stored side by side (`[f64; 3]` per row), so each sweep
//! reads `L` once and touches one 24-byte slot per entry. They run on the
//! calling thread and do not depend on faer's global parallelism setting.

use crate::ReconstructionError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::SupernodalThreshold;
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholeskyRaw, SymmetricOrdering, factorize_symbolic_cholesky,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Par, Side};

/// The Cholesky factor `P A P^T = L L^T` of a sparse SPD matrix.
#[derive(Debug, Clone)]
pub(crate) struct SpdFactor {
    /// Where each row of `A` sits in the permuted system.
    position: Vec<u32>,
    /// Column `j` of `L` below the diagonal is `rows[column_start[j]..column_start[j + 1]]`
    /// with `values` alike.
    column_start: Vec<usize>,
    rows: Vec<u32>,
    values: Vec<f64>,
    /// `1 / L[j, j]`.
    inverse_diagonal: Vec<f64>,
}

fn factorization_error(e: impl std::fmt::Debug) -> ReconstructionError {
    ReconstructionError::Factorization(format!("{e:?}"))
}

impl SpdFactor {
    /// Factors the `size x size` matrix whose lower triangle is the sum of the
    /// given `(row, column, value)` entries (`row >= column`; duplicates add).
    pub(crate) fn new(
        size: usize,
        lower: &[(usize, usize, f64)],
    ) -> Result<Self, ReconstructionError> {
        if u32::try_from(size).is_err() {
            return Err(ReconstructionError::Factorization(format!(
                "{size} unknowns exceed u32 indices"
            )));
        }
        let triplets: Vec<Triplet<usize, usize, f64>> = lower
            .iter()
            .map(|&(r, c, v)| Triplet::new(r, c, v))
            .collect();
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(size, size, &triplets)
            .map_err(factorization_error)?;
        // Simplicial: the solves below sweep its plain compressed columns.
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: SupernodalThreshold::FORCE_SIMPLICIAL,
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(
            matrix.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            params,
        )
        .map_err(factorization_error)?;
        let mut values = vec![0.0; symbolic.len_val()];
        let par = Par::Seq;
        let mut scratch = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(factorization_error)?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                matrix.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut scratch),
                Default::default(),
            )
            .map_err(factorization_error)?;
        let SymbolicCholeskyRaw::Simplicial(simplicial) = symbolic.raw() else {
            return Err(ReconstructionError::Factorization(
                "faer returned a supernodal factor".into(),
            ));
        };
        let position = match symbolic.perm() {
            Some(perm) => perm.arrays().1.iter().map(|&p| p as u32).collect(),
            None => (0..size as u32).collect(),
        };
        // faer stores each column's diagonal first, then the rows below it.
        let column_pointer = simplicial.col_ptr();
        let row_index = simplicial.row_idx();
        let mut column_start = Vec::with_capacity(size + 1);
        let mut rows = Vec::with_capacity(values.len() - size);
        let mut below = Vec::with_capacity(values.len() - size);
        let mut inverse_diagonal = Vec::with_capacity(size);
        column_start.push(0);
        for j in 0..size {
            let range = column_pointer[j]..column_pointer[j + 1];
            debug_assert_eq!(row_index[range.start], j);
            inverse_diagonal.push(values[range.start].recip());
            rows.extend(
                row_index[range.start + 1..range.end]
                    .iter()
                    .map(|&i| i as u32),
            );
            below.extend_from_slice(&values[range.start + 1..range.end]);
            column_start.push(rows.len());
        }
        Ok(SpdFactor {
            position,
            column_start,
            rows,
            values: below,
            inverse_diagonal,
        })
    }

    /// The number of unknowns.
    pub(crate) fn size(&self) -> usize {
        self.inverse_diagonal.len()
    }

    /// The row of the permuted system that holds unknown `i`
    /// (for [`SpdFactor::solve_permuted`]).
    pub(crate) fn position(&self, i: usize) -> usize {
        self.position[i] as usize
    }

    /// The number of entries of `L` (the diagonal included).
    #[cfg(test)]
    pub(crate) fn factor_entries(&self) -> usize {
        self.values.len() + self.size()
    }

    /// Solves `A X = B` for `W` right-hand sides given in the permuted
    /// order: `x[position(i)]` holds row `i` of `B` on entry and of `X` on
    /// return. Entries past `size()` are left alone. Each column gets the
    /// same operations in the same order whatever `W` is (so a column's
    /// result does not depend on the others beside it); several meshes'
    /// coordinates side by side read the factor once for all.
    pub(crate) fn solve_permuted<const W: usize>(&self, x: &mut [[f64; W]]) {
        let x = &mut x[..self.size()];
        // L y = b, column by column.
        for (j, &inverse) in self.inverse_diagonal.iter().enumerate() {
            let yj = x[j].map(|c| c * inverse);
            x[j] = yj;
            let range = self.column_start[j]..self.column_start[j + 1];
            for (&i, &l) in self.rows[range.clone()].iter().zip(&self.values[range]) {
                let xi = &mut x[i as usize];
                for k in 0..W {
                    xi[k] -= l * yj[k];
                }
            }
        }
        // L^T x = y, from the last row up.
        for (j, &inverse) in self.inverse_diagonal.iter().enumerate().rev() {
            let mut sum = x[j];
            let range = self.column_start[j]..self.column_start[j + 1];
            for (&i, &l) in self.rows[range.clone()].iter().zip(&self.values[range]) {
                let xi = x[i as usize];
                for k in 0..W {
                    sum[k] -= l * xi[k];
                }
            }
            x[j] = sum.map(|c| c * inverse);
        }
    }

    /// Solves `A X = B` in place for the three columns of `rhs`.
    pub(crate) fn solve_in_place(&self, rhs: &mut Mat<f64>) {
        debug_assert_eq!((rhs.nrows(), rhs.ncols()), (self.size(), 3));
        let mut x = vec![[0.0; 3]; self.size()];
        for (i, &p) in self.position.iter().enumerate() {
            x[p as usize] = [rhs[(i, 0)], rhs[(i, 1)], rhs[(i, 2)]];
        }
        self.solve_permuted(&mut x);
        for (i, &p) in self.position.iter().enumerate() {
            for (k, &value) in x[p as usize].iter().enumerate() {
                rhs[(i, k)] = value;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;
    use proptest::prelude::*;

    proptest! {
        /// Random sparse SPD matrices (off-diagonal entries on random pairs,
        /// a diagonal that dominates them by `ridge`): the three-column solve
        /// against nalgebra's dense Cholesky. Both are backward stable, so
        /// they differ by at most `O(n u cond(A))` relative to the solution.
        #[test]
        fn the_solve_matches_a_dense_cholesky(
            size in 1usize..40,
            pairs in proptest::collection::vec((0usize..40, 0usize..40, -1.0f64..1.0), 0..120),
            ridge in 1e-3f64..2.0,
            rhs in proptest::collection::vec(-5.0f64..5.0, 120),
        ) {
            let mut dense = DMatrix::<f64>::zeros(size, size);
            let mut lower = Vec::new();
            for &(i, j, value) in &pairs {
                let (i, j) = (i % size, j % size);
                if i != j {
                    lower.push((i.max(j), i.min(j), value));
                    lower.push((i, i, value.abs()));
                    lower.push((j, j, value.abs()));
                    dense[(i, j)] += value;
                    dense[(j, i)] += value;
                    dense[(i, i)] += value.abs();
                    dense[(j, j)] += value.abs();
                }
            }
            for i in 0..size {
                lower.push((i, i, ridge));
                dense[(i, i)] += ridge;
            }
            let factor = SpdFactor::new(size, &lower).unwrap();
            let mut x = Mat::<f64>::from_fn(size, 3, |i, k| rhs[3 * i + k]);
            factor.solve_in_place(&mut x);
            let b = DMatrix::<f64>::from_fn(size, 3, |i, k| rhs[3 * i + k]);
            let expected = dense.clone().cholesky().unwrap().solve(&b);
            let eigenvalues = dense.symmetric_eigenvalues();
            let condition = eigenvalues.max() / eigenvalues.min();
            let scale = expected.amax();
            let tolerance = 4.0 * size as f64 * f64::EPSILON * condition * scale;
            for i in 0..size {
                for k in 0..3 {
                    prop_assert!((x[(i, k)] - expected[(i, k)]).abs() <= tolerance);
                }
            }
            prop_assert!(factor.factor_entries() >= size);
        }
    }
}
