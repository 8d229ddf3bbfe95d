//! Posing a body: joints regressed from its vertices, rest frames with roll,
//! forward kinematics and linear blend skinning, as the reference
//! `makehuman_pose.py` specifies.

use super::{Assets, BodyParameters, MakeHumanError, Pose, Rig, RigError};
use crate::Mesh;
use lie_groups::SO3;
use nalgebra::{IsometryMatrix3, Matrix3, Matrix3x4, Rotation3, Translation3, Vector3};

/// From the OBJ frame (decimetres, Y up) to the rig's (metres, Z up).
fn to_rig(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(0.1 * v.x, -0.1 * v.z, 0.1 * v.y)
}

/// From the rig's frame back to the OBJ frame.
fn from_rig(w: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(10.0 * w.x, 10.0 * w.z, -10.0 * w.y)
}

/// The smallest rotation taking +Y onto the unit vector `y` (Rodrigues);
/// for `y = -Y`, the half turn about X.
fn align_y_to(y: &Vector3<f64>) -> Matrix3<f64> {
    let axis = Vector3::y().cross(y);
    let (sin, cos) = (axis.norm(), y.y);
    if sin < 1e-12 {
        return if cos > 0.0 {
            Matrix3::identity()
        } else {
            Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0))
        };
    }
    let k = axis / sin;
    let cross = k.cross_matrix();
    let angle = sin.atan2(cos);
    Matrix3::identity() + cross * angle.sin() + cross * cross * (1.0 - angle.cos())
}

/// A body's rest skeleton: joint positions and rest frames `P = [R | head]`
/// in the rig's frame (metres, Z up).
#[derive(Clone, Debug, PartialEq)]
pub struct RestFrames {
    /// Each bone's head.
    pub heads: Vec<Vector3<f64>>,
    /// Each bone's tail.
    pub tails: Vec<Vector3<f64>>,
    /// Each bone's rest frame.
    pub frames: Vec<IsometryMatrix3<f64>>,
}

fn mean_of(vertices: &[Vector3<f64>], indices: &[u32]) -> Vector3<f64> {
    let sum: Vector3<f64> = indices.iter().map(|&i| to_rig(&vertices[i as usize])).sum();
    sum / indices.len() as f64
}

impl Rig {
    /// The rest skeleton of a body given all its base-mesh vertices (OBJ
    /// frame): heads and tails are means of their vertices, and a bone's rest
    /// rotation is the smallest rotation taking +Y onto tail - head, times
    /// `Ry(roll)`.
    ///
    /// # Errors
    /// [`RigError::VertexCount`] when `vertices` is not the rig's base mesh;
    /// [`RigError::DegenerateBone`] when a head and tail coincide.
    pub fn rest_frames(&self, vertices: &[Vector3<f64>]) -> Result<RestFrames, RigError> {
        if vertices.len() != self.vertex_count {
            return Err(RigError::VertexCount {
                expected: self.vertex_count,
                given: vertices.len(),
            });
        }
        let mut rest = RestFrames {
            heads: Vec::with_capacity(self.len()),
            tails: Vec::with_capacity(self.len()),
            frames: Vec::with_capacity(self.len()),
        };
        for bone in &self.bones {
            let head = mean_of(vertices, &bone.head);
            let tail = mean_of(vertices, &bone.tail);
            let direction = tail - head;
            let length = direction.norm();
            // Also catches non-finite vertices, which would make NaN frames.
            if !(length > 0.0 && length.is_finite()) {
                return Err(RigError::DegenerateBone {
                    bone: bone.name.clone(),
                });
            }
            let roll = Rotation3::from_axis_angle(&Vector3::y_axis(), bone.roll);
            let rotation = align_y_to(&(direction / length)) * roll.matrix();
            rest.frames.push(IsometryMatrix3::from_parts(
                Translation3::from(head),
                Rotation3::from_matrix_unchecked(rotation),
            ));
            rest.heads.push(head);
            rest.tails.push(tail);
        }
        Ok(rest)
    }

