//! Least-squares mesh reconstruction from per-triangle deformations
//! (Section 3.1 of the paper).

use crate::sparse::SpdFactor;
use crate::{Mesh, ReconstructionError};
use nalgebra::{Matrix3, Vector3};

/// Meshes [`Reconstructor::reconstruct_many`] solves at once.
pub(crate) const SIDE_BY_SIDE: usize = 4;

/// Finds vertex positions whose edges best match deformed template edges,
/// with the sparse normal matrix factored once per template.
///
/// For per-triangle matrices `Q_t` it minimizes, over the vertices `v`,
/// `sum_t sum_(i, j) |(v_j - v_i) - Q_t (x_j - x_i)|^2` over the three
/// edges `(i, j)` of each triangle `t` (`x` the template). The normal matrix
/// is the mesh's edge Laplacian: it depends on the topology alone, so it is
/// factored here once (faer's sparse Cholesky, with its fill-reducing
/// ordering) and reused for every mesh and all three coordinates. A solve
/// runs on the calling thread, whatever faer's global parallelism setting.
///
/// **Translation rule.** Edges fix a mesh up to a translation of each
/// connected component. The solver pins one vertex per component, then
/// moves every component so that its centroid is the template component's
/// centroid (so a one-piece mesh is centred where the template is);
/// [`Reconstructor::reconstruct_at`] moves the result's centroid to a
/// given point instead, keeping components' offsets.
///
/// # Example
///
/// ```
/// use approx::assert_relative_eq;
/// use lie_shapes::{Mesh, Reconstructor};
/// use nalgebra::{Matrix3, Vector3};
///
/// let template = Mesh::new(
///     vec![Vector3::zeros(), Vector3::x(), Vector3::y(), Vector3::z()],
///     vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
/// )?;
/// let solver = Reconstructor::new(&template)?;
/// let doubled = solver.reconstruct(&vec![Matrix3::identity() * 2.0; 4])?;
/// let c = template.centroid();
/// for (v, x) in doubled.vertices().iter().zip(template.vertices()) {
///     assert_relative_eq!(v - c, (x - c) * 2.0, epsilon = 1e-12);
/// }
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Reconstructor {
    template: Mesh,
    /// Each vertex's row in the factor's permuted system; pinned vertices
    /// share the extra row `factor.size()`, whose value is dropped.
    slot: Vec<u32>,
    /// The slots of each triangle's corners.
    corner_slots: Vec<[u32; 3]>,
    /// Each triangle's template vectors `2 x_a - x_b - x_c` and
    /// `2 x_b - x_c - x_a` (corners `a, b, c`): see [`Reconstructor::solve`].
    corner_weights: Vec<[Vector3<f64>; 2]>,
    /// Each vertex's connected component.
    component: Vec<usize>,
    /// The template centroid of each component.
    template_centroids: Vec<Vector3<f64>>,
    factor: SpdFactor,
}

impl Reconstructor {
    /// Sets up and factors the normal matrix of a template's topology.
    ///
    /// # Errors
    /// [`ReconstructionError::Factorization`] if the factorization fails
    /// (it cannot for a valid mesh: the pinned Laplacian is positive definite).
    pub fn new(template: &Mesh) -> Result<Self, ReconstructionError> {
        let n = template.vertex_count();
        let component = components(template);
        let component_count = component.iter().max().map_or(0, |&c| c + 1);
        // Pin the first vertex of each component; vertices used by no
        // triangle form components of their own and are pinned too.
        let mut pinned = vec![false; component_count];
        let mut reduced = vec![None; n];
        let mut size = 0;
        for v in 0..n {
            if pinned[component[v]] {
                reduced[v] = Some(size);
                size += 1;
            } else {
                pinned[component[v]] = true;
            }
        }
        let mut lower = Vec::with_capacity(template.triangle_count() * 9);
        for &triangle in template.triangles() {
            for (i, j) in triangle_edges(triangle) {
                for (a, b, value) in [(i, i, 1.0), (j, j, 1.0), (i, j, -1.0)] {
                    if let (Some(ra), Some(rb)) = (reduced[a], reduced[b]) {
                        lower.push((ra.max(rb), ra.min(rb), value));
                    }
                }
            }
        }
        let factor = SpdFactor::new(size, &lower)?;
        let mut sums = vec![(Vector3::zeros(), 0usize); component_count];
        for (v, x) in template.vertices().iter().enumerate() {
            sums[component[v]].0 += x;
            sums[component[v]].1 += 1;
        }
        let template_centroids = sums.iter().map(|(s, k)| s / *k as f64).collect();
        let slot: Vec<u32> = reduced
            .iter()
            .map(|r| r.map_or(factor.size(), |r| factor.position(r)) as u32)
            .collect();
        let corner_slots = template
            .triangles()
            .iter()
            .map(|triangle| triangle.map(|v| slot[v as usize]))
            .collect();
        let corner_weights = (0..template.triangle_count())
            .map(|t| {
                let [a, b, c] = template.triangle_vertices(t);
                [a * 2.0 - b - c, b * 2.0 - c - a]
            })
            .collect();
        Ok(Reconstructor {
            template: template.clone(),
            slot,
            corner_slots,
            corner_weights,
            component,
            template_centroids,
            factor,
        })
    }

