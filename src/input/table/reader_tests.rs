//! Tests of the table reader's fast paths and its two-half read: each equals the general path,
//! or one reader given every byte in order.
use super::*;

#[test]
fn the_fast_number_path_gives_the_bits_str_parse_gives() {
    use crate::input::columns::{parse_number, parse_plain_decimal};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    let mut rng = ChaCha8Rng::seed_from_u64(0x9e37_79b9_7f4a_7c15);
    let mut fast = 0usize;
    for i in 0..300_000 {
        // Logger-like numbers, and digit strings of every length with the point anywhere.
        let text = if i % 2 == 0 {
            let v: f64 = rng.random_range(-70_000.0..70_000.0);
            format!("{v:.*}", rng.random_range(0..8))
        } else {
            let n = rng.random_range(1..24);
            let mut s: String = (0..n)
                .map(|_| char::from(b'0' + rng.random_range(0..10u8)))
                .collect();
            if rng.random_bool(0.8) {
                s.insert(rng.random_range(0..=n), '.');
            }
            match rng.random_range(0..3) {
                0 => format!("-{s}"),
                1 => format!("+{s}"),
                _ => s,
            }
        };
        let want = text.parse::<f64>().ok();
        if let Some(v) = parse_plain_decimal(text.as_bytes(), false) {
            fast += 1;
            assert_eq!(Some(v.to_bits()), want.map(f64::to_bits), "{text}");
        }
        assert_eq!(
            parse_number(&text, false).map(f64::to_bits),
            want.map(f64::to_bits),
            "{text}"
        );
        let comma = text.replace('.', ",");
        assert_eq!(
            parse_number(&comma, true).map(f64::to_bits),
            want.map(f64::to_bits),
            "{comma}"
        );
    }
    assert!(fast > 200_000, "the fast path took only {fast}");
    for (text, bits) in [("-0", (-0.0f64).to_bits()), ("-0.000", (-0.0f64).to_bits())] {
        assert_eq!(
            parse_plain_decimal(text.as_bytes(), false).map(f64::to_bits),
            Some(bits)
        );
    }
    for not_plain in [
        "",
        "-",
        ".",
        "+.",
        "1e3",
        " 1",
        "1 ",
        "1.2.3",
        "1,5",
        "\u{2212}1",
        "inf",
        "0x10",
        "12\u{ca}3",
        "1.2\u{e9}",
        "123456789\u{cf}9",
        "1234567:",
        "12345678/",
    ] {
        assert_eq!(
            parse_plain_decimal(not_plain.as_bytes(), false),
            None,
            "{not_plain}"
        );
    }
}

