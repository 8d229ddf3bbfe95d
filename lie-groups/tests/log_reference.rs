//! SO(3) and SE(3) log against a double-double reference (`twofloat`, about
//! 106 bits), on each side of every branch switch of the quaternion route of
//! `SO3::log` (`docs/math.md`), near 0 and near pi, and over random rotations.
//!
//! The switches, for a rotation by `t` about the unit axis `n` (quaternion
//! `q = (cos(t/2), sin(t/2) n)`):
//! - the pivot: the trace while `q_w >= max |q_i|`, i.e. up to
//!   `t = 2 atan(1 / max |n_i|)`, then the largest diagonal entry, which
//!   changes where two `|n_i|` are equal;
//! - the sign flip to `q_w >= 0` (negative axis coordinates);
//! - the half angle's octant, `t = pi/2`;
//! - the `atan` reduction about 0, 1/2 and 1, at ratios 7/16 and 11/16 of
//!   `tan(t/2)` (below pi/2) and `cot(t/2)` (above);
//! - the small-ratio series below `tan(t/2) = SMALL_ANGLE / 2`.
//!
//! Each case is taken at the switch times `1 -+ 1e-9`, far enough for the
//! rounded matrix to fall on the intended side, close enough that both sides
//! see the same data.
//!
//! The bound is `tests/accuracy.rs`'s: `|log - w| <= 8 eps t` below `t = 1`
//! and `8 eps pi` above. The rotation matrix is the reference's rounded to
//! f64 (each entry within eps/2): near 0 the skew entries carry `w` to full
//! relative precision, and the quaternion's multiple `(c, v)` has relative
//! errors of about 1.5 eps (entries and one sum each), `s = |v|` and `c` one
//! more, the ratio, `atan` (fdlibm's, below 1 ulp), the factor `2h/s` and the
//! product one each: about 7.5 eps of `t`. Beyond 1, every component of the
//! pivot's multiple `4 q_p q` (of norm at least 2) is within about 6 eps
//! absolutely, so its direction within 6 eps, the angle within 12 eps and `w`
//! within `6 eps t + 12 eps`, below `8 eps pi` (25 eps) for these inputs with
//! room to spare in practice (the worst case prints with `--nocapture`).
//!
//! SE(3): `rho = J_l(w)^-1 t` with the reference's `w` in double-double. The
//! log's error in `w` moves `rho` by at most `|t| |d J_l^-1 / dw| |dw|`, at
//! most about `1.5 |t| |dw|` up to pi, so at most 38 eps `|t|`, and the map's
//! own roundings (about 20 operations on data of conditioning `pi/2`) add at
//! most about 16 eps `|t|`: the bound is 64 eps `|t|`.

use lie_groups::testing::SplitMix64;
use lie_groups::{LieGroup, Real, SE3, SO3};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::{FRAC_PI_2, PI};
use twofloat::TwoFloat;

const EPS: f64 = f64::EPSILON;

fn wide(x: f64) -> TwoFloat {
    TwoFloat::from(x)
}

/// `(sin x, cos x)` for `0 <= x <= pi/2` by their Taylor series (30 terms
/// each: the first omitted is below 1e-60).
fn sin_cos(x: TwoFloat) -> (TwoFloat, TwoFloat) {
    let x2 = x * x;
    let (mut sin, mut cos) = (wide(0.0), wide(0.0));
    let (mut term_sin, mut term_cos) = (x, wide(1.0));
    for k in 0..30u32 {
        sin += term_sin;
        cos += term_cos;
        let k = f64::from(k);
        term_sin = -(term_sin * x2) / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
        term_cos = -(term_cos * x2) / ((2.0 * k + 1.0) * (2.0 * k + 2.0));
    }
    (sin, cos)
}

/// A rotation by `angle` in `[0, pi]` about `axis`: the matrix of its
/// quaternion in double-double, rounded to f64, and the reference log
/// `angle n` in double-double.
struct Reference {
    matrix: Matrix3<f64>,
    w: [TwoFloat; 3],
    angle: f64,
}

