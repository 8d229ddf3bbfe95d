//! The reconstruction solve against independent references: a dense
//! pseudo-inverse on small random meshes, the residual of the normal
//! equations and a rigid motion on the MakeHuman body, and the errors.

mod common;

use lie_shapes::{Mesh, ReconstructionError, Reconstructor};
use nalgebra::{DMatrix, Matrix3, Rotation3, Vector3};
use proptest::prelude::*;

/// A jittered `columns x rows` grid of quads, two triangles each, shifted by
/// `offset` vertices (for meshes of several pieces).
fn grid(
    columns: usize,
    rows: usize,
    jitter: &[f64],
    offset: u32,
) -> (Vec<Vector3<f64>>, Vec<[u32; 3]>) {
    let at = |i: usize, j: usize| offset + (j * (columns + 1) + i) as u32;
    let vertices = (0..=rows)
        .flat_map(|j| (0..=columns).map(move |i| (i, j)))
        .enumerate()
        .map(|(k, (i, j))| {
            let wobble = jitter[k % jitter.len()];
            Vector3::new(i as f64 + 0.3 * wobble, j as f64 - 0.2 * wobble, wobble)
        })
        .collect();
    let triangles = (0..rows)
        .flat_map(|j| (0..columns).map(move |i| (i, j)))
        .flat_map(|(i, j)| {
            [
                [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
            ]
        })
        .collect();
    (vertices, triangles)
}

/// Two grids (the second moved away) and, optionally, a vertex no triangle
/// uses, all scaled by `scale`.
fn pieces(sizes: &[(usize, usize)], jitter: &[f64], loose_vertex: bool, scale: f64) -> Mesh {
    let (mut vertices, mut triangles) = (Vec::new(), Vec::new());
    for (k, &(columns, rows)) in sizes.iter().enumerate() {
        let (v, t) = grid(columns, rows, jitter, vertices.len() as u32);
        vertices.extend(v.iter().map(|p| p + Vector3::new(0.0, 0.0, 7.0 * k as f64)));
        triangles.extend(t);
    }
    if loose_vertex {
        vertices.push(Vector3::new(-3.0, 1.0, 2.0));
    }
    Mesh::new(vertices.into_iter().map(|v| v * scale).collect(), triangles).unwrap()
}

/// Scales from 1e-100 to 1e100 (the tolerances are relative to the
/// vertices' magnitude and `kappa` is scale-free, so they hold at every one).
fn scale() -> impl Strategy<Value = f64> {
    prop_oneof![Just(1.0), (-100i32..=100).prop_map(|k| 10f64.powi(k))]
}

/// The edges `(v0, v1), (v1, v2), (v2, v0)` of every triangle.
fn edges(mesh: &Mesh) -> Vec<(usize, usize)> {
    mesh.triangles()
        .iter()
        .flat_map(|&[a, b, c]| [(a, b), (b, c), (c, a)])
        .map(|(i, j)| (i as usize, j as usize))
        .collect()
}

/// The reference: with `E` the edge-vertex incidence matrix and `d` the edge
/// targets, `v = x + E^+ (d - E x)`. The minimum-norm correction `E^+ (...)`
/// is orthogonal to `E`'s null space (constants on each piece), so each piece
/// keeps its template centroid: the translation rule, without pinning.
/// Returns the vertices and `E`'s condition number (over the nonzero
/// singular values, the square root of `E^T E`'s).
fn dense_reference(mesh: &Mesh, q: &[Matrix3<f64>]) -> (Vec<Vector3<f64>>, f64) {
    let edges = edges(mesh);
    let x = mesh.vertices();
    let mut incidence = DMatrix::<f64>::zeros(edges.len(), mesh.vertex_count());
    let mut misfit = DMatrix::<f64>::zeros(edges.len(), 3);
    for (row, &(i, j)) in edges.iter().enumerate() {
        incidence[(row, i)] = -1.0;
        incidence[(row, j)] = 1.0;
        let e = x[j] - x[i];
        let d = q[row / 3] * e;
        for k in 0..3 {
            misfit[(row, k)] = d[k] - e[k];
        }
    }
    // E^+ = sum over the nonzero eigenpairs (lambda, w) of E^T E of
    // w w^T E^T / lambda (the symmetric eigensolver is backward stable).
    let normal = incidence.transpose() * &incidence;
    let eigen = normal.symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    let cutoff = largest * 1e-10;
    let projected = incidence.transpose() * misfit;
    let mut correction = DMatrix::<f64>::zeros(mesh.vertex_count(), 3);
    let mut smallest = f64::INFINITY;
    for (k, &lambda) in eigen.eigenvalues.iter().enumerate() {
        if lambda > cutoff {
            smallest = smallest.min(lambda);
            let w = eigen.eigenvectors.column(k);
            correction += w * (w.transpose() * &projected) / lambda;
        }
    }
    let vertices = (0..mesh.vertex_count())
        .map(|v| x[v] + Vector3::new(correction[(v, 0)], correction[(v, 1)], correction[(v, 2)]))
        .collect();
    (vertices, (largest / smallest).sqrt())
}

fn largest_difference(a: &[Vector3<f64>], b: &[Vector3<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p - q).amax())
        .fold(0.0, f64::max)
}

