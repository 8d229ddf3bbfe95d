//! The experiment's report, `report.md`.

use super::{ExperimentError, ExperimentOptions, Population};
use crate::Encoding;
use lie_stats::TangentStorage;
use std::fmt::Write as _;

/// The total variance of each encoding's matrices over all meshes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Variance {
    pub(crate) lie: f64,
    pub(crate) regularized: f64,
    pub(crate) sumner_popovic: f64,
}

pub(crate) struct ReportData<'a> {
    pub(crate) population: &'a Population,
    pub(crate) n_train: usize,
    pub(crate) variance: Variance,
    pub(crate) methods: &'a [Encoding],
    pub(crate) table: &'a [(usize, Vec<(f64, f64)>)],
    pub(crate) flips: &'a [(usize, Vec<(usize, usize)>)],
    pub(crate) splits: (usize, usize),
    pub(crate) requested_components: &'a [usize],
    /// How the fits held the population.
    pub(crate) route: crate::FitRoute,
    /// Meshes the streamed route kept in memory from their first making or
    /// reading.
    pub(crate) kept_meshes: usize,
    pub(crate) max_components: usize,
    pub(crate) regression: Option<&'a [Vec<Vec<f64>>]>,
    pub(crate) regression_ks: &'a [usize],
    pub(crate) geodesic_ends: (&'a str, &'a str),
    /// Figure 4's directions (at most five; none without PGA (Lie)).
    pub(crate) figure4_directions: usize,
    pub(crate) eigen_share: Vec<f64>,
}

/// `x` with `decimals` decimals, or in exponent form beyond 1e15 (where the
/// fixed form would print every digit of a huge number).
///
/// # Example
///
/// ```ignore
/// assert_eq!(fixed(1.23456, 3), "1.235");
/// assert_eq!(fixed(2.5e300, 3), "2.500e300");
/// ```
pub(crate) fn fixed(x: f64, decimals: usize) -> String {
    if x.abs() < 1e15 {
        format!("{x:.decimals$}")
    } else {
        format!("{x:.decimals$e}")
    }
}

impl ReportData<'_> {
    /// The first number of the report that is not finite, named: a report
    /// never holds one (the steps before name the mesh or column; this is
    /// the last guard).
    fn first_non_finite(&self) -> Option<String> {
        let v = self.variance;
        let mut numbers: Vec<(String, f64)> = vec![
            ("the Lie-encoded matrices' total variance".into(), v.lie),
            (
                "the regularized matrices' total variance".into(),
                v.regularized,
            ),
            (
                "the Sumner-Popovic matrices' total variance".into(),
                v.sumner_popovic,
            ),
            (
                "the variance ratio (regularized / Lie)".into(),
                v.regularized / v.lie,
            ),
            (
                "the variance ratio (Sumner-Popovic / Lie)".into(),
                v.sumner_popovic / v.lie,
            ),
        ];
        for (k, row) in self.table {
            for (method, (train, held)) in self.methods.iter().zip(row) {
                numbers.push((
                    format!("Table 1, k = {k}, {} (training)", method.name()),
                    *train,
                ));
                numbers.push((
                    format!("Table 1, k = {k}, {} (held out)", method.name()),
                    *held,
                ));
            }
        }
        for (method, share) in self.methods.iter().zip(&self.eigen_share) {
            numbers.push((format!("{}'s variance share", method.name()), *share));
        }
        if let (Some(errors), Some(targets)) = (self.regression, &self.population.targets) {
            for (method, per_k) in self.methods.iter().zip(errors) {
                for (k, row) in self.regression_ks.iter().zip(per_k) {
                    for (name, e) in targets.names.iter().zip(row) {
                        numbers.push((
                            format!("Figure 6, `{name}`, k = {k}, {}", method.name()),
                            *e,
                        ));
                    }
                }
            }
        }
        numbers
            .into_iter()
            .find(|(_, x)| !x.is_finite())
            .map(|(what, x)| format!("{what} is {x}"))
    }
}

