//! The MakeHuman port against the reference synthesizer's stored bodies.
#![cfg(feature = "app")]

mod common;

use lie_shapes::app::makehuman::{
    Assets, BodyParameters, MakeHumanError, Target, read_parameters, sample_parameters,
};
use nalgebra::Vector3;

fn vector(value: &serde_json::Value) -> Vector3<f64> {
    let a = value.as_array().expect("array");
    Vector3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

#[test]
fn bodies_match_the_reference_synthesizer() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let assets = Assets::load(&dir).unwrap();
    assert_eq!(
        assets.macro_target_count(),
        348 + 216,
        "macro targets and cup/firmness targets"
    );
    assert_eq!(assets.measure_names().len(), 20);
    let table = read_parameters(&dir.join("reference/population-500-params.csv")).unwrap();
    assert_eq!(table.len(), 500);
    let expected: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("reference/expected-bodies.json")).unwrap(),
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for body in expected["bodies"].as_array().unwrap() {
        let id = body["id"].as_u64().unwrap() as usize;
        let mesh = assets.body(&table[id], id).unwrap();
        let v = mesh.vertices();
        let (low, high) = v
            .iter()
            .fold((v[0], v[0]), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        for (got, key) in [
            (mesh.centroid(), "mean"),
            (low, "min"),
            (high, "max"),
            (v[0], "vertex_0"),
            (v[6000], "vertex_6000"),
        ] {
            let error = (got - vector(&body[key])).amax();
            worst = worst.max(error);
            // The table's parameters are rounded to 1e-6 (+-5e-7); for adults a
            // token weight changes at most twice as fast as its parameter, on
            // targets of at most ~10 dm: <= 1e-5 dm, plus 5e-7 dm for the
            // stored vertices' float32 and 1e-6 rounding.
            assert!(
                error < 2e-5,
                "body {id} {key}: {got} vs {}",
                vector(&body[key])
            );
        }
    }
    eprintln!("largest difference from the reference: {worst:e} dm");
}

#[test]
fn sampled_populations_are_plausible_adults() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let assets = Assets::load(&dir).unwrap();
    let table = sample_parameters(40, 3, &assets.measure_names());
    let bodies = assets.population(&table).unwrap();
    for (p, body) in table.iter().zip(&bodies) {
        let ys: Vec<f64> = body.vertices().iter().map(|v| v.y).collect();
        let height_cm = (ys.iter().cloned().fold(f64::MIN, f64::max)
            - ys.iter().cloned().fold(f64::MAX, f64::min))
            * 10.0;
        assert!(
            (140.0..210.0).contains(&height_cm),
            "height {height_cm} cm for {p:?}"
        );
    }
}

#[test]
fn bad_parameters_and_targets_are_typed_errors() {
    let Some(dir) = common::makehuman_dir() else {
        return;
    };
    let assets = Assets::load(&dir).unwrap();
    let mut p = BodyParameters::average();
    p.weight = 1.5;
    assert!(matches!(
        assets.body(&p, 7),
        Err(MakeHumanError::BadParameter { body: 7, .. })
    ));
    let mut p = BodyParameters::average();
    p.measures.push(("measure-nonsense".into(), 0.5));
    assert!(
        assets
            .body(&p, 0)
            .unwrap_err()
            .to_string()
            .contains("measure-nonsense")
    );
    let err = Target::parse("1 2 3\n", "x.target".as_ref()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "x.target, line 1: expected 'index dx dy dz', found 3 fields"
    );
    assert!(Target::parse("1 2 3 nan\n", "x.target".as_ref()).is_err());
    assert!(Target::parse("-1 2 3 4\n", "x.target".as_ref()).is_err());
    assert!(matches!(
        Assets::load("/nonexistent".as_ref()),
        Err(MakeHumanError::NotAnAssetFolder { .. })
    ));
}

#[test]
fn measurements_of_the_base_body_are_anatomical() {
    let Some(body) = common::makehuman_body() else {
        return;
    };
    let landmarks = lie_shapes::app::Landmarks::from_template(&body);
    let m = landmarks.measure(&body).unwrap();
    let cm: Vec<f64> = m.values.iter().map(|v| v * 10.0).collect();
    eprintln!(
        "base body (cm): {:?}",
        lie_shapes::app::MEASUREMENT_NAMES
            .iter()
            .zip(&cm)
            .collect::<Vec<_>>()
    );
    assert!((150.0..200.0).contains(&cm[0]), "stature {}", cm[0]);
    assert!(
        cm[2] > 0.3 * cm[0] && cm[2] < 0.6 * cm[0],
        "crotch height {}",
        cm[2]
    );
    for (name, girth) in lie_shapes::app::MEASUREMENT_NAMES[4..].iter().zip(&cm[4..]) {
        assert!((50.0..140.0).contains(girth), "{name} {girth}");
    }
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    encoder.write_all(bytes).expect("in memory");
    encoder.finish().expect("in memory")
}

