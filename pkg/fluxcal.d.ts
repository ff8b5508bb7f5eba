/* tslint:disable */
/* eslint-disable */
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



/**
 * Apply a calibration document (an object as `parseCalibration` returns, or its JSON text)
 * to raw samples (nT): returns `{ x, y, z, total }` corrected, nT.
 *
 * # Errors
 * A document of the wrong or a newer format, or parameters that cannot be inverted.
 */
export function applyCalibration(doc: CalibrationDocument | string, x: Float64Array | number[], y: Float64Array | number[], z: Float64Array | number[]): Components & { total: Float64Array };

/**
 * Both steps: orthogonality on the first samples, tilt on the second (with the first's
 * correction applied). Returns `{ document, orthogonality, tilt }`.
 *
 * # Errors
 * The first refusal of either step.
 */
export function calibrate(ortho_x: Float64Array | number[], ortho_y: Float64Array | number[], ortho_z: Float64Array | number[], tilt_x: Float64Array | number[], tilt_y: Float64Array | number[], tilt_z: Float64Array | number[], options: CalibrateOptions | undefined): CalibrationResult;

/**
 * A C header for firmware: `B = FLUXCAL_MATRIX·(B_raw − FLUXCAL_OFFSET_NT)`.
 *
 * # Errors
 * A document of the wrong or a newer format, or parameters that cannot be inverted.
 */
export function calibrationCHeader(doc: CalibrationDocument | string): string;

/**
 * The whole correction as `B = matrix·(B_raw − offsetsNt)`: `{ matrix (row-major), offsetsNt }`.
 *
 * # Errors
 * A document of the wrong or a newer format, or parameters that cannot be inverted.
 */
export function correctionMatrix(doc: CalibrationDocument | string): { matrix: number[][]; offsetsNt: number[] };

/**
 * The direction of each sample, for coverage views: `{ azimuthDeg (0..360), elevationDeg (−90..90) }`.
 *
 * # Errors
 * Columns of different lengths.
 */
export function directions(x: Float64Array | number[], y: Float64Array | number[], z: Float64Array | number[]): { azimuthDeg: Float64Array; elevationDeg: Float64Array };

/**
 * Fit the orthogonality correction to samples (nT) at arbitrary attitudes.
 *
 * # Errors
 * The core's refusal (too few samples, poor coverage, non-finite values, …).
 */
export function fitOrthogonality(x: Float64Array | number[], y: Float64Array | number[], z: Float64Array | number[], options: OrthogonalityOptions | undefined): OrthogonalityResult;

/**
 * Fit the tilt correction to one level turn about Z (raw samples, nT); `options.orthogonality`
 * is applied first.
 *
 * # Errors
 * The core's refusal (not a rotation about Z, not a full turn, …).
 */
export function fitTilt(x: Float64Array | number[], y: Float64Array | number[], z: Float64Array | number[], options: TiltOptions | undefined): TiltResult;

/**
 * Leave-one-out held-out |B| errors (nT) of an orthogonality model on samples (nT).
 *
 * # Errors
 * Any refusal of the fit on a subset.
 */
export function leaveOneOut(x: Float64Array | number[], y: Float64Array | number[], z: Float64Array | number[], options: OrthogonalityOptions | undefined): HeldOut;

/**
 * The paper's Tables 1 and 2 (nT) and the figures it reports.
 *
 * # Errors
 * None in practice (the tables are embedded).
 */
export function paperTables(): PaperTables;

/**
 * Read a `fluxcal/1` calibration document's JSON text.
 *
 * # Errors
 * Not JSON, not a fluxcal document, a newer format, or bad fields.
 */
export function parseCalibration(text: string): CalibrationDocument;

/**
 * Parse text that arrived from a serial port: `previousRemainder` (the unfinished line of the
 * last call) plus `chunk`. Returns the new samples (nT), the new remainder and rejected lines.
 *
 * # Errors
 * Bad options only; bad lines are returned as rejected lines.
 */
export function parseSerial(previous_remainder: string, chunk: string, options: SerialOptions | undefined, first_line_number?: number | null): SerialChunk;

