"""hullcap Live Link: a Blender add-on that shows a hullcap skeleton stream as it happens.

It listens for "hullcap-skeleton-stream/1" UDP datagrams (docs/streaming.md: sent by
``hullcap stream`` and the live mode), builds an armature from the skeleton description (the rig of
hullcap's FBX and glTF exports: the same bone names, heads and rolls) and drives its pose bones from
every frame. A timer drains the socket without ever blocking Blender: it takes what has arrived,
applies the newest frame and returns. A failed frame keeps the last pose.

Install: Edit > Preferences > Add-ons > Install..., pick this file, tick "Animation: hullcap Live
Link". Then View3D > Sidebar (N) > hullcap: set the port, Start listening.

This file is the whole add-on: it reads the datagrams itself (the same layout as
python/hullcap/stream.py), so it needs nothing besides Blender.
"""

bl_info = {
    "name": "hullcap Live Link",
    "author": "hullcap",
    "version": (1, 0, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > hullcap",
    "description": "Drive an armature from a hullcap skeleton stream (hullcap-skeleton-stream/1 over UDP)",
    "category": "Animation",
}

import math
import socket
import struct

import bpy
from mathutils import Matrix, Quaternion, Vector

MAGIC, VERSION, DESCRIPTION, FRAME = b"HCSK", 1, 1, 2
STATUS_NAMES = {0: "ok", 1: "poor", 2: "failed"}
_HEADER = struct.Struct("<4sHHIIHH")
_FRAME = struct.Struct("<IqB3x")
_JOINT_POSE = struct.Struct("<7f")
_JOINT_REST = struct.Struct("<8f")
TIMER_INTERVAL_S = 1.0 / 120.0  # drains faster than any stream's frame rate
MAX_DATAGRAMS_PER_TICK = 2000    # a tick never runs long, however much has queued up


class StreamError(ValueError):
    pass


def decode(data):
    """A datagram as ("description", dict) or ("frame", dict); StreamError otherwise."""
    if len(data) < _HEADER.size or data[:4] != MAGIC:
        raise StreamError("not a hullcap-skeleton-stream datagram")
    _, version, kind, sequence, skeleton_id, count, _ = _HEADER.unpack_from(data, 0)
    if version != VERSION:
        raise StreamError(f"protocol version {version}, this add-on reads version {VERSION}")
    pos = _HEADER.size
    if kind == FRAME:
        if len(data) < pos + _FRAME.size:
            raise StreamError("truncated frame")
        frame, timestamp, status = _FRAME.unpack_from(data, pos)
        pos += _FRAME.size
        if status not in STATUS_NAMES or (status == 2) != (count == 0) or len(data) != pos + count * _JOINT_POSE.size:
            raise StreamError(f"malformed frame {frame}")
        joints = [_JOINT_POSE.unpack_from(data, pos + j * _JOINT_POSE.size) for j in range(count)]
        for v in joints:
            if not all(math.isfinite(x) for x in v) or abs(math.sqrt(sum(c * c for c in v[3:])) - 1) > 1e-3:
                raise StreamError(f"frame {frame} holds an invalid joint")
        return "frame", {"skeleton_id": skeleton_id, "frame": frame, "timestamp_ns": timestamp,
                         "status": STATUS_NAMES[status], "joints": joints, "sequence": sequence}
    if kind == DESCRIPTION:
        if count == 0 or len(data) < pos + 4:
            raise StreamError("malformed skeleton description")
        (fps,) = struct.unpack_from("<f", data, pos)
        if not math.isfinite(fps):
            raise StreamError("malformed skeleton description")
        pos += 4
        joints = []
        for j in range(count):
            if len(data) < pos + 3:
                raise StreamError("truncated skeleton description")
            parent, n = struct.unpack_from("<hB", data, pos)
            pos += 3
            if len(data) < pos + n + _JOINT_REST.size:
                raise StreamError("truncated skeleton description")
            name = data[pos:pos + n].decode("utf-8", errors="replace")
            pos += n
            v = _JOINT_REST.unpack_from(data, pos)
            pos += _JOINT_REST.size
            if not name or not (parent == -1 if j == 0 else 0 <= parent < j) or not all(math.isfinite(x) for x in v) \
                    or not v[7] > 0 or abs(math.sqrt(sum(c * c for c in v[3:7])) - 1) > 1e-3:
                raise StreamError(f"invalid joint {j} in the skeleton description")
            joints.append({"name": name, "parent": parent, "rest_offset": v[0:3], "rest_rotation": v[3:7],
                           "bone_length": v[7]})
        if pos != len(data):
            raise StreamError("padded skeleton description")
        return "description", {"skeleton_id": skeleton_id, "fps": fps, "joints": joints, "sequence": sequence}
    raise StreamError(f"unknown message type {kind}")


def _transform(position, wxyz):
    return Matrix.Translation(Vector(position)) @ Quaternion(wxyz).normalized().to_matrix().to_4x4()


def _redraw_3d_views():
    """Changes made from a timer are drawn at once, not at the next mouse move."""
    wm = bpy.context.window_manager
    for window in (wm.windows if wm else []):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


class LiveLink:
    """The socket, the skeleton it learnt and the armature it drives."""

    def __init__(self):
        self.sock = None
        self.address = None
        self.description = None
        self.armature_name = "hullcap"
        self.frames = 0          # frames received
        self.applied = 0         # frames shown (the newest of each tick)
        self.rejected = 0
        self.lost = 0
        self.last_frame = None   # the newest frame received (its number)
        self.last_status = ""
        self.message = "stopped"
        self._sequence = None

    @property
    def listening(self):
        return self.sock is not None

    def start(self, host, port):
        self.stop()
        s = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_DGRAM)
        try:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
            s.bind((host, port))
        except OSError as e:
            s.close()
            raise RuntimeError(f"cannot listen on {host}:{port} ({e.strerror or e})") from None
        s.setblocking(False)
        self.sock, self.address = s, s.getsockname()[:2]
        self.message = f"listening on {self.address[0]}:{self.address[1]}"

    def stop(self):
        if self.sock is not None:
            self.sock.close()
        self.sock = None
        self.message = "stopped"

    def drain(self):
        """Reads what has arrived (never waits); builds the armature on a new skeleton and shows the
        newest frame of its skeleton. Returns the number of datagrams read."""
        if self.sock is None:
            return 0
        newest = None
        read = 0
        while read < MAX_DATAGRAMS_PER_TICK:
            try:
                data = self.sock.recv(65536)
            except (BlockingIOError, InterruptedError):
                break
            except OSError as e:
                self.message = f"receive failed: {e}"
                break
            read += 1
            try:
                kind, m = decode(data)
            except StreamError as e:
                self.rejected += 1
                self.message = f"rejected a datagram: {e}"
                continue
            if self._sequence is not None and m["sequence"] > self._sequence + 1:
                self.lost += m["sequence"] - self._sequence - 1
            self._sequence = m["sequence"]
            if kind == "description":
                if self.description is None or self.description["skeleton_id"] != m["skeleton_id"]:
                    self.description = m
                    self.build_armature()
                    newest = None  # frames before a new skeleton belong to the old one
            else:
                ours = self.description is not None and m["skeleton_id"] == self.description["skeleton_id"]
                if ours and m["status"] != "failed" and len(m["joints"]) != len(self.description["joints"]):
                    # Well formed, but not this skeleton's frame: posing by index would fail.
                    self.rejected += 1
                    self.message = (f"rejected a datagram: frame {m['frame']} has {len(m['joints'])} joints, "
                                    f"the skeleton {len(self.description['joints'])}")
                    continue
                self.frames += 1
                self.last_frame, self.last_status = m["frame"], m["status"]
                if ours and m["status"] != "failed":
                    newest = m
        if newest is not None:
            self.apply(newest)
            _redraw_3d_views()
        return read

    def armature(self):
        return bpy.data.objects.get(self.armature_name)

    def build_armature(self):
        """An armature object named after armature_name with one bone per joint, at rest: head at the
        joint's rest position, +Y along the bone, +Z as the joint frame's (the export rig's rolls)."""
        d = self.description
        old = bpy.data.objects.get(self.armature_name)
        if old is not None:
            data = old.data
            bpy.data.objects.remove(old)
            if data is not None and data.users == 0:
                bpy.data.armatures.remove(data)
        arm = bpy.data.armatures.new(self.armature_name)
        obj = bpy.data.objects.new(self.armature_name, arm)
        bpy.context.scene.collection.objects.link(obj)
        obj["hullcap_skeleton_id"] = d["skeleton_id"]
        view_layer = bpy.context.view_layer
        previous = view_layer.objects.active
        if previous is not None and previous.mode != "OBJECT":
            bpy.ops.object.mode_set(mode="OBJECT")
        view_layer.objects.active = obj
        bpy.ops.object.mode_set(mode="EDIT")
        heads = []
        bones = []
        for j in d["joints"]:
            o = Vector(j["rest_offset"])
            head = o if j["parent"] < 0 else heads[j["parent"]] + o
            heads.append(head)
            eb = arm.edit_bones.new(j["name"])
            eb.head, eb.tail = (0, 0, 0), (0, j["bone_length"], 0)
            eb.matrix = _transform(head, j["rest_rotation"])
            if j["parent"] >= 0:
                eb.parent = bones[j["parent"]]
            eb.use_connect = False
            bones.append(eb)
        bpy.ops.object.mode_set(mode="OBJECT")
        for pb in obj.pose.bones:
            pb.rotation_mode = "QUATERNION"
        self.message = f"skeleton {d['skeleton_id']}: {len(d['joints'])} bones"

    def apply(self, frame):
        """Pose bones so that every bone's pose matrix (armature space = hullcap's world when the
        armature object is not moved) is the joint's streamed transform."""
        obj = self.armature()
        if obj is None or obj.get("hullcap_skeleton_id") != self.description["skeleton_id"]:
            self.build_armature()
            obj = self.armature()
        joints = self.description["joints"]
        targets = [_transform(v[0:3], v[3:7]) for v in frame["joints"]]
        for j, joint in enumerate(joints):
            pb = obj.pose.bones.get(joint["name"])
            if pb is None:
                continue
            rest = pb.bone.matrix_local
            p = joint["parent"]
            # pose = parent_pose @ (parent_rest^-1 @ rest) @ basis, so basis follows from the targets.
            parent_part = Matrix.Identity(4) if p < 0 else (pb.bone.parent.matrix_local @ targets[p].inverted())
            pb.matrix_basis = rest.inverted() @ parent_part @ targets[j]
        self.applied += 1


