//! The `fluxcal` command line, end to end: exit codes, one-line reasons, documents.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fluxcal(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fluxcal"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        let p = std::env::temp_dir().join(format!("fluxcal-cli-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn file(&self, name: &str, text: &str) -> String {
        let p = self.0.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).to_string_lossy().into_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        std::fs::remove_dir_all(&self.0).ok();
    }
}

#[test]
fn demo_prints_the_papers_figures_and_ours() {
    let o = fluxcal(&["demo"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    for want in [
        "0.5974",
        "0.59739",
        "-0.7875",
        "-0.78763",
        "-0.1035",
        "-0.10384",
        "269.8->37.5",
        "807.6->127.8",
        "0.2625",
        "0.31280",
        "-0.1440",
        "-0.09366",
        "389->84.1",
        "389->2.98",
        "held-out |B| error RMS (leave-one-out) 3.56 nT (angles model 47.4 nT)",
    ] {
        assert!(s.contains(want), "demo lacks {want:?}:\n{s}");
    }
}

#[test]
fn fit_ortho_json_is_the_calibration_document() {
    // The default model is auto, as on the page: it compares the candidates.
    let o = fluxcal(&["fit-ortho", &data("paper_table1.csv"), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let compared = doc["orthogonality"]["model_choice"]["compared"]
        .as_array()
        .unwrap();
    assert_eq!(compared[0]["model"], "angles", "{compared:?}");
    // The paper's model, by name.
    let o = fluxcal(&[
        "fit-ortho",
        &data("paper_table1.csv"),
        "--model",
        "angles",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["format"], "fluxcal/2");
    assert!(doc["tilt"].is_null());
    let a = doc["orthogonality"]["alpha_deg"].as_f64().unwrap();
    assert!((a - 0.5974).abs() < 1e-3);
    assert_eq!(doc["orthogonality"]["model"], "angles");
    assert_eq!(doc["orthogonality"]["samples"], 20);
}

#[test]
fn calibrate_then_apply_then_fit_tilt_with_the_calibration() {
    let dir = TempDir::new("calibrate");
    let cal = dir.path("cal.json");
    let o = fluxcal(&[
        "calibrate",
        "--ortho",
        &data("paper_table1.csv"),
        "--tilt",
        &data("paper_table2.csv"),
        "-o",
        &cal,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("theta_deg"));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    assert!((doc["tilt"]["theta_deg"].as_f64().unwrap() - 0.3128).abs() < 1e-3);

    let out = dir.path("corrected.csv");
    let o = fluxcal(&[
        "apply",
        "--calibration",
        &cal,
        &data("paper_table2.csv"),
        "-o",
        &out,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(&out).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("bx_nt,by_nt,bz_nt,total_nt"));
    let bz: Vec<f64> = lines
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(bz.len(), 30);
    let ptp =
        bz.iter().cloned().fold(f64::MIN, f64::max) - bz.iter().cloned().fold(f64::MAX, f64::min);
    assert!(ptp < 3.5, "corrected Bz ptp {ptp}");

    let o = fluxcal(&[
        "fit-tilt",
        &data("paper_table2.csv"),
        "--calibration",
        &cal,
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(
        doc["orthogonality"]["alpha_deg"].is_f64(),
        "fit-tilt carries the orthogonality it applied"
    );
    assert!((doc["tilt"]["phi_deg"].as_f64().unwrap() + 0.0937).abs() < 1e-3);
    // The CLI's solver is the core's default, as in the JS API (the closed form), unless asked.
    let default_method = serde_json::to_value(fluxcal::TiltOptions::default().method).unwrap();
    assert_eq!(doc["tilt"]["method"], default_method);
    let o = fluxcal(&[
        "fit-tilt",
        &data("paper_table2.csv"),
        "--calibration",
        &cal,
        "--method",
        "lm",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let lm: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(lm["tilt"]["method"], "lm");
    let theta = |d: &serde_json::Value| d["tilt"]["theta_deg"].as_f64().unwrap();
    assert!(
        (theta(&lm) - theta(&doc)).abs() < 1e-9,
        "LM and the closed form disagree"
    );
}

#[test]
fn simulate_then_fit_recovers_the_sensor() {
    let dir = TempDir::new("simulate");
    let f = dir.path("sim.csv");
    let o = fluxcal(&[
        "simulate",
        "--samples",
        "300",
        "--alpha-deg",
        "1.2",
        "--beta-deg",
        "-0.4",
        "--gamma-deg",
        "0.3",
        "--gains",
        "1.01,0.99,1",
        "--offsets-nt",
        "150,-80,40",
        "--noise-nt",
        "1",
        "--seed",
        "5",
        "-o",
        &f,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = fluxcal(&["fit-ortho", &f, "--model", "full", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let ortho = &doc["orthogonality"];
    for (k, truth) in [("alpha_deg", 1.2), ("beta_deg", -0.4), ("gamma_deg", 0.3)] {
        let v = ortho[k].as_f64().unwrap();
        let se = ortho["std_err"][k].as_f64().unwrap();
        assert!(
            (v - truth).abs() < 3.0 * se,
            "{k}: {v} ± {se}, truth {truth}"
        );
    }
}

#[test]
fn paper_cg_method_from_the_cli() {
    let o = fluxcal(&[
        "fit-tilt",
        &data("paper_table2.csv"),
        "--method",
        "paper-cg",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let doc: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(doc["tilt"]["method"], "paper-cg");
    // A huge step makes the paper's method diverge: a clear refusal, not NaN.
    let o = fluxcal(&[
        "fit-tilt",
        &data("paper_table2.csv"),
        "--method",
        "paper-cg",
        "--cg-step",
        "1",
    ]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("the paper-cg solver diverged after"), "{e}");
    assert!(e.contains("reduce the step scales (--cg-step)"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn failures_exit_non_zero_with_one_line() {
    let dir = TempDir::new("failures");
    let cases: Vec<(Vec<String>, String)> = vec![
        (
            vec!["fit-ortho".into(), dir.path("missing.csv")],
            format!("fluxcal: {}: cannot read the file: No such file or directory (os error 2)", dir.path("missing.csv")),
        ),
        (
            vec!["fit-ortho".into(), dir.file("few.csv", "bx,by,bz\n1,2,3\n4,5,6\n7,8,9\n")],
            format!("fluxcal: {}: fewer samples than parameters: the angles model needs at least 5 samples, got 3", dir.path("few.csv")),
        ),
        (
            vec!["fit-tilt".into(), data("paper_table2.csv"), "--calibration".into(), dir.file("future.json", r#"{"format":"fluxcal/9"}"#)],
            format!("fluxcal: {}: the calibration document is format fluxcal/9, newer than this fluxcal reads (fluxcal/2); update fluxcal", dir.path("future.json")),
        ),
        (
            vec!["fit-tilt".into(), data("paper_table1.csv")],
            String::from("fluxcal: "),
        ),
    ];
    for (args, want) in cases {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = fluxcal(&args);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
        assert!(e.starts_with(&want), "{args:?}:\n got  {e}\n want {want}");
        assert!(!e.contains("panicked"));
    }
}

#[test]
fn field_json_is_noaas_test_value() {
    // WMM2025 technical report, Table 6: 2025.0, 0 km, 80 N 0 E:
    // X 6521.6, Y 145.9, Z 54791.5, F 55178.5 nT, I 83.21, D 1.28 degrees.
    let o = fluxcal(&[
        "field",
        "--lat",
        "80",
        "--lon",
        "0",
        "--date",
        "2025-01-01",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    for (key, want, tol) in [
        ("x_nt", 6521.6, 0.09),
        ("y_nt", 145.9, 0.09),
        ("z_nt", 54791.5, 0.09),
        ("f_nt", 55178.5, 0.09),
        ("inclination_deg", 83.21, 0.0051),
        ("declination_deg", 1.28, 0.0051),
    ] {
        let got = v[key].as_f64().unwrap();
        assert!((got - want).abs() <= tol, "{key}: {got}, NOAA {want}");
    }
    assert_eq!(v["model"], "WMM2025");
    assert_eq!(v["date_decimal_year"], 2025.0);
    assert_eq!(v["site"]["lat_deg"], 80.0);
    assert_eq!(v["uncertainty"]["f_nt"], 138.0);

    let o = fluxcal(&["field", "--lat", "95", "--lon", "0", "--date", "2026-01-01"]);
    assert!(!o.status.success());
    assert_eq!(
        stderr(&o).trim(),
        "fluxcal: latitude 95 is outside -90..90 degrees"
    );
}

#[test]
fn calibrate_prints_the_deviation_card_of_a_turn_with_reference_headings() {
    // A level turn of the paper's sensor, with the turntable's heading of each sample: the
    // sensor's heading (360° − the level field's azimuth) less a compass deviation of
    // 1° sin H + 0.5° cos 2H.
    let turn = fluxcal::SimulationOptions {
        run: fluxcal::RunKind::LevelTurn,
        samples: 36,
        orthogonality: fluxcal::paper::PAPER_ORTHOGONALITY,
        tilt: fluxcal::TiltAngles {
            theta_deg: 0.3,
            phi_deg: -0.1,
        },
        seed: 9,
        ..fluxcal::SimulationOptions::default()
    };
    let raw = fluxcal::simulate(&turn).unwrap();
    let level = fluxcal::simulate(&fluxcal::SimulationOptions {
        orthogonality: fluxcal::OrthogonalityModel::angles(0.0, 0.0, 0.0),
        tilt: fluxcal::TiltAngles::default(),
        noise_nt: 0.0,
        ..turn
    })
    .unwrap();
    let mut csv = String::from("bx,by,bz,heading_deg\n");
    for (b, a) in raw.iter().zip(fluxcal::azimuths_deg(&level)) {
        let h = 360.0 - a;
        let h = h - (h.to_radians().sin() + 0.5 * (2.0 * h.to_radians()).cos());
        csv.push_str(&format!("{:.1},{:.1},{:.1},{:.2}\n", b.x, b.y, b.z, h));
    }
    let dir = TempDir::new("deviation");
    let file = dir.file("turn.csv", &csv);
    let cal = dir.path("cal.json");
    let o = fluxcal(&[
        "calibrate",
        "--ortho",
        &data("paper_table1.csv"),
        "--tilt",
        &file,
        "-o",
        &cal,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    println!("{s}");
    assert!(s.contains("deviation card (36 reference headings; measured heading 360° − atan2(By, Bx); δ = measured − reference)"), "{s}");
    assert!(s.contains("heading error after both corrections"), "{s}");
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    let b = doc["deviation"]["b_deg"].as_f64().unwrap();
    assert!((b - 1.0).abs() < 0.05, "B {b}");
    assert_eq!(doc["deviation"]["table"].as_array().unwrap().len(), 24);
}

#[test]
fn robust_off_fits_every_sample_in_fit_tilt_and_in_both_steps_of_calibrate() {
    let dir = TempDir::new("robust");
    let (turn, ortho) = (dir.path("turn.csv"), dir.path("ortho.csv"));
    for (run, f) in [("level-turn", &turn), ("attitudes", &ortho)] {
        let o = fluxcal(&[
            "simulate",
            "--run",
            run,
            "--samples",
            "360",
            "--theta-deg",
            "0.3",
            "-o",
            f,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    // one spike in each file: 5000 nT on z
    for f in [&turn, &ortho] {
        let text = std::fs::read_to_string(f).unwrap();
        let last = text.lines().last().unwrap().to_string();
        let mut v: Vec<f64> = last.split(',').map(|x| x.parse().unwrap()).collect();
        v[2] += 5000.0;
        std::fs::write(f, format!("{text}{},{},{}\n", v[0], v[1], v[2])).unwrap();
    }
    let outliers =
        |doc: &serde_json::Value, step: &str| doc[step]["outliers"].as_array().map_or(0, Vec::len);
    let json = |args: &[&str]| -> serde_json::Value {
        let o = fluxcal(args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_str(&stdout(&o)).unwrap()
    };
    assert_eq!(outliers(&json(&["fit-tilt", &turn, "--json"]), "tilt"), 1);
    assert_eq!(
        outliers(
            &json(&["fit-tilt", &turn, "--robust", "off", "--json"]),
            "tilt"
        ),
        0
    );
    let cal = dir.path("cal.json");
    for (robust, want) in [("on", 1), ("off", 0)] {
        let o = fluxcal(&[
            "calibrate",
            "--ortho",
            &ortho,
            "--tilt",
            &turn,
            "--robust",
            robust,
            "-o",
            &cal,
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let doc: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
        assert_eq!(outliers(&doc, "orthogonality"), want, "--robust {robust}");
        assert_eq!(outliers(&doc, "tilt"), want, "--robust {robust}");
    }
}

/// A file of 4 MiB or more is read in two halves on two threads: the same fit and the same
/// skipped lines, numbered in the file, as when the same bytes come through a pipe (read in
/// order), with a line that is not a number in the first half and a time that goes back and a
/// line that is no row in the second (whose reasons name their lines).
#[test]
fn a_large_file_read_in_two_halves_gives_what_reading_it_in_order_gives() {
    use std::io::Write;
    let dir = TempDir::new("halves");
    let sim = dir.path("sim.csv");
    let o = fluxcal(&[
        "simulate",
        "--run",
        "attitudes",
        "--samples",
        "160000",
        "--alpha-deg",
        "0.6",
        "--gains",
        "1.003,0.996,1",
        "--offsets-nt",
        "-330,-270,200",
        "-o",
        &sim,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&sim).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\nt,bx,by,bz\n", lines.next().unwrap());
    assert_eq!(lines.next(), Some("bx,by,bz"));
    for (j, row) in lines.enumerate() {
        // sample j is on line j + 3
        let t = j as f64 * 0.01;
        let line = match j {
            30_000 => format!("{t},abc,1,2"),
            120_000 => format!("{},{row}", t - 5.0),
            130_000 => "not a row".to_string(),
            _ => format!("{t},{row}"),
        };
        out.push_str(&line);
        out.push('\n');
    }
    assert!(out.len() >= 4 << 20, "{} bytes", out.len());
    let file = dir.file("timed.csv", &out);
    let in_halves = fluxcal(&["fit-ortho", &file, "--model", "full"]);
    assert!(in_halves.status.success(), "{}", stderr(&in_halves));
    let mut child = Command::new(env!("CARGO_BIN_EXE_fluxcal"))
        .args(["fit-ortho", "/dev/stdin", "--model", "full"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut pipe = child.stdin.take().unwrap();
    let bytes = out.clone().into_bytes();
    let writer = std::thread::spawn(move || pipe.write_all(&bytes));
    let in_order = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(in_order.status.success(), "{}", stderr(&in_order));
    assert_eq!(stdout(&in_halves), stdout(&in_order));
    let skipped = stderr(&in_halves).replace(&file, "FILE");
    assert_eq!(skipped, stderr(&in_order).replace("/dev/stdin", "FILE"));
    for want in [
        "FILE line 30003: skipped: column 2",
        "FILE line 120003: skipped: time 1195.0 s is not after the previous sample's (1199.99 s, line 120002)",
        "FILE line 130003: skipped:",
    ] {
        assert!(skipped.contains(want), "{want}\n{skipped}");
    }
}

#[test]
fn apply_writes_iaga2002_that_reads_back_and_refuses_it_without_times() {
    let dir = TempDir::new("iaga");
    let cal = dir.path("cal.json");
    let o = fluxcal(&["fit-ortho", &data("paper_table1.csv"), "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(&cal, stdout(&o)).unwrap();
    // Table 1 with a time per sample
    let table1 = std::fs::read_to_string(data("paper_table1.csv")).unwrap();
    let mut timed = String::new();
    let rows = table1.lines().filter(|l| !l.starts_with('#'));
    for (i, l) in rows.enumerate() {
        let t = if i == 0 {
            "utc".to_string()
        } else {
            format!("2024-03-01T00:{:02}:00.250Z", i - 1)
        };
        timed.push_str(&format!("{t},{l}\n"));
    }
    let timed = dir.file("timed.csv", &timed);
    let o = fluxcal(&["apply", "--calibration", &cal, &timed, "--format", "csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv: Vec<Vec<f64>> = stdout(&o)
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let iaga = dir.path("corrected.iaga");
    let o = fluxcal(&[
        "apply",
        "--calibration",
        &cal,
        &timed,
        "--format",
        "iaga2002",
        "-o",
        &iaga,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&iaga).unwrap();
    assert!(
        text.starts_with(" Format                 IAGA-2002"),
        "{text}"
    );
    assert!(text.contains(" # timed.csv corrected with the calibration cal.json"));
    // read back through the table reader: the CSV's samples to the written 0.01 nT
    let back =
        fluxcal::table::parse_table(&text, &fluxcal::table::TableOptions::default()).unwrap();
    assert_eq!(back.len(), csv.len());
    for (i, row) in csv.iter().enumerate() {
        for (axis, got) in [&back.x_nt, &back.y_nt, &back.z_nt].into_iter().enumerate() {
            assert!((got[i] - row[axis]).abs() <= 0.005 + 1e-9, "sample {i}");
        }
    }
    let times = back.time_s.unwrap();
    assert_eq!(times[0], 1_709_251_200.25);
    assert_eq!(times[19] - times[0], 19.0 * 60.0);

    let o = fluxcal(&[
        "apply",
        "--calibration",
        &cal,
        &data("paper_table1.csv"),
        "--format",
        "iaga2002",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "fluxcal: {}: IAGA-2002 data need each sample's date and time, and these samples have none (the file has no time column); write CSV instead, or give the file a time column (ISO 8601 UTC such as 2026-03-01T12:00:00Z, or seconds since 1970)\n",
            data("paper_table1.csv")
        )
    );
}

/// The certificate's record of a table file is made from the bytes as the reader reads them
/// (once; in order from a pipe, which cannot be read a second time): its size and SHA-256 are
/// the file's, as `sha256sum` gives them. (A file read in two halves: `io.rs`'s unit test.)
#[test]
fn the_certificate_records_the_sha256_of_the_file_as_read() {
    let input = |o: &Output| {
        assert!(o.status.success(), "{}", stderr(o));
        let doc: serde_json::Value = serde_json::from_str(&stdout(o)).unwrap();
        let i = &doc["provenance"]["inputs"][0];
        (
            i["bytes"].as_u64().unwrap(),
            i["sha256"].as_str().unwrap().to_string(),
        )
    };
    let want = (
        723,
        "4817a248580c359f8e3142342457fb9912b571283b323a47d60b13e1776b9596".to_string(),
    );
    let o = fluxcal(&["fit-ortho", &data("paper_table1.csv"), "--json"]);
    assert_eq!(input(&o), want);
    #[cfg(unix)]
    {
        use std::io::Write;
        let mut child = Command::new(env!("CARGO_BIN_EXE_fluxcal"))
            .args(["fit-ortho", "/dev/stdin", "--json"])
            .stdin(std::process::Stdio::piped())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let text = std::fs::read(data("paper_table1.csv")).unwrap();
        child.stdin.take().unwrap().write_all(&text).unwrap();
        assert_eq!(input(&child.wait_with_output().unwrap()), want);
    }
}
