// C3D, TRC and MOT export checked by readers written here from the formats' descriptions, sharing no
// code with the writers: a C3D reader (c3d.org's user guide: header, parameter records, float point
// data; C-Motion's ROTATION data type), a TRC parser and an OpenSim storage (MOT) parser. Every
// point, label, frame, the rate, the units and the values must be what the clip says. Then the
// motion filter: its frequency response against the Butterworth formula, zero phase, rotations on
// the quaternion manifold, and gaps bridged or kept.
#include "studio_app/export/c3d_writer.h"
#include "studio_app/export/marker_set.h"
#include "studio_app/export/motion_filter.h"
#include "studio_app/export/opensim_writer.h"
#include "common/input_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

namespace hullcap::exporting {
namespace {
namespace fs = std::filesystem;

// ---- A C3D reader (Intel, floating-point files) --------------------------------------------------

struct C3dParam {
  int type = 0;
  std::vector<int> dims;
  std::string data;
  std::string Text(int i = 0) const {  // i-th entry of a character array, trailing blanks removed
    const int w = dims.empty() ? int(data.size()) : dims[0];
    std::string s = data.substr(std::size_t(i * w), std::size_t(w));
    while (!s.empty() && s.back() == ' ') s.pop_back();
    return s;
  }
  int Int(int i = 0) const {
    std::int16_t v;
    std::memcpy(&v, data.data() + 2 * i, 2);
    return v;
  }
  float Float(int i = 0) const {
    float v;
    std::memcpy(&v, data.data() + 4 * i, 4);
    return v;
  }
};

struct C3dFile {
  std::string bytes;
  int param_block = 0, points = 0, first_frame = 0, last_frame = 0, data_start = 0;
  float scale = 0, rate = 0;
  int processor = 0, param_blocks = 0;
  std::map<std::string, C3dParam> params;  // "GROUP:NAME"
  int records = 0;
  bool last_offset_zero = false;
  bool pointers_inside = true;
  std::uint16_t U16(std::size_t at) const { return std::uint16_t(std::uint8_t(bytes[at]) | (std::uint8_t(bytes[at + 1]) << 8)); }
  float F32(std::size_t at) const {
    float v;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  }
  const C3dParam& P(const std::string& key) const {
    auto it = params.find(key);
    if (it == params.end()) throw std::runtime_error("missing parameter " + key);
    return it->second;
  }
};

C3dFile ReadC3d(const std::string& bytes) {
  C3dFile c;
  c.bytes = bytes;
  c.param_block = std::uint8_t(bytes[0]);
  if (std::uint8_t(bytes[1]) != 0x50) throw std::runtime_error("not a C3D file");
  c.points = c.U16(2);
  c.first_frame = c.U16(6);
  c.last_frame = c.U16(8);
  c.scale = c.F32(12);
  c.data_start = c.U16(16);
  c.rate = c.F32(20);
  const std::size_t p0 = std::size_t(c.param_block - 1) * 512;
  c.param_blocks = std::uint8_t(bytes[p0 + 2]);
  c.processor = std::uint8_t(bytes[p0 + 3]);
  const std::size_t p_end = p0 + std::size_t(c.param_blocks) * 512;
  std::map<int, std::string> groups;
  struct Pending {
    int group;
    std::string name;
    C3dParam p;
  };
  std::vector<Pending> pending;
  std::size_t at = p0 + 4;
  while (at < p_end) {
    const int name_len = std::abs(int(std::int8_t(bytes[at])));
    const int id = std::int8_t(bytes[at + 1]);
    if (name_len == 0) break;
    const std::string name = bytes.substr(at + 2, std::size_t(name_len));
    const std::size_t offset_at = at + 2 + std::size_t(name_len);
    const int offset = std::int16_t(c.U16(offset_at));
    ++c.records;
    if (id < 0) {
      groups[-id] = name;
    } else {
      C3dParam p;
      std::size_t q = offset_at + 2;
      p.type = std::int8_t(bytes[q++]);
      const int nd = std::uint8_t(bytes[q++]);
      std::size_t count = 1;
      for (int d = 0; d < nd; ++d) {
        p.dims.push_back(std::uint8_t(bytes[q++]));
        count *= std::size_t(p.dims.back());
      }
      p.data = bytes.substr(q, count * std::size_t(std::abs(p.type)));
      pending.push_back({id, name, p});
    }
    if (offset == 0) {
      c.last_offset_zero = true;
      break;
    }
    at = offset_at + std::size_t(offset);
    if (at >= p_end) c.pointers_inside = false;
  }
  for (const Pending& p : pending) c.params[groups[p.group] + ":" + p.name] = p.p;
  return c;
}

// ---- TRC and MOT parsers --------------------------------------------------------------------------

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  for (char ch : line) {
    if (ch == '\t') {
      out.push_back(cell);
      cell.clear();
    } else if (ch != '\r') {
      cell.push_back(ch);
    }
  }
  out.push_back(cell);
  return out;
}

struct Trc {
  std::map<std::string, std::string> header;  // DataRate -> value ...
  std::vector<std::string> markers;
  std::vector<std::vector<std::string>> rows;
};

Trc ParseTrc(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  Trc t;
  const auto keys = SplitTabs(lines.at(1)), values = SplitTabs(lines.at(2));
  for (std::size_t i = 0; i < keys.size() && i < values.size(); ++i) t.header[keys[i]] = values[i];
  const auto names = SplitTabs(lines.at(3));
  for (std::size_t i = 2; i < names.size(); i += 3) t.markers.push_back(names[i]);
  for (std::size_t i = 5; i < lines.size(); ++i)
    if (!lines[i].empty()) t.rows.push_back(SplitTabs(lines[i]));
  return t;
}

// ---- The clip -------------------------------------------------------------------------------------

AnimationClip HumanoidClip(int frames, int invalid_frame) {
  AnimationClip clip;
  clip.fps = 50.0;
  auto add = [&](const char* name, int parent, Eigen::Vector3d p, Eigen::Vector3d end = Eigen::Vector3d::Zero()) {
    clip.joints.push_back({name, parent, p, end});
  };
  add("Hips", -1, {0, 0, 1.0});
  add("Spine", 0, {0, 0, 1.1});
  add("Chest", 1, {0, 0, 1.3});
  add("Neck", 2, {0, 0, 1.5});
  add("Head", 3, {0, 0, 1.6}, {0, 0, 1.82});
  for (double s : {1.0, -1.0}) {
    const std::string side = s > 0 ? "Left" : "Right";
    const int base = int(clip.joints.size());
    add((side + "Arm").c_str(), 2, {0.2 * s, 0, 1.45});
    add((side + "ForeArm").c_str(), base, {0.35 * s, 0, 1.2});
    add((side + "Hand").c_str(), base + 1, {0.45 * s, 0, 1.0}, {0.5 * s, 0, 0.9});
  }
  for (double s : {1.0, -1.0}) {
    const std::string side = s > 0 ? "Left" : "Right";
    const int base = int(clip.joints.size());
    add((side + "UpLeg").c_str(), 0, {0.1 * s, 0, 0.95});
    add((side + "Leg").c_str(), base, {0.1 * s, 0.01, 0.5});
    add((side + "Foot").c_str(), base + 1, {0.1 * s, 0, 0.08}, {0.1 * s, -0.16, 0.02});
  }
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 0.4);
  for (int f = 0; f < frames; ++f) {
    ClipFrame cf;
    cf.frame = 100 + f;
    cf.root_position = Eigen::Vector3d(0.3 + 0.01 * f, -0.2, 1.0 + 0.002 * f);
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
      const Eigen::Vector3d aa(n(rng), n(rng), n(rng));
      cf.world_rotation.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(aa.norm(), aa.normalized())));
    }
    cf.valid = f != invalid_frame;
    cf.status = cf.valid ? "ok" : "fit failed";
    clip.frames.push_back(cf);
  }
  return clip;
}

