// Text checks (core/text.hpp): invalid UTF-8, control characters, and printable, cut echoes.
#include "leverarm/core/text.hpp"

#include <gtest/gtest.h>

#include <string>

namespace leverarm {
namespace {

TEST(Text, Utf8ControlCharactersAndCutting) {
  EXPECT_FALSE(invalid_utf8("plain, é, µ, ° and 漢字").has_value());
  EXPECT_EQ(invalid_utf8("ab\xE9"), 2u);            // Latin-1
  EXPECT_EQ(invalid_utf8("\xC0\xAF"), 0u);          // overlong '/'
  EXPECT_EQ(invalid_utf8("x\xED\xA0\x80"), 1u);     // a surrogate
  EXPECT_EQ(invalid_utf8("\xF4\x90\x80\x80"), 0u);  // above U+10FFFF
  EXPECT_EQ(control_character("a\tb", true), std::nullopt);
  EXPECT_EQ(control_character("a\tb", false), 1u);
  EXPECT_EQ(control_character("a\xC2\x85", false), 1u);  // U+0085, next line
  EXPECT_EQ(printable("a\nb\x1b[31m"), "a\\nb\\x1B[31m");
  EXPECT_EQ(printable("\xFFok"), "\\xFFok");
  EXPECT_EQ(printable(std::string(100, 'x'), 10), "xxxxxxxxxx… (100 bytes in all)");
}

}  // namespace
}  // namespace leverarm