impl Reference {
    fn new(axis: Vector3<f64>, angle: f64) -> Reference {
        let a = axis.map(wide);
        let norm = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        let n = [a[0] / norm, a[1] / norm, a[2] / norm];
        let (sin_half, cos_half) = sin_cos(wide(angle) / 2.0);
        let (qw, x, y, z) = (cos_half, sin_half * n[0], sin_half * n[1], sin_half * n[2]);
        let one = wide(1.0);
        let entries = [
            [
                one - (y * y + z * z) * 2.0,
                (x * y - z * qw) * 2.0,
                (x * z + y * qw) * 2.0,
            ],
            [
                (x * y + z * qw) * 2.0,
                one - (x * x + z * z) * 2.0,
                (y * z - x * qw) * 2.0,
            ],
            [
                (x * z - y * qw) * 2.0,
                (y * z + x * qw) * 2.0,
                one - (x * x + y * y) * 2.0,
            ],
        ];
        Reference {
            matrix: Matrix3::from_fn(|r, c| f64::from(entries[r][c])),
            w: [n[0] * angle, n[1] * angle, n[2] * angle],
            angle,
        }
    }

    /// `|log - w|` of a computed log.
    fn error(&self, log: &Vector3<f64>) -> f64 {
        distance(log, &self.w)
    }

    /// `J_l(w)^-1 t = t - w x t / 2 + gamma w x (w x t)`, with
    /// `gamma = (1 - h cot h)/t^2`, `h = t/2` (its series below 1e-3, where
    /// the closed form would cancel even in double-double).
    fn rho(&self, t: &Vector3<f64>) -> [TwoFloat; 3] {
        let theta = wide(self.angle);
        let theta2 = theta * theta;
        let gamma = if self.angle < 1e-3 {
            wide(1.0 / 12.0)
                + theta2 / 720.0
                + theta2 * theta2 / 30_240.0
                + theta2 * theta2 * theta2 / 1_209_600.0
        } else {
            let (sin_half, cos_half) = sin_cos(theta / 2.0);
            (wide(1.0) - theta / 2.0 * cos_half / sin_half) / theta2
        };
        let t = [wide(t[0]), wide(t[1]), wide(t[2])];
        let w = &self.w;
        let cross = |a: &[TwoFloat; 3], b: &[TwoFloat; 3]| {
            [
                a[1] * b[2] - a[2] * b[1],
                a[2] * b[0] - a[0] * b[2],
                a[0] * b[1] - a[1] * b[0],
            ]
        };
        let wt = cross(w, &t);
        let wwt = cross(w, &wt);
        std::array::from_fn(|i| t[i] - wt[i] / 2.0 + gamma * wwt[i])
    }
}

fn distance(a: &Vector3<f64>, b: &[TwoFloat; 3]) -> f64 {
    let d: Vec<f64> = (0..3).map(|i| f64::from(wide(a[i]) - b[i])).collect();
    Vector3::new(d[0], d[1], d[2]).norm()
}

/// `tests/accuracy.rs`'s bound on `|log - w|` (see the module's text).
fn bound(angle: f64) -> f64 {
    if angle < 1.0 {
        8.0 * EPS * angle
    } else {
        8.0 * EPS * PI
    }
}

const BELOW: f64 = 1.0 - 1e-9;
const ABOVE: f64 = 1.0 + 1e-9;

/// Axes with every sign pattern of one generic direction, and the
/// coordinate axes.
fn axes() -> Vec<Vector3<f64>> {
    let mut axes = vec![Vector3::x(), -Vector3::y(), Vector3::z()];
    for signs in 0..8 {
        let sign = |bit: usize| if signs >> bit & 1 == 1 { -1.0 } else { 1.0 };
        axes.push(Vector3::new(0.3 * sign(0), 2.0 * sign(1), -0.9 * sign(2)));
    }
    axes
}