std::vector<Eigen::Matrix3d> SegmentAxes(std::size_t n) {
  std::vector<Eigen::Matrix3d> axes;
  for (std::size_t j = 0; j < n; ++j)
    axes.push_back(Eigen::AngleAxisd(0.3 * double(j), Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix());
  return axes;
}

// ---- C3D ------------------------------------------------------------------------------------------

TEST(C3dExport, IndependentReaderGetsEveryPointLabelFrameAndRotation) {
  const AnimationClip clip = HumanoidClip(23, 7);
  const MarkerSet markers = StandardMarkerSet(clip);
  C3dOptions options;
  options.segment_axes = SegmentAxes(clip.joints.size());
  C3dResult written;
  const std::string bytes = C3dBytes(clip, markers, options, &written);
  const C3dFile c = ReadC3d(bytes);
  const int n = int(markers.markers.size());

  // Header and POINT agree with the clip.
  EXPECT_EQ(c.points, n);
  EXPECT_EQ(c.P("POINT:USED").Int(), n);
  EXPECT_EQ(c.first_frame, 1);
  EXPECT_EQ(c.last_frame, 23);
  EXPECT_EQ(c.P("POINT:FRAMES").Int(), 23);
  EXPECT_LT(c.scale, 0.0f);  // floating-point data
  EXPECT_LT(c.P("POINT:SCALE").Float(), 0.0f);
  EXPECT_FLOAT_EQ(c.rate, 50.0f);
  EXPECT_FLOAT_EQ(c.P("POINT:RATE").Float(), 50.0f);
  EXPECT_EQ(c.P("POINT:UNITS").Text(), "mm");
  EXPECT_EQ(c.P("ANALOG:USED").Int(), 0);
  EXPECT_FLOAT_EQ(c.P("TRIAL:CAMERA_RATE").Float(), 50.0f);
  ASSERT_EQ(c.P("POINT:LABELS").dims.size(), 2u);
  ASSERT_EQ(c.P("POINT:LABELS").dims[1], n);
  std::set<std::string> unique;
  for (int i = 0; i < n; ++i) {
    EXPECT_EQ(c.P("POINT:LABELS").Text(i), markers.markers[std::size_t(i)].name);
    unique.insert(c.P("POINT:LABELS").Text(i));
  }
  EXPECT_EQ(int(unique.size()), n) << "labels must be unique";
  // Joint centres by joint name, Pose2Sim keypoints, three cluster markers per segment.
  for (const char* label : {"LeftForeArm_JC", "Head_JC", "Neck_JC", "RKnee", "LHeel", "Nose", "Head", "Neck", "Hip", "RightLeg_LAT", "Chest_ANT_DIS"})
    EXPECT_TRUE(unique.count(label)) << label;

  // Structure: whole blocks, pointers inside the parameter section, the end marked by a zero offset,
  // the data after the parameters, the rotations after the points.
  EXPECT_EQ(bytes.size() % 512, 0u);
  EXPECT_EQ(c.processor, 84);
  EXPECT_EQ(c.param_block, 2);
  EXPECT_TRUE(c.pointers_inside);
  EXPECT_TRUE(c.last_offset_zero);
  EXPECT_EQ(c.data_start, c.P("POINT:DATA_START").Int());
  EXPECT_EQ(c.data_start, 2 + c.param_blocks);
  const int point_blocks = int((23 * n * 16 + 511) / 512);
  const int rot_start = c.P("ROTATION:DATA_START").Int();
  EXPECT_EQ(rot_start, c.data_start + point_blocks);
  EXPECT_GE(bytes.size(), std::size_t(rot_start - 1) * 512 + std::size_t(23) * clip.joints.size() * 17 * 4);
  EXPECT_EQ(written.rotation_data_start, rot_start);

  // Every point of every frame, millimetres, Z up as the world; the failed frame is missing (-1).
  double worst_mm = 0;
  for (int f = 0; f < 23; ++f) {
    const auto expect = MarkerPositions(clip, markers, clip.frames[std::size_t(f)]);
    for (int i = 0; i < n; ++i) {
      const std::size_t at = std::size_t(c.data_start - 1) * 512 + std::size_t(f * n + i) * 16;
      const float residual = c.F32(at + 12);
      if (f == 7) {
        EXPECT_EQ(residual, -1.0f);
        continue;
      }
      EXPECT_GE(residual, 0.0f);
      for (int k = 0; k < 3; ++k) worst_mm = std::max(worst_mm, std::abs(c.F32(at + 4 * std::size_t(k)) - 1000.0 * expect[std::size_t(i)][k]));
    }
  }
  EXPECT_LT(worst_mm, 1e-3);  // float precision at ~2 m

  // ROTATION: labels are the joints; per frame and segment 16 floats (column-major) and a reliability.
  ASSERT_EQ(c.P("ROTATION:USED").Int(), int(clip.joints.size()));
  EXPECT_EQ(c.P("ROTATION:FRAMES").Int(), 23);
  EXPECT_FLOAT_EQ(c.P("ROTATION:RATE").Float(), 50.0f);
  EXPECT_EQ(c.P("ROTATION:RATIO").Int(), 1);
  double worst_rot = 0, worst_t_mm = 0;
  for (int f = 0; f < 23; ++f) {
    const ClipFrame& cf = clip.frames[std::size_t(f)];
    const auto joints = clip.JointPositions(cf);
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
      EXPECT_EQ(c.P("ROTATION:LABELS").Text(int(j)), clip.joints[j].name);
      const std::size_t at = std::size_t(rot_start - 1) * 512 + (std::size_t(f) * clip.joints.size() + j) * 17 * 4;
      Eigen::Matrix4d M;
      for (int col = 0; col < 4; ++col)
        for (int row = 0; row < 4; ++row) M(row, col) = c.F32(at + 4 * std::size_t(4 * col + row));
      const float reliability = c.F32(at + 64);
      if (f == 7) {
        EXPECT_EQ(reliability, -1.0f);
        continue;
      }
      EXPECT_EQ(reliability, 0.0f);
      const Eigen::Matrix3d R = cf.world_rotation[j].toRotationMatrix() * options.segment_axes[j];
      worst_rot = std::max(worst_rot, (M.topLeftCorner<3, 3>() - R).cwiseAbs().maxCoeff());
      worst_t_mm = std::max(worst_t_mm, (M.topRightCorner<3, 1>() - 1000.0 * joints[j]).cwiseAbs().maxCoeff());
      EXPECT_EQ(M.row(3), Eigen::RowVector4d(0, 0, 0, 1));
    }
  }
  EXPECT_LT(worst_rot, 1e-6);
  EXPECT_LT(worst_t_mm, 1e-3);
}

