"""The skeleton stream, "hullcap-skeleton-stream/1" (docs/streaming.md): a reference client in pure
standard-library Python. ``hullcap stream`` (and the live mode) send UDP datagrams of two kinds: the
skeleton description (joint names, parents, rest placements; at start and about once a second) and
frames (every joint's world position and rotation). This module decodes both and listens for them.

    from hullcap.stream import StreamClient
    with StreamClient("127.0.0.1", 14747) as client:
        for message in client.messages(timeout=5):
            if isinstance(message, Frame) and client.skeleton:
                print(message.frame, message.positions_by_name(client.skeleton)["Head"])

From a shell: ``python3 -m hullcap.stream --listen 127.0.0.1:14747`` prints one line per frame.
This file imports nothing from the rest of the package, so it can be copied into another program.
"""

import argparse
import json
import math
import select
import socket
import struct
import sys
import time

PROTOCOL = "hullcap-skeleton-stream/1"
MAGIC = b"HCSK"
VERSION = 1
DESCRIPTION, FRAME = 1, 2
STATUS_NAMES = {0: "ok", 1: "poor", 2: "failed"}
DEFAULT_PORT = 14747

_HEADER = struct.Struct("<4sHHIIHH")   # magic, version, type, sequence, skeleton id, joint count, reserved
_FRAME = struct.Struct("<IqB3x")       # frame, timestamp ns, status, reserved
_JOINT_POSE = struct.Struct("<7f")     # position xyz, rotation wxyz
_JOINT_REST = struct.Struct("<8f")     # rest offset xyz, rest rotation wxyz, bone length


class StreamError(ValueError):
    """A datagram that is not a valid message of this protocol (the message says why)."""


class Joint:
    def __init__(self, name, parent, rest_offset, rest_rotation, bone_length):
        self.name, self.parent = name, parent
        self.rest_offset, self.rest_rotation, self.bone_length = rest_offset, rest_rotation, bone_length


class Skeleton:
    """The skeleton description: joints in order (parent before child), ids, nominal fps."""

    def __init__(self, skeleton_id, fps, joints, sequence=0):
        self.skeleton_id, self.fps, self.joints, self.sequence = skeleton_id, fps, joints, sequence

    @property
    def names(self):
        return [j.name for j in self.joints]

    def rest_positions(self):
        """World rest position of every joint (the offsets summed down the tree)."""
        out = []
        for j in self.joints:
            o = j.rest_offset
            if j.parent < 0:
                out.append(tuple(o))
            else:
                p = out[j.parent]
                out.append((p[0] + o[0], p[1] + o[1], p[2] + o[2]))
        return out


class Frame:
    """One frame: status "ok", "poor" or "failed" (a failed frame has no joints)."""

    def __init__(self, skeleton_id, frame, timestamp_ns, status, positions, rotations, sequence=0):
        self.skeleton_id, self.frame, self.timestamp_ns = skeleton_id, frame, timestamp_ns
        self.status, self.positions, self.rotations, self.sequence = status, positions, rotations, sequence

    def positions_by_name(self, skeleton):
        if skeleton.skeleton_id != self.skeleton_id or len(skeleton.joints) != len(self.positions):
            raise StreamError(f"frame {self.frame} belongs to skeleton {self.skeleton_id}, not {skeleton.skeleton_id}")
        return dict(zip(skeleton.names, self.positions))


def _finite(values, what):
    for v in values:
        if not math.isfinite(v):
            raise StreamError(f"the datagram holds a non-finite {what}")


def _unit(q, what):
    n = math.sqrt(sum(c * c for c in q))
    if abs(n - 1.0) >= 1e-3:
        raise StreamError(f"the rotation of {what} is not a unit quaternion (norm {n:.6g})")


