#pragma once

/// @file
/// Escaping text that comes from input (scenario names and descriptions, file names, option
/// values) before it reaches a terminal, an HTML page or a Markdown file. One function per
/// output kind; each shows a control character as the visible text `\u001b` (never the raw
/// byte), so an escape sequence or a NUL in a TOML string cannot drive the terminal or hide
/// text. Valid UTF-8 (`σ`, `≤`, `√`) passes unchanged; an invalid byte is shown as `\xNN`.

#include <string>
#include <string_view>

namespace lincov_mc::core {

/// For terminal output and one-line messages: C0 controls (U+0000–U+001F, newline and tab
/// included), DEL (U+007F) and C1 controls (U+0080–U+009F) as `\u00XX`; invalid UTF-8 bytes as
/// `\xNN`; everything else unchanged.
std::string escape_terminal(std::string_view text);

/// For HTML text and attribute values: escape_terminal(), then `&`, `<`, `>`, `"`, `'` as
/// character references.
std::string escape_html(std::string_view text);

/// For Markdown text (also inside table cells, never at a line's start): escape_terminal(), then
/// a backslash before each of `\` `` ` `` `*` `[` `]` `<` `>` `|`, so none starts markup, raw
/// HTML or a link, or ends a cell. (`_` inside a word starts no emphasis and is kept.)
std::string escape_markdown(std::string_view text);

}  // namespace lincov_mc::core
