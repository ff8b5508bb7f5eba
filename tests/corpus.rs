//! Corpus replays, on stable:
//! - every file of `fuzz/corpus/<target>/` (the fuzzers' seed corpora) and of
//!   `tests/corpus/<target>/` (inputs that once crashed a fuzz target) goes
//!   through the fuzz target's own checks (`fuzz/src/checks.rs`);
//! - every case of `tests/corpus/bad/cases.tsv` runs the CLI and compares the
//!   exit code and the message (see docs/bad-inputs.md).
#![cfg(not(target_arch = "wasm32"))]

#[path = "../fuzz/src/checks.rs"]
mod checks;

use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files_in(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

fn replay(target: &str, check: fn(&[u8])) {
    let mut n = 0;
    for dir in [
        root().join("fuzz/corpus").join(target),
        root().join("tests/corpus").join(target),
    ] {
        for path in files_in(&dir) {
            let data = std::fs::read(&path).expect("read corpus file");
            let result = std::panic::catch_unwind(|| check(&data));
            assert!(
                result.is_ok(),
                "{target}: {} fails its checks",
                path.display()
            );
            n += 1;
        }
    }
    assert!(n > 0, "no corpus files for {target}");
}

#[test]
fn fuzz_corpus_table() {
    replay("table", checks::table);
}

#[test]
fn fuzz_corpus_serial() {
    replay("serial", checks::serial);
}

#[test]
fn fuzz_corpus_document() {
    replay("document", checks::document);
}

/// One line of `cases.tsv`.
struct Case {
    file: String,
    command: String,
    exit: i32,
    expected: String,
}

fn cases() -> Vec<Case> {
    let text =
        std::fs::read_to_string(root().join("tests/corpus/bad/cases.tsv")).expect("cases.tsv");
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 4, "cases.tsv line {l:?}");
            Case {
                file: f[0].to_string(),
                command: f[1].to_string(),
                exit: f[2].parse().expect("exit code"),
                expected: f[3].to_string(),
            }
        })
        .collect()
}

/// The sample count the CLI reports: `… N samples)` for the fits, rows of CSV for apply.
fn samples_in(command: &str, stdout: &str) -> usize {
    if command == "apply" {
        return stdout.lines().count().saturating_sub(1);
    }
    let end = stdout
        .find(" samples)")
        .expect("a sample count in the output");
    let start = stdout[..end].rfind(' ').map_or(0, |i| i + 1);
    stdout[start..end].parse().expect("sample count")
}

#[test]
fn bad_inputs_give_their_documented_outcome() {
    let cases = cases();
    assert!(cases.len() >= 25, "only {} cases", cases.len());
    let mut failures = Vec::new();
    for case in &cases {
        let rel = format!("tests/corpus/bad/{}", case.file);
        assert!(root().join(&rel).is_file(), "{rel} is missing");
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_fluxcal"));
        cmd.current_dir(root());
        match case.command.as_str() {
            "apply" => cmd.args(["apply", "--calibration", &rel, "data/paper_table1.csv"]),
            "fit-ortho" | "fit-tilt" => cmd.args([case.command.as_str(), &rel]),
            other => panic!("unknown command {other} in cases.tsv"),
        };
        let out = cmd.output().expect("run fluxcal");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let skipped = format!("fluxcal: {rel} line ");
        let (rejected, other): (Vec<&str>, Vec<&str>) =
            stderr.lines().partition(|l| l.starts_with(&skipped));
        let code = out.status.code().unwrap_or(-1);
        let got = if code == 0 {
            format!(
                "works: {} samples, {} rejected",
                samples_in(&case.command, &stdout),
                rejected.len()
            )
        } else {
            let prefix = format!("fluxcal: {rel}: ");
            match other.as_slice() {
                [line] => line.strip_prefix(&prefix).unwrap_or(line).to_string(),
                lines => format!("not one line of error: {lines:?}"),
            }
        };
        // "works: …; warns: TEXT": the fit works and one of its warnings holds TEXT
        let (expected, warns) = match case.expected.split_once("; warns: ") {
            Some((works, text)) => (works, Some(text)),
            None => (case.expected.as_str(), None),
        };
        let warned = warns.is_none_or(|text| {
            stdout
                .lines()
                .any(|l| l.trim_start().starts_with("warning: ") && l.contains(text))
        });
        if code != case.exit || !got.starts_with(expected) || !warned {
            failures.push(format!(
                "{} ({}): exit {code}, {got:?}; expected exit {}, {:?}",
                case.file, case.command, case.exit, case.expected
            ));
        }
        assert!(!stderr.contains("panicked"), "{}: {stderr}", case.file);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
