//! The samples' whitened tangents as a `d x n` matrix `X` (one column per
//! sample), stored in row blocks of f64 or f32, with the two products PGA
//! needs: the Gram matrix `X^T X` accumulated panel by panel, and `X A`
//! computed block by block while the blocks are freed.

use crate::split::{self, threads};
use faer::linalg::matmul::triangular::{BlockStructure, matmul};
use faer::{Accum, Mat, MatRef, Par};

/// How [`crate::Pga::fit`] stores the samples' tangent data while it fits
/// (only on the dual route, dimension above the sample count, where the data
/// is needed twice; the primal route accumulates its covariance without
/// storing it).
///
/// # Example
///
/// ```
/// use lie_stats::{PgaOptions, TangentStorage};
/// let options = PgaOptions::<lie_groups::GT> { storage: TangentStorage::F32, ..PgaOptions::default() };
/// assert_eq!(PgaOptions::<lie_groups::GT>::default().storage, TangentStorage::F64);
/// # let _ = options;
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TangentStorage {
    /// f64: the fit's only rounding is that of its f64 arithmetic.
    #[default]
    F64,
    /// f32: half the memory. Each stored coordinate is rounded to f32
    /// (relative error at most `2^-24`); the products still run in f64, so
    /// the variances move by at most about `2^-23` of the total variance
    /// (see `docs/math.md`).
    F32,
}

/// Bytes per stored block: above glibc's largest dynamic mmap threshold
/// (32 MiB), so that each block is a mapping of its own and its memory
/// returns to the system when it is dropped.
const BLOCK_BYTES: usize = 40 << 20;

/// Rows of an f32 block converted to f64 at a time for a product.
const PANEL_ROWS: usize = 256;

/// A row block of the tangent matrix, column-major (each sample's rows
/// contiguous), filled one sample's column after another. Its vector is
/// reserved, not written, up front: the block's memory is only taken as the
/// columns arrive, so a fit that drops each sample as it stores its tangent
/// holds the two together only column by column.
struct Block {
    rows: usize,
    values: Values,
}

enum Values {
    F64(Vec<f64>),
    F32(Vec<f32>),
}

impl Block {
    fn reserved(rows: usize, columns: usize, storage: TangentStorage) -> Self {
        let values = match storage {
            TangentStorage::F64 => Values::F64(Vec::with_capacity(rows * columns)),
            TangentStorage::F32 => Values::F32(Vec::with_capacity(rows * columns)),
        };
        Block { rows, values }
    }

    /// Calls `f` on consecutive row panels of the block, filled with all
    /// its `columns`, as f64 matrices (the block itself for f64; converted
    /// panels of `panel_rows`, one buffer reused, for f32).
    /// Appends a column's rows (the first at `start` of the whole), the
    /// first coordinate beyond f32's range of f32 storage as an error.
    fn push(&mut self, start: usize, part: &[f64]) -> Result<(), usize> {
        match &mut self.values {
            Values::F64(v) => v.extend_from_slice(part),
            Values::F32(v) => {
                for (j, &c) in part.iter().enumerate() {
                    let stored = c as f32;
                    if !stored.is_finite() {
                        return Err(start + j);
                    }
                    v.push(stored);
                }
            }
        }
        Ok(())
    }

    fn for_each_panel(
        &self,
        columns: usize,
        panel_rows: usize,
        mut f: impl FnMut(usize, MatRef<'_, f64>),
    ) {
        let rows = self.rows;
        match &self.values {
            Values::F64(v) => f(0, MatRef::from_column_major_slice(v, rows, columns)),
            Values::F32(v) => {
                let mut panel = Mat::<f64>::zeros(panel_rows.min(rows), columns);
                for (start, count) in split::pieces(rows, panel_rows) {
                    for j in 0..columns {
                        let source = &v[j * rows + start..j * rows + start + count];
                        for (p, &s) in panel.col_as_slice_mut(j)[..count].iter_mut().zip(source) {
                            *p = f64::from(s);
                        }
                    }
                    f(start, panel.as_ref().subrows(0, count));
                }
            }
        }
    }
}

/// The `d x n` whitened tangent matrix in row blocks.
pub(crate) struct TangentBlocks {
    blocks: Vec<Block>,
    columns: usize,
    panel_rows: usize,
}

impl TangentBlocks {
    /// Room for `columns` samples of `rows` coordinates.
    pub(crate) fn reserved(rows: usize, columns: usize, storage: TangentStorage) -> Self {
        let element = match storage {
            TangentStorage::F64 => 8,
            TangentStorage::F32 => 4,
        };
        let block_rows = BLOCK_BYTES / (element * columns.max(1));
        Self::with_sizes(rows, columns, storage, block_rows, PANEL_ROWS)
    }

