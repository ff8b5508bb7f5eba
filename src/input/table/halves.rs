//! A file read in two halves on two threads, with the table one reader gives.

use super::reader::TableReader;
use super::TableOptions;

/// From this many bytes on, [`read_in_halves`] reads the input's two halves on two threads.
pub const PARALLEL_MIN_BYTES: u64 = 4 << 20;
/// How many bytes at a time [`read_in_halves`] reads first, on one thread, until the layout is
/// decided (from a header and ten rows) and the rest can be cut in two.
pub const HEAD_BYTES: u64 = 64 << 10;

/// What takes bytes, slice by slice.
type Take<'a> = &'a mut dyn FnMut(&[u8]);

/// Every byte of the input, once and in order, for something beside the reader (the CLI's
/// SHA-256 of the file for the certificate), given on the calling thread of
/// [`read_in_halves`]. As that thread also takes the first part's bytes for it, while the other
/// thread reads them into the table, its own part, the second, is made smaller.
pub struct InOrder<'a> {
    /// Takes the input's bytes, slice by slice, in order.
    pub bytes: &'a mut dyn FnMut(&[u8]),
    /// Its time per byte against the reader's (0 to 1; SHA-256 against the table reader: about
    /// 0.4): the second part is `(1 − cost) / 2` of the input after the head, so that the two
    /// threads end together.
    pub cost: f64,
}

/// Read an input of `total` bytes (a file's) in two halves on two threads, with the same
/// result as one reader given every byte in order: the head decides the layout ([`HEAD_BYTES`] at
/// a time until it does); the rest is cut at the line start `line_start_from` gives for its
/// middle; the head's reader goes on with the first part on another thread while a
/// [`fork`](TableReader::fork) reads the second on this one, and
/// [`join`](TableReader::join) puts them together. Where the join is refused, the second part
/// is read again after the first (as one reader would). `read(from, to, take)` gives bytes
/// `from..to` of the input to `take`, slice by slice; `line_start_from(at)` is the offset just
/// after the first `\n` at or after byte `at`, or `None` without one. Inputs under
/// [`PARALLEL_MIN_BYTES`], and wasm builds (one thread), are read in order. With `in_order`,
/// every byte up to `total` also goes to it, once and in order (the cut is then after the
/// middle: [`InOrder::cost`]).
///
/// # Errors
/// The first error of `read` or `line_start_from` (an input that cannot be read).
pub fn read_in_halves<E: Send>(
    options: TableOptions,
    total: u64,
    read: impl Fn(u64, u64, &mut dyn FnMut(&[u8])) -> Result<(), E> + Sync,
    line_start_from: impl Fn(u64) -> Result<Option<u64>, E>,
    in_order: Option<InOrder<'_>>,
) -> Result<TableReader, E> {
    let cut = Cut {
        head_bytes: HEAD_BYTES,
        min_bytes: PARALLEL_MIN_BYTES,
    };
    read_in_halves_cut(options, total, cut, read, line_start_from, in_order)
        .map(|(reader, _)| reader)
}

/// Where [`read_in_halves`] cuts (smaller in tests).
#[derive(Clone, Copy)]
pub(super) struct Cut {
    pub head_bytes: u64,
    pub min_bytes: u64,
}

/// [`read_in_halves`] with `cut`'s sizes; also whether the two parts were joined.
pub(super) fn read_in_halves_cut<E: Send>(
    options: TableOptions,
    total: u64,
    cut: Cut,
    read: impl Fn(u64, u64, &mut dyn FnMut(&[u8])) -> Result<(), E> + Sync,
    line_start_from: impl Fn(u64) -> Result<Option<u64>, E>,
    in_order: Option<InOrder<'_>>,
) -> Result<(TableReader, bool), E> {
    let (mut also, cost) = match in_order {
        Some(o) => (Some(o.bytes), o.cost.clamp(0.0, 1.0)),
        None => (None, 0.0),
    };
    // bytes `from..to` to `reader`, and to `also` when given
    let read_into = |reader: &mut TableReader, also: &mut Option<Take<'_>>, from: u64, to: u64| {
        read(from, to, &mut |bytes: &[u8]| {
            reader.push(bytes);
            if let Some(f) = also.as_mut() {
                f(bytes);
            }
        })
    };
    let mut first = TableReader::new(options);
    first.expect_bytes(total);
    // the head, and more until the layout is decided (or half the input is read)
    let mut head_end = 0;
    while head_end < total && (head_end == 0 || (first.layout.is_none() && head_end < total / 2)) {
        let to = total.min(head_end + cut.head_bytes);
        read_into(&mut first, &mut also, head_end, to)?;
        head_end = to;
    }
    let split = if cfg!(target_arch = "wasm32") || total < cut.min_bytes {
        None
    } else {
        // (the casts: a share of a file's size, which an f64 holds to the byte up to 8 PiB)
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            clippy::cast_precision_loss
        )]
        let at = head_end + ((total - head_end) as f64 * (1.0 + cost) / 2.0) as u64;
        line_start_from(at)?.filter(|&s| s > head_end && s < total)
    };
    let (Some(split), Some(mut second)) = (split, first.fork()) else {
        read_into(&mut first, &mut also, head_end, total)?;
        return Ok((first, false));
    };
    second.expect_bytes(total - split);
    // This thread reads the second part, the smaller one with `also`: first the first part's
    // bytes for `also` alone, while the other thread reads them into the table, then the
    // second part's for both. (The join copies the second part's samples: the smaller it is,
    // the fewer fresh pages that copy touches.)
    let (mine, theirs) = crate::parallel::on_two_threads(
        || -> Result<TableReader, E> {
            if let Some(f) = also.as_mut() {
                read(head_end, split, &mut **f)?;
            }
            read_into(&mut second, &mut also, split, total).map(|()| second)
        },
        || read_into(&mut first, &mut None, head_end, split).map(|()| first),
    );
    // (an error in the first part is the one a reader in order meets first)
    let mut first = theirs?;
    let joined = first.join(mine?).is_ok();
    if !joined {
        read_into(&mut first, &mut None, split, total)?;
    }
    Ok((first, joined))
}
