#include "tests/support/ground_truth_io.h"

#include "common/atomic_file.h"
#include "common/input_error.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>

namespace hullcap::sim {

namespace fs = std::filesystem;

const Eigen::Vector3d& GroundTruth::Joint(int frame, const std::string& name) const {
  const auto f = joints.find(frame);
  if (f == joints.end()) throw InputError("ground truth has no frame " + std::to_string(frame));
  const auto j = f->second.find(name);
  if (j == f->second.end()) throw InputError("ground truth frame " + std::to_string(frame) + " has no joint '" + name + "'");
  return j->second;
}

namespace {

// Splits one CSV line of `fields` comma-separated values; false when the count differs.
bool SplitCsv(const std::string& line, std::size_t fields, std::vector<std::string>* out) {
  out->clear();
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out->push_back(cell);
  return out->size() == fields;
}

double Number(const std::string& text, const std::string& where) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used != text.size()) throw std::invalid_argument(text);
    return v;
  } catch (const std::exception&) {
    throw InputError(where + ": '" + text + "' is not a number");
  }
}

template <typename Row>
void ReadCsv(const std::string& path, const std::string& header, std::size_t fields, Row row) {
  std::stringstream in(ReadFile(path));
  std::string line;
  if (!std::getline(in, line) || line != header)
    throw InputError("ground truth file '" + path + "': the first line must be '" + header + "'");
  std::vector<std::string> cells;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const std::string where = "'" + path + "' line " + std::to_string(number);
    if (!SplitCsv(line, fields, &cells))
      throw InputError(where + ": expected " + std::to_string(fields) + " comma-separated fields");
    row(cells, where);
  }
}

}  // namespace

GroundTruth LoadGroundTruth(const std::string& session_dir) {
  const fs::path dir = fs::path(session_dir) / "ground_truth";
  const std::string truth_path = (dir / "truth.json").string();
  GroundTruth g;
  try {
    const nlohmann::json j = nlohmann::json::parse(ReadFile(truth_path));
    if (j.at("format") != "hullcap-sim-truth/1") throw InputError("ground truth file '" + truth_path + "' is not hullcap-sim-truth/1");
    g.motion = j.at("motion").get<std::string>();
    g.fps = j.at("fps").get<double>();
    g.first_frame = j.at("first_frame").get<int>();
    g.frame_count = j.at("frame_count").get<int>();
    g.height = j.at("performer").at("height").get<double>();
    g.truth_voxel_size = j.at("truth_voxel_size").get<double>();
    for (const auto& s : j.at("segments")) {
      TrueSegment t;
      t.name = s.at("name").get<std::string>();
      if (!s.at("parent").is_null()) t.parent = s.at("parent").get<std::string>();
      t.bone_length = s.at("bone_length").get<double>();
      g.segments.push_back(t);
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError("ground truth file '" + truth_path + "': a field is missing or mistyped (" + e.what() + ")");
  }
  ReadCsv((dir / "joints.csv").string(), "frame,joint,x,y,z", 5, [&](const std::vector<std::string>& c, const std::string& where) {
    g.joints[int(Number(c[0], where))][c[1]] = Eigen::Vector3d(Number(c[2], where), Number(c[3], where), Number(c[4], where));
  });
  ReadCsv((dir / "segments.csv").string(), "frame,segment,qw,qx,qy,qz", 6,
          [&](const std::vector<std::string>& c, const std::string& where) {
            g.segment_rotations[int(Number(c[0], where))][c[1]] =
                Eigen::Quaterniond(Number(c[2], where), Number(c[3], where), Number(c[4], where), Number(c[5], where));
          });
  return g;
}

std::string TrueSilhouettePath(const std::string& session_dir, const std::string& camera, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.png", frame);
  return (fs::path(session_dir) / "ground_truth" / "silhouettes" / camera / name).string();
}

std::string TrueOccupancyPath(const std::string& session_dir, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "%06d.occ", frame);
  return (fs::path(session_dir) / "ground_truth" / "occupancy" / name).string();
}

}  // namespace hullcap::sim
