//! A new group in as few methods as the core trait needs: the Heisenberg
//! group of upper unitriangular 3x3 matrices
//!
//! ```text
//! [[1, a, c],
//!  [0, 1, b],
//!  [0, 0, 1]]
//! ```
//!
//! acting on the plane as `(p, q) -> (p + a q + c, q + b)`. It writes the 12
//! required methods of `LieGroup` (the adjoint takes the generic form), and
//! empty `ClosedForms`, `FrobeniusMetric` and `Factored` impls; it then has
//! the whole vocabulary (`between`, `interpolate`, `distance`, every Jacobian,
//! the checked forms) and passes the law suite, which this example runs.
//!
//! Run with `cargo run --release -p lie-groups --example heisenberg`; `cargo
//! test` runs it too.

use lie_groups::LieError;
use lie_groups::prelude::*;
use lie_groups::testing::{LawSuite, strategies};
use nalgebra::{Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};
use proptest::prelude::*;

/// An element `(a, b, c)` of the Heisenberg group.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Heisenberg {
    a: f64,
    b: f64,
    c: f64,
}

impl LieGroup for Heisenberg {
    type Scalar = f64;
    type Tangent = Vector3<f64>;
    type Matrix = Matrix3<f64>;
    type Jacobian = Matrix3<f64>;
    type Point = Vector2<f64>;
    type ActElementJacobian = Matrix2x3<f64>;
    type ActPointJacobian = Matrix2<f64>;

    fn dim(&self) -> usize {
        3
    }

    /// The matrix product: the corner gains `a_1 b_2`.
    fn compose(&self, o: &Self) -> Self {
        Heisenberg {
            a: self.a + o.a,
            b: self.b + o.b,
            c: self.c + o.c + self.a * o.b,
        }
    }

    fn inverse(&self) -> Self {
        Heisenberg {
            a: -self.a,
            b: -self.b,
            c: self.a * self.b - self.c,
        }
    }

    /// `I + X + X^2 / 2` exactly (`X^3 = 0`): the corner gains `xy / 2`.
    fn exp(x: &Vector3<f64>) -> Self {
        Heisenberg {
            a: x[0],
            b: x[1],
            c: x[2] + 0.5 * x[0] * x[1],
        }
    }

    fn log(&self) -> Vector3<f64> {
        Vector3::new(self.a, self.b, self.c - 0.5 * self.a * self.b)
    }

    fn hat(x: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::new(0.0, x[0], x[2], 0.0, 0.0, x[1], 0.0, 0.0, 0.0)
    }

    fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
        Vector3::new(m[(0, 1)], m[(1, 2)], m[(0, 2)])
    }

    fn matrix(&self) -> Matrix3<f64> {
        Matrix3::new(1.0, self.a, self.c, 0.0, 1.0, self.b, 0.0, 0.0, 1.0)
    }

    /// The matrix on the homogeneous point `(p, q, 1)`.
    fn act(&self, point: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(point[0] + self.a * point[1] + self.c, point[1] + self.b)
    }

    /// `g exp(d)` moves `(a, b, c)` by `(d_x, d_y, d_z + a d_y)` to first
    /// order, hence the element Jacobian's columns.
    fn act_with_jacobians(
        &self,
        point: &Vector2<f64>,
    ) -> (Vector2<f64>, Matrix2x3<f64>, Matrix2<f64>) {
        let element = Matrix2x3::new(point[1], self.a, 1.0, 0.0, 1.0, 0.0);
        (
            self.act(point),
            element,
            Matrix2::new(1.0, self.a, 0.0, 1.0),
        )
    }

    /// From `exp(x + dx) = exp(x) exp(J dx)`: the corner of `exp(x + dx)`
    /// gains `dz + (x dy + y dx) / 2`, that of `exp(x) exp(e)` gains
    /// `e_z + x e_y`.
    fn right_jacobian(x: &Vector3<f64>) -> Matrix3<f64> {
        Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.5 * x[1], -0.5 * x[0], 1.0)
    }

    fn validate(&self) -> Result<(), LieError> {
        for (what, value) in [("a", self.a), ("b", self.b), ("c", self.c)] {
            if !value.is_finite() {
                return Err(LieError::NonFinite { what, value });
            }
        }
        Ok(())
    }
}

