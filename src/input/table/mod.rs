//! Tabular sample files: CSV, TSV, `;`-separated (decimal comma) or whitespace-separated
//! text, with or without a header line, read into three magnetic-field columns in nanotesla
//! and, where the file has them, a time (s), a sensor temperature (°C) and a reference heading
//! (degrees) per sample.
//!
//! One reader does it all, [`TableReader`]: bytes are pushed in chunks of any size (a file's
//! slices, a stream) and [`TableReader::finish`] returns the [`Table`]; [`parse_table`] and
//! [`parse_table_bytes`] are the same reader given the whole input at once. Its stages:
//! - **lines** (`reader`): `\n`, `\r\n` or a lone `\r` end a line, also when split across
//!   chunks; a UTF-8 character split across chunks is joined; line numbers count every line;
//! - **layout** (`layout`): from the first content lines, the delimiter (or Excel's
//!   `sep=` line), whether the first line is a header, the x, y, z columns, the units, and the
//!   number of fields a row must have;
//! - **records**: the `csv_core` parser reads each record (quoted fields, a quoted field
//!   spanning lines), blank lines and lines whose first non-blank character is `#` are skipped;
//! - **rows**: every data record becomes a sample or a [`RejectedLine`] naming the line and the
//!   column at fault (a time must also be after the previous sample's). Only problems that
//!   leave no usable data are fatal ([`TableError`]).
//!
//! After the layout is decided nothing is copied or allocated per line: lines are slices of
//! the pushed chunk, fields byte ranges, and plain decimals are read by an exact fast path.

mod halves;
pub mod iaga;
#[cfg(test)]
pub(crate) mod iaga_tests;
mod layout;
mod reader;
#[cfg(test)]
mod reader_tests;
mod records;
mod rows;
#[cfg(test)]
mod tests;

use std::fmt;
use std::str::FromStr;

pub use halves::{read_in_halves, InOrder, HEAD_BYTES, PARALLEL_MIN_BYTES};
pub use reader::TableReader;

use crate::error::quote_limited;
pub use crate::input::units::{ParseUnitsError, Units, MAX_PLAUSIBLE_NT};

/// One column of a file, as a user names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ColumnSelector {
    /// The column number, counted from 1 as a user counts.
    Index(usize),
    /// The header name, matched case-insensitively (units in the header may be omitted).
    Name(String),
}

impl fmt::Display for ColumnSelector {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ColumnSelector::Index(i) => write!(f, "{i}"),
            ColumnSelector::Name(name) => write!(f, "\"{name}\""),
        }
    }
}

impl FromStr for ColumnSelector {
    type Err = std::convert::Infallible;

    /// A number is a column number (1-based), anything else a header name.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        Ok(match s.parse::<usize>() {
            Ok(i) => ColumnSelector::Index(i),
            Err(_) => ColumnSelector::Name(s.to_string()),
        })
    }
}

impl serde::Serialize for ColumnSelector {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            ColumnSelector::Index(i) => s.serialize_u64(*i as u64),
            ColumnSelector::Name(n) => s.serialize_str(n),
        }
    }
}

impl<'de> serde::Deserialize<'de> for ColumnSelector {
    /// A 1-based column number, or a header name.
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(serde::Deserialize)]
        #[serde(untagged)]
        enum Either {
            Index(f64),
            Name(String),
        }
        match Either::deserialize(d)? {
            Either::Name(n) => Ok(ColumnSelector::Name(n)),
            Either::Index(i) if i >= 0.0 && i.fract() == 0.0 && i < 1e15 => {
                Ok(ColumnSelector::Index(i as usize))
            }
            Either::Index(i) => Err(serde::de::Error::custom(format!(
                "a column number must be a whole number from 1, got {i}"
            ))),
        }
    }
}

