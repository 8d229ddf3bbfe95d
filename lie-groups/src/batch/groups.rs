//! The batches of the groups with SIMD kernels (SO(3), G_A, G_S, G_T) and
//! their `exp` and `log`; G_T's also compose with one element or with a
//! mesh's factors and take the logs in the same pass.

use super::dispatch::Backend;
use super::scaling::{GaExp, GaLog, GsExp, GsLog};
use super::storage::Stored;
use super::storage::{Batch, TangentBatch};
use super::{gt, so3};
use crate::{GA, GS, GT, Power, SO3};

/// Rotations stored as their nine matrix entries, row by row, one column each.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{So3Batch, TangentBatch};
/// use lie_groups::{LieGroup, SO3};
/// use nalgebra::Vector3;
///
/// let w = TangentBatch::from_columns([vec![0.1, 3.0], vec![0.2, 0.0], vec![0.3, 0.1]])?;
/// let rotations = So3Batch::exp(&w);
/// let scalar = SO3::exp(&Vector3::new(3.0, 0.0, 0.1));
/// assert_relative_eq!(rotations.get(1).unwrap().as_matrix(), scalar.as_matrix(), epsilon = 1e-15);
/// assert_relative_eq!(rotations.log().get(1).unwrap(), scalar.log(), epsilon = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub type So3Batch = Batch<SO3, 9>;

/// Elements `[[1, U], [0, V]]` of G_A, stored as the columns `U` and `V`.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{GaBatch, TangentBatch};
/// use lie_groups::{GA, LieGroup};
/// use nalgebra::Vector2;
///
/// let x = TangentBatch::from_columns([vec![0.5, -1.0], vec![1e-9, 2.0]])?;
/// let g = GaBatch::exp(&x);
/// assert_relative_eq!(g.column(1)[1], GA::exp(&Vector2::new(-1.0, 2.0)).v(), max_relative = 1e-15);
/// assert_relative_eq!(g.log().column(1)[0], 1e-9, max_relative = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub type GaBatch = Batch<GA, 2>;

/// Positive scales (G_S), one column.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_groups::batch::{GsBatch, TangentBatch};
///
/// let s = GsBatch::exp(&TangentBatch::from_columns([vec![0.0, 2.0, -300.0]])?);
/// assert_relative_eq!(s.column(0)[1], 2f64.exp(), max_relative = 1e-15);
/// assert_relative_eq!(s.log().column(0)[2], -300.0, max_relative = 1e-15);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub type GsBatch = Batch<GS, 1>;

/// Triangle deformations (G_T elements) as struct-of-arrays: twelve
/// columns, the rotation row by row, `U`, `V` and `s`.
///
/// Converts to and from [`Power<GT>`] and flat tangents; `exp` and `log` run
/// the SIMD kernels of [`Backend::best`].
///
/// # Example
///
/// ```
/// use lie_groups::batch::{GtBatch, TangentBatch};
/// use lie_groups::{GT, LieGroup, LieGroupExt, Power};
/// use nalgebra::DVector;
///
/// let x = DVector::from_fn(6 * 100, |i, _| ((i * 37) % 101) as f64 / 40.0 - 1.2);
/// let mesh = GtBatch::exp(&TangentBatch::from_interleaved(x.as_slice())?);
/// let scalar = Power::<GT>::exp(&x);
/// assert!(mesh.to_power().distance(&scalar) < 1e-14);
/// # Ok::<(), lie_groups::LieError>(())
/// ```
pub type GtBatch = Batch<GT, 12>;

/// `exp` and `log` of a group's batch through its kernels: `exp` of a
/// tangent batch (on [`Backend::best`], or `exp_into` on a backend) and
/// `log` likewise, each result resized to the input's length.
macro_rules! exp_and_log {
    ($batch:ty, $dim:literal, $exp:expr, $log:expr, $example:literal) => {
        impl $batch {
            /// `exp` of every tangent, on [`Backend::best`].
            ///
            /// # Example
            ///
            /// ```
            #[doc = $example]
            /// ```
            pub fn exp(x: &TangentBatch<$dim>) -> Self {
                let mut g = Self::default();
                g.exp_into(x, Backend::best());
                g
            }

            /// `exp` of every tangent into `self` (resized), on `backend`.
            pub fn exp_into(&mut self, x: &TangentBatch<$dim>, backend: Backend) {
                self.map_from(x, &$exp, backend);
            }

            /// `log` of every element, on [`Backend::best`].
            pub fn log(&self) -> TangentBatch<$dim> {
                let mut x = TangentBatch::default();
                self.log_into(&mut x, Backend::best());
                x
            }

            /// `log` of every element into `x` (resized), on `backend`.
            pub fn log_into(&self, x: &mut TangentBatch<$dim>, backend: Backend) {
                x.map_from(self, &$log, backend);
            }
        }
    };
}

