// The GLB is assembled as a tinygltf::Model and serialised by tinygltf (Debian libtinygltf-dev).
#include "studio_app/export/gltf_writer.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "studio_app/export/bone_frames.h"

#include <tiny_gltf.h>

#include <cstring>
#include <limits>
#include <sstream>

namespace hullcap::exporting {
namespace {

// World (Z up) to glTF (Y up): a proper rotation.
Eigen::Matrix3d GltfFromWorld() {
  Eigen::Matrix3d C;
  C << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  return C;
}

class GltfBuilder {
 public:
  tinygltf::Model model;
  GltfBuilder() { model.buffers.emplace_back(); }

  // A buffer view holding `data` (4-byte aligned) and one accessor over it; returns the accessor.
  int Accessor(const void* data, std::size_t bytes, int component, int count, int type, int target = 0,
               const std::vector<double>* min = nullptr, const std::vector<double>* max = nullptr) {
    std::vector<unsigned char>& bin = model.buffers[0].data;
    while (bin.size() % 4) bin.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bin.size();
    view.byteLength = bytes;
    view.target = target;
    const std::size_t at = bin.size();
    bin.resize(at + bytes);
    std::memcpy(bin.data() + at, data, bytes);
    model.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = int(model.bufferViews.size()) - 1;
    acc.componentType = component;
    acc.count = std::size_t(count);
    acc.type = type;
    if (min) acc.minValues = *min;
    if (max) acc.maxValues = *max;
    model.accessors.push_back(acc);
    return int(model.accessors.size()) - 1;
  }
  int Floats(const std::vector<float>& v, int width, int type, int target = 0, bool bounds = false) {
    std::vector<double> mn, mx;
    if (bounds) {
      mn.assign(std::size_t(width), std::numeric_limits<double>::max());
      mx.assign(std::size_t(width), std::numeric_limits<double>::lowest());
      for (std::size_t i = 0; i < v.size(); ++i) {
        mn[i % std::size_t(width)] = std::min(mn[i % std::size_t(width)], double(v[i]));
        mx[i % std::size_t(width)] = std::max(mx[i % std::size_t(width)], double(v[i]));
      }
    }
    return Accessor(v.data(), v.size() * sizeof(float), TINYGLTF_COMPONENT_TYPE_FLOAT, int(v.size()) / width, type,
                    target, bounds ? &mn : nullptr, bounds ? &mx : nullptr);
  }
};

void PushVec(std::vector<float>* out, const Eigen::Vector3d& v) {
  for (int k = 0; k < 3; ++k) out->push_back(float(v[k]));
}
void PushQuat(std::vector<float>* out, const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  for (double x : {q.x(), q.y(), q.z(), q.w()}) out->push_back(float(x));
}
std::vector<double> QuatValues(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  return {q.x(), q.y(), q.z(), q.w()};
}
std::vector<double> VecValues(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

std::string GltfOptions::Check() const {
  if (mesh_name.empty()) return "mesh_name must not be empty";
  return "";
}

std::vector<std::uint8_t> GlbBytes(const AnimationClip& clip, const SkinnedMesh* mesh, const GltfOptions& options,
                                   GltfResult* result) {
  if (const std::string err = options.Check(); !err.empty()) throw InputError("cannot write glTF: " + err);
  if (const std::string err = clip.Check(); !err.empty()) throw InputError("cannot write glTF: " + err);
  if (clip.frames.empty()) throw InputError("cannot write glTF: the clip has no frames.");
  const int n = int(clip.joints.size());
  const bool with_mesh = mesh && !mesh->empty();
  if (with_mesh)
    if (const std::string err = mesh->Check(n); !err.empty()) throw InputError("cannot write glTF: the avatar mesh: " + err);
  const Eigen::Matrix3d C = GltfFromWorld();
  // Rest frames in glTF axes.
  std::vector<Eigen::Matrix3d> rest = BoneRestFrames(clip);
  for (Eigen::Matrix3d& R : rest) R = C * R;

  GltfBuilder g;
  tinygltf::Model& doc = g.model;
  doc.asset.version = "2.0";
  doc.asset.generator = "hullcap";
  doc.defaultScene = 0;
  for (int j = 0; j < n; ++j) {
    const ClipJoint& cj = clip.joints[std::size_t(j)];
    tinygltf::Node node;
    node.name = cj.name;
    if (cj.parent < 0) {
      node.translation = VecValues(C * cj.rest_position);
      node.rotation = QuatValues(rest[std::size_t(j)]);
    } else {
      const Eigen::Matrix3d& P = rest[std::size_t(cj.parent)];
      node.translation = VecValues(P.transpose() * C * (cj.rest_position - clip.joints[std::size_t(cj.parent)].rest_position));
      node.rotation = QuatValues(P.transpose() * rest[std::size_t(j)]);
    }
    node.children = clip.Children(j);
    doc.nodes.push_back(node);
  }
  tinygltf::Scene scene;
  scene.name = "Scene";
  scene.nodes = {0};
  int vertices = 0, triangles = 0;
  if (with_mesh) {
    vertices = int(mesh->vertices.size());
    triangles = int(mesh->triangles.size());
    std::vector<float> pos, nor, wts;
    std::vector<Eigen::Vector3d> normal(mesh->vertices.size(), Eigen::Vector3d::Zero());
    for (const Eigen::Vector3i& t : mesh->triangles) {
      const Eigen::Vector3d a = mesh->vertices[std::size_t(t[0])].cast<double>(), b = mesh->vertices[std::size_t(t[1])].cast<double>(),
                            c = mesh->vertices[std::size_t(t[2])].cast<double>();
      const Eigen::Vector3d area_n = (b - a).cross(c - a);  // area-weighted
      for (int k = 0; k < 3; ++k) normal[std::size_t(t[k])] += area_n;
    }
    for (std::size_t i = 0; i < mesh->vertices.size(); ++i) {
      PushVec(&pos, C * mesh->vertices[i].cast<double>());
      const Eigen::Vector3d nn = normal[i].norm() > 0 ? Eigen::Vector3d(normal[i].normalized()) : Eigen::Vector3d::UnitZ();
      PushVec(&nor, C * nn);
      for (int k = 0; k < kMaxInfluences; ++k) wts.push_back(mesh->weights[i][k]);
    }
    const int a_pos = g.Floats(pos, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    const int a_nor = g.Floats(nor, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    const int a_wts = g.Floats(wts, 4, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
    int a_jts;
    if (n <= 255) {
      std::vector<std::uint8_t> jts;
      for (const auto& js : mesh->joints)
        for (int k = 0; k < kMaxInfluences; ++k) jts.push_back(std::uint8_t(js[k]));
      a_jts = g.Accessor(jts.data(), jts.size(), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, vertices, TINYGLTF_TYPE_VEC4,
                         TINYGLTF_TARGET_ARRAY_BUFFER);
    } else {
      std::vector<std::uint16_t> jts;
      for (const auto& js : mesh->joints)
        for (int k = 0; k < kMaxInfluences; ++k) jts.push_back(std::uint16_t(js[k]));
      a_jts = g.Accessor(jts.data(), jts.size() * 2, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, vertices, TINYGLTF_TYPE_VEC4,
                         TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    std::vector<std::uint32_t> idx;
    for (const Eigen::Vector3i& t : mesh->triangles)
      for (int k = 0; k < 3; ++k) idx.push_back(std::uint32_t(t[k]));
    const int a_idx = g.Accessor(idx.data(), idx.size() * 4, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, int(idx.size()),
                                 TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    tinygltf::Material mat;
    mat.name = "Skin";
    mat.pbrMetallicRoughness.baseColorFactor = {0.80, 0.62, 0.52, 1.0};
    mat.pbrMetallicRoughness.metallicFactor = 0.0;
    mat.pbrMetallicRoughness.roughnessFactor = 0.8;
    doc.materials.push_back(mat);
    tinygltf::Primitive prim;
    prim.attributes = {{"POSITION", a_pos}, {"NORMAL", a_nor}, {"JOINTS_0", a_jts}, {"WEIGHTS_0", a_wts}};
    prim.indices = a_idx;
    prim.material = 0;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh m;
    m.name = options.mesh_name;
    m.primitives.push_back(prim);
    doc.meshes.push_back(m);
    // Inverse bind matrices: the inverse of each joint's rest placement (column-major 4x4).
    std::vector<float> ibm;
    for (int j = 0; j < n; ++j) {
      // The exact affine inverse (R^T, -R^T t): the validator wants a last row of 0 0 0 1.
      Eigen::Matrix4d inv = Eigen::Matrix4d::Identity();
      inv.topLeftCorner<3, 3>() = rest[std::size_t(j)].transpose();
      inv.topRightCorner<3, 1>() = -(rest[std::size_t(j)].transpose() * (C * clip.joints[std::size_t(j)].rest_position));
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) ibm.push_back(float(inv(r, c)));
    }
    tinygltf::Skin skin;
    skin.name = "Rig";
    skin.inverseBindMatrices = g.Floats(ibm, 16, TINYGLTF_TYPE_MAT4);
    skin.skeleton = 0;
    for (int j = 0; j < n; ++j) skin.joints.push_back(j);
    doc.skins.push_back(skin);
    tinygltf::Node mesh_node;
    mesh_node.name = options.mesh_name;
    mesh_node.mesh = 0;
    mesh_node.skin = 0;
    doc.nodes.push_back(mesh_node);
    scene.nodes.push_back(n);
  }
  doc.scenes.push_back(scene);

  // Animation: every frame, root translation and every joint's local rotation.
  const std::size_t frames = clip.frames.size();
  std::vector<float> times;
  std::vector<float> root_t;
  std::vector<std::vector<float>> rot(static_cast<std::size_t>(n));
  for (std::size_t f = 0; f < frames; ++f) {
    times.push_back(float(double(f) / clip.fps));
    const ClipFrame& fr = FrameToWrite(clip, f, options.hold_invalid_frames);
    std::vector<Eigen::Matrix3d> G(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) G[std::size_t(j)] = C * fr.world_rotation[std::size_t(j)].toRotationMatrix() * C.transpose() * rest[std::size_t(j)];
    PushVec(&root_t, C * fr.root_position);
    for (int j = 0; j < n; ++j) {
      const int p = clip.joints[std::size_t(j)].parent;
      PushQuat(&rot[std::size_t(j)], p < 0 ? G[std::size_t(j)] : Eigen::Matrix3d(G[std::size_t(p)].transpose() * G[std::size_t(j)]));
    }
  }
  // Quaternion signs: keep consecutive keys in the same hemisphere so LINEAR interpolation takes the short way.
  for (auto& r : rot)
    for (std::size_t f = 1; f < frames; ++f) {
      float dot = 0;
      for (int k = 0; k < 4; ++k) dot += r[4 * f + std::size_t(k)] * r[4 * (f - 1) + std::size_t(k)];
      if (dot < 0)
        for (int k = 0; k < 4; ++k) r[4 * f + std::size_t(k)] = -r[4 * f + std::size_t(k)];
    }
  tinygltf::Animation anim;
  anim.name = "motion";
  const int a_time = g.Floats(times, 1, TINYGLTF_TYPE_SCALAR, 0, true);
  auto channel = [&](int output, int node, const char* path) {
    tinygltf::AnimationSampler s;
    s.input = a_time;
    s.output = output;
    s.interpolation = "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel c;
    c.sampler = int(anim.samplers.size()) - 1;
    c.target_node = node;
    c.target_path = path;
    anim.channels.push_back(c);
  };
  channel(g.Floats(root_t, 3, TINYGLTF_TYPE_VEC3), 0, "translation");
  for (int j = 0; j < n; ++j) channel(g.Floats(rot[std::size_t(j)], 4, TINYGLTF_TYPE_VEC4), j, "rotation");
  doc.animations.push_back(anim);
  while (doc.buffers[0].data.size() % 4) doc.buffers[0].data.push_back(0);

  std::ostringstream stream;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&doc, stream, false, true))
    throw InputError("cannot write glTF: tinygltf could not serialise the model.");
  const std::string s = stream.str();
  std::vector<std::uint8_t> out(s.begin(), s.end());
  if (result) {
    result->bytes = std::int64_t(out.size());
    result->joints = n;
    result->frames = int(frames);
    result->vertices = vertices;
    result->triangles = triangles;
  }
  return out;
}

GltfResult WriteGlb(const AnimationClip& clip, const SkinnedMesh* mesh, const std::string& path, const GltfOptions& options) {
  GltfResult r;
  const std::vector<std::uint8_t> bytes = GlbBytes(clip, mesh, options, &r);
  WriteFileAtomically(path, bytes.data(), bytes.size());
  return r;
}

}  // namespace hullcap::exporting