/// How to read a table; every key is optional (camelCase in JS).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, rename_all = "camelCase", deny_unknown_fields)]
pub struct TableOptions {
    /// Explicit x, y, z columns; `None` = detect from the header (or the column count).
    pub columns: Option<[ColumnSelector; 3]>,
    /// Units of the values; `None` = from the x column's header (e.g. "Bx \[uT\]", "mag_x_uT",
    /// "mx (gauss)"), else nT.
    pub units: Option<Units>,
    /// The time column (seconds, or ISO 8601 timestamps); `None` = detect from the header
    /// (`time`, `t`, `timestamp`, `time [s]`, `ms`…), or the first of four columns without one.
    pub time: Option<ColumnSelector>,
    /// The sensor temperature column, °C; `None` = detect from the header (`temp`,
    /// `temperature`, `T [°C]`, `temp [K]`…).
    pub temperature: Option<ColumnSelector>,
    /// The reference heading column (a turntable's), degrees; `None` = detect from the header
    /// (`heading`, `heading_deg`, `hdg`, `azimuth_deg`…).
    pub heading: Option<ColumnSelector>,
    /// Raw counts: nT per count of x, y and z (a sensor's per-axis sensitivity, e.g. an
    /// HMC5883L at ±1.3 Ga: 100000/1090 nT per count on each axis); replaces `units`.
    /// `None` = the values are in `units`.
    pub scale_nt_per_count: Option<[f64; 3]>,
}

/// A data line that could not be used, and why.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RejectedLine {
    /// 1-based line number in the file (header, comment and blank lines count).
    pub line: usize,
    /// What is wrong with it, naming the column, e.g. `column 2 ("by") is "abc", not a number`.
    pub reason: String,
}

/// The field separator of a table.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Delimiter {
    /// `,`
    Comma,
    /// `;` (a decimal comma is accepted in the numbers)
    Semicolon,
    /// tab (a decimal comma is accepted in the numbers)
    Tab,
    /// runs of spaces and tabs
    Whitespace,
}

/// Where [`Table::units`] came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum UnitsSource {
    /// Given in [`TableOptions::units`].
    Option,
    /// Read from the x column's header.
    Header,
    /// Nothing said, nT assumed.
    Default,
}

/// The three field columns of a file, in nT.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Field x component of each sample, nT.
    pub x_nt: Vec<f64>,
    /// Field y component of each sample, nT.
    pub y_nt: Vec<f64>,
    /// Field z component of each sample, nT.
    pub z_nt: Vec<f64>,
    /// The 1-based file line of each sample.
    pub lines: Vec<usize>,
    /// The header names (or "column 3" style labels without a header) used for x, y, z.
    pub columns: [String; 3],
    /// The 1-based column numbers used for x, y, z.
    pub column_numbers: [usize; 3],
    /// The units the file was read in.
    pub units: Units,
    /// Where `units` came from.
    pub units_source: UnitsSource,
    /// The detected field separator.
    pub delimiter: Delimiter,
    /// Whether the first non-comment line was a header.
    pub has_header: bool,
    /// The header's field names (empty without a header), to offer as column choices.
    pub header_fields: Vec<String>,
    /// How many fields a data row has (the header's, or the file's usual count without one).
    pub fields_per_row: usize,
    /// Data lines that could not be used, in file order.
    pub rejected_lines: Vec<RejectedLine>,
    /// Time of each sample, s since the Unix epoch for ISO 8601 timestamps, else as the file
    /// counts (milliseconds converted); present when the file has a time column.
    pub time_s: Option<Vec<f64>>,
    /// Sensor temperature of each sample, °C (kelvin converted); present with a temperature
    /// column.
    pub temperature_c: Option<Vec<f64>>,
    /// Reference heading of each sample, degrees; present with a heading column.
    pub heading_deg: Option<Vec<f64>>,
    /// The header name (or "column 1" style label) of the time column used.
    pub time_column: Option<String>,
    /// The 1-based column number of the time column used.
    pub time_column_number: Option<usize>,
    /// The header name (or label) of the temperature column used.
    pub temperature_column: Option<String>,
    /// The 1-based column number of the temperature column used.
    pub temperature_column_number: Option<usize>,
    /// The header name (or label) of the heading column used.
    pub heading_column: Option<String>,
    /// The 1-based column number of the heading column used.
    pub heading_column_number: Option<usize>,
}

impl Table {
    /// Number of samples read.
    #[must_use]
    pub fn len(&self) -> usize {
        self.x_nt.len()
    }