exp_and_log!(
    So3Batch,
    3,
    so3::Exp,
    so3::Log,
    "use lie_groups::batch::{Backend, So3Batch, TangentBatch};
let w = TangentBatch::from_columns([vec![0.3], vec![-0.2], vec![2.5]])?;
let (fast, mut reference) = (So3Batch::exp(&w), So3Batch::default());
reference.exp_into(&w, Backend::Scalar);
for k in 0..9 {
    assert!((fast.column(k)[0] - reference.column(k)[0]).abs() < 1e-15);
}
assert!((fast.log().column(2)[0] - 2.5).abs() < 1e-14);
# Ok::<(), lie_groups::LieError>(())"
);
exp_and_log!(
    GaBatch,
    2,
    GaExp,
    GaLog,
    "use lie_groups::batch::{GaBatch, TangentBatch};
let g = GaBatch::exp(&TangentBatch::from_columns([vec![2.0], vec![0.0]])?);
assert_eq!((g.column(0)[0], g.column(1)[0]), (2.0, 1.0));
assert_eq!(g.log().column(0), &[2.0]);
# Ok::<(), lie_groups::LieError>(())"
);
exp_and_log!(
    GsBatch,
    1,
    GsExp,
    GsLog,
    "use lie_groups::batch::{GsBatch, TangentBatch};
let s = GsBatch::exp(&TangentBatch::from_columns([vec![1.0]])?);
assert!((s.column(0)[0] - std::f64::consts::E).abs() < 1e-15);
assert_eq!(GsBatch::exp(&TangentBatch::zeros(1)).log().column(0), &[0.0]);
# Ok::<(), lie_groups::LieError>(())"
);
exp_and_log!(
    GtBatch,
    6,
    gt::Exp,
    gt::Log,
    "use lie_groups::batch::{GtBatch, TangentBatch};
let x = TangentBatch::<6>::from_interleaved(&[0.1, 0.2, 0.3, 0.4, 0.5, 0.6])?;
let back = GtBatch::exp(&x).log();
assert!((back.column(4)[0] - 0.5).abs() < 1e-15);
# Ok::<(), lie_groups::LieError>(())"
);

/// # Products and their logs
impl GtBatch {
    /// The batch as a mesh.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::batch::{GtBatch, TangentBatch};
    /// use lie_groups::{GT, Power};
    /// assert_eq!(GtBatch::exp(&TangentBatch::zeros(2)).to_power(), Power::<GT>::identity(2));
    /// ```
    pub fn to_power(&self) -> Power<GT> {
        Power::new(self.to_elements())
    }

    /// `log(left g_i)` of every element `g_i` into `x` (resized), on
    /// `backend`: the relative logs of a sample column about one element, as
    /// in a mean's iteration (`left` the inverse of the estimate). The
    /// product is formed in the kernel, operation for operation as
    /// `left.compose(g_i)`, and never stored.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_groups::batch::{Backend, GtBatch, TangentBatch};
    /// use lie_groups::{ClosedForms, GT, LieGroup};
    /// use nalgebra::Vector6;
    /// let a = GT::exp(&Vector6::new(0.3, -0.2, 2.5, 0.4, -0.5, 0.6));
    /// let g = GT::exp(&Vector6::new(-1.0, 0.2, 0.1, 0.0, 0.3, -0.2));
    /// let mut x = TangentBatch::default();
    /// GtBatch::from_elements(&[g]).left_compose_log_into(&a, &mut x, Backend::best());
    /// assert_relative_eq!(x.get(0).unwrap(), a.compose_log(&g), max_relative = 1e-15);
    /// ```
    pub fn left_compose_log_into(&self, left: &GT, x: &mut TangentBatch<6>, backend: Backend) {
        x.map_from(self, &gt::LeftComposeLog(left.to_numbers()), backend);
    }
}

impl From<&Power<GT>> for GtBatch {
    /// The mesh's factors as a batch.
    fn from(mesh: &Power<GT>) -> Self {
        GtBatch::from_elements(mesh.factors())
    }
}
