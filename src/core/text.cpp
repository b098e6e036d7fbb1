// Text from a user's file made safe to show: UTF-8 checked, control characters escaped, names cut.
#include "leverarm/core/text.hpp"

#include <fmt/format.h>

namespace leverarm {

namespace {

// The length of the well-formed UTF-8 sequence at text[i], or 0 (RFC 3629, Table 3-7 of the
// Unicode Standard).
std::size_t sequence_length(std::string_view text, std::size_t i) {
  auto const byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  unsigned char const b0 = byte(i);
  if (b0 < 0x80) return 1;
  std::size_t length = 0;
  unsigned char low = 0x80, high = 0xBF;  // range of the second byte
  if (b0 >= 0xC2 && b0 <= 0xDF) {
    length = 2;
  } else if (b0 >= 0xE0 && b0 <= 0xEF) {
    length = 3;
    if (b0 == 0xE0) low = 0xA0;   // no overlong forms
    if (b0 == 0xED) high = 0x9F;  // no surrogates
  } else if (b0 >= 0xF0 && b0 <= 0xF4) {
    length = 4;
    if (b0 == 0xF0) low = 0x90;
    if (b0 == 0xF4) high = 0x8F;  // nothing above U+10FFFF
  } else {
    return 0;
  }
  if (i + length > text.size()) return 0;
  if (byte(i + 1) < low || byte(i + 1) > high) return 0;
  for (std::size_t k = 2; k < length; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return length;
}

bool is_control(std::string_view text, std::size_t i, std::size_t length) {
  auto const b0 = static_cast<unsigned char>(text[i]);
  if (length == 1) return b0 < 0x20 || b0 == 0x7F;
  return length == 2 && b0 == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0;  // U+0080–U+009F
}

}  // namespace

std::optional<std::size_t> invalid_utf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    std::size_t const length = sequence_length(text, i);
    if (length == 0) return i;
    i += length;
  }
  return std::nullopt;
}

std::optional<std::size_t> control_character(std::string_view text, bool allow_tab_and_newlines) {
  for (std::size_t i = 0; i < text.size();) {
    std::size_t const length = std::max<std::size_t>(sequence_length(text, i), 1);
    char const c = text[i];
    bool const allowed = allow_tab_and_newlines && (c == '\t' || c == '\n' || c == '\r');
    if (!allowed && is_control(text, i, length)) return i;
    i += length;
  }
  return std::nullopt;
}

std::string printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  std::size_t chars = 0, i = 0;
  for (; i < text.size(); ++chars) {
    if (max_chars > 0 && chars == max_chars) break;
    std::size_t const length = sequence_length(text, i);
    if (length == 0 || is_control(text, i, length)) {
      char const c = text[i];
      if (c == '\n') {
        out += "\\n";
      } else if (c == '\t') {
        out += "\\t";
      } else {
        for (std::size_t k = 0; k < std::max<std::size_t>(length, 1); ++k)
          out += fmt::format("\\x{:02X}", static_cast<unsigned char>(text[i + k]));
      }
      i += std::max<std::size_t>(length, 1);
      continue;
    }
    out.append(text.substr(i, length));
    i += length;
  }
  if (i < text.size()) out += fmt::format("… ({} bytes in all)", text.size());
  return out;
}

std::string markup_escaped(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace leverarm
