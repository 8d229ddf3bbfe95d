//! Principal geodesic analysis by a randomized range finder with a fixed
//! sketch (Halko, Martinsson & Tropp 2011, Algorithms 4.3 and 4.4): the
//! fit of [`Pga::fit_and_project_sketched`](crate::Pga::fit_and_project_sketched),
//! whose memory grows with the dimension times the sketch's width, never
//! with the dimension times the sample count (`docs/math.md` section 14a).
//!
//! Every pass over the samples is a sum over samples of a per-sample term
//! ([`PassSums`]): partial sums of disjoint ranges of samples merge by
//! addition, so that partitions of the samples can be summed apart.

use crate::StatsError;
use crate::kernels::RelativeLogs;
use crate::samples::Samples;
use crate::split;
use faer::{Mat, MatMut, MatRef, Par};
use lie_groups::{Factored, LieGroupExt};

/// The options of the sketched fit
/// [`Pga::fit_and_project_sketched`](crate::Pga::fit_and_project_sketched):
/// with `k` directions requested, the sketch has `l = k + oversampling`
/// columns (at most the sample count and the dimension), and the samples
/// are read `power_iterations + 2` times.
///
/// # Example
///
/// ```
/// use lie_stats::SketchOptions;
/// let options = SketchOptions { power_iterations: 3, ..SketchOptions::default() };
/// assert_eq!((options.oversampling, options.power_iterations), (10, 3));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SketchOptions {
    /// Columns of the sketch beyond the directions requested (default 10).
    pub oversampling: usize,
    /// Power iterations `q` (default 2): each one more pass over the
    /// samples, and the range error's exponent `1 / (2q + 1)`.
    pub power_iterations: usize,
    /// The seed of the Gaussian test matrix (the same seed, the same fit).
    pub seed: u64,
}

impl Default for SketchOptions {
    fn default() -> Self {
        SketchOptions {
            oversampling: 10,
            power_iterations: 2,
            seed: 0x5EED_0F5C_E7C4,
        }
    }
}

