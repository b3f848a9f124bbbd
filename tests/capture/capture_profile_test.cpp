#include "capture/capture_profile.h"

#include "common/input_error.h"
#include "rigs/ring_rig.h"

#include <gtest/gtest.h>

namespace hullcap::capture {
namespace {

std::string ErrorOf(const std::string& json) {
  try {
    ParseCaptureProfile(json, "profile.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CaptureProfile, EmptyObjectIsTheDefault) {
  const CaptureProfile p = ParseCaptureProfile("{}", "x");
  const CaptureProfile d;
  EXPECT_EQ(p.pixel_format, d.pixel_format);
  EXPECT_EQ(p.frame_rate, d.frame_rate);
  EXPECT_FALSE(p.exposure_us.has_value());
  EXPECT_EQ(p.Check(), "");
}

TEST(CaptureProfile, RoundTripsEveryField) {
  CaptureProfile p;
  p.name = "studio-a";
  p.pixel_format = PixelFormat::kBayerGB8;
  p.offset_x = 16;
  p.offset_y = 8;
  p.exposure_us = 8000;
  p.gain = 2.5;
  p.frame_rate = 25;
  p.trigger = TriggerMode::kLine;
  p.trigger_source = "Line1";
  p.trigger_activation = "FallingEdge";
  p.features = {{"BalanceWhiteAuto", "Off"}, {"BlackLevel", "4"}};
  p.cameras["cam03"].exposure_us = 12000;
  p.cameras["cam03"].features = {{"ReverseX", "true"}};
  p.packet_size = 8000;
  p.packet_delay_ns = 2000;
  p.socket_buffer_bytes = 8 << 20;
  p.packet_resend = false;
  p.packet_socket = false;
  p.frame_retention_ms = 80;
  p.buffers_per_camera = 24;
  p.grouping = Grouping::kTimestamp;
  p.clock = TimestampClock::kHost;
  p.group_window = 0.3;
  p.frameset_timeout_ms = 400;
  p.keep_incomplete = false;
  p.lock_step = false;
  const CaptureProfile q = ParseCaptureProfile(CaptureProfileToJson(p), "round trip");
  EXPECT_EQ(CaptureProfileToJson(q), CaptureProfileToJson(p));
  EXPECT_EQ(q.pixel_format, PixelFormat::kBayerGB8);
  EXPECT_EQ(*q.exposure_us, 8000);
  EXPECT_EQ(q.trigger, TriggerMode::kLine);
  EXPECT_EQ(q.trigger_source, "Line1");
  ASSERT_EQ(q.features.size(), 2u);
  EXPECT_EQ(q.features[0].first, "BalanceWhiteAuto");  // order kept: features are applied in order
  EXPECT_EQ(*q.cameras.at("cam03").exposure_us, 12000);
  EXPECT_EQ(q.cameras.at("cam03").features[0].second, "true");
  EXPECT_EQ(q.packet_size, 8000);
  EXPECT_FALSE(q.packet_resend);
  EXPECT_EQ(q.clock, TimestampClock::kHost);
  EXPECT_FALSE(q.keep_incomplete);
}

TEST(CaptureProfile, ErrorsNameTheField) {
  EXPECT_NE(ErrorOf("{\"pixel_format\":\"YUV422\"}").find("pixel_format"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"pixel_format\":\"YUV422\"}").find("BayerRG8"), std::string::npos);  // lists the choices
  EXPECT_NE(ErrorOf("{\"frame_rate\":-3}").find("frame_rate"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"frame_rate\":\"fast\"}").find("frame_rate"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"trigger\":{\"mode\":\"sometimes\"}}").find("trigger.mode"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"gige\":{\"packet_size\":100}}").find("packet_size"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"framesets\":{\"window\":0.9}}").find("framesets.window"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"features\":[1,2]}").find("features"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"cameras\":{\"cam01\":{\"exposure_us\":-1}}}").find("cam01"), std::string::npos);
  EXPECT_NE(ErrorOf("not json").find("profile.json"), std::string::npos);
  EXPECT_NE(ErrorOf("{\"format\":\"hullcap-rig/1\"}").find("format"), std::string::npos);
}

TEST(CaptureProfile, ImageSizeMustBeTheRigs) {
  RingRigOptions ro;
  ro.width = 640;
  ro.height = 480;
  const Rig rig = MakeRingRig(ro);
  CaptureProfile p;
  EXPECT_EQ(p.CheckAgainstRig(rig), "");
  p.width = 1280;
  const std::string e = p.CheckAgainstRig(rig);
  EXPECT_NE(e.find("cam"), std::string::npos);
  EXPECT_NE(e.find("640x480"), std::string::npos);
  p.width = 0;
  p.cameras["nosuchcam"];
  EXPECT_NE(p.CheckAgainstRig(rig).find("nosuchcam"), std::string::npos);
}

TEST(CaptureProfile, AutoGroupingFollowsTheTrigger) {
  CaptureProfile p;
  EXPECT_EQ(p.EffectiveGrouping(false), Grouping::kTimestamp);
  EXPECT_EQ(p.EffectiveGrouping(true), Grouping::kTrigger);
  p.trigger = TriggerMode::kSoftware;
  EXPECT_EQ(p.EffectiveGrouping(false), Grouping::kTrigger);
  p.grouping = Grouping::kTimestamp;
  EXPECT_EQ(p.EffectiveGrouping(false), Grouping::kTimestamp);
}

}  // namespace
}  // namespace hullcap::capture
