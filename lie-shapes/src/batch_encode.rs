//! Encoding a whole mesh a register of triangles at a time: the closed form
//! of [`encode_triangle`] (with [`CanonicalTriangle::new`] for the target)
//! in SIMD lanes, on the backend `lie_groups` picks at run time.
//!
//! Every lane performs the scalar code's IEEE-754 operations in the scalar
//! code's order (no fused multiply-adds, divisions kept as divisions), so
//! its results equal the scalar ones bit for bit. A lane outside the lanes'
//! domain (a non-finite coordinate, a degenerate triangle, a coordinate whose
//! square would lose precision so that the scalar code rescales it, a scale
//! `S` or stretch `V` that is not a normal number) is recomputed by
//! [`encode_triangle`] itself, which also names the error; lanes run in
//! triangle order, so the error is the lowest triangle's, as in scalar code.

use crate::canonical::{CanonicalTriangle, DEGENERACY_TOLERANCE, SMALLEST_EDGE};
use crate::triangle_deformation::{encode_triangle, target_error};
use crate::{DeformationError, Mesh};
use lie_groups::batch::Backend;
use lie_groups::{GA, GS, GT, SO3};
use nalgebra::Matrix3;
use pulp::{Simd, WithSimd};
use std::ops::Range;

/// The widest register, in `f64` lanes (AVX-512).
pub(crate) const MAX_LANES: usize = 8;

/// Columns of [`TemplateLanes`]: `a`, `b/a`, `c/a`, then `R_X` row by row.
const TEMPLATE_COLUMNS: usize = 12;

/// Triangles per parallel task (a multiple of every register width, so
/// that the template's columns are read at whole registers).
#[cfg(feature = "parallel")]
const CHUNK_TRIANGLES: usize = 2048;

/// What encoding needs of each template triangle, one column per quantity
/// (struct of arrays), padded with copies of the last triangle to whole
/// registers: `a`, the scale-free shape `(b/a, c/a)` and `R_X`, exactly as
/// [`encode_triangle`] computes them from the [`CanonicalTriangle`].
#[derive(Clone, Debug)]
pub(crate) struct TemplateLanes {
    columns: [Vec<f64>; TEMPLATE_COLUMNS],
}

impl TemplateLanes {
    /// The columns of `canonical`'s triangles.
    pub(crate) fn new(canonical: &[CanonicalTriangle]) -> Self {
        let padded = canonical.len().div_ceil(MAX_LANES) * MAX_LANES;
        let columns = std::array::from_fn(|k| {
            (0..padded)
                .map(|t| {
                    let triangle = &canonical[t.min(canonical.len().saturating_sub(1))];
                    match k {
                        0 => triangle.a(),
                        1 => triangle.b() / triangle.a(),
                        2 => triangle.c() / triangle.a(),
                        k => triangle.rotation()[((k - 3) / 3, (k - 3) % 3)],
                    }
                })
                .collect()
        });
        TemplateLanes { columns }
    }
}

/// `encode_triangle(&canonical[t], target.triangle_edges(t))` for every
/// triangle `t` of `triangles` on `backend` (its SIMD lanes, or
/// [`pulp::Scalar`]'s one lane for [`Backend::Scalar`] and
/// [`Backend::Portable`]), in parallel blocks on rayon's pool for large
/// ranges; the error of the lowest failing triangle.
///
/// `target` must have `canonical`'s topology, and `triangles.start` must be
/// a multiple of [`MAX_LANES`] (the template's columns are read at whole
/// registers from there).
pub(crate) fn encode_mesh(
    backend: Backend,
    canonical: &[CanonicalTriangle],
    template: &TemplateLanes,
    target: &Mesh,
    triangles: Range<usize>,
) -> Result<Vec<GT>, DeformationError> {
    debug_assert!(triangles.start.is_multiple_of(MAX_LANES) && triangles.end <= canonical.len());
    let encode_range = |triangles: Range<usize>| {
        backend.vectorize(EncodeRange {
            canonical,
            template,
            target,
            triangles,
        })
    };
    #[cfg(feature = "parallel")]
    if triangles.len() >= crate::parallel::PARALLEL_MIN_TRIANGLES
        && rayon::current_num_threads() > 1
    {
        use rayon::prelude::*;
        let end = triangles.end;
        let blocks: Vec<Result<Vec<GT>, DeformationError>> = triangles
            .clone()
            .into_par_iter()
            .step_by(CHUNK_TRIANGLES)
            .map(|first| encode_range(first..end.min(first + CHUNK_TRIANGLES)))
            .collect();
        // Each block reports its lowest failing triangle: the first block's
        // error is the lowest of all.
        let mut factors = Vec::with_capacity(triangles.len());
        for block in blocks {
            factors.extend(block?);
        }
        return Ok(factors);
    }
    encode_range(triangles)
}

/// The factors of triangles `triangles`.
struct EncodeRange<'a> {
    canonical: &'a [CanonicalTriangle],
    template: &'a TemplateLanes,
    target: &'a Mesh,
    triangles: Range<usize>,
}

