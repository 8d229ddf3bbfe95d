//! Principal geodesic analysis by a randomized range finder with a fixed
//! sketch (Halko, Martinsson & Tropp 2011, Algorithms 4.3 and 4.4): the
//! fit of [`Pga::fit`](crate::Pga::fit) on [`PgaRoute::Sketched`](crate::PgaRoute::Sketched),
//! whose memory grows with the dimension times the sketch's width, never
//! with the dimension times the sample count (`docs/math.md` section 14a).
//!
//! Every pass over the samples is a sum over samples of a per-sample term
//! ([`SketchSums`]): partial sums of disjoint ranges of samples merge by
//! addition, so that partitions of the samples can be summed apart
//! ([`RangeFinder`]).

use crate::bytes::{DecodeError, Reader, Writer};
use crate::kernels::{Kernels, RelativeLogs};
use crate::mean::check_given;
use crate::samples::{check_batch, check_covered};
use crate::split;
use crate::whiten::{Whitener, add_squares, whitening_scale};
use crate::{ComponentCount, Pga, PgaOptions, ScalarKernels, StatsError};
use faer::{Mat, MatMut, MatRef, Par};
use lie_groups::{Factored, LieGroupExt};

/// The options of the sketched fit
/// [`Pga::fit`](crate::Pga::fit) on [`PgaRoute::Sketched`](crate::PgaRoute::Sketched):
/// with `k` directions requested, the sketch has `l = k + oversampling`
/// columns (at most the sample count and the dimension), and the samples
/// are read `power_iterations + 2` times.
///
/// # Example
///
/// ```
/// use lie_stats::SketchOptions;
/// let options = SketchOptions { power_iterations: 3, ..SketchOptions::default() };
/// assert_eq!((options.oversampling, options.power_iterations), (30, 3));
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SketchOptions {
    /// Columns of the sketch beyond the directions requested (default 30:
    /// with 10, the last fifth of 50 requested variances of a `1 / j^2`
    /// spectrum came out up to 6.6 % low; with 30, within 0.6 %).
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
            oversampling: 30,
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

/// The per-sample terms of the sketch's passes: the whitened tangents
/// `x_i = W log(mu^-1 p_i) / sqrt(n)` and the products with them.
pub(crate) struct Sketcher<'a, L> {
    /// The whitened tangents' maker.
    pub(crate) whitener: Whitener<'a, L>,
    /// The sketch's columns `l`.
    pub(crate) width: usize,
    /// `Omega`'s seed.
    pub(crate) seed: u64,
}

