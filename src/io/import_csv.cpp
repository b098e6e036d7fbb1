// Named-column CSV (docs/import.md): a header row names the columns, with their units; each row
// is one pointing. The escape hatch for any instrument or spreadsheet.
#include <fmt/format.h>

#include <map>
#include <optional>
#include <sstream>

#include "import_tools.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/io/import_raw.hpp"
#include "leverarm/io/read_project.hpp"

namespace leverarm::io {
namespace {

// What a column holds, and its scale to SI.
enum class Column {
  station,
  target,
  distance,
  direction,
  zenith,
  hdist,
  dh,
  prism_constant,
  sigma_distance,
  sigma_direction,
  sigma_zenith
};

struct ColumnSpec {
  Column column;
  double to_si;
};

std::map<std::string, ColumnSpec> const& column_names() {
  static std::map<std::string, ColumnSpec> const names = [] {
    std::map<std::string, ColumnSpec> m{{"station", {Column::station, 1.0}},
                                        {"target", {Column::target, 1.0}},
                                        {"distance_m", {Column::distance, 1.0}},
                                        {"hdist_m", {Column::hdist, 1.0}},
                                        {"dh_m", {Column::dh, 1.0}},
                                        {"prism_constant_mm", {Column::prism_constant, 1e-3}},
                                        {"sigma_distance_mm", {Column::sigma_distance, 1e-3}},
                                        {"sigma_direction_arcsec", {Column::sigma_direction, kArcsecond_rad}},
                                        {"sigma_zenith_arcsec", {Column::sigma_zenith, kArcsecond_rad}}};
    for (AngleUnit u : {AngleUnit::deg, AngleUnit::gon, AngleUnit::rad}) {
      m.insert({fmt::format("direction_{}", name(u)), {Column::direction, to_rad(1.0, u)}});
      m.insert({fmt::format("zenith_{}", name(u)), {Column::zenith, to_rad(1.0, u)}});
    }
    return m;
  }();
  return names;
}

std::string trim(std::string const& s) {
  auto const first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// Cells of one line split at `delimiter`, with RFC 4180 quotes.
std::vector<std::string> cells(std::string const& line, char delimiter) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t k = 0; k < line.size(); ++k) {
    char const c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        out.back() += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == delimiter) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  for (auto& cell : out) cell = trim(cell);
  return out;
}

// A cell's value, in SI, into the pointing's field for its column.
void set_value(Pointing& p, Column column, double si) {
  switch (column) {
    case Column::distance:
      p.distance_m = si;
      break;
    case Column::direction:
      p.direction_rad = si;
      break;
    case Column::zenith:
      p.zenith_rad = si;
      break;
    case Column::hdist:
      p.hdist_m = si;
      break;
    case Column::dh:
      p.dh_m = si;
      break;
    case Column::prism_constant:
      p.prism_constant_m = si;
      break;
    case Column::sigma_distance:
      p.sigma_distance_m = si;
      break;
    case Column::sigma_direction:
      p.sigma_direction_rad = si;
      break;
    case Column::sigma_zenith:
      p.sigma_zenith_rad = si;
      break;
    case Column::station:
    case Column::target:
      break;
  }
}

// The header row, then one pointing per row, each added to its station's set-up.
class CsvReader {
 public:
  CsvReader(std::string const& source_name, std::string const& default_station)
      : source_name_(source_name), file_(source_name), default_station_(default_station) {}

  [[nodiscard]] bool has_header() const { return !columns_.empty(); }
  [[nodiscard]] bool station_column() const { return station_column_; }

