#include "common/json_integer.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <string>

namespace hullcap {
namespace {

using nlohmann::json;

std::string Refusal(const json& v) {
  try {
    JsonInteger<int>(v, "frame.json: field 'frame'");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(JsonInteger, AcceptsIntegersTheTypeHoldsWrittenEitherWay) {
  EXPECT_EQ(JsonInteger<int>(json::parse("42"), "x"), 42);
  EXPECT_EQ(JsonInteger<int>(json::parse("-7"), "x"), -7);
  EXPECT_EQ(JsonInteger<int>(json::parse("12.0"), "x"), 12);  // a writer that prints numbers as floats
  EXPECT_EQ(JsonInteger<int>(json::parse("2147483647"), "x"), 2147483647);
  EXPECT_EQ(JsonInteger<std::uint64_t>(json::parse("18446744073709551615"), "x"), UINT64_MAX);
  EXPECT_EQ(JsonInteger<std::int64_t>(json::parse("-9223372036854775808"), "x"), INT64_MIN);
  const json obj = json::parse(R"({"a": 3})");
  EXPECT_EQ(JsonIntegerOr(obj, "a", std::int64_t(0), "x"), 3);
  EXPECT_EQ(JsonIntegerOr(obj, "b", std::int64_t(5), "x"), 5);
}

TEST(JsonInteger, RefusesWhatTheTypeCannotHoldNamingTheField) {
  for (const char* text : {"8e12", "2147483648", "-2147483649", "2.5", "2.22222e+29", "1e309", "\"3\"", "true", "null"}) {
    const json v = json::parse(text, nullptr, false);
    if (v.is_discarded()) continue;  // 1e309 is out of range for the parser itself
    const std::string why = Refusal(v);
    EXPECT_NE(why.find("frame.json: field 'frame' must be an integer from -2147483648 to 2147483647"), std::string::npos)
        << text << ": " << why;
  }
  EXPECT_THROW(JsonInteger<std::uint64_t>(json::parse("-1"), "x"), InputError);
  EXPECT_THROW(JsonInteger<std::int64_t>(json::parse("9223372036854775808"), "x"), InputError);
  EXPECT_THROW(JsonInteger<std::int64_t>(json::parse("9.3e18"), "x"), InputError);
  EXPECT_THROW(JsonIntegerOr(json::parse(R"({"a": 0.5})"), "a", 0, "x"), InputError);
}

}  // namespace
}  // namespace hullcap
