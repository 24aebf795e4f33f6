// parse_size: "WxH" with both sides within the caller's bounds, and one message for every
// option that takes a size.
#include "core/util/parse_size.h"

#include <gtest/gtest.h>

#include <string>

#include "core/util/error.h"

namespace surf4 {
namespace {

std::string message_for(const std::string& text, int lo, int hi) {
  try {
    parse_size(text, "--size", lo, hi);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(ParseSize, ReadsWidthThenHeight) {
  const SizeWxH s = parse_size("640x480", "--size", 1, 16384);
  EXPECT_EQ(s.width, 640);
  EXPECT_EQ(s.height, 480);
}

TEST(ParseSize, BoundsAreInclusive) {
  EXPECT_EQ(parse_size("8x8192", "--size", 8, 8192).width, 8);
  EXPECT_EQ(parse_size("8x8192", "--size", 8, 8192).height, 8192);
  EXPECT_EQ(message_for("7x100", 8, 8192), "--size: expected WxH with sides 8..8192, got '7x100'");
  EXPECT_EQ(message_for("100x8193", 8, 8192), "--size: expected WxH with sides 8..8192, got '100x8193'");
  EXPECT_EQ(message_for("0x1", 1, 16384), "--size: expected WxH with sides 1..16384, got '0x1'");
}

TEST(ParseSize, RefusesAnythingButTwoIntegersAroundAnX) {
  for (const char* bad : {"", "640", "640x", "x480", "640*480", "640x480px", "640x480 ", "axb"})
    EXPECT_EQ(message_for(bad, 1, 16384), std::string("--size: expected WxH with sides 1..16384, got '") + bad + "'") << bad;
}

TEST(ParseSize, NamesTheOptionItWasGiven) {
  try {
    parse_size("big", "--thumb", 2, 64);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.category(), ErrorCategory::Usage);
    EXPECT_EQ(std::string(e.what()), "--thumb: expected WxH with sides 2..64, got 'big'");
  }
}

}  // namespace
}  // namespace surf4