/// The report's sentence on the fits' route: held (exact) or streamed
/// (sketched, with its sketch), and why.
fn route_text(options: &ExperimentOptions, route: crate::FitRoute, kept: usize) -> String {
    let mut how = match route {
        crate::FitRoute::Held => {
            "held: every training mesh's tangent data in memory, the exact PGA".to_string()
        }
        crate::FitRoute::Blocked { columns } => format!(
            "streamed: the meshes made or read again on every pass, the exact fit in bounded memory (the Karcher mean a block of triangles of every mesh at a time, PGA with {columns} meshes' tangents held at a time; the population is small enough that this takes no more passes than the sketch)"
        ),
        crate::FitRoute::Sketched(sketch) => format!(
            "streamed: the meshes made or read again on every pass, the Karcher mean by passes with Newton steps (docs/math.md section 14c) and the sketched PGA ({} extra columns, {} power iterations, seed {}; docs/math.md section 14a bounds its error)",
            sketch.oversampling, sketch.power_iterations, sketch.seed
        ),
    };
    if kept > 0 {
        let _ = write!(
            how,
            "; the first {kept} meshes kept in memory from when they were first made or read ({} MB at most)",
            super::KEPT_MESH_BYTES >> 20
        );
    }
    match options.route_note.as_str() {
        "" => how,
        note => format!("{how}. Route {note}"),
    }
}

/// The report's header and sections 1 to 5, refused if a number in them
/// is not finite.
///
/// # Errors
/// [`ExperimentError::NonFinite`] naming the first number out of range.
pub(crate) fn sections(
    options: &ExperimentOptions,
    d: &ReportData<'_>,
) -> Result<String, ExperimentError> {
    if let Some(what) = d.first_non_finite() {
        return Err(ExperimentError::NonFinite(format!(
            "the report would hold a number out of the floating-point range: {what}"
        )));
    }
    let mut r = String::new();
    let n = d.population.meshes.len();
    let _ = writeln!(r, "# Lie Bodies on a population of registered meshes\n");
    let _ = writeln!(r, "Command: `{}`  ", options.command);
    let _ = writeln!(
        r,
        "Data: {} ({n} meshes, {} for fitting, {} held out; unit: {}; tangent data stored in {})\n",
        d.population.source,
        d.n_train,
        n - d.n_train,
        d.population.unit.name(),
        match options.storage {
            TangentStorage::F32 => "f32",
            _ => "f64",
        }
    );
    let _ = writeln!(r, "Fits: {}\n", route_text(options, d.route, d.kept_meshes));
    variance_section(&mut r, d, n);
    table_section(&mut r, d);
    regression_section(&mut r, d);
    figure4_section(&mut r, options, d.figure4_directions);
    let _ = writeln!(
        r,
        "## 5. A geodesic between two held-out meshes, `{}` and `{}` (t < 0 and t > 1 extrapolate)\n\n![geodesic](geodesic_path.png)\n\nMeshes: `meshes/geodesic_t*.obj`.\n",
        d.geodesic_ends.0, d.geodesic_ends.1
    );
    Ok(r)
}

fn figure4_section(r: &mut String, options: &ExperimentOptions, directions: usize) {
    let _ = writeln!(
        r,
        "## 4. Figure 4: the mean and +-{} standard deviations along the first {} PGA directions\n",
        options.sigmas,
        match directions {
            0 | 5 => "five".to_string(),
            1 => "one".to_string(),
            n => n.to_string(),
        }
    );
    if directions > 0 {
        let _ = writeln!(
            r,
            "![Figure 4](figure4_directions.png)\n\nMeshes: `meshes/mean.obj`, `meshes/direction*_*.obj`.\n"
        );
    } else {
        let _ = writeln!(
            r,
            "Skipped: PGA (Lie) is not among the methods (`--methods`).\n"
        );
    }
}

/// The report's last section: seconds per stage, the peak memory and the
/// threads.
pub(crate) fn timings_section(timings: &[(String, f64)], peak: Option<f64>) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "## Timings\n\n| stage | seconds |\n|---|---|");
    for (stage, s) in timings {
        let _ = writeln!(r, "| {stage} | {s:.2} |");
    }
    let total: f64 = timings.iter().map(|t| t.1).sum();
    let _ = writeln!(r, "| **total** | **{total:.2}** |");
    let _ = writeln!(
        r,
        "\nPeak memory: {}; threads: {}.",
        peak.map_or("unknown".into(), |p| format!("{p:.0} MB")),
        rayon::current_num_threads()
    );
    r
}

