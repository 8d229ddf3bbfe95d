//! The batch-kernel route for meshes (`Power<GT>`): the mean's per-triangle
//! sample columns and PGA's relative logs in struct-of-arrays storage,
//! through `lie_groups::batch`'s SIMD kernels (chosen at run time; results
//! within 1e-15 relative error of the scalar code). Other groups, and
//! processors without SIMD backends, take the scalar code.

use crate::SpreadWarning;
use crate::mean::{Column, FactorColumns, collect_spread};
use lie_groups::batch::{Backend, GtBatch, TangentBatch};
use lie_groups::{FixedLieGroup, GT, LieGroup, Power, Real, TangentVector};
use nalgebra::Vector6;
use std::any::Any;

/// A triangle's samples as a batch, with the logs' buffer.
struct GtColumn {
    samples: GtBatch,
    logs: TangentBatch<6>,
    backend: Backend,
}

impl GtColumn {
    /// `log(base^-1 p_i)` of every sample into `self.logs`.
    fn relative_logs(&mut self, base: &GT) {
        self.samples
            .left_compose_log_into(&base.inverse(), &mut self.logs, self.backend);
    }
}

impl Column<GT> for GtColumn {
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
        collect_spread(margins, margin)
    }
}

/// A block of triangles' columns.
struct GtColumns {
    columns: Vec<GtColumn>,
    backend: Backend,
}

impl FactorColumns<GT> for GtColumns {
    fn gather(&mut self, samples: &[Power<GT>], factors: std::ops::Range<usize>) -> bool {
        let backend = self.backend;
        self.columns.resize_with(factors.len(), || GtColumn {
            samples: GtBatch::default(),
            logs: TangentBatch::default(),
            backend,
        });
        for column in &mut self.columns {
            column.samples.resize(samples.len());
        }
        let mut valid = true;
        for (i, sample) in samples.iter().enumerate() {
            for (column, g) in self
                .columns
                .iter_mut()
                .zip(&sample.factors()[factors.clone()])
            {
                valid &= g.validate().is_ok();
                column.samples.set(i, g);
            }
        }
        valid
    }

    fn column(&mut self, k: usize) -> &mut dyn Column<GT> {
        &mut self.columns[k]
    }
}

/// The columns a mean over `G^N` gathers its factors' samples into: batches
/// for G_T on a SIMD backend, the samples themselves otherwise.
pub(crate) fn factor_columns<G: FixedLieGroup>() -> Box<dyn FactorColumns<G>> {
    let backend = Backend::best();
    if backend != Backend::Scalar {
        let columns: Box<dyn FactorColumns<GT>> = Box::new(GtColumns {
            columns: Vec::new(),
            backend,
        });
        // `G` is `GT` exactly when the box is one of `dyn FactorColumns<G>`.
        let columns: Box<dyn Any> = Box::new(columns);
        if let Ok(columns) = columns.downcast::<Box<dyn FactorColumns<G>>>() {
            return *columns;
        }
    }
    Box::new(Vec::<Vec<G>>::new())
}

/// `log(mu^-1 p)` of samples about one mean, as f64 coordinates: for meshes
/// on a SIMD backend through the batch kernels, with `mu^-1` stored once.
pub(crate) struct RelativeLogs<G> {
    mean_inverse: G,
    mesh: Option<(GtBatch, Backend)>,
}

impl<G: LieGroup> RelativeLogs<G> {
    pub(crate) fn new(mean: &G) -> Self {
        let mean_inverse = mean.inverse();
        let backend = Backend::best();
        let mesh = (&mean_inverse as &dyn Any)
            .downcast_ref::<Power<GT>>()
            .filter(|_| backend != Backend::Scalar)
            .map(|m| (GtBatch::from(m), backend));
        RelativeLogs { mean_inverse, mesh }
    }

    /// Writes `log(mu^-1 sample)` into `out` (`sample.dim()` long).
    pub(crate) fn write(&self, sample: &G, out: &mut [f64]) {
        if let (Some((left, backend)), Some(mesh)) =
            (&self.mesh, (sample as &dyn Any).downcast_ref::<Power<GT>>())
            && left.compose_log_mesh_into(mesh, out, *backend).is_ok()
        {
            return;
        }
        let x = self.mean_inverse.compose_log(sample);
        for (o, c) in out.iter_mut().zip(x.as_slice()) {
            *o = c.as_f64();
        }
    }
}

/// `mu exp(x)` of tangents at one mean: for meshes on a SIMD backend the
/// exponential through the batch kernels, then the scalar compose.
pub(crate) struct MeanExps<'a, G> {
    mean: &'a G,
    simd: bool,
}

impl<'a, G: LieGroup> MeanExps<'a, G> {
    pub(crate) fn new(mean: &'a G) -> Self {
        let simd = (mean as &dyn Any).is::<Power<GT>>() && Backend::best() != Backend::Scalar;
        MeanExps { mean, simd }
    }

    /// `mu exp(x)`.
    pub(crate) fn element(&self, x: &G::Tangent) -> G {
        if self.simd
            && let Some(x) = (x as &dyn Any).downcast_ref::<nalgebra::DVector<f64>>()
            && let Ok(exp) = lie_groups::batch::exp_mesh(x)
            && let Ok(exp) = (Box::new(exp) as Box<dyn Any>).downcast::<G>()
        {
            return self.mean.compose(&exp);
        }
        self.mean.rplus(x)
    }
}
