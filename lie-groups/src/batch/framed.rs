//! `mu_i exp(x_i)` of a mesh about a fixed one, straight to each product's
//! 3x3 matrix in a frame of its own: a shape model's synthesis, where the
//! frame of triangle `i` turns its template into canonical position and the
//! matrix is the triangle's deformation gradient `R F^T (s A) F`.

use super::dispatch::{Backend, map_columns};
use super::gt::FramedExp;
use super::storage::{GtBatch, MESH_BLOCK, So3Batch, TangentBatch};
use crate::power::check_len;
use crate::{GT, LieError, Power, SO3};
use nalgebra::Matrix3;

/// A mesh `mu` of G_T elements with a frame rotation `F_i` per element, in
/// struct-of-arrays storage: [`FramedMesh::exp_matrices_into`] maps
/// tangents `x` to the matrices `R_i F_i^T (s_i A_i) F_i` of the products
/// `g_i = mu_i exp(x_i)` (`R`, `A`, `s` the product's parts, `A` as
/// [`GA::matrix3`](crate::GA::matrix3)).
///
/// Exponential, product and matrix are one kernel pass over a block of
/// elements: nothing is stored between them, where `exp`, `compose` and a
/// matrix per element would each write a whole mesh. The values are those
/// of [`GtBatch::exp_into`], then
/// [`compose`](crate::LieGroup::compose) of `mu_i` and the result, then the
/// matrix expression above in nalgebra, bit for bit (on one backend).
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{Backend, FramedMesh};
/// use lie_groups::{GT, LieGroup, Power, SO3};
/// use nalgebra::{DVector, Vector3};
///
/// let mean = Power::<GT>::exp(&DVector::from_fn(600, |i, _| (i as f64 * 0.7).sin()));
/// let frames: Vec<SO3> = (0..100).map(|i| SO3::exp(&Vector3::new(0.1 * i as f64, 0.2, -0.3))).collect();
/// let framed = FramedMesh::new(&mean, &frames)?;
/// let x = DVector::from_fn(600, |i, _| (i as f64 * 1.3).cos());
/// let mut matrices = Vec::new();
/// framed.exp_matrices_into(x.as_slice(), &mut matrices, Backend::best())?;
/// let g = mean.compose(&Power::<GT>::exp(&x));
/// let (f, h) = (frames[7].as_matrix(), &g.factors()[7]);
/// let expected = h.rotation().as_matrix() * f.transpose() * h.affine().matrix3() * h.scale().scale() * f;
/// assert_relative_eq!(matrices[7], expected, epsilon = 1e-13, max_relative = 1e-14);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FramedMesh {
    mean: GtBatch,
    frames: So3Batch,
}

impl FramedMesh {
    /// The mesh `mean` with one frame per factor.
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when `frames` and the factors differ
    /// in number.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::{FixedLieGroup, GT, Power, SO3, batch::FramedMesh};
    /// let mean = Power::<GT>::identity(2);
    /// assert_eq!(FramedMesh::new(&mean, &[SO3::identity(); 2])?.len(), 2);
    /// assert!(FramedMesh::new(&mean, &[SO3::identity()]).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn new(mean: &Power<GT>, frames: &[SO3]) -> Result<Self, LieError> {
        check_len("frames (one per factor)", mean.len(), frames.len())?;
        Ok(FramedMesh {
            mean: GtBatch::from(mean),
            frames: So3Batch::from_elements(frames),
        })
    }

    /// The number of elements.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_groups::batch::FramedMesh::default().len(), 0);
    /// ```
    pub fn len(&self) -> usize {
        self.mean.len()
    }

    /// Whether there are no elements.
    ///
    /// # Example
    ///
    /// ```
    /// assert!(lie_groups::batch::FramedMesh::default().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.mean.is_empty()
    }

    /// Overwrites `out` with the matrix in its frame of each `mu_i exp(x_i)`,
    /// for tangents `x` element after element (the layout of a
    /// [`Power`] tangent), block by block on `backend`, on the calling
    /// thread (a caller maps many meshes in parallel).
    ///
    /// # Errors
    /// [`LieError::DimensionMismatch`] when `x` does not hold 6 coordinates
    /// per element; for the first product that is not an element or whose
    /// matrix overflows, [`LieError::NotPositive`] (its `V` or `s`) or
    /// [`LieError::NonFinite`] (an entry of its matrix), in
    /// [`LieError::InFactor`] naming it. `out` then holds the matrices
    /// before it.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{Backend, FramedMesh};
    /// use lie_groups::{FixedLieGroup, GT, LieError, Power, SO3};
    /// let framed = FramedMesh::new(&Power::<GT>::identity(2), &[SO3::identity(); 2])?;
    /// let mut out = Vec::new();
    /// framed.exp_matrices_into(&[0.0; 12], &mut out, Backend::best())?;
    /// assert_eq!(out, vec![nalgebra::Matrix3::identity(); 2]);
    /// // A scale of e^800 overflows in the second element.
    /// let x = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 800.0];
    /// let error = framed.exp_matrices_into(&x, &mut out, Backend::best()).unwrap_err();
    /// assert!(matches!(error, LieError::InFactor { index: 1, .. }));
    /// assert!(framed.exp_matrices_into(&[0.0; 6], &mut out, Backend::best()).is_err());
    /// # Ok::<(), lie_groups::LieError>(())
    /// ```
    pub fn exp_matrices_into(
        &self,
        x: &[f64],
        out: &mut Vec<Matrix3<f64>>,
        backend: Backend,
    ) -> Result<(), LieError> {
        check_len(
            "tangent coordinates (6 per element)",
            6 * self.len(),
            x.len(),
        )?;
        out.clear();
        out.reserve(self.len());
        let (mean, frames) = (self.mean.columns(), self.frames.columns());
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
                &FramedExp,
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

/// That a product's `V` and `s` are positive and its matrix finite (a
/// non-finite part makes the matrix non-finite).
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
