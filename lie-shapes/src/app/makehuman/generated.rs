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

/// The posing of `count` bodies: the asset folder's rig and the poses of
/// seed `seed` with `spread` ([`sample_poses`]; pose `i` depends only on the
/// seed and `i`). The one place a run loads its rig and samples its poses.
///
/// # Errors
/// The [`MakeHumanError`] of loading the rig, or of a spread outside
/// `[0, 1]`.
///
/// # Example
///
/// ```no_run
/// let data = std::path::Path::new("../shared/data/makehuman");
/// let (rig, poses) = lie_shapes::app::makehuman::sample_posing(data, 3, 1, 0.5)?;
/// assert_eq!((poses.len(), rig.len() > 0), (3, true));
/// # Ok::<(), lie_shapes::app::makehuman::MakeHumanError>(())
/// ```
pub fn sample_posing(
    data: &std::path::Path,
    count: usize,
    seed: u64,
    spread: f64,
) -> Result<(Rig, Vec<Pose>), MakeHumanError> {
    Ok((Rig::load(data)?, sample_poses(count, seed, spread)?))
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
        if let Some((_, poses)) = &posing {
            super::skinning::check_pairing(parameters.len(), poses.len())?;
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
        let posing = pose_spread
            .map(|spread| sample_posing(data, count, seed, spread))
            .transpose()?;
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
        let mut one = self.make(&[index], true).map_err(|(_, e)| e)?;
        Ok(one.pop().unwrap_or_else(|| self.assets.base().clone()))
    }

    /// Bodies `range`, made now, in parallel, a few at a time (a batch shares
    /// its reading of the targets: [`Assets::full_vertices_of`]).
    ///
    /// # Errors
    /// As [`GeneratedBodies::body`], for the first failing body.
    ///
    /// # Panics
    /// Never.
    pub fn bodies(&self, range: Range<usize>) -> Result<Vec<Mesh>, MakeHumanError> {
        self.bodies_named(range).map_err(|(_, e)| e)
    }

    /// Bodies `range` at rest (unposed, whatever the pose table), as
    /// [`GeneratedBodies::bodies`] makes them.
    ///
    /// # Errors
    /// As [`GeneratedBodies::bodies`].
    ///
    /// # Panics
    /// Never.
    pub fn rest_bodies(&self, range: Range<usize>) -> Result<Vec<Mesh>, MakeHumanError> {
        self.made(range, false).map_err(|(_, e)| e)
    }

    /// [`GeneratedBodies::bodies`], the error with the index of its body.
    pub(crate) fn bodies_named(
        &self,
        range: Range<usize>,
    ) -> Result<Vec<Mesh>, (usize, MakeHumanError)> {
        self.made(range, true)
    }

    /// Bodies `range` in batches, in parallel, posed if `posed` and posing.
    fn made(&self, range: Range<usize>, posed: bool) -> Result<Vec<Mesh>, (usize, MakeHumanError)> {
        use rayon::prelude::*;
        let indices: Vec<usize> = range.collect();
        let batches: Vec<Vec<Mesh>> = indices
            .par_chunks(BATCH)
            .map(|batch| self.make(batch, posed))
            .collect::<Result<_, _>>()?;
        Ok(batches.into_iter().flatten().collect())
    }

    /// The bodies of `indices`, made together (posed if `posed` and
    /// posing); an error names its body.
    fn make(&self, indices: &[usize], posed: bool) -> Result<Vec<Mesh>, (usize, MakeHumanError)> {
        let rows = indices
            .iter()
            .map(|&i| match self.parameters.get(i) {
                Some(row) => Ok((row, i)),
                None => Err((
                    i,
                    MakeHumanError::BadParameter {
                        body: i,
                        message: format!("no body {i} in a population of {}", self.len()),
                    },
                )),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let first = indices.first().copied().unwrap_or(0);
        let named = |e: MakeHumanError| match &e {
            MakeHumanError::BadParameter { body, .. } => (*body, e),
            _ => (first, e),
        };
        let all = self.assets.full_vertices_of(&rows).map_err(named)?;
        let base = self.assets.base();
        all.into_iter()
            .zip(indices)
            .map(|(mut vertices, &i)| {
                let made = match self.posing.as_ref().filter(|_| posed) {
                    Some((rig, poses)) => rig
                        .pose_vertices(&vertices, &poses[i])
                        .map_err(MakeHumanError::from)
                        .and_then(|posed| Ok(base.with_vertices(posed)?)),
                    None => {
                        vertices.truncate(super::BODY_VERTICES);
                        base.with_vertices(vertices).map_err(MakeHumanError::from)
                    }
                };
                made.map_err(|e| (i, e))
            })
            .collect()
    }
}

/// Bodies made together by one thread: 16 bodies' vertices (7.4 MB) stay in
/// the cache while the targets stream past them once.
const BATCH: usize = 16;
