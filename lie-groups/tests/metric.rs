//! Which metric properties hold on which group (the table in docs/math.md).

use approx::assert_relative_eq;
use lie_groups::testing::Sampled;
use lie_groups::{GA, GS, GT, LieGroup, LieGroupExt, Metric, Power, Real, SO3};
use nalgebra::{DVector, Vector2, Vector3, Vector6};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::TestRunner;

/// Counts triples of random elements that violate the triangle inequality.
fn triangle_violations<G: Sampled>(cases: usize) -> usize {
    let mut runner = TestRunner::deterministic();
    let strategy = (G::uniform(), G::uniform(), G::uniform());
    (0..cases)
        .filter(|_| {
            let (a, b, c) = strategy.new_tree(&mut runner).unwrap().current();
            let (ab, bc, ac) = (a.distance(&b), b.distance(&c), a.distance(&c));
            ac.as_f64() > (ab + bc).as_f64() * (1.0 + 1e-12) + 1e-12
        })
        .count()
}

#[test]
fn triangle_inequality_holds_on_so3_and_gs() {
    assert_eq!(triangle_violations::<SO3<f64>>(20_000), 0);
    assert_eq!(triangle_violations::<GS<f64>>(20_000), 0);
}

#[test]
fn triangle_inequality_fails_on_ga() {
    // Random search finds violations...
    let found = triangle_violations::<GA<f64>>(20_000);
    assert!(found > 100, "only {found} violations in 20000 triples");
    // ...and here is one by hand: a = e, b = exp(0, -3), c = b exp(10, 0).
    let a = GA::new(0.0, 1.0).unwrap();
    let b = GA::exp(&Vector2::new(0.0, -3.0));
    let c = b.compose(&GA::exp(&Vector2::new(10.0, 0.0)));
    assert_relative_eq!(a.distance(&b), 3.0, epsilon = 1e-15);
    assert_relative_eq!(b.distance(&c), 10.0, epsilon = 1e-14);
    let expected = ((10.0 * 3.0 / (1.0 - (-3.0f64).exp())).powi(2) + 9.0).sqrt();
    assert_relative_eq!(a.distance(&c), expected, epsilon = 1e-13);
    assert!(a.distance(&c) > a.distance(&b) + b.distance(&c));
}

#[test]
fn right_invariance_holds_on_so3_and_gs_but_not_on_ga() {
    let mut runner = TestRunner::deterministic();
    let mut worst = [0.0f64; 3];
    for _ in 0..2000 {
        let (a, b, g) = (SO3::<f64>::uniform(), SO3::uniform(), SO3::uniform())
            .new_tree(&mut runner)
            .unwrap()
            .current();
        worst[0] = worst[0].max((a.compose(&g).distance(&b.compose(&g)) - a.distance(&b)).abs());
        let (a, b, g) = (GS::<f64>::uniform(), GS::uniform(), GS::uniform())
            .new_tree(&mut runner)
            .unwrap()
            .current();
        worst[1] = worst[1].max((a.compose(&g).distance(&b.compose(&g)) - a.distance(&b)).abs());
        let (a, b, g) = (GA::<f64>::uniform(), GA::uniform(), GA::uniform())
            .new_tree(&mut runner)
            .unwrap()
            .current();
        worst[2] = worst[2].max((a.compose(&g).distance(&b.compose(&g)) - a.distance(&b)).abs());
    }
    assert!(worst[0] < 1e-12 && worst[1] < 1e-12, "{worst:?}");
    assert!(
        worst[2] > 1.0,
        "G_A is not right-invariant, yet the worst change was {}",
        worst[2]
    );
}

#[test]
fn frobenius_distance_is_the_paper_metric() {
    let w = Vector3::<f64>::new(0.3, -0.4, 1.2);
    let e = SO3::identity_like(&SO3::exp(&w));
    assert_relative_eq!(
        e.distance(&SO3::exp(&w)),
        2f64.sqrt() * w.norm(),
        epsilon = 1e-15
    );
    let x = Vector2::new(0.3, -0.4);
    assert_relative_eq!(
        GA::exp(&Vector2::zeros()).distance(&GA::exp(&x)),
        0.5,
        epsilon = 1e-15
    );
    assert_relative_eq!(
        GS::new(1.0).unwrap().distance(&GS::new(0.25).unwrap()),
        4f64.ln(),
        epsilon = 1e-15
    );
    let g = Vector6::new(0.3, -0.4, 1.2, 0.3, -0.4, 0.7);
    let expected = (2.0 * w.norm_squared() + 0.25 + 0.49f64).sqrt();
    assert_relative_eq!(
        GT::exp(&Vector6::zeros()).distance(&GT::exp(&g)),
        expected,
        epsilon = 1e-15
    );
    let metric: Metric<f64> = Metric::coordinate();
    assert_relative_eq!(
        GT::exp(&Vector6::zeros()).distance_with(&GT::exp(&g), &metric),
        g.norm(),
        epsilon = 1e-15
    );
}

#[test]
fn diagonal_weights_repeat_over_a_power_group() {
    let weights = Metric::diagonal(vec![1.0, 1.0, 1.0, 4.0, 4.0, 9.0]).unwrap();
    let x = DVector::from_fn(12, |i, _| 0.01 * (i as f64 + 1.0));
    let mesh = Power::<GT>::exp(&x);
    let identity = Power::identity(2);
    let expected: f64 = (0..12)
        .map(|i| [1.0, 1.0, 1.0, 4.0, 4.0, 9.0][i % 6] * x[i] * x[i])
        .sum::<f64>()
        .sqrt();
    assert_relative_eq!(
        identity.distance_with(&mesh, &weights),
        expected,
        epsilon = 1e-14
    );
}

#[test]
#[should_panic(expected = "do not divide")]
fn weights_that_do_not_divide_the_dimension_panic() {
    let weights = Metric::diagonal(vec![1.0; 4]).unwrap();
    let a = SO3::exp(&Vector3::new(0.1, 0.0, 0.0));
    let _ = a.distance_with(&a, &weights);
}

#[test]
fn bad_weights_are_typed_errors() {
    assert!(Metric::<f64>::diagonal(vec![]).is_err());
    assert!(Metric::diagonal(vec![1.0, 0.0]).is_err());
    assert!(Metric::diagonal(vec![1.0, f64::NAN]).is_err());
    assert!(Metric::diagonal(vec![-1.0]).is_err());
}

#[test]
fn geodesics_have_constant_speed_and_extrapolate() {
    let a = GT::exp(&Vector6::new(0.1, 0.2, -0.3, 0.5, -0.2, 0.1));
    let b = GT::exp(&Vector6::new(-0.4, 0.3, 0.2, -0.1, 0.4, -0.3));
    let d = a.distance(&b);
    for (s, t) in [(0.0f64, 0.25f64), (0.25, 0.75), (-1.0, 0.5), (0.5, 2.5)] {
        let (p, q) = (a.interpolate(&b, s), a.interpolate(&b, t));
        assert_relative_eq!(p.distance(&q), (t - s).abs() * d, epsilon = 1e-13);
    }
    assert_relative_eq!(a.interpolate(&b, 0.0).matrix(), a.matrix(), epsilon = 1e-15);
    assert_relative_eq!(a.interpolate(&b, 1.0).matrix(), b.matrix(), epsilon = 1e-14);
    // gamma(2) = a (a^-1 b)^2 = b a^-1 b.
    let twice = b.compose(&a.inverse()).compose(&b);
    assert_relative_eq!(
        a.interpolate(&b, 2.0).matrix(),
        twice.matrix(),
        epsilon = 1e-13
    );
}
