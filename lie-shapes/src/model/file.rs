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
//! corrupted file is a typed error.

use super::{Encoding, MeshEncoder, ModelError, ModelStatistics};
use crate::{Mesh, ShapeModel};
use lie_groups::{GA, GS, GT, LieGroup, Metric, Power, Rn, SO3};
use lie_stats::Pga;
use nalgebra::{DVector, Matrix3, Vector3};
use std::path::Path;

const MAGIC: &[u8; 8] = b"LIESHAPE";
const VERSION: u32 = 2;
/// The first version, whose models are all Frobenius.
const VERSION_WITHOUT_METRIC: u32 = 1;

fn fnv1a(bytes: &[u8]) -> u64 {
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
    fn take(&mut self, n: usize) -> Result<&[u8], ModelError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or_else(|| {
                ModelError::File(format!(
                    "model file truncated: {n} bytes needed at byte {}, {} present",
                    self.at,
                    self.bytes.len()
                ))
            })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }
    fn u64(&mut self) -> Result<usize, ModelError> {
        let v = u64::from_le_bytes(self.take(8)?.try_into().unwrap_or([0; 8]));
        usize::try_from(v)
            .map_err(|_| ModelError::File(format!("size {v} does not fit this machine")))
    }
    /// `count` f64 values, after checking that they are present.
    fn f64s(&mut self, count: usize) -> Result<Vec<f64>, ModelError> {
        let bytes = self.take(
            count
                .checked_mul(8)
                .ok_or_else(|| ModelError::File("size overflow".into()))?,
        )?;
        let values: Vec<f64> = bytes
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
            .collect();
        if values.iter().any(|v| !v.is_finite()) {
            return Err(ModelError::File(format!(
                "a non-finite number near byte {}",
                self.at
            )));
        }
        Ok(values)
    }
}

impl ShapeModel {
    /// The model as bytes of the saved-model format (see the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = Writer(MAGIC.to_vec());
        w.0.extend(VERSION.to_le_bytes());
        w.0.push(match self.encoding() {
            Encoding::Lie => 0,
            Encoding::SumnerPopovic => 1,
            Encoding::LieMatrices => 2,
            Encoding::Regularized => 3,
        });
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
        let checksum = fnv1a(&w.0);
        w.0.extend(checksum.to_le_bytes());
        w.0
    }

    /// Reads a model from bytes of the saved-model format.
    ///
    /// # Errors
    /// [`ModelError::File`] saying what is wrong (not a model, another version,
    /// truncated, corrupted, inconsistent), or the error of rebuilding the
    /// template's solver.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, ModelError> {
        let bad = |m: String| ModelError::File(m);
        if bytes.len() < MAGIC.len() + 4 + 8 || &bytes[..8] != MAGIC {
            return Err(bad(
                "not a lie-shapes model file (no LIESHAPE header)".into()
            ));
        }
        let version = u32::from_le_bytes(bytes[8..12].try_into().unwrap_or([0; 4]));
        if version != VERSION && version != VERSION_WITHOUT_METRIC {
            return Err(bad(format!(
                "model file version {version}; this program reads version {VERSION}"
            )));
        }
        let (body, tail) = bytes.split_at(bytes.len() - 8);
        if fnv1a(body) != u64::from_le_bytes(tail.try_into().unwrap_or([0; 8])) {
            return Err(bad(
                "model file corrupted (checksum mismatch) or truncated".into()
            ));
        }
        let mut r = Reader {
            bytes: body,
            at: 12,
        };
        let encoding = match r.take(1)?[0] {
            0 => Encoding::Lie,
            1 => Encoding::SumnerPopovic,
            2 => Encoding::LieMatrices,
            3 => Encoding::Regularized,
            other => return Err(bad(format!("unknown encoding {other}"))),
        };
        let metric = if version == VERSION_WITHOUT_METRIC {
            Metric::frobenius()
        } else {
            match r.take(1)?[0] {
                0 => Metric::frobenius(),
                1 => Metric::coordinate(),
                2 => {
                    let count = r.u64()?;
                    Metric::diagonal(r.f64s(count)?)
                        .map_err(|e| bad(format!("metric weights: {e}")))?
                }
                other => return Err(bad(format!("unknown metric {other}"))),
            }
        };
        let (n, m) = (r.u64()?, r.u64()?);
        let coordinates = r.f64s(
            n.checked_mul(3)
                .ok_or_else(|| bad("size overflow".into()))?,
        )?;
        let index_bytes = r.take(
            m.checked_mul(12)
                .ok_or_else(|| bad("size overflow".into()))?,
        )?;
        let indices: Vec<u32> = index_bytes
            .chunks_exact(4)
            .map(|c| u32::from_le_bytes(c.try_into().unwrap_or([0; 4])))
            .collect();
        let template = Mesh::new(
            coordinates
                .chunks_exact(3)
                .map(|c| Vector3::new(c[0], c[1], c[2]))
                .collect(),
            indices
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect(),
        )?;
        let (d, k) = (r.u64()?, r.u64()?);
        let expected_d = if encoding == Encoding::Lie {
            6 * m
        } else {
            9 * m
        };
        if d != expected_d {
            return Err(bad(format!(
                "tangent dimension {d} does not match {m} triangles"
            )));
        }
        let total = r.f64s(1)?[0];
        let eigenvalues = r.f64s(k)?;
        let statistics = if encoding == Encoding::Lie {
            let mean = r.f64s(12 * m)?;
            let factors = mean
                .chunks_exact(12)
                .map(|c| {
                    let rotation = SO3::from_matrix(Matrix3::from_row_slice(&c[..9]))
                        .map_err(|e| bad(format!("mean rotation: {e}")))?;
                    let affine =
                        GA::new(c[9], c[10]).map_err(|e| bad(format!("mean affine part: {e}")))?;
                    let scale = GS::new(c[11]).map_err(|e| bad(format!("mean scale: {e}")))?;
                    Ok(GT::from_parts(rotation, affine, scale))
                })
                .collect::<Result<Vec<_>, ModelError>>()?;
            let components = (0..k)
                .map(|_| r.f64s(d).map(DVector::from_vec))
                .collect::<Result<Vec<_>, _>>()?;
            ModelStatistics::Lie(
                Pga::from_parts(Power::new(factors), metric, components, eigenvalues, total)?
                    .with_kernels(crate::MeshKernels),
            )
        } else {
            let mean = Rn::new(DVector::from_vec(r.f64s(d)?));
            let components = (0..k)
                .map(|_| r.f64s(d).map(DVector::from_vec))
                .collect::<Result<Vec<_>, _>>()?;
            ModelStatistics::Euclidean(Pga::from_parts(
                mean,
                metric,
                components,
                eigenvalues,
                total,
            )?)
        };
        if r.at != body.len() {
            return Err(bad(format!(
                "{} unexpected bytes at the end",
                body.len() - r.at
            )));
        }
        ShapeModel::from_parts(MeshEncoder::new(&template, encoding)?, statistics)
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
    /// As [`ShapeModel::from_bytes`], and the I/O error.
    pub fn load(path: &Path) -> Result<Self, ModelError> {
        let bytes = crate::io::read_bytes(path)?;
        Self::from_bytes(&bytes).map_err(|e| match e {
            ModelError::File(m) => ModelError::File(format!("{}: {m}", path.display())),
            other => other,
        })
    }
}
