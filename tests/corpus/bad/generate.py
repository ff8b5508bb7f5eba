#!/usr/bin/env python3
"""Writes the bad-input corpus of tests/corpus/bad/ (run from the repo root:
python3 tests/corpus/bad/generate.py). The expected outcomes are in cases.tsv,
checked by tests/corpus.rs and described in docs/bad-inputs.md."""
import json, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
T1 = open(os.path.join(ROOT, "data/paper_table1.csv"), encoding="utf-8").read()
T2 = open(os.path.join(ROOT, "data/paper_table2.csv"), encoding="utf-8").read()
T1_LINES = T1.splitlines()


def w(name, data):
    mode = "wb" if isinstance(data, bytes) else "w"
    with open(os.path.join(HERE, name), mode, **({} if mode == "wb" else {"newline": "", "encoding": "utf-8"})) as f:
        f.write(data)


def replace_rows(lines, repl):
    """Replace data rows by sample number (first column)."""
    out = []
    for l in lines:
        n = l.split(",")[0]
        out.append(repl.get(n, l))
    return "\n".join(out) + "\n"


def level_turn(degrees, n, field=(20000.0, 26000.0, 35000.0)):
    h = math.hypot(field[0], field[1])
    rows = ["bx,by,bz"]
    for i in range(n):
        a = math.radians(degrees * i / n)
        rows.append(f"{h*math.cos(a):.3f},{h*math.sin(a):.3f},{field[2]:.3f}")
    return "\n".join(rows) + "\n"


w("empty.csv", "")
w("blank_lines.csv", "\n  \r\n\t\n")
w("header_only.csv", "bx,by,bz\n")
w("comments_only.csv", "# logger v2\n# no data yet\n")
w("binary_nul.bin", bytes(range(0, 256)) * 4)
w("binary_no_nul.bin", bytes(range(0x80, 0x100)) * 4)
w("utf8_bom.csv", "\ufeff" + T1)
w("utf16le_bom.csv", b"\xff\xfe" + T1.encode("utf-16-le"))
w("utf16le_no_bom.csv", T1.encode("utf-16-le"))
w("crlf.csv", T1.replace("\n", "\r\n"))
w("lone_cr.csv", T1.replace("\n", "\r"))
w("mixed_delimiters.csv", "sample,bx,by,bz\n1;2;3;4\n" + "\n".join(T1_LINES[4:]) + "\n")
# Rows that disagree with the header: two readings merged into one line, and a cut line.
w("merged_rows.csv", "\n".join(T1_LINES[:8]) + ",9,-21080,27249,35086\n" + "\n".join(T1_LINES[8:]) + "\n")
# A headerless capture that starts mid-line.
w("headerless_cut_first_line.csv", "5.118,-12045.207\n" + "\n".join(",".join(l.split(",")[1:]) for l in T1_LINES[4:]) + "\n")
w("too_few_columns.csv", "bx,by\n1,2\n3,4\n")
w("two_columns_no_header.csv", "1,2\n3,4\n")
w("nan_inf_1e308.csv", replace_rows(T1_LINES, {"3": "3,NaN,27249,35086", "7": "7,-21080,inf,35086", "11": "11,1e308,0,0"}))
w("all_non_finite.csv", "bx,by,bz\nnan,1,2\n1,inf,2\n1,2,-inf\n")
w("one_sample_repeated.csv", "bx,by,bz\n" + "-21080,27249,35086\n" * 20)
w("two_samples.csv", "\n".join(T1_LINES[:6]) + "\n")
w("one_plane.csv", "bx,by,bz\n" + "".join(f"{49000*math.cos(k/3):.1f},{49000*math.sin(k/3):.1f},0\n" for k in range(20)))
w("long_line_1mb.csv", "\n".join(T1_LINES[:4]) + "\n" + "21," + "x" * (1 << 20) + ",2,3\n" + "\n".join(T1_LINES[4:]) + "\n")
w("duplicate_header_names.csv", T1.replace("sample,bx,by,bz", "bx,bx,by,bz"))
w("tilt_half_turn.csv", level_turn(180, 18))
w("tilt_full_turn.csv", level_turn(360, 36))
w("markup_header.csv", "<img src=x onerror=alert(1)>,<b>by</b>,bz\n1,2,3\n")
w("mixed_units.csv", "Bx [uT],By [nT],Bz [uT]\n1,2,3\n")
w("semicolon_decimal_comma.csv", "sep=;\n" + "\n".join(l.replace(",", ";") for l in T1_LINES) + "\n")
w("invalid_utf8_byte.csv", T1.encode("utf-8").replace(b"\n5,", b"\n5,\xff", 1))
w("attitudes_as_tilt.csv", T1)