TEST(C3dExport, WithoutRotationsTheFileEndsAfterThePoints) {
  const AnimationClip clip = HumanoidClip(4, -1);
  C3dOptions o;
  o.write_rotations = false;
  const std::string bytes = C3dBytes(clip, StandardMarkerSet(clip), o);
  const C3dFile c = ReadC3d(bytes);
  EXPECT_EQ(c.params.count("ROTATION:USED"), 0u);
  const std::size_t n = StandardMarkerSet(clip).markers.size();
  EXPECT_EQ(bytes.size(), std::size_t(c.data_start - 1) * 512 + ((4 * n * 16 + 511) / 512) * 512);
}

TEST(C3dExport, RefusesWhatItCannotWrite) {
  AnimationClip clip = HumanoidClip(2, -1);
  MarkerSet bad;
  bad.markers.push_back({"X", 99, Eigen::Vector3d::Zero(), ""});
  EXPECT_THROW(C3dBytes(clip, bad), InputError);
  C3dOptions o;
  o.segment_axes.assign(3, Eigen::Matrix3d::Identity());
  EXPECT_NE(o.Check(clip), "");
  EXPECT_THROW(C3dBytes(clip, StandardMarkerSet(clip), o), InputError);
}

// ---- TRC and MOT -----------------------------------------------------------------------------------

