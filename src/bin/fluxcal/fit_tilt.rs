//! `fluxcal fit-tilt`: the tilt correction from one turn about Z on a level base.

use std::path::PathBuf;

use clap::Args;
use fluxcal::{calibrate, CalibrateOptions, CalibrationInput, Method, PaperCgOptions, TiltOptions};

use crate::args::{apply_settings, CertArgs, CgArgs, InputArgs, RobustArgs, SiteArgs};
use crate::io::{in_file, input_file, read_document, read_table_recorded, step_of};
use crate::output::{print_compass, print_rejected, print_site_check, print_tilt};
use crate::Failure;

/// The arguments of `fluxcal fit-tilt`.
#[derive(Args)]
pub struct FitTiltArgs {
    /// CSV/TSV/whitespace file of raw readings.
    file: PathBuf,
    /// A calibration document whose orthogonality part is applied first.
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Solver: closed-form (the exact minimum in one pass; the default), lm or paper-cg
    /// (the paper's reference mode).
    #[arg(long)]
    method: Option<Method>,
    #[command(flatten)]
    cg: CgArgs,
    #[command(flatten)]
    robust: RobustArgs,
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    site: SiteArgs,
    #[command(flatten)]
    cert: CertArgs,
    /// Set any tilt option by its name, e.g. maxAzimuthGapDeg=60 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Print the fluxcal/2 calibration document instead of a summary.
    #[arg(long)]
    json: bool,
}

pub fn run(args: FitTiltArgs) -> Result<(), Failure> {
    let FitTiltArgs {
        file,
        calibration,
        method,
        cg,
        robust,
        input,
        site,
        cert,
        settings,
        json,
    } = args;
    let prior = match &calibration {
        Some(p) => read_document(p)?.orthogonality,
        None => None,
    };
    let (table, samples, record) = read_table_recorded(&file, &input)?;
    let rejected = table.rejected_lines.clone();
    let defaults = TiltOptions::default();
    let tilt = TiltOptions {
        method: method.unwrap_or(defaults.method),
        paper_cg: cg.apply(PaperCgOptions::default()),
        robust: robust.options(),
        ..defaults
    };
    let mut options = CalibrateOptions {
        tilt: apply_settings(tilt, &settings)?,
        ..CalibrateOptions::default()
    };
    site.apply(&mut options, None);
    let mut inputs = vec![record];
    if let Some(c) = &calibration {
        inputs.push(input_file(c)?);
    }
    cert.apply(&mut options, inputs);
    let cal = calibrate(
        &CalibrationInput {
            tilt: Some(step_of(&table, &samples)),
            prior_orthogonality: prior.as_ref(),
            ..CalibrationInput::default()
        },
        &options,
    )
    .map_err(|e| in_file(&file, e.reason()))?;
    if json {
        println!("{}", cal.document.to_json());
    } else if let (Some(fit), Some(section)) = (&cal.tilt, &cal.document.tilt) {
        print_rejected(&file, &rejected);
        print_tilt(fit, section);
        print_compass(&cal.document);
        print_site_check(&cal.document);
    }
    Ok(())
}
