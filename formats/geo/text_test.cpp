#include "formats/geo/text.hpp"

#include <gtest/gtest.h>

namespace swath {
namespace {

TEST(Text, AcceptsUtf8WithoutControlCharacters) {
  EXPECT_FALSE(text_problem(""));
  EXPECT_FALSE(text_problem("seq05"));
  EXPECT_FALSE(text_problem("Wiese am M\xc3\xbchlbach"));       // U+00FC
  EXPECT_FALSE(text_problem("\xe8\x8d\x89\xe5\x9c\xb0"));        // CJK, 3 bytes each
  EXPECT_FALSE(text_problem("\xf0\x9f\x8c\xb1 garden"));         // U+1F331, 4 bytes
  EXPECT_FALSE(text_problem("\xc2\xa0nbsp"));                    // U+00A0: not a control
}

TEST(Text, NamesTheControlCharacterAndItsByte) {
  EXPECT_EQ(text_problem("bad\x07name").value_or(""), "control character U+0007 at byte 3");
  EXPECT_EQ(text_problem("a\nb").value_or(""), "control character U+000A at byte 1");
  EXPECT_EQ(text_problem("tab\there").value_or(""), "control character U+0009 at byte 3");
  EXPECT_EQ(text_problem(std::string_view("x\0y", 3)).value_or(""), "control character U+0000 at byte 1");
  EXPECT_EQ(text_problem("del\x7f").value_or(""), "control character U+007F at byte 3");
  EXPECT_EQ(text_problem("\xc2\x9b" "2J").value_or(""), "control character U+009B at byte 0");  // C1 CSI
  EXPECT_EQ(text_problem("\x1b[2J").value_or(""), "control character U+001B at byte 0");
}

TEST(Text, RefusesMalformedUtf8) {
  for (const char* bad : {"\x80", "ab\xc3", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80",
                          "\xf4\x90\x80\x80", "\xf8\x88\x80\x80\x80", "\xc3\x28", "\xff"}) {
    const auto p = text_problem(bad);
    ASSERT_TRUE(p) << "accepted " << bad;
    EXPECT_EQ(p->rfind("invalid UTF-8 at byte ", 0), 0U) << *p;
  }
  EXPECT_EQ(text_problem("ab\xc3").value_or(""), "invalid UTF-8 at byte 2");
}

TEST(Text, EscapedTextKeepsOneLinePrintable) {
  EXPECT_EQ(escaped_text("seq05"), "seq05");
  EXPECT_EQ(escaped_text("bad\x07\nname"), "bad\\x07\\x0aname");
  EXPECT_EQ(escaped_text("a\\b"), "a\\x5cb");  // a backslash cannot fake an escape
  EXPECT_EQ(escaped_text("M\xc3\xbchle"), "M\\xc3\\xbchle");
}

}  // namespace
}  // namespace swath