TEST(TrcExport, ParsesWithFramesMarkersRateAndYUpMetres) {
  const AnimationClip clip = HumanoidClip(9, 4);
  const MarkerSet markers = StandardMarkerSet(clip);
  const Trc t = ParseTrc(TrcText(clip, markers, "motion.trc"));
  EXPECT_EQ(t.header.at("DataRate"), "50.00");
  EXPECT_EQ(t.header.at("CameraRate"), "50.00");
  EXPECT_EQ(std::stoi(t.header.at("NumFrames")), 9);
  EXPECT_EQ(std::stoi(t.header.at("NumMarkers")), int(markers.markers.size()));
  EXPECT_EQ(t.header.at("Units"), "m");
  ASSERT_EQ(t.markers.size(), markers.markers.size());
  for (std::size_t i = 0; i < t.markers.size(); ++i) EXPECT_EQ(t.markers[i], markers.markers[i].name);
  ASSERT_EQ(t.rows.size(), 9u);
  double worst = 0;
  for (int f = 0; f < 9; ++f) {
    const auto& row = t.rows[std::size_t(f)];
    ASSERT_EQ(row.size(), 2 + 3 * markers.markers.size()) << "frame " << f;
    EXPECT_EQ(std::stoi(row[0]), f + 1);
    EXPECT_NEAR(std::stod(row[1]), f / 50.0, 1e-9);
    const auto p = MarkerPositions(clip, markers, clip.frames[std::size_t(f)]);
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (f == 4) {
        EXPECT_TRUE(row[2 + 3 * i].empty());  // a failed frame: missing markers
        continue;
      }
      // Y up: (x, y, z)_world -> (x, z, -y).
      const Eigen::Vector3d o(std::stod(row[2 + 3 * i]), std::stod(row[3 + 3 * i]), std::stod(row[4 + 3 * i]));
      worst = std::max(worst, (o - Eigen::Vector3d(p[i].x(), p[i].z(), -p[i].y())).norm());
    }
  }
  EXPECT_LT(worst, 2e-6);
}

