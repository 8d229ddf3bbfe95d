//! The action's Jacobians (the core's law 10): with respect to the element
//! (right perturbation) and to the point, against finite differences.

use super::nudge;
use crate::testing::case::Case;
use crate::testing::failure::Failure;
use crate::testing::layout::{close_blocks, one_column, point_column, scaled, to_f64};
use crate::{DenseMatrix, Factored, LieGroupExt, PointCoordinates, Real};
use nalgebra::DMatrix;

pub(super) fn check<G: LieGroupExt + Factored>(case: &Case<'_, G>) -> Result<(), Failure> {
    let (a, p) = (case.a, case.p);
    let n = a.dim();
    let h = case.tolerance.step;
    let image = a.act(p);
    let (value, je, jp) = a.act_with_jacobians(p);
    let points = &case.layout.point;
    close_blocks(
        &point_column(&value),
        &point_column(&image),
        points,
        &one_column(case.layout.len()),
        &case.exact(&case.ka),
        "act_with_jacobians value = act",
    )?;
    let mut fd = DMatrix::<f64>::zeros(point_column(&image).nrows(), n);
    for i in 0..n {
        let plus = point_column(&nudge(a, n, i, h).act(p));
        let minus = point_column(&nudge(a, n, i, -h).act(p));
        fd.set_column(i, &((plus - minus) / (2.0 * h)).column(0));
    }
    let tolerances = scaled(&case.ka, case.tolerance.jacobian);
    close_blocks(
        &to_f64(&je.to_dense()),
        &fd,
        points,
        &case.layout.tangent,
        &tolerances,
        "act Jacobian wrt the element = finite differences",
    )?;
    let coordinates = p.coordinates();
    let m = coordinates.len();
    let mut fd = DMatrix::<f64>::zeros(m, m);
    for i in 0..m {
        let step = h * coordinates[i].as_f64().abs().max(1.0);
        let shifted = |s: f64| {
            let mut c = coordinates.clone();
            c[i] += G::Scalar::constant(s);
            point_column(&a.act(&p.with_coordinates(&c)))
        };
        fd.set_column(
            i,
            &((shifted(step) - shifted(-step)) / (2.0 * step)).column(0),
        );
    }
    close_blocks(
        &to_f64(&jp.to_dense()),
        &fd,
        points,
        points,
        &tolerances,
        "act Jacobian wrt the point = finite differences",
    )
}
