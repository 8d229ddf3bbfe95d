//! The means, paths and PGA on small arbitrary sample sets and weights: they
//! return within their iteration limits, with a typed error or a result that
//! is valid and finite (never a NaN); and a Karcher mean of data within the
//! uniqueness radius balances its rotations' logs; a PGA with every
//! component kept rebuilds each sample but for the variance it dropped.

#![no_main]

#[path = "numbers.rs"]
mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_groups::prelude::*;
use lie_groups::{GA, GS, GT, Metric, Power};
use lie_shapes::MeshKernels;
use lie_stats::{
    ComponentCount, MeanOptions, MeanStep, Pga, PgaOptions, approximate_mean, ga_mean,
    geodesic_path, gs_mean, karcher_mean, karcher_mean_of_power, pairwise_distances,
    total_variance,
};
use nalgebra::Vector6;
use numbers::numbers;

fuzz_target!(|data: &[u8]| {
    let x = numbers(data);
    let samples: Vec<GT> = x
        .chunks_exact(6)
        .take(8)
        .filter_map(|c| GT::try_exp(&Vector6::from_column_slice(c)).ok())
        .collect();
    // The numbers after the samples, as weights (often bad ones).
    let weights: Vec<f64> = x
        .iter()
        .skip(6 * samples.len())
        .take(samples.len())
        .copied()
        .collect();
    let weights = (weights.len() == samples.len()).then_some(&weights[..]);
    let options = MeanOptions {
        max_iterations: 20,
        ..MeanOptions::default()
    };
    // Newton steps on the same samples: a valid mean or an error, never
    // a panic or a non-finite update (the safeguard takes the fixed step).
    let newton = MeanOptions {
        step: MeanStep::Newton,
        ..options.clone()
    };
    if let Ok(result) = karcher_mean(&samples, weights, &newton) {
        assert!(
            result.mean.validate().is_ok(),
            "Newton mean {:?}",
            result.mean
        );
        assert!(result.worst_update.1.is_finite());
    }
    if let Ok(result) = karcher_mean(&samples, weights, &options) {
        assert!(
            result.mean.validate().is_ok(),
            "Karcher mean {:?}",
            result.mean
        );
        assert!(result.worst_update.1.is_finite());
        // The balance sum_i w_i log(mu^-1 g_i) = 0, in the SO(3) factor
        // (coordinates 0..3, metric weight 2): the last update, at most the
        // tolerance, lands on the mean up to the iteration's contraction,
        // which for relative rotations within pi/2 (no spread warning) is at
        // most 1 - (pi/4) cot(pi/4) = 0.22 (the map's Jacobian is the
        // weighted mean of 1 - (t/2) cot(t/2)); the logs add their rounding,
        // 1e-13 relative of angles up to pi/2.
        if result.spread_warning_count == 0 && !samples.is_empty() {
            let inverse = result.mean.inverse();
            let largest = weights.map_or(1.0, |w| w.iter().fold(0.0, |a: f64, &b| a.max(b)));
            let scaled: Vec<f64> = match weights {
                Some(w) => w.iter().map(|w| w / largest).collect(),
                None => vec![1.0; samples.len()],
            };
            let total: f64 = scaled.iter().sum();
            let balance: nalgebra::Vector3<f64> = samples
                .iter()
                .zip(&scaled)
                .map(|(g, w)| inverse.compose(g).log().fixed_rows::<3>(0) * (w / total))
                .sum();
            let residual = 2f64.sqrt() * balance.norm();
            let bound =
                0.22 * options.tolerance + 1e-13 * 2f64.sqrt() * std::f64::consts::FRAC_PI_2;
            assert!(
                residual <= bound,
                "rotation balance {residual:e} > {bound:e}"
            );
        }
    }
    if let Ok(mean) = approximate_mean(&samples, weights) {
        assert!(mean.validate().is_ok(), "approximate mean {mean:?}");
    }
    let ga: Vec<GA> = samples.iter().map(|g| *g.first().second()).collect();
    let gs: Vec<GS> = samples.iter().map(|g| *g.second()).collect();
    if let Ok(mean) = ga_mean(&ga, weights) {
        assert!(mean.validate().is_ok(), "G_A mean {mean:?}");
    }
    if let Ok(mean) = gs_mean(&gs, weights) {
        assert!(mean.validate().is_ok(), "G_S mean {mean:?}");
    }
    if samples.len() >= 2 {
        let ts: Vec<f64> = x.iter().take(4).copied().collect();
        if let Ok(path) = geodesic_path(&samples[0], &samples[1], &ts) {
            assert!(path.iter().all(|p| p.validate().is_ok()));
        }
        if let Ok(d) = pairwise_distances(&samples, &Metric::frobenius()) {
            assert!(d.iter().all(|v| v.is_finite()));
        }
        if let Ok(v) = total_variance(&samples[0], &samples, &Metric::frobenius()) {
            assert!(v.is_finite());
        }
        // Two-factor powers: the per-factor mean.
        let powers: Vec<Power<GT>> = samples
            .chunks_exact(2)
            .map(|pair| Power::new(pair.to_vec()))
            .collect();
        let power_options = MeanOptions {
            max_iterations: 20,
            ..MeanOptions::default()
        };
        if let Ok(result) = karcher_mean_of_power(&powers, None, &power_options, &MeshKernels) {
            assert!(result.mean.validate().is_ok());
        }
    }
    let pga = PgaOptions {
        components: ComponentCount::All,
        mean_options: options,
        ..PgaOptions::default()
    };
    if let Ok(fit) = Pga::fit(&samples, &pga).map(|fit| fit.pga) {
        assert!(fit.mean().validate().is_ok());
        assert!(fit.eigenvalues().iter().all(|v| v.is_finite() && *v >= 0.0));
        assert!(
            fit.components()
                .iter()
                .all(|c| c.iter().all(|v| v.is_finite()))
        );
        for p in &samples {
            if let Ok(coefficients) = fit.project(p) {
                assert!(coefficients.iter().all(|a| a.is_finite()));
                if let Ok(back) = fit.synthesize(&coefficients) {
                    assert!(back.validate().is_ok());
                }
            }
        }
        if let Ok(g) = fit.synthesize(&[x.first().copied().unwrap_or(1.0)]) {
            assert!(g.validate().is_ok());
        }
        rebuilds_within_the_dropped_variance(&fit, &samples);
    }
});

