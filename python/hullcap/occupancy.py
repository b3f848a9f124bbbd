"""Occupancy grids, ``hullcap-occupancy/1`` (``<session>/hulls/<frame>.occ`` and the simulator's
``ground_truth/occupancy/<frame>.occ``; docs/formats.md, "Occupancy grid")."""

import json
import math

import numpy as np

from .errors import FormatError, read_bytes

MAGIC = b"hullcap-occupancy/1\n"
MAX_VOXELS = 1 << 30  # as session/occupancy_io.cpp: a grid a studio machine can hold


class Occupancy:
    """A voxel grid and which of its voxels are occupied.

    ``occupied`` is a bool array indexed ``[i, j, k]`` (x, y, z); voxel (i, j, k) is the cube from
    ``origin + (i, j, k) * voxel_size`` to ``origin + (i+1, j+1, k+1) * voxel_size`` (world metres).
    """

    def __init__(self, occupied, origin, voxel_size, path=None):
        self.occupied = occupied
        self.origin = np.asarray(origin, dtype=float)
        self.voxel_size = float(voxel_size)
        self.path = path

    @property
    def dims(self):
        return self.occupied.shape

    @property
    def count(self):
        """Number of occupied voxels (carve.json's ``voxels``)."""
        return int(np.count_nonzero(self.occupied))

    @property
    def volume_m3(self):
        return self.count * self.voxel_size ** 3

    def centres(self):
        """World centres (metres) of the occupied voxels, an (n, 3) array."""
        ijk = np.argwhere(self.occupied)
        return self.origin + (ijk + 0.5) * self.voxel_size

    def __repr__(self):
        return (f"Occupancy(dims={self.dims}, voxel_size={self.voxel_size}, "
                f"occupied={self.count}, path={self.path!r})")


def read_occupancy(path):
    """Reads a ``.occ`` file. FormatError names the file and the header field at fault."""
    data = read_bytes(path)
    return parse_occupancy(data, path)


def parse_occupancy(data, path="<bytes>"):
    if not data.startswith(MAGIC):
        raise FormatError(path, "not a hullcap-occupancy/1 file (the first line must be 'hullcap-occupancy/1')")
    eol = data.find(b"\n", len(MAGIC))
    if eol < 0:
        raise FormatError(path, "truncated header (no end of the JSON line)")
    try:
        header = json.loads(data[len(MAGIC):eol])
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise FormatError(path, f"the header line is not valid JSON ({e})") from None
    if not isinstance(header, dict):
        raise FormatError(path, "the header line must be a JSON object")

    def number_list(key, n, integer):
        v = header.get(key)
        ok = isinstance(v, list) and len(v) == n and all(
            not isinstance(x, bool) and (isinstance(x, int) if integer else isinstance(x, (int, float))) for x in v)
        if not ok:
            raise FormatError(path, f"expected {n} {'integers' if integer else 'numbers'}", f"header.{key}")
        return v

    origin = number_list("origin", 3, False)
    dims = number_list("dims", 3, True)
    size = header.get("voxel_size")
    if isinstance(size, bool) or not isinstance(size, (int, float)) or not math.isfinite(size) or size <= 0:
        raise FormatError(path, f"must be a positive number, got {size!r}", "header.voxel_size")
    if not all(math.isfinite(x) for x in origin):
        raise FormatError(path, "holds a value that is not finite", "header.origin")
    if header.get("encoding") != "rle32":
        raise FormatError(path, f"unknown encoding {header.get('encoding')!r} (expected \"rle32\")", "header.encoding")
    if any(d <= 0 for d in dims):
        raise FormatError(path, f"every dimension must be positive, got {dims}", "header.dims")
    total = dims[0] * dims[1] * dims[2]
    if total > MAX_VOXELS:
        raise FormatError(path, f"{dims} makes more than {MAX_VOXELS} voxels", "header.dims")
    body = data[eol + 1:]
    if len(body) % 4:
        raise FormatError(path, "truncated run data (not a whole number of 32-bit runs)")
    runs = np.frombuffer(body, dtype="<u4").astype(np.int64)
    covered = int(runs.sum())
    if covered != total:
        raise FormatError(path, f"the runs cover {covered} of {total} voxels (truncated or damaged)")
    # Runs alternate empty/occupied, starting with empty.
    states = np.zeros(len(runs), dtype=bool)
    states[1::2] = True
    flat = np.repeat(states, runs)
    occupied = flat.reshape(dims[2], dims[1], dims[0]).transpose(2, 1, 0)  # linear index i + nx*(j + ny*k)
    declared = header.get("occupied")
    if isinstance(declared, int) and not isinstance(declared, bool) and declared != int(np.count_nonzero(flat)):
        raise FormatError(path, f"says {declared} occupied voxels, the runs hold {int(np.count_nonzero(flat))}",
                          "header.occupied")
    return Occupancy(np.ascontiguousarray(occupied), origin, size, path=str(path))