TEST(MotExport, HeaderFieldsColumnsAndDegrees) {
  const AnimationClip clip = HumanoidClip(6, 2);
  std::vector<JointAngles> angles;
  for (const ClipFrame& f : clip.frames) {
    if (!f.valid) continue;
    for (const ClipJoint& j : clip.joints) {
      JointAngles a;
      a.frame = f.frame;
      a.joint = j.name;
      const bool hinge = j.name == "LeftForeArm" || j.name == "RightForeArm" || j.name == "LeftLeg" || j.name == "RightLeg";
      a.axes = hinge ? "Y" : "XYZ";
      for (std::size_t k = 0; k < a.axes.size(); ++k) a.degrees.push_back(double(f.frame) + 0.25 * double(k) + double(&j - &clip.joints[0]));
      angles.push_back(a);
    }
  }
  const std::string text = MotText(clip, angles, "motion.mot");
  std::istringstream in(text);
  std::map<std::string, std::string> header;
  std::string line;
  bool ended = false;
  while (std::getline(in, line)) {
    if (line == "endheader") {
      ended = true;
      break;
    }
    const auto eq = line.find('=');
    if (eq != std::string::npos) header[line.substr(0, eq)] = line.substr(eq + 1);
  }
  ASSERT_TRUE(ended);
  EXPECT_EQ(header["inDegrees"], "yes");
  EXPECT_EQ(std::stoi(header["nRows"]), 6);
  std::getline(in, line);
  const std::vector<std::string> columns = SplitTabs(line);
  EXPECT_EQ(std::stoi(header["nColumns"]), int(columns.size()));
  EXPECT_EQ(columns[0], "time");
  EXPECT_EQ(columns[1], "pelvis_tx");
  std::map<std::string, int> col;
  for (std::size_t i = 0; i < columns.size(); ++i) col[columns[i]] = int(i);
  for (const char* c : {"hip_flex_l", "hip_side_r", "knee_flex_l", "elbow_flex_r", "lumbar_twist", "pelvis_flex",
                        "ankle_side_l", "shoulder_twist_r"})
    EXPECT_TRUE(col.count(c)) << c;
  EXPECT_FALSE(col.count("knee_side_l"));  // a hinge has one column
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line))
    if (!line.empty()) rows.push_back(SplitTabs(line));
  ASSERT_EQ(rows.size(), 6u);
  for (int f = 0; f < 6; ++f) {
    ASSERT_EQ(rows[std::size_t(f)].size(), columns.size());
    EXPECT_NEAR(std::stod(rows[std::size_t(f)][0]), f / 50.0, 1e-9);
    if (f == 2) {
      EXPECT_EQ(rows[2][std::size_t(col["hip_flex_l"])], "NaN");
      continue;
    }
    // LeftUpLeg is joint 11; its first axis (X) is "side", its second (Y) "flex".
    EXPECT_NEAR(std::stod(rows[std::size_t(f)][std::size_t(col["hip_flex_l"])]), 100 + f + 0.25 + 11, 1e-6);
    EXPECT_NEAR(std::stod(rows[std::size_t(f)][std::size_t(col["pelvis_ty"])]), clip.frames[std::size_t(f)].root_position.z(), 1e-6);
    EXPECT_NEAR(std::stod(rows[std::size_t(f)][std::size_t(col["pelvis_tz"])]), -clip.frames[std::size_t(f)].root_position.y(), 1e-6);
  }
}

TEST(MarkerSet, ClusterMarkersMoveRigidlyWithTheirSegment) {
  const AnimationClip clip = HumanoidClip(5, -1);
  const MarkerSet set = StandardMarkerSet(clip);
  ASSERT_EQ(set.Check(clip), "");
  const auto rest = set.markers;
  for (const ClipFrame& f : clip.frames) {
    const auto p = MarkerPositions(clip, set, f);
    const auto joints = clip.JointPositions(f);
    for (std::size_t i = 0; i < p.size(); ++i) {
      const int s = rest[i].segment;
      // Distance to the segment's joint centre is the rest distance.
      EXPECT_NEAR((p[i] - joints[std::size_t(s)]).norm(), (rest[i].rest_position - clip.joints[std::size_t(s)].rest_position).norm(), 1e-12);
    }
  }
  // Three non-collinear cluster markers per segment.
  for (const ClipJoint& j : clip.joints) {
    std::vector<Eigen::Vector3d> c;
    for (const VirtualMarker& m : set.markers)
      if (m.name == j.name + "_ANT_PRX" || m.name == j.name + "_ANT_DIS" || m.name == j.name + "_LAT")
        c.push_back(m.rest_position);
    ASSERT_EQ(c.size(), 3u) << j.name;
    EXPECT_GT((c[1] - c[0]).cross(c[2] - c[0]).norm(), 1e-4) << j.name;
  }
}


// ---- The motion filter ------------------------------------------------------------------------------

constexpr double kPi = 3.14159265358979323846;

// The squared magnitude of a digital Butterworth low-pass (bilinear, pre-warped) at f: what one
// forward-backward pass of it multiplies a sine's amplitude by.
double FiltFiltGain(double f, double cutoff, double fs, int order) {
  const double r = std::tan(kPi * f / fs) / std::tan(kPi * cutoff / fs);
  return 1.0 / (1.0 + std::pow(r, 2 * order));
}

// Amplitude and phase of the f-Hz component of x (least squares on the middle half, away from the
// edges): x ~ a sin(wt) + b cos(wt).
std::pair<double, double> SineFit(const std::vector<double>& x, double f, double fs) {
  double ss = 0, cc = 0, sc = 0, xs = 0, xc = 0;
  for (std::size_t i = x.size() / 4; i < 3 * x.size() / 4; ++i) {
    const double s = std::sin(2 * kPi * f * double(i) / fs), c = std::cos(2 * kPi * f * double(i) / fs);
    ss += s * s, cc += c * c, sc += s * c, xs += x[i] * s, xc += x[i] * c;
  }
  const double det = ss * cc - sc * sc;
  const double a = (xs * cc - xc * sc) / det, b = (xc * ss - xs * sc) / det;
  return {std::hypot(a, b), std::atan2(b, a)};
}

