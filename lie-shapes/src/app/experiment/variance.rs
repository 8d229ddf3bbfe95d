//! The total variance of a population's deformation matrices, accumulated
//! one batch of meshes at a time (Welford's update), so no encoding of the
//! whole population is ever held for it.

use nalgebra::DVector;

/// `(1/n) sum_i |x_i - mean|^2` of vectors added in order.
///
/// # Example
///
/// ```
/// use lie_shapes::app::experiment::VarianceAccumulator;
/// let mut v = VarianceAccumulator::default();
/// for x in [[1.0, 0.0], [3.0, 0.0], [2.0, 3.0]] {
///     v.add(&nalgebra::DVector::from_row_slice(&x));
/// }
/// // Mean (2, 1); squared deviations 2 + 2 + 4.
/// assert!((v.total_variance().unwrap() - 8.0 / 3.0).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, Default)]
pub struct VarianceAccumulator {
    count: usize,
    mean: DVector<f64>,
    squares: f64,
}

impl VarianceAccumulator {
    /// Adds one vector (all of one length).
    ///
    /// # Panics
    /// When `x`'s length differs from the first vector's.
    pub fn add(&mut self, x: &DVector<f64>) {
        if self.count == 0 {
            self.mean = DVector::zeros(x.len());
        }
        assert_eq!(x.len(), self.mean.len(), "vectors of different lengths");
        self.count += 1;
        // One division per vector, not per coordinate (a mesh has 240,804):
        // the mean moves by `before / n` to within an ulp of `before`.
        let step = 1.0 / self.count as f64;
        // Welford: the deviation from the old mean times that from the new
        // one, summed in eight interleaved partial sums so that the additions
        // need not wait on each other (and vectorize).
        let mut squares = [0.0; 8];
        let (mean, x) = (self.mean.as_mut_slice(), x.as_slice());
        for (m, xi) in mean.chunks_mut(8).zip(x.chunks(8)) {
            for ((m, &xi), sum) in m.iter_mut().zip(xi).zip(&mut squares) {
                let before = xi - *m;
                *m += before * step;
                *sum += before * (xi - *m);
            }
        }
        self.squares += squares.iter().sum::<f64>();
    }

    /// How many vectors were added.
    pub fn count(&self) -> usize {
        self.count
    }

    /// The total variance, `None` before any vector.
    pub fn total_variance(&self) -> Option<f64> {
        (self.count > 0).then(|| self.squares / self.count as f64)
    }
}
