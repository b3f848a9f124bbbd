"""The skeleton stream's reference client (python/hullcap/stream.py) on what the built hullcap sends:
``hullcap stream`` plays the performance session of make_sessions.py to a socket of this test, and
the decoded joints must be where the session's pose files put them; the client's command line gets
the same frames. Malformed datagrams are refused with StreamError.

Environment: as test_reader.py, plus HULLCAP_EXE (the built hullcap).
"""

import json
import os
import select
import socket
import struct
import subprocess
import sys
import time
import unittest

sys.path.insert(0, os.environ["HULLCAP_PYTHON_DIR"])
import hullcap  # noqa: E402
from hullcap import stream  # noqa: E402

import stream_datagrams  # noqa: E402  (beside this file)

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


class ReceivingThroughBadDatagramsTest(unittest.TestCase):
    """Datagrams that are not valid messages, sent over UDP to the client: each is dropped and
    counted, and the valid frame sent after it arrives (stream_datagrams.py has the list)."""

    def sender(self, port):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
        s.connect(("127.0.0.1", port))
        self.addCleanup(s.close)
        return s

    def test_the_client_drops_them_and_keeps_receiving(self):
        bad = stream_datagrams.malformed()
        with stream.StreamClient("127.0.0.1", 0) as client:
            out = self.sender(client.address[1])
            out.send(stream_datagrams.description(0))
            self.assertIsInstance(client.receive(timeout=5), stream.Skeleton)
            sequence = 1
            for number, (what, data) in enumerate(bad, start=1):
                out.send(data)
                out.send(data)
                out.send(stream_datagrams.frame(number, sequence))
                sequence += 1
                m = client.receive(timeout=5)
                self.assertIsInstance(m, stream.Frame, f"after {what}: {client.last_error}")
                self.assertEqual(m.frame, number, what)
                head = m.positions_by_name(client.skeleton)["Joint0"]
                for axis in range(3):
                    self.assertAlmostEqual(head[axis], stream_datagrams.frame_position(number, 0)[axis], places=5)
                self.assertTrue(client.last_error, what)
            self.assertEqual(client.rejected, 2 * len(bad))
            self.assertEqual(client.lost, 0)
            # A well-formed frame that does not fit the skeleton is a message, refused where it is used.
            out.send(stream_datagrams.mismatched_frame(500, sequence))
            m = client.receive(timeout=5)
            self.assertEqual(len(m.positions), stream_datagrams.JOINTS - 1)
            with self.assertRaises(stream.StreamError):
                m.positions_by_name(client.skeleton)
            self.assertIsNone(client.receive(timeout=0.05))

    def test_the_command_line_drops_them_and_prints_the_frames(self):
        bad = stream_datagrams.malformed()
        cli = subprocess.Popen([sys.executable, "-m", "hullcap.stream", "--listen", "127.0.0.1:0", "--json",
                                "--timeout", "20", "--frames", str(len(bad) + 1)],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               cwd=os.environ["HULLCAP_PYTHON_DIR"])
        try:
            first = cli.stderr.readline()
            out = self.sender(int(first.split()[2].rsplit(":", 1)[1]))
            out.send(stream_datagrams.description(0))
            for number, (_, data) in enumerate(bad, start=1):
                out.send(data)
                out.send(stream_datagrams.frame(number, number))
                time.sleep(0.01)  # the client reads as they come: its socket buffer does not fill
            out.send(stream_datagrams.mismatched_frame(len(bad) + 1, len(bad) + 1))
            stdout, err = cli.communicate(timeout=30)
        finally:
            if cli.poll() is None:
                cli.kill()
        self.assertEqual(cli.returncode, 0, err)
        lines = [json.loads(line) for line in stdout.splitlines()]
        frames = [m for m in lines if m["type"] == "frame"]
        self.assertEqual([m["frame"] for m in frames], list(range(1, len(bad) + 2)))
        self.assertEqual(sorted(frames[0]["joints"]), stream_datagrams.NAMES)
        self.assertIsInstance(frames[-1]["joints"], list)  # not matched to the skeleton's names
        self.assertIn(f"0 datagrams lost, {len(bad)} rejected", err)

    def test_the_client_listens_on_this_computer_by_default(self):
        self.assertEqual(stream.StreamClient.__init__.__defaults__[0], "127.0.0.1")
        self.assertEqual(stream.parse_address("127.0.0.1:0"), ("127.0.0.1", 0))


if __name__ == "__main__":
    unittest.main()