    /// The template mesh.
    ///
    /// # Example
    ///
    /// ```
    /// # use lie_shapes::{Mesh, Reconstructor};
    /// # let mesh = Mesh::new(vec![nalgebra::Vector3::zeros(), nalgebra::Vector3::x(), nalgebra::Vector3::y()], vec![[0, 1, 2]]).unwrap();
    /// assert_eq!(Reconstructor::new(&mesh).unwrap().template(), &mesh);
    /// ```
    pub fn template(&self) -> &Mesh {
        &self.template
    }

    /// The least-squares mesh for per-triangle matrices `Q_t`, placed by the
    /// translation rule (each component's centroid at the template's).
    ///
    /// # Errors
    /// [`ReconstructionError::SizeMismatch`] unless there is one matrix per
    /// triangle, [`ReconstructionError::NonFinite`] naming a triangle whose
    /// matrix is not finite.
    pub fn reconstruct(&self, deformations: &[Matrix3<f64>]) -> Result<Mesh, ReconstructionError> {
        let vertices = self.solve(deformations)?;
        self.finish(vertices, None)
    }

    /// [`Reconstructor::reconstruct`] of many meshes' matrices, each mesh's
    /// own result: four meshes are solved at once, their
    /// coordinates side by side, so that the factor is read once for all of
    /// them (the solve is bound by reading it). Each mesh's vertices are
    /// those [`Reconstructor::reconstruct`] gives, bit for bit.
    ///
    /// # Errors
    /// Per mesh, as [`Reconstructor::reconstruct`].
    ///
    /// # Example
    ///
    /// ```
    /// use lie_shapes::{Mesh, Reconstructor};
    /// use nalgebra::{Matrix3, Vector3};
    /// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// let solver = Reconstructor::new(&mesh)?;
    /// let (one, two, bad) = ([Matrix3::identity()], [Matrix3::identity() * 2.0], [Matrix3::from_element(f64::NAN)]);
    /// let meshes = solver.reconstruct_many(&[&one, &two, &bad]);
    /// assert_eq!(meshes[1].as_ref().unwrap(), &solver.reconstruct(&two)?);
    /// assert!(meshes[2].is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn reconstruct_many(
        &self,
        deformations: &[&[Matrix3<f64>]],
    ) -> Vec<Result<Mesh, ReconstructionError>> {
        let mut meshes = Vec::with_capacity(deformations.len());
        let mut x = vec![[0.0; 3 * SIDE_BY_SIDE]; self.factor.size() + 1];
        for group in deformations.chunks(SIDE_BY_SIDE) {
            x.iter_mut().for_each(|row| *row = [0.0; 3 * SIDE_BY_SIDE]);
            let added: Vec<Result<(), ReconstructionError>> = group
                .iter()
                .enumerate()
                .map(|(m, q)| {
                    self.check_deformations(q)?;
                    // A failed mesh's columns are solved and dropped: the
                    // columns do not mix.
                    self.add_right_hand_side(&mut x, 3 * m, |t| self.corners(q, t))
                })
                .collect();
            self.factor.solve_permuted(&mut x);
            for (m, result) in added.into_iter().enumerate() {
                meshes.push(result.and_then(|()| self.finish(self.vertices_of(&x, 3 * m), None)));
            }
        }
        meshes
    }

    /// The linear part `L` of the reconstruction, which is affine in the
    /// matrices: [`Reconstructor::reconstruct`]`(Q)` is `L Q` plus the
    /// template components' centroids, where `L Q` is the least-squares
    /// solution moved so that each component's centroid is at the origin
    /// (for a model linear in its coefficients, the reconstruction of every
    /// synthesis from those of the mean and the directions).
    ///
    /// # Errors
    /// As [`Reconstructor::reconstruct`].
    pub(crate) fn linear_part(
        &self,
        deformations: &[Matrix3<f64>],
    ) -> Result<Vec<Vector3<f64>>, ReconstructionError> {
        let mut vertices = self.solve(deformations)?;
        let shifts = self.shifts_to(&vertices, |_| Vector3::zeros());
        for (v, p) in vertices.iter_mut().enumerate() {
            *p += shifts[self.component[v]];
        }
        Ok(vertices)
    }

    /// As [`Reconstructor::reconstruct`], then translated so that the mesh's
    /// centroid is `centroid`.
    ///
    /// # Errors
    /// As [`Reconstructor::reconstruct`].
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_shapes::{Mesh, Reconstructor};
    /// use nalgebra::{Matrix3, Vector3};
    /// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// let at = Reconstructor::new(&mesh)?.reconstruct_at(&[Matrix3::identity()], Vector3::new(5.0, 0.0, 0.0))?;
    /// assert_relative_eq!(at.centroid(), Vector3::new(5.0, 0.0, 0.0), epsilon = 1e-14);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn reconstruct_at(
        &self,
        deformations: &[Matrix3<f64>],
        centroid: Vector3<f64>,
    ) -> Result<Mesh, ReconstructionError> {
        let vertices = self.solve(deformations)?;
        self.finish(vertices, Some(centroid))
    }

    /// The least-squares mesh whose triangle-edge targets are given directly:
    /// `targets[t]` holds the wanted vectors of triangle `t`'s edges
    /// `(v1 - v0, v2 - v1, v0 - v2)`.
    ///
    /// # Errors
    /// As [`Reconstructor::reconstruct`].
    ///
    /// # Example
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use lie_shapes::{Mesh, Reconstructor};
    /// use nalgebra::Vector3;
    /// let mesh = Mesh::new(vec![Vector3::zeros(), Vector3::x(), Vector3::y()], vec![[0, 1, 2]])?;
    /// let edges = [[Vector3::x() * 2.0, Vector3::new(-2.0, 1.0, 0.0), -Vector3::y()]];
    /// let out = Reconstructor::new(&mesh)?.reconstruct_from_edges(&edges)?;
    /// assert_relative_eq!(out.vertices()[1] - out.vertices()[0], Vector3::x() * 2.0, epsilon = 1e-14);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn reconstruct_from_edges(
        &self,
        targets: &[[Vector3<f64>; 3]],
    ) -> Result<Mesh, ReconstructionError> {
        let vertices = self.solve_edges(targets)?;
        self.finish(vertices, None)
    }

    /// Solves with edge targets `Q_t` times the template's edges.
    ///
    /// The right-hand side at a vertex sums `+d` over the edges ending there
    /// and `-d` over those starting there, so triangle `(a, b, c)` with edge
    /// targets `d_k = Q e_k` (`e_0 = x_b - x_a`, `e_1 = x_c - x_b`,
    /// `e_2 = x_a - x_c`) adds `Q (e_2 - e_0) = Q (2 x_a - x_b - x_c)` at
    /// `a`, `Q (2 x_b - x_c - x_a)` at `b` and minus their sum at `c`.
    fn solve(
        &self,
        deformations: &[Matrix3<f64>],
    ) -> Result<Vec<Vector3<f64>>, ReconstructionError> {
        self.check_deformations(deformations)?;
        self.solve_with(|t| self.corners(deformations, t))
    }

    /// That there is one matrix per triangle.
    fn check_deformations(&self, deformations: &[Matrix3<f64>]) -> Result<(), ReconstructionError> {
        check_count(
            "deformation matrices (one per triangle)",
            self.template.triangle_count(),
            deformations.len(),
        )
    }

    /// What triangle `t`'s matrix adds at its corners `a, b, c`: `Q_t` times
    /// `2 x_a - x_b - x_c`, `2 x_b - x_c - x_a`, and minus their sum.
    fn corners(&self, deformations: &[Matrix3<f64>], t: usize) -> [Vector3<f64>; 3] {
        let [wa, wb] = &self.corner_weights[t];
        let (at_a, at_b) = (deformations[t] * wa, deformations[t] * wb);
        [at_a, at_b, -(at_a + at_b)]
    }

    fn solve_edges(
        &self,
        targets: &[[Vector3<f64>; 3]],
    ) -> Result<Vec<Vector3<f64>>, ReconstructionError> {
        check_count(
            "edge targets (one triple per triangle)",
            self.template.triangle_count(),
            targets.len(),
        )?;
        self.solve_with(|t| {
            let [d0, d1, d2] = &targets[t];
            [d2 - d0, d0 - d1, d1 - d2]
        })
    }

    /// Solves the normal equations whose right-hand side gets `corners(t)`
    /// at the corners of each triangle `t`; the vertices, pinned ones at 0.
    fn solve_with(
        &self,
        corners: impl Fn(usize) -> [Vector3<f64>; 3],
    ) -> Result<Vec<Vector3<f64>>, ReconstructionError> {
        let mut x = vec![[0.0; 3]; self.factor.size() + 1];
        self.add_right_hand_side(&mut x, 0, corners)?;
        self.factor.solve_permuted(&mut x);
        Ok(self.vertices_of(&x, 0))
    }

    /// Adds the right-hand side whose triangle `t` gets `corners(t)` at its
    /// corners into coordinates `first..first + 3` of `x`.
    ///
    /// A non-finite `Q_t` or target makes a contribution non-finite
    /// (`inf * 0` and `inf - inf` are NaN), so checking the contributions
    /// names the first bad triangle.
    fn add_right_hand_side<const W: usize>(
        &self,
        x: &mut [[f64; W]],
        first: usize,
        corners: impl Fn(usize) -> [Vector3<f64>; 3],
    ) -> Result<(), ReconstructionError> {
        for (t, slots) in self.corner_slots.iter().enumerate() {
            let contributions = corners(t);
            // One test of the sum in the common case; a finite overflow of
            // the sum alone is no error.
            let sum: f64 = contributions.iter().map(|c| c.x + c.y + c.z).sum();
            if !sum.is_finite() && !contributions.iter().flatten().all(|c| c.is_finite()) {
                return Err(ReconstructionError::NonFinite { triangle: t });
            }
            for (&s, c) in slots.iter().zip(&contributions) {
                let xs = &mut x[s as usize];
                for k in 0..3 {
                    xs[first + k] += c[k];
                }
            }
        }
        Ok(())
    }

    /// The vertices in coordinates `first..first + 3` of a solved `x`
    /// (pinned ones at 0).
    fn vertices_of<const W: usize>(&self, x: &[[f64; W]], first: usize) -> Vec<Vector3<f64>> {
        let pinned = self.factor.size();
        self.slot
            .iter()
            .map(|&s| match s as usize {
                s if s == pinned => Vector3::zeros(),
                s => Vector3::new(x[s][first], x[s][first + 1], x[s][first + 2]),
            })
            .collect()
    }

    /// Per component, the shift that moves its centroid to `target(c)`.
    fn shifts_to(
        &self,
        vertices: &[Vector3<f64>],
        target: impl Fn(usize) -> Vector3<f64>,
    ) -> Vec<Vector3<f64>> {
        let mut sums = vec![(Vector3::zeros(), 0usize); self.template_centroids.len()];
        for (v, p) in vertices.iter().enumerate() {
            sums[self.component[v]].0 += p;
            sums[self.component[v]].1 += 1;
        }
        sums.iter()
            .enumerate()
            .map(|(c, (s, k))| target(c) - s / *k as f64)
            .collect()
    }

    /// Applies the translation rule and builds the mesh.
    fn finish(
        &self,
        mut vertices: Vec<Vector3<f64>>,
        centroid: Option<Vector3<f64>>,
    ) -> Result<Mesh, ReconstructionError> {
        let shifts = self.shifts_to(&vertices, |c| self.template_centroids[c]);
        for (v, p) in vertices.iter_mut().enumerate() {
            *p += shifts[self.component[v]];
        }
        if let Some(centroid) = centroid {
            let mean = vertices.iter().sum::<Vector3<f64>>() / vertices.len() as f64;
            vertices.iter_mut().for_each(|p| *p += centroid - mean);
        }
        self.template
            .with_vertices(vertices)
            .map_err(|_| ReconstructionError::NonFinite { triangle: 0 })
    }
}