/// With every component of the numerical rank kept, each sample's log at the
/// mean is rebuilt but for the variance PGA dropped below its rank
/// threshold: the residuals `r_i` of the n logs satisfy
/// `sum_i |r_i|^2 <= n (total - kept)`, so each `|r_i| <= sqrt(n dropped)`
/// in the metric, with the subtraction's rounding (4 n eps of the total) and
/// the projection's (directions orthonormal to eps sqrt(lambda_1 /
/// lambda_k) relative, 1e-9 of the log leaves a margin for the fuzzer's
/// extreme scales). Samples whose rotation is within 0.14 of pi from the
/// mean are skipped: their rebuilt log may take the other branch. So are
/// logs longer than 10: the round trip `log(mu^-1 mu exp(eta))` of G_A's
/// shear `u (e^v - 1) / v` carries about `e^|eta| eps` relative, below 5e-12
/// up to 10 but not beyond (a log of 2.8e3 was rebuilt to 5.6e-6 of it).
fn rebuilds_within_the_dropped_variance(fit: &Pga<GT>, samples: &[GT]) {
    let eigenvalues = fit.eigenvalues();
    let (Some(&first), Some(&last)) = (eigenvalues.first(), eigenvalues.last()) else {
        return;
    };
    let n = samples.len() as f64;
    let total = fit.total_variance();
    let kept: f64 = eigenvalues.iter().sum();
    let dropped = (total - kept).max(0.0) + 4.0 * n * f64::EPSILON * total;
    let spread = (first / last).sqrt();
    let rotation = |x: &Vector6<f64>| x.fixed_rows::<3>(0).norm();
    for p in samples {
        let log = fit.mean().between(p).log();
        let moderate = rotation(&log) < 3.0 && log.norm() <= 10.0;
        let (Ok(coefficients), true) = (fit.project(p), moderate) else {
            continue;
        };
        let Ok(back) = fit.synthesize(&coefficients) else {
            continue;
        };
        let rebuilt = fit.mean().between(&back).log();
        if rotation(&rebuilt) >= 3.0 {
            continue;
        }
        let size = fit.metric().norm(fit.mean(), &log);
        let residual = fit.metric().norm(fit.mean(), &(rebuilt - log));
        // Composing mu^-1 with p (and with the rebuilt element) rounds each
        // entry to eps of the entries' products: an absolute error however
        // small the relative log (a mean with a shear of 1e14 rounds to 2^-6).
        let entries =
            fit.mean().inverse().matrix().amax() * p.matrix().amax().max(back.matrix().amax());
        let bound =
            (n * dropped).sqrt() + 1e-9 * (1.0 + size) * spread + 64.0 * f64::EPSILON * entries;
        assert!(
            residual <= bound,
            "full-rank rebuild {residual:e} > {bound:e} (log {size:e})"
        );
    }
}