/// SplitMix64's output function (Steele, Lea & Flood 2014) of `z`: a
/// bijection of `u64` that mixes every bit into every other.
fn splitmix64(z: u64) -> u64 {
    let mut z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Entry `(i, j)` of the test matrix `Omega` (`n x l`), a standard normal
/// number made from `(seed, i, j)` alone, so that every pass and every
/// partition of the samples regenerates the same row `i`: the row's key is
/// `r = splitmix64(seed ^ splitmix64(i))`, its entry `j` takes the uniforms
/// `u1 = (top53(splitmix64(r + 2j)) + 1/2) 2^-53` (in `(0, 1)`) and
/// `u2 = top53(splitmix64(r + 2j + 1)) 2^-53`, and Box-Muller makes
/// `sqrt(-2 ln u1) cos(2 pi u2)`.
pub(crate) fn gaussian(seed: u64, i: usize, j: usize) -> f64 {
    let row = splitmix64(seed ^ splitmix64(i as u64));
    let a = splitmix64(row.wrapping_add(2 * j as u64));
    let b = splitmix64(row.wrapping_add(2 * j as u64 + 1));
    let unit = 1.0 / (1u64 << 53) as f64;
    let u1 = ((a >> 11) as f64 + 0.5) * unit;
    let u2 = (b >> 11) as f64 * unit;
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// What one range-finding pass sums over its samples: `Y = sum_i x_i z_i^T`
/// (`d x l`), with `x_i` sample `i`'s whitened tangent over `sqrt(n)` and
/// `z_i` row `i` of `Omega` (first pass) or `Q^T x_i` (power iterations),
/// and `sum_i |x_i|^2`. The sums of disjoint ranges merge by addition.
pub(crate) struct PassSums {
    /// `sum_i x_i z_i^T`.
    pub(crate) product: Mat<f64>,
    /// `sum_i |x_i|^2`.
    pub(crate) squares: f64,
}

impl PassSums {
    /// The sums of no samples.
    pub(crate) fn zeros(rows: usize, width: usize) -> Self {
        PassSums {
            product: Mat::zeros(rows, width),
            squares: 0.0,
        }
    }

    /// Adds another range's sums in.
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn merge(&mut self, other: &PassSums) {
        for j in 0..self.product.ncols() {
            let sum = self.product.col_as_slice_mut(j);
            for (s, o) in sum.iter_mut().zip(other.product.col_as_slice(j)) {
                *s += o;
            }
        }
        self.squares += other.squares;
    }
}

/// The per-sample terms of the sketch's passes: the whitened tangents
/// `x_i = W log(mu^-1 p_i) / sqrt(n)` and the products with them.
pub(crate) struct Sketcher<'a, L> {
    /// The relative logs about the mean.
    pub(crate) logs: &'a L,
    /// The metric's whitening factor of each coordinate.
    pub(crate) scale: &'a [f64],
    /// The sample count `n`.
    pub(crate) count: usize,
    /// The sketch's columns `l`.
    pub(crate) width: usize,
    /// `Omega`'s seed.
    pub(crate) seed: u64,
}

impl<L> Sketcher<'_, L> {
    /// The whitened columns `x_i` of a chunk written into `x` (`d x m`,
    /// column-major, made in parallel; the buffer is kept from batch to
    /// batch, so that its pages are not mapped anew for each), with their
    /// squared norms.
    fn columns<G: LieGroupExt + Factored>(&self, chunk: &[G], x: &mut Vec<f64>) -> Vec<f64>
    where
        L: RelativeLogs<G>,
    {
        let d = self.scale.len();
        let root_n = (self.count as f64).sqrt();
        x.resize(d * chunk.len(), 0.0);
        let jobs: Vec<(&G, &mut [f64])> = chunk.iter().zip(x.chunks_mut(d.max(1))).collect();
        split::map(jobs, |(sample, column)| {
            self.logs.write(sample, column);
            for (c, s) in column.iter_mut().zip(self.scale) {
                *c = s * *c / root_n;
            }
            column.iter().map(|c| c * c).sum::<f64>()
        })
    }

    /// Adds the terms of the samples `first..first + chunk.len()` to
    /// `sums`: `x_i z_i^T` with `z_i` row `i` of `Omega` (no `basis`) or
    /// `Q^T x_i`, and `|x_i|^2`, and returns the rows `z_i` (`m x l`); `x`
    /// is the buffer of the chunk's tangents. The squares are added in
    /// sample order, and the first sample whose square makes the sum
    /// overflow is named.
    pub(crate) fn accumulate<G: LieGroupExt + Factored>(
        &self,
        sums: &mut PassSums,
        (first, chunk): (usize, &[G]),
        basis: Option<MatRef<'_, f64>>,
        x: &mut Vec<f64>,
    ) -> Result<Mat<f64>, StatsError<G>>
    where
        L: RelativeLogs<G>,
    {
        let z = self.coordinates(first, chunk, basis, &mut sums.squares, x)?;
        let x = MatRef::from_column_major_slice(x, self.scale.len(), chunk.len());
        split::add_times(sums.product.as_mut(), x, z.as_ref());
        Ok(z)
    }

    /// The chunk's whitened columns (into `x`) and rows `z_i` (as
    /// [`Sketcher::accumulate`]), the squares added to `squares` in order.
    fn coordinates<G: LieGroupExt + Factored>(
        &self,
        first: usize,
        chunk: &[G],
        basis: Option<MatRef<'_, f64>>,
        squares: &mut f64,
        x: &mut Vec<f64>,
    ) -> Result<Mat<f64>, StatsError<G>>
    where
        L: RelativeLogs<G>,
    {
        let norms = self.columns(chunk, x);
        add_squares(squares, first, &norms)?;
        let columns = MatRef::from_column_major_slice(x, self.scale.len(), chunk.len());
        let z = match basis {
            None => Mat::from_fn(chunk.len(), self.width, |r, j| {
                gaussian(self.seed, first + r, j)
            }),
            Some(q) => split::transpose_times(columns, q),
        };
        Ok(z)
    }

    /// The final pass's rows `z_i = Q^T x_i` of a chunk, written into
    /// `rows` (the chunk's rows of `B^T`), the squares added to `squares`;
    /// `x` is the buffer of the chunk's tangents.
    pub(crate) fn project<G: LieGroupExt + Factored>(
        &self,
        mut rows: MatMut<'_, f64>,
        (first, chunk): (usize, &[G]),
        basis: MatRef<'_, f64>,
        squares: &mut f64,
        x: &mut Vec<f64>,
    ) -> Result<(), StatsError<G>>
    where
        L: RelativeLogs<G>,
    {
        let z = self.coordinates(first, chunk, Some(basis), squares, x)?;
        rows.copy_from(&z);
        Ok(())
    }
}