    /// The skinning transforms `T_b = W_b P_b^-1` of a pose (rig frame), by
    /// forward kinematics: `W_root = P_root D_root`, `W_child = W_parent
    /// P_parent^-1 P_child D_child`, with `D = [Rz Ry Rx | t]` from the pose.
    /// Translations are scaled as MPFB2 does: x and y by the body's shoulder
    /// width over the pose's, z by its spine length over the pose's.
    ///
    /// # Errors
    /// [`RigError::UnknownBone`] for a pose bone the rig lacks (or, with
    /// translations, a rig without `spine01`, `spine05`, `shoulder01.L/R`);
    /// [`RigError::NonFinitePose`].
    pub fn skinning_transforms(
        &self,
        rest: &RestFrames,
        pose: &Pose,
    ) -> Result<Vec<IsometryMatrix3<f64>>, RigError> {
        pose.check_finite()?;
        let index = |bone: &str| {
            self.bone_index(bone).ok_or_else(|| RigError::UnknownBone {
                path: "pose".into(),
                bone: bone.into(),
            })
        };
        let mut local = vec![IsometryMatrix3::identity(); self.len()];
        for (bone, angles) in &pose.rotations {
            local[index(bone)?].rotation = Pose::euler_xyz(*angles);
        }
        if !pose.translations.is_empty() {
            let spine = (rest.heads[index("spine05")?] - rest.tails[index("spine01")?]).norm();
            let shoulder =
                (rest.tails[index("shoulder01.L")?] - rest.tails[index("shoulder01.R")?]).norm();
            let xy = shoulder / pose.original_shoulder_width.unwrap_or(shoulder);
            let z = spine / pose.original_spine_length.unwrap_or(spine);
            for (bone, t) in &pose.translations {
                local[index(bone)?].translation = Translation3::new(t[0] * xy, t[1] * xy, t[2] * z);
            }
        }
        let mut world: Vec<IsometryMatrix3<f64>> = Vec::with_capacity(self.len());
        for (b, bone) in self.bones.iter().enumerate() {
            let placed = rest.frames[b] * local[b];
            world.push(match bone.parent {
                None => placed,
                Some(p) => world[p] * rest.frames[p].inverse() * placed,
            });
        }
        Ok(world
            .iter()
            .zip(&rest.frames)
            .map(|(w, p)| w * p.inverse())
            .collect())
    }

