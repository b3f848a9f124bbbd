#include "studio_app/export/c3d_writer.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace hullcap::exporting {
namespace {

constexpr int kBlock = 512;
constexpr int kProcessorIntel = 84;
constexpr int kMaxFrames = 65535;  // header last frame and POINT:FRAMES are 16-bit

// Little-endian (Intel) encoding, whatever the host.
void PutU16(std::string& s, std::uint16_t v) {
  s.push_back(char(v & 0xFF));
  s.push_back(char(v >> 8));
}
void PutI16(std::string& s, int v) { PutU16(s, std::uint16_t(std::int16_t(v))); }
void PutF32(std::string& s, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int i = 0; i < 4; ++i) s.push_back(char((u >> (8 * i)) & 0xFF));
}
void SetU16(std::string& s, std::size_t at, std::uint16_t v) {
  s[at] = char(v & 0xFF);
  s[at + 1] = char(v >> 8);
}
void SetF32(std::string& s, std::size_t at, float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int i = 0; i < 4; ++i) s[at + std::size_t(i)] = char((u >> (8 * i)) & 0xFF);
}

struct Param {
  std::string name;
  int type = 2;                  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;         // empty = scalar
  std::string data;              // encoded values
  std::string description;
};

Param Int(const std::string& name, int v, const std::string& d) {
  Param p{name, 2, {}, {}, d};
  PutI16(p.data, v);
  return p;
}
Param Ints(const std::string& name, const std::vector<int>& v, const std::string& d) {
  Param p{name, 2, {int(v.size())}, {}, d};
  for (int x : v) PutI16(p.data, x);
  return p;
}
Param Float(const std::string& name, float v, const std::string& d) {
  Param p{name, 4, {}, {}, d};
  PutF32(p.data, v);
  return p;
}
Param Text(const std::string& name, const std::string& v, const std::string& d) {
  return Param{name, -1, {int(v.size())}, v, d};
}
// A character array of fixed-width entries: dims (width, count), FORTRAN order.
Param Texts(const std::string& name, const std::vector<std::string>& v, const std::string& d) {
  std::size_t width = 1;
  for (const std::string& s : v) width = std::max(width, s.size());
  Param p{name, -1, {int(width), int(v.size())}, {}, d};
  for (const std::string& s : v) p.data += s + std::string(width - s.size(), ' ');
  return p;
}

struct Group {
  std::string name;
  int id = 1;
  std::string description;
  std::vector<Param> params;
};

// The parameter section without its 4-byte header. Offsets point from the offset word to the next
// record; the last record's offset is 0 (the end of the section).
std::string EncodeParameters(const std::vector<Group>& groups) {
  std::vector<std::string> records;
  for (const Group& g : groups) {
    std::string r;
    r.push_back(char(g.name.size()));
    r.push_back(char(std::int8_t(-g.id)));
    r += g.name;
    PutI16(r, int(2 + 1 + g.description.size()));
    r.push_back(char(g.description.size()));
    r += g.description;
    records.push_back(r);
    for (const Param& p : g.params) {
      std::string q;
      q.push_back(char(p.name.size()));
      q.push_back(char(std::int8_t(g.id)));
      q += p.name;
      const std::size_t tail = 1 + 1 + p.dims.size() + p.data.size() + 1 + p.description.size();
      PutI16(q, int(2 + tail));
      q.push_back(char(std::int8_t(p.type)));
      q.push_back(char(p.dims.size()));
      for (int d : p.dims) q.push_back(char(std::uint8_t(d)));
      q += p.data;
      q.push_back(char(p.description.size()));
      q += p.description;
      records.push_back(q);
    }
  }
  // The last record ends the section: its offset becomes 0.
  std::string& last = records.back();
  const std::size_t name_len = std::size_t(std::uint8_t(last[0]));
  SetU16(last, 2 + name_len, 0);
  std::string out;
  for (const std::string& r : records) out += r;
  return out;
}

std::size_t Blocks(std::size_t bytes) { return (bytes + kBlock - 1) / kBlock; }

void PadToBlock(std::string& s) { s.resize(Blocks(s.size()) * kBlock, '\0'); }

}  // namespace

