//! The errors of a run: an experiment's (options, inputs, model steps), and
//! a run's on a MakeHuman population (`reproduce`, the sweep, `population`),
//! which holds its stages' errors as they are.

use super::makehuman::MakeHumanError;
use crate::{MeshError, ModelError};
use std::path::PathBuf;
use thiserror::Error;

/// What went wrong in an experiment.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// A model step failed.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// Reading a mesh or writing an output failed.
    #[error(transparent)]
    Mesh(#[from] MeshError),
    /// An option is out of range.
    #[error("invalid option: {0}")]
    Option(String),
    /// An input file or folder holds what the run cannot use (a unit that is
    /// none, a template folder without exactly one mesh).
    #[error("{0}")]
    Input(String),
    /// The targets table is malformed.
    #[error("{}{}: {message}", path.display(), location.after_name())]
    Targets {
        /// The table.
        path: PathBuf,
        /// Where in the table (a 1-based line, or the table as a whole).
        location: crate::error::Location,
        /// What is wrong.
        message: String,
    },
    /// The template cannot carry deformations (a degenerate triangle).
    #[error("template {template}: {source}")]
    Template {
        /// The template's file (or name).
        template: String,
        /// Why.
        #[source]
        source: crate::DeformationError,
    },
    /// A mesh cannot be encoded (a degenerate triangle, say).
    #[error("{mesh}: {source}")]
    Deformation {
        /// The mesh's file name.
        mesh: String,
        /// Why.
        #[source]
        source: crate::DeformationError,
    },
    /// A mesh of a population made when asked for (a generated body) could
    /// not be made.
    #[error("{mesh}: {source}")]
    Made {
        /// The mesh's file name.
        mesh: String,
        /// Why.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A number of the run leaves the floating-point range; the message
    /// names the mesh or the column and the quantity.
    #[error("{0}")]
    NonFinite(String),
    /// A file cannot be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Figure 6's least-squares fit has no finite solution.
    #[error("Figure 6: no finite least-squares fit of {target} from {k} coefficients of {method}")]
    Regression {
        /// The target quantity.
        target: String,
        /// The coefficient count.
        k: usize,
        /// The method.
        method: &'static str,
    },
}

/// What went wrong in `reproduce`.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ReproduceError {
    /// Reading the assets or building bodies failed.
    #[error(transparent)]
    MakeHuman(#[from] MakeHumanError),
    /// The experiment failed (or its options are out of range).
    #[error(transparent)]
    Experiment(#[from] ExperimentError),
    /// Measuring a body failed.
    #[error(transparent)]
    Mesh(#[from] crate::MeshError),
    /// Unposing, reposing or the factored models failed (posed bodies).
    #[error(transparent)]
    Factoring(#[from] crate::FactoringError),
}
