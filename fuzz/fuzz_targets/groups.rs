//! Group constructors and maps from arbitrary f64 bit patterns: every call
//! returns Ok, a typed error, or (for the unchecked maps) a value; none
//! panics; and exp(log g) = g whenever both checked maps succeed.

#![no_main]

#[path = "numbers.rs"]
mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_groups::{GA, GS, GT, LieGroup, SO3};
use nalgebra::{Matrix3, Vector2, Vector3, Vector6};
use numbers::numbers;

fuzz_target!(|data: &[u8]| {
    let x = numbers(data);
    let at = |i: usize| x.get(i).copied().unwrap_or(0.0);
    let _ = SO3::from_matrix(Matrix3::from_fn(|r, c| at(3 * r + c)));
    let _ = GA::new(at(0), at(1));
    let _ = GS::new(at(2));
    let w = Vector3::new(at(0), at(1), at(2));
    let _ = SO3::exp(&w);
    if let Ok(r) = SO3::try_exp(&w) {
        if let Ok(back) = r.try_log() {
            let again = SO3::exp(&back);
            assert!(
                (again.matrix() - r.matrix()).amax() < 1e-9,
                "exp(log g) != g for w = {w}"
            );
        }
    }
    let a = Vector2::new(at(3), at(4));
    if let Ok(g) = GA::try_exp(&a) {
        let _ = g.try_log();
    }
    let t = Vector6::new(at(0), at(1), at(2), at(3), at(4), at(5));
    let _ = GT::exp(&t);
    if let Ok(g) = GT::try_exp(&t) {
        let _ = g.try_log();
        let _ = GT::right_jacobian_inverse(&t);
        let _ = g.adjoint();
    }
});
