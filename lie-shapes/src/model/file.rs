//! The saved-model format (version 2), little-endian throughout:
//!
//! | field | bytes |
//! |---|---|
//! | magic `LIESHAPE` | 8 |
//! | version (`u32`, 2; version 1, without the metric fields, is still read as Frobenius) | 4 |
//! | encoding (`u8`: 0 Lie, 1 Sumner-Popovic, 2 Lie matrices, 3 regularized) | 1 |
//! | metric (`u8`: 0 Frobenius, 1 coordinate, 2 diagonal), then for diagonal the weight count `w` (`u64`) and weights (`w f64`) | `1` or `9 + 8w` |
//! | vertex count `n`, triangle count `m` (`u64` each) | 16 |
//! | template vertices (`3n f64`), triangles (`3m u32`) | `24n + 12m` |
//! | tangent dimension `d`, component count `k` (`u64` each) | 16 |
//! | total variance (`f64`), eigenvalues (`k f64`) | `8 + 8k` |
//! | mean: Lie, per triangle `R` row-major, `U`, `V`, `S` (`12m f64`); else `d f64` | |
//! | components (`k d f64`) | `8kd` |
//! | FNV-1a 64 checksum of all the above (`u64`) | 8 |
//!
//! Every size is checked against the bytes present before anything is
//! allocated, and the checksum before anything is parsed, so a truncated or
//! corrupted file is a typed error. Behind the checksum every field is
//! checked against the others ([`ModelFileError`] lists how), so that no
//! later call can panic or go wrong on a model the reader accepted; the
//! components must be orthonormal in the model's metric (within a tolerance
//! derived at `ORTHONORMALITY_SLACK`).

use super::{Encoding, MeshEncoder, ModelError, ModelFileError, ModelStatistics};
use crate::{Mesh, ShapeModel};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};
use lie_groups::{GA, GS, GT, LieGroup, Metric, Power, Rn, SO3};
use lie_stats::Pga;
use nalgebra::{DVector, Matrix3, Vector3};
use std::path::Path;

const MAGIC: &[u8; 8] = b"LIESHAPE";
const VERSION: u32 = 2;
/// The first version, whose models are all Frobenius.
const VERSION_WITHOUT_METRIC: u32 = 1;

/// The model file format's checksum, FNV-1a 64 of `bytes`: a file's last 8
/// bytes are this checksum (little endian) of all the bytes before them. Tools
/// that edit a file on purpose (tests corrupting one field behind a valid
/// checksum, say) re-sign it with this.
///
/// # Panics
/// Never.
///
/// # Example
///
/// ```
/// // The FNV-1a 64 reference values of the empty string and of "a".
/// assert_eq!(lie_shapes::model_file_checksum(b""), 0xcbf2_9ce4_8422_2325);
/// assert_eq!(lie_shapes::model_file_checksum(b"a"), 0xaf63_dc4c_8601_ec8c);
/// ```
pub fn model_file_checksum(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

struct Writer(Vec<u8>);

impl Writer {
    fn u64(&mut self, x: usize) {
        self.0.extend((x as u64).to_le_bytes());
    }
    fn f64s(&mut self, xs: impl IntoIterator<Item = f64>) {
        for x in xs {
            self.0.extend(x.to_le_bytes());
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, n: usize) -> Result<&[u8], ModelFileError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or(ModelFileError::Truncated {
                needed: n,
                at: self.at,
                present: self.bytes.len(),
            })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }
    fn byte(&mut self) -> Result<u8, ModelFileError> {
        Ok(self.take(1)?[0])
    }
    fn u64(&mut self, what: &'static str) -> Result<usize, ModelFileError> {
        let v = u64::from_le_bytes(self.take(8)?.try_into().unwrap_or([0; 8]));
        usize::try_from(v).map_err(|_| ModelFileError::TooLarge { what, value: v })
    }
    /// `count` f64 values of the field `what`, after checking that they are
    /// present; a non-finite one is an error naming the field.
    fn f64s(&mut self, count: usize, what: &'static str) -> Result<Vec<f64>, ModelFileError> {
        let start = self.at;
        let bytes = self.take(count.checked_mul(8).ok_or(ModelFileError::TooLarge {
            what,
            value: count as u64,
        })?)?;
        let values: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect();
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(ModelFileError::NonFinite {
                what,
                at: start + 8 * i,
            });
        }
        Ok(values)
    }
}

/// `a * b` of two counts of the file, refused when it overflows.
fn product(a: usize, b: usize, what: &'static str) -> Result<usize, ModelFileError> {
    a.checked_mul(b).ok_or(ModelFileError::TooLarge {
        what,
        value: a as u64,
    })
}

