#!/usr/bin/env python3
"""Compares two hullcap output trees file by file: a change that must not alter results leaves every
output byte-identical, except the fields that measure time (wall-clock durations, dates, the capture
clocks of a live recording) and the ones derived from them.

    python3 scripts/compare-outputs.py A B [--max-listed N]

Every file must exist in both trees. A file whose bytes are equal is identical; otherwise it is
compared by its format with the fields of the tables below masked:

  JSON        the values of IGNORED_FIELDS (by key path) are masked; the rest of the text must be
              equal byte for byte (so a reordering or a reformatting is a difference too), and the
              parsed values are compared to name the first differing key path
  CSV         the columns whose header names an IGNORED_FIELDS key; the first differing line and column
  text, HTML  IGNORED_TEXT patterns; the first differing line
  recordings  cameras/<camera>.raw and index.bin (docs/formats.md, "Recording"): every byte except the
              capture clocks and the checksums that cover them (IGNORED_RECORDING_BYTES); those
              checksums are verified on each side instead
  PNG         by pixels when the bytes differ (8-bit grey, grey+alpha, RGB, RGBA, not interlaced):
              an encoder may write the same image with other row filters or compression; in frame
              records the hash and size of a PNG output are masked, the PNG itself being compared
  the rest    by bytes, the first differing byte offset: JPG, PLY, OCC, OBJ, BVH, C3D, TRC, MOT,
              FBX, GLB, MP4. None of them embeds a time: the FBX writer puts the fixed creation time
              2000-01-01 00:00:00:000 in its header (and the footer derived from it), the MP4 writer
              leaves the container's creation time at zero.

Absolute paths: files name other files by absolute path (session.json's recording, keying.json's
session, the template path in tracking.json and the report). Text holding the run's folder is
compared with that folder replaced by "<root>", so A and B may be anywhere. The run's folder is the
tree itself, or for two subtrees with the same path inside their runs (run1/sessions/scan and
run2/sessions/scan) the folders where the two paths part (run1, run2); the tables' file patterns
then see the path inside the run (sessions/scan/...).

Prints a summary (files compared, identical, equal after masking, ignored, different with the first
difference of each, missing and extra files) and exits 0 when nothing differs, 1 when something
does, 2 on a usage error.
"""

import argparse
import concurrent.futures
import csv
import fnmatch
import io
import json
import os
import re
import struct
import sys

# --- What is ignored, and why ------------------------------------------------------------------------

# (key path, files, why). A key path is dotted key names, "[]" marking a list's elements; it matches
# a value whose path ends with it (name by name, fnmatch patterns allowed). Files are fnmatch patterns
# of the path relative to the tree. The same names are the timing columns of CSV files.
_CAPTURE_STATS = ("*/stats.json", "*session.json")  # a recording's stats.json and its copy in session.json (capture.stats)
IGNORED_FIELDS = [
    ("seconds", ("*",), "wall-clock duration of a stage (tracking.json) or of a recording (stats.json, session.json)"),
    ("carve_ms", ("*",), "wall-clock time of carving a frame (carve.json, the carve frame records)"),
    ("surface_ms", ("*",), "wall-clock time of a frame's hull surface (carve.json, frame records)"),
    ("mesh_ms", ("*",), "wall-clock time of a frame's hull mesh (carve.json, frame records)"),
    ("created", ("*",), "the date and time a recording or a template was made (recording.json, template provenance)"),
    ("fingerprint", ("*/frame_records/*.json",),
     "a hash of the stage's options and of its input files' paths, sizes and modification times "
     "(docs/formats.md, 'Frame records'): the times change with every run; the outputs' hashes beside it are compared"),
    # Capture statistics of a recording through the simulated cameras: they run free until the
    # recorder stops, so the frames they delivered, the rate and the spreads measured from their
    # clocks depend on timing. The framesets written and every image are compared.
    ("megabytes_per_s", _CAPTURE_STATS, "recording throughput (wall clock)"),
    ("framesets.complete", _CAPTURE_STATS, "framesets completed before the recorder stopped (it writes the first N)"),
    ("framesets.max_spread_ms", _CAPTURE_STATS, "largest spread of a frameset's capture timestamps"),
    ("cameras[].completed", _CAPTURE_STATS, "frames a camera delivered before the recorder stopped"),
    ("cameras[].fps", _CAPTURE_STATS, "frame rate measured from the capture timestamps"),
    ("cameras[].max_offset_ms", _CAPTURE_STATS, "largest offset of a frame from the frameset grid (capture clock)"),
    ("lost_cameras[].last_frame_s", _CAPTURE_STATS, "seconds into streaming of a lost camera's last frame"),
    ("lost_cameras[].detected_s", _CAPTURE_STATS, "seconds into streaming when a camera was found lost"),
]

