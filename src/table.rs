//! Tabular sample files: CSV, TSV, `;`-separated (decimal comma) or
//! whitespace-separated text, with or without a header line, read into three
//! magnetic-field columns in nanotesla.
//!
//! The file is read line by line: blank lines and lines whose first non-blank
//! character is `#` are skipped; every other line after the header is a data
//! line and either becomes a sample or a [`RejectedLine`] naming the column at
//! fault. Only problems that leave no usable data are fatal ([`TableError`]).
//! Quoted fields are accepted, but a quoted field may not span lines.

use std::fmt;
use std::str::FromStr;

/// Largest field magnitude, in nT, that is accepted as a measurement (1e9 nT =
/// 1 T, far above any fluxgate range); larger values are rejected as "not a
/// plausible field", which usually means wrong units or a mis-chosen column.
pub const MAX_PLAUSIBLE_NT: f64 = 1e9;

/// How many leading non-comment lines are looked at to detect the delimiter.
const DELIMITER_SAMPLE_LINES: usize = 10;

/// Longest cell text quoted back in a message, in characters.
const MAX_QUOTED_CHARS: usize = 40;

/// Longest header text quoted back in [`TableError::ColumnsNotFound`], in characters.
const MAX_QUOTED_HEADER_CHARS: usize = 200;

/// Units of the magnetic-field values in a file or stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Units {
    /// Nanotesla (1 nT).
    #[serde(rename = "nT")]
    NanoTesla,
    /// Microtesla (1000 nT).
    #[serde(rename = "uT")]
    MicroTesla,
    /// Milligauss (100 nT).
    #[serde(rename = "mG")]
    MilliGauss,
    /// Gauss (100 000 nT).
    #[serde(rename = "G")]
    Gauss,
}

impl Units {
    /// Every unit, in the order they are listed to users.
    pub const ALL: [Units; 4] = [
        Units::NanoTesla,
        Units::MicroTesla,
        Units::MilliGauss,
        Units::Gauss,
    ];

    /// How many nanotesla one unit is: 1, 1000, 100 or 100 000.
    pub fn nt_per_unit(self) -> f64 {
        match self {
            Units::NanoTesla => 1.0,
            Units::MicroTesla => 1000.0,
            Units::MilliGauss => 100.0,
            Units::Gauss => 100_000.0,
        }
    }