/// The relative slack by which the eigenvalues' sum may exceed the total
/// variance. In exact arithmetic they are a part of one trace and never
/// exceed it; the fits' rounding moves them by about `sqrt(d) eps` of the
/// largest (`d` the tangent dimension): with f32 tangent storage (eps =
/// 6e-8) and `d` = 240,804 (a MakeHuman body), about 3e-5. 1e-3 is 30 times
/// that, and still catches an eigenvalue or total that is wrong.
const VARIANCE_SLACK: f64 = 1e-3;

/// Checks the variances against each other: finite (the reader refused the
/// others), non-negative, non-increasing along the components, and their sum
/// no more than the total (see [`VARIANCE_SLACK`]).
fn check_variances(eigenvalues: &[f64], total: f64) -> Result<(), ModelFileError> {
    let bad = |m: String| Err(ModelFileError::Variances(m));
    if total < 0.0 {
        return bad(format!("the total variance {total:e} is negative"));
    }
    for (i, &value) in eigenvalues.iter().enumerate() {
        if value < 0.0 {
            return bad(format!("eigenvalue {i} is {value:e}, negative"));
        }
        if i > 0 && value > eigenvalues[i - 1] {
            return bad(format!(
                "eigenvalue {i} ({value:e}) is larger than eigenvalue {} ({:e}): they must not increase",
                i - 1,
                eigenvalues[i - 1]
            ));
        }
    }
    let sum: f64 = eigenvalues.iter().sum();
    if sum > total * (1.0 + VARIANCE_SLACK) {
        return bad(format!(
            "the eigenvalues sum to {sum:e}, more than the total variance {total:e}"
        ));
    }
    Ok(())
}

/// The slack `C` of the components' orthonormality tolerance
/// `C d eps T / sqrt(lambda_k lambda_l)` for the pair `(k, l)`, with `d` the
/// tangent dimension, `eps` the f64 machine epsilon (the file's numbers and
/// the fits' arithmetic are f64), `T` the total variance and `lambda` the
/// eigenvalues. The derivation: in the metric `<x, y> = sum w_j x_j y_j`,
/// `V_k = u_k / sqrt(w)` with `u_k` a unit vector of the whitened space, so
/// `<V_k, V_l> = u_k . u_l`.
/// - Where `d <= n` (primal route) the `u_k` are the eigenvectors of the
///   `d x d` covariance from a backward-stable symmetric solver: orthonormal
///   within `c d eps`.
/// - Where `d > n` (dual route) `u_k = X a_k / sqrt(lambda_k)`, `a_k` the
///   eigenvectors of the Gram matrix `G = X^T X` (`n x n`). Its entries are
///   f64 dot products of length `d` (the f32-stored tangents are exact in
///   f64), off by `|E_ij| <= gamma_d |x_i| |x_j|`, so `|E| <= gamma_d T`
///   (`gamma_d ~ d eps`; `sum |x_i|^2 = T`); the solver's backward error is
///   `c n eps |G| <= c n eps T`. Then `u_k . u_l = a_k^T (G + E) a_l /
///   sqrt(lambda_k lambda_l)` is `delta_kl` within `(d + c n) eps T /
///   sqrt(lambda_k lambda_l)`, and `n < d` there (`n` is not in the file).
/// - Saving `V = u / sqrt(w)` in f64 and this check's own f64 sums add a
///   few `d eps`.
///
/// So `(d + n + c d) eps T / sqrt(lambda_k lambda_l) <= (2 + c) d eps T /
/// sqrt(...)`, and `T / sqrt(lambda_k lambda_l) >= 1` covers the primal
/// bound too; `C = 16` leaves room for solver constants `c` up to 14. For a
/// MakeHuman body (`d` = 240,804) it is `8.6e-10 T / sqrt(lambda_k
/// lambda_l)`: a component moved by 1e-6 of another is caught as long as the
/// two carry more than about 1e-3 of the total variance each.
const ORTHONORMALITY_SLACK: f64 = 16.0;

/// Coordinates per block of the components' Gram matrix.
const GRAM_ROWS: usize = 1024;

/// The Gram matrix `<V_k, V_l>` of the components in the metric of
/// coordinate weights `weights`, summed over blocks of coordinates (one
/// `GRAM_ROWS x k` copy at a time).
fn component_gram(components: &[DVector<f64>], weights: &[f64]) -> Mat<f64> {
    let k = components.len();
    let roots: Vec<f64> = weights.iter().map(|w| w.sqrt()).collect();
    let mut gram = Mat::<f64>::zeros(k, k);
    let mut block = Mat::<f64>::zeros(GRAM_ROWS.min(roots.len()), k);
    for start in (0..roots.len()).step_by(GRAM_ROWS) {
        let rows = GRAM_ROWS.min(roots.len() - start);
        for (c, component) in components.iter().enumerate() {
            let column = &mut block.col_as_slice_mut(c)[..rows];
            let values = &component.as_slice()[start..start + rows];
            for ((x, v), r) in column.iter_mut().zip(values).zip(&roots[start..]) {
                *x = v * r;
            }
        }
        let b = block.as_ref().subrows(0, rows);
        matmul(gram.as_mut(), Accum::Add, b.transpose(), b, 1.0, Par::Seq);
    }
    gram
}

/// Checks that the components are orthonormal in the model's metric
/// (`weights`, one per coordinate), within the tolerance of
/// [`ORTHONORMALITY_SLACK`] for each pair.
fn check_orthonormal(
    components: &[DVector<f64>],
    weights: &[f64],
    eigenvalues: &[f64],
    total: f64,
) -> Result<(), ModelFileError> {
    let gram = component_gram(components, weights);
    let scale = ORTHONORMALITY_SLACK * weights.len() as f64 * f64::EPSILON * total;
    for first in 0..components.len() {
        for second in 0..=first {
            let product = (eigenvalues[first] * eigenvalues[second]).sqrt();
            let tolerance = if product > 0.0 {
                scale / product
            } else {
                f64::INFINITY
            };
            let expected = if first == second { 1.0 } else { 0.0 };
            let inner = gram[(first, second)];
            // False for a NaN too (an overflowed sum).
            let within = (inner - expected).abs() <= tolerance;
            if !within {
                return Err(ModelFileError::NotOrthonormal {
                    first: second,
                    second: first,
                    inner,
                    tolerance,
                });
            }
        }
    }
    Ok(())
}

/// The encoding of a file's encoding byte, and back.
fn encoding_of(byte: u8) -> Result<Encoding, ModelFileError> {
    match byte {
        0 => Ok(Encoding::Lie),
        1 => Ok(Encoding::SumnerPopovic),
        2 => Ok(Encoding::LieMatrices),
        3 => Ok(Encoding::Regularized),
        other => Err(ModelFileError::UnknownEncoding(other)),
    }
}

fn encoding_byte(encoding: Encoding) -> u8 {
    match encoding {
        Encoding::Lie => 0,
        Encoding::SumnerPopovic => 1,
        Encoding::LieMatrices => 2,
        Encoding::Regularized => 3,
    }
}

/// The metric fields of a version-2 file.
fn read_metric(r: &mut Reader<'_>) -> Result<Metric<f64>, ModelFileError> {
    match r.byte()? {
        0 => Ok(Metric::frobenius()),
        1 => Ok(Metric::coordinate()),
        2 => {
            let count = r.u64("metric weight count")?;
            Metric::diagonal(r.f64s(count, "metric weights")?)
                .map_err(ModelFileError::MetricWeights)
        }
        other => Err(ModelFileError::UnknownMetric(other)),
    }
}

/// The template's fields, as a mesh.
fn read_template(r: &mut Reader<'_>) -> Result<Mesh, ModelFileError> {
    let (n, m) = (r.u64("vertex count")?, r.u64("triangle count")?);
    // The byte counts first, so that an error names the count, not a product.
    product(n, 24, "vertex count")?;
    let coordinates = r.f64s(3 * n, "template vertices")?;
    let index_bytes = r.take(product(m, 12, "triangle count")?)?;
    let indices: Vec<u32> = index_bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes(c.try_into().unwrap_or([0; 4])))
        .collect();
    Mesh::new(
        coordinates
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect(),
        indices
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
    )
    .map_err(ModelFileError::Template)
}

/// The Lie mean's fields: per triangle a rotation, `U`, `V` and `S`, each
/// checked as an element of its group.
fn read_lie_mean(r: &mut Reader<'_>, triangles: usize) -> Result<Power<GT>, ModelFileError> {
    let mean = r.f64s(product(triangles, 12, "triangle count")?, "mean")?;
    let factors = mean
        .chunks_exact(12)
        .enumerate()
        .map(|(triangle, c)| {
            let part = |source| ModelFileError::Mean { triangle, source };
            let rotation = SO3::from_matrix(Matrix3::from_row_slice(&c[..9])).map_err(part)?;
            let affine = GA::new(c[9], c[10]).map_err(part)?;
            let scale = GS::new(c[11]).map_err(part)?;
            Ok(GT::from_parts(rotation, affine, scale))
        })
        .collect::<Result<Vec<_>, ModelFileError>>()?;
    Ok(Power::new(factors))
}

