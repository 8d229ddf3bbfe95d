//! The shape model: template, mean and principal directions of a set of
//! registered meshes, in the Lie encoding or a Euclidean one, with the same
//! reconstruction for all.

mod batch;
mod encoder;
mod error;
mod file;
mod linear;
mod partitioned;
mod paths;
mod samples;
mod streamed;
pub(crate) use streamed::{Meshes, SampleSource};

pub use batch::{MeshSynthesis, ModelBatch};
pub(crate) use encoder::matrices_vector;
pub use encoder::{EncodedMeshes, MeshEncoder};
pub use error::{ModelError, ModelFileError};
pub use file::model_file_checksum;
pub use partitioned::{PartialSums, PartitionedFit, PassTask};
pub use paths::{GeodesicPath, geodesic_distance, interpolate_meshes};
pub use samples::{ModelFit, Samples};

use crate::MeshKernels;
use crate::parallel::{try_map_each, try_map_indices};
use crate::{Mesh, Reconstructor};
use encoder::vector_matrices;
use lie_groups::batch::{GtBatch, So3Batch};
use lie_groups::{Factored, GT, LieGroupExt, Metric, Power, Rn, SO3};
use lie_stats::{
    ComponentCount, Kernels, MeanOptions, MeanStep, Pga, PgaOptions, ScalarKernels, SketchOptions,
    Synthesis, TangentStorage,
};
use nalgebra::Matrix3;

/// How meshes are represented for the statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Encoding {
    /// Lie Bodies: `(R, A, S)` per triangle, a point of `GT^N_t`; Karcher mean
    /// and principal geodesic analysis.
    Lie,
    /// Sumner-Popovic deformation gradients as 3x3 matrices; arithmetic mean
    /// and PCA in `R^(9 N_t)`.
    SumnerPopovic,
    /// The paper's Euclidean baseline: smoothness-regularized 3x3 matrices
    /// ([`crate::RegularizedGradients`]); arithmetic mean and PCA.
    Regularized,
    /// The Lie-encoded matrices `R R_X^T A S R_X` in `R^(9 N_t)`, with PCA (the
    /// paper's "middle" comparison).
    LieMatrices,
}

impl Encoding {
    /// Every encoding, the paper's Euclidean baseline first and PGA last (the
    /// order of the experiments' tables).
    pub const ALL: [Encoding; 4] = [
        Encoding::Regularized,
        Encoding::SumnerPopovic,
        Encoding::LieMatrices,
        Encoding::Lie,
    ];

    /// A short name, for reports and file headers.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_shapes::Encoding::Lie.name(), "PGA (Lie)");
    /// ```
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Lie => "PGA (Lie)",
            Encoding::SumnerPopovic => "PCA (Sumner-Popovic)",
            Encoding::Regularized => "PCA (regularized)",
            Encoding::LieMatrices => "PCA (Lie matrices)",
        }
    }

    /// The name on command lines (`lie`, `sumner-popovic`, `regularized`,
    /// `lie-matrices`), which [`Encoding::from_key`] reads back.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::Encoding;
    /// for e in Encoding::ALL {
    ///     assert_eq!(Encoding::from_key(e.key()), Some(e));
    /// }
    /// ```
    pub fn key(self) -> &'static str {
        match self {
            Encoding::Lie => "lie",
            Encoding::SumnerPopovic => "sumner-popovic",
            Encoding::Regularized => "regularized",
            Encoding::LieMatrices => "lie-matrices",
        }
    }

    /// The encoding of a command-line name, `None` for an unknown one.
    ///
    /// # Example
    ///
    /// ```
    /// assert_eq!(lie_shapes::Encoding::from_key("pca"), None);
    /// ```
    pub fn from_key(key: &str) -> Option<Encoding> {
        Encoding::ALL.into_iter().find(|e| e.key() == key)
    }

    /// The tangent dimension of a mesh of `triangles` triangles in this
    /// encoding: 6 a triangle in G_T, 9 (a matrix) in the Euclidean ones.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::Encoding;
    /// assert_eq!(Encoding::Lie.tangent_dimension(10), 60);
    /// assert_eq!(Encoding::Regularized.tangent_dimension(10), 90);
    /// ```
    pub fn tangent_dimension(self, triangles: usize) -> usize {
        match self {
            Encoding::Lie => 6 * triangles,
            _ => 9 * triangles,
        }
    }
}

/// How a [`ShapeModel`] is fitted.
///
/// # Example
///
/// ```
/// use lie_shapes::{Encoding, ModelOptions};
/// use lie_stats::ComponentCount;
/// let options = ModelOptions {
///     metric: lie_groups::Metric::coordinate(),
///     ..ModelOptions::new(Encoding::Lie, ComponentCount::Count(10))
/// };
/// assert_eq!(options.metric.kind_name(), "coordinate");
/// ```
#[derive(Clone, Debug)]
pub struct ModelOptions {
    /// The encoding.
    pub encoding: Encoding,
    /// How many principal directions to keep.
    pub components: ComponentCount,
    /// The metric of the tangent space (the paper's Frobenius metric by
    /// default; on the Euclidean encodings Frobenius and coordinate agree).
    pub metric: Metric<f64>,
    /// The Karcher mean's iteration (Lie encoding; each triangle converges on
    /// its own). Its metric is replaced by [`ModelOptions::metric`].
    pub mean: MeanOptions<Power<GT>>,
    /// How the fit stores the samples' tangent data (f64 by default; f32
    /// halves the fit's memory, see [`TangentStorage`]).
    pub storage: TangentStorage,
    /// Exact with the tangent data held, or sketched in bounded memory (the
    /// streamed fits, of [`Samples::Streamed`] and [`Samples::Files`], take
    /// every route; the fits of held encodings are exact).
    pub route: FitRoute,
    /// Whether [`ModelFit::coefficients`] holds every fitted mesh's
    /// coefficients (false by default: the model alone).
    pub coefficients: bool,
}