#[test]
fn gzipped_targets_are_read_and_bombs_refused() {
    let gz = "x.target.gz".as_ref();
    let target = Target::from_bytes(&gzip(b"# c\n7 0.5 -1 2\n"), gz).unwrap();
    assert_eq!(target.indices, vec![7]);
    assert_eq!(target.offsets, vec![Vector3::new(0.5, -1.0, 2.0)]);
    // One byte past the cap, compressed to about 65 kB: refused, not read.
    let bomb = gzip(&vec![b'\n'; Target::MAX_TEXT_BYTES as usize + 1]);
    assert!(bomb.len() < 100_000);
    let err = Target::from_bytes(&bomb, gz).unwrap_err();
    assert!(matches!(err, MakeHumanError::Io { .. }));
    assert!(
        err.to_string().contains("decompresses to more than"),
        "{err}"
    );
    // Exactly at the cap is accepted (blank lines parse to an empty target).
    let full = gzip(&vec![b'\n'; Target::MAX_TEXT_BYTES as usize]);
    assert!(Target::from_bytes(&full, gz).unwrap().indices.is_empty());
    // Corrupt streams, truncated streams and non-UTF-8 text name the file.
    let valid = gzip(b"1 0 0 0\n");
    for bad in [
        &b"not gzip"[..],
        &valid[..valid.len() / 2],
        &gzip(&[0xff, 0xfe]),
    ] {
        let err = Target::from_bytes(bad, gz).unwrap_err();
        assert!(err.to_string().starts_with("x.target.gz"), "{err}");
    }
    assert!(Target::from_bytes(&[0xff], "x.target".as_ref()).is_err());
}

/// The set that `scripts/fetch-assets.sh` assembles from the package index
/// builds the same bodies as the shared assets, bit for bit: the base mesh
/// and rig files are the same bytes, and every target holds the same
/// three-decimal numbers (the fetched ones are int16 thousandths written back
/// with three decimals, so each parses to the same f64), applied in the same
/// (sorted) order. All 19,158 vertices are compared, the helpers' too (they
/// place the rig's joints). `.ci/run` assembles the set and runs this test
/// under `LIE_SHAPES_REQUIRE_DATA`, where a missing set fails.
#[test]
fn fetched_assets_build_the_same_bodies_as_the_shared_ones_bit_for_bit() {
    let (Some(shared), Some(fetched)) = (common::makehuman_dir(), common::fetched_assets_dir())
    else {
        return;
    };
    let (shared_assets, fetched_assets) = (
        Assets::load(&shared).unwrap(),
        Assets::load(&fetched).unwrap(),
    );
    assert_eq!(
        fetched_assets.macro_target_count(),
        shared_assets.macro_target_count()
    );
    assert_eq!(
        fetched_assets.measure_names(),
        shared_assets.measure_names()
    );
    assert_eq!(
        fetched_assets.base().triangles(),
        shared_assets.base().triangles()
    );
    let bits = |vertices: &[Vector3<f64>]| -> Vec<[u64; 3]> {
        vertices
            .iter()
            .map(|v| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
            .collect()
    };
    assert!(bits(fetched_assets.base_vertices()) == bits(shared_assets.base_vertices()));
    let table = read_parameters(&shared.join("reference/population-500-params.csv")).unwrap();
    for (id, parameters) in table.iter().enumerate() {
        let (a, b) = (
            shared_assets.full_vertices(parameters, id).unwrap(),
            fetched_assets.full_vertices(parameters, id).unwrap(),
        );
        assert_eq!(a.len(), b.len());
        if let Some(k) = (0..a.len()).find(|&k| bits(&a[k..=k]) != bits(&b[k..=k])) {
            panic!(
                "body {id}, vertex {k}: shared {:?} but fetched {:?} (off by {:e} dm)",
                a[k].as_slice(),
                b[k].as_slice(),
                (a[k] - b[k]).amax()
            );
        }
    }
    eprintln!(
        "fetched and shared assets: {} bodies agree bit for bit",
        table.len()
    );
}

#[test]
fn the_data_switch_reads_the_usual_spellings_and_refuses_others() {
    for yes in ["1", "true", "TRUE", "yes", "Yes", " on "] {
        assert_eq!(common::parse_switch(yes), Ok(true), "{yes:?}");
    }
    for no in ["", "0", "false", "No", "off"] {
        assert_eq!(common::parse_switch(no), Ok(false), "{no:?}");
    }
    for nonsense in ["2", "ture", "y e s", "required"] {
        let message = common::parse_switch(nonsense).unwrap_err();
        assert!(message.contains(&format!("{nonsense:?}")), "{message}");
    }
}
