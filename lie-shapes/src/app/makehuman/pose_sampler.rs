//! Random anatomical poses: each major joint's Euler angles drawn within
//! documented ranges of motion, scaled by a spread; and pose tables (CSV), so
//! that a posed population is reproducible from its files.
//!
//! The ranges and their sources are tabled in `docs/posing.md`.

use super::parameters::Stream;
use super::{Pose, RigError};
use crate::app::csv_table::{TableError, parse_table};
use std::path::Path;

/// One joint's range of motion about its bone's local axes, in degrees,
/// relative to the rig's rest (A-)pose; for a paired joint the table gives
/// the left side (`.L`), and the right side mirrors it (x kept, y and z
/// negated). Local axes of the MPFB2 rig: x bends (positive: spine and neck
/// flexion, shoulder flexion, elbow and knee flexion, hip extension, ankle
/// plantar flexion, clavicle protraction), y twists along the bone, z bends
/// sideways (positive on the left: shoulder abduction, hip adduction,
/// clavicle elevation, foot inversion, spine and neck bending to the right).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimit {
    /// The bone (without `.L` / `.R` for a paired joint).
    pub bone: &'static str,
    /// Whether the joint exists on both sides.
    pub paired: bool,
    /// `(lowest, highest)` angle about local x, y, z, in degrees.
    pub degrees: [(f64, f64); 3],
}

const fn joint(bone: &'static str, paired: bool, degrees: [(f64, f64); 3]) -> JointLimit {
    JointLimit {
        bone,
        paired,
        degrees,
    }
}

// Thoracolumbar spine (AAOS): flexion 80, extension 25, lateral bending 35,
// rotation 45, shared equally by the five spine bones.
const SPINE: [(f64, f64); 3] = [(-25.0 / 5.0, 80.0 / 5.0), (-9.0, 9.0), (-7.0, 7.0)];
// Cervical spine and head (AAOS): flexion 45, extension 45, lateral bending
// 45, rotation 60, shared by neck01-03 and head.
const NECK: [(f64, f64); 3] = [(-11.25, 11.25), (-15.0, 15.0), (-11.25, 11.25)];

/// The sampled joints and their ranges (sources: `docs/posing.md`).
pub const JOINT_LIMITS: [JointLimit; 18] = [
    joint("spine05", false, SPINE),
    joint("spine04", false, SPINE),
    joint("spine03", false, SPINE),
    joint("spine02", false, SPINE),
    joint("spine01", false, SPINE),
    joint("neck01", false, NECK),
    joint("neck02", false, NECK),
    joint("neck03", false, NECK),
    joint("head", false, NECK),
    // Sternoclavicular: protraction/retraction 15, elevation 30, depression 10.
    joint("clavicle", true, [(-15.0, 15.0), (0.0, 0.0), (-10.0, 30.0)]),
    // Glenohumeral share of the shoulder (2:1 scapulohumeral rhythm: 120 of
    // 180 flexion and abduction), extension 60, rotation 70 shared with the
    // twist bone; the rest pose is abducted about 40.
    joint(
        "upperarm01",
        true,
        [(-60.0, 120.0), (-35.0, 35.0), (-40.0, 80.0)],
    ),
    joint("upperarm02", true, [(0.0, 0.0), (-35.0, 35.0), (0.0, 0.0)]),
    // Elbow: flexion 150 from straight, the rest pose is flexed 37 (the
    // T-pose straightens it by 0.6458 rad); pronation/supination 80, shared
    // by the two forearm bones.
    joint(
        "lowerarm01",
        true,
        [(-37.0, 113.0), (-40.0, 40.0), (0.0, 0.0)],
    ),
    joint("lowerarm02", true, [(0.0, 0.0), (-40.0, 40.0), (0.0, 0.0)]),
    // Wrist: flexion 80 / extension 70, radial 20 / ulnar 30 deviation; the
    // sign of each local axis is not certain, so the smaller side both ways.
    joint("wrist", true, [(-70.0, 70.0), (0.0, 0.0), (-20.0, 20.0)]),
    // Hip: flexion 120, extension 30, abduction 45, adduction 30, internal
    // and external rotation 45.
    joint(
        "upperleg01",
        true,
        [(-120.0, 30.0), (-45.0, 45.0), (-45.0, 30.0)],
    ),
    // Knee: flexion 135.
    joint("lowerleg01", true, [(0.0, 135.0), (0.0, 0.0), (0.0, 0.0)]),
    // Ankle: dorsiflexion 20, plantar flexion 50; inversion 35, eversion 15.
    joint("foot", true, [(-20.0, 50.0), (0.0, 0.0), (-15.0, 35.0)]),
];