# (name, files, regular expression, replacement, why): applied to both sides of a text file before
# comparing.
IGNORED_TEXT = [
    ("report acquisition table: completed, fps", "*/report/index.html",
     r"<tr><td>(cam[^<]*)</td><td>\d+</td><td>(\d+)</td><td>(\d+)</td><td>[0-9.]+</td></tr>",
     r"<tr><td>\1</td><td>[completed]</td><td>\2</td><td>\3</td><td>[fps]</td></tr>",
     "the per-camera acquisition table: frames delivered and frame rate of a live recording "
     "(cameras[].completed and cameras[].fps above); failed and underruns are compared"),
]

# (files, why): files compared by neither bytes nor fields.
IGNORED_FILES = [
    ("*/report/hulls.png",
     "the plot of hull volume and carving time per frame: both curves share one axis whose range follows "
     "the carving time, so no pixel is independent of timing (the volumes are compared in carve.json)"),
]

# Bytes masked in raw recordings (docs/formats.md, "Recording"): (start, end) within each unit.
RAW_RECORD_HEADER = 64
IGNORED_RECORDING_BYTES = {
    "raw record header": [((16, 24), "camera_timestamp_ns: the camera's capture clock"),
                          ((24, 32), "system_timestamp_ns: host arrival time"),
                          ((60, 64), "header_crc: covers the two clocks (verified on each side)")],
    "index entry": [((16, 24), "timestamp_ns: the frameset's capture time"),
                    ((24, 32), "spread_ns: spread of its frames' capture timestamps"),
                    ((-4, None), "crc: covers the two times (verified on each side)")],
}

PNG_LABEL = "PNG encoding (the images' pixels are compared; PNG outputs' hash and size in frame records)"
# "hash", "path" of a .png, "size" of one output of a frame record (docs/formats.md, "Frame records").
PNG_OUTPUT = re.compile(r'("hash":\s*)"[0-9a-f]*"(,\s*"path":\s*"[^"]*\.png",\s*"size":\s*)\d+')

TEXT_SUFFIXES = (".html", ".htm", ".txt", ".log", ".md", ".bvh", ".trc", ".mot", ".obj", ".toml", ".xml", ".yaml")
CHUNK = 8 << 20


# --- Helpers ----------------------------------------------------------------------------------------

def _crc32c_table():
    table = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = (c >> 1) ^ 0x82F63B78 if c & 1 else c >> 1
        table.append(c)
    return table


_CRC32C = _crc32c_table()


def crc32c(data):
    c = 0xFFFFFFFF
    for b in data:
        c = _CRC32C[(c ^ b) & 0xFF] ^ (c >> 8)
    return c ^ 0xFFFFFFFF


def matches(rel, patterns):
    return any(fnmatch.fnmatchcase(rel, p) or fnmatch.fnmatchcase("/" + rel, p) for p in patterns)


def split_key_path(path):
    """'capture.stats.cameras[].fps' -> ['capture', 'stats', 'cameras[]', 'fps']"""
    return [p for p in path.split(".") if p]


def _name_matches(name, pattern):
    # "[]" marks a list, not an fnmatch character set.
    return fnmatch.fnmatchcase(name, pattern.replace("[", "[[]"))


def ignored_field(path_parts, rules):
    """The rule (key path, why) masking the value at path_parts, or None."""
    for pattern, why in rules:
        want = split_key_path(pattern)
        if len(want) <= len(path_parts) and all(
                _name_matches(have, w) for have, w in zip(path_parts[-len(want):], want)):
            return pattern, why
    return None