/// How a streamed fit reaches its statistics.
///
/// # Example
///
/// ```
/// use lie_shapes::FitRoute;
/// assert_eq!(FitRoute::default(), FitRoute::Held);
/// let sketched = FitRoute::Sketched(lie_stats::SketchOptions::default());
/// assert_ne!(sketched, FitRoute::Held);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FitRoute {
    /// Every sample's tangent held: the exact PGA (memory: samples times
    /// dimension). The mean as [`ShapeModel::fit`] describes.
    #[default]
    Held,
    /// The mean by passes over the samples (one a Karcher iteration, or one
    /// pass for a Euclidean encoding), then PGA by a randomized range finder
    /// with a fixed sketch ([`lie_stats::PgaRoute::Sketched`]):
    /// memory grows with the dimension times the sketch's width, never with
    /// the sample count (`docs/math.md`, the sketched PGA). The component
    /// count must be a count.
    Sketched(SketchOptions),
    /// The exact fit in bounded memory, for populations small enough that
    /// it takes no more passes than the sketch: PGA with `columns` samples'
    /// tangents held at a time ([`lie_stats::PgaRoute::Blocked`]:
    /// the Gram matrix in `ceil(n / columns)` passes, the directions in one
    /// more) and, for the Lie encoding, the Karcher mean a block of
    /// triangles of every sample at a time, each block holding about as
    /// many bytes as `columns` tangents (the held route's mean, bit for bit).
    /// Memory: `columns` tangents, the `n x n` Gram matrix and one batch.
    /// [`FitRoute::bounded`] picks it or the sketch.
    Blocked {
        /// Samples whose tangents are held at a time (at least 1).
        columns: usize,
    },
}

/// # Choosing a bounded-memory route
impl FitRoute {
    /// The route of bounded memory for `samples` samples and `components`
    /// directions with `sketch`: the exact [`FitRoute::Blocked`] fit in
    /// blocks of `2 (components + sketch.oversampling)` samples (as many
    /// numbers as the sketch's two `d x l` matrices) when its PGA takes no
    /// more passes than the sketch's (`ceil(n / columns) + 1 <=
    /// sketch.power_iterations + 2`), else [`FitRoute::Sketched`]. The
    /// blocked route's Gram matrix grows as `n^2`, which this bound keeps
    /// small (`n <= 2 l (q + 1)`).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::FitRoute;
    /// let sketch = lie_stats::SketchOptions::default(); // l = k + 30, q = 2
    /// // 493 samples, 100 directions: blocks of 260, 2 + 1 passes <= 4.
    /// assert_eq!(FitRoute::bounded(493, 100, &sketch), FitRoute::Blocked { columns: 260 });
    /// // 20,000 samples: 78 passes would be needed; the sketch takes 4.
    /// assert_eq!(FitRoute::bounded(20_000, 100, &sketch), FitRoute::Sketched(sketch));
    /// ```
    ///
    /// # Panics
    /// Never.
    pub fn bounded(samples: usize, components: usize, sketch: &SketchOptions) -> FitRoute {
        let columns = 2 * components.saturating_add(sketch.oversampling).max(1);
        // ceil(n / columns) Gram passes and one for the directions, against
        // the sketch's q + 2.
        let sketch_passes = sketch.power_iterations.saturating_add(2);
        match samples.div_ceil(columns) < sketch_passes {
            true => FitRoute::Blocked { columns },
            false => FitRoute::Sketched(*sketch),
        }
    }

    /// The step the route's Lie mean takes best: Newton's for the sketched
    /// route, whose mean takes a pass over the samples per iteration (it
    /// reaches the tolerance in a half to a third of the fixed step's
    /// passes on posed bodies: docs/math.md, section 14c); the fixed step for the
    /// others, whose iterations run in memory through the mesh kernels
    /// (the only step those take).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::FitRoute;
    /// use lie_stats::MeanStep;
    /// let sketch = lie_stats::SketchOptions::default();
    /// assert_eq!(FitRoute::Sketched(sketch).mean_step(), MeanStep::Newton);
    /// assert_eq!(FitRoute::Held.mean_step(), MeanStep::Fixed);
    /// ```
    ///
    /// # Panics
    /// Never.
    pub fn mean_step(&self) -> MeanStep {
        match self {
            FitRoute::Sketched(_) => MeanStep::Newton,
            FitRoute::Held | FitRoute::Blocked { .. } => MeanStep::Fixed,
        }
    }
}

/// That a Lie fit's mean step is one its route takes: the held and blocked
/// routes' means iterate through the mesh kernels, which give no Jacobians.
pub(super) fn check_mean_step(options: &ModelOptions) -> Result<(), ModelError> {
    let kernels_mean = !matches!(options.route, FitRoute::Sketched(_));
    if options.encoding == Encoding::Lie && kernels_mean && options.mean.step == MeanStep::Newton {
        return Err(invalid_option(
            options.encoding,
            "the Newton step of the mean is the sketched route's (its mean by passes); \
             the held and blocked routes' mean takes the fixed step (MeanStep::Fixed)"
                .to_string(),
        ));
    }
    Ok(())
}

impl ModelOptions {
    /// The defaults (Frobenius metric, default mean iteration) for an
    /// encoding and component count.
    ///
    /// # Example
    ///
    /// ```
    /// let o = lie_shapes::ModelOptions::new(lie_shapes::Encoding::Lie, lie_stats::ComponentCount::All);
    /// assert_eq!(o.metric, lie_groups::Metric::frobenius());
    /// assert_eq!(o.storage, lie_stats::TangentStorage::F64);
    /// ```
    pub fn new(encoding: Encoding, components: ComponentCount) -> Self {
        ModelOptions {
            encoding,
            components,
            metric: Metric::frobenius(),
            mean: MeanOptions::default(),
            storage: TangentStorage::F64,
            route: FitRoute::Held,
            coefficients: false,
        }
    }

    /// These options on `route`, the mean taking the step the route takes
    /// best ([`FitRoute::mean_step`]: Newton's for the sketched route).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, FitRoute, ModelOptions};
    /// let sketched = FitRoute::Sketched(lie_stats::SketchOptions::default());
    /// let o = ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::Count(5)).with_route(sketched);
    /// assert_eq!((o.route, o.mean.step), (sketched, lie_stats::MeanStep::Newton));
    /// ```
    ///
    /// # Panics
    /// Never.
    #[must_use]
    pub fn with_route(self, route: FitRoute) -> Self {
        let mut options = ModelOptions { route, ..self };
        options.mean.step = route.mean_step();
        options
    }
}

/// The fitted statistics of a [`ShapeModel`]: PGA in `GT^N` for the Lie
/// encoding, PCA (the same code on `R^(9N)`) for the Euclidean ones.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum ModelStatistics {
    /// The Lie encoding's principal geodesic analysis.
    Lie(Pga<Power<GT>, MeshKernels>),
    /// A Euclidean encoding's principal component analysis.
    Euclidean(Pga<Rn>),
}