/// Adds the squared norms of samples `first..` to `total` in order; the
/// first sample that makes it overflow is named.
fn add_squares<G: std::fmt::Debug>(
    total: &mut f64,
    first: usize,
    norms: &[f64],
) -> Result<(), StatsError<G>> {
    for (k, s) in norms.iter().enumerate() {
        *total += s;
        if !total.is_finite() {
            return Err(StatsError::InvalidInput(format!(
                "sample {} is too far from the mean: its squared tangent overflows",
                first + k
            )));
        }
    }
    Ok(())
}

/// The sketched decomposition: the variances (decreasing, `l` of them), the
/// whitened unit directions `Q U` (`d x l`, sign-fixed: largest-magnitude
/// coordinate positive), each sample's coefficients (`n x l`, `sqrt(n) B^T U`
/// signed as the directions) and the exact total variance.
pub(crate) struct Sketched {
    pub(crate) values: Vec<f64>,
    pub(crate) directions: Mat<f64>,
    pub(crate) coefficients: Mat<f64>,
    pub(crate) total: f64,
}

/// The range finder over the samples: `Q = orth(X Omega)`, then
/// `power_iterations` times `Q = orth(X X^T Q)`, then `B^T = X^T Q`, one
/// pass each, and the eigen-decomposition of `B B^T`.
pub(crate) fn sketch<G, L, E>(
    samples: &mut Samples<'_, G, E>,
    sketcher: &Sketcher<'_, L>,
    power_iterations: usize,
) -> Result<Sketched, E>
where
    G: LieGroupExt + Factored,
    L: RelativeLogs<G>,
    E: From<StatsError<G>>,
{
    let (d, l, n) = (sketcher.scale.len(), sketcher.width, sketcher.count);
    let mut basis: Option<Mat<f64>> = None;
    let mut x = Vec::new();
    for _ in 0..=power_iterations {
        let mut sums = PassSums::zeros(d, l);
        samples.visit(false, d, |first, chunk| {
            let q = basis.as_ref().map(Mat::as_ref);
            sketcher.accumulate(&mut sums, (first, chunk), q, &mut x)?;
            Ok(())
        })?;
        drop(basis.take());
        basis = Some(orthonormal(sums.product));
    }
    let q = basis.unwrap_or_else(|| Mat::zeros(d, l));
    let mut bt = Mat::<f64>::zeros(n, l);
    let mut total = 0.0;
    samples.visit(false, d, |first, chunk| {
        let rows = bt.as_mut().subrows_mut(first, chunk.len());
        sketcher.project(rows, (first, chunk), q.as_ref(), &mut total, &mut x)?;
        Ok(())
    })?;
    Ok(decompose(q, bt, total)?)
}

/// `Q` of the thin QR factorization of `y` (`d x l`, `d >= l`), by
/// Householder reflections (orthonormal to rounding even where `y` is
/// rank-deficient: a population of rank below `l`), factored in place on
/// this thread: faer's parallel factorization of a tall, thin matrix spent
/// most of its time at barriers (0.7 s for `160,536 x 60` on 2 busy cores).
fn orthonormal(mut y: Mat<f64>) -> Mat<f64> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::householder;
    use faer::linalg::qr::no_pivoting::factor;
    let (m, n) = y.shape();
    let size = m.min(n);
    let block = factor::recommended_block_size::<f64>(m, n);
    let mut coefficients = Mat::<f64>::zeros(block, size);
    let scratch = factor::qr_in_place_scratch::<f64>(m, n, block, Par::Seq, Default::default());
    factor::qr_in_place(
        y.as_mut(),
        coefficients.as_mut(),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(scratch)),
        Default::default(),
    );
    // The Householder basis: unit lower trapezoidal (as faer's own `Qr`).
    for j in 0..size {
        let column = y.col_as_slice_mut(j);
        column[..j].fill(0.0);
        column[j] = 1.0;
    }
    let mut q = Mat::<f64>::identity(m, size);
    let scratch = householder::apply_block_householder_sequence_on_the_left_in_place_scratch::<f64>(
        m, block, size,
    );
    householder::apply_block_householder_sequence_on_the_left_in_place_with_conj(
        y.as_ref(),
        coefficients.as_ref(),
        faer::Conj::No,
        q.as_mut(),
        Par::Seq,
        MemStack::new(&mut MemBuffer::new(scratch)),
    );
    q
}

