// Leica GSI-8 / GSI-16 (docs/import.md, "`gsi`: Leica GSI-8 and GSI-16"). A block is a line;
// words are separated by blanks. A word is WI (2 or 3 digits), info (the last info position is
// the unit), the sign, then 8 (GSI-8) or 16 (GSI-16) data characters with implied decimals.
#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "import_tools.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/limits.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/io/import_raw.hpp"

namespace leverarm::io {
namespace {

using detail::kFoot_m;
constexpr double kMil_rad = 2.0 * kPi / 6400.0;

struct Word {
  int wi = 0;
  char unit = '.';
  bool negative = false;
  std::string data;  // after the sign
  int column = 1;    // 1-based, for messages
};

class GsiReader {
 public:
  GsiReader(std::string source, RawImport& out) : source_(std::move(source)), out_(out) {}

  [[noreturn]] void fail(int line, int column, std::string const& message) const {
    throw InputError({source_, line, column}, message);
  }

  // One word; `first` words (WI 11, 41) carry a block number in positions 3–6 instead of info.
  Word word(std::string const& text, int line, int column, bool first) const {
    auto expected = [&](std::string const& what) {
      fail(line, column,
           fmt::format("GSI word '{}': {}; a word is WI (2 or 3 digits), info with the unit last, a sign and "
                       "8 or 16 data characters, e.g. 21.322+0000000012345670",
                       printable(text, 30), what));
    };
    if (text.size() < 8) expected("too short");
    Word w;
    w.column = column;
    std::size_t const sign_at = 6;
    // Two digits for the first word and where the third character is '.', else three.
    bool const two_digits = first || text[2] == '.';
    w.wi = two_digits ? (text[0] - '0') * 10 + (text[1] - '0')
                      : (text[0] - '0') * 100 + (text[1] - '0') * 10 + (text[2] - '0');
    for (std::size_t k = 0; k < (two_digits ? 2U : 3U); ++k)
      if (text[k] < '0' || text[k] > '9') expected("the word index is not a number");
    w.unit = first ? '.' : text[5];
    if (text[sign_at] != '+' && text[sign_at] != '-') expected("no sign at position 7");
    w.negative = text[sign_at] == '-';
    w.data = text.substr(sign_at + 1);
    if (w.data.size() != 8 && w.data.size() != 16)
      expected(fmt::format("{} data characters, not 8 (GSI-8) or 16 (GSI-16)", w.data.size()));
    return w;
  }

  std::int64_t digits(Word const& w, int line, std::string const& what) const {
    std::int64_t v = 0;
    for (char c : w.data) {
      if (c < '0' || c > '9')
        fail(line, w.column,
             fmt::format("WI{} ({}): '{}' is not a number", w.wi, what, printable(w.data, 20)));
      v = v * 10 + (c - '0');
    }
    return w.negative ? -v : v;
  }

  // A length by the unit digit: 0 mm, 1 1/1000 ft, 6 0.1 mm, 7 1/10000 ft, 8 0.01 mm.
  double length_m(Word const& w, int line, std::string const& what) const {
    auto const v = static_cast<double>(digits(w, line, what));
    switch (w.unit) {
      case '0':
        return v * 1e-3;
      case '1':
        return v * 1e-3 * kFoot_m;
      case '6':
        return v * 1e-4;
      case '7':
        return v * 1e-4 * kFoot_m;
      case '8':
        return v * 1e-5;
      default:
        fail(line, w.column,
             fmt::format("WI{} ({}): unit '{}' is not a length unit (0 mm, 1 ft/1000, 6 0.1 mm, 7 ft/10000, "
                         "8 0.01 mm)",
                         w.wi, what, w.unit));
    }
  }