impl FixedLieGroup for Heisenberg {
    const DIM: usize = 3;
    const MATRIX_SIZE: usize = 3;
}

// The derived operations, the metric's weights and the factor layout take
// their generic forms.
impl ClosedForms for Heisenberg {}
impl FrobeniusMetric for Heisenberg {}
impl Factored for Heisenberg {}

/// The law suite on elements with entries up to 3 in size.
fn suite() -> LawSuite<Heisenberg> {
    let entry = || -3.0..3.0f64;
    let elements = (entry(), entry(), entry())
        .prop_map(|(a, b, c)| Heisenberg { a, b, c })
        .boxed();
    LawSuite::new(elements, 3, strategies::point2())
}

fn main() {
    match suite().run() {
        Ok(()) => println!("the Heisenberg group passes every law of the suite"),
        Err(violation) => panic!("{violation}"),
    }
    // The vocabulary it now has: a geodesic's midpoint is halfway in distance.
    let (g, h) = (
        Heisenberg::exp(&Vector3::new(0.3, -1.0, 2.0)),
        Heisenberg::exp(&Vector3::new(-0.5, 0.4, 0.1)),
    );
    let middle = g.interpolate(&h, 0.5);
    approx::assert_relative_eq!(g.distance(&middle), 0.5 * g.distance(&h), epsilon = 1e-14);
}

#[test]
fn passes_the_law_suite() {
    main();
}

/// The suite can fail: a right Jacobian with the corner's signs swapped
/// (the left Jacobian's) is a violation.
#[test]
fn a_wrong_jacobian_fails_the_suite() {
    #[derive(Clone, Copy, Debug, PartialEq)]
    struct Wrong(Heisenberg);
    // Only the right Jacobian differs; every other method is Heisenberg's.
    impl LieGroup for Wrong {
        type Scalar = f64;
        type Tangent = Vector3<f64>;
        type Matrix = Matrix3<f64>;
        type Jacobian = Matrix3<f64>;
        type Point = Vector2<f64>;
        type ActElementJacobian = Matrix2x3<f64>;
        type ActPointJacobian = Matrix2<f64>;
        fn dim(&self) -> usize {
            3
        }
        fn compose(&self, o: &Self) -> Self {
            Wrong(self.0.compose(&o.0))
        }
        fn inverse(&self) -> Self {
            Wrong(self.0.inverse())
        }
        fn exp(x: &Vector3<f64>) -> Self {
            Wrong(Heisenberg::exp(x))
        }
        fn log(&self) -> Vector3<f64> {
            self.0.log()
        }
        fn hat(x: &Vector3<f64>) -> Matrix3<f64> {
            Heisenberg::hat(x)
        }
        fn vee(m: &Matrix3<f64>) -> Vector3<f64> {
            Heisenberg::vee(m)
        }
        fn matrix(&self) -> Matrix3<f64> {
            self.0.matrix()
        }
        fn act(&self, p: &Vector2<f64>) -> Vector2<f64> {
            self.0.act(p)
        }
        fn act_with_jacobians(
            &self,
            p: &Vector2<f64>,
        ) -> (Vector2<f64>, Matrix2x3<f64>, Matrix2<f64>) {
            self.0.act_with_jacobians(p)
        }
        fn right_jacobian(x: &Vector3<f64>) -> Matrix3<f64> {
            Heisenberg::right_jacobian(&-x)
        }
        fn validate(&self) -> Result<(), LieError> {
            self.0.validate()
        }
    }
    impl FixedLieGroup for Wrong {
        const DIM: usize = 3;
        const MATRIX_SIZE: usize = 3;
    }
    impl ClosedForms for Wrong {}
    impl FrobeniusMetric for Wrong {}
    impl Factored for Wrong {}
    let elements = (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64)
        .prop_map(|(a, b, c)| Wrong(Heisenberg { a, b, c }))
        .boxed();
    let violation = LawSuite::new(elements, 3, strategies::point2()).run();
    assert!(
        violation.is_err(),
        "the suite missed a wrong right Jacobian"
    );
}
