#include "studio_app/distributed/wire_format.h"

#include <gtest/gtest.h>

namespace hullcap::distributed {
namespace {

TEST(WireFormatTest, RecordsRoundTrip) {
  std::vector<UnitRecord> in;
  for (int i = 0; i < 5; ++i) {
    FrameRecord r;
    r.frame = 1000 + i;
    r.status = static_cast<FrameStatus>(i % 4);
    r.computed = i % 2 == 0;
    r.record_json = std::string("{\"x\":") + std::to_string(i) + ",\"s\":\"a\\u0000b\"}";
    r.message = std::string("nul\0inside", 10);
    in.push_back({i * 3, r});
  }
  const std::vector<UnitRecord> out = DecodeUnitRecords(EncodeUnitRecords(in));
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].first, in[i].first);
    EXPECT_EQ(out[i].second.frame, in[i].second.frame);
    EXPECT_EQ(out[i].second.status, in[i].second.status);
    EXPECT_EQ(out[i].second.computed, in[i].second.computed);
    EXPECT_EQ(out[i].second.record_json, in[i].second.record_json);
    EXPECT_EQ(out[i].second.message, in[i].second.message);
  }
}

TEST(WireFormatTest, StatsAndIntsRoundTrip) {
  RankStats s;
  s.rank = 2;
  s.host = "node-17";
  s.threads = 1;
  s.frames_computed = 99;
  s.frames_checked = 33;
  s.chunks = 7;
  s.compute_seconds = 12.5;
  s.check_seconds = 0.25;
  s.record_seconds = 1.0 / 3.0;
  s.wait_seconds = 1e-9;
  s.wall_seconds = 14.0;
  const RankStats t = DecodeRankStats(EncodeRankStats(s));
  EXPECT_EQ(t.rank, 2);
  EXPECT_EQ(t.host, "node-17");
  EXPECT_EQ(t.frames_computed, 99);
  EXPECT_EQ(t.frames_checked, 33);
  EXPECT_EQ(t.chunks, 7);
  EXPECT_EQ(t.record_seconds, s.record_seconds);  // bit-exact
  EXPECT_EQ(t.wait_seconds, s.wait_seconds);
  const std::vector<int> v{0, -1, 2147483647, -2147483647 - 1};
  EXPECT_EQ(DecodeInts(EncodeInts(v)), v);
}

TEST(WireFormatTest, CutShortOrBogusMessagesThrow) {
  FrameRecord r;
  r.record_json = "{}";
  const std::string bytes = EncodeUnitRecords({{1, r}, {2, r}});
  for (std::size_t n = 0; n < bytes.size(); ++n)
    EXPECT_THROW(DecodeUnitRecords(bytes.substr(0, n)), std::runtime_error) << n;
  EXPECT_THROW(DecodeUnitRecords(bytes + "x"), std::runtime_error);
  EXPECT_THROW(DecodeInts(std::string("\xff\xff\xff\x7f", 4)), std::runtime_error);  // 2^31 ints announced
}

}  // namespace
}  // namespace hullcap::distributed