/// The fused fast path of plain rows gives exactly what the general path gives: the same
/// samples (to the bit), lines and rejected lines with their reasons, over lines that are
/// plain, nearly plain and not plain at all, in comma, semicolon (decimal comma) and tab
/// files, with the x, y, z columns in any place among text columns.
#[test]
fn the_plain_row_fast_path_equals_the_general_path() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(12);
    let numbers = [
        "-21080.5",
        "21080",
        "+5",
        "0.25",
        ".5",
        "5.",
        "-0",
        "12345678901234567890",
        "1e3",
        "1E-2",
        " 7",
        "7 ",
        "nan",
        "inf",
        "-",
        ".",
        "",
        "1.2.3",
        "12a",
        "\u{2212}3.5",
        "\"4\"",
        "9007199254740993",
        "123456789012345678",
        "0.000000000000000000000001",
        "1e30",
        "48000.123456789",
        "-0.0000001",
        "9000000000000000",
        "-4000000000000.25",
        "1000000001",
    ];
    for (delimiter, decimal_comma) in [(",", false), (";", true), ("\t", false)] {
        for layout in 0..3 {
            // the header: x, y, z among text columns, at different places
            let header: Vec<&str> = match layout {
                0 => vec!["x", "y", "z"],
                1 => vec!["status", "bz", "note", "bx", "by"],
                _ => vec!["z [uT]", "y [uT]", "x [uT]", "flag"],
            };
            let mut text = header.join(delimiter) + "\n";
            for line in 0..400 {
                let mut fields: Vec<String> = header
                    .iter()
                    .map(|h| {
                        if h.len() > 2 && !h.contains('[') {
                            // a quoted text, one over two lines
                            ["ok", "", "a b", "\"q,\"", "3", "\"two\nlines\""]
                                [rng.random_range(0..6)]
                            .to_string()
                        } else if rng.random_range(0..4) == 0 {
                            numbers[rng.random_range(0..numbers.len())].to_string()
                        } else {
                            let v: f64 = rng.random_range(-60000.0..60000.0);
                            let digits = rng.random_range(0..7);
                            let s = format!("{v:.digits$}");
                            if decimal_comma {
                                s.replace('.', ",")
                            } else {
                                s
                            }
                        }
                    })
                    .collect();
                match line % 37 {
                    0 => fields.push(String::new()),
                    1 => fields.push("extra".into()),
                    2 => {
                        fields.pop();
                    }
                    _ => {}
                }
                // a row made a comment (its first field, which layout 1 does not read, starts
                // with '#'), a blank line, a line of blanks; two short lines that, read as one,
                // would make a row of layout 1
                match line % 29 {
                    4 => text.push_str(&format!("ok{d}1{d}\n{d}5{d}6\n", d = delimiter)),
                    5 => text.push('#'),
                    6 => text.push('\n'),
                    7 => text.push_str("  \t\n"),
                    _ => {}
                }
                text += &fields.join(delimiter);
                text += match line % 11 {
                    0 => "\r\n",
                    4 => "\r",
                    _ => "\n",
                };
            }
            for chunk_bytes in [997, 7, 1] {
                let read = |mut r: TableReader| {
                    for chunk in text.as_bytes().chunks(chunk_bytes) {
                        r.push(chunk);
                    }
                    (
                        r.plain_hits + r.plain_line_hits,
                        r.plain_line_hits,
                        r.finish(),
                    )
                };
                let (hits, line_hits, fast) = read(TableReader::new(TableOptions::default()));
                let (no_hits, _, general) =
                    read(TableReader::without_plain_rows(TableOptions::default()));
                // rows read straight from the chunks where the chunks hold whole lines
                assert!(
                    chunk_bytes < 100 || line_hits > 50,
                    "{delimiter:?} {layout} {chunk_bytes}: {line_hits} rows straight from the chunks"
                );
                let what = format!(
                    "delimiter {delimiter:?}, layout {layout}, chunks of {chunk_bytes} bytes"
                );
                // the fast path did read many rows (else this test would compare the general path
                // with itself), and the other reader none
                assert!(
                    hits > 50 && no_hits == 0,
                    "{what}: {hits} rows by the fast path"
                );
                match (fast, general) {
                    (Ok(f), Ok(g)) => {
                        let want = match delimiter {
                            "," => Delimiter::Comma,
                            ";" => Delimiter::Semicolon,
                            _ => Delimiter::Tab,
                        };
                        assert_eq!(f.delimiter, want, "{what}");
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&f.x_nt), bits(&g.x_nt), "{what}");
                        assert_eq!(bits(&f.y_nt), bits(&g.y_nt), "{what}");
                        assert_eq!(bits(&f.z_nt), bits(&g.z_nt), "{what}");
                        assert_eq!(f.lines, g.lines, "{what}");
                        assert_eq!(f.rejected_lines, g.rejected_lines, "{what}");
                        assert!(f.len() > 100, "{what}: only {} samples", f.len());
                    }
                    (f, g) => panic!("{what}: {:?} against {:?}", f.err(), g.err()),
                }
            }
        }
    }
}

