//! The Karcher mean and PGA on small arbitrary sample sets: they return
//! within their iteration limits, with a result or a typed error.

#![no_main]

#[path = "numbers.rs"]
mod numbers;

use libfuzzer_sys::fuzz_target;
use lie_groups::{GT, LieGroup};
use lie_stats::{ComponentCount, MeanOptions, Pga, PgaOptions, karcher_mean};
use nalgebra::Vector6;
use numbers::numbers;

fuzz_target!(|data: &[u8]| {
    let x = numbers(data);
    let samples: Vec<GT> = x
        .chunks_exact(6)
        .take(8)
        .filter_map(|c| GT::try_exp(&Vector6::from_column_slice(c)).ok())
        .collect();
    let options = MeanOptions {
        max_iterations: 20,
        ..MeanOptions::default()
    };
    let _ = karcher_mean(&samples, None, &options);
    let pga = PgaOptions {
        components: ComponentCount::All,
        mean_options: options,
        ..PgaOptions::default()
    };
    if let Ok(fit) = Pga::fit(&samples, &pga) {
        for p in &samples {
            let _ = fit.project(p);
        }
        let _ = fit.synthesize(&[1.0]);
    }
});
