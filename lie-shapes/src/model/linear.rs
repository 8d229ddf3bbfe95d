//! The synthesis of a Euclidean (PCA) model without a solve per mesh: the
//! model is linear in its coefficients, `Q(a) = mu + sum_k a_k V_k`, and the
//! reconstruction affine in the matrices, `R(Q) = L Q + c`, so every
//! synthesized mesh is `R(mu) + sum_k a_k L V_k`: the mean's mesh plus one
//! matrix product with the directions' vertex fields, reconstructed once.

use super::encoder::vector_matrices;
use super::{ModelError, ShapeModel};
use crate::parallel::try_map_each;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat};
use lie_groups::Rn;
use lie_stats::Pga;

/// A Euclidean model's mean mesh and direction vertex fields.
#[derive(Clone, Debug)]
pub(crate) struct LinearMeshes {
    /// `R(mu)`, the coordinates of each vertex in turn.
    mean: Vec<f64>,
    /// Column `k`: `L V_k`, laid out as `mean`.
    directions: Mat<f64>,
}

impl LinearMeshes {
    /// Reconstructs the mean and every direction (one solve each).
    pub(crate) fn new(model: &ShapeModel, pca: &Pga<Rn>) -> Result<Self, ModelError> {
        let reconstructor = model.reconstructor();
        let mean = reconstructor.reconstruct(&vector_matrices(pca.mean().vector()))?;
        let fields = try_map_each(pca.components(), |_, v| {
            reconstructor.linear_part(&vector_matrices(v))
        })?;
        let rows = 3 * mean.vertex_count();
        let directions = Mat::from_fn(rows, fields.len(), |r, k| fields[k][r / 3][r % 3]);
        Ok(LinearMeshes {
            mean: mean
                .vertices()
                .iter()
                .flat_map(|p| [p.x, p.y, p.z])
                .collect(),
            directions,
        })
    }

    /// The vertices of a block of coefficient lists, column `i` for list `i`
    /// (each at most as long as there are directions, as the synthesis that
    /// hands the lists over has checked), into `out`.
    pub(crate) fn vertices_into(&self, lists: &[&[f64]], out: &mut Mat<f64>) {
        let used = lists.iter().map(|c| c.len()).max().unwrap_or(0);
        let a = Mat::from_fn(used, lists.len(), |j, i| {
            lists[i].get(j).copied().unwrap_or(0.0)
        });
        out.resize_with(self.mean.len(), lists.len(), |_, _| 0.0);
        matmul(
            out.as_mut(),
            Accum::Replace,
            self.directions.as_ref().subcols(0, used),
            a.as_ref(),
            1.0,
            faer::get_global_parallelism(),
        );
        for i in 0..lists.len() {
            for (x, m) in out.col_as_slice_mut(i).iter_mut().zip(&self.mean) {
                *x += m;
            }
        }
    }
}
