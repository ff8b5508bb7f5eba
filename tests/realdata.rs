//! Real recordings from other sensors (each with its PROVENANCE.txt) run through `fluxcal
//! fit-ortho`, with the |B| residual before and after in the output (`cargo test --test realdata
//! -- --nocapture` shows it).
//!
//! Those whose licences allow it inside an MIT OR Apache-2.0 project (CC BY 4.0 with its
//! attribution, Apache-2.0, Unlicense, BSD-3-Clause, MIT) are copied into `tests/data/realdata/`
//! and run on every clone. The others (GPL, EUPL) stay outside: the directory is found at `$FLUXCAL_REALDATA` or
//! `../shared/realdata` beside the checkout; where it is absent their tests say "skipped" and
//! pass, except under CI (`CI=true`), where it must be there.

use std::path::{Path, PathBuf};
use std::process::Command;

/// A recording copied into this repository (`tests/data/realdata/`): always there.
fn in_repo(rel: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/realdata")
        .join(rel);
    assert!(
        path.exists(),
        "{} is missing from the repository",
        path.display()
    );
    path
}

/// A recording kept outside the repository (its licence differs from ours), if it is here.
fn outside(rel: &str) -> Option<PathBuf> {
    realdata().map(|dir| dir.join(rel))
}

fn realdata() -> Option<PathBuf> {
    let dir = std::env::var_os("FLUXCAL_REALDATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/realdata"));
    if dir.is_dir() {
        Some(dir)
    } else if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!(
            "the real recordings kept outside the repository (GPL, EUPL; see tests/data/realdata/README.md) are missing at {}",
            dir.display()
        );
    } else {
        eprintln!(
            "skipped: the real recordings kept outside the repository (GPL, EUPL: ../shared/realdata, or $FLUXCAL_REALDATA) are not at {}",
            dir.display()
        );
        None
    }
}

/// Run `fluxcal fit-ortho --json` and return (before std, after std, document).
fn fit_ortho(file: &Path, args: &[&str]) -> (f64, f64, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_fluxcal"))
        .arg("fit-ortho")
        .arg(file)
        .args(args)
        .arg("--json")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "fit-ortho {} {args:?} failed: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let o = &doc["orthogonality"];
    let before = o["before"]["std_nt"].as_f64().unwrap();
    let after = o["after"]["std_nt"].as_f64().unwrap();
    println!(
        "{} {args:?}: {} samples, |B| std {before:.1} -> {after:.1} nT, ptp {:.1} -> {:.1} nT, alpha {:.3} beta {:.3} gamma {:.3} deg, {} rejected lines, warnings {}",
        file.file_name().unwrap().to_string_lossy(),
        o["samples"],
        o["before"]["ptp_nt"].as_f64().unwrap(),
        o["after"]["ptp_nt"].as_f64().unwrap(),
        o["alpha_deg"].as_f64().unwrap(),
        o["beta_deg"].as_f64().unwrap(),
        o["gamma_deg"].as_f64().unwrap(),
        o["rejected_lines"].as_array().unwrap().len(),
        o["warnings"],
    );
    (before, after, doc)
}

#[test]
fn ckexplorer_lsm9ds1_tumbled_in_gauss() {
    let f = in_repo("ckexplorer-lsm9ds1/acc_mag_log.csv");
    let (b, a, doc) = fit_ortho(&f, &["--units", "G"]);
    assert_eq!(doc["orthogonality"]["samples"], 12000);
    // A consumer MEMS sensor with hard iron: the full model takes out most of the spread.
    let (fb, fa, _) = fit_ortho(&f, &["--units", "G", "--model", "full"]);
    assert_eq!(b, fb);
    assert!(a <= b);
    assert!(fa < 0.25 * fb, "full model {fb} -> {fa}");
}