fn largest_entry(a: &[Vector3<f64>]) -> f64 {
    a.iter().map(|p| p.amax()).fold(0.0, f64::max)
}

fn matrix(entries: &[f64]) -> Matrix3<f64> {
    Matrix3::from_iterator(entries.iter().copied())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On meshes of one or two pieces, with and without a loose vertex, and
    /// random (non-rigid, even reflecting) `Q_t`. Both the normal equations
    /// (Cholesky) and the SVD are accurate to `O(u kappa^2)` relative to the
    /// vertices' magnitude (`kappa = cond(E)`: the normal matrix `E^T E` has
    /// condition `kappa^2`); the constant `4 n` bounds the first-order error
    /// terms' dimension dependence for these `n <= 50` vertices.
    #[test]
    fn the_solve_matches_a_dense_pseudo_inverse(
        first in (1usize..5, 1usize..4),
        second in proptest::option::of((1usize..3, 1usize..3)),
        loose_vertex in any::<bool>(),
        jitter in proptest::collection::vec(-0.4f64..0.4, 1..7),
        entries in proptest::collection::vec(-2.0f64..2.0, 9..=90),
        scale in scale(),
    ) {
        let sizes: Vec<(usize, usize)> = std::iter::once(first).chain(second).collect();
        let mesh = pieces(&sizes, &jitter, loose_vertex, scale);
        let q: Vec<Matrix3<f64>> = (0..mesh.triangle_count())
            .map(|t| {
                let start = (9 * t) % (entries.len() - 8);
                matrix(&entries[start..start + 9])
            })
            .collect();
        let solved = Reconstructor::new(&mesh).unwrap().reconstruct(&q).unwrap();
        let (reference, kappa) = dense_reference(&mesh, &q);
        let n = mesh.vertex_count() as f64;
        let scale = largest_entry(&reference).max(largest_entry(mesh.vertices()));
        let tolerance = 4.0 * n * f64::EPSILON * kappa * kappa * scale;
        let difference = largest_difference(solved.vertices(), &reference);
        prop_assert!(difference <= tolerance, "difference {difference:e} > {tolerance:e} (kappa {kappa:e})");
    }

    /// A rigid motion `R` of every triangle rebuilds each piece turned by `R`
    /// about its own template centroid (the translation rule). The edge
    /// targets `R e` are met exactly, so the error is rounding alone:
    /// `O(u kappa^2)` as above.
    #[test]
    fn a_rigid_motion_turns_each_piece_about_its_centroid(
        first in (1usize..6, 1usize..5),
        second in proptest::option::of((1usize..3, 1usize..3)),
        jitter in proptest::collection::vec(-0.4f64..0.4, 1..7),
        angles in (-3.1f64..3.1, -1.5f64..1.5, -3.1f64..3.1),
        scale in scale(),
    ) {
        let sizes: Vec<(usize, usize)> = std::iter::once(first).chain(second).collect();
        let mesh = pieces(&sizes, &jitter, false, scale);
        let rotation = Rotation3::from_euler_angles(angles.0, angles.1, angles.2);
        let solved = Reconstructor::new(&mesh)
            .unwrap()
            .reconstruct(&vec![*rotation.matrix(); mesh.triangle_count()])
            .unwrap();
        let (_, kappa) = dense_reference(&mesh, &vec![Matrix3::identity(); mesh.triangle_count()]);
        let per_piece: Vec<usize> = sizes.iter().map(|&(c, r)| (c + 1) * (r + 1)).collect();
        let mut expected = Vec::new();
        for (k, &count) in per_piece.iter().enumerate() {
            let start: usize = per_piece[..k].iter().sum();
            let piece = &mesh.vertices()[start..start + count];
            let centroid = piece.iter().sum::<Vector3<f64>>() / count as f64;
            expected.extend(piece.iter().map(|x| centroid + rotation * (x - centroid)));
        }
        let n = mesh.vertex_count() as f64;
        let tolerance = 4.0 * n * f64::EPSILON * kappa * kappa * largest_entry(mesh.vertices());
        let difference = largest_difference(solved.vertices(), &expected);
        prop_assert!(difference <= tolerance, "difference {difference:e} > {tolerance:e}");
    }

    /// The first triangle with a NaN or infinite entry is named, whichever
    /// entry it is (an infinite entry times a zero template coordinate is
    /// NaN, not a finite value).
    #[test]
    fn a_non_finite_matrix_names_its_triangle(
        bad in 0usize..18,
        later in 0usize..18,
        entry in 0usize..9,
        value in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
    ) {
        let mesh = pieces(&[(3, 3)], &[0.0], false, 1.0);
        let solver = Reconstructor::new(&mesh).unwrap();
        let mut q = vec![Matrix3::identity(); mesh.triangle_count()];
        q[bad][entry] = value;
        q[later.max(bad)][(entry + 4) % 9] = value;
        prop_assert_eq!(
            solver.reconstruct(&q).unwrap_err(),
            ReconstructionError::NonFinite { triangle: bad }
        );
        let mut targets = vec![[Vector3::x(), Vector3::y(), -Vector3::x() - Vector3::y()]; mesh.triangle_count()];
        targets[bad][entry / 3][entry % 3] = value;
        prop_assert_eq!(
            solver.reconstruct_from_edges(&targets).unwrap_err(),
            ReconstructionError::NonFinite { triangle: bad }
        );
    }
}