#[test]
fn a_column_the_fits_do_not_read_is_checked_as_the_general_path_checks_it() {
    // After the lines the layout is decided on, a row whose unread column is not UTF-8 (Latin-1
    // "Köln") or holds a NUL byte: the same rejection, or the same refusal of the file, with
    // plain rows read straight from the chunk as without them, whole and in 1-byte chunks.
    let mut head = b"status,bx,by,bz\n".to_vec();
    for i in 0..12 {
        head.extend_from_slice(format!("ok,{i},2,3\n").as_bytes());
    }
    for (bad, what) in [
        (&b"K\xf6ln,1,2,3\nok,4,5,6\n"[..], "Latin-1"),
        (b"ok\x00,1,2,3\nok,4,5,6\n", "NUL"),
        (b"ok,4,5,6\n\xff,1,2,3\r\n", "0xFF after a plain row"),
        (b"ok \xc3\xa9t\xc3\xa9,1,2,3\n", "UTF-8 beyond ASCII"),
    ] {
        let mut bytes = head.clone();
        bytes.extend_from_slice(bad);
        for chunk_bytes in [bytes.len(), 1] {
            let read = |mut r: TableReader| {
                for chunk in bytes.chunks(chunk_bytes) {
                    r.push(chunk);
                }
                r.finish()
                    .map(|t| (t.x_nt, t.lines, t.rejected_lines))
                    .map_err(|e| e.to_string())
            };
            let fast = read(TableReader::new(TableOptions::default()));
            let general = read(TableReader::without_plain_rows(TableOptions::default()));
            assert_eq!(fast, general, "{what}, chunks of {chunk_bytes}");
            match what {
                "NUL" => assert!(fast.is_err(), "{what}: {fast:?}"),
                "UTF-8 beyond ASCII" => assert_eq!(fast.unwrap().0.len(), 13),
                _ => assert_eq!(fast.unwrap().2.len(), 1, "{what}"),
            }
        }
    }
}

#[test]
fn the_expected_size_reserves_the_samples_once_and_changes_nothing_read() {
    // 50 kB of comments and a header, then rows of uneven widths (as a sensor's, the same all
    // through the file), with a time column, in 64 KiB chunks
    let mut text = String::new();
    for i in 0..1000 {
        text.push_str(&format!(
            "# a comment line of the instrument's header, number {i:04}\n"
        ));
    }
    text.push_str("time,bx,by,bz\n");
    for i in 0..100_000_u64 {
        let (a, b) = ((i * 7919) % 100_003, (i * 104_729) % 99_991);
        text.push_str(&format!(
            "{},{a},{:.3},-{b}\n",
            1_000_000 + i,
            b as f64 / 7.0
        ));
    }
    let total = text.len() as u64;
    let read = |expected: Option<u64>| {
        let mut r = TableReader::new(TableOptions::default());
        if let Some(t) = expected {
            r.expect_bytes(t);
        }
        let mut capacities = Vec::new();
        for chunk in text.as_bytes().chunks(1 << 16) {
            r.push(chunk);
            capacities.push(r.sample_capacity());
        }
        (capacities, r.finish().unwrap())
    };
    let (capacities, hinted) = read(Some(total));
    let n = hinted.len();
    assert_eq!(n, 100_000);
    // room for every sample and time, reserved once (no growth after it), not 5 % more than
    // needed: the header is not counted in the bytes per sample
    let (cap, time_cap) = *capacities.last().unwrap();
    let first = capacities
        .iter()
        .position(|&c| c == (cap, time_cap))
        .unwrap();
    assert!(
        first < capacities.len() / 2,
        "reserved at chunk {first} of {}",
        capacities.len()
    );
    assert!(
        cap >= n && (cap as f64) < 1.05 * n as f64,
        "{cap} for {n} samples"
    );
    assert!(
        time_cap >= n && (time_cap as f64) < 1.05 * n as f64,
        "{time_cap}"
    );
    let (plain_caps, plain) = read(None);
    assert_eq!(hinted, plain);
    // without it the vectors double: the same table, more room (and more copies)
    assert!(plain_caps.last().unwrap().0 >= 131_072);
    // a size too small leaves the vectors to grow as without it; one too large, a larger
    // room (given back at the end); the table is the same
    for wrong in [10, 3 * total] {
        assert_eq!(read(Some(wrong)).1, plain, "{wrong} bytes expected");
    }
    let (caps, _) = read(Some(3 * total));
    assert!(caps.last().unwrap().0 > 2 * n, "{:?}", caps.last());
    // the whole file in one push: nothing to reserve after it
    let mut r = TableReader::new(TableOptions::default());
    r.expect_bytes(total);
    r.push(text.as_bytes());
    assert_eq!(r.finish().unwrap(), plain);
}

