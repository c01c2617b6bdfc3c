#include "core/strings.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "core/time.hpp"

namespace fieldslam::core {
namespace {

TEST(Strings, ParseNumbersStrictly) {
  EXPECT_EQ(ParseDouble(" 1.5e3 "), 1500.0);
  EXPECT_EQ(ParseDouble("+2"), 2.0);
  EXPECT_FALSE(ParseDouble("1.5x"));
  EXPECT_FALSE(ParseDouble(""));
  EXPECT_FALSE(ParseDouble("abc"));
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));
  EXPECT_EQ(ParseInt("-42"), -42);
  EXPECT_FALSE(ParseInt("4.2"));
  EXPECT_FALSE(ParseInt("99999999999999999999"));
}

TEST(Strings, SplitAndTrim) {
  EXPECT_EQ(Trim("  a b\r\n"), "a b");
  const auto parts = Split("a,,b, c", ",");
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[2], " c");
  EXPECT_EQ(Split("a,,b", ",", false).size(), 3u);
}

TEST(Strings, ClosestMatchSuggestsTyposOnly) {
  const std::vector<std::string> keys = {"voxel_size", "max_range", "deskew"};
  EXPECT_EQ(ClosestMatch("voxel_szie", keys), "voxel_size");
  EXPECT_EQ(ClosestMatch("deskw", keys), "deskew");
  EXPECT_EQ(ClosestMatch("completely_else", keys), "");
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
}

TEST(Strings, FormatDoubleRoundTrips) {
  for (double v : {0.1, 1e-7, 123456.789, -3.0, 1.0 / 3.0}) {
    EXPECT_EQ(*ParseDouble(FormatDouble(v)), v);
  }
  EXPECT_EQ(FormatDouble(std::nan("")), "nan");
}

TEST(Strings, HtmlEscapeLeavesNoMarkup) {
  EXPECT_EQ(core::HtmlEscape("a<b & \"c\">d"), "a&lt;b &amp; &quot;c&quot;&gt;d");
  EXPECT_EQ(core::HtmlEscape("plain 0.5 m"), "plain 0.5 m");
}

TEST(Time, SecondsConversions) {
  EXPECT_EQ(FromSeconds(1.25), 1'250'000'000LL);
  // Text stamps go through the exact decimal parser, not through double.
  EXPECT_EQ(ParseSecondsAsNanos("1403715273.262142"), 1403715273262142000LL);
  EXPECT_EQ(ParseSecondsAsNanos("0.0000000015"), 2LL);
  EXPECT_EQ(ParseSecondsAsNanos("-1.5"), -1'500'000'000LL);
  EXPECT_EQ(ParseSecondsAsNanos("12"), 12'000'000'000LL);
  EXPECT_EQ(ParseSecondsAsNanos("1.5e1"), 15'000'000'000LL);
  EXPECT_FALSE(ParseSecondsAsNanos("1.2.3"));
  EXPECT_FALSE(ParseSecondsAsNanos("abc"));
  EXPECT_FALSE(ParseSecondsAsNanos("."));
  EXPECT_DOUBLE_EQ(ToSeconds(1'500'000'000), 1.5);
  EXPECT_FALSE(IsValidStamp(FromSeconds(std::nan(""))));
  EXPECT_FALSE(IsValidStamp(FromSeconds(1e30)));
}

}  // namespace
}  // namespace fieldslam::core
