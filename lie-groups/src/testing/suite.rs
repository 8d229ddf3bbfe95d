//! [`LawSuite`]: the checker of the laws written in the `# Laws` of each
//! trait ([`LieGroup`], [`ClosedForms`](crate::ClosedForms),
//! [`LieGroupExt`], [`FrobeniusMetric`](crate::FrobeniusMetric),
//! [`Factored`]), on the samples of a group.

use super::Sampled;
use super::case::{Case, Inputs};
use super::failure::{Failure, reason_text, violation, violation_from_reason};
use super::layout::Layout;
use super::samples::SampleSet;
use crate::{Factored, LieGroupExt, Real};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestCaseError, TestError, TestRunner};

/// How closely the laws must hold.
///
/// Every comparison is factor by factor (see [`Factored::factor_ranges`]):
/// each factor's block of an element's matrix, a tangent, a point or a
/// Jacobian must satisfy `|lhs_f - rhs_f| <= tol max(1, |lhs_f|, |rhs_f|)`,
/// where `tol` is `relative` for exact laws and `jacobian` for Jacobians
/// against central finite differences, scaled by that factor's normalized
/// condition numbers `|A_f| |A_f^-1| / size_f` of the elements involved
/// (never the whole product's). The finite-difference step is `step` on
/// elements and `step * max(1, |x_f|_inf)` on factor `f` of a tangent.
/// The defaults: `step = eps^(1/3)` and `jacobian = 100 eps^(2/3)`, which
/// balance truncation against rounding (`docs/math.md`).
///
/// # Example
///
/// ```
/// use lie_groups::testing::Tolerance;
/// assert!(Tolerance::for_scalar::<f32>().relative > Tolerance::for_scalar::<f64>().relative);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerance {
    /// Relative tolerance of exact laws.
    pub relative: f64,
    /// Relative tolerance of Jacobians against finite differences.
    pub jacobian: f64,
    /// The finite-difference step.
    pub step: f64,
}

impl Tolerance {
    /// The default tolerances for scalar type `T`.
    ///
    /// # Example
    ///
    /// ```
    /// let t = lie_groups::testing::Tolerance::for_scalar::<f64>();
    /// assert_eq!(t.relative, 256.0 * f64::EPSILON);
    /// ```
    pub fn for_scalar<T: Real>() -> Self {
        let eps = T::EPSILON.as_f64();
        // An exact law's two sides are a few (at most about 8) of the
        // group's operations apart, each a closed form accurate to a few
        // (about 4) eps times the condition numbers the comparison scales
        // by: 32 eps. On top of that, exp of a tangent of size |x| carries the
        // rounding of x itself, |x| eps / 2 relative, which the condition
        // numbers do not see; the hard samples reach |x| = 300 in f64 (scales
        // of e^+-150 composed; measured worst 105 eps, in
        // `interpolate(a, b, 1) = b`) and 88 in f32 (its range). 256 eps covers
        // 32 + 150, in both precisions (3.1e-5 in f32, 5.7e-14 in f64).
        let relative = 256.0 * eps;
        // Central differences: h = eps^(1/3) balances truncation (h^2) and
        // rounding (eps / h) at eps^(2/3); 100 times that leaves room for the
        // constants (third derivatives, the rounding of a few operations).
        Tolerance {
            relative,
            jacobian: 100.0 * eps.powf(2.0 / 3.0),
            step: eps.cbrt(),
        }
    }
}

/// A law that failed, with the (shrunk) failing case.
///
/// # Example
///
/// ```
/// use lie_groups::testing::LawViolation;
/// let v = LawViolation { law: "associativity".into(), detail: "off by 1".into() };
/// assert_eq!(v.to_string(), "law `associativity` violated: off by 1");
/// ```
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("law `{law}` violated: {detail}")]
pub struct LawViolation {
    /// The law's name.
    pub law: String,
    /// What differed, and the failing inputs.
    pub detail: String,
}

