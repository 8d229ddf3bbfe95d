//! Reading the base mesh and the targets.

use super::{BASE_VERTICES, BODY_VERTICES, BodyParameters};
use crate::io::{ObjOptions, read_obj_with};
use crate::{Mesh, MeshError};
use nalgebra::Vector3;
use std::io::Read;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What went wrong reading MakeHuman assets or building a body.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MakeHumanError {
    /// The directory holds no base mesh in either layout.
    #[error("{}: no base.obj or 3dobjs/base.obj (not a MakeHuman or MPFB2 asset folder)", dir.display())]
    NotAnAssetFolder {
        /// The directory.
        dir: PathBuf,
    },
    /// The base mesh could not be read.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// A target file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// A target or parameter file is malformed.
    #[error("{}, line {line}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// The 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A macro target's name has a token that no parameter weighs.
    #[error("{}: unknown token '{token}' in the target name", path.display())]
    UnknownToken {
        /// The target file.
        path: PathBuf,
        /// The token.
        token: String,
    },
    /// The rig could not be loaded, or a pose not applied.
    #[error(transparent)]
    Rig(#[from] super::RigError),
    /// A parameter is out of its range.
    #[error("body {body}: {message}")]
    BadParameter {
        /// The body's row.
        body: usize,
        /// What is wrong.
        message: String,
    },
}

/// A target: sparse offsets of base-mesh vertices (the body's and the
/// helpers', whose joint cubes place the rig's joints).
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// Base-mesh vertex indices.
    pub indices: Vec<u32>,
    /// Their offsets, in decimetres.
    pub offsets: Vec<Vector3<f64>>,
}

impl Target {
    /// Parses `index dx dy dz` lines (`#` comments); indices past the base
    /// mesh ([`BASE_VERTICES`]) are skipped.
    ///
    /// # Errors
    /// [`MakeHumanError::Parse`] naming the line.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::makehuman::Target;
    /// let t = Target::parse("# c\n3 0.1 0 -0.5\n99999 1 1 1\n", "t.target".as_ref()).unwrap();
    /// assert_eq!(t.indices, vec![3]);
    /// ```
    pub fn parse(text: &str, path: &Path) -> Result<Target, MakeHumanError> {
        let text = crate::io::strip_byte_order_mark(text);
        let mut target = Target {
            indices: Vec::new(),
            offsets: Vec::new(),
        };
        for (number, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let error = |message: String| MakeHumanError::Parse {
                path: path.to_path_buf(),
                line: number + 1,
                message,
            };
            let fields: Vec<&str> = line.split_whitespace().collect();
            if fields.len() != 4 {
                return Err(error(format!(
                    "expected 'index dx dy dz', found {} fields",
                    fields.len()
                )));
            }
            let index: u64 = fields[0]
                .parse()
                .map_err(|_| error(format!("'{}' is not a vertex index", fields[0])))?;
            let mut offset = Vector3::zeros();
            for k in 0..3 {
                let value: f64 = fields[k + 1]
                    .parse()
                    .map_err(|_| error(format!("'{}' is not a number", fields[k + 1])))?;
                if !value.is_finite() {
                    return Err(error(format!("offset '{}' is not finite", fields[k + 1])));
                }
                offset[k] = value;
            }
            if (index as usize) < BASE_VERTICES {
                target.indices.push(index as u32);
                target.offsets.push(offset);
            }
        }
        Ok(target)
    }

