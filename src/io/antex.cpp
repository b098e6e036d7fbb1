// Phase-centre offsets from ANTEX 1.4 files: one pass over the records for the wanted antenna
// and frequency, and the message that names what the file has when it is not there.
#include "leverarm/io/antex.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <utility>
#include <vector>

#include "leverarm/core/error.hpp"
#include "leverarm/core/limits.hpp"
#include "leverarm/core/text.hpp"

namespace leverarm::io {
namespace {

// ANTEX records are 80 columns: data in 1–60, the label in 61–80.
constexpr std::size_t kLabelColumn = 60;

std::string trim(std::string_view s) {
  auto const first = s.find_first_not_of(' ');
  if (first == std::string_view::npos) return {};
  auto const last = s.find_last_not_of(' ');
  return std::string(s.substr(first, last - first + 1));
}

std::string label_of(std::string const& line) {
  return line.size() > kLabelColumn ? trim(std::string_view(line).substr(kLabelColumn)) : std::string{};
}

std::string field(std::string const& line, std::size_t first, std::size_t count) {
  return first < line.size() ? trim(std::string_view(line).substr(first, count)) : std::string{};
}

// "NAME RADOME" → {NAME, RADOME}; a missing radome is NONE (ANTEX's own spelling).
std::pair<std::string, std::string> split_type(std::string const& type) {
  std::istringstream in(type);
  std::string name, radome;
  in >> name >> radome;
  return {name, radome.empty() ? "NONE" : radome};
}

// A NORTH / EAST / UP record: 3F10.2, millimetres, each within ±kPco_mm.
Eigen::Vector3d neu_mm_of(std::string const& line, SourceLocation const& where) {
  Eigen::Vector3d neu_mm;
  for (int k = 0; k < 3; ++k) {
    std::string const value = field(line, 10 * static_cast<std::size_t>(k), 10);
    char* end = nullptr;
    neu_mm[k] = std::strtod(value.c_str(), &end);
    if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(neu_mm[k]))
      throw InputError(where, fmt::format("NORTH / EAST / UP: expected three numbers in mm in columns "
                                          "1-30 (3F10.2), got '{}'",
                                          printable(field(line, 0, 30), 40)));
  }
  // Beyond a metre an offset is no antenna's: the file's number is wrong (limits.hpp kPco_mm).
  if (neu_mm.cwiseAbs().maxCoeff() > limits::kPco_mm.high)
    throw InputError(where, fmt::format("NORTH / EAST / UP: an offset of {:.4g} mm is outside ±{:g} mm",
                                        neu_mm.cwiseAbs().maxCoeff(), limits::kPco_mm.high));
  return neu_mm;
}

// What one pass over the file found for the wanted antenna and frequency.
struct Scan {
  bool version_seen = false;
  std::optional<Eigen::Vector3d> type_mean;  // [m], the wanted antenna's type mean at the frequency
  std::vector<std::string> serials;          // individual calibrations of the wanted type, for the message
  std::vector<std::string> antennas;         // every type mean's "NAME RADOME"
  std::vector<std::string> frequencies;      // the wanted antenna's frequencies
};

Scan scan(std::string const& text, std::string const& source_name, std::string const& want_name,
          std::string const& want_radome, std::string const& frequency) {
  Scan out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  // The antenna being read: whether it is the one wanted, and its serial number.
  bool in_antenna = false, wanted = false;
  std::string serial, current_frequency;
  int type_mean_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::string const label = label_of(line);
    SourceLocation const where{source_name, line_no, 1};
    if (label == "ANTEX VERSION / SYST") {
      out.version_seen = true;
    } else if (label == "START OF ANTENNA") {
      in_antenna = true;
      wanted = false;
    } else if (label == "END OF ANTENNA") {
      in_antenna = false;
      wanted = false;
    } else if (in_antenna && label == "TYPE / SERIAL NO") {
      // A20 antenna type (16 characters of name, a blank, 4 of radome), A20 serial number.
      std::string const name = field(line, 0, 16);
      std::string radome = field(line, 16, 4);
      if (radome.empty()) radome = "NONE";
      serial = field(line, 20, 20);
      wanted = name == want_name && radome == want_radome;
      if (wanted && !serial.empty()) out.serials.push_back(serial);
      if (serial.empty())
        out.antennas.push_back(fmt::format("{} {}", name, radome));  // receiver antennas, type means
    } else if (in_antenna && wanted && label == "START OF FREQUENCY") {
      current_frequency = field(line, 3, 3);
      out.frequencies.push_back(current_frequency);
    } else if (in_antenna && wanted && label == "NORTH / EAST / UP" && current_frequency == frequency) {
      Eigen::Vector3d const neu_mm = neu_mm_of(line, where);
      // An individual calibration (a serial number) is another antenna of the type: not used.
      if (!serial.empty()) continue;
      if (out.type_mean && (*out.type_mean - neu_mm * 1e-3).norm() > 0.0)
        throw InputError(where,
                         fmt::format("antenna '{} {}': a second type mean for {} that differs from the "
                                     "one at line {}; keep one of them in the file",
                                     want_name, want_radome, printable(frequency, 10), type_mean_line));
      out.type_mean = neu_mm * 1e-3;
      type_mean_line = line_no;
    }
  }
  return out;
}

