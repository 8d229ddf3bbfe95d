//! What the bindings need of each group beyond [`LieGroup`]: its name, its
//! elements as a flat row of numbers (the batch storage and pickle format),
//! and its element from a matrix, checked.

use crate::arrays::Float;
use lie_groups::{FixedLieGroup, GA, GS, GT, LieError, SE2, SE3, SE23, SO2, SO3, Sim3};
use nalgebra::{Matrix3, Vector2, Vector3};

/// A group as the bindings see it. Elements are stored as
/// [`Group::PARAMETERS`] numbers each (documented per group in
/// `docs/python.md`), so that a batch is one flat array.
pub(crate) trait Group:
    FixedLieGroup<Scalar: Float, Point: PointIo<Self::Scalar>>
    + lie_groups::LieGroupExt
    + lie_groups::Factored
    + Copy
{
    /// The Python class name.
    const NAME: &'static str;
    /// How many numbers store one element.
    const PARAMETERS: usize;
    /// Whether those numbers are the element's matrix, row-major (then
    /// `matrix()` is a copy of them).
    const PARAMETERS_ARE_MATRIX: bool = false;
    /// The element stored as `p`, unchecked (the caller validates).
    fn from_parameters(p: &[Self::Scalar]) -> Self;
    /// Writes the element's numbers into `out` (`PARAMETERS` of them).
    fn write_parameters(&self, out: &mut [Self::Scalar]);
    /// The element whose matrix is `m` (row-major, `MATRIX_SIZE` squared
    /// numbers), checked: its structure (zeros and ones where the group has
    /// them, within `ORTHONORMAL_TOLERANCE`), rotations as `SO3::from_matrix`
    /// checks them (and projects them onto the nearest rotation).
    ///
    /// # Errors
    /// What is wrong with the matrix.
    fn from_matrix(m: &[Self::Scalar]) -> Result<Self, String>;
    /// The element with its rotation (if any) projected onto the nearest
    /// rotation: what an element rounded from another scalar type needs to
    /// be valid in this one.
    fn projected(&self) -> Self {
        *self
    }
}

/// Points read from and written to rows of numbers.
pub(crate) trait PointIo<T>: Sized {
    /// The number of coordinates.
    const DIM: usize;
    /// The point with these coordinates.
    fn read(p: &[T]) -> Self;
    /// Writes the coordinates.
    fn write(&self, out: &mut [T]);
}

impl<T: Float> PointIo<T> for T {
    const DIM: usize = 1;
    fn read(p: &[T]) -> Self {
        p[0]
    }
    fn write(&self, out: &mut [T]) {
        out[0] = *self;
    }
}

impl<T: Float> PointIo<T> for Vector2<T> {
    const DIM: usize = 2;
    fn read(p: &[T]) -> Self {
        Vector2::new(p[0], p[1])
    }
    fn write(&self, out: &mut [T]) {
        out.copy_from_slice(self.as_slice());
    }
}

impl<T: Float> PointIo<T> for Vector3<T> {
    const DIM: usize = 3;
    fn read(p: &[T]) -> Self {
        Vector3::new(p[0], p[1], p[2])
    }
    fn write(&self, out: &mut [T]) {
        out.copy_from_slice(self.as_slice());
    }
}

/// G_T's points: `((x, y, z), (a, b), s)`, six coordinates.
impl<T: Float> PointIo<T> for ((Vector3<T>, Vector2<T>), T) {
    const DIM: usize = 6;
    fn read(p: &[T]) -> Self {
        (
            (Vector3::new(p[0], p[1], p[2]), Vector2::new(p[3], p[4])),
            p[5],
        )
    }
    fn write(&self, out: &mut [T]) {
        out[..3].copy_from_slice(self.0.0.as_slice());
        out[3..5].copy_from_slice(self.0.1.as_slice());
        out[5] = self.1;
    }
}

fn rotation_from_rows<T: Float>(p: &[T]) -> SO3<T> {
    SO3::from_matrix_unchecked(Matrix3::from_row_slice(&p[..9]))
}

fn write_rotation<T: Float>(r: &SO3<T>, out: &mut [T]) {
    let m = r.as_matrix();
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = m[(i, j)];
        }
    }
}

/// The checked rotation in the top-left 3x3 block of the row-major `n x n`
/// matrix `m`, divided by `scale`.
fn rotation_block<T: Float>(m: &[T], n: usize, scale: T) -> Result<SO3<T>, String> {
    let block = Matrix3::from_fn(|i, j| m[n * i + j] / scale);
    SO3::from_matrix(block).map_err(|e| format!("rotation block: {e}"))
}

