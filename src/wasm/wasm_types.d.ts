/** Three component columns, nT. */
export interface Components { x: Float64Array; y: Float64Array; z: Float64Array; }

/** A line of input that was skipped, and why (1-based line number). */
export interface RejectedLine { line: number; reason: string; }

export type Units = "nT" | "uT" | "mG" | "G";

// Option interfaces mirror the core's option structs key for key (tests/ts_types.rs checks it):
// a missing key takes its documented default, an unknown key is refused with its name.

export interface TableOptions {
  /** Explicit x, y, z columns: header names or 1-based numbers. */
  columns?: [string | number, string | number, string | number] | null;
  /** Units of the file; default from the header, else nT. */
  units?: Units | null;
  /** The time column (seconds or ISO 8601): a header name or 1-based number; default detected. */
  time?: string | number | null;
  /** The sensor temperature column (°C): a header name or 1-based number; default detected. */
  temperature?: string | number | null;
  /** The reference heading column (degrees): a header name or 1-based number; default detected. */
  heading?: string | number | null;
  /** Raw counts: nT per count of x, y and z; replaces `units`. Default none. */
  scaleNtPerCount?: [number, number, number] | null;
}

export interface ParsedTable extends Components {
  /** The header names (or "column N") used for x, y, z. */
  columns: [string, string, string];
  units: Units;
  delimiter: "comma" | "semicolon" | "tab" | "whitespace";
  hasHeader: boolean;
  /** The header's field names (empty without a header). */
  headerFields: string[];
  /** The 1-based column numbers read as x, y, z. */
  columnNumbers: [number, number, number];
  /** Where the units came from. */
  unitsSource: "Option" | "Header" | "Default";
  /** How many fields a data row has (the header's, or the file's usual count). */
  fieldsPerRow: number;
  /** 1-based file line of each sample. */
  lines: Float64Array;
  rejectedLines: RejectedLine[];
  /** Time of each sample, s (ISO 8601 timestamps: since the Unix epoch); null without a time column. */
  timeS?: Float64Array | null;
  /** Sensor temperature of each sample, °C; null without a temperature column. */
  temperatureC?: Float64Array | null;
  /** Reference heading of each sample, degrees; null without a heading column. */
  headingDeg?: Float64Array | null;
  /** The header names (or "column N") of the time, temperature and heading columns used. */
  timeColumn?: string | null;
  temperatureColumn?: string | null;
  headingColumn?: string | null;
}

export type LineFormat = "auto" | "delimited" | "key-value" | "motion-cal" | "json-lines" | "sentence";

export interface SerialOptions {
  format?: LineFormat;
  /** Units of the numbers; default nT. */
  units?: Units;
  /** 1-based fields of MotionCal's `Raw:` record holding mx, my, mz; default [7, 8, 9]. */
  motioncalColumns?: [number, number, number];
  /** Longer lines are rejected; default 4096. */
  maxLineLen?: number;
  /** 1-based fields holding x, y, z in a delimited record or a `$` sentence (after its talker); default none: x,y,z (t,x,y,z with 4 numbers), a sentence's 1, 2, 3. */
  xyzFields?: [number, number, number] | null;
  /** 1-based field holding the time (s) in a delimited record or a sentence; default none. */
  timeField?: number | null;
  /** 1-based field holding the temperature (°C) in a delimited record, a sentence or a `Raw:` record; default none. */
  temperatureField?: number | null;
  /** Raw counts: nT per count of x, y and z; replaces `units`. Default none. */
  scaleNtPerCount?: [number, number, number] | null;
}

/** The streaming table reader: push a file's bytes in slices, then finish(). */
export interface TableReaderLike {
  /** The file's whole size in bytes, before the first push: room for its samples is reserved from the first ones' bytes per line (and topped up when it fills). */
  expectBytes(totalBytes: number): void;
  push(bytes: Uint8Array): void;
  readonly samples: number;
  readonly lines: number;
  /** The live estimate of the samples read so far (as LiveFit's). */
  estimate(full: boolean): LiveEstimate | null;
  finish(): ParsedTable;
  /** The end of the file, its samples kept in wasm memory (a SampleStore), no column copied out. */
  finishStore(): StoredTable;
}