TEST(MotionFilter, ButterworthDesignIsScipys) {
  // scipy.signal.butter(4, 0.2): the published coefficients of a 4th-order low-pass at 0.2 Nyquist.
  const IirFilter f = ButterworthLowPass(4, 10.0, 100.0);
  const std::vector<double> b = {0.00482434, 0.01929737, 0.02894606, 0.01929737, 0.00482434};
  const std::vector<double> a = {1.0, -2.36951301, 2.31398841, -1.05466541, 0.18737949};
  ASSERT_EQ(f.b.size(), 5u);
  ASSERT_EQ(f.a.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(f.b[std::size_t(i)], b[std::size_t(i)], 5e-8) << i;
    EXPECT_NEAR(f.a[std::size_t(i)], a[std::size_t(i)], 5e-8) << i;
  }
  EXPECT_THROW(ButterworthLowPass(4, 50.0, 100.0), InputError);  // at Nyquist
  EXPECT_THROW(ButterworthLowPass(0, 5.0, 100.0), InputError);
}

// Sines below, at and above the 6 Hz default cutoff, 60 fps: the amplitude is what |H|^2 says (so
// the pass band is kept, the stop band removed, -6 dB at the cutoff) and the phase is untouched.
TEST(MotionFilter, FrequencyResponseAndZeroPhase) {
  const double fs = 60.0, cutoff = MotionFilterOptions{}.cutoff_hz;
  EXPECT_EQ(cutoff, 6.0);
  const IirFilter f = ButterworthLowPass(4, cutoff, fs);
  for (double hz : {0.5, 1.5, 3.0, 6.0, 9.0, 15.0, 24.0}) {
    std::vector<double> x(360);
    const double phase0 = 0.7;
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.3 + std::sin(2 * kPi * hz * double(i) / fs + phase0);
    std::vector<double> centred = FiltFilt(f, x);
    for (double& v : centred) v -= 0.3;  // the DC offset passes unchanged
    const auto [amp, phase] = SineFit(centred, hz, fs);
    const double expect = FiltFiltGain(hz, cutoff, fs, 4);
    EXPECT_NEAR(amp, expect, 0.01) << hz << " Hz";
    if (expect > 0.1) { EXPECT_NEAR(std::remainder(phase - phase0, 2 * kPi), 0.0, 0.01) << hz << " Hz: a lag"; }
    if (hz <= 3.0) { EXPECT_GT(amp, 0.99) << hz << " Hz"; }
    if (hz >= 15.0) { EXPECT_LT(amp, 0.01) << hz << " Hz"; }
  }
  // A step stays centred on itself: the filtered curve crosses half-way at the step, and the ringing
  // before it mirrors the ringing after it (a causal filter would lag).
  std::vector<double> step(200, 0.0);
  for (std::size_t i = 100; i < step.size(); ++i) step[i] = 1.0;
  const std::vector<double> y = FiltFilt(f, step);
  EXPECT_NEAR(0.5 * (y[99] + y[100]), 0.5, 0.02);
  for (int k = 1; k < 20; ++k) EXPECT_NEAR(y[std::size_t(99 - k)], 1.0 - y[std::size_t(100 + k)], 1e-3) << k;
}

// A spin about a fixed axis past 180 degrees, with noise and the quaternions' signs flipped at
// random: the filtered rotations are unit, sign-continuous, and exactly the filtered angle.
TEST(MotionFilter, RotationsAreFilteredOnTheManifold) {
  const double fs = 60.0;
  const IirFilter f = ButterworthLowPass(4, 6.0, fs);
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::bernoulli_distribution flip(0.5);
  std::vector<double> angle(120);
  std::vector<Eigen::Quaterniond> q;
  for (std::size_t i = 0; i < angle.size(); ++i) {
    angle[i] = 0.2 + 7.0 * double(i) / fs + 0.4 * std::sin(2 * kPi * 1.0 * double(i) / fs) + noise(rng);
    Eigen::Quaterniond r(Eigen::AngleAxisd(angle[i], axis));
    if (flip(rng)) r.coeffs() = -r.coeffs();
    q.push_back(r);
  }
  const std::vector<Eigen::Quaterniond> out = FiltFiltRotations(f, q);
  const std::vector<double> expect = FiltFilt(f, angle);
  ASSERT_EQ(out.size(), q.size());
  double worst = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_NEAR(out[i].norm(), 1.0, 1e-12) << i;
    if (i > 0) { EXPECT_GT(out[i].coeffs().dot(out[i - 1].coeffs()), 0.0) << "sign flip at " << i; }
    const Eigen::Quaterniond want(Eigen::AngleAxisd(expect[i], axis));
    worst = std::max(worst, want.angularDistance(out[i]));
  }
  EXPECT_LT(worst, 1e-9);
  // The noise is reduced: closer to the noiseless angle than the input.
  double raw = 0, filtered = 0;
  for (std::size_t i = 10; i + 10 < out.size(); ++i) {
    const double clean = 0.2 + 7.0 * double(i) / fs + 0.4 * std::sin(2 * kPi * 1.0 * double(i) / fs);
    const Eigen::Quaterniond truth(Eigen::AngleAxisd(clean, axis));
    raw += truth.angularDistance(q[i]), filtered += truth.angularDistance(out[i]);
  }
  EXPECT_LT(filtered, 0.6 * raw);
}

