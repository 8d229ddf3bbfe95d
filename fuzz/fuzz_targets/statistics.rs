//! The Karcher mean and PGA on small arbitrary sample sets: they return
//! within their iteration limits, with a result or a typed error.

#![no_main]

use libfuzzer_sys::fuzz_target;
use lie_groups::{GT, LieGroup};
use lie_stats::{ComponentCount, MeanOptions, Pga, PgaOptions, karcher_mean};
use nalgebra::Vector6;

fuzz_target!(|data: &[u8]| {
    let x: Vec<f64> = data
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap_or([0; 8])))
        .collect();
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
