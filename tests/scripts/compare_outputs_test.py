"""scripts/compare-outputs.py on tiny output trees made in a temporary folder: identical trees and
trees whose only differences are timing fields match; a changed value, a missing file, a reformatted
JSON file, changed sensor data of a recording do not, and the summary names the file and the field.

    python3 -m unittest -v compare_outputs_test      (from tests/scripts)
"""

import contextlib
import io
import json
import os
import shutil
import struct
import tempfile
import unittest

import script_module

compare_outputs = script_module.load("compare_outputs", "compare-outputs.py")


def write(path, data):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb" if isinstance(data, bytes) else "w") as f:
        f.write(data)


def raw_recording(timestamp_ns, pixel=7):
    """A camera file of docs/formats.md's recording format: the file header, then two records."""
    crc = compare_outputs.crc32c
    payload_bytes, record_bytes = 16, 4096
    head = struct.pack("<8sIIIIIII64s", b"HCRAW01\0", 4096, record_bytes, payload_bytes, 4, 4, 0x01080001, 0,
                       b"cam00")
    head += struct.pack("<I", crc(head))
    out = head + b"\0" * (4096 - len(head))
    for seq in range(2):
        payload = bytes([pixel + seq]) * payload_bytes
        rec = struct.pack("<IIqQQQIIIII", 0x52464348, 1, seq, timestamp_ns + seq, timestamp_ns + seq + 5, 100 + seq,
                          payload_bytes, 0x01080001, 4, 4, crc(payload))
        rec += struct.pack("<I", crc(rec))
        out += rec + payload + b"\0" * (record_bytes - len(rec) - payload_bytes)
    return out


def make_run(root, seconds=1.5, carve_ms=12.25, angle=0.031657, created="2026-01-01T10:00:00Z", clock=1000):
    """A miniature run: a session with a tracked pose, hull timings, a frame record, a CSV, a plot."""
    s = os.path.join(root, "sessions", "performance")
    write(os.path.join(s, "tracking", "000000.json"),
          json.dumps({"frame": 0, "joints": [{"name": "Hips", "angles_deg": [angle, 1.0, -0.5]}]}, indent=1))
    write(os.path.join(s, "tracking", "tracking.json"),
          json.dumps({"seconds": seconds, "session": s, "template_provenance": {"created": created},
                      "frames": [{"frame": 0, "status": "ok"}]}, indent=1))
    write(os.path.join(s, "hulls", "carve.json"),
          json.dumps({"frames": [{"frame": 0, "voxels": 4242, "carve_ms": carve_ms, "mesh_ms": carve_ms / 2}]}))
    write(os.path.join(s, "hulls", "frame_records", "000000.json"),
          json.dumps({"stage": "carve", "fingerprint": f"{int(clock):016x}",
                      "outputs": [{"path": "hulls/000000.occ", "size": 3, "hash": "00ff00ff00ff00ff"}]}))
    write(os.path.join(s, "export", "joint_angles.csv"), "frame,joint,angle1_deg\n0,Hips,%s\n" % angle)
    write(os.path.join(s, "hulls", "000000.occ"), b"\x01\x02\x03")
    write(os.path.join(root, "recordings", "performance", "cameras", "cam00.raw"), raw_recording(clock))
    write(os.path.join(s, "report", "hulls.png"), b"\x89PNG plot of carve times %f" % carve_ms)


def run(a, b):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        status = compare_outputs.main([a, b])
    return status, out.getvalue()


class CompareOutputsTest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="compare_outputs_test.")
        self.a, self.b = os.path.join(self.dir, "a"), os.path.join(self.dir, "b")

    def tearDown(self):
        shutil.rmtree(self.dir)

    def test_identical_trees_match(self):
        make_run(self.a)
        shutil.copytree(self.a, self.b)
        status, out = run(self.a, self.b)
        self.assertEqual(status, 0, out)
        self.assertIn("identical bytes:       7", out)  # and the ignored plot

    def test_timing_fields_and_paths_are_masked(self):
        # Another run of the same program: other wall times, dates, capture clocks and folder.
        make_run(self.a)
        make_run(self.b, seconds=9.75, carve_ms=80.5, created="2026-02-02T11:11:11Z", clock=987654321)
        status, out = run(self.a, self.b)
        self.assertEqual(status, 0, out)
        for field in ("seconds", "created", "carve_ms", "mesh_ms", "fingerprint",
                      "camera_timestamp_ns/system_timestamp_ns", "the run's folder in absolute paths"):
            self.assertIn(f"  {field}: ", out)
        self.assertIn("ignored (timing only): 1", out)

    def test_a_changed_value_fails_naming_file_and_key(self):
        make_run(self.a)
        make_run(self.b, angle=0.031658)
        status, out = run(self.a, self.b)
        self.assertEqual(status, 1, out)
        self.assertIn("DIFFERENT sessions/performance/tracking/000000.json: key joints[0].angles_deg[0]: "
                      "0.031657 vs 0.031658", out)
        self.assertIn("DIFFERENT sessions/performance/export/joint_angles.csv: line 2, column angle1_deg", out)

    def test_a_changed_value_beside_a_timing_field_fails(self):
        make_run(self.a)
        make_run(self.b)
        path = os.path.join(self.b, "sessions", "performance", "hulls", "carve.json")
        with open(path) as f:
            text = f.read()
        write(path, text.replace('"voxels": 4242', '"voxels": 4243'))
        status, out = run(self.a, self.b)
        self.assertEqual(status, 1, out)
        self.assertIn("hulls/carve.json: key frames[0].voxels: 4242 vs 4243", out)

    def test_a_missing_file_fails(self):
        make_run(self.a)
        make_run(self.b)
        os.remove(os.path.join(self.b, "sessions", "performance", "hulls", "000000.occ"))
        status, out = run(self.a, self.b)
        self.assertEqual(status, 1, out)
        self.assertIn("only in A: sessions/performance/hulls/000000.occ", out)

    def test_reformatted_json_fails(self):
        make_run(self.a)
        make_run(self.b)
        path = os.path.join(self.b, "sessions", "performance", "tracking", "000000.json")
        with open(path) as f:
            value = json.load(f)
        write(path, json.dumps(value))  # same values, other text
        status, out = run(self.a, self.b)
        self.assertEqual(status, 1, out)
        self.assertIn("tracking/000000.json: same values, different text", out)

    def test_changed_sensor_data_fails(self):
        make_run(self.a)
        make_run(self.b, clock=555)
        write(os.path.join(self.b, "recordings", "performance", "cameras", "cam00.raw"), raw_recording(555, pixel=8))
        status, out = run(self.a, self.b)
        self.assertEqual(status, 1, out)
        self.assertIn("cameras/cam00.raw: record 0 (seq 0): sensor data", out)

    def test_a_changed_binary_file_fails_with_its_offset(self):
        make_run(self.a)
        make_run(self.b)
        write(os.path.join(self.b, "sessions", "performance", "hulls", "000000.occ"), b"\x01\x02\x04")
        status, out = run(self.a, self.b)
        self.assertEqual(status, 1, out)
        self.assertIn("hulls/000000.occ: byte offset 2: 0x03 vs 0x04", out)


if __name__ == "__main__":
    unittest.main()
