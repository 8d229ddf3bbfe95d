//! The MPFB2 skeleton: bones, the vertices their joints are regressed from,
//! and the linear-blend-skinning weights, loaded and checked.

use super::BODY_VERTICES;
use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// What went wrong loading a rig or posing a body.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum RigError {
    /// A file could not be read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not what it should be (bad JSON, a missing or mistyped field).
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the bone or line where known.
        message: String,
    },
    /// The rig has no root bone, or more than one.
    #[error("{}: the rig needs exactly one root bone (no parent), found {roots:?}", path.display())]
    Roots {
        /// The rig file.
        path: PathBuf,
        /// The bones without a parent.
        roots: Vec<String>,
    },
    /// A bone's parent is not a bone of the rig.
    #[error("bone '{bone}': its parent '{parent}' is not in the rig")]
    MissingParent {
        /// The bone.
        bone: String,
        /// The parent it names.
        parent: String,
    },
    /// The parent links of a bone never reach the root: they form a cycle.
    #[error("bone '{bone}': its parent links form a cycle (they never reach the root)")]
    Cycle {
        /// A bone on or behind the cycle.
        bone: String,
    },
    /// A file (a pose, the weights) names a bone the rig lacks.
    #[error("{}: bone '{bone}' is not in the rig", path.display())]
    UnknownBone {
        /// The file.
        path: PathBuf,
        /// The bone.
        bone: String,
    },
    /// A vertex index (a joint's or a weight's) is past the base mesh.
    #[error("{}: bone '{bone}': vertex index {index} is out of range ({vertices} vertices)", path.display())]
    VertexOutOfRange {
        /// The rig or weights file.
        path: PathBuf,
        /// The bone.
        bone: String,
        /// The index.
        index: u64,
        /// The base mesh's vertex count.
        vertices: usize,
    },
    /// A skinning weight is negative or not finite.
    #[error("{}: bone '{bone}', vertex {index}: weight {weight} must be finite and >= 0", path.display())]
    BadWeight {
        /// The weights file.
        path: PathBuf,
        /// The bone.
        bone: String,
        /// The vertex.
        index: u64,
        /// The weight.
        weight: f64,
    },
    /// A body vertex has no bone weighing it: it would not move with the body.
    #[error("{}: body vertex {index} has no skinning weight", path.display())]
    UnweightedVertex {
        /// The weights file.
        path: PathBuf,
        /// The vertex.
        index: usize,
    },
    /// A pose angle or translation is not finite.
    #[error("bone '{bone}': pose value {value} is not finite")]
    NonFinitePose {
        /// The bone.
        bone: String,
        /// The value.
        value: f64,
    },
    /// A bone's head and tail coincide on this body: it has no direction.
    #[error("bone '{bone}': head and tail coincide, the bone has no direction")]
    DegenerateBone {
        /// The bone.
        bone: String,
    },
    /// A posed vertex left the floating-point range (the body was
    /// astronomically large).
    #[error("posed vertex {vertex} is not finite")]
    Overflow {
        /// The vertex.
        vertex: usize,
    },
    /// The vertices given do not match the base mesh the rig was loaded with.
    #[error("{given} vertices given, the rig's base mesh has {expected}")]
    VertexCount {
        /// The rig's base-mesh vertex count.
        expected: usize,
        /// The count given.
        given: usize,
    },
}

/// Where a rig's three files are.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RigFiles {
    /// The skeleton (`rig.default.json`).
    pub rig: PathBuf,
    /// The skinning weights (`weights.default.json`).
    pub weights: PathBuf,
    /// The base mesh whose `joint-*` groups and vertices the joints come from.
    pub base: PathBuf,
}

