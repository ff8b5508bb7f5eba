//! `fluxcal calibrate`: both corrections, and the calibration document.

use std::path::PathBuf;

use clap::Args;
use fluxcal::{
    calibrate, CalibrateOptions, CalibrationInput, Method, PaperCgOptions, Step, TiltOptions,
};

use crate::args::{apply_settings, ortho_options, CertArgs, InputArgs, OrthoArgs, SiteArgs};
use crate::io::{in_file, read_reference, read_table_recorded, step_of, write_output};
use crate::output::{print_compass, print_ortho, print_rejected, print_site_check, print_tilt};
use crate::Failure;

/// The tilt step's solver in `calibrate`: the paper's CG when the paper's mode was asked for,
/// else the tilt fit's own default (see [`OrthoArgs::method`]).
fn tilt_method(ortho: Method) -> Method {
    match ortho {
        Method::PaperCg => Method::PaperCg,
        _ => TiltOptions::default().method,
    }
}

/// The arguments of `fluxcal calibrate`.
#[derive(Args)]
pub struct CalibrateArgs {
    /// Samples at arbitrary attitudes (orthogonality step).
    #[arg(long)]
    ortho: PathBuf,
    /// One turn on a level base (tilt step).
    #[arg(long)]
    tilt: PathBuf,
    #[command(flatten)]
    ortho_args: OrthoArgs,
    #[command(flatten)]
    input: InputArgs,
    #[command(flatten)]
    site: SiteArgs,
    #[command(flatten)]
    cert: CertArgs,
    /// Set any option of either step by its name, e.g. orthogonality.maxCondition=1e7,
    /// tilt.maxCorrelation=0.99 or heldOut=true (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    settings: Vec<String>,
    /// Where to write the document (default: standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

pub fn run(args: CalibrateArgs) -> Result<(), Failure> {
    let CalibrateArgs {
        ortho,
        tilt,
        ortho_args,
        input,
        site,
        cert,
        settings,
        output,
    } = args;
    let (ortho_table, ortho_samples, ortho_record) = read_table_recorded(&ortho, &input)?;
    let (tilt_table, tilt_samples, tilt_record) = read_table_recorded(&tilt, &input)?;
    let ortho_rejected = ortho_table.rejected_lines.clone();
    let tilt_rejected = tilt_table.rejected_lines.clone();
    let mut options = CalibrateOptions {
        orthogonality: ortho_options(&ortho_args)?,
        tilt: TiltOptions {
            method: tilt_method(ortho_args.method),
            paper_cg: ortho_args.cg.apply(PaperCgOptions::default()),
            robust: ortho_args.robust.options(),
            ..TiltOptions::default()
        },
        ..CalibrateOptions::default()
    };
    site.apply(&mut options, ortho_args.reference_field.as_deref());
    cert.apply(&mut options, vec![ortho_record, tilt_record]);
    let options = apply_settings(options, &settings)?;
    let reference = read_reference(ortho_args.reference_series.as_deref())?;
    let cal = calibrate(
        &CalibrationInput {
            orthogonality: Some(step_of(&ortho_table, &ortho_samples)),
            tilt: Some(step_of(&tilt_table, &tilt_samples)),
            reference_series: reference.as_ref(),
            ..CalibrationInput::default()
        },
        &options,
    )
    .map_err(|e| match e.step() {
        Some(Step::Tilt) => in_file(&tilt, e.reason()),
        _ => in_file(&ortho, e.reason()),
    })?;
    print_rejected(&ortho, &ortho_rejected);
    print_rejected(&tilt, &tilt_rejected);
    write_output(output.as_deref(), &(cal.document.to_json() + "\n"))?;
    let d = &cal.document;
    if let (Some(o), Some(t), Some(os), Some(ts), true) = (
        &cal.orthogonality,
        &cal.tilt,
        &d.orthogonality,
        &d.tilt,
        output.is_some(),
    ) {
        print_ortho(o, os);
        print_tilt(t, ts);
        print_compass(&cal.document);
        print_site_check(&cal.document);
    }
    Ok(())
}