/** The certificate's record of an input file: its name, size and SHA-256 of the bytes read. */
export interface InputRecord { name: string; bytes: number; sha256: string }

/** readTableFile's limits (all optional). */
export interface ReadLimits {
  /** Bytes per slice (default 4 MiB). */
  sliceBytes?: number;
  /** Refuse a file with more samples than this, with tooManyMessage's words. */
  maxSamples?: number;
  tooManyMessage?: string;
  /** Each progress report carries the live estimate of what was read (as LiveFit's). */
  live?: "full" | "angles" | null;
  /** The file's name in the input record (default the File's name). */
  name?: string;
}

/** TableReader.finishStore()'s result: parseTable's fields but the per-sample columns, and the store. */
export interface StoredTable extends Omit<ParsedTable, "x" | "y" | "z" | "lines" | "timeS" | "temperatureC" | "headingDeg"> {
  /** The samples, in wasm memory: pass it as a step of calibrate(); free() it when done. */
  store: SampleStore;
  /** How many samples it holds. */
  count: number;
  hasTime: boolean; hasTemperature: boolean; hasHeading: boolean;
  /** The columns of the first 5 samples (a preview); null for a column the file does not have. */
  first: { lines: Float64Array; x: Float64Array; y: Float64Array; z: Float64Array; timeS: Float64Array | null; temperatureC: Float64Array | null; headingDeg: Float64Array | null };
}

export interface SerialChunk extends Components {
  /** Leading time column where the lines had one, else NaN. */
  t: Float64Array;
  /** The temperature, °C: a key-value or JSON record's temperature key (temp, temperature, temp_c, temp_k…), or the `temperatureField` of a delimited record, a sentence or a `Raw:` record; NaN where a record had none, or no finite number. */
  temperatureC: Float64Array;
  /** The unfinished last line: pass it back with the next chunk. */
  remainder: string;
  rejectedLines: RejectedLine[];
  /** The format used (never "auto" once a line was recognised): pass it back as `format`. */
  detected: LineFormat;
  /** The line number the next chunk starts at: pass it back as `firstLineNumber`. */
  nextLineNumber: number;
}

/** What `SerialCapture.push` and `endOfStream` read. */
export interface SerialPushed {
  /** Samples kept from these bytes (none while paused). */
  added: number;
  /** Samples their lines held (also while paused). */
  read: number;
  rejectedLines: RejectedLine[];
  /** The format in use ("auto" while no line has been recognised): keep it for `restart`. */
  detected: LineFormat;
  /** The number the next line gets: keep it for `restart`. */
  nextLineNumber: number;
}

/** A serial capture's columns, one value per sample (NaN where a sample has none). */
export interface CaptureColumns extends Components {
  /** The time the sensor sent, as sent. */
  t?: Float64Array;
  /** When the sample's chunk arrived, Unix seconds on this computer's clock. */
  arrivalS?: Float64Array;
  /** The sensor's temperature key, °C. */
  temperatureC?: Float64Array;
}

/** "closed-form" solves the tilt fit only (its default). */
export type Method = "lm" | "paper-cg" | "closed-form";
export type OrthogonalityModelKind = "angles" | "full" | "auto";

export interface LmSettings {
  /** Stop when the relative reductions of Σr² are at most this; default 1e-12. */
  ftol?: number;
  /** Stop when the scaled step is at most this relative to the parameters; default 1e-10. */
  xtol?: number;
  /** Stop when the residuals are this orthogonal to the Jacobian; default 1e-10. */
  gtol?: number;
  /** Accepted steps allowed; default 100. */
  maxIterations?: number;
  /** Damping of the first step; default 1e-9 (a Gauss–Newton step). */
  initialDamping?: number;
  /** Give up raising the damping past this; default 1e16. */
  maxDamping?: number;
  /** Eigenvalues below this share of the largest are left out of the covariance; default 1e-14. */
  covarianceCutoff?: number;
}

