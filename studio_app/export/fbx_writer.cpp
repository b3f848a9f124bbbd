#include "studio_app/export/fbx_writer.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "studio_app/export/bone_frames.h"

#include <cmath>
#include <cstring>
#include <map>

namespace hullcap::exporting {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr std::int64_t kTicksPerSecond = 46186158000LL;  // FBX time unit

// ---- The binary node format: a tree of named records with typed properties. ----
struct Prop {
  char type;
  std::vector<std::uint8_t> data;
};

template <typename T>
void Append(std::vector<std::uint8_t>* out, T v) {
  const std::size_t at = out->size();
  out->resize(at + sizeof(T));
  std::memcpy(out->data() + at, &v, sizeof(T));
}

struct Node {
  std::string name;
  std::vector<Prop> props;
  std::vector<Node> children;
  bool force_sentinel = false;

  Node& I(std::int32_t v) { return Scalar('I', v); }
  Node& L(std::int64_t v) { return Scalar('L', v); }
  Node& D(double v) { return Scalar('D', v); }
  Node& F(float v) { return Scalar('F', v); }
  Node& C(bool v) { return Scalar('C', std::uint8_t(v ? 1 : 0)); }
  Node& S(const std::string& s) {
    Prop p{'S', {}};
    Append(&p.data, std::uint32_t(s.size()));
    p.data.insert(p.data.end(), s.begin(), s.end());
    props.push_back(std::move(p));
    return *this;
  }
  Node& R(const std::vector<std::uint8_t>& raw) {
    Prop p{'R', {}};
    Append(&p.data, std::uint32_t(raw.size()));
    p.data.insert(p.data.end(), raw.begin(), raw.end());
    props.push_back(std::move(p));
    return *this;
  }
  template <typename T>
  Node& Array(char type, const std::vector<T>& v) {
    Prop p{type, {}};
    Append(&p.data, std::uint32_t(v.size()));
    Append(&p.data, std::uint32_t(0));  // encoding: raw
    Append(&p.data, std::uint32_t(v.size() * sizeof(T)));
    const std::size_t at = p.data.size();
    p.data.resize(at + v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(p.data.data() + at, v.data(), v.size() * sizeof(T));
    props.push_back(std::move(p));
    return *this;
  }
  Node& Child(const std::string& child_name) {
    children.push_back(Node{child_name, {}, {}, false});
    return children.back();
  }

 private:
  template <typename T>
  Node& Scalar(char type, T v) {
    Prop p{type, {}};
    Append(&p.data, v);
    props.push_back(std::move(p));
    return *this;
  }
};

// FBX 7.4: 32-bit offsets; a record with children (or without properties) ends with 13 zero bytes.
void WriteNode(const Node& n, std::vector<std::uint8_t>* out) {
  const std::size_t start = out->size();
  Append(out, std::uint32_t(0));  // end offset, patched below
  Append(out, std::uint32_t(n.props.size()));
  std::uint32_t prop_len = 0;
  for (const Prop& p : n.props) prop_len += std::uint32_t(1 + p.data.size());
  Append(out, prop_len);
  out->push_back(std::uint8_t(n.name.size()));
  out->insert(out->end(), n.name.begin(), n.name.end());
  for (const Prop& p : n.props) {
    out->push_back(std::uint8_t(p.type));
    out->insert(out->end(), p.data.begin(), p.data.end());
  }
  for (const Node& c : n.children) WriteNode(c, out);
  if (!n.children.empty() || n.props.empty() || n.force_sentinel) out->insert(out->end(), 13, 0);
  const std::uint32_t end = std::uint32_t(out->size());
  std::memcpy(out->data() + start, &end, 4);
}

// Properties70 entries: P "name", "type", "label", "flags", values...
Node& P(Node& props70, const std::string& name, const std::string& type, const std::string& label,
        const std::string& flags) {
  return props70.Child("P").S(name).S(type).S(label).S(flags);
}
void PVec(Node& p70, const std::string& name, const std::string& type, const Eigen::Vector3d& v) {
  P(p70, name, type, "", "A").D(v.x()).D(v.y()).D(v.z());
}

std::string ObjectName(const std::string& name, const std::string& cls) {
  std::string s = name;
  s.push_back('\0');
  s.push_back('\x01');
  return s + cls;
}

// World (Z up, metres) to FBX (Y up, centimetres).
Eigen::Matrix3d FbxFromWorld() {
  Eigen::Matrix3d C;
  C << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return C;
}

std::vector<double> ColumnMajor(const Eigen::Matrix4d& M) {
  std::vector<double> v;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) v.push_back(M(r, c));
  return v;
}

Eigen::Vector3d Unwrapped(const Eigen::Vector3d& e, const Eigen::Vector3d& previous) {
  Eigen::Vector3d out = e;
  for (int k = 0; k < 3; ++k) out[k] += 360.0 * std::round((previous[k] - e[k]) / 360.0);
  return out;
}

}  // namespace

Eigen::Vector3d EulerXYZDegrees(const Eigen::Matrix3d& R) {
  const double sb = std::clamp(-R(2, 0), -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-10) {
    a = std::atan2(R(2, 1), R(2, 2));
    c = std::atan2(R(1, 0), R(0, 0));
  } else {  // gimbal lock: all of the turn about X
    a = std::atan2(-R(1, 2), R(1, 1));
    c = 0.0;
  }
  return {a * kRadToDeg, b * kRadToDeg, c * kRadToDeg};
}

std::string FbxOptions::Check() const {
  if (mesh_name.empty()) return "mesh_name must not be empty";
  if (armature_name.empty()) return "armature_name must not be empty";
  if (armature_name == mesh_name) return "armature_name and mesh_name must differ";
  return "";
}

std::vector<std::uint8_t> FbxBytes(const AnimationClip& clip, const SkinnedMesh* mesh, const FbxOptions& options,
                                   FbxResult* result) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("cannot write FBX: " + err);
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write FBX: " + err);
  if (clip.frames.empty()) throw InputError("cannot write FBX: the clip has no frames.");
  const int n = int(clip.joints.size());
  const bool with_mesh = mesh && !mesh->empty();
  if (with_mesh)
    if (const std::string err = mesh->Check(n); !err.empty()) throw InputError("cannot write FBX: the avatar mesh: " + err);
  const Eigen::Matrix3d C = FbxFromWorld();
  std::vector<Eigen::Matrix3d> rest = BoneRestFrames(clip);
  for (Eigen::Matrix3d& R : rest) R = C * R;
  auto cm = [&](const Eigen::Vector3d& world) -> Eigen::Vector3d { return 100.0 * (C * world); };
  std::vector<Eigen::Matrix4d> bind(std::size_t(n), Eigen::Matrix4d::Identity());  // global rest placement, cm
  for (int j = 0; j < n; ++j) {
    bind[std::size_t(j)].topLeftCorner<3, 3>() = rest[std::size_t(j)];
    bind[std::size_t(j)].topRightCorner<3, 1>() = cm(clip.joints[std::size_t(j)].rest_position);
  }
  const std::size_t frames = clip.frames.size();
  const std::int64_t stop = std::int64_t(std::llround(double(frames - 1) / clip.fps * double(kTicksPerSecond)));

  std::int64_t next_id = 100000;
  auto new_id = [&] { return next_id++; };
  std::vector<std::int64_t> model_id(static_cast<std::size_t>(n)), attr_id(static_cast<std::size_t>(n));
  for (int j = 0; j < n; ++j) {
    model_id[std::size_t(j)] = new_id();
    attr_id[std::size_t(j)] = new_id();
  }
  const std::int64_t armature_id = new_id(), armature_attr_id = new_id();
  const std::int64_t mesh_model_id = new_id(), geometry_id = new_id(), material_id = new_id(), skin_id = new_id(),
                     pose_id = new_id(), stack_id = new_id(), layer_id = new_id();

  std::vector<Node> top;
  {
    Node& h = top.emplace_back(Node{"FBXHeaderExtension", {}, {}, false});
    h.Child("FBXHeaderVersion").I(1003);
    h.Child("FBXVersion").I(7400);
    h.Child("EncryptionType").I(0);
    Node& ts = h.Child("CreationTimeStamp");
    ts.Child("Version").I(1000);
    for (const char* f : {"Year", "Month", "Day", "Hour", "Minute", "Second", "Millisecond"})
      ts.Child(f).I(std::string(f) == "Year" ? 2000 : std::string(f) == "Month" || std::string(f) == "Day" ? 1 : 0);
    h.Child("Creator").S("hullcap");
  }
  top.push_back(Node{"FileId", {}, {}, false});
  top.back().R(std::vector<std::uint8_t>{0x28, 0xb3, 0x2a, 0xeb, 0xb6, 0x24, 0xcc, 0xc2, 0xbf, 0xc8, 0xb0, 0x2a, 0xa9, 0x2b, 0xfc, 0xf1});
  top.push_back(Node{"CreationTime", {}, {}, false});
  top.back().S("2000-01-01 00:00:00:000");
  top.push_back(Node{"Creator", {}, {}, false});
  top.back().S("hullcap");
  {
    Node& g = top.emplace_back(Node{"GlobalSettings", {}, {}, false});
    g.Child("Version").I(1000);
    Node& p = g.Child("Properties70");
    P(p, "UpAxis", "int", "Integer", "").I(1);
    P(p, "UpAxisSign", "int", "Integer", "").I(1);
    P(p, "FrontAxis", "int", "Integer", "").I(2);
    P(p, "FrontAxisSign", "int", "Integer", "").I(1);
    P(p, "CoordAxis", "int", "Integer", "").I(0);
    P(p, "CoordAxisSign", "int", "Integer", "").I(1);
    P(p, "OriginalUpAxis", "int", "Integer", "").I(1);
    P(p, "OriginalUpAxisSign", "int", "Integer", "").I(1);
    P(p, "UnitScaleFactor", "double", "Number", "").D(1.0);
    P(p, "OriginalUnitScaleFactor", "double", "Number", "").D(1.0);
    P(p, "TimeMode", "enum", "", "").I(14);  // eCustom: CustomFrameRate holds the rate
    P(p, "TimeProtocol", "enum", "", "").I(2);
    P(p, "SnapOnFrameMode", "enum", "", "").I(0);
    P(p, "TimeSpanStart", "KTime", "Time", "").L(0);
    P(p, "TimeSpanStop", "KTime", "Time", "").L(stop);
    P(p, "CustomFrameRate", "double", "Number", "").D(clip.fps);
  }
  {
    Node& d = top.emplace_back(Node{"Documents", {}, {}, false});
    d.Child("Count").I(1);
    Node& doc = d.Child("Document");
    doc.L(new_id()).S("").S("Scene");
    Node& p = doc.Child("Properties70");
    P(p, "SourceObject", "object", "", "");
    P(p, "ActiveAnimStackName", "KString", "", "").S("motion");
    doc.Child("RootNode").L(0);
  }
  top.push_back(Node{"References", {}, {}, false});

  // Objects and connections.
  Node objects{"Objects", {}, {}, false};
  Node connections{"Connections", {}, {}, false};
  auto connect_oo = [&](std::int64_t child, std::int64_t parent) { connections.Child("C").S("OO").L(child).L(parent); };
  auto connect_op = [&](std::int64_t child, std::int64_t parent, const std::string& prop) {
    connections.Child("C").S("OP").L(child).L(parent).S(prop);
  };
  std::map<std::string, int> counts;
  auto model = [&](std::int64_t id, const std::string& name, const std::string& type, const Eigen::Vector3d& t,
                   const Eigen::Vector3d& r_deg) {
    Node& m = objects.Child("Model");
    m.L(id).S(ObjectName(name, "Model")).S(type);
    m.Child("Version").I(232);
    Node& p = m.Child("Properties70");
    P(p, "RotationOrder", "enum", "", "").I(0);
    P(p, "InheritType", "enum", "", "").I(1);
    P(p, "DefaultAttributeIndex", "int", "Integer", "").I(0);
    PVec(p, "Lcl Translation", "Lcl Translation", t);
    PVec(p, "Lcl Rotation", "Lcl Rotation", r_deg);
    PVec(p, "Lcl Scaling", "Lcl Scaling", Eigen::Vector3d::Ones());
    m.Child("Shading").C(true);
    m.Child("Culling").S("CullingOff");
    ++counts["Model"];
  };
  // The armature null at the origin, then the joints (parent before child).
  model(armature_id, options.armature_name, "Null", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  {
    Node& a = objects.Child("NodeAttribute");
    a.L(armature_attr_id).S(ObjectName(options.armature_name, "NodeAttribute")).S("Null");
    a.Child("TypeFlags").S("Null");
    ++counts["NodeAttribute"];
    connect_oo(armature_attr_id, armature_id);
    connect_oo(armature_id, 0);
  }
  for (int j = 0; j < n; ++j) {
    const int p = clip.joints[std::size_t(j)].parent;
    const Eigen::Matrix4d local = p < 0 ? bind[std::size_t(j)] : Eigen::Matrix4d(bind[std::size_t(p)].inverse() * bind[std::size_t(j)]);
    model(model_id[std::size_t(j)], clip.joints[std::size_t(j)].name, "LimbNode", local.topRightCorner<3, 1>(),
          EulerXYZDegrees(local.topLeftCorner<3, 3>()));
    Node& a = objects.Child("NodeAttribute");
    a.L(attr_id[std::size_t(j)]).S(ObjectName(clip.joints[std::size_t(j)].name, "NodeAttribute")).S("LimbNode");
    P(a.Child("Properties70"), "Size", "double", "Number", "").D(10.0);
    a.Child("TypeFlags").S("Skeleton");
    ++counts["NodeAttribute"];
    connect_oo(attr_id[std::size_t(j)], model_id[std::size_t(j)]);
    connect_oo(model_id[std::size_t(j)], p < 0 ? armature_id : model_id[std::size_t(p)]);
  }

  int clusters = 0;
  if (with_mesh) {
    model(mesh_model_id, options.mesh_name, "Mesh", Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    connect_oo(mesh_model_id, 0);
    Node& g = objects.Child("Geometry");
    g.L(geometry_id).S(ObjectName(options.mesh_name, "Geometry")).S("Mesh");
    ++counts["Geometry"];
    std::vector<double> verts;
    for (const Eigen::Vector3f& v : mesh->vertices) {
      const Eigen::Vector3d c = cm(v.cast<double>());
      verts.insert(verts.end(), {c.x(), c.y(), c.z()});
    }
    std::vector<std::int32_t> poly;
    std::vector<Eigen::Vector3d> vn(mesh->vertices.size(), Eigen::Vector3d::Zero());
    for (const Eigen::Vector3i& t : mesh->triangles) {
      poly.insert(poly.end(), {t[0], t[1], -(t[2] + 1)});  // a negative index closes the polygon
      const Eigen::Vector3d a = mesh->vertices[std::size_t(t[0])].cast<double>(), b = mesh->vertices[std::size_t(t[1])].cast<double>(),
                            c = mesh->vertices[std::size_t(t[2])].cast<double>();
      for (int k = 0; k < 3; ++k) vn[std::size_t(t[k])] += (b - a).cross(c - a);
    }
    std::vector<double> normals;
    for (const Eigen::Vector3d& v : vn) {
      const Eigen::Vector3d u = C * (v.norm() > 0 ? Eigen::Vector3d(v.normalized()) : Eigen::Vector3d::UnitZ());
      normals.insert(normals.end(), {u.x(), u.y(), u.z()});
    }
    g.Child("Vertices").Array('d', verts);
    g.Child("PolygonVertexIndex").Array('i', poly);
    g.Child("GeometryVersion").I(124);
    Node& ln = g.Child("LayerElementNormal");
    ln.I(0);
    ln.Child("Version").I(101);
    ln.Child("Name").S("");
    ln.Child("MappingInformationType").S("ByVertice");
    ln.Child("ReferenceInformationType").S("Direct");
    ln.Child("Normals").Array('d', normals);
    Node& lm = g.Child("LayerElementMaterial");
    lm.I(0);
    lm.Child("Version").I(101);
    lm.Child("Name").S("");
    lm.Child("MappingInformationType").S("AllSame");
    lm.Child("ReferenceInformationType").S("IndexToDirect");
    lm.Child("Materials").Array('i', std::vector<std::int32_t>{0});
    Node& layer = g.Child("Layer");
    layer.I(0);
    layer.Child("Version").I(100);
    for (const char* le : {"LayerElementNormal", "LayerElementMaterial"}) {
      Node& e = layer.Child("LayerElement");
      e.Child("Type").S(le);
      e.Child("TypedIndex").I(0);
    }
    connect_oo(geometry_id, mesh_model_id);

    Node& mat = objects.Child("Material");
    mat.L(material_id).S(ObjectName("Skin", "Material")).S("");
    mat.Child("Version").I(102);
    mat.Child("ShadingModel").S("phong");
    mat.Child("MultiLayer").I(0);
    Node& mp = mat.Child("Properties70");
    PVec(mp, "DiffuseColor", "Color", Eigen::Vector3d(0.80, 0.62, 0.52));
    ++counts["Material"];
    connect_oo(material_id, mesh_model_id);

    Node& skin = objects.Child("Deformer");
    skin.L(skin_id).S(ObjectName(options.mesh_name, "Deformer")).S("Skin");
    skin.Child("Version").I(101);
    skin.Child("Link_DeformAcuracy").D(50.0);
    ++counts["Deformer"];
    connect_oo(skin_id, geometry_id);
    std::vector<std::vector<std::int32_t>> idx(static_cast<std::size_t>(n));
    std::vector<std::vector<double>> wts(static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < mesh->vertices.size(); ++i)
      for (int k = 0; k < kMaxInfluences; ++k)
        if (mesh->weights[i][k] > 0) {
          idx[std::size_t(mesh->joints[i][k])].push_back(std::int32_t(i));
          wts[std::size_t(mesh->joints[i][k])].push_back(double(mesh->weights[i][k]));
        }
    for (int j = 0; j < n; ++j) {
      if (idx[std::size_t(j)].empty()) continue;
      const std::int64_t cid = new_id();
      Node& cl = objects.Child("Deformer");
      cl.L(cid).S(ObjectName(clip.joints[std::size_t(j)].name, "SubDeformer")).S("Cluster");
      cl.Child("Version").I(100);
      cl.Child("UserData").S("").S("");
      cl.Child("Indexes").Array('i', idx[std::size_t(j)]);
      cl.Child("Weights").Array('d', wts[std::size_t(j)]);
      // Transform: mesh space to the bone's bind space (the mesh sits at the origin);
      // TransformLink: the bone's bind placement.
      cl.Child("Transform").Array('d', ColumnMajor(bind[std::size_t(j)].inverse()));
      cl.Child("TransformLink").Array('d', ColumnMajor(bind[std::size_t(j)]));
      ++counts["Deformer"];
      ++clusters;
      connect_oo(cid, skin_id);
      connect_oo(model_id[std::size_t(j)], cid);
    }
    Node& pose = objects.Child("Pose");
    pose.L(pose_id).S(ObjectName(options.mesh_name, "Pose")).S("BindPose");
    pose.Child("Type").S("BindPose");
    pose.Child("Version").I(100);
    pose.Child("NbPoseNodes").I(n + 2);
    auto pose_node = [&](std::int64_t id, const Eigen::Matrix4d& M) {
      Node& pn = pose.Child("PoseNode");
      pn.Child("Node").L(id);
      pn.Child("Matrix").Array('d', ColumnMajor(M));
    };
    pose_node(mesh_model_id, Eigen::Matrix4d::Identity());
    pose_node(armature_id, Eigen::Matrix4d::Identity());
    for (int j = 0; j < n; ++j) pose_node(model_id[std::size_t(j)], bind[std::size_t(j)]);
    ++counts["Pose"];
  }

  // Animation: one key per clip frame.
  {
    Node& st = objects.Child("AnimationStack");
    st.L(stack_id).S(ObjectName("motion", "AnimStack")).S("");
    Node& p = st.Child("Properties70");
    P(p, "LocalStart", "KTime", "Time", "").L(0);
    P(p, "LocalStop", "KTime", "Time", "").L(stop);
    P(p, "ReferenceStart", "KTime", "Time", "").L(0);
    P(p, "ReferenceStop", "KTime", "Time", "").L(stop);
    Node& layer = objects.Child("AnimationLayer");
    layer.L(layer_id).S(ObjectName("BaseLayer", "AnimLayer")).S("");
    layer.force_sentinel = true;
    counts["AnimationStack"] = 1;
    counts["AnimationLayer"] = 1;
    connect_oo(layer_id, stack_id);
  }
  std::vector<std::int64_t> times;
  for (std::size_t f = 0; f < frames; ++f) times.push_back(std::llround(double(f) / clip.fps * double(kTicksPerSecond)));
  std::vector<Eigen::Vector3d> root_t;
  std::vector<std::vector<Eigen::Vector3d>> euler(static_cast<std::size_t>(n));
  for (std::size_t f = 0; f < frames; ++f) {
    const ClipFrame& fr = FrameToWrite(clip, f, options.hold_invalid_frames);
    std::vector<Eigen::Matrix3d> G(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) G[std::size_t(j)] = C * fr.world_rotation[std::size_t(j)].toRotationMatrix() * C.transpose() * rest[std::size_t(j)];
    root_t.push_back(cm(fr.root_position));
    for (int j = 0; j < n; ++j) {
      const int p = clip.joints[std::size_t(j)].parent;
      const Eigen::Vector3d e = EulerXYZDegrees(p < 0 ? G[std::size_t(j)] : Eigen::Matrix3d(G[std::size_t(p)].transpose() * G[std::size_t(j)]));
      euler[std::size_t(j)].push_back(f == 0 ? e : Unwrapped(e, euler[std::size_t(j)].back()));
    }
  }
  auto curve_node = [&](std::int64_t target, const std::string& prop, const char* short_name,
                        const std::vector<Eigen::Vector3d>& values) {
    const std::int64_t cn = new_id();
    Node& node = objects.Child("AnimationCurveNode");
    node.L(cn).S(ObjectName(short_name, "AnimCurveNode")).S("");
    Node& p = node.Child("Properties70");
    for (int k = 0; k < 3; ++k) P(p, std::string("d|") + "XYZ"[k], "Number", "", "A").D(values[0][k]);
    ++counts["AnimationCurveNode"];
    connect_oo(cn, layer_id);
    connect_op(cn, target, prop);
    for (int k = 0; k < 3; ++k) {
      const std::int64_t c = new_id();
      Node& curve = objects.Child("AnimationCurve");
      curve.L(c).S(ObjectName("", "AnimCurve")).S("");
      curve.Child("Default").D(values[0][k]);
      curve.Child("KeyVer").I(4008);
      curve.Child("KeyTime").Array('l', times);
      std::vector<float> v;
      for (const Eigen::Vector3d& x : values) v.push_back(float(x[k]));
      curve.Child("KeyValueFloat").Array('f', v);
      curve.Child("KeyAttrFlags").Array('i', std::vector<std::int32_t>{0x00000104});  // linear, tangents broken
      curve.Child("KeyAttrDataFloat").Array('f', std::vector<float>{0, 0, 0, 0});
      curve.Child("KeyAttrRefCount").Array('i', std::vector<std::int32_t>{std::int32_t(frames)});
      ++counts["AnimationCurve"];
      connect_op(c, cn, std::string("d|") + "XYZ"[k]);
    }
  };
  curve_node(model_id[0], "Lcl Translation", "T", root_t);
  for (int j = 0; j < n; ++j) curve_node(model_id[std::size_t(j)], "Lcl Rotation", "R", euler[std::size_t(j)]);

  {
    Node& d = top.emplace_back(Node{"Definitions", {}, {}, false});
    d.Child("Version").I(100);
    int total = 1;
    for (const auto& [k, c] : counts) total += c;
    d.Child("Count").I(total);
    d.Child("ObjectType").S("GlobalSettings").Child("Count").I(1);
    for (const auto& [k, c] : counts) d.Child("ObjectType").S(k).Child("Count").I(c);
  }
  top.push_back(std::move(objects));
  top.push_back(std::move(connections));
  {
    Node& t = top.emplace_back(Node{"Takes", {}, {}, false});
    t.Child("Current").S("motion");
    Node& take = t.Child("Take");
    take.S("motion");
    take.Child("FileName").S("motion.tak");
    take.Child("LocalTime").L(0).L(stop);
    take.Child("ReferenceTime").L(0).L(stop);
  }

  std::vector<std::uint8_t> out;
  const char magic[] = "Kaydara FBX Binary  ";
  out.insert(out.end(), magic, magic + 20);
  out.insert(out.end(), {0x00, 0x1a, 0x00});
  Append(&out, std::uint32_t(7400));
  for (const Node& node : top) WriteNode(node, &out);
  out.insert(out.end(), 13, 0);  // the top level's end
  // Footer, as the FBX SDK writes it.
  const std::uint8_t foot_id[16] = {0xfa, 0xbc, 0xab, 0x09, 0xd0, 0xc8, 0xd4, 0x66, 0xb1, 0x76, 0xfb, 0x83, 0x1c, 0xf7, 0x26, 0x7e};
  out.insert(out.end(), foot_id, foot_id + 16);
  out.insert(out.end(), 4, 0);
  std::size_t pad = ((out.size() + 15) & ~std::size_t(15)) - out.size();
  if (pad == 0) pad = 16;
  out.insert(out.end(), pad, 0);
  Append(&out, std::uint32_t(7400));
  out.insert(out.end(), 120, 0);
  const std::uint8_t foot_magic[16] = {0xf8, 0x5a, 0x8c, 0x6a, 0xde, 0xf5, 0xd9, 0x7e, 0xec, 0xe9, 0x0c, 0xe3, 0x75, 0x8f, 0x29, 0x0b};
  out.insert(out.end(), foot_magic, foot_magic + 16);
  if (result) {
    result->bytes = std::int64_t(out.size());
    result->joints = n;
    result->frames = int(frames);
    result->vertices = with_mesh ? int(mesh->vertices.size()) : 0;
    result->triangles = with_mesh ? int(mesh->triangles.size()) : 0;
    result->clusters = clusters;
  }
  return out;
}

FbxResult WriteFbx(const AnimationClip& clip, const SkinnedMesh* mesh, const std::string& path, const FbxOptions& options) {
  FbxResult r;
  const std::vector<std::uint8_t> bytes = FbxBytes(clip, mesh, options, &r);
  WriteFileAtomically(path, bytes.data(), bytes.size());
  return r;
}

}  // namespace hullcap::exporting
