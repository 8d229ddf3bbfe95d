//! The Python class of every group: the common methods (`class.rs`) and
//! what some groups have beyond them: quaternions, rotation vectors, angles,
//! and building from and splitting into parts (rotation, translation, scale).

use super::batch::{Batch, Part, Wrap};
use super::class::group_class;
use super::class::{Typed, each};
use crate::arrays::{Dtype, Float};
use lie_groups::{GA, GS, GT, SE2, SE3, SE23, SO2, SO3, Sim3};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector2, Vector3};
use pyo3::prelude::*;

/// The dtype of an input that may be an `SO3` batch or an array.
fn dtype_of(object: &Bound<'_, PyAny>) -> Dtype {
    match object.cast::<PySO3>() {
        Ok(r) => match r.get().inner {
            Typed::F32(_) => Dtype::F32,
            Typed::F64(_) => Dtype::F64,
        },
        Err(_) => Dtype::of(object),
    }
}

/// A rotation input: an `SO3` batch (used as it is) or matrices `(N, 3, 3)`
/// (checked as `SO3.from_matrix` checks them). The flag tells which.
fn rotations<'py, T: Float>(object: &Bound<'py, PyAny>) -> PyResult<(Part<'py, T>, bool)>
where
    SO3<T>: Wrap<Scalar = T>,
{
    if object.cast::<PySO3>().is_ok() {
        let parameters = <SO3<T> as Wrap>::unwrap(object)?.parameters(object.py())?;
        return Ok((Part::read(&parameters, &[9], "rotation")?, true));
    }
    Ok((Part::read(object, &[3, 3], "rotation")?, false))
}

/// The rotation of a row of nine numbers: as it is from an `SO3` batch,
/// checked (and projected onto the nearest rotation) from a matrix.
fn rotation_of<T: Float>(row: &[T], trusted: bool) -> Result<SO3<T>, String> {
    let m = Matrix3::from_row_slice(row);
    if trusted {
        Ok(SO3::from_matrix_unchecked(m))
    } else {
        SO3::from_matrix(m).map_err(|e| format!("rotation: {e}"))
    }
}

fn vector3<T: Float>(row: &[T]) -> Vector3<T> {
    Vector3::new(row[0], row[1], row[2])
}

/// Dispatches a static constructor on the dtype of `$first`.
macro_rules! by_dtype {
    ($first:expr, $f:ident($($arg:expr),*)) => {
        match dtype_of($first) {
            Dtype::F32 => $f::<f32>($($arg),*),
            Dtype::F64 => $f::<f64>($($arg),*),
        }
    };
}

fn so3_from_quaternion<'py, T: Float>(
    py: Python<'py>,
    q: &Bound<'py, PyAny>,
    scalar_first: bool,
) -> PyResult<Bound<'py, PyAny>>
where
    SO3<T>: Wrap<Scalar = T>,
{
    let part = Part::read(q, &[4], "quaternion")?;
    Batch::<SO3<T>>::build(py, "from_quaternion", &[part], |rows| {
        let q = rows[0];
        let (w, x, y, z) = if scalar_first {
            (q[0], q[1], q[2], q[3])
        } else {
            (q[3], q[0], q[1], q[2])
        };
        let quaternion = Quaternion::new(w, x, y, z);
        let norm = quaternion.norm();
        if !(norm > T::zero() && norm.is_finite()) {
            return Err(format!(
                "quaternion norm is {norm} (a rotation needs a nonzero finite quaternion)"
            ));
        }
        SO3::from_unit_quaternion(&UnitQuaternion::new_normalize(quaternion))
            .map_err(|e| e.to_string())
    })
}

fn so2_from_angle<'py, T: Float>(
    py: Python<'py>,
    theta: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    SO2<T>: Wrap<Scalar = T>,
{
    let part = Part::read(theta, &[], "angle")?;
    Batch::<SO2<T>>::build(py, "from_angle", &[part], |rows| {
        SO2::from_angle(rows[0][0]).map_err(|e| e.to_string())
    })
}