/// Runs `$body` with `$p` bound to the fitted statistics of either encoding:
/// the two arms are one piece of code, type-checked for each group.
macro_rules! with_statistics {
    ($statistics:expr, $p:ident => $body:expr) => {
        match $statistics {
            ModelStatistics::Lie($p) => $body,
            ModelStatistics::Euclidean($p) => $body,
        }
    };
}
// For the child modules (declared above the macro).
use with_statistics;

/// What the statistics' groups have in common here: their elements come from
/// meshes through an encoder and go back to per-triangle matrices.
trait ModelSpace: LieGroupExt<Scalar = f64> + Factored {
    /// The kernels the statistics run the samples through.
    type Kernels: Kernels<Self>;
    fn encode(encoder: &MeshEncoder, mesh: &Mesh) -> Result<Self, crate::DeformationError>;
    fn matrices(&self, encoder: &MeshEncoder) -> Result<Vec<Matrix3<f64>>, ModelError>;
    /// The samples of encodings into this space (an error for the other).
    fn take(encoded: EncodedMeshes) -> Result<Vec<Self>, ModelError>;
}

impl ModelSpace for Power<GT> {
    type Kernels = MeshKernels;
    fn encode(encoder: &MeshEncoder, mesh: &Mesh) -> Result<Self, crate::DeformationError> {
        encoder.encode_lie(mesh)
    }
    fn take(encoded: EncodedMeshes) -> Result<Vec<Self>, ModelError> {
        match encoded {
            EncodedMeshes::Lie(samples) => Ok(samples),
            other => Err(mismatch(Encoding::Lie, &other)),
        }
    }
    fn matrices(&self, encoder: &MeshEncoder) -> Result<Vec<Matrix3<f64>>, ModelError> {
        encoder
            .deformation()
            .decode(self)
            .map_err(ModelError::Decode)
    }
}

impl ModelSpace for Rn {
    type Kernels = ScalarKernels;
    fn encode(encoder: &MeshEncoder, mesh: &Mesh) -> Result<Self, crate::DeformationError> {
        encoder.encode_euclidean(mesh)
    }
    fn take(encoded: EncodedMeshes) -> Result<Vec<Self>, ModelError> {
        match encoded {
            EncodedMeshes::Euclidean(samples) => Ok(samples),
            other => Err(mismatch(Encoding::LieMatrices, &other)),
        }
    }
    fn matrices(&self, _: &MeshEncoder) -> Result<Vec<Matrix3<f64>>, ModelError> {
        Ok(vector_matrices(self.vector()))
    }
}

/// How many meshes are encoded, projected or synthesized at a time in the
/// batched maps (bounds the memory of one batch).
pub(crate) const BATCH: usize = 64;

/// A statistical shape model of registered meshes.
///
/// # Example
///
/// ```
/// use lie_shapes::{Encoding, Mesh, ShapeModel};
/// use lie_stats::ComponentCount;
/// use nalgebra::Vector3;
///
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
/// )?;
/// let meshes: Vec<Mesh> = (0..5)
///     .map(|k| template.with_vertices(template.vertices().iter().map(|v| v * (1.0 + 0.1 * k as f64)).collect()))
///     .collect::<Result<_, _>>()?;
/// let model = ShapeModel::fit(lie_shapes::MeshEncoder::new(&template, Encoding::Lie)?, &meshes, &lie_shapes::ModelOptions::new(Encoding::Lie, ComponentCount::All))?.model;
/// let rebuilt = model.reconstruct(&meshes[3], model.component_count())?;
/// assert!(lie_shapes::rms_edge_error(&rebuilt, &meshes[3])? < 1e-9);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Clone, Debug)]
pub struct ShapeModel {
    encoder: MeshEncoder,
    reconstructor: Reconstructor,
    statistics: ModelStatistics,
    /// A Euclidean model's mean mesh and direction vertex fields, built on
    /// the first synthesis of meshes.
    linear: std::sync::OnceLock<linear::LinearMeshes>,
}

