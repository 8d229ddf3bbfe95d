//! The statistics' kernels for meshes (`Power<GT>`): a mean's per-triangle
//! sample columns, PGA's relative logs and synthesis' exponentials in
//! struct-of-arrays storage, through `lie_groups::batch`'s SIMD kernels
//! (chosen at run time; within 1e-15 relative error of the scalar code).
//! On a processor without a SIMD backend they are the scalar code.

use lie_groups::batch::{Backend, GtBatch, TangentBatch, exp_mesh};
use lie_groups::{GT, LieGroup, LieGroupExt, Power};
use lie_stats::{
    FactorColumns, Kernels, PowerKernels, RelativeLogs, SampleColumn, ScalarKernels, ScalarLogs,
    SpreadWarning, spread_warnings,
};
use nalgebra::{DVector, Vector6};
use std::ops::Range;

/// The batch kernels of meshes, for [`lie_stats::karcher_mean_of_power`]
/// and [`lie_stats::Pga`] on `Power<GT>`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::prelude::*;
/// use lie_groups::{GT, Power};
/// use lie_shapes::MeshKernels;
/// use lie_stats::{MeanOptions, karcher_mean_of_power};
/// use nalgebra::DVector;
/// let samples: Vec<Power<GT>> = (0..4)
///     .map(|i| Power::exp(&DVector::from_fn(12, |k, _| 0.05 * (i * 12 + k) as f64 % 0.7)))
///     .collect();
/// let mean = karcher_mean_of_power(&samples, None, &MeanOptions::default(), &MeshKernels)?.mean;
/// // The balance condition of the mean: its samples' logs sum to zero.
/// let balance = samples.iter().fold(DVector::zeros(12), |s, p| s + mean.between(p).log());
/// assert_relative_eq!(balance, DVector::zeros(12), epsilon = 1e-12);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshKernels;

/// A processor's SIMD backend, if it has one.
fn simd() -> Option<Backend> {
    Some(Backend::best()).filter(|&b| b != Backend::Scalar)
}

/// [`MeshKernels`]' relative logs about one mean: `mu^-1` stored once as a
/// batch, each sample's logs in one kernel pass.
#[derive(Debug)]
pub struct MeshLogs {
    scalar: ScalarLogs<Power<GT>>,
    // Boxed: twelve columns' headers would make every PGA of meshes (and
    // the shape model's statistics) 300 bytes larger.
    batch: Option<Box<(GtBatch, Backend)>>,
}

impl RelativeLogs<Power<GT>> for MeshLogs {
    fn write(&self, sample: &Power<GT>, out: &mut [f64]) {
        if let Some(batch) = &self.batch
            && let (left, backend) = &**batch
            && left.compose_log_mesh_into(sample, out, *backend).is_ok()
        {
            return;
        }
        // A sample of another size or an invalid factor: the scalar code
        // says what it says of it.
        self.scalar.write(sample, out);
    }
}

impl Kernels<Power<GT>> for MeshKernels {
    type RelativeLogs = MeshLogs;

    fn relative_logs(&self, mean: &Power<GT>) -> MeshLogs {
        MeshLogs {
            scalar: ScalarKernels.relative_logs(mean),
            batch: simd().map(|backend| Box::new((GtBatch::from(&mean.inverse()), backend))),
        }
    }

    /// The exponential through the batch kernels, then the scalar compose.
    fn at_mean(&self, mean: &Power<GT>, x: &DVector<f64>) -> Power<GT> {
        if simd().is_some()
            && let Ok(exp) = exp_mesh(x)
        {
            return mean.compose(&exp);
        }
        mean.rplus(x)
    }
}

impl PowerKernels<GT> for MeshKernels {
    type Columns = MeshColumns;

    fn factor_columns(&self) -> MeshColumns {
        match simd() {
            Some(backend) => MeshColumns::Batch {
                columns: Vec::new(),
                backend,
            },
            None => MeshColumns::Scalar(Vec::new()),
        }
    }
}

/// The columns of a block of triangles ([`PowerKernels::factor_columns`]):
/// batches on a SIMD backend, the samples themselves otherwise.
#[derive(Debug)]
pub enum MeshColumns {
    /// One batch per triangle, with its logs' buffer.
    Batch {
        /// The triangles' columns.
        columns: Vec<TriangleColumn>,
        /// The backend their kernels run on.
        backend: Backend,
    },
    /// The scalar code's columns.
    Scalar(Vec<Vec<GT>>),
}

impl FactorColumns<GT> for MeshColumns {
    fn gather(&mut self, samples: &[Power<GT>], factors: Range<usize>) -> bool {
        let (columns, backend) = match self {
            MeshColumns::Scalar(columns) => return columns.gather(samples, factors),
            MeshColumns::Batch { columns, backend } => (columns, *backend),
        };
        columns.resize_with(factors.len(), || TriangleColumn {
            samples: GtBatch::default(),
            logs: TangentBatch::default(),
            backend,
        });
        for column in columns.iter_mut() {
            column.samples.resize(samples.len());
        }
        let mut valid = true;
        for (i, sample) in samples.iter().enumerate() {
            for (column, g) in columns.iter_mut().zip(&sample.factors()[factors.clone()]) {
                valid &= g.validate().is_ok();
                column.samples.set(i, g);
            }
        }
        valid
    }

    fn column(&mut self, k: usize) -> &mut dyn SampleColumn<GT> {
        match self {
            MeshColumns::Scalar(columns) => columns.column(k),
            MeshColumns::Batch { columns, .. } => &mut columns[k],
        }
    }
}

/// One triangle's samples as a batch, with the logs' buffer.
#[derive(Debug)]
pub struct TriangleColumn {
    samples: GtBatch,
    logs: TangentBatch<6>,
    backend: Backend,
}

impl TriangleColumn {
    /// `log(base^-1 p_i)` of every sample into `self.logs`.
    fn relative_logs(&mut self, base: &GT) {
        self.samples
            .left_compose_log_into(&base.inverse(), &mut self.logs, self.backend);
    }
}

impl SampleColumn<GT> for TriangleColumn {
    /// Summed sample by sample, as the scalar code does: the same bits for
    /// the same logs (the six coordinates' sums in one pass, so that their
    /// chains of additions overlap).
    fn weighted_log_sum(&mut self, base: &GT, weights: &[f64]) -> Vector6<f64> {
        self.relative_logs(base);
        let columns: [&[f64]; 6] = std::array::from_fn(|k| self.logs.column(k));
        let mut sum = [0.0; 6];
        for (i, &w) in weights.iter().enumerate() {
            for (s, column) in sum.iter_mut().zip(columns) {
                *s += w * column[i];
            }
        }
        Vector6::from(sum)
    }

    /// The rotation's margin `pi - |w|` of each relative log (the scalar
    /// code's `pi - angle`, to rounding: `|w|` is the angle the log scaled
    /// its axis to); G_A and G_S have no cut locus.
    fn spread(&mut self, mean: &GT, margin: f64) -> (Vec<SpreadWarning>, usize) {
        self.relative_logs(mean);
        let [x, y, z] = [0, 1, 2].map(|k| self.logs.column(k));
        let margins = (0..self.logs.len()).map(|i| {
            let angle = (x[i] * x[i] + y[i] * y[i] + z[i] * z[i]).sqrt();
            Some((0, std::f64::consts::PI - angle))
        });
        spread_warnings(margins, margin)
    }
}