fn se2_from_parts<'py, T: Float>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    translation: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    SO2<T>: Wrap<Scalar = T>,
    SE2<T>: Wrap<Scalar = T>,
{
    let angles = match rotation.cast::<PySO2>() {
        Ok(_) => <SO2<T> as Wrap>::unwrap(rotation)?
            .map_to_array(py, &[], |r, out| out[0] = r.angle())?,
        Err(_) => rotation.clone(),
    };
    let parts = [
        Part::read(&angles, &[], "angle")?,
        Part::read(translation, &[2], "translation")?,
    ];
    Batch::<SE2<T>>::build(py, "from_rotation_translation", &parts, |rows| {
        let r = SO2::from_angle(rows[0][0]).map_err(|e| e.to_string())?;
        SE2::new(r, Vector2::new(rows[1][0], rows[1][1])).map_err(|e| e.to_string())
    })
}

fn se3_from_parts<'py, T: Float>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    translation: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    SO3<T>: Wrap<Scalar = T>,
    SE3<T>: Wrap<Scalar = T>,
{
    let (r, trusted) = rotations::<T>(rotation)?;
    let parts = [r, Part::read(translation, &[3], "translation")?];
    Batch::<SE3<T>>::build(py, "from_rotation_translation", &parts, |rows| {
        SE3::new(rotation_of(rows[0], trusted)?, vector3(rows[1])).map_err(|e| e.to_string())
    })
}

fn sim3_from_parts<'py, T: Float>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    translation: &Bound<'py, PyAny>,
    scale: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    SO3<T>: Wrap<Scalar = T>,
    Sim3<T>: Wrap<Scalar = T>,
{
    let (r, trusted) = rotations::<T>(rotation)?;
    let parts = [
        r,
        Part::read(translation, &[3], "translation")?,
        Part::read(scale, &[], "scale")?,
    ];
    Batch::<Sim3<T>>::build(py, "from_rotation_translation_scale", &parts, |rows| {
        Sim3::new(rotation_of(rows[0], trusted)?, vector3(rows[1]), rows[2][0])
            .map_err(|e| e.to_string())
    })
}

fn se23_from_parts<'py, T: Float>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    position: &Bound<'py, PyAny>,
    velocity: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    SO3<T>: Wrap<Scalar = T>,
    SE23<T>: Wrap<Scalar = T>,
{
    let (r, trusted) = rotations::<T>(rotation)?;
    let parts = [
        r,
        Part::read(position, &[3], "position")?,
        Part::read(velocity, &[3], "velocity")?,
    ];
    Batch::<SE23<T>>::build(py, "from_rotation_position_velocity", &parts, |rows| {
        SE23::new(
            rotation_of(rows[0], trusted)?,
            vector3(rows[1]),
            vector3(rows[2]),
        )
        .map_err(|e| e.to_string())
    })
}

fn ga_from_uv<'py, T: Float>(
    py: Python<'py>,
    u: &Bound<'py, PyAny>,
    v: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    GA<T>: Wrap<Scalar = T>,
{
    let parts = [Part::read(u, &[], "U")?, Part::read(v, &[], "V")?];
    Batch::<GA<T>>::build(py, "from_uv", &parts, |rows| {
        GA::new(rows[0][0], rows[1][0]).map_err(|e| e.to_string())
    })
}

fn gs_from_scale<'py, T: Float>(
    py: Python<'py>,
    s: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    GS<T>: Wrap<Scalar = T>,
{
    let parts = [Part::read(s, &[], "scale")?];
    Batch::<GS<T>>::build(py, "from_scale", &parts, |rows| {
        GS::new(rows[0][0]).map_err(|e| e.to_string())
    })
}

fn gt_from_parts<'py, T: Float>(
    py: Python<'py>,
    rotation: &Bound<'py, PyAny>,
    affine: &Bound<'py, PyAny>,
    scale: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>>
where
    SO3<T>: Wrap<Scalar = T>,
    GA<T>: Wrap<Scalar = T>,
    GS<T>: Wrap<Scalar = T>,
    GT<T>: Wrap<Scalar = T>,
{
    let (r, trusted) = rotations::<T>(rotation)?;
    let affine = <GA<T> as Wrap>::unwrap(affine)?.parameters(py)?;
    let scale = <GS<T> as Wrap>::unwrap(scale)?.parameters(py)?;
    let parts = [
        r,
        Part::read(&affine, &[2], "affine")?,
        Part::read(&scale, &[1], "scale")?,
    ];
    Batch::<GT<T>>::build(py, "from_parts", &parts, |rows| {
        let (a, s) = (
            GA::new_unchecked(rows[1][0], rows[1][1]),
            GS::new_unchecked(rows[2][0]),
        );
        Ok(GT::from_parts(rotation_of(rows[0], trusted)?, a, s))
    })
}