std::string C3dOptions::Check(const AnimationClip& clip) const {
  if (!segment_axes.empty() && segment_axes.size() != clip.joints.size())
    return "segment_axes has " + std::to_string(segment_axes.size()) + " frames for " +
           std::to_string(clip.joints.size()) + " joints";
  for (std::size_t j = 0; j < segment_axes.size(); ++j) {
    const Eigen::Matrix3d& R = segment_axes[j];
    if (!((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-6 && R.determinant() > 0))
      return "segment_axes of joint '" + clip.joints[j].name + "' is not a rotation";
  }
  return {};
}

std::string C3dBytes(const AnimationClip& clip, const MarkerSet& markers, const C3dOptions& options,
                     C3dResult* result) {
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write C3D: " + err);
  if (const std::string err = markers.Check(clip); !err.empty()) throw InputError("cannot write C3D: " + err);
  if (const std::string err = options.Check(clip); !err.empty()) throw InputError("C3D options: " + err);
  const int n_points = int(markers.markers.size());
  const int frames = int(clip.frames.size());
  if (n_points == 0 || n_points > 255)
    throw InputError("cannot write C3D: " + std::to_string(n_points) + " points; a C3D file written here holds 1 to 255.");
  if (frames > kMaxFrames)
    throw InputError("cannot write C3D: " + std::to_string(frames) + " frames; export at most 65535 (split the session).");
  for (const VirtualMarker& m : markers.markers)
    if (m.name.empty() || m.name.size() > 255 || m.description.size() > 255)
      throw InputError("cannot write C3D: the label '" + m.name + "' or its description is empty or too long.");
  const float rate = float(clip.fps);
  C3dResult res;
  res.points = n_points;
  res.frames = frames;

  std::vector<std::string> labels, descriptions, rot_labels, rot_descriptions;
  for (const VirtualMarker& m : markers.markers) {
    labels.push_back(m.name);
    descriptions.push_back(m.description.empty() ? m.name : m.description);
  }
  for (const ClipJoint& j : clip.joints) {
    rot_labels.push_back(j.name);
    rot_descriptions.push_back("lab_from_segment of " + j.name + " (origin: joint centre)");
  }
  const std::size_t point_bytes = std::size_t(frames) * std::size_t(n_points) * 16;
  const std::size_t rotation_bytes = std::size_t(frames) * clip.joints.size() * 17 * 4;
  bool rotations = options.write_rotations;

  // The section sizes do not depend on the DATA_START values, so build it once with the values
  // computed from the size of a first encoding.
  auto build = [&](int point_start, int rotation_start) {
    std::vector<Group> g;
    g.push_back({"POINT", 1, "3D point parameters",
                 {Int("USED", n_points, "number of points"),
                  Int("FRAMES", frames, "number of frames"),
                  Int("DATA_START", point_start, "first block of the point data"),
                  Float("SCALE", -1.0f, "negative: floating-point data"),
                  Float("RATE", rate, "frames per second"),
                  Texts("LABELS", labels, "point labels"),
                  Texts("DESCRIPTIONS", descriptions, "what each point stands for"),
                  Text("UNITS", "mm", "distance units"),
                  Text("X_SCREEN", "+X", "screen axes"),
                  Text("Y_SCREEN", "+Z", "screen axes: Z up")}});
    g.push_back({"ANALOG", 2, "analog data parameters",
                 {Int("USED", 0, "no analog channels"), Float("RATE", rate, "analog rate"),
                  Float("GEN_SCALE", 1.0f, "analog general scale")}});
    g.push_back({"TRIAL", 3, "trial parameters",
                 {Ints("ACTUAL_START_FIELD", {1, 0}, "first frame (32 bits, low word first)"),
                  Ints("ACTUAL_END_FIELD", {frames & 0xFFFF, frames >> 16}, "last frame (32 bits, low word first)"),
                  Float("CAMERA_RATE", rate, "frames per second")}});
    g.push_back({"MANUFACTURER", 4, "software that wrote the file",
                 {Text("COMPANY", "hullcap", "producer"), Text("SOFTWARE", "hullcap export", "program"),
                  Text("VERSION_LABEL", "hullcap-c3d/1", "writer version")}});
    if (rotations)
      g.push_back({"ROTATION", 5, "segment poses as 4x4 matrices (C-Motion ROTATION data type)",
                   {Int("USED", int(clip.joints.size()), "number of rotation signals"),
                    Int("DATA_START", rotation_start, "first block of the rotation data"),
                    Float("RATE", rate, "rotation samples per second"),
                    Int("RATIO", 1, "rotation samples per point frame"),
                    Int("FRAMES", frames, "number of frames"),
                    Texts("LABELS", rot_labels, "segment names"),
                    Texts("DESCRIPTIONS", rot_descriptions, "what each matrix is")}});
    return EncodeParameters(g);
  };
  std::size_t param_bytes = 4 + build(0, 0).size();
  int param_blocks = int(Blocks(param_bytes));
  int point_start = 2 + param_blocks;
  long rotation_start = point_start + long(Blocks(point_bytes));
  // DATA_START is a signed 16-bit parameter: past 32767 some readers would see a negative block.
  if (rotations && rotation_start > 32767) {
    rotations = false;
    res.note = "segment rotations left out: the file would need them past block 32767 (ROTATION:DATA_START is a signed 16-bit number); export a shorter range of frames to keep them";
    param_bytes = 4 + build(0, 0).size();
    param_blocks = int(Blocks(param_bytes));
    point_start = 2 + param_blocks;
  }
  if (param_blocks > 255) throw InputError("cannot write C3D: the parameter section needs more than 255 blocks.");
  if (point_start > 65535) throw InputError("cannot write C3D: the point data would start past block 65535.");

  // Header (block 1).
  std::string out(kBlock, '\0');
  out[0] = char(2);     // parameter section block
  out[1] = char(0x50);  // C3D key
  SetU16(out, 2, std::uint16_t(n_points));
  SetU16(out, 4, 0);                       // analog measurements per frame
  SetU16(out, 6, 1);                       // first frame (1-based)
  SetU16(out, 8, std::uint16_t(frames));   // last frame
  SetU16(out, 10, 0);                      // maximum interpolation gap
  SetF32(out, 12, -1.0f);                  // scale: negative = floating point
  SetU16(out, 16, std::uint16_t(point_start));
  SetU16(out, 18, 0);                      // analog samples per frame
  SetF32(out, 20, rate);
  SetU16(out, 2 * 149, 12345);             // word 150: four-character event labels supported
  SetU16(out, 2 * 150, 0);                 // no events

  // Parameter section.
  std::string params;
  params.push_back(char(1));
  params.push_back(char(0x50));
  params.push_back(char(param_blocks));
  params.push_back(char(kProcessorIntel));
  params += build(point_start, rotations ? int(rotation_start) : 0);
  PadToBlock(params);
  out += params;

  // Point data.
  for (const ClipFrame& f : clip.frames) {
    const std::vector<Eigen::Vector3d> p = MarkerPositions(clip, markers, f);
    for (const Eigen::Vector3d& x : p) {
      if (f.valid) {
        for (int k = 0; k < 3; ++k) PutF32(out, float(1000.0 * x[k]));
        PutF32(out, 0.0f);
      } else {
        for (int k = 0; k < 3; ++k) PutF32(out, 0.0f);
        PutF32(out, -1.0f);
      }
    }
  }
  PadToBlock(out);

  // Rotation data.
  if (rotations) {
    for (const ClipFrame& f : clip.frames) {
      const std::vector<Eigen::Vector3d> p = clip.JointPositions(f);
      for (std::size_t j = 0; j < clip.joints.size(); ++j) {
        if (!f.valid) {
          for (int k = 0; k < 16; ++k) PutF32(out, 0.0f);
          PutF32(out, -1.0f);
          continue;
        }
        const Eigen::Matrix3d axes = options.segment_axes.empty() ? Eigen::Matrix3d::Identity() : options.segment_axes[j];
        const Eigen::Matrix3d R = f.world_rotation[j].toRotationMatrix() * axes;
        for (int c = 0; c < 3; ++c) {
          for (int r = 0; r < 3; ++r) PutF32(out, float(R(r, c)));
          PutF32(out, 0.0f);
        }
        for (int r = 0; r < 3; ++r) PutF32(out, float(1000.0 * p[j][r]));
        PutF32(out, 1.0f);
        PutF32(out, 0.0f);  // reliability: tracked
      }
    }
    PadToBlock(out);
  }
  (void)rotation_bytes;
  res.rotations = rotations ? int(clip.joints.size()) : 0;
  res.parameter_blocks = param_blocks;
  res.point_data_start = point_start;
  res.rotation_data_start = rotations ? int(rotation_start) : 0;
  res.bytes = out.size();
  if (result) *result = res;
  return out;
}

C3dResult WriteC3d(const AnimationClip& clip, const MarkerSet& markers, const std::string& path,
                   const C3dOptions& options) {
  C3dResult r;
  std::string bytes;
  try {
    bytes = C3dBytes(clip, markers, options, &r);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  WriteFileAtomically(path, bytes);
  return r;
}

}  // namespace hullcap::exporting