def decode(data):
    """A datagram (bytes) as a Skeleton or a Frame; raises StreamError for anything else."""
    data = bytes(data)
    if len(data) < 4 or data[:4] != MAGIC:
        raise StreamError(f"the datagram does not start with the magic 'HCSK' of {PROTOCOL} ({len(data)} bytes)")
    if len(data) < _HEADER.size:
        raise StreamError(f"the datagram is truncated ({len(data)} bytes, a header takes {_HEADER.size})")
    _, version, kind, sequence, skeleton_id, count, _ = _HEADER.unpack_from(data, 0)
    if version != VERSION:
        raise StreamError(f"the datagram is protocol version {version}; this reader knows version {VERSION} only")
    pos = _HEADER.size
    if kind == FRAME:
        if len(data) < pos + _FRAME.size:
            raise StreamError(f"the frame datagram is truncated ({len(data)} bytes)")
        frame, timestamp, status = _FRAME.unpack_from(data, pos)
        pos += _FRAME.size
        if status not in STATUS_NAMES:
            raise StreamError(f"frame {frame} has the unknown status {status} (0 = ok, 1 = poor, 2 = failed)")
        if (status == 2) != (count == 0):
            raise StreamError(f"frame {frame} is {STATUS_NAMES[status]} with {count} joints (a failed frame carries none)")
        if len(data) != pos + count * _JOINT_POSE.size:
            raise StreamError(f"frame {frame}'s datagram is {len(data)} bytes; {count} joints take "
                              f"{pos + count * _JOINT_POSE.size}")
        positions, rotations = [], []
        for j in range(count):
            v = _JOINT_POSE.unpack_from(data, pos + j * _JOINT_POSE.size)
            _finite(v, "joint value")
            _unit(v[3:], f"joint {j}")
            positions.append(v[:3])
            rotations.append(v[3:])
        return Frame(skeleton_id, frame, timestamp, STATUS_NAMES[status], positions, rotations, sequence)
    if kind == DESCRIPTION:
        if count == 0:
            raise StreamError("the skeleton description has no joints")
        if len(data) < pos + 4:
            raise StreamError(f"the skeleton description datagram is truncated ({len(data)} bytes)")
        (fps,) = struct.unpack_from("<f", data, pos)
        _finite([fps], "fps")
        pos += 4
        joints = []
        for j in range(count):
            if len(data) < pos + 3:
                raise StreamError(f"the skeleton description datagram is truncated at joint {j}")
            parent, name_len = struct.unpack_from("<hB", data, pos)
            pos += 3
            if len(data) < pos + name_len + _JOINT_REST.size:
                raise StreamError(f"the skeleton description datagram is truncated at joint {j}")
            try:
                name = data[pos:pos + name_len].decode("utf-8")
            except UnicodeDecodeError:
                raise StreamError(f"joint {j}'s name is not UTF-8") from None
            pos += name_len
            v = _JOINT_REST.unpack_from(data, pos)
            pos += _JOINT_REST.size
            _finite(v, "rest value")
            if not name:
                raise StreamError(f"joint {j} has no name")
            if (j == 0 and parent != -1) or (j > 0 and not 0 <= parent < j):
                raise StreamError(f"joint {j} ({name}): the parent {parent} is not an earlier joint")
            _unit(v[3:7], name)
            if not v[7] > 0:
                raise StreamError(f"joint {j} ({name}): the bone length must be positive")
            joints.append(Joint(name, parent, v[0:3], v[3:7], v[7]))
        if pos != len(data):
            raise StreamError(f"the skeleton description datagram has {len(data) - pos} bytes after its last joint")
        return Skeleton(skeleton_id, fps, joints, sequence)
    raise StreamError(f"the datagram's message type {kind} is unknown (1 = skeleton description, 2 = frame)")


def parse_address(text):
    """'HOST:PORT' as (host, port)."""
    host, sep, port = text.rpartition(":")
    if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
        raise ValueError(f"'{text}' is not HOST:PORT (e.g. 127.0.0.1:{DEFAULT_PORT})")
    return host.strip("[]"), int(port)


