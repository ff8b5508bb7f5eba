/* tslint:disable */
/* eslint-disable */
export const memory: WebAssembly.Memory;
export const applyCalibration: (a: any, b: number, c: number, d: number, e: number, f: number, g: number) => [number, number, number];
export const calibrate: (a: number, b: number, c: number, d: number, e: number, f: number, g: number, h: number, i: number, j: number, k: number, l: number, m: any) => [number, number, number];
export const calibrationCHeader: (a: any) => [number, number, number, number];
export const correctionMatrix: (a: any) => [number, number, number];
export const directions: (a: number, b: number, c: number, d: number, e: number, f: number) => [number, number, number];
export const fitOrthogonality: (a: number, b: number, c: number, d: number, e: number, f: number, g: any) => [number, number, number];
export const fitTilt: (a: number, b: number, c: number, d: number, e: number, f: number, g: any) => [number, number, number];
export const leaveOneOut: (a: number, b: number, c: number, d: number, e: number, f: number, g: any) => [number, number, number];
export const paperTables: () => [number, number, number];
export const parseCalibration: (a: number, b: number) => [number, number, number];
export const parseSerial: (a: number, b: number, c: number, d: number, e: any, f: number) => [number, number, number];
export const parseTable: (a: number, b: number, c: any) => [number, number, number];
export const serializeCalibration: (a: any) => [number, number, number, number];
export const simulate: (a: any) => [number, number, number];
export const start: () => void;
export const version: () => [number, number];
export const wasm_bindgen_d1d36bc1c0d5b9c3___convert__closures_____invoke___wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__wasm_bindgen_d1d36bc1c0d5b9c3___JsValue__true_: (a: number, b: number, c: any, d: any) => any;
export const __wbindgen_malloc: (a: number, b: number) => number;
export const __wbindgen_realloc: (a: number, b: number, c: number, d: number) => number;
export const __wbindgen_free: (a: number, b: number, c: number) => void;
export const __wbindgen_exn_store: (a: number) => void;
export const __externref_table_alloc: () => number;
export const __wbindgen_externrefs: WebAssembly.Table;
export const __wbindgen_destroy_closure: (a: number, b: number) => void;
export const __externref_table_dealloc: (a: number) => void;
export const __wbindgen_start: () => void;