/// The variances and directions of `X X^T ~ Q B B^T Q^T` from `Q` and
/// `B^T`, and the samples' coefficients.
fn decompose<G: std::fmt::Debug>(
    q: Mat<f64>,
    bt: Mat<f64>,
    total: f64,
) -> Result<Sketched, StatsError<G>> {
    let (d, l, n) = (q.nrows(), q.ncols(), bt.nrows());
    let small = split::transpose_times(bt.as_ref(), bt.as_ref());
    let eigen = small
        .self_adjoint_eigen(faer::Side::Lower)
        .map_err(|_| StatsError::Eigendecomposition)?;
    let (s, u) = (eigen.S().column_vector(), eigen.U());
    // faer sorts increasing: reverse into decreasing order.
    let values = (0..l).rev().map(|k| s[k].max(0.0)).collect();
    let u = Mat::from_fn(l, l, |i, k| u[(i, l - 1 - k)]);
    let mut directions = Mat::<f64>::zeros(d, l);
    split::times_into(directions.as_mut(), q.as_ref(), u.as_ref());
    drop(q);
    let mut coefficients = Mat::<f64>::zeros(n, l);
    split::times_into(coefficients.as_mut(), bt.as_ref(), u.as_ref());
    let root_n = (n as f64).sqrt();
    for k in 0..l {
        let largest = directions.col_as_slice(k).iter().fold(0.0f64, |best, &c| {
            if c.abs() > best.abs() * (1.0 + 1e-12) {
                c
            } else {
                best
            }
        });
        let sign = if largest < 0.0 { -1.0 } else { 1.0 };
        for c in directions.col_as_slice_mut(k) {
            *c *= sign;
        }
        for c in coefficients.col_as_slice_mut(k) {
            *c *= sign * root_n;
        }
    }
    Ok(Sketched {
        values,
        directions,
        coefficients,
        total,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Omega's entries are standard normal: over 200,000 of them the mean
    /// and the variance are within 5 standard errors of 0 and 1 (the
    /// variance's standard error is `sqrt(2 / N)`).
    #[test]
    fn omega_is_standard_normal_and_regenerated_alike() {
        let count = 200_000;
        let values: Vec<f64> = (0..count).map(|t| gaussian(7, t / 40, t % 40)).collect();
        let mean = values.iter().sum::<f64>() / count as f64;
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / count as f64;
        let n = count as f64;
        assert!(mean.abs() < 5.0 / n.sqrt(), "{mean}");
        assert!(
            (variance - 1.0).abs() < 5.0 * (2.0 / n).sqrt(),
            "{variance}"
        );
        assert_eq!(gaussian(7, 12, 3), gaussian(7, 12, 3));
        assert_ne!(gaussian(7, 12, 3), gaussian(8, 12, 3));
        assert_ne!(gaussian(7, 12, 3), gaussian(7, 13, 3));
    }

    /// Partial sums of two ranges merged equal the sums over both: the
    /// same terms, added in another order, so within `n eps` of the sum of
    /// the terms' magnitudes.
    #[test]
    fn pass_sums_merge() {
        use lie_groups::Rn;
        use nalgebra::DVector;
        let samples: Vec<Rn> = (0..100)
            .map(|i| {
                Rn::new(DVector::from_fn(9, |j, _| {
                    ((i * 7 + j * 3) % 11) as f64 - 5.0
                }))
            })
            .collect();
        let logs =
            crate::Kernels::<Rn>::relative_logs(&crate::ScalarKernels, &Rn::new(DVector::zeros(9)));
        let scale = vec![1.0; 9];
        let sketcher = Sketcher {
            logs: &logs,
            scale: &scale,
            count: 100,
            width: 4,
            seed: 3,
        };
        let sum_of = |ranges: &[std::ops::Range<usize>]| {
            let mut total = PassSums::zeros(9, 4);
            for range in ranges {
                let mut part = PassSums::zeros(9, 4);
                let chunk = (range.start, &samples[range.clone()]);
                sketcher
                    .accumulate(&mut part, chunk, None, &mut Vec::new())
                    .unwrap();
                total.merge(&part);
            }
            total
        };
        let whole = sum_of(&[0..64, 64..100]);
        let split = sum_of(&[0..30, 30..31, 31..100]);
        // |x_ij| <= 0.5, |omega| < 6: the terms' magnitudes sum to below 300.
        let bound = 100.0 * f64::EPSILON * 300.0;
        for j in 0..4 {
            for i in 0..9 {
                let (a, b) = (whole.product[(i, j)], split.product[(i, j)]);
                assert!((a - b).abs() <= bound, "{a} {b}");
            }
        }
        assert!((whole.squares - split.squares).abs() <= 100.0 * f64::EPSILON * whole.squares);
    }
}
