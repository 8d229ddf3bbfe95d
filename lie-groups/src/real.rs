//! The scalar types the groups are generic over, with their numerical thresholds.

use nalgebra::RealField;

/// A floating-point scalar (`f32` or `f64`) with the branch thresholds of the
/// closed forms chosen for its precision.
///
/// Each threshold marks where a closed form switches to its small-argument
/// series. Above it the closed form is accurate to a few ulps; below it the
/// truncated series is (its first omitted term is far below one ulp). The
/// derivations are in `docs/math.md`.
///
/// # Example
///
/// ```
/// use lie_groups::Real;
/// assert!(f64::from(f32::SMALL_ANGLE) > f64::SMALL_ANGLE);
/// assert_eq!(f64::constant(0.5), 0.5);
/// ```
pub trait Real: RealField + Copy + Default + std::fmt::Display + Send + Sync + 'static {
    /// Rotation angle below which SO(3) exp, log and the Jacobians' first
    /// coefficients use their Taylor series.
    const SMALL_ANGLE: Self;
    /// Rotation angle below which the SO(3) Jacobians' cubic coefficients
    /// (whose closed forms cancel catastrophically) use their Taylor series.
    const JACOBIAN_SERIES_ANGLE: Self;
    /// |v| below which the G_A functions `(e^v - 1)/v` and `ln(1 + x)/x` use
    /// their Taylor series (only `v = 0` itself is truly singular).
    const SMALL_V: Self;
    /// |v| below which the G_A Jacobian coefficient `(e^v - 1 - v)/v^2` uses
    /// its Taylor series.
    const JACOBIAN_SERIES_V: Self;
    /// Default tolerance of `SO3::from_matrix` on `|R^T R - I|_F`.
    const ORTHONORMAL_TOLERANCE: Self;
    /// Drift `|R^T R - I|_F` above which `SO3::renormalize_if_drifted` acts.
    const RENORMALIZE_DRIFT: Self;
    /// The machine epsilon.
    const EPSILON: Self;
    /// The type's name, for messages.
    const NAME: &'static str;

    /// Converts an `f64` constant (rounding to nearest for `f32`).
    fn constant(x: f64) -> Self;
    /// Converts to `f64` (exact for both types).
    fn as_f64(self) -> f64;
    /// `(sin x, cos x)` in one call (libm's `sincos`: about half the cost of
    /// two separate calls).
    fn sin_and_cos(self) -> (Self, Self);
}

impl Real for f64 {
    const SMALL_ANGLE: f64 = 1e-3;
    const JACOBIAN_SERIES_ANGLE: f64 = 0.25;
    const SMALL_V: f64 = 1e-8;
    const JACOBIAN_SERIES_V: f64 = 0.1;
    const ORTHONORMAL_TOLERANCE: f64 = 1e-9;
    const RENORMALIZE_DRIFT: f64 = 1e-12;
    const EPSILON: f64 = f64::EPSILON;
    const NAME: &'static str = "f64";

    #[inline]
    fn constant(x: f64) -> f64 {
        x
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline]
    fn sin_and_cos(self) -> (f64, f64) {
        libm::sincos(self)
    }
}

impl Real for f32 {
    const SMALL_ANGLE: f32 = 1e-2;
    const JACOBIAN_SERIES_ANGLE: f32 = 0.5;
    const SMALL_V: f32 = 1e-4;
    const JACOBIAN_SERIES_V: f32 = 0.3;
    const ORTHONORMAL_TOLERANCE: f32 = 1e-4;
    const RENORMALIZE_DRIFT: f32 = 1e-5;
    const EPSILON: f32 = f32::EPSILON;
    const NAME: &'static str = "f32";

    #[inline]
    fn constant(x: f64) -> f32 {
        x as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        f64::from(self)
    }
    #[inline]
    fn sin_and_cos(self) -> (f32, f32) {
        libm::sincosf(self)
    }
}