def field_rules(rel):
    return [(key, why) for key, files, why in IGNORED_FIELDS if matches(rel, files)]


def short(value, limit=100):
    text = value if isinstance(value, str) else json.dumps(value)
    return text if len(text) <= limit else text[:limit] + "..."


def run_folders(a, b):
    """The two trees' run folders and the path within them: for .../demo1/sessions/scan and
    .../demo2/sessions/scan, (.../demo1, .../demo2, "sessions/scan"). Trees that are whole runs have
    an empty path within."""
    pa, pb = os.path.abspath(a).split(os.sep), os.path.abspath(b).split(os.sep)
    n = 0
    while n < min(len(pa), len(pb)) - 1 and pa[-1 - n] == pb[-1 - n]:
        n += 1
    within = "/".join(pa[len(pa) - n:])
    return os.sep.join(pa[:len(pa) - n]), os.sep.join(pb[:len(pb) - n]), within


class Roots:
    """Replaces each run's own folder in text by <root>."""

    def __init__(self, a, b, written_to=None):
        ra, rb, self.within = run_folders(a, b)
        qa, qb, _ = run_folders(os.path.realpath(a), os.path.realpath(b))
        self.a = sorted({ra, qa} | ({written_to[0]} if written_to else set()), key=len, reverse=True)
        self.b = sorted({rb, qb} | ({written_to[1]} if written_to else set()), key=len, reverse=True)

    def rule_path(self, rel):
        """The path the tables' file patterns are matched against."""
        return self.within + "/" + rel if self.within else rel

    @staticmethod
    def _sub(text, roots):
        for r in roots:
            text = text.replace(r, "<root>")
        return text

    def a_text(self, text):
        return self._sub(text, self.a)

    def b_text(self, text):
        return self._sub(text, self.b)


# --- Comparisons: each returns (equal, masked_fields, first difference or None) ----------------------

def same_bytes(pa, pb):
    if os.path.getsize(pa) != os.path.getsize(pb):
        return False
    with open(pa, "rb") as fa, open(pb, "rb") as fb:
        while True:
            a, b = fa.read(CHUNK), fb.read(CHUNK)
            if a != b:
                return False
            if not a:
                return True


def first_byte_difference(pa, pb):
    with open(pa, "rb") as fa, open(pb, "rb") as fb:
        offset = 0
        while True:
            a, b = fa.read(CHUNK), fb.read(CHUNK)
            if a != b:
                n = min(len(a), len(b))
                i = next((k for k in range(n) if a[k] != b[k]), n)
                if i == n:
                    return f"one file ends at byte {offset + n} (sizes {os.path.getsize(pa)} and {os.path.getsize(pb)})"
                return f"byte offset {offset + i}: 0x{a[i]:02x} vs 0x{b[i]:02x}"
            if not a:
                return None
            offset += len(a)


def compare_binary(pa, pb, rel, roots):
    return False, set(), first_byte_difference(pa, pb) or "differ"


def _json_walk(a, b, parts, rules, masked):
    """The first difference between parsed values a and b outside the masked fields, or None."""
    path = ".".join(parts) or "(top level)"
    if isinstance(a, dict) and isinstance(b, dict):
        for k in list(a) + [k for k in b if k not in a]:
            sub = parts + [k]
            rule = ignored_field(sub, rules)
            if rule:
                if a.get(k) != b.get(k):
                    masked.add(rule[0])
                if (k in a) != (k in b):
                    return f"key {'.'.join(sub)}: present in only one file"
                continue
            if k not in a or k not in b:
                return f"key {'.'.join(sub)}: only in {'B' if k not in a else 'A'}"
            d = _json_walk(a[k], b[k], sub, rules, masked)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if parts:
            item = parts[:-1] + [parts[-1] + "[]"]
        else:
            item = ["[]"]
        for i, (x, y) in enumerate(zip(a, b)):
            d = _json_walk(x, y, item, rules, masked)
            if d:
                return d.replace(f"key {'.'.join(item)}", f"key {'.'.join(parts)}[{i}]", 1)
        if len(a) != len(b):
            return f"key {path}: {len(a)} vs {len(b)} elements"
        return None
    both_nan = isinstance(a, float) and isinstance(b, float) and a != a and b != b
    if type(a) is not type(b) or (a != b and not both_nan):
        return f"key {path}: {short(a)} vs {short(b)}"
    return None


