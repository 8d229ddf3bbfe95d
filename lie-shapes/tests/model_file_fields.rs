//! The model-file reader behind the checksum: every encoding and metric saved
//! and read back, version-1 files, and one corruption of each field, re-signed
//! so that the reader's checks (not the checksum) must refuse it with the
//! error that names the field.

mod common;
mod model_file;

use common::{octahedron, octahedron_family};
use lie_groups::Metric;
use lie_shapes::{Encoding, ModelError, ModelFileError, ModelOptions, ShapeModel};
use lie_stats::ComponentCount;
use model_file::{Layout, diagonal_metric, patched, signed, spliced, unsigned};

fn fit(encoding: Encoding, metric: Metric<f64>) -> ShapeModel {
    let options = ModelOptions {
        metric,
        ..ModelOptions::new(encoding, ComponentCount::Count(2))
    };
    common::fit_with(&octahedron(1.0), &octahedron_family(6), &options).unwrap()
}

/// The metrics each encoding is saved with: all three kinds, the diagonal
/// one with a weight per coordinate of a triangle.
fn metrics(encoding: Encoding) -> Vec<Metric<f64>> {
    let per_triangle = encoding.tangent_dimension(1);
    let weights: Vec<f64> = (0..per_triangle).map(|i| 0.5 + 0.25 * i as f64).collect();
    vec![
        Metric::frobenius(),
        Metric::coordinate(),
        Metric::diagonal(weights).unwrap(),
    ]
}

/// The same model: encoding, metric, variances and what it synthesizes and
/// projects, bit for bit.
fn assert_same(a: &ShapeModel, b: &ShapeModel, what: &str) {
    assert_eq!(a.encoding(), b.encoding(), "{what}");
    assert_eq!(a.metric(), b.metric(), "{what}");
    assert_eq!(a.template(), b.template(), "{what}");
    assert_eq!(a.eigenvalues(), b.eigenvalues(), "{what}");
    assert_eq!(
        a.total_variance().to_bits(),
        b.total_variance().to_bits(),
        "{what}"
    );
    assert_eq!(
        a.synthesize(&[0.3, -0.2]).unwrap(),
        b.synthesize(&[0.3, -0.2]).unwrap(),
        "{what}"
    );
    let mesh = &octahedron_family(6)[3];
    assert_eq!(a.project(mesh).unwrap(), b.project(mesh).unwrap(), "{what}");
}

#[test]
fn every_encoding_and_metric_is_saved_and_read_back() {
    for encoding in Encoding::ALL {
        for metric in metrics(encoding) {
            let what = format!("{} / {}", encoding.name(), metric.kind_name());
            let model = fit(encoding, metric);
            let bytes = model.to_bytes();
            let back = ShapeModel::from_bytes(&bytes).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_same(&model, &back, &what);
            assert_eq!(back.to_bytes(), bytes, "{what}");
            let saved = ShapeModel::saved_size(
                encoding,
                model.metric(),
                model.template().vertex_count(),
                model.template().triangle_count(),
                model.component_count(),
            );
            assert_eq!(saved, bytes.len() as u128, "{what}");
        }
    }
}

#[test]
fn version_1_files_are_read_with_the_frobenius_metric() {
    for encoding in Encoding::ALL {
        let model = fit(encoding, Metric::frobenius());
        let bytes = model.to_bytes();
        let layout = Layout::of(&bytes);
        assert_eq!(bytes[layout.metric], 0, "Frobenius is metric kind 0");
        // Version 1: no metric byte.
        let mut body = unsigned(&bytes);
        body[8..12].copy_from_slice(&1u32.to_le_bytes());
        body.remove(layout.metric);
        let old = ShapeModel::from_bytes(&signed(body)).unwrap();
        assert_same(&model, &old, encoding.name());
        // A version-1 file of a model fitted in another metric says
        // Frobenius: a version-2 reader must not read its metric byte.
        let coordinate = fit(encoding, Metric::coordinate()).to_bytes();
        let mut body = unsigned(&coordinate);
        body[8..12].copy_from_slice(&1u32.to_le_bytes());
        body.remove(layout.metric);
        match ShapeModel::from_bytes(&signed(body)) {
            Ok(read) => assert_eq!(read.metric(), &Metric::frobenius()),
            // Where the two metrics differ (the Lie encoding), components
            // orthonormal in the coordinate metric are not in the Frobenius
            // one the reader took: refused.
            Err(ModelError::File {
                problem: ModelFileError::NotOrthonormal { .. },
                ..
            }) => assert_eq!(encoding, Encoding::Lie),
            Err(e) => panic!("{}: {e}", encoding.name()),
        }
    }
}