#[test]
fn sunsided_hmc5883l_full_sphere_in_gauss() {
    let Some(f) = outside("sunsided-hmc5883l/set2_full-sphere_hmc5883l.csv") else {
        return;
    };
    let (b, a, doc) = fit_ortho(&f, &["--model", "full"]);
    // The header says gauss: the parser converts to nT.
    assert!(doc["orthogonality"]["field_nt"].as_f64().unwrap() > 30_000.0);
    assert!(a < 0.5 * b, "{b} -> {a}");
}

#[test]
fn broad_already_calibrated_imu_is_near_identity() {
    let f = in_repo("broad-slow-rotation/02_undisturbed_slow_rotation_B_every10th.csv");
    let (b, a, doc) = fit_ortho(&f, &["--model", "full"]);
    let o = &doc["orthogonality"];
    assert!(a <= b);
    // Calibrated by the IMU already: small angles and gains near 1.
    for k in ["alpha_deg", "beta_deg", "gamma_deg"] {
        assert!(o[k].as_f64().unwrap().abs() < 3.0, "{k} = {}", o[k]);
    }
    for g in o["gains"].as_array().unwrap() {
        assert!((g.as_f64().unwrap() - 1.0).abs() < 0.05, "gain {g}");
    }
}

#[test]
fn animaltrack_tag_in_raw_bits() {
    let Some(f) = outside("animaltrack-missionbay/missionbay_calib2.csv") else {
        return;
    };
    // Raw ADC bits with no scale: fitted as numbers (read as nT), which the fit does not mind.
    let (b, a, _) = fit_ortho(
        &f,
        &["--columns", "mx_raw,my_raw,mz_raw", "--model", "full"],
    );
    assert!(a < 0.5 * b, "{b} -> {a}");
}

