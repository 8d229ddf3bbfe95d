//! A pose: per-bone local rotations (Blender Euler XYZ) and translations, as
//! MPFB2's pose JSON holds them.

use super::RigError;
use nalgebra::Rotation3;
use serde_json::{Map, Value, json};
use std::collections::BTreeMap;
use std::path::Path;

/// A pose: bones the pose does not name stay at rest.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::app::makehuman::Pose;
/// let mut pose = Pose::default();
/// pose.rotations.insert("lowerleg01.L".into(), [1.2, 0.0, 0.0]);
/// let text = pose.to_json();
/// let back = Pose::parse_json(&text, "p.json".as_ref())?;
/// assert_eq!(back, pose);
/// assert_relative_eq!(Pose::euler_xyz([0.3, 0.0, 0.0]).angle(), 0.3, epsilon = 1e-15);
/// # Ok::<(), lie_shapes::app::makehuman::RigError>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pose {
    /// Bone -> Euler angles `[x, y, z]` in radians, Blender order 'XYZ'
    /// (`R = Rz Ry Rx`), in the bone's local rest frame.
    pub rotations: BTreeMap<String, [f64; 3]>,
    /// Bone -> translation in metres, in the bone's local rest frame (scaled
    /// by the body's proportions, see `original_shoulder_width`).
    pub translations: BTreeMap<String, [f64; 3]>,
    /// The shoulder width (m) the translations were made for: x and y are
    /// scaled by the body's shoulder width over this.
    pub original_shoulder_width: Option<f64>,
    /// The spine length (m) the translations were made for: z is scaled by
    /// the body's spine length over this.
    pub original_spine_length: Option<f64>,
}

impl Pose {
    /// The rotation of Blender Euler angles `[x, y, z]`, order 'XYZ':
    /// `Rz(z) Ry(y) Rx(x)`.
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_shapes::app::makehuman::Pose;
    /// use nalgebra::{Rotation3, Vector3};
    /// let [x, y, z] = [0.1, -0.7, 2.0];
    /// let product = Rotation3::from_axis_angle(&Vector3::z_axis(), z)
    ///     * Rotation3::from_axis_angle(&Vector3::y_axis(), y)
    ///     * Rotation3::from_axis_angle(&Vector3::x_axis(), x);
    /// assert_relative_eq!(Pose::euler_xyz([x, y, z]), product, epsilon = 1e-15);
    /// ```
    pub fn euler_xyz(angles: [f64; 3]) -> Rotation3<f64> {
        // nalgebra's (roll, pitch, yaw) is Rz(yaw) Ry(pitch) Rx(roll).
        Rotation3::from_euler_angles(angles[0], angles[1], angles[2])
    }

    /// The first bone with a non-finite angle, translation or scale length.
    ///
    /// # Errors
    /// [`RigError::NonFinitePose`] naming the bone (or the length's name).
    pub fn check_finite(&self) -> Result<(), RigError> {
        let values = self
            .rotations
            .iter()
            .chain(&self.translations)
            .flat_map(|(bone, v)| v.iter().map(move |x| (bone.as_str(), *x)));
        let lengths = [
            ("original_shoulder_width", self.original_shoulder_width),
            ("original_spine_length", self.original_spine_length),
        ];
        let lengths = lengths
            .into_iter()
            .filter_map(|(name, value)| value.map(|v| (name, v)));
        for (bone, value) in values.chain(lengths) {
            if !value.is_finite() {
                return Err(RigError::NonFinitePose {
                    bone: bone.into(),
                    value,
                });
            }
        }
        Ok(())
    }

