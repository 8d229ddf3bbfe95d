//! The smoothness-regularized baseline: exact on the edges, a rigid motion
//! exactly, and smoother than Sumner-Popovic on the real body.

mod common;

use lie_shapes::{DeformationError, Mesh, RegularizedGradients, sumner_popovic_gradients};
use nalgebra::{Rotation3, Vector3};

fn edge_error(q: &[nalgebra::Matrix3<f64>], template: &Mesh, target: &Mesh) -> f64 {
    (0..template.triangle_count())
        .map(|t| {
            let [x0, x1] = template.triangle_edges(t);
            let [y0, y1] = target.triangle_edges(t);
            let scale = y0.norm().max(y1.norm());
            ((q[t] * x0 - y0).norm() / scale).max((q[t] * x1 - y1).norm() / scale)
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_makehuman_body_regularized_exactly_and_smoothly() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let target = common::warped(&body);
    let solver = RegularizedGradients::new(&body).unwrap();
    let q = solver.gradients(&target).unwrap();
    let worst = edge_error(&q, &body, &target);
    assert!(worst < 1e-12, "Q X = Y to {worst:e}");
    let sp = sumner_popovic_gradients(&body, &target).unwrap();
    let (smooth, rough) = (
        solver.roughness(&q).unwrap(),
        solver.roughness(&sp).unwrap(),
    );
    eprintln!("roughness: regularized {smooth:.3}, Sumner-Popovic {rough:.3}");
    // Measured 19.8 against 1,376 (a ratio of 69): the regularizer must make
    // neighbours alike by well over an order of magnitude, not just a little.
    assert!(
        50.0 * smooth < rough,
        "regularized {smooth} vs Sumner-Popovic {rough}"
    );
    // A rigid motion of the body: every Q is that rotation.
    let r = Rotation3::from_euler_angles(0.4, -1.1, 2.5);
    let moved = body
        .with_vertices(
            body.vertices()
                .iter()
                .map(|v| r * v + Vector3::new(1.0, 2.0, 3.0))
                .collect(),
        )
        .unwrap();
    let q = solver.gradients(&moved).unwrap();
    let worst = q
        .iter()
        .map(|m| (m - r.matrix()).amax())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-6,
        "a rigid motion gives its rotation to {worst:e}"
    );
}

#[test]
fn a_rigid_motion_of_a_closed_mesh_gives_the_rotation() {
    let template = common::octahedron(1.0);
    let r = Rotation3::from_euler_angles(0.1, 0.2, 0.3);
    let target = template
        .with_vertices(template.vertices().iter().map(|v| r * v * 2.0).collect())
        .unwrap();
    let solver = RegularizedGradients::new(&template).unwrap();
    let q = solver.gradients(&target).unwrap();
    assert!(edge_error(&q, &template, &target) < 1e-13);
    // Q_t = 2R meets every edge and is perfectly smooth, but the ridge rho
    // (SMOOTHNESS_RIDGE) pulls the free vectors c_t (exactly 2 R n_t) toward
    // 0. Row r's system is (A + rho I) c = A c0 with A = D - W, D the
    // triangles' neighbour counts (3) and W_ij = n_i . n_j, +-1/3 across
    // each of the octahedron's edges (its faces are the cube graph's
    // vertices, 3 neighbours each): W's eigenvalues lie within [-1, 1], so
    // A's within [2, 4]. So
    // c - c0 = -rho (A + rho I)^-1 c0, at most rho |c0_r| / 2 for each row,
    // and each entry Q_t[r][s] moves by (c - c0)_t[r] n_t[s]; the solve's
    // rounding adds a few eps times the condition 2 of |Q| = 2 (100 eps).
    let rho = lie_shapes::SMOOTHNESS_RIDGE;
    let normals: Vec<Vector3<f64>> = (0..template.triangle_count())
        .map(|t| {
            let [a, b] = template.triangle_edges(t);
            a.cross(&b).normalize()
        })
        .collect();
    for row in 0..3 {
        let c0 = normals
            .iter()
            .map(|n| (r * n * 2.0)[row].powi(2))
            .sum::<f64>()
            .sqrt();
        let bound = rho * c0 / 2.0 + 100.0 * f64::EPSILON;
        for m in &q {
            let off = (m.row(row) - (r.matrix() * 2.0).row(row)).amax();
            assert!(off <= bound, "row {row}: {off:e} > {bound:e}");
        }
    }
    let other = Mesh::new(template.vertices()[..3].to_vec(), vec![[0, 1, 2]]).unwrap();
    assert!(matches!(
        solver.gradients(&other),
        Err(DeformationError::SizeMismatch { .. })
    ));
    let flat = Mesh::new(
        vec![Vector3::zeros(), Vector3::x(), Vector3::x() * 2.0],
        vec![[0, 1, 2]],
    )
    .unwrap();
    assert!(RegularizedGradients::new(&flat).is_err());
}