impl<L> Sketcher<'_, L> {
    /// Adds the terms of the samples `first..first + chunk.len()` to
    /// the sums `(Y, squares)`: `x_i z_i^T` with `z_i` row `i` of `Omega` (no `basis`) or
    /// `Q^T x_i`, and `|x_i|^2`, and returns the rows `z_i` (`m x l`); `x`
    /// is the buffer of the chunk's tangents. The squares are added in
    /// sample order, and the first sample whose square makes the sum
    /// overflow is named.
    pub(crate) fn accumulate<G: LieGroupExt + Factored>(
        &self,
        (product, squares): (MatMut<'_, f64>, &mut f64),
        (first, chunk): (usize, &[G]),
        basis: Option<MatRef<'_, f64>>,
        x: &mut Vec<f64>,
    ) -> Result<Mat<f64>, StatsError<G>>
    where
        L: RelativeLogs<G>,
    {
        let z = self.coordinates(first, chunk, basis, squares, x)?;
        let x = MatRef::from_column_major_slice(x, self.whitener.scale.len(), chunk.len());
        split::add_times(product, x, z.as_ref());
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
        let norms = self.whitener.columns(chunk, x);
        add_squares(squares, first, &norms)?;
        let columns = MatRef::from_column_major_slice(x, self.whitener.scale.len(), chunk.len());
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
    // Rounding can leave a zero eigenvalue slightly negative; a NaN (which
    // finite samples cannot give) is refused rather than clamped away.
    if (0..l).any(|k| !s[k].is_finite()) {
        return Err(StatsError::Eigendecomposition);
    }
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

/// One pass's sums over a range of samples (see [`RangeFinder`]): for the
/// range-finding passes `Y = sum_i x_i z_i^T` (`d x l`) with `z_i` row `i`
/// of `Omega` (first pass) or `Q^T x_i` (power iterations); for the final
/// pass the rows `z_i = Q^T x_i` of `B^T`; in every pass `sum_i |x_i|^2`.
/// The sums of disjoint ranges of samples [`SketchSums::merge`] into the
/// sums over their union.
///
/// # Example
///
/// ```
/// use lie_groups::Rn;
/// use lie_stats::{ComponentCount, PgaOptions, RangeFinder, SketchOptions};
/// use nalgebra::DVector;
/// let samples: Vec<Rn> = (0..10).map(|i| Rn::new(DVector::from_fn(4, |j, _| (i * j % 3) as f64))).collect();
/// let options = PgaOptions { components: ComponentCount::Count(1), mean: Some(Rn::new(DVector::zeros(4))), ..PgaOptions::default() };
/// let mut finder = RangeFinder::new(10, &options, &SketchOptions::default())?;
/// let mut sums = finder.sums();
/// finder.add(&mut sums, 0, &samples[..4])?;
/// let mut rest = finder.sums();
/// finder.add(&mut rest, 4, &samples[4..])?;
/// sums.merge(rest);
/// assert_eq!(sums.samples(), 10);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct SketchSums {
    /// The fit's sample count, dimension, width and seed: sums of another
    /// fit are refused, never added.
    fit: (usize, usize, usize, u64),
    pass: usize,
    /// The ranges of samples summed, `(first, len)`: each sample must be
    /// summed once per pass.
    covered: Vec<(usize, usize)>,
    /// Why a merge was refused (reported by `end_pass` or `finish`).
    refused: Option<String>,
    product: Mat<f64>,
    rows: Vec<(usize, Mat<f64>)>,
    squares: f64,
    samples: usize,
}

impl SketchSums {
    /// How many samples these sums are over.
    ///
    /// # Example
    ///
    /// See [`SketchSums`].
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// Adds the sums of another, disjoint range of samples of the same pass.
    /// Sums of another pass or another fit are not added: the refusal is
    /// kept and reported as an error by [`RangeFinder::end_pass`] or
    /// [`RangeFinder::finish`] (as are ranges summed twice or missed), so a
    /// stale partial result is an error there, never a wrong fit.
    ///
    /// # Panics
    /// Never.
    ///
    /// # Example
    ///
    /// See [`SketchSums`].
    pub fn merge(&mut self, other: SketchSums) {
        if self.refused.is_none() {
            self.refused = other.refused;
        }
        if (self.fit, self.pass) != (other.fit, other.pass)
            || self.product.shape() != other.product.shape()
        {
            self.refused.get_or_insert_with(|| {
                format!(
                    "sums of pass {} of a fit of {:?} (samples, dimension, width, seed) merged into sums of pass {} of {:?}",
                    other.pass, other.fit, self.pass, self.fit
                )
            });
            return;
        }
        self.covered.extend(other.covered);
        for j in 0..self.product.ncols() {
            let sum = self.product.col_as_slice_mut(j);
            for (s, o) in sum.iter_mut().zip(other.product.col_as_slice(j)) {
                *s += o;
            }
        }
        self.rows.extend(other.rows);
        self.squares += other.squares;
        self.samples += other.samples;
    }

    /// The sums as bytes (little-endian, tagged and versioned), for a
    /// partition's sums shipped to the process that merges them;
    /// [`SketchSums::from_bytes`] reads them back bit for bit.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::Rn;
    /// use lie_stats::{ComponentCount, PgaOptions, RangeFinder, SketchOptions, SketchSums};
    /// use nalgebra::DVector;
    /// let samples: Vec<Rn> = (0..6).map(|i| Rn::new(DVector::from_fn(3, |j, _| (i + j * i) as f64))).collect();
    /// let options = PgaOptions { components: ComponentCount::Count(1), mean: Some(Rn::new(DVector::zeros(3))), ..PgaOptions::default() };
    /// let mut finder = RangeFinder::new(6, &options, &SketchOptions::default())?;
    /// let mut sums = finder.sums();
    /// finder.add(&mut sums, 2, &samples[2..])?;
    /// let bytes = sums.to_bytes();
    /// assert_eq!(SketchSums::from_bytes(&bytes)?.to_bytes(), bytes);
    /// assert!(SketchSums::from_bytes(&bytes[..bytes.len() - 1]).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new(SUMS_TAG);
        let (count, dim, width, seed) = self.fit;
        w.usize(count);
        w.usize(dim);
        w.usize(width);
        w.u64(seed);
        w.usize(self.pass);
        w.ranges(&self.covered);
        w.optional_text(self.refused.as_deref());
        w.matrix(&self.product);
        w.usize(self.rows.len());
        for (first, rows) in &self.rows {
            w.usize(*first);
            w.matrix(rows);
        }
        w.f64s(&[self.squares]);
        w.usize(self.samples);
        w.0
    }

    /// The sums of [`SketchSums::to_bytes`], checked: the shapes those of
    /// the fit the sums are of (`d x l` products, `l` columns of rows), the
    /// ranges within its sample count and their lengths the sample count.
    ///
    /// # Errors
    /// [`DecodeError`] naming the field for bytes that are truncated, of
    /// another record or version, inconsistent, non-finite, or longer than
    /// the record: never a panic.
    ///
    /// # Example
    ///
    /// See [`SketchSums::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(bytes, SUMS_TAG, "sketch sums")?;
        let count = r.usize("sample count")?;
        let dim = r.usize("dimension")?;
        let width = r.usize("width")?;
        let seed = r.u64()?;
        let pass = r.usize("pass")?;
        let covered = r.ranges(count)?;
        let refused = r.optional_text("refusal")?;
        let product = r.matrix("product")?;
        if product.shape() != (dim, width) && product.shape() != (0, 0) {
            return Err(r.invalid(format!(
                "a {:?} product in sums of width {width} and dimension {dim}",
                product.shape()
            )));
        }
        let parts = r.usize("row block count")?;
        let rows = (0..parts.min(covered.len()))
            .map(|_| {
                let first = r.usize("row block start")?;
                let rows = r.matrix("rows")?;
                if rows.ncols() != width || first.saturating_add(rows.nrows()) > count {
                    return Err(r.invalid(format!(
                        "rows {first}..+{} of width {} in sums of {count} samples of width {width}",
                        rows.nrows(),
                        rows.ncols()
                    )));
                }
                Ok((first, rows))
            })
            .collect::<Result<Vec<_>, DecodeError>>()?;
        if rows.len() != parts {
            return Err(r.invalid(format!("{parts} row blocks for {} ranges", covered.len())));
        }
        let squares = r.f64s(1, "sum of squares")?[0];
        let samples = r.usize("samples")?;
        if covered.iter().map(|c| c.1).sum::<usize>() != samples {
            return Err(r.invalid(format!("{samples} samples in ranges of another total")));
        }
        r.end()?;
        Ok(SketchSums {
            fit: (count, dim, width, seed),
            pass,
            covered,
            refused,
            product,
            rows,
            squares,
            samples,
        })
    }
}

