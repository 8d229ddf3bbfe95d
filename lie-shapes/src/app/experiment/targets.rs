//! Quantities to predict from a population's coefficients (Figure 6): a
//! table with one row per mesh file and named numeric columns.

use super::ExperimentError;
use crate::app::csv_table::{TableError, parse_table};
use crate::error::Location;
use std::path::{Path, PathBuf};

/// Named quantities per mesh: `values[mesh][column]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Targets {
    /// The column names (with their units, as the table gives them).
    pub names: Vec<String>,
    /// Per mesh (in the population's order), one value per column.
    pub values: Vec<Vec<f64>>,
}

/// Reads a targets table: a header `file,NAME,...`, then one row per mesh
/// file (`file` is the mesh's file name), comma-separated numbers; rows may
/// come in any order, but every mesh of `files` needs exactly one.
///
/// # Errors
/// [`ExperimentError::Targets`] naming the table, the line and what is wrong
/// (no `file` column, a row of the wrong width, a number that does not parse
/// or is not finite, a file named twice or not at all).
///
/// # Example
///
/// ```
/// use lie_shapes::app::experiment::parse_targets;
/// let text = "file,height (mm)\nb.obj,1700\na.obj,1650.5\n";
/// let files = ["a.obj".to_string(), "b.obj".to_string()];
/// let t = parse_targets(text, "t.csv".as_ref(), &files)?;
/// assert_eq!(t.names, ["height (mm)"]);
/// assert_eq!(t.values, [[1650.5], [1700.0]]);
/// assert!(parse_targets("file,h\na.obj,x\n", "t.csv".as_ref(), &files).is_err());
/// # Ok::<(), lie_shapes::app::error::ExperimentError>(())
/// ```
pub fn parse_targets(
    text: &str,
    path: &Path,
    files: &[String],
) -> Result<Targets, ExperimentError> {
    let bad = |location: Location, message: String| ExperimentError::Targets {
        path: path.to_path_buf(),
        location,
        message,
    };
    let table_error = |e: TableError| {
        let location = e.line().map_or(Location::File, Location::Line);
        bad(location, e.message("cells"))
    };
    let table = parse_table(text).map_err(table_error)?;
    let columns = table.header.clone();
    if columns.first() != Some(&"file") || columns.len() < 2 {
        let header = table.header_text;
        return Err(bad(
            Location::Line(table.header_line),
            format!("the header must be `file,NAME,...`, found `{header}`"),
        ));
    }
    let names: Vec<String> = columns[1..].iter().map(|s| s.to_string()).collect();
    let mut rows: Vec<Option<Vec<f64>>> = vec![None; files.len()];
    for row in table {
        let (line, cells) = row.map_err(table_error)?;
        let number = Location::Line(line);
        let mesh = files
            .iter()
            .position(|f| f == cells[0])
            .ok_or_else(|| bad(number, format!("`{}` is not one of the meshes", cells[0])))?;
        if rows[mesh].is_some() {
            return Err(bad(number, format!("`{}` has a second row", cells[0])));
        }
        let values = cells[1..]
            .iter()
            .zip(&names)
            .map(|(cell, name)| match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(bad(
                    number,
                    format!("column `{name}`: `{cell}` is not a finite number"),
                )),
            })
            .collect::<Result<Vec<f64>, _>>()?;
        rows[mesh] = Some(values);
    }
    let values = rows
        .into_iter()
        .zip(files)
        .map(|(row, file)| row.ok_or_else(|| bad(Location::File, format!("no row for `{file}`"))))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Targets { names, values })
}

/// Writes a targets table that [`read_targets`] reads back exactly (numbers
/// in their shortest round-trip form), atomically.
///
/// # Errors
/// [`ExperimentError::Option`] when `files` and the rows differ in number or
/// a name holds a comma; the write's [`crate::MeshError`].
///
/// # Example
///
/// ```
/// use lie_shapes::app::experiment::{Targets, read_targets, write_targets};
/// let path = std::env::temp_dir().join(format!("lie-shapes-targets-doc-{}.csv", std::process::id()));
/// let files = ["a.obj".to_string(), "b.obj".to_string()];
/// let targets = Targets { names: vec!["h (mm)".into()], values: vec![vec![0.1], vec![1.0 / 3.0]] };
/// write_targets(&path, &files, &targets)?;
/// assert_eq!(read_targets(&path, &files)?, targets);
/// std::fs::remove_file(&path)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_targets(
    path: &Path,
    files: &[String],
    targets: &Targets,
) -> Result<(), ExperimentError> {
    use std::fmt::Write as _;
    if files.len() != targets.values.len() {
        return Err(ExperimentError::Option(format!(
            "{} target rows for {} files",
            targets.values.len(),
            files.len()
        )));
    }
    if let Some(name) = files.iter().chain(&targets.names).find(|n| n.contains(',')) {
        return Err(ExperimentError::Option(format!(
            "`{name}` holds a comma, which the table cannot carry"
        )));
    }
    let mut out = format!("file,{}\n", targets.names.join(","));
    for (file, row) in files.iter().zip(&targets.values) {
        let _ = write!(out, "{file}");
        for v in row {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    Ok(crate::io::write_atomically(path, out.as_bytes())?)
}

/// [`parse_targets`] of a file.
///
/// # Errors
/// As [`parse_targets`], and [`ExperimentError::Read`] when the file cannot
/// be read.
pub fn read_targets(path: &Path, files: &[String]) -> Result<Targets, ExperimentError> {
    let text = std::fs::read_to_string(path).map_err(|source| ExperimentError::Read {
        path: PathBuf::from(path),
        source,
    })?;
    parse_targets(&text, path, files)
}