_JSON_SCALAR = r'("(?:[^"\\]|\\.)*"|-?\d+(?:\.\d+)?(?:[eE][+-]?\d+)?|true|false|null)'


def _mask_json_text(text, rules):
    names = sorted({split_key_path(k)[-1] for k, _ in rules})
    if not names:
        return text
    keys = "|".join(re.escape(n) for n in names)
    return re.sub(r'("(?:' + keys + r')"\s*:\s*)' + _JSON_SCALAR, r'\1"<masked>"', text)


def _first_line_difference(ta, tb):
    la, lb = ta.split("\n"), tb.split("\n")
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            col = next((k for k in range(min(len(x), len(y))) if x[k] != y[k]), min(len(x), len(y)))
            lo = max(0, col - 40)
            return f"line {i + 1}, column {col + 1}: {x[lo:lo + 100]!r} vs {y[lo:lo + 100]!r}"
    if len(la) != len(lb):
        return f"{len(la)} vs {len(lb)} lines"
    return None


ROOT_LABEL = "the run's folder in absolute paths"


def _read_text(pa, pb, roots, masked):
    """Both files as text, each run's folder replaced by <root> (noted in masked when it was there)."""
    with open(pa, "rb") as fa, open(pb, "rb") as fb:
        ta, tb = fa.read().decode("utf-8", "surrogateescape"), fb.read().decode("utf-8", "surrogateescape")
    sa, sb = roots.a_text(ta), roots.b_text(tb)
    if (sa != ta or sb != tb) and roots.a != roots.b:
        masked.add(ROOT_LABEL)
    return sa, sb


def compare_json(pa, pb, rel, roots):
    masked = set()
    ta, tb = _read_text(pa, pb, roots, masked)
    if fnmatch.fnmatchcase(rel, "*frame_records/*.json"):
        ma, mb = PNG_OUTPUT.sub(r'\1"<png>"\2"<png>"', ta), PNG_OUTPUT.sub(r'\1"<png>"\2"<png>"', tb)
        if (ma, mb) != (ta, tb) and ta != tb and ma == mb:
            masked.add(PNG_LABEL)
        ta, tb = ma, mb
    rules = field_rules(rel)
    try:
        ja, jb = json.loads(ta), json.loads(tb)
    except ValueError as e:
        return compare_text_strings(ta, tb, rel, masked, f"not JSON ({e}); ")
    d = _json_walk(ja, jb, [], rules, masked)
    if d:
        return False, masked, d
    # Equal values: the text must be equal too, apart from the masked values.
    d = _first_line_difference(_mask_json_text(ta, rules), _mask_json_text(tb, rules))
    if d:
        return False, masked, "same values, different text: " + d
    return True, masked, None


def compare_csv(pa, pb, rel, roots):
    masked = set()
    ta, tb = _read_text(pa, pb, roots, masked)
    rules = field_rules(rel)
    ra, rb = list(csv.reader(io.StringIO(ta))), list(csv.reader(io.StringIO(tb)))
    if not ra or not rb or ra[0] != rb[0]:
        return compare_text_strings(ta, tb, rel, masked, "header: " if ra and rb else "")
    header = ra[0]
    skip = {i for i, name in enumerate(header) if ignored_field([name], rules)}
    for line, (x, y) in enumerate(zip(ra, rb), start=1):
        if x == y:
            continue
        if len(x) != len(y):
            return False, masked, f"line {line}: {len(x)} vs {len(y)} cells"
        for i, (u, v) in enumerate(zip(x, y)):
            if u != v:
                if i in skip:
                    masked.add(header[i])
                else:
                    name = header[i] if i < len(header) else f"#{i + 1}"
                    return False, masked, f"line {line}, column {name}: {u!r} vs {v!r}"
    if len(ra) != len(rb):
        return False, masked, f"{len(ra)} vs {len(rb)} lines"
    if not skip:  # no timing column: the text itself must be equal (quoting, line ends)
        d = _first_line_difference(ta, tb)
        if d:
            return False, masked, d
    return True, masked, None


