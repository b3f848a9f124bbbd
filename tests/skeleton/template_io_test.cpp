#include "common/atomic_file.h"
#include "common/input_error.h"
#include "tests/support/synthetic_body.h"
#include "skeleton/template_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>

namespace hullcap {
namespace {

BodyTemplate SmallTemplate() {
  SyntheticBodyOptions o;
  o.spacing = 0.03;
  o.facing_deg = 20;
  BodyTemplate t = MakeSyntheticTemplate(MakeSyntheticBody(o));
  t.provenance.scan_session = "/studio/scan_01";
  t.provenance.scan_frame = 4;
  t.provenance.created = "2024-05-01T10:00:00Z";
  t.mesh.vertices = {{0, 0, 1}, {0.1f, 0, 1}, {0, 0.1f, 1}};
  t.mesh.triangles = {{0, 1, 2}};
  t.mesh.vertex_segment = {0, 0, 1};
  return t;
}

std::string TempPath(const char* name) { return (std::filesystem::temp_directory_path() / name).string(); }

TEST(TemplateIo, RoundTripKeepsEverything) {
  const BodyTemplate t = SmallTemplate();
  const std::string path = TempPath("hullcap_template_test.json");
  SaveTemplate(t, path);
  const BodyTemplate b = LoadTemplate(path);
  ASSERT_EQ(b.model.JointCount(), t.model.JointCount());
  for (int i = 0; i < t.model.JointCount(); ++i) {
    const JointDefinition &x = t.model.joint(i), &y = b.model.joint(i);
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.axes, y.axes);
    EXPECT_LT((x.origin - y.origin).norm(), 1e-6);
    EXPECT_LT((x.world_from_fixed - y.world_from_fixed).norm(), 1e-9);
    EXPECT_NEAR(x.bone_length, y.bone_length, 1e-7);
    for (std::size_t k = 0; k < x.axes.size(); ++k) {
      EXPECT_NEAR(x.limits[k].min, y.limits[k].min, 1e-9);
      EXPECT_NEAR(x.limits[k].max, y.limits[k].max, 1e-9);
    }
    EXPECT_LT((t.model.parent_from_fixed(i).matrix() - b.model.parent_from_fixed(i).matrix()).norm(), 1e-5);
  }
  ASSERT_EQ(b.surface.size(), t.surface.size());
  for (int i = 0; i < t.surface.size(); ++i) {
    EXPECT_LT((t.surface.positions[i] - b.surface.positions[i]).norm(), 1e-5f);
    EXPECT_LT((t.surface.normals[i] - b.surface.normals[i]).norm(), 2e-4f);
    EXPECT_EQ(t.surface.segment[i], b.surface.segment[i]);
  }
  EXPECT_EQ(b.mesh.triangles, t.mesh.triangles);
  EXPECT_EQ(b.mesh.vertex_segment, t.mesh.vertex_segment);
  EXPECT_EQ(b.provenance.scan_session, t.provenance.scan_session);
  EXPECT_EQ(b.provenance.scan_frame, 4);
  EXPECT_EQ(b.provenance.created, t.provenance.created);
  EXPECT_LT((b.forward - t.forward).norm(), 1e-6);
  std::filesystem::remove(path);
}

// Each broken file is rejected with a message naming the file and the field.
TEST(TemplateIo, RejectsBrokenFilesNamingTheField) {
  const nlohmann::json good = nlohmann::json::parse(TemplateToJson(SmallTemplate()));
  auto expect = [](const nlohmann::json& j, const std::string& needle) {
    try {
      ParseTemplate(j.dump(), "scan/template.json");
      FAIL() << "accepted: " << needle;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("scan/template.json"), std::string::npos) << m;
      EXPECT_NE(m.find(needle), std::string::npos) << m;
    }
  };
  nlohmann::json j = good;
  j["format"] = "hullcap-template/9";
  expect(j, "format");
  j = good;
  j.erase("joints");
  expect(j, "joints");
  j = good;
  j["joints"][3]["parent"] = "Head";  // listed after Neck
  expect(j, "joints[3].parent");
  j = good;
  j["joints"][2]["world_from_fixed"][0] = 3.0;
  expect(j, "not a rotation");
  j = good;
  j["joints"][6]["limits_deg"] = {{10, -10}};
  expect(j, "min > max");
  j = good;
  j["surface"]["segments"][5] = 40;
  expect(j, "not a joint");
  j = good;
  j["surface"]["positions"].erase(0);
  expect(j, "surface.positions");
  j = good;
  j["surface"]["normals"][0] = "x";
  expect(j, "surface.normals");
  j = good;
  j["mesh"]["triangles"][1] = 99;
  expect(j, "mesh triangle");
  // Numbers no int holds are refused, not cast (a cast would be undefined).
  j = good;
  j["surface"]["count"] = 1e300;
  expect(j, "surface.count");
  j = good;
  j["surface"]["segments"][0] = 3e9;
  expect(j, "surface.segments");
  j = good;
  j["mesh"]["triangles"][0] = -1e19;
  expect(j, "mesh.triangles");
  j = good;
  j["surface"]["segments"][0] = 1.5;
  expect(j, "must be an integer");
  try {
    ParseTemplate(good.dump().substr(0, 500), "scan/template.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not valid JSON"), std::string::npos);
  }
  EXPECT_THROW(LoadTemplate(TempPath("hullcap_no_such_template.json")), InputError);
}

TEST(BodyTemplate, CheckNamesTheProblem) {
  BodyTemplate t = SmallTemplate();
  EXPECT_EQ(t.Check(), "");
  BodyTemplate u = t;
  u.surface.normals[0] *= 2.0f;
  EXPECT_NE(u.Check().find("unit"), std::string::npos);
  u = t;
  u.surface.segment.pop_back();
  EXPECT_NE(u.Check().find("segments"), std::string::npos);
  u = t;
  for (int& s : u.surface.segment)
    if (s == 7) s = 6;  // LeftHand left without points
  EXPECT_NE(u.Check().find("LeftHand"), std::string::npos);
  EXPECT_THROW(SaveTemplate(u, TempPath("hullcap_bad_template.json")), InputError);
}

}  // namespace
}  // namespace hullcap