#[test]
fn furbrain_cave_survey_devices_one_by_one() {
    let text = std::fs::read_to_string(in_repo("furbrain-sap-shots/sap_shots.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    let mut devices: Vec<(String, Vec<&str>)> = Vec::new();
    for line in lines {
        let mut f = line.split(',');
        let key = format!("{}__{}", f.next().unwrap(), f.next().unwrap());
        match devices.iter_mut().find(|(k, _)| *k == key) {
            Some((_, rows)) => rows.push(line),
            None => devices.push((key, vec![line])),
        }
    }
    assert_eq!(devices.len(), 16);
    let tmp = std::env::temp_dir().join(format!("fluxcal-furbrain-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut improved = 0;
    for (key, rows) in &devices {
        let path = tmp.join(format!("{key}.csv"));
        std::fs::write(&path, format!("{header}\n{}\n", rows.join("\n"))).unwrap();
        // 24 shots per device, magnetometer in uT (PROVENANCE).
        let (b, a, _) = fit_ortho(&path, &["--units", "uT", "--model", "full"]);
        if a < 0.5 * b {
            improved += 1;
        }
    }
    std::fs::remove_dir_all(&tmp).ok();
    assert!(
        improved >= 12,
        "only {improved} of 16 devices improved twofold"
    );
}

#[test]
fn sunsided_hand_held_turn_is_refused_as_a_level_turn() {
    let Some(d) = outside("sunsided-hmc5883l") else {
        return;
    };
    let tmp = std::env::temp_dir().join(format!("fluxcal-sunsided-{}.json", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_fluxcal"))
        .arg("calibrate")
        .arg("--ortho")
        .arg(d.join("set2_full-sphere_hmc5883l.csv"))
        .arg("--tilt")
        .arg(d.join("set2_rotate-ccw-around-z-pointing-up_hmc5883l.csv"))
        .args(["--model", "full", "-o"])
        .arg(&tmp)
        .output()
        .unwrap();
    std::fs::remove_file(&tmp).ok();
    // Two turns by hand on a board: after the full-sphere correction the horizontal field still
    // swings between about 10 and 26 µT, which no level turn does. fluxcal says so.
    let err = String::from_utf8_lossy(&out.stderr);
    println!("{err}");
    assert_eq!(out.status.code(), Some(1));
    assert!(
        err.contains("the tilt run is not a rotation about Z: the horizontal field varies by"),
        "{err}"
    );
}

#[test]
fn sunsided_turn_about_z_does_not_report_gains_it_cannot_determine() {
    // The same HMC5883L turned by hand about Z, pointing up: Z hardly varies, so the common
    // scale of X and Y against Z cannot be told (the old fit said kx = 3.68 ± 0.08; the sphere
    // gives 1.13): kx is fixed at 1 as that scale, and ky is fitted relative to it. The angles
    // and offsets are barely told apart on this hand-held turn (α, β with ox, oy), but no
    // combination of the gains is undetermined, so ky stays free with its own standard error
    // (it was fixed at 1 by a rule on its σ, 0.011, which left 0.753 % of |B|).
    let Some(f) = outside("sunsided-hmc5883l/set2_rotate-ccw-around-z-pointing-up_hmc5883l.csv")
    else {
        return;
    };
    let (_, after, doc) = fit_ortho(&f, &["--model", "full"]);
    let o = &doc["orthogonality"];
    assert_eq!(o["gains"][0], 1.0);
    assert_eq!(o["std_err"]["gains"][0], 0.0);
    let (ky, ky_u) = (
        o["gains"][1].as_f64().unwrap(),
        o["std_err"]["gains"][1].as_f64().unwrap(),
    );
    assert!(ky != 1.0 && ky_u > 0.0 && ky_u < 0.05, "ky {ky} ± {ky_u}");
    let warnings = o["warnings"].to_string();
    assert!(!warnings.contains("the gains ky"), "{warnings}");
    assert!(
        warnings.contains("the attitudes do not determine the common scale of kx and ky: the field's vertical component hardly changed (the sensor's Z varied by only 2.6 % of |B|: a turn about Z)"),
        "{warnings}"
    );
    // The peer's published calibration of this recording leaves 0.648 % of |B|: no worse.
    let field = o["field_nt"].as_f64().unwrap();
    assert!(after / field < 0.00648, "|B| std {after} nT of {field} nT");
}

#[test]
fn the_same_file_read_in_gauss_or_as_nt_leaves_out_the_same_samples() {
    // Robust trimming is unit-free: its floor is relative to the field's size, so the file
    // read as gauss (|B| ≈ 31 000 nT) or its numbers read as nT (|B| ≈ 0.31 "nT") give the same
    // outliers and the same parameters, the offsets scaled by 10⁵.
    let f = in_repo("ckexplorer-lsm9ds1/acc_mag_log.csv");
    // (the angles model's fit of this hard-iron sensor is ill-posed, 37°: only the full model)
    for model in ["full"] {
        let (_, _, g) = fit_ortho(&f, &["--units", "G", "--model", model]);
        let (_, _, n) = fit_ortho(&f, &["--units", "nT", "--model", model]);
        let (g, n) = (&g["orthogonality"], &n["orthogonality"]);
        let samples = |o: &serde_json::Value| -> Vec<u64> {
            o["outliers"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x["sample"].as_u64().unwrap())
                .collect()
        };
        assert_eq!(samples(g), samples(n), "{model}");
        let rel = |a: f64, b: f64| (a - b).abs() / a.abs().max(b.abs()).max(1e-300);
        for key in ["alpha_deg", "beta_deg", "gamma_deg"] {
            let (a, b) = (g[key].as_f64().unwrap(), n[key].as_f64().unwrap());
            assert!(rel(a, b) < 1e-9, "{model} {key}: {a} in G, {b} as nT");
        }
        for k in 0..3 {
            let (a, b) = (
                g["gains"][k].as_f64().unwrap(),
                n["gains"][k].as_f64().unwrap(),
            );
            assert!(rel(a, b) < 1e-9, "{model} gain {k}: {a} in G, {b} as nT");
            let (a, b) = (
                g["offsets_nt"][k].as_f64().unwrap(),
                1e5 * n["offsets_nt"][k].as_f64().unwrap(),
            );
            assert!(
                rel(a, b) < 1e-9 || a.abs() < 1e-6,
                "{model} offset {k}: {a} in G, {b} as nT"
            );
        }
    }
}

/// A peer calibration tool's published result on a recording: `B = M·(raw − b)`, with `b` in
/// the file's raw units (as fluxcal's offsets: both subtract them before the matrix).
struct Peer {
    name: &'static str,
    offsets: [f64; 3],
    matrix: [[f64; 3]; 3],
}

impl Peer {
    /// A peer whose published correction is `A·raw + B` (B added after the matrix): the same as
    /// `A·(raw − b)` with `b = −A⁻¹·B`, found here by Cramer's rule.
    fn affine_after(name: &'static str, a: [[f64; 3]; 3], b_after: [f64; 3]) -> Peer {
        let det = |m: [[f64; 3]; 3]| {
            m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
        };
        let d = det(a);
        let offsets = [0, 1, 2].map(|k| {
            let mut m = a;
            for (row, b) in m.iter_mut().zip(b_after) {
                row[k] = -b;
            }
            det(m) / d
        });
        Peer {
            name,
            offsets,
            matrix: a,
        }
    }
}

/// The x, y, z columns of a CSV whose header is `x,y,z`, as written, with their 1-based lines.
fn read_xyz(path: &Path) -> Vec<(usize, [f64; 3])> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().unwrap();
    assert_eq!(header.trim(), "x,y,z", "{}", path.display());
    lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let v: Vec<f64> = l.split(',').map(|s| s.trim().parse().unwrap()).collect();
            (i + 1, [v[0], v[1], v[2]])
        })
        .collect()
}

/// The samples fluxcal kept: neither a rejected line nor one the robust fit left out.
fn kept_by_fluxcal(rows: &[(usize, [f64; 3])], o: &serde_json::Value) -> Vec<[f64; 3]> {
    let rejected: Vec<u64> = o["rejected_lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["line"].as_u64().unwrap())
        .collect();
    let read: Vec<[f64; 3]> = rows
        .iter()
        .filter(|(line, _)| !rejected.contains(&(*line as u64)))
        .map(|(_, b)| *b)
        .collect();
    let outliers: Vec<u64> = o["outliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["sample"].as_u64().unwrap())
        .collect();
    let kept: Vec<[f64; 3]> = read
        .iter()
        .enumerate()
        .filter(|(i, _)| !outliers.contains(&(*i as u64 + 1)))
        .map(|(_, b)| *b)
        .collect();
    assert_eq!(kept.len() as u64, o["samples"].as_u64().unwrap());
    kept
}

/// std(|B|) / mean(|B|) of the peer's correction of the samples (the population std, as
/// fluxcal's `std_nt`).
fn relative_spread(samples: &[[f64; 3]], peer: &Peer) -> f64 {
    let norms: Vec<f64> = samples
        .iter()
        .map(|raw| {
            let d = [0, 1, 2].map(|k| raw[k] - peer.offsets[k]);
            let b = peer
                .matrix
                .map(|row| row[0] * d[0] + row[1] * d[1] + row[2] * d[2]);
            (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt()
        })
        .collect();
    let n = norms.len() as f64;
    let mean = norms.iter().sum::<f64>() / n;
    let var = norms.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    var.sqrt() / mean
}

/// fluxcal's relative |B| spread against the peer's on the same samples, and their offsets
/// side by side (in the file's units: `nt_per_unit` nT each); asserts fluxcal is no worse than
/// the peer (1 % relative slack for the rounding of the published figures) and that the offsets
/// agree within `offset_tol` raw units.
/// fluxcal against a peer's published fit on the same kept samples: the offsets within
/// `offset_tol` (raw units), and fluxcal's relative |B| spread at most `max_ratio` times the
/// peer's (1.01 where the published figures are rounded, as PX4's ±0.01; otherwise what was
/// measured, as a guard against losing ground).
fn against_peer(
    file: &Path,
    args: &[&str],
    nt_per_unit: f64,
    peer: &Peer,
    offset_tol: f64,
    max_ratio: f64,
) {
    let (_, after, doc) = fit_ortho(file, args);
    let o = &doc["orthogonality"];
    let ours = after / o["field_nt"].as_f64().unwrap();
    let kept = kept_by_fluxcal(&read_xyz(file), o);
    let theirs = relative_spread(&kept, peer);
    let offsets: Vec<f64> = (0..3)
        .map(|k| o["offsets_nt"][k].as_f64().unwrap() / nt_per_unit)
        .collect();
    println!(
        "{}: |B| spread on the same {} samples: fluxcal {:.3} %, {} {:.3} % (ratio {:.4}); offsets fluxcal ({:.4}, {:.4}, {:.4}), {} ({:.4}, {:.4}, {:.4})",
        file.file_name().unwrap().to_string_lossy(),
        kept.len(),
        100.0 * ours,
        peer.name,
        100.0 * theirs,
        ours / theirs,
        offsets[0],
        offsets[1],
        offsets[2],
        peer.name,
        peer.offsets[0],
        peer.offsets[1],
        peer.offsets[2],
    );
    for (k, (flux, published)) in offsets.iter().zip(peer.offsets).enumerate() {
        assert!(
            (flux - published).abs() <= offset_tol,
            "offset {k}: fluxcal {flux} against {} {published} (tolerance {offset_tol})",
            peer.name,
        );
    }
    assert!(
        ours <= max_ratio * theirs,
        "fluxcal leaves {:.3} % of |B|, {} {:.3} %",
        100.0 * ours,
        peer.name,
        100.0 * theirs
    );
}

// PX4's unit test `replayTestData` (src/modules/commander/mag_calibration_test.cpp) fits its
// Levenberg–Marquardt sphere and then ellipsoid to 231 real samples in gauss and states the
// results it expects, each held to ±0.01 (PROVENANCE.txt quotes them): offsets (−0.18, 0.05,
// −0.58) G for both fits, and diag (1, 1.06, 0.94) for the ellipsoid (its off-diagonal terms are
// not published: 0 here). PX4's correction is `diag·(raw − offset)`, fluxcal's `C·(raw − o)`:
// both offsets are raw gauss, whatever each fit does with the scale. The published offsets are
// only known to the ±0.01 G PX4 tests them to; 0.005 G more (1.4 % of the 0.36 G field) allows
// for the models' difference (fluxcal fits angles, PX4 a diagonal), so 0.015 G in all.
const PX4_OFFSET_TOL_G: f64 = 0.015;

/// PX4's replay recording against one of its published fits (offsets, then a diagonal).
fn px4_against(name: &'static str, diag: [f64; 3]) {
    let f = in_repo("px4-mag-replay/px4_mag_data1.csv");
    let peer = Peer {
        name,
        offsets: [-0.18, 0.05, -0.58],
        matrix: [
            [diag[0], 0.0, 0.0],
            [0.0, diag[1], 0.0],
            [0.0, 0.0, diag[2]],
        ],
    };
    against_peer(
        &f,
        &["--units", "G", "--model", "full"],
        1e5,
        &peer,
        PX4_OFFSET_TOL_G,
        1.01,
    );
}

#[test]
fn px4_replay_data_no_worse_than_px4s_published_sphere_fit() {
    px4_against("PX4 lm_mag_fit sphere", [1.0, 1.0, 1.0]);
}

#[test]
// (fluxcal leaves 3.124 % of |B| against 3.654 %: it was 3.786 % while a rule on the gains' σ
// fixed kx and ky at 1 on this poorly covered recording; the gains the attitudes determine are
// now fitted, and only combinations the samples do not determine are held)
fn px4_replay_data_no_worse_than_px4s_published_ellipsoid_fit() {
    px4_against("PX4 lm_mag_fit ellipsoid", [1.0, 1.06, 0.94]);
}

// The Dorveaux calibration of tomisuarez2/MagnetometerCalibration (MIT) on its own two QMC5883L
// recordings, each after the 60 s initialization its code skips (PROVENANCE.txt quotes both
// results: README's "Example Output" for the filtered file, the saved paramters_mag.csv for the
// noisy one). Its correction `A·raw + B` normalises the field to 1, fluxcal's keeps the Z axis's
// scale (kz = 1): the relative spread and the offsets in raw counts do not depend on that. The
// fitted field spans 720 to 1600 counts across the axes; the two fits' objectives differ (a
// vector fit towards unit directions, a |B| fit), which moves the centre by a small part of the
// per-sample |B| noise (3 to 6 % of the field, 30 to 90 counts) averaged over 19 700 samples.
// 10 counts (1 % of a ~1000-count field) is ample for that and still catches a wrong centre.
//
// fluxcal comes out 0.2 % (filtered: 2.911 % against 2.904 %) and 1.0 % (noisy: 6.006 % against
// 5.947 %) behind in relative terms, within the 1 % slack, the noisy one only just. That is not
// the rounding of the published figures (they are given to 9 and 19 digits) but the objective:
// fluxcal minimises the |B| std in its own scale (kz = 1), where it does beat the peer (46.07
// against 46.19 counts, 94.13 against 95.11), partly by settling on a smaller field (1567
// against 1599 counts on the noisy file), which the relative spread does not reward.
const TOMISUAREZ_OFFSET_TOL_COUNTS: f64 = 10.0;
/// The peer's figures are published to 9 and 19 digits, so no rounding slack is due: fluxcal
/// is measured slightly worse than this peer in relative |B| spread (1.0024 and 1.0099 times),
/// which these tests record, guarding against losing more ground.
const TOMISUAREZ_MAX_RATIO: f64 = 1.015;

#[test]
fn tomisuarez_qmc5883l_filtered_near_its_published_dorveaux_fit() {
    let f = in_repo("tomisuarez-qmc5883l/filtered_after_init.csv");
    // README.md, "Example Output".
    let dorveaux = Peer::affine_after(
        "Dorveaux (README)",
        [
            [9.23963302e-04, -2.28276038e-05, -1.26491570e-05],
            [-3.26463689e-05, 1.39419601e-03, -8.31640876e-05],
            [9.24662679e-07, 5.04342440e-05, 6.25530654e-04],
        ],
        [-5.6742573, 0.1399525, -2.19375634],
    );
    // Raw counts, read as numbers ("nT"): the offsets come back in counts.
    against_peer(
        &f,
        &["--units", "nT", "--model", "full"],
        1.0,
        &dorveaux,
        TOMISUAREZ_OFFSET_TOL_COUNTS,
        TOMISUAREZ_MAX_RATIO,
    );
}

#[test]
// The published figures are quoted as written, with more digits than an f64 keeps.
#[allow(clippy::excessive_precision)]
fn tomisuarez_qmc5883l_noisy_near_its_published_dorveaux_fit() {
    let f = in_repo("tomisuarez-qmc5883l/noisy_after_init.csv");
    // "optimization result data/paramters_mag.csv".
    let dorveaux = Peer::affine_after(
        "Dorveaux (paramters_mag.csv)",
        [
            [
                9.245237182442075019e-04,
                -3.688388709191654053e-06,
                3.453668566727742089e-06,
            ],
            [
                -5.322591438996653507e-05,
                1.348658099253034585e-03,
                -4.036562569472319637e-05,
            ],
            [
                -1.267906109846512230e-05,
                -4.913899879534819570e-05,
                6.250403675176544310e-04,
            ],
        ],
        [
            -5.704757833872988293e+00,
            1.260117523397376038e-01,
            -2.063140195611369521e+00,
        ],
    );
    against_peer(
        &f,
        &["--units", "nT", "--model", "full"],
        1.0,
        &dorveaux,
        TOMISUAREZ_OFFSET_TOL_COUNTS,
        TOMISUAREZ_MAX_RATIO,
    );
}
