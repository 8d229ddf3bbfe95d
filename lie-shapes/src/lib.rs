//! Meshes, exact triangle deformations in G_T, least-squares reconstruction and
//! the Lie Bodies shape model.
//!
//! This crate is being built (see the project's open issues). It has no public
//! items yet.