group_class!(
    PySO2,
    SO2,
    "SO2",
    "Rotations of the plane, batched. Tangent: theta. Stored as (cos, sin).",
    {
        /// The rotations by angles theta, (N,) or a number.
        #[staticmethod]
        fn from_angle<'py>(
            py: Python<'py>,
            theta: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(theta, so2_from_angle(py, theta))
        }

        /// The angles in [-pi, pi], (N,) or a number.
        fn angle<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[], |r, out| out[0] = r.angle()))
        }
    }
);

group_class!(
    PySE2,
    SE2,
    "SE2",
    "Rigid motions of the plane, batched. Tangent: (rho_x, rho_y, theta) (manif's). Stored as (cos, sin, t_x, t_y).",
    {
        /// The motions p -> R p + t of rotations (an SO2 batch, or angles (N,))
        /// and translations (N, 2), broadcast against each other.
        #[staticmethod]
        fn from_rotation_translation<'py>(
            py: Python<'py>,
            rotation: &Bound<'py, PyAny>,
            translation: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(translation, se2_from_parts(py, rotation, translation))
        }

        /// The rotations, an SO2 batch.
        fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.rotation()))
        }

        /// The translations, (N, 2).
        fn translation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[2], |g, out| out.copy_from_slice(g.translation().as_slice())))
        }
    }
);

group_class!(
    PySO3,
    SO3,
    "SO3",
    "Rotations of space, batched. Tangent: the rotation vector w. Stored as the rotation matrix, row-major (9 numbers).",
    {
        /// The rotations of quaternions (N, 4), normalized here: (x, y, z, w)
        /// (scalar last, scipy's default) or, with scalar_first=True, (w, x, y, z).
        /// ValueError names the first zero or non-finite quaternion.
        #[staticmethod]
        #[pyo3(signature = (q, scalar_first = false))]
        fn from_quaternion<'py>(
            py: Python<'py>,
            q: &Bound<'py, PyAny>,
            scalar_first: bool,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(q, so3_from_quaternion(py, q, scalar_first))
        }

        /// The unit quaternions (N, 4) of the rotations, (x, y, z, w) (or
        /// (w, x, y, z) with scalar_first=True), with w >= 0.
        #[pyo3(signature = (scalar_first = false))]
        fn as_quaternion<'py>(
            &self,
            py: Python<'py>,
            scalar_first: bool,
        ) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[4], |r, out| {
                let q = r.to_unit_quaternion();
                // q and -q are the same rotation: the one with w >= 0.
                let q = if q.w.is_sign_negative() { -q.into_inner() } else { q.into_inner() };
                let (w, x, y, z) = (q.w, q.i, q.j, q.k);
                let values = if scalar_first { [w, x, y, z] } else { [x, y, z, w] };
                out.copy_from_slice(&values);
            }))
        }

        /// The rotations of rotation vectors (N, 3): exp(w).
        #[staticmethod]
        fn from_rotvec<'py>(py: Python<'py>, w: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            Self::exp(py, w, false)
        }

        /// The rotation vectors (N, 3) of the rotations: log(R), angles in [0, pi].
        fn as_rotvec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            self.log(py, false)
        }

        /// The rotation angles in [0, pi], (N,).
        fn angle<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[], |r, out| out[0] = r.angle()))
        }
    }
);

group_class!(
    PySE3,
    SE3,
    "SE3",
    "Rigid motions p -> R p + t, batched. Tangent: (rho, theta) (manif's, Sophus's). Stored as R row-major, then t (12 numbers).",
    {
        /// The motions p -> R p + t of rotations (an SO3 batch, or matrices
        /// (N, 3, 3), checked) and translations (N, 3), broadcast.
        #[staticmethod]
        fn from_rotation_translation<'py>(
            py: Python<'py>,
            rotation: &Bound<'py, PyAny>,
            translation: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(rotation, se3_from_parts(py, rotation, translation))
        }

        /// The rotations, an SO3 batch.
        fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.rotation()))
        }

        /// The translations, (N, 3).
        fn translation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[3], |g, out| out.copy_from_slice(g.translation().as_slice())))
        }
    }
);

