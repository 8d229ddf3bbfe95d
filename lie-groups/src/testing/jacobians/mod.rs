//! Every Jacobian of the layered traits against central finite
//! differences, in the right-perturbation convention of
//! [`LieGroupExt`](crate::LieGroupExt)'s `# Jacobians`, factor by factor:
//! exp's (the core's law 9, the left forms and the inverses), the action's
//! (the core's law 10) and every operation's (the vocabulary's law 5).
//!
//! Error of a central difference of step `h`: truncation `h^2 |f'''| / 6`
//! plus rounding `eps K / h`, with `K` the factors' condition numbers of the
//! elements involved. `h = eps^(1/3)` balances the two at `eps^(2/3)` (f64:
//! 3.7e-11, f32: 2.4e-5); [`Tolerance::for_scalar`](super::Tolerance::for_scalar)
//! allows 100 times that, times `K`, which for f32 is 2.4e-3 on a
//! well-conditioned factor: a 1 % error in any Jacobian fails.

mod act;
mod exp;
mod operations;

use super::case::Case;
use super::failure::{Failure, ensure};
use super::layout::{close_blocks, scaled, tangent_column, times};
use crate::{Factored, LieError, LieGroup, LieGroupExt, Real, TangentVector};
use nalgebra::DMatrix;

/// Checks every Jacobian on one case.
pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    exp::check(case)?;
    operations::check(case)?;
    act::check(case)
}

impl<G: LieGroupExt + Factored> Case<'_, G> {
    /// Steps along each tangent coordinate: `h max(1, |x_f|_inf)` on factor
    /// `f`, so that a huge coordinate still moves and a small factor beside
    /// it keeps a small step.
    pub(super) fn tangent_steps(&self, x: &G::Tangent) -> Vec<f64> {
        let c = x.as_slice();
        let mut steps = vec![self.tolerance.step; c.len()];
        for range in &self.layout.tangent {
            let largest = range
                .iter()
                .fold(1.0f64, |m, &i| m.max(c[i].as_f64().abs()));
            for &i in range {
                steps[i] = self.tolerance.step * largest;
            }
        }
        steps
    }

    /// Central differences of an element-valued map of a perturbation
    /// `(coordinate, step) -> element`, read as tangents at `output`.
    pub(super) fn differences<Y>(
        &self,
        n: usize,
        steps: &[f64],
        perturbed: impl Fn(usize, f64) -> Y,
        element: impl Fn(&Y) -> G,
        output: ElementOutput<'_, G>,
    ) -> DMatrix<f64> {
        let mut fd = DMatrix::<f64>::zeros(n, n);
        let base_inverse = output.base().inverse();
        let read = |g: &G| match output {
            ElementOutput::Right(_) => tangent_column(&base_inverse.compose(g).log()),
            ElementOutput::Left(_) => tangent_column(&g.compose(&base_inverse).log()),
        };
        for (j, &s) in steps.iter().enumerate() {
            let plus = read(&element(&perturbed(j, s)));
            let minus = read(&element(&perturbed(j, -s)));
            fd.set_column(j, &((plus - minus) / (2.0 * s)).column(0));
        }
        fd
    }

    /// Central differences of `(coordinate, step) -> element` under right
    /// perturbations of an input element, read at `output`.
    pub(super) fn element_differences(
        &self,
        n: usize,
        perturbed: impl Fn(usize, f64) -> G,
        output: &G,
    ) -> DMatrix<f64> {
        self.differences(
            n,
            &vec![self.tolerance.step; n],
            perturbed,
            |g| g.clone(),
            ElementOutput::Right(output),
        )
    }

    /// `j` against central differences of `log` of `(coordinate, step) ->
    /// element`. The log's rounding is relative to its size, so each factor's
    /// tolerance also scales with `max(1, |log_f|_inf)` of the unperturbed log.
    pub(super) fn log_jacobian(
        &self,
        j: &DMatrix<f64>,
        n: usize,
        perturbed: impl Fn(usize, f64) -> G,
        conditions: &[f64],
        law: &str,
    ) -> Result<(), Failure> {
        let log = tangent_column(&perturbed(0, 0.0).log());
        let sizes: Vec<f64> = self
            .layout
            .tangent
            .iter()
            .map(|r| r.iter().fold(1.0f64, |m, &i| m.max(log[i].abs())))
            .collect();
        let fd = self.log_differences(n, perturbed);
        self.jacobian(j, &fd, &times(conditions, &sizes), law)
    }

    /// Central differences of `log` of `(coordinate, step) -> element`.
    pub(super) fn log_differences(
        &self,
        n: usize,
        perturbed: impl Fn(usize, f64) -> G,
    ) -> DMatrix<f64> {
        let h = self.tolerance.step;
        let mut fd = DMatrix::<f64>::zeros(n, n);
        for j in 0..n {
            let plus = tangent_column(&perturbed(j, h).log());
            let minus = tangent_column(&perturbed(j, -h).log());
            fd.set_column(j, &((plus - minus) / (2.0 * h)).column(0));
        }
        fd
    }

    /// A tangent-space Jacobian against finite differences, factor by factor.
    pub(super) fn jacobian(
        &self,
        j: &DMatrix<f64>,
        fd: &DMatrix<f64>,
        conditions: &[f64],
        law: &str,
    ) -> Result<(), Failure> {
        let t = &self.layout.tangent;
        close_blocks(
            j,
            fd,
            t,
            t,
            &scaled(conditions, self.tolerance.jacobian),
            law,
        )
    }

    /// The value of a fallible Jacobian method, or `None` where it may fail:
    /// only where the forward Jacobian `forward` is numerically singular
    /// (condition number above `0.1 / sqrt(eps)`). An error anywhere else is
    /// a violation, never a skipped check.
    pub(super) fn unless_singular<V>(
        &self,
        result: Result<V, LieError>,
        forward: &DMatrix<f64>,
        law: &str,
    ) -> Result<Option<V>, Failure> {
        match result {
            Ok(v) => Ok(Some(v)),
            Err(e) => {
                let condition = forward
                    .clone()
                    .try_inverse()
                    .map_or(f64::INFINITY, |inverse| forward.norm() * inverse.norm());
                let eps = G::Scalar::EPSILON.as_f64();
                ensure(
                    condition >= 0.1 / eps.sqrt(), // false for NaN: a violation
                    &format!("{law} fails only where J is singular"),
                    || format!("error `{e}` at a Jacobian of condition {condition:e}"),
                )?;
                Ok(None)
            }
        }
    }
}

/// How an element-valued output is read as a tangent: `log(y0^-1 y)` (right)
/// or `log(y y0^-1)` (left), around the unperturbed output `y0`.
pub(super) enum ElementOutput<'a, G> {
    Right(&'a G),
    Left(&'a G),
}

impl<G> ElementOutput<'_, G> {
    fn base(&self) -> &G {
        match self {
            ElementOutput::Right(g) | ElementOutput::Left(g) => g,
        }
    }
}

/// `x + s e_j`.
pub(super) fn along<G: LieGroup>(x: &G::Tangent, j: usize, s: f64) -> G::Tangent {
    let mut y = x.clone();
    y.as_mut_slice()[j] += G::Scalar::constant(s);
    y
}

/// `s e_j` in a tangent space of dimension `n`.
pub(super) fn basis<G: LieGroup>(n: usize, j: usize, s: f64) -> G::Tangent {
    along::<G>(&G::Tangent::zeros(n), j, s)
}

/// `g exp(s e_j)`.
pub(super) fn nudge<G: LieGroup>(g: &G, n: usize, j: usize, s: f64) -> G {
    g.compose(&G::exp(&basis::<G>(n, j, s)))
}

/// Whether `log` is smooth within a right perturbation of size `radius` of
/// `g`: no factor within `radius` of the cut locus.
pub(super) fn log_is_smooth_within<G: Factored>(g: &G, radius: f64) -> bool {
    g.log_margin()
        .is_none_or(|(_, margin)| margin.as_f64() > radius)
}