// Why the file has no type mean for the antenna at the frequency, naming what it has instead.
[[noreturn]] void not_found(Scan scan, std::string const& source_name, std::string const& want_name,
                            std::string const& want_radome, std::string const& frequency) {
  std::vector<std::string>& antennas = scan.antennas;
  std::vector<std::string> const& serials = scan.serials;
  bool const has_type_mean =
      std::find(antennas.begin(), antennas.end(), want_name + " " + want_radome) != antennas.end();
  if (!has_type_mean && !serials.empty()) {
    std::string list;
    for (std::size_t k = 0; k < serials.size() && k < 4; ++k)
      list += (k ? ", " : "") + printable(serials[k], 20);
    throw InputError(
        {source_name, 0, 0},
        fmt::format("antenna '{} {}' has only individual calibrations here (serial {}{}), no type "
                    "mean for {}: use an ANTEX file with the type mean (igs20.atx has them), or give "
                    "this antenna's own offset as pco_mm",
                    printable(want_name, 40), printable(want_radome, 10), list,
                    serials.size() > 4 ? ", ..." : "", printable(frequency, 10)));
  }
  std::sort(antennas.begin(), antennas.end());
  antennas.erase(std::unique(antennas.begin(), antennas.end()), antennas.end());
  bool const known =
      std::find(antennas.begin(), antennas.end(), want_name + " " + want_radome) != antennas.end();
  if (known) {
    std::string list;
    for (auto const& f : scan.frequencies) list += (list.empty() ? "" : ", ") + f;
    throw InputError({source_name, 0, 0},
                     fmt::format("antenna '{} {}' has no frequency {} here (it has {})", want_name,
                                 want_radome, printable(frequency, 10), list.empty() ? "none" : list));
  }
  std::string list;
  for (std::size_t k = 0; k < antennas.size() && k < 8; ++k)
    list += (k ? ", " : "") + printable(antennas[k], 30);
  throw InputError({source_name, 0, 0},
                   fmt::format("antenna '{} {}' is not in this file{}; write the type as in ANTEX: the "
                               "name, a blank, the radome (NONE if none)",
                               printable(want_name, 40), printable(want_radome, 10),
                               list.empty() ? ""
                                            : " (receiver antennas here: " + list +
                                                  (antennas.size() > 8 ? ", ..." : "") + ")"));
}

}  // namespace

Eigen::Vector3d antex_pco_neu_m(std::string const& text, std::string const& source_name,
                                std::string const& type, std::string const& frequency) {
  auto const [want_name, want_radome] = split_type(type);
  Scan found = scan(text, source_name, want_name, want_radome, frequency);
  if (!found.version_seen)
    throw InputError({source_name, 1, 1},
                     "this is not an ANTEX file: no 'ANTEX VERSION / SYST' record in columns 61-80");
  if (found.type_mean) return *found.type_mean;
  not_found(std::move(found), source_name, want_name, want_radome, frequency);
}

}  // namespace leverarm::io
