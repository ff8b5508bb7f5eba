//! TEMPORARY shim until the real parser lands (being written in parallel).
use serde::{Deserialize, Serialize};
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Units {
    #[serde(rename = "nT")]
    NanoTesla,
    #[serde(rename = "uT")]
    MicroTesla,
    #[serde(rename = "mG")]
    MilliGauss,
    #[serde(rename = "G")]
    Gauss,
}
impl Units {
    pub fn nt_per_unit(self) -> f64 {
        match self {
            Units::NanoTesla => 1.0,
            Units::MicroTesla => 1e3,
            Units::MilliGauss => 100.0,
            Units::Gauss => 1e5,
        }
    }
    pub fn label(self) -> &'static str {
        "nT"
    }
}
impl std::str::FromStr for Units {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "nT" => Ok(Units::NanoTesla),
            "uT" => Ok(Units::MicroTesla),
            "mG" => Ok(Units::MilliGauss),
            "G" => Ok(Units::Gauss),
            _ => Err("bad units".into()),
        }
    }
}
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ColumnSelector {
    Index(usize),
    Name(String),
}
#[derive(Clone, Debug, Default)]
pub struct TableOptions {
    pub columns: Option<[ColumnSelector; 3]>,
    pub units: Option<Units>,
}
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RejectedLine {
    pub line: usize,
    pub reason: String,
}
#[derive(Clone, Debug)]
pub struct Table {
    pub x_nt: Vec<f64>,
    pub y_nt: Vec<f64>,
    pub z_nt: Vec<f64>,
    pub lines: Vec<usize>,
    pub columns: [String; 3],
    pub units: Units,
    pub has_header: bool,
    pub rejected_lines: Vec<RejectedLine>,
}
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    #[error("the file is empty")]
    Empty,
}
pub fn parse_table(text: &str, options: &TableOptions) -> Result<Table, TableError> {
    let f = options.units.map_or(1.0, |u| u.nt_per_unit());
    let (mut x, mut y, mut z, mut lines, mut rej) = (vec![], vec![], vec![], vec![], vec![]);
    for (i, l) in text.lines().enumerate() {
        if l.starts_with('#') || l.trim().is_empty() || l.starts_with("sample") {
            continue;
        }
        let v: Vec<f64> = l.split(',').filter_map(|s| s.trim().parse().ok()).collect();
        if v.len() < 3 {
            rej.push(RejectedLine {
                line: i + 1,
                reason: "bad".into(),
            });
            continue;
        }
        let n = v.len();
        x.push(v[n - 3] * f);
        y.push(v[n - 2] * f);
        z.push(v[n - 1] * f);
        lines.push(i + 1);
    }
    if x.is_empty() {
        return Err(TableError::Empty);
    }
    Ok(Table {
        x_nt: x,
        y_nt: y,
        z_nt: z,
        lines,
        columns: ["bx".into(), "by".into(), "bz".into()],
        units: options.units.unwrap_or(Units::NanoTesla),
        has_header: true,
        rejected_lines: rej,
    })
}
