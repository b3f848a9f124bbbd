// The Pose2Sim / Anipose calibration TOML: see rig_interchange.h. Parsed with toml++.
#include "common/atomic_file.h"
#include "rigs/calibration/rig_interchange.h"
#include "common/input_error.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <sstream>
#include <tuple>

namespace hullcap {

namespace {
std::vector<double> Numbers(const toml::node* node, const std::string& where) {
  std::vector<double> out;
  if (!node) throw InputError(where + " is missing");
  if (const auto* v = node->as_floating_point()) return {v->get()};
  if (const auto* v = node->as_integer()) return {double(v->get())};
  const toml::array* arr = node->as_array();
  if (!arr) throw InputError(where + " is not a number array");
  for (const toml::node& e : *arr) {
    const std::vector<double> part = Numbers(&e, where);
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}

// "cam_2" before "cam_10": compare by the trailing number when both keys end in one. The digits are
// compared as text (shorter without leading zeros is smaller), so a key of any length sorts.
bool NaturalLess(const std::string& a, const std::string& b) {
  auto split = [](const std::string& s) {
    std::size_t i = s.size();
    while (i > 0 && std::isdigit(static_cast<unsigned char>(s[i - 1]))) --i;
    std::string digits = s.substr(i);
    digits.erase(0, std::min(digits.find_first_not_of('0'), digits.size() - (digits.empty() ? 0 : 1)));
    return std::make_tuple(s.substr(0, i), i < s.size(), digits.size(), digits);
  };
  const auto pa = split(a), pb = split(b);
  if (std::get<0>(pa) != std::get<0>(pb)) return a < b;
  return std::make_tuple(std::get<1>(pa), std::get<2>(pa), std::get<3>(pa)) <
         std::make_tuple(std::get<1>(pb), std::get<2>(pb), std::get<3>(pb));
}

std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
}  // namespace

RigImport ImportCalibrationToml(const std::string& path, const RigImportOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("import options: " + err);
  toml::table doc;
  try {
    doc = toml::parse(ReadFile(path), path);
  } catch (const toml::parse_error& e) {
    std::ostringstream ss;
    ss << path << ": not valid TOML (" << e.description() << " at line " << e.source().begin.line << ")";
    throw InputError(ss.str());
  }
  std::vector<std::string> keys;
  for (const auto& [key, node] : doc)
    if (node.is_table() && node.as_table()->contains("matrix")) keys.emplace_back(key.str());
  std::sort(keys.begin(), keys.end(), NaturalLess);
  Rig rig;
  for (const std::string& key : keys) {
    const toml::table& t = *doc[key].as_table();
    const std::string at = path + ": [" + key + "]";
    Camera cam;
    cam.name = t["name"].value_or(key);
    if (t["fisheye"].value_or(false))
      throw InputError(at + " is a fisheye camera; only the pinhole model with OpenCV distortion is supported");
    const std::vector<double> size = Numbers(t.get("size"), at + " field 'size'");
    const std::vector<double> K = Numbers(t.get("matrix"), at + " field 'matrix'");
    const std::vector<double> d = Numbers(t.get("distortions"), at + " field 'distortions'");
    const std::vector<double> r = Numbers(t.get("rotation"), at + " field 'rotation'");
    const std::vector<double> tr = Numbers(t.get("translation"), at + " field 'translation'");
    if (size.size() != 2) throw InputError(at + ": 'size' must be [width, height]");
    if (K.size() != 9) throw InputError(at + ": 'matrix' must be 3x3");
    if (d.size() < 4 || d.size() > 5) throw InputError(at + ": 'distortions' must have 4 or 5 values (k1 k2 p1 p2 [k3])");
    if (r.size() != 3) throw InputError(at + ": 'rotation' must be a Rodrigues vector of 3 values");
    if (tr.size() != 3) throw InputError(at + ": 'translation' must have 3 values");
    cam.width = int(std::lround(size[0]));
    cam.height = int(std::lround(size[1]));
    for (int i = 0; i < 9; ++i) cam.K(i / 3, i % 3) = K[i];
    for (std::size_t i = 0; i < d.size(); ++i) cam.dist[i] = d[i];
    cam.cam_from_world_R = RotationFromRodrigues({r[0], r[1], r[2]});
    cam.cam_from_world_t = Eigen::Vector3d(tr[0], tr[1], tr[2]);
    rig.cameras.push_back(cam);
  }
  if (rig.cameras.empty()) throw InputError(path + ": no [cam_...] tables with a 'matrix' field");
  return FinishImportedRig(rig, o, "m", path, {});
}

void ExportCalibrationToml(const Rig& rig, const std::string& path) {
  std::ostringstream out;
  int index = 1;
  for (const Camera& c : rig.cameras) {
    char key[32];
    std::snprintf(key, sizeof key, "cam_%02d", index++);
    out << "[" << key << "]\n";
    out << "name = \"" << c.name << "\"\n";
    out << "size = [ " << Num(c.width) << ", " << Num(c.height) << "]\n";
    out << "matrix = [";
    for (int r = 0; r < 3; ++r)
      out << (r ? ", " : " ") << "[ " << Num(c.K(r, 0)) << ", " << Num(c.K(r, 1)) << ", " << Num(c.K(r, 2)) << "]";
    out << "]\n";
    // Pose2Sim writes four coefficients; the fifth (k3) is added when it is not zero.
    out << "distortions = [ " << Num(c.dist[0]) << ", " << Num(c.dist[1]) << ", " << Num(c.dist[2]) << ", "
        << Num(c.dist[3]) << (c.dist[4] != 0 ? ", " + Num(c.dist[4]) : std::string()) << "]\n";
    const Eigen::Vector3d r = RodriguesFromRotation(c.cam_from_world_R);
    out << "rotation = [ " << Num(r.x()) << ", " << Num(r.y()) << ", " << Num(r.z()) << "]\n";
    const Eigen::Vector3d& t = c.cam_from_world_t;
    out << "translation = [ " << Num(t.x()) << ", " << Num(t.y()) << ", " << Num(t.z()) << "]\n";
    out << "fisheye = false\n\n";
  }
  out << "[metadata]\nadjusted = false\nerror = 0.0\n";
  WriteFileAtomically(path, out.str());
}

}  // namespace hullcap