    /// Reads a `.target` or gzipped `.target.gz` file.
    ///
    /// # Errors
    /// [`MakeHumanError::Io`] or [`MakeHumanError::Parse`], as
    /// [`Target::from_bytes`].
    pub fn read(path: &Path) -> Result<Target, MakeHumanError> {
        let bytes = std::fs::read(path).map_err(|source| MakeHumanError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Target::from_bytes(&bytes, path)
    }

    /// Parses the bytes of a target file: gzipped when `path` ends in `.gz`,
    /// plain UTF-8 text otherwise. `path` only names the file in errors and
    /// says whether it is gzipped.
    ///
    /// Decompression stops at [`Target::MAX_TEXT_BYTES`], so that a small
    /// gzip bomb cannot exhaust memory.
    ///
    /// # Errors
    /// [`MakeHumanError::Io`] (`InvalidData`) for a corrupt gzip stream, text
    /// that is not UTF-8, or text longer than the cap;
    /// [`MakeHumanError::Parse`] naming the line of a malformed record.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::makehuman::Target;
    /// let plain = Target::from_bytes(b"5 0.5 0 0\n", "a.target".as_ref())?;
    /// assert_eq!(plain.indices, vec![5]);
    /// assert!(Target::from_bytes(b"not gzip", "a.target.gz".as_ref()).is_err());
    /// # Ok::<(), lie_shapes::app::makehuman::MakeHumanError>(())
    /// ```
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Target, MakeHumanError> {
        let invalid = |message: String| MakeHumanError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::new(std::io::ErrorKind::InvalidData, message),
        };
        let text: std::borrow::Cow<'_, str> = if path.extension().is_some_and(|e| e == "gz") {
            let mut decoded = Vec::new();
            flate2::read::GzDecoder::new(bytes)
                .take(Target::MAX_TEXT_BYTES + 1)
                .read_to_end(&mut decoded)
                .map_err(|e| invalid(e.to_string()))?;
            if decoded.len() as u64 > Target::MAX_TEXT_BYTES {
                return Err(invalid(format!(
                    "decompresses to more than {} bytes",
                    Target::MAX_TEXT_BYTES
                )));
            }
            String::from_utf8(decoded)
                .map_err(|e| invalid(e.to_string()))?
                .into()
        } else {
            if bytes.len() as u64 > Target::MAX_TEXT_BYTES {
                return Err(invalid(format!(
                    "longer than {} bytes",
                    Target::MAX_TEXT_BYTES
                )));
            }
            std::str::from_utf8(bytes)
                .map_err(|e| invalid(e.to_string()))?
                .into()
        };
        Target::parse(&text, path)
    }

    /// The longest target text accepted (64 MiB; MakeHuman's largest is
    /// under 0.5 MB).
    pub const MAX_TEXT_BYTES: u64 = 64 << 20;

    fn add_to(&self, vertices: &mut [Vector3<f64>], weight: f64) {
        for (&i, d) in self.indices.iter().zip(&self.offsets) {
            // A base mesh of another layout may be shorter than hm08's.
            if let Some(v) = vertices.get_mut(i as usize) {
                *v += d * weight;
            }
        }
    }
}

/// The loaded assets: the body mesh, all base-mesh vertices and every macro
/// and measurement target.
#[derive(Clone, Debug)]
pub struct Assets {
    base: Mesh,
    full_base: Vec<Vector3<f64>>,
    macro_targets: Vec<(Vec<String>, Target)>,
    measures: Vec<(String, Target, Target)>,
}

fn name_of(path: &Path) -> String {
    let file = path.file_name().and_then(|f| f.to_str()).unwrap_or("");
    file.strip_suffix(".target.gz")
        .or_else(|| file.strip_suffix(".target"))
        .unwrap_or(file)
        .to_string()
}