LINK = LiveLink()


def live_link_timer():
    """The timer: drains the socket and asks to be called again (None stops it once stopped)."""
    if not LINK.listening:
        return None
    try:
        LINK.drain()
    except Exception as e:  # a broken scene must not kill the timer silently
        LINK.message = f"error: {e}"
    return TIMER_INTERVAL_S


class HULLCAP_OT_live_link_start(bpy.types.Operator):
    bl_idname = "hullcap.live_link_start"
    bl_label = "Start listening"
    bl_description = "Listen for a hullcap skeleton stream on the host and port of the panel"

    host: bpy.props.StringProperty(name="Host", default="")
    port: bpy.props.IntProperty(name="Port", default=0, min=0, max=65535)

    def execute(self, context):
        scene = context.scene
        host = self.host or scene.hullcap_live_host
        port = self.port or scene.hullcap_live_port
        try:
            LINK.start(host, port)
        except RuntimeError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        LINK.armature_name = scene.hullcap_live_armature or "hullcap"
        if not bpy.app.timers.is_registered(live_link_timer):
            bpy.app.timers.register(live_link_timer, first_interval=TIMER_INTERVAL_S, persistent=True)
        self.report({"INFO"}, LINK.message)
        return {"FINISHED"}


class HULLCAP_OT_live_link_stop(bpy.types.Operator):
    bl_idname = "hullcap.live_link_stop"
    bl_label = "Stop"
    bl_description = "Stop listening (the armature keeps its last pose)"

    def execute(self, context):
        LINK.stop()
        if bpy.app.timers.is_registered(live_link_timer):
            bpy.app.timers.unregister(live_link_timer)
        return {"FINISHED"}


