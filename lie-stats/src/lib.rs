//! Statistics on Lie groups, generic over [`lie_groups::LieGroup`].
//!
//! This crate is being built: the Karcher mean, principal geodesic analysis and
//! geodesic paths land here (see the project's open issues). It has no public
//! items yet.