export interface PaperCgOptions {
  /** Step scales a, b, … (deg²/nT²): one, or one per parameter; default 2e-6 (tilt), 1e-5 (angles). */
  step?: number[] | null;
  /** Step decays ρ1, ρ2, …: one, or one per parameter; default [0.25]. */
  decay?: number[];
  /** Stop when ‖∇f‖ ≤ epsilon (nT²/deg); default 1e-2. */
  epsilon?: number;
  /** Default 2000. */
  maxIterations?: number;
  /** Give up when the objective grows past this multiple of its start; default 1e6. */
  maxObjectiveGrowth?: number;
  /** The start X0, degrees; default all zero. */
  startDeg?: number[] | null;
}

export interface OrthogonalityOptions {
  /** Default "angles". */
  model?: OrthogonalityModelKind;
  /** Default "lm". */
  method?: Method;
  /** A known total field, nT; the full model then fits all three gains. */
  referenceFieldNt?: number | null;
  /** The 1σ uncertainty of referenceFieldNt, nT (also read as `referenceFieldU`): one common
   * scale of the three gains, in their standard errors and correlations; never a heading. */
  referenceFieldUNt?: number | null;
  /** Largest condition number of the start Jacobian accepted; default 1e6. */
  maxCondition?: number;
  /** Correlations above this are warned about; default 0.95. */
  maxCorrelation?: number;
  /** Angles above this (degrees) are warned about; default 5. */
  maxPlausibleAngleDeg?: number;
  /** Gains further than this from 1 are warned about; default 0.2. */
  maxGainDeviation?: number;
  /** Fewer samples per parameter than this: rough standard errors; default 3. */
  minSamplesPerParameter?: number;
  /** |B| std above this share of the raw one: "improves little"; default 0.9. */
  littleImprovementRatio?: number;
  /** Angles model: also fit the full model and warn when it does far better; default true. */
  compareWithFull?: boolean;
  /** "Far better": its |B| std below this share of the angles model's; default 0.5. */
  fullModelBetterRatio?: number;
  /** Components beyond this (nT) are refused; default 1e9. */
  maxComponentNt?: number;
  /** A combination of the gains whose variance the others inflate beyond this factor is held at its value for gains of 1 and the rest fitted; a parameter beyond it is barely determined; default 1e4. */
  maxVarianceInflation?: number;
  /** Fix undetermined gains at 1 and say so (default true), or refuse the fit. */
  fixUndeterminedGains?: boolean;
  /** An axis varying by less than this share of |B| does not determine its gain; default 0.05. */
  minAxisVariation?: number;
  /** A free parameter whose variance the others inflate beyond this refuses the fit (kind "poor-coverage"); default 1e8. */
  maxParameterInflation?: number;
  /** Robust fitting: outliers left out and listed; on by default. */
  robust?: RobustOptions;
  /** Temperature terms for the full model when the samples have temperatures: "auto" (default) or "off". */
  temperature?: "auto" | "off";
  /** With a reference series: "absolute" (default; all gains fitted) or "variation". */
  referenceMode?: "absolute" | "variation";
  /** model "auto": folds of the cross-validation; default 5. */
  modelChoiceFolds?: number;
  /** model "auto": a richer model must lower the held-out error by more than this share; default 0.02. */
  modelChoiceTolerance?: number;
  /** Order of a polynomial drift of the level in time; 0 (none) by default; needs times. */
  driftOrder?: number;
  /** A residual trend beyond this many nT over the session is warned about as drift; default 1. */
  driftWarningNt?: number;
  /** … and beyond this many of its standard errors; default 5. */
  driftWarningSigmas?: number;
  /** Temperature terms without a reference series on a temperature following the time beyond this |r| are warned about; default 0.9. */
  maxTemperatureTimeCorrelation?: number;
  lm?: LmSettings;
  paperCg?: PaperCgOptions;
}

export interface RobustOptions {
  /** Default true. */
  enabled?: boolean;
  /** A residual beyond this many robust spreads is an outlier; default 5. */
  thresholdSigmas?: number;
  /** Round 0: raw |B| beyond this many robust spreads of its median is left out; default 10. */
  screenSigmas?: number;
  /** The robust spread is at least this share of the median raw |B| (unit-free); default 2e-7 (0.01 nT in 50 000 nT). */
  minSpreadRatio?: number;
  /** Default 5. */
  maxRounds?: number;
  /** More outliers than this share: trimming stops, with a warning; default 0.25. */
  maxOutlierShare?: number;
}

/** Keys of the JS shell, not of the core's options. */
export interface ShellOptions {
  /** Rejected lines of the source file, carried into the result. */
  rejectedLines?: RejectedLine[];
  /** false: leave out the per-sample series (magnitude…, azimuthDeg, bz…, residualNt, corrected…); default true. */
  series?: boolean;
  /**
   * The charts' data decimated in wasm to this many pixel columns (1 to 16384; at most 2 points
   * per column: each column's minimum and maximum), as `chart`, in place of the per-sample series.
   */
  chartColumns?: number;
}

/** Series decimated for a chart: x and each series' points (NaN: a gap), and how many samples they stand for. */
export interface DecimatedSeries {
  x: Float64Array;
  samples: number;
}

/** The residuals' histogram of a step: 20 bins over both steps' range (calibrate). */
export interface ResidualHistogram {
  centresNt: Float64Array;
  widthNt: number;
  counts: Uint32Array;
}

/** What the page draws of an orthogonality fit (chartColumns): x is the sample number from 1, or its time, s (xIsTime). */
export interface OrthogonalityChart extends DecimatedSeries {
  xIsTime: boolean;
  magnitudeBeforeNt: Float64Array;
  magnitudeAfterNt: Float64Array;
  /** |B| after at the samples the robust fit left out, NaN elsewhere. */
  outlierMagnitudeNt: Float64Array;
  /** The residual and |B| after, without the outliers (the drift view). */
  residualKeptNt: Float64Array;
  magnitudeAfterKeptNt: Float64Array;
  correctedX: Float64Array; correctedY: Float64Array; correctedZ: Float64Array;
  /** The kept samples' residuals. */
  histogram: ResidualHistogram;
}

/** What the page draws of a tilt fit (chartColumns). */
export interface TiltChart extends DecimatedSeries {
  xIsTime: boolean;
  correctedX: Float64Array; correctedY: Float64Array; correctedZ: Float64Array;
  /** Bz before and after against the corrected azimuth (x, degrees). */
  azimuth: DecimatedSeries & { bzBeforeNt: Float64Array; bzAfterNt: Float64Array };
  /** 1 for each degree of corrected azimuth (0..359) that holds a sample. */
  azimuthDegrees: Uint8Array;
  histogram: ResidualHistogram;
}

/** The parameters of an orthogonality correction (a fit result or a document section will do). */
export interface OrthogonalityParams {
  model?: OrthogonalityModelKind;
  alphaDeg: number; betaDeg: number; gammaDeg: number;
  /** kx, ky, kz; default 1. */
  gains?: [number, number, number];
  /** ox, oy, oz, nT; default 0. */
  offsetsNt?: [number, number, number];
}