fn variance_section(r: &mut String, d: &ReportData<'_>, n: usize) {
    let v = d.variance;
    let _ = writeln!(
        r,
        "## 1. Variance of the deformation matrices (all {n} meshes)\n"
    );
    let _ = writeln!(
        r,
        "| deformations | total variance in R^(3x3), summed over triangles |\n|---|---|"
    );
    let _ = writeln!(
        r,
        "| regularized (Balan), the paper's Euclidean baseline | {} |",
        fixed(v.regularized, 6)
    );
    let _ = writeln!(
        r,
        "| Sumner-Popovic gradients (Euclidean) | {} |",
        fixed(v.sumner_popovic, 6)
    );
    let _ = writeln!(r, "| Lie-encoded `R R_X^T A S R_X` | {} |", fixed(v.lie, 6));
    let ratio = v.regularized / v.lie;
    let sp_ratio = v.sumner_popovic / v.lie;
    let _ = writeln!(
        r,
        "\nRatio Euclidean / Lie: **{}** for the regularized baseline (the paper, on CAESAR scans: 1.68), {} for Sumner-Popovic.",
        fixed(ratio, 3),
        fixed(sp_ratio, 3)
    );
    for (name, value) in [("regularized", ratio), ("Sumner-Popovic", sp_ratio)] {
        if value < 1.0 {
            let _ = writeln!(
                r,
                "The {name} matrices vary *less* than the Lie ones here: against that baseline the paper's claim does not hold on this data."
            );
        }
    }
}

fn table_section(r: &mut String, d: &ReportData<'_>) {
    let _ = writeln!(
        r,
        "\n## 2. Table 1: mean edge RMS reconstruction error (mm)\n"
    );
    if d.table.is_empty() {
        let _ = writeln!(
            r,
            "Skipped: none of the requested component counts ({:?}) is at most the {} directions that {} training meshes give.\n",
            d.requested_components, d.max_components, d.n_train
        );
        return;
    }
    let _ = writeln!(
        r,
        "Measured on {} training and {} held-out meshes (`--table-bodies`); the same solver, components and units for all methods.\n",
        d.splits.0, d.splits.1
    );
    let dropped: Vec<String> = d
        .requested_components
        .iter()
        .filter(|&&k| k > d.max_components)
        .map(ToString::to_string)
        .collect();
    if !dropped.is_empty() {
        let _ = writeln!(
            r,
            "Left out: {} of the requested counts ({}), more than the {} directions that {} training meshes give.\n",
            if dropped.len() == 1 { "one" } else { "some" },
            dropped.join(", "),
            d.max_components,
            d.n_train
        );
    }
    let _ = write!(r, "| components |");
    for e in d.methods {
        let _ = write!(r, " {} train | {} held out |", e.name(), e.name());
    }
    let _ = write!(r, "\n|---|");
    for _ in d.methods {
        let _ = write!(r, "---|---|");
    }
    let _ = writeln!(r);
    for (k, row) in d.table {
        let _ = write!(r, "| {k} |");
        for (a, b) in row {
            let _ = write!(r, " {} | {} |", fixed(*a, 3), fixed(*b, 3));
        }
        let _ = writeln!(r);
    }
    let column = |e: Encoding| d.methods.iter().position(|&m| m == e);
    if let (Some(pga), Some(baseline)) = (column(Encoding::Lie), column(Encoding::Regularized)) {
        let (wins, total) = d.table.iter().fold((0, 0), |(w, t), (_, row)| {
            (
                w + usize::from(row[pga].0 < row[baseline].0)
                    + usize::from(row[pga].1 < row[baseline].1),
                t + 2,
            )
        });
        let _ = writeln!(
            r,
            "\nPGA (Lie) has the lower error than PCA (regularized, the paper's baseline) in {wins} of {total} cells.\n"
        );
    }
    let _ = writeln!(r, "\n![Table 1](table1.png)\n");
    flips_section(r, d);
}

/// The orientation flips of the held-out reconstructions, per component
/// count and method, and the variance share of the first directions.
fn flips_section(r: &mut String, d: &ReportData<'_>) {
    let _ = writeln!(
        r,
        "Triangles of the held-out reconstructions whose orientation flips (`det Q <= 0` of the model's matrix, or the normal reversed against the original's): count and share.\n"
    );
    let _ = write!(r, "| components |");
    for e in d.methods {
        let _ = write!(r, " {} |", e.name());
    }
    let _ = write!(r, "\n|---|");
    for _ in d.methods {
        let _ = write!(r, "---|");
    }
    let _ = writeln!(r);
    for (k, row) in d.flips {
        let _ = write!(r, "| {k} |");
        for &(flipped, triangles) in row {
            let share = if triangles == 0 {
                0.0
            } else {
                100.0 * flipped as f64 / triangles as f64
            };
            let _ = write!(r, " {flipped} ({share:.3}%) |");
        }
        let _ = writeln!(r);
    }
    let _ = writeln!(r);
    let _ = writeln!(
        r,
        "Share of the variance in the first 10 directions: {}.\n",
        d.methods
            .iter()
            .zip(&d.eigen_share)
            .map(|(e, s)| format!("{} {:.1}%", e.name(), 100.0 * s))
            .collect::<Vec<_>>()
            .join(", ")
    );
}

