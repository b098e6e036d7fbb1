#pragma once
/// @file
/// The text report's row builder (text_report.cpp): a residual table row formed field by field,
/// and names padded once. Private to the report library.

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <iterator>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace leverarm::report::text {

/// The residual table's row, formed field by field (a row per observation, 30 000 at 200
/// stations): numbers by std::to_chars, the same digits as fmt's "{:.Nf}" (both round the exact
/// binary value), right-aligned by hand since they are ASCII. fmt's padding of a string counts
/// its code points, the larger part of a row's cost: names are padded once each, by fmt.
class Row {
 public:
  void clear() { text_.clear(); }
  void text(std::string_view s) { text_ += s; }
  /// "{:>width.precisionf}" of v followed by `suffix`, or "-", right-aligned in `width`.
  void fixed(std::optional<double> v, int precision, std::size_t width, std::string_view suffix = {}) {
    char digits[400];  // the longest double in fixed notation with 6 decimals is 316 characters
    std::string_view number = "-";
    if (v && std::isfinite(*v)) {
      auto const end =
          std::to_chars(std::begin(digits), std::end(digits), *v, std::chars_format::fixed, precision);
      number = {digits, static_cast<std::size_t>(end.ptr - digits)};
      // A value that rounds to zero prints unsigned: "-0.00" would tell a sign it does not have.
      if (number.starts_with('-') && number.find_first_not_of("0.", 1) == std::string_view::npos)
        number.remove_prefix(1);
    } else if (v) {
      number = std::isnan(*v) ? "nan" : *v > 0 ? "inf" : "-inf";  // as fmt spells them
    }
    std::size_t const length = number.size() + suffix.size();
    if (length < width) text_.append(width - length, ' ');
    text_ += number;
    text_ += suffix;
  }
  /// "{:>width}" of v.
  void integer(std::size_t v, std::size_t width) {
    char digits[24];
    auto const end = std::to_chars(std::begin(digits), std::end(digits), v);
    auto const length = static_cast<std::size_t>(end.ptr - digits);
    if (length < width) text_.append(width - length, ' ');
    text_.append(digits, length);
  }
  [[nodiscard]] std::string_view view() const { return text_; }

 private:
  std::string text_;
};

/// "{:<width}" of each name, formed once.
inline std::vector<std::string> padded(auto const& items, auto const& name_of) {
  std::vector<std::string> out;
  out.reserve(items.size());
  for (auto const& item : items) out.push_back(fmt::format("{:<10}", name_of(item)));
  return out;
}

}  // namespace leverarm::report::text