#[test]
fn a_single_triangle_takes_its_target_edges_about_its_centroid() {
    let mesh = Mesh::new(
        vec![Vector3::zeros(), Vector3::x(), Vector3::new(0.2, 0.9, 0.1)],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let q = matrix(&[1.5, -0.3, 0.2, 0.4, 0.8, -0.1, 0.0, 0.6, 1.2]);
    let solved = Reconstructor::new(&mesh)
        .unwrap()
        .reconstruct(&[q])
        .unwrap();
    // One triangle meets its edges exactly: v_i = c + Q (x_i - c).
    let c = mesh.centroid();
    let expected: Vec<Vector3<f64>> = mesh.vertices().iter().map(|x| c + q * (x - c)).collect();
    // Pinned Laplacian of one triangle: [[2, -1], [-1, 2]], condition 3; a
    // few roundings of values of size ~2.
    assert!(largest_difference(solved.vertices(), &expected) < 16.0 * f64::EPSILON * 2.0);
}

#[test]
fn wrong_counts_are_size_mismatches() {
    let mesh = pieces(&[(2, 1)], &[0.1], false, 1.0);
    let solver = Reconstructor::new(&mesh).unwrap();
    assert!(matches!(
        solver.reconstruct(&[Matrix3::identity(); 3]),
        Err(ReconstructionError::SizeMismatch {
            expected: 4,
            found: 3,
            ..
        })
    ));
    assert!(matches!(
        solver.reconstruct_from_edges(&[[Vector3::x(); 3]; 5]),
        Err(ReconstructionError::SizeMismatch {
            expected: 4,
            found: 5,
            ..
        })
    ));
}

/// The MakeHuman body: the residual `L v - b` of the full (unpinned) edge
/// Laplacian, assembled here from the edges, vanishes at every vertex (the
/// pinned rows too: each piece's rows of `L v - b` sum to zero). A backward
/// stable Cholesky solve (Higham, *Accuracy and Stability*, Thm 10.4) leaves
/// `|r| <= gamma_(3c+1) (|L||v| + |b|)` row by row up to the factor's growth;
/// with `c <= n` and the growth of this diagonally dominant matrix at most
/// its largest degree, `n * u * maxdeg * (|L||v| + |b|)` bounds it.
#[test]
fn the_makehuman_body_solve_satisfies_the_normal_equations() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let target = common::warped(&body);
    let q = lie_shapes::sumner_popovic_gradients(&body, &target).unwrap();
    let solved = Reconstructor::new(&body).unwrap().reconstruct(&q).unwrap();
    let (x, v) = (body.vertices(), solved.vertices());
    let n = body.vertex_count();
    let mut residual = vec![Vector3::zeros(); n];
    let mut magnitude = vec![0.0; n];
    let mut degree = vec![0usize; n];
    for (row, (i, j)) in edges(&body).into_iter().enumerate() {
        let d = q[row / 3] * (x[j] - x[i]);
        // d/dv of |v_j - v_i - d|^2 / 2: +(v_j - v_i - d) at j, minus at i.
        let misfit = v[j] - v[i] - d;
        residual[j] += misfit;
        residual[i] -= misfit;
        let size = v[j].amax() + v[i].amax() + d.amax();
        magnitude[j] += size;
        magnitude[i] += size;
        degree[i] += 1;
        degree[j] += 1;
    }
    let growth = *degree.iter().max().unwrap() as f64;
    for (vertex, (r, m)) in residual.iter().zip(&magnitude).enumerate() {
        let bound = n as f64 * f64::EPSILON * growth * m;
        assert!(
            r.amax() <= bound,
            "vertex {vertex}: residual {:e} > {bound:e}",
            r.amax()
        );
    }
    // Far below the bound in practice: the solve is as accurate as faer's.
    let worst = residual
        .iter()
        .zip(&magnitude)
        .map(|(r, m)| r.amax() / m)
        .fold(0.0, f64::max);
    eprintln!("largest relative residual {worst:e}");
}