/// The tag of [`SketchSums`]' bytes.
const SUMS_TAG: &[u8; 4] = b"LSSK";

/// The tag of [`PassState`]'s bytes.
const STATE_TAG: &[u8; 4] = b"LSPS";

/// What a [`RangeFinder`] has reached between passes beyond its options
/// and mean: the pass under way and the basis `Q` (`d x l`) of the passes
/// after the first. A process that sums a partition of the samples builds
/// the fit at this pass with [`RangeFinder::at_pass`].
///
/// # Example
///
/// ```
/// use lie_groups::Rn;
/// use lie_stats::{ComponentCount, PassState, PgaOptions, RangeFinder, SketchOptions};
/// use nalgebra::DVector;
/// let samples: Vec<Rn> = (0..8).map(|i| Rn::new(DVector::from_fn(5, |j, _| ((i * j) % 4) as f64))).collect();
/// let options = PgaOptions { components: ComponentCount::Count(2), mean: Some(Rn::new(DVector::zeros(5))), ..PgaOptions::default() };
/// let sketch = SketchOptions::default();
/// let mut finder = RangeFinder::new(8, &options, &sketch)?;
/// let mut sums = finder.sums();
/// finder.add(&mut sums, 0, &samples)?;
/// finder.end_pass(sums)?;
/// // Another process: the same fit at the same pass, from the state's bytes.
/// let state = PassState::from_bytes(&finder.pass_state().to_bytes())?;
/// assert_eq!(state.pass(), 1);
/// let mut worker = RangeFinder::at_pass(8, &options, &sketch, state)?;
/// let (mut mine, mut theirs) = (finder.sums(), worker.sums());
/// finder.add(&mut mine, 0, &samples)?;
/// worker.add(&mut theirs, 0, &samples)?;
/// assert_eq!(mine.to_bytes(), theirs.to_bytes());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct PassState {
    pass: usize,
    basis: Option<Mat<f64>>,
}

