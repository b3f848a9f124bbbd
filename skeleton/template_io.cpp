#include "skeleton/template_io.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cmath>

namespace hullcap {

namespace {

using nlohmann::json;
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr const char* kFormat = "hullcap-template/1";

double Round(double v, double step) { return std::round(v / step) * step; }

json Vec3(const Eigen::Vector3d& v, double step = 1e-6) { return json::array({Round(v.x(), step), Round(v.y(), step), Round(v.z(), step)}); }

// A small reader that names the file and the JSON path of what is wrong.
struct Reader {
  std::string source;
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw InputError(source + ": field '" + field + "' " + what + ".");
  }
  const json& Get(const json& obj, const char* key, const std::string& path) const {
    if (!obj.is_object() || !obj.contains(key)) Fail(path + key, "is missing");
    return obj.at(key);
  }
  double Number(const json& v, const std::string& field) const {
    if (!v.is_number()) Fail(field, "must be a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) Fail(field, "is not finite");
    return d;
  }
  // An integer an int holds (a cast of a larger number is undefined, and no index or count of a
  // template comes near it).
  int Int(const json& v, const std::string& field) const {
    const double d = Number(v, field);
    if (d != std::floor(d) || d < -2147483648.0 || d > 2147483647.0) Fail(field, "must be an integer (within +-2^31)");
    return int(d);
  }
  std::string String(const json& v, const std::string& field) const {
    if (!v.is_string()) Fail(field, "must be a string");
    return v.get<std::string>();
  }
  Eigen::Vector3d Vector3(const json& v, const std::string& field) const {
    if (!v.is_array() || v.size() != 3) Fail(field, "must be an array of 3 numbers");
    return {Number(v[0], field), Number(v[1], field), Number(v[2], field)};
  }
  const json& Array(const json& v, const std::string& field, std::size_t size) const {
    if (!v.is_array()) Fail(field, "must be an array");
    if (v.size() != size) Fail(field, "must have " + std::to_string(size) + " entries, has " + std::to_string(v.size()));
    return v;
  }
};

}  // namespace

std::string TemplateToJson(const BodyTemplate& body) {
  const std::string problem = body.Check();
  if (!problem.empty()) throw InputError("body template: " + problem);
  const KinematicModel& m = body.model;
  json j;
  j["format"] = kFormat;
  const TemplateProvenance& p = body.provenance;
  j["provenance"] = {{"scan_session", p.scan_session}, {"scan_frame", p.scan_frame}, {"builder", p.builder},
                     {"created", p.created},           {"voxel_size", p.voxel_size}, {"performer", p.performer},
                     {"notes", p.notes}};
  j["forward"] = Vec3(body.forward);
  j["up"] = Vec3(body.up);
  json joints = json::array();
  for (int i = 0; i < m.JointCount(); ++i) {
    const JointDefinition& d = m.joint(i);
    json jj;
    jj["name"] = d.name;
    jj["parent"] = d.parent < 0 ? json(nullptr) : json(m.name(d.parent));
    jj["origin"] = Vec3(d.origin);
    json R = json::array();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R.push_back(Round(d.world_from_fixed(r, c), 1e-12));
    jj["world_from_fixed"] = R;
    jj["axes"] = d.axes;
    json lim = json::array();
    for (std::size_t k = 0; k < d.axes.size(); ++k)
      lim.push_back(json::array({Round(d.limits[k].min / kDeg, 1e-9), Round(d.limits[k].max / kDeg, 1e-9)}));
    jj["limits_deg"] = lim;
    jj["bone_length"] = Round(d.bone_length, 1e-7);
    joints.push_back(jj);
  }
  j["joints"] = joints;

  const TemplateSurface& s = body.surface;
  json pos = json::array(), nrm = json::array(), seg = json::array();
  for (int i = 0; i < s.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      pos.push_back(Round(s.positions[i][k], 1e-5));
      nrm.push_back(Round(s.normals[i][k], 1e-4));
    }
    seg.push_back(s.segment[i]);
  }
  j["surface"] = {{"count", s.size()}, {"positions", pos}, {"normals", nrm}, {"segments", seg}};

  if (!body.mesh.empty()) {
    json v = json::array(), t = json::array(), vs = json::array();
    for (const Eigen::Vector3f& x : body.mesh.vertices)
      for (int k = 0; k < 3; ++k) v.push_back(Round(x[k], 1e-5));
    for (const Eigen::Vector3i& tri : body.mesh.triangles)
      for (int k = 0; k < 3; ++k) t.push_back(tri[k]);
    for (int sgi : body.mesh.vertex_segment) vs.push_back(sgi);
    j["mesh"] = {{"vertex_count", body.mesh.vertices.size()}, {"triangle_count", body.mesh.triangles.size()},
                 {"vertices", v}, {"triangles", t}, {"vertex_segments", vs}};
  }
  return j.dump() + "\n";
}

void SaveTemplate(const BodyTemplate& body, const std::string& path) {
  WriteFileAtomically(path, TemplateToJson(body));
}