impl WithSimd for EncodeRange<'_> {
    type Output = Result<Vec<GT>, DeformationError>;

    // Plain loops and indices only: iterator adaptors and closures are
    // functions of their own, compiled without the target features.
    #[allow(clippy::needless_range_loop)]
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
        let lanes = S::F64_LANES;
        assert!(lanes <= MAX_LANES, "{lanes} lanes exceed the buffers");
        let vertices = self.target.vertices();
        let triangles = self.target.triangles();
        let mut factors = Vec::with_capacity(self.triangles.len());
        let mut first = self.triangles.start;
        while first < self.triangles.end {
            let count = lanes.min(self.triangles.end - first);
            // The three corners' coordinates, lane by lane; lanes past the
            // end repeat the last triangle (their results are dropped).
            let mut corners = [[0.0; MAX_LANES]; 9];
            for lane in 0..lanes {
                let triangle = &triangles[first + lane.min(count - 1)];
                for corner in 0..3 {
                    let point = &vertices[triangle[corner] as usize];
                    for axis in 0..3 {
                        corners[3 * corner + axis][lane] = point[axis];
                    }
                }
            }
            let mut x = [simd.splat_f64s(0.0); 9];
            for k in 0..9 {
                x[k] = load(simd, &corners[k][..lanes]);
            }
            let mut template = [simd.splat_f64s(0.0); TEMPLATE_COLUMNS];
            for k in 0..TEMPLATE_COLUMNS {
                template[k] = load(simd, &self.template.columns[k][first..first + lanes]);
            }
            let results = encode_lanes(simd, x, template);
            let mut values = [[0.0; MAX_LANES]; OUTPUTS];
            for k in 0..OUTPUTS {
                S::as_mut_simd_f64s(&mut values[k][..lanes]).0[0] = results[k];
            }
            for lane in 0..count {
                let t = first + lane;
                factors.push(if values[VALID][lane] != 0.0 {
                    let r = |k: usize| values[k][lane];
                    GT::from_parts(
                        SO3::from_matrix_unchecked(Matrix3::new(
                            r(0),
                            r(1),
                            r(2),
                            r(3),
                            r(4),
                            r(5),
                            r(6),
                            r(7),
                            r(8),
                        )),
                        GA::new_unchecked(r(U), r(V)),
                        GS::new_unchecked(r(SCALE)),
                    )
                } else {
                    encode_triangle(&self.canonical[t], self.target.triangle_edges(t))
                        .map_err(|d| target_error(t, d))?
                });
            }
            first += lanes;
        }
        Ok(factors)
    }
}

/// Outputs of [`encode_lanes`]: `R` row by row, then these.
const U: usize = 9;
const V: usize = 10;
const SCALE: usize = 11;
/// 1 where the lane's results are valid, 0 where the scalar code must run.
const VALID: usize = 12;
const OUTPUTS: usize = 13;

/// One register of `column` (which holds at least that many lanes).
#[inline(always)]
fn load<S: Simd>(_simd: S, column: &[f64]) -> S::f64s {
    S::as_simd_f64s(column).0[0]
}

