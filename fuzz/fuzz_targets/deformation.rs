//! Triangle deformation encoding on arbitrary triangles (degenerate,
//! collinear, huge, tiny): Ok with a finite, valid element, or a degeneracy.

#![no_main]

#[path = "numbers.rs"]
mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_groups::LieGroup;
use lie_shapes::{CanonicalTriangle, deformation_matrix, encode_triangle};
use nalgebra::Vector3;
use numbers::numbers;

fuzz_target!(|data: &[u8]| {
    let x = numbers(data);
    let at = |i: usize| x.get(i).copied().unwrap_or(1.0);
    let template = [
        Vector3::new(at(0), at(1), at(2)),
        Vector3::new(at(3), at(4), at(5)),
    ];
    let target = [
        Vector3::new(at(6), at(7), at(8)),
        Vector3::new(at(9), at(10), at(11)),
    ];
    let Ok(canonical) = CanonicalTriangle::new(template) else {
        return;
    };
    assert!(
        canonical.a() > 0.0
            && canonical.c() > 0.0
            && canonical.rotation().iter().all(|v| v.is_finite())
    );
    if let Ok(g) = encode_triangle(&canonical, target) {
        assert!(
            g.validate().is_ok(),
            "encoding gave an invalid element: {g:?}"
        );
        let q = deformation_matrix(&canonical, &g);
        // Q's entries are of the order of S (1 + |U| + V): only beyond the
        // floating-point range may they overflow.
        let magnitude = g.scale().scale() * (1.0 + g.affine().u().abs() + g.affine().v());
        assert!(
            q.iter().all(|v| v.is_finite()) || magnitude > 1e300,
            "overflow at magnitude {magnitude:e}"
        );
    }
});
