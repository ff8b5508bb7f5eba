//! Native benchmarks of fluxcal's core (criterion), over the datasets `scripts/bench.sh` writes.
//!
//! ```sh
//! bash scripts/bench.sh [--quick]          # the whole suite: native, wasm, scipy, one table
//! FLUXCAL_BENCH_DATA=target/bench/data cargo bench --bench fit
//! ```
//!
//! Reads, from the directory `FLUXCAL_BENCH_DATA` names (default `target/bench/data`):
//! `paper_table1.csv`, `paper_table2.csv`, and `attitudes-N.csv` / `level-turn-N.csv` for
//! N = 1000, 100000, 1000000 (a missing size is skipped; `FLUXCAL_BENCH_MAX_N` drops larger
//! ones). `FLUXCAL_BENCH_QUICK=1` measures for less time. Before timing, each fit is run once and a line
//! `fluxcal-bench {"case":…,"n":…,"iterations":…,"termination":…,"params":[…]}` is printed,
//! so the report can show iterations to convergence and compare parameters with scipy.
//!
//! Cases (criterion group / size label):
//! - `parse`: `table::parse_table` on the attitudes file's text;
//! - `parse_store`: the page's route for a file: a `TableReader` told the size, the bytes pushed
//!   in 4 MiB chunks, `finish_vectors` (the samples kept as vectors, no columns made);
//! - `ortho_angles`: the angles model alone (`compare_with_full: false`);
//! - `ortho_angles_cmp`: the default options (the angles fit, then the full fit it is compared with);
//! - `ortho_full`: the full model (angles, gains kx ky, offsets; kz = 1) with the default robust
//!   fitting (the outlier screen, the fit, the residual round);
//! - `ortho_full_plain`: the same without robust fitting (one least-squares fit);
//! - `ortho_full_temperature`: the full model with temperature terms (a temperature ramp over
//!   the session: 6 more parameters, the general pass);
//! - `ortho_moments`: what the full model's start costs, and what a live refit costs without the
//!   samples: `QuadraticMoments::of` (one pass) and `algebraic_fit` (the ellipsoid, factored);
//! - `tilt`: the tilt fit of the level turn with the full orthogonality applied, by its default
//!   method (the closed form: one pass of moments, one pass for the Bz peak to peak) with the
//!   default robust fitting;
//! - `tilt_plain`: the same without robust fitting (least squares alone, as `ortho_full_plain`);
//! - `tilt_lm`: the same fit by Levenberg–Marquardt (one pass per iteration), the closed form's check;
//! - `apply`: `CalibrationDocument::apply` (full orthogonality and tilt) to the attitudes samples;
//! - `cg_angles`, `cg_tilt`: the paper's conjugate gradient on the angles and tilt fits;
//!   `cg_angles_cmp` with the comparison with the full model (what the JS API always does).

use std::hint::black_box;

/// The chunk the page's worker pushes a file's bytes in (`parse_store`).
const STORE_CHUNK_BYTES: usize = 4 << 20;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, SamplingMode, Throughput};
use fluxcal::orthogonality::{fit_orthogonality_in_session, Session};
use fluxcal::table::{parse_table, TableOptions, TableReader};
use fluxcal::{
    fit_orthogonality, fit_tilt, vectors_from_columns, CalibrationDocument, Method,
    OrthogonalityFit, OrthogonalityModelKind, OrthogonalityOptions, OrthogonalitySection,
    QuadraticMoments, TiltFit, TiltOptions, TiltSection, Vector3,
};

/// One dataset: the attitudes run (orthogonality) and the level turn (tilt) of one size.
struct Dataset {
    /// Size label in the benchmark id: "paper" or the sample count.
    label: String,
    /// Text of the attitudes file.
    attitudes_text: String,
    attitudes: Vec<Vector3<f64>>,
    turn: Vec<Vector3<f64>>,
}

fn read_samples(path: &Path) -> Option<(String, Vec<Vector3<f64>>)> {
    let text = std::fs::read_to_string(path).ok()?;
    let t = match parse_table(&text, &TableOptions::default()) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("fluxcal-bench: {}: {e}", path.display());
            return None;
        }
    };
    let v = vectors_from_columns(&t.x_nt, &t.y_nt, &t.z_nt).ok()?;
    Some((text, v))
}

