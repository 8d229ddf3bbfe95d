//! Every group's `exp`, `log`, right Jacobian and adjoint against an
//! independent reference, swept over the whole angle (and `v`, `sigma`, log
//! scale) range densely enough that a series threshold moved anywhere shows.
//!
//! The reference knows nothing of the closed forms: it is the Taylor series
//! of the algebra matrix `hat(x)` with scaling and squaring, in double-double
//! arithmetic (`twofloat`, about 106 bits), so its own error (about 1e-30
//! relative) is far below what is measured. From it:
//! - `exp x = expm(hat x)`;
//! - `log`: `expm(hat(log g))` must give back `g`'s matrix (the backward
//!   error; the forward error is that divided by the exponential's
//!   conditioning, at most pi/2 for angles up to pi);
//! - `J_r(x) = integral_0^1 expm(-s ad_x) ds`, the top-right block of
//!   `expm([[-ad_x, I], [0, 0]])`;
//! - `Ad(exp x) = expm(ad_x)`,
//!
//! with `ad_x` assembled from `hat` and `vee` of the basis (the structure
//! constants, exact small integers). Only the groups' public maps are used
//! (`exp`, `log`, `matrix`, `hat`, `vee`, `right_jacobian`, `adjoint`).
//!
//! Each matrix is compared column by column, relative to the column's size:
//! a translation, shear or quadrature error is then never hidden behind a
//! larger rotation or homogeneous entry in another column (the samples' own
//! translations and shears are at least 1, so that the homogeneous 1 in a
//! translation column does not hide them either).
//!
//! The bound, `BOUND_ULPS * eps` of the scalar type: each entry of each map
//! is a closed form of at most about 60 roundings of eps/2 (the longest
//! chains, SE_2(3)'s and Sim(3)'s Jacobian blocks, add a few trigonometric
//! and exponential calls of at most 1 ulp and one 3x3 product per block) on
//! data of conditioning at most pi/2 (the V matrices' singular values lie in
//! [2/pi, 1] up to pi; beyond it the same coefficients, free of
//! cancellation): 60 * 1/2 * pi/2 ~ 47 ulps of the column's Euclidean norm,
//! which is at most sqrt(9) = 3 times the largest entry the error is
//! measured against: 141 ulps, and 256, the next power of two, as the bound
//! (5.7e-14 in f64). Seen: at most 46 ulps (f64, SE(3)'s
//! adjoint) and 36 (f32, Sim(3)'s adjoint); the worst of each map prints
//! with `--nocapture`. A series threshold moved to where the series' first
//! omitted term exceeds 256 ulps fails: SE(2)'s V series from 1e-3 to 0.1 rad
//! (3.1e-12 at 0.1, already 332 ulps at the sweep's 0.056). A threshold moved
//! the other way, into a closed form's cancellation, shows only if the lost
//! digits reach the map: `JACOBIAN_SERIES_ANGLE` at 0.01 instead of 0.25
//! passes, rightly (the cancellation's eps/t^2 in `(t - sin t)/t^3`
//! multiplies `[w]x^2` of size t^2).
//!
//! The f32 groups run the same sweep at the same number of ulps of f32
//! (256 * 1.19e-7 = 3.1e-5 relative). That is all the f32 suites can see:
//! an error of the generic code below about 3e-5 relative passes them and is
//! caught only by the f64 sweep (at 5.7e-14). A Q-block series coefficient
//! off in its third digit (-2/5000 for -2/5040) fails here in f64 (395 ulps)
//! and passes in f32; a 4-point quadrature in Sim(3)'s Jacobian fails in f64
//! from angles of 0.24 on (588 ulps), in f32 only where its error reaches
//! 3.7e-5 (|theta| = 2.7, |rho| = 21). The f32 thresholds are checked at that bound: `SMALL_ANGLE`
//! moved from 1e-2 to 1 fails (660 ulps of f32), to 0.1 rightly passes (the
//! series' omitted terms are below 1e-11 there).

