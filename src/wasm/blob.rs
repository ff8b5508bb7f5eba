//! `readTableFile`: the worker's wasm reads a `File` or `Blob` itself (web-sys), so a file's
//! bytes go from the browser into wasm memory with no pass through the page's JS: by a BYOB
//! reader of the file's stream into one buffer that is handed back and refilled, or, where the
//! browser has no BYOB reader for a Blob's stream, by `Blob.slice`s. Each slice is pushed into
//! the core's streaming table reader (as `TableReader.push`), the progress is reported through a
//! callback, and the samples end in a `SampleStore` (as `TableReader.finishStore`).
//! `hashFile` reads a file the same way into its SHA-256 alone: the certificate's record of the
//! input, made in another worker, on another core, while this one parses (SHA-256 is one
//! sequential pass, and in wasm it costs about as much as the parsing).

use js_sys::{Function, Object, Reflect, Uint8Array};
use serde::Deserialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use web_sys::{Blob, ReadableStreamByobReader};

use super::convert::{js_error, options, set, to_js};
use super::read::TableReaderJs;
use crate::calibration::certificate::InputHasher;

/// The slice a file is read in when the caller names none: 4 MiB, the size at which a
/// million-sample file's progress moves in steps of about 10 % and one slice's buffer costs
/// little memory.
pub const DEFAULT_SLICE_BYTES: u32 = 4 << 20;
/// How many bytes of the file's start come back as `head` (the page shows them when the
/// columns are not found).
pub const HEAD_BYTES: usize = 4096;

/// `readTableFile`'s limits (the page's, from engine.js).
#[derive(Debug, Default, Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct ReadLimits {
    /// Bytes per slice (default [`DEFAULT_SLICE_BYTES`]).
    slice_bytes: Option<u32>,
    /// Refuse a file with more samples than this (none by default).
    max_samples: Option<f64>,
    /// The refusal's words for `max_samples`.
    too_many_message: Option<String>,
    /// `"full"` or `"angles"`: each progress report carries the live estimate (as
    /// `LiveFit.estimate`) of what was read.
    live: Option<String>,
    /// The file's name in the certificate's record of the input (default the File's `name`,
    /// else "file").
    name: Option<String>,
    /// `false`: no SHA-256 here (`input` is then null; `hashFile` makes the record in another
    /// worker). Default true.
    hash: Option<bool>,
}

/// Read a `File` or `Blob` of table text in slices into the core's streaming table reader and
/// keep its samples in wasm memory. `onProgress(fraction, live)` is called before the first
/// slice (0) and after each one (the fraction of the bytes read; `live`, the live estimate when
/// `limits.live` asks for it, else null). Resolves to `TableReader.finishStore`'s object plus
/// `head` (the first 4096 bytes as text) and `input` (the certificate's `{ name, bytes,
/// sha256 }` of the bytes read).
///
/// # Errors
/// The parser's refusal with its `kind`; `too-many-samples` past `limits.maxSamples`;
/// `read-failed` when the browser cannot read the file (it changed or was removed).
#[wasm_bindgen(js_name = readTableFile, unchecked_return_type = "StoredTable & { head: string; input: InputRecord }")]
pub async fn read_table_file(
    file: Blob,
    #[wasm_bindgen(unchecked_param_type = "TableOptions | undefined")] table_options: JsValue,
    #[wasm_bindgen(unchecked_param_type = "ReadLimits | undefined")] limits: JsValue,
    #[wasm_bindgen(
        unchecked_param_type = "((fraction: number, live: LiveEstimate | null) => void) | null | undefined"
    )]
    on_progress: Option<Function>,
) -> Result<Object, JsValue> {
    let limits: ReadLimits = options(limits, "readTableFile limits")?;
    let name = limits.name.clone().unwrap_or_else(|| name_of(&file));
    let hash = limits.hash.unwrap_or(true);
    let mut feed = Feed {
        reader: TableReaderJs::new(table_options)?,
        limits,
        hash,
        size: file.size(),
        read: 0.0,
        chunk: Vec::new(),
        head: Vec::new(),
        on_progress,
    };
    feed.reader.expect_bytes(feed.size);
    feed.progress()?;
    let slice = feed
        .limits
        .slice_bytes
        .unwrap_or(DEFAULT_SLICE_BYTES)
        .max(1);
    read_blob(&file, slice, &mut feed).await?;
    let input = if hash {
        feed.reader.input(&name)?.into()
    } else {
        JsValue::NULL
    };
    let out = feed.reader.finish_store()?;
    // (a file whose layout was decided only at its end counts its samples here)
    let count = Reflect::get(&out, &"count".into())?.as_f64().unwrap_or(0.0);
    if let Err(e) = feed.check_count(count) {
        let store = Reflect::get(&out, &"store".into())?;
        if let Ok(free) = Reflect::get(&store, &"free".into())?.dyn_into::<Function>() {
            free.call0(&store)?;
        }
        return Err(e);
    }
    set(
        &out,
        "head",
        &String::from_utf8_lossy(&feed.head).as_ref().into(),
    )?;
    set(&out, "input", &input)?;
    Ok(out)
}

