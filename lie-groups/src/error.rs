//! The typed errors of the crate.

use thiserror::Error;

/// What went wrong when building, checking or mapping a group element.
///
/// Every variant names the offending value or position, so that a message
/// read in a log says what to fix.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LieError {
    /// An input number was NaN or infinite.
    #[error("{what} is not finite (found {value})")]
    NonFinite {
        /// Which input it was.
        what: &'static str,
        /// The offending value, as `f64`.
        value: f64,
    },
    /// A quantity that must be strictly positive was not.
    #[error("{what} must be > 0 (found {value})")]
    NotPositive {
        /// Which input it was.
        what: &'static str,
        /// The offending value, as `f64`.
        value: f64,
    },
    /// A matrix given as a rotation is not orthonormal within the tolerance.
    #[error(
        "matrix is not orthonormal: |R^T R - I|_F = {error:e} exceeds the tolerance {tolerance:e}"
    )]
    NotOrthonormal {
        /// The measured `|R^T R - I|_F`.
        error: f64,
        /// The tolerance it was checked against.
        tolerance: f64,
    },
    /// A matrix given as a rotation has a negative determinant (a reflection).
    #[error("matrix has determinant {determinant} (a rotation needs +1)")]
    NotProperRotation {
        /// The measured determinant.
        determinant: f64,
    },
    /// A vector or element has the wrong number of coordinates or factors.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was being sized.
        what: &'static str,
        /// The size that was needed.
        expected: usize,
        /// The size that was given.
        found: usize,
    },
    /// A Jacobian is singular at this tangent (e.g. SO(3) at angle 2 pi).
    #[error("the {which} Jacobian is singular at this tangent vector")]
    SingularJacobian {
        /// `"right"` or `"left"`.
        which: &'static str,
    },
    /// An error inside one factor of a product or power group.
    #[error("factor {index}: {source}")]
    InFactor {
        /// The index of the factor (triangle index for a mesh).
        index: usize,
        /// The error in that factor.
        #[source]
        source: Box<LieError>,
    },
}

impl LieError {
    /// Wraps this error as having happened in factor `index` of a product or power.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::LieError;
    /// let e = LieError::NotPositive { what: "V", value: -1.0 }.in_factor(7);
    /// assert_eq!(e.to_string(), "factor 7: V must be > 0 (found -1)");
    /// ```
    #[must_use]
    pub fn in_factor(self, index: usize) -> LieError {
        LieError::InFactor {
            index,
            source: Box::new(self),
        }
    }

    /// The same error with "right" and "left" exchanged in a singular
    /// Jacobian (inside any factor): what `J_r^-1(-x)` reports becomes the
    /// error of `J_l^-1(x)`.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::LieError;
    /// let e = LieError::SingularJacobian { which: "right" }.in_factor(2);
    /// assert_eq!(e.mirrored().to_string(), "factor 2: the left Jacobian is singular at this tangent vector");
    /// ```
    #[must_use]
    pub fn mirrored(self) -> LieError {
        match self {
            LieError::SingularJacobian { which } => LieError::SingularJacobian {
                which: if which == "right" { "left" } else { "right" },
            },
            LieError::InFactor { index, source } => LieError::InFactor {
                index,
                source: Box::new(source.mirrored()),
            },
            other => other,
        }
    }
}

/// Checks that `value` is finite, naming it in the error.
pub(crate) fn check_finite<T: crate::Real>(what: &'static str, value: T) -> Result<(), LieError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(LieError::NonFinite {
            what,
            value: value.as_f64(),
        })
    }
}

/// Checks that `value` is finite and strictly positive, naming it in the error.
pub(crate) fn check_positive<T: crate::Real>(what: &'static str, value: T) -> Result<(), LieError> {
    check_finite(what, value)?;
    if value > T::zero() {
        Ok(())
    } else {
        Err(LieError::NotPositive {
            what,
            value: value.as_f64(),
        })
    }
}

/// The first non-finite coordinate of a tangent, as an error.
pub(crate) fn check_tangent_finite<T: crate::Real, V: crate::TangentVector<T>>(
    x: &V,
) -> Result<(), LieError> {
    match x.as_slice().iter().find(|c| !c.is_finite()) {
        Some(c) => Err(LieError::NonFinite {
            what: "tangent coordinate",
            value: c.as_f64(),
        }),
        None => Ok(()),
    }
}