impl JointLimit {
    /// The joint's bones with their ranges in radians: one, or `.L` and the
    /// mirrored `.R`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::app::makehuman::JOINT_LIMITS;
    /// let knee = JOINT_LIMITS.iter().find(|j| j.bone == "lowerleg01").unwrap();
    /// let sides = knee.bones();
    /// assert_eq!(sides[0].0, "lowerleg01.L");
    /// assert!((sides[1].1[0].1 - 135f64.to_radians()).abs() < 1e-15);
    /// ```
    pub fn bones(&self) -> Vec<(String, [(f64, f64); 3])> {
        let radians = self.degrees.map(|(a, b)| (a.to_radians(), b.to_radians()));
        if !self.paired {
            return vec![(self.bone.to_string(), radians)];
        }
        let [x, (y0, y1), (z0, z1)] = radians;
        vec![
            (format!("{}.L", self.bone), radians),
            (format!("{}.R", self.bone), [x, (-y1, -y0), (-z1, -z0)]),
        ]
    }
}

/// The sampled bones with their ranges (radians), in the table's order.
fn sampled_bones() -> Vec<(String, [(f64, f64); 3])> {
    JOINT_LIMITS.iter().flat_map(JointLimit::bones).collect()
}

/// `n` random poses: every angle of every joint in [`JOINT_LIMITS`] drawn
/// uniformly within its range, times `spread` (0: the rest pose, 1: the
/// full ranges). Deterministic for a seed, on every platform.
///
/// # Errors
/// [`RigError::Format`] when `spread` is not in `[0, 1]`.
///
/// # Example
///
/// ```
/// use lie_shapes::app::makehuman::sample_poses;
/// let poses = sample_poses(3, 7, 0.5)?;
/// assert_eq!(poses, sample_poses(3, 7, 0.5)?);
/// let knee = poses[0].rotations["lowerleg01.L"][0];
/// assert!((0.0..=0.5 * 135f64.to_radians()).contains(&knee));
/// assert!(sample_poses(2, 7, 0.0)?[1].rotations.values().all(|a| *a == [0.0; 3]));
/// # Ok::<(), lie_shapes::app::makehuman::RigError>(())
/// ```
pub fn sample_poses(n: usize, seed: u64, spread: f64) -> Result<Vec<Pose>, RigError> {
    if !(0.0..=1.0).contains(&spread) {
        return Err(RigError::Format {
            path: "--pose-spread".into(),
            message: format!(
                "the spread {} is not in [0, 1]",
                crate::io::number_text(spread)
            ),
        });
    }
    let bones = sampled_bones();
    let mut stream = Stream::new(seed ^ 0x9E6C_63D0_676A_9A99);
    Ok((0..n)
        .map(|_| {
            let mut pose = Pose::default();
            for (bone, ranges) in &bones {
                let angles = ranges.map(|(low, high)| {
                    let u = stream.uniform();
                    spread * (low + (high - low) * u)
                });
                pose.rotations.insert(bone.clone(), angles);
            }
            pose
        })
        .collect())
}

const AXES: [&str; 3] = ["x", "y", "z"];

