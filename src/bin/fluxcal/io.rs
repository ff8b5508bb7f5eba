//! Reading the input files (tables, documents, reference series) and writing the outputs.

use std::path::Path;

use fluxcal::certificate::{InputFile, InputHasher};
use fluxcal::reference::ReferenceSeries;
use fluxcal::table::{ColumnSelector, InOrder, Table, TableOptions, TableReader};
use fluxcal::{CalibrationDocument, StepInput, Vector3};

use crate::args::InputArgs;
use crate::output::print_rejected;
use crate::Failure;

pub fn in_file(path: &Path, e: impl std::fmt::Display) -> Failure {
    Failure(format!("{}: {e}", path.display()))
}

fn read_text(path: &Path) -> Result<String, Failure> {
    let bytes =
        std::fs::read(path).map_err(|e| in_file(path, format!("cannot read the file: {e}")))?;
    String::from_utf8(bytes).map_err(|e| {
        in_file(
            path,
            format!(
                "the file is not UTF-8 text (byte {}); save it as UTF-8",
                e.utf8_error().valid_up_to() + 1
            ),
        )
    })
}

/// A step's input from a table: its samples, rejected lines, sample lines and units source.
pub fn step_of<'a>(table: &'a Table, samples: &'a [Vector3<f64>]) -> StepInput<'a> {
    StepInput {
        samples,
        rejected_lines: &table.rejected_lines,
        lines: Some(&table.lines),
        units_source: Some(table.units_source),
        time_s: table.time_s.as_deref(),
        temperature_c: table.temperature_c.as_deref(),
        heading_deg: table.heading_deg.as_deref(),
    }
}

/// Read a reference series file, if one is given; its rejected lines go to stderr.
pub fn read_reference(path: Option<&Path>) -> Result<Option<ReferenceSeries>, Failure> {
    let Some(path) = path else { return Ok(None) };
    let (series, rejected) =
        ReferenceSeries::parse(&read_text(path)?).map_err(|e| in_file(path, e))?;
    print_rejected(path, &rejected);
    Ok(Some(series))
}

/// Whether this system reads a file at an offset without moving a shared position.
const POSITIONAL_READS: bool = cfg!(any(unix, windows));

/// Read up to `buf.len()` bytes of `file` from `offset` (fewer only at its end), without the
/// file position that another thread may be using.
fn read_at(file: &std::fs::File, buf: &mut [u8], offset: u64) -> std::io::Result<usize> {
    let mut done = 0;
    while done < buf.len() {
        #[cfg(unix)]
        let got = std::os::unix::fs::FileExt::read_at(file, &mut buf[done..], offset + done as u64);
        #[cfg(windows)]
        let got =
            std::os::windows::fs::FileExt::seek_read(file, &mut buf[done..], offset + done as u64);
        #[cfg(not(any(unix, windows)))]
        let got: std::io::Result<usize> = {
            let _ = (file, offset);
            Err(std::io::ErrorKind::Unsupported.into())
        };
        match got {
            Ok(0) => break,
            Ok(n) => done += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(done)
}

/// Read a table file through the core's streaming reader, in slices: its two halves on two
/// threads (`fluxcal::table::read_in_halves`), each at its own offset of one handle.
/// The table and its samples (nT) as vectors (the table's three columns are left empty).
pub fn read_table(path: &Path, input: &InputArgs) -> Result<(Table, Vec<Vector3<f64>>), Failure> {
    read_table_hashing(path, input, None)
}

/// [`read_table`], and the file's record for the certificate (its size and SHA-256), made from
/// the bytes as they are read: the file is read once, and the record is of the bytes the
/// table was read from.
pub fn read_table_recorded(
    path: &Path,
    input: &InputArgs,
) -> Result<(Table, Vec<Vector3<f64>>, InputFile), Failure> {
    let mut hasher = InputHasher::default();
    let (table, samples) = read_table_hashing(path, input, Some(&mut hasher))?;
    Ok((table, samples, hasher.record(&path.display().to_string())))
}

/// SHA-256's time per byte against the table reader's ([`fluxcal::table::InOrder::cost`]):
/// 30.8 MB hashed in 34–38 ms (the `sha2` crate with the SHA extensions) against read into a
/// table by one reader in 62–120 ms on this 2-core machine; `benches/parse.rs`' file routes
/// (`FLUXCAL_BENCH_FILE`) time 0, 0.25, 0.4 and 0.55.
const HASH_COST: f64 = 0.4;

fn read_table_hashing(
    path: &Path,
    input: &InputArgs,
    mut hasher: Option<&mut InputHasher>,
) -> Result<(Table, Vec<Vector3<f64>>), Failure> {
    use std::io::Read;
    /// Bytes read at a time.
    const SLICE_BYTES: usize = 1 << 20;
    let columns = match &input.columns {
        Some(c) if c.len() != 3 => {
            return Err(Failure(format!(
                "--columns needs three columns (x,y,z), got {}",
                c.len()
            )))
        }
        Some(c) => Some([0, 1, 2].map(|i| {
            c[i].parse::<ColumnSelector>()
                .unwrap_or_else(|e| match e {})
        })),
        None => None,
    };
    let scale_nt_per_count = match input.scale_nt_per_count.as_deref() {
        None => None,
        Some(&[x, y, z]) => Some([x, y, z]),
        Some(s) => {
            return Err(Failure(format!(
                "--scale-nt-per-count needs three numbers (nT per count of x,y,z), got {}",
                s.len()
            )))
        }
    };
    let options = TableOptions {
        columns,
        units: input.units,
        scale_nt_per_count,
        ..TableOptions::default()
    };
    let cannot = |e: std::io::Error| in_file(path, format!("cannot read the file: {e}"));
    // One handle, so that one file is read even if the path is replaced meanwhile; the two
    // threads read it at their own offsets.
    let file = std::fs::File::open(path).map_err(cannot)?;
    let meta = file.metadata().map_err(cannot)?;
    if !meta.is_file() || meta.len() == 0 || !POSITIONAL_READS {
        // a pipe or a device (`/dev/stdin`), or a file that reports no size (procfs): in order
        // to its end
        let mut reader = TableReader::new(options);
        let mut buf = vec![0u8; SLICE_BYTES];
        let mut file = &file;
        loop {
            let n = match file.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(cannot(e)),
            };
            reader.push(&buf[..n]);
            if let Some(h) = hasher.as_mut() {
                h.update(&buf[..n]);
            }
        }
        return reader.finish_vectors().map_err(|e| in_file(path, e));
    }
    // Bytes `from..to` given slice by slice (a file cut shorter meanwhile ends the part).
    let read = |from: u64, to: u64, take: &mut dyn FnMut(&[u8])| -> Result<(), Failure> {
        let mut buf = vec![0u8; SLICE_BYTES];
        let mut at = from;
        while at < to {
            let want = usize::try_from(to - at).map_or(SLICE_BYTES, |w| w.min(SLICE_BYTES));
            let n = read_at(&file, &mut buf[..want], at).map_err(cannot)?;
            if n == 0 {
                break;
            }
            take(&buf[..n]);
            at += n as u64;
        }
        Ok(())
    };
    let line_start_from = |at: u64| -> Result<Option<u64>, Failure> {
        let mut window = vec![0u8; 1 << 16];
        let n = read_at(&file, &mut window, at).map_err(cannot)?;
        Ok(window[..n]
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| at + i as u64 + 1))
    };
    let hashing = hasher.is_some();
    let mut hash = |bytes: &[u8]| {
        if let Some(h) = hasher.as_mut() {
            h.update(bytes);
        }
    };
    let in_order = hashing.then_some(InOrder {
        bytes: &mut hash,
        cost: HASH_COST,
    });
    // A file that grows while it is read (a logger still writing) is read to its size now.
    let reader =
        fluxcal::table::read_in_halves(options, meta.len(), read, line_start_from, in_order)?;
    reader.finish_vectors().map_err(|e| in_file(path, e))
}