  // An angle by the unit digit: 2 gon, 3 degrees (5 decimals), 4 DDDMMSSs, 5 mil (4 decimals).
  double angle_rad(Word const& w, int line, std::string const& what) const {
    std::int64_t const v = digits(w, line, what);
    switch (w.unit) {
      case '2':
        return to_rad(static_cast<double>(v) * 1e-5, AngleUnit::gon);
      case '3':
        return to_rad(static_cast<double>(v) * 1e-5, AngleUnit::deg);
      case '4': {
        std::int64_t const a = std::abs(v);
        std::int64_t const tenths = a % 10, seconds = (a / 10) % 100, minutes = (a / 1000) % 100,
                           degrees = a / 100000;
        if (seconds >= 60 || minutes >= 60)
          fail(line, w.column,
               fmt::format("WI{} ({}): '{}' is not DDDMMSSs (minutes and seconds below 60)", w.wi, what,
                           printable(w.data, 20)));
        double const deg = static_cast<double>(degrees) + static_cast<double>(minutes) / 60.0 +
                           (static_cast<double>(seconds) + static_cast<double>(tenths) / 10.0) / 3600.0;
        return to_rad(v < 0 ? -deg : deg, AngleUnit::deg);
      }
      case '5':
        return static_cast<double>(v) * 1e-4 * kMil_rad;
      default:
        fail(line, w.column,
             fmt::format("WI{} ({}): unit '{}' is not an angle unit (2 gon, 3 degrees, 4 DMS, 5 mil)", w.wi,
                         what, w.unit));
    }
  }

  // A point id: the data without leading zeros (GSI pads with them).
  static std::string point_id(Word const& w) {
    std::size_t const first = w.data.find_first_not_of('0');
    return first == std::string::npos ? "0" : w.data.substr(first);
  }

  // WI51 "ppm and prism constant": the data hold a second sign, e.g. +0000+034 or +00000008+0000000.
  std::pair<double, double> ppm_and_constant_mm(Word const& w, int line) const {
    std::size_t const at = w.data.find_first_of("+-");
    if (at == std::string::npos || at == 0 || at + 1 >= w.data.size())
      fail(line, w.column,
           fmt::format("WI51: '{}' is not ppm and prism constant (sign, ppm, sign, mm: +0000+034)",
                       printable(w.data, 20)));
    auto number = [&](std::string const& s, bool negative) {
      double v = 0.0;
      for (char c : s) {
        if (c < '0' || c > '9')
          fail(line, w.column, fmt::format("WI51: '{}' holds a non-digit", printable(w.data, 20)));
        v = v * 10.0 + (c - '0');
      }
      return negative ? -v : v;
    };
    return {number(w.data.substr(0, at), w.negative), number(w.data.substr(at + 1), w.data[at] == '-')};
  }

  void read(std::string const& raw, std::string const& default_station) {
    std::istringstream in(with_line_ends(raw));
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) read_block(line, ++line_no, default_station);
    if (current_) out_.setups.push_back(std::move(*current_));
    detail::drop_empty_setups(out_);
    if (out_.setups.empty())
      throw InputError(
          {source_, 0, 0},
          coordinate_blocks_ > 0
              ? fmt::format("no GSI measurement block (WI11 with WI21, WI22 or WI31) in this file: it "
                            "holds coordinates only ({} block{} of WI81-83), not observations",
                            coordinate_blocks_, coordinate_blocks_ == 1 ? "" : "s")
              : std::string("no GSI measurement block (WI11 with WI21, WI22 or WI31) in this file"));
    summarize();
  }

 private:
  using Block = std::map<int, Word>;  // a block's words by their WI (the first of a WI given twice)

  static bool has(Block const& block, int wi) { return block.count(wi) > 0; }

  // Instruments end blocks with CR/LF or CR alone: a lone CR is a line end too.
  static std::string with_line_ends(std::string text) {
    for (std::size_t k = 0; k < text.size(); ++k)
      if (text[k] == '\r' && (k + 1 == text.size() || text[k + 1] != '\n')) text[k] = '\n';
    return text;
  }

