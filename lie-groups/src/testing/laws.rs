//! The generic checker of the laws written in [`LieGroup`]'s docs.

use super::Sampled;
use super::layout::{
    Layout, close_blocks, one_column, point_column, scaled, tangent_column, times, to_f64,
};
use crate::{LieGroup, Real, SquareMatrix, TangentVector};
use nalgebra::DMatrix;
use num_traits::One;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, TestCaseError, TestError, TestRunner};

/// How closely the laws must hold.
///
/// Every comparison is factor by factor (see [`LieGroup::factor_ranges`]):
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
    /// assert_eq!(t.relative, 1e-9);
    /// ```
    pub fn for_scalar<T: Real>() -> Self {
        let eps = T::EPSILON.as_f64();
        let relative = if eps < 1e-10 { 1e-9 } else { 1e-4 };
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

type Case<G> = (
    G,
    G,
    G,
    <G as LieGroup>::Tangent,
    <G as LieGroup>::Tangent,
    <G as LieGroup>::Point,
);

/// A checker of every law of [`LieGroup`] on one group.
///
/// # Example: a group of one's own, checked in three lines
///
/// ```
/// use lie_groups::{FixedLieGroup, LieError, LieGroup};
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
///
/// let elements = (-3.0..3.0).prop_map(SO2).boxed();
/// let suite = LawSuite::new(elements, 1, strategies::point2());
/// suite.with_injectivity_domain(|x| x[0].abs() < 3.1).with_cases(64).run().unwrap();
/// ```
pub struct LawSuite<G: LieGroup> {
    elements: BoxedStrategy<G>,
    dim: usize,
    points: BoxedStrategy<G::Point>,
    hard: Vec<G::Tangent>,
    in_domain: fn(&G::Tangent) -> bool,
    tolerance: Tolerance,
    cases: u32,
}

impl<G: Sampled> LawSuite<G>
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
}

