#include "sim/simulate.h"

#include "common/free_space.h"
#include "common/input_error.h"
#include "common/atomic_file.h"
#include "common/image_codec.h"
#include "session/occupancy_io.h"
#include "session/session.h"
#include "rigs/voxel_grid.h"
#include "session/session_layout.h"
#include "sim/closed_surface.h"
#include "sim/counter_rng.h"
#include "sim/mocap_retarget.h"
#include "sim/occupancy.h"

#include <nlohmann/json.hpp>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

namespace hullcap::sim {

namespace fs = std::filesystem;

std::string SimulateOptions::Check() const {
  if (out_dir.empty()) return "out_dir: a session folder to write is needed";
  if (rig.cameras.empty()) return "rig: the rig has no cameras";
  if (const std::string e = performer.Check(); !e.empty()) return "performer." + e;
  if (const std::string e = studio.Check(); !e.empty()) return "studio." + e;
  if (const std::string e = scan_pose.Check(); !e.empty()) return e;
  if (frame_count == 0 || frame_count < -1) return "frame_count must be at least 1 (or -1 for the motion's default)";
  if (first_frame < 0) return "first_frame must not be negative";
  if (!(fps > 0 && fps <= 1000)) return "fps must be in (0, 1000]";
  if (clean_plate_frames < 0) return "clean_plate_frames must not be negative";
  if (!(truth_voxel_size == 0 || (truth_voxel_size >= 0.002 && truth_voxel_size <= 0.1)))
    return "truth_voxel_size must be 0 (none) or between 0.002 and 0.1 metres";
  return {};
}

namespace {

std::uint64_t FrameSeed(std::uint64_t seed, int frame) { return HashCombine(seed, std::uint64_t(frame)); }
std::uint64_t CleanPlateSeed(std::uint64_t seed, int k) {
  return HashCombine(HashCombine(seed, 0xc1ea9b1a7eULL), std::uint64_t(k));
}

void WritePng(const std::string& path, const cv::Mat& image) {
  const std::vector<std::uint8_t> bytes = EncodePng(image, 1);
  WriteFileAtomically(path, bytes.data(), bytes.size());
}

void MakeDirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw InputError("cannot create folder '" + p.string() + "': " + ec.message());
}

}  // namespace

