// FrameFitOptions::Check names the field of every bad value, including the nested root search,
// recovery and refinement options, and the defaults ask for the coarse grid the model prepares.
#include "icp/hierarchical_icp.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace hullcap {
namespace {

struct BadValue {
  std::string field;
  std::function<void(FrameFitOptions*)> set;
};

TEST(FrameFitOptions, CheckNamesEveryBadField) {
  ASSERT_EQ(FrameFitOptions{}.Check(), "");
  const std::vector<BadValue> bad = {
      {"coarse_hinge_step_degrees", [](FrameFitOptions* o) { o->coarse_hinge_step_degrees = 0; }},
      {"coarse_limit_margin_degrees", [](FrameFitOptions* o) { o->coarse_limit_margin_degrees = -1; }},
      {"coarse_min_separation_degrees", [](FrameFitOptions* o) { o->coarse_min_separation_degrees = 200; }},
      {"coarse_min_separation_degrees", [](FrameFitOptions* o) { o->coarse_min_separation_degrees = -1; }},
      {"quick_score_samples", [](FrameFitOptions* o) { o->quick_score_samples = 0; }},
      {"segment_retry_starts", [](FrameFitOptions* o) { o->segment_retry_starts = -1; }},
      {"ranking_max_samples", [](FrameFitOptions* o) { o->root_search.ranking_max_samples = 0; }},
      {"ranking_max_data_points", [](FrameFitOptions* o) { o->root_search.ranking_max_data_points = 0; }},
      {"body_gate_scale", [](FrameFitOptions* o) { o->root_search.body_gate_scale = 0; }},
      {"body_normal_min_dot", [](FrameFitOptions* o) { o->root_search.body_normal_min_dot = 1.5; }},
      {"start_pose_margin", [](FrameFitOptions* o) { o->root_search.start_pose_margin = -0.1; }},
      {"same_distance", [](FrameFitOptions* o) { o->root_search.same_distance = 0; }},
      {"same_angle_degrees", [](FrameFitOptions* o) { o->root_search.same_angle_degrees = 0; }},
      {"same_angle_degrees", [](FrameFitOptions* o) { o->root_search.same_angle_degrees = 181; }},
      {"turned_yaw_degrees", [](FrameFitOptions* o) { o->root_search.turned_yaw_degrees = -5; }},
      {"turned_yaw_degrees", [](FrameFitOptions* o) { o->root_search.turned_yaw_degrees = 181; }},
      {"wide_bases", [](FrameFitOptions* o) { o->recovery.wide_bases = -1; }},
      {"wide_drops", [](FrameFitOptions* o) { o->recovery.wide_drops = {0.15, -0.1}; }},
      {"wide_backs", [](FrameFitOptions* o) { o->recovery.wide_backs = {1.5}; }},
      {"wide_pitches_degrees", [](FrameFitOptions* o) { o->recovery.wide_pitches_degrees = {35, 200}; }},
      {"wide_solved", [](FrameFitOptions* o) { o->recovery.wide_solved = -1; }},
      {"other_solved", [](FrameFitOptions* o) { o->recovery.other_solved = -2; }},
      {"min_pairs", [](FrameFitOptions* o) { o->refine.min_pairs = 0; }},
  };
  for (const BadValue& b : bad) {
    FrameFitOptions o;
    b.set(&o);
    const std::string e = o.Check();
    EXPECT_NE(e.find(b.field), std::string::npos) << b.field << ": \"" << e << "\"";
  }
  // The nested structs say which struct the field is in.
  FrameFitOptions o;
  o.root_search.same_distance = -1;
  EXPECT_EQ(o.Check().rfind("root_search: ", 0), 0u) << o.Check();
  o = FrameFitOptions{};
  o.recovery.wide_solved = -1;
  EXPECT_EQ(o.Check().rfind("recovery: ", 0), 0u) << o.Check();
}

// Values at the edges of the documented ranges are valid.
TEST(FrameFitOptions, RangeEdgesAreValid) {
  FrameFitOptions o;
  o.coarse_limit_margin_degrees = 0;
  o.coarse_min_separation_degrees = 180;
  o.segment_retry_starts = 0;
  o.root_search.start_pose_margin = 0;
  o.root_search.same_angle_degrees = 180;
  o.root_search.turned_yaw_degrees = 0;
  o.root_search.body_normal_min_dot = -1;
  o.recovery.wide_bases = 0;
  o.recovery.wide_drops = {};
  o.recovery.wide_pitches_degrees = {-180, 180};
  o.recovery.wide_solved = 0;
  o.recovery.other_solved = -1;
  EXPECT_EQ(o.Check(), "");
  o.recovery.other_solved = 0;
  EXPECT_EQ(o.Check(), "");
}

// The default options ask for the grid IcpModel prepares, so a frame does not compute it again.
TEST(FrameFitOptions, DefaultsAskForThePreparedCoarseGrid) {
  EXPECT_TRUE(FrameFitOptions{}.CoarseGrid() == CoarseGridSpec{});
  FrameFitOptions o;
  o.coarse_directions = 24;
  EXPECT_TRUE(o.CoarseGrid() != CoarseGridSpec{});
  EXPECT_EQ(o.CoarseGrid().directions, 24);
}

}  // namespace
}  // namespace hullcap