impl RigFiles {
    /// The default rig of an asset folder: `rigs/` (this project's data) or
    /// `rigs/standard/` (the MPFB2 layout), and the folder's base mesh.
    ///
    /// # Errors
    /// [`RigError::Io`] (`NotFound`) naming the rig file looked for.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::makehuman::RigFiles;
    /// let err = RigFiles::find("/nonexistent".as_ref()).unwrap_err();
    /// assert!(err.to_string().contains("rig.default.json"));
    /// ```
    pub fn find(dir: &Path) -> Result<RigFiles, RigError> {
        let folders = [dir.join("rigs"), dir.join("rigs/standard")];
        let folder = folders
            .iter()
            .find(|f| f.join("rig.default.json").is_file())
            .ok_or_else(|| RigError::Io {
                path: folders[0].join("rig.default.json"),
                source: std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "no rig (nor in rigs/standard/): the MPFB2 default rig is needed to pose bodies",
                ),
            })?;
        let base = crate::app::data::base_mesh_path(dir).ok_or_else(|| RigError::Io {
            path: dir.join("base.obj"),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "no base mesh"),
        })?;
        Ok(RigFiles {
            rig: folder.join("rig.default.json"),
            weights: folder.join("weights.default.json"),
            base,
        })
    }
}

/// One bone: its parent, its roll, and the vertices whose mean is its head
/// and its tail.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Bone {
    pub(super) name: String,
    pub(super) parent: Option<usize>,
    pub(super) roll: f64,
    pub(super) head: Vec<u32>,
    pub(super) tail: Vec<u32>,
}

/// The skeleton and its skinning weights, checked: one root, every parent a
/// bone, no cycle, every vertex index in range, every body vertex weighted.
/// Bones are in depth-first order from the root, so a parent precedes its
/// children.
#[derive(Clone, Debug, PartialEq)]
pub struct Rig {
    pub(super) bones: Vec<Bone>,
    pub(super) vertex_count: usize,
    /// Per body vertex `v`, its (bone, weight) pairs are
    /// `influences[starts[v]..starts[v + 1]]`, the weights summing to 1.
    pub(super) starts: Vec<usize>,
    pub(super) influences: Vec<(u32, f64)>,
}

fn read(path: &Path) -> Result<String, RigError> {
    std::fs::read_to_string(path).map_err(|source| RigError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn parse_json(text: &str, path: &Path) -> Result<Value, RigError> {
    serde_json::from_str(crate::io::strip_byte_order_mark(text)).map_err(|e| RigError::Format {
        path: path.to_path_buf(),
        message: format!("not valid JSON: {e}"),
    })
}

/// The bones depth first from the root, each with its parent's place in
/// that order: the rig's one root, every parent a bone, no cycle.
fn bone_order<'a>(
    entries: &'a serde_json::Map<String, Value>,
    rig_path: &Path,
) -> Result<Vec<(&'a str, Option<usize>)>, RigError> {
    let mut parent_names = Vec::with_capacity(entries.len());
    for (name, bone) in entries {
        let parent =
            bone.get("parent")
                .and_then(Value::as_str)
                .ok_or_else(|| RigError::Format {
                    path: rig_path.to_path_buf(),
                    message: format!("bone '{name}': no string 'parent'"),
                })?;
        parent_names.push((name.as_str(), parent));
    }
    let roots: Vec<&str> = parent_names
        .iter()
        .filter(|(_, p)| p.is_empty())
        .map(|(n, _)| *n)
        .collect();
    if roots.len() != 1 {
        return Err(RigError::Roots {
            path: rig_path.to_path_buf(),
            roots: roots.iter().map(|r| r.to_string()).collect(),
        });
    }
    let mut children: HashMap<&str, Vec<&str>> = HashMap::new();
    for &(name, parent) in &parent_names {
        if parent.is_empty() {
            continue;
        }
        if !entries.contains_key(parent) {
            return Err(RigError::MissingParent {
                bone: name.into(),
                parent: parent.into(),
            });
        }
        children.entry(parent).or_default().push(name);
    }
    // Depth first from the root; bones never reached hang on a cycle.
    let mut order: Vec<(&str, Option<usize>)> = Vec::with_capacity(entries.len());
    let mut stack = vec![(roots[0], None)];
    while let Some((name, parent)) = stack.pop() {
        let me = order.len();
        order.push((name, parent));
        for &child in children.get(name).into_iter().flatten().rev() {
            stack.push((child, Some(me)));
        }
    }
    if order.len() != entries.len() {
        let mut reached: Vec<&str> = order.iter().map(|b| b.0).collect();
        reached.sort_unstable();
        let stranded = parent_names
            .iter()
            .find(|(n, _)| reached.binary_search(n).is_err())
            .map_or("?", |(n, _)| *n);
        return Err(RigError::Cycle {
            bone: stranded.into(),
        });
    }
    Ok(order)
}

/// What a bone's head or tail specification is read against: the base
/// mesh's vertex count and face groups, and the files (for errors).
struct BoneEnds<'a> {
    vertex_count: usize,
    groups: &'a HashMap<String, Vec<u32>>,
    files: &'a RigFiles,
}