// A clip that moves smoothly, with a 3-frame gap of failed frames and a 40-frame one.
AnimationClip GappedClip() {
  AnimationClip clip;
  clip.fps = 60.0;
  clip.joints.push_back({"Hips", -1, {0, 0, 1}, {}});
  clip.joints.push_back({"Spine", 0, {0, 0, 1.2}, {0, 0, 1.4}});
  for (int i = 0; i < 200; ++i) {
    ClipFrame f;
    f.frame = i;
    const double t = i / clip.fps;
    f.root_position = Eigen::Vector3d(0.5 * t, 0.1 * std::sin(2 * kPi * 0.5 * t), 1.0);
    f.world_rotation = {Eigen::Quaterniond(Eigen::AngleAxisd(0.8 * std::sin(2 * kPi * 0.7 * t), Eigen::Vector3d::UnitZ())),
                        Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * t, Eigen::Vector3d::UnitX()))};
    f.valid = !((i >= 50 && i < 53) || (i >= 120 && i < 160));
    f.status = f.valid ? "ok" : "fit failed";
    if (!f.valid) {  // what the export writes at a failed frame: the rest pose
      f.root_position = Eigen::Vector3d(0, 0, 1);
      f.world_rotation.assign(2, Eigen::Quaterniond::Identity());
    }
    clip.frames.push_back(f);
  }
  return clip;
}