/// A rigid motion of the body's matrices rebuilds the body turned about its
/// centroid; the targets are met exactly, so only rounding is left: the
/// backward error above times the pinned Laplacian's condition number, which
/// for a surface mesh grows like `n` (largest eigenvalue at most twice the
/// largest degree, smallest ~ 1/n), so `16 n u` relative to the body's size
/// (seen: about 1/20 of it).
#[test]
fn the_makehuman_body_turns_rigidly() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let rotation = Rotation3::from_euler_angles(0.4, -1.1, 2.5);
    let solved = Reconstructor::new(&body)
        .unwrap()
        .reconstruct(&vec![*rotation.matrix(); body.triangle_count()])
        .unwrap();
    let c = body.centroid();
    let expected: Vec<Vector3<f64>> = body
        .vertices()
        .iter()
        .map(|x| c + rotation * (x - c))
        .collect();
    let difference = largest_difference(solved.vertices(), &expected);
    eprintln!(
        "largest vertex difference {difference:e} (size {:e})",
        body.size()
    );
    assert!(difference <= body.vertex_count() as f64 * f64::EPSILON * 16.0 * body.size());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Meshes solved four side by side are each the single solve, bit for
    /// bit (every column gets the same operations in the same order), in
    /// whole and partial groups; a mesh with a non-finite matrix or the
    /// wrong matrix count gets its own error and leaves the others alone.
    #[test]
    fn meshes_solved_side_by_side_are_the_single_solves(
        count in 1usize..11,
        entries in proptest::collection::vec(-2.0f64..2.0, 9..=90),
        bad in proptest::option::of(0usize..11),
        short in proptest::option::of(0usize..11),
    ) {
        let mesh = pieces(&[(3, 2), (1, 1)], &[0.1, -0.2, 0.3], true, 1.0);
        let solver = Reconstructor::new(&mesh).unwrap();
        let sets: Vec<Vec<Matrix3<f64>>> = (0..count)
            .map(|m| {
                let mut q: Vec<Matrix3<f64>> = (0..mesh.triangle_count())
                    .map(|t| {
                        let start = (9 * t + 5 * m) % (entries.len() - 8);
                        matrix(&entries[start..start + 9])
                    })
                    .collect();
                if bad == Some(m) {
                    let t = m % q.len();
                    q[t][(1, 2)] = f64::NAN;
                }
                if short == Some(m) {
                    q.pop();
                }
                q
            })
            .collect();
        let lists: Vec<&[Matrix3<f64>]> = sets.iter().map(|q| &q[..]).collect();
        let together = solver.reconstruct_many(&lists);
        prop_assert_eq!(together.len(), count);
        for (m, (got, q)) in together.iter().zip(&sets).enumerate() {
            prop_assert_eq!(got, &solver.reconstruct(q), "mesh {}", m);
        }
    }
}

