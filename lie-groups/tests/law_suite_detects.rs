//! The law suite must fail on broken groups: each mutant breaks one method of
//! a sound group and must be caught by the law named, on G_T in f64 and f32,
//! on a `Power` and on a nested `Product` (where the per-factor tolerances
//! must not let a defect in one factor hide behind the others' condition).

use lie_groups::testing::{LawSuite, Sampled, Tolerance};
use lie_groups::{
    ClosedForms, DenseMatrix, Factored, FrobeniusMetric, GT, LieError, LieGroup, LieGroupExt,
    PointCoordinates, Power, Product, Real, SO3, SquareMatrix, TangentVector,
};
use nalgebra::{ComplexField, DMatrix};
use num_traits::{One, Zero};
use proptest::prelude::*;

/// Which method a mutant breaks.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Defect {
    Compose,
    Exp,
    Log,
    RightJacobian,
    Adjoint,
    Act,
    Weight,
    Hat,
    Inverse,
    Vee,
    RightJacobianInverse,
    RightJacobianInverseRefuses,
    ExpWithJacobian,
    ComposeLog,
    TryExp,
    ValidateComputed,
    FactorRanges,
    LogMargin,
    JacobianBlocks,
    ActJacobian,
    None,
}

thread_local! {
    /// The defect of this test's mutants: a runtime value (each test runs
    /// its suites on its own thread), so that the suite is compiled once per
    /// group rather than once per group and defect.
    static DEFECT: std::cell::Cell<Defect> = const { std::cell::Cell::new(Defect::None) };
}

fn defect() -> Defect {
    DEFECT.with(std::cell::Cell::get)
}

/// A relative defect 100 times the exact laws' tolerance (f64: 1e-7,
/// f32: 1e-2): small, but it must be caught.
fn delta<T: Real>() -> T {
    T::constant(100.0 * Tolerance::for_scalar::<T>().relative)
}

/// A relative defect of a Jacobian: 1 % in f32 (the bar), 1e-6 in f64.
fn jacobian_delta<T: Real>() -> T {
    if T::EPSILON.as_f64() < 1e-10 {
        T::constant(1e-6)
    } else {
        T::constant(1e-2)
    }
}

fn scale<T: Real, J: SquareMatrix<T>>(j: &J, factor: T) -> J {
    let mut m = j.clone();
    for r in 0..j.size() {
        for c in 0..j.size() {
            m.set_entry(r, c, j.entry(r, c) * factor);
        }
    }
    m
}

fn transpose<T: Real, J: SquareMatrix<T>>(j: &J) -> J {
    let mut m = j.clone();
    for r in 0..j.size() {
        for c in 0..j.size() {
            m.set_entry(r, c, j.entry(c, r));
        }
    }
    m
}

/// `G` with this thread's defect; every other method is `G`'s own.
#[derive(Clone, Debug, PartialEq)]
struct Mutant<G>(G);

