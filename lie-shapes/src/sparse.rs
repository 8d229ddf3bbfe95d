//! A sparse symmetric positive definite matrix, factored once (faer's sparse
//! Cholesky with its fill-reducing ordering) and solved many times.

use crate::ReconstructionError;
use faer::Mat;
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};

/// The Cholesky factor `L L^T` of a sparse SPD matrix.
#[derive(Debug, Clone)]
pub(crate) struct SpdFactor {
    size: usize,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl SpdFactor {
    /// Factors the `size x size` matrix whose lower triangle is the sum of the
    /// given `(row, column, value)` entries (`row >= column`; duplicates add).
    pub(crate) fn new(
        size: usize,
        lower: &[(usize, usize, f64)],
    ) -> Result<Self, ReconstructionError> {
        let triplets: Vec<Triplet<usize, usize, f64>> = lower
            .iter()
            .map(|&(r, c, v)| Triplet::new(r, c, v))
            .collect();
        let matrix = SparseColMat::<usize, f64>::try_new_from_triplets(size, size, &triplets)
            .map_err(|e| ReconstructionError::Factorization(format!("{e:?}")))?;
        let llt = matrix
            .sp_cholesky(faer::Side::Lower)
            .map_err(|e| ReconstructionError::Factorization(format!("{e:?}")))?;
        Ok(SpdFactor { size, llt })
    }

    /// Solves `A X = B` in place for the columns of `rhs` (`size x k`).
    pub(crate) fn solve_in_place(&self, rhs: &mut Mat<f64>) {
        debug_assert_eq!(rhs.nrows(), self.size);
        self.llt.solve_in_place(rhs.as_mut());
    }
}
