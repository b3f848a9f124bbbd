#include "rigs/rig_io.h"

#include "common/atomic_file.h"
#include "common/contained_path.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <set>
#include <sstream>

namespace hullcap {
namespace {

using nlohmann::json;

[[noreturn]] void Fail(const std::string& source, const std::string& where, const std::string& what) {
  throw InputError("rig file '" + source + "'" + (where.empty() ? "" : ", " + where) + ": " + what);
}

std::string CameraWhere(int index, const std::string& name) {
  return "camera " + std::to_string(index) + (name.empty() ? "" : " ('" + name + "')");
}

const json& Field(const json& obj, const char* key, const std::string& source, const std::string& where) {
  if (!obj.is_object()) Fail(source, where, "expected a JSON object");
  auto it = obj.find(key);
  if (it == obj.end()) Fail(source, where, std::string("missing field '") + key + "'");
  return *it;
}

std::vector<double> Numbers(const json& obj, const char* key, std::size_t count, const std::string& source,
                            const std::string& where) {
  const json& v = Field(obj, key, source, where);
  if (!v.is_array() || v.size() != count)
    Fail(source, where, std::string("field '") + key + "' must be an array of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (const json& e : v) {
    if (!e.is_number()) Fail(source, where, std::string("field '") + key + "' holds a value that is not a number");
    out.push_back(e.get<double>());
    if (!std::isfinite(out.back())) Fail(source, where, std::string("field '") + key + "' holds a non-finite number");
  }
  return out;
}

std::string String(const json& obj, const char* key, const std::string& source, const std::string& where) {
  const json& v = Field(obj, key, source, where);
  if (!v.is_string()) Fail(source, where, std::string("field '") + key + "' must be a string");
  return v.get<std::string>();
}

int Integer(const json& obj, const char* key, const std::string& source, const std::string& where) {
  const json& v = Field(obj, key, source, where);
  if (!v.is_number_integer()) Fail(source, where, std::string("field '") + key + "' must be an integer");
  return v.get<int>();
}

}  // namespace

void ValidateRig(const Rig& rig, const std::string& source) {
  const CaptureVolume& vol = rig.capture_volume;
  if (!((vol.max.array() > vol.min.array()).all()))
    Fail(source, "field 'capture_volume'", "max must be greater than min on every axis");
  if (rig.cameras.empty()) Fail(source, "field 'cameras'", "the rig has no cameras");
  std::set<std::string> names, serials;
  for (int i = 0; i < rig.CameraCount(); ++i) {
    const Camera& c = rig.cameras[i];
    const std::string where = CameraWhere(i, c.name);
    if (c.name.empty()) Fail(source, where + ", field 'name'", "the name is empty");
    if (!IsSafeFileName(c.name))
      Fail(source, where + ", field 'name'",
           "the name becomes a folder name and must not be '.' or '..' nor hold '/', '\\', ':' or control characters");
    if (!names.insert(c.name).second) Fail(source, where + ", field 'name'", "another camera has the same name");
    if (!c.serial.empty() && !serials.insert(c.serial).second)
      Fail(source, where + ", field 'serial'", "another camera has the same serial '" + c.serial + "'");
    if (c.width <= 0 || c.height <= 0)
      Fail(source, where + ", field 'width'/'height'", "the image size must be positive");
    if (!(c.K(0, 0) > 0.0) || !(c.K(1, 1) > 0.0))
      Fail(source, where + ", field 'K'", "the focal lengths fx and fy must be positive");
    if (c.K(1, 0) != 0.0 || c.K(2, 0) != 0.0 || c.K(2, 1) != 0.0 || c.K(2, 2) != 1.0)
      Fail(source, where + ", field 'K'", "K must have the form [fx s cx; 0 fy cy; 0 0 1]");
    if (c.cx() < 0 || c.cx() > c.width || c.cy() < 0 || c.cy() > c.height)
      Fail(source, where + ", field 'K'", "the principal point lies outside the image");
    const Eigen::Matrix3d& R = c.cam_from_world_R;
    const double orth = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (!(orth < 1e-6) || !(std::abs(R.determinant() - 1.0) < 1e-6)) {
      std::ostringstream ss;
      ss << "R is not a rotation (|R R^T - I| = " << orth << ", det R = " << R.determinant() << ")";
      Fail(source, where + ", field 'R'", ss.str());
    }
    if (VisibleVolumeFraction(c, vol, 5) <= 0.0)
      Fail(source, where, "the camera sees none of the capture volume (check R, t and the capture volume)");
  }
}

std::vector<std::string> OrthonormaliseRotations(Rig* rig, const std::string& source, double tolerance) {
  std::vector<std::string> notes;
  for (int i = 0; i < rig->CameraCount(); ++i) {
    Camera& c = rig->cameras[std::size_t(i)];
    Eigen::Matrix3d& R = c.cam_from_world_R;
    if (!R.allFinite()) continue;
    const double off = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    // Floating-point noise (a rotation computed in double) is left exactly as it is.
    if (!(off > 1e-9) || !(off < tolerance) || !(R.determinant() > 0)) continue;
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Matrix3d Q = svd.matrixU() * svd.matrixV().transpose();
    if (!(Q.determinant() > 0)) continue;
    const double change = (Q - R).cwiseAbs().maxCoeff();
    R = Q;
    std::ostringstream ss;
    ss << source << ", " << CameraWhere(i, c.name) << ": R was made exactly orthonormal (it was off by " << off
       << ", the largest entry changed by " << change << ": rounding in the file)";
    notes.push_back(ss.str());
  }
  return notes;
}

Rig ParseRig(const std::string& text, const std::string& source, std::vector<std::string>* notes) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    Fail(source, "", std::string("not valid JSON (") + e.what() + ")");
  }
  Rig rig;
  const std::string format = String(doc, "format", source, "");
  if (format != "hullcap-rig/1") Fail(source, "field 'format'", "expected \"hullcap-rig/1\", found \"" + format + "\"");
  rig.name = String(doc, "name", source, "");
  const json& vol = Field(doc, "capture_volume", source, "");
  const auto mn = Numbers(vol, "min", 3, source, "field 'capture_volume'");
  const auto mx = Numbers(vol, "max", 3, source, "field 'capture_volume'");
  rig.capture_volume.min = {mn[0], mn[1], mn[2]};
  rig.capture_volume.max = {mx[0], mx[1], mx[2]};
  const json& cams = Field(doc, "cameras", source, "");
  if (!cams.is_array()) Fail(source, "field 'cameras'", "must be an array");
  for (std::size_t i = 0; i < cams.size(); ++i) {
    const json& jc = cams[i];
    std::string where = CameraWhere(int(i), "");
    Camera c;
    c.name = String(jc, "name", source, where);
    where = CameraWhere(int(i), c.name);
    if (jc.contains("serial")) c.serial = String(jc, "serial", source, where);
    c.width = Integer(jc, "width", source, where);
    c.height = Integer(jc, "height", source, where);
    const auto K = Numbers(jc, "K", 9, source, where);
    const auto d = Numbers(jc, "dist", 5, source, where);
    const auto R = Numbers(jc, "R", 9, source, where);
    const auto t = Numbers(jc, "t", 3, source, where);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) {
        c.K(r, k) = K[3 * r + k];
        c.cam_from_world_R(r, k) = R[3 * r + k];
      }
    for (int k = 0; k < 5; ++k) c.dist[k] = d[k];
    c.cam_from_world_t = {t[0], t[1], t[2]};
    rig.cameras.push_back(c);
  }
  std::vector<std::string> corrected = OrthonormaliseRotations(&rig, source);
  ValidateRig(rig, source);
  if (notes) notes->insert(notes->end(), corrected.begin(), corrected.end());
  return rig;
}