/// A Euclidean model's meshes come from the mean's mesh and the
/// directions' vertex fields (one product, no solve per mesh); they match
/// the solve of each synthesized list's matrices. Both are solves of the
/// same system, each accurate to `4 n u kappa^2` of the size of what it
/// solves (as above): the generic mesh, and the mean's mesh plus the
/// coefficient-weighted direction fields, so the two differ by at most that
/// bound over the sum of those sizes.
#[test]
fn a_euclidean_models_meshes_are_the_solves_of_its_matrices() {
    use lie_shapes::Encoding;
    use lie_stats::ComponentCount;
    let template = pieces(&[(4, 3)], &[0.2, -0.1, 0.3, 0.0], false, 1.0);
    let meshes: Vec<Mesh> = (0..9)
        .map(|k| {
            let a = k as f64 / 9.0;
            let r = Rotation3::from_euler_angles(0.4 * a, -0.3 * a, 0.2);
            let vertices = template
                .vertices()
                .iter()
                .map(|p| {
                    r * Vector3::new(p.x * (1.0 + a), p.y + 0.2 * a * p.x * p.x, p.z - a * p.y)
                })
                .collect();
            template.with_vertices(vertices).unwrap()
        })
        .collect();
    let (_, kappa) = dense_reference(
        &template,
        &vec![Matrix3::identity(); template.triangle_count()],
    );
    let n = template.vertex_count() as f64;
    let unit = 4.0 * n * f64::EPSILON * kappa * kappa;
    for encoding in [Encoding::SumnerPopovic, Encoding::LieMatrices] {
        let model = common::fit_meshes(&template, &meshes, encoding, ComponentCount::All).unwrap();
        let k = model.component_count();
        let lists: Vec<Vec<f64>> = (0..6)
            .map(|i| (0..k).map(|j| ((i * 7 + j * 3) % 5) as f64 - 2.0).collect())
            .collect();
        let slices: Vec<&[f64]> = lists.iter().map(|c| &c[..]).collect();
        let linear = model
            .batch()
            .synthesize(
                &slices,
                lie_shapes::MeshSynthesis::WithMatrices(&|_, _, mesh| {
                    Ok::<_, lie_shapes::ModelError>(mesh)
                }),
            )
            .unwrap();
        let solve = |c: &[f64]| {
            model
                .reconstructor()
                .reconstruct(&model.matrices(c).unwrap())
                .unwrap()
        };
        let mean = solve(&[]);
        let field_sizes: Vec<f64> = (0..k)
            .map(|j| {
                let mut unit_list = vec![0.0; k];
                unit_list[j] = 1.0;
                let direction = solve(&unit_list);
                largest_difference(direction.vertices(), mean.vertices())
            })
            .collect();
        for (c, mesh) in lists.iter().zip(&linear) {
            let generic = solve(c);
            let size = largest_entry(generic.vertices())
                + largest_entry(mean.vertices())
                + c.iter()
                    .zip(&field_sizes)
                    .map(|(a, s)| a.abs() * s)
                    .sum::<f64>();
            let difference = largest_difference(mesh.vertices(), generic.vertices());
            assert!(
                difference <= unit * size,
                "{encoding:?}: difference {difference:e} > {:e}",
                unit * size
            );
        }
    }
}