impl PassState {
    /// The pass under way (0 is the first).
    ///
    /// # Example
    ///
    /// See [`PassState`].
    pub fn pass(&self) -> usize {
        self.pass
    }

    /// The state as bytes (tagged, versioned, little-endian; the basis
    /// column by column): [`PassState::from_bytes`] reads them back bit for
    /// bit.
    ///
    /// # Example
    ///
    /// See [`PassState`].
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer::new(STATE_TAG);
        w.usize(self.pass);
        match &self.basis {
            None => w.u64(0),
            Some(q) => {
                w.u64(1);
                w.matrix(q);
            }
        }
        w.0
    }

    /// The state of [`PassState::to_bytes`] (its shapes are checked
    /// against the fit by [`RangeFinder::at_pass`]).
    ///
    /// # Errors
    /// [`DecodeError`] for bytes that are truncated, of another record or
    /// version, non-finite, or longer than the record: never a panic.
    ///
    /// # Example
    ///
    /// See [`PassState`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(bytes, STATE_TAG, "sketch pass state")?;
        let pass = r.usize("pass")?;
        let basis = match r.u64()? {
            0 => None,
            1 => Some(r.matrix("basis")?),
            other => return Err(r.invalid(format!("basis flag {other}"))),
        };
        r.end()?;
        Ok(PassState { pass, basis })
    }
}

/// The sketched fit of [`Pga::fit`] on [`PgaRoute::Sketched`](crate::PgaRoute::Sketched) pass by pass, for
/// a caller that sums each pass over partitions of the samples apart (in
/// other processes, say) and merges the partial sums: [`RangeFinder::sums`]
/// and [`RangeFinder::add`] make a partition's [`SketchSums`],
/// [`SketchSums::merge`] adds them, [`RangeFinder::end_pass`] takes the
/// merged sums of a range-finding pass (`power_iterations + 1` of them),
/// and [`RangeFinder::finish`] those of the final pass. The result is
/// the sketched route's up to the rounding of the order in which
/// the partial sums were added (`docs/math.md` section 14a).
///
/// # Example
///
/// ```
/// use lie_groups::Rn;
/// use lie_stats::{ComponentCount, Pga, PgaOptions, PgaRoute, RangeFinder, Samples, SketchOptions, StatsError};
/// use nalgebra::DVector;
///
/// let sample = |i: usize| Rn::new(DVector::from_fn(40, |j, _| ((i * 7 + j * j) % 13) as f64));
/// let samples: Vec<Rn> = (0..100).map(sample).collect();
/// let options = PgaOptions {
///     components: ComponentCount::Count(3),
///     mean: Some(Rn::new(DVector::from_element(40, 6.0))),
///     ..PgaOptions::default()
/// };
/// let sketch = SketchOptions::default();
/// let mut finder = RangeFinder::new(100, &options, &sketch)?;
/// // Each pass summed over two partitions, merged.
/// let sums = |finder: &mut RangeFinder<Rn>| -> Result<_, StatsError<Rn>> {
///     let (mut left, mut right) = (finder.sums(), finder.sums());
///     finder.add(&mut right, 30, &samples[30..])?;
///     finder.add(&mut left, 0, &samples[..30])?;
///     left.merge(right);
///     Ok(left)
/// };
/// while !finder.is_final_pass() {
///     let merged = sums(&mut finder)?;
///     finder.end_pass(merged)?;
/// }
/// let merged = sums(&mut finder)?;
/// let (pga, coefficients) = finder.finish(merged)?;
/// let mut produce = |range: std::ops::Range<usize>| Ok::<_, StatsError<Rn>>(samples[range].to_vec());
/// let sketched = PgaOptions { route: PgaRoute::Sketched(sketch), ..options.clone() };
/// let whole = Pga::fit(Samples::Batches { count: 100, produce: &mut produce }, &sketched)?.pga;
/// for (a, b) in pga.eigenvalues().iter().zip(whole.eigenvalues()) {
///     assert!((a - b).abs() <= 1e-12 * b);
/// }
/// assert_eq!(coefficients.len(), 100);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct RangeFinder<G: LieGroupExt + Factored, K: Kernels<G> = ScalarKernels> {
    options: PgaOptions<G, K>,
    mean: G,
    scale: Vec<f64>,
    logs: K::RelativeLogs,
    count: usize,
    width: usize,
    seed: u64,
    passes: usize,
    pass: usize,
    basis: Option<Mat<f64>>,
    buffer: Vec<f64>,
}

