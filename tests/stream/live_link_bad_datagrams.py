"""Run by a headless Blender (tests/stream/CMakeLists.txt): the hullcap Live Link add-on
(python/blender/hullcap_live_link.py) listening on 127.0.0.1 gets every kind of datagram that is not
a valid message (tests/python/stream_datagrams.py), each twice, then a valid frame: it must drop and
count them, and pose the armature from each valid frame after them. A well-formed frame with fewer
joints than the skeleton is dropped too, and the pose stays.

    blender -b --factory-startup --python-exit-code 1 --python live_link_bad_datagrams.py -- ADDON DATAGRAMS_DIR
"""
import importlib.util
import socket
import sys
import time

import bpy

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
argv = sys.argv[sys.argv.index("--") + 1:]
addon_path, datagrams_dir = argv[0], argv[1]
sys.path.insert(0, datagrams_dir)
import stream_datagrams as sd  # noqa: E402

spec = importlib.util.spec_from_file_location("hullcap_live_link", addon_path)
addon = importlib.util.module_from_spec(spec)
spec.loader.exec_module(addon)
addon.register()
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)

probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
probe.bind(("127.0.0.1", 0))
port = probe.getsockname()[1]
probe.close()
assert bpy.ops.hullcap.live_link_start(host="127.0.0.1", port=port) == {"FINISHED"}
link = addon.LINK
assert link.listening and link.address[0] == "127.0.0.1", link.address
assert bpy.context.scene.hullcap_live_host == "127.0.0.1", "the add-on listens on this computer by default"

out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
out.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
out.connect(("127.0.0.1", port))


def tick_until(done, what):
    """Runs the add-on's timer (background Blender has no event loop) until done() or 10 s."""
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        assert addon.live_link_timer() is not None
        if done():
            return
        time.sleep(0.005)
    raise AssertionError(f"{what}: never happened; {link.message}")


def head(name):
    arm = bpy.data.objects["hullcap"]
    bpy.context.view_layer.update()
    return arm.matrix_world @ arm.pose.bones[name].head


out.send(sd.description(0))
tick_until(lambda: link.description is not None, "the skeleton description")
assert [b.name for b in bpy.data.objects["hullcap"].data.bones] == sd.NAMES

bad = sd.malformed()
sequence = 1
for number, (what, data) in enumerate(bad, start=1):
    rejected = link.rejected
    out.send(data)
    out.send(data)
    out.send(sd.frame(number, sequence))
    sequence += 1
    tick_until(lambda: link.last_frame == number, f"the frame after {what}")
    assert link.rejected == rejected + 2, (what, link.rejected - rejected, link.message)
    want = sd.frame_position(number, 0)
    got = head("Joint0")
    assert max(abs(got[i] - want[i]) for i in range(3)) < 1e-4, (what, tuple(got), want)
    assert not link.message.startswith("error"), (what, link.message)

rejected = link.rejected
applied = link.applied
out.send(sd.mismatched_frame(500, sequence))
tick_until(lambda: link.rejected > rejected or link.last_frame == 500, "the frame that does not fit the skeleton")
assert link.rejected == rejected + 1, (link.rejected - rejected, link.message)
assert not link.message.startswith("error"), link.message
assert link.applied == applied, "a frame that does not fit was applied"
out.send(sd.frame(501, sequence + 1))
tick_until(lambda: link.last_frame == 501, "the frame after one that does not fit the skeleton")
assert link.applied == applied + 1, link.applied - applied
assert max(abs(head("Joint0")[i] - sd.frame_position(501, 0)[i]) for i in range(3)) < 1e-4
assert link.lost == 0, link.lost
print("LIVE_LINK_BAD_DATAGRAMS", len(bad), "kinds,", link.rejected, "rejected,", link.frames, "frames,",
      link.applied, "applied:", link.message)
bpy.ops.hullcap.live_link_stop()
