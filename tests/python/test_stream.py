"""The skeleton stream's reference client (python/hullcap/stream.py) on what the built hullcap sends:
``hullcap stream`` plays the performance session of make_sessions.py to a socket of this test, and
the decoded joints must be where the session's pose files put them; the client's command line gets
the same frames. Malformed datagrams are refused with StreamError.

Environment: as test_reader.py, plus HULLCAP_EXE (the built hullcap).
"""

import json
import os
import select
import struct
import subprocess
import sys
import unittest

sys.path.insert(0, os.environ["HULLCAP_PYTHON_DIR"])
import hullcap  # noqa: E402
from hullcap import stream  # noqa: E402

HULLCAP = os.environ["HULLCAP_EXE"]
PERF = os.path.join(os.environ["HULLCAP_TEST_DATA"], "performance")


def play(port, *extra):
    return subprocess.run([HULLCAP, "stream", PERF, "--fps", "0", "--stream-to", f"127.0.0.1:{port}", *extra],
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, check=True).stdout


class StreamClientTest(unittest.TestCase):
    def test_decodes_what_hullcap_stream_sends(self):
        with stream.StreamClient("127.0.0.1", 0) as client:
            out = play(client.address[1])
            messages = list(client.messages(timeout=1.0))
        self.assertIn("streamed", out)
        self.assertIsInstance(messages[0], stream.Skeleton, "the description comes before the first frame")
        skeleton = messages[0]
        frames = [m for m in messages if isinstance(m, stream.Frame)]
        session = hullcap.open_session(PERF)
        tracking = session.tracking()
        self.assertEqual([f.frame for f in frames], list(session.frames))
        self.assertEqual(len(skeleton.joints), 21)
        self.assertEqual(skeleton.fps, session.fps)
        # Every tracked joint's name is in the stream; clavicles and toes are added as in the exports.
        for name in tracking.joint_names:
            self.assertIn(name, skeleton.names)
        for name in ("LeftShoulder", "RightShoulder", "LeftToeBase", "RightToeBase"):
            self.assertIn(name, skeleton.names)
        self.assertEqual(client.lost, 0)
        self.assertEqual(client.rejected, 0)
        for f in frames:
            self.assertEqual(f.skeleton_id, skeleton.skeleton_id)
            self.assertAlmostEqual(f.timestamp_ns, (f.frame - session.first_frame) * 1e9 / session.fps, delta=2)
            pose = tracking.pose(f.frame)
            self.assertEqual(f.status, pose.status, f"frame {f.frame}")
            if not pose.has_pose:
                self.assertEqual(f.positions, [])
                continue
            by_name = f.positions_by_name(skeleton)
            for name, joint in pose.joints.items():
                for axis in range(3):
                    self.assertAlmostEqual(by_name[name][axis], joint.position[axis], delta=1e-4,
                                           msg=f"{name} at frame {f.frame}")
            for q in f.rotations:
                self.assertAlmostEqual(sum(c * c for c in q), 1.0, delta=1e-5)

    def test_command_line_prints_the_frames(self):
        cli = subprocess.Popen([sys.executable, "-m", "hullcap.stream", "--listen", "127.0.0.1:0", "--json",
                                "--timeout", "20", "--frames", str(hullcap.open_session(PERF).frame_count)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=os.environ["HULLCAP_PYTHON_DIR"])
        try:
            first = cli.stderr.readline()
            self.assertTrue(first.startswith("listening on 127.0.0.1:"), first)
            play(int(first.split()[2].rsplit(":", 1)[1]))
            out, err = cli.communicate(timeout=30)
        finally:
            if cli.poll() is None:
                cli.kill()
        self.assertEqual(cli.returncode, 0, err)
        lines = [json.loads(line) for line in out.splitlines()]
        self.assertEqual(lines[0]["type"], "skeleton")
        frames = [m for m in lines if m["type"] == "frame"]
        self.assertEqual([m["frame"] for m in frames], list(hullcap.open_session(PERF).frames))
        self.assertIn("Hips", frames[0]["joints"])
        self.assertIn("0 datagrams lost, 0 rejected", err)

    def test_malformed_datagrams_are_refused(self):
        with stream.StreamClient("127.0.0.1", 0) as client:
            play(client.address[1])
            datagrams = []
            while True:
                if not select.select([client.sock], [], [], 1.0)[0]:
                    break
                datagrams.append(client.sock.recv(65536))
        self.assertGreaterEqual(len(datagrams), 2)
        for good in datagrams[:2]:
            stream.decode(good)
            for n in range(len(good)):
                with self.assertRaises(stream.StreamError, msg=f"cut to {n} bytes"):
                    stream.decode(good[:n])
            with self.assertRaises(stream.StreamError):
                stream.decode(good + b"\0")
        with self.assertRaisesRegex(stream.StreamError, "version 7"):
            stream.decode(datagrams[1][:4] + struct.pack("<H", 7) + datagrams[1][6:])
        with self.assertRaisesRegex(stream.StreamError, "magic"):
            stream.decode(b"GARBAGE" * 10)


if __name__ == "__main__":
    unittest.main()