/// The angle where the pivot leaves the trace for this axis.
fn pivot_switch(axis: &Vector3<f64>) -> f64 {
    2.0 * (axis.norm() / axis.amax()).atan()
}

/// Checks SO(3) and SE(3) log at `angle` about `axis`; returns the errors
/// relative to `angle` and to `|rho|` (SE(3)'s translation part).
fn check(axis: Vector3<f64>, angle: f64, what: &str) -> (f64, f64) {
    let reference = Reference::new(axis, angle);
    let r = SO3::from_matrix_unchecked(reference.matrix);
    let error = reference.error(&r.log());
    assert!(
        error <= bound(angle),
        "{what}: SO(3) log at angle {angle:e} about {axis:?}: |log - w| = {error:e} > {:e}",
        bound(angle)
    );
    let t = Vector3::new(1.5, -2.0, 0.75);
    let g = SE3::new_unchecked(r, t);
    let x = g.log();
    let w = Vector3::new(x[3], x[4], x[5]);
    assert_eq!(w, r.log(), "SE(3)'s rotation part is SO(3)'s log");
    let rho = reference.rho(&t);
    let rho_error = distance(&Vector3::new(x[0], x[1], x[2]), &rho);
    let rho_bound = 64.0 * EPS * t.norm();
    assert!(
        rho_error <= rho_bound,
        "{what}: SE(3) log at angle {angle:e} about {axis:?}: |rho - ref| = {rho_error:e} > {rho_bound:e}"
    );
    let rho_norm = Vector3::from_fn(|i, _| f64::from(rho[i])).norm();
    (error / angle, rho_error / rho_norm)
}

#[test]
fn log_is_accurate_on_each_side_of_the_pivot_switch() {
    for axis in axes() {
        let switch = pivot_switch(&axis);
        if switch < PI {
            check(axis, switch * BELOW, "trace pivot, just below");
            check(axis, switch * ABOVE, "diagonal pivot, just above");
        }
    }
    // (1, 1, 1): the trace holds up to 2 pi / 3.
    let diagonal = Vector3::new(1.0, -1.0, 1.0);
    assert!((pivot_switch(&diagonal) - 2.0 * PI / 3.0).abs() < 1e-15);
    check(diagonal, 2.0 * PI / 3.0 * BELOW, "trace pivot, (1, -1, 1)");
    check(
        diagonal,
        2.0 * PI / 3.0 * ABOVE,
        "diagonal pivot, (1, -1, 1)",
    );
}

#[test]
fn log_is_accurate_where_the_largest_diagonal_entry_changes() {
    // R_ii - R_jj = (1 - cos t)(n_i^2 - n_j^2): two coordinates of equal
    // size, one a hair larger or smaller, each pair and sign.
    for angle in [2.5, PI - 1e-6, PI * BELOW] {
        for (i, j) in [(0, 1), (1, 2), (0, 2)] {
            for factor in [BELOW, ABOVE] {
                for sign in [1.0, -1.0] {
                    let mut axis = Vector3::from_element(0.4);
                    axis[i] = 1.0;
                    axis[j] = sign * factor;
                    check(axis, angle, "diagonal pivot change");
                }
            }
        }
    }
}

#[test]
fn log_is_accurate_on_each_side_of_the_half_angle_octant_and_the_atan_reduction() {
    let switches = [
        ("octant, t = pi/2", FRAC_PI_2),
        (
            "atan about 0 / 1/2, below pi/2",
            2.0 * (7.0f64 / 16.0).atan(),
        ),
        (
            "atan about 1/2 / 1, below pi/2",
            2.0 * (11.0f64 / 16.0).atan(),
        ),
        (
            "atan about 0 / 1/2, above pi/2",
            PI - 2.0 * (7.0f64 / 16.0).atan(),
        ),
        (
            "atan about 1/2 / 1, above pi/2",
            PI - 2.0 * (11.0f64 / 16.0).atan(),
        ),
    ];
    for (what, switch) in switches {
        for axis in axes() {
            check(axis, switch * BELOW, what);
            check(axis, switch * ABOVE, what);
        }
    }
}