/// A checker of every law of the layered traits on one group.
///
/// # Example: a group of one's own, checked in three lines
///
/// ```
/// use lie_groups::{ClosedForms, Factored, FixedLieGroup, FrobeniusMetric, LieError, LieGroup};
/// use lie_groups::testing::{strategies, LawSuite};
/// use nalgebra::{Matrix2, Vector1, Vector2};
/// use proptest::prelude::*;
///
/// /// SO(2), as an angle.
/// #[derive(Clone, Copy, Debug, PartialEq)]
/// struct SO2(f64);
///
/// impl LieGroup for SO2 {
///     type Scalar = f64;
///     type Tangent = Vector1<f64>;
///     type Matrix = Matrix2<f64>;
///     type Jacobian = nalgebra::Matrix1<f64>;
///     type Point = Vector2<f64>;
///     type ActElementJacobian = nalgebra::Matrix2x1<f64>;
///     type ActPointJacobian = Matrix2<f64>;
///     fn dim(&self) -> usize { 1 }
///     fn compose(&self, o: &Self) -> Self { SO2((self.0 + o.0 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI) }
///     fn inverse(&self) -> Self { SO2(-self.0) }
///     fn exp(x: &Vector1<f64>) -> Self { SO2(x[0]).compose(&SO2(0.0)) }
///     fn log(&self) -> Vector1<f64> { Vector1::new(self.0) }
///     fn hat(x: &Vector1<f64>) -> Matrix2<f64> { Matrix2::new(0.0, -x[0], x[0], 0.0) }
///     fn vee(m: &Matrix2<f64>) -> Vector1<f64> { Vector1::new(0.5 * (m[(1, 0)] - m[(0, 1)])) }
///     fn matrix(&self) -> Matrix2<f64> { let (s, c) = self.0.sin_cos(); Matrix2::new(c, -s, s, c) }
///     fn act(&self, p: &Vector2<f64>) -> Vector2<f64> { self.matrix() * p }
///     fn act_with_jacobians(&self, p: &Vector2<f64>) -> (Vector2<f64>, nalgebra::Matrix2x1<f64>, Matrix2<f64>) {
///         let q = self.act(p);
///         (q, nalgebra::Matrix2x1::new(-q[1], q[0]), self.matrix())
///     }
///     fn right_jacobian(_: &Vector1<f64>) -> nalgebra::Matrix1<f64> { nalgebra::Matrix1::identity() }
///     fn validate(&self) -> Result<(), LieError> { Ok(()) }
/// }
/// impl FixedLieGroup for SO2 { const DIM: usize = 1; const MATRIX_SIZE: usize = 2; }
/// // The derived operations, the metric's weights and the factor layout
/// // take their generic forms.
/// impl ClosedForms for SO2 {}
/// impl FrobeniusMetric for SO2 {}
/// impl Factored for SO2 {}
///
/// let elements = (-3.0..3.0).prop_map(SO2).boxed();
/// let suite = LawSuite::new(elements, 1, strategies::point2());
/// suite.with_injectivity_domain(|x| x[0].abs() < 3.1).with_cases(64).run().unwrap();
/// ```
pub struct LawSuite<G: LieGroupExt + Factored> {
    elements: BoxedStrategy<G>,
    dim: usize,
    points: BoxedStrategy<G::Point>,
    hard: Vec<G::Tangent>,
    in_domain: fn(&G::Tangent) -> bool,
    tolerance: Tolerance,
    cases: u32,
}

impl<G: Sampled + LieGroupExt + Factored> LawSuite<G>
where
    G::Tangent: 'static,
    G::Point: 'static,
{
    /// The suite for a group of this crate, with its samples and hard places.
    ///
    /// # Example
    ///
    /// ```
    /// lie_groups::testing::LawSuite::<lie_groups::GA<f64>>::for_group().with_cases(32).run().unwrap();
    /// ```
    pub fn for_group() -> Self {
        LawSuite::new(G::uniform(), G::sample_dim(), G::points())
            .with_hard_tangents(G::hard_tangents())
            .with_injectivity_domain(G::in_injectivity_domain)
    }

    /// The suite for a group of this crate on one named sample set: its
    /// hard tangents are the set's only (each checked once
    /// deterministically, and sampled among the random cases).
    ///
    /// # Example
    ///
    /// ```
    /// use lie_groups::SO3;
    /// use lie_groups::testing::{LawSuite, SampleSet};
    /// LawSuite::<SO3<f64>>::for_sample_set(SampleSet::NearPi).with_cases(0).run().unwrap();
    /// ```
    pub fn for_sample_set(set: SampleSet) -> Self {
        Self::for_group().with_hard_tangents(G::sample_set(set))
    }
}