def compare_text_strings(ta, tb, rel, masked, prefix=""):
    for name, files, pattern, repl, _ in IGNORED_TEXT:
        if matches(rel, (files,)):
            found_a = [m.group(0) for m in re.finditer(pattern, ta)]
            found_b = [m.group(0) for m in re.finditer(pattern, tb)]
            if found_a != found_b:
                masked.add(name)
            ta, tb = re.sub(pattern, repl, ta), re.sub(pattern, repl, tb)
    d = _first_line_difference(ta, tb)
    if d:
        return False, masked, prefix + d
    return True, masked, None


def compare_text(pa, pb, rel, roots):
    masked = set()
    ta, tb = _read_text(pa, pb, roots, masked)
    return compare_text_strings(ta, tb, rel, masked)


def _masked_bytes(unit, spans):
    out = bytearray(unit)
    for (start, end), _ in spans:
        e = len(out) if end is None else end
        s = start if start >= 0 else len(out) + start
        out[s:e] = b"\0" * (e - s)
    return bytes(out)


def compare_raw(pa, pb, rel, roots):
    """cameras/<camera>.raw: a 4096-byte file header, then fixed-size records (64-byte header, data)."""
    spans = IGNORED_RECORDING_BYTES["raw record header"]
    with open(pa, "rb") as fa, open(pb, "rb") as fb:
        ha, hb = fa.read(4096), fb.read(4096)
        if ha != hb or len(ha) < 16 or ha[:8] != b"HCRAW01\0":
            return compare_binary(pa, pb, rel, roots)
        header_bytes, record_bytes = struct.unpack_from("<II", ha, 8)
        if header_bytes != 4096 or record_bytes < RAW_RECORD_HEADER:
            return compare_binary(pa, pb, rel, roots)
        if os.path.getsize(pa) != os.path.getsize(pb):
            return False, set(), (f"{(os.path.getsize(pa) - 4096) // record_bytes} vs "
                                  f"{(os.path.getsize(pb) - 4096) // record_bytes} records")
        masked, r = set(), 0
        while True:
            a, b = fa.read(record_bytes), fb.read(record_bytes)
            if not a and not b:
                return True, masked, None
            offset = 4096 + r * record_bytes
            if len(a) < RAW_RECORD_HEADER or len(b) < RAW_RECORD_HEADER:
                return (a == b), masked, None if a == b else f"record {r}: cut short"
            if memoryview(a)[RAW_RECORD_HEADER:] != memoryview(b)[RAW_RECORD_HEADER:]:
                i = next(k for k in range(RAW_RECORD_HEADER, len(a)) if a[k] != b[k])
                return False, masked, f"record {r} (seq {struct.unpack_from('<q', a, 8)[0]}): sensor data, byte offset {offset + i}"
            ma, mb = _masked_bytes(a[:RAW_RECORD_HEADER], spans), _masked_bytes(b[:RAW_RECORD_HEADER], spans)
            if ma != mb:
                i = next(k for k in range(RAW_RECORD_HEADER) if ma[k] != mb[k])
                return False, masked, f"record {r}: record header, byte offset {offset + i}"
            for side, rec in (("A", a), ("B", b)):
                if crc32c(rec[:60]) != struct.unpack_from("<I", rec, 60)[0]:
                    return False, masked, f"record {r}: header_crc of {side} does not match its header"
            if a[:RAW_RECORD_HEADER] != b[:RAW_RECORD_HEADER]:
                masked.add("camera_timestamp_ns/system_timestamp_ns")
            r += 1