  // One block (a line): a code block, a station block or a measurement block.
  void read_block(std::string line, int line_no, std::string const& default_station) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) return;
    int column = 1;
    if (line.front() == '*') {  // GSI-16
      line.erase(0, 1);
      column = 2;
    }
    std::vector<Word> const words = words_of(line, line_no, column);
    if (words.empty()) return;
    Block block;
    for (Word const& w : words) block.emplace(w.wi, w);
    if (words.front().wi == 41) {
      read_code_block(words.front(), block, line_no);
      return;
    }
    if (words.front().wi != 11)
      fail(
          line_no, column,
          fmt::format("a GSI block starts with WI11 (a point) or WI41 (a code), not WI{}", words.front().wi));
    std::string const point = point_id(words.front());
    if (control_character(point, false) || invalid_utf8(point))
      fail(line_no, words.front().column, "WI11: the point id holds a control character or invalid UTF-8");
    refuse_levelling(block, line_no);
    bool const measured =
        has(block, 21) || has(block, 22) || has(block, 31) || has(block, 32) || has(block, 33);
    if (!measured && (has(block, 81) || has(block, 82) || has(block, 83))) ++coordinate_blocks_;
    if (!measured) {
      // A station block: the point is the instrument's (coordinates or instrument height).
      if (has(block, 84) || has(block, 85) || has(block, 86) || has(block, 88) || has(block, 25))
        start(point, line_no, has(block, 88) ? length_m(block.at(88), line_no, "instrument height") : 0.0,
              has(block, 25));
      return;
    }
    if (!current_) start(default_station, line_no, 0.0);
    Pointing const p = read_pointing(point, block, line_no);
    record_corrections(block, line_no);
    if (!p.measured_anything()) return;
    current_->pointings.push_back(p);
  }

  // The words of a block's text, with their columns (`column` is the text's first).
  std::vector<Word> words_of(std::string const& body, int line_no, int column) const {
    std::vector<Word> words;
    std::size_t pos = 0;
    while (pos < body.size()) {
      if (body[pos] == ' ') {
        ++pos;
        continue;
      }
      std::size_t const end = std::min(body.find(' ', pos), body.size());
      words.push_back(
          word(body.substr(pos, end - pos), line_no, column + static_cast<int>(pos), words.empty()));
      pos = end;
    }
    return words;
  }

  // A code block. Code 2 (GeoEasy's convention) or 21 (Leica's set-up block, as an MS60 writes
  // it) starts a station: WI42 its name, WI43 the instrument height. Other codes are kept out,
  // and said so once.
  void read_code_block(Word const& first, Block const& block, int line_no) {
    std::string const code = point_id(first);
    if (code != "2" && code != "21") {
      other_codes_.insert(printable(code, 10));
      return;
    }
    if (!has(block, 42))
      fail(line_no, 1,
           fmt::format("code block 41 code {} (a station) without WI42, the station's name", code));
    if (control_character(point_id(block.at(42)), false) || invalid_utf8(point_id(block.at(42))))
      fail(line_no, block.at(42).column, "WI42: the station name holds a control character or invalid UTF-8");
    start(point_id(block.at(42)), line_no,
          has(block, 43) ? length_m(block.at(43), line_no, "instrument height") : 0.0);
  }

  // A digital level's block (staff distance WI32 with staff readings 33x, 39x or 57x) is no
  // total-station pointing: its staff distance is not a horizontal distance to a point.
  void refuse_levelling(Block const& block, int line_no) const {
    bool levelling = false;
    for (auto const& [wi, w] : block)
      levelling =
          levelling || (wi >= 330 && wi <= 339) || (wi >= 390 && wi <= 399) || (wi >= 570 && wi <= 579);
    if (levelling && !has(block, 21) && !has(block, 22) && !has(block, 31))
      fail(line_no, 1,
           "this is a digital level's block (a staff distance with staff readings, WI 33x/39x/57x), not a "
           "total station's: leverarm imports pointings with WI21, WI22 and WI31");
  }

  // Starts set-up `name` at `at_line`. The station block repeated unchanged is the same set-up; a
  // new orientation (WI25), or a station met again after another, is a set-up of its own (its own
  // orientation unknown).
  void start(std::string name, int at_line, double instrument_height_m, bool new_orientation = false) {
    if (current_ && current_->name == name && !new_orientation) return;
    if (int const n = ++used_[name]; n > 1) {
      std::string const again = fmt::format("{}#{}", name, n);
      note(fmt::format("{}:{}: station {} again{}: a set-up of its own, {}, with its own orientation",
                       source_.str(), at_line, printable(name, 40),
                       new_orientation ? " with a new orientation (WI25)" : " after another",
                       printable(again, 40)));
      name = again;
    }
    if (current_) out_.setups.push_back(std::move(*current_));
    current_ = Setup{};
    current_->name = std::move(name);
    current_->where = {source_, at_line, 1};
    if (instrument_height_m != 0.0)
      note(
          fmt::format("{}:{}: instrument height {:.4f} m not used: the station is free (its position is "
                      "estimated), so the height does not enter",
                      source_.str(), at_line, instrument_height_m));
  }

  // A measurement block's pointing to `point`: WI21 direction, WI22 zenith angle, WI31 slope
  // distance, or WI32 and WI33 where no slope distance is.
  Pointing read_pointing(std::string const& point, Block const& block, int line_no) {
    Pointing p;
    p.target = point;
    p.where = {source_, line_no, 1};
    if (has(block, 21)) p.direction_rad = angle_rad(block.at(21), line_no, "horizontal direction");
    if (has(block, 22)) p.zenith_rad = angle_rad(block.at(22), line_no, "zenith angle");
    if (has(block, 31)) {
      p.distance_m = length_m(block.at(31), line_no, "slope distance");
      // 0 is no distance: the EDM failed or was off; the angles are a pointing still.
      if (*p.distance_m == 0.0) {
        p.distance_m.reset();
        ++zero_distances_;
      }
    } else {
      // Horizontal distance and height difference only where no slope distance is: they are
      // computed from it and the zenith angle, not measured again.
      if (has(block, 32)) p.hdist_m = length_m(block.at(32), line_no, "horizontal distance");
      if (has(block, 33)) p.dh_m = length_m(block.at(33), line_no, "height difference");
    }
    if (p.distance_m && *p.distance_m <= 0.0)
      fail(line_no, block.at(31).column, "WI31: the slope distance is not positive");
    if (has(block, 31) && (has(block, 32) || has(block, 33))) derived_ignored_ = true;
    return p;
  }

  // What a measurement block says the instrument applied or was set to, for the notes: ppm and
  // prism constant (WI51, 58, 59), reflector height (WI87), instrument height (WI88).
  void record_corrections(Block const& block, int line_no) {
    if (has(block, 51)) {
      auto const [ppm, constant_mm] = ppm_and_constant_mm(block.at(51), line_no);
      seen_ppm_.insert(ppm);
      seen_constant_mm_.insert(constant_mm);
    }
    if (has(block, 58)) seen_constant_mm_.insert(length_m(block.at(58), line_no, "prism constant") * 1e3);
    if (has(block, 59)) seen_ppm_.insert(length_m(block.at(59), line_no, "ppm"));
    if (has(block, 87)) {
      double const h = length_m(block.at(87), line_no, "reflector height");
      if (h != 0.0) {
        auto& [count, first_line] = reflector_heights_[h];
        if (count++ == 0) first_line = line_no;
      }
    }
    if (has(block, 88) && length_m(block.at(88), line_no, "instrument height") != 0.0) ++instrument_heights_;
  }

  void note(std::string n) { out_.notes.push_back(std::move(n)); }

  void summarize() {
    note(
        fmt::format("{}: slope distances (WI31) as stored: the instrument applied its prism constant and "
                    "atmospheric ppm; leverarm applied neither again. Directions and zenith angles as "
                    "read, both faces kept",
                    source_.str()));
    auto list = [](std::set<double> const& values, char const* unit) {
      std::string s;
      for (double v : values) s += fmt::format("{}{:g} {}", s.empty() ? "" : ", ", v, unit);
      return s;
    };
    if (!seen_constant_mm_.empty() && (seen_constant_mm_.size() > 1 || *seen_constant_mm_.begin() != 0.0))
      note(
          fmt::format("{}: the instrument added prism constants {} (WI51/58; Leica's convention: absolute = "
                      "Leica - 34.4 mm). If a prism other than the one set was used, correct those rows "
                      "with prism_constant_mm",
                      source_.str(), list(seen_constant_mm_, "mm")));
    if (!seen_ppm_.empty() && (seen_ppm_.size() > 1 || *seen_ppm_.begin() != 0.0))
      note(
          fmt::format("{}: atmospheric corrections {} were applied by the instrument (at 10 m, 10 ppm is "
                      "0.1 mm)",
                      source_.str(), list(seen_ppm_, "ppm")));
    if (seen_ppm_.empty())
      note(
          fmt::format("{}: the file does not record the ppm (no WI51/59): whether the instrument applied an "
                      "atmospheric correction is unknown (at lever-arm ranges at most ~0.1 mm)",
                      source_.str()));
    // One note per height, not per pointing: a thousand pointings at one height are one note.
    for (auto const& [h, seen] : reflector_heights_)
      note(fmt::format(
          "{}: reflector height {:.4f} m on {} pointing{} (the first at line {}) not applied: leverarm "
          "measures to the prism itself; if the prism is on a pole above the point, survey the "
          "prism's point",
          source_.str(), h, seen.first, seen.first == 1 ? "" : "s", seen.second));
    if (instrument_heights_ > 0)
      note(fmt::format(
          "{}: instrument heights (WI88) in {} measurement block{} not used: the station is free (its "
          "position is estimated)",
          source_.str(), instrument_heights_, instrument_heights_ == 1 ? "" : "s"));
    if (zero_distances_ > 0)
      note(fmt::format("{}: {} pointing{} with WI31 = 0 (no distance measured) kept as angles only",
                       source_.str(), zero_distances_, zero_distances_ == 1 ? "" : "s"));
    if (!other_codes_.empty()) {
      std::string codes;
      for (std::string const& c : other_codes_) codes += (codes.empty() ? "" : ", ") + c;
      note(fmt::format(
          "{}: code blocks (WI41) with code {} were left out: only codes 2 and 21 (a set-up) are read",
          source_.str(), codes));
    }
    if (derived_ignored_)
      note(
          fmt::format("{}: horizontal distances and height differences (WI32, WI33) beside a slope "
                      "distance were not imported: they are computed from it",
                      source_.str()));
  }

  FileName source_;  // one name for every location in the file
  RawImport& out_;
  std::optional<Setup> current_;     // the set-up being read
  std::map<std::string, int> used_;  // set-up name → how many set-ups took it
  std::set<double> seen_ppm_, seen_constant_mm_;
  std::set<std::string> other_codes_;
  std::map<double, std::pair<std::size_t, int>> reflector_heights_;  // height → pointings, first line
  std::size_t zero_distances_ = 0, instrument_heights_ = 0, coordinate_blocks_ = 0;
  bool derived_ignored_ = false;
};

}  // namespace

RawImport import_gsi(std::string const& text, std::string const& source_name,
                     std::string const& default_station) {
  detail::refuse_xml(text, source_name, "GSI");
  RawImport out;
  GsiReader reader(source_name, out);
  reader.read(text, default_station);
  return out;
}

}  // namespace leverarm::io