/// The certificate's record of a `File` or `Blob`: `{ name, bytes, sha256 }` of its bytes, read
/// as `readTableFile` reads them (`name`: default the File's name). `onProgress(fraction)`
/// after each slice.
///
/// # Errors
/// `read-failed` when the browser cannot read the file.
#[wasm_bindgen(js_name = hashFile, unchecked_return_type = "Promise<InputRecord>")]
pub async fn hash_file(
    file: Blob,
    name: Option<String>,
    #[wasm_bindgen(unchecked_param_type = "((fraction: number) => void) | null | undefined")]
    on_progress: Option<Function>,
) -> Result<JsValue, JsValue> {
    let name = name.unwrap_or_else(|| name_of(&file));
    let mut sink = HashSink {
        hasher: InputHasher::default(),
        chunk: Vec::new(),
        size: file.size(),
        read: 0.0,
        on_progress,
    };
    read_blob(&file, DEFAULT_SLICE_BYTES, &mut sink).await?;
    to_js(&sink.hasher.record(&name)).map(JsValue::from)
}

/// The share of a file's `size` bytes that `read` bytes are, for a progress report (1 for an
/// empty file; never past 1 for a file that grew while it was read).
fn fraction_read(read: f64, size: f64) -> f64 {
    if size > 0.0 {
        (read / size).min(1.0)
    } else {
        1.0
    }
}

fn name_of(file: &Blob) -> String {
    Reflect::get(file, &"name".into())
        .ok()
        .and_then(|n| n.as_string())
        .unwrap_or_else(|| "file".to_string())
}

/// Where a file's slices go, in order.
trait Sink {
    /// The next slice, a view of browser memory (to copy before the next read).
    fn push(&mut self, view: &Uint8Array) -> Result<(), JsValue>;
}

/// A view's bytes copied once into `chunk` (one buffer in wasm memory, reused).
fn copy_in<'a>(chunk: &'a mut Vec<u8>, view: &Uint8Array) -> &'a [u8] {
    let n = view.length() as usize;
    chunk.resize(n, 0);
    view.copy_to(&mut chunk[..n]);
    &chunk[..n]
}

/// The bytes of `file` in order into `sink`: by its stream's BYOB reader, or by its slices where
/// the browser has no BYOB reader for a Blob's stream.
async fn read_blob(file: &Blob, slice: u32, sink: &mut impl Sink) -> Result<(), JsValue> {
    // (a browser whose Blob has no stream(), or whose stream has no BYOB reader: the slices)
    let has_stream = Reflect::get(file, &"stream".into()).is_ok_and(|f| f.is_function());
    let byob = if has_stream {
        ReadableStreamByobReader::new(&file.stream())
    } else {
        Err(JsValue::NULL)
    };
    match byob {
        Ok(byob) => {
            let read = read_by_byob(&byob, file.size(), slice, sink).await;
            if read.is_err() {
                // (a refusal mid-file: the rest is not read; the cancel's own failure, on a
                // stream that failed, is nobody's business)
                let cancelled = JsFuture::from(byob.cancel());
                wasm_bindgen_futures::spawn_local(async move {
                    let _ = cancelled.await;
                });
            }
            read
        }
        Err(_) => read_by_slices(file, slice, sink).await,
    }
}

struct HashSink {
    hasher: InputHasher,
    chunk: Vec<u8>,
    size: f64,
    read: f64,
    on_progress: Option<Function>,
}

impl Sink for HashSink {
    fn push(&mut self, view: &Uint8Array) -> Result<(), JsValue> {
        self.hasher.update(copy_in(&mut self.chunk, view));
        self.read += f64::from(view.length());
        if let Some(f) = &self.on_progress {
            f.call1(&JsValue::NULL, &fraction_read(self.read, self.size).into())?;
        }
        Ok(())
    }
}

/// Where the slices go: the table reader, the head, the progress.
struct Feed {
    reader: TableReaderJs,
    limits: ReadLimits,
    /// The bytes go into the input's SHA-256 too.
    hash: bool,
    size: f64,
    read: f64,
    /// The slice's bytes in wasm memory (one buffer, reused).
    chunk: Vec<u8>,
    head: Vec<u8>,
    on_progress: Option<Function>,
}

