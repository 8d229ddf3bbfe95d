//! A MakeHuman population that is never held: body `i` is made from its
//! parameter row (and pose) whenever it is asked for, so a fit that passes
//! over the population several times regenerates it on every pass.

use super::{Assets, BodyParameters, MakeHumanError, Pose, Rig, sample_parameters, sample_poses};
use crate::Mesh;
use std::ops::Range;

/// The bodies of a parameter table (each, optionally, in its pose of a pose
/// table), made on demand: what they hold is the assets, the rig and the
/// tables, not the bodies. Body `i` is bit for bit
/// [`Assets::body`] of row `i` (or [`Rig::pose_body`] of row `i` in pose
/// `i`), however often and in whatever order it is made.
///
/// # Example
///
/// ```no_run
/// use lie_shapes::app::makehuman::GeneratedBodies;
/// let data = std::path::Path::new("../shared/data/makehuman");
/// let bodies = GeneratedBodies::sample(data, 20_000, 1, Some(0.5))?;
/// assert_eq!(bodies.len(), 20_000);
/// let body = bodies.body(19_999)?; // made now, not kept
/// assert_eq!(body.vertices().len(), lie_shapes::app::makehuman::BODY_VERTICES);
/// # Ok::<(), lie_shapes::app::makehuman::MakeHumanError>(())
/// ```
pub struct GeneratedBodies {
    assets: Assets,
    parameters: Vec<BodyParameters>,
    posing: Option<(Rig, Vec<Pose>)>,
}

impl std::fmt::Debug for GeneratedBodies {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GeneratedBodies")
            .field("bodies", &self.parameters.len())
            .field("posed", &self.posing.is_some())
            .finish_non_exhaustive()
    }
}

impl GeneratedBodies {
    /// The bodies of `parameters`, each in `poses[i]` if poses are given.
    ///
    /// # Errors
    /// [`MakeHumanError::BadParameter`] when the pose table's length is not
    /// the parameter table's.
    ///
    /// # Panics
    /// Never.
    pub fn new(
        assets: Assets,
        parameters: Vec<BodyParameters>,
        posing: Option<(Rig, Vec<Pose>)>,
    ) -> Result<Self, MakeHumanError> {
        if let Some((_, poses)) = &posing
            && poses.len() != parameters.len()
        {
            return Err(MakeHumanError::BadParameter {
                body: parameters.len().min(poses.len()),
                message: format!(
                    "{} shapes but {} poses: a posed population pairs them",
                    parameters.len(),
                    poses.len()
                ),
            });
        }
        Ok(GeneratedBodies {
            assets,
            parameters,
            posing,
        })
    }

    /// The `count` bodies of seed `seed` of the asset folder `data`, as
    /// `lie-bodies reproduce` samples them ([`sample_parameters`], and with a
    /// pose spread [`sample_poses`] and the folder's rig): body `i` depends
    /// only on the seed and `i`, not on `count`.
    ///
    /// # Errors
    /// The [`MakeHumanError`] of loading the assets or the rig, or of a pose
    /// spread outside `[0, 1]`.
    ///
    /// # Panics
    /// Never.
    pub fn sample(
        data: &std::path::Path,
        count: usize,
        seed: u64,
        pose_spread: Option<f64>,
    ) -> Result<Self, MakeHumanError> {
        let assets = Assets::load(data)?;
        let parameters = sample_parameters(count, seed, &assets.measure_names());
        let posing = match pose_spread {
            Some(spread) => Some((Rig::load(data)?, sample_poses(count, seed, spread)?)),
            None => None,
        };
        Self::new(assets, parameters, posing)
    }

    /// The number of bodies.
    pub fn len(&self) -> usize {
        self.parameters.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.parameters.is_empty()
    }

    /// The assets the bodies are made of.
    pub fn assets(&self) -> &Assets {
        &self.assets
    }

    /// The parameter table.
    pub fn parameters(&self) -> &[BodyParameters] {
        &self.parameters
    }

    /// The rig and the pose table, for posed bodies.
    pub fn posing(&self) -> Option<(&Rig, &[Pose])> {
        self.posing.as_ref().map(|(rig, poses)| (rig, &poses[..]))
    }

    /// Body `index`, made now.
    ///
    /// # Errors
    /// [`MakeHumanError::BadParameter`] for an index beyond the table, and as
    /// [`Assets::body`] and [`Rig::pose_body`].
    ///
    /// # Panics
    /// Never.
    pub fn body(&self, index: usize) -> Result<Mesh, MakeHumanError> {
        let parameters =
            self.parameters
                .get(index)
                .ok_or_else(|| MakeHumanError::BadParameter {
                    body: index,
                    message: format!("no body {index} in a population of {}", self.len()),
                })?;
        match &self.posing {
            Some((rig, poses)) => rig.pose_body(&self.assets, parameters, &poses[index], index),
            None => self.assets.body(parameters, index),
        }
    }

    /// Bodies `range`, made now, in parallel.
    ///
    /// # Errors
    /// As [`GeneratedBodies::body`], for the first failing body.
    ///
    /// # Panics
    /// Never.
    pub fn bodies(&self, range: Range<usize>) -> Result<Vec<Mesh>, MakeHumanError> {
        use rayon::prelude::*;
        range.into_par_iter().map(|i| self.body(i)).collect()
    }
}
