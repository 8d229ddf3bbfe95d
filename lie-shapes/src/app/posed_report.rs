//! The posed-bodies part of the report: halfway between two held-out posed
//! bodies, geodesic in `GT^N` against linear in each Euclidean encoding.

use super::experiment::{ExperimentError, Population};
use super::{halfway_meshes, midpoint_change, sheet};
use crate::{Encoding, MeshError};
use std::fmt::Write as _;
use std::path::Path;

/// The encodings compared halfway: the geodesic first.
const HALFWAY: [Encoding; 4] = [
    Encoding::Lie,
    Encoding::LieMatrices,
    Encoding::SumnerPopovic,
    Encoding::Regularized,
];

/// Appends the halfway comparison of the population's last two meshes (both
/// held out) to the report, with the picture `halfway.png` (the two ends and
/// each method's midpoint).
///
/// # Errors
/// The [`ExperimentError`] of encoding, reconstructing or writing.
pub(crate) fn append_halfway(
    population: &Population,
    report: &Path,
    out: &Path,
) -> Result<(), ExperimentError> {
    let n = population.meshes.len();
    let ends = population
        .meshes
        .get(&population.template, n - 2..n)
        .map_err(ExperimentError::Model)?;
    let (a, b) = (&ends[0], &ends[1]);
    let middles = halfway_meshes(&population.template, a, b, &HALFWAY)?;
    let mut text = String::from(
        "\n## Posed bodies: halfway between two held-out bodies\n\n\
         Geodesic in G_T^N against the mean of the two ends' matrices in each Euclidean encoding \
         (a linear blend of rotated limbs shrinks them). Edge change: the midpoint's edge length \
         over the mean of the ends', minus 1; volume likewise.\n\n\
         | midpoint | mean edge change | mean absolute edge change | smallest edge ratio | volume change |\n\
         |---|---|---|---|---|\n",
    );
    for (encoding, middle) in HALFWAY.iter().zip(&middles) {
        let c = midpoint_change(a, b, middle)?;
        let _ = writeln!(
            text,
            "| {} | {:+.4} | {:.4} | {:.4} | {:+.4} |",
            encoding.name(),
            c.mean_edge_change,
            c.mean_absolute_edge_change,
            c.smallest_edge_ratio,
            c.volume_change
        );
    }
    text.push_str("\n![halfway](halfway.png)\n");
    let mut row = vec![a.clone()];
    row.extend(middles);
    row.push(b.clone());
    let labels: Vec<String> = std::iter::once("end a".to_string())
        .chain(HALFWAY.iter().map(|e| e.name().to_string()))
        .chain(std::iter::once("end b".to_string()))
        .collect();
    sheet(&[("halfway".to_string(), row)], &labels, 150).save_png(&out.join("halfway.png"))?;
    append_to_report(report, &text)
}

/// Appends a section to the report file.
///
/// # Errors
/// The [`MeshError::Io`] of reading or writing it.
pub(crate) fn append_to_report(report: &Path, text: &str) -> Result<(), ExperimentError> {
    let mut body = std::fs::read_to_string(report).map_err(|source| MeshError::Io {
        path: report.to_path_buf(),
        source,
    })?;
    body.push_str(text);
    crate::io::write_atomically(report, body.as_bytes())?;
    Ok(())
}