export interface TiltOptions {
  /** The orthogonality correction applied first (e.g. a fitOrthogonality result). */
  orthogonality?: OrthogonalityParams | null;
  /** Default "closed-form" (the exact minimum in one pass); "lm" and "paper-cg" iterate to the same minimum. */
  method?: Method;
  /** Largest tilt the Bz variation may imply, degrees; default 5. */
  maxTiltDeg?: number;
  /** Largest peak-to-peak of the horizontal field, % of its mean; default 15. */
  maxHorizontalVariationPercent?: number;
  /** Smallest turn information accepted (smallest eigenvalue of the azimuths' normalised design; 0.5 for an even turn, 0.07 for a half turn); default 0.25. */
  minTurnInformation?: number;
  /** Azimuth gaps wider than this (degrees) are warned about as a coarse turn; default 45. */
  maxAzimuthGapDeg?: number;
  /** The horizontal field must be at least this share of the total; default 0.02. */
  minHorizontalFraction?: number;
  /** Largest condition number of the start Jacobian accepted; default 1e6. */
  maxCondition?: number;
  /** Correlations above this are warned about; default 0.95. */
  maxCorrelation?: number;
  /** Angles above this (degrees) are warned about; default 1. */
  maxPlausibleAngleDeg?: number;
  /** A turn of fewer samples: rough standard errors; default 9. */
  minSamplesForErrors?: number;
  /** Components beyond this (nT) are refused; default 1e9. */
  maxComponentNt?: number;
  /** Robust fitting: outliers left out and listed; on by default. */
  robust?: RobustOptions;
  lm?: LmSettings;
  paperCg?: PaperCgOptions;
  /** The base's levelness: the standard uncertainty of the turn axis against the vertical, degrees; added to θ's and φ's u and budget; default none. */
  levelU_deg?: number | null;
}

export interface CalibrateOptions {
  orthogonality?: OrthogonalityOptions;
  tilt?: TiltOptions;
  /** Also compute the leave-one-out held-out |B| error; default false. */
  heldOut?: boolean;
  /** Where the session was made: with date, the measured field is checked against WMM2025. */
  site?: { latDeg: number; lonDeg: number; altKm?: number } | null;
  /** The session's date, "YYYY-MM-DD" or a decimal year. */
  date?: string | null;
  /** Use the model's total field at the site as the orthogonality's reference; default false. */
  fieldModelReference?: boolean;
  /** The site check flags a difference beyond this many standard errors; default 3. */
  siteCheckSigmas?: number;
  /** The heading error and the deviation card after the tilt step. */
  deviation?: DeviationOptions;
  /** The probability the expanded uncertainties U = k·u cover (k from Student's t); default 0.95. */
  coverageProbability?: number;
  /** Who, what, where and from which files (the certificate's sections); the page gives the issued time and the files. */
  certificate?: CertificateOptions;
}

export interface CertificateOptions {
  sensor?: { make?: string | null; model?: string | null; serial?: string | null };
  customer?: string | null;
  laboratory?: string | null;
  operator?: string | null;
  authorizedBy?: string | null;
  /** Where, in words (the site's coordinates when absent). */
  location?: string | null;
  referenceInstrument?: string | null;
  referenceSerial?: string | null;
  referenceCertificateId?: string | null;
  /** RFC 3339 UTC, e.g. new Date().toISOString(). */
  issuedUtc?: string | null;
  /** The input files: {name, bytes, sha256} (sha256Hex(bytes) gives the hash). */
  inputs?: { name: string; bytes: number; sha256: string }[];
}

/** A GUM uncertainty statement of a step: U = k·u in the shape of stdErr (u, k = 1). */
export interface Uncertainty<E> {
  dof: number; coverageFactor: number; coverageProbability: number; expanded: E;
  budget: { source: string; u: number; unit: string; distribution: "normal" | "student-t";
    sensitivity: { parameter: string; coefficient: number }[]; inStdErr: boolean; note?: string }[];
}

export interface DeviationOptions {
  /** The heading error is given at azimuths this far apart, degrees; default 10. */
  headingErrorStepDeg?: number;
  /** The card's table gives the fitted deviation at headings this far apart, degrees; default 15. */
  tableStepDeg?: number;
  /** Largest condition number of the card's normalised normal matrix (2 for headings evenly all round, 6.7 for 270°, 18 for 240°); default 10. */
  maxCondition?: number;
  /** Smallest mean resultant length of measured − reference headings accepted; default 0.5. */
  minAgreement?: number;
}