#[test]
fn finish_vectors_gives_the_samples_as_finish_gives_the_columns() {
    // in uneven chunks, with a rejected line and a time column: the same table either way
    let text = "t,x,y,z\n1,1,2,3\n2,4,x,6\n3,7,8,9\n4,-1.5,2e3,0\n";
    let read = || {
        let mut r = TableReader::new(TableOptions::default());
        for chunk in text.as_bytes().chunks(5) {
            r.push(chunk);
        }
        r
    };
    let columns = read().finish().unwrap();
    let (table, vectors) = read().finish_vectors().unwrap();
    assert_eq!(vectors, columns.vectors());
    assert_eq!(vectors.len(), 3);
    assert!(table.is_empty() && table.x_nt.is_empty() && table.z_nt.is_empty());
    assert_eq!(table.lines, columns.lines);
    assert_eq!(table.time_s, columns.time_s);
    assert_eq!(table.rejected_lines, columns.rejected_lines);
    assert_eq!(table.columns, columns.columns);
    // the samples so far, as the page's live view reads them
    let mut r = TableReader::new(TableOptions::default());
    let rows: String = (0..500).map(|i| format!("{i},{},3\n", 2 * i)).collect();
    r.push(format!("x,y,z\n{rows}").as_bytes());
    let n = r.samples();
    assert!(n > 100, "{n} samples read so far");
    let k = (n - 2) as f64;
    assert_eq!(
        r.samples_nt_from(n - 2),
        &[
            nalgebra::Vector3::new(k, 2.0 * k, 3.0),
            nalgebra::Vector3::new(k + 1.0, 2.0 * k + 2.0, 3.0)
        ]
    );
    assert!(r.samples_nt_from(n + 9).is_empty());
    // refusals are the same
    let empty = || {
        let mut r = TableReader::new(TableOptions::default());
        r.push(b"x,y,z\n");
        r
    };
    assert_eq!(
        empty().finish().unwrap_err().to_string(),
        empty().finish_vectors().unwrap_err().to_string()
    );
}

/// [`halves::read_in_halves_cut`] over `bytes` cut at `split` (a line start), read in slices of
/// `slice` bytes: the reader and whether the parts were joined. Every byte also goes to an
/// [`halves::InOrder`], which must see the input whole and in order.
fn read_cut_at(bytes: &[u8], split: usize, slice: usize) -> (Result<Table, String>, bool) {
    let cut = halves::Cut {
        head_bytes: 40,
        min_bytes: 0,
    };
    let read = |from: u64, to: u64, take: &mut dyn FnMut(&[u8])| -> Result<(), ()> {
        for part in bytes[from as usize..to as usize].chunks(slice) {
            take(part);
        }
        Ok(())
    };
    let mut seen = Vec::new();
    let mut keep = |b: &[u8]| seen.extend_from_slice(b);
    let in_order = halves::InOrder {
        bytes: &mut keep,
        cost: 0.4,
    };
    let (reader, joined) = halves::read_in_halves_cut(
        TableOptions::default(),
        bytes.len() as u64,
        cut,
        read,
        |_| Ok(Some(split as u64)),
        Some(in_order),
    )
    .unwrap();
    assert!(seen == bytes, "split at {split}, slices of {slice}");
    (reader.finish().map_err(|e| e.to_string()), joined)
}

