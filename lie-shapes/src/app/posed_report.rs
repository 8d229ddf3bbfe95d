//! The posed-bodies halfway stage and its report section: halfway between two held-out posed
//! bodies, geodesic in `GT^N` against linear in each Euclidean encoding.

use super::error::ExperimentError;
use super::experiment::Population;
use super::{MidpointChange, halfway_meshes, midpoint_change, sheet};
use crate::Encoding;
use std::fmt::Write as _;
use std::path::Path;

/// The encodings compared halfway: the geodesic first.
const HALFWAY: [Encoding; 4] = [
    Encoding::Lie,
    Encoding::LieMatrices,
    Encoding::SumnerPopovic,
    Encoding::Regularized,
];

/// What the halfway comparison measured: per encoding of [`HALFWAY`], the
/// midpoint's change against the two ends.
pub(crate) struct Halfway {
    changes: Vec<(Encoding, MidpointChange)>,
}

/// The halfway comparison of the population's last two meshes (both held
/// out), with the picture `halfway.png` (the two ends and each method's
/// midpoint).
///
/// # Errors
/// The [`ExperimentError`] of encoding, reconstructing or writing.
pub(crate) fn measure_halfway(
    population: &Population,
    out: &Path,
) -> Result<Halfway, ExperimentError> {
    let n = population.meshes.len();
    let ends = population
        .meshes
        .get(&population.template, n - 2..n)
        .map_err(ExperimentError::Model)?;
    let (a, b) = (&ends[0], &ends[1]);
    let middles = halfway_meshes(&population.template, a, b, &HALFWAY)?;
    let changes = (HALFWAY.iter().zip(&middles))
        .map(|(&encoding, middle)| Ok((encoding, midpoint_change(a, b, middle)?)))
        .collect::<Result<_, ExperimentError>>()?;
    let mut row = vec![a.clone()];
    row.extend(middles);
    row.push(b.clone());
    let labels: Vec<String> = std::iter::once("end a".to_string())
        .chain(HALFWAY.iter().map(|e| e.name().to_string()))
        .chain(std::iter::once("end b".to_string()))
        .collect();
    sheet(&[("halfway".to_string(), row)], &labels, 150).save_png(&out.join("halfway.png"))?;
    Ok(Halfway { changes })
}

/// The report's halfway section.
pub(crate) fn halfway_section(halfway: &Halfway) -> String {
    let mut text = String::from(
        "\n## Posed bodies: halfway between two held-out bodies\n\n\
         Geodesic in G_T^N against the mean of the two ends' matrices in each Euclidean encoding \
         (a linear blend of rotated limbs shrinks them). Edge change: the midpoint's edge length \
         over the mean of the ends', minus 1; volume likewise.\n\n\
         | midpoint | mean edge change | mean absolute edge change | smallest edge ratio | volume change |\n\
         |---|---|---|---|---|\n",
    );
    for (encoding, c) in &halfway.changes {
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
    text
}
