#include "studio_app/app_tracked_session.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "session/session_layout.h"
#include "skeleton/template_io.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>

namespace hullcap::app {
namespace fs = std::filesystem;

TrackedSession LoadTrackedSession(const Session& session, const std::string& tracking_dir,
                                  const std::string& template_path, const std::string& what) {
  TrackedSession t;
  const fs::path tracking = tracking_dir.empty() ? fs::path(SessionLayout(session.dir()).TrackingDir()) : fs::path(tracking_dir);
  t.tracking_dir = tracking.string();
  if (!fs::is_directory(tracking))
    throw InputError(what + ": " + tracking.string() + " does not exist; run 'hullcap track' on the session first.");
  t.template_path = template_path;
  if (t.template_path.empty()) {
    const fs::path summary = tracking / "tracking.json";
    if (!fs::exists(summary))
      throw InputError(what + ": " + summary.string() + " is missing, so the template is unknown; give --template.");
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(ReadFile(summary.string()));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(summary.string() + ": not valid JSON (" + std::string(e.what()) + ").");
    }
    if (!j.contains("template") || !j["template"].is_string() || j["template"].get<std::string>().empty())
      throw InputError(summary.string() + ": field 'template' is missing; give --template.");
    t.template_path = j["template"].get<std::string>();
    if (fs::path(t.template_path).is_relative() && !fs::exists(t.template_path))
      t.template_path = (fs::path(session.dir()) / t.template_path).string();
  }
  t.body = LoadTemplate(t.template_path);
  for (int f = session.first_frame(); f < session.end_frame(); ++f) {
    const fs::path p = TrackingFiles(tracking.string()).Frame(f);
    if (fs::exists(p)) t.frames.push_back(LoadTrackedFrame(t.body.model, p.string()));
  }
  if (t.frames.empty())
    throw InputError(what + ": " + tracking.string() + " holds no pose file of the session's frames " +
                     std::to_string(session.first_frame()) + ".." + std::to_string(session.end_frame() - 1) + ".");
  return t;
}

}  // namespace hullcap::app
