#include "common/contained_path.h"

#include "common/input_error.h"
#include "rigs/rig_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

namespace hullcap {
namespace {

namespace fs = std::filesystem;

TEST(ContainedPath, KeepsPathsInsideTheFolder) {
  EXPECT_EQ(fs::path(ContainedPath("/s", "rig.json", "w")), fs::path("/s/rig.json"));
  EXPECT_EQ(fs::path(ContainedPath("/s", "./cameras/cam00.raw", "w")), fs::path("/s/cameras/cam00.raw"));
  EXPECT_EQ(fs::path(ContainedPath("/s", "sub/../rig.json", "w")), fs::path("/s/rig.json"));
  for (const char* bad : {"../rig.json", "a/../../rig.json", "/etc/passwd", "", ".", "sub/.."}) {
    try {
      ContainedPath("/s", bad, "session.json, field 'rig'");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("session.json, field 'rig'"), std::string::npos) << m;
      EXPECT_NE(m.find("must stay inside the file's folder"), std::string::npos) << m;
    }
  }
}

TEST(ContainedPath, SafeFileNames) {
  for (const char* ok : {"cam00", "Cam 12", "left-top_3", "a.b"}) EXPECT_TRUE(IsSafeFileName(ok)) << ok;
  for (const char* bad : {"", ".", "..", "../x", "a/b", "a\\b", "c:", "tab\there"}) EXPECT_FALSE(IsSafeFileName(bad)) << bad;
  EXPECT_FALSE(IsSafeFileName(std::string(256, 'a')));
}

// A rig whose camera name would lead its frame folder out of the session is refused, naming the
// camera and the field; a session.json whose rig lies outside its folder is refused naming the field.
TEST(ContainedPath, RigsAndSessionsCannotNamePathsOutsideTheirFolder) {
  Rig rig = MakeRingRig(RingRigOptions{});
  rig.cameras[3].name = "../../escape";
  try {
    ValidateRig(rig, "rig.json");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("camera 3"), std::string::npos) << m;
    EXPECT_NE(m.find("'name'"), std::string::npos) << m;
  }
  const fs::path dir = fs::temp_directory_path() / ("hullcap_contained_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  SessionInfo info;
  info.kind = SessionKind::kPerformance;
  info.frame_count = 0;
  SessionWriter(dir.string(), info, MakeRingRig(RingRigOptions{})).Finish();
  EXPECT_NO_THROW(Session::Open(dir.string()));
  nlohmann::json j = nlohmann::json::parse(std::ifstream(dir / "session.json"));
  fs::copy_file(dir / j["rig"].get<std::string>(), dir.parent_path() / "hullcap_outside_rig.json",
                fs::copy_options::overwrite_existing);
  j["rig"] = "../hullcap_outside_rig.json";
  std::ofstream(dir / "session.json") << j.dump();
  try {
    Session::Open(dir.string());
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("field 'rig'"), std::string::npos) << m;
    EXPECT_NE(m.find("leads out of the folder"), std::string::npos) << m;
  }
  fs::remove(dir.parent_path() / "hullcap_outside_rig.json");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap
