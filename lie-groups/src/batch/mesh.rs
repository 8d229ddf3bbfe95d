//! Whole meshes (`Power<GT>`) through the G_T kernels, a block of factors
//! at a time: `exp` and `log`, the pairwise products' logs, and the
//! products' matrices in frames of their own.

use super::dispatch::{Backend, map_columns};
use super::groups::{GtBatch, So3Batch};
use super::gt;
use super::storage::TangentBatch;
use crate::power::check_len;
use crate::{GT, LieError, LieGroup, Power};
use nalgebra::{DVector, Matrix3};

/// # Meshes
impl GtBatch {
    /// `log(a_i r_i)` of this batch's elements `a_i` and the factors `r_i`
    /// of `right`, written factor after factor into `out` (the layout of
    /// [`Power::compose_log`](crate::ClosedForms::compose_log)), block by block
    /// on `backend`; on rayon's pool for large meshes (feature `parallel`).
    /// Keeping `a` in this storage saves converting it for every `right`
    /// (the relative logs of many samples about one mean).
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when `right` has another length or
    /// `out` is not 6 times as long.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::batch::{Backend, GtBatch};
    /// use lie_groups::{ClosedForms, GT, LieGroup, Power};
    /// use nalgebra::DVector;
    /// let a = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin()));
    /// let b = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 1.3).cos()));
    /// let mut out = DVector::zeros(600);
    /// GtBatch::from(&a).compose_log_mesh_into(&b, out.as_mut_slice(), Backend::best())?;
    /// assert_relative_eq!(out, a.compose_log(&b), max_relative = 1e-15);
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn compose_log_mesh_into(
        &self,
        right: &Power<GT>,
        out: &mut [f64],
        backend: Backend,
    ) -> Result<(), LieError> {
        check_len("factors of the right mesh", self.len(), right.len())?;
        check_len(
            "output coordinates (6 per factor)",
            6 * self.len(),
            out.len(),
        )?;
        let left = self.columns();
        let block = |(b, out): (usize, &mut [f64]), scratch: &mut (GtBatch, TangentBatch<6>)| {
            let (right_block, x) = scratch;
            let range = b * MESH_BLOCK..(b * MESH_BLOCK + out.len() / 6);
            right_block.fill_from_elements(right.factors()[range.clone()].iter());
            let right_columns = right_block.columns();
            let inputs: [&[f64]; 24] = std::array::from_fn(|k| {
                if k < 12 {
                    &left[k][range.clone()]
                } else {
                    right_columns[k - 12]
                }
            });
            map_columns(backend, inputs, x.columns_mut(range.len()), &gt::ComposeLog);
            x.write_interleaved(out);
        };
        #[cfg(feature = "parallel")]
        if self.len() >= PARALLEL_MESH && rayon::current_num_threads() > 1 {
            use rayon::prelude::*;
            out.par_chunks_mut(6 * MESH_BLOCK)
                .enumerate()
                .with_min_len(PARALLEL_MESH / MESH_BLOCK / 2)
                .for_each_init(Default::default, |scratch, item| block(item, scratch));
            return Ok(());
        }
        let mut scratch = Default::default();
        out.chunks_mut(6 * MESH_BLOCK)
            .enumerate()
            .for_each(|item| block(item, &mut scratch));
        Ok(())
    }

    /// `mu_i exp(x_i)` of the means `mu_i` of this batch and the tangents
    /// `x` (six coordinates per factor, factor after factor), straight to
    /// each product's 3x3 matrix in the frame `F_i` of `frames`:
    /// `(R F^T) (s A) F` with `R`, `A`, `s` the product's parts (`A` as
    /// [`GA::matrix3`](crate::GA::matrix3)). The values are those of
    /// [`exp_mesh`], then `compose`, then the matrix, operation for
    /// operation, on every backend: a shape model's synthesis in one pass,
    /// where `F_i` turns triangle `i`'s template into canonical position and
    /// the matrix is its deformation gradient. `out` is cleared and filled.
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] for `frames` or `x` of another
    /// length; a product out of range (`V` or `s` not positive, a
    /// non-finite entry) as a [`LieError::InFactor`] naming the first such
    /// factor, with `out` holding the matrices before it.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::batch::{Backend, GtBatch, So3Batch};
    /// use lie_groups::{FixedLieGroup, GT, LieGroup, Power, SO3};
    /// use nalgebra::{Matrix3, Vector3, Vector6};
    /// let mean = Power::<GT>::exp(&nalgebra::DVector::from_fn(12, |i, _| 0.1 * i as f64));
    /// let f = SO3::exp(&Vector3::new(0.2, -0.4, 1.0));
    /// let x = [0.3, -0.1, 0.2, 0.5, -0.2, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    /// let mut matrices = Vec::new();
    /// let frames = So3Batch::from_elements(&[f, SO3::identity()]);
    /// GtBatch::from(&mean).exp_matrices_in_frames_into(&frames, &x, &mut matrices, Backend::best())?;
    /// let h = mean.factors()[0].compose(&GT::exp(&Vector6::from_column_slice(&x[..6])));
    /// let f = f.as_matrix();
    /// let expected = h.rotation().as_matrix() * f.transpose() * h.affine().matrix3() * h.scale().scale() * f;
    /// assert_relative_eq!(matrices[0], expected, max_relative = 1e-14);
    /// assert!(GtBatch::from(&mean).exp_matrices_in_frames_into(&frames, &x[..6], &mut matrices, Backend::best()).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp_matrices_in_frames_into(
        &self,
        frames: &So3Batch,
        x: &[f64],
        out: &mut Vec<Matrix3<f64>>,
        backend: Backend,
    ) -> Result<(), LieError> {
        check_len("frames (one per factor)", self.len(), frames.len())?;
        check_len(
            "tangent coordinates (6 per element)",
            6 * self.len(),
            x.len(),
        )?;
        out.clear();
        out.reserve(self.len());
        let (mean, frames) = (self.columns(), frames.columns());
        let (mut tangents, mut results) =
            (TangentBatch::<6>::default(), TangentBatch::<11>::default());
        // Blocks as `exp_mesh` makes them: the same registers, so the same
        // ones go to the scalar code.
        for (b, chunk) in x.chunks(6 * MESH_BLOCK).enumerate() {
            tangents.fill_from_interleaved(chunk);
            let range = b * MESH_BLOCK..b * MESH_BLOCK + tangents.len();
            let tangent = tangents.columns();
            let inputs: [&[f64]; 27] = std::array::from_fn(|k| match k {
                0..12 => &mean[k][range.clone()],
                12..18 => tangent[k - 12],
                _ => &frames[k - 18][range.clone()],
            });
            map_columns(
                backend,
                inputs,
                results.columns_mut(range.len()),
                &gt::FramedExp,
            );
            let r = results.columns();
            let done = out.len();
            out.extend((0..range.len()).map(|i| {
                Matrix3::new(
                    r[0][i], r[1][i], r[2][i], r[3][i], r[4][i], r[5][i], r[6][i], r[7][i], r[8][i],
                )
            }));
            for (i, q) in out[done..].iter().enumerate() {
                // A finite sum has finite terms: one test in the common case.
                let (v, s) = (r[9][i], r[10][i]);
                if !(v > 0.0 && s > 0.0 && q.iter().sum::<f64>().is_finite())
                    && let Err(e) = check_product(q, v, s)
                {
                    out.truncate(done + i);
                    return Err(e.in_factor(range.start + i));
                }
            }
        }
        Ok(())
    }
}

#[cfg(feature = "parallel")]
const PARALLEL_MESH: usize = 4096;

/// Elements per block of [`exp_mesh`] and [`log_mesh`]: the block's 18
/// columns (36 KiB) stay in the L1 cache between the conversions and the kernel.
pub(crate) const MESH_BLOCK: usize = 256;

/// `Power::<GT>::exp(x)` through the batch kernels on [`Backend::best`], block
/// by block (each converted to struct-of-arrays storage and back in cache).
///
/// # Errors
/// [`LieError::DimensionMismatch`] when `x.len()` is not a multiple of 6.
///
/// # Example
///
/// ```
/// use lie_groups::{batch, GT, LieGroup, LieGroupExt, Power};
/// use nalgebra::DVector;
/// let x = DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin());
/// assert!(batch::exp_mesh(&x)?.distance(&Power::<GT>::exp(&x)) < 1e-14);
/// assert!(batch::exp_mesh(&DVector::zeros(7)).is_err());
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub fn exp_mesh(x: &DVector<f64>) -> Result<Power<GT>, LieError> {
    if !x.len().is_multiple_of(6) {
        return Err(LieError::DimensionMismatch {
            what: "mesh tangent length (a multiple of 6)",
            expected: (x.len() / 6 + 1) * 6,
            found: x.len(),
        });
    }
    let backend = Backend::best();
    if backend == Backend::Scalar {
        return Ok(Power::<GT>::exp(x)); // no SIMD: the conversions would only cost
    }
    let (mut tangents, mut block) = (TangentBatch::default(), GtBatch::default());
    let mut factors = Vec::with_capacity(x.len() / 6);
    for chunk in x.as_slice().chunks(6 * MESH_BLOCK) {
        tangents.fill_from_interleaved(chunk);
        block.exp_into(&tangents, backend);
        block.extend_elements(&mut factors);
    }
    Ok(Power::new(factors))
}

/// `mesh.log()` through the batch kernels on [`Backend::best`], block by block.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::{GT, LieGroup, Power, batch};
/// use nalgebra::DVector;
/// let mesh = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin()));
/// assert_relative_eq!(batch::log_mesh(&mesh), mesh.log(), max_relative = 1e-15);
/// ```
pub fn log_mesh(mesh: &Power<GT>) -> DVector<f64> {
    let backend = Backend::best();
    if backend == Backend::Scalar {
        return mesh.log(); // no SIMD: the conversions would only cost
    }
    let (mut block, mut tangents) = (GtBatch::default(), TangentBatch::default());
    let mut x = DVector::zeros(6 * mesh.len());
    let chunks = x.as_mut_slice().chunks_mut(6 * MESH_BLOCK);
    for (elements, out) in mesh.factors().chunks(MESH_BLOCK).zip(chunks) {
        block.fill_from_elements(elements.iter());
        block.log_into(&mut tangents, backend);
        tangents.write_interleaved(out);
    }
    x
}

fn check_product(q: &Matrix3<f64>, v: f64, s: f64) -> Result<(), LieError> {
    let positive = |what, value: f64| {
        if value > 0.0 {
            Ok(())
        } else {
            Err(LieError::NotPositive { what, value })
        }
    };
    positive("the product's V", v)?;
    positive("the product's scale", s)?;
    match q.iter().find(|e| !e.is_finite()) {
        None => Ok(()),
        Some(&value) => Err(LieError::NonFinite {
            what: "an entry of the product's matrix in its frame",
            value,
        }),
    }
}