fn u64_bytes(v: u64) -> [u8; 8] {
    v.to_le_bytes()
}

fn f64_bytes(v: f64) -> [u8; 8] {
    v.to_le_bytes()
}

fn f64_at(bytes: &[u8], at: usize) -> f64 {
    f64::from_le_bytes(bytes[at..at + 8].try_into().unwrap())
}

/// The reader's problem with `bytes` (which must be refused), or what it did
/// instead.
fn problem(bytes: &[u8]) -> Result<ModelFileError, String> {
    match ShapeModel::from_bytes(bytes) {
        Err(ModelError::File {
            path: None,
            problem,
        }) => Ok(problem),
        Err(other) => Err(format!("another error: {other}")),
        Ok(_) => Err("accepted".into()),
    }
}

#[test]
fn every_field_is_checked_behind_a_valid_checksum() {
    let lie = fit(Encoding::Lie, Metric::frobenius()).to_bytes();
    let euclidean = fit(Encoding::SumnerPopovic, Metric::frobenius()).to_bytes();
    let l = Layout::of(&lie);
    let e = Layout::of(&euclidean);
    let [n, m, d, k] = l.counts;
    assert_eq!((n, m, d, k), (6, 8, 48, 2));
    type Check = fn(&ModelFileError) -> bool;
    let cases: Vec<(&str, Vec<u8>, Check)> = vec![
        ("encoding 7", patched(&lie, l.encoding, &[7]), |p| {
            matches!(p, ModelFileError::UnknownEncoding(7))
        }),
        ("metric 5", patched(&lie, l.metric, &[5]), |p| {
            matches!(p, ModelFileError::UnknownMetric(5))
        }),
        ("version 3", patched(&lie, 8, &3u32.to_le_bytes()), |p| {
            matches!(p, ModelFileError::Version { found: 3 })
        }),
        (
            "5 weights, which do not divide 48",
            spliced(&lie, l.metric, 1, &diagonal_metric(&[1.0; 5])),
            |p| {
                matches!(
                    p,
                    ModelFileError::WeightCount {
                        weights: 5,
                        dimension: 48
                    }
                )
            },
        ),
        (
            "a negative weight",
            spliced(
                &lie,
                l.metric,
                1,
                &diagonal_metric(&[1.0, -1.0, 1.0, 1.0, 1.0, 1.0]),
            ),
            |p| matches!(p, ModelFileError::MetricWeights(_)),
        ),
        (
            "no weights",
            spliced(&lie, l.metric, 1, &diagonal_metric(&[])),
            |p| matches!(p, ModelFileError::MetricWeights(_)),
        ),
        (
            "a NaN weight",
            spliced(&lie, l.metric, 1, &diagonal_metric(&[f64::NAN; 6])),
            |p| {
                matches!(
                    p,
                    ModelFileError::NonFinite {
                        what: "metric weights",
                        ..
                    }
                )
            },
        ),
        (
            "a weight count of 2^61",
            spliced(
                &lie,
                l.metric,
                1,
                &[&[2u8][..], &u64_bytes(1 << 61)].concat(),
            ),
            |p| {
                matches!(
                    p,
                    ModelFileError::TooLarge { .. } | ModelFileError::Truncated { .. }
                )
            },
        ),
        (
            "a vertex count of 2^62",
            patched(&lie, l.vertex_count, &u64_bytes(1 << 62)),
            |p| {
                matches!(
                    p,
                    ModelFileError::TooLarge {
                        what: "vertex count",
                        ..
                    } | ModelFileError::Truncated { .. }
                )
            },
        ),
        (
            "one vertex fewer",
            patched(&lie, l.vertex_count, &u64_bytes(5)),
            |p| matches!(p, ModelFileError::Template(_)),
        ),
        (
            "a NaN template vertex",
            patched(&lie, l.vertices + 8, &f64_bytes(f64::NAN)),
            |p| {
                matches!(
                    p,
                    ModelFileError::NonFinite {
                        what: "template vertices",
                        ..
                    }
                )
            },
        ),
        (
            "a triangle's corner 99 of 6 vertices",
            patched(&lie, l.triangles + 4, &99u32.to_le_bytes()),
            |p| matches!(p, ModelFileError::Template(_)),
        ),
        (
            "vertex 2 on vertex 0 (a degenerate template)",
            patched(&lie, l.vertices + 48, &lie[l.vertices..l.vertices + 24]),
            |p| matches!(p, ModelFileError::DegenerateTemplate(_)),
        ),
        (
            "tangent dimension 54 for 8 triangles in G_T",
            patched(&lie, l.dimension, &u64_bytes(54)),
            |p| {
                matches!(
                    p,
                    ModelFileError::TangentDimension {
                        found: 54,
                        expected: 48,
                        triangles: 8
                    }
                )
            },
        ),
        (
            "tangent dimension 48 for 8 triangles of matrices",
            patched(&euclidean, e.dimension, &u64_bytes(48)),
            |p| {
                matches!(
                    p,
                    ModelFileError::TangentDimension {
                        found: 48,
                        expected: 72,
                        ..
                    }
                )
            },
        ),
        (
            "49 components in a dimension of 48",
            patched(&lie, l.component_count, &u64_bytes(49)),
            |p| {
                matches!(
                    p,
                    ModelFileError::TooManyComponents {
                        components: 49,
                        dimension: 48
                    }
                )
            },
        ),
        (
            "a component count of 2^62",
            patched(&lie, l.component_count, &u64_bytes(1 << 62)),
            |p| matches!(p, ModelFileError::TooManyComponents { .. }),
        ),
        (
            "a negative total variance",
            patched(&lie, l.total, &f64_bytes(-1.0)),
            |p| matches!(p, ModelFileError::Variances(_)),
        ),
        (
            "an infinite total variance",
            patched(&lie, l.total, &f64_bytes(f64::INFINITY)),
            |p| {
                matches!(
                    p,
                    ModelFileError::NonFinite {
                        what: "total variance",
                        ..
                    }
                )
            },
        ),
        (
            "a negative eigenvalue",
            patched(&lie, l.eigenvalues + 8, &f64_bytes(-1e-3)),
            |p| matches!(p, ModelFileError::Variances(_)),
        ),
        (
            "eigenvalues that increase",
            patched(
                &lie,
                l.eigenvalues + 8,
                &f64_bytes(2.0 * f64_at(&lie, l.eigenvalues)),
            ),
            |p| matches!(p, ModelFileError::Variances(_)),
        ),
        (
            "eigenvalues summing to more than the total",
            patched(&lie, l.total, &f64_bytes(0.5 * f64_at(&lie, l.eigenvalues))),
            |p| matches!(p, ModelFileError::Variances(_)),
        ),
        (
            "a mean rotation that is not one",
            patched(&lie, l.mean + 8 * 12 * 3, &f64_bytes(3.0)),
            |p| matches!(p, ModelFileError::Mean { triangle: 3, .. }),
        ),
        (
            "a mean scale of 0",
            patched(&lie, l.mean + 8 * (12 * 5 + 11), &f64_bytes(0.0)),
            |p| matches!(p, ModelFileError::Mean { triangle: 5, .. }),
        ),
        (
            "a NaN in the Euclidean mean",
            patched(&euclidean, e.mean + 16, &f64_bytes(f64::NAN)),
            |p| matches!(p, ModelFileError::NonFinite { what: "mean", .. }),
        ),
        (
            "an infinite component coordinate",
            patched(&lie, l.components + 8 * 50, &f64_bytes(f64::NEG_INFINITY)),
            |p| {
                matches!(
                    p,
                    ModelFileError::NonFinite {
                        what: "components",
                        ..
                    }
                )
            },
        ),
        (
            "a byte after the last field",
            spliced(&lie, l.checksum, 0, &[0]),
            |p| matches!(p, ModelFileError::Trailing(1)),
        ),
        (
            "one component's coordinates missing",
            spliced(&lie, l.components, 8 * d, &[]),
            |p| matches!(p, ModelFileError::Truncated { .. }),
        ),
    ];
    let mut failures = Vec::new();
    for (case, bytes, check) in &cases {
        let found = match problem(bytes) {
            Ok(found) => found,
            Err(what) => {
                failures.push(format!("{case}: {what}"));
                continue;
            }
        };
        if !check(&found) {
            failures.push(format!("{case}: {found:?} ({found})"));
        }
        // Behind a path, the message names the file.
        let message = ModelError::File {
            path: Some("m.lsm".into()),
            problem: found,
        }
        .to_string();
        assert!(message.starts_with("m.lsm: "), "{message}");
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    // The unchanged bytes load: every case above is its corruption alone.
    assert!(ShapeModel::from_bytes(&signed(unsigned(&lie))).is_ok());
    assert!(ShapeModel::from_bytes(&signed(unsigned(&euclidean))).is_ok());
}

/// `file`'s component `index` (of dimension `d`).
fn component(file: &[u8], l: &Layout, index: usize) -> Vec<f64> {
    let d = l.counts[2];
    (0..d)
        .map(|j| f64_at(file, l.components + 8 * (index * d + j)))
        .collect()
}

/// `file` with component `index` replaced by `values`, re-signed.
fn with_component(file: &[u8], l: &Layout, index: usize, values: &[f64]) -> Vec<u8> {
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    patched(file, l.components + 8 * index * l.counts[2], &bytes)
}

#[test]
fn components_that_are_not_orthonormal_are_refused_naming_them() {
    for encoding in [Encoding::Lie, Encoding::SumnerPopovic] {
        for metric in metrics(encoding) {
            let what = format!("{} / {}", encoding.name(), metric.kind_name());
            let file = fit(encoding, metric).to_bytes();
            let l = Layout::of(&file);
            let (first, second) = (component(&file, &l, 0), component(&file, &l, 1));
            // Component 1 moved by 1e-6 of component 0: their inner product
            // is 1e-6, about 1e7 times the tolerance at d = 48.
            let moved: Vec<f64> = second
                .iter()
                .zip(&first)
                .map(|(b, a)| b + 1e-6 * a)
                .collect();
            let found = problem(&with_component(&file, &l, 1, &moved));
            assert!(
                matches!(
                    found,
                    Ok(ModelFileError::NotOrthonormal {
                        first: 0,
                        second: 1,
                        ..
                    })
                ),
                "{what}: {found:?}"
            );
            let message = ModelError::File {
                path: Some("m.lsm".into()),
                problem: found.unwrap(),
            }
            .to_string();
            assert!(
                message.starts_with("m.lsm: components 0 and 1: their inner product"),
                "{what}: {message}"
            );
            // Component 0 lengthened by 1e-6: its squared norm is 1 + 2e-6.
            let longer: Vec<f64> = first.iter().map(|a| a * (1.0 + 1e-6)).collect();
            let found = problem(&with_component(&file, &l, 0, &longer));
            assert!(
                matches!(
                    found,
                    Ok(ModelFileError::NotOrthonormal {
                        first: 0,
                        second: 0,
                        ..
                    })
                ),
                "{what}: {found:?}"
            );
            // Rewritten unchanged, the components load.
            assert!(ShapeModel::from_bytes(&with_component(&file, &l, 1, &second)).is_ok());
        }
    }
    // A Frobenius fit's components read with another metric (six weights
    // that divide the dimension) are not orthonormal in it.
    let lie = fit(Encoding::Lie, Metric::frobenius()).to_bytes();
    let l = Layout::of(&lie);
    let six = spliced(
        &lie,
        l.metric,
        1,
        &diagonal_metric(&[1.0, 2.0, 1.0, 2.0, 1.0, 2.0]),
    );
    assert!(
        matches!(problem(&six), Ok(ModelFileError::NotOrthonormal { .. })),
        "{:?}",
        problem(&six)
    );
}

#[test]
fn a_model_the_reader_accepts_never_panics_later() {
    // Six weights for a Lie model (one per coordinate of a triangle's
    // tangent): accepted, and projection and synthesis work.
    let six = Metric::diagonal(vec![1.0, 2.0, 1.0, 2.0, 1.0, 2.0]).unwrap();
    let lie = fit(Encoding::Lie, six).to_bytes();
    let model = ShapeModel::from_bytes(&lie).unwrap();
    assert!(model.project(&octahedron_family(6)[2]).is_ok());
    assert!(model.synthesize(&[0.1, 0.1]).is_ok());
    let loaded = ShapeModel::load("no/such/model.lsm".as_ref()).unwrap_err();
    assert!(loaded.to_string().contains("no/such/model.lsm"), "{loaded}");
}