impl<G: LieGroupExt + Factored> LieGroup for Mutant<G> {
    type Scalar = G::Scalar;
    type Tangent = G::Tangent;
    type Matrix = G::Matrix;
    type Jacobian = G::Jacobian;
    type Point = G::Point;
    type ActElementJacobian = DMatrix<G::Scalar>;
    type ActPointJacobian = G::ActPointJacobian;

    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn compose(&self, other: &Self) -> Self {
        if defect() == Defect::Compose {
            // Composes in the wrong order: breaks the homomorphism to matrices.
            Mutant(other.0.compose(&self.0))
        } else {
            Mutant(self.0.compose(&other.0))
        }
    }
    fn inverse(&self) -> Self {
        if defect() == Defect::Inverse {
            // Off by the step exp(delta e_0) on the right.
            let mut step = G::Tangent::zeros(self.dim());
            step.as_mut_slice()[0] = delta();
            Mutant(self.0.inverse().compose(&G::exp(&step)))
        } else {
            Mutant(self.0.inverse())
        }
    }
    fn exp(x: &G::Tangent) -> Self {
        if defect() == Defect::Exp {
            // Stretches the first coordinate by 1 + delta |x|, so exp is off
            // by about delta |x| |x_0|: exact at 0, wrong elsewhere.
            let mut y = x.clone();
            let norm = x
                .as_slice()
                .iter()
                .fold(G::Scalar::zero(), |s, c| s + *c * *c)
                .sqrt();
            y.as_mut_slice()[0] *= G::Scalar::one() + delta::<G::Scalar>() * norm;
            Mutant(G::exp(&y))
        } else {
            Mutant(G::exp(x))
        }
    }
    fn log(&self) -> G::Tangent {
        let x = self.0.log();
        if defect() == Defect::Log {
            x * (G::Scalar::one() + delta())
        } else {
            x
        }
    }
    fn hat(x: &G::Tangent) -> G::Matrix {
        let mut m = G::hat(x);
        if defect() == Defect::Hat {
            // A quadratic term in the top-right corner.
            let last = m.size() - 1;
            let c = x.as_slice();
            m.set_entry(0, last, m.entry(0, last) + c[0] * c[1]);
        }
        m
    }
    fn vee(m: &G::Matrix) -> G::Tangent {
        let x = G::vee(m);
        if defect() == Defect::Vee {
            x * (G::Scalar::one() + delta())
        } else {
            x
        }
    }
    fn matrix(&self) -> G::Matrix {
        self.0.matrix()
    }
    fn act(&self, point: &G::Point) -> G::Point {
        let p = self.0.act(point);
        if defect() == Defect::Act {
            // Shifts the first coordinate by delta (1 + |p_0|).
            let mut c = p.coordinates();
            let first = c[0];
            c[0] = first + delta::<G::Scalar>() * (G::Scalar::one() + first.abs());
            p.with_coordinates(&c)
        } else {
            p
        }
    }
    fn act_with_jacobians(
        &self,
        point: &G::Point,
    ) -> (G::Point, DMatrix<G::Scalar>, G::ActPointJacobian) {
        let (_, je, jp) = self.0.act_with_jacobians(point);
        let mut je = je.to_dense();
        if defect() == Defect::ActJacobian {
            je *= G::Scalar::one() + jacobian_delta();
        }
        (self.act(point), je, jp)
    }
    fn right_jacobian(x: &G::Tangent) -> G::Jacobian {
        let j = G::right_jacobian(x);
        if defect() == Defect::RightJacobian {
            scale(&j, G::Scalar::one() + jacobian_delta())
        } else {
            j
        }
    }
    fn adjoint(&self) -> G::Jacobian {
        let a = self.0.adjoint();
        if defect() == Defect::Adjoint {
            transpose(&a)
        } else {
            a
        }
    }
    fn validate(&self) -> Result<(), LieError> {
        self.0.validate()
    }
}

impl<G: LieGroupExt + Factored> ClosedForms for Mutant<G> {
    fn right_jacobian_inverse(x: &G::Tangent) -> Result<G::Jacobian, LieError> {
        let j = G::right_jacobian_inverse(x)?;
        match defect() {
            Defect::RightJacobianInverse => Ok(scale(&j, G::Scalar::one() + jacobian_delta())),
            // Refuses everywhere, as if always singular.
            Defect::RightJacobianInverseRefuses => {
                Err(LieError::SingularJacobian { which: "right" })
            }
            _ => Ok(j),
        }
    }
    fn exp_with_jacobian(x: &G::Tangent) -> (Self, G::Jacobian) {
        let (_, j) = G::exp_with_jacobian(x);
        let j = if defect() == Defect::ExpWithJacobian {
            scale(&j, G::Scalar::one() + jacobian_delta())
        } else {
            j
        };
        (Mutant::exp(x), j)
    }
    fn compose_log(&self, other: &Self) -> G::Tangent {
        let x = self.0.compose_log(&other.0);
        if defect() == Defect::ComposeLog {
            x * (G::Scalar::one() + delta())
        } else {
            x
        }
    }
    fn try_exp(x: &G::Tangent) -> Result<Self, LieError> {
        if defect() == Defect::TryExp {
            // No check at all.
            Ok(Mutant::exp(x))
        } else {
            G::try_exp(x).map(|_| Mutant::exp(x))
        }
    }
    fn validate_computed(&self) -> Result<(), LieError> {
        if defect() == Defect::ValidateComputed {
            Err(LieError::NotPositive {
                what: "everything",
                value: 0.0,
            })
        } else {
            self.0.validate_computed()
        }
    }
}

