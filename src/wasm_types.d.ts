/** Three component columns, nT. */
export interface Components { x: Float64Array; y: Float64Array; z: Float64Array; }

/** A line of input that was skipped, and why (1-based line number). */
export interface RejectedLine { line: number; reason: string; }

export type Units = "nT" | "uT" | "mG" | "G";

export interface TableOptions {
  /** Explicit x, y, z columns: header names or 1-based numbers. */
  columns?: [string | number, string | number, string | number];
  /** Units of the file; default from the header, else nT. */
  units?: Units;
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
  /** 1-based file line of each sample. */
  lines: Float64Array;
  rejectedLines: RejectedLine[];
}

export type LineFormat = "auto" | "delimited" | "key-value" | "motion-cal";

export interface SerialOptions {
  format?: LineFormat;
  units?: Units;
  /** 1-based fields of MotionCal's `Raw:` record holding mx, my, mz; default [7, 8, 9]. */
  motioncalColumns?: [number, number, number];
  /** Longer lines are rejected; default 4096. */
  maxLineLen?: number;
}

export interface SerialChunk extends Components {
  /** Leading time column where the lines had one, else NaN. */
  t: Float64Array;
  /** The unfinished last line: pass it back with the next chunk. */
  remainder: string;
  rejectedLines: RejectedLine[];
  /** The format used (never "auto" once a line was recognised): pass it back as `format`. */
  detected: LineFormat;
  /** The line number the next chunk starts at: pass it back as `firstLineNumber`. */
  nextLineNumber: number;
}

export type Method = "lm" | "paper-cg";
export type OrthogonalityModelKind = "angles" | "full";

export interface PaperCgOptions {
  /** Step scales a, b, … (deg²/nT²): one, or one per parameter. */
  step?: number[];
  /** Step decays ρ1, ρ2, …: one, or one per parameter. */
  decay?: number[];
  /** Stop when ‖∇f‖ ≤ epsilon (nT²/deg). */
  epsilon?: number;
  maxIterations?: number;
  /** The start X0, degrees; default all zero. */
  startDeg?: number[];
}

export interface OrthogonalityOptions {
  model?: OrthogonalityModelKind;
  method?: Method;
  /** A known total field, nT; the full model then fits all three gains. */
  referenceFieldNt?: number;
  /** Largest condition number of the start Jacobian accepted; default 1e6. */
  maxCondition?: number;
  paperCg?: PaperCgOptions;
  /** Rejected lines of the source file, carried into the result. */
  rejectedLines?: RejectedLine[];
  /** false: leave out the per-sample series (magnitude…, residualNt, corrected…); default true. */
  series?: boolean;
}

/** The parameters of an orthogonality correction. */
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
  method?: Method;
  maxTiltDeg?: number;
  maxAzimuthGapDeg?: number;
  maxHorizontalVariationPercent?: number;
  paperCg?: PaperCgOptions;
  rejectedLines?: RejectedLine[];
  /** false: leave out the per-sample series (azimuthDeg, bz…, residualNt, corrected…); default true. */
  series?: boolean;
}

export interface CalibrateOptions { orthogonality?: OrthogonalityOptions; tilt?: TiltOptions; }

export interface Spread { stdNt: number; ptpNt: number; }
export interface Correlation { parameters: string[]; matrix: number[][]; }
export interface TraceStep { iteration: number; objectiveNt2: number; params: number[]; }
export type Termination =
  | "converged-ftol" | "converged-xtol" | "converged-gradient"
  | "residuals-zero" | "machine-precision" | "max-iterations";

/** The orthogonality part of a fluxcal/1 document, camelCase. */
export interface OrthogonalitySection {
  model: OrthogonalityModelKind;
  alphaDeg: number; betaDeg: number; gammaDeg: number;
  gains: [number, number, number];
  offsetsNt: [number, number, number];
  stdErr: { alphaDeg: number; betaDeg: number; gammaDeg: number; gains: [number, number, number]; offsetsNt: [number, number, number]; };
  correlation: Correlation;
  /** The total field the corrected |B| levels at, nT. */
  fieldNt: number;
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
}

/** The tilt part of a fluxcal/1 document, camelCase. */
export interface TiltSection {
  thetaDeg: number; phiDeg: number;
  stdErr: { thetaDeg: number; phiDeg: number; };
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
}

/** A fluxcal/1 calibration document, camelCase (serializeCalibration writes the snake_case file). */
export interface CalibrationDocument {
  format: "fluxcal/1";
  orthogonality: OrthogonalitySection | null;
  tilt: TiltSection | null;
}

export interface CalibrationResult {
  document: CalibrationDocument;
  orthogonality: OrthogonalityResult;
  tilt: TiltResult;
}

export interface HeldOut { rmsNt: number; errorsNt: Float64Array; }

export interface SimulateOptions {
  run?: "attitudes" | "level-turn";
  samples?: number;
  fieldNt?: [number, number, number];
  orthogonality?: OrthogonalityParams;
  tilt?: { thetaDeg: number; phiDeg: number };
  noiseNt?: number;
  seed?: number;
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