    /// The short label: "nT", "uT", "mG" or "G".
    pub fn label(self) -> &'static str {
        match self {
            Units::NanoTesla => "nT",
            Units::MicroTesla => "uT",
            Units::MilliGauss => "mG",
            Units::Gauss => "G",
        }
    }

    /// Recognise a unit label as people write it: `nT`, `nt`, `nanotesla`,
    /// `uT`, `µT`, `μT`, `ut`, `microtesla`, `mG`, `mgauss`, `milligauss`, `G`,
    /// `gauss`, `Ga`, `Gs`. Surrounding blanks are ignored; case is ignored
    /// (so `MG` is milligauss: nobody logs megagauss).
    pub fn from_label(s: &str) -> Option<Units> {
        let lower = s.trim().to_lowercase();
        match lower.as_str() {
            "nt" | "nanotesla" => Some(Units::NanoTesla),
            // U+00B5 MICRO SIGN and U+03BC GREEK SMALL LETTER MU.
            "ut" | "\u{b5}t" | "\u{3bc}t" | "microtesla" => Some(Units::MicroTesla),
            "mg" | "mgauss" | "milligauss" | "mgs" => Some(Units::MilliGauss),
            "g" | "gauss" | "ga" | "gs" => Some(Units::Gauss),
            _ => None,
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// The text given for units was not one [`Units::from_label`] accepts.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown units \"{given}\"; use one of nT, uT (µT), mG or G (gauss)")]
pub struct ParseUnitsError {
    /// The text that was given.
    pub given: String,
}

impl FromStr for Units {
    type Err = ParseUnitsError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Units::from_label(s).ok_or_else(|| ParseUnitsError {
            given: quote_limited(s.trim(), MAX_QUOTED_CHARS),
        })
    }
}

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

/// How to read a table.
#[derive(Clone, Debug, Default)]
pub struct TableOptions {
    /// Explicit x, y, z columns; `None` = detect from the header (or the column count).
    pub columns: Option<[ColumnSelector; 3]>,
    /// Units of the values; `None` = from the x column's header (e.g. "Bx [uT]", "mag_x_uT", "mx (gauss)"), else nT.
    pub units: Option<Units>,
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum UnitsSource {
    /// Given in [`TableOptions::units`].
    Option,
    /// Read from the x column's header.
    Header,
    /// Nothing said, nT assumed.
    Default,
}

/// The three field columns of a file, in nT.
#[derive(Clone, Debug)]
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
    /// Data lines that could not be used, in file order.
    pub rejected_lines: Vec<RejectedLine>,
}

impl Table {
    /// Number of samples read.
    pub fn len(&self) -> usize {
        self.x_nt.len()
    }

    /// Whether no samples were read (never true for a table `parse_table` returned).
    pub fn is_empty(&self) -> bool {
        self.x_nt.is_empty()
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
        /// 1-based line number of the first data line.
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

/// Read a file's bytes: reject UTF-16 and binary with [`TableError::NotText`],
/// then [`parse_table`].
///
/// # Errors
/// [`TableError::NotText`] for a UTF-16 byte-order mark, NUL bytes or invalid
/// UTF-8; otherwise as [`parse_table`].
pub fn parse_table_bytes(bytes: &[u8], options: &TableOptions) -> Result<Table, TableError> {
    // Valid UTF-8 goes through exactly the checks of `parse_table`, so that the
    // two entry points give the same answer (a UTF-8-encoded U+FFFE followed by
    // a NUL byte was "a NUL byte" here but "a UTF-16 byte-order mark" there).
    let e = match std::str::from_utf8(bytes) {
        Ok(text) => return parse_table(text, options),
        Err(e) => e,
    };
    if bytes.starts_with(&[0xFF, 0xFE]) || bytes.starts_with(&[0xFE, 0xFF]) {
        return Err(TableError::NotText {
            evidence: "it starts with a UTF-16 byte-order mark".to_string(),
        });
    }
    if let Some(pos) = bytes.iter().position(|&b| b == 0) {
        return Err(TableError::NotText {
            evidence: format!("a NUL byte at byte {}", pos + 1),
        });
    }
    Err(TableError::NotText {
        evidence: format!("invalid UTF-8 at byte {}", e.valid_up_to() + 1),
    })
}

/// Parse the text of a tabular sample file into x, y, z in nT.
///
/// Lines that cannot be used are returned in [`Table::rejected_lines`]; the
/// call fails only when nothing usable is left or the columns cannot be found.
///
/// # Errors
/// [`TableError::NotText`] for text that is really UTF-16 or binary (NUL
/// characters, a lossily-decoded UTF-16 byte-order mark);
/// [`TableError::Empty`] / [`TableError::OnlyComments`] when there is no data;
/// [`TableError::ColumnsNotFound`], [`TableError::NoHeaderColumns`],
/// [`TableError::NoSuchColumn`], [`TableError::DuplicateColumn`] when the x, y,
/// z columns cannot be determined; [`TableError::MixedUnits`] when their
/// headers disagree on the units; [`TableError::NoDataRows`] when every data
/// line was rejected.
pub fn parse_table(text: &str, options: &TableOptions) -> Result<Table, TableError> {
    check_text(text)?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);

    // Content lines: (1-based line number, text), skipping blanks and comments.
    let mut comment_lines = 0usize;
    let mut content = Vec::new();
    for (i, raw) in split_lines(text).enumerate() {
        let trimmed = raw.trim();
        if trimmed.is_empty() {
            continue;
        }
        if trimmed.starts_with('#') {
            comment_lines += 1;
            continue;
        }
        content.push((i + 1, raw));
    }
    if content.is_empty() {
        return Err(if comment_lines == 0 {
            TableError::Empty
        } else {
            TableError::OnlyComments {
                lines: comment_lines,
            }
        });
    }

    // Excel's "sep=;" first line names the delimiter.
    let declared = match content[0].1.trim() {
        "sep=," => Some(Delimiter::Comma),
        "sep=;" => Some(Delimiter::Semicolon),
        "sep=\t" | "sep=\\t" => Some(Delimiter::Tab),
        _ => None,
    };
    if declared.is_some() {
        content.remove(0);
        if content.is_empty() {
            return Err(TableError::Empty);
        }
    }
    let delimiter = declared.unwrap_or_else(|| {
        detect_delimiter(content.iter().take(DELIMITER_SAMPLE_LINES).map(|l| l.1))
    });
    let splitter = Splitter::new(delimiter);
    let decimal_comma = matches!(delimiter, Delimiter::Semicolon | Delimiter::Tab);

    let first_fields = splitter.split(content[0].1);
    let is_text = |f: &String| !f.is_empty() && parse_number(f, decimal_comma).is_none();
    let has_header = if first_fields.iter().all(|f| f.is_empty()) {
        true
    } else if !first_fields.iter().any(is_text) {
        false
    } else if first_fields.iter().all(|f| is_text(f) || f.is_empty()) {
        true
    } else {
        // Numbers and text mixed ("1,2,3,ok"): data, unless the next line
        // has a number where this one has text.
        match content.get(1) {
            None => true,
            Some(&(_, next)) => {
                let next = splitter.split(next);
                first_fields
                    .iter()
                    .zip(next.iter())
                    .any(|(a, b)| is_text(a) && parse_number(b, decimal_comma).is_some())
            }
        }
    };
    let header: Option<Vec<String>> = has_header.then_some(first_fields);
    let data = if has_header {
        &content[1..]
    } else {
        &content[..]
    };

    // Resolve the x, y, z columns (0-based).
    let cols: [usize; 3] = match (&options.columns, &header) {
        (Some(selectors), _) => {
            let first_data = data
                .first()
                .map(|&(line, text)| (line, splitter.split(text).len()));
            let mut cols = [0usize; 3];
            for (slot, sel) in cols.iter_mut().zip(selectors.iter()) {
                *slot = resolve_selector(sel, header.as_deref(), first_data)?;
            }
            cols
        }
        (None, Some(h)) => detect_columns(h).ok_or_else(|| TableError::ColumnsNotFound {
            header: quote_limited(content[0].1.trim(), MAX_QUOTED_HEADER_CHARS),
        })?,
        (None, None) => {
            let (line, text) = content[0];
            match splitter.split(text).len() {
                3 => [0, 1, 2],
                4 => [1, 2, 3],
                fields => return Err(TableError::NoHeaderColumns { line, fields }),
            }
        }
    };
    let axes = ['x', 'y', 'z'];
    for a in 0..3 {
        for b in (a + 1)..3 {
            if cols[a] == cols[b] {
                return Err(TableError::DuplicateColumn {
                    column: column_ref(cols[a], header.as_deref()),
                    first_axis: axes[a],
                    second_axis: axes[b],
                });
            }
        }
    }

    let columns: [String; 3] = cols.map(|c| match &header {
        Some(h) => h[c].clone(),
        None => format!("column {}", c + 1),
    });

    // Units: option, else the headers, else nT.
    let (units, units_source) = match (options.units, &header) {
        (Some(u), _) => (u, UnitsSource::Option),
        (None, Some(_)) => {
            let found: Vec<Option<Units>> = columns.iter().map(|c| units_in_header(c)).collect();
            if let Some(first) = found[0] {
                for (i, other) in found.iter().enumerate().skip(1) {
                    if let Some(other) = *other {
                        if other != first {
                            return Err(TableError::MixedUnits {
                                first_column: columns[0].clone(),
                                first_units: first,
                                other_column: columns[i].clone(),
                                other_units: other,
                            });
                        }
                    }
                }
                (first, UnitsSource::Header)
            } else {
                (Units::NanoTesla, UnitsSource::Default)
            }
        }
        (None, None) => (Units::NanoTesla, UnitsSource::Default),
    };
    let scale = units.nt_per_unit();

    let mut table = Table {
        x_nt: Vec::with_capacity(data.len()),
        y_nt: Vec::with_capacity(data.len()),
        z_nt: Vec::with_capacity(data.len()),
        lines: Vec::with_capacity(data.len()),
        columns,
        column_numbers: cols.map(|c| c + 1),
        units,
        units_source,
        delimiter,
        has_header,
        header_fields: header.clone().unwrap_or_default(),
        rejected_lines: Vec::new(),
    };

    for &(line, text) in data {
        let fields = splitter.split(text);
        match read_row(&fields, &cols, header.as_deref(), decimal_comma, scale) {
            Ok([x, y, z]) => {
                table.x_nt.push(x);
                table.y_nt.push(y);
                table.z_nt.push(z);
                table.lines.push(line);
            }
            Err(reason) => table.rejected_lines.push(RejectedLine { line, reason }),
        }
    }

    if table.x_nt.is_empty() {
        return Err(TableError::NoDataRows {
            rejected: table.rejected_lines.len(),
            first: table.rejected_lines.first().cloned(),
        });
    }
    Ok(table)
}

/// Catch UTF-16 or binary content that reached us as a `&str` (e.g. decoded lossily).
fn check_text(text: &str) -> Result<(), TableError> {
    if text.starts_with("\u{fffd}\u{fffd}") || text.starts_with('\u{fffe}') {
        return Err(TableError::NotText {
            evidence: "it starts with a UTF-16 byte-order mark".to_string(),
        });
    }
    if let Some(pos) = text.bytes().position(|b| b == 0) {
        return Err(TableError::NotText {
            evidence: format!("a NUL byte at byte {}", pos + 1),
        });
    }
    // Mostly undecodable characters in the first part of the file: binary.
    let mut chars = 0usize;
    let mut bad = 0usize;
    for c in text.chars().take(1000) {
        chars += 1;
        if c == '\u{fffd}' || (c.is_control() && !matches!(c, '\t' | '\n' | '\r' | '\x0c')) {
            bad += 1;
        }
    }
    if chars >= 8 && bad * 10 > chars {
        return Err(TableError::NotText {
            evidence: format!("{bad} of its first {chars} characters are not printable"),
        });
    }
    Ok(())
}

/// Lines ending at `\n`, `\r\n` or a lone `\r`, without the terminator.
fn split_lines(text: &str) -> impl Iterator<Item = &str> {
    let mut rest = Some(text);
    std::iter::from_fn(move || {
        let s = rest?;
        match s.find(['\n', '\r']) {
            Some(i) => {
                let line = &s[..i];
                let skip = if s[i..].starts_with("\r\n") { 2 } else { 1 };
                let after = &s[i + skip..];
                rest = if after.is_empty() { None } else { Some(after) };
                Some(line)
            }
            None => {
                rest = None;
                Some(s)
            }
        }
    })
}

fn detect_delimiter<'a>(lines: impl Iterator<Item = &'a str>) -> Delimiter {
    let sample: Vec<&str> = lines.collect();
    for (c, d) in [
        ('\t', Delimiter::Tab),
        (';', Delimiter::Semicolon),
        (',', Delimiter::Comma),
    ] {
        let with = sample.iter().filter(|l| l.contains(c)).count();
        if with * 2 > sample.len() {
            return d;
        }
    }
    Delimiter::Whitespace
}

/// Splits one line into trimmed fields.
struct Splitter {
    delimiter: Delimiter,
    csv: csv::ReaderBuilder,
}

impl Splitter {
    fn new(delimiter: Delimiter) -> Self {
        let mut csv = csv::ReaderBuilder::new();
        csv.has_headers(false)
            .flexible(true)
            .trim(csv::Trim::All)
            .buffer_capacity(1024)
            .delimiter(match delimiter {
                Delimiter::Semicolon => b';',
                Delimiter::Tab => b'\t',
                _ => b',',
            });
        Splitter { delimiter, csv }
    }

    fn split(&self, line: &str) -> Vec<String> {
        if self.delimiter == Delimiter::Whitespace {
            return split_whitespace_joining_units(line);
        }
        let d = match self.delimiter {
            Delimiter::Semicolon => ';',
            Delimiter::Tab => '\t',
            _ => ',',
        };
        // Without quotes the csv grammar is a plain split; building a csv
        // reader per line costs far more than the split itself.
        if !line.contains('"') {
            return line.split(d).map(|f| f.trim().to_string()).collect();
        }
        let mut reader = self.csv.from_reader(line.as_bytes());
        let mut record = csv::StringRecord::new();
        match reader.read_record(&mut record) {
            Ok(true) => record.iter().map(str::to_string).collect(),
            Ok(false) => Vec::new(),
            // Cannot happen for &str input (no I/O, valid UTF-8); fall back to a plain split.
            Err(_) => line.split(d).map(|f| f.trim().to_string()).collect(),
        }
    }
}

/// Whitespace split, but a unit annotation written with a space, as in
/// `Bx [uT]` or `mx (gauss)`, stays with its name.
fn split_whitespace_joining_units(line: &str) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for tok in line.split_whitespace() {
        if let Some(last) = out.last_mut() {
            let opens = tok.starts_with('[') || tok.starts_with('(');
            if opens && parse_number(last, false).is_none() {
                last.push(' ');
                last.push_str(tok);
                continue;
            }
        }
        out.push(tok.to_string());
    }
    out
}