impl<G: LieGroupExt + Factored> FrobeniusMetric for Mutant<G> {
    fn frobenius_weight(&self, coordinate: usize) -> G::Scalar {
        let w = self.0.frobenius_weight(coordinate);
        if defect() == Defect::Weight {
            w + G::Scalar::one()
        } else {
            w
        }
    }
}

impl<G: LieGroupExt + Factored> Factored for Mutant<G> {
    fn factor_ranges(&self) -> Vec<std::ops::Range<usize>> {
        let mut ranges = self.0.factor_ranges();
        if defect() == Defect::FactorRanges {
            // The last factor forgotten.
            ranges.pop();
        }
        ranges
    }
    /// The default's blocks, but of `J_r^-1(x)` for the defect (the sign of
    /// the mirrored tangent forgotten).
    fn add_left_jacobian_inverse_blocks(
        &self,
        x: &G::Tangent,
        weight: G::Scalar,
        factors: std::ops::Range<usize>,
        blocks: &mut [G::Scalar],
    ) -> Result<(), LieError> {
        let mirrored = match defect() {
            Defect::JacobianBlocks => x.clone(),
            _ => -x.clone(),
        };
        let dense = Self::right_jacobian_inverse(&mirrored).map_err(LieError::mirrored)?;
        let mut k = 0;
        for range in &self.factor_ranges()[factors] {
            for i in range.clone() {
                for j in range.clone() {
                    blocks[k] += weight * dense.entry(i, j);
                    k += 1;
                }
            }
        }
        Ok(())
    }
    fn log_margin(&self) -> Option<(usize, G::Scalar)> {
        if defect() == Defect::LogMargin {
            Some((0, -G::Scalar::one()))
        } else {
            self.0.log_margin()
        }
    }
}

fn suite<G: Sampled + LieGroupExt + Factored>() -> LawSuite<Mutant<G>>
where
    G::Tangent: 'static,
    G::Point: 'static,
{
    LawSuite::<Mutant<G>>::new(
        G::uniform().prop_map(Mutant).boxed(),
        G::sample_dim(),
        G::points(),
    )
    .with_hard_tangents(G::hard_tangents())
    .with_injectivity_domain(G::in_injectivity_domain)
}

/// The law that caught `defect` on each of the four groups.
fn caught(defect: Defect) -> Vec<String> {
    fn one<G: Sampled + LieGroupExt + Factored>(name: &str) -> String
    where
        G::Tangent: 'static,
        G::Point: 'static,
    {
        match suite::<G>().run() {
            Ok(()) => panic!(
                "the mutant {:?} of {name} passed the law suite",
                self::defect()
            ),
            Err(violation) => violation.law,
        }
    }
    DEFECT.with(|d| d.set(defect));
    vec![
        one::<GT<f64>>("GT<f64>"),
        one::<GT<f32>>("GT<f32>"),
        one::<Power<GT<f64>>>("Power<GT<f64>>"),
        one::<Product<GT<f64>, SO3<f64>, 9, 9>>("Product<GT, SO3>"),
    ]
}

fn assert_all(laws: &[String], expected: impl Fn(&str) -> bool) {
    for law in laws {
        assert!(expected(law), "caught by an unexpected law: {laws:?}");
    }
}

#[test]
fn wrappers_without_defect_pass() {
    // The wrapper itself is sound, so each failure below is its defect's.
    DEFECT.with(|d| d.set(Defect::None));
    assert_eq!(suite::<GT<f64>>().run(), Ok(()));
    assert_eq!(suite::<GT<f32>>().run(), Ok(()));
    assert_eq!(suite::<Power<GT<f64>>>().run(), Ok(()));
    assert_eq!(suite::<Product<GT<f64>, SO3<f64>, 9, 9>>().run(), Ok(()));
}

#[test]
fn wrong_compose_order_is_caught() {
    // Where the sampled elements commute, the compose Jacobian (which
    // perturbs them apart) is what sees the order; on a power whose first
    // hard case is near the identity in the factor that does not commute,
    // the left-invariance of the distance (`d(c a, c b) = d(a, b)`, which
    // composes on the left) sees it first.
    assert_all(&caught(Defect::Compose), |l| {
        l == "matrix homomorphism"
            || l == "compose Jacobian wrt a = finite differences"
            || l == "distance is left-invariant"
    });
}