    /// Whether no samples were read (never true for a table `parse_table` returned; always for
    /// one [`TableReader::finish_vectors`] returned, its
    /// samples given beside it).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.x_nt.is_empty()
    }

    /// The samples as vectors, nT.
    #[must_use]
    pub fn vectors(&self) -> Vec<nalgebra::Vector3<f64>> {
        self.x_nt
            .iter()
            .zip(&self.y_nt)
            .zip(&self.z_nt)
            .map(|((x, y), z)| nalgebra::Vector3::new(*x, *y, *z))
            .collect()
    }
}

/// Why a file could not be read at all.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// The bytes are not UTF-8 text (UTF-16, a spreadsheet, a binary log).
    #[error("the file looks like UTF-16 / binary, not text ({evidence}); save it as UTF-8 CSV")]
    NotText {
        /// What gave it away, e.g. "a NUL byte at byte 1".
        evidence: String,
    },
    /// Nothing but blank lines.
    #[error("the file is empty")]
    Empty,
    /// Nothing but comments and blank lines.
    #[error("the file has only comments ({lines} lines starting with #) and no data")]
    OnlyComments {
        /// Number of comment lines.
        lines: usize,
    },
    /// A header (or data lines) but not one usable sample.
    #[error("{}", no_data_message(*rejected, first.as_ref()))]
    NoDataRows {
        /// Number of data lines, all rejected.
        rejected: usize,
        /// The first rejected line, to show what is wrong.
        first: Option<RejectedLine>,
    },
    /// The header names do not say which columns are x, y and z.
    #[error("could not tell which columns hold x, y and z in header \"{header}\"; name them explicitly (e.g. --columns bx,by,bz)")]
    ColumnsNotFound {
        /// The header line as read (shortened if long).
        header: String,
    },
    /// No header and a column count that does not say which columns are x, y and z.
    #[error("line {line} has {fields} columns and there is no header line, so x, y and z cannot be told apart; name them by number (e.g. --columns 2,3,4)")]
    NoHeaderColumns {
        /// 1-based line number of the first data line with the file's usual field count.
        line: usize,
        /// Its number of fields.
        fields: usize,
    },
    /// An explicitly selected column does not exist.
    #[error("there is no column {selector}: {available}")]
    NoSuchColumn {
        /// The column asked for.
        selector: ColumnSelector,
        /// What the file has instead, e.g. `the header has 4 columns: "t", "bx", "by", "bz"`.
        available: String,
    },
    /// The same column was selected for two axes.
    #[error("column {column} is selected for both {first_axis} and {second_axis}; choose three different columns")]
    DuplicateColumn {
        /// The column, as `2 ("by")` or `2`.
        column: String,
        /// The first axis it was chosen for.
        first_axis: char,
        /// The second axis it was chosen for.
        second_axis: char,
    },
    /// A column chosen for a time, temperature or heading is already read as something else.
    #[error("column {column} is selected both as {first_use} and as {second_use}; choose another column for the {second_use}")]
    ColumnChosenTwice {
        /// The column, as `2 ("by")` or `2`.
        column: String,
        /// What it was chosen for first: "x", "y", "z", "time", "temperature".
        first_use: &'static str,
        /// What it was chosen for second: "time", "temperature" or "heading".
        second_use: &'static str,
    },
    /// The x, y and z headers name different units.
    #[error("the columns name different units: \"{first_column}\" is {first_units} but \"{other_column}\" is {other_units}; convert the file to one unit, or give the units explicitly (e.g. --units uT) if the header is wrong")]
    MixedUnits {
        /// Header of the x column.
        first_column: String,
        /// Units it names.
        first_units: Units,
        /// Header of the column that disagrees.
        other_column: String,
        /// Units that one names.
        other_units: Units,
    },
    /// The scale of raw counts is not three positive numbers, or comes with units.
    #[error("{reason}")]
    BadScale {
        /// What is wrong with it, in words.
        reason: String,
    },
    /// An IAGA-2002 file that ends inside its header, before the column line.
    #[error("line {line}: the file ends inside its IAGA-2002 header, before the column line (DATE TIME DOY and the components) and the data; the file may have been cut short")]
    IagaCut {
        /// The last line of the file that has content.
        line: usize,
    },
    /// An IAGA-2002 header that does not say what its columns hold.
    #[error("line {line}: {problem}")]
    IagaHeader {
        /// 1-based line at fault (the `Reported` line, or the column line).
        line: usize,
        /// What is wrong, in words.
        problem: String,
    },
}

