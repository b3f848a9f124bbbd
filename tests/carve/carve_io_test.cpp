// Round trips of the carve outputs (mesh PLY/OBJ through OpenMesh, surface PLY/PCD through PCL,
// occupancy) and the session carver: files, flags for missing / wrong-size / keyer-flagged
// silhouettes, carve.json, and the comparison with ground truth.
#include "carve/carve_frameset.h"
#include "carve/mesh_io.h"
#include "carve/mesh_topology.h"
#include "carve/session_carver.h"
#include "carve/surface_cloud_io.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "tests/carve/analytic_scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <filesystem>

namespace fs = std::filesystem;

namespace hullcap {
namespace {

using testing::Primitive;
using testing::Shape;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("hullcap_carve_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

CarveResult SphereHull() {
  const auto& cache = testing::RingRayCache(640, 480);
  Shape s;
  s.parts.push_back(Primitive::Sphere({0.1, 0.0, 1.0}, 0.2));
  s.parts.push_back(Primitive::Box({0.1, 0.0, 0.6}, {0.1, 0.1, 0.25}));
  return CarveFrameset(cache.rig(), cache.Render(s), CarveOptions{});
}

// Edge counts on meshes small enough to count by hand: a closed tetrahedron, the same with a face
// removed (three boundary edges), with a face flipped (three misoriented edges), with a fin on one
// edge (non-manifold), two separate tetrahedra (two components), and an unused vertex.
TEST(MeshTopology, CountsEdgesAndComponentsOfSmallMeshes) {
  HullMesh tet;
  tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  MeshTopology t = AnalyseMesh(tet);
  EXPECT_TRUE(t.watertight());
  EXPECT_EQ(t.edges, 6);
  EXPECT_EQ(t.components, 1);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_NEAR(t.volume_m3, 1.0 / 6, 1e-12);

  HullMesh open = tet;
  open.triangles.pop_back();
  t = AnalyseMesh(open);
  EXPECT_EQ(t.boundary_edges, 3);
  EXPECT_EQ(t.edges, 6);
  EXPECT_FALSE(t.watertight());

  HullMesh flipped = tet;
  std::swap(flipped.triangles[3][1], flipped.triangles[3][2]);
  t = AnalyseMesh(flipped);
  EXPECT_EQ(t.misoriented_edges, 3);
  EXPECT_EQ(t.boundary_edges, 0);

  HullMesh fin = tet;
  fin.vertices.push_back({1, 1, 1});
  fin.triangles.push_back({1, 2, 4});
  t = AnalyseMesh(fin);
  EXPECT_EQ(t.non_manifold_edges, 1);
  EXPECT_EQ(t.boundary_edges, 2);

  HullMesh two = tet;
  for (const Eigen::Vector3f& v : tet.vertices) two.vertices.push_back(v + Eigen::Vector3f(3, 0, 0));
  for (const Eigen::Vector3i& f : tet.triangles) two.triangles.push_back(f + Eigen::Vector3i::Constant(4));
  two.vertices.push_back({9, 9, 9});
  t = AnalyseMesh(two);
  EXPECT_EQ(t.components, 2);
  EXPECT_EQ(t.edges, 12);
  EXPECT_EQ(t.unused_vertices, 1);
  EXPECT_EQ(t.euler_characteristic, 4);
  EXPECT_TRUE(t.boundary_edges == 0 && t.non_manifold_edges == 0 && t.misoriented_edges == 0);

  // A closed fan (a cone of 200 triangles round one apex, closed by a disc round a centre vertex):
  // two vertices with far more edges than a hull's.
  HullMesh cone;
  const int n = 100;
  cone.vertices.push_back({0, 0, 1});  // apex
  cone.vertices.push_back({0, 0, 0});  // centre of the base
  for (int i = 0; i < n; ++i)
    cone.vertices.push_back({float(std::cos(2 * M_PI * i / n)), float(std::sin(2 * M_PI * i / n)), 0});
  for (int i = 0; i < n; ++i) {
    const int a = 2 + i, b = 2 + (i + 1) % n;
    cone.triangles.push_back({0, a, b});
    cone.triangles.push_back({1, b, a});
  }
  t = AnalyseMesh(cone);
  EXPECT_TRUE(t.watertight());
  EXPECT_EQ(t.edges, 3 * n);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_EQ(t.components, 1);
}

TEST(CarveIo, MeshRoundTripsThroughPlyAndObj) {
  const CarveResult r = SphereHull();
  ASSERT_TRUE(AnalyseMesh(r.mesh).watertight());
  const std::string dir = TempDir("mesh");
  for (const char* ext : {".ply", ".obj"}) {
    const std::string path = dir + "/hull" + ext;
    SaveMesh(r.mesh, path);
    const HullMesh back = LoadMesh(path);
    EXPECT_EQ(back.vertices.size(), r.mesh.vertices.size()) << ext;
    ASSERT_EQ(back.triangles.size(), r.mesh.triangles.size()) << ext;
    EXPECT_EQ(back.triangles[10], r.mesh.triangles[10]) << ext;
    EXPECT_LT((back.vertices[5] - r.mesh.vertices[5]).norm(), 1e-5f) << ext;
    const MeshTopology t = AnalyseMesh(back);
    EXPECT_TRUE(t.watertight()) << ext;
    EXPECT_NEAR(t.volume_m3, r.mesh_volume_m3, 1e-6);
  }
  EXPECT_THROW(SaveMesh(r.mesh, dir + "/hull.stl"), InputError);
  EXPECT_THROW(SaveMesh(r.mesh, "/nonexistent_dir/hull.ply"), InputError);
  EXPECT_THROW(LoadMesh(dir + "/absent.ply"), InputError);
  fs::remove_all(dir);
}

TEST(CarveIo, PlyMeshHoldsEveryVertexAndTriangleExactlyBehindOpenMeshsHeader) {
  const CarveResult r = SphereHull();
  const std::string dir = TempDir("ply");
  const std::string path = dir + "/hull.ply";
  SaveMesh(r.mesh, path);
  const std::string bytes = ReadFile(path);
  const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(r.mesh.vertices.size()) +
                             "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                             std::to_string(r.mesh.triangles.size()) +
                             "\nproperty list uchar int vertex_indices\nend_header\n";
  ASSERT_EQ(bytes.compare(0, header.size(), header), 0);
  EXPECT_EQ(bytes.size(), header.size() + 12 * r.mesh.vertices.size() + 13 * r.mesh.triangles.size());
  const HullMesh back = LoadMesh(path);  // OpenMesh's reader
  ASSERT_EQ(back.vertices.size(), r.mesh.vertices.size());
  ASSERT_EQ(back.triangles.size(), r.mesh.triangles.size());
  for (std::size_t i = 0; i < back.vertices.size(); ++i) ASSERT_EQ(back.vertices[i], r.mesh.vertices[i]) << i;
  for (std::size_t i = 0; i < back.triangles.size(); ++i) ASSERT_EQ(back.triangles[i], r.mesh.triangles[i]) << i;
  HullMesh bad = r.mesh;
  bad.triangles[3][1] = int(bad.vertices.size());
  EXPECT_THROW(SaveMesh(bad, dir + "/bad.ply"), InputError);
  EXPECT_FALSE(fs::exists(dir + "/bad.ply"));
  fs::remove_all(dir);
}

TEST(CarveIo, SurfaceCloudRoundTripsThroughPlyAndPcd) {
  const CarveResult r = SphereHull();
  const std::string dir = TempDir("cloud");
  for (const char* ext : {".ply", ".pcd"}) {
    const std::string path = dir + "/surface" + ext;
    SaveSurfaceCloud(r.surface, path);
    const SurfaceCloud back = LoadSurfaceCloud(path);
    ASSERT_EQ(back.size(), r.surface.size()) << ext;
    for (std::size_t i = 0; i < back.size(); i += 97) {
      EXPECT_EQ(back.points[i], r.surface.points[i]) << ext;
      EXPECT_EQ(back.normals[i], r.surface.normals[i]) << ext;
    }
  }
  EXPECT_THROW(SaveSurfaceCloud(r.surface, "/nonexistent_dir/s.ply"), InputError);
  fs::remove_all(dir);
}

TEST(CarveIo, OccupancyRoundTrip) {
  const CarveResult r = SphereHull();
  const std::string dir = TempDir("occ");
  SaveOccupancy(r.occupancy, dir + "/h.occ");
  const OccupancyGrid back = LoadOccupancy(dir + "/h.occ");
  EXPECT_EQ(back.occupied, r.occupancy.occupied);
  EXPECT_EQ(back.grid.dims, r.occupancy.grid.dims);
  fs::remove_all(dir);
}

// A frame without a hull is flagged on its own line; it does not turn the containment figure to 0%.
TEST(SessionCarver, SummaryLeavesFramesWithoutAHullOutOfTheTruthFigures) {
  SessionCarveResult r;
  r.frames = 2;
  r.flagged = 1;
  FrameCarveRecord carved;
  carved.frame = 0;
  carved.result.occupied_voxels = 1000;
  carved.result.volume_m3 = 0.07;
  carved.truth = HullAccuracy{};
  carved.truth->contained_fraction = 0.997;
  carved.truth->phantom_volume_m3 = 0.008;
  FrameCarveRecord empty;
  empty.frame = 1;
  empty.flagged = true;
  empty.truth = HullAccuracy{};
  empty.truth->contained_fraction = 0;
  r.records = {carved, empty};
  const std::string s = r.Summary();
  EXPECT_NE(s.find("against ground truth (1 frames): worst containment 99.700%, mean phantom volume 8.00 L"),
            std::string::npos) << s;
  EXPECT_NE(s.find("1 frame(s) with ground truth but no hull"), std::string::npos) << s;
}

TEST(SessionCarver, WritesHullsAndFlagsBadSilhouettes) {
  const auto& cache = testing::RingRayCache(640, 480);
  const Rig& rig = cache.rig();
  const std::string dir = TempDir("session");
  SessionInfo info;
  info.kind = SessionKind::kPerformance;
  info.frame_count = 3;
  SessionWriter writer(dir, info, rig);
  writer.Finish();
  // Frame 0: clean. Frame 1: cam02 missing, cam04 wrong size. Frame 2: cam08 flagged by the keyer.
  std::vector<Shape> shapes(3);
  for (int f = 0; f < 3; ++f) shapes[f].parts.push_back(Primitive::Sphere({0.1 * f, 0, 1.0}, 0.25));
  for (int f = 0; f < 3; ++f) {
    const auto masks = cache.Render(shapes[f]);
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", f);
    for (int c = 0; c < rig.CameraCount(); ++c) {
      if (f == 1 && c == 2) continue;
      const std::string folder = dir + "/silhouettes/" + rig.cameras[c].name;
      fs::create_directories(folder);
      cv::Mat m = masks[c];
      if (f == 1 && c == 4) m = cv::Mat(100, 100, CV_8UC1, cv::Scalar(255));
      ASSERT_TRUE(cv::imwrite(folder + "/" + name, m));
    }
    // Ground truth for frame 0 only.
    if (f == 0) {
      fs::create_directories(dir + "/ground_truth/occupancy");
      SaveOccupancy(testing::ShapeOccupancy(shapes[0], VoxelGrid::Over(rig.capture_volume, 0.01)),
                    dir + "/ground_truth/occupancy/000000.occ");
    }
  }
  WriteFileAtomically(dir + "/silhouettes/keying.json",
                      R"({"format":"hullcap-keying/1","cameras":[
                           {"name":"cam01","frames":[{"frame":0,"flags":["touches_border"]}]},
                           {"name":"cam08","frames":[{"frame":1,"flags":[]},
                                                     {"frame":2,"flags":["empty"],"warning":"no foreground"}]}]})");
  SessionCarveOptions opt;
  opt.write_obj = true;
  int calls = 0;
  const SessionCarveResult res = CarveSession(dir, opt, [&](int done, int total) {
    ++calls;
    EXPECT_EQ(total, 3);
    EXPECT_EQ(done, calls);
  });
  std::printf("%s\n", res.Summary().c_str());
  EXPECT_EQ(res.frames, 3);
  EXPECT_EQ(res.flagged, 2);
  EXPECT_EQ(calls, 3);
  for (const char* f : {"000000.occ", "000000.ply", "000000.obj", "000000_surface.ply", "000002.ply", "carve.json",
                        "carve_options.json"})
    EXPECT_TRUE(fs::exists(dir + "/hulls/" + f)) << f;
  ASSERT_EQ(res.records.size(), 3u);
  EXPECT_FALSE(res.records[0].flagged);
  ASSERT_TRUE(res.records[0].truth.has_value());
  EXPECT_GE(res.records[0].truth->contained_fraction, 0.995);
  ASSERT_EQ(res.records[1].unknown_cameras.size(), 2u);
  EXPECT_EQ(res.records[1].unknown_cameras[0].camera, "cam02");
  EXPECT_EQ(res.records[1].unknown_cameras[0].why, "missing");
  EXPECT_NE(res.records[1].unknown_cameras[1].why.find("wrong size"), std::string::npos);
  ASSERT_EQ(res.records[2].unknown_cameras.size(), 1u);
  EXPECT_NE(res.records[2].unknown_cameras[0].why.find("flagged by the keyer: empty (no foreground)"), std::string::npos)
      << res.records[2].unknown_cameras[0].why;