use lie_groups::{
    FixedLieGroup, GA, GS, GT, LieGroup, Real, SE2, SE3, SE23, SO2, SO3, Sim3, SquareMatrix,
    TangentVector,
};
use nalgebra::DMatrix;
use std::f64::consts::PI;
use twofloat::TwoFloat;

/// The bound, in ulps of the scalar type, of every column's error relative to
/// the column's size (the derivation is in the module's documentation).
const BOUND_ULPS: f64 = 256.0;

/// A square matrix of double-double numbers, row by row.
#[derive(Clone, Debug)]
struct Wide {
    n: usize,
    entries: Vec<TwoFloat>,
}

impl Wide {
    fn zeros(n: usize) -> Wide {
        Wide {
            n,
            entries: vec![TwoFloat::from(0.0); n * n],
        }
    }

    fn identity(n: usize) -> Wide {
        let mut m = Wide::zeros(n);
        for i in 0..n {
            m.entries[i * n + i] = TwoFloat::from(1.0);
        }
        m
    }

    fn from_f64(m: &DMatrix<f64>) -> Wide {
        let n = m.nrows();
        let mut wide = Wide::zeros(n);
        for r in 0..n {
            for c in 0..n {
                wide.entries[r * n + c] = TwoFloat::from(m[(r, c)]);
            }
        }
        wide
    }

    fn to_f64(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |r, c| {
            f64::from(self.entries[r * self.n + c])
        })
    }

    fn product(&self, other: &Wide) -> Wide {
        let n = self.n;
        let mut m = Wide::zeros(n);
        for r in 0..n {
            for k in 0..n {
                let a = self.entries[r * n + k];
                if a == 0.0 {
                    continue;
                }
                for c in 0..n {
                    m.entries[r * n + c] += a * other.entries[k * n + c];
                }
            }
        }
        m
    }

    /// The matrix times `factor` (exact for a power of two).
    fn scaled(&self, factor: f64) -> Wide {
        Wide {
            n: self.n,
            entries: self.entries.iter().map(|&e| e * factor).collect(),
        }
    }

    /// The matrix divided by `divisor` (in double-double: the f64 rounding
    /// of `1/k` would cost 1e-17 relative).
    fn divided(&self, divisor: f64) -> Wide {
        Wide {
            n: self.n,
            entries: self.entries.iter().map(|&e| e / divisor).collect(),
        }
    }

    fn plus(&self, other: &Wide) -> Wide {
        Wide {
            n: self.n,
            entries: self
                .entries
                .iter()
                .zip(&other.entries)
                .map(|(&a, &b)| a + b)
                .collect(),
        }
    }

    /// The largest absolute row sum (of the leading parts).
    fn norm(&self) -> f64 {
        (0..self.n)
            .map(|r| {
                (0..self.n)
                    .map(|c| self.entries[r * self.n + c].hi().abs())
                    .sum::<f64>()
            })
            .fold(0.0, f64::max)
    }

    /// `expm`: the matrix scaled by `2^-s` to norm at most 1/4, its Taylor
    /// series to the term below 1e-34 of the first (the 24th at most:
    /// `4^-24 / 24! < 1e-38`), squared `s` times. Each squaring doubles the
    /// relative rounding (about 1e-32 per product), so even 40 squarings
    /// leave it near 1e-20 of the entries: far below the 1e-14 measured.
    fn exp(&self) -> Wide {
        let norm = self.norm();
        let squarings = if norm > 0.25 {
            (norm / 0.25).log2().ceil() as i32
        } else {
            0
        };
        let small = self.scaled(2f64.powi(-squarings));
        let mut sum = Wide::identity(self.n);
        let mut term = Wide::identity(self.n);
        for k in 1..=30 {
            term = term.product(&small).divided(k as f64);
            sum = sum.plus(&term);
            if term.norm() < 1e-34 {
                break;
            }
        }
        for _ in 0..squarings {
            sum = sum.product(&sum);
        }
        sum
    }
}

/// The tangent of `G` with these coordinates (rounded to `G`'s scalar).
fn tangent<G: LieGroup>(x: &[f64]) -> G::Tangent {
    let coordinates: Vec<G::Scalar> = x.iter().map(|&v| G::Scalar::constant(v)).collect();
    G::Tangent::from_slice(&coordinates)
}

fn to_f64<T: Real, M: SquareMatrix<T>>(m: &M) -> DMatrix<f64> {
    m.to_dmatrix().map(|v| v.as_f64())
}

/// `ad_x` in double-double: `sum_i x_i C_i` with `C_i e_j = vee([E_i, E_j])`
/// and `E_i = hat(e_i)`; the commutators of the basis are checked to lie in
/// the algebra exactly (`hat(vee(C)) = C`), so the constants are exact.
fn ad<G: FixedLieGroup>(x: &[f64]) -> Wide {
    let dim = x.len();
    let basis: Vec<DMatrix<f64>> = (0..dim)
        .map(|i| {
            let mut e = vec![0.0; dim];
            e[i] = 1.0;
            to_f64(&G::hat(&tangent::<G>(&e)))
        })
        .collect();
    let mut ad = Wide::zeros(dim);
    for (i, ei) in basis.iter().enumerate() {
        for (j, ej) in basis.iter().enumerate() {
            let bracket = ei * ej - ej * ei;
            let size = bracket.nrows();
            let mut m = G::Matrix::zeros(size);
            for r in 0..size {
                for c in 0..size {
                    m.set_entry(r, c, G::Scalar::constant(bracket[(r, c)]));
                }
            }
            let coefficients = G::vee(&m);
            assert_eq!(
                to_f64(&G::hat(&coefficients)),
                bracket,
                "[E_{i}, E_{j}] is not in the algebra exactly"
            );
            for (k, c) in coefficients.as_slice().iter().enumerate() {
                let entry = &mut ad.entries[k * dim + j];
                *entry += TwoFloat::from(x[i]) * c.as_f64();
            }
        }
    }
    ad
}

/// `J_r(x) = integral_0^1 expm(-s ad_x) ds`: the top-right block of
/// `expm([[-ad_x, I], [0, 0]])`.
fn reference_right_jacobian(ad_x: &Wide) -> DMatrix<f64> {
    let d = ad_x.n;
    let mut block = Wide::zeros(2 * d);
    for r in 0..d {
        for c in 0..d {
            block.entries[r * 2 * d + c] = -ad_x.entries[r * d + c];
        }
        block.entries[r * 2 * d + d + r] = TwoFloat::from(1.0);
    }
    block.exp().to_f64().view((0, d), (d, d)).into_owned()
}

/// The largest error of a column of `got`, relative to that column of
/// `reference` (its largest entry).
fn column_error(got: &DMatrix<f64>, reference: &DMatrix<f64>) -> f64 {
    assert_eq!(got.shape(), reference.shape());
    (0..got.ncols())
        .map(|c| {
            let size = reference.column(c).amax();
            assert!(size > 0.0, "column {c} of the reference is zero");
            (got.column(c) - reference.column(c)).amax() / size
        })
        .fold(0.0, f64::max)
}

/// The largest errors seen, in ulps, per map.
#[derive(Default, Debug)]
struct Worst {
    exp: (f64, Vec<f64>),
    log: (f64, Vec<f64>),
    jacobian: (f64, Vec<f64>),
    adjoint: (f64, Vec<f64>),
}

fn note(worst: &mut (f64, Vec<f64>), ulps: f64, x: &[f64]) {
    if ulps > worst.0 || ulps.is_nan() {
        *worst = (ulps, x.to_vec());
    }
}

/// Sweeps `G` over `samples`, failing on the first error above the bound.
fn sweep<G: FixedLieGroup>(name: &str, samples: &[Vec<f64>]) {
    let eps = G::Scalar::EPSILON.as_f64();
    let mut worst = Worst::default();
    for sample in samples {
        // What the group sees: the sample rounded to its scalar type.
        let x: Vec<f64> = tangent::<G>(sample)
            .as_slice()
            .iter()
            .map(|v| v.as_f64())
            .collect();
        let g = G::exp(&tangent::<G>(&x));
        let matrix = to_f64(&g.matrix());
        let ad_x = ad::<G>(&x);
        let checks = [
            (
                "exp x = expm(hat x)",
                column_error(
                    &matrix,
                    &Wide::from_f64(&to_f64(&G::hat(&tangent::<G>(&x))))
                        .exp()
                        .to_f64(),
                ),
            ),
            (
                "expm(hat(log g)) = g",
                column_error(
                    &Wide::from_f64(&to_f64(&G::hat(&g.log()))).exp().to_f64(),
                    &matrix,
                ),
            ),
            (
                "J_r(x) = integral expm(-s ad_x)",
                column_error(
                    &to_f64(&G::right_jacobian(&tangent::<G>(&x))),
                    &reference_right_jacobian(&ad_x),
                ),
            ),
            (
                "Ad(exp x) = expm(ad_x)",
                column_error(&to_f64(&g.adjoint()), &ad_x.exp().to_f64()),
            ),
        ];
        for ((law, error), slot) in checks.iter().zip([
            &mut worst.exp,
            &mut worst.log,
            &mut worst.jacobian,
            &mut worst.adjoint,
        ]) {
            let ulps = error / eps;
            note(slot, ulps, &x);
            assert!(
                ulps <= BOUND_ULPS,
                "{name}: {law} off by {error:e} ({ulps:.0} ulps) at x = {x:?}"
            );
        }
    }
    eprintln!(
        "{name}: {} samples, worst in ulps: {worst:?}",
        samples.len()
    );
}

/// The angles of the sweep: 0, eight per decade from 1e-12 to 1 (both sides
/// of `SMALL_ANGLE` and `JACOBIAN_SERIES_ANGLE` of both types), every 0.01
/// rad from 0.01 to pi, and pi - 10^-k up to pi itself.
fn angles() -> Vec<f64> {
    let mut angles = vec![0.0];
    angles.extend((0..=96).map(|k| 10f64.powf(-12.0 + k as f64 / 8.0)));
    angles.extend((1..=314).map(|k| 0.01 * k as f64));
    angles.extend((2..=15).map(|k| PI - 10f64.powi(-k)));
    angles.push(PI);
    angles
}

/// Angles beyond pi, up to 2 pi - 1/2 (`exp`, the Jacobians and the adjoint
/// take any angle; `log` answers with the other branch, `2 pi - t`).
fn angles_beyond_pi() -> Vec<f64> {
    (1..=130).map(|k| PI + 0.02 * k as f64).collect()
}

/// The sweep of `v`, `sigma` and log scales: 0, both signs of eight per
/// decade from 1e-12 to 1 (`SMALL_V`, `JACOBIAN_SERIES_V`), and every 0.05
/// up to 10 (`e^10` is 22,026).
fn logarithms() -> Vec<f64> {
    let mut values = vec![0.0];
    for k in 0..=96 {
        let v = 10f64.powf(-12.0 + k as f64 / 8.0);
        values.extend([v, -v]);
    }
    for k in 1..=200 {
        values.extend([0.05 * k as f64, -0.05 * k as f64]);
    }
    values
}

/// The `k`-th of a low-discrepancy sequence of numbers in `[0, 1)` (the
/// fractional parts of `k` times an irrational), one per `stream`.
fn sequence(k: usize, stream: usize) -> f64 {
    let irrational = [
        0.618_033_988_749_894_9,
        0.414_213_562_373_095,
        0.732_050_807_568_877_2,
        0.236_067_977_499_79,
    ][stream % 4];
    ((k + 1) as f64 * irrational).fract()
}

/// The `k`-th unit axis, spread over the sphere.
fn axis(k: usize) -> [f64; 3] {
    let z = 2.0 * sequence(k, 0) - 1.0;
    let phi = 2.0 * PI * sequence(k, 1);
    let r = (1.0 - z * z).sqrt();
    [r * phi.cos(), r * phi.sin(), z]
}

/// The `k`-th translation-like vector: a direction times a size from 1 to
/// 100 (at least 1, so that the homogeneous 1 of its column hides nothing).
fn displacement(k: usize, stream: usize) -> [f64; 3] {
    let size = 10f64.powf(2.0 * sequence(k, stream + 2));
    axis(k + 7 * stream + 1).map(|c| c * size)
}

fn scaled(n: [f64; 3], t: f64) -> [f64; 3] {
    n.map(|c| c * t)
}

fn all_angles() -> Vec<f64> {
    let mut all = angles();
    all.extend(angles_beyond_pi());
    all
}

fn so2_samples() -> Vec<Vec<f64>> {
    all_angles()
        .into_iter()
        .flat_map(|t| [vec![t], vec![-t]])
        .collect()
}

fn se2_samples() -> Vec<Vec<f64>> {
    all_angles()
        .into_iter()
        .enumerate()
        .map(|(k, t)| {
            let rho = displacement(k, 0);
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            vec![rho[0], rho[1], sign * t]
        })
        .collect()
}

fn so3_samples() -> Vec<Vec<f64>> {
    all_angles()
        .into_iter()
        .enumerate()
        .map(|(k, t)| scaled(axis(k), t).to_vec())
        .collect()
}

fn se3_samples() -> Vec<Vec<f64>> {
    all_angles()
        .into_iter()
        .enumerate()
        .map(|(k, t)| [displacement(k, 0), scaled(axis(k), t)].concat())
        .collect()
}

fn se23_samples() -> Vec<Vec<f64>> {
    all_angles()
        .into_iter()
        .enumerate()
        .map(|(k, t)| [displacement(k, 0), scaled(axis(k), t), displacement(k, 1)].concat())
        .collect()
}

/// Sim(3) over the angles at a few `sigma`, and over the `sigma` sweep at a
/// few angles, where `|sigma| + |theta| <= 10` (`Sim3`'s quadrature is
/// exact to rounding there).
fn sim3_samples() -> Vec<Vec<f64>> {
    let mut pairs = Vec::new();
    for sigma in [0.0, 1e-9, -1e-6, 1e-3, -0.3, 2.0, -5.0] {
        pairs.extend(all_angles().into_iter().map(|t| (t, sigma)));
    }
    for t in [0.0, 1e-9, 1e-4, 0.3, 2.0, PI - 1e-6] {
        pairs.extend(logarithms().into_iter().map(|sigma| (t, sigma)));
    }
    pairs
        .into_iter()
        .filter(|(t, sigma)| t + sigma.abs() <= 10.0)
        .enumerate()
        .map(|(k, (t, sigma))| [&displacement(k, 0)[..], &scaled(axis(k), t), &[sigma]].concat())
        .collect()
}

/// G_A over the `v` sweep, with shears `u` of size 1 to 3 (either sign).
fn ga_samples() -> Vec<Vec<f64>> {
    logarithms()
        .into_iter()
        .enumerate()
        .map(|(k, v)| {
            let sign = if k % 3 == 0 { -1.0 } else { 1.0 };
            vec![sign * (1.0 + 2.0 * sequence(k, 2)), v]
        })
        .collect()
}

fn gs_samples() -> Vec<Vec<f64>> {
    logarithms().into_iter().map(|s| vec![s]).collect()
}

/// G_T: the angle sweep beside the `v` and log-scale sweeps (each cycled).
fn gt_samples() -> Vec<Vec<f64>> {
    let (angles, logs, shears) = (all_angles(), logarithms(), ga_samples());
    (0..angles.len().max(logs.len()))
        .map(|k| {
            let ga = &shears[k % shears.len()];
            [
                &scaled(axis(k), angles[k % angles.len()])[..],
                ga,
                &[logs[(k * 7 + 3) % logs.len()]],
            ]
            .concat()
        })
        .collect()
}

#[test]
fn the_reference_is_the_closed_form_where_that_is_exact() {
    // SO(2): expm of [[0, -t], [t, 0]] is the rotation by t. At t = fl(pi/2)
    // the cosine is pi/2 - t = 6.123233995736766e-17: the reference's
    // absolute error (about 1e-32 per product of entries of size 1, three
    // squarings, so below 1e-30) must leave it right to 13 digits.
    let t = std::f64::consts::FRAC_PI_2;
    let m = Wide::from_f64(&DMatrix::from_row_slice(2, 2, &[0.0, -t, t, 0.0])).exp();
    let cosine = m.entries[0].hi() + m.entries[0].lo();
    assert!(
        (cosine - 6.123_233_995_736_766e-17).abs() < 1e-30,
        "{cosine:e}"
    );
    assert_eq!(f64::from(m.entries[2]), 1.0);
    // A nilpotent algebra element: expm is the finite sum I + N + N^2/2.
    let n = DMatrix::from_row_slice(3, 3, &[0.0, 3.0, 5.0, 0.0, 0.0, 7.0, 0.0, 0.0, 0.0]);
    let expected = DMatrix::identity(3, 3) + &n + &n * &n * 0.5;
    assert_eq!(Wide::from_f64(&n).exp().to_f64(), expected);
    // The scalar e^20 to 106 bits: its f64 rounding is libm's (correctly
    // rounded here).
    let e = Wide::from_f64(&DMatrix::from_element(1, 1, 20.0)).exp();
    assert_eq!(f64::from(e.entries[0]), 20f64.exp());
}

#[test]
fn so2_and_se2_match_the_reference_at_every_angle() {
    sweep::<SO2<f64>>("SO(2) f64", &so2_samples());
    sweep::<SE2<f64>>("SE(2) f64", &se2_samples());
    sweep::<SO2<f32>>("SO(2) f32", &so2_samples());
    sweep::<SE2<f32>>("SE(2) f32", &se2_samples());
}

#[test]
fn so3_and_se3_match_the_reference_at_every_angle() {
    sweep::<SO3<f64>>("SO(3) f64", &so3_samples());
    sweep::<SE3<f64>>("SE(3) f64", &se3_samples());
    sweep::<SO3<f32>>("SO(3) f32", &so3_samples());
    sweep::<SE3<f32>>("SE(3) f32", &se3_samples());
}

#[test]
fn se23_matches_the_reference_at_every_angle() {
    sweep::<SE23<f64>>("SE_2(3) f64", &se23_samples());
    sweep::<SE23<f32>>("SE_2(3) f32", &se23_samples());
}

#[test]
fn sim3_matches_the_reference_at_every_angle_and_scale() {
    sweep::<Sim3<f64>>("Sim(3) f64", &sim3_samples());
    sweep::<Sim3<f32>>("Sim(3) f32", &sim3_samples());
}

#[test]
fn ga_gs_and_gt_match_the_reference_at_every_v_and_scale() {
    sweep::<GA<f64>>("G_A f64", &ga_samples());
    sweep::<GS<f64>>("G_S f64", &gs_samples());
    sweep::<GT<f64>>("G_T f64", &gt_samples());
    sweep::<GA<f32>>("G_A f32", &ga_samples());
    sweep::<GS<f32>>("G_S f32", &gs_samples());
    sweep::<GT<f32>>("G_T f32", &gt_samples());
}
