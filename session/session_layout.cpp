#include "session/session_layout.h"

#include <cstdio>
#include <filesystem>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
std::string Join(const std::string& a, const std::string& b) { return (fs::path(a) / b).string(); }
}  // namespace

std::string FrameName(int frame) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%06d", frame);
  return buf;
}

std::string HullFiles::Occupancy(int frame) const { return Join(dir_, FrameName(frame) + ".occ"); }
std::string HullFiles::Surface(int frame) const { return Join(dir_, FrameName(frame) + "_surface.ply"); }
std::string HullFiles::Mesh(int frame, const std::string& extension) const {
  return Join(dir_, FrameName(frame) + "." + extension);
}
std::string HullFiles::Index() const { return Join(dir_, "carve.json"); }
std::string HullFiles::Options() const { return Join(dir_, "carve_options.json"); }

std::string TrackingFiles::Frame(int frame) const { return Join(dir_, FrameName(frame) + ".json"); }
std::string TrackingFiles::Summary() const { return Join(dir_, "tracking.json"); }
std::string TrackingFiles::Options() const { return Join(dir_, "track_options.json"); }
std::string TrackingFiles::AnglesCsv() const { return Join(dir_, "angles.csv"); }
std::string TrackingFiles::JointsCsv() const { return Join(dir_, "joints.csv"); }

std::string FrameRecordsDir(const std::string& stage_dir) { return stage_dir + "/frame_records"; }
std::string FrameRecordPath(const std::string& records_dir, int frame) {
  return Join(records_dir, FrameName(frame) + ".json");
}

std::string SessionLayout::In(const std::string& relative) const { return Join(dir_, relative); }
std::string SessionLayout::SessionFile() const { return In("session.json"); }
std::string SessionLayout::FramesDir(const std::string& camera) const { return Join(In("frames"), camera); }
std::string SessionLayout::FramePath(const std::string& camera, int frame, const std::string& extension) const {
  return Join(FramesDir(camera), FrameName(frame) + "." + extension);
}
std::string SessionLayout::CleanPlateDir(const std::string& camera) const { return Join(In("clean_plate"), camera); }
std::string SessionLayout::CleanPlatePath(const std::string& camera, int k, const std::string& extension) const {
  return Join(CleanPlateDir(camera), FrameName(k) + "." + extension);
}

std::string SessionLayout::SilhouettesDir() const { return In("silhouettes"); }
std::string SessionLayout::SilhouetteDir(const std::string& camera) const { return Join(SilhouettesDir(), camera); }
std::string SessionLayout::SilhouettePath(const std::string& camera, int frame) const {
  return Join(SilhouetteDir(camera), FrameName(frame) + ".png");
}
std::string SessionLayout::PreviewDir(const std::string& camera) const {
  return Join(Join(SilhouettesDir(), "preview"), camera);
}
std::string SessionLayout::PreviewPath(const std::string& camera, int frame) const {
  return Join(PreviewDir(camera), FrameName(frame) + ".jpg");
}
std::string SessionLayout::KeyingReport() const { return Join(SilhouettesDir(), "keying.json"); }
std::string SessionLayout::KeyOptions() const { return Join(SilhouettesDir(), "key_options.json"); }

std::string SessionLayout::HullsDir() const { return In("hulls"); }
std::string SessionLayout::TemplateDir() const { return In("template"); }
std::string SessionLayout::TemplatePath() const { return Join(TemplateDir(), "template.json"); }
std::string SessionLayout::TrackingDir() const { return In("tracking"); }
std::string SessionLayout::ExportDir() const { return In("export"); }
std::string SessionLayout::ReportDir() const { return In("report"); }
std::string SessionLayout::ReviewDir() const { return In("review"); }

std::string SessionLayout::TruthDir() const { return In("ground_truth"); }
std::string SessionLayout::TruthFile() const { return Join(TruthDir(), "truth.json"); }
std::string SessionLayout::TruthJoints() const { return Join(TruthDir(), "joints.csv"); }
std::string SessionLayout::TruthSegments() const { return Join(TruthDir(), "segments.csv"); }
std::string SessionLayout::TruthRig() const { return Join(TruthDir(), "rig.json"); }
std::string SessionLayout::TruthSilhouettesDir() const { return Join(TruthDir(), "silhouettes"); }
std::string SessionLayout::TruthSilhouettePath(const std::string& camera, int frame) const {
  return Join(Join(TruthSilhouettesDir(), camera), FrameName(frame) + ".png");
}
std::string SessionLayout::TruthOccupancyDir() const { return Join(TruthDir(), "occupancy"); }
std::string SessionLayout::TruthOccupancyPath(int frame) const {
  return Join(TruthOccupancyDir(), FrameName(frame) + ".occ");
}

}  // namespace hullcap