impl BoneEnds<'_> {
    /// The base-mesh vertices whose mean is the bone's `end` (head or tail).
    fn regressor(&self, bone: &str, end: &str, spec: Option<&Value>) -> Result<Vec<u32>, RigError> {
        let format = |message: String| RigError::Format {
            path: self.files.rig.clone(),
            message,
        };
        let missing = |what: &str| format(format!("bone '{bone}': {end} has no {what}"));
        let spec = spec.ok_or_else(|| missing("specification"))?;
        let indices = match spec.get("strategy").and_then(Value::as_str) {
            Some("VERTEX") => {
                let i = spec.get("vertex_index").and_then(Value::as_u64);
                vec![self.in_range(bone, i.ok_or_else(|| missing("'vertex_index'"))?)?]
            }
            Some("MEAN") => spec
                .get("vertex_indices")
                .and_then(Value::as_array)
                .ok_or_else(|| missing("'vertex_indices'"))?
                .iter()
                .map(|i| {
                    self.in_range(
                        bone,
                        i.as_u64().ok_or_else(|| missing("integer vertex index"))?,
                    )
                })
                .collect::<Result<Vec<u32>, RigError>>()?,
            Some("CUBE") => {
                let cube = spec
                    .get("cube_name")
                    .and_then(Value::as_str)
                    .ok_or_else(|| missing("'cube_name'"))?;
                self.groups.get(cube).cloned().ok_or_else(|| {
                    format(format!(
                        "bone '{bone}': {end} cube '{cube}' is not a face group of {}",
                        self.files.base.display()
                    ))
                })?
            }
            other => {
                return Err(format(format!(
                    "bone '{bone}': {end} strategy {other:?} is not CUBE, VERTEX or MEAN"
                )));
            }
        };
        if indices.is_empty() {
            return Err(missing("vertices"));
        }
        Ok(indices)
    }

    /// A vertex index of the base mesh, or the error naming the bone.
    fn in_range(&self, bone: &str, index: u64) -> Result<u32, RigError> {
        if index < self.vertex_count as u64 {
            Ok(index as u32)
        } else {
            Err(RigError::VertexOutOfRange {
                path: self.files.rig.clone(),
                bone: bone.into(),
                index,
                vertices: self.vertex_count,
            })
        }
    }
}

/// The vertices of each OBJ face group, and the vertex count.
fn face_groups(obj: &str, path: &Path) -> Result<(usize, HashMap<String, Vec<u32>>), RigError> {
    let mut vertex_count = 0usize;
    let mut groups: HashMap<String, Vec<u32>> = HashMap::new();
    let mut current = String::new();
    for (number, line) in obj.lines().enumerate() {
        let mut tokens = line.split('#').next().unwrap_or("").split_whitespace();
        match tokens.next() {
            Some("v") => vertex_count += 1,
            Some("g") => current = tokens.next().unwrap_or("").to_string(),
            Some("f") => {
                let members = groups.entry(current.clone()).or_default();
                for token in tokens {
                    let index = token
                        .split('/')
                        .next()
                        .and_then(|i| i.parse::<usize>().ok())
                        .filter(|&i| (1..=vertex_count).contains(&i))
                        .ok_or_else(|| RigError::Format {
                            path: path.to_path_buf(),
                            message: format!(
                                "line {}: face index '{token}' is not one of the {vertex_count} vertices so far",
                                number + 1
                            ),
                        })?;
                    members.push((index - 1) as u32);
                }
            }
            _ => {}
        }
    }
    for members in groups.values_mut() {
        members.sort_unstable();
        members.dedup();
    }
    Ok((vertex_count, groups))
}