/// Writes a pose table (CSV: `id`, then `BONE:x`, `BONE:y`, `BONE:z` for each
/// bone any pose rotates, radians printed to round-trip exactly), through a
/// temporary file and a rename. Translations are not tabled.
///
/// # Errors
/// [`RigError::NonFinitePose`]; [`RigError::Format`] for a pose with
/// translations (they would be lost); [`RigError::Io`].
///
/// # Example
///
/// ```
/// use lie_shapes::app::makehuman::{read_pose_table, sample_poses, write_pose_table};
/// let poses = sample_poses(4, 2, 1.0)?;
/// let path = std::env::temp_dir().join("lie-shapes-doc-poses.csv");
/// write_pose_table(&path, &poses)?;
/// assert_eq!(read_pose_table(&path)?, poses);
/// # std::fs::remove_file(&path).unwrap();
/// # Ok::<(), lie_shapes::app::makehuman::RigError>(())
/// ```
pub fn write_pose_table(path: &Path, poses: &[Pose]) -> Result<(), RigError> {
    use std::fmt::Write;
    let mut bones: Vec<&String> = poses.iter().flat_map(|p| p.rotations.keys()).collect();
    bones.sort_unstable();
    bones.dedup();
    let mut out = String::from("id");
    for bone in &bones {
        for axis in AXES {
            let _ = write!(out, ",{bone}:{axis}");
        }
    }
    out.push('\n');
    for (id, pose) in poses.iter().enumerate() {
        pose.check_finite()?;
        if !pose.translations.is_empty() {
            return Err(RigError::Format {
                path: path.to_path_buf(),
                message: format!("pose {id} has translations, which a pose table does not hold"),
            });
        }
        let _ = write!(out, "{id}");
        for bone in &bones {
            // A bone this pose does not name is at rest, as is [0, 0, 0].
            for angle in pose.rotations.get(*bone).unwrap_or(&[0.0; 3]) {
                let _ = write!(out, ",{angle:?}");
            }
        }
        out.push('\n');
    }
    crate::io::write_atomically(path, out.as_bytes()).map_err(|e| RigError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    })
}

/// Reads a pose table written by [`write_pose_table`].
///
/// # Errors
/// [`RigError::Io`] naming the file, or as [`parse_pose_table`].
pub fn read_pose_table(path: &Path) -> Result<Vec<Pose>, RigError> {
    let text = std::fs::read_to_string(path).map_err(|source| RigError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_pose_table(&text, path)
}

/// Parses a pose table; `path` names the source in errors. Every row gives
/// every tabled bone (a bone at `0,0,0` is at rest but still named, so that
/// the rig checks it when posing).
///
/// # Errors
/// [`RigError::Format`] naming the line and column for a header column that
/// is not `BONE:x|y|z` (or a bone without all three), a wrong field count or
/// a malformed number; [`RigError::NonFinitePose`] naming the bone.
///
/// # Example
///
/// ```
/// use lie_shapes::app::makehuman::parse_pose_table;
/// let poses = parse_pose_table("id,knee:x,knee:y,knee:z\n0,1.5,0,0\n", "p.csv".as_ref())?;
/// assert_eq!(poses[0].rotations["knee"], [1.5, 0.0, 0.0]);
/// let err = parse_pose_table("id,knee:x,knee:y,knee:z\n0,inf,0,0\n", "p.csv".as_ref()).unwrap_err();
/// assert!(err.to_string().contains("knee"), "{err}");
/// # Ok::<(), lie_shapes::app::makehuman::RigError>(())
/// ```
pub fn parse_pose_table(text: &str, path: &Path) -> Result<Vec<Pose>, RigError> {
    let error = |line: usize, message: String| RigError::Format {
        path: path.to_path_buf(),
        message: format!("line {line}: {message}"),
    };
    let table_error = |e: TableError| error(e.line().unwrap_or(1), e.message("fields"));
    let rows = parse_table(text).map_err(table_error)?;
    let names = rows.header.clone();
    if names.first() != Some(&"id") || !(names.len() - 1).is_multiple_of(3) {
        return Err(error(
            1,
            "expected 'id' and then three columns per bone".into(),
        ));
    }
    let mut bones = Vec::new();
    for (k, triple) in names[1..].chunks(3).enumerate() {
        let bone = triple[0].strip_suffix(":x").unwrap_or("");
        let expected = [
            format!("{bone}:x"),
            format!("{bone}:y"),
            format!("{bone}:z"),
        ];
        if bone.is_empty() || triple != expected {
            return Err(error(
                1,
                format!(
                    "columns {}-{} are {triple:?}, not BONE:x, BONE:y, BONE:z",
                    3 * k + 2,
                    3 * k + 4
                ),
            ));
        }
        bones.push(bone.to_string());
    }
    let mut poses = Vec::new();
    for row in rows {
        let (line, fields) = row.map_err(table_error)?;
        let mut pose = Pose::default();
        for (bone, values) in bones.iter().zip(fields[1..].chunks(3)) {
            let mut angles = [0.0; 3];
            for (angle, text) in angles.iter_mut().zip(values) {
                *angle = text
                    .parse()
                    .map_err(|_| error(line, format!("'{text}' ({bone}) is not a number")))?;
            }
            pose.rotations.insert(bone.clone(), angles);
        }
        pose.check_finite()?;
        poses.push(pose);
    }
    Ok(poses)
}