def iaga(reported="XYZF", rows=(), drop=None):
    """An IAGA-2002 file: the 12 header lines (70 characters), a comment, the column line."""
    head = [("Format", "IAGA-2002"), ("Source of Data", "Test Institute"), ("Station Name", "Testville"),
            ("IAGA Code", "ABC"), ("Geodetic Latitude", "61.160"), ("Geodetic Longitude", "314.560"),
            ("Elevation", "4"), ("Reported", reported), ("Sensor Orientation", "XYZF"),
            ("Digital Sampling", "1 second"), ("Data Interval Type", "1-second"), ("Data Type", "variation")]
    out = [f" {k:<23}{v:<45}|" for k, v in head if k != drop]
    out.append(f" # {'Table 1 of the paper as an observatory record':<66}|")
    out.append("DATE       TIME         DOY     " + "".join(f"ABC{c}      " for c in reported)[:-3] + "|")
    return "\n".join(out + list(rows)) + "\n"


def t1_iaga_rows():
    """Table 1's samples as IAGA-2002 data lines a second apart, F their magnitude."""
    rows = []
    for i, l in enumerate(T1_LINES[4:]):
        x, y, z = (float(v) for v in l.split(",")[1:])
        f = math.sqrt(x * x + y * y + z * z)
        rows.append(f"2024-03-01 00:00:{i:02d}.000 061    {x:>9.2f} {y:>9.2f} {z:>9.2f} {f:>9.2f}")
    return rows


rows = t1_iaga_rows()
w("iaga_table1_missing_z.min", iaga(rows=rows[:10] + [rows[10][:-20] + "  99999.00" + rows[10][-10:]] + rows[11:]))
w("iaga_cut_header.min", "\n".join(iaga().split("\n")[:9]) + "\n")
w("iaga_no_reported.min", iaga(rows=rows, drop="Reported"))
w("iaga_unknown_code.min", iaga("XYQF", rows=rows))

# Table 1 as a QMC5883L's raw counts (2 G range: 12 000 counts per gauss, 8.333 nT a count),
# under a bare header: whole numbers whose |B| (about 5 900) is an Earth's field in no unit.
counts = ["x,y,z"] + [
    ",".join(str(round(float(v) / (1e5 / 12000))) for v in l.split(",")[1:])
    for l in T1_LINES[T1_LINES.index("sample,bx,by,bz") + 1:]
    if l.strip()
]
w("counts_without_scale.csv", "\n".join(counts) + "\n")

doc = json.loads(open(os.path.join(HERE, "ortho_angles.json.in")).read())
w("doc_valid_bom.json", "\ufeff" + json.dumps(doc, indent=2))
future = dict(doc, format="fluxcal/3")
w("doc_future_format.json", json.dumps(future, indent=2))
w("doc_other_format.json", json.dumps(dict(doc, format="magcal/1"), indent=2))
w("doc_no_format.json", json.dumps({k: v for k, v in doc.items() if k != "format"}, indent=2))
w("doc_truncated.json", json.dumps(doc, indent=2)[:400])
w("doc_no_sections.json", json.dumps({"format": "fluxcal/1", "orthogonality": None, "tilt": None}))
bad = json.loads(json.dumps(doc)); bad["orthogonality"]["alpha_deg"] = "0.6"
w("doc_bad_field.json", json.dumps(bad, indent=2))
zero = json.loads(json.dumps(doc)); zero["orthogonality"]["model"] = "full"; zero["orthogonality"]["gains"] = [0, 1, 1]
w("doc_zero_gain.json", json.dumps(zero, indent=2))
w("doc_is_csv.json", T1)
