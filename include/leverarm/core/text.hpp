#pragma once
/// @file
/// Text that came from a user's file, made safe to show: UTF-8 checked, control characters
/// escaped, long names cut, so that a name can never fake a report line or flood a terminal.

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace leverarm {

/// The byte offset of the first byte that is not part of well-formed UTF-8 (overlong forms,
/// surrogates and code points above U+10FFFF included), or empty when `text` is valid.
[[nodiscard]] std::optional<std::size_t> invalid_utf8(std::string_view text);

/// The first control character (U+0000–U+001F except tab, U+007F, U+0080–U+009F) in valid
/// UTF-8 text, as a byte offset.
[[nodiscard]] std::optional<std::size_t> control_character(std::string_view text,
                                                           bool allow_tab_and_newlines);

/// `text` for a message or a report: invalid bytes and control characters as \xNN (\n, \t as
/// such), and, past `max_chars` characters, cut with "…" and the full length. 0: no cut.
[[nodiscard]] std::string printable(std::string_view text, std::size_t max_chars = 60);

/// `text` with & < > " ' as XML's (and HTML5's) entities: for attribute values and text in the
/// gama-local XML and the HTML report.
[[nodiscard]] std::string markup_escaped(std::string_view text);

}  // namespace leverarm