#[test]
fn a_file_read_in_two_halves_on_two_threads_gives_the_table_one_reader_gives() {
    // Plain rows and rejected ones in both parts, a time column, CRLF, and no line end at the
    // end; then the cases the join refuses (the second part read again): a time that goes
    // back at the seam, a quoted record across it, a NUL byte after it.
    let mut timed = String::from("time,bx,by,bz,temp\r\n");
    for i in 0..60 {
        let row = match i {
            14 => format!("{},1,2,3,20", 1000 + i - 5),
            30 => "12,x,3,4,20".to_string(),
            51 => "bad line".to_string(),
            _ => format!("{},{},{},{}.5,{}", 1000 + i, i, 2 * i, -i, 20 + i % 3),
        };
        timed.push_str(&row);
        timed.push_str("\r\n");
    }
    timed.push_str("2000,1,1,1,21");
    let rows = |from: usize, to: usize, t: bool| -> String {
        (from..to)
            .map(|i| match t {
                true => format!("{i},{i},1,2\n"),
                false => format!("{i},1,2\n"),
            })
            .collect()
    };
    let quoted = format!(
        "bx,by,bz\n{}\"10\",\"11\n\",12\n{}",
        rows(0, 14, false),
        rows(20, 30, false)
    );
    let nul = format!(
        "bx,by,bz\n{}16\u{0},17,18\n{}",
        rows(0, 14, false),
        rows(20, 30, false)
    );
    let back_at_seam = format!("t,bx,by,bz\n{}{}", rows(0, 20, true), rows(15, 30, true));
    // A quoted line inside the file that starts with a byte-order mark (files put one after
    // another): rejected, as its mark is a character of its first field, on either side of a
    // seam (csv_core strips one from the first input a reader of its own reads).
    let bom_inside = format!(
        "bx,by,bz\n\"1\",2,3\n{}\u{feff}\"4\",5,6\n{}",
        rows(0, 30, false),
        rows(40, 45, false)
    );
    let t = parse_table(&bom_inside, &TableOptions::default()).unwrap();
    assert_eq!(t.rejected_lines.len(), 1, "{:?}", t.rejected_lines);
    assert_eq!(t.rejected_lines[0].line, 33);
    let mut joins = [0usize; 5];
    for (case, text) in [&timed, &quoted, &nul, &back_at_seam, &bom_inside]
        .iter()
        .enumerate()
    {
        let bytes = text.as_bytes();
        let whole = parse_table_bytes(bytes, &TableOptions::default()).map_err(|e| e.to_string());
        let starts = (1..bytes.len()).filter(|&i| bytes[i - 1] == b'\n');
        for split in starts {
            for slice in [1, 7, bytes.len()] {
                let (halves, joined) = read_cut_at(bytes, split, slice);
                joins[case] += usize::from(joined);
                let at = format!("case {case}, split at byte {split}, slices of {slice}");
                match (&whole, &halves) {
                    (Ok(a), Ok(b)) => {
                        assert_eq!(
                            (&a.x_nt, &a.y_nt, &a.z_nt),
                            (&b.x_nt, &b.y_nt, &b.z_nt),
                            "{at}"
                        );
                        assert_eq!(a.lines, b.lines, "{at}");
                        assert_eq!(a.time_s, b.time_s, "{at}");
                        assert_eq!(a.temperature_c, b.temperature_c, "{at}");
                        assert_eq!(a.rejected_lines, b.rejected_lines, "{at}");
                    }
                    (Err(a), Err(b)) => assert_eq!(a, b, "{at}"),
                    (a, b) => panic!("{at}: {a:?} vs {b:?}"),
                }
            }
        }
    }
    let timed = parse_table(&timed, &TableOptions::default()).unwrap();
    assert_eq!(timed.rejected_lines.len(), 3);
    // The timed file is joined at every seam after its head (a time that goes back inside a
    // part has its reason renumbered); the quoted record refuses the seams before it and in
    // it, a time that goes back right at the seam refuses that seam; a file with an error is
    // never joined.
    assert!(joins[0] > 100, "{joins:?}");
    assert!(joins[1] > 0 && joins[3] > 0 && joins[4] > 0, "{joins:?}");
    assert_eq!(joins[2], 0);
}
