"""Skeleton stream datagrams for the receivers' tests (docs/streaming.md): valid ones, written here
byte by byte from the documented layout, and every kind a receiver must drop (truncated, oversized
up to the largest UDP datagram, another version or magic, garbage, counts the bytes cannot hold,
invalid values). Used by test_stream.py and by the Blender add-on's check (tests/stream/); plain
standard-library Python, as Blender's interpreter has it.
"""

import random
import struct

MAGIC = b"HCSK"
LARGEST_UDP_DATAGRAM = 65507  # 65535 less the IPv4 and UDP headers
SKELETON_ID = 7
JOINTS = 4
NAMES = [f"Joint{j}" for j in range(JOINTS)]


def header(kind, sequence, count, skeleton_id=SKELETON_ID, magic=MAGIC, version=1):
    return struct.pack("<4sHHIIHH", magic, version, kind, sequence, skeleton_id, count, 0)


def description(sequence=0):
    """4 joints in a chain up +Z, rest rotations identity, bones of 0.1 m."""
    b = header(1, sequence, JOINTS) + struct.pack("<f", 30.0)
    for j, name in enumerate(NAMES):
        n = name.encode()
        b += struct.pack("<hB", j - 1, len(n)) + n + struct.pack("<8f", 0, 0, 0.1 * j if j else 1.0, 1, 0, 0, 0, 0.1)
    return b


def frame_position(frame, joint):
    """Where frame `frame` puts a joint: the tests compare what arrives with this."""
    return (0.01 * frame, 0.0, 1.0 + 0.1 * joint)


def frame(number, sequence):
    b = header(2, sequence, JOINTS) + struct.pack("<IqB3x", number, number * 33_333_333, 0)
    for j in range(JOINTS):
        b += struct.pack("<7f", *frame_position(number, j), 1, 0, 0, 0)
    return b


def malformed():
    """[(what, bytes)]: none of them a valid message."""
    f, d = frame(99, 1000), description(1000)
    out = [("empty", b"")]
    for n in (1, 3, 4, 19, 20, 35, len(f) - 1):
        out.append((f"frame truncated to {n} bytes", f[:n]))
    out.append(("description truncated", d[:-5]))
    out.append(("frame padded to 65507 bytes", f + b"\xab" * (LARGEST_UDP_DATAGRAM - len(f))))
    out.append(("description padded to 65507 bytes", d + bytes(LARGEST_UDP_DATAGRAM - len(d))))
    out.append(("version 2", header(2, 1000, JOINTS, version=2) + f[20:]))
    out.append(("version 0", header(2, 1000, JOINTS, version=0) + f[20:]))
    out.append(("wrong magic", header(2, 1000, JOINTS, magic=b"HCSJ") + f[20:]))
    out.append(("unknown message type", header(3, 1000, JOINTS) + f[20:]))
    out.append(("frame claiming 65535 joints", header(2, 1000, 0xFFFF) + f[20:]))
    out.append(("description claiming 65535 joints", header(1, 1000, 0xFFFF) + d[20:]))
    big = header(2, 1000, 0xFFFF) + f[20:]
    out.append(("65507-byte frame claiming 65535 joints", big + bytes(LARGEST_UDP_DATAGRAM - len(big))))
    out.append(("NaN position", f[:36] + struct.pack("<f", float("nan")) + f[40:]))
    out.append(("rotation not unit", f[:48] + struct.pack("<f", 2.0) + f[52:]))
    out.append(("unknown status", f[:32] + b"\x09" + f[33:]))
    out.append(("root with a parent", d[:24] + struct.pack("<h", 3) + d[26:]))
    out.append(("rest rotation not unit", d[:45] + struct.pack("<f", 2.0) + d[49:]))  # joint 0's w
    rng = random.Random(11)
    for n in (100, 1400, LARGEST_UDP_DATAGRAM):
        g = bytes(rng.getrandbits(8) for _ in range(n))
        out.append((f"garbage of {n} bytes", g))
        out.append((f"garbage of {n} bytes after a valid header start", f[:8] + g[8:]))
    return out


def mismatched_frame(number, sequence):
    """A valid frame of the skeleton's id with one joint fewer than its description: a client that
    poses the skeleton by index must drop it, not fail."""
    f = frame(number, sequence)
    return header(2, sequence, JOINTS - 1) + f[20:36 + (JOINTS - 1) * 28]