/// Checks that entry `(i, j)` of the row-major `n x n` matrix is `expected`
/// within the group's structural tolerance.
fn expect_entry<T: Float>(
    m: &[T],
    n: usize,
    i: usize,
    j: usize,
    expected: f64,
) -> Result<(), String> {
    let value = m[n * i + j];
    let within = (value - T::constant(expected)).abs() <= T::ORTHONORMAL_TOLERANCE; // false for NaN
    if within {
        Ok(())
    } else {
        Err(format!(
            "entry ({i}, {j}) must be {expected} (within {:e}), found {value}",
            T::ORTHONORMAL_TOLERANCE.as_f64()
        ))
    }
}

/// Checks the rows `from..n` of an affine-like matrix: `e_i` (one on the
/// diagonal, zeros elsewhere).
fn expect_identity_rows<T: Float>(m: &[T], n: usize, from: usize) -> Result<(), String> {
    for i in from..n {
        for j in 0..n {
            expect_entry(m, n, i, j, if i == j { 1.0 } else { 0.0 })?;
        }
    }
    Ok(())
}

fn finite<T: Float>(m: &[T]) -> Result<(), String> {
    match m.iter().position(|v| !v.is_finite()) {
        Some(k) => Err(format!(
            "entry {k} (row-major) is not finite (found {})",
            m[k]
        )),
        None => Ok(()),
    }
}

fn lie(e: LieError) -> String {
    e.to_string()
}

impl<T: Float> Group for SO3<T> {
    const NAME: &'static str = "SO3";
    const PARAMETERS: usize = 9;
    const PARAMETERS_ARE_MATRIX: bool = true;
    fn from_parameters(p: &[T]) -> Self {
        rotation_from_rows(p)
    }
    fn write_parameters(&self, out: &mut [T]) {
        write_rotation(self, out);
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        rotation_block(m, 3, T::one())
    }
    fn projected(&self) -> Self {
        self.renormalized()
    }
}

impl<T: Float> Group for SO2<T> {
    const NAME: &'static str = "SO2";
    const PARAMETERS: usize = 2;
    fn from_parameters(p: &[T]) -> Self {
        SO2::from_cos_sin_unchecked(p[0], p[1])
    }
    fn write_parameters(&self, out: &mut [T]) {
        (out[0], out[1]) = self.cos_sin();
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        so2_block(m, 2)
    }
    fn projected(&self) -> Self {
        unit(*self)
    }
}

/// The planar rotation with its `(cos, sin)` scaled to unit length.
fn unit<T: Float>(r: SO2<T>) -> SO2<T> {
    let (c, s) = r.cos_sin();
    let norm = (c * c + s * s).sqrt();
    SO2::from_cos_sin_unchecked(c / norm, s / norm)
}

/// The checked rotation in the top-left 2x2 block of a row-major `n x n` matrix.
fn so2_block<T: Float>(m: &[T], n: usize) -> Result<SO2<T>, String> {
    let rotation = nalgebra::Rotation2::from_matrix_unchecked(nalgebra::Matrix2::new(
        m[0],
        m[1],
        m[n],
        m[n + 1],
    ));
    SO2::from_rotation2(&rotation).map_err(|e| format!("rotation block: {e}"))
}

impl<T: Float> Group for SE2<T> {
    const NAME: &'static str = "SE2";
    const PARAMETERS: usize = 4;
    fn from_parameters(p: &[T]) -> Self {
        SE2::new_unchecked(
            SO2::from_cos_sin_unchecked(p[0], p[1]),
            Vector2::new(p[2], p[3]),
        )
    }
    fn write_parameters(&self, out: &mut [T]) {
        (out[0], out[1]) = self.rotation().cos_sin();
        out[2..4].copy_from_slice(self.translation().as_slice());
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        expect_identity_rows(m, 3, 2)?;
        SE2::new(so2_block(m, 3)?, Vector2::new(m[2], m[5])).map_err(lie)
    }
    fn projected(&self) -> Self {
        SE2::new_unchecked(unit(*self.rotation()), *self.translation())
    }
}

impl<T: Float> Group for SE3<T> {
    const NAME: &'static str = "SE3";
    const PARAMETERS: usize = 12;
    fn from_parameters(p: &[T]) -> Self {
        SE3::new_unchecked(rotation_from_rows(p), Vector3::new(p[9], p[10], p[11]))
    }
    fn write_parameters(&self, out: &mut [T]) {
        write_rotation(self.rotation(), out);
        out[9..12].copy_from_slice(self.translation().as_slice());
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        expect_identity_rows(m, 4, 3)?;
        let t = Vector3::new(m[3], m[7], m[11]);
        SE3::new(rotation_block(m, 4, T::one())?, t).map_err(lie)
    }
    fn projected(&self) -> Self {
        SE3::new_unchecked(self.rotation().renormalized(), *self.translation())
    }
}