/// A number as written in a file: `-21080.5`, `1e3`, with `decimal_comma`
/// also `-21080,5`; a U+2212 minus sign is accepted. `nan` and `inf` parse
/// (so that they are reported as "not finite", not "not a number").
pub(crate) fn parse_number(s: &str, decimal_comma: bool) -> Option<f64> {
    let s = s.trim();
    if s.is_empty() {
        return None;
    }
    let mut t = std::borrow::Cow::Borrowed(s);
    if t.contains('\u{2212}') {
        t = std::borrow::Cow::Owned(t.replace('\u{2212}', "-"));
    }
    if decimal_comma && t.contains(',') {
        if t.contains('.') || t.matches(',').count() > 1 {
            return None;
        }
        t = std::borrow::Cow::Owned(t.replace(',', "."));
    }
    t.parse::<f64>().ok()
}

/// The axis a header name stands for, and the rest of the name (its "prefix"),
/// e.g. `Bx [nT]` → ("b", 'x'), `mag_x_uT` → ("mag", 'x'), `x` → ("", 'x').
pub(crate) fn axis_of_name(name: &str) -> Option<(String, char)> {
    let owned = name_tokens(name);
    let mut tokens: Vec<&str> = owned.iter().map(String::as_str).collect();
    if tokens.is_empty() {
        return None;
    }
    // A stand-alone axis token anywhere: mag_x, x_mag, mag_x_raw, b_x.
    let standalone: Vec<usize> = (0..tokens.len())
        .filter(|&i| matches!(tokens[i], "x" | "y" | "z"))
        .collect();
    if standalone.len() == 1 {
        let i = standalone[0];
        let axis = tokens[i].chars().next()?;
        let prefix: Vec<&str> = tokens
            .iter()
            .enumerate()
            .filter(|&(j, _)| j != i)
            .map(|(_, t)| *t)
            .collect();
        return Some((prefix.join("_"), axis));
    }
    if !standalone.is_empty() {
        return None;
    }
    // Axis glued to the end of a token: bx, magx, hx, field1x, and mx_raw.
    // The last token is preferred, else the first one that ends in an axis.
    let ends_in_axis = |t: &str| t.len() >= 2 && t.ends_with(['x', 'y', 'z']);
    let i = if ends_in_axis(tokens[tokens.len() - 1]) {
        tokens.len() - 1
    } else {
        tokens.iter().position(|t| ends_in_axis(t))?
    };
    let glued = tokens[i];
    let axis = glued.chars().last()?;
    tokens[i] = &glued[..glued.len() - 1]; // 'x'/'y'/'z' are one byte
    Some((tokens.join("_"), axis))
}

