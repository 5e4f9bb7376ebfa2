// The three escaping helpers: control characters (C0, DEL, C1) become visible `\u00XX` text,
// invalid UTF-8 bytes `\xNN`, valid UTF-8 passes, and each output kind's markup is escaped.

#include "lincov_mc/core/text_escape.hpp"

#include <gtest/gtest.h>

#include <string>

namespace lincov_mc::core {
namespace {

using namespace std::string_literals;

TEST(TextEscape, TerminalShowsControlCharactersAsText) {
  EXPECT_EQ(escape_terminal("a\x1b[31mred"), "a\\u001b[31mred");
  EXPECT_EQ(escape_terminal("nul\0here"s), "nul\\u0000here");
  EXPECT_EQ(escape_terminal("line\nbreak\ttab\rcr"), "line\\u000abreak\\u0009tab\\u000dcr");
  EXPECT_EQ(escape_terminal("del\x7f"), "del\\u007f");
  EXPECT_EQ(escape_terminal("c1 \xc2\x9b csi"), "c1 \\u009b csi");  // U+009B, the 8-bit CSI
}

TEST(TextEscape, TerminalKeepsValidUtf8AndMarksInvalidBytes) {
  EXPECT_EQ(escape_terminal("σ ≤ √2, 3σ 🛰"), "σ ≤ √2, 3σ 🛰");
  EXPECT_EQ(escape_terminal("bad \xff byte"), "bad \\xff byte");
  EXPECT_EQ(escape_terminal("cut \xe2\x89"), "cut \\xe2\\x89");            // truncated sequence
  EXPECT_EQ(escape_terminal("overlong \xc0\xaf"), "overlong \\xc0\\xaf");  // '/' overlong
  EXPECT_EQ(escape_terminal("surrogate \xed\xa0\x80"), "surrogate \\xed\\xa0\\x80");
  EXPECT_EQ(escape_terminal(""), "");
}

TEST(TextEscape, HtmlEscapesMarkupAndControls) {
  EXPECT_EQ(escape_html("<b>\"a\" & 'b'</b>"),
            "&lt;b&gt;&quot;a&quot; &amp; &#39;b&#39;&lt;/b&gt;");
  EXPECT_EQ(escape_html("x\x1b[2Jy"), "x\\u001b[2Jy");
  EXPECT_EQ(escape_html("σ"), "σ");
}

TEST(TextEscape, MarkdownEscapesMarkupCellsAndControls) {
  EXPECT_EQ(escape_markdown("a|b"), "a\\|b");
  EXPECT_EQ(escape_markdown("*x* [l](u) `c` <i>"), "\\*x\\* \\[l\\](u) \\`c\\` \\<i\\>");
  EXPECT_EQ(escape_markdown("x\x1by"), "x\\\\u001by");  // the backslash of \u001b is escaped
  EXPECT_EQ(escape_markdown("example_b_short"), "example_b_short");
}

}  // namespace
}  // namespace lincov_mc::core