/// The directed edges `(v0, v1), (v1, v2), (v2, v0)` of a triangle.
fn triangle_edges([a, b, c]: [u32; 3]) -> [(usize, usize); 3] {
    [
        (a as usize, b as usize),
        (b as usize, c as usize),
        (c as usize, a as usize),
    ]
}

fn check_count(
    what: &'static str,
    expected: usize,
    found: usize,
) -> Result<(), ReconstructionError> {
    if expected == found {
        Ok(())
    } else {
        Err(ReconstructionError::SizeMismatch {
            what,
            expected,
            found,
        })
    }
}

/// The connected component of each vertex (union-find over triangle edges).
fn components(mesh: &Mesh) -> Vec<usize> {
    let n = mesh.vertex_count();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut v: usize) -> usize {
        while parent[v] != v {
            parent[v] = parent[parent[v]];
            v = parent[v];
        }
        v
    }
    for &[a, b, c] in mesh.triangles() {
        for (i, j) in [(a, b), (b, c)] {
            let (ri, rj) = (root(&mut parent, i as usize), root(&mut parent, j as usize));
            if ri != rj {
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut next = 0;
    (0..n)
        .map(|v| {
            let r = root(&mut parent, v);
            if label[r] == usize::MAX {
                label[r] = next;
                next += 1;
            }
            label[r]
        })
        .collect()
}