group_class!(
    PySim3,
    Sim3,
    "Sim3",
    "Similarities p -> s R p + t, batched. Tangent: (rho, theta, sigma = log s) (Sophus's). Stored as R row-major, t, s (13 numbers).",
    {
        /// The similarities p -> s R p + t of rotations (SO3 or (N, 3, 3)),
        /// translations (N, 3) and scales s > 0 (N,), broadcast.
        #[staticmethod]
        fn from_rotation_translation_scale<'py>(
            py: Python<'py>,
            rotation: &Bound<'py, PyAny>,
            translation: &Bound<'py, PyAny>,
            scale: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(rotation, sim3_from_parts(py, rotation, translation, scale))
        }

        /// The rotations, an SO3 batch.
        fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.rotation()))
        }

        /// The translations, (N, 3).
        fn translation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[3], |g, out| out.copy_from_slice(g.translation().as_slice())))
        }

        /// The scales, (N,).
        fn scale<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[], |g, out| out[0] = g.scale()))
        }
    }
);

group_class!(
    PySE23,
    SE23,
    "SE23",
    "Extended poses (R, p, v), batched. Tangent: (rho, theta, nu) (manif's). Stored as R row-major, p, v (15 numbers).",
    {
        /// The extended poses of rotations (SO3 or (N, 3, 3)), positions (N, 3)
        /// and velocities (N, 3), broadcast.
        #[staticmethod]
        fn from_rotation_position_velocity<'py>(
            py: Python<'py>,
            rotation: &Bound<'py, PyAny>,
            position: &Bound<'py, PyAny>,
            velocity: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(rotation, se23_from_parts(py, rotation, position, velocity))
        }

        /// The rotations, an SO3 batch.
        fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.rotation()))
        }

        /// The positions, (N, 3).
        fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[3], |g, out| out.copy_from_slice(g.position().as_slice())))
        }

        /// The velocities, (N, 3).
        fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[3], |g, out| out.copy_from_slice(g.velocity().as_slice())))
        }

        /// The poses (R, p), an SE3 batch.
        fn pose<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| g.pose()))
        }
    }
);

group_class!(
    PyGA,
    GA,
    "GA",
    "The paper's in-plane affine group [[1, U], [0, V]], V > 0, batched. Tangent: (u, v). Stored as (U, V).",
    {
        /// The elements [[1, U], [0, V]] of shears U and stretches V > 0,
        /// (N,) each or numbers, broadcast.
        #[staticmethod]
        fn from_uv<'py>(
            py: Python<'py>,
            u: &Bound<'py, PyAny>,
            v: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(u, ga_from_uv(py, u, v))
        }

        /// The shears U, (N,).
        fn u<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[], |g, out| out[0] = g.u()))
        }

        /// The stretches V, (N,).
        fn v<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[], |g, out| out[0] = g.v()))
        }
    }
);

group_class!(
    PyGS,
    GS,
    "GS",
    "Positive scales, batched. Tangent: log s. Stored as s.",
    {
        /// The scales s > 0, (N,) or a number.
        #[staticmethod]
        fn from_scale<'py>(py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(s, gs_from_scale(py, s))
        }

        /// The scales, (N,).
        fn scale<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to_array(py, &[], |g, out| out[0] = g.scale()))
        }
    }
);

group_class!(
    PyGT,
    GT,
    "GT",
    "The triangle-deformation group SO(3) x G_A x G_S, batched. Tangent: (w_x, w_y, w_z, u, v, log S). Stored as R row-major, U, V, S (12 numbers).",
    {
        /// The triangle deformations (R, A, S) of an SO3 batch (or rotation
        /// matrices), a GA batch and a GS batch, broadcast.
        #[staticmethod]
        fn from_parts<'py>(
            py: Python<'py>,
            rotation: &Bound<'py, PyAny>,
            affine: &Bound<'py, PyAny>,
            scale: &Bound<'py, PyAny>,
        ) -> PyResult<Bound<'py, PyAny>> {
            by_dtype!(rotation, gt_from_parts(py, rotation, affine, scale))
        }

        /// The rotations R, an SO3 batch.
        fn rotation<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.rotation()))
        }

        /// The in-plane deformations A, a GA batch.
        fn affine<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.affine()))
        }

        /// The scales S, a GS batch.
        fn scale<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
            each!(&self.inner, b => b.map_to(py, |g| *g.scale()))
        }
    }
);