impl Sink for Feed {
    /// One slice of the file, copied once into wasm memory.
    fn push(&mut self, view: &Uint8Array) -> Result<(), JsValue> {
        if view.length() == 0 {
            return Ok(());
        }
        let bytes = copy_in(&mut self.chunk, view);
        if self.head.len() < HEAD_BYTES {
            let take = (HEAD_BYTES - self.head.len()).min(bytes.len());
            self.head.extend_from_slice(&bytes[..take]);
        }
        self.reader.push_bytes(bytes, self.hash);
        self.read += f64::from(view.length());
        #[allow(clippy::cast_precision_loss)] // a count of samples, far below 2^53
        self.check_count(self.reader.samples() as f64)?;
        self.progress()
    }
}

impl Feed {
    /// `limits.maxSamples`' refusal, in its words.
    fn check_count(&self, samples: f64) -> Result<(), JsValue> {
        match self.limits.max_samples {
            Some(max) if samples > max => {
                let default = format!("the file has more than {max} samples");
                let words = self.limits.too_many_message.as_deref().unwrap_or(&default);
                Err(js_error(words, "too-many-samples", None))
            }
            _ => Ok(()),
        }
    }

    fn progress(&mut self) -> Result<(), JsValue> {
        let Some(f) = &self.on_progress else {
            return Ok(());
        };
        let live = match self.limits.live.as_deref() {
            None => JsValue::NULL,
            Some(kind) => self.reader.estimate(kind == "full")?,
        };
        f.call2(
            &JsValue::NULL,
            &fraction_read(self.read, self.size).into(),
            &live,
        )?;
        Ok(())
    }
}

fn read_failed(e: &JsValue) -> JsValue {
    let said = e
        .dyn_ref::<js_sys::Error>()
        .map(|e| String::from(e.message()))
        .or_else(|| e.as_string())
        .unwrap_or_default();
    js_error(
        &format!(
            "the browser could not read the file (was it changed, moved or removed while it was read?){}",
            if said.is_empty() { String::new() } else { format!(": {said}") }
        ),
        "read-failed",
        None,
    )
}

/// The file's stream by a BYOB reader into one buffer of `slice` bytes: filled (a read may give
/// less), pushed, handed back and refilled. Once the file's size is read, the read that ends the
/// stream gets a 1-byte view: Chromium keeps the view given to that read.
async fn read_by_byob(
    byob: &ReadableStreamByobReader,
    size: f64,
    slice: u32,
    feed: &mut impl Sink,
) -> Result<(), JsValue> {
    let mut buffer = Uint8Array::new_with_length(slice).buffer();
    let (mut filled, mut total, mut done) = (0u32, 0.0f64, false);
    while !done {
        let at_end = total >= size;
        let view = if at_end {
            Uint8Array::new_with_length(1)
        } else {
            Uint8Array::new_with_byte_offset_and_length(&buffer, filled, slice - filled)
        };
        let r = JsFuture::from(byob.read_with_array_buffer_view(&view))
            .await
            .map_err(|e| read_failed(&e))?;
        done = Reflect::get(&r, &"done".into())?.as_bool().unwrap_or(true);
        let value = Reflect::get(&r, &"value".into())?;
        let got = value.dyn_ref::<Uint8Array>();
        if at_end {
            // bytes past the size (a file that grew): as they come
            if let Some(v) = got {
                feed.push(v)?;
            }
            continue;
        }
        if let Some(v) = got {
            buffer = v.buffer(); // the same memory, moved back
            filled += v.length();
            total += f64::from(v.length());
        }
        if (done || filled == slice || total >= size) && filled > 0 {
            feed.push(&Uint8Array::new_with_byte_offset_and_length(
                &buffer, 0, filled,
            ))?;
            filled = 0;
        }
    }
    Ok(())
}

/// The file by `Blob.slice`s of `slice` bytes (a browser with no BYOB reader for a Blob).
async fn read_by_slices(file: &Blob, slice: u32, feed: &mut impl Sink) -> Result<(), JsValue> {
    let (mut pos, size) = (0.0f64, file.size());
    while pos < size {
        let end = (pos + f64::from(slice)).min(size);
        let part = file.slice_with_f64_and_f64(pos, end)?;
        let bytes = JsFuture::from(part.array_buffer())
            .await
            .map_err(|e| read_failed(&e))?;
        feed.push(&Uint8Array::new(&bytes))?;
        pos = end;
    }
    Ok(())
}