def compare_index(pa, pb, rel, roots):
    """index.bin: a 64-byte header, then one entry per frameset."""
    spans = IGNORED_RECORDING_BYTES["index entry"]
    with open(pa, "rb") as fa, open(pb, "rb") as fb:
        a, b = fa.read(), fb.read()
    if a[:64] != b[:64] or a[:8] != b"HCIDX01\0":
        return compare_binary(pa, pb, rel, roots)
    entry = struct.unpack_from("<I", a, 12)[0]
    if len(a) != len(b):
        return False, set(), f"{(len(a) - 64) // entry} vs {(len(b) - 64) // entry} framesets"
    masked = set()
    for n, off in enumerate(range(64, len(a), entry)):
        ea, eb = a[off:off + entry], b[off:off + entry]
        ma, mb = _masked_bytes(ea, spans), _masked_bytes(eb, spans)
        if ma != mb:
            i = next(k for k in range(len(ma)) if ma[k] != mb[k])
            return False, masked, f"entry {n}: byte offset {off + i}"
        for side, e in (("A", ea), ("B", eb)):
            if len(e) == entry and crc32c(e[:-4]) != struct.unpack_from("<I", e, len(e) - 4)[0]:
                return False, masked, f"entry {n}: crc of {side} does not match the entry"
        if ea != eb:
            masked.add("timestamp_ns/spread_ns")
    return True, masked, None


_PNG_CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}  # colour type -> samples per pixel


def _png_rows(path):
    """(width, height, channels, the image's bytes row by row, unfiltered) of an 8-bit,
    non-interlaced PNG; raises ValueError for any other (the file is then compared by bytes)."""
    import zlib
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(b"\x89PNG\r\n\x1a\n"):
        raise ValueError("not a PNG")
    pos, header, idat = 8, None, []
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", data[pos + 8:pos + 21])
        elif kind == b"IDAT":
            idat.append(data[pos + 8:pos + 8 + length])
        elif kind == b"IEND":
            break
        pos += 12 + length
    if header is None or header[2] != 8 or header[3] not in _PNG_CHANNELS or header[6] != 0:
        raise ValueError("not an 8-bit non-interlaced PNG")
    width, height, bpp = header[0], header[1], _PNG_CHANNELS[header[3]]
    stride = width * bpp
    raw = zlib.decompress(b"".join(idat))
    if len(raw) != height * (stride + 1):
        raise ValueError("short image data")
    rows, prev = [], bytes(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)]
        if f == 0:
            cur = line
        elif f == 2:
            cur = bytes((a + b) & 255 for a, b in zip(line, prev))
        elif f in (1, 3, 4):
            out = bytearray(line)
            for i in range(stride):
                left = out[i - bpp] if i >= bpp else 0
                up = prev[i]
                if f == 1:
                    out[i] = (out[i] + left) & 255
                elif f == 3:
                    out[i] = (out[i] + ((left + up) >> 1)) & 255
                else:
                    c = prev[i - bpp] if i >= bpp else 0
                    p = left + up - c
                    pa, pb, pc = abs(p - left), abs(p - up), abs(p - c)
                    out[i] = (out[i] + (left if pa <= pb and pa <= pc else up if pb <= pc else c)) & 255
            cur = bytes(out)
        else:
            raise ValueError(f"row filter {f}")
        rows.append(cur)
        prev = cur
    return width, height, bpp, rows


def compare_png(pa, pb, rel, roots):
    try:
        wa, ha, ca, ra = _png_rows(pa)
        wb, hb, cb, rb = _png_rows(pb)
    except Exception:  # a PNG this does not decode (16-bit, palette, interlaced, damaged): by bytes
        return compare_binary(pa, pb, rel, roots)
    if (wa, ha, ca) != (wb, hb, cb):
        return False, set(), f"{wa}x{ha} with {ca} channels vs {wb}x{hb} with {cb}"
    for y, (x, z) in enumerate(zip(ra, rb)):
        if x != z:
            i = next(k for k in range(len(x)) if x[k] != z[k])
            return False, set(), f"pixels differ, the first at row {y}, column {i // ca}: {x[i]} vs {z[i]}"
    return True, {PNG_LABEL}, None


def comparator(rel):
    name = os.path.basename(rel)
    if rel.lower().endswith(".png"):
        return compare_png
    if rel.endswith(".json"):
        return compare_json
    if rel.endswith(".csv"):
        return compare_csv
    if rel.endswith(".raw") and os.path.basename(os.path.dirname(rel)) == "cameras":
        return compare_raw
    if name == "index.bin":
        return compare_index
    if rel.lower().endswith(TEXT_SUFFIXES):
        return compare_text
    return compare_binary


# --- The trees --------------------------------------------------------------------------------------

