#include "icp/functional/functional_session.h"

#include "icp/track_session.h"
#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session.h"
#include "session/session_layout.h"
#include "skeleton/template_io.h"

#include <nlohmann/json.hpp>

#include <filesystem>

namespace hullcap {

namespace fs = std::filesystem;

std::string FunctionalSessionOptions::Check() const {
  if (std::string p = joints.Check(); !p.empty()) return p;
  if (frame_step < 1) return "frame_step must be at least 1.";
  if (frame_count == 0 || frame_count < -1) return "frame_count must be at least 1 (or -1 for all).";
  return "";
}

FunctionalSessionResult RefineTemplateFromTrial(const std::string& template_path, const std::string& trial_dir,
                                                const FunctionalSessionOptions& o,
                                                const std::function<void(int, int)>& progress) {
  if (const std::string p = o.Check(); !p.empty()) throw InputError("range-of-motion options: " + p);
  const BodyTemplate seed = LoadTemplate(template_path);
  const Session trial = Session::Open(trial_dir);
  const std::string hulls = SessionLayout(trial_dir).HullsDir();
  if (!fs::is_directory(hulls))
    throw InputError("range-of-motion session '" + trial_dir +
                     "' has no hulls/: run 'hullcap key' and 'hullcap carve' on it first.");
  const int first = o.first_frame >= 0 ? o.first_frame : trial.first_frame();
  const int end = o.frame_count > 0 ? std::min(trial.end_frame(), first + o.frame_count) : trial.end_frame();
  FunctionalSessionResult res;
  std::vector<TrialFrame> frames;
  for (int f = first; f < end; f += o.frame_step) {
    TrialFrame t;
    t.frame = f;
    std::string file, why;
    if (!LoadHullSurface(hulls, f, &t.points, &t.normals, &file, &why)) {
      res.skipped.push_back(why);
      continue;
    }
    frames.push_back(std::move(t));
  }
  if (frames.empty())
    throw InputError("range-of-motion session '" + trial_dir + "': no frame between " + std::to_string(first) +
                     " and " + std::to_string(end - 1) + " has a usable hull.");
  res.refinement = RefineJointCentres(seed, frames, o.joints, progress);
  res.template_path = template_path;
  res.seed_path = (fs::path(template_path).parent_path() / "template_seed.json").string();
  res.report_path = (fs::path(template_path).parent_path() / "functional.json").string();
  // The seed first, so the scan's own template is never lost.
  SaveTemplate(seed, res.seed_path);
  SaveTemplate(res.refinement.body_template, template_path);
  WriteFileAtomically(res.report_path, FunctionalReportToJson(res, trial_dir));
  return res;
}

std::string FunctionalReportToJson(const FunctionalSessionResult& r, const std::string& trial_dir) {
  const FunctionalJointResult& f = r.refinement;
  nlohmann::json j;
  j["format"] = "hullcap-functional/1";
  j["trial"] = trial_dir;
  j["frames_total"] = f.frames_total;
  j["frames_fitted"] = f.frames_fitted;
  j["inlier_ratio_before"] = f.inlier_before;
  j["inlier_ratio_after"] = f.inlier_after;
  j["seconds"] = f.seconds;
  j["skipped"] = r.skipped;
  nlohmann::json joints = nlohmann::json::array();
  for (const FunctionalJoint& fj : f.joints) {
    auto v = [](const Eigen::Vector3d& x) { return nlohmann::json::array({x.x(), x.y(), x.z()}); };
    joints.push_back({{"joint", fj.name},
                      {"moved", fj.moved},
                      {"note", fj.note},
                      {"before", v(fj.before)},
                      {"after", v(fj.after)},
                      {"distance_m", fj.distance},
                      {"rms_before_m", fj.rms_before},
                      {"rms_after_m", fj.rms_after},
                      {"range_deg", fj.range_deg},
                      {"determined_axes", fj.determined_axes},
                      {"frames", fj.frames}});
  }
  j["joints"] = joints;
  nlohmann::json bones = nlohmann::json::object();
  for (std::size_t i = 0; i < f.bone_after.size(); ++i)
    bones[f.body_template.model.name(int(i))] = {{"before_m", f.bone_before[i]}, {"after_m", f.bone_after[i]}};
  j["bones"] = bones;
  return j.dump(1) + "\n";
}

}  // namespace hullcap