/** One step's samples for calibrate() (parseTable's result will do). */
export interface StepSamples extends Components {
  rejectedLines?: RejectedLine[];
  /** The file line of each sample (outliers are reported by line). */
  lines?: Float64Array;
  /** parseTable's unitsSource: unless the units were given, a non-Earth field is warned about. */
  unitsSource?: "Option" | "Header" | "Default";
  /** Each sample's time, s: drift is looked for; needed for a reference series or a drift term. */
  timeS?: Float64Array | null;
  /** Each sample's temperature, °C: the full model gets temperature terms. */
  temperatureC?: Float64Array | null;
  /** Each sample's reference heading, degrees (a turntable's, a pelorus's): the tilt step gets a deviation card. */
  headingDeg?: Float64Array | null;
}

export interface ParsedReferenceSeries {
  timeS: Float64Array; totalNt: Float64Array; rejectedLines: RejectedLine[];
  span: { startS: number; endS: number; cadenceS: number; values: number };
}

export interface CalibrationInput {
  /** The samples in columns, or a SampleStore (read where it is, in wasm memory). */
  orthogonality?: StepSamples | SampleStore | null;
  tilt?: StepSamples | SampleStore | null;
  /** A scalar reference (parseReferenceSeries's timeS, totalNt), interpolated to the orthogonality samples' timeS. */
  referenceSeries?: { timeS: Float64Array; totalNt: Float64Array } | null;
  /** A saved document's orthogonality section, applied to the turn when no orthogonality samples are given. */
  priorOrthogonality?: OrthogonalitySection | null;
}

/** A refusal: an Error with the core's message, a stable kind, and the pipeline step. */
export interface FluxcalError extends Error { kind: string; step?: "orthogonality" | "tilt"; }

export interface Spread { stdNt: number; ptpNt: number; }
export interface Correlation { parameters: string[]; matrix: number[][]; }
export interface TraceStep { iteration: number; objectiveNt2: number; params: number[]; }
export type Termination =
  | "converged-ftol" | "converged-xtol" | "converged-gradient"
  | "residuals-zero" | "machine-precision" | "max-iterations" | "closed-form";

/** The orthogonality part of a fluxcal/1 document, camelCase. */
export interface OrthogonalitySection {
  model: OrthogonalityModelKind;
  alphaDeg: number; betaDeg: number; gammaDeg: number;
  gains: [number, number, number];
  offsetsNt: [number, number, number];
  stdErr: { alphaDeg: number; betaDeg: number; gammaDeg: number; gains: [number, number, number]; offsetsNt: [number, number, number]; };
  uncertainty?: Uncertainty<OrthogonalitySection["stdErr"]>;
  correlation: Correlation;
  /** The total field the corrected |B| levels at, nT. */
  fieldNt: number;
  /** The 1σ of fieldNt, nT, when it is a reference field's with a stated uncertainty. */
  fieldUNt?: number;
  referenceFieldNt: number | null;
  method: Method;
  samples: number;
  rejectedLines: RejectedLine[];
  before: Spread; after: Spread;
  iterations: number;
  termination: Termination;
  conditionNumber: number;
  warnings: string[];
  heldOutRmsNt?: number;
  /** Temperature terms (the full model with a temperature column): the gains and offsets are those at t0C. */
  temperature?: {
    t0C: number; omegaNtPerC: [number, number, number]; kappaPerC: [number, number, number];
    stdErr: { omegaNtPerC: [number, number, number]; kappaPerC: [number, number, number] };
  };
  /** Samples the robust fit left out: their sample number, file line (when known) and residual. */
  outliers: { sample: number; line: number | null; residualNt: number }[];
}