#[test]
fn inexact_exp_is_caught() {
    // interpolate(a, b, 1) = a exp(log(a^-1 b)) goes through exp too.
    assert_all(&caught(Defect::Exp), |l| {
        l.contains("exp")
            || l.starts_with("interpolate")
            || l == "right Jacobian = finite differences"
    });
}

#[test]
fn inexact_log_is_caught() {
    // At the identity cases checked first, exp(log e) = e still holds; the
    // finite differences, which read every perturbation through log, do not.
    assert_all(&caught(Defect::Log), |l| {
        l.contains("log") || l == "right Jacobian = finite differences"
    });
}

#[test]
fn one_percent_right_jacobian_error_is_caught() {
    assert_all(&caught(Defect::RightJacobian), |l| {
        l == "right Jacobian = finite differences"
    });
}

#[test]
fn transposed_adjoint_is_caught() {
    assert_all(&caught(Defect::Adjoint), |l| {
        l.contains("Ad_a") || l.contains("Jacobian wrt a")
    });
}

#[test]
fn shifted_action_is_caught() {
    assert_all(&caught(Defect::Act), |l| l.starts_with("act"));
}

#[test]
fn wrong_metric_weight_is_caught() {
    assert_all(&caught(Defect::Weight), |l| {
        l == "Frobenius weight = |hat e_i|^2"
    });
}

#[test]
fn nonlinear_hat_is_caught() {
    assert_all(&caught(Defect::Hat), |l| l == "hat is linear");
}

#[test]
fn inexact_inverse_is_caught() {
    assert_all(&caught(Defect::Inverse), |l| l == "right inverse");
}

#[test]
fn inexact_vee_is_caught() {
    assert_all(&caught(Defect::Vee), |l| l == "vee(hat x) = x");
}

#[test]
fn inexact_right_jacobian_inverse_is_caught() {
    assert_all(&caught(Defect::RightJacobianInverse), |l| {
        l.starts_with("right Jacobian inverse")
    });
}

#[test]
fn right_jacobian_inverse_failing_where_invertible_is_caught() {
    assert_all(&caught(Defect::RightJacobianInverseRefuses), |l| {
        l == "right Jacobian inverse fails only where J is singular"
    });
}

#[test]
fn inexact_exp_with_jacobian_is_caught() {
    assert_all(&caught(Defect::ExpWithJacobian), |l| {
        l == "exp_with_jacobian = finite differences"
    });
}

#[test]
fn inexact_compose_log_is_caught() {
    // The distance is |compose_log(a^-1, b)|: where a b is the identity
    // (a hard case), the defect shows only there.
    assert_all(&caught(Defect::ComposeLog), |l| {
        l == "compose_log(a, b) = log(a b)" || l == "distance = |hat log(a^-1 b)|_F"
    });
}

#[test]
fn unchecked_try_exp_is_caught() {
    assert_all(&caught(Defect::TryExp), |l| {
        l == "try_exp refuses a NaN tangent"
    });
}

#[test]
fn validate_computed_refusing_valid_elements_is_caught() {
    assert_all(&caught(Defect::ValidateComputed), |l| {
        l == "validate_computed"
    });
}

#[test]
fn missing_factor_range_is_caught() {
    assert_all(&caught(Defect::FactorRanges), |l| {
        l == "factor ranges partition the coordinates"
    });
}

#[test]
fn negative_log_margin_is_caught() {
    assert_all(&caught(Defect::LogMargin), |l| {
        l == "log margin names a factor and is >= 0"
    });
}

#[test]
fn right_jacobian_blocks_for_left_ones_are_caught() {
    assert_all(&caught(Defect::JacobianBlocks), |l| {
        l == "left Jacobian inverse blocks"
    });
}

#[test]
fn inexact_action_jacobian_is_caught() {
    assert_all(&caught(Defect::ActJacobian), |l| {
        l == "act Jacobian wrt the element = finite differences"
    });
}