fn regression_section(r: &mut String, d: &ReportData<'_>) {
    let _ = writeln!(
        r,
        "## 3. Figure 6: predicting the targets from the first k coefficients\n"
    );
    let (Some(errors), Some(targets)) = (d.regression, d.population.targets.as_ref()) else {
        let _ = writeln!(
            r,
            "Skipped: no targets to predict (`--targets` names a table of them).\n"
        );
        return;
    };
    let _ = writeln!(
        r,
        "Linear regression with intercept, fitted on the training meshes; RMS error on the held-out ones.\n"
    );
    let shown: Vec<usize> = [1usize, 5, 10, 20, 40]
        .into_iter()
        .filter(|k| d.regression_ks.contains(k))
        .collect();
    let _ = write!(r, "| target | method |");
    for k in &shown {
        let _ = write!(r, " k={k} |");
    }
    let _ = write!(r, "\n|---|---|");
    for _ in &shown {
        let _ = write!(r, "---|");
    }
    let _ = writeln!(r);
    for (t, name) in targets.names.iter().enumerate() {
        for (m, e) in d.methods.iter().enumerate() {
            let _ = write!(r, "| {name} | {} |", e.name());
            for k in &shown {
                let _ = write!(r, " {} |", fixed(errors[m][k - 1][t], 3));
            }
            let _ = writeln!(r);
        }
    }
    let _ = writeln!(r, "\n![Figure 6](figure6.png)\n");
}

#[cfg(test)]
mod tests {
    use super::fixed;

    #[test]
    fn huge_numbers_are_shown_with_an_exponent() {
        assert_eq!(fixed(1.23456, 3), "1.235");
        assert_eq!(fixed(-999_999_999_999_999.0, 1), "-999999999999999.0");
        assert_eq!(fixed(2.5e300, 3), "2.500e300");
        assert_eq!(fixed(1e15, 2), "1.00e15");
    }

    /// The last guard: a report holding an infinity is refused before
    /// anything is written, naming the number (no input reaches it today:
    /// the steps before refuse first, so only this test shows it works).
    #[test]
    fn a_report_with_a_non_finite_number_is_not_written() {
        use super::{ReportData, Variance, sections};
        use crate::app::error::ExperimentError;
        use crate::app::experiment::Population;
        use crate::app::plan::ExperimentOptions;
        use nalgebra::Vector3;
        let triangle = vec![Vector3::zeros(), Vector3::x(), Vector3::y()];
        let mesh = crate::Mesh::new(triangle, vec![[0, 1, 2]]).unwrap();
        let population = Population {
            template: mesh.clone(),
            meshes: crate::app::experiment::PopulationMeshes::Held(vec![mesh.clone(), mesh]),
            names: vec!["a.obj".into(), "b.obj".into()],
            targets: None,
            unit: crate::LengthUnit::Metre,
            source: "a test".into(),
            template_name: "a.obj".into(),
            files: Vec::new(),
        };
        let out = std::env::temp_dir().join(format!("lie-report-scan-{}", std::process::id()));
        let options = ExperimentOptions {
            out: out.clone(),
            ..ExperimentOptions::default()
        };
        let table = [(1, vec![(0.5, f64::INFINITY)])];
        let data = ReportData {
            population: &population,
            n_train: 1,
            variance: Variance {
                lie: 1.0,
                regularized: 2.0,
                sumner_popovic: 3.0,
            },
            methods: &[crate::Encoding::Lie],
            table: &table,
            flips: &[],
            splits: (1, 1),
            requested_components: &[1],
            route: crate::FitRoute::Held,
            kept_meshes: 0,
            max_components: 1,
            regression: None,
            regression_ks: &[],
            geodesic_ends: ("a.obj", "b.obj"),
            figure4_directions: 0,
            eigen_share: vec![0.5],
        };
        let refused = sections(&options, &data);
        assert!(
            matches!(&refused, Err(ExperimentError::NonFinite(m)) if m.contains("Table 1, k = 1, PGA (Lie) (held out) is inf")),
            "{refused:?}"
        );
        assert!(!out.exists());
    }
}