    /// Room in blocks of `block_rows` rows, converted (f32) in panels of
    /// `panel_rows`.
    fn with_sizes(
        rows: usize,
        columns: usize,
        storage: TangentStorage,
        block_rows: usize,
        panel_rows: usize,
    ) -> Self {
        let blocks = split::pieces(rows, block_rows.min(rows))
            .map(|(_, count)| Block::reserved(count, columns, storage))
            .collect();
        TangentBlocks {
            blocks,
            columns,
            panel_rows: panel_rows.max(1),
        }
    }

    /// Stores the next sample's coordinates (columns are filled in order;
    /// the products need all of them). For f32 storage, the first
    /// coordinate beyond f32's range is returned as an error.
    pub(crate) fn push_column(&mut self, x: &[f64]) -> Result<(), usize> {
        // The blocks in parallel: one at a time this copy (and the first
        // touch of the blocks' pages) held the fits' threads back.
        let mut parts = Vec::with_capacity(self.blocks.len());
        let mut start = 0;
        for block in &mut self.blocks {
            let rows = block.rows;
            parts.push((start, block));
            start += rows;
        }
        split::map(parts, |(start, block)| {
            block.push(start, &x[start..start + block.rows])
        })
        .into_iter()
        .collect()
    }

    /// The lower half of the Gram matrix `X^T X` (`n x n`), accumulated
    /// panel by panel: the blocks split into one contiguous group per
    /// thread, each summed on its own, the groups' sums added in order (so
    /// the result depends on the thread count only, not on scheduling).
    pub(crate) fn gram(&self) -> Mat<f64> {
        let group_gram = |blocks: &[Block]| {
            let mut gram = Mat::<f64>::zeros(self.columns, self.columns);
            for block in blocks {
                block.for_each_panel(self.columns, self.panel_rows, |_, panel| {
                    matmul(
                        gram.as_mut(),
                        BlockStructure::TriangularLower,
                        Accum::Add,
                        panel.transpose(),
                        BlockStructure::Rectangular,
                        panel,
                        BlockStructure::Rectangular,
                        1.0,
                        Par::Seq,
                    );
                });
            }
            gram
        };
        let groups: Vec<&[Block]> = self
            .blocks
            .chunks(self.blocks.len().div_ceil(threads()).max(1))
            .collect();
        split::sum_in_order(split::map(groups, group_gram), self.columns, self.columns)
    }

    /// `X A` as row blocks (of the stored blocks' heights), each stored
    /// block freed once its rows are done (blocks in parallel, each product
    /// on one thread).
    pub(crate) fn times(self, a: MatRef<'_, f64>) -> Vec<Mat<f64>> {
        let (columns, panel_rows) = (self.columns, self.panel_rows);
        let product = |block: Block| {
            let mut out = Mat::<f64>::zeros(block.rows, a.ncols());
            block.for_each_panel(columns, panel_rows, |start, panel| {
                split::times_by_rows(out.as_mut().subrows_mut(start, panel.nrows()), panel, a);
            });
            out
        };
        split::map(self.blocks, product)
    }
}

/// The lower half of `X X^T` (`d x d`) for the primal route, accumulated
/// over panels of columns (the samples' whitened tangents, written in turn
/// into [`StreamedCovariance::next_column`]).
pub(crate) struct StreamedCovariance {
    covariance: Mat<f64>,
    panel: Mat<f64>,
    filled: usize,
}

impl StreamedCovariance {
    /// Columns per panel product.
    const PANEL_COLUMNS: usize = 64;

    /// For `columns` columns of `rows` coordinates.
    pub(crate) fn new(rows: usize, columns: usize) -> Self {
        StreamedCovariance {
            covariance: Mat::zeros(rows, rows),
            panel: Mat::zeros(rows, Self::PANEL_COLUMNS.min(columns)),
            filled: 0,
        }
    }

    /// The next column to write (a full panel is added in first).
    pub(crate) fn next_column(&mut self) -> &mut [f64] {
        if self.filled == self.panel.ncols() {
            self.add_panel();
        }
        self.filled += 1;
        self.panel.col_as_slice_mut(self.filled - 1)
    }

    /// The lower half of the sum of `x x^T` over the columns written.
    pub(crate) fn finish(mut self) -> Mat<f64> {
        self.add_panel();
        self.covariance
    }