impl<G: LieGroupExt + Factored, K: Kernels<G>> RangeFinder<G, K> {
    /// A sketched fit of `count` samples about `options.mean` (see
    /// [`Pga::fit`] on [`PgaRoute::Sketched`](crate::PgaRoute::Sketched)), before its first pass.
    ///
    /// # Errors
    /// [`StatsError::TooFewSamples`] below two samples;
    /// [`StatsError::InvalidOption`] when `options.mean` is `None` or not
    /// valid, or `options.components` is not a count of at least one;
    /// [`StatsError::TooManyComponents`] beyond `min(count, dimension)`.
    ///
    /// # Example
    ///
    /// See [`RangeFinder`].
    pub fn new(
        count: usize,
        options: &PgaOptions<G, K>,
        sketch: &SketchOptions,
    ) -> Result<Self, StatsError<G>> {
        if count < 2 {
            return Err(StatsError::TooFewSamples {
                needed: 2,
                found: count,
            });
        }
        let Some(mean) = options.mean.clone() else {
            return Err(StatsError::InvalidOption(
                "a fit of produced samples needs the mean given (options.mean)".to_string(),
            ));
        };
        check_given(&mean, mean.dim(), "mean")?;
        let k = match options.components {
            ComponentCount::Count(k) if k >= 1 => k,
            other => {
                return Err(StatsError::InvalidOption(format!(
                    "a sketched fit needs a count of at least one component, not {other:?}"
                )));
            }
        };
        let available = count.min(mean.dim());
        if k > available {
            return Err(StatsError::TooManyComponents {
                requested: k,
                available,
            });
        }
        Ok(RangeFinder {
            scale: whitening_scale(&options.metric, &mean),
            logs: options.kernels.relative_logs(&mean),
            options: options.clone(),
            mean,
            count,
            width: k.saturating_add(sketch.oversampling).min(available),
            seed: sketch.seed,
            passes: sketch.power_iterations.saturating_add(2),
            pass: 0,
            basis: None,
            buffer: Vec::new(),
        })
    }

    /// The fit of [`RangeFinder::new`] at the pass and basis of `state`
    /// (another process's [`RangeFinder::pass_state`] of the same fit):
    /// its sums of a partition are those the other would make, bit for bit.
    ///
    /// # Errors
    /// As [`RangeFinder::new`]; [`StatsError::InvalidInput`] when the
    /// state's pass is beyond the fit's passes, or its basis is missing
    /// (after the first pass), present (at the first) or not `d x l`.
    ///
    /// # Example
    ///
    /// See [`PassState`].
    pub fn at_pass(
        count: usize,
        options: &PgaOptions<G, K>,
        sketch: &SketchOptions,
        state: PassState,
    ) -> Result<Self, StatsError<G>> {
        let mut finder = Self::new(count, options, sketch)?;
        let expected = (finder.scale.len(), finder.width);
        let fits = match &state.basis {
            None => state.pass == 0,
            Some(q) => state.pass > 0 && q.shape() == expected,
        };
        if state.pass >= finder.passes || !fits {
            return Err(StatsError::InvalidInput(format!(
                "a state at pass {} with a basis of shape {:?}, for a fit of {} passes with a {expected:?} basis after the first",
                state.pass,
                state.basis.as_ref().map(Mat::shape),
                finder.passes
            )));
        }
        finder.pass = state.pass;
        finder.basis = state.basis;
        Ok(finder)
    }