class HULLCAP_PT_live_link(bpy.types.Panel):
    bl_label = "hullcap Live Link"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "hullcap"

    def draw(self, context):
        col = self.layout.column()
        scene = context.scene
        col.prop(scene, "hullcap_live_host")
        col.prop(scene, "hullcap_live_port")
        col.prop(scene, "hullcap_live_armature")
        if LINK.listening:
            col.operator("hullcap.live_link_stop", icon="PAUSE")
        else:
            col.operator("hullcap.live_link_start", icon="PLAY")
        col.label(text=LINK.message)
        if LINK.last_frame is not None:
            col.label(text=f"frame {LINK.last_frame} ({LINK.last_status}), {LINK.frames} received")
            col.label(text=f"{LINK.lost} lost, {LINK.rejected} rejected")


CLASSES = (HULLCAP_OT_live_link_start, HULLCAP_OT_live_link_stop, HULLCAP_PT_live_link)


def register():
    bpy.types.Scene.hullcap_live_host = bpy.props.StringProperty(
        name="Host", default="127.0.0.1", description="Address to listen on (0.0.0.0: every network)")
    bpy.types.Scene.hullcap_live_port = bpy.props.IntProperty(
        name="Port", default=14747, min=1, max=65535, description="UDP port hullcap streams to (--stream-to)")
    bpy.types.Scene.hullcap_live_armature = bpy.props.StringProperty(
        name="Armature", default="hullcap", description="Name of the armature object the stream drives")
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    LINK.stop()
    if bpy.app.timers.is_registered(live_link_timer):
        bpy.app.timers.unregister(live_link_timer)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
    del bpy.types.Scene.hullcap_live_host
    del bpy.types.Scene.hullcap_live_port
    del bpy.types.Scene.hullcap_live_armature


if __name__ == "__main__":
    register()