/**
 * Parse the text of a CSV/TSV/whitespace file into components (nT) and rejected lines.
 *
 * # Errors
 * The parser's message (empty file, no usable rows, columns not found, …).
 */
export function parseTable(text: string, options: TableOptions | undefined): ParsedTable;

/**
 * The `fluxcal/1` JSON text of a calibration document (camelCase object in, snake_case file out).
 *
 * # Errors
 * A document of the wrong or a newer format, or bad fields.
 */
export function serializeCalibration(doc: CalibrationDocument): string;

/**
 * Seeded synthetic raw readings (nT): `{ x, y, z }`.
 *
 * # Errors
 * Options out of range.
 */
export function simulate(options: SimulateOptions | undefined): Components;

/**
 * Installs the panic hook once, so that a genuine bug shows its message in the console.
 */
export function start(): void;

/**
 * The crate's version.
 */
export function version(): string;

export type InitInput = RequestInfo | URL | Response | BufferSource | WebAssembly.Module;

export interface InitOutput {
    readonly memory: WebAssembly.Memory;
    readonly applyCalibration: (a: any, b: number, c: number, d: number, e: number, f: number, g: number) => [number, number, number];
    readonly calibrate: (a: number, b: number, c: number, d: number, e: number, f: number, g: number, h: number, i: number, j: number, k: number, l: number, m: any) => [number, number, number];
    readonly calibrationCHeader: (a: any) => [number, number, number, number];
    readonly correctionMatrix: (a: any) => [number, number, number];
    readonly directions: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number, number];
    readonly fitOrthogonality: (a: number, b: number, c: number, d: number, e: number, f: number, g: any) => [number, number, number];
    readonly fitTilt: (a: number, b: number, c: number, d: number, e: number, f: number, g: any) => [number, number, number];
    readonly leaveOneOut: (a: number, b: number, c: number, d: number, e: number, f: number, g: any) => [number, number, number];
    readonly paperTables: () => [number, number, number];
    readonly parseCalibration: (a: number, b: number) => [number, number, number];
    readonly parseSerial: (a: number, b: number, c: number, d: number, e: any, f: number) => [number, number, number];
    readonly parseTable: (a: number, b: number, c: any) => [number, number, number];
    readonly serializeCalibration: (a: any) => [number, number, number, number];
    readonly simulate: (a: any) => [number, number, number];
    readonly start: () => void;
    readonly version: () => [number, number];
    readonly wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__true_: (a: number, b: number, c: any, d: any) => any;
    readonly __wbindgen_malloc: (a: number, b: number) => number;
    readonly __wbindgen_realloc: (a: number, b: number, c: number, d: number) => number;
    readonly __wbindgen_free: (a: number, b: number, c: number) => void;
    readonly __wbindgen_exn_store: (a: number) => void;
    readonly __externref_table_alloc: () => number;
    readonly __wbindgen_externrefs: WebAssembly.Table;
    readonly __wbindgen_destroy_closure: (a: number, b: number) => void;
    readonly __externref_table_dealloc: (a: number) => void;
    readonly __wbindgen_start: () => void;
}

export type SyncInitInput = BufferSource | WebAssembly.Module;

/**
 * Instantiates the given `module`, which can either be bytes or
 * a precompiled `WebAssembly.Module`.
 *
 * @param {{ module: SyncInitInput }} module - Passing `SyncInitInput` directly is deprecated.
 *
 * @returns {InitOutput}
 */
export function initSync(module: { module: SyncInitInput } | SyncInitInput): InitOutput;

/**
 * If `module_or_path` is {RequestInfo} or {URL}, makes a request and
 * for everything else, calls `WebAssembly.instantiate` directly.
 *
 * @param {{ module_or_path: InitInput | Promise<InitInput> }} module_or_path - Passing `InitInput` directly is deprecated.
 *
 * @returns {Promise<InitOutput>}
 */
export default function __wbg_init (module_or_path?: { module_or_path: InitInput | Promise<InitInput> } | InitInput | Promise<InitInput>): Promise<InitOutput>;
