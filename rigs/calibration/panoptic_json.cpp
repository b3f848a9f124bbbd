// The CMU Panoptic Studio calibration JSON: see rig_interchange.h.
#include "common/atomic_file.h"
#include "rigs/calibration/rig_interchange.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

namespace hullcap {

namespace {
// Reads a row-major matrix given as nested arrays ([[..],[..]]) or flat.
std::vector<double> Flatten(const nlohmann::json& j, const std::string& where) {
  std::vector<double> out;
  if (j.is_number()) {
    out.push_back(j.get<double>());
    return out;
  }
  if (!j.is_array()) throw InputError(where + " is not a number array");
  for (const auto& e : j) {
    const std::vector<double> part = Flatten(e, where);
    out.insert(out.end(), part.begin(), part.end());
  }
  return out;
}
}  // namespace

RigImport ImportPanoptic(const std::string& path, const RigImportOptions& o) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("import options: " + err);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("cameras") || !doc["cameras"].is_array())
    throw InputError(path + ": no array 'cameras' (a Panoptic calibration file has one)");
  Rig rig;
  int index = 0;
  for (const auto& jc : doc["cameras"]) {
    const std::string where = path + ": camera " + std::to_string(index++);
    if (!jc.is_object()) throw InputError(where + " is not an object");
    const std::string type = jc.value("type", std::string());
    if (!o.panoptic_type.empty() && type != o.panoptic_type) continue;
    auto need = [&](const char* key) -> const nlohmann::json& {
      if (!jc.contains(key)) throw InputError(where + " has no field '" + key + "'");
      return jc[key];
    };
    Camera cam;
    try {
      cam.name = need("name").get<std::string>();
    } catch (const nlohmann::json::exception&) {
      throw InputError(where + ": 'name' must be a string");
    }
    const std::string at = path + ": camera " + cam.name;
    const std::vector<double> K = Flatten(need("K"), at + " field 'K'");
    const std::vector<double> R = Flatten(need("R"), at + " field 'R'");
    const std::vector<double> t = Flatten(need("t"), at + " field 't'");
    const std::vector<double> d = Flatten(need("distCoef"), at + " field 'distCoef'");
    const std::vector<double> res = Flatten(need("resolution"), at + " field 'resolution'");
    if (K.size() != 9) throw InputError(at + ": 'K' must be 3x3");
    if (R.size() != 9) throw InputError(at + ": 'R' must be 3x3");
    if (t.size() != 3) throw InputError(at + ": 't' must have 3 values");
    if (d.size() < 4 || d.size() > 5) throw InputError(at + ": 'distCoef' must have 4 or 5 values (k1 k2 p1 p2 [k3])");
    if (res.size() != 2) throw InputError(at + ": 'resolution' must be [width, height]");
    for (int i = 0; i < 9; ++i) cam.K(i / 3, i % 3) = K[i], cam.cam_from_world_R(i / 3, i % 3) = R[i];
    cam.cam_from_world_t = Eigen::Vector3d(t[0], t[1], t[2]);
    for (std::size_t i = 0; i < d.size(); ++i) cam.dist[i] = d[i];
    cam.width = int(res[0]), cam.height = int(res[1]);
    rig.cameras.push_back(cam);
  }
  if (rig.cameras.empty())
    throw InputError(path + ": no cameras" + (o.panoptic_type.empty() ? "" : " of type '" + o.panoptic_type + "'"));
  return FinishImportedRig(rig, o, "cm", path, {});
}

void ExportPanoptic(const Rig& rig, const std::string& path) {
  nlohmann::ordered_json doc;
  doc["calibDataSource"] = "hullcap " + rig.name;
  nlohmann::ordered_json cams = nlohmann::ordered_json::array();
  int node = 0;
  for (const Camera& c : rig.cameras) {
    nlohmann::ordered_json j;
    j["name"] = c.name;
    j["type"] = "hd";
    j["resolution"] = {c.width, c.height};
    j["panel"] = 0;
    j["node"] = node++;
    j["K"] = {{c.K(0, 0), c.K(0, 1), c.K(0, 2)}, {c.K(1, 0), c.K(1, 1), c.K(1, 2)}, {c.K(2, 0), c.K(2, 1), c.K(2, 2)}};
    j["distCoef"] = {c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]};
    const Eigen::Matrix3d& R = c.cam_from_world_R;
    j["R"] = {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}};
    const Eigen::Vector3d t_cm = 100.0 * c.cam_from_world_t;
    j["t"] = {{t_cm.x()}, {t_cm.y()}, {t_cm.z()}};
    cams.push_back(j);
  }
  doc["cameras"] = cams;
  WriteFileAtomically(path, doc.dump(1) + "\n");
}

}  // namespace hullcap
