// A tracked session as the export and report stages read it: the template that tracking used and
// every frame's pose file (<session>/tracking/<frame>.json, docs/formats.md "Tracking").
#pragma once

#include "icp/tracking_io.h"
#include "session/session.h"
#include "skeleton/body_template.h"

#include <string>
#include <vector>

namespace hullcap::app {

struct TrackedSession {
  std::string tracking_dir;
  std::string template_path;
  BodyTemplate body;
  std::vector<TrackedFrame> frames;  // the session's frames that have a pose file, in frame order
};

// tracking_dir "" = <session>/tracking; template_path "" = the template named in tracking.json.
// `what` names the command in messages. Throws InputError when the session was never tracked, the
// template is unknown or unreadable, or a pose file is broken (naming it).
TrackedSession LoadTrackedSession(const Session& session, const std::string& tracking_dir,
                                  const std::string& template_path, const std::string& what);

}  // namespace hullcap::app