    /// The pass under way and the basis, for [`RangeFinder::at_pass`] in
    /// another process (a copy of the basis, `d x l` numbers).
    ///
    /// # Example
    ///
    /// See [`PassState`].
    pub fn pass_state(&self) -> PassState {
        PassState {
            pass: self.pass,
            basis: self.basis.clone(),
        }
    }

    /// Whether the pass under way is the final one (`B = Q^T X`), whose
    /// merged sums go to [`RangeFinder::finish`] rather than
    /// [`RangeFinder::end_pass`].
    ///
    /// # Example
    ///
    /// See [`RangeFinder`].
    pub fn is_final_pass(&self) -> bool {
        self.pass + 1 == self.passes
    }

    /// The sums of no samples, for the pass under way.
    ///
    /// # Example
    ///
    /// See [`SketchSums`].
    pub fn sums(&self) -> SketchSums {
        let (d, l) = self.product_shape();
        SketchSums {
            fit: self.fingerprint(),
            pass: self.pass,
            covered: Vec::new(),
            refused: None,
            product: Mat::zeros(d, l),
            rows: Vec::new(),
            squares: 0.0,
            samples: 0,
        }
    }

    /// Adds the terms of the pass under way of the samples
    /// `first..first + samples.len()` to `sums`.
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] when the range is beyond the count or
    /// `sums` are of another pass, or a sample's squared tangent overflows;
    /// [`StatsError::InvalidSample`] and [`StatsError::DimensionMismatch`]
    /// naming the sample by its index in the whole.
    ///
    /// # Example
    ///
    /// See [`SketchSums`].
    pub fn add(
        &mut self,
        sums: &mut SketchSums,
        first: usize,
        samples: &[G],
    ) -> Result<(), StatsError<G>> {
        if first.saturating_add(samples.len()) > self.count
            || sums.pass != self.pass
            || sums.fit != self.fingerprint()
            || sums.product.shape() != self.product_shape()
        {
            return Err(StatsError::InvalidInput(format!(
                "samples {first}..{} of {} (pass {} of sums of pass {})",
                first + samples.len(),
                self.count,
                self.pass,
                sums.pass
            )));
        }
        if samples.is_empty() {
            return Ok(());
        }
        check_batch(samples, first..first + samples.len(), self.scale.len())?;
        self.add_checked(sums, first, samples)
    }

    /// [`RangeFinder::add`] of samples already checked.
    pub(crate) fn add_checked(
        &mut self,
        sums: &mut SketchSums,
        first: usize,
        samples: &[G],
    ) -> Result<(), StatsError<G>> {
        let sketcher = Sketcher {
            whitener: Whitener {
                logs: &self.logs,
                scale: &self.scale,
                count: self.count,
            },
            width: self.width,
            seed: self.seed,
        };
        let basis = self.basis.as_ref().map(Mat::as_ref);
        let chunk = (first, samples);
        if let (true, Some(q)) = (self.is_final_pass(), basis) {
            let mut rows = Mat::zeros(samples.len(), self.width);
            sketcher.project(rows.as_mut(), chunk, q, &mut sums.squares, &mut self.buffer)?;
            sums.rows.push((first, rows));
        } else {
            let sum = (sums.product.as_mut(), &mut sums.squares);
            sketcher.accumulate(sum, chunk, basis, &mut self.buffer)?;
        }
        sums.samples += samples.len();
        sums.covered.push((first, samples.len()));
        Ok(())
    }

    /// The shape of the product `Y` of the pass under way (none in the
    /// final pass).
    fn product_shape(&self) -> (usize, usize) {
        match self.is_final_pass() {
            true => (0, 0),
            false => (self.scale.len(), self.width),
        }
    }

    /// What identifies this fit's sums: its sample count, dimension, width
    /// and seed.
    fn fingerprint(&self) -> (usize, usize, usize, u64) {
        (self.count, self.scale.len(), self.width, self.seed)
    }

    /// Ends a range-finding pass with its merged sums: `Q = orth(Y)`.
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] when the sums are not over every sample
    /// once (by their count), are of another pass, or this is the final pass.
    ///
    /// # Example
    ///
    /// See [`RangeFinder`].
    pub fn end_pass(&mut self, sums: SketchSums) -> Result<(), StatsError<G>> {
        self.check_sums(&sums, false)?;
        self.buffer = Vec::new();
        drop(self.basis.take());
        self.basis = Some(orthonormal(sums.product));
        self.pass += 1;
        Ok(())
    }

    /// That `sums` are of the pass under way, over `count` samples, with a
    /// finite sum of squares, and that the pass is `last` or not.
    fn check_sums(&self, sums: &SketchSums, last: bool) -> Result<(), StatsError<G>> {
        let invalid = |m: String| Err(StatsError::InvalidInput(m));
        if self.is_final_pass() != last {
            return invalid(format!(
                "pass {} of {}: the final pass ends with `finish`, the others with `end_pass`",
                self.pass + 1,
                self.passes
            ));
        }
        if let Some(refused) = &sums.refused {
            return invalid(refused.clone());
        }
        if sums.fit != self.fingerprint()
            || sums.pass != self.pass
            || sums.samples != self.count
            || sums.product.shape() != self.product_shape()
        {
            return invalid(format!(
                "sums of pass {} over {} samples of a fit of {:?}, for pass {} over {} of {:?} (samples, dimension, width, seed)",
                sums.pass,
                sums.samples,
                sums.fit,
                self.pass,
                self.count,
                self.fingerprint()
            ));
        }
        if let Err(next) = check_covered(&sums.covered, self.count) {
            return invalid(format!(
                "the sums of pass {} miss or repeat samples from index {next}",
                self.pass + 1
            ));
        }
        if !sums.squares.is_finite() {
            return invalid("the samples' squared tangents overflow".to_string());
        }
        Ok(())
    }

    /// The fit from the final pass's merged sums: the analysis and every
    /// sample's coefficients (see [`Pga::fit`] on [`PgaRoute::Sketched`](crate::PgaRoute::Sketched)).
    ///
    /// # Errors
    /// [`StatsError::InvalidInput`] when the sums are not over every sample
    /// exactly once, are of another pass, or this is not the final pass;
    /// [`StatsError::TooManyComponents`] for more components than the
    /// sketch finds nonzero variances for; [`StatsError::Eigendecomposition`].
    ///
    /// # Example
    ///
    /// See [`RangeFinder`].
    #[allow(clippy::type_complexity)]
    pub fn finish(
        self,
        mut sums: SketchSums,
    ) -> Result<(Pga<G, K>, Vec<Vec<G::Scalar>>), StatsError<G>> {
        self.check_sums(&sums, true)?;
        sums.rows.sort_by_key(|(first, _)| *first);
        let mut bt = Mat::<f64>::zeros(self.count, self.width);
        let mut next = 0;
        for (first, rows) in &sums.rows {
            if *first != next || rows.ncols() != self.width || next + rows.nrows() > self.count {
                return Err(StatsError::InvalidInput(format!(
                    "the final sums miss or repeat samples from index {next}"
                )));
            }
            bt.as_mut().subrows_mut(next, rows.nrows()).copy_from(rows);
            next += rows.nrows();
        }
        drop(sums.rows);
        let q = self
            .basis
            .unwrap_or_else(|| Mat::zeros(self.scale.len(), self.width));
        let found = decompose(q, bt, sums.squares)?;
        Pga::from_sketched(&self.options, self.mean, &self.scale, found)
    }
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
}