impl<T: Float> Group for Sim3<T> {
    const NAME: &'static str = "Sim3";
    const PARAMETERS: usize = 13;
    fn from_parameters(p: &[T]) -> Self {
        Sim3::new_unchecked(
            rotation_from_rows(p),
            Vector3::new(p[9], p[10], p[11]),
            p[12],
        )
    }
    fn write_parameters(&self, out: &mut [T]) {
        write_rotation(self.rotation(), out);
        out[9..12].copy_from_slice(self.translation().as_slice());
        out[12] = self.scale();
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        expect_identity_rows(m, 4, 3)?;
        let block = Matrix3::from_fn(|i, j| m[4 * i + j]);
        let determinant = block.determinant();
        // NaN is refused too.
        if determinant.partial_cmp(&T::zero()) != Some(std::cmp::Ordering::Greater) {
            return Err(format!(
                "the scaled rotation block has determinant {determinant} (s^3 > 0 needed)"
            ));
        }
        let scale = determinant.cbrt();
        let t = Vector3::new(m[3], m[7], m[11]);
        Sim3::new(rotation_block(m, 4, scale)?, t, scale).map_err(lie)
    }
    fn projected(&self) -> Self {
        Sim3::new_unchecked(
            self.rotation().renormalized(),
            *self.translation(),
            self.scale(),
        )
    }
}

impl<T: Float> Group for SE23<T> {
    const NAME: &'static str = "SE23";
    const PARAMETERS: usize = 15;
    fn from_parameters(p: &[T]) -> Self {
        SE23::new_unchecked(
            rotation_from_rows(p),
            Vector3::new(p[9], p[10], p[11]),
            Vector3::new(p[12], p[13], p[14]),
        )
    }
    fn write_parameters(&self, out: &mut [T]) {
        write_rotation(self.rotation(), out);
        out[9..12].copy_from_slice(self.position().as_slice());
        out[12..15].copy_from_slice(self.velocity().as_slice());
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        expect_identity_rows(m, 5, 3)?;
        let p = Vector3::new(m[3], m[8], m[13]);
        let v = Vector3::new(m[4], m[9], m[14]);
        SE23::new(rotation_block(m, 5, T::one())?, p, v).map_err(lie)
    }
    fn projected(&self) -> Self {
        SE23::new_unchecked(
            self.rotation().renormalized(),
            *self.position(),
            *self.velocity(),
        )
    }
}

impl<T: Float> Group for GA<T> {
    const NAME: &'static str = "GA";
    const PARAMETERS: usize = 2;
    fn from_parameters(p: &[T]) -> Self {
        GA::new_unchecked(p[0], p[1])
    }
    fn write_parameters(&self, out: &mut [T]) {
        (out[0], out[1]) = (self.u(), self.v());
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        expect_entry(m, 2, 0, 0, 1.0)?;
        expect_entry(m, 2, 1, 0, 0.0)?;
        GA::new(m[1], m[3]).map_err(lie)
    }
}

impl<T: Float> Group for GS<T> {
    const NAME: &'static str = "GS";
    const PARAMETERS: usize = 1;
    const PARAMETERS_ARE_MATRIX: bool = true;
    fn from_parameters(p: &[T]) -> Self {
        GS::new_unchecked(p[0])
    }
    fn write_parameters(&self, out: &mut [T]) {
        out[0] = self.scale();
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        GS::new(m[0]).map_err(lie)
    }
}

impl<T: Float> Group for GT<T> {
    const NAME: &'static str = "GT";
    const PARAMETERS: usize = 12;
    fn from_parameters(p: &[T]) -> Self {
        GT::from_parts(
            rotation_from_rows(p),
            GA::new_unchecked(p[9], p[10]),
            GS::new_unchecked(p[11]),
        )
    }
    fn write_parameters(&self, out: &mut [T]) {
        write_rotation(self.rotation(), out);
        (out[9], out[10]) = (self.affine().u(), self.affine().v());
        out[11] = self.scale().scale();
    }
    fn from_matrix(m: &[T]) -> Result<Self, String> {
        finite(m)?;
        // diag(R, [[1, U], [0, V]], S): every entry outside the blocks is 0.
        let block = |i: usize| match i {
            0..3 => 0,
            3..5 => 1,
            _ => 2,
        };
        for i in 0..6 {
            for j in 0..6 {
                if block(i) != block(j) {
                    expect_entry(m, 6, i, j, 0.0)?;
                }
            }
        }
        expect_entry(m, 6, 3, 3, 1.0)?;
        expect_entry(m, 6, 4, 3, 0.0)?;
        let affine = GA::new(m[6 * 3 + 4], m[6 * 4 + 4]).map_err(lie)?;
        let scale = GS::new(m[35]).map_err(lie)?;
        Ok(GT::from_parts(
            rotation_block(m, 6, T::one())?,
            affine,
            scale,
        ))
    }
    fn projected(&self) -> Self {
        GT::from_parts(
            self.rotation().renormalized(),
            *self.affine(),
            *self.scale(),
        )
    }
}