    /// Each bone's rotation from its rest frame to its posed one, `W_b P_b^-1`
    /// without the translation, in the OBJ frame (`C^T R C` for the change
    /// of axes `C`; the units' scale cancels): what a triangle moved by that
    /// bone alone is turned by, so the known pose of the body's parts. Of a
    /// body given all its base-mesh vertices.
    ///
    /// # Errors
    /// As [`Rig::rest_frames`] and [`Rig::skinning_transforms`].
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_shapes::app::makehuman::{Pose, Rig, RigFiles};
    /// use nalgebra::{Rotation3, Vector3};
    /// let files = RigFiles { rig: "r.json".into(), weights: "w.json".into(), base: "b.obj".into() };
    /// // One bone along the OBJ frame's +Y (the rig's +Z).
    /// let rig = r#"{"a": {"parent": "", "roll": 0, "head": {"strategy": "VERTEX", "vertex_index": 0},
    ///                     "tail": {"strategy": "VERTEX", "vertex_index": 1}}}"#;
    /// let rig = Rig::parse(rig, r#"{"weights": {"a": [[0, 1.0], [1, 1.0]]}}"#, "v 0 0 0\nv 0 1 0\n", &files)?;
    /// let mut pose = Pose::default();
    /// pose.rotations.insert("a".into(), [0.0, 0.4, 0.0]); // a twist about the bone's own axis
    /// let vertices = [Vector3::zeros(), Vector3::y()];
    /// let turn = rig.bone_rotations(&vertices, &pose)?;
    /// let about_y = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.4);
    /// assert_relative_eq!(*turn[0].as_matrix(), *about_y.matrix(), epsilon = 1e-15);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn bone_rotations(
        &self,
        vertices: &[Vector3<f64>],
        pose: &Pose,
    ) -> Result<Vec<SO3>, RigError> {
        let rest = self.rest_frames(vertices)?;
        Ok(self
            .skinning_transforms(&rest, pose)?
            .iter()
            .map(|t| {
                let r = t.rotation.matrix();
                let columns = [0, 1, 2].map(|j| from_rig(&(r * to_rig(&Vector3::ith(j, 1.0)))));
                SO3::from_matrix_unchecked(Matrix3::from_columns(&columns))
            })
            .collect())
    }

    /// The posed body vertices (the first [`super::BODY_VERTICES`], OBJ frame) of a
    /// body given all its base-mesh vertices: each vertex moves by its
    /// weighted blend of the skinning transforms, `v' = sum_b w_vb T_b v`.
    ///
    /// # Errors
    /// As [`Rig::rest_frames`] and [`Rig::skinning_transforms`];
    /// [`RigError::Overflow`] for a posed vertex out of the floating-point
    /// range.
    pub fn pose_vertices(
        &self,
        vertices: &[Vector3<f64>],
        pose: &Pose,
    ) -> Result<Vec<Vector3<f64>>, RigError> {
        let rest = self.rest_frames(vertices)?;
        let transforms: Vec<Matrix3x4<f64>> = self
            .skinning_transforms(&rest, pose)?
            .iter()
            .map(|t| t.to_homogeneous().fixed_view::<3, 4>(0, 0).into_owned())
            .collect();
        let posed: Vec<Vector3<f64>> = self
            .starts
            .windows(2)
            .zip(vertices)
            .map(|(range, v)| {
                let blend: Matrix3x4<f64> = self.influences[range[0]..range[1]]
                    .iter()
                    .map(|&(b, w)| transforms[b as usize] * w)
                    .sum();
                from_rig(&(blend * to_rig(v).push(1.0)))
            })
            .collect();
        match posed.iter().position(|v| !v.iter().all(|c| c.is_finite())) {
            Some(vertex) => Err(RigError::Overflow { vertex }),
            None => Ok(posed),
        }
    }

    /// A body of a parameter table in a pose: the morphed base mesh, posed,
    /// as a mesh of the body's topology (26,756 triangles).
    ///
    /// # Errors
    /// As [`Assets::full_vertices`] and [`Rig::pose_vertices`].
    pub fn pose_body(
        &self,
        assets: &Assets,
        parameters: &BodyParameters,
        pose: &Pose,
        body: usize,
    ) -> Result<Mesh, MakeHumanError> {
        let vertices = assets.full_vertices(parameters, body)?;
        let posed = self.pose_vertices(&vertices, pose)?;
        Ok(assets.base().with_vertices(posed)?)
    }
}

/// A shape x pose population: body `i` has shape `parameters[i]` and pose
/// `poses[i]` (repeat rows of either table for every shape in several poses or
/// one pose on several shapes). In parallel.
///
/// # Errors
/// [`MakeHumanError::BadParameter`] when the tables' lengths differ; as
/// [`Rig::pose_body`] for the first failing body.
pub fn posed_population(
    assets: &Assets,
    rig: &Rig,
    parameters: &[BodyParameters],
    poses: &[Pose],
) -> Result<Vec<Mesh>, MakeHumanError> {
    use rayon::prelude::*;
    check_pairing(parameters.len(), poses.len())?;
    parameters
        .par_iter()
        .zip(poses)
        .enumerate()
        .map(|(i, (p, pose))| rig.pose_body(assets, p, pose, i))
        .collect()
}

/// That a posed population's shape and pose tables pair up.
///
/// # Errors
/// [`MakeHumanError::BadParameter`] naming both lengths.
pub(crate) fn check_pairing(shapes: usize, poses: usize) -> Result<(), MakeHumanError> {
    if shapes == poses {
        return Ok(());
    }
    Err(MakeHumanError::BadParameter {
        body: shapes.min(poses),
        message: format!("{shapes} shapes but {poses} poses: a posed population pairs them"),
    })
}
