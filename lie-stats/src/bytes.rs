//! The bytes of a partitioned fit's partial results and pass states
//! ([`SketchSums`](crate::SketchSums), [`PassState`](crate::PassState),
//! [`MeanSums`](crate::MeanSums)), for a caller that ships them between
//! processes: little-endian, a four-byte tag and a version first, every
//! count checked against what is present before anything is allocated.
//! [`Writer`] and [`Reader`] are public for a caller's records of the same
//! kind (lie-shapes ships a pass's mean with them).
//!
//! # Example
//!
//! ```
//! use lie_stats::bytes::{Reader, Writer};
//! let mut w = Writer::new(b"DEMO");
//! w.usize(2);
//! w.f64s(&[1.5, -2.0]);
//! let bytes = w.into_bytes();
//! let mut r = Reader::new(&bytes, b"DEMO", "demo record")?;
//! let n = r.usize("count")?;
//! assert_eq!(r.f64s(n, "values")?, vec![1.5, -2.0]);
//! r.end()?;
//! assert!(Reader::new(&bytes[..3], b"DEMO", "demo record").is_err());
//! # Ok::<(), lie_stats::DecodeError>(())
//! ```

use faer::Mat;
use thiserror::Error;

/// The format version of every tagged record.
const VERSION: u32 = 2;

/// Why bytes are not a valid partial result or pass state: decoding never
/// panics and never trusts a count it has not checked against the length.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum DecodeError {
    /// The bytes do not start with the record's tag.
    #[error("not the bytes of {what} (no {tag:?} tag)")]
    Tag {
        /// The record expected.
        what: &'static str,
        /// Its tag.
        tag: &'static str,
    },
    /// A format version this build does not read.
    #[error("{what}: format version {found}, this build reads version {expected}")]
    Version {
        /// The record.
        what: &'static str,
        /// The version found.
        found: u32,
        /// The version read.
        expected: u32,
    },
    /// The bytes end before a field.
    #[error("{what} truncated: {needed} bytes needed at byte {at}, {present} present")]
    Truncated {
        /// The record.
        what: &'static str,
        /// The bytes the field needs.
        needed: usize,
        /// Where it starts.
        at: usize,
        /// The bytes present.
        present: usize,
    },
    /// Bytes after the record's end.
    #[error("{what}: {0} unexpected bytes after the end", .extra)]
    Trailing {
        /// The record.
        what: &'static str,
        /// How many.
        extra: usize,
    },
    /// A field that is present but not valid (a count, shape or number).
    #[error("{what}: {problem}")]
    Invalid {
        /// The record.
        what: &'static str,
        /// What is wrong, naming the field.
        problem: String,
    },
}

/// A record being written: a tag and the format version first.
pub struct Writer(pub(crate) Vec<u8>);

impl Writer {
    /// A record with its tag and the version.
    pub fn new(tag: &[u8; 4]) -> Self {
        let mut bytes = tag.to_vec();
        bytes.extend(VERSION.to_le_bytes());
        Writer(bytes)
    }

    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.0
    }

    /// A `u64`, little-endian.
    pub fn u64(&mut self, x: u64) {
        self.0.extend(x.to_le_bytes());
    }

    /// A count or index, as a `u64`.
    pub fn usize(&mut self, x: usize) {
        self.u64(x as u64);
    }

    /// Numbers, each little-endian.
    pub fn f64s(&mut self, xs: &[f64]) {
        self.0.reserve(8 * xs.len());
        for x in xs {
            self.0.extend(x.to_le_bytes());
        }
    }

    /// A matrix: rows, columns, then its entries column by column.
    pub fn matrix(&mut self, m: &Mat<f64>) {
        self.usize(m.nrows());
        self.usize(m.ncols());
        for j in 0..m.ncols() {
            self.f64s(m.col_as_slice(j));
        }
    }

    /// Text: its length, then its UTF-8 bytes.
    pub fn text(&mut self, text: &str) {
        self.bytes(text.as_bytes());
    }

    /// Text that may be absent (a refusal, say): a flag, 0 or 1, then the
    /// text when there is one; read by [`Reader::optional_text`].
    pub fn optional_text(&mut self, text: Option<&str>) {
        match text {
            None => self.u64(0),
            Some(text) => {
                self.u64(1);
                self.text(text);
            }
        }
    }

    /// Bytes (another record, say): their length, then them.
    pub fn bytes(&mut self, bytes: &[u8]) {
        self.usize(bytes.len());
        self.0.extend(bytes);
    }

    /// Ranges `(first, len)`: their count, then each.
    pub fn ranges(&mut self, ranges: &[(usize, usize)]) {
        self.usize(ranges.len());
        for &(first, len) in ranges {
            self.usize(first);
            self.usize(len);
        }
    }
}

