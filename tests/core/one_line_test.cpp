// one_line and cut_at_character: user and file text printed as one line of
// valid UTF-8 (issue 26), in errors, JSON and SVG.
#include "innik/core/one_line.hpp"

#include <gtest/gtest.h>

#include <string>

namespace innik {
namespace {

TEST(OneLine, ValidUtf8PassesUnchanged) {
  EXPECT_EQ(one_line("plain ascii"), "plain ascii");
  EXPECT_EQ(one_line("gr\u00fc\u00dfe \u65e5\u672c \U0001F916"),
            "gr\u00fc\u00dfe \u65e5\u672c \U0001F916");
}

TEST(OneLine, ControlCharactersAreEscaped) {
  EXPECT_EQ(one_line("a\nb\rc\td"), "a\\nb\\rc\\td");
  EXPECT_EQ(one_line(std::string("x\0y\x1b\x7f", 5)), "x\\x00y\\x1B\\x7F");
}

TEST(OneLine, BytesThatAreNotUtf8AreEscaped) {
  EXPECT_EQ(one_line("\xff"), "\\xFF");
  EXPECT_EQ(one_line("a\x80z"), "a\\x80z");                         // stray continuation byte
  EXPECT_EQ(one_line("\xc3"), "\\xC3");                             // truncated sequence
  EXPECT_EQ(one_line("\xc0\xaf"), "\\xC0\\xAF");                    // overlong '/'
  EXPECT_EQ(one_line("\xed\xa0\x80"), "\\xED\\xA0\\x80");           // a surrogate
  EXPECT_EQ(one_line("\xf4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");  // beyond U+10FFFF
}

TEST(CutAtCharacter, NeverEndsInsideACharacter) {
  const std::string text = "\u00e9\u00e9\u00e9";  // 2 bytes each
  EXPECT_EQ(cut_at_character(text, 6), text);
  EXPECT_EQ(cut_at_character(text, 5), "\u00e9\u00e9");
  EXPECT_EQ(cut_at_character(text, 1), "");
  EXPECT_EQ(cut_at_character("\U0001F916x", 3), "");
  EXPECT_EQ(cut_at_character("ab\xff"
                             "c",
                             3),
            "ab\xff");  // a bad byte is one unit
}

}  // namespace
}  // namespace innik
