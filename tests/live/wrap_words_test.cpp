#include "studio_app/live_window/wrap_words.h"

#include <gtest/gtest.h>

#include <sstream>

namespace hullcap::app {
namespace {

std::vector<std::string> Lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// A tracker's reason, as long as they get: every word kept in order, no line over the width.
TEST(WrapWords, KeepsEveryWordWithinTheWidth) {
  const std::string reason =
      "the hull reaches the capture volume's +y side, so the performer was probably partly outside the volume; "
      "58% of the template matched the hull (below 70%); worst segment LeftFoot at 0%";
  const std::string wrapped = WrapWords(reason, 60, 5);
  const std::vector<std::string> lines = Lines(wrapped);
  ASSERT_GE(lines.size(), 3u);
  for (const std::string& l : lines) EXPECT_LE(l.size(), 60u) << l;
  std::string joined;
  for (const std::string& l : lines) joined += (joined.empty() ? "" : " ") + l;
  EXPECT_EQ(joined, reason);
}

TEST(WrapWords, CutsBeyondTheLastLineAndKeepsLongWords) {
  const std::vector<std::string> cut = Lines(WrapWords("one two three four five six seven eight", 10, 2));
  ASSERT_EQ(cut.size(), 2u);
  EXPECT_EQ(cut[0], "one two");
  EXPECT_EQ(cut[1], "three...");
  const std::vector<std::string> tight = Lines(WrapWords("alpha bravo charlie", 6, 2));
  ASSERT_EQ(tight.size(), 2u);
  EXPECT_EQ(tight[1], "bra...");  // the second line cut to the width with its dots
  const std::vector<std::string> long_word = Lines(WrapWords("at /a/very/long/path/to/a/file.json here", 12, 4));
  ASSERT_EQ(long_word.size(), 3u);
  EXPECT_EQ(long_word[1], "/a/very/long/path/to/a/file.json");
  EXPECT_EQ(WrapWords("", 20, 3), "");
  EXPECT_EQ(WrapWords("short", 20, 3), "short");
}

}  // namespace
}  // namespace hullcap::app
