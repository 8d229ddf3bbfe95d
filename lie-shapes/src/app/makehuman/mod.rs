//! A MakeHuman (hm08) body population synthesizer, a port of the reference
//! `makehuman_population.py` shipped with the CC0 assets (that script is the
//! specification; `tests/makehuman.rs` checks this port against its stored
//! bodies).
//!
//! A body is the base mesh's `body` group plus a weighted sum of macro
//! targets, plus the measurement modifiers. A macro target's weight is the
//! product, over the dash-separated tokens of its file name, of the weight of
//! that token (see [`BodyParameters::token_weight`]). Both asset layouts are
//! read: MakeHuman's (`base.obj`, `targets/`) and MPFB2's (`3dobjs/base.obj`,
//! `targets/`, no `measure/` folder).

//!
//! Posing: the MPFB2 rig ([`Rig`], loaded and checked), poses ([`Pose`],
//! MPFB2's pose JSON), forward kinematics and linear blend skinning
//! ([`Rig::pose_vertices`], a port of the reference `makehuman_pose.py`), and
//! random anatomical poses ([`sample_poses`], with pose tables).

mod assets;
mod generated;
mod parameters;
mod pose;
mod pose_sampler;
mod rig;
mod skinning;

pub use assets::{Assets, MakeHumanError, Target};

/// Bodies made at once where a population is made a chunk at a time (by
/// `population` before they are written, by the measurements of Figure 6):
/// memory stays bounded however many are asked for.
pub(crate) const CHUNK: usize = 16;
pub use generated::{GeneratedBodies, sample_posing};
pub use parameters::{
    BodyParameters, parse_parameters, read_parameters, sample_parameters, write_parameters,
};
pub use pose::Pose;
pub use pose_sampler::{
    JOINT_LIMITS, JointLimit, parse_pose_table, read_pose_table, sample_poses, write_pose_table,
};
pub use rig::{Rig, RigError, RigFiles};
pub use skinning::{RestFrames, posed_population};

/// The vertices of the base mesh that form the body (group `body`).
pub const BODY_VERTICES: usize = 13_380;

/// The triangles of the body (its 13,378 quads, each split in two).
pub const BODY_TRIANGLES: usize = 26_756;

/// The vertices of the whole hm08 base mesh, helper geometry included.
pub const BASE_VERTICES: usize = 19_158;