  // The header: its delimiter is the first of ',', ';' or a tab that it holds; each cell names a
  // known column or one to skip (x_...).
  void read_header(std::string const& line, int line_no) {
    for (char d : {',', ';', '\t'}) {
      if (line.find(d) != std::string::npos) {
        delimiter_ = d;
        break;
      }
    }
    std::vector<std::string> names;
    for (auto const& [n, spec] : column_names()) names.push_back(n);
    int column = 1;
    bool target = false;
    for (std::string const& c : cells(line, delimiter_)) {
      auto const it = column_names().find(c);
      if (it == column_names().end() && c.rfind("x_", 0) != 0) {
        std::string const hint = did_you_mean(c, names);
        throw InputError(
            {source_name_, line_no, column},
            fmt::format("CSV header: unknown column '{}'{}; columns are station, target, distance_m, "
                        "direction_gon|deg|rad, zenith_gon|deg|rad, hdist_m, dh_m, "
                        "prism_constant_mm and sigma_*; a column named x_... is skipped",
                        printable(c, 30), hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
      }
      if (it != column_names().end()) refuse_second(it->second.column, c, line_no, column);
      columns_.push_back(it == column_names().end() ? std::nullopt : std::optional(it->second));
      target = target || (columns_.back() && columns_.back()->column == Column::target);
      station_column_ = station_column_ || (columns_.back() && columns_.back()->column == Column::station);
      ++column;
    }
    if (!target)
      throw InputError({source_name_, line_no, 1},
                       "CSV header: a `target` column is required (the point pointed at)");
  }

  // One row: a pointing, kept when it measured anything, in the set-up of its station.
  void read_row(std::string const& line, int line_no, RawImport& out) {
    std::vector<std::string> const row = cells(line, delimiter_);
    if (row.size() != columns_.size())
      throw InputError({source_name_, line_no, 1},
                       fmt::format("{} cells where the header has {} columns", row.size(), columns_.size()));
    Pointing p;
    p.where = {file_, line_no, 1};
    std::string station = default_station_;
    for (std::size_t k = 0; k < row.size(); ++k) {
      if (!columns_[k] || row[k].empty()) continue;
      ColumnSpec const spec = *columns_[k];
      if (spec.column == Column::station) {
        station = row[k];
      } else if (spec.column == Column::target) {
        p.target = row[k];
      } else {
        set_value(p, spec.column, number(row[k], k, line_no) * spec.to_si);
      }
    }
    if (p.target.empty()) throw InputError(p.where, "the target cell is empty");
    if (!p.measured_anything()) return;
    auto [it, fresh] = setup_of_.emplace(station, out.setups.size());
    if (fresh) {
      Setup s;
      s.name = station;
      s.where = p.where;
      out.setups.push_back(s);
    }
    out.setups[it->second].pointings.push_back(p);
  }

 private:
  // One quantity, one column: `distance_m` twice, or `direction_gon` beside `direction_deg`,
  // would keep one of them silently.
  void refuse_second(Column quantity, std::string const& cell, int line_no, int column) const {
    for (std::size_t k = 0; k < columns_.size(); ++k) {
      if (columns_[k] && columns_[k]->column == quantity)
        throw InputError({source_name_, line_no, column},
                         fmt::format("CSV header: column '{}' gives what column {} already gives; keep "
                                     "one of them",
                                     printable(cell, 30), k + 1));
    }
  }

  double number(std::string const& cell, std::size_t k, int line_no) const {
    auto const v = detail::decimal_number(cell);
    if (!v)
      throw InputError({source_name_, line_no, static_cast<int>(k) + 1},
                       fmt::format("column {}: '{}' is not a number", k + 1, printable(cell, 30)));
    return *v;
  }

  std::string const& source_name_;
  FileName file_;  // shared by the rows' locations
  std::string const& default_station_;
  std::vector<std::optional<ColumnSpec>> columns_;  // by position; empty for a skipped column
  char delimiter_ = ',';
  bool station_column_ = false;
  std::map<std::string, std::size_t> setup_of_;  // station name → index in the set-ups
};

}  // namespace

RawImport import_csv(std::string const& text, std::string const& source_name,
                     std::string const& default_station) {
  detail::refuse_xml(text, source_name, "CSV");
  RawImport out;
  CsvReader reader(source_name, default_station);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    // A UTF-8 byte-order mark (spreadsheets write one) is not part of the first column's name.
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    if (auto const bad = invalid_utf8(line); bad || control_character(line, true))
      throw InputError({source_name, line_no, 1}, "the line is not UTF-8 text without control characters");
    if (reader.has_header()) {
      reader.read_row(line, line_no, out);
    } else {
      reader.read_header(line, line_no);
    }
  }
  if (!reader.has_header())
    throw InputError({source_name, 0, 0}, "no CSV header row (station, target, distance_m, ...)");
  if (out.setups.empty()) throw InputError({source_name, 0, 0}, "the CSV file has no row with a measurement");
  out.notes.push_back(fmt::format("{}: values as written (no corrections applied){}", source_name,
                                  reader.station_column() ? "" : "; one station, named after the file"));
  return out;
}

}  // namespace leverarm::io