/// The target files of a folder of the assets (and its subfolders when
/// `recursive`), sorted. A folder that is not there has none when it is
/// `optional`; any other failure to read it is an error naming it.
fn target_files(
    dir: &Path,
    recursive: bool,
    optional: bool,
) -> Result<Vec<PathBuf>, MakeHumanError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| MakeHumanError::Io { path, source }
    };
    let entries = match std::fs::read_dir(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound && optional => {
            return Ok(Vec::new());
        }
        other => other.map_err(io(dir))?,
    };
    let mut files = Vec::new();
    for entry in entries {
        let path = entry.map_err(io(dir))?.path();
        if std::fs::metadata(&path).map_err(io(&path))?.is_dir() {
            if recursive {
                files.extend(target_files(&path, true, false)?);
            }
        } else if path
            .to_str()
            .is_some_and(|p| p.ends_with(".target.gz") || p.ends_with(".target"))
        {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

impl Assets {
    /// Loads a MakeHuman or MPFB2 asset folder: the `body` group of the base
    /// mesh (quads triangulated: 26,756 triangles), the macro targets
    /// (`targets/macrodetails/**` and the cup-size and firmness targets of
    /// `targets/breast/`) and, where present, the measurement modifiers of
    /// `targets/measure/`. `targets/macrodetails/` must be there; the other
    /// two are optional, but only "not there" means none: a folder that
    /// cannot be read is an error.
    ///
    /// # Errors
    /// [`MakeHumanError`] naming the file or folder that failed, or
    /// [`MakeHumanError::UnknownToken`] for a macro target no parameter weighs.
    pub fn load(dir: &Path) -> Result<Assets, MakeHumanError> {
        let base_path = crate::app::data::base_mesh_path(dir).ok_or_else(|| {
            MakeHumanError::NotAnAssetFolder {
                dir: dir.to_path_buf(),
            }
        })?;
        let base = read_obj_with(
            &base_path,
            &ObjOptions {
                group: Some("body".into()),
            },
        )?;
        let full_base = read_obj_with(&base_path, &ObjOptions::default())?
            .vertices()
            .to_vec();
        if full_base.len() < BODY_VERTICES || full_base[..BODY_VERTICES] != base.vertices()[..] {
            return Err(MakeHumanError::Mesh(MeshError::parse(
                &base_path,
                crate::Location::File,
                format!("the group 'body' is not the first {BODY_VERTICES} vertices of the mesh"),
            )));
        }
        let targets = dir.join("targets");
        let mut files = target_files(&targets.join("macrodetails"), true, false)?;
        files.extend(
            target_files(&targets.join("breast"), false, true)?
                .into_iter()
                .filter(|f| {
                    let name = name_of(f);
                    name.contains("cup") || name.contains("firmness")
                }),
        );
        let mut macro_targets = Vec::with_capacity(files.len());
        for file in &files {
            let tokens: Vec<String> = name_of(file).split('-').map(str::to_string).collect();
            if let Some(token) = tokens.iter().find(|t| !BodyParameters::weighs(t)) {
                return Err(MakeHumanError::UnknownToken {
                    path: file.clone(),
                    token: token.clone(),
                });
            }
            macro_targets.push((tokens, Target::read(file)?));
        }
        let mut measures = Vec::new();
        let measure_files = target_files(&targets.join("measure"), false, true)?;
        for incr in measure_files
            .iter()
            .filter(|f| name_of(f).ends_with("-incr"))
        {
            let name = name_of(incr).trim_end_matches("-incr").to_string();
            let decr = incr.with_file_name(
                incr.file_name()
                    .and_then(|f| f.to_str())
                    .unwrap_or("")
                    .replace("-incr", "-decr"),
            );
            measures.push((name, Target::read(incr)?, Target::read(&decr)?));
        }
        measures.sort_by(|a, b| a.0.cmp(&b.0));
        Ok(Assets {
            base,
            full_base,
            macro_targets,
            measures,
        })
    }

    /// The base body mesh.
    pub fn base(&self) -> &Mesh {
        &self.base
    }

    /// All vertices of the unmorphed base mesh, the helpers' too.
    pub fn base_vertices(&self) -> &[Vector3<f64>] {
        &self.full_base
    }

    /// The number of macro targets.
    pub fn macro_target_count(&self) -> usize {
        self.macro_targets.len()
    }

    /// The measurement modifiers' names (`measure-NAME`), sorted; empty for MPFB2.
    pub fn measure_names(&self) -> Vec<String> {
        self.measures.iter().map(|m| m.0.clone()).collect()
    }

    /// The body for one set of parameters (`body` names it in errors).
    ///
    /// # Errors
    /// [`MakeHumanError::BadParameter`] for a parameter outside its range or a
    /// measurement modifier the assets lack.
    pub fn body(&self, parameters: &BodyParameters, body: usize) -> Result<Mesh, MakeHumanError> {
        let mut vertices = self.full_vertices(parameters, body)?;
        vertices.truncate(BODY_VERTICES);
        Ok(self.base.with_vertices(vertices)?)
    }

    /// All vertices of the morphed base mesh, the helpers' too (the first
    /// [`BODY_VERTICES`] are the body's): the rig regresses its joints from
    /// them.
    ///
    /// # Errors
    /// As [`Assets::body`].
    pub fn full_vertices(
        &self,
        parameters: &BodyParameters,
        body: usize,
    ) -> Result<Vec<Vector3<f64>>, MakeHumanError> {
        let mut all = self.full_vertices_of(&[(parameters, body)])?;
        Ok(all.pop().unwrap_or_default())
    }

    /// [`Assets::full_vertices`] of several bodies (each with the index that
    /// names it in errors), bit for bit, each target read once for all of
    /// them: making a body streams about 25 MB of target offsets from
    /// memory, which a batch of bodies shares.
    ///
    /// # Errors
    /// As [`Assets::body`], for the first failing body of the batch.
    ///
    /// # Panics
    /// Never.
    pub fn full_vertices_of(
        &self,
        bodies: &[(&BodyParameters, usize)],
    ) -> Result<Vec<Vec<Vector3<f64>>>, MakeHumanError> {
        let mut measures = Vec::with_capacity(bodies.len());
        for &(parameters, body) in bodies {
            parameters.check(body)?;
            measures.push(self.measure_targets(parameters, body)?);
        }
        let mut vertices = vec![self.full_base.clone(); bodies.len()];
        let mut weighted: Vec<(usize, f64)> = Vec::with_capacity(bodies.len());
        for (tokens, target) in &self.macro_targets {
            weighted.clear();
            for (b, (parameters, _)) in bodies.iter().enumerate() {
                let weight: f64 = tokens
                    .iter()
                    .map(|t| parameters.token_weight(t).unwrap_or(0.0))
                    .product();
                if weight != 0.0 {
                    weighted.push((b, weight));
                }
            }
            // Each body gets the same additions in the same order as alone.
            for (&i, d) in target.indices.iter().zip(&target.offsets) {
                for &(b, weight) in &weighted {
                    // A base mesh of another layout may be shorter than hm08's.
                    if let Some(v) = vertices[b].get_mut(i as usize) {
                        *v += d * weight;
                    }
                }
            }
        }
        for (body, targets) in vertices.iter_mut().zip(measures) {
            for (target, weight) in targets {
                target.add_to(body, weight);
            }
        }
        Ok(vertices)
    }

    /// The measurement targets a body's modifiers add, with their weights,
    /// in the modifiers' order.
    fn measure_targets(
        &self,
        parameters: &BodyParameters,
        body: usize,
    ) -> Result<Vec<(&Target, f64)>, MakeHumanError> {
        let mut targets = Vec::new();
        for (name, value) in &parameters.measures {
            if *value == 0.0 {
                continue;
            }
            let (_, incr, decr) = self.measures.iter().find(|m| &m.0 == name).ok_or_else(|| {
                MakeHumanError::BadParameter {
                    body,
                    message: format!("the assets have no measurement modifier '{name}'"),
                }
            })?;
            targets.push((if *value > 0.0 { incr } else { decr }, value.abs()));
        }
        Ok(targets)
    }

    /// The bodies of a parameter table, in parallel.
    ///
    /// # Errors
    /// As [`Assets::body`], for the first failing body.
    pub fn population(&self, parameters: &[BodyParameters]) -> Result<Vec<Mesh>, MakeHumanError> {
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            parameters
                .par_iter()
                .enumerate()
                .map(|(i, p)| self.body(p, i))
                .collect()
        }
        #[cfg(not(feature = "parallel"))]
        parameters
            .iter()
            .enumerate()
            .map(|(i, p)| self.body(p, i))
            .collect()
    }
}
