//! Triangle deformation encoding on arbitrary triangles (degenerate,
//! collinear, huge, tiny): Ok with a finite, valid element, or a degeneracy;
//! and the decoded deformation maps the template's edges onto the target's.

#![no_main]

#[path = "numbers.rs"]
mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_groups::LieGroup;
use lie_shapes::{CanonicalTriangle, deformation_matrix, encode_triangle};
use numbers::numbers;

fuzz_target!(|data: &[u8]| {
    let x = numbers(data);
    let (template, target) = lie_shapes::testing::edge_pairs(&x);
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
        // Q X = Y up to rounding. A template of relative width
        // w = |e1 x e2| / max |e_i|^2 has condition about 1/w: the encoding's
        // relative error (canonical frames, length ratios: a few tens of
        // operations) is at most about 100 eps / w, and Q x carries it as
        // 100 eps / w |Q| |x|, plus the product's own 3 eps |Q| |x| and the
        // comparison's eps |y| (the sliver-template property test measures
        // below 100 eps / w of |y|).
        let size = template[0].amax().max(template[1].amax());
        let unit = [template[0] / size, template[1] / size];
        let width =
            unit[0].cross(&unit[1]).norm() / unit[0].norm_squared().max(unit[1].norm_squared());
        // Norms from the largest entries (|Q|_F <= 3 max |Q_ij|, |v| <=
        // sqrt(3) max |v_i|): squares would underflow or overflow at the
        // extremes the fuzzer reaches.
        let norm = 3.0 * q.amax();
        if norm.is_finite() && width > 0.0 {
            for (x, y) in template.iter().zip(&target) {
                let image = q * x;
                let error = (image - y).amax();
                let bound = (100.0 / width + 3.0) * f64::EPSILON * norm * 3f64.sqrt() * x.amax()
                    + 4.0 * f64::EPSILON * 3f64.sqrt() * y.amax();
                assert!(
                    error <= bound || error.is_nan() || !image.iter().all(|v| v.is_finite()),
                    "Q x off the target edge by {error:e} > {bound:e}"
                );
            }
        }
    }
});