SimulateResult Simulate(const SimulateOptions& o, const std::function<void(int, int)>& progress) {
  if (const std::string err = o.Check(); !err.empty()) throw InputError("simulate options: " + err);
  const auto t0 = std::chrono::steady_clock::now();
  const Performer performer(o.performer);
  const StudioRenderer renderer(o.rig, o.studio);
  const int frames = o.frame_count >= 0 ? o.frame_count
                     : o.mocap          ? o.mocap->FrameCount(o.fps)
                                        : DefaultFrameCount(o.motion);
  const std::unique_ptr<const MocapMotion> mocap =
      o.mocap ? std::make_unique<const MocapMotion>(o.mocap, performer) : nullptr;

  SessionInfo info;
  info.kind = o.motion == Motion::kScanPose ? SessionKind::kScan : SessionKind::kPerformance;
  info.fps = o.fps;
  info.frame_count = frames;
  info.first_frame = o.first_frame;
  nlohmann::json extra;
  extra["simulated"] = true;
  extra["ground_truth"] = "ground_truth/truth.json";
  info.extra_json = extra.dump();
  {
    double pixels = 0;
    for (const Camera& c : o.rig.cameras) pixels += double(c.width) * c.height;
    // Frames and clean plates, plus the true silhouettes (masks) of every frame.
    RequireFreeSpace(o.out_dir,
                     std::uintmax_t(pixels * ((frames + o.clean_plate_frames) * kMinPngFrameBytesPerPixel +
                                              frames * kMinPngMaskBytesPerPixel)),
                     "a simulated session of " + std::to_string(frames) + " frames");
  }
  SessionWriter writer(o.out_dir, info, o.rig);
  const fs::path dir(o.out_dir);
  const SessionLayout layout(dir.string());
  // Folders first, so parallel writers never race to create them.
  for (const Camera& c : o.rig.cameras) {
    MakeDirs(layout.FramesDir(c.name));
    if (o.clean_plate_frames > 0) MakeDirs(layout.CleanPlateDir(c.name));
    if (o.write_true_silhouettes) MakeDirs(fs::path(layout.TruthSilhouettesDir()) / c.name);
  }
  if (o.truth_voxel_size > 0) MakeDirs(layout.TruthOccupancyDir());

  // The performer stands at the capture volume's centre.
  const Eigen::Vector3d place(o.rig.capture_volume.Centre().x(), o.rig.capture_volume.Centre().y(), 0.0);
  const VoxelGrid grid = o.truth_voxel_size > 0 ? VoxelGrid::Over(o.rig.capture_volume, o.truth_voxel_size) : VoxelGrid();
  const int blur = o.studio.motion_blur_samples > 1 ? o.studio.motion_blur_samples : 1;
  const int total = frames + o.clean_plate_frames;

  std::string joints = "frame,joint,x,y,z\n", segments = "frame,segment,qw,qx,qy,qz\n";
  char line[256];
  for (int n = 0; n < frames; ++n) {
    const int frame = o.first_frame + n;
    std::vector<SimPose> poses;
    for (int i = 0; i < blur; ++i) {
      const double offset = blur > 1 ? (double(i) / (blur - 1) - 0.5) * o.studio.shutter : 0.0;
      SimPose p = o.motion == Motion::kScanPose ? ScanPoseWith(performer, o.scan_pose)
                                                 : MotionPoseAt(o.motion, performer, (frame + offset) / o.fps);
      if (mocap) p = mocap->PoseAt((frame + offset) / o.fps);
      p.root_position += place;
      poses.push_back(p);
    }
    const SimPose& pose = poses[poses.size() / 2];
    const std::vector<RenderedView> views = renderer.RenderFramesetShutter(performer, poses, FrameSeed(o.seed, frame));
    tbb::parallel_for(0, o.rig.CameraCount(), [&](int c) {
      writer.WriteFrame(c, frame, views[c].image);
      if (o.write_true_silhouettes)
        WritePng(layout.TruthSilhouettePath(o.rig.cameras[c].name, frame), views[c].true_mask);
    });
    if (o.truth_voxel_size > 0) {
      OccupancyGrid occ;
      occ.grid = grid;
      occ.occupied = TrueOccupancy(performer.PosedMesh(pose), grid);
      SaveOccupancy(occ, layout.TruthOccupancyPath(frame));
    }
    const PoseTruth t = performer.Truth(pose);
    auto joint_row = [&](const char* name, const Eigen::Vector3d& p) {
      std::snprintf(line, sizeof line, "%d,%s,%.6f,%.6f,%.6f\n", frame, name, p.x(), p.y(), p.z());
      joints += line;
    };
    for (int s = 0; s < kSimSegmentCount; ++s) {
      joint_row(SegmentName(SimSegment(s)), t.joint_position[s]);
      Eigen::Quaterniond q = t.segment_rotation[s].normalized();
      if (q.w() < 0) q.coeffs() = -q.coeffs();  // one sign, so files compare
      std::snprintf(line, sizeof line, "%d,%s,%.9f,%.9f,%.9f,%.9f\n", frame, SegmentName(SimSegment(s)), q.w(), q.x(),
                    q.y(), q.z());
      segments += line;
    }
    joint_row("HeadCentre", t.head_centre);
    joint_row("HeadTop", t.head_top);
    if (progress) progress(n + 1, total);
  }
  for (int k = 0; k < o.clean_plate_frames; ++k) {
    tbb::parallel_for(0, o.rig.CameraCount(),
                      [&](int c) { writer.WriteCleanPlate(c, k, renderer.RenderCleanPlate(c, CleanPlateSeed(o.seed, k))); });
    if (progress) progress(frames + k + 1, total);
  }

  // truth.json: what the ground truth is of, and how to read it.
  const TriangleMesh rest = performer.PosedMesh(performer.RestPose());
  float top = -1e9f, bottom = 1e9f;
  for (const auto& v : rest.vertices) top = std::max(top, v.z()), bottom = std::min(bottom, v.z());
  nlohmann::json j;
  j["format"] = "hullcap-sim-truth/1";
  j["performer"] = {{"height", o.performer.height},
                    {"build", o.performer.build},
                    {"seed", o.performer.seed},
                    {"clothing", ClothingName(o.performer.clothing)},
                    {"mesh_cell", performer.MeshCell()}};
  if (!o.performer.proportions.IsDefault()) {
    const BodyProportions& p = o.performer.proportions;
    j["performer"]["proportions"] = {{"upper_arm", p.upper_arm},   {"forearm", p.forearm},
                                     {"hand", p.hand},             {"thigh", p.thigh},
                                     {"shank", p.shank},           {"foot", p.foot},
                                     {"trunk", p.trunk},           {"neck", p.neck},
                                     {"head", p.head},             {"shoulder_width", p.shoulder_width},
                                     {"hip_width", p.hip_width},   {"trunk_depth", p.trunk_depth},
                                     {"limb_girth", p.limb_girth}, {"torso_girth", p.torso_girth}};
  }
  if (o.motion == Motion::kScanPose) {
    const ScanPoseOptions& sp = o.scan_pose;
    const ScanPoseOptions ideal;
    if (sp.arm_abduction_deg != ideal.arm_abduction_deg || sp.arm_flexion_deg != ideal.arm_flexion_deg ||
        sp.arm_rotation_deg != ideal.arm_rotation_deg || sp.elbow_flexion_deg != ideal.elbow_flexion_deg ||
        sp.hip_abduction_deg != ideal.hip_abduction_deg || sp.knee_flexion_deg != ideal.knee_flexion_deg ||
        sp.lean_deg != ideal.lean_deg || sp.side_lean_deg != ideal.side_lean_deg || sp.turn_deg != ideal.turn_deg ||
        sp.asymmetry != ideal.asymmetry)
      j["scan_pose"] = {{"arm_abduction_deg", sp.arm_abduction_deg}, {"arm_flexion_deg", sp.arm_flexion_deg},
                        {"arm_rotation_deg", sp.arm_rotation_deg},   {"elbow_flexion_deg", sp.elbow_flexion_deg},
                        {"hip_abduction_deg", sp.hip_abduction_deg}, {"knee_flexion_deg", sp.knee_flexion_deg},
                        {"lean_deg", sp.lean_deg},                   {"side_lean_deg", sp.side_lean_deg},
                        {"turn_deg", sp.turn_deg},                   {"asymmetry", sp.asymmetry}};
  }
  nlohmann::json segs = nlohmann::json::array();
  for (int s = 0; s < kSimSegmentCount; ++s) {
    const SimSegment seg = SimSegment(s);
    segs.push_back({{"name", SegmentName(seg)},
                    {"parent", s == 0 ? nlohmann::json(nullptr) : nlohmann::json(SegmentName(SegmentParent(seg)))},
                    {"bone_length", performer.BoneLength(seg)}});
  }
  j["segments"] = segs;
  j["landmarks"] = {"HeadCentre", "HeadTop"};
  j["motion"] = MotionName(o.motion);
  if (o.mocap) {
    j["motion"] = "bvh";
    j["mocap"] = {{"source", o.mocap->source},
                  {"map", o.mocap->map_name},
                  {"up", o.mocap->up_axis},
                  {"start_seconds", o.mocap->options.start_seconds},
                  {"floor", MocapFloorName(o.mocap->options.floor)}};
  }
  j["fps"] = o.fps;
  j["first_frame"] = o.first_frame;
  j["frame_count"] = frames;
  j["truth_voxel_size"] = o.truth_voxel_size;
  if (o.truth_voxel_size > 0)
    j["occupancy_grid"] = {{"origin", {grid.origin.x(), grid.origin.y(), grid.origin.z()}},
                           {"voxel_size", grid.voxel_size},
                           {"dims", {grid.dims.x(), grid.dims.y(), grid.dims.z()}}};
  j["skin"] = {{"vertices", performer.VertexCount()},
               {"triangles", performer.Triangles().size()},
               {"rest_volume_m3", SignedVolume(rest)},
               {"rest_height_m", double(top - bottom)}};
  j["noise_seed"] = o.seed;
  j["studio"] = {{"uneven_lighting", o.studio.uneven_lighting},
                 {"contact_shadow", o.studio.contact_shadow},
                 {"shadows", ShadowStyleName(o.studio.shadows)},
                 {"light_gradient", o.studio.light_gradient},
                 {"blue_spill", o.studio.blue_spill},
                 {"noise_sigma", o.studio.noise_sigma},
                 {"motion_blur_samples", o.studio.motion_blur_samples},
                 {"shutter", o.studio.shutter},
                 {"lens_blur_sigma", o.studio.lens_blur_sigma}};
  j["clean_plate_frames"] = o.clean_plate_frames;
  j["true_silhouettes"] = o.write_true_silhouettes;
  j["conventions"] = {
      {"world", "metres, Z up, floor at z = 0"},
      {"facing", "at zero heading the performer faces -Y; the performer's left is +X"},
      {"rest_pose", "all segment rotations identity: upright, legs and arms straight down, every segment frame "
                    "aligned with the world axes"},
      {"joints", "joints.csv: segment origins (proximal joint centres) and landmarks, world metres"},
      {"segments", "segments.csv: world_from_segment rotation, unit quaternion (w, x, y, z) with w >= 0"},
      {"silhouettes", "pixel-centre coverage of the skin, 255 = body"},
      {"occupancy", "voxel centre inside the skin (winding number > 0)"}};
  writer.WriteExtraFile("ground_truth/truth.json", j.dump(2) + "\n");
  writer.WriteExtraFile("ground_truth/joints.csv", joints);
  writer.WriteExtraFile("ground_truth/segments.csv", segments);
  writer.Finish();

  SimulateResult r;
  r.session_dir = o.out_dir;
  r.frames_written = frames;
  r.clean_plate_frames = o.clean_plate_frames;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hullcap::sim