/// # Fitting
impl ShapeModel {
    /// Fits a model of `samples` (see [`Samples`]: meshes, encoded all at
    /// once or a batch at a time as the fit goes, mesh files, or encodings)
    /// against the encoder's template, by `options.route`: the mean
    /// (Karcher in `GT^N_t`, each triangle converging on its own;
    /// arithmetic in `R^(9 N_t)`) and the principal directions (PGA, or PCA
    /// by the same code on `Rn`), with every mesh's coefficients when
    /// `options.coefficients` asks for them.
    ///
    /// Held samples ([`Samples::Meshes`], [`Samples::Encoded`],
    /// [`Samples::Owned`]) fit exactly ([`FitRoute::Held`]). Streamed ones
    /// ([`Samples::Streamed`], [`Samples::Files`]) take every route: the
    /// mean from a first pass (for the Lie encoding one block of triangles
    /// of every mesh at a time, converged triangle by triangle as
    /// [`lie_stats::karcher_mean_of_power`] does; the arithmetic mean of each
    /// batch's vectors for the Euclidean ones), then the fit of batches
    /// encoded again; their model and coefficients are those of the held
    /// samples, bit for bit (a Euclidean mean is summed in mesh order both
    /// ways). With [`FitRoute::Sketched`], nothing grows with the mesh count
    /// but the coefficients: the Lie mean takes one pass over the meshes
    /// per Karcher iteration, and the PGA is the sketched one
    /// ([`lie_stats::PgaRoute::Sketched`], `power_iterations + 2` more
    /// passes), which approximates the exact fit within the bound of
    /// `docs/math.md` (the sketched PGA). [`FitRoute::Blocked`] is exact in
    /// bounded memory.
    ///
    /// # Errors
    /// [`ModelError::EncodingMismatch`] when the encoder's encoding or the
    /// samples' space is not `options.encoding`'s,
    /// [`ModelError::MetricWeights`] for a metric of the wrong size,
    /// [`ModelError::Deformation`] naming the mesh that cannot be encoded
    /// (for a streamed Lie fit, the first in the first block of triangles
    /// that has one), [`ModelError::Mesh`] for a file that cannot be read
    /// or parsed and [`ModelError::MeshFile`] for one that cannot be
    /// encoded, the statistics' [`lie_stats::StatsError::InvalidOption`]
    /// for a route the samples cannot take (`options.route` sketched or
    /// blocked on held samples), a mean step the route does not take, or a
    /// sketched fit without a count of components, and the statistics'
    /// errors (fewer than two meshes, too many components, a mean that does
    /// not converge).
    ///
    /// # Panics
    /// Never on valid input; a [`Samples::Streamed`] function of the
    /// batches that panics unwinds through it.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes: Vec<_> = (1..4).map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect())).collect::<Result<_, _>>()?;
    /// let options = ModelOptions {
    ///     metric: lie_groups::Metric::coordinate(),
    ///     ..ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::Count(1))
    /// };
    /// let encoder = MeshEncoder::new(&template, Encoding::Lie)?;
    /// let model = ShapeModel::fit(encoder.clone(), &meshes, &options)?.model;
    /// // Scales 1, 2, 3: the Karcher mean is their geometric mean, 6^(1/3).
    /// let mean = model.mean_mesh()?;
    /// assert!((mean.size() / template.size() - 6f64.cbrt()).abs() < 1e-9);
    /// // Encodings handed over, with every mesh's coefficients.
    /// let with = ModelOptions { coefficients: true, ..options };
    /// let fit = ShapeModel::fit(encoder.clone(), encoder.encode_all(&meshes)?, &with)?;
    /// assert_eq!(fit.model.eigenvalues(), model.eigenvalues());
    /// let coefficients = fit.coefficients.expect("asked for");
    /// approx::assert_relative_eq!(coefficients[2][0], model.project(&meshes[2])?[0], epsilon = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn fit<'a>(
        encoder: MeshEncoder,
        samples: impl Into<Samples<'a>>,
        options: &ModelOptions,
    ) -> Result<ModelFit, ModelError> {
        // Held samples' coefficients are computed only when asked for; the
        // streamed fits compute them always, and drop them when not asked.
        let (model, coefficients) = match samples.into() {
            Samples::Meshes(meshes) => {
                // Refused before every mesh is encoded.
                check_encoder(&encoder, options)?;
                check_held_route(options)?;
                let samples = encoder.encode_all(meshes)?;
                return Self::fit_held(encoder, Held::Borrowed(&samples), options);
            }
            Samples::Encoded(samples) => {
                return Self::fit_held(encoder, Held::Borrowed(samples), options);
            }
            Samples::Owned(samples) => {
                return Self::fit_held(encoder, Held::Owned(samples), options);
            }
            Samples::Streamed { meshes, each_batch } => {
                let mut ignore = |_: &EncodedMeshes| {};
                let each_batch = each_batch.unwrap_or(&mut ignore);
                let (model, c) =
                    Self::fit_and_project_source(encoder, &Meshes(meshes), options, each_batch)?;
                (model, Some(c))
            }
            Samples::Files(paths) => {
                let files = streamed::Files(paths);
                let (model, c) = Self::fit_and_project_source(encoder, &files, options, |_| {})?;
                (model, Some(c))
            }
        };
        Ok(ModelFit {
            model,
            coefficients: coefficients.filter(|_| options.coefficients),
        })
    }

    /// The exact fit of held encodings (each owned one dropped once its
    /// tangent is stored), with their coefficients when asked for.
    fn fit_held(
        encoder: MeshEncoder,
        samples: Held<'_>,
        options: &ModelOptions,
    ) -> Result<ModelFit, ModelError> {
        check_encodings(&encoder, samples.encodings(), options)?;
        let (statistics, coefficients) = match samples {
            Held::Borrowed(EncodedMeshes::Lie(samples)) => {
                let mean = lie_mean(samples, options)?;
                let fit = Pga::fit(&samples[..], &pga_options(options, Some(mean)))?;
                (ModelStatistics::Lie(fit.pga), fit.coefficients)
            }
            Held::Borrowed(EncodedMeshes::Euclidean(samples)) => {
                let mean = euclidean_mean(samples)?;
                let fit = Pga::fit(&samples[..], &pga_options(options, mean))?;
                (ModelStatistics::Euclidean(fit.pga), fit.coefficients)
            }
            Held::Owned(EncodedMeshes::Lie(samples)) => {
                let mean = lie_mean(&samples, options)?;
                let fit = Pga::fit(samples, &pga_options(options, Some(mean)))?;
                (ModelStatistics::Lie(fit.pga), fit.coefficients)
            }
            Held::Owned(EncodedMeshes::Euclidean(samples)) => {
                let mean = euclidean_mean(&samples)?;
                let fit = Pga::fit(samples, &pga_options(options, mean))?;
                (ModelStatistics::Euclidean(fit.pga), fit.coefficients)
            }
        };
        let model = Self::from_parts(encoder, statistics)?;
        Ok(ModelFit {
            model,
            coefficients,
        })
    }

    /// A model from its encoder and fitted statistics (the fits and the
    /// saved-model reader).
    pub(crate) fn from_parts(
        encoder: MeshEncoder,
        statistics: ModelStatistics,
    ) -> Result<Self, ModelError> {
        Ok(ShapeModel {
            reconstructor: Reconstructor::new(encoder.template())?,
            encoder,
            statistics,
            linear: std::sync::OnceLock::new(),
        })
    }
}

/// # What the model holds
impl ShapeModel {
    /// The encoding.
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes = vec![template.clone(), template.with_vertices(template.vertices().iter().map(|v| 2.0 * v).collect())?];
    /// let model = lie_shapes::ShapeModel::fit(lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::Lie)?, &meshes, &lie_shapes::ModelOptions::new(lie_shapes::Encoding::Lie, lie_stats::ComponentCount::All))?.model;
    /// assert_eq!(model.encoding(), lie_shapes::Encoding::Lie);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn encoding(&self) -> Encoding {
        self.encoder.encoding()
    }

    /// The template mesh.
    pub fn template(&self) -> &Mesh {
        self.encoder.template()
    }

    /// The encoder of meshes into the model's space.
    pub fn encoder(&self) -> &MeshEncoder {
        &self.encoder
    }

    /// The least-squares reconstruction of the template's topology.
    pub fn reconstructor(&self) -> &Reconstructor {
        &self.reconstructor
    }

    /// The fitted statistics (mean, directions, variances).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::ModelStatistics;
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes = vec![template.clone(), template.with_vertices(template.vertices().iter().map(|v| 2.0 * v).collect())?];
    /// let model = lie_shapes::ShapeModel::fit(lie_shapes::MeshEncoder::new(&template, lie_shapes::Encoding::Lie)?, &meshes, &lie_shapes::ModelOptions::new(lie_shapes::Encoding::Lie, lie_stats::ComponentCount::All))?.model;
    /// let ModelStatistics::Lie(pga) = model.statistics() else { panic!("a Lie model has PGA") };
    /// assert_eq!(pga.mean().factors().len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn statistics(&self) -> &ModelStatistics {
        &self.statistics
    }

    /// The metric of the model's tangent space.
    pub fn metric(&self) -> &Metric<f64> {
        with_statistics!(&self.statistics, p => p.metric())
    }

    /// The number of principal directions.
    pub fn component_count(&self) -> usize {
        with_statistics!(&self.statistics, p => p.components().len())
    }

    /// The variance along each direction, decreasing.
    pub fn eigenvalues(&self) -> Vec<f64> {
        with_statistics!(&self.statistics, p => p.eigenvalues().to_vec())
    }

    /// The total variance of the fitted meshes in this encoding's space.
    pub fn total_variance(&self) -> f64 {
        with_statistics!(&self.statistics, p => p.total_variance())
    }

    /// The standard deviation along each direction.
    pub fn standard_deviations(&self) -> Vec<f64> {
        self.eigenvalues().iter().map(|v| v.sqrt()).collect()
    }
}

/// Held encodings: borrowed, or owned (each dropped once fitted).
enum Held<'a> {
    Borrowed(&'a EncodedMeshes),
    Owned(EncodedMeshes),
}

impl Held<'_> {
    fn encodings(&self) -> &EncodedMeshes {
        match self {
            Held::Borrowed(samples) => samples,
            Held::Owned(samples) => samples,
        }
    }
}

/// The PGA options of a model's options for held samples (with the mean,
/// when computed apart): the exact route, the coefficients when asked for.
fn pga_options<G: ModelSpace>(
    options: &ModelOptions,
    mean: Option<G>,
) -> PgaOptions<G, G::Kernels> {
    PgaOptions {
        components: options.components,
        metric: options.metric.clone(),
        mean,
        mean_options: MeanOptions::default(),
        storage: options.storage,
        kernels: G::Kernels::default(),
        route: lie_stats::PgaRoute::Exact,
        coefficients: options.coefficients,
    }
}

/// That the encoder and the samples are of `options.encoding`.
fn check_encodings(
    encoder: &MeshEncoder,
    samples: &EncodedMeshes,
    options: &ModelOptions,
) -> Result<(), ModelError> {
    check_encoder(encoder, options)?;
    let lie = matches!(samples, EncodedMeshes::Lie(_));
    if lie != (options.encoding == Encoding::Lie) {
        return Err(mismatch(options.encoding, samples));
    }
    check_held_route(options)
}

/// That a fit of held encodings is asked for the held route: they are
/// already all in memory, where the sketch would only approximate what the
/// exact fit computes.
fn check_held_route(options: &ModelOptions) -> Result<(), ModelError> {
    check_mean_step(options)?;
    match options.route {
        FitRoute::Held => Ok(()),
        FitRoute::Sketched(_) | FitRoute::Blocked { .. } => Err(invalid_option(
            options.encoding,
            "options.route: the sketched and blocked routes are for samples streamed \
             (Samples::Streamed, Samples::Files); held encodings fit exactly (FitRoute::Held)"
                .to_string(),
        )),
    }
}

/// The statistics' [`lie_stats::StatsError::InvalidOption`] in the space
/// of `encoding`.
fn invalid_option(encoding: Encoding, message: String) -> ModelError {
    match encoding {
        Encoding::Lie => lie_stats::StatsError::<Power<GT>>::InvalidOption(message).into(),
        _ => lie_stats::StatsError::<Rn>::InvalidOption(message).into(),
    }
}

/// That the encoder is of `options.encoding`.
fn check_encoder(encoder: &MeshEncoder, options: &ModelOptions) -> Result<(), ModelError> {
    if encoder.encoding() != options.encoding {
        return Err(ModelError::EncodingMismatch {
            expected: options.encoding.name(),
            found: encoder.encoding().name(),
        });
    }
    let dimension = encoder
        .encoding()
        .tangent_dimension(encoder.template().triangle_count());
    check_metric(&options.metric, dimension)
}

/// Refuses a diagonal metric whose weight count does not divide the tangent
/// dimension (the statistics would panic on it).
pub(crate) fn check_metric(metric: &Metric<f64>, dimension: usize) -> Result<(), ModelError> {
    match metric.diagonal_weights() {
        Some(w) if w.is_empty() || !dimension.is_multiple_of(w.len()) => {
            Err(ModelError::MetricWeights {
                weights: w.len(),
                dimension,
            })
        }
        _ => Ok(()),
    }
}

/// The Karcher mean of a Lie model's samples, each triangle converging on
/// its own (far faster on meshes than the joint iteration).
fn lie_mean(samples: &[Power<GT>], options: &ModelOptions) -> Result<Power<GT>, ModelError> {
    let mean_options = lie_mean_options(options);
    Ok(lie_stats::karcher_mean_of_power(samples, None, &mean_options, &MeshKernels)?.mean)
}

/// The arithmetic mean of a Euclidean model's samples, as the fit of
/// meshes encoded batch by batch computes it (`None` below two samples,
/// which the fit refuses).
fn euclidean_mean(samples: &[Rn]) -> Result<Option<Rn>, ModelError> {
    if samples.len() < 2 {
        return Ok(None);
    }
    Ok(Some(streamed::VectorMean::of(samples)?))
}

/// The options of a Lie model's mean: the model's, in the model's metric.
fn lie_mean_options(options: &ModelOptions) -> MeanOptions<Power<GT>> {
    MeanOptions {
        metric: options.metric.clone(),
        ..options.mean.clone()
    }
}

/// The coefficients of samples, [`BATCH`] at a time.
fn project_in_batches<G: ModelSpace>(
    pga: &Pga<G, G::Kernels>,
    samples: &[G],
) -> Result<Vec<Vec<f64>>, ModelError>
where
    ModelError: From<lie_stats::StatsError<G>>,
{
    let batch = pga.batch();
    let mut out = Vec::with_capacity(samples.len());
    for chunk in samples.chunks(BATCH) {
        out.extend(batch.project(chunk)?);
    }
    Ok(out)
}

/// The error for samples of the other kind than `encoding` needs.
fn mismatch(encoding: Encoding, samples: &EncodedMeshes) -> ModelError {
    space_mismatch(
        encoding == Encoding::Lie,
        matches!(samples, EncodedMeshes::Lie(_)),
    )
}

/// The error for samples of one space given where another is needed
/// (each `GT^N` when its flag is set, else `R^(9N)`).
fn space_mismatch(expected_lie: bool, found_lie: bool) -> ModelError {
    let space = |lie: bool| {
        if lie {
            "points of GT^N"
        } else {
            "vectors of R^(9N)"
        }
    };
    ModelError::EncodingMismatch {
        expected: space(expected_lie),
        found: space(found_lie),
    }
}

/// The model's own error or that of a caller's function, in a map that
/// runs both.
enum Failure<E> {
    Model(ModelError),
    Use(E),
}

impl<E: From<ModelError>> Failure<E> {
    /// The caller's error type.
    fn into_error(self) -> E {
        match self {
            Failure::Model(e) => E::from(e),
            Failure::Use(e) => e,
        }
    }
}

impl<E, G: std::fmt::Debug> From<lie_stats::StatsError<G>> for Failure<E>
where
    ModelError: From<lie_stats::StatsError<G>>,
{
    fn from(e: lie_stats::StatsError<G>) -> Self {
        Failure::Model(e.into())
    }
}

/// Encodes `meshes` into the statistics' group (the mesh at `i` is number
/// `first + i` in errors).
fn encode_as<G: ModelSpace>(
    _: &Pga<G, G::Kernels>,
    encoder: &MeshEncoder,
    meshes: &[Mesh],
    first: usize,
) -> Result<Vec<G>, ModelError> {
    try_map_each(meshes, |i, m| {
        G::encode(encoder, m).map_err(|source| ModelError::Deformation {
            mesh: first + i,
            source,
        })
    })
}

/// # Projection and synthesis
impl ShapeModel {
    /// The coefficients of a mesh on the principal directions.
    ///
    /// # Errors
    /// [`ModelError::Encode`] when the mesh cannot be encoded.
    pub fn project(&self, mesh: &Mesh) -> Result<Vec<f64>, ModelError> {
        with_statistics!(&self.statistics, p => {
            let g = ModelSpace::encode(&self.encoder, mesh).map_err(ModelError::Encode)?;
            Ok(p.project(&g)?)
        })
    }

