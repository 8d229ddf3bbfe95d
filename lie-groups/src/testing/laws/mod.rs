//! The laws of each trait, one module each, checked in the order of the
//! layers: a broken core shows in its own laws before a derived operation
//! built on it fails.

mod closed_forms;
mod core;
mod factored;
mod metric;
mod vocabulary;

use super::case::Case;
use super::failure::Failure;
use crate::{Factored, LieGroupExt};

/// Checks every law of every trait on one case, the Jacobians last (they
/// build on all the rest).
pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    factored::check(case)?;
    core::check(case)?;
    closed_forms::check(case)?;
    vocabulary::check(case)?;
    metric::check(case)?;
    super::jacobians::check(case)
}