    fn add_panel(&mut self) {
        let panel = self.panel.as_ref().subcols(0, self.filled);
        matmul(
            self.covariance.as_mut(),
            BlockStructure::TriangularLower,
            Accum::Add,
            panel,
            BlockStructure::Rectangular,
            panel.transpose(),
            BlockStructure::Rectangular,
            1.0,
            faer::get_global_parallelism(),
        );
        self.filled = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `rows x columns` test matrix with entries of mixed sign and size.
    fn data(rows: usize, columns: usize) -> Mat<f64> {
        Mat::from_fn(rows, columns, |i, j| {
            ((i * 31 + j * 17) % 23) as f64 / 7.0 - 1.5 + 1e-3 * (i as f64).sin()
        })
    }

    fn stored(x: &Mat<f64>, storage: TangentStorage, block_rows: usize) -> TangentBlocks {
        let mut blocks = TangentBlocks::with_sizes(x.nrows(), x.ncols(), storage, block_rows, 3);
        for j in 0..x.ncols() {
            let column: Vec<f64> = x.col(j).iter().copied().collect();
            blocks.push_column(&column).unwrap();
        }
        blocks
    }

    /// Blocks of 1, 4 (uneven) and all rows, f32 panels of 3 rows, against
    /// the direct products. Each entry of either product is a dot product of
    /// 29 (Gram) or 7 (`X A`) terms of size at most 2.5^2, so any rounding
    /// order is within `29 * 2.5^2 * 29 eps` of the direct one; 1e-11 covers it.
    #[test]
    fn blocked_products_equal_the_direct_ones() {
        let x = data(29, 7);
        let a = data(7, 4);
        let gram = x.transpose() * &x;
        let product = &x * &a;
        for block_rows in [1, 4, 29] {
            for storage in [TangentStorage::F64, TangentStorage::F32] {
                // f32 storage: exact on data rounded to f32 first.
                let rounded = Mat::from_fn(29, 7, |i, j| match storage {
                    TangentStorage::F64 => x[(i, j)],
                    TangentStorage::F32 => f64::from(x[(i, j)] as f32),
                });
                let (gram, product) = match storage {
                    TangentStorage::F64 => (gram.clone(), product.clone()),
                    TangentStorage::F32 => (rounded.transpose() * &rounded, &rounded * &a),
                };
                let blocks = stored(&x, storage, block_rows);
                let blocked = blocks.gram();
                for i in 0..7 {
                    for j in 0..=i {
                        assert!(
                            (blocked[(i, j)] - gram[(i, j)]).abs() < 1e-11,
                            "{block_rows} {storage:?}"
                        );
                    }
                }
                let parts = blocks.times(a.as_ref());
                assert_eq!(parts.iter().map(|p| p.nrows()).sum::<usize>(), 29);
                let mut row = 0;
                for part in &parts {
                    for i in 0..part.nrows() {
                        for k in 0..4 {
                            assert!((part[(i, k)] - product[(row + i, k)]).abs() < 1e-11);
                        }
                    }
                    row += part.nrows();
                }
            }
        }
    }

    #[test]
    fn the_streamed_covariance_is_x_x_transpose() {
        // A partial last panel (150 = 2 * 64 + 22) and whole panels only (128).
        for columns in [150, 128] {
            let x = data(5, columns);
            let direct = &x * x.transpose();
            let mut accumulated = StreamedCovariance::new(5, columns);
            for j in 0..columns {
                for (c, v) in accumulated.next_column().iter_mut().zip(x.col(j).iter()) {
                    *c = *v;
                }
            }
            let streamed = accumulated.finish();
            for i in 0..5 {
                for j in 0..=i {
                    // 150 terms of size at most 2.5^2: 150 * 2.5^2 * 150 eps < 1e-11.
                    assert!((streamed[(i, j)] - direct[(i, j)]).abs() < 1e-11);
                }
            }
        }
    }

    #[test]
    fn a_coordinate_beyond_f32_is_named() {
        let blocks = || TangentBlocks::with_sizes(6, 2, TangentStorage::F32, 4, 3);
        let mut column = vec![1.0; 6];
        column[5] = 1e39;
        assert_eq!(blocks().push_column(&column), Err(5));
        // Both blocks (filled in parallel) hold one: the first is named.
        column[1] = -1e39;
        assert_eq!(blocks().push_column(&column), Err(1));
        column[1] = 1.0;
        column[5] = 3e38;
        assert_eq!(blocks().push_column(&column), Ok(()));
    }
}