pub fn read_document(path: &Path) -> Result<CalibrationDocument, Failure> {
    CalibrationDocument::from_json(&read_text(path)?).map_err(|e| in_file(path, e))
}

pub fn write_output(path: Option<&Path>, text: &str) -> Result<(), Failure> {
    match path {
        Some(p) => {
            std::fs::write(p, text).map_err(|e| in_file(p, format!("cannot write the file: {e}")))
        }
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// The record of an input file for the certificate: its name as given, size and SHA-256.
pub fn input_file(path: &Path) -> Result<InputFile, Failure> {
    use std::io::Read;
    let mut file = std::fs::File::open(path).map_err(|e| in_file(path, e))?;
    let mut hasher = InputHasher::default();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buf).map_err(|e| in_file(path, e))?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(hasher.record(&path.display().to_string()))
}

/// The time now, RFC 3339 UTC to the second.
pub fn now_utc() -> String {
    let s = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    fluxcal::certificate::rfc3339_utc(s as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The record made as the file is read in two halves on two threads is the file's size and
    /// SHA-256, as `sha256sum` gives them: the paper's table 1 12 000 times, 4 440 009 bytes.
    #[test]
    fn a_file_read_in_two_halves_is_recorded_with_its_sha256() {
        let table = std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper_table1.csv"),
        )
        .unwrap();
        let rows: String = table
            .lines()
            .filter(|l| l.starts_with(|c: char| c.is_ascii_digit()))
            .map(|l| format!("{}\n", l.split_once(',').unwrap().1))
            .collect();
        let big = format!("bx,by,bz\n{}", rows.repeat(12_000));
        assert!(big.len() as u64 > fluxcal::table::PARALLEL_MIN_BYTES);
        let path =
            std::env::temp_dir().join(format!("fluxcal-io-sha256-{}.csv", std::process::id()));
        std::fs::write(&path, &big).unwrap();
        let input = InputArgs {
            units: None,
            columns: None,
            scale_nt_per_count: None,
        };
        let got = read_table_recorded(&path, &input);
        let _ = std::fs::remove_file(&path);
        let (table, samples, record) = got.unwrap_or_else(|e| panic!("{}", e.0));
        assert_eq!(samples.len(), 240_000);
        assert_eq!(table.lines.last(), Some(&240_001));
        assert_eq!(record.bytes, 4_440_009);
        assert_eq!(
            record.sha256,
            "18017816ecf18b610a24bbd09d63ef0acf210c8f03cb4158d45da403fee187f4"
        );
        assert_eq!(record.name, path.display().to_string());
    }
}
