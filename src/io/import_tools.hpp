#pragma once
// What the raw-file importers share (import_raw.cpp): the foot, the refusal of an XML file given
// to a line-based reader, the reading of one whole decimal number, and the dropping of set-ups
// that kept no pointing.
#include <optional>
#include <string>

#include "leverarm/io/import_raw.hpp"

namespace leverarm::io::detail {

inline constexpr double kFoot_m = 0.3048;  // the international foot (Leica's "ft")

/// Throws InputError at line 1 when `text` is XML (looks_like_xml), naming the XML importers;
/// `format` is the importer's own ("CSV", "GSI").
void refuse_xml(std::string const& text, std::string const& source_name, char const* format);

/// The value of `text` when the whole of it is one finite decimal number (digits, signs, '.',
/// 'e'): "12 34", "5.43.21", "inf", "0x1p3" and "1e999" are not.
[[nodiscard]] std::optional<double> decimal_number(std::string const& text);

/// Removes the set-ups without a pointing (a station block with no measurement after it).
void drop_empty_setups(RawImport& out);

}  // namespace leverarm::io::detail
