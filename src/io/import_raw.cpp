// What the raw-file importers share (import_raw.hpp, import_tools.hpp): recognising an XML file,
// reading a decimal number, and merging the imported set-ups into the BASE project with every
// value held to the project file's ranges.
#include "leverarm/io/import_raw.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include "import_tools.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/limits.hpp"
#include "leverarm/core/text.hpp"

namespace leverarm::io {

namespace detail {

void refuse_xml(std::string const& text, std::string const& source_name, char const* format) {
  if (looks_like_xml(text))
    throw InputError({source_name, 1, 1},
                     fmt::format("this is an XML file, not {}: import it with `leverarm import landxml` "
                                 "(LandXML, Leica HeXML) or `leverarm import jobxml` (Trimble JobXML)",
                                 format));
}

std::optional<double> decimal_number(std::string const& text) {
  char* end = nullptr;
  errno = 0;
  double const v = std::strtod(text.c_str(), &end);
  bool const decimal = !text.empty() && text.find_first_not_of("0123456789+-.eE") == std::string::npos;
  if (!decimal || end != text.c_str() + text.size() || !std::isfinite(v) || errno == ERANGE)
    return std::nullopt;
  return v;
}

void drop_empty_setups(RawImport& out) {
  std::erase_if(out.setups, [](Setup const& s) { return s.pointings.empty(); });
}

}  // namespace detail

bool looks_like_xml(std::string const& text) {
  auto const first = text.find_first_not_of(" \t\r\n\xEF\xBB\xBF");
  return first != std::string::npos && text[first] == '<';
}

namespace {

// A pointing's values within the ranges the project reader holds them to (docs/format.md,
// "Limits"), refused at the raw file's own line: a mistyped unit or exponent is reported where it
// was written, not at a line of the project that the import writes.
void check_ranges(Pointing const& p) {
  auto fail = [&](std::string const& what) { throw InputError(p.where, what); };
  auto length = [&](std::optional<double> const& v, char const* what, bool signed_value) {
    if (!v) return;
    bool const ok =
        signed_value ? std::abs(*v) <= limits::kMaxDistance_m : *v > 0.0 && *v <= limits::kMaxDistance_m;
    if (!ok)
      fail(fmt::format("{} to {}: {:.6g} m is outside {} (a unit or an exponent mistyped?)", what,
                       printable(p.target, 40), *v, signed_value ? "±100 km" : "(0, 100 km]"));
  };
  length(p.distance_m, "slope distance", false);
  length(p.hdist_m, "horizontal distance", false);
  length(p.dh_m, "height difference", true);
  auto angle = [&](std::optional<double> const& v, char const* what) {
    if (v && !(*v >= 0.0 && *v < 2.0 * kPi))
      fail(fmt::format("{} to {}: {:.9g} rad is outside a full circle [0, 2π)", what, printable(p.target, 40),
                       *v));
  };
  angle(p.direction_rad, "direction");
  angle(p.zenith_rad, "zenith angle");
  if (!limits::kPrismConstant_mm.contains(p.prism_constant_m * 1e3))
    fail(fmt::format("prism constant to {}: {:.6g} mm is outside ±1000 mm", printable(p.target, 40),
                     p.prism_constant_m * 1e3));
}

}  // namespace

Survey merge_into(Survey base, std::vector<Setup> const& setups) {
  std::set<std::string> known;
  std::map<std::string, SourceLocation> stations;  // name → where it came from
  for (Marker const& m : base.markers) known.insert(m.name);
  for (Target const& t : base.targets) known.insert(t.name);
  std::set<std::string> in_base;
  for (Setup const& s : base.stations) {
    stations.emplace(s.name, s.where);
    in_base.insert(s.name);
  }
  for (Setup const& s : setups) {
    if (auto const [it, fresh] = stations.emplace(s.name, s.where); !fresh) {
      bool const from_base = in_base.count(s.name) > 0;
      throw InputError(s.where, from_base
                                    ? fmt::format("station '{}' is already in BASE ({}): rename the raw "
                                                  "file or its station, or remove the station from BASE",
                                                  printable(s.name, 40), it->second.str())
                                    : fmt::format("station '{}' comes twice from the raw files (first at "
                                                  "{}): rename one of the files or stations",
                                                  printable(s.name, 40), it->second.str()));
    }
    if (s.pointings.empty())
      throw InputError(s.where, fmt::format("set-up '{}' has no pointing", printable(s.name, 40)));
    for (Pointing const& p : s.pointings) {
      check_ranges(p);
      if (known.insert(p.target).second) base.targets.push_back({p.target, std::nullopt, p.where});
    }
    base.stations.push_back(s);
  }
  return base;
}

}  // namespace leverarm::io
