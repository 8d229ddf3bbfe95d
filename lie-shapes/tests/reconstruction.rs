//! Least-squares reconstruction and the Euclidean baseline.

mod common;

use approx::assert_relative_eq;
use lie_shapes::{
    DeformationTemplate, Mesh, ReconstructionError, Reconstructor, mean_vertex_error,
    rms_edge_error, sumner_popovic_gradients,
};
use nalgebra::{Matrix3, Vector3};

fn tetrahedron() -> Mesh {
    Mesh::new(
        vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
        vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
    )
    .unwrap()
}

#[test]
fn two_components_are_each_placed_at_their_template_centroid() {
    let a = tetrahedron();
    let mut vertices = a.vertices().to_vec();
    vertices.extend(
        a.vertices()
            .iter()
            .map(|v| v + Vector3::new(10.0, 0.0, 0.0)),
    );
    let mut triangles = a.triangles().to_vec();
    triangles.extend(a.triangles().iter().map(|t| t.map(|i| i + 4)));
    let two = Mesh::new(vertices, triangles).unwrap();
    let solver = Reconstructor::new(&two).unwrap();
    let out = solver.reconstruct(&vec![Matrix3::identity(); 8]).unwrap();
    for (p, q) in out.vertices().iter().zip(two.vertices()) {
        assert_relative_eq!(p, q, epsilon = 1e-12);
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let solver = Reconstructor::new(&tetrahedron()).unwrap();
    assert!(matches!(
        solver.reconstruct(&[Matrix3::identity(); 3]),
        Err(ReconstructionError::SizeMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    let mut q = [Matrix3::identity(); 4];
    q[2][(1, 1)] = f64::NAN;
    assert_eq!(
        solver.reconstruct(&q).unwrap_err(),
        ReconstructionError::NonFinite { triangle: 2 }
    );
}

#[test]
fn sumner_popovic_gradients_map_edges_exactly_and_rotate_the_normal() {
    let template = tetrahedron();
    let r = nalgebra::Rotation3::from_euler_angles(0.1, 0.2, 0.3);
    let target = template
        .with_vertices(template.vertices().iter().map(|v| r * v * 2.0).collect())
        .unwrap();
    let q = sumner_popovic_gradients(&template, &target).unwrap();
    for (t, qt) in q.iter().enumerate() {
        assert_relative_eq!(*qt, r.matrix() * 2.0, epsilon = 1e-13);
        let [x0, x1] = template.triangle_edges(t);
        let [y0, y1] = target.triangle_edges(t);
        assert_relative_eq!(qt * x0, y0, epsilon = 1e-13);
        assert_relative_eq!(qt * x1, y1, epsilon = 1e-13);
    }
}

#[test]
fn lie_and_sumner_popovic_matrices_agree_on_the_edges_and_differ_off_them() {
    let template = tetrahedron();
    let target = template
        .with_vertices(
            template
                .vertices()
                .iter()
                .map(|v| Vector3::new(v.x + 0.3 * v.y, 1.5 * v.y, v.z - 0.2 * v.x))
                .collect(),
        )
        .unwrap();
    let lie = DeformationTemplate::new(&template).unwrap();
    let lie_q = lie.decode(&lie.encode(&target).unwrap()).unwrap();
    let sp_q = sumner_popovic_gradients(&template, &target).unwrap();
    for t in 0..4 {
        for e in template.triangle_edges(t) {
            assert_relative_eq!(lie_q[t] * e, sp_q[t] * e, epsilon = 1e-13);
        }
    }
    // The normal direction: Lie scales it by S, Sumner-Popovic by sqrt of the area ratio.
    assert!((lie_q[0] - sp_q[0]).norm() > 1e-3);
}

#[test]
fn the_makehuman_body_is_rebuilt_from_its_own_deformations() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let target = common::warped(&body);
    let solver = Reconstructor::new(&body).unwrap();
    let lie = DeformationTemplate::new(&body).unwrap();
    let size = target.size();
    let lie_q = lie.decode(&lie.encode(&target).unwrap()).unwrap();
    let sp_q = sumner_popovic_gradients(&body, &target).unwrap();
    for q in [lie_q, sp_q] {
        let rebuilt = solver.reconstruct_at(&q, target.centroid()).unwrap();
        let vertex = mean_vertex_error(&rebuilt, &target).unwrap();
        let worst = rebuilt
            .vertices()
            .iter()
            .zip(target.vertices())
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-9 * size,
            "worst vertex error {worst:e} of size {size}"
        );
        assert!(vertex < 1e-10 * size);
        assert!(rms_edge_error(&rebuilt, &target).unwrap() < 1e-10 * size);
    }
    // Without a given centroid the mesh is placed at the template's centroid.
    let placed = solver
        .reconstruct(&vec![Matrix3::identity(); body.triangle_count()])
        .unwrap();
    assert_relative_eq!(placed.centroid(), body.centroid(), epsilon = 1e-9);
    assert!(mean_vertex_error(&placed, &body).unwrap() < 1e-9);
}

#[test]
fn rms_edge_error_matches_a_direct_computation() {
    let a = tetrahedron();
    let b = a
        .with_vertices(vec![
            Vector3::zeros(),
            Vector3::x() * 1.1,
            Vector3::y(),
            Vector3::z() * 0.5,
        ])
        .unwrap();
    // Edges: 01 changes by 0.1, 02 by 0, 03 by 0.5, 12 by 0.1, 13 by |(-1.1,0,.5)-(-1,0,1)| = |(-.1,0,-.5)|, 23 by 0.5.
    let squares = [0.01, 0.0, 0.25, 0.01, 0.01 + 0.25, 0.25];
    let expected = (squares.iter().sum::<f64>() / 6.0).sqrt();
    assert_relative_eq!(rms_edge_error(&a, &b).unwrap(), expected, epsilon = 1e-15);
    let other = Mesh::new(a.vertices()[..3].to_vec(), vec![[0, 1, 2]]).unwrap();
    assert!(rms_edge_error(&a, &other).is_err());
}
