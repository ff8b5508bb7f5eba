/* @ts-self-types="./fluxcal.d.ts" */

/**
 * A live orthogonality estimate while samples arrive (a serial capture, a file as it
 * streams): `push` costs O(1) per sample and keeps no samples (the moments of the quadratic
 * monomials); `estimate(full)` is the algebraic ellipsoid fit of everything pushed so far,
 * the start the full fit refines: `{ alphaDeg, betaDeg, gammaDeg, gains, offsetsNt, fieldNt,
 * samples }`, or `null` while it is not determined.
 */
export class LiveFit {
    __destroy_into_raw() {
        const ptr = this.__wbg_ptr;
        this.__wbg_ptr = 0;
        LiveFitFinalization.unregister(this);
        return ptr;
    }
    free() {
        const ptr = this.__destroy_into_raw();
        wasm.__wbg_livefit_free(ptr, 0);
    }
    /**
     * The estimate of the full model (`full: true`) or the angles model.
     *
     * # Errors
     * None in practice (the result is plain numbers).
     * @param {boolean} full
     * @returns {LiveEstimate | null}
     */
    estimate(full) {
        const ret = wasm.livefit_estimate(this.__wbg_ptr, full);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * An empty accumulator.
     */
    constructor() {
        const ret = wasm.livefit_new();
        this.__wbg_ptr = ret;
        LiveFitFinalization.register(this, this.__wbg_ptr, this);
        return this;
    }
    /**
     * Add a serial capture's samples from sample `from` (0-based) on, where they are kept
     * (no copy to JS and back).
     * @param {SerialCapture} capture
     * @param {number} from
     */
    pushCapture(capture, from) {
        _assertClass(capture, SerialCapture);
        wasm.livefit_pushCapture(this.__wbg_ptr, capture.__wbg_ptr, from);
    }
    /**
     * Add samples (nT); non-finite ones are counted as rejected.
     *
     * # Errors
     * Columns of different lengths.
     * @param {Float64Array | number[]} x
     * @param {Float64Array | number[]} y
     * @param {Float64Array | number[]} z
     */
    push(x, y, z) {
        let ptr0, len0, ptr1, len1, ptr2, len2;
        try {
            ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
            len0 = WASM_VECTOR_LEN;
            ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
            len1 = WASM_VECTOR_LEN;
            ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
            len2 = WASM_VECTOR_LEN;
        } catch (e) {
            if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
            if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
            if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
            throw e;
        }
        const ret = wasm.livefit_push(this.__wbg_ptr, ptr0, len0, ptr1, len1, ptr2, len2);
        if (ret[1]) {
            throw takeFromExternrefTable0(ret[0]);
        }
    }
    /**
     * Samples pushed and accepted.
     * @returns {number}
     */
    get samples() {
        const ret = wasm.livefit_samples(this.__wbg_ptr);
        return ret >>> 0;
    }
}
if (Symbol.dispose) LiveFit.prototype[Symbol.dispose] = LiveFit.prototype.free;

/**
 * A live tilt estimate while a level turn arrives: `push` costs O(1) per sample and keeps no
 * samples (the turn's moments); `estimate(doc)` is the closed-form tilt of everything pushed so
 * far through the document's orthogonality correction (a document or a `calibrate` result's
 * `doc`; `null`: the raw samples): `{ thetaDeg, thetaStdErrDeg, phiDeg, phiStdErrDeg, bzStdNt,
 * verticalNt, samples }`, or `null` while the turn does not determine the vertical.
 */
export class LiveTilt {
    __destroy_into_raw() {
        const ptr = this.__wbg_ptr;
        this.__wbg_ptr = 0;
        LiveTiltFinalization.unregister(this);
        return ptr;
    }
    free() {
        const ptr = this.__destroy_into_raw();
        wasm.__wbg_livetilt_free(ptr, 0);
    }
    /**
     * The tilt so far through the document's orthogonality correction.
     *
     * # Errors
     * A document that cannot be read, or an orthogonality model outside its domain.
     * @param {CalibrationDocument | string | null | undefined} doc
     * @returns {LiveTiltEstimate | null}
     */
    estimate(doc) {
        const ret = wasm.livetilt_estimate(this.__wbg_ptr, doc);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * An empty accumulator.
     */
    constructor() {
        const ret = wasm.livetilt_new();
        this.__wbg_ptr = ret;
        LiveTiltFinalization.register(this, this.__wbg_ptr, this);
        return this;
    }
    /**
     * Add a serial capture's samples from sample `from` (0-based) on, where they are kept
     * (no copy to JS and back).
     * @param {SerialCapture} capture
     * @param {number} from
     */
    pushCapture(capture, from) {
        _assertClass(capture, SerialCapture);
        wasm.livetilt_pushCapture(this.__wbg_ptr, capture.__wbg_ptr, from);
    }
    /**
     * Add samples (nT); non-finite ones are counted as rejected.
     *
     * # Errors
     * Columns of different lengths.
     * @param {Float64Array | number[]} x
     * @param {Float64Array | number[]} y
     * @param {Float64Array | number[]} z
     */
    push(x, y, z) {
        let ptr0, len0, ptr1, len1, ptr2, len2;
        try {
            ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
            len0 = WASM_VECTOR_LEN;
            ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
            len1 = WASM_VECTOR_LEN;
            ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
            len2 = WASM_VECTOR_LEN;
        } catch (e) {
            if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
            if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
            if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
            throw e;
        }
        const ret = wasm.livetilt_push(this.__wbg_ptr, ptr0, len0, ptr1, len1, ptr2, len2);
        if (ret[1]) {
            throw takeFromExternrefTable0(ret[0]);
        }
    }
    /**
     * Samples pushed and accepted.
     * @returns {number}
     */
    get samples() {
        const ret = wasm.livetilt_samples(this.__wbg_ptr);
        return ret >>> 0;
    }
}
if (Symbol.dispose) LiveTilt.prototype[Symbol.dispose] = LiveTilt.prototype.free;

/**
 * Samples (nT) kept in wasm memory, with what is known of their source: the file line of each
 * sample, the rejected lines, the units' source, each sample's time, temperature and heading.
 * Pass it as a step of `calibrate` (`{ orthogonality: store }`); call `free()` when done.
 */
export class SampleStore {
    static __wrap(ptr) {
        const obj = Object.create(SampleStore.prototype);
        obj.__wbg_ptr = ptr;
        SampleStoreFinalization.register(obj, obj.__wbg_ptr, obj);
        return obj;
    }
    __destroy_into_raw() {
        const ptr = this.__wbg_ptr;
        this.__wbg_ptr = 0;
        SampleStoreFinalization.unregister(this);
        return ptr;
    }
    free() {
        const ptr = this.__destroy_into_raw();
        wasm.__wbg_samplestore_free(ptr, 0);
    }
    /**
     * `applyCalibration` of a document to these samples, `start` to `end` (default all, as
     * [`SampleStoreJs::column`] takes them: a long run can be corrected a range at a time),
     * at their temperatures when the document has temperature terms and the samples have a
     * temperature column.
     *
     * # Errors
     * As `applyCalibration`.
     * @param {CalibrationDocument | string} doc
     * @param {number | null} [start]
     * @param {number | null} [end]
     * @returns {Components & { total: Float64Array }}
     */
    applyCalibration(doc, start, end) {
        const ret = wasm.samplestore_applyCalibration(this.__wbg_ptr, doc, isLikeNone(start) ? Number.MAX_SAFE_INTEGER : (start) >>> 0, isLikeNone(end) ? Number.MAX_SAFE_INTEGER : (end) >>> 0);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * A copy of one column, samples `start` to `end` (default all): `"x"`, `"y"`, `"z"` (nT),
     * `"lines"`, `"timeS"`, `"temperatureC"`, `"headingDeg"`; `null` for a column the samples
     * do not have.
     *
     * # Errors
     * An unknown column name, or a store whose samples were released.
     * @param {string} name
     * @param {number | null} [start]
     * @param {number | null} [end]
     * @returns {Float64Array | null}
     */
    column(name, start, end) {
        const val2 = +(isLikeNone(start) ? Number.MAX_SAFE_INTEGER : (start) >>> 0);
        const val3 = +(isLikeNone(end) ? Number.MAX_SAFE_INTEGER : (end) >>> 0);
        const ptr0 = passStringToWasm0(name, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
        const len0 = WASM_VECTOR_LEN;
        const ret = wasm.samplestore_column(this.__wbg_ptr, ptr0, len0, val2, val3);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The samples corrected with `doc` (at their temperatures, when they have them) as an
     * IAGA-2002 file's text (as `correctedIaga2002`), without copying a column out of wasm.
     *
     * # Errors
     * As `correctedIaga2002`: a bad document, no times (IAGA-2002 needs them), a time that is
     * not a date.
     * @param {CalibrationDocument | string} doc
     * @param {string | null} [comment]
     * @returns {string}
     */
    correctedIaga2002(doc, comment) {
        let deferred3_0;
        let deferred3_1;
        try {
            var ptr0 = isLikeNone(comment) ? 0 : passStringToWasm0(comment, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
            var len0 = WASM_VECTOR_LEN;
            const ret = wasm.samplestore_correctedIaga2002(this.__wbg_ptr, doc, ptr0, len0);
            var ptr2 = ret[0];
            var len2 = ret[1];
            if (ret[3]) {
                ptr2 = 0; len2 = 0;
                throw takeFromExternrefTable0(ret[2]);
            }
            deferred3_0 = ptr2;
            deferred3_1 = len2;
            return getStringFromWasm0(ptr2, len2);
        } finally {
            wasm.__wbindgen_free(deferred3_0, deferred3_1, 1);
        }
    }
    /**
     * How many samples the store holds.
     *
     * # Errors
     * A store whose samples were released.
     * @returns {number}
     */
    get count() {
        const ret = wasm.samplestore_count(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return ret[0] >>> 0;
    }
    /**
     * The coverage views' bins of the samples' directions (`geometry::coverage_bins`):
     * `{ grid: Uint32Array(180 × 120), azimuthDegrees: Uint8Array(360) }`, so that the page
     * draws a million samples' coverage without a per-sample series.
     *
     * # Errors
     * A store whose samples were released.
     * @returns {{ grid: Uint32Array; azimuthDegrees: Uint8Array }}
     */
    coverageBins() {
        const ret = wasm.samplestore_coverageBins(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The direction of each sample, as `directions` returns it.
     *
     * # Errors
     * A store whose samples were released.
     * @returns {{ azimuthDeg: Float64Array; elevationDeg: Float64Array }}
     */
    directions() {
        const ret = wasm.samplestore_directions(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * Whether the samples have a time, a temperature, a heading column.
     *
     * # Errors
     * A store whose samples were released.
     * @returns {{ timeS: boolean; temperatureC: boolean; headingDeg: boolean; lines: boolean }}
     */
    get has() {
        const ret = wasm.samplestore_has(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * Keep samples given in columns (nT) and, optionally, what is known of them:
     * `extra = { rejectedLines?, lines?, unitsSource?, timeS?, temperatureC?, headingDeg? }`.
     *
     * # Errors
     * Columns of different lengths, or a bad `extra`.
     * @param {Float64Array} x
     * @param {Float64Array} y
     * @param {Float64Array} z
     * @param {Omit<StepSamples, 'x' | 'y' | 'z'> | undefined} extra
     */
    constructor(x, y, z, extra) {
        const ret = wasm.samplestore_new(x, y, z, extra);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        this.__wbg_ptr = ret[0];
        SampleStoreFinalization.register(this, this.__wbg_ptr, this);
        return this;
    }
    /**
     * The rejected lines of the samples' file.
     *
     * # Errors
     * A store whose samples were released.
     * @returns {RejectedLine[]}
     */
    rejectedLines() {
        const ret = wasm.samplestore_rejectedLines(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The number that names this store's samples in the module (what `calibrate` reads).
     * @returns {number}
     */
    get storeId() {
        const ret = wasm.samplestore_storeId(this.__wbg_ptr);
        return ret >>> 0;
    }
}
if (Symbol.dispose) SampleStore.prototype[Symbol.dispose] = SampleStore.prototype.free;

/**
 * A serial capture's samples (nT), with each sample's time as sent, arrival time (Unix
 * seconds on this computer's clock) and temperature key (°C; NaN where none).
 */
export class SerialCapture {
    __destroy_into_raw() {
        const ptr = this.__wbg_ptr;
        this.__wbg_ptr = 0;
        SerialCaptureFinalization.unregister(this);
        return ptr;
    }
    free() {
        const ptr = this.__destroy_into_raw();
        wasm.__wbg_serialcapture_free(ptr, 0);
    }
    /**
     * Append a stored batch (a capture read back from the browser's storage): `{ x, y, z, t?,
     * arrivalS?, temperatureC? }` of equal lengths; a missing column is NaN.
     *
     * # Errors
     * Columns of different lengths, or not arrays of numbers.
     * @param {CaptureColumns} batch
     */
    appendStored(batch) {
        const ret = wasm.serialcapture_appendStored(this.__wbg_ptr, batch);
        if (ret[1]) {
            throw takeFromExternrefTable0(ret[0]);
        }
    }
    /**
     * Copies of the samples `from..to` (clamped to those kept; default all): `{ x, y, z, t,
     * arrivalS, temperatureC }`, Float64Arrays.
     *
     * # Errors
     * None in practice.
     * @param {number | null} [from]
     * @param {number | null} [to]
     * @returns {CaptureColumns}
     */
    columns(from, to) {
        const ret = wasm.serialcapture_columns(this.__wbg_ptr, isLikeNone(from) ? Number.MAX_SAFE_INTEGER : (from) >>> 0, isLikeNone(to) ? Number.MAX_SAFE_INTEGER : (to) >>> 0);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * Copies of the field components of the samples `from..to` (clamped to those kept):
     * `{ x, y, z }`, nT (what a chart of the last samples needs).
     *
     * # Errors
     * None in practice.
     * @param {number} from
     * @param {number} to
     * @returns {Components}
     */
    components(from, to) {
        const ret = wasm.serialcapture_components(this.__wbg_ptr, from, to);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * Samples kept.
     * @returns {number}
     */
    get count() {
        const ret = wasm.serialcapture_count(this.__wbg_ptr);
        return ret >>> 0;
    }
    /**
     * `{ azimuthDeg, elevationDeg }` (as `directions`) of the samples `from..to`.
     *
     * # Errors
     * None in practice.
     * @param {number} from
     * @param {number} to
     * @returns {{ azimuthDeg: Float64Array; elevationDeg: Float64Array }}
     */
    directions(from, to) {
        const ret = wasm.serialcapture_directions(this.__wbg_ptr, from, to);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The connection ended: a last line ended by a lone `\r` is read (as arrived with the
     * last chunk); an unfinished line is dropped and given back as `unfinished: { line, text
     * }` (else null), with what `push` returns.
     *
     * # Errors
     * None in practice.
     * @param {boolean} keep
     * @returns {SerialPushed & { unfinished: { line: number; text: string } | null }}
     */
    endOfStream(keep) {
        const ret = wasm.serialcapture_endOfStream(this.__wbg_ptr, keep);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * An empty capture reading a stream with the options of `parseSerial`, its lines
     * numbered from `firstLineNumber` (default 1).
     *
     * # Errors
     * Bad options.
     * @param {SerialOptions | undefined} options_js
     * @param {number | null} [first_line_number]
     */
    constructor(options_js, first_line_number) {
        const ret = wasm.serialcapture_new(options_js, isLikeNone(first_line_number) ? Number.MAX_SAFE_INTEGER : (first_line_number) >>> 0);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        this.__wbg_ptr = ret[0];
        SerialCaptureFinalization.register(this, this.__wbg_ptr, this);
        return this;
    }
    /**
     * The port's next bytes (a chunk may end inside a line or a character), which arrived at
     * `arrivalMs` (Unix ms: `performance.timeOrigin + performance.now()`); with `keep` false
     * (paused) the lines are read and their samples dropped. Returns `{ added, read,
     * rejectedLines, detected, nextLineNumber }`.
     *
     * # Errors
     * None in practice (the result is plain values).
     * @param {Uint8Array | number[]} bytes
     * @param {number} arrival_ms
     * @param {boolean} keep
     * @returns {SerialPushed}
     */
    push(bytes, arrival_ms, keep) {
        const val2 = +arrival_ms;
        const val3 = +keep;
        const ptr0 = passArray8ToWasm0(bytes, wasm.__wbindgen_malloc);
        const len0 = WASM_VECTOR_LEN;
        const ret = wasm.serialcapture_push(this.__wbg_ptr, ptr0, len0, val2, val3);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * A new connection: its stream's lines numbered from `firstLineNumber`, read with these
     * options (pass the format detected before). The samples are kept; an unfinished line of
     * the last connection is not joined to new data.
     *
     * # Errors
     * Bad options.
     * @param {SerialOptions | undefined} options_js
     * @param {number} first_line_number
     */
    restart(options_js, first_line_number) {
        const ret = wasm.serialcapture_restart(this.__wbg_ptr, options_js, first_line_number);
        if (ret[1]) {
            throw takeFromExternrefTable0(ret[0]);
        }
    }
    /**
     * The unfinished last line's text so far.
     * @returns {string}
     */
    get unfinished() {
        let deferred1_0;
        let deferred1_1;
        try {
            const ret = wasm.serialcapture_unfinished(this.__wbg_ptr);
            deferred1_0 = ret[0];
            deferred1_1 = ret[1];
            return getStringFromWasm0(ret[0], ret[1]);
        } finally {
            wasm.__wbindgen_free(deferred1_0, deferred1_1, 1);
        }
    }
}
if (Symbol.dispose) SerialCapture.prototype[Symbol.dispose] = SerialCapture.prototype.free;

/**
 * The core's streaming table reader: `push` a file's bytes in slices of any size (a slice
 * may end inside a line or a character), then `finish()` for what `parseTable` returns.
 */
export class TableReader {
    __destroy_into_raw() {
        const ptr = this.__wbg_ptr;
        this.__wbg_ptr = 0;
        TableReaderFinalization.unregister(this);
        return ptr;
    }
    free() {
        const ptr = this.__destroy_into_raw();
        wasm.__wbg_tablereader_free(ptr, 0);
    }
    /**
     * The live estimate (as `LiveFit.estimate`) of the samples read so far: a file's estimate
     * as it streams in. Each sample is added to the moments once, at the first call after it
     * was read.
     *
     * # Errors
     * None in practice (the result is plain numbers).
     * @param {boolean} full
     * @returns {LiveEstimate | null}
     */
    estimate(full) {
        const ret = wasm.tablereader_estimate(this.__wbg_ptr, full);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The file's whole size in bytes (`File.size`), before its first bytes: room for its
     * samples is then reserved from the bytes per line of the first ones (and topped up when
     * it fills), instead of growing by doubling copies that wasm memory never gives back.
     * @param {number} total_bytes
     */
    expectBytes(total_bytes) {
        wasm.tablereader_expectBytes(this.__wbg_ptr, total_bytes);
    }
    /**
     * The end of the file, its samples kept in wasm memory: `{ store, count, …parseTable's
     * fields but its per-sample columns }`. The `SampleStore` goes to `calibrate` as a step;
     * its `column()` gives copies. No column is copied out to JS.
     *
     * # Errors
     * As `finish`.
     * @returns {StoredTable}
     */
    finishStore() {
        const ret = wasm.tablereader_finishStore(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The end of the file: the parsed table (as `parseTable` returns it).
     *
     * # Errors
     * The parser's refusal with its `kind`, or a second `finish`.
     * @returns {ParsedTable}
     */
    finish() {
        const ret = wasm.tablereader_finish(this.__wbg_ptr);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * The certificate's record of the bytes pushed so far, named `name`: `{ name, bytes,
     * sha256 }` (the `certificate.inputs` entry of `calibrate`'s options).
     *
     * # Errors
     * Never in practice (a record is plain data).
     * @param {string} name
     * @returns {object}
     */
    input(name) {
        const ptr0 = passStringToWasm0(name, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
        const len0 = WASM_VECTOR_LEN;
        const ret = wasm.tablereader_input(this.__wbg_ptr, ptr0, len0);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        return takeFromExternrefTable0(ret[0]);
    }
    /**
     * Lines read so far.
     * @returns {number}
     */
    get lines() {
        const ret = wasm.tablereader_lines(this.__wbg_ptr);
        return ret >>> 0;
    }
    /**
     * A reader with the table options (`{ columns?, units?, time?, temperature?, heading? }`).
     *
     * # Errors
     * Bad options.
     * @param {TableOptions | undefined} options_js
     */
    constructor(options_js) {
        const ret = wasm.tablereader_new(options_js);
        if (ret[2]) {
            throw takeFromExternrefTable0(ret[1]);
        }
        this.__wbg_ptr = ret[0];
        TableReaderFinalization.register(this, this.__wbg_ptr, this);
        return this;
    }
    /**
     * Read the next bytes of the file.
     * @param {Uint8Array | number[]} bytes
     */
    push(bytes) {
        const ptr0 = passArray8ToWasm0(bytes, wasm.__wbindgen_malloc);
        const len0 = WASM_VECTOR_LEN;
        wasm.tablereader_push(this.__wbg_ptr, ptr0, len0);
    }
    /**
     * Samples read so far.
     * @returns {number}
     */
    get samples() {
        const ret = wasm.tablereader_samples(this.__wbg_ptr);
        return ret >>> 0;
    }
}
if (Symbol.dispose) TableReader.prototype[Symbol.dispose] = TableReader.prototype.free;

/**
 * Apply a calibration document (an object as `parseCalibration` returns, or its JSON text)
 * to raw samples (nT), at their temperatures (°C) when the document has temperature terms
 * and they are given: returns `{ x, y, z, total }` corrected, nT.
 *
 * # Errors
 * A document of the wrong or a newer format, or parameters that cannot be inverted.
 * @param {CalibrationDocument | string} doc
 * @param {Float64Array | number[]} x
 * @param {Float64Array | number[]} y
 * @param {Float64Array | number[]} z
 * @param {Float64Array | number[] | null} [temperature_c]
 * @returns {Components & { total: Float64Array }}
 */
export function applyCalibration(doc, x, y, z, temperature_c) {
    let ptr0, len0, ptr1, len1, ptr2, len2, ptr3, len3;
    try {
        ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
        len0 = WASM_VECTOR_LEN;
        ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
        len1 = WASM_VECTOR_LEN;
        ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
        len2 = WASM_VECTOR_LEN;
        ptr3 = isLikeNone(temperature_c) ? 0 : passArrayF64ToWasm0(temperature_c, wasm.__wbindgen_malloc);
        len3 = WASM_VECTOR_LEN;
    } catch (e) {
        if (ptr3) { wasm.__wbindgen_free(ptr3, len3 * 8, 8); }
        if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
        if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
        if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
        throw e;
    }
    const ret = wasm.applyCalibration(doc, ptr0, len0, ptr1, len1, ptr2, len2, ptr3, len3);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * The pipeline: `input = { orthogonality?: {x, y, z, rejectedLines?}, tilt?: {…},
 * priorOrthogonality?: a document's orthogonality section }`, either step or both. Returns
 * `{ document, orthogonality, tilt }` (a step not given is null).
 *
 * # Errors
 * No step given, or a step's refusal: the message starts with the step's name, and the
 * `Error` has `kind` and `step`.
 * @param {CalibrationInput} input
 * @param {CalibrateOptions | undefined} options_js
 * @returns {CalibrationResult}
 */
export function calibrate(input, options_js) {
    const ret = wasm.calibrate(input, options_js);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * A C header for firmware: `B = FLUXCAL_MATRIX·(B_raw − FLUXCAL_OFFSET_NT)`.
 *
 * # Errors
 * A document of the wrong or a newer format, or parameters that cannot be inverted.
 * @param {CalibrationDocument | string} doc
 * @returns {string}
 */
export function calibrationCHeader(doc) {
    let deferred2_0;
    let deferred2_1;
    try {
        const ret = wasm.calibrationCHeader(doc);
        var ptr1 = ret[0];
        var len1 = ret[1];
        if (ret[3]) {
            ptr1 = 0; len1 = 0;
            throw takeFromExternrefTable0(ret[2]);
        }
        deferred2_0 = ptr1;
        deferred2_1 = len1;
        return getStringFromWasm0(ptr1, len1);
    } finally {
        wasm.__wbindgen_free(deferred2_0, deferred2_1, 1);
    }
}

/**
 * A calibration document applied to raw samples (nT) at their times (s since 1970, UTC),
 * at their temperatures (°C) when the document has temperature terms and they are given:
 * the corrected samples as an IAGA-2002 file's text (`Reported XYZF`, F their magnitude),
 * `comment` (e.g. naming the file and the calibration) as its comment lines.
 *
 * # Errors
 * A document of the wrong or a newer format, parameters that cannot be inverted, no times
 * (IAGA-2002 needs them), columns of different lengths, a time that is not a date.
 * @param {CalibrationDocument | string} doc
 * @param {Float64Array | number[]} x
 * @param {Float64Array | number[]} y
 * @param {Float64Array | number[]} z
 * @param {Float64Array | number[] | null} [time_s]
 * @param {Float64Array | number[] | null} [temperature_c]
 * @param {string | null} [comment]
 * @returns {string}
 */
export function correctedIaga2002(doc, x, y, z, time_s, temperature_c, comment) {
    let deferred8_0;
    let deferred8_1;
    try {
        let ptr0, len0, ptr1, len1, ptr2, len2, ptr3, len3, ptr4, len4, ptr5, len5;
        try {
            ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
            len0 = WASM_VECTOR_LEN;
            ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
            len1 = WASM_VECTOR_LEN;
            ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
            len2 = WASM_VECTOR_LEN;
            ptr3 = isLikeNone(time_s) ? 0 : passArrayF64ToWasm0(time_s, wasm.__wbindgen_malloc);
            len3 = WASM_VECTOR_LEN;
            ptr4 = isLikeNone(temperature_c) ? 0 : passArrayF64ToWasm0(temperature_c, wasm.__wbindgen_malloc);
            len4 = WASM_VECTOR_LEN;
            ptr5 = isLikeNone(comment) ? 0 : passStringToWasm0(comment, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
            len5 = WASM_VECTOR_LEN;
        } catch (e) {
            if (ptr5) { wasm.__wbindgen_free(ptr5, len5 * 1, 1); }
            if (ptr4) { wasm.__wbindgen_free(ptr4, len4 * 8, 8); }
            if (ptr3) { wasm.__wbindgen_free(ptr3, len3 * 8, 8); }
            if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
            if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
            if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
            throw e;
        }
        const ret = wasm.correctedIaga2002(doc, ptr0, len0, ptr1, len1, ptr2, len2, ptr3, len3, ptr4, len4, ptr5, len5);
        var ptr7 = ret[0];
        var len7 = ret[1];
        if (ret[3]) {
            ptr7 = 0; len7 = 0;
            throw takeFromExternrefTable0(ret[2]);
        }
        deferred8_0 = ptr7;
        deferred8_1 = len7;
        return getStringFromWasm0(ptr7, len7);
    } finally {
        wasm.__wbindgen_free(deferred8_0, deferred8_1, 1);
    }
}

/**
 * The whole correction as `B = matrix·(B_raw − offsetsNt)`: `{ matrix (row-major), offsetsNt }`.
 *
 * # Errors
 * A document of the wrong or a newer format, or parameters that cannot be inverted.
 * @param {CalibrationDocument | string} doc
 * @returns {{ matrix: number[][]; offsetsNt: number[] }}
 */
export function correctionMatrix(doc) {
    const ret = wasm.correctionMatrix(doc);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * The direction of each sample, for coverage views: `{ azimuthDeg (0..360), elevationDeg (−90..90) }`.
 *
 * # Errors
 * Columns of different lengths.
 * @param {Float64Array | number[]} x
 * @param {Float64Array | number[]} y
 * @param {Float64Array | number[]} z
 * @returns {{ azimuthDeg: Float64Array; elevationDeg: Float64Array }}
 */
export function directions(x, y, z) {
    let ptr0, len0, ptr1, len1, ptr2, len2;
    try {
        ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
        len0 = WASM_VECTOR_LEN;
        ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
        len1 = WASM_VECTOR_LEN;
        ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
        len2 = WASM_VECTOR_LEN;
    } catch (e) {
        if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
        if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
        if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
        throw e;
    }
    const ret = wasm.directions(ptr0, len0, ptr1, len1, ptr2, len2);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Fit the orthogonality correction to samples (nT) at arbitrary attitudes: the pipeline with
 * that step alone.
 *
 * # Errors
 * The core's refusal (too few samples, poor coverage, non-finite values, …) with its `kind`.
 * @param {Float64Array | number[]} x
 * @param {Float64Array | number[]} y
 * @param {Float64Array | number[]} z
 * @param {OrthogonalityOptions | undefined} options_js
 * @returns {OrthogonalityResult}
 */
export function fitOrthogonality(x, y, z, options_js) {
    let ptr0, len0, ptr1, len1, ptr2, len2;
    try {
        ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
        len0 = WASM_VECTOR_LEN;
        ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
        len1 = WASM_VECTOR_LEN;
        ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
        len2 = WASM_VECTOR_LEN;
    } catch (e) {
        if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
        if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
        if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
        throw e;
    }
    const ret = wasm.fitOrthogonality(ptr0, len0, ptr1, len1, ptr2, len2, options_js);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Fit the tilt correction to one level turn about Z (raw samples, nT); `options.orthogonality`
 * is applied first. The pipeline with that step alone.
 *
 * # Errors
 * The core's refusal (not a rotation about Z, not a full turn, …) with its `kind`.
 * @param {Float64Array | number[]} x
 * @param {Float64Array | number[]} y
 * @param {Float64Array | number[]} z
 * @param {TiltOptions | undefined} options_js
 * @returns {TiltResult}
 */
export function fitTilt(x, y, z, options_js) {
    let ptr0, len0, ptr1, len1, ptr2, len2;
    try {
        ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
        len0 = WASM_VECTOR_LEN;
        ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
        len1 = WASM_VECTOR_LEN;
        ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
        len2 = WASM_VECTOR_LEN;
    } catch (e) {
        if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
        if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
        if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
        throw e;
    }
    const ret = wasm.fitTilt(ptr0, len0, ptr1, len1, ptr2, len2, options_js);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * The geomagnetic field WMM2025 gives at a site (latitude and longitude in degrees, altitude
 * in km above the WGS84 ellipsoid) and a date (`YYYY-MM-DD` or a decimal year), with its 1σ
 * uncertainty: `{ fNt, hNt, xNt, yNt, zNt, declinationDeg, inclinationDeg, uncertainty, … }`.
 *
 * # Errors
 * A site or date outside the model's range, in words.
 * @param {number} lat_deg
 * @param {number} lon_deg
 * @param {number} alt_km
 * @param {string} date
 * @returns {ModelField}
 */
export function geomagneticField(lat_deg, lon_deg, alt_km, date) {
    const val2 = +lat_deg;
    const val3 = +lon_deg;
    const val4 = +alt_km;
    const ptr0 = passStringToWasm0(date, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
    const len0 = WASM_VECTOR_LEN;
    const ret = wasm.geomagneticField(val2, val3, val4, ptr0, len0);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * The certificate's record of a `File` or `Blob`: `{ name, bytes, sha256 }` of its bytes, read
 * as `readTableFile` reads them (`name`: default the File's name). `onProgress(fraction)`
 * after each slice.
 *
 * # Errors
 * `read-failed` when the browser cannot read the file.
 * @param {Blob} file
 * @param {string | null | undefined} name
 * @param {((fraction: number) => void) | null | undefined} on_progress
 * @returns {Promise<InputRecord>}
 */
export function hashFile(file, name, on_progress) {
    var ptr0 = isLikeNone(name) ? 0 : passStringToWasm0(name, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
    var len0 = WASM_VECTOR_LEN;
    const ret = wasm.hashFile(file, ptr0, len0, isLikeNone(on_progress) ? 0 : addToExternrefTable0(on_progress));
    return ret;
}

/**
 * Leave-one-out held-out |B| errors (nT) of an orthogonality model on samples (nT).
 *
 * # Errors
 * Any refusal of the fit on a subset.
 * @param {Float64Array | number[]} x
 * @param {Float64Array | number[]} y
 * @param {Float64Array | number[]} z
 * @param {OrthogonalityOptions | undefined} options_js
 * @returns {HeldOut}
 */
export function leaveOneOut(x, y, z, options_js) {
    let ptr0, len0, ptr1, len1, ptr2, len2;
    try {
        ptr0 = passArrayF64ToWasm0(x, wasm.__wbindgen_malloc);
        len0 = WASM_VECTOR_LEN;
        ptr1 = passArrayF64ToWasm0(y, wasm.__wbindgen_malloc);
        len1 = WASM_VECTOR_LEN;
        ptr2 = passArrayF64ToWasm0(z, wasm.__wbindgen_malloc);
        len2 = WASM_VECTOR_LEN;
    } catch (e) {
        if (ptr2) { wasm.__wbindgen_free(ptr2, len2 * 8, 8); }
        if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 8, 8); }
        if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 8, 8); }
        throw e;
    }
    const ret = wasm.leaveOneOut(ptr0, len0, ptr1, len1, ptr2, len2, options_js);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * The paper's Tables 1 and 2 (nT) and the figures it reports.
 *
 * # Errors
 * None in practice (the tables are embedded).
 * @returns {PaperTables}
 */
export function paperTables() {
    const ret = wasm.paperTables();
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Read a `fluxcal/1` or `fluxcal/2` calibration document's JSON text.
 *
 * # Errors
 * Not JSON, not a fluxcal document, a newer format, or bad fields.
 * @param {string} text
 * @returns {CalibrationDocument}
 */
export function parseCalibration(text) {
    const ptr0 = passStringToWasm0(text, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
    const len0 = WASM_VECTOR_LEN;
    const ret = wasm.parseCalibration(ptr0, len0);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Read a reference series file's text (a time column and a total-field column, nT):
 * `{ timeS, totalNt, rejectedLines, span: { startS, endS, cadenceS, values } }`; pass
 * `{ timeS, totalNt }` as `calibrate`'s `input.referenceSeries`.
 *
 * # Errors
 * No header with both columns, too few usable rows, times that do not increase.
 * @param {string} text
 * @returns {ParsedReferenceSeries}
 */
export function parseReferenceSeries(text) {
    const ptr0 = passStringToWasm0(text, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
    const len0 = WASM_VECTOR_LEN;
    const ret = wasm.parseReferenceSeries(ptr0, len0);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Parse text that arrived from a serial port: `previousRemainder` (the unfinished line of the
 * last call) plus `chunk`. Returns the new samples (nT), the new remainder and rejected lines.
 *
 * # Errors
 * Bad options only; bad lines are returned as rejected lines.
 * @param {string} previous_remainder
 * @param {string} chunk
 * @param {SerialOptions | undefined} options_js
 * @param {number | null} [first_line_number]
 * @returns {SerialChunk}
 */
export function parseSerial(previous_remainder, chunk, options_js, first_line_number) {
    const val3 = +(isLikeNone(first_line_number) ? Number.MAX_SAFE_INTEGER : (first_line_number) >>> 0);
    let ptr0, len0, ptr1, len1;
    try {
        ptr0 = passStringToWasm0(previous_remainder, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
        len0 = WASM_VECTOR_LEN;
        ptr1 = passStringToWasm0(chunk, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
        len1 = WASM_VECTOR_LEN;
    } catch (e) {
        if (ptr1) { wasm.__wbindgen_free(ptr1, len1 * 1, 1); }
        if (ptr0) { wasm.__wbindgen_free(ptr0, len0 * 1, 1); }
        throw e;
    }
    const ret = wasm.parseSerial(ptr0, len0, ptr1, len1, options_js, val3);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Parse the text of a CSV/TSV/whitespace file into components (nT) and rejected lines.
 *
 * # Errors
 * The parser's message (empty file, no usable rows, columns not found, …), with its `kind`.
 * @param {string} text
 * @param {TableOptions | undefined} options_js
 * @returns {ParsedTable}
 */
export function parseTable(text, options_js) {
    const ptr0 = passStringToWasm0(text, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
    const len0 = WASM_VECTOR_LEN;
    const ret = wasm.parseTable(ptr0, len0, options_js);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Read a `File` or `Blob` of table text in slices into the core's streaming table reader and
 * keep its samples in wasm memory. `onProgress(fraction, live)` is called before the first
 * slice (0) and after each one (the fraction of the bytes read; `live`, the live estimate when
 * `limits.live` asks for it, else null). Resolves to `TableReader.finishStore`'s object plus
 * `head` (the first 4096 bytes as text) and `input` (the certificate's `{ name, bytes,
 * sha256 }` of the bytes read).
 *
 * # Errors
 * The parser's refusal with its `kind`; `too-many-samples` past `limits.maxSamples`;
 * `read-failed` when the browser cannot read the file (it changed or was removed).
 * @param {Blob} file
 * @param {TableOptions | undefined} table_options
 * @param {ReadLimits | undefined} limits
 * @param {((fraction: number, live: LiveEstimate | null) => void) | null | undefined} on_progress
 * @returns {StoredTable & { head: string; input: InputRecord }}
 */
export function readTableFile(file, table_options, limits, on_progress) {
    const ret = wasm.readTableFile(file, table_options, limits, isLikeNone(on_progress) ? 0 : addToExternrefTable0(on_progress));
    return ret;
}

/**
 * A value and its standard uncertainty as printed (GUM 7.2.6): `[value, u]`, u to two
 * significant digits and the value to the same decimal place (the CLI's rule).
 * @param {number} value
 * @param {number} u
 * @returns {[string, string]}
 */
export function roundToUncertainty(value, u) {
    const ret = wasm.roundToUncertainty(value, u);
    return ret;
}

/**
 * The `fluxcal/2` JSON text of a calibration document (a `fluxcal/1` one keeps its format) (camelCase object in, snake_case file out).
 *
 * # Errors
 * A document of the wrong or a newer format, or bad fields.
 * @param {CalibrationDocument} doc
 * @returns {string}
 */
export function serializeCalibration(doc) {
    let deferred2_0;
    let deferred2_1;
    try {
        const ret = wasm.serializeCalibration(doc);
        var ptr1 = ret[0];
        var len1 = ret[1];
        if (ret[3]) {
            ptr1 = 0; len1 = 0;
            throw takeFromExternrefTable0(ret[2]);
        }
        deferred2_0 = ptr1;
        deferred2_1 = len1;
        return getStringFromWasm0(ptr1, len1);
    } finally {
        wasm.__wbindgen_free(deferred2_0, deferred2_1, 1);
    }
}

/**
 * The SHA-256 of a file's bytes, lower-case hex (a certificate's `inputs[].sha256`).
 * @param {Uint8Array | number[]} bytes
 * @returns {string}
 */
export function sha256Hex(bytes) {
    let deferred2_0;
    let deferred2_1;
    try {
        const ptr0 = passArray8ToWasm0(bytes, wasm.__wbindgen_malloc);
        const len0 = WASM_VECTOR_LEN;
        const ret = wasm.sha256Hex(ptr0, len0);
        deferred2_0 = ret[0];
        deferred2_1 = ret[1];
        return getStringFromWasm0(ret[0], ret[1]);
    } finally {
        wasm.__wbindgen_free(deferred2_0, deferred2_1, 1);
    }
}

/**
 * Seeded synthetic raw readings (nT): `{ x, y, z }`.
 *
 * # Errors
 * Options out of range.
 * @param {SimulateOptions | undefined} options_js
 * @returns {Components}
 */
export function simulate(options_js) {
    const ret = wasm.simulate(options_js);
    if (ret[2]) {
        throw takeFromExternrefTable0(ret[1]);
    }
    return takeFromExternrefTable0(ret[0]);
}

/**
 * Installs the panic hook once, so that a genuine bug shows its message in the console.
 */
export function start() {
    wasm.start();
}

/**
 * The crate's version.
 * @returns {string}
 */
export function version() {
    let deferred1_0;
    let deferred1_1;
    try {
        const ret = wasm.version();
        deferred1_0 = ret[0];
        deferred1_1 = ret[1];
        return getStringFromWasm0(ret[0], ret[1]);
    } finally {
        wasm.__wbindgen_free(deferred1_0, deferred1_1, 1);
    }
}
function __wbg_get_imports() {
    const import0 = {
        __proto__: null,
        __wbg_Error_208446807d0d1e30: function(arg0, arg1) {
            const ret = Error(getStringFromWasm0(arg0, arg1));
            return ret;
        },
        __wbg_Number_ff192a72a0dcdf6d: function(arg0) {
            const ret = Number(arg0);
            return ret;
        },
        __wbg_String_8564e559799eccda: function(arg0, arg1) {
            const ret = String(arg1);
            const ptr1 = passStringToWasm0(ret, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
            const len1 = WASM_VECTOR_LEN;
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 1, len1, true);
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 0, ptr1, true);
        },
        __wbg___wbindgen_bigint_get_as_i64_11da4b52cd0aedef: function(arg0, arg1) {
            const v = arg1;
            const ret = typeof(v) === 'bigint' ? v : undefined;
            getDataViewMemory0().setBigInt64((arg0 >>> 0) + 8 * 1, isLikeNone(ret) ? BigInt(0) : ret, true);
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 0, !isLikeNone(ret), true);
        },
        __wbg___wbindgen_boolean_get_4f1baf9a00be3c74: function(arg0) {
            const v = arg0;
            const ret = typeof(v) === 'boolean' ? v : undefined;
            return isLikeNone(ret) ? 0xFFFFFF : ret ? 1 : 0;
        },
        __wbg___wbindgen_debug_string_f249a2a76caa9a55: function(arg0, arg1) {
            const ret = debugString(arg1);
            const ptr1 = passStringToWasm0(ret, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
            const len1 = WASM_VECTOR_LEN;
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 1, len1, true);
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 0, ptr1, true);
        },
        __wbg___wbindgen_in_3f58a9d3b3a7eed2: function(arg0, arg1) {
            const ret = arg0 in arg1;
            return ret;
        },
        __wbg___wbindgen_is_bigint_5fa10641e039d3ef: function(arg0) {
            const ret = typeof(arg0) === 'bigint';
            return ret;
        },
        __wbg___wbindgen_is_function_741ff2bb612836f5: function(arg0) {
            const ret = typeof(arg0) === 'function';
            return ret;
        },
        __wbg___wbindgen_is_null_c22311b1cc228e3a: function(arg0) {
            const ret = arg0 === null;
            return ret;
        },
        __wbg___wbindgen_is_object_8b968c3ab8e96595: function(arg0) {
            const val = arg0;
            const ret = typeof(val) === 'object' && val !== null;
            return ret;
        },
        __wbg___wbindgen_is_string_fc456fee5d3317de: function(arg0) {
            const ret = typeof(arg0) === 'string';
            return ret;
        },
        __wbg___wbindgen_is_undefined_be5b34249ff1fc15: function(arg0) {
            const ret = arg0 === undefined;
            return ret;
        },
        __wbg___wbindgen_jsval_eq_38d7bfbe4cc84039: function(arg0, arg1) {
            const ret = arg0 === arg1;
            return ret;
        },
        __wbg___wbindgen_jsval_loose_eq_b2f214e2e4b30e36: function(arg0, arg1) {
            const ret = arg0 == arg1;
            return ret;
        },
        __wbg___wbindgen_number_get_934b640d0889af78: function(arg0, arg1) {
            const obj = arg1;
            const ret = typeof(obj) === 'number' ? obj : undefined;
            getDataViewMemory0().setFloat64((arg0 >>> 0) + 8 * 1, isLikeNone(ret) ? 0 : ret, true);
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 0, !isLikeNone(ret), true);
        },
        __wbg___wbindgen_string_get_7ce8eee7fd327545: function(arg0, arg1) {
            const obj = arg1;
            const ret = typeof(obj) === 'string' ? obj : undefined;
            var ptr1 = isLikeNone(ret) ? 0 : passStringToWasm0(ret, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
            var len1 = WASM_VECTOR_LEN;
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 1, len1, true);
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 0, ptr1, true);
        },
        __wbg___wbindgen_throw_4c88d8bf264fd984: function(arg0, arg1) {
            throw new Error(getStringFromWasm0(arg0, arg1));
        },
        __wbg___wbindgen_typeof_ee4990276e02f607: function(arg0) {
            const ret = typeof arg0;
            return ret;
        },
        __wbg__wbg_cb_unref_09736879a3f67559: function(arg0) {
            arg0._wbg_cb_unref();
        },
        __wbg_arrayBuffer_5abbcb61bd48f427: function(arg0) {
            const ret = arg0.arrayBuffer();
            return ret;
        },
        __wbg_assign_6b6bb30388088072: function(arg0, arg1) {
            const ret = Object.assign(arg0, arg1);
            return ret;
        },
        __wbg_buffer_aca05a93c046db1a: function(arg0) {
            const ret = arg0.buffer;
            return ret;
        },
        __wbg_call_40b008ba32f73991: function() { return handleError(function (arg0, arg1) {
            const ret = arg0.call(arg1);
            return ret;
        }, arguments); },
        __wbg_call_a410eb4b59ed5965: function() { return handleError(function (arg0, arg1, arg2) {
            const ret = arg0.call(arg1, arg2);
            return ret;
        }, arguments); },
        __wbg_call_fc92fee6137d452d: function() { return handleError(function (arg0, arg1, arg2, arg3) {
            const ret = arg0.call(arg1, arg2, arg3);
            return ret;
        }, arguments); },
        __wbg_cancel_8d37db054fa37d22: function(arg0) {
            const ret = arg0.cancel();
            return ret;
        },
        __wbg_deleteProperty_3ad7a085da623822: function() { return handleError(function (arg0, arg1) {
            const ret = Reflect.deleteProperty(arg0, arg1);
            return ret;
        }, arguments); },
        __wbg_done_57e08d0be6e30c02: function(arg0) {
            const ret = arg0.done;
            return ret;
        },
        __wbg_entries_7bb1459bd9b5c2b9: function(arg0) {
            const ret = Object.entries(arg0);
            return ret;
        },
        __wbg_error_757e9472f8410341: function(arg0, arg1) {
            let deferred0_0;
            let deferred0_1;
            try {
                deferred0_0 = arg0;
                deferred0_1 = arg1;
                console.error(getStringFromWasm0(arg0, arg1));
            } finally {
                wasm.__wbindgen_free(deferred0_0, deferred0_1, 1);
            }
        },
        __wbg_get_2080c49015e35254: function() { return handleError(function (arg0, arg1) {
            const ret = Reflect.get(arg0, arg1);
            return ret;
        }, arguments); },
        __wbg_get_635eea311fa1a291: function() { return handleError(function (arg0, arg1) {
            const ret = Reflect.get(arg0, arg1);
            return ret;
        }, arguments); },
        __wbg_get_d7176cfb76d71114: function(arg0, arg1) {
            const ret = arg0[arg1 >>> 0];
            return ret;
        },
        __wbg_get_unchecked_e6325ad374eff861: function(arg0, arg1) {
            const ret = arg0[arg1 >>> 0];
            return ret;
        },
        __wbg_get_with_ref_key_fc601247060b7204: function(arg0, arg1) {
            const ret = arg0[arg1];
            return ret;
        },
        __wbg_instanceof_ArrayBuffer_12cdaa4161423e6b: function(arg0) {
            let result;
            try {
                result = arg0 instanceof ArrayBuffer;
            } catch (_) {
                result = false;
            }
            const ret = result;
            return ret;
        },
        __wbg_instanceof_Error_74e3cca0c4a69161: function(arg0) {
            let result;
            try {
                result = arg0 instanceof Error;
            } catch (_) {
                result = false;
            }
            const ret = result;
            return ret;
        },
        __wbg_instanceof_Float64Array_4acace5b49aaf791: function(arg0) {
            let result;
            try {
                result = arg0 instanceof Float64Array;
            } catch (_) {
                result = false;
            }
            const ret = result;
            return ret;
        },
        __wbg_instanceof_Uint8Array_d7aeb0dcb3108fea: function(arg0) {
            let result;
            try {
                result = arg0 instanceof Uint8Array;
            } catch (_) {
                result = false;
            }
            const ret = result;
            return ret;
        },
        __wbg_isArray_bcf1376d0d732d08: function(arg0) {
            const ret = Array.isArray(arg0);
            return ret;
        },
        __wbg_isSafeInteger_1a35ba4d31e71d38: function(arg0) {
            const ret = Number.isSafeInteger(arg0);
            return ret;
        },
        __wbg_isView_7c4f5a7c257b3a84: function(arg0) {
            const ret = ArrayBuffer.isView(arg0);
            return ret;
        },
        __wbg_iterator_e4c5e8f68ada7b58: function() {
            const ret = Symbol.iterator;
            return ret;
        },
        __wbg_length_186163212ffe79c3: function(arg0) {
            const ret = arg0.length;
            return ret;
        },
        __wbg_length_5a8bb8abe1e54e15: function(arg0) {
            const ret = arg0.length;
            return ret;
        },
        __wbg_length_b03a0fabb109b1e9: function(arg0) {
            const ret = arg0.length;
            return ret;
        },
        __wbg_message_43d8c8f1d543a349: function(arg0) {
            const ret = arg0.message;
            return ret;
        },
        __wbg_new_09c9405441bcfcb5: function() { return handleError(function (arg0) {
            const ret = new ReadableStreamBYOBReader(arg0);
            return ret;
        }, arguments); },
        __wbg_new_13de428334042d26: function(arg0) {
            const ret = new Uint8Array(arg0);
            return ret;
        },
        __wbg_new_37eb45aaf5eeb820: function() {
            const ret = new Array();
            return ret;
        },
        __wbg_new_7075786089b89c5e: function() {
            const ret = new Map();
            return ret;
        },
        __wbg_new_787b9fb330d55d78: function(arg0, arg1) {
            const ret = new Error(getStringFromWasm0(arg0, arg1));
            return ret;
        },
        __wbg_new_bb74001155cb8ca8: function() {
            const ret = new Error();
            return ret;
        },
        __wbg_new_cd4348290afae586: function() {
            const ret = new Object();
            return ret;
        },
        __wbg_new_from_slice_3512352010266e02: function(arg0, arg1) {
            const ret = new Uint32Array(getArrayU32FromWasm0(arg0, arg1));
            return ret;
        },
        __wbg_new_from_slice_aaf85a9746711968: function(arg0, arg1) {
            const ret = new Float64Array(getArrayF64FromWasm0(arg0, arg1));
            return ret;
        },
        __wbg_new_from_slice_b8daf545a41c6aa0: function(arg0, arg1) {
            const ret = new Uint8Array(getArrayU8FromWasm0(arg0, arg1));
            return ret;
        },
        __wbg_new_typed_e09da9dae6ee5935: function(arg0, arg1) {
            try {
                var state0 = {a: arg0, b: arg1};
                var cb0 = (arg0, arg1) => {
                    const a = state0.a;
                    state0.a = 0;
                    try {
                        return wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___js_sys_5c960a0bcccc6875___Function_fn_wasm_bindgen_d1d36bc1c0d5b9c3___JsValue_____wasm_bindgen_d1d36bc1c0d5b9c3___sys__Undefined___js_sys_5c960a0bcccc6875___Function_fn_wasm_bindgen_d1d36bc1c0d5b9c3___JsValue_____wasm_bindgen_d1d36bc1c0d5b9c3___sys__Undefined_______true_(a, state0.b, arg0, arg1);
                    } finally {
                        state0.a = a;
                    }
                };
                const ret = new Promise(cb0);
                return ret;
            } finally {
                state0.a = 0;
            }
        },
        __wbg_new_with_byte_offset_and_length_3cd32055a417f095: function(arg0, arg1, arg2) {
            const ret = new Uint8Array(arg0, arg1 >>> 0, arg2 >>> 0);
            return ret;
        },
        __wbg_new_with_length_01b143a7e5dd5a3e: function(arg0) {
            const ret = new Uint8Array(arg0 >>> 0);
            return ret;
        },
        __wbg_new_with_length_07edd8a7019b8c30: function(arg0) {
            const ret = new Float64Array(arg0 >>> 0);
            return ret;
        },
        __wbg_next_178c1651c11432b3: function(arg0) {
            const ret = arg0.next;
            return ret;
        },
        __wbg_next_af5ac6a08bb0a717: function() { return handleError(function (arg0) {
            const ret = arg0.next();
            return ret;
        }, arguments); },
        __wbg_of_e7ea0fcd535c1444: function(arg0, arg1) {
            const ret = Array.of(arg0, arg1);
            return ret;
        },
        __wbg_prototypesetcall_13162965d1fe7aa3: function(arg0, arg1, arg2) {
            Uint8Array.prototype.set.call(getArrayU8FromWasm0(arg0, arg1), arg2);
        },
        __wbg_prototypesetcall_a366c038a3918afa: function(arg0, arg1, arg2) {
            Float64Array.prototype.set.call(getArrayF64FromWasm0(arg0, arg1), arg2);
        },
        __wbg_queueMicrotask_1e8503a8a690f0a3: function(arg0) {
            const ret = arg0.queueMicrotask;
            return ret;
        },
        __wbg_queueMicrotask_4a1a4d8dd332373b: function(arg0) {
            queueMicrotask(arg0);
        },
        __wbg_read_47f6c9507b91493f: function(arg0, arg1) {
            const ret = arg0.read(arg1);
            return ret;
        },
        __wbg_resolve_dbf78ab4942478b0: function(arg0) {
            const ret = Promise.resolve(arg0);
            return ret;
        },
        __wbg_samplestore_new: function(arg0) {
            const ret = SampleStore.__wrap(arg0);
            return ret;
        },
        __wbg_set_2793479888329cb6: function() { return handleError(function (arg0, arg1, arg2) {
            const ret = Reflect.set(arg0, arg1, arg2);
            return ret;
        }, arguments); },
        __wbg_set_59dc36dce85e2698: function(arg0, arg1, arg2) {
            arg0.set(getArrayF64FromWasm0(arg1, arg2));
        },
        __wbg_set_8282f7e0d2d01336: function(arg0, arg1, arg2) {
            const ret = arg0.set(arg1, arg2);
            return ret;
        },
        __wbg_set_d2d33b52458e984a: function(arg0, arg1, arg2) {
            arg0[arg1 >>> 0] = arg2;
        },
        __wbg_set_e4b9a833d288759a: function(arg0, arg1, arg2) {
            arg0[arg1] = arg2;
        },
        __wbg_size_9d1084e29743663c: function(arg0) {
            const ret = arg0.size;
            return ret;
        },
        __wbg_slice_b94f88ac0a502e53: function() { return handleError(function (arg0, arg1, arg2) {
            const ret = arg0.slice(arg1, arg2);
            return ret;
        }, arguments); },
        __wbg_stack_575c4e0918581b9c: function(arg0, arg1) {
            const ret = arg1.stack;
            const ptr1 = passStringToWasm0(ret, wasm.__wbindgen_malloc, wasm.__wbindgen_realloc);
            const len1 = WASM_VECTOR_LEN;
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 1, len1, true);
            getDataViewMemory0().setInt32((arg0 >>> 0) + 4 * 0, ptr1, true);
        },
        __wbg_static_accessor_GLOBAL_THIS_003ee833af9699fc: function() {
            const ret = typeof globalThis === 'undefined' ? undefined : globalThis;
            return isLikeNone(ret) ? 0 : addToExternrefTable0(ret);
        },
        __wbg_static_accessor_GLOBAL_e4293fb22cbe77da: function() {
            const ret = typeof global === 'undefined' ? undefined : global;
            return isLikeNone(ret) ? 0 : addToExternrefTable0(ret);
        },
        __wbg_static_accessor_SELF_53bb20457401453d: function() {
            const ret = typeof self === 'undefined' ? undefined : self;
            return isLikeNone(ret) ? 0 : addToExternrefTable0(ret);
        },
        __wbg_static_accessor_WINDOW_b5e0810bfecb7feb: function() {
            const ret = typeof window === 'undefined' ? undefined : window;
            return isLikeNone(ret) ? 0 : addToExternrefTable0(ret);
        },
        __wbg_stream_c91a2af6c0617ac2: function(arg0) {
            const ret = arg0.stream();
            return ret;
        },
        __wbg_stringify_b090af1e2fcbfede: function() { return handleError(function (arg0, arg1) {
            const ret = JSON.stringify(arg0, arg1);
            return ret;
        }, arguments); },
        __wbg_subarray_a0209b8cbed46191: function(arg0, arg1, arg2) {
            const ret = arg0.subarray(arg1 >>> 0, arg2 >>> 0);
            return ret;
        },
        __wbg_then_656f253a5dd7d8ea: function(arg0, arg1, arg2) {
            const ret = arg0.then(arg1, arg2);
            return ret;
        },
        __wbg_then_e3f7f2d365708be8: function(arg0, arg1) {
            const ret = arg0.then(arg1);
            return ret;
        },
        __wbg_value_e0f328965e184931: function(arg0) {
            const ret = arg0.value;
            return ret;
        },
        __wbindgen_generic_0000000000000001: function(arg0, arg1) {
            // Cast intrinsic for `Closure(Closure { owned: true, function: Function { arguments: [Externref, Externref], shim_idx: 12, ret: Externref, inner_ret: Some(Externref) }, mutable: false }) -> Externref`.
            const ret = makeClosure(arg0, arg1, wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__true_);
            return ret;
        },
        __wbindgen_generic_0000000000000002: function(arg0, arg1) {
            // Cast intrinsic for `Closure(Closure { owned: true, function: Function { arguments: [Externref], shim_idx: 142, ret: Result(Unit), inner_ret: Some(Result(Unit)) }, mutable: true }) -> Externref`.
            const ret = makeMutClosure(arg0, arg1, wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__core_c4124321cdeb024c___result__Result_____wasm_bindgen_d1d36bc1c0d5b9c3___JsError___true_);
            return ret;
        },
        __wbindgen_generic_0000000000000003: function(arg0) {
            // Cast intrinsic for `F64 -> Externref`.
            const ret = arg0;
            return ret;
        },
        __wbindgen_generic_0000000000000004: function(arg0) {
            // Cast intrinsic for `I64 -> Externref`.
            const ret = arg0;
            return ret;
        },
        __wbindgen_generic_0000000000000005: function(arg0, arg1) {
            // Cast intrinsic for `Ref(String) -> Externref`.
            const ret = getStringFromWasm0(arg0, arg1);
            return ret;
        },
        __wbindgen_generic_0000000000000006: function(arg0) {
            // Cast intrinsic for `U64 -> Externref`.
            const ret = BigInt.asUintN(64, arg0);
            return ret;
        },
        __wbindgen_init_externref_table: function() {
            const table = wasm.__wbindgen_externrefs;
            table.set(0, undefined);
            table.set(1024, undefined);
            table.set(1025, null);
            table.set(1026, true);
            table.set(1027, false);
        },
    };
    return {
        __proto__: null,
        "./fluxcal_bg.js": import0,
    };
}

function wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__core_c4124321cdeb024c___result__Result_____wasm_bindgen_d1d36bc1c0d5b9c3___JsError___true_(arg0, arg1, arg2) {
    const ret = wasm.wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__core_c4124321cdeb024c___result__Result_____wasm_bindgen_d1d36bc1c0d5b9c3___JsError___true_(arg0, arg1, arg2);
    if (ret[1]) {
        throw takeFromExternrefTable0(ret[0]);
    }
}

function wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___js_sys_5c960a0bcccc6875___Function_fn_wasm_bindgen_d1d36bc1c0d5b9c3___JsValue_____wasm_bindgen_d1d36bc1c0d5b9c3___sys__Undefined___js_sys_5c960a0bcccc6875___Function_fn_wasm_bindgen_d1d36bc1c0d5b9c3___JsValue_____wasm_bindgen_d1d36bc1c0d5b9c3___sys__Undefined_______true_(arg0, arg1, arg2, arg3) {
    wasm.wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___js_sys_5c960a0bcccc6875___Function_fn_wasm_bindgen_d1d36bc1c0d5b9c3___JsValue_____wasm_bindgen_d1d36bc1c0d5b9c3___sys__Undefined___js_sys_5c960a0bcccc6875___Function_fn_wasm_bindgen_d1d36bc1c0d5b9c3___JsValue_____wasm_bindgen_d1d36bc1c0d5b9c3___sys__Undefined_______true_(arg0, arg1, arg2, arg3);
}

function wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__true_(arg0, arg1, arg2, arg3) {
    const ret = wasm.wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__true_(arg0, arg1, arg2, arg3);
    return ret;
}

const LiveFitFinalization = (typeof FinalizationRegistry === 'undefined')
    ? { register: () => {}, unregister: () => {} }
    : new FinalizationRegistry(ptr => wasm.__wbg_livefit_free(ptr, 1));
const LiveTiltFinalization = (typeof FinalizationRegistry === 'undefined')
    ? { register: () => {}, unregister: () => {} }
    : new FinalizationRegistry(ptr => wasm.__wbg_livetilt_free(ptr, 1));
const SampleStoreFinalization = (typeof FinalizationRegistry === 'undefined')
    ? { register: () => {}, unregister: () => {} }
    : new FinalizationRegistry(ptr => wasm.__wbg_samplestore_free(ptr, 1));
const SerialCaptureFinalization = (typeof FinalizationRegistry === 'undefined')
    ? { register: () => {}, unregister: () => {} }
    : new FinalizationRegistry(ptr => wasm.__wbg_serialcapture_free(ptr, 1));
const TableReaderFinalization = (typeof FinalizationRegistry === 'undefined')
    ? { register: () => {}, unregister: () => {} }
    : new FinalizationRegistry(ptr => wasm.__wbg_tablereader_free(ptr, 1));

function addToExternrefTable0(obj) {
    const idx = wasm.__externref_table_alloc();
    wasm.__wbindgen_externrefs.set(idx, obj);
    return idx;
}

function _assertClass(instance, klass) {
    if (!(instance instanceof klass)) {
        throw new Error(`expected instance of ${klass.name}`);
    }
}

const CLOSURE_DTORS = (typeof FinalizationRegistry === 'undefined')
    ? { register: () => {}, unregister: () => {} }
    : new FinalizationRegistry(state => wasm.__wbindgen_destroy_closure(state.a, state.b));

function debugString(val) {
    switch (typeof val) {
        // primitive types
        case 'number':
        case 'boolean':
        case 'undefined':
        return `${val}`;
        case 'string':
        return JSON.stringify(val);
        case 'bigint':
        return `${val}n`;
        case 'symbol':
        return val.description !== undefined
            ? `Symbol(${val.description})`
            : 'Symbol';
        case 'function':
        return typeof val.name === 'string' && val.name !== ''
            ? `Function(${val.name})`
            : 'Function';
        case 'object': {
            if (val === null) {
                return 'null';
            }
            // objects
            if (Array.isArray(val)) {
                return '[' + Array.from(val, debugString).join(', ') + ']';
            }
            // errors
            if (val instanceof Error) {
                return `${val.name}: ${val.message}\n${val.stack}`;
            }

            const toStringOutput = toString.call(val);
            // Test for built-in
            const className = /\[object ([^\]]+)\]/.exec(toStringOutput)?.[1];

            // Failed to match the standard '[object ClassName]'
            if (className === undefined) {
                return toStringOutput;
            }
            if (className === 'Object') {
                // we're a user defined class or Object
                // JSON.stringify avoids problems with cycles, and is generally much
                // easier than looping through ownProperties of `val`.
                try {
                    return 'Object(' + JSON.stringify(val) + ')';
                } catch (_) {
                    return 'Object';
                }
            }
            // TODO we could test for more things here, like `Set`s and `Map`s.
            return className;
        }
        // Per MDN: 'This list of values is exhaustive.'
        // https://developer.mozilla.org/en-US/docs/Web/JavaScript/Reference/Operators/typeof#description
    }
}

function getArrayF64FromWasm0(ptr, len) {
    ptr = ptr >>> 0;
    return getFloat64ArrayMemory0().subarray(ptr / 8, ptr / 8 + len);
}

function getArrayU32FromWasm0(ptr, len) {
    ptr = ptr >>> 0;
    return getUint32ArrayMemory0().subarray(ptr / 4, ptr / 4 + len);
}

function getArrayU8FromWasm0(ptr, len) {
    ptr = ptr >>> 0;
    return getUint8ArrayMemory0().subarray(ptr / 1, ptr / 1 + len);
}

let cachedDataViewMemory0 = null;
function getDataViewMemory0() {
    if (cachedDataViewMemory0 === null || cachedDataViewMemory0.buffer.detached === true || (cachedDataViewMemory0.buffer.detached === undefined && cachedDataViewMemory0.buffer !== wasm.memory.buffer)) {
        cachedDataViewMemory0 = new DataView(wasm.memory.buffer);
    }
    return cachedDataViewMemory0;
}

let cachedFloat64ArrayMemory0 = null;
function getFloat64ArrayMemory0() {
    if (cachedFloat64ArrayMemory0 === null || cachedFloat64ArrayMemory0.byteLength === 0) {
        cachedFloat64ArrayMemory0 = new Float64Array(wasm.memory.buffer);
    }
    return cachedFloat64ArrayMemory0;
}

function getStringFromWasm0(ptr, len) {
    ptr = ptr >>> 0;
    return decodeText(getUint8ArrayMemory0().subarray(ptr, ptr + len));
}

let cachedUint32ArrayMemory0 = null;
function getUint32ArrayMemory0() {
    if (cachedUint32ArrayMemory0 === null || cachedUint32ArrayMemory0.byteLength === 0) {
        cachedUint32ArrayMemory0 = new Uint32Array(wasm.memory.buffer);
    }
    return cachedUint32ArrayMemory0;
}

let cachedUint8ArrayMemory0 = null;
function getUint8ArrayMemory0() {
    if (cachedUint8ArrayMemory0 === null || cachedUint8ArrayMemory0.byteLength === 0) {
        cachedUint8ArrayMemory0 = new Uint8Array(wasm.memory.buffer);
    }
    return cachedUint8ArrayMemory0;
}

function handleError(f, args) {
    try {
        return f.apply(this, args);
    } catch (e) {
        const idx = addToExternrefTable0(e);
        wasm.__wbindgen_exn_store(idx);
    }
}

function isLikeNone(x) {
    return x === undefined || x === null;
}

function makeClosure(arg0, arg1, f) {
    const state = { a: arg0, b: arg1, cnt: 1 };
    const real = (...args) => {

        // First up with a closure we increment the internal reference
        // count. This ensures that the Rust closure environment won't
        // be deallocated while we're invoking it.
        state.cnt++;
        try {
            return f(state.a, state.b, ...args);
        } finally {
            real._wbg_cb_unref();
        }
    };
    real._wbg_cb_unref = () => {
        if (--state.cnt === 0) {
            wasm.__wbindgen_destroy_closure(state.a, state.b);
            state.a = 0;
            CLOSURE_DTORS.unregister(state);
        }
    };
    CLOSURE_DTORS.register(real, state, state);
    return real;
}

function makeMutClosure(arg0, arg1, f) {
    const state = { a: arg0, b: arg1, cnt: 1 };
    const real = (...args) => {

        // First up with a closure we increment the internal reference
        // count. This ensures that the Rust closure environment won't
        // be deallocated while we're invoking it.
        state.cnt++;
        const a = state.a;
        state.a = 0;
        try {
            return f(a, state.b, ...args);
        } finally {
            state.a = a;
            real._wbg_cb_unref();
        }
    };
    real._wbg_cb_unref = () => {
        if (--state.cnt === 0) {
            wasm.__wbindgen_destroy_closure(state.a, state.b);
            state.a = 0;
            CLOSURE_DTORS.unregister(state);
        }
    };
    CLOSURE_DTORS.register(real, state, state);
    return real;
}

function passArray8ToWasm0(arg, malloc) {
    const ptr = malloc(arg.length * 1, 1) >>> 0;
    getUint8ArrayMemory0().set(arg, ptr / 1);
    WASM_VECTOR_LEN = arg.length;
    return ptr;
}

function passArrayF64ToWasm0(arg, malloc) {
    const ptr = malloc(arg.length * 8, 8) >>> 0;
    getFloat64ArrayMemory0().set(arg, ptr / 8);
    WASM_VECTOR_LEN = arg.length;
    return ptr;
}

function passStringToWasm0(arg, malloc, realloc) {
    if (realloc === undefined) {
        const buf = cachedTextEncoder.encode(arg);
        const ptr = malloc(buf.length, 1) >>> 0;
        getUint8ArrayMemory0().subarray(ptr, ptr + buf.length).set(buf);
        WASM_VECTOR_LEN = buf.length;
        return ptr;
    }

    let len = arg.length;
    let ptr = malloc(len, 1) >>> 0;

    const mem = getUint8ArrayMemory0();

    let offset = 0;

    for (; offset < len; offset++) {
        const code = arg.charCodeAt(offset);
        if (code > 0x7F) break;
        mem[ptr + offset] = code;
    }
    if (offset !== len) {
        if (offset !== 0) {
            arg = arg.slice(offset);
        }
        ptr = realloc(ptr, len, len = offset + arg.length * 3, 1) >>> 0;
        const view = getUint8ArrayMemory0().subarray(ptr + offset, ptr + len);
        const ret = cachedTextEncoder.encodeInto(arg, view);

        offset += ret.written;
        ptr = realloc(ptr, len, offset, 1) >>> 0;
    }

    WASM_VECTOR_LEN = offset;
    return ptr;
}

function takeFromExternrefTable0(idx) {
    const value = wasm.__wbindgen_externrefs.get(idx);
    wasm.__externref_table_dealloc(idx);
    return value;
}

let cachedTextDecoder = new TextDecoder('utf-8', { ignoreBOM: true });
cachedTextDecoder.decode();
const MAX_SAFARI_DECODE_BYTES = 2146435072;
let numBytesDecoded = 0;
function decodeText(bytes) {
    numBytesDecoded += bytes.length;
    if (numBytesDecoded >= MAX_SAFARI_DECODE_BYTES) {
        cachedTextDecoder = new TextDecoder('utf-8', { ignoreBOM: true });
        cachedTextDecoder.decode();
        numBytesDecoded = bytes.length;
    }
    return cachedTextDecoder.decode(bytes);
}

const cachedTextEncoder = new TextEncoder();

if (!('encodeInto' in cachedTextEncoder)) {
    cachedTextEncoder.encodeInto = function (arg, view) {
        const buf = cachedTextEncoder.encode(arg);
        view.set(buf);
        return {
            read: arg.length,
            written: buf.length
        };
    };
}

let WASM_VECTOR_LEN = 0;

let wasmModule, wasmInstance, wasm;
function __wbg_finalize_init(instance, module) {
    wasmInstance = instance;
    wasm = instance.exports;
    wasmModule = module;
    cachedDataViewMemory0 = null;
    cachedFloat64ArrayMemory0 = null;
    cachedUint32ArrayMemory0 = null;
    cachedUint8ArrayMemory0 = null;
    wasm.__wbindgen_start();
    return wasm;
}

async function __wbg_load(module, imports) {
    if (typeof Response === 'function' && module instanceof Response) {
        if (!module.ok) {
            throw new Error(`failed to fetch Wasm: ${module.status} ${module.statusText} fetching '${module.url}'`);
        }

        if (typeof WebAssembly.instantiateStreaming === 'function') {
            try {
                return await WebAssembly.instantiateStreaming(module, imports);
            } catch (e) {
                const validResponse = expectedResponseType(module.type);

                if (validResponse && module.headers.get('Content-Type') !== 'application/wasm') {
                    console.warn("`WebAssembly.instantiateStreaming` failed because your server does not serve Wasm with `application/wasm` MIME type. Falling back to `WebAssembly.instantiate` which is slower. Original error:\n", e);

                } else { throw e; }
            }
        }

        const bytes = await module.arrayBuffer();
        return await WebAssembly.instantiate(bytes, imports);
    } else {
        const instance = await WebAssembly.instantiate(module, imports);

        if (instance instanceof WebAssembly.Instance) {
            return { instance, module };
        } else {
            return instance;
        }
    }

    function expectedResponseType(type) {
        switch (type) {
            case 'basic': case 'cors': case 'default': return true;
        }
        return false;
    }
}

function initSync(module) {
    if (wasm !== undefined) return wasm;


    if (module !== undefined) {
        if (Object.getPrototypeOf(module) === Object.prototype) {
            ({module} = module)
        } else {
            console.warn('using deprecated parameters for `initSync()`; pass a single object instead')
        }
    }

    const imports = __wbg_get_imports();
    if (!(module instanceof WebAssembly.Module)) {
        module = new WebAssembly.Module(module);
    }
    const instance = new WebAssembly.Instance(module, imports);
    return __wbg_finalize_init(instance, module);
}

let __wbg_init_promise;
async function __wbg_init(module_or_path) {
    if (wasm !== undefined) return wasm;
    if (__wbg_init_promise === undefined) {
        __wbg_init_promise = __wbg_init_once(module_or_path);
        __wbg_init_promise.catch(() => { __wbg_init_promise = undefined; });
    }
    return __wbg_init_promise;
}

async function __wbg_init_once(module_or_path) {

    if (module_or_path !== undefined) {
        if (Object.getPrototypeOf(module_or_path) === Object.prototype) {
            ({module_or_path} = module_or_path)
        } else {
            console.warn('using deprecated parameters for the initialization function; pass a single object instead')
        }
    }

    if (module_or_path === undefined) {
        module_or_path = new URL('fluxcal_bg.wasm', import.meta.url);
    }
    const imports = __wbg_get_imports();

    if (typeof module_or_path === 'string' || (typeof Request === 'function' && module_or_path instanceof Request) || (typeof URL === 'function' && module_or_path instanceof URL)) {
        module_or_path = fetch(module_or_path);
    }

    const { instance, module } = await __wbg_load(await module_or_path, imports);

    return __wbg_finalize_init(instance, module);
}

export { initSync, __wbg_init as default };