impl ShapeModel {
    /// The model as bytes of the saved-model format (see the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(MAGIC.to_vec());
        w.0.extend(VERSION.to_le_bytes());
        w.0.push(encoding_byte(self.encoding()));
        let metric = self.metric();
        match (metric.kind_name(), metric.diagonal_weights()) {
            (_, Some(weights)) => {
                w.0.push(2);
                w.u64(weights.len());
                w.f64s(weights.iter().copied());
            }
            ("coordinate", None) => w.0.push(1),
            _ => w.0.push(0),
        }
        let template = self.template();
        w.u64(template.vertex_count());
        w.u64(template.triangle_count());
        w.f64s(template.vertices().iter().flat_map(|v| [v.x, v.y, v.z]));
        for t in template.triangles() {
            for i in t {
                w.0.extend(i.to_le_bytes());
            }
        }
        match self.statistics() {
            ModelStatistics::Lie(p) => {
                w.u64(p.mean().dim());
                w.u64(p.components().len());
                w.f64s([p.total_variance()]);
                w.f64s(p.eigenvalues().iter().copied());
                for g in p.mean().factors() {
                    let r = g.rotation().matrix();
                    w.f64s((0..9).map(|k| r[(k / 3, k % 3)]));
                    w.f64s([g.affine().u(), g.affine().v(), g.scale().scale()]);
                }
                for c in p.components() {
                    w.f64s(c.iter().copied());
                }
            }
            ModelStatistics::Euclidean(p) => {
                w.u64(p.mean().dim());
                w.u64(p.components().len());
                w.f64s([p.total_variance()]);
                w.f64s(p.eigenvalues().iter().copied());
                w.f64s(p.mean().vector().iter().copied());
                for c in p.components() {
                    w.f64s(c.iter().copied());
                }
            }
        }
        let checksum = model_file_checksum(&w.0);
        w.0.extend(checksum.to_le_bytes());
        w.0
    }

    /// The size in bytes of the saved model of a template of `vertices`
    /// vertices and `triangles` triangles with `components` components, in
    /// `encoding` and `metric` (what [`ShapeModel::to_bytes`] gives), for
    /// checking the disk before a fit.
    ///
    /// # Example
    ///
    /// ```
    /// # let template = lie_shapes::Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]])?;
    /// # let meshes = vec![template.clone(), template.with_vertices(template.vertices().iter().map(|v| 2.0 * v).collect())?];
    /// use lie_shapes::{Encoding, ShapeModel};
    /// let model = ShapeModel::fit(lie_shapes::MeshEncoder::new(&template, Encoding::Lie)?, &meshes, &lie_shapes::ModelOptions::new(Encoding::Lie, lie_stats::ComponentCount::All))?.model;
    /// let size = ShapeModel::saved_size(Encoding::Lie, model.metric(), 3, 1, model.component_count());
    /// assert_eq!(size, model.to_bytes().len() as u128);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn saved_size(
        encoding: Encoding,
        metric: &Metric<f64>,
        vertices: usize,
        triangles: usize,
        components: usize,
    ) -> u128 {
        let (n, m, k) = (vertices as u128, triangles as u128, components as u128);
        let d = encoding.tangent_dimension(1) as u128 * m;
        let metric_bytes = metric
            .diagonal_weights()
            .map_or(1, |w| 9 + 8 * w.len() as u128);
        let mean = if encoding == Encoding::Lie {
            96 * m
        } else {
            8 * d
        };
        (MAGIC.len() as u128 + 4 + 1 + metric_bytes + 16 + 24 * n + 12 * m + 16 + 8)
            .saturating_add(8 * k)
            .saturating_add(mean)
            .saturating_add((8 * k).saturating_mul(d))
            .saturating_add(8)
    }

    /// Reads a model from bytes of the saved-model format.
    ///
    /// # Errors
    /// [`ModelError::File`] (without a path) with the [`ModelFileError`]
    /// saying what is wrong: not a model, another version, truncated,
    /// corrupted, or a field inconsistent with the others (the template's
    /// mesh, the tangent dimension against the triangles and the encoding,
    /// the metric's weights against that dimension, the components against
    /// it, the variances against each other, the components' orthonormality
    /// in the model's metric, the mean's elements, the
    /// template's ability to carry deformations and be reconstructed from).
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ModelError> {
        parse(bytes).map_err(ModelError::in_bytes)
    }

    /// Saves the model (through a temporary file, then a rename: no
    /// half-written model is ever left under `path`).
    ///
    /// # Errors
    /// [`ModelError::Mesh`] wrapping the I/O error.
    pub fn save(&self, path: &Path) -> Result<(), ModelError> {
        Ok(crate::io::write_atomically(path, &self.to_bytes())?)
    }

    /// Loads a saved model.
    ///
    /// # Errors
    /// As [`ShapeModel::from_bytes`], with the file's path in the error, and
    /// the I/O error.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let bytes = crate::io::read_bytes(path)?;
        Self::from_bytes(&bytes).map_err(|e| match e {
            ModelError::File { problem, .. } => ModelError::File {
                path: Some(path.to_path_buf()),
                problem,
            },
            other => other,
        })
    }
}