impl Rig {
    /// Loads the default rig of an asset folder ([`RigFiles::find`]).
    ///
    /// # Errors
    /// As [`RigFiles::find`] and [`Rig::parse`]; [`RigError::Io`] naming a
    /// file that cannot be read.
    pub fn load(dir: &Path) -> Result<Rig, RigError> {
        let files = RigFiles::find(dir)?;
        Rig::parse(
            &read(&files.rig)?,
            &read(&files.weights)?,
            &read(&files.base)?,
            &files,
        )
    }

    /// A rig from the texts of its three files (`files` names them in errors).
    ///
    /// `rig` maps bone names to `parent` (`""` for the root), `roll` and
    /// `head` / `tail`, each with a `strategy`: `CUBE` (the mean of the
    /// vertices of the face group `cube_name`), `VERTEX` (`vertex_index`) or
    /// `MEAN` (`vertex_indices`). `weights` holds `weights`: bone -> list of
    /// `[vertex, weight]`; each body vertex's weights are divided by their sum.
    ///
    /// # Errors
    /// [`RigError::Format`] for bad JSON or a missing field, naming the bone;
    /// [`RigError::Roots`], [`RigError::MissingParent`], [`RigError::Cycle`]
    /// for a broken hierarchy; [`RigError::VertexOutOfRange`],
    /// [`RigError::BadWeight`], [`RigError::UnknownBone`] (a weighted bone the
    /// rig lacks), [`RigError::UnweightedVertex`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::makehuman::{Rig, RigError, RigFiles};
    /// let files = RigFiles { rig: "r.json".into(), weights: "w.json".into(), base: "b.obj".into() };
    /// let obj = "v 0 0 0\nv 0 1 0\n";
    /// let rig = r#"{"a": {"parent": "b", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 0},
    ///                     "tail": {"strategy": "VERTEX", "vertex_index": 1}},
    ///              "b": {"parent": "a", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 0},
    ///                     "tail": {"strategy": "VERTEX", "vertex_index": 1}}}"#;
    /// let err = Rig::parse(rig, r#"{"weights": {}}"#, obj, &files).unwrap_err();
    /// assert!(matches!(err, RigError::Roots { .. }), "{err}");
    /// ```
    pub fn parse(
        rig: &str,
        weights: &str,
        base_obj: &str,
        files: &RigFiles,
    ) -> Result<Rig, RigError> {
        let (vertex_count, groups) = face_groups(base_obj, &files.base)?;
        let rig_path = &files.rig;
        let format = |message: String| RigError::Format {
            path: rig_path.clone(),
            message,
        };
        let Value::Object(entries) = parse_json(rig, rig_path)? else {
            return Err(format("the rig is not a JSON object of bones".into()));
        };
        let order = bone_order(&entries, rig_path)?;
        let ends = BoneEnds {
            vertex_count,
            groups: &groups,
            files,
        };
        let mut bones = Vec::with_capacity(order.len());
        for &(name, parent) in &order {
            let entry = &entries[name];
            let roll = entry
                .get("roll")
                .and_then(Value::as_f64)
                .filter(|r| r.is_finite())
                .ok_or_else(|| format(format!("bone '{name}': no finite 'roll'")))?;
            bones.push(Bone {
                name: name.to_string(),
                parent,
                roll,
                head: ends.regressor(name, "head", entry.get("head"))?,
                tail: ends.regressor(name, "tail", entry.get("tail"))?,
            });
        }
        let mut rig = Rig {
            bones,
            vertex_count,
            starts: Vec::new(),
            influences: Vec::new(),
        };
        rig.read_weights(weights, &files.weights)?;
        Ok(rig)
    }