fn datasets(dir: &Path) -> Vec<Dataset> {
    let mut out = Vec::new();
    let mut pairs: Vec<(String, PathBuf, PathBuf)> = vec![(
        "paper".into(),
        dir.join("paper_table1.csv"),
        dir.join("paper_table2.csv"),
    )];
    let max_n: usize = std::env::var("FLUXCAL_BENCH_MAX_N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(usize::MAX);
    for n in [1_000usize, 100_000, 1_000_000] {
        if n > max_n {
            continue;
        }
        pairs.push((
            n.to_string(),
            dir.join(format!("attitudes-{n}.csv")),
            dir.join(format!("level-turn-{n}.csv")),
        ));
    }
    for (label, a, t) in pairs {
        match (read_samples(&a), read_samples(&t)) {
            (Some((attitudes_text, attitudes)), Some((_, turn))) => out.push(Dataset {
                label,
                attitudes_text,
                attitudes,
                turn,
            }),
            _ => eprintln!(
                "fluxcal-bench: skipping size {label} ({} or {} missing)",
                a.display(),
                t.display()
            ),
        }
    }
    out
}

fn ortho_options(
    model: OrthogonalityModelKind,
    method: Method,
    compare: bool,
) -> OrthogonalityOptions {
    OrthogonalityOptions {
        model,
        method,
        compare_with_full: compare,
        ..OrthogonalityOptions::default()
    }
}

fn report_ortho(case: &str, n: usize, fit: &OrthogonalityFit) {
    let m = &fit.model;
    let mut params = vec![m.alpha_deg, m.beta_deg, m.gamma_deg];
    if m.kind == OrthogonalityModelKind::Full {
        params.extend([m.gains[0], m.gains[1]]);
        params.extend(m.offsets_nt);
    }
    report(
        case,
        n,
        fit.report.iterations,
        &format!("{:?}", fit.report.termination),
        &params,
    );
}

fn report_tilt(case: &str, n: usize, fit: &TiltFit) {
    report(
        case,
        n,
        fit.report.iterations,
        &format!("{:?}", fit.report.termination),
        &[fit.angles.theta_deg, fit.angles.phi_deg],
    );
}

fn report(case: &str, n: usize, iterations: usize, termination: &str, params: &[f64]) {
    let p: Vec<String> = params.iter().map(|v| format!("{v:e}")).collect();
    println!(
        "fluxcal-bench {{\"case\":\"{case}\",\"n\":{n},\"iterations\":{iterations},\"termination\":\"{termination}\",\"params\":[{}]}}",
        p.join(",")
    );
}

fn config(quick: bool) -> Criterion {
    Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(if quick { 200 } else { 500 }))
        .measurement_time(Duration::from_millis(if quick { 500 } else { 2000 }))
        .nresamples(2000)
        .without_plots()
        .configure_from_args()
}