/** The tilt part of a fluxcal/1 document, camelCase. */
export interface TiltSection {
  thetaDeg: number; phiDeg: number;
  stdErr: { thetaDeg: number; phiDeg: number; };
  uncertainty?: Uncertainty<TiltSection["stdErr"]>;
  correlation: Correlation;
  /** Mean vertical field of the corrected turn, nT. */
  verticalNt: number;
  method: Method;
  samples: number;
  rejectedLines: RejectedLine[];
  before: Spread; after: Spread;
  iterations: number;
  termination: Termination;
  conditionNumber: number;
  warnings: string[];
}

export interface OrthogonalityResult extends OrthogonalitySection {
  /** Objective and parameters per iteration (Fig. 3). */
  trace: TraceStep[];
  magnitudeBeforeNt: Float64Array;
  magnitudeAfterNt: Float64Array;
  /** |B| after the correction minus fieldNt, nT. */
  residualNt: Float64Array;
  correctedX: Float64Array; correctedY: Float64Array; correctedZ: Float64Array;
  /** With chartColumns (then the per-sample series above are absent). */
  chart?: OrthogonalityChart;
}

export interface TiltResult extends TiltSection {
  trace: TraceStep[];
  /** Azimuth of each sample after the orthogonality correction, degrees 0..360. */
  azimuthDeg: Float64Array;
  bzBeforeNt: Float64Array;
  bzAfterNt: Float64Array;
  /** Bz after both corrections minus verticalNt, nT. */
  residualNt: Float64Array;
  correctedX: Float64Array; correctedY: Float64Array; correctedZ: Float64Array;
  /** With chartColumns (then the per-sample series above are absent). */
  chart?: TiltChart;
}

/** A fluxcal/2 (or a read fluxcal/1) calibration document, camelCase (serializeCalibration writes the snake_case file). */
export interface CalibrationDocument {
  format: "fluxcal/1" | "fluxcal/2";
  identification?: { certificateId: string; sensor: { make: string | null; model: string | null; serial: string | null }; customer: string | null; laboratory: string | null; operator: string | null; authorizedBy: string | null };
  session?: { measuredStartUtc: string | null; measuredEndUtc: string | null; issuedUtc: string | null; location: string | null };
  reference?: { kind: "scalar magnetometer" | "field model" | "series"; instrument: string | null; serial: string | null; certificateId: string | null; uNt: number | null };
  validity?: { temperatureMinC: number | null; temperatureMaxC: number | null; fieldMinNt: number | null; fieldMaxNt: number | null };
  frame?: { tiltReference: "turn axis"; levelUDeg: number | null };
  provenance?: { software: string; version: string; gitCommit: string | null; options: object; inputs: { name: string; bytes: number; sha256: string }[] };
  orthogonality: OrthogonalitySection | null;
  tilt: TiltSection | null;
  /** The measured field against WMM2025 at the site, when a site and date were given. */
  siteCheck?: {
    model: ModelField;
    measuredInclinationDeg: number | null; measuredFNt: number | null;
    inclinationDifferenceDeg: number | null;
    /** False when the field model was the reference: F is its own, not checked. */
    fIndependent: boolean;
    /** Null when fIndependent is false. */
    fDifferenceNt: number | null;
    flagged: boolean; notes: string[];
  };
  /** The heading error the calibration still implies against azimuth (both corrections). */
  headingError?: HeadingError;
  /** The deviation card against the turn's reference headings, when it had them. */
  deviation?: DeviationCard;
}

/** Heading error against azimuth: from the parameters' standard errors, and from the residuals. */
export interface HeadingError {
  azimuthDeg: number[];
  /** 1σ heading error at each azimuth from the parameters' standard errors, degrees. */
  sigmaDeg: number[];
  rmsDeg: number; maxDeg: number;
  /** Mean horizontal and vertical field of the corrected turn, nT. */
  horizontalNt: number; verticalNt: number;
  /** Standard deviation of the corrected horizontal magnitude, nT. */
  residualHorizontalStdNt: number;
  /** atan(residualHorizontalStdNt / horizontalNt), degrees. */
  residualDeg: number;
}

