#include "capture/keying/keyer_options.h"

#include "common/input_error.h"

#include <gtest/gtest.h>

namespace hullcap::keying {
namespace {

TEST(KeyerOptions, DefaultsAreValid) { EXPECT_EQ(KeyerOptions().Check(), ""); }

TEST(KeyerOptions, CheckNamesTheWrongField) {
  struct Case {
    const char* field;
    void (*spoil)(KeyerOptions&);
  };
  const Case cases[] = {
      {"chroma.hue_centre_deg", [](KeyerOptions& o) { o.chroma.hue_centre_deg = 400; }},
      {"chroma.hue_half_width_deg", [](KeyerOptions& o) { o.chroma.hue_half_width_deg = 0; }},
      {"chroma.saturation_min", [](KeyerOptions& o) { o.chroma.saturation_min = 1.5; }},
      {"chroma.value_min", [](KeyerOptions& o) { o.chroma.value_min = -0.1; }},
      {"stat.min_clean_plates", [](KeyerOptions& o) { o.stat.min_clean_plates = 0; }},
      {"stat.threshold", [](KeyerOptions& o) { o.stat.threshold = 0.5; }},
      {"stat.sigma_floor", [](KeyerOptions& o) { o.stat.sigma_floor = 0; }},
      {"stat.near_threshold", [](KeyerOptions& o) { o.stat.near_threshold = 2; }},
      {"shadow.alpha_min", [](KeyerOptions& o) { o.shadow.alpha_min = 1.2; }},
      {"shadow.alpha_max", [](KeyerOptions& o) { o.shadow.alpha_max = 0.9; }},
      {"shadow.chroma_threshold", [](KeyerOptions& o) { o.shadow.chroma_threshold = -1; }},
      {"shadow.chroma_fraction", [](KeyerOptions& o) { o.shadow.chroma_fraction = 0.9; }},
      {"shadow.hard_alpha_min", [](KeyerOptions& o) { o.shadow.hard_alpha_min = 0; }},
      {"shadow.spill_radius", [](KeyerOptions& o) { o.shadow.spill_radius = 9; }},
      {"shadow.floor_reach", [](KeyerOptions& o) { o.shadow.floor_reach = -1; }},
      {"cleanup.open_radius", [](KeyerOptions& o) { o.cleanup.open_radius = -1; }},
      {"cleanup.close_radius", [](KeyerOptions& o) { o.cleanup.close_radius = 99; }},
      {"cleanup.min_component_fraction", [](KeyerOptions& o) { o.cleanup.min_component_fraction = 2; }},
      {"cleanup.min_component_of_largest", [](KeyerOptions& o) { o.cleanup.min_component_of_largest = 2; }},
      {"cleanup.max_hole_fraction", [](KeyerOptions& o) { o.cleanup.max_hole_fraction = -1; }},
      {"cleanup.trimap_radius", [](KeyerOptions& o) { o.cleanup.trimap_radius = -2; }},
      {"checks.max_foreground_fraction", [](KeyerOptions& o) { o.checks.max_foreground_fraction = 0; }},
      {"checks.min_foreground_fraction", [](KeyerOptions& o) { o.checks.min_foreground_fraction = 0.9; }},
      {"checks.min_brightness_ratio", [](KeyerOptions& o) { o.checks.min_brightness_ratio = 1; }},
  };
  for (const Case& c : cases) {
    KeyerOptions o;
    c.spoil(o);
    const std::string e = o.Check();
    EXPECT_NE(e.find(c.field), std::string::npos) << c.field << ": " << e;
  }
}

TEST(KeyerOptions, JsonRoundTripKeepsEveryField) {
  KeyerOptions o;
  o.chroma.hue_centre_deg = 231.5;
  o.chroma.saturation_min = 0.31;
  o.stat.threshold = 6.25;
  o.stat.min_clean_plates = 12;
  o.shadow.enabled = false;
  o.shadow.alpha_min = 0.2;
  o.shadow.hard_alpha_min = 0.15;
  o.shadow.spill_radius = 4;
  o.shadow.floor_reach = 1.5;
  o.cleanup.close_radius = 2;
  o.cleanup.trimap_radius = 3;
  o.checks.max_foreground_fraction = 0.7;
  const KeyerOptions back = KeyerOptions::FromJson(o.ToJson(), "test");
  EXPECT_EQ(back.ToJson(), o.ToJson());
  EXPECT_DOUBLE_EQ(back.chroma.hue_centre_deg, 231.5);
  EXPECT_FALSE(back.shadow.enabled);
  EXPECT_EQ(back.cleanup.trimap_radius, 3);
}

TEST(KeyerOptions, PartialJsonKeepsDefaults) {
  const KeyerOptions o = KeyerOptions::FromJson(R"({"stat":{"threshold":7}})", "opts.json");
  EXPECT_DOUBLE_EQ(o.stat.threshold, 7.0);
  EXPECT_DOUBLE_EQ(o.chroma.hue_centre_deg, KeyerOptions().chroma.hue_centre_deg);
}

TEST(KeyerOptions, BadJsonNamesFileAndField) {
  try {
    KeyerOptions::FromJson(R"({"shadow":{"alpha_min":"dark"}})", "opts.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("opts.json"), std::string::npos) << m;
    EXPECT_NE(m.find("shadow.alpha_min"), std::string::npos) << m;
  }
  try {
    KeyerOptions::FromJson(R"({"stat":{"threshold":0.1}})", "opts.json");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stat.threshold"), std::string::npos) << e.what();
  }
  EXPECT_THROW(KeyerOptions::FromJson("{not json", "opts.json"), InputError);
}

}  // namespace
}  // namespace hullcap::keying