#[test]
fn log_is_accurate_on_each_side_of_the_small_ratio_series() {
    // The series runs below tan(t/2) = SMALL_ANGLE / 2.
    let switch = 2.0 * (f64::SMALL_ANGLE / 2.0).atan();
    for axis in axes() {
        check(axis, switch * BELOW, "series, just below");
        check(axis, switch * ABOVE, "closed form, just above");
    }
}

/// The largest relative errors seen, SO(3) and SE(3)'s `rho`.
#[derive(Default)]
struct Worst(f64, f64);

impl Worst {
    fn see(&mut self, (so3, se3): (f64, f64)) {
        self.0 = self.0.max(so3);
        self.1 = self.1.max(se3);
    }
}

#[test]
fn log_is_accurate_near_zero_near_pi_and_at_random() {
    let (mut near_zero, mut near_pi, mut random) =
        (Worst::default(), Worst::default(), Worst::default());
    for axis in axes() {
        for k in 0..=300 {
            let angle = 1.5 * 10f64.powf(-0.05 * f64::from(k));
            near_zero.see(check(axis, angle, "near 0"));
        }
        for k in 1..=15 {
            near_pi.see(check(axis, PI - 10f64.powi(-k), "near pi"));
        }
        near_pi.see(check(axis, PI, "fl(pi)"));
    }
    let mut numbers = SplitMix64(27);
    for _ in 0..20_000 {
        let axis = Vector3::from_fn(|_, _| numbers.next_signed());
        if axis.norm() > 1e-3 {
            random.see(check(axis, PI * numbers.next_f64(), "random"));
        }
    }
    for (what, worst) in [
        ("angles 1.5e-15 to 1.5", near_zero),
        ("pi - 1e-k, fl(pi)", near_pi),
        ("random", random),
    ] {
        eprintln!(
            "{what}: largest relative error SO(3) {:.2e}, SE(3) rho {:.2e}",
            worst.0, worst.1
        );
    }
}

#[test]
fn f32_log_is_accurate_at_the_same_places() {
    // The same analysis in f32's eps: the reference matrix rounded to f32
    // (each entry within eps/2 of f32), the bound 8 eps t below 1 and
    // 8 eps pi above; the f32 series runs below tan(t/2) = 5e-3.
    let eps = f64::from(f32::EPSILON);
    let series = 2.0 * (f64::from(f32::SMALL_ANGLE) / 2.0).atan();
    let mut angles = vec![
        series * BELOW,
        series * ABOVE,
        1e-3,
        0.3,
        FRAC_PI_2 * BELOW,
        FRAC_PI_2 * ABOVE,
        2.0 * PI / 3.0,
        2.5,
        PI - 1e-3,
        PI - 1e-6,
    ];
    // (Not pi itself: within f32's rounding of it both w and -w are logs.)
    angles.extend([7.0f64 / 16.0, 11.0 / 16.0].map(|r| 2.0 * r.atan()));
    angles.extend([7.0f64 / 16.0, 11.0 / 16.0].map(|r| PI - 2.0 * r.atan()));
    for axis in axes() {
        let switch = pivot_switch(&axis);
        for angle in angles
            .iter()
            .copied()
            .chain([switch * BELOW, switch * ABOVE])
        {
            let angle = angle.min(PI);
            let reference = Reference::new(axis, angle);
            let r = SO3::<f32>::from_matrix_unchecked(reference.matrix.map(|x| x as f32));
            let log = r.log().map(f64::from);
            let error = reference.error(&log);
            let bound = 8.0 * eps * if angle < 1.0 { angle } else { PI };
            assert!(
                error <= bound,
                "f32 log at angle {angle:e} about {axis:?}: {error:e} > {bound:e}"
            );
        }
    }
}