    /// The model's maps of many meshes at once, by matrix products over
    /// blocks of meshes ([`ModelBatch::project`], [`ModelBatch::synthesize`]:
    /// the same numbers as [`ShapeModel::project`] and
    /// [`ShapeModel::synthesize`] of each, up to rounding, far faster for
    /// many meshes).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Encoding, MeshEncoder, ModelOptions, ShapeModel};
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes: Vec<_> = (1..4).map(|k| template.with_vertices(template.vertices().iter().map(|v| v * k as f64).collect())).collect::<Result<_, _>>()?;
    /// let encoder = MeshEncoder::new(&template, Encoding::SumnerPopovic)?;
    /// let samples = encoder.encode_all(&meshes)?;
    /// let options = ModelOptions::new(Encoding::SumnerPopovic, lie_stats::ComponentCount::All);
    /// let model = ShapeModel::fit(encoder, &samples, &options)?.model;
    /// assert_eq!(model.batch().project(&samples)?, model.batch().project(&meshes)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    ///
    /// # Panics
    /// Never.
    pub fn batch(&self) -> ModelBatch<'_> {
        ModelBatch { model: self }
    }

    /// [`ModelBatch::project`] of Lie samples held elsewhere,
    /// without a copy into [`EncodedMeshes`].
    pub(crate) fn project_lie(&self, samples: &[Power<GT>]) -> Result<Vec<Vec<f64>>, ModelError> {
        match &self.statistics {
            ModelStatistics::Lie(p) => project_in_batches(p, samples),
            ModelStatistics::Euclidean(_) => Err(space_mismatch(false, true)),
        }
    }

    /// The per-triangle matrices `Q_t` of coefficients (`mu exp(sum a_k V_k)`
    /// decoded, or the mean matrices plus `sum a_k V_k`).
    ///
    /// # Errors
    /// The statistics' error for more coefficients than directions or a
    /// non-finite one; [`ModelError::Decode`] when the synthesized element
    /// leaves the floating-point range.
    pub fn matrices(&self, coefficients: &[f64]) -> Result<Vec<Matrix3<f64>>, ModelError> {
        with_statistics!(&self.statistics, p => p.synthesize(coefficients)?.matrices(&self.encoder))
    }

    /// The mesh of coefficients: [`ShapeModel::matrices`], then the
    /// least-squares reconstruction (centred on the template's centroid).
    ///
    /// # Errors
    /// As [`ShapeModel::matrices`], and the reconstruction's.
    pub fn synthesize(&self, coefficients: &[f64]) -> Result<Mesh, ModelError> {
        Ok(self
            .reconstructor
            .reconstruct(&self.matrices(coefficients)?)?)
    }

    /// The meshes of many coefficient lists, each handed to `measure` with
    /// its index and its per-triangle matrices as it is made (see
    /// [`MeshSynthesis::WithMatrices`]).
    fn meshes_with_matrices<R: Send, E: From<ModelError> + Send>(
        &self,
        coefficients: &[&[f64]],
        measure: impl Fn(usize, &[Matrix3<f64>], Mesh) -> Result<R, E> + Sync + Send,
    ) -> Result<Vec<R>, E> {
        if let ModelStatistics::Euclidean(pca) = &self.statistics {
            return self.synthesize_linear(pca, coefficients, measure);
        }
        self.meshes_many_with(coefficients, |_, _| Ok(()), measure)
    }

    /// [`ShapeModel::meshes_with_matrices`] of a Euclidean model: each mesh
    /// from the mean's mesh and the directions' vertex fields by one matrix
    /// product per block (`model/linear.rs`), without a solve.
    fn synthesize_linear<R: Send, E: From<ModelError> + Send>(
        &self,
        pca: &Pga<Rn>,
        coefficients: &[&[f64]],
        measure: impl Fn(usize, &[Matrix3<f64>], Mesh) -> Result<R, E> + Sync + Send,
    ) -> Result<Vec<R>, E> {
        let linear = self.linear_meshes(pca)?;
        let mut vertices = faer::Mat::<f64>::zeros(0, 0);
        let made = pca.batch().synthesize(
            coefficients,
            Synthesis::Blocks(&mut |first, lists, elements| {
                linear.vertices_into(lists, &mut vertices);
                let vertices = &vertices;
                try_map_each(&elements, |i, g| {
                    let matrices = g.matrices(&self.encoder).map_err(Failure::Model)?;
                    let mesh = self.vertex_mesh(vertices, i).map_err(Failure::Model)?;
                    measure(first + i, &matrices, mesh).map_err(Failure::Use)
                })
            }),
        );
        made.map_err(Failure::into_error)
    }

    /// [`ShapeModel::meshes_with_matrices`] for a measure that needs no
    /// matrices ([`MeshSynthesis::Each`]): a Euclidean model's meshes then
    /// come from its vertex fields alone, with no element synthesized (a
    /// third of the work of a held-out Table 1 cell's). The same meshes,
    /// bit for bit.
    fn meshes_only<R: Send, E: From<ModelError> + Send>(
        &self,
        coefficients: &[&[f64]],
        measure: impl Fn(usize, Mesh) -> Result<R, E> + Sync + Send,
    ) -> Result<Vec<R>, E> {
        let ModelStatistics::Euclidean(pca) = &self.statistics else {
            return self.meshes_with_matrices(coefficients, |i, _, mesh| measure(i, mesh));
        };
        let linear = self.linear_meshes(pca)?;
        let batch = pca.batch();
        let mut out = Vec::with_capacity(coefficients.len());
        let mut vertices = faer::Mat::<f64>::zeros(0, 0);
        for (b, lists) in coefficients.chunks(BATCH).enumerate() {
            let first = b * BATCH;
            batch
                .check_coefficients(lists, first)
                .map_err(|e| E::from(e.into()))?;
            linear.vertices_into(lists, &mut vertices);
            let vertices = &vertices;
            out.extend(try_map_indices(lists.len(), |i| {
                measure(first + i, self.vertex_mesh(vertices, i)?)
            })?);
        }
        Ok(out)
    }

    /// The Euclidean model's vertex fields, made on first use.
    fn linear_meshes(&self, pca: &Pga<Rn>) -> Result<&linear::LinearMeshes, ModelError> {
        Ok(match self.linear.get() {
            Some(linear) => linear,
            None => {
                let built = linear::LinearMeshes::new(self, pca)?;
                self.linear.get_or_init(|| built)
            }
        })
    }

    /// The mesh of column `i` of [`linear::LinearMeshes::vertices_into`]'s output.
    fn vertex_mesh(&self, vertices: &faer::Mat<f64>, i: usize) -> Result<Mesh, ModelError> {
        let points = vertices
            .col_as_slice(i)
            .chunks_exact(3)
            .map(|p| nalgebra::Vector3::new(p[0], p[1], p[2]))
            .collect();
        Ok(self.template().with_vertices(points)?)
    }

    /// The meshes of many coefficient lists (batched by matrix products, as
    /// [`ModelBatch::synthesize`]): each list's per-triangle
    /// matrices, changed in place by `adjust(i, matrices)` (a pose, say),
    /// reconstructed four side by side ([`Reconstructor::reconstruct_many`])
    /// and handed to `measure(i, matrices, mesh)`, in parallel; the results
    /// in order, or the first error (in index order within a block, blocks
    /// in order).
    pub(crate) fn meshes_many_with<R: Send, E: From<ModelError> + Send>(
        &self,
        coefficients: &[&[f64]],
        adjust: impl Fn(usize, &mut [Matrix3<f64>]) -> Result<(), E> + Sync + Send,
        measure: impl Fn(usize, &[Matrix3<f64>], Mesh) -> Result<R, E> + Sync + Send,
    ) -> Result<Vec<R>, E> {
        match &self.statistics {
            // From each tangent straight to the triangles' matrices (one
            // kernel pass: no mesh of elements between); a list whose
            // element leaves the range takes the staged path, which names
            // what failed as a single synthesis does.
            ModelStatistics::Lie(p) => {
                let batch = p.batch();
                let (mean, frames) = self.framed_mean(p).map_err(E::from)?;
                let backend = lie_groups::batch::Backend::best();
                let framed_matrices = |x: &[f64], q: &mut Vec<Matrix3<f64>>| {
                    mean.exp_matrices_in_frames_into(&frames, x, q, backend)
                        .is_ok()
                };
                self.meshes_from_tangents(&batch, coefficients, framed_matrices, adjust, measure)
            }
            ModelStatistics::Euclidean(p) => {
                let staged_only = |_: &[f64], _: &mut Vec<Matrix3<f64>>| false;
                self.meshes_from_tangents(&p.batch(), coefficients, staged_only, adjust, measure)
            }
        }
    }

    /// [`ShapeModel::meshes_many_with`] from the block's tangents: block by
    /// block, groups of [`crate::reconstruction::SIDE_BY_SIDE`] lists in
    /// parallel; each tangent's matrices by `fast(tangent, matrices)` where
    /// it returns true, else by the staged path (the element `mu exp(x)`,
    /// checked and named, then its matrices); each list's matrices adjusted,
    /// the group reconstructed side by side and each mesh measured.
    fn meshes_from_tangents<G, R: Send, E: From<ModelError> + Send>(
        &self,
        batch: &lie_stats::PgaBatch<'_, G, G::Kernels>,
        coefficients: &[&[f64]],
        fast: impl Fn(&[f64], &mut Vec<Matrix3<f64>>) -> bool + Sync + Send,
        adjust: impl Fn(usize, &mut [Matrix3<f64>]) -> Result<(), E> + Sync + Send,
        measure: impl Fn(usize, &[Matrix3<f64>], Mesh) -> Result<R, E> + Sync + Send,
    ) -> Result<Vec<R>, E>
    where
        G: ModelSpace,
        ModelError: From<lie_stats::StatsError<G>>,
    {
        let side = crate::reconstruction::SIDE_BY_SIDE;
        let made = batch.synthesize(
            coefficients,
            Synthesis::Tangents(&mut |first, _, tangents| {
                let groups: Vec<&[&[f64]]> = tangents.chunks(side).collect();
                let measured = try_map_each(&groups, |g, group| {
                    let start = first + g * side;
                    let mut lists = Vec::with_capacity(group.len());
                    for (k, x) in group.iter().enumerate() {
                        let mut q = Vec::new();
                        if !fast(x, &mut q) {
                            q = batch
                                .element(x, start + k)?
                                .matrices(&self.encoder)
                                .map_err(Failure::Model)?;
                        }
                        adjust(start + k, &mut q).map_err(Failure::Use)?;
                        lists.push(q);
                    }
                    let views: Vec<&[Matrix3<f64>]> = lists.iter().map(|q| &q[..]).collect();
                    let meshes = self.reconstructor.reconstruct_many(&views);
                    let mut results = Vec::with_capacity(lists.len());
                    for (k, (mesh, q)) in meshes.into_iter().zip(&lists).enumerate() {
                        let mesh = mesh.map_err(|e| Failure::Model(e.into()))?;
                        results.push(measure(start + k, q, mesh).map_err(Failure::Use)?);
                    }
                    Ok::<_, Failure<E>>(results)
                })?;
                Ok(measured.into_iter().flatten().collect())
            }),
        );
        made.map_err(Failure::into_error)
    }

    /// The Lie model's mean with each triangle's canonical frame, as
    /// batches, for synthesis in one pass
    /// (`GtBatch::exp_matrices_in_frames_into`).
    fn framed_mean(
        &self,
        pga: &Pga<Power<GT>, MeshKernels>,
    ) -> Result<(GtBatch, So3Batch), ModelError> {
        let frames: Vec<SO3> = self
            .encoder
            .deformation()
            .canonical()
            .iter()
            .map(|c| SO3::from_matrix_unchecked(*c.rotation()))
            .collect();
        // The one failure: the sizes, named as decoding names them.
        if frames.len() != pga.mean().len() {
            return Err(ModelError::Decode(crate::DeformationError::SizeMismatch {
                what: "deformation factors (one per template triangle)",
                expected: frames.len(),
                found: pga.mean().len(),
            }));
        }
        Ok((GtBatch::from(pga.mean()), So3Batch::from_elements(&frames)))
    }

    /// A mesh rebuilt from its first `k` coefficients.
    ///
    /// # Errors
    /// As [`ShapeModel::project`] and [`ShapeModel::synthesize`].
    pub fn reconstruct(&self, mesh: &Mesh, k: usize) -> Result<Mesh, ModelError> {
        let coefficients = self.project(mesh)?;
        self.synthesize(&coefficients[..k.min(coefficients.len())])
    }

    /// The mean shape (all coefficients zero).
    ///
    /// # Errors
    /// The reconstruction's.
    pub fn mean_mesh(&self) -> Result<Mesh, ModelError> {
        self.synthesize(&[])
    }
}

