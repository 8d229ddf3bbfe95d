//! How a law's failure travels from a check to the [`LawViolation`] a suite
//! reports: inside proptest as a [`TestCaseError`] whose message carries the
//! law's name and the detail.

use super::LawViolation;
use proptest::test_runner::TestCaseError;

/// Separates the law's name from the detail in a failure's message.
const SEPARATOR: char = '\u{1f}';

/// A failed law inside the checker, with what differed.
#[derive(Debug)]
pub(super) struct Failure {
    law: String,
    detail: String,
}

impl Failure {
    /// The failure as having happened in factor `index`.
    pub(super) fn in_factor(self, index: usize) -> Failure {
        Failure {
            detail: format!("factor {index}: {}", self.detail),
            ..self
        }
    }

    /// The failure as having happened outside every factor's block.
    pub(super) fn outside_factors(self) -> Failure {
        Failure {
            detail: format!("outside the factors' blocks: {}", self.detail),
            ..self
        }
    }
}

impl From<Failure> for TestCaseError {
    fn from(f: Failure) -> TestCaseError {
        TestCaseError::fail(format!("{}{SEPARATOR}{}", f.law, f.detail))
    }
}

/// A failure of `law`.
pub(super) fn fail(law: &str, detail: String) -> Failure {
    Failure {
        law: law.to_string(),
        detail,
    }
}

/// `Ok` when `ok`, else a failure of `law` with the detail.
pub(super) fn ensure(ok: bool, law: &str, detail: impl FnOnce() -> String) -> Result<(), Failure> {
    if ok { Ok(()) } else { Err(fail(law, detail())) }
}

/// The message of a proptest failure.
pub(super) fn reason_text(e: &TestCaseError) -> String {
    match e {
        TestCaseError::Fail(reason) | TestCaseError::Reject(reason) => reason.message().to_string(),
    }
}

/// A violation of `law`.
pub(super) fn violation(law: &str, detail: String) -> LawViolation {
    LawViolation {
        law: law.to_string(),
        detail,
    }
}

/// The violation a failure's message describes, with the failing case.
pub(super) fn violation_from_reason(reason: &str, case: &str) -> LawViolation {
    let (law, detail) = reason.split_once(SEPARATOR).unwrap_or(("unknown", reason));
    violation(law, format!("{detail}\ncase: {case}"))
}