/// [`ShapeModel::from_bytes`]: every field read, checked against the bytes
/// present and against the others.
fn parse(bytes: &[u8]) -> Result<ShapeModel, ModelFileError> {
    if bytes.len() < MAGIC.len() + 4 + 8 || &bytes[..8] != MAGIC {
        return Err(ModelFileError::NotAModel);
    }
    let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap_or([0; 4]));
    if version != VERSION && version != VERSION_WITHOUT_METRIC {
        return Err(ModelFileError::Version { found: version });
    }
    let (body, tail) = bytes.split_at(bytes.len() - 8);
    if model_file_checksum(body) != u64::from_le_bytes(tail.try_into().unwrap_or([0; 8])) {
        return Err(ModelFileError::Checksum);
    }
    let mut r = Reader {
        bytes: body,
        at: 12,
    };
    let encoding = encoding_of(r.byte()?)?;
    let metric = if version == VERSION_WITHOUT_METRIC {
        Metric::frobenius()
    } else {
        read_metric(&mut r)?
    };
    let template = read_template(&mut r)?;
    let m = template.triangle_count();
    let (d, k) = (r.u64("tangent dimension")?, r.u64("component count")?);
    let expected = encoding.tangent_dimension(m);
    if d != expected {
        return Err(ModelFileError::TangentDimension {
            found: d,
            expected,
            triangles: m,
        });
    }
    if let Some(weights) = metric.diagonal_weights()
        && !d.is_multiple_of(weights.len())
    {
        return Err(ModelFileError::WeightCount {
            weights: weights.len(),
            dimension: d,
        });
    }
    if k > d {
        return Err(ModelFileError::TooManyComponents {
            components: k,
            dimension: d,
        });
    }
    let total = r.f64s(1, "total variance")?[0];
    let eigenvalues = r.f64s(k, "eigenvalues")?;
    check_variances(&eigenvalues, total)?;
    let statistics_error = |e: String| ModelFileError::Statistics(e);
    let statistics = if encoding == Encoding::Lie {
        let mean = read_lie_mean(&mut r, m)?;
        let components = (0..k)
            .map(|_| r.f64s(d, "components").map(DVector::from_vec))
            .collect::<Result<Vec<_>, _>>()?;
        let weights: Vec<f64> = (0..d).map(|j| metric.weight(&mean, j)).collect();
        check_orthonormal(&components, &weights, &eigenvalues, total)?;
        ModelStatistics::Lie(
            Pga::from_parts(mean, metric, components, eigenvalues, total)
                .map_err(|e| statistics_error(e.to_string()))?
                .with_kernels(crate::MeshKernels),
        )
    } else {
        let mean = Rn::new(DVector::from_vec(r.f64s(d, "mean")?));
        let components = (0..k)
            .map(|_| r.f64s(d, "components").map(DVector::from_vec))
            .collect::<Result<Vec<_>, _>>()?;
        let weights: Vec<f64> = (0..d).map(|j| metric.weight(&mean, j)).collect();
        check_orthonormal(&components, &weights, &eigenvalues, total)?;
        ModelStatistics::Euclidean(
            Pga::from_parts(mean, metric, components, eigenvalues, total)
                .map_err(|e| statistics_error(e.to_string()))?,
        )
    };
    if r.at != body.len() {
        return Err(ModelFileError::Trailing(body.len() - r.at));
    }
    let degenerate = |e: ModelError| {
        ModelFileError::DegenerateTemplate(match e {
            ModelError::Template(source) => source.to_string(),
            other => other.to_string(),
        })
    };
    let encoder = MeshEncoder::new(&template, encoding).map_err(degenerate)?;
    ShapeModel::from_parts(encoder, statistics).map_err(degenerate)
}