BodyTemplate ParseTemplate(const std::string& text, const std::string& source) {
  Reader r{source};
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError(source + ": not valid JSON (" + std::string(e.what()) + ").");
  }
  if (!j.is_object()) throw InputError(source + ": a template file must be a JSON object.");
  const std::string format = r.String(r.Get(j, "format", ""), "format");
  if (format != kFormat) r.Fail("format", "is '" + format + "', expected '" + kFormat + "'");

  BodyTemplate body;
  if (j.contains("provenance") && j["provenance"].is_object()) {
    const json& p = j["provenance"];
    TemplateProvenance& o = body.provenance;
    if (p.contains("scan_session")) o.scan_session = r.String(p["scan_session"], "provenance.scan_session");
    if (p.contains("scan_frame")) o.scan_frame = r.Int(p["scan_frame"], "provenance.scan_frame");
    if (p.contains("builder")) o.builder = r.String(p["builder"], "provenance.builder");
    if (p.contains("created")) o.created = r.String(p["created"], "provenance.created");
    if (p.contains("voxel_size")) o.voxel_size = r.Number(p["voxel_size"], "provenance.voxel_size");
    if (p.contains("performer")) o.performer = r.String(p["performer"], "provenance.performer");
    if (p.contains("notes")) o.notes = r.String(p["notes"], "provenance.notes");
  }
  if (j.contains("forward")) body.forward = r.Vector3(j["forward"], "forward");
  if (j.contains("up")) body.up = r.Vector3(j["up"], "up");

  const json& joints = r.Get(j, "joints", "");
  if (!joints.is_array() || joints.empty()) r.Fail("joints", "must be a non-empty array");
  std::vector<JointDefinition> defs;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const json& jj = joints[i];
    const std::string at = "joints[" + std::to_string(i) + "].";
    JointDefinition d;
    d.name = r.String(r.Get(jj, "name", at), at + "name");
    const json& parent = r.Get(jj, "parent", at);
    if (parent.is_null()) {
      d.parent = -1;
    } else {
      const std::string pname = r.String(parent, at + "parent");
      d.parent = -2;
      for (std::size_t k = 0; k < defs.size(); ++k)
        if (defs[k].name == pname) d.parent = int(k);
      if (d.parent == -2) r.Fail(at + "parent", "names '" + pname + "', which is not a joint listed before it");
    }
    d.origin = r.Vector3(r.Get(jj, "origin", at), at + "origin");
    const json& R = r.Array(r.Get(jj, "world_from_fixed", at), at + "world_from_fixed", 9);
    for (int k = 0; k < 9; ++k) d.world_from_fixed(k / 3, k % 3) = r.Number(R[k], at + "world_from_fixed");
    d.axes = r.String(r.Get(jj, "axes", at), at + "axes");
    if (d.axes.empty() || d.axes.size() > 3) r.Fail(at + "axes", "must be 1 to 3 letters of XYZ");
    const json& lim = r.Array(r.Get(jj, "limits_deg", at), at + "limits_deg", d.axes.size());
    for (std::size_t k = 0; k < d.axes.size(); ++k) {
      const json& pair = r.Array(lim[k], at + "limits_deg", 2);
      d.limits[k].min = r.Number(pair[0], at + "limits_deg") * kDeg;
      d.limits[k].max = r.Number(pair[1], at + "limits_deg") * kDeg;
    }
    d.bone_length = r.Number(r.Get(jj, "bone_length", at), at + "bone_length");
    defs.push_back(d);
  }
  body.model = KinematicModel::Build(std::move(defs), source);

  const json& s = r.Get(j, "surface", "");
  const json& count_json = r.Get(s, "count", "surface.");
  const int count = r.Int(count_json, "surface.count");
  if (count < 0) r.Fail("surface.count", "must be a non-negative integer");
  const std::size_t n = std::size_t(count);
  const json& pos = r.Array(r.Get(s, "positions", "surface."), "surface.positions", 3 * n);
  const json& nrm = r.Array(r.Get(s, "normals", "surface."), "surface.normals", 3 * n);
  const json& seg = r.Array(r.Get(s, "segments", "surface."), "surface.segments", n);
  body.surface.positions.resize(n);
  body.surface.normals.resize(n);
  body.surface.segment.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      body.surface.positions[i][k] = float(r.Number(pos[3 * i + k], "surface.positions"));
      body.surface.normals[i][k] = float(r.Number(nrm[3 * i + k], "surface.normals"));
    }
    const float len = body.surface.normals[i].norm();
    if (len < 0.5f) r.Fail("surface.normals", "entry " + std::to_string(i) + " is not a unit vector");
    body.surface.normals[i] /= len;
    body.surface.segment[i] = r.Int(seg[i], "surface.segments");
  }

  if (j.contains("mesh") && !j["mesh"].is_null()) {
    const json& mj = j["mesh"];
    const json& v = r.Get(mj, "vertices", "mesh.");
    const json& t = r.Get(mj, "triangles", "mesh.");
    if (!v.is_array() || v.size() % 3) r.Fail("mesh.vertices", "must be an array of 3 numbers per vertex");
    if (!t.is_array() || t.size() % 3) r.Fail("mesh.triangles", "must be an array of 3 indices per triangle");
    for (std::size_t i = 0; i < v.size(); i += 3)
      body.mesh.vertices.emplace_back(float(r.Number(v[i], "mesh.vertices")), float(r.Number(v[i + 1], "mesh.vertices")),
                                      float(r.Number(v[i + 2], "mesh.vertices")));
    for (std::size_t i = 0; i < t.size(); i += 3)
      body.mesh.triangles.emplace_back(r.Int(t[i], "mesh.triangles"), r.Int(t[i + 1], "mesh.triangles"),
                                       r.Int(t[i + 2], "mesh.triangles"));
    if (mj.contains("vertex_segments")) {
      const json& vs = mj["vertex_segments"];
      if (!vs.is_array()) r.Fail("mesh.vertex_segments", "must be an array");
      for (const json& x : vs) body.mesh.vertex_segment.push_back(r.Int(x, "mesh.vertex_segments"));
    }
  }
  const std::string problem = body.Check();
  if (!problem.empty()) throw InputError(source + ": " + problem);
  return body;
}

BodyTemplate LoadTemplate(const std::string& path) { return ParseTemplate(ReadFile(path), path); }

}  // namespace hullcap