impl<G: LieGroup + 'static> LawSuite<G>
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

    fn check(&self, layout: &Layout, (a, b, c, x, y, p): &Case<G>) -> Result<(), Failure> {
        let tol = self.tolerance.relative;
        let m = |g: &G| to_f64(&g.matrix().to_dmatrix());
        let (ma, mb) = (m(a), m(b));
        let (ka, kb, kc) = (
            layout.conditions(a),
            layout.conditions(b),
            layout.conditions(c),
        );
        let e = a.identity_like();
        let n_matrix = ma.nrows();
        let identity = DMatrix::<f64>::identity(n_matrix, n_matrix);
        let blocks = |lhs: &DMatrix<f64>, rhs: &DMatrix<f64>, tols: &[f64], law: &str| {
            close_blocks(lhs, rhs, &layout.matrix, &layout.matrix, tols, law)
        };
        let tangents = |lhs: &G::Tangent, rhs: &G::Tangent, tols: &[f64], law: &str| {
            close_blocks(
                &tangent_column(lhs),
                &tangent_column(rhs),
                &layout.tangent,
                &one_column(layout.len()),
                tols,
                law,
            )
        };
        let ones = vec![1.0; layout.len()];
        let plain = scaled(&ones, tol);

        // What `validate` accepts, `validate_computed` accepts; so does it
        // every element the closed forms make.
        for (element, what) in [
            (a.clone(), "a sample"),
            (G::exp(x), "exp(x)"),
            (a.compose(b), "a b"),
        ] {
            if element.validate().is_ok() && element.validate_computed().is_err() {
                return Err(fail(
                    "validate_computed",
                    format!("{what} passes validate only"),
                ));
            }
            if let Err(e) = element.validate_computed() {
                return Err(fail("validate_computed", format!("{what}: {e}")));
            }
        }

        // Group laws.
        blocks(
            &m(&a.compose(b).compose(c)),
            &m(&a.compose(&b.compose(c))),
            &scaled(&times(&times(&ka, &kb), &kc), tol),
            "associativity",
        )?;
        blocks(&m(&e.compose(a)), &ma, &plain, "left identity")?;
        blocks(&m(&a.compose(&e)), &ma, &plain, "right identity")?;
        blocks(
            &m(&a.compose(&a.inverse())),
            &identity,
            &scaled(&ka, tol),
            "right inverse",
        )?;
        blocks(
            &m(&a.inverse().compose(a)),
            &identity,
            &scaled(&ka, tol),
            "left inverse",
        )?;
        blocks(
            &(ma.clone() * &mb),
            &m(&a.compose(b)),
            &plain,
            "matrix homomorphism",
        )?;
        blocks(
            &m(&G::exp(&a.log())),
            &ma,
            &scaled(&ka, tol),
            "exp(log a) = a",
        )?;
        let exp_x = G::exp(x);
        let kx = layout.conditions(&exp_x);
        if (self.in_domain)(x) {
            tangents(&exp_x.log(), x, &scaled(&kx, tol), "log(exp x) = x")?;
        }

        // Algebra.
        let s = G::Scalar::constant(0.75);
        let combined = to_f64(&G::hat(&(x.clone() * s + y.clone())).to_dmatrix());
        let separate = to_f64(&G::hat(x).to_dmatrix()) * 0.75 + to_f64(&G::hat(y).to_dmatrix());
        blocks(&combined, &separate, &plain, "hat is linear")?;
        tangents(&G::vee(&G::hat(x)), x, &plain, "vee(hat x) = x")?;
        let hx = to_f64(&G::hat(x).to_dmatrix());
        let expx = m(&exp_x);
        // Pade's expm block by block: the blocks of a block-diagonal matrix
        // exponentiate independently, and one huge block would otherwise set
        // the scaling of all.
        let mut pade = DMatrix::<f64>::zeros(n_matrix, n_matrix);
        for indices in &layout.matrix {
            let block = hx.select_rows(indices).select_columns(indices).exp();
            for (bi, &i) in indices.iter().enumerate() {
                for (bj, &j) in indices.iter().enumerate() {
                    pade[(i, j)] = block[(bi, bj)];
                }
            }
        }
        blocks(
            &expx,
            &pade,
            &scaled(&kx, tol * 10.0),
            "exp x = expm(hat x) (Pade)",
        )?;

        // Adjoint.
        let ad_x = a.adjoint().apply(x);
        let conjugated = m(&a.compose(&exp_x).compose(&a.inverse()));
        let block_norms = |mat: &DMatrix<f64>| -> Vec<f64> {
            layout
                .matrix
                .iter()
                .map(|i| mat.select_rows(i).select_columns(i).norm())
                .collect()
        };
        blocks(
            &conjugated,
            &m(&G::exp(&ad_x)),
            &scaled(&times(&times(&ka, &ka), &block_norms(&expx)), tol),
            "a exp(x) a^-1 = exp(Ad_a x)",
        )?;
        let ma_inverse = m(&a.inverse());
        let one_plus = |v: Vec<f64>| v.into_iter().map(|n| 1.0 + n).collect::<Vec<_>>();
        blocks(
            &to_f64(&G::hat(&ad_x).to_dmatrix()),
            &(ma.clone() * &hx * &ma_inverse),
            &scaled(&times(&ka, &one_plus(block_norms(&hx))), tol),
            "hat(Ad_a x) = A hat(x) A^-1",
        )?;

        // Vocabulary.
        blocks(
            &m(&a.rplus(x)),
            &m(&a.compose(&exp_x)),
            &plain,
            "rplus = a exp(x)",
        )?;
        blocks(
            &m(&a.lplus(x)),
            &m(&exp_x.compose(a)),
            &plain,
            "lplus = exp(x) a",
        )?;
        if (self.in_domain)(x) {
            let kax = times(&ka, &kx);
            let kaxk = times(&kax, &ka);
            tangents(
                &a.rplus(x).rminus(a),
                x,
                &scaled(&kaxk, tol),
                "rminus(a exp(x), a) = x",
            )?;
            tangents(
                &a.lplus(x).lminus(a),
                x,
                &scaled(&kaxk, tol),
                "lminus(exp(x) a, a) = x",
            )?;
        }

        // Action.
        let points = |lhs: &G::Point, rhs: &G::Point, tols: &[f64], law: &str| {
            close_blocks(
                &point_column(lhs),
                &point_column(rhs),
                &layout.point,
                &one_column(layout.len()),
                tols,
                law,
            )
        };
        points(
            &a.compose(b).act(p),
            &a.act(&b.act(p)),
            &scaled(&times(&ka, &kb), tol),
            "act(a b, p) = act(a, act(b, p))",
        )?;
        points(&e.act(p), p, &plain, "act(e, p) = p")?;

        // Metric.
        self.check_frobenius_weights(a, x)?;

        // Distance, factor by factor, and as a whole to the root sum of
        // squares of the factors' bounds (|d| - |d'| <= |d - d'| in R^factors).
        let factor_distances = |g: &G, h: &G| -> Vec<f64> {
            let v = tangent_column(&g.inverse().compose(h).log());
            layout
                .tangent
                .iter()
                .map(|r| {
                    r.iter()
                        .map(|&i| g.frobenius_weight(i).as_f64() * v[i] * v[i])
                        .sum::<f64>()
                        .sqrt()
                })
                .collect()
        };
        let rss = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let d_ab = a.distance(b).as_f64();
        let f_ab = factor_distances(a, b);
        let definition = to_f64(&G::hat(&a.inverse().compose(b).log()).to_dmatrix()).norm();
        ensure(
            (d_ab - definition).abs() <= tol * (1.0 + d_ab),
            "distance = |hat log(a^-1 b)|_F",
            || format!("{d_ab} vs {definition}"),
        )?;
        let symmetric: Vec<f64> = (0..layout.len())
            .map(|f| tol * ka[f] * kb[f] * (1.0 + f_ab[f]))
            .collect();
        let f_ba = factor_distances(b, a);
        for f in 0..layout.len() {
            ensure(
                (f_ab[f] - f_ba[f]).abs() <= symmetric[f],
                "distance is symmetric",
                || format!("factor {f}: {} vs {}", f_ab[f], f_ba[f]),
            )?;
        }
        let d_ba = b.distance(a).as_f64();
        ensure(
            (d_ab - d_ba).abs() <= rss(&symmetric),
            "distance is symmetric",
            || format!("{d_ab} vs {d_ba}"),
        )?;
        let d_aa = a.distance(a).as_f64();
        ensure(
            d_aa <= rss(&scaled(&ka, tol)),
            "distance d(a, a) = 0",
            || format!("{d_aa}"),
        )?;
        let (ca, cb) = (c.compose(a), c.compose(b));
        let f_cacb = factor_distances(&ca, &cb);
        let invariant: Vec<f64> = (0..layout.len())
            .map(|f| symmetric[f] * kc[f] * kc[f])
            .collect();
        for f in 0..layout.len() {
            ensure(
                (f_cacb[f] - f_ab[f]).abs() <= invariant[f],
                "distance is left-invariant",
                || {
                    format!(
                        "factor {f}: d(c a, c b) = {}, d(a, b) = {}",
                        f_cacb[f], f_ab[f]
                    )
                },
            )?;
        }
        let d_cacb = ca.distance(&cb).as_f64();
        ensure(
            (d_cacb - d_ab).abs() <= rss(&invariant),
            "distance is left-invariant",
            || format!("d(c a, c b) = {d_cacb}, d(a, b) = {d_ab}"),
        )?;

        // Jacobians of exp and of every operation, last: they build on all
        // of the above, so a broken part shows first in its own law.
        super::jacobians::Jacobians::<G> {
            tolerance: &self.tolerance,
            in_domain: self.in_domain,
            layout,
        }
        .check(a, b, x, p)
    }

    fn check_frobenius_weights(&self, a: &G, x: &G::Tangent) -> Result<(), Failure> {
        let n = a.dim();
        let basis = |i: usize| {
            let mut e = G::Tangent::zeros(n);
            e.as_mut_slice()[i] = G::Scalar::one();
            to_f64(&G::hat(&e).to_dmatrix())
        };
        let hats: Vec<DMatrix<f64>> = (0..n).map(basis).collect();
        for i in 0..n {
            let weight = a.frobenius_weight(i).as_f64();
            ensure(
                (hats[i].norm_squared() - weight).abs() <= 1e-12 * weight.max(1.0),
                "Frobenius weight = |hat e_i|^2",
                || {
                    format!(
                        "coordinate {i}: weight {weight}, |hat e_i|^2 {}",
                        hats[i].norm_squared()
                    )
                },
            )?;
            for j in 0..i {
                let inner = hats[i].dot(&hats[j]);
                ensure(
                    inner.abs() <= 1e-12,
                    "hat basis is Frobenius-orthogonal",
                    || format!("<hat e_{i}, hat e_{j}> = {inner}"),
                )?;
            }
        }
        let by_weights: f64 = (0..n)
            .map(|i| a.frobenius_weight(i).as_f64() * x.as_slice()[i].as_f64().powi(2))
            .sum();
        let direct = to_f64(&G::hat(x).to_dmatrix()).norm_squared();
        ensure(
            (by_weights - direct).abs() <= self.tolerance.relative * direct.max(1.0),
            "|hat x|_F^2 = sum_i w_i x_i^2",
            || format!("{by_weights} vs {direct}"),
        )
    }
}

/// Separates the law's name from the detail in a failure's message.
const SEPARATOR: char = '\u{1f}';

fn reason_text(e: &TestCaseError) -> String {
    match e {
        TestCaseError::Fail(reason) | TestCaseError::Reject(reason) => reason.message().to_string(),
    }
}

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

fn violation(law: &str, detail: String) -> LawViolation {
    LawViolation {
        law: law.to_string(),
        detail,
    }
}

fn violation_from_reason(reason: &str, case: &str) -> LawViolation {
    let (law, detail) = reason.split_once(SEPARATOR).unwrap_or(("unknown", reason));
    violation(law, format!("{detail}\ncase: {case}"))
}