/// Remove `[...]`, `(...)` and `{...}` parts of a (lower-case) name.
fn strip_brackets(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut depth = 0usize;
    for c in s.chars() {
        match c {
            '[' | '(' | '{' => depth += 1,
            ']' | ')' | '}' => depth = depth.saturating_sub(1),
            _ if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// How strongly a prefix suggests a magnetic field: 3 for b/m/h/mag/field…,
/// 2 for a bare axis name, 1 for anything unknown, `None` for a quantity that
/// is known not to be the field (acceleration, rotation rate, attitude…).
pub(crate) fn magnetic_score(prefix: &str) -> Option<u8> {
    const MAGNETIC: [&str; 4] = ["mag", "field", "flux", "compass"];
    const NOT_MAGNETIC: [&str; 17] = [
        "a", "g", "w", "q", "e", "p", "v", "gy", "omega", "rate", "rot", "angle", "pos", "vel",
        "lin", "ang", "gravity",
    ];
    const NOT_MAGNETIC_STEMS: [&str; 5] = ["acc", "gyr", "quat", "euler", "grav"];
    let tokens: Vec<&str> = prefix.split('_').filter(|t| !t.is_empty()).collect();
    if tokens
        .iter()
        .any(|t| NOT_MAGNETIC.contains(t) || NOT_MAGNETIC_STEMS.iter().any(|s| t.starts_with(s)))
    {
        return None;
    }
    if tokens
        .iter()
        .any(|t| matches!(*t, "b" | "m" | "h" | "f") || MAGNETIC.iter().any(|m| t.contains(m)))
    {
        Some(3)
    } else if tokens.is_empty() {
        Some(2)
    } else {
        Some(1)
    }
}

/// Pick the best x, y, z triple from names; returns 0-based indices.
pub(crate) fn detect_columns<S: AsRef<str>>(names: &[S]) -> Option<[usize; 3]> {
    // prefix -> [x, y, z] first occurrence, in order of first appearance.
    let mut groups: Vec<(String, [Option<usize>; 3])> = Vec::new();
    let mut group_of: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    for (i, name) in names.iter().enumerate() {
        let Some((prefix, axis)) = axis_of_name(name.as_ref()) else {
            continue;
        };
        let a = match axis {
            'x' => 0,
            'y' => 1,
            _ => 2,
        };
        match group_of.get(&prefix) {
            Some(&g) => {
                let slot = &mut groups[g].1[a];
                if slot.is_none() {
                    *slot = Some(i);
                }
            }
            None => {
                let mut slots = [None; 3];
                slots[a] = Some(i);
                group_of.insert(prefix.clone(), groups.len());
                groups.push((prefix, slots));
            }
        }
    }
    let mut best: Option<(u8, [usize; 3])> = None;
    for (prefix, slots) in &groups {
        let (Some(x), Some(y), Some(z)) = (slots[0], slots[1], slots[2]) else {
            continue;
        };
        let Some(score) = magnetic_score(prefix) else {
            continue;
        };
        if best.is_none_or(|(s, _)| score > s) {
            best = Some((score, [x, y, z]));
        }
    }
    best.map(|b| b.1)
}

/// The units a header names: `[uT]`, `(gauss)`, `_ut`, `µT`, `mG`…
fn units_in_header(name: &str) -> Option<Units> {
    // Bracketed parts first: "Bx [uT]", "mx (gauss)".
    let mut depth = 0usize;
    let mut inner = String::new();
    for c in name.chars() {
        match c {
            '[' | '(' | '{' => {
                depth += 1;
                inner.clear();
            }
            ']' | ')' | '}' => {
                if depth > 0 {
                    if let Some(u) = Units::from_label(&inner) {
                        return Some(u);
                    }
                }
                depth = depth.saturating_sub(1);
                inner.clear();
            }
            _ if depth > 0 => inner.push(c),
            _ => {}
        }
    }
    // Then a trailing token: "mag_x_uT", "Bx/nT", "x µT" (a glued "bxmg" does not count).
    let tokens: Vec<&str> = name
        .split(|c: char| !c.is_alphanumeric())
        .filter(|t| !t.is_empty())
        .collect();
    if tokens.len() > 1 {
        if let Some(u) = header_unit(tokens[tokens.len() - 1]) {
            return Some(u);
        }
    }
    None
}

fn resolve_selector(
    sel: &ColumnSelector,
    header: Option<&[String]>,
    first_data: Option<(usize, usize)>,
) -> Result<usize, TableError> {
    let no_such = |available: String| TableError::NoSuchColumn {
        selector: sel.clone(),
        available,
    };
    match (sel, header) {
        (ColumnSelector::Index(0), _) => Err(no_such("columns are counted from 1".to_string())),
        (ColumnSelector::Index(i), Some(h)) => {
            if *i <= h.len() {
                Ok(i - 1)
            } else {
                Err(no_such(describe_header(h)))
            }
        }
        (ColumnSelector::Index(i), None) => match first_data {
            Some((line, fields)) if *i > fields => Err(no_such(format!(
                "the first data line (line {line}) has {fields} columns"
            ))),
            _ => Ok(i - 1),
        },
        (ColumnSelector::Name(name), Some(h)) => {
            let want = name.trim().to_lowercase();
            if let Some(i) = h.iter().position(|c| c.trim().to_lowercase() == want) {
                return Ok(i);
            }
            // Without the units: "bx" finds "Bx [uT]".
            let want = name_key(&want);
            if !want.is_empty() {
                if let Some(i) = h.iter().position(|c| name_key(c) == want) {
                    return Ok(i);
                }
            }
            Err(no_such(describe_header(h)))
        }
        (ColumnSelector::Name(_), None) => {
            let fields = first_data.map_or(0, |d| d.1);
            Err(no_such(format!(
                "the file has no header line, so columns can only be chosen by number (1 to {fields})"
            )))
        }
    }
}

/// A header name without case, brackets, unit suffixes and punctuation.
fn name_key(name: &str) -> String {
    name_tokens(name).concat()
}

/// The lower-case word tokens of a header name, without bracketed parts and
/// trailing unit tokens: `Mag_X_uT` → `["mag", "x"]`, `Bx [nT]` → `["bx"]`.
fn name_tokens(name: &str) -> Vec<String> {
    let stripped = strip_brackets(name);
    let mut tokens: Vec<&str> = stripped
        .split(|c: char| !c.is_alphanumeric())
        .filter(|t| !t.is_empty())
        .collect();
    // Trailing unit tokens: mag_x_ut, field_x_gauss, b_x_nT.
    while tokens.len() > 1 && header_unit(tokens[tokens.len() - 1]).is_some() {
        tokens.pop();
    }
    tokens.into_iter().map(str::to_lowercase).collect()
}

/// A unit written as a word inside a header name. Unlike [`Units::from_label`],
/// a lower-case `g` is not gauss here: in `acc_x_g` it is the acceleration unit.
fn header_unit(token: &str) -> Option<Units> {
    if token == "g" {
        None
    } else {
        Units::from_label(token)
    }
}

fn describe_header(h: &[String]) -> String {
    const SHOWN: usize = 20;
    let mut names: Vec<String> = h
        .iter()
        .take(SHOWN)
        .map(|n| quote_limited(n, MAX_QUOTED_CHARS))
        .map(|n| format!("\"{n}\""))
        .collect();
    if h.len() > SHOWN {
        names.push("…".to_string());
    }
    format!("the header has {} columns: {}", h.len(), names.join(", "))
}

/// `2 ("by")` with a header, `2` without.
fn column_ref(col: usize, header: Option<&[String]>) -> String {
    match header {
        Some(h) => format!(
            "{} (\"{}\")",
            col + 1,
            quote_limited(&h[col], MAX_QUOTED_CHARS)
        ),
        None => format!("{}", col + 1),
    }
}

fn read_row(
    fields: &[String],
    cols: &[usize; 3],
    header: Option<&[String]>,
    decimal_comma: bool,
    scale: f64,
) -> Result<[f64; 3], String> {
    let mut out = [0.0; 3];
    for (slot, &c) in out.iter_mut().zip(cols.iter()) {
        let col = || column_ref(c, header);
        let Some(text) = fields.get(c) else {
            let n = fields.len();
            let plural = if n == 1 { "" } else { "s" };
            return Err(format!(
                "has {n} field{plural}, column {} is missing",
                col()
            ));
        };
        if text.is_empty() {
            return Err(format!("column {} is empty", col()));
        }
        let Some(v) = parse_number(text, decimal_comma) else {
            return Err(format!(
                "column {} is \"{}\", not a number",
                col(),
                quote_limited(text, MAX_QUOTED_CHARS)
            ));
        };
        if !v.is_finite() {
            return Err(format!(
                "column {} is not finite ({})",
                col(),
                non_finite(v)
            ));
        }
        let nt = v * scale;
        if !nt.is_finite() || nt.abs() > MAX_PLAUSIBLE_NT {
            return Err(format!(
                "column {} is {nt:e} nT, not a plausible field (limit {MAX_PLAUSIBLE_NT:e} nT); check the units and columns",
                col()
            ));
        }
        *slot = nt;
    }
    Ok(out)
}

pub(crate) fn non_finite(v: f64) -> &'static str {
    if v.is_nan() {
        "NaN"
    } else if v > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

/// At most `max` characters of `s` (cut on a character boundary), `…` if cut.
pub(crate) fn quote_limited(s: &str, max: usize) -> String {
    match s.char_indices().nth(max) {
        Some((i, _)) => format!("{}…", &s[..i]),
        None => s.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Table {
        match parse_table(text, &TableOptions::default()) {
            Ok(t) => t,
            Err(e) => panic!("parse failed: {e}"),
        }
    }

    fn err(text: &str, options: &TableOptions) -> String {
        match parse_table(text, options) {
            Ok(t) => panic!("expected an error, got {} rows", t.len()),
            Err(e) => e.to_string(),
        }
    }

    fn rejected(t: &Table) -> Vec<(usize, &str)> {
        t.rejected_lines
            .iter()
            .map(|r| (r.line, r.reason.as_str()))
            .collect()
    }

    #[test]
    fn units_labels_and_factors() {
        for u in Units::ALL {
            assert_eq!(Units::from_label(u.label()), Some(u));
            assert_eq!(u.to_string(), u.label());
        }
        assert_eq!(Units::NanoTesla.nt_per_unit(), 1.0);
        assert_eq!(Units::MicroTesla.nt_per_unit(), 1000.0);
        assert_eq!(Units::MilliGauss.nt_per_unit(), 100.0);
        assert_eq!(Units::Gauss.nt_per_unit(), 100_000.0);
        for (s, u) in [
            ("nt", Units::NanoTesla),
            ("µT", Units::MicroTesla),
            ("μT", Units::MicroTesla),
            ("ut", Units::MicroTesla),
            ("mgauss", Units::MilliGauss),
            ("milligauss", Units::MilliGauss),
            ("gauss", Units::Gauss),
            ("Ga", Units::Gauss),
            (" G ", Units::Gauss),
        ] {
            assert_eq!(Units::from_label(s), Some(u), "{s}");
        }
        assert_eq!("uT".parse::<Units>(), Ok(Units::MicroTesla));
        assert_eq!(
            "mT".parse::<Units>().unwrap_err().to_string(),
            "unknown units \"mT\"; use one of nT, uT (µT), mG or G (gauss)"
        );
    }

    #[test]
    fn comma_with_header() {
        let t = parse("bx,by,bz\n1.5,-2,3e1\n4,5,6\n");
        assert_eq!(t.x_nt, vec![1.5, 4.0]);
        assert_eq!(t.y_nt, vec![-2.0, 5.0]);
        assert_eq!(t.z_nt, vec![30.0, 6.0]);
        assert_eq!(t.lines, vec![2, 3]);
        assert_eq!(t.columns, ["bx", "by", "bz"].map(String::from));
        assert_eq!(t.column_numbers, [1, 2, 3]);
        assert_eq!(t.delimiter, Delimiter::Comma);
        assert!(t.has_header);
        assert_eq!(t.units, Units::NanoTesla);
        assert_eq!(t.units_source, UnitsSource::Default);
        assert!(t.rejected_lines.is_empty());
    }

    #[test]
    fn no_header_three_columns() {
        let t = parse("1,2,3\n4,5,6\n");
        assert!(!t.has_header);
        assert_eq!(t.x_nt, vec![1.0, 4.0]);
        assert_eq!(t.z_nt, vec![3.0, 6.0]);
        assert_eq!(t.lines, vec![1, 2]);
        assert_eq!(
            t.columns,
            ["column 1", "column 2", "column 3"].map(String::from)
        );
    }

    #[test]
    fn no_header_four_columns_leading_time() {
        let t = parse("0.00,10,20,30\n0.01,11,21,31\n");
        assert_eq!(t.x_nt, vec![10.0, 11.0]);
        assert_eq!(t.y_nt, vec![20.0, 21.0]);
        assert_eq!(t.z_nt, vec![30.0, 31.0]);
        assert_eq!(t.column_numbers, [2, 3, 4]);
    }

    #[test]
    fn no_header_other_column_count() {
        assert_eq!(
            err("1,2,3,4,5\n", &TableOptions::default()),
            "line 1 has 5 columns and there is no header line, so x, y and z cannot be told apart; name them by number (e.g. --columns 2,3,4)"
        );
    }

    #[test]
    fn tsv() {
        let t = parse("time\tBx\tBy\tBz\n0\t1\t2\t3\n1\t4\t5\t6\n");
        assert_eq!(t.delimiter, Delimiter::Tab);
        assert_eq!(t.x_nt, vec![1.0, 4.0]);
        assert_eq!(t.columns, ["Bx", "By", "Bz"].map(String::from));
    }

    #[test]
    fn whitespace() {
        let t = parse("  x   y   z\n 1.0  2.0\t3.0\n-4 -5 -6  \n");
        assert_eq!(t.delimiter, Delimiter::Whitespace);
        assert_eq!(t.x_nt, vec![1.0, -4.0]);
        assert_eq!(t.z_nt, vec![3.0, -6.0]);
    }

    #[test]
    fn whitespace_header_with_spaced_units() {
        let t = parse("t Bx [uT] By [uT] Bz [uT]\n0 1 2 3\n");
        assert_eq!(
            t.columns,
            ["Bx [uT]", "By [uT]", "Bz [uT]"].map(String::from)
        );
        assert_eq!(t.units, Units::MicroTesla);
        assert_eq!(t.x_nt, vec![1000.0]);
    }

    #[test]
    fn semicolon_decimal_comma() {
        let t = parse("Bx;By;Bz\n-21080,5;3,25;40000\n1;2;3\n");
        assert_eq!(t.delimiter, Delimiter::Semicolon);
        assert_eq!(t.x_nt, vec![-21080.5, 1.0]);
        assert_eq!(t.y_nt, vec![3.25, 2.0]);
        assert_eq!(t.z_nt, vec![40000.0, 3.0]);
    }

    #[test]
    fn semicolon_thousands_separator_rejected() {
        let t = parse("Bx;By;Bz\n1.234,5;1;2\n1;2;3\n");
        assert_eq!(
            rejected(&t),
            vec![(2, "column 1 (\"Bx\") is \"1.234,5\", not a number")]
        );
    }

    #[test]
    fn tsv_decimal_comma_and_excel_sep_line() {
        let t = parse("1,5\t2,5\t3,5\n");
        assert_eq!(t.delimiter, Delimiter::Tab);
        assert_eq!(t.x_nt, vec![1.5]);
        let t = parse("sep=;\nBx;By;Bz\n1,5;2;3\n");
        assert_eq!(t.delimiter, Delimiter::Semicolon);
        assert_eq!(t.x_nt, vec![1.5]);
        assert_eq!(t.lines, vec![3]);
    }

    #[test]
    fn first_line_with_a_status_column_is_data() {
        // Not mistaken for a header: 5 columns and no header, so they must be named.
        assert_eq!(
            err("0,1,2,3,ok\n1,4,5,6,ok\n", &TableOptions::default()),
            "line 1 has 5 columns and there is no header line, so x, y and z cannot be told apart; name them by number (e.g. --columns 2,3,4)"
        );
        let options = TableOptions {
            columns: Some([2, 3, 4].map(ColumnSelector::Index)),
            ..TableOptions::default()
        };
        let t = parse_table("0,1,2,3,ok\n1,4,5,6,ok\n", &options).unwrap();
        assert!(!t.has_header);
        assert_eq!(t.x_nt, vec![1.0, 4.0]);
    }

    #[test]
    fn accelerometer_g_suffix_is_not_gauss() {
        let t = parse("acc_x_g,acc_y_g,acc_z_g,mag_x_G,mag_y_G,mag_z_G\n0,0,1,0.2,0,0.4\n");
        assert_eq!(t.column_numbers, [4, 5, 6]);
        assert_eq!(t.units, Units::Gauss);
        assert_eq!(t.x_nt, vec![20000.0]);
        assert_eq!(
            err("x_g,y_g,z_g\n0,0,1\n", &TableOptions::default()),
            "could not tell which columns hold x, y and z in header \"x_g,y_g,z_g\"; name them explicitly (e.g. --columns bx,by,bz)"
        );
    }

    #[test]
    fn bom_and_crlf() {
        let t = parse("\u{feff}bx,by,bz\r\n1,2,3\r\n\r\n4,5,6\r\n");
        assert!(t.has_header);
        assert_eq!(t.columns[0], "bx");
        assert_eq!(t.x_nt, vec![1.0, 4.0]);
        assert_eq!(t.lines, vec![2, 4]);
    }

    #[test]
    fn lone_cr_line_endings() {
        let t = parse("bx,by,bz\r1,2,3\r4,5,6");
        assert_eq!(t.lines, vec![2, 3]);
    }

    #[test]
    fn bracket_units_header() {
        let t = parse("Bx [uT],By [uT],Bz [uT]\n21.5,-3,40\n");
        assert_eq!(t.units, Units::MicroTesla);
        assert_eq!(t.units_source, UnitsSource::Header);
        assert_eq!(t.x_nt, vec![21500.0]);
        assert_eq!(t.y_nt, vec![-3000.0]);
        assert_eq!(t.z_nt, vec![40000.0]);
    }

    #[test]
    fn suffix_units_header() {
        let t =
            parse("t_s,mag_x_uT,mag_y_uT,mag_z_uT,acc_x_g,acc_y_g,acc_z_g\n0.1,20,-5,42,0,0,1\n");
        assert_eq!(
            t.columns,
            ["mag_x_uT", "mag_y_uT", "mag_z_uT"].map(String::from)
        );
        assert_eq!(t.units, Units::MicroTesla);
        assert_eq!(t.x_nt, vec![20000.0]);
        assert_eq!(t.y_nt, vec![-5000.0]);
        assert_eq!(t.z_nt, vec![42000.0]);
    }

    #[test]
    fn gauss_header() {
        let t = parse("mx (gauss),my (gauss),mz (gauss)\n0.2,-0.1,0.45\n");
        assert_eq!(t.units, Units::Gauss);
        assert_eq!(t.x_nt, vec![20000.0]);
        assert!((t.z_nt[0] - 45000.0).abs() < 1e-6);
        let t = parse("B_x (mG),B_y (mG),B_z (mG)\n200,1,2\n");
        assert_eq!(t.units, Units::MilliGauss);
        assert_eq!(t.x_nt, vec![20000.0]);
        let t = parse("x µT,y µT,z µT\n1,2,3\n");
        assert_eq!(t.units, Units::MicroTesla);
    }

    #[test]
    fn units_option_wins_over_header() {
        let options = TableOptions {
            units: Some(Units::Gauss),
            ..TableOptions::default()
        };
        let t = parse_table("Bx [uT],By [uT],Bz [uT]\n1,2,3\n", &options).unwrap();
        assert_eq!(t.units, Units::Gauss);
        assert_eq!(t.units_source, UnitsSource::Option);
        assert_eq!(t.x_nt, vec![100_000.0]);
    }

    #[test]
    fn mixed_units_header() {
        assert_eq!(
            err("Bx [uT],By [nT],Bz [uT]\n1,2,3\n", &TableOptions::default()),
            "the columns name different units: \"Bx [uT]\" is uT but \"By [nT]\" is nT; convert the file to one unit, or give the units explicitly (e.g. --units uT) if the header is wrong"
        );
    }

    #[test]
    fn accelerometer_and_magnetometer_picks_mag() {
        let t = parse("ax,ay,az,mx,my,mz\n0,0,1,10,20,30\n");
        assert_eq!(t.columns, ["mx", "my", "mz"].map(String::from));
        assert_eq!(t.x_nt, vec![10.0]);
        // Magnetic names beat bare x, y, z.
        let t = parse("x,y,z,hx,hy,hz\n1,2,3,4,5,6\n");
        assert_eq!(t.columns, ["hx", "hy", "hz"].map(String::from));
        // Bare x, y, z beat an unknown prefix.
        let t = parse("sx,sy,sz,x,y,z\n1,2,3,4,5,6\n");
        assert_eq!(t.columns, ["x", "y", "z"].map(String::from));
    }

    #[test]
    fn raw_suffix_and_real_recording_headers() {
        let t = parse("time_unix_s,year,mx_raw,my_raw,mz_raw,ax_raw,ay_raw,az_raw,rotation\n1.0,2013,155,-9,-203,-118,-139,366,yaw1: clockwise\n");
        assert_eq!(t.columns, ["mx_raw", "my_raw", "mz_raw"].map(String::from));
        assert_eq!(t.x_nt, vec![155.0]);
        let t = parse("ax_raw,ay_raw,az_raw,mx_raw,my_raw,mz_raw\n1,2,3,4,5,6\n");
        assert_eq!(t.column_numbers, [4, 5, 6]);
        let t = parse("t_s,mag_x_uT,mag_y_uT,mag_z_uT,acc_x_ms2,acc_y_ms2,acc_z_ms2,gyr_x_rads,gyr_y_rads,gyr_z_rads,opt_qw,opt_qx,opt_qy,opt_qz,movement\n0,0.4,16.1,-42.7,0.08,0.11,9.85,0.003,0.003,0,nan,nan,nan,nan,0\n");
        assert_eq!(t.column_numbers, [2, 3, 4]);
        assert_eq!(t.x_nt, vec![400.0]);
        let t = parse("fixture_set,device,shot,group,grav_x,grav_y,grav_z,mag_x,mag_y,mag_z,grav_unit\nSAP6,BB,0,arbitrary,1.3,0.04,-9.5,-17.25,-2.05,47.025,m/s^2\n");
        assert_eq!(t.column_numbers, [8, 9, 10]);
        let t = parse("t_s,mag_x_gauss,mag_y_gauss,mag_z_gauss\n0.01,0.24,-0.33,-0.38\n");
        assert_eq!(t.units, Units::Gauss);
        assert_eq!(t.x_nt, vec![24000.0]);
        assert_eq!(
            err("t_s,acc_x_g,acc_y_g,acc_z_g\n0.008,0.05,-0.18,-1.01\n", &TableOptions::default()),
            "could not tell which columns hold x, y and z in header \"t_s,acc_x_g,acc_y_g,acc_z_g\"; name them explicitly (e.g. --columns bx,by,bz)"
        );
    }

    #[test]
    fn header_name_variants() {
        for header in [
            "magx,magy,magz",
            "mag_x,mag_y,mag_z",
            "field_x,field_y,field_z",
            "Bx [nT],By [nT],Bz [nT]",
            "B_x (uT),B_y (uT),B_z (uT)",
            "MAG X,MAG Y,MAG Z",
            "x_mag,y_mag,z_mag",
        ] {
            let t = parse(&format!("{header}\n1,2,3\n"));
            assert_eq!(t.column_numbers, [1, 2, 3], "{header}");
        }
    }

    #[test]
    fn only_accelerometer_is_not_taken_for_the_field() {
        assert_eq!(
            err("t,ax,ay,az\n0,1,2,3\n", &TableOptions::default()),
            "could not tell which columns hold x, y and z in header \"t,ax,ay,az\"; name them explicitly (e.g. --columns bx,by,bz)"
        );
        assert_eq!(
            err("a,b,c\n1,2,3\n", &TableOptions::default()),
            "could not tell which columns hold x, y and z in header \"a,b,c\"; name them explicitly (e.g. --columns bx,by,bz)"
        );
    }

    #[test]
    fn explicit_columns_by_name() {
        let options = TableOptions {
            columns: Some([
                ColumnSelector::Name("S1".into()),
                ColumnSelector::Name("s2".into()),
                ColumnSelector::Name("S3".into()),
            ]),
            ..TableOptions::default()
        };
        let t = parse_table("t,s1,s2,s3\n0,1,2,3\n", &options).unwrap();
        assert_eq!(t.columns, ["s1", "s2", "s3"].map(String::from));
        assert_eq!(t.x_nt, vec![1.0]);
        // Units may be left out of the name.
        let options = TableOptions {
            columns: Some(["bx", "by", "bz"].map(|s| s.parse().unwrap())),
            ..TableOptions::default()
        };
        let t = parse_table("Bx [uT],By [uT],Bz [uT]\n1,2,3\n", &options).unwrap();
        assert_eq!(t.x_nt, vec![1000.0]);
    }

    #[test]
    fn explicit_columns_by_index() {
        let options = TableOptions {
            columns: Some([
                ColumnSelector::Index(4),
                ColumnSelector::Index(3),
                ColumnSelector::Index(2),
            ]),
            ..TableOptions::default()
        };
        let t = parse_table("9,1,2,3,8\n9,4,5,6,8\n", &options).unwrap();
        assert_eq!(t.x_nt, vec![3.0, 6.0]);
        assert_eq!(t.y_nt, vec![2.0, 5.0]);
        assert_eq!(t.z_nt, vec![1.0, 4.0]);
        assert_eq!(
            t.columns,
            ["column 4", "column 3", "column 2"].map(String::from)
        );
        let t = parse_table("a,b,c,d\n9,1,2,3\n", &options).unwrap();
        assert_eq!(t.columns, ["d", "c", "b"].map(String::from));
    }

    #[test]
    fn explicit_column_errors() {
        let sel = |a: ColumnSelector| TableOptions {
            columns: Some([a, ColumnSelector::Index(2), ColumnSelector::Index(3)]),
            ..TableOptions::default()
        };
        assert_eq!(
            err("t,bx,by\n1,2,3\n", &sel(ColumnSelector::Name("bq".into()))),
            "there is no column \"bq\": the header has 3 columns: \"t\", \"bx\", \"by\""
        );
        assert_eq!(
            err("t,bx,by\n1,2,3\n", &sel(ColumnSelector::Index(7))),
            "there is no column 7: the header has 3 columns: \"t\", \"bx\", \"by\""
        );
        assert_eq!(
            err("1,2,3\n", &sel(ColumnSelector::Index(0))),
            "there is no column 0: columns are counted from 1"
        );
        assert_eq!(
            err("1,2,3\n", &sel(ColumnSelector::Index(5))),
            "there is no column 5: the first data line (line 1) has 3 columns"
        );
        assert_eq!(
            err("1,2,3\n", &sel(ColumnSelector::Name("bx".into()))),
            "there is no column \"bx\": the file has no header line, so columns can only be chosen by number (1 to 3)"
        );
        assert_eq!(
            err("t,bx,by\n1,2,3\n", &sel(ColumnSelector::Index(3))),
            "column 3 (\"by\") is selected for both x and z; choose three different columns"
        );
    }

    #[test]
    fn rejected_lines_with_line_numbers() {
        let text = "# logger v2\nbx,by,bz\n1,2,3\n\n1,abc,3\n4,5\nnan,1,2\n1,2,inf\n1,,3\n# note\n2e9,0,0\n7,8,9\n";
        let t = parse(text);
        assert_eq!(t.lines, vec![3, 12]);
        assert_eq!(
            rejected(&t),
            vec![
                (5, "column 2 (\"by\") is \"abc\", not a number"),
                (6, "has 2 fields, column 3 (\"bz\") is missing"),
                (7, "column 1 (\"bx\") is not finite (NaN)"),
                (8, "column 3 (\"bz\") is not finite (inf)"),
                (9, "column 2 (\"by\") is empty"),
                (
                    11,
                    "column 1 (\"bx\") is 2e9 nT, not a plausible field (limit 1e9 nT); check the units and columns"
                ),
            ]
        );
    }

    #[test]
    fn rejected_without_header_names_column_number() {
        let t = parse("1,2,3\n1,x,3\n");
        assert_eq!(rejected(&t), vec![(2, "column 2 is \"x\", not a number")]);
    }

    #[test]
    fn plausibility_applies_after_conversion() {
        let t = parse("bx [G],by [G],bz [G]\n20000,0,0\n0.5,0,0\n");
        assert_eq!(
            rejected(&t),
            vec![(
                2,
                "column 1 (\"bx [G]\") is 2e9 nT, not a plausible field (limit 1e9 nT); check the units and columns"
            )]
        );
    }

    #[test]
    fn all_rows_rejected() {
        let e = parse_table("bx,by,bz\n1,x,3\nfoo\n", &TableOptions::default()).unwrap_err();
        assert_eq!(
            e,
            TableError::NoDataRows {
                rejected: 2,
                first: Some(RejectedLine {
                    line: 2,
                    reason: "column 2 (\"by\") is \"x\", not a number".into()
                })
            }
        );
        assert_eq!(
            e.to_string(),
            "no usable rows: all 2 data lines were rejected (line 2: column 2 (\"by\") is \"x\", not a number)"
        );
        assert_eq!(
            err("bx,by,bz\n1,2\n", &TableOptions::default()),
            "no usable rows: the only data line was rejected (line 2: has 2 fields, column 3 (\"bz\") is missing)"
        );
    }

    #[test]
    fn header_only() {
        assert_eq!(
            err("bx,by,bz\n\n# nothing yet\n", &TableOptions::default()),
            "the file has a header but no data rows"
        );
    }

    #[test]
    fn empty() {
        assert_eq!(err("", &TableOptions::default()), "the file is empty");
        assert_eq!(
            err(" \n\r\n\t\n", &TableOptions::default()),
            "the file is empty"
        );
        assert_eq!(
            err("\u{feff}", &TableOptions::default()),
            "the file is empty"
        );
        assert_eq!(
            err("# a\n# b\n", &TableOptions::default()),
            "the file has only comments (2 lines starting with #) and no data"
        );
    }

    #[test]
    fn utf16_and_binary() {
        // "bx,by" as UTF-16LE with BOM.
        let utf16: Vec<u8> = [0xFF, 0xFE, b'b', 0, b'x', 0, b',', 0, b'b', 0, b'y', 0].to_vec();
        let msg = "the file looks like UTF-16 / binary, not text (it starts with a UTF-16 byte-order mark); save it as UTF-8 CSV";
        assert_eq!(
            parse_table_bytes(&utf16, &TableOptions::default())
                .unwrap_err()
                .to_string(),
            msg
        );
        // The same decoded lossily by the caller.
        let lossy = String::from_utf8_lossy(&utf16);
        assert_eq!(err(&lossy, &TableOptions::default()), msg);
        // UTF-16 without BOM: NUL bytes.
        assert_eq!(
            err("b\0x\0,\0", &TableOptions::default()),
            "the file looks like UTF-16 / binary, not text (a NUL byte at byte 2); save it as UTF-8 CSV"
        );
        assert_eq!(
            parse_table_bytes(b"bx,by,bz\n1,2,\xff\n", &TableOptions::default())
                .unwrap_err()
                .to_string(),
            "the file looks like UTF-16 / binary, not text (invalid UTF-8 at byte 14); save it as UTF-8 CSV"
        );
        let garbage: String = "\u{fffd}\u{1}ab\u{fffd}\u{2}cd\u{fffd}\u{3}".into();
        assert_eq!(
            err(&garbage, &TableOptions::default()),
            "the file looks like UTF-16 / binary, not text (6 of its first 10 characters are not printable); save it as UTF-8 CSV"
        );
    }

    #[test]
    fn extra_columns_fine() {
        let t = parse("time,temp,bx,by,bz,status\n0,21.5,1,2,3,ok\n1,21.6,4,5,6,ok,extra\n");
        assert_eq!(t.x_nt, vec![1.0, 4.0]);
        assert_eq!(t.column_numbers, [3, 4, 5]);
        assert!(t.rejected_lines.is_empty());
    }

    #[test]
    fn quoted_fields() {
        let t = parse("\"bx\",\"by\",\"bz\"\n\"1.5\",2,\"3\"\n");
        assert_eq!(t.x_nt, vec![1.5]);
        assert_eq!(t.z_nt, vec![3.0]);
    }

    #[test]
    fn long_and_odd_input_does_not_panic() {
        let long = "é".repeat(100_000);
        let t = parse(&format!("bx,by,bz\n{long},1,2\n1,2,3\n"));
        assert_eq!(t.rejected_lines.len(), 1);
        assert!(t.rejected_lines[0].reason.ends_with("…\", not a number"));
        for text in [
            ",,,\n,,,\n",
            "\"\n",
            "\"unterminated,1,2\n1,2,3\n",
            ";;;\n",
            "\t\t\n",
            "[\n(\n",
            "x\n",
            "µ,é,ß\n1,2,3\n",
            "\u{2212}1,2,3\n",
        ] {
            let _ = parse_table(text, &TableOptions::default());
        }
        assert_eq!(parse("\u{2212}1,2,3\n").x_nt, vec![-1.0]);
    }

    #[test]
    fn random_input_never_panics() {
        // Deterministic xorshift: random mixes of the characters that matter.
        let alphabet: Vec<char> = "0123456789.,;\t \r\n#-+eExyzbmag_[]()\"µé\u{fffd}nai"
            .chars()
            .collect();
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..3000 {
            let mut text = String::new();
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let len = (state % 80) as usize;
            for _ in 0..len {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                text.push(alphabet[(state % alphabet.len() as u64) as usize]);
            }
            let _ = parse_table(&text, &TableOptions::default());
            let _ = parse_table_bytes(text.as_bytes(), &TableOptions::default());
        }
    }

    #[test]
    fn bytes_and_text_agree_on_non_text() {
        // Found by `cargo fuzz run table`: U+FFFE (UTF-8 EF BF BE) then a NUL byte.
        let bytes = b"\xef\xbf\xbe,\x13,3\x01\0\0\0\0\0\0\0\n1\n";
        let text = std::str::from_utf8(bytes).unwrap();
        let from_bytes = parse_table_bytes(bytes, &TableOptions::default()).unwrap_err();
        assert_eq!(
            from_bytes,
            parse_table(text, &TableOptions::default()).unwrap_err()
        );
        assert_eq!(
            from_bytes.to_string(),
            "the file looks like UTF-16 / binary, not text (it starts with a UTF-16 byte-order mark); save it as UTF-8 CSV"
        );
    }
}