  const nlohmann::json j = nlohmann::json::parse(ReadFile(dir + "/hulls/carve.json"));
  EXPECT_EQ(j["format"], "hullcap-hulls/1");
  EXPECT_TRUE(j["complete"].get<bool>());
  ASSERT_EQ(j["frames"].size(), 3u);
  EXPECT_EQ(j["frames"][1]["flagged"], true);
  EXPECT_EQ(j["frames"][1]["cameras"][2]["used"], false);
  EXPECT_GT(j["frames"][0]["volume_m3"].get<double>(), 0.05);
  EXPECT_TRUE(j["frames"][0].contains("truth"));
  const nlohmann::json o = nlohmann::json::parse(ReadFile(dir + "/hulls/carve_options.json"));
  EXPECT_EQ(o["voxel_size"], 0.01);
  // The written occupancy is the frame's hull.
  const OccupancyGrid occ = LoadOccupancy(dir + "/hulls/000000.occ");
  EXPECT_EQ(occ.OccupiedCount(), res.records[0].result.occupied_voxels);

  // A disk too full for the hulls (HULLCAP_FREE_SPACE_BYTES stands in for it): refused before a
  // frame is carved, the hulls already written left as they were.
  const auto before = fs::last_write_time(dir + "/hulls/000000.occ");
  ::setenv("HULLCAP_FREE_SPACE_BYTES", "1000", 1);
  try {
    CarveSession(dir, opt);
    ADD_FAILURE() << "no refusal";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not enough free disk space for the hulls of 3 frames"), std::string::npos)
        << e.what();
  }
  ::unsetenv("HULLCAP_FREE_SPACE_BYTES");
  EXPECT_EQ(fs::last_write_time(dir + "/hulls/000000.occ"), before);

  // No silhouettes at all: a clear error.
  fs::remove_all(dir + "/silhouettes");
  try {
    CarveSession(dir, opt);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hullcap key"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap
