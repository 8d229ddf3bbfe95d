//! `Pga::fit` picks the route its options name: each route's numbers, bit
//! for bit, as that route computes them when reached another way (the
//! range finder pass by pass for the sketched route; the exact route where
//! the blocked one hands over to it), whatever holds the samples, and the
//! coefficients exactly when asked for.

mod common;

use lie_groups::Rn;
use lie_stats::{
    ComponentCount, Pga, PgaOptions, PgaRoute, RangeFinder, Samples, SketchOptions, StatsError,
};
use nalgebra::DVector;
use std::ops::Range;

/// `n` samples of `R^d` of rank 3 (variances apart by factors of 4).
fn population(n: usize, d: usize) -> Vec<Rn> {
    common::low_rank_population(n, d, 3, 7, 1.0)
}

/// The options of a fit about the origin with `k` components on `route`.
fn options(d: usize, route: PgaRoute, coefficients: bool) -> PgaOptions<Rn> {
    PgaOptions {
        components: ComponentCount::Count(2),
        mean: Some(Rn::new(DVector::zeros(d))),
        route,
        coefficients,
        ..PgaOptions::default()
    }
}

/// `Pga::fit` of the samples produced 64 at a time.
fn produced(samples: &[Rn], options: &PgaOptions<Rn>) -> lie_stats::Fit<Rn> {
    let mut produce = |r: Range<usize>| Ok::<_, StatsError<Rn>>(samples[r].to_vec());
    let source = Samples::Batches {
        count: samples.len(),
        produce: &mut produce,
    };
    Pga::fit(source, options).unwrap()
}

/// The sketched route is the range finder's fit, bit for bit, for produced,
/// borrowed and owned samples; and not the exact fit's.
#[test]
fn the_sketched_route_is_the_range_finders_fit() {
    let samples = population(150, 40);
    let sketch = SketchOptions::default();
    let options = options(40, PgaRoute::Sketched(sketch), true);
    let mut finder = RangeFinder::new(samples.len(), &options, &sketch).unwrap();
    let (pga, coefficients) = loop {
        let mut sums = finder.sums();
        for start in (0..150).step_by(64) {
            let end = (start + 64).min(150);
            finder.add(&mut sums, start, &samples[start..end]).unwrap();
        }
        if finder.is_final_pass() {
            break finder.finish(sums).unwrap();
        }
        finder.end_pass(sums).unwrap();
    };
    let fit = produced(&samples, &options);
    assert_eq!(fit.pga, pga);
    assert_eq!(fit.coefficients.as_ref(), Some(&coefficients));
    // Held samples are visited as one chunk: the same sums to rounding.
    let borrowed = Pga::fit(&samples, &options).unwrap();
    for (a, b) in borrowed.pga.eigenvalues().iter().zip(pga.eigenvalues()) {
        assert!((a - b).abs() <= 1e-12 * b, "{a} {b}");
    }
    assert_eq!(Pga::fit(samples.clone(), &options).unwrap(), borrowed);
    let exact = produced(&samples, &self::options(40, PgaRoute::Exact, true));
    assert_ne!(exact.pga.eigenvalues(), pga.eigenvalues());
}

/// Where the dimension is at most the sample count the blocked route is
/// the exact one, bit for bit; above it, the blocked route reads the
/// samples in its passes (`ceil(n / columns)` for the Gram matrix, one for
/// the directions), not once as the exact route does.
#[test]
fn the_blocked_route_is_blocked_and_the_exact_one_exact() {
    let tall = population(100, 20);
    let exact = produced(&tall, &options(20, PgaRoute::Exact, true));
    let blocked = produced(&tall, &options(20, PgaRoute::Blocked { columns: 7 }, true));
    assert_eq!(blocked, exact);
    let wide = population(30, 80);
    let passes = |route: PgaRoute| {
        let mut starts = 0;
        let mut produce = |r: Range<usize>| {
            starts += 1;
            Ok::<_, StatsError<Rn>>(wide[r].to_vec())
        };
        let source = Samples::Batches {
            count: 30,
            produce: &mut produce,
        };
        let fit = Pga::fit(source, &options(80, route, true)).unwrap();
        (fit, starts)
    };
    let (exact, exact_reads) = passes(PgaRoute::Exact);
    let (blocked, blocked_reads) = passes(PgaRoute::Blocked { columns: 10 });
    assert_eq!(exact_reads, 1);
    // Passes from 0, 10 and 20 for the Gram matrix (30 samples: one batch
    // each); from 0 for the directions of the first two blocks.
    assert_eq!(blocked_reads, 4);
    for (a, b) in blocked
        .pga
        .eigenvalues()
        .iter()
        .zip(exact.pga.eigenvalues())
    {
        assert!((a - b).abs() <= 1e-12 * b, "{a} {b}");
    }
}

/// The coefficients come back exactly when asked for, on every route and
/// for every kind of samples, and asking for them changes no bit of the
/// analysis.
#[test]
fn coefficients_come_back_when_asked_for() {
    let samples = population(30, 80);
    let sketch = SketchOptions::default();
    for route in [
        PgaRoute::Exact,
        PgaRoute::Blocked { columns: 8 },
        PgaRoute::Sketched(sketch),
    ] {
        let with = options(80, route, true);
        let without = options(80, route, false);
        let asked = produced(&samples, &with);
        let not_asked = produced(&samples, &without);
        assert_eq!(asked.pga, not_asked.pga, "{route:?}");
        assert_eq!(asked.coefficients.map(|c| c.len()), Some(30), "{route:?}");
        assert_eq!(not_asked.coefficients, None, "{route:?}");
        let borrowed = Pga::fit(&samples, &without).unwrap();
        assert_eq!(borrowed.coefficients, None, "{route:?}");
        let owned = Pga::fit(samples.clone(), &with).unwrap();
        assert_eq!(owned.coefficients.map(|c| c.len()), Some(30), "{route:?}");
    }
}

/// The options a route cannot take are refused by name.
#[test]
fn a_route_refuses_the_options_it_cannot_take() {
    let samples = population(30, 80);
    let zero = options(80, PgaRoute::Blocked { columns: 0 }, false);
    let refused = Pga::fit(&samples, &zero).unwrap_err();
    assert!(
        refused.to_string().contains("PgaRoute::Blocked"),
        "{refused}"
    );
    let all = PgaOptions {
        components: ComponentCount::All,
        ..options(80, PgaRoute::Sketched(SketchOptions::default()), false)
    };
    assert!(matches!(
        Pga::fit(&samples, &all),
        Err(StatsError::InvalidOption(_))
    ));
    let no_mean = PgaOptions {
        mean: None,
        ..options(80, PgaRoute::Exact, false)
    };
    let mut produce = |r: Range<usize>| Ok::<_, StatsError<Rn>>(samples[r].to_vec());
    let source = Samples::Batches {
        count: 30,
        produce: &mut produce,
    };
    let refused = Pga::fit(source, &no_mean).unwrap_err();
    assert!(refused.to_string().contains("options.mean"), "{refused}");
    // Held samples are checked on the sketched route as the others check them.
    let mut bad = samples.clone();
    bad[3] = Rn::new(DVector::from_element(80, f64::NAN));
    let sketched = options(80, PgaRoute::Sketched(SketchOptions::default()), false);
    assert!(matches!(
        Pga::fit(&bad, &sketched),
        Err(StatsError::InvalidSample { index: 3, .. })
    ));
}