Rig LoadRig(const std::string& path, std::vector<std::string>* notes) {
  std::string text;
  try {
    text = ReadFile(path);
  } catch (const InputError&) {
    throw InputError("rig file '" + path + "' cannot be read (does it exist?)");
  }
  return ParseRig(text, path, notes);
}

std::string RigToJson(const Rig& rig) {
  json doc;
  doc["format"] = "hullcap-rig/1";
  doc["name"] = rig.name;
  const auto& v = rig.capture_volume;
  doc["capture_volume"] = {{"min", {v.min.x(), v.min.y(), v.min.z()}}, {"max", {v.max.x(), v.max.y(), v.max.z()}}};
  json cams = json::array();
  for (const Camera& c : rig.cameras) {
    json jc;
    jc["name"] = c.name;
    jc["serial"] = c.serial;
    jc["width"] = c.width;
    jc["height"] = c.height;
    json K = json::array(), R = json::array();
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) {
        K.push_back(c.K(r, k));
        R.push_back(c.cam_from_world_R(r, k));
      }
    jc["K"] = K;
    jc["dist"] = {c.dist[0], c.dist[1], c.dist[2], c.dist[3], c.dist[4]};
    jc["R"] = R;
    jc["t"] = {c.cam_from_world_t.x(), c.cam_from_world_t.y(), c.cam_from_world_t.z()};
    cams.push_back(jc);
  }
  doc["cameras"] = cams;
  return doc.dump(2) + "\n";
}

void SaveRig(const Rig& rig, const std::string& path) { WriteFileAtomically(path, RigToJson(rig)); }

}  // namespace hullcap
