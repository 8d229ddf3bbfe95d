//! The comma-separated tables the application reads (body parameters,
//! poses, Figure 6's targets), read one way: a byte-order mark dropped,
//! blank lines skipped, cells trimmed, and every row as wide as the header.
//! Each reader words its own errors (its file's error type and vocabulary).

/// Why a table's text is not a table.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum TableError {
    /// No header (the text holds only blank lines).
    Empty,
    /// A row whose cell count is not the header's.
    Width {
        /// The row's line, 1-based.
        line: usize,
        /// Its cells.
        found: usize,
        /// The header's.
        expected: usize,
    },
}

impl TableError {
    /// The line the error is on, if it is on one.
    pub(crate) fn line(&self) -> Option<usize> {
        match self {
            TableError::Empty => None,
            TableError::Width { line, .. } => Some(*line),
        }
    }

    /// What is wrong, a row's entries called `cells` (a reader's word).
    pub(crate) fn message(&self, cells: &str) -> String {
        match self {
            TableError::Empty => "the table is empty".into(),
            TableError::Width {
                found, expected, ..
            } => format!("{found} {cells}, the header has {expected}"),
        }
    }
}

/// A table's header (its line, 1-based, and its cells) and its rows, read
/// one at a time (so that a reader's error in an earlier row comes first).
pub(crate) struct Table<'a> {
    pub(crate) header_line: usize,
    /// The header line as written.
    pub(crate) header_text: &'a str,
    pub(crate) header: Vec<&'a str>,
    lines: Box<dyn Iterator<Item = (usize, &'a str)> + 'a>,
}

/// The table of `text`.
///
/// # Errors
/// [`TableError::Empty`] when there is no header.
pub(crate) fn parse_table(text: &str) -> Result<Table<'_>, TableError> {
    let text = crate::io::strip_byte_order_mark(text);
    let mut lines = (text.lines().enumerate())
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(index, l)| (index + 1, l));
    let (header_line, header) = lines.next().ok_or(TableError::Empty)?;
    Ok(Table {
        header_line,
        header_text: header,
        header: header.split(',').map(str::trim).collect(),
        lines: Box::new(lines),
    })
}

impl<'a> Iterator for Table<'a> {
    /// A row's line (1-based) and cells, or the error of a row of another
    /// width than the header's.
    type Item = Result<(usize, Vec<&'a str>), TableError>;

    fn next(&mut self) -> Option<Self::Item> {
        let (line, text) = self.lines.next()?;
        let cells: Vec<&str> = text.split(',').map(str::trim).collect();
        Some(match cells.len() == self.header.len() {
            true => Ok((line, cells)),
            false => Err(TableError::Width {
                line,
                found: cells.len(),
                expected: self.header.len(),
            }),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{TableError, parse_table};

    #[test]
    fn rows_are_trimmed_blank_lines_skipped_and_widths_checked() {
        let mut table = parse_table("\u{feff}a, b\n\n1 ,2\n3\n").unwrap();
        assert_eq!(
            (table.header_line, table.header.clone()),
            (1, vec!["a", "b"])
        );
        assert_eq!(table.next(), Some(Ok((3, vec!["1", "2"]))));
        let width = TableError::Width {
            line: 4,
            found: 1,
            expected: 2,
        };
        assert_eq!(table.next(), Some(Err(width)));
        assert_eq!(table.next(), None);
        assert!(matches!(parse_table("\n \n"), Err(TableError::Empty)));
    }
}