TEST(MotionFilter, ShortGapsAreBridgedOrKept) {
  const AnimationClip clip = GappedClip();
  MotionFilterOptions o;
  o.max_bridge_seconds = 0.25;  // 15 frames: the 3-frame gap is bridged, the 40-frame one is not
  const MotionFilterResult bridged = FilterClip(clip, o);
  EXPECT_EQ(bridged.frames_bridged, 3);
  EXPECT_EQ(bridged.runs_filtered, 2);
  EXPECT_EQ(bridged.frames_invalid, 40);
  EXPECT_EQ(bridged.frames_filtered, 160);
  for (int i = 50; i < 53; ++i) {
    const ClipFrame& g = bridged.clip.frames[std::size_t(i)];
    EXPECT_TRUE(g.valid) << i;
    EXPECT_EQ(g.status.rfind("bridged", 0), 0u) << g.status;
    // Close to the motion that was there (smooth, so interpolation and filtering recover it).
    const double t = i / clip.fps;
    EXPECT_LT((g.root_position - Eigen::Vector3d(0.5 * t, 0.1 * std::sin(2 * kPi * 0.5 * t), 1.0)).norm(), 2e-3) << i;
  }
  for (int i = 120; i < 160; ++i) EXPECT_FALSE(bridged.clip.frames[std::size_t(i)].valid) << i;
  EXPECT_NE(bridged.Summary().find("stays a gap"), std::string::npos) << bridged.Summary();

  o.gaps = GapPolicy::kKeep;
  const MotionFilterResult kept = FilterClip(clip, o);
  EXPECT_EQ(kept.frames_bridged, 0);
  EXPECT_EQ(kept.runs_filtered, 3);
  EXPECT_EQ(kept.frames_invalid, 43);
  for (int i = 50; i < 53; ++i) EXPECT_FALSE(kept.clip.frames[std::size_t(i)].valid) << i;
  // Kept gaps are not filled: the failed frames keep what the clip had there.
  EXPECT_LT((kept.clip.frames[51].root_position - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  // The rest pose written at failed frames never leaks into the filtered valid frames next to them.
  for (const MotionFilterResult* r : {&bridged, &kept})
    for (int i : {49, 53, 119, 160}) {
      const double t = i / clip.fps;
      EXPECT_LT((r->clip.frames[std::size_t(i)].root_position - Eigen::Vector3d(0.5 * t, 0.1 * std::sin(2 * kPi * 0.5 * t), 1.0)).norm(), 2e-3)
          << i;
    }

  // A run too short for the filter's edge padding is left as it was, and said so.
  AnimationClip short_run = clip;
  for (int i = 0; i < 200; ++i) short_run.frames[std::size_t(i)].valid = i >= 10 && i < 18;
  const MotionFilterResult s = FilterClip(short_run, o);
  EXPECT_EQ(s.frames_left_raw, 8);
  EXPECT_EQ(s.runs_filtered, 0);
  EXPECT_NE(s.Summary().find("shorter than"), std::string::npos) << s.Summary();
  EXPECT_LT((s.clip.frames[12].root_position - short_run.frames[12].root_position).norm(), 1e-15);
}

TEST(MotionFilter, OptionsNameTheWrongField) {
  MotionFilterOptions o;
  EXPECT_EQ(o.Check(30.0), "");
  o.cutoff_hz = 15.0;
  EXPECT_NE(o.Check(30.0).find("cutoff"), std::string::npos) << o.Check(30.0);
  EXPECT_THROW(FilterClip(GappedClip(), [] {
                 MotionFilterOptions b;
                 b.cutoff_hz = 30.0;  // Nyquist of 60 fps
                 return b;
               }()),
               InputError);
  o = MotionFilterOptions{};
  o.order = 0;
  EXPECT_NE(o.Check(30.0).find("order"), std::string::npos);
  o = MotionFilterOptions{};
  o.max_bridge_seconds = -1;
  EXPECT_NE(o.Check(30.0).find("max_bridge_seconds"), std::string::npos);
  GapPolicy g;
  EXPECT_TRUE(ParseGapPolicy("keep", &g));
  EXPECT_EQ(g, GapPolicy::kKeep);
  EXPECT_FALSE(ParseGapPolicy("fill", &g));
}


// A one-frame twist of a segment about its own bone and a three-frame jump of the root: replaced by
// interpolation before filtering, so the filtered motion keeps away from them; a fast but smooth
// motion (90 degrees in 6 frames) is not a spike. A poor fit is filtered over like a failed frame
// unless filter_poor is set.
TEST(MotionFilter, SpikesAndPoorFitsAreNotSpreadOverTheirNeighbours) {
  AnimationClip clip;
  clip.fps = 30.0;
  clip.joints.push_back({"Hips", -1, {0, 0, 1}, {}});
  clip.joints.push_back({"LeftArm", 0, {0.2, 0, 1.4}, {0.2, 0, 1.1}});
  auto truth_root = [](int i) { return Eigen::Vector3d(0.01 * i, 0, 1.0); };
  auto truth_arm = [](int i) {
    const double a = i < 30 ? 0.0 : std::min(kPi / 2, (i - 30) * kPi / 12);  // 90 degrees in 6 frames
    return Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()));
  };
  for (int i = 0; i < 60; ++i) {
    ClipFrame f;
    f.frame = i;
    f.root_position = truth_root(i);
    f.world_rotation = {Eigen::Quaterniond::Identity(), truth_arm(i)};
    f.status = "ok";
    clip.frames.push_back(f);
  }
  // Frame 15: the arm twisted 170 degrees about its bone; frames 44-46: the root 8 cm high.
  clip.frames[15].world_rotation[1] = truth_arm(15) * Eigen::Quaterniond(Eigen::AngleAxisd(170 * kPi / 180, Eigen::Vector3d::UnitZ()));
  for (int i = 44; i <= 46; ++i) clip.frames[std::size_t(i)].root_position.z() += 0.08;
  // Frame 50: a poor fit with the arm 40 degrees off.
  clip.frames[50].status = "poor: segment LeftArm matched the hull with only 40% of its points";
  clip.frames[50].world_rotation[1] = truth_arm(50) * Eigen::Quaterniond(Eigen::AngleAxisd(40 * kPi / 180, Eigen::Vector3d::UnitX()));

  const MotionFilterResult r = FilterClip(clip, MotionFilterOptions{});
  EXPECT_EQ(r.rotations_despiked, 1) << r.Summary();
  EXPECT_EQ(r.roots_despiked, 3) << r.Summary();
  EXPECT_EQ(r.frames_poor_dropped, 1);
  EXPECT_EQ(r.frames_bridged, 1);
  EXPECT_TRUE(r.clip.frames[50].valid);
  EXPECT_NE(r.Summary().find("frame 15: 1 spike"), std::string::npos) << r.Summary();
  double worst_deg = 0, worst_m = 0;
  for (int i = 0; i < 60; ++i) {
    const ClipFrame& f = r.clip.frames[std::size_t(i)];
    worst_deg = std::max(worst_deg, f.world_rotation[1].angularDistance(truth_arm(i)) * 180 / kPi);
    worst_m = std::max(worst_m, (f.root_position - truth_root(i)).norm());
  }
  EXPECT_LT(worst_deg, 6.0);  // the filter's own rounding of the 90-degree swing's corners
  EXPECT_LT(worst_m, 2e-3);

  // Without the spike step and with the poor fit used, the same clip is pulled off the truth.
  MotionFilterOptions plain;
  plain.spike_deg = 0;
  plain.spike_m = 0;
  plain.filter_poor = true;
  const MotionFilterResult p = FilterClip(clip, plain);
  EXPECT_EQ(p.rotations_despiked + p.roots_despiked + p.frames_poor_dropped, 0);
  EXPECT_GT(p.clip.frames[14].world_rotation[1].angularDistance(truth_arm(14)) * 180 / kPi, 10.0);
  EXPECT_GT(std::abs(p.clip.frames[45].root_position.z() - 1.0), 0.05);
  EXPECT_GT(p.clip.frames[50].world_rotation[1].angularDistance(truth_arm(50)) * 180 / kPi, 10.0);
}

}  // namespace
}  // namespace hullcap::exporting