    fn read_weights(&mut self, text: &str, path: &Path) -> Result<(), RigError> {
        let format = |message: String| RigError::Format {
            path: path.to_path_buf(),
            message,
        };
        let json = parse_json(text, path)?;
        let Some(Value::Object(table)) = json.get("weights") else {
            return Err(format("no object 'weights'".into()));
        };
        let skinned = BODY_VERTICES.min(self.vertex_count);
        let mut per_vertex: Vec<Vec<(u32, f64)>> = vec![Vec::new(); skinned];
        for (name, pairs) in table {
            let bone = self.bone_index(name).ok_or_else(|| RigError::UnknownBone {
                path: path.to_path_buf(),
                bone: name.clone(),
            })?;
            let pairs = pairs
                .as_array()
                .ok_or_else(|| format(format!("bone '{name}': not a list of [vertex, weight]")))?;
            for pair in pairs {
                let (index, weight) = match pair.as_array().map(Vec::as_slice) {
                    Some([i, w]) => (i.as_u64(), w.as_f64()),
                    _ => (None, None),
                };
                let (Some(index), Some(weight)) = (index, weight) else {
                    return Err(format(format!(
                        "bone '{name}': {pair} is not [vertex index, weight]"
                    )));
                };
                if index >= self.vertex_count as u64 {
                    return Err(RigError::VertexOutOfRange {
                        path: path.to_path_buf(),
                        bone: name.clone(),
                        index,
                        vertices: self.vertex_count,
                    });
                }
                if !(weight.is_finite() && weight >= 0.0) {
                    return Err(RigError::BadWeight {
                        path: path.to_path_buf(),
                        bone: name.clone(),
                        index,
                        weight,
                    });
                }
                // Only the body is posed; helper vertices' weights are unused.
                if let Some(list) = per_vertex.get_mut(index as usize)
                    && weight > 0.0
                {
                    list.push((bone as u32, weight));
                }
            }
        }
        self.starts = Vec::with_capacity(skinned + 1);
        self.influences.clear();
        self.starts.push(0);
        for (v, mut list) in per_vertex.into_iter().enumerate() {
            let total: f64 = list.iter().map(|p| p.1).sum();
            if !(total > 0.0 && total.is_finite()) {
                return Err(RigError::UnweightedVertex {
                    path: path.to_path_buf(),
                    index: v,
                });
            }
            list.iter_mut().for_each(|p| p.1 /= total);
            self.influences.extend(list);
            self.starts.push(self.influences.len());
        }
        Ok(())
    }

    /// The number of bones.
    pub fn len(&self) -> usize {
        self.bones.len()
    }

    /// Whether the rig has no bones (never, for a parsed rig).
    pub fn is_empty(&self) -> bool {
        self.bones.is_empty()
    }

    /// The bones' names, parents first.
    pub fn bone_names(&self) -> impl Iterator<Item = &str> {
        self.bones.iter().map(|b| b.name.as_str())
    }

    /// Where a bone is in [`Rig::bone_names`].
    pub fn bone_index(&self, name: &str) -> Option<usize> {
        self.bones.iter().position(|b| b.name == name)
    }

    /// The parent of the bone at `index` (`None` for the root or past the end).
    pub fn parent(&self, index: usize) -> Option<usize> {
        self.bones.get(index).and_then(|b| b.parent)
    }

    /// The base mesh's vertex count, which posing expects.
    pub fn vertex_count(&self) -> usize {
        self.vertex_count
    }

    /// Per body vertex, its `(bone, weight)` pairs (bones as in
    /// [`Rig::bone_names`], weights summing to 1): the skinning weights in
    /// the form [`PartLabels::from_vertex_weights`](crate::PartLabels::from_vertex_weights)
    /// reads, so that the bones become the body's parts.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::makehuman::{Rig, RigFiles};
    /// let files = RigFiles { rig: "r.json".into(), weights: "w.json".into(), base: "b.obj".into() };
    /// let rig = r#"{"a": {"parent": "", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 0},
    ///                     "tail": {"strategy": "VERTEX", "vertex_index": 1}}}"#;
    /// let weights = r#"{"weights": {"a": [[0, 2.0], [1, 0.5]]}}"#;
    /// let rig = Rig::parse(rig, weights, "v 0 0 0\nv 0 1 0\n", &files)?;
    /// assert_eq!(rig.body_weights(), [vec![(0, 1.0)], vec![(0, 1.0)]]); // normalized
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn body_weights(&self) -> Vec<Vec<(usize, f64)>> {
        self.starts
            .windows(2)
            .map(|range| {
                self.influences[range[0]..range[1]]
                    .iter()
                    .map(|&(b, w)| (b as usize, w))
                    .collect()
            })
            .collect()
    }
}