    /// Parses MPFB2's pose JSON: `bone_rotations` and optional
    /// `bone_translations` (bone -> `[x, y, z]`), optional
    /// `original_shoulder_width` and `original_spine_length`; other fields
    /// (`skeleton_type`, ...) are ignored. `path` names the source in errors.
    ///
    /// # Errors
    /// [`RigError::Format`] for bad JSON or a value that is not three numbers,
    /// naming the bone; [`RigError::NonFinitePose`].
    pub fn parse_json(text: &str, path: &Path) -> Result<Pose, RigError> {
        let format = |message: String| RigError::Format {
            path: path.to_path_buf(),
            message,
        };
        let json: Value = serde_json::from_str(crate::io::strip_byte_order_mark(text))
            .map_err(|e| format(format!("not valid JSON: {e}")))?;
        let Value::Object(fields) = json else {
            return Err(format("a pose is a JSON object".into()));
        };
        let table = |key: &str| -> Result<BTreeMap<String, [f64; 3]>, RigError> {
            let Some(value) = fields.get(key) else {
                return Ok(BTreeMap::new());
            };
            let Value::Object(bones) = value else {
                return Err(format(format!("'{key}' is not an object of bones")));
            };
            bones
                .iter()
                .map(|(bone, v)| {
                    let three = v
                        .as_array()
                        .filter(|a| a.len() == 3)
                        .and_then(|a| Some([a[0].as_f64()?, a[1].as_f64()?, a[2].as_f64()?]))
                        .ok_or_else(|| {
                            format(format!("{key} of bone '{bone}': {v} is not [x, y, z]"))
                        })?;
                    Ok((bone.clone(), three))
                })
                .collect()
        };
        let length = |key: &str| -> Result<Option<f64>, RigError> {
            match fields.get(key) {
                None | Some(Value::Null) => Ok(None),
                Some(v) => v
                    .as_f64()
                    .filter(|x| *x > 0.0)
                    .map(Some)
                    .ok_or_else(|| format(format!("'{key}' = {v} is not a positive number"))),
            }
        };
        let pose = Pose {
            rotations: table("bone_rotations")?,
            translations: table("bone_translations")?,
            original_shoulder_width: length("original_shoulder_width")?,
            original_spine_length: length("original_spine_length")?,
        };
        pose.check_finite()?;
        Ok(pose)
    }

    /// Reads a pose JSON file.
    ///
    /// # Errors
    /// [`RigError::Io`] naming the file, or as [`Pose::parse_json`].
    pub fn read(path: &Path) -> Result<Pose, RigError> {
        let text = std::fs::read_to_string(path).map_err(|source| RigError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Pose::parse_json(&text, path)
    }

    /// The pose as MPFB2 pose JSON (numbers printed to round-trip exactly).
    pub fn to_json(&self) -> String {
        let table = |t: &BTreeMap<String, [f64; 3]>| {
            Value::Object(
                t.iter()
                    .map(|(b, v)| (b.clone(), json!(v)))
                    .collect::<Map<_, _>>(),
            )
        };
        let mut fields = Map::new();
        fields.insert("bone_rotations".into(), table(&self.rotations));
        if !self.translations.is_empty() {
            fields.insert("bone_translations".into(), table(&self.translations));
        }
        fields.insert("has_ik_bones".into(), json!(false));
        if let Some(w) = self.original_shoulder_width {
            fields.insert("original_shoulder_width".into(), json!(w));
        }
        if let Some(l) = self.original_spine_length {
            fields.insert("original_spine_length".into(), json!(l));
        }
        fields.insert("skeleton_type".into(), json!("default"));
        // A map of strings and finite numbers always serializes.
        serde_json::to_string_pretty(&Value::Object(fields)).unwrap_or_default()
    }

    /// Writes the pose as JSON, through a temporary file and a rename.
    ///
    /// # Errors
    /// [`RigError::NonFinitePose`] (JSON has no NaN); [`RigError::Io`].
    pub fn write(&self, path: &Path) -> Result<(), RigError> {
        self.check_finite()?;
        crate::io::write_atomically(path, self.to_json().as_bytes()).map_err(|e| RigError::Io {
            path: path.to_path_buf(),
            source: std::io::Error::other(e.to_string()),
        })
    }
}