impl TableError {
    /// A machine-readable name of the error, for programs that act on it (JS: `error.kind`).
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            TableError::NotText { .. } => "not-text",
            TableError::Empty => "empty",
            TableError::OnlyComments { .. } => "only-comments",
            TableError::NoDataRows { rejected: 0, .. } => "header-only",
            TableError::NoDataRows { .. } => "no-data-rows",
            TableError::ColumnsNotFound { .. } => "columns-not-found",
            TableError::NoHeaderColumns { .. } => "no-header-columns",
            TableError::NoSuchColumn { .. } => "no-such-column",
            TableError::DuplicateColumn { .. } | TableError::ColumnChosenTwice { .. } => {
                "duplicate-column"
            }
            TableError::MixedUnits { .. } => "mixed-units",
            TableError::BadScale { .. } => "bad-option",
            TableError::IagaCut { .. } => "iaga-cut",
            TableError::IagaHeader { .. } => "iaga-header",
        }
    }

    /// True for the refusals that only say "no sample here" (nothing is wrong with the file's
    /// layout): empty, only comments, a header without rows, every row rejected.
    #[must_use]
    pub fn is_no_samples(&self) -> bool {
        matches!(
            self,
            TableError::Empty | TableError::OnlyComments { .. } | TableError::NoDataRows { .. }
        )
    }
}

fn no_data_message(rejected: usize, first: Option<&RejectedLine>) -> String {
    match (rejected, first) {
        (0, _) => "the file has a header but no data rows".to_string(),
        (1, Some(first)) => format!(
            "no usable rows: the only data line was rejected (line {}: {})",
            first.line, first.reason
        ),
        (n, Some(first)) => format!(
            "no usable rows: all {n} data lines were rejected (line {}: {})",
            first.line, first.reason
        ),
        (n, None) => format!("no usable rows: all {n} data lines were rejected"),
    }
}

/// Read a file's bytes: [`TableReader`] given them in one piece.
///
/// # Errors
/// [`TableError::NotText`] for a UTF-16 byte-order mark, NUL bytes or content that is mostly
/// not text; otherwise as [`parse_table`]. A line that is not valid UTF-8 is rejected (with
/// the byte at fault), not the whole file.
pub fn parse_table_bytes(bytes: &[u8], options: &TableOptions) -> Result<Table, TableError> {
    let mut reader = TableReader::new(options.clone());
    reader.push(bytes);
    reader.finish()
}

/// Parse the text of a tabular sample file into x, y, z in nT: [`TableReader`] given it in
/// one piece.
///
/// Lines that cannot be used are returned in [`Table::rejected_lines`]; the call fails only
/// when nothing usable is left or the columns cannot be found.
///
/// # Errors
/// [`TableError::NotText`] for text that is really UTF-16 or binary (NUL characters, a
/// UTF-16 byte-order mark, mostly unprintable characters);
/// [`TableError::Empty`] / [`TableError::OnlyComments`] when there is no data;
/// [`TableError::ColumnsNotFound`], [`TableError::NoHeaderColumns`],
/// [`TableError::NoSuchColumn`], [`TableError::DuplicateColumn`] when the x, y, z columns
/// cannot be determined; [`TableError::MixedUnits`] when their headers disagree on the units;
/// [`TableError::NoDataRows`] when every data line was rejected.
pub fn parse_table(text: &str, options: &TableOptions) -> Result<Table, TableError> {
    parse_table_bytes(text.as_bytes(), options)
}

/// At most 200 characters of a header line, for messages.
pub(crate) fn quote_header(line: &str) -> String {
    /// Longest header text quoted back in [`TableError::ColumnsNotFound`], in characters.
    const MAX_QUOTED_HEADER_CHARS: usize = 200;
    quote_limited(line.trim(), MAX_QUOTED_HEADER_CHARS)
}
