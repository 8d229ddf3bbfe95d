//! NaN and infinity in every float argument of the application's public API
//! (behind the `app` feature): regression, drawing, body parameters and the
//! reproduce options get typed errors or draw nothing; nothing panics.
#![cfg(feature = "app")]

mod common;

use common::octahedron;
use lie_groups::testing::strategies::non_finite;
use lie_shapes::LengthUnit;
use lie_shapes::app::error::{ExperimentError, ReproduceError};
use lie_shapes::app::makehuman::{BodyParameters, MakeHumanError, write_parameters};
use lie_shapes::app::pipeline::reproduce;
use lie_shapes::app::reproduce::ReproduceOptions;
use lie_shapes::app::{Canvas, Series, View, fit_linear, line_chart, predict_linear, render};
use nalgebra::Vector3;
use proptest::prelude::*;
use std::sync::OnceLock;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn regression_refuses_non_finite_data(row in 0usize..4, column in 0usize..2, value in non_finite()) {
        let mut x: Vec<Vec<f64>> = (0..4).map(|i| vec![i as f64, (i * i) as f64]).collect();
        let y = vec![1.0, 2.0, 5.0, 10.0];
        assert!(fit_linear(&x, &y).is_some());
        let mut bad_y = y.clone();
        bad_y[row] = value;
        assert!(fit_linear(&x, &bad_y).is_none());
        x[row][column] = value;
        assert!(fit_linear(&x, &y).is_none());
        assert_eq!(predict_linear(&[1.0, 2.0, 3.0], &[1.0, value]), None);
        assert_eq!(predict_linear(&[1.0, value, 3.0], &[1.0, 1.0]), None);
        // Unit conversion is plain arithmetic: it propagates.
        assert!(!LengthUnit::Decimetre.to_millimetres(value).is_finite());
    }

    #[test]
    fn drawing_skips_what_it_cannot_place(index in 0usize..4, value in non_finite()) {
        let mut canvas = Canvas::new(16, 16, [255; 3]);
        let mut ends = [2.0, 3.0, 12.0, 9.0];
        ends[index] = value;
        canvas.line((ends[0], ends[1]), (ends[2], ends[3]), [0; 3]);
        assert!((0..16).all(|x| (0..16).all(|y| canvas.pixel(x, y) == [255; 3])), "a non-finite line drew pixels");
        let mut points = vec![(0.0, 1.0), (1.0, 2.0), (2.0, 1.5)];
        points[index % 3].1 = value;
        let chart = line_chart("t", "x", "y", &[Series { name: "s".into(), points }], 200, 120);
        assert_eq!((chart.width(), chart.height()), (200, 120));
        let mesh = octahedron(1.0);
        let mut low = [-1.0, -1.0, -1.0];
        low[index % 3] = value;
        let image = render(&mesh, View::Front, 24, 24, (Vector3::from(low), Vector3::repeat(1.0)));
        assert_eq!(image.width(), 24);
    }

    #[test]
    fn body_parameters_name_the_body(field in 0usize..13, value in non_finite()) {
        let mut p = BodyParameters::average();
        p.measures.push(("measure-waist-circ".into(), 0.2));
        let good = p.clone();
        let slot = match field {
            0 => &mut p.gender,
            1 => &mut p.age,
            2 => &mut p.years,
            3 => &mut p.muscle,
            4 => &mut p.weight,
            5 => &mut p.height,
            6 => &mut p.proportions,
            7 => &mut p.cupsize,
            8 => &mut p.firmness,
            9 => &mut p.african,
            10 => &mut p.asian,
            11 => &mut p.caucasian,
            _ => &mut p.measures[0].1,
        };
        *slot = value;
        let table = vec![good, p.clone()];
        let path = std::env::temp_dir().join(format!("lie-shapes-nonfinite-{}-{field}.csv", std::process::id()));
        let written = write_parameters(&path, &table);
        assert!(matches!(written, Err(MakeHumanError::BadParameter { body: 1, .. })), "{written:?}");
        assert!(!path.exists(), "a refused table was written");
        if let Some(dir) = common::makehuman_dir() {
            let assets = assets(&dir);
            let body = assets.body(&p, 4);
            assert!(matches!(body, Err(MakeHumanError::BadParameter { body: 4, .. })), "{body:?}");
        }
    }

    #[test]
    fn reproduce_options(which in 0usize..2, value in non_finite()) {
        let mut options = ReproduceOptions {
            data: "/nonexistent".into(),
            ..ReproduceOptions::default()
        };
        options.experiment.out = std::env::temp_dir().join("lie-shapes-nonfinite-reproduce");
        if which == 0 {
            options.experiment.test_fraction = value;
        } else {
            options.experiment.sigmas = value;
        }
        assert!(matches!(
            reproduce(&options),
            Err(ReproduceError::Experiment(ExperimentError::Option(_)))
        ));
    }
}

fn assets(dir: &std::path::Path) -> &'static lie_shapes::app::makehuman::Assets {
    static ASSETS: OnceLock<lie_shapes::app::makehuman::Assets> = OnceLock::new();
    ASSETS.get_or_init(|| lie_shapes::app::makehuman::Assets::load(dir).expect("assets load"))
}
