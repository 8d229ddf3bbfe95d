//! The cost of one SO(3) or SE(3) log in instructions, for
//! `valgrind --tool=callgrind`, on the 16,000 inputs of the criterion benches
//! (`benches/groups.rs` for SO(3), `benches/rigid.rs` for SE(3)).
//!
//! `cargo run --release -p lie-groups --example log_cost -- <which> <passes>`
//! builds the inputs, then maps `log` over all of them `passes` times, each
//! input and result through `black_box`. `which` is `so3`, `se3`, or `empty`
//! (the same loop over the SE(3) inputs without the log: only the loop and
//! its `black_box`es). Two more, `se2-compose` and `se23-act` (SE_2(3)'s
//! `act_with_jacobians`), count the rigid motions' figures of
//! `docs/benchmarks.md` that the generic `Rigid` type changed. The setup
//! costs the same at every pass count, so
//!
//! ```text
//! instructions per call = (I(3 passes) - I(1 pass)) / (2 * 16,000)
//! ```
//!
//! with `I` callgrind's `Collected` total; subtract the `empty` figure for
//! the log alone (the loop costs a few instructions a call). For example:
//!
//! ```text
//! valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/log_cost so3 3
//! ```

use lie_groups::testing::SplitMix64;
use lie_groups::{LieGroup, SE2, SE3, SE23, SO3};
use nalgebra::{SVector, Vector3, Vector6};
use std::f64::consts::PI;
use std::hint::black_box;

const INPUTS: usize = 16_000;

/// The rotations of `benches/groups.rs`: the first three coordinates of its
/// six-dimensional tangents, scaled to an angle uniform up to pi.
fn so3_inputs() -> Vec<SO3> {
    let mut numbers = SplitMix64(1);
    (0..INPUTS)
        .map(|_| {
            let x = Vector6::<f64>::from_fn(|_, _| 3.0 * numbers.next_signed());
            let w = Vector3::new(x[0], x[1], x[2]);
            SO3::exp(&(w.normalize() * (PI * numbers.next_f64())))
        })
        .collect()
}

/// The motions of `benches/rigid.rs`: translations' tangents up to 3, the
/// rotation (coordinates 3..6) scaled to an angle uniform up to pi.
fn se3_inputs() -> Vec<SE3> {
    let mut numbers = SplitMix64(1);
    (0..INPUTS)
        .map(|_| {
            let mut x = Vector6::<f64>::from_fn(|_, _| 3.0 * numbers.next_signed());
            let w = Vector3::new(x[3], x[4], x[5]);
            let scaled = w.normalize() * (PI * numbers.next_f64());
            x.fixed_rows_mut::<3>(3).copy_from(&scaled);
            SE3::exp(&x)
        })
        .collect()
}

/// The tangents of `benches/rigid.rs`: coordinates up to 3, the rotation's
/// (3..6, or the last for SE(2)) an angle up to pi.
fn rigid_tangents<const D: usize>() -> Vec<SVector<f64, D>> {
    let mut numbers = SplitMix64(1);
    (0..INPUTS)
        .map(|_| {
            let mut x = SVector::<f64, D>::from_fn(|_, _| 3.0 * numbers.next_signed());
            if D >= 6 {
                let w = Vector3::new(x[3], x[4], x[5]);
                let scaled = w.normalize() * (PI * numbers.next_f64());
                x.fixed_rows_mut::<3>(3).copy_from(&scaled);
            } else {
                x[D - 1] = PI * numbers.next_signed();
            }
            x
        })
        .collect()
}

/// `f` of every input, `passes` times, through `black_box`.
#[inline(never)]
fn run<I, R>(inputs: &[I], passes: usize, f: impl Fn(&I) -> R) {
    for _ in 0..passes {
        for input in inputs {
            black_box(f(black_box(input)));
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let usage = "usage: log_cost <so3|se3|empty|se2-compose|se23-act> <passes>";
    let which = args.get(1).expect(usage).as_str();
    let passes: usize = args.get(2).expect(usage).parse().expect(usage);
    match which {
        "so3" => run(&so3_inputs(), passes, SO3::log),
        "se3" => run(&se3_inputs(), passes, SE3::log),
        "empty" => run(&se3_inputs(), passes, |_| ()),
        "se2-compose" => {
            let g: Vec<SE2> = rigid_tangents::<3>().iter().map(SE2::exp).collect();
            let pairs: Vec<(SE2, SE2)> = g.iter().copied().zip(g.iter().rev().copied()).collect();
            run(&pairs, passes, |(a, b)| a.compose(b));
        }
        "se23-act" => {
            let xs = rigid_tangents::<9>();
            let points: Vec<(SE23, Vector3<f64>)> = xs
                .iter()
                .zip(xs.iter().rev())
                .map(|(x, y)| (SE23::exp(x), Vector3::new(y[0], y[1], y[2])))
                .collect();
            run(&points, passes, |(g, p)| g.act_with_jacobians(p));
        }
        _ => panic!("{usage}"),
    }
}