def list_files(root):
    out = set()
    for d, dirs, files in os.walk(root):
        dirs.sort()
        for f in files:
            out.add(os.path.relpath(os.path.join(d, f), root))
        for x in dirs:  # symbolic links to folders count as entries too
            p = os.path.join(d, x)
            if os.path.islink(p):
                out.add(os.path.relpath(p, root))
    return out


def compare_one(a, b, rel, roots):
    """(kind, masked fields, difference) with kind identical, masked, ignored or different."""
    pa, pb = os.path.join(a, rel), os.path.join(b, rel)
    rule_rel = roots.rule_path(rel)
    for files, why in IGNORED_FILES:
        if matches(rule_rel, (files,)):
            return "ignored", set(), None
    cmp = comparator(rule_rel)
    if cmp not in (compare_raw, compare_index) and same_bytes(pa, pb):
        return "identical", set(), None
    equal, masked, diff = cmp(pa, pb, rule_rel, roots)
    if equal and not masked and cmp not in (compare_raw, compare_index):
        # Bytes differ yet no masked field explains it: never call that equal.
        return "different", masked, first_byte_difference(pa, pb)
    if equal:
        return ("masked" if masked else "identical"), masked, None
    return "different", masked, diff


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("a", help="first output tree (e.g. the outputs of the program before a change)")
    parser.add_argument("b", help="second output tree")
    parser.add_argument("--max-listed", type=int, default=20, help="different files listed (default 20)")
    parser.add_argument("--written-to", nargs=2, metavar=("A_RUN", "B_RUN"),
                        help="the folders the two runs were written to, when the trees are copies made elsewhere "
                             "(their paths inside the files are replaced by <root> too)")
    parser.add_argument("--jobs", type=int, default=4, help="files compared at once (default 4)")
    args = parser.parse_args(argv)
    for d in (args.a, args.b):
        if not os.path.isdir(d):
            print(f"{d} is not a folder", file=sys.stderr)
            return 2

    files_a, files_b = list_files(args.a), list_files(args.b)
    missing, extra = sorted(files_a - files_b), sorted(files_b - files_a)
    common = sorted(files_a & files_b)
    roots = Roots(args.a, args.b, [os.path.abspath(p) for p in args.written_to] if args.written_to else None)
    results = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        futures = {pool.submit(compare_one, args.a, args.b, rel, roots): rel for rel in common}
        for f in concurrent.futures.as_completed(futures):
            results[futures[f]] = f.result()

    counts = {"identical": 0, "masked": 0, "ignored": 0, "different": 0}
    masked_where = {}
    different, ignored = [], []
    for rel in common:
        kind, masked, diff = results[rel]
        counts[kind] += 1
        if kind == "ignored":
            ignored.append(rel)
        for m in masked:
            masked_where.setdefault(m, []).append(rel)
        if kind == "different":
            different.append((rel, diff))

    print(f"compared {args.a} (A) with {args.b} (B): {len(common)} files in both")
    print(f"  identical bytes:       {counts['identical']}")
    print(f"  equal after masking:   {counts['masked']}")
    print(f"  ignored (timing only): {counts['ignored']}" + (f" ({', '.join(ignored[:3])}{' ...' if len(ignored) > 3 else ''})" if ignored else ""))
    print(f"  different:             {counts['different']}")
    print(f"  only in A (missing in B): {len(missing)}")
    print(f"  only in B (extra):        {len(extra)}")
    if masked_where:
        print("masked fields that differed (field: files):")
        for m in sorted(masked_where):
            files = masked_where[m]
            print(f"  {m}: {len(files)} file(s), e.g. {files[0]}")
    for title, names in (("only in A", missing), ("only in B", extra)):
        for rel in names[:args.max_listed]:
            print(f"{title}: {rel}")
        if len(names) > args.max_listed:
            print(f"{title}: ... and {len(names) - args.max_listed} more")
    for rel, diff in different[:args.max_listed]:
        print(f"DIFFERENT {rel}: {diff}")
    if len(different) > args.max_listed:
        print(f"... and {len(different) - args.max_listed} more different files")
    ok = not (missing or extra or different)
    print("RESULT: " + ("the outputs match" if ok else "the outputs differ"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
