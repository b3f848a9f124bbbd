// The only file of the carve module that includes OpenMesh.
#include "carve/mesh_io.h"

#include "carve/point_file_header.h"
#include "common/atomic_file.h"
#include "common/disk_full_error.h"
#include "common/input_error.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cstring>
#include <filesystem>
#include <system_error>
#include <unistd.h>

namespace hullcap {

namespace {
using TriMesh = OpenMesh::TriMesh_ArrayKernelT<>;

std::string Extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Binary PLY written directly, byte for byte what OpenMesh's writer makes of the same mesh (header,
// float vertices, uchar-counted int faces in the mesh's order): building OpenMesh's half-edge
// connectivity only to write the file cost a third of a frame's write time.
void SavePly(const HullMesh& mesh, const std::string& path) {
  std::string out = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(mesh.vertices.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                    std::to_string(mesh.triangles.size()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t header = out.size();
  out.resize(header + mesh.vertices.size() * 12 + mesh.triangles.size() * 13);
  char* p = out.data() + header;
  static_assert(sizeof(float) == 4 && sizeof(int) == 4, "PLY float and int are 4 bytes");
  for (const Eigen::Vector3f& v : mesh.vertices) {  // little-endian, as the x86-64 and ARM64 hosts are
    const float xyz[3] = {v.x(), v.y(), v.z()};
    std::memcpy(p, xyz, 12);
    p += 12;
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    *p++ = 3;
    const int idx[3] = {t[0], t[1], t[2]};
    std::memcpy(p, idx, 12);
    p += 12;
  }
  WriteFileAtomically(path, out);
}
}  // namespace

void SaveMesh(const HullMesh& mesh, const std::string& path) {
  const std::string ext = Extension(path);
  if (ext != ".ply" && ext != ".obj") throw InputError("mesh file '" + path + "': use a .ply or .obj name");
  for (const Eigen::Vector3i& t : mesh.triangles)
    for (int k = 0; k < 3; ++k)
      if (t[k] < 0 || std::size_t(t[k]) >= mesh.vertices.size())
        throw InputError("mesh for '" + path + "' has a triangle with vertex " + std::to_string(t[k]) + " of " +
                         std::to_string(mesh.vertices.size()));
  if (ext == ".ply") return SavePly(mesh, path);
  TriMesh tm;
  std::vector<TriMesh::VertexHandle> handles;
  handles.reserve(mesh.vertices.size());
  for (const Eigen::Vector3f& v : mesh.vertices) handles.push_back(tm.add_vertex(TriMesh::Point(v.x(), v.y(), v.z())));
  for (const Eigen::Vector3i& t : mesh.triangles) {
    // OpenMesh refuses faces that would make an edge non-manifold; the hull mesh has none.
    tm.add_face(handles[t[0]], handles[t[1]], handles[t[2]]);
  }
  // OpenMesh picks the writer by extension: write to "<dir>/.<name>.tmp-<pid><ext>", then rename.
  const std::filesystem::path target(path);
  const std::filesystem::path tmp = target.parent_path() /
                                    ("." + target.stem().string() + ".tmp-" + std::to_string(::getpid()) + ext);
  omlog().disable();  // OpenMesh logs every file it writes
  OpenMesh::IO::Options opt;
  if (ext == ".ply") opt += OpenMesh::IO::Options::Binary;
  if (!OpenMesh::IO::write_mesh(tm, tmp.string(), opt)) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    if (DiskLooksFull(path)) throw DiskFullError("could not write mesh file '" + path + "': the disk is full");
    throw InputError("could not write mesh file '" + path + "' (is the folder writable?)");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, target, ec);
  if (ec) throw InputError("could not write mesh file '" + path + "': " + ec.message());
}

HullMesh LoadMesh(const std::string& path) {
  TriMesh tm;
  OpenMesh::IO::Options opt;
  if (!std::filesystem::exists(path)) throw InputError("mesh file '" + path + "' does not exist");
  // OpenMesh trusts a PLY header (a damaged one makes it loop or size its buffers) and asserts on an
  // OBJ face without a valid vertex: both checked first.
  if (Extension(path) == ".ply" || Extension(path) == ".obj") {
    const std::string bytes = ReadFile(path);
    const std::string problem = Extension(path) == ".ply" ? PlyHeaderProblem(bytes) : ObjFaceProblem(bytes);
    if (!problem.empty()) throw InputError("mesh file '" + path + "': " + problem);
  }
  if (!OpenMesh::IO::read_mesh(tm, path, opt)) throw InputError("could not read mesh file '" + path + "'");
  HullMesh mesh;
  mesh.vertices.reserve(tm.n_vertices());
  for (const auto& vh : tm.vertices()) {
    const TriMesh::Point& p = tm.point(vh);
    mesh.vertices.emplace_back(p[0], p[1], p[2]);
  }
  for (const auto& fh : tm.faces()) {
    Eigen::Vector3i t;
    int n = 0;
    for (const auto& vh : tm.fv_range(fh)) {
      if (n < 3) t[n] = vh.idx();
      ++n;
    }
    if (n == 3) mesh.triangles.push_back(t);
  }
  return mesh;
}

}  // namespace hullcap