/// # Geodesics between meshes
impl ShapeModel {
    /// The geodesic distance in `GT^N` between two meshes of the model's
    /// topology (whatever the model's encoding).
    ///
    /// # Errors
    /// As [`geodesic_distance`].
    pub fn geodesic_distance(&self, a: &Mesh, b: &Mesh) -> Result<f64, ModelError> {
        geodesic_distance(self.encoder.deformation(), a, b)
    }

    /// The geodesic between two meshes, made one mesh at a time.
    ///
    /// # Errors
    /// As [`GeodesicPath::new`].
    pub fn geodesic(&self, a: &Mesh, b: &Mesh) -> Result<GeodesicPath<'_>, ModelError> {
        GeodesicPath::new(self.encoder.deformation(), a, b)
    }

    /// [`interpolate_meshes`] with the model's template and reconstruction.
    ///
    /// # Errors
    /// As [`interpolate_meshes`].
    pub fn interpolate(&self, a: &Mesh, b: &Mesh, ts: &[f64]) -> Result<Vec<Mesh>, ModelError> {
        interpolate_meshes(self.encoder.deformation(), &self.reconstructor, a, b, ts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A tetrahedron stretched, sheared and turned by `a`.
    fn tetrahedra() -> (Mesh, Vec<Mesh>) {
        let template = Mesh::new(
            vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap();
        let meshes = (0..8)
            .map(|i| {
                let a = i as f64 / 8.0;
                let r = nalgebra::Rotation3::from_euler_angles(0.3 * a, -0.2 * a, 0.1);
                let vertices = template.vertices().iter();
                let moved = vertices.map(|v| r * Vector3::new(v.x * (1.0 + a), v.y + a * v.z, v.z));
                template.with_vertices(moved.collect()).unwrap()
            })
            .collect();
        (template, meshes)
    }

    /// Meshes made without matrices are those made with them, bit for bit,
    /// for both kinds of model; a bad list is named as synthesis names it.
    #[test]
    fn meshes_without_matrices_are_the_meshes_with_them() {
        let (template, meshes) = tetrahedra();
        for encoding in [Encoding::LieMatrices, Encoding::Lie] {
            let encoder = MeshEncoder::new(&template, encoding).unwrap();
            let options = ModelOptions::new(encoding, ComponentCount::All);
            let model = ShapeModel::fit(encoder, &meshes, &options).unwrap().model;
            let k = model.component_count();
            let lists: Vec<Vec<f64>> = (0..70)
                .map(|i| {
                    (0..i % (k + 1))
                        .map(|j| 0.1 * (i + j) as f64 - 2.0)
                        .collect()
                })
                .collect();
            let slices: Vec<&[f64]> = lists.iter().map(|c| &c[..]).collect();
            let vertices = |mesh: Mesh| -> Vec<u64> {
                let coordinates = mesh.vertices().iter().flat_map(|v| v.iter().copied());
                coordinates.map(f64::to_bits).collect()
            };
            let with = model
                .meshes_with_matrices(&slices, |i, _, mesh| {
                    Ok::<_, ModelError>((i, vertices(mesh)))
                })
                .unwrap();
            let without = model
                .meshes_only(&slices, |i, mesh| Ok::<_, ModelError>((i, vertices(mesh))))
                .unwrap();
            assert_eq!(with, without, "{encoding:?}");
            let mut bad = slices.clone();
            let too_long = vec![0.0; k + 1];
            bad[65] = &too_long;
            let named = |result: Result<Vec<()>, ModelError>| result.unwrap_err().to_string();
            let expected = named(model.meshes_with_matrices(&bad, |_, _, _| Ok(())));
            assert!(expected.contains("list 65"), "{expected}");
            assert_eq!(named(model.meshes_only(&bad, |_, _| Ok(()))), expected);
        }
    }
}