/** The classic deviation card, δ = A + B sin H + C cos H + D sin 2H + E cos 2H (δ = measured − reference), degrees. */
export interface DeviationCard {
  aDeg: number; bDeg: number; cDeg: number; dDeg: number; eDeg: number;
  /** 1σ of A, B, C, D, E, degrees. */
  stdErr: [number, number, number, number, number];
  residualRmsDeg: number;
  /** Largest |δ − fit| over the reference headings, degrees. */
  worstResidualDeg: number;
  /** The card's worst error: the largest |fitted δ| over 0..360, and its heading, degrees. */
  worstErrorDeg: number; worstErrorHeadingDeg: number;
  headings: number;
  conditionNumber: number;
  /** The measured heading: atan2(By, Bx) ("azimuth") or 360° − that ("reversed-azimuth"). */
  measuredHeading: "given" | "azimuth" | "reversed-azimuth";
  /** [heading, fitted deviation] every tableStepDeg, degrees. */
  table: [number, number][];
}

export interface CalibrationResult {
  document: CalibrationDocument;
  /** null when the step was not given. */
  orthogonality: OrthogonalityResult | null;
  tilt: TiltResult | null;
}

export interface HeldOut { rmsNt: number; errorsNt: Float64Array; }

export interface SimulateOptions {
  /** Default "attitudes". */
  run?: "attitudes" | "level-turn";
  /** Default 100. */
  samples?: number;
  /** The field in the level frame, nT; default [20000, 26000, 35000]. */
  fieldNt?: [number, number, number];
  orthogonality?: OrthogonalityParams;
  tilt?: { thetaDeg: number; phiDeg: number };
  /** White noise per component, nT; default 1. */
  noiseNt?: number;
  /** Default 1. */
  seed?: number;
}

/** What WMM2025 gives at a site and date (geomagneticField), with its 1σ uncertainty. */
export interface ModelField {
  fNt: number; hNt: number; xNt: number; yNt: number; zNt: number;
  declinationDeg: number; inclinationDeg: number;
  uncertainty: { fNt: number; hNt: number; xNt: number; yNt: number; zNt: number; declinationDeg: number; inclinationDeg: number };
  model: string;
  dateDecimalYear: number;
  site: { latDeg: number; lonDeg: number; altKm: number };
}

export interface PaperTables {
  table1: Components;
  table2: Components;
  table1Csv: string;
  table2Csv: string;
  /** The figures the paper reports. */
  paperOrthogonality: OrthogonalityParams;
  paperTilt: { thetaDeg: number; phiDeg: number };
}

/** LiveTilt.estimate(): the closed-form tilt from the moments of the turn pushed so far. */
export interface LiveTiltEstimate {
  thetaDeg: number; thetaStdErrDeg: number;
  phiDeg: number; phiStdErrDeg: number;
  /** RMS of the corrected Bz about its mean at the fitted tilt (how level and still the base is), nT. */
  bzStdNt: number;
  /** Mean corrected Bz, nT. */
  verticalNt: number;
  samples: number;
}

/** LiveFit.estimate(): the algebraic estimate from the moments of the samples pushed so far. */
export interface LiveEstimate {
  alphaDeg: number; betaDeg: number; gammaDeg: number;
  gains: [number, number, number]; offsetsNt: [number, number, number];
  /** The field level, nT. */
  fieldNt: number;
  samples: number;
  /** The parameters the estimate fits, by the names of `correlation.parameters`. */
  parameters: string[];
  /** 1σ from the moments (to first order the full fit's); null while not determined. */
  stdErr: OrthogonalityStdErr | null;
  /** σ of the level, nT; null while not determined. */
  fieldStdErrNt: number | null;
  /** RMS |B| residual about the level, nT; null while not determined. */
  residualStdNt: number | null;
}