class StreamClient:
    """Listens on a UDP address; keeps the latest skeleton description; counts what it drops."""

    def __init__(self, host="127.0.0.1", port=DEFAULT_PORT):
        family = socket.AF_INET6 if ":" in host else socket.AF_INET
        self.sock = socket.socket(family, socket.SOCK_DGRAM)
        # Room for a burst (valid or not) while the program is busy elsewhere; the system may grant less.
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        self.sock.bind((host, port))
        self.address = self.sock.getsockname()[:2]
        self.skeleton = None
        self.rejected = 0       # datagrams that were not valid messages
        self.last_error = ""
        self.lost = 0           # gaps in the sender's sequence numbers
        self._last_sequence = None

    def close(self):
        self.sock.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def receive(self, timeout=None):
        """The next valid message (Skeleton or Frame), or None when none arrives within timeout seconds."""
        deadline = None if timeout is None else time.monotonic() + timeout
        while True:
            wait = None if deadline is None else max(0.0, deadline - time.monotonic())
            ready, _, _ = select.select([self.sock], [], [], wait)
            if not ready:
                return None
            data = self.sock.recv(65536)
            try:
                message = decode(data)
            except StreamError as e:
                self.rejected += 1
                self.last_error = str(e)
                continue
            if self._last_sequence is not None and message.sequence > self._last_sequence + 1:
                self.lost += message.sequence - self._last_sequence - 1
            self._last_sequence = message.sequence
            if isinstance(message, Skeleton):
                self.skeleton = message
            return message

    def messages(self, timeout=None):
        """Messages until none arrives within timeout seconds."""
        while True:
            m = self.receive(timeout)
            if m is None:
                return
            yield m


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m hullcap.stream",
                                 description=f"Listen for a hullcap skeleton stream ({PROTOCOL}) and print its frames.")
    ap.add_argument("--listen", default=f"127.0.0.1:{DEFAULT_PORT}", help="HOST:PORT to listen on (port 0: any free one)")
    ap.add_argument("--frames", type=int, default=0, help="stop after this many frames (0 = never)")
    ap.add_argument("--timeout", type=float, default=0, help="stop when nothing arrives for this many seconds (0 = never)")
    ap.add_argument("--json", action="store_true", help="one JSON object per message instead of a line of text")
    args = ap.parse_args(argv)
    try:
        host, port = parse_address(args.listen)
    except ValueError as e:
        ap.error(str(e))
    with StreamClient(host, port) as client:
        print(f"listening on {client.address[0]}:{client.address[1]} for {PROTOCOL}", file=sys.stderr, flush=True)
        frames = 0
        try:
            for m in client.messages(timeout=args.timeout or None):
                if isinstance(m, Skeleton):
                    if args.json:
                        print(json.dumps({"type": "skeleton", "skeleton_id": m.skeleton_id, "fps": m.fps,
                                          "joints": [{"name": j.name, "parent": j.parent, "rest_offset": j.rest_offset,
                                                      "rest_rotation": j.rest_rotation, "bone_length": j.bone_length}
                                                     for j in m.joints]}), flush=True)
                    continue
                frames += 1
                sk = client.skeleton
                if args.json:
                    print(json.dumps({"type": "frame", "skeleton_id": m.skeleton_id, "frame": m.frame,
                                      "timestamp_ns": m.timestamp_ns, "status": m.status,
                                      "joints": dict(zip(sk.names, m.positions)) if sk and sk.skeleton_id == m.skeleton_id
                                      and len(m.positions) == len(sk.joints) else m.positions}), flush=True)
                else:
                    root = m.positions[0] if m.positions else None
                    where = f"root {root[0]:+.3f} {root[1]:+.3f} {root[2]:+.3f} m" if root else "no pose"
                    print(f"frame {m.frame} t={m.timestamp_ns / 1e9:.3f} s {m.status}: {len(m.positions)} joints, {where}"
                          + ("" if sk else " (waiting for the skeleton description)"), flush=True)
                if args.frames and frames >= args.frames:
                    break
        except KeyboardInterrupt:
            pass
        print(f"{frames} frames, {client.lost} datagrams lost, {client.rejected} rejected"
              + (f" (last: {client.last_error})" if client.rejected else ""), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