impl<G: LieGroupExt + Factored + 'static> LawSuite<G>
where
    G::Tangent: 'static,
    G::Point: 'static,
{
    /// A suite for any group: random `elements` of tangent dimension `dim`
    /// and `points` it acts on. The other sample kinds (exp of `N(0, 1)`, near
    /// the identity) are derived.
    pub fn new(elements: BoxedStrategy<G>, dim: usize, points: BoxedStrategy<G::Point>) -> Self {
        LawSuite {
            elements,
            dim,
            points,
            hard: Vec::new(),
            in_domain: |_| true,
            tolerance: Tolerance::for_scalar::<G::Scalar>(),
            cases: 256,
        }
    }

    /// Adds tangents at the group's numerically hard places: they are sampled,
    /// and each is also checked once deterministically.
    #[must_use]
    pub fn with_hard_tangents(mut self, hard: Vec<G::Tangent>) -> Self {
        self.hard = hard;
        self
    }

    /// Where `log(exp x) = x` must hold (default: everywhere).
    #[must_use]
    pub fn with_injectivity_domain(mut self, in_domain: fn(&G::Tangent) -> bool) -> Self {
        self.in_domain = in_domain;
        self
    }

    /// Replaces the tolerances.
    #[must_use]
    pub fn with_tolerance(mut self, tolerance: Tolerance) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// The number of random cases (default 256).
    #[must_use]
    pub fn with_cases(mut self, cases: u32) -> Self {
        self.cases = cases;
        self
    }

    /// Checks every law: first at each hard tangent, then on random cases
    /// (deterministic seed, so a failure reproduces).
    ///
    /// # Errors
    /// The first [`LawViolation`], with the shrunk failing case.
    pub fn run(&self) -> Result<(), LawViolation> {
        let mut runner = TestRunner::new_with_rng(
            Config {
                cases: self.cases,
                failure_persistence: None,
                ..Config::default()
            },
            proptest::test_runner::TestRng::deterministic_rng(
                proptest::test_runner::RngAlgorithm::ChaCha,
            ),
        );
        let point = self
            .points
            .new_tree(&mut runner)
            .map_err(|e| violation("sampling", e.to_string()))?
            .current();
        let sample = self
            .elements
            .new_tree(&mut runner)
            .map_err(|e| violation("sampling", e.to_string()))?
            .current();
        let layout = Layout::of(&sample, &point);
        for i in 0..self.hard.len() {
            let h = |k: usize| self.hard[(i + k) % self.hard.len()].clone();
            let case = (
                G::exp(&h(0)),
                G::exp(&h(1)),
                G::exp(&h(2)),
                h(0),
                h(3),
                point.clone(),
            );
            self.check(&layout, &case).map_err(|e| {
                violation_from_reason(
                    &reason_text(&TestCaseError::from(e)),
                    &format!("hard case {case:?}"),
                )
            })?;
        }
        let elements =
            super::strategies::four_kinds(self.elements.clone(), self.dim, self.hard.clone());
        let tangents =
            super::strategies::tangents::<G::Scalar, G::Tangent>(self.dim, self.hard.clone());
        let strategy = (
            elements.clone(),
            elements.clone(),
            elements,
            tangents.clone(),
            tangents,
            self.points.clone(),
        );
        runner
            .run(&strategy, |case| {
                self.check(&layout, &case).map_err(TestCaseError::from)
            })
            .map_err(|e| match e {
                TestError::Fail(reason, case) => {
                    violation_from_reason(reason.message(), &format!("{case:?}"))
                }
                TestError::Abort(reason) => violation("sampling", reason.to_string()),
            })
    }

    fn check(&self, layout: &Layout, inputs: &Inputs<G>) -> Result<(), Failure> {
        super::laws::check(&Case::new(inputs, layout, &self.tolerance, self.in_domain))
    }
}