/// A record being read, each field checked present before it is read.
pub struct Reader<'a> {
    what: &'static str,
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    /// The reader of a record `what` after checking its tag and version.
    ///
    /// # Errors
    /// [`DecodeError::Tag`], [`DecodeError::Version`], [`DecodeError::Truncated`].
    pub fn new(
        bytes: &'a [u8],
        tag: &'static [u8; 4],
        what: &'static str,
    ) -> Result<Self, DecodeError> {
        if bytes.len() < 4 || &bytes[..4] != tag {
            return Err(DecodeError::Tag {
                what,
                tag: std::str::from_utf8(tag).unwrap_or("?"),
            });
        }
        let mut reader = Reader { what, bytes, at: 4 };
        let version = u32::from_le_bytes(reader.array::<4>()?);
        if version != VERSION {
            return Err(DecodeError::Version {
                what,
                found: version,
                expected: VERSION,
            });
        }
        Ok(reader)
    }

    /// An invalid-field error of this record ([`DecodeError::Invalid`]).
    pub fn invalid(&self, problem: String) -> DecodeError {
        DecodeError::Invalid {
            what: self.what,
            problem,
        }
    }

    /// The next `n` bytes.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    pub fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len())
            .ok_or(DecodeError::Truncated {
                what: self.what,
                needed: n,
                at: self.at,
                present: self.bytes.len(),
            })?;
        let slice = &self.bytes[self.at..end];
        self.at = end;
        Ok(slice)
    }

    fn array<const N: usize>(&mut self) -> Result<[u8; N], DecodeError> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }

    /// A `u64`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`].
    pub fn u64(&mut self) -> Result<u64, DecodeError> {
        Ok(u64::from_le_bytes(self.array::<8>()?))
    }

    /// A count or index, `field` naming it if it does not fit a `usize`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`], [`DecodeError::Invalid`].
    pub fn usize(&mut self, field: &str) -> Result<usize, DecodeError> {
        let v = self.u64()?;
        usize::try_from(v).map_err(|_| self.invalid(format!("{field} {v} is too large")))
    }

    /// `count` finite numbers of the field `field`, checked present first.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`]; [`DecodeError::Invalid`] for a
    /// non-finite number.
    pub fn f64s(&mut self, count: usize, field: &str) -> Result<Vec<f64>, DecodeError> {
        let size = count
            .checked_mul(8)
            .ok_or_else(|| self.invalid(format!("{field}: {count} numbers is too many")))?;
        let start = self.at;
        let values: Vec<f64> = self
            .take(size)?
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(self.invalid(format!(
                "{field} holds a non-finite number (at byte {})",
                start + 8 * i
            )));
        }
        Ok(values)
    }

    /// Text of [`Writer::text`].
    ///
    /// # Errors
    /// [`DecodeError::Truncated`]; [`DecodeError::Invalid`] if not UTF-8.
    pub fn text(&mut self, field: &str) -> Result<String, DecodeError> {
        let bytes = self.bytes(field)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| self.invalid(format!("{field} is not UTF-8")))
    }

    /// Text of [`Writer::optional_text`].
    ///
    /// # Errors
    /// [`DecodeError::Truncated`]; [`DecodeError::Invalid`] for a flag other
    /// than 0 or 1, or text that is not UTF-8.
    ///
    /// # Example
    ///
    /// ```
    /// use lie_stats::bytes::{Reader, Writer};
    /// let mut w = Writer::new(b"DEMO");
    /// w.optional_text(None);
    /// w.optional_text(Some("stale pass"));
    /// w.u64(2);
    /// let bytes = w.into_bytes();
    /// let mut r = Reader::new(&bytes, b"DEMO", "demo record")?;
    /// assert_eq!(r.optional_text("refusal")?, None);
    /// assert_eq!(r.optional_text("refusal")?.as_deref(), Some("stale pass"));
    /// let error = r.optional_text("refusal").unwrap_err().to_string();
    /// assert!(error.contains("refusal flag 2"), "{error}");
    /// # Ok::<(), lie_stats::DecodeError>(())
    /// ```
    pub fn optional_text(&mut self, field: &str) -> Result<Option<String>, DecodeError> {
        match self.u64()? {
            0 => Ok(None),
            1 => self.text(field).map(Some),
            other => Err(self.invalid(format!("{field} flag {other}"))),
        }
    }

    /// Bytes of [`Writer::bytes`].
    ///
    /// # Errors
    /// [`DecodeError::Truncated`], [`DecodeError::Invalid`].
    pub fn bytes(&mut self, field: &str) -> Result<&'a [u8], DecodeError> {
        let len = self.usize(field)?;
        self.take(len)
    }

    /// A matrix of [`Writer::matrix`].
    ///
    /// # Errors
    /// As [`Reader::f64s`].
    pub fn matrix(&mut self, field: &str) -> Result<Mat<f64>, DecodeError> {
        let rows = self.usize(field)?;
        let columns = self.usize(field)?;
        let count = rows
            .checked_mul(columns)
            .ok_or_else(|| self.invalid(format!("{field}: {rows} x {columns} is too large")))?;
        let values = self.f64s(count, field)?;
        Ok(Mat::from_fn(rows, columns, |i, j| values[j * rows + i]))
    }

    /// Ranges of [`Writer::ranges`], each `first + len` within `count`.
    ///
    /// # Errors
    /// [`DecodeError::Truncated`]; [`DecodeError::Invalid`] for a range
    /// beyond `count`.
    pub fn ranges(&mut self, count: usize) -> Result<Vec<(usize, usize)>, DecodeError> {
        let n = self.usize("range count")?;
        // Each range takes 16 bytes: a count beyond what is left is refused
        // before anything is allocated.
        if n > (self.bytes.len() - self.at) / 16 {
            return Err(self.invalid(format!("{n} ranges in {} bytes", self.bytes.len())));
        }
        (0..n)
            .map(|_| {
                let first = self.usize("range start")?;
                let len = self.usize("range length")?;
                match first.checked_add(len) {
                    Some(end) if end <= count => Ok((first, len)),
                    _ => {
                        Err(self
                            .invalid(format!("samples {first}..+{len} beyond the count {count}")))
                    }
                }
            })
            .collect()
    }

    /// That every byte was read.
    ///
    /// # Errors
    /// [`DecodeError::Trailing`].
    pub fn end(self) -> Result<(), DecodeError> {
        match self.bytes.len() - self.at {
            0 => Ok(()),
            extra => Err(DecodeError::Trailing {
                what: self.what,
                extra,
            }),
        }
    }
}