/// [`encode_triangle`] on a register of triangles with corners `x` (the
/// coordinates of `x0`, `x1`, `x2`) and template columns `template`, in the
/// scalar code's operation order; the lanes where the scalar code would
/// error or rescale are marked invalid.
#[inline(always)]
fn encode_lanes<S: Simd>(
    simd: S,
    x: [S::f64s; 9],
    template: [S::f64s; TEMPLATE_COLUMNS],
) -> [S::f64s; OUTPUTS] {
    let s = simd;
    let e1 = [
        s.sub_f64s(x[3], x[0]),
        s.sub_f64s(x[4], x[1]),
        s.sub_f64s(x[5], x[2]),
    ];
    let e2 = [
        s.sub_f64s(x[6], x[0]),
        s.sub_f64s(x[7], x[1]),
        s.sub_f64s(x[8], x[2]),
    ];
    // CanonicalTriangle::new on the fast path of `robust_norm` (every edge's
    // largest coordinate within [1e-140, 1e140], hence finite).
    let mut valid = s.and_m64s(plain_norm_range(s, &e1), plain_norm_range(s, &e2));
    let a = norm(s, &e1);
    let length2 = norm(s, &e2);
    let tolerance = s.splat_f64s(DEGENERACY_TOLERANCE);
    let smallest = s.splat_f64s(SMALLEST_EDGE);
    valid = s.and_m64s(
        valid,
        s.greater_than_f64s(a, s.mul_f64s(tolerance, length2)),
    );
    valid = s.and_m64s(valid, s.greater_than_or_equal_f64s(a, smallest));
    let r1 = divide(s, &e1, a);
    let b = dot(s, &r1, &e2);
    let perpendicular = subtract_scaled(s, &e2, &r1, b);
    valid = s.and_m64s(valid, plain_norm_range(s, &perpendicular));
    let c = norm(s, &perpendicular);
    let longest = s.max_f64s(a, length2);
    valid = s.and_m64s(
        valid,
        s.greater_than_f64s(c, s.mul_f64s(tolerance, longest)),
    );
    valid = s.and_m64s(valid, s.greater_than_or_equal_f64s(c, smallest));
    let r2 = divide(s, &perpendicular, c);
    let r2 = subtract_scaled(s, &r2, &r1, dot(s, &r1, &r2));
    let r2 = divide(s, &r2, norm(s, &r2));
    let r3 = [
        s.sub_f64s(s.mul_f64s(r1[1], r2[2]), s.mul_f64s(r1[2], r2[1])),
        s.sub_f64s(s.mul_f64s(r1[2], r2[0]), s.mul_f64s(r1[0], r2[2])),
        s.sub_f64s(s.mul_f64s(r1[0], r2[1]), s.mul_f64s(r1[1], r2[0])),
    ];
    // encode_triangle: S, U, V through the scale-free shapes.
    let scale = s.div_f64s(a, template[0]);
    let beta_target = s.div_f64s(b, a);
    let gamma_target = s.div_f64s(c, a);
    let u = s.div_f64s(s.sub_f64s(beta_target, template[1]), template[2]);
    let v = s.div_f64s(gamma_target, template[2]);
    let min_normal = s.splat_f64s(f64::MIN_POSITIVE);
    let max = s.splat_f64s(f64::MAX);
    let scale_abs = s.abs_f64s(scale);
    valid = s.and_m64s(valid, s.greater_than_or_equal_f64s(scale_abs, min_normal));
    valid = s.and_m64s(valid, s.less_than_or_equal_f64s(scale_abs, max));
    valid = s.and_m64s(valid, s.less_than_or_equal_f64s(s.abs_f64s(u), max));
    valid = s.and_m64s(valid, s.greater_than_or_equal_f64s(v, min_normal));
    valid = s.and_m64s(valid, s.less_than_or_equal_f64s(v, max));
    // R = R_Y^T R_X: row i of R_Y^T is (r1[i], r2[i], r3[i]).
    let mut out = [s.splat_f64s(0.0); OUTPUTS];
    let rows = [r1, r2, r3];
    let mut i = 0;
    while i < 3 {
        let mut j = 0;
        while j < 3 {
            let first_two = s.add_f64s(
                s.mul_f64s(rows[0][i], template[3 + j]),
                s.mul_f64s(rows[1][i], template[6 + j]),
            );
            out[3 * i + j] = s.add_f64s(first_two, s.mul_f64s(rows[2][i], template[9 + j]));
            j += 1;
        }
        i += 1;
    }
    out[U] = u;
    out[V] = v;
    out[SCALE] = scale;
    out[VALID] = s.select_f64s(valid, s.splat_f64s(1.0), s.splat_f64s(0.0));
    out
}

/// `(x0 y0 + x1 y1) + x2 y2`, nalgebra's order for three-vectors.
#[inline(always)]
fn dot<S: Simd>(s: S, x: &[S::f64s; 3], y: &[S::f64s; 3]) -> S::f64s {
    s.add_f64s(
        s.add_f64s(s.mul_f64s(x[0], y[0]), s.mul_f64s(x[1], y[1])),
        s.mul_f64s(x[2], y[2]),
    )
}

#[inline(always)]
fn norm<S: Simd>(s: S, x: &[S::f64s; 3]) -> S::f64s {
    s.sqrt_f64s(dot(s, x, x))
}

/// Where `robust_norm` takes the plain norm of a nonzero finite vector: its
/// largest coordinate within `[1e-140, 1e140]` (false for NaN).
#[inline(always)]
fn plain_norm_range<S: Simd>(s: S, x: &[S::f64s; 3]) -> S::m64s {
    let largest = s.max_f64s(
        s.max_f64s(s.abs_f64s(x[0]), s.abs_f64s(x[1])),
        s.abs_f64s(x[2]),
    );
    // NaN compares false, and x86's max returns its second operand when
    // either is NaN: test every coordinate's range, not only the largest.
    let mut finite = s.less_than_or_equal_f64s(s.abs_f64s(x[0]), s.splat_f64s(1e140));
    finite = s.and_m64s(
        finite,
        s.less_than_or_equal_f64s(s.abs_f64s(x[1]), s.splat_f64s(1e140)),
    );
    finite = s.and_m64s(
        finite,
        s.less_than_or_equal_f64s(s.abs_f64s(x[2]), s.splat_f64s(1e140)),
    );
    s.and_m64s(
        finite,
        s.greater_than_or_equal_f64s(largest, s.splat_f64s(1e-140)),
    )
}

#[inline(always)]
fn divide<S: Simd>(s: S, x: &[S::f64s; 3], d: S::f64s) -> [S::f64s; 3] {
    [
        s.div_f64s(x[0], d),
        s.div_f64s(x[1], d),
        s.div_f64s(x[2], d),
    ]
}

/// `x - r * k`, coordinate by coordinate.
#[inline(always)]
fn subtract_scaled<S: Simd>(s: S, x: &[S::f64s; 3], r: &[S::f64s; 3], k: S::f64s) -> [S::f64s; 3] {
    [
        s.sub_f64s(x[0], s.mul_f64s(r[0], k)),
        s.sub_f64s(x[1], s.mul_f64s(r[1], k)),
        s.sub_f64s(x[2], s.mul_f64s(r[2], k)),
    ]
}
