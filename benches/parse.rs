//! Throughput of the core's streaming table reader on a plain logger CSV (criterion).
//!
//! ```sh
//! cargo bench --bench parse
//! ```
//!
//! The input is made in memory: a `bx,by,bz` header and 10⁶ lines like a logger writes them
//! (`-21080.123,27249.456,35086.789`, three decimals, seeded), about 31 MB. It is pushed through
//! [`TableReader`] in 1 MiB chunks, as the CLI and the page push a file; criterion reports
//! bytes per second. `FLUXCAL_BENCH_QUICK=1` measures for less time.
//!
//! `FLUXCAL_BENCH_FILE=path` (a file of 4 MiB or more, such as `fluxcal simulate`'s 10⁶
//! attitudes) also times the CLI's route, read from the file at two offsets: the two halves
//! alone, then SHA-256 by a second reading (the CLI before the record was made as the file is
//! read), and SHA-256 of the bytes as read ([`InOrder`]) at several costs (where the file is
//! cut). The routes alternate, `FLUXCAL_BENCH_ROUNDS` rounds (15); medians, ms.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, Throughput};
use fluxcal::certificate::InputHasher;
use fluxcal::table::{read_in_halves, InOrder, TableOptions, TableReader};

/// Data lines in the generated file.
const LINES: usize = 1_000_000;
/// Bytes per push, as the CLI reads a file.
const CHUNK_BYTES: usize = 1 << 20;

/// A `bx,by,bz` CSV of `lines` rows with three-decimal values around the Earth's field, nT.
fn logger_csv(lines: usize) -> Vec<u8> {
    use std::io::Write;
    let mut out = Vec::with_capacity(lines * 32 + 16);
    out.extend_from_slice(b"bx,by,bz\n");
    // A small LCG: the same file on every run, without a dependency.
    let mut state: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as i64
    };
    for _ in 0..lines {
        let [x, y, z] = [0, 1, 2].map(|_| next() % 60_000_000 - 30_000_000);
        let f = |v: i64| {
            format!(
                "{}{}.{:03}",
                if v < 0 { "-" } else { "" },
                v.abs() / 1000,
                v.abs() % 1000
            )
        };
        writeln!(out, "{},{},{}", f(x), f(y), f(z)).unwrap();
    }
    out
}

fn read(bytes: &[u8]) -> usize {
    let mut r = TableReader::new(TableOptions::default());
    for chunk in bytes.chunks(CHUNK_BYTES) {
        r.push(chunk);
    }
    r.finish().map_or(0, |t| t.len())
}

/// Bytes `from..to` of `file` at their offset, slice by slice, to `take` (as the CLI reads).
fn read_at(file: &std::fs::File, from: u64, to: u64, take: &mut dyn FnMut(&[u8])) {
    use std::os::unix::fs::FileExt;
    let mut buf = vec![0u8; CHUNK_BYTES];
    let mut at = from;
    while at < to {
        let want = usize::try_from(to - at).map_or(CHUNK_BYTES, |w| w.min(CHUNK_BYTES));
        let n = file.read_at(&mut buf[..want], at).unwrap();
        if n == 0 {
            break;
        }
        take(&buf[..n]);
        at += n as u64;
    }
}

/// The file read in two halves as the CLI reads it; with `hash`, SHA-256 of its bytes as they
/// are read, at that cost. The samples read and the digest (empty without one).
fn read_file_in_halves(path: &str, hash: Option<f64>) -> (usize, String) {
    let file = std::fs::File::open(path).unwrap();
    let total = file.metadata().unwrap().len();
    let read = |from: u64, to: u64, take: &mut dyn FnMut(&[u8])| -> Result<(), ()> {
        read_at(&file, from, to, take);
        Ok(())
    };
    let line_start_from = |at: u64| -> Result<Option<u64>, ()> {
        let mut window = Vec::new();
        read_at(&file, at, at + (1 << 16), &mut |b| {
            window.extend_from_slice(b)
        });
        Ok(window
            .iter()
            .position(|&b| b == b'\n')
            .map(|i| at + i as u64 + 1))
    };
    let mut hasher = InputHasher::default();
    let mut update = |b: &[u8]| hasher.update(b);
    let in_order = hash.map(|cost| InOrder {
        bytes: &mut update,
        cost,
    });
    let reader = read_in_halves(
        TableOptions::default(),
        total,
        read,
        line_start_from,
        in_order,
    )
    .unwrap();
    let n = reader.finish_vectors().map_or(0, |(_, s)| s.len());
    let digest = if hash.is_some() {
        hasher.record("").sha256
    } else {
        String::new()
    };
    (n, digest)
}

/// SHA-256 of a file by a second reading, in order (the CLI's record before).
fn hash_file(path: &str) -> String {
    use std::io::Read;
    let mut file = std::fs::File::open(path).unwrap();
    let mut hasher = InputHasher::default();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buf).unwrap();
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    hasher.record("").sha256
}

/// The CLI's routes through a file, alternated; medians printed.
fn file_routes(path: &str) {
    let rounds: usize = std::env::var("FLUXCAL_BENCH_ROUNDS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(15);
    let want = hash_file(path);
    type Route<'a> = Box<dyn Fn() -> (usize, String) + 'a>;
    let mut routes: Vec<(String, Route)> = vec![
        (
            "halves".into(),
            Box::new(|| read_file_in_halves(path, None)),
        ),
        (
            "halves, then SHA-256 by a second reading".into(),
            Box::new(|| (read_file_in_halves(path, None).0, hash_file(path))),
        ),
    ];
    for cost in [0.0, 0.25, 0.4, 0.55] {
        routes.push((
            format!("halves, SHA-256 as read (cost {cost})"),
            Box::new(move || read_file_in_halves(path, Some(cost))),
        ));
    }
    let mut ms = vec![Vec::new(); routes.len()];
    for _ in 0..rounds {
        for (i, (_, route)) in routes.iter().enumerate() {
            let t = std::time::Instant::now();
            let (n, digest) = black_box(route());
            ms[i].push(t.elapsed().as_secs_f64() * 1e3);
            assert!(n > 0 && (digest.is_empty() || digest == want));
        }
    }
    for ((name, _), mut v) in routes.iter().zip(ms) {
        v.sort_by(f64::total_cmp);
        println!(
            "file route: {name}: median {:.1} ms (min {:.1}, {rounds} rounds)",
            v[v.len() / 2],
            v[0]
        );
    }
}

fn main() {
    if let Some(path) = std::env::var_os("FLUXCAL_BENCH_FILE") {
        file_routes(&path.to_string_lossy());
    }
    let quick = std::env::var_os("FLUXCAL_BENCH_QUICK").is_some_and(|v| v != "0");
    let mut c = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(if quick { 200 } else { 1000 }))
        .measurement_time(Duration::from_millis(if quick { 1000 } else { 5000 }))
        .nresamples(2000)
        .without_plots()
        .configure_from_args();
    let csv = logger_csv(LINES);
    assert_eq!(read(&csv), LINES, "the generated file must read whole");
    let mut g = c.benchmark_group("table_reader");
    g.throughput(Throughput::Bytes(csv.len() as u64));
    g.bench_function("xyz_csv_1e6_lines_1MiB_chunks", |b| {
        b.iter(|| black_box(read(black_box(&csv))));
    });
    g.finish();
    c.final_summary();
}
