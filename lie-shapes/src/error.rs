//! The typed errors of the crate: each names what was wrong and where.

use std::path::PathBuf;
use thiserror::Error;

/// Where in a file a problem is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// A 1-based line of a text file.
    Line(usize),
    /// A byte offset into a binary file.
    Byte(usize),
    /// The file as a whole.
    File,
}

impl Location {
    /// `", line 3"`, `", byte 7"`, or nothing for the file as a whole: what
    /// follows a file's name in a message.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::Location;
    /// assert_eq!(format!("a.obj{}: bad", Location::Line(3).after_name()), "a.obj, line 3: bad");
    /// assert_eq!(format!("a.obj{}: bad", Location::File.after_name()), "a.obj: bad");
    /// ```
    pub fn after_name(self) -> String {
        match self {
            Location::File => String::new(),
            other => format!(", {other}"),
        }
    }
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Line(line) => write!(f, "line {line}"),
            Location::Byte(offset) => write!(f, "byte {offset}"),
            Location::File => write!(f, "the file"),
        }
    }
}

/// What is wrong with a mesh, or with the file it came from.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum MeshError {
    /// The file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file's content is malformed.
    #[error("{}{}: {message}", path.display(), location.after_name())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Where in the file.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// The mesh itself is invalid (no file involved, or found after parsing).
    #[error("invalid mesh: {0}")]
    Invalid(String),
    /// A mesh of a registered set differs in topology from the template.
    #[error("{}: topology differs from the template {}: {reason}", path.display(), template.display())]
    TopologyMismatch {
        /// The differing file.
        path: PathBuf,
        /// The template's file.
        template: PathBuf,
        /// How it differs.
        reason: String,
    },
    /// A directory holds no mesh files.
    #[error("{}: no .obj or .ply files", path.display())]
    EmptyDirectory {
        /// The directory.
        path: PathBuf,
    },
}

impl MeshError {
    pub(crate) fn parse(
        path: &std::path::Path,
        location: Location,
        message: impl Into<String>,
    ) -> Self {
        MeshError::Parse {
            path: path.to_path_buf(),
            location,
            message: message.into(),
        }
    }

    pub(crate) fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        MeshError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// Why a triangle deformation could not be encoded.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum DeformationError {
    /// A template triangle has (numerically) zero area: its frame is undefined.
    #[error("template triangle {triangle} is degenerate ({reason})")]
    DegenerateTemplate {
        /// The triangle's index.
        triangle: usize,
        /// Which quantity vanished.
        reason: &'static str,
    },
    /// A target triangle has (numerically) zero area or a zero edge: its
    /// scale `S` or stretch `V` would be 0 and their logarithms infinite.
    #[error("target triangle {triangle} is degenerate ({reason})")]
    DegenerateTarget {
        /// The triangle's index.
        triangle: usize,
        /// Which quantity vanished.
        reason: &'static str,
    },
    /// A coordinate is NaN or infinite.
    #[error("triangle {triangle} has a non-finite coordinate")]
    NonFinite {
        /// The triangle's index.
        triangle: usize,
    },
    /// A triangle's deformation is not a valid element of G_T (e.g. built
    /// unchecked from a non-finite tangent).
    #[error("the deformation of triangle {triangle} is not valid: {source}")]
    InvalidElement {
        /// The triangle's index.
        triangle: usize,
        /// What is wrong with the element.
        #[source]
        source: lie_groups::LieError,
    },
    /// The two sides have different sizes.
    #[error("{what}: expected {expected}, found {found}")]
    SizeMismatch {
        /// What was counted.
        what: &'static str,
        /// The count needed.
        expected: usize,
        /// The count given.
        found: usize,
    },
}

/// Why a least-squares reconstruction could not be set up or solved.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ReconstructionError {
    /// The sparse normal matrix could not be factored.
    #[error("the sparse Cholesky factorization failed: {0}")]
    Factorization(String),
    /// The input has the wrong size.
    #[error("{what}: expected {expected}, found {found}")]
    SizeMismatch {
        /// What was counted.
        what: &'static str,
        /// The count needed.
        expected: usize,
        /// The count given.
        found: usize,
    },
    /// A deformation matrix has a NaN or infinite entry.
    #[error("the deformation matrix of triangle {triangle} is not finite")]
    NonFinite {
        /// The triangle's index.
        triangle: usize,
    },
}
