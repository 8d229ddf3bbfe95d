//! The application: MakeHuman bodies, body measurements, pictures, the
//! experiments of the paper's Section 4 and the pieces of the `lie-bodies`
//! program.
//!
//! Behind the `app` feature (on by default). A library user who needs only
//! meshes, deformations, reconstruction and the shape model depends on
//! `lie-shapes` with `default-features = false` (and `features =
//! ["parallel"]` for rayon), and compiles none of this module's dependencies
//! (clap, indicatif, png, flate2, plotters, the fonts).

mod canvas;
pub mod cli;
mod csv_table;
pub mod data;
pub mod error;
pub mod experiment;
mod factored_report;
pub mod limits;
pub mod makehuman;
mod measure;
pub mod output;
pub mod pipeline;
pub mod plan;
mod plot;
pub mod pose_sweep;
mod posed_measures;
mod posed_report;
mod regression;
mod render;
mod report;
pub mod reproduce;
mod sizes;

pub use canvas::{Canvas, Colour};
pub use measure::{Landmarks, MEASUREMENT_NAMES, Measurements};
pub use plot::{MIN_CHART_SIZE, Panel, Scale, Series, line_chart, panel_chart};
pub use posed_measures::{
    MidpointChange, OrientationFlips, enclosed_volume, halfway_meshes, midpoint_change,
    orientation_flips,
};
pub use regression::{fit_linear, predict_linear};
pub use render::{View, bounds_of, render, sheet};
