// The stations of a project file (docs/format.md, "Project file"): the instrument accuracies
// (the file's `instrument` and a station's own), each station's set-up and its rows of
// observations, read into pointings in SI units.
#include <tuple>

#include "project_reader.hpp"

namespace leverarm::io::detail {

Accuracy read_accuracy(Reader const& r, yaml::Node const& node, std::string const& what) {
  r.require_map(node, what);
  r.check_keys(node,
               {"distance_mm", "distance_ppm", "direction_arcsec", "zenith_arcsec", "direction_mgon",
                "zenith_mgon", "centering_mm"},
               what);
  Accuracy a;
  if (auto const& n = node["distance_mm"]; n)
    a.distance_m = r.in_range(n, what + ".distance_mm", limits::kInstrumentDistance_mm, "mm") * kMm;
  if (auto const& n = node["distance_ppm"]; n)
    a.distance_ppm = r.in_range(n, what + ".distance_ppm", limits::kDistancePpm, "ppm");
  if (auto const& n = node["direction_arcsec"]; n)
    a.direction_rad =
        r.in_range(n, what + ".direction_arcsec", limits::kInstrumentAngle_arcsec, "arcsec") * kArcsecond_rad;
  if (auto const& n = node["zenith_arcsec"]; n)
    a.zenith_rad =
        r.in_range(n, what + ".zenith_arcsec", limits::kInstrumentAngle_arcsec, "arcsec") * kArcsecond_rad;
  // Milligon keys (1 mgon = 3.24″), the usual unit of instruments graduated in gon.
  for (auto const& [key, arcsec_key, value] :
       {std::tuple{"direction_mgon", "direction_arcsec", &a.direction_rad},
        std::tuple{"zenith_mgon", "zenith_arcsec", &a.zenith_rad}}) {
    auto const& n = node[key];
    if (!n) continue;
    if (node[arcsec_key]) r.fail(n, fmt::format("{}: give {} or {}, not both", what, arcsec_key, key));
    *value = r.in_range(n, what + "." + key, limits::kInstrumentAngle_arcsec, "mgon", kArcsecPerMgon) *
             kArcsecPerMgon * kArcsecond_rad;
  }
  if (auto const& n = node["centering_mm"]; n)
    a.centering_m = r.in_range(n, what + ".centering_mm", limits::kCentering_mm, "mm") * kMm;
  bool const all_zero = a.distance_m.value_or(0.0) == 0.0 && a.distance_ppm.value_or(0.0) == 0.0 &&
                        a.direction_rad.value_or(0.0) == 0.0 && a.zenith_rad.value_or(0.0) == 0.0 &&
                        a.centering_m.value_or(0.0) == 0.0;
  if (all_zero)
    r.fail(node, fmt::format("{}: give at least one non-zero standard deviation, e.g. distance_mm: 1", what));
  return a;
}

namespace {

// The value nodes of one row, null where the row gives no such value: a row in list form has no
// node for hdist or dh, and a map row's missing key is the absent node.
struct RowValues {
  yaml::Node const* distance = nullptr;
  yaml::Node const* direction = nullptr;
  yaml::Node const* zenith = nullptr;
  yaml::Node const* hdist = nullptr;
  yaml::Node const* dh = nullptr;
  yaml::Node const* prism = nullptr;  // the prism constant, checked against the distance
};

std::optional<double> optional_number(Reader const& r, yaml::Node const* node, What const& what) {
  if (!node || !*node || node->IsNull()) return std::nullopt;
  return r.number(*node, what);
}

// `[target, slant_distance, direction, zenith]`, or `[target]` alone.
RowValues read_list_row(Reader const& r, yaml::Node const& row, What const& what, Pointing& p) {
  if (row.size() != 4 && row.size() != 1) {
    r.fail(row, fmt::format("{}: a row is [target, slant_distance, direction, zenith] (use ~ for a value not "
                            "measured), this one has {} entries",
                            what.str(), row.size()));
  }
  p.target = r.name(row[0], what.with(" target"));
  RowValues values;
  if (row.size() == 4) values.distance = &row[1], values.direction = &row[2], values.zenith = &row[3];
  return values;
}

// A map row's own standard deviations and prism constant. Each belongs to a value of the row:
// given without that value, it is refused. Returns the prism constant's node, if any.
yaml::Node const* read_row_accuracy(Reader const& r, yaml::Node const& row, What const& what, Pointing& p) {
  auto for_value = [&](char const* key, char const* value_key) -> yaml::Node const& {
    yaml::Node const& n = row[key];
    if (n && (!row[value_key] || row[value_key].IsNull()))
      r.fail(n, fmt::format("{}: `{}` is given but the row has no `{}`; remove it or add the {}", what.str(),
                            key, value_key, value_key));
    return n;
  };
  using limits::kRowAngleSigma_arcsec, limits::kRowDistanceSigma_mm;
  if (auto const& n = for_value("sigma_hdist_mm", "hdist"); n)
    p.sigma_hdist_m = r.in_range(n, what.with(" sigma_hdist_mm"), kRowDistanceSigma_mm, "mm") * kMm;
  if (auto const& n = for_value("sigma_dh_mm", "dh"); n)
    p.sigma_dh_m = r.in_range(n, what.with(" sigma_dh_mm"), kRowDistanceSigma_mm, "mm") * kMm;
  if (auto const& n = for_value("sigma_distance_mm", "distance"); n)
    p.sigma_distance_m = r.in_range(n, what.with(" sigma_distance_mm"), kRowDistanceSigma_mm, "mm") * kMm;
  if (auto const& n = for_value("sigma_direction_arcsec", "direction"); n)
    p.sigma_direction_rad =
        r.in_range(n, what.with(" sigma_direction_arcsec"), kRowAngleSigma_arcsec, "arcsec") * kArcsecond_rad;
  if (auto const& n = for_value("sigma_zenith_arcsec", "zenith"); n)
    p.sigma_zenith_rad =
        r.in_range(n, what.with(" sigma_zenith_arcsec"), kRowAngleSigma_arcsec, "arcsec") * kArcsecond_rad;
  if (auto const& n = for_value("prism_constant_mm", "distance"); n) {
    p.prism_constant_m =
        r.in_range(n, what.with(" prism_constant_mm"), limits::kPrismConstant_mm, "mm") * kMm;
    return &n;
  }
  return nullptr;
}

// `{target, distance, direction, zenith, hdist, dh, sigma_..., prism_constant_mm}`.
RowValues read_map_row(Reader const& r, yaml::Node const& row, What const& what, Pointing& p) {
  r.check_keys(
      row,
      {"target", "distance", "direction", "zenith", "hdist", "dh", "sigma_distance_mm",
       "sigma_direction_arcsec", "sigma_zenith_arcsec", "sigma_hdist_mm", "sigma_dh_mm", "prism_constant_mm"},
      what.str());
  if (!row["target"]) r.fail(row, what.str() + ": `target` is missing");
  p.target = r.name(row["target"], what.with(" target"));
  RowValues values;
  values.distance = &row["distance"], values.direction = &row["direction"], values.zenith = &row["zenith"];
  values.hdist = &row["hdist"], values.dh = &row["dh"];
  values.prism = read_row_accuracy(r, row, what, p);
  return values;
}

[[noreturn]] void beyond_range(Reader const& r, yaml::Node const& node, What const& at, char const* what) {
  r.fail(node, fmt::format("{}: {} {} m is beyond any total station's range (at most {} km); "
                           "are the units metres?",
                           at.str(), what, node.Scalar(), kMaxDistance_m / 1000.0));
}

// The slant distance, positive, within range, and still positive with the prism constant added.
void read_slant_distance(Reader const& r, RowValues const& values, What const& at, Pointing& p) {
  yaml::Node const* const distance = values.distance;
  auto v = optional_number(r, distance, at.with(": slant distance"));
  if (!v) return;
  if (!(*v > 0.0))
    r.fail(*distance,
           fmt::format("{}: slant distance must be positive metres, got {}", at.str(), distance->Scalar()));
  if (*v > kMaxDistance_m) beyond_range(r, *distance, at, "slant distance");
  if (values.prism && !(*v + p.prism_constant_m > 0.0)) {
    r.fail(*values.prism,
           fmt::format("{}: prism constant {} mm makes the distance {} m negative; the constant is in "
                       "millimetres and is added to the distance (docs/format.md)",
                       at.str(), values.prism->Scalar(), distance->Scalar()));
  }
  p.distance_m = *v;
}

// The horizontal distance (positive) and the height difference (signed), within range.
void read_hdist_dh(Reader const& r, RowValues const& values, What const& at, Pointing& p) {
  if (auto v = optional_number(r, values.hdist, at.with(": horizontal distance"))) {
    if (!(*v > 0.0))
      r.fail(*values.hdist, fmt::format("{}: hdist (horizontal distance) must be positive metres, got {}",
                                        at.str(), values.hdist->Scalar()));
    if (*v > kMaxDistance_m) beyond_range(r, *values.hdist, at, "hdist");
    p.hdist_m = *v;
  }
  if (auto v = optional_number(r, values.dh, at.with(": height difference"))) {
    if (std::abs(*v) > kMaxDistance_m) beyond_range(r, *values.dh, at, "dh");
    p.dh_m = *v;
  }
}

// The direction and the zenith angle, each within the full circle of the file's angle unit.
void read_angles(Reader const& r, RowValues const& values, What const& at, AngleUnit unit, Pointing& p) {
  double const circle = full_circle(unit);
  if (auto v = optional_number(r, values.direction, at.with(": direction"))) {
    if (*v < 0.0 || *v >= circle) {
      r.fail(*values.direction, fmt::format("{}: direction {} is outside [0, {}) {}", at.str(),
                                            values.direction->Scalar(), circle, name(unit)));
    }
    p.direction_rad = to_rad(*v, unit);
  }
  if (auto v = optional_number(r, values.zenith, at.with(": zenith angle"))) {
    if (*v < 0.0 || *v >= circle) {
      r.fail(*values.zenith, fmt::format("{}: zenith angle {} is outside [0, {}) {}", at.str(),
                                         values.zenith->Scalar(), circle, name(unit)));
    }
    // Exactly straight down stays exactly π: the model tells a vertical sight by it (Eq. M7c).
    p.zenith_rad = *v == circle / 2.0 ? kPi : to_rad(*v, unit);
  }
}

// One row of a station's `observations`: a target's name alone, a list or a mapping.
Pointing read_pointing(Reader const& r, yaml::Node const& row, AngleUnit unit, std::string const& station) {
  Pointing p;
  p.where = r.where(row);
  What const what = What("station ").with(station, " observation");
  RowValues values;
  if (row.IsScalar()) {
    p.target = r.name(row, what.with(" target"));
  } else if (row.IsSequence()) {
    values = read_list_row(r, row, what, p);
  } else if (row.IsMap()) {
    values = read_map_row(r, row, what, p);
  } else {
    r.fail(row, what.str() + ": expected [target, slant_distance, direction, zenith]");
  }
  What const at = what.with(" to ", p.target);
  read_slant_distance(r, values, at, p);
  read_hdist_dh(r, values, at, p);
  read_angles(r, values, at, unit, p);
  return p;
}

}  // namespace

void read_stations(Reader const& r, yaml::Node const& node, AngleUnit unit, Survey& survey) {
  if (!node.IsSequence()) r.fail(node, "stations must be a list of set-ups (- name: ...)");
  std::set<std::string> names;
  for (yaml::Node const& st : node.items()) {
    r.require_map(st, "a station");
    r.check_keys(st, {"name", "approx", "instrument", "observations"}, "station");
    Setup s;
    s.where = r.where(st);
    if (!st["name"]) r.fail(st, "station: `name` is missing");
    s.name = r.name(st["name"], "station name");
    if (!names.insert(s.name).second)
      r.fail(st["name"], fmt::format("station name '{}' is used twice", s.name));
    if (auto const& a = st["approx"]; a) s.approx_m = r.vec3(a, "station " + s.name + " approx");
    if (auto const& i = st["instrument"]; i)
      s.accuracy = read_accuracy(r, i, "station " + s.name + " instrument");
    yaml::Node const& rows = st["observations"];
    if (!rows || !rows.IsSequence() || rows.size() == 0) {
      r.fail(rows ? rows : st,
             fmt::format("station {}: `observations` must be a non-empty list of rows", s.name));
    }
    for (yaml::Node const& row : rows.items()) s.pointings.push_back(read_pointing(r, row, unit, s.name));
    survey.stations.push_back(s);
  }
  if (survey.stations.empty()) r.fail(node, "stations: at least one station is needed");
}

}  // namespace leverarm::io::detail