fn main() {
    let dir = std::env::var_os("FLUXCAL_BENCH_DATA")
        .map_or_else(|| PathBuf::from("target/bench/data"), PathBuf::from);
    let quick = std::env::var_os("FLUXCAL_BENCH_QUICK").is_some_and(|v| v != "0");
    let data = datasets(&dir);
    if data.is_empty() {
        eprintln!(
            "fluxcal-bench: no datasets in {} (run scripts/bench.sh, or set FLUXCAL_BENCH_DATA)",
            dir.display()
        );
        return;
    }
    let mut c = config(quick);
    let table = TableOptions::default();
    let angles = ortho_options(OrthogonalityModelKind::Angles, Method::Lm, false);
    let angles_cmp = ortho_options(OrthogonalityModelKind::Angles, Method::Lm, true);
    let full = ortho_options(OrthogonalityModelKind::Full, Method::Lm, false);
    let cg_angles = ortho_options(OrthogonalityModelKind::Angles, Method::PaperCg, false);
    let cg_angles_cmp = ortho_options(OrthogonalityModelKind::Angles, Method::PaperCg, true);

    for d in &data {
        let n = d.attitudes.len();
        let nt = d.turn.len();
        // Large sizes: one iteration per sample, flat sampling, so that 10⁶ takes seconds.
        let big = n >= 100_000;
        let mut bench = |group: &str, elems: usize, f: &mut dyn FnMut()| {
            let mut g = c.benchmark_group(group);
            g.throughput(Throughput::Elements(elems as u64));
            if big {
                g.sampling_mode(SamplingMode::Flat);
            }
            g.bench_function(BenchmarkId::from_parameter(&d.label), |b| b.iter(&mut *f));
            g.finish();
        };

        bench("parse", n, &mut || {
            black_box(parse_table(black_box(&d.attitudes_text), &table).ok());
        });
        bench("parse_store", n, &mut || {
            let bytes = black_box(d.attitudes_text.as_bytes());
            let mut r = TableReader::new(table.clone());
            r.expect_bytes(bytes.len() as u64);
            for chunk in bytes.chunks(STORE_CHUNK_BYTES) {
                r.push(chunk);
            }
            black_box(r.finish_vectors().ok());
        });

        let mut full_fit = None;
        for (case, opts) in [
            ("ortho_angles", &angles),
            ("ortho_angles_cmp", &angles_cmp),
            ("ortho_full", &full),
            ("cg_angles", &cg_angles),
            ("cg_angles_cmp", &cg_angles_cmp),
        ] {
            match fit_orthogonality(&d.attitudes, opts) {
                Ok(fit) => {
                    report_ortho(case, n, &fit);
                    if case == "ortho_full" {
                        full_fit = Some(fit);
                    }
                }
                Err(e) => {
                    eprintln!("fluxcal-bench: {case} {}: {e}; not timed", d.label);
                    continue;
                }
            }
            bench(case, n, &mut || {
                black_box(fit_orthogonality(black_box(&d.attitudes), opts).ok());
            });
        }
        match QuadraticMoments::of(&d.attitudes).algebraic_fit(true) {
            Some(e) => {
                let m = &e.model;
                let mut params = vec![m.alpha_deg, m.beta_deg, m.gamma_deg];
                params.extend([m.gains[0], m.gains[1]]);
                params.extend(m.offsets_nt);
                report("ortho_moments", n, 0, "ClosedForm", &params);
                bench("ortho_moments", n, &mut || {
                    black_box(QuadraticMoments::of(black_box(&d.attitudes)).algebraic_fit(true));
                });
            }
            None => eprintln!(
                "fluxcal-bench: ortho_moments {}: no ellipsoid; not timed",
                d.label
            ),
        }
        let Some(full_fit) = full_fit else { continue };
        let plain = OrthogonalityOptions {
            robust: fluxcal::RobustOptions {
                enabled: false,
                ..fluxcal::RobustOptions::default()
            },
            ..full.clone()
        };
        if let Ok(fit) = fit_orthogonality(&d.attitudes, &plain) {
            report_ortho("ortho_full_plain", n, &fit);
            bench("ortho_full_plain", n, &mut || {
                black_box(fit_orthogonality(black_box(&d.attitudes), &plain).ok());
            });
        }
        let temps: Vec<f64> = (0..n).map(|i| 15.0 + 10.0 * i as f64 / n as f64).collect();
        let session = Session {
            temperature_c: Some(&temps),
            ..Session::default()
        };
        match fit_orthogonality_in_session(&d.attitudes, &session, &full) {
            Ok(fit) => {
                report_ortho("ortho_full_temperature", n, &fit);
                bench("ortho_full_temperature", n, &mut || {
                    black_box(
                        fit_orthogonality_in_session(black_box(&d.attitudes), &session, &full).ok(),
                    );
                });
            }
            Err(e) => eprintln!(
                "fluxcal-bench: ortho_full_temperature {}: {e}; not timed",
                d.label
            ),
        }

        let tilt = TiltOptions {
            orthogonality: Some(full_fit.model),
            ..TiltOptions::default()
        };
        let lm_tilt = TiltOptions {
            method: Method::Lm,
            ..tilt.clone()
        };
        let cg_tilt = TiltOptions {
            method: Method::PaperCg,
            ..tilt.clone()
        };
        let mut tilt_fit = None;
        for (case, opts) in [
            ("tilt", &tilt),
            ("tilt_lm", &lm_tilt),
            ("cg_tilt", &cg_tilt),
        ] {
            match fit_tilt(&d.turn, opts) {
                Ok(fit) => {
                    report_tilt(case, nt, &fit);
                    if case == "tilt" {
                        tilt_fit = Some(fit);
                    }
                }
                Err(e) => {
                    eprintln!("fluxcal-bench: {case} {}: {e}; not timed", d.label);
                    continue;
                }
            }
            bench(case, nt, &mut || {
                black_box(fit_tilt(black_box(&d.turn), opts).ok());
            });
        }
        // least squares alone (robust fitting off), as the full model's ortho_full_plain
        let tilt_plain = TiltOptions {
            robust: fluxcal::RobustOptions {
                enabled: false,
                ..fluxcal::RobustOptions::default()
            },
            ..tilt.clone()
        };
        match fit_tilt(&d.turn, &tilt_plain) {
            Ok(fit) => {
                report_tilt("tilt_plain", nt, &fit);
                bench("tilt_plain", nt, &mut || {
                    black_box(fit_tilt(black_box(&d.turn), &tilt_plain).ok());
                });
            }
            Err(e) => eprintln!("fluxcal-bench: tilt_plain {}: {e}; not timed", d.label),
        }

        let Some(tilt_fit) = tilt_fit else { continue };
        let doc = CalibrationDocument::new(
            Some(OrthogonalitySection::from_fit(&full_fit, None, Vec::new())),
            Some(TiltSection::from_fit(&tilt_fit, Vec::new())),
        );
        bench("apply", n, &mut || {
            black_box(doc.apply(black_box(&d.attitudes)).ok());
        });
    }
    c.final_summary();
}
