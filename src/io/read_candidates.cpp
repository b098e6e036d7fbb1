// The `candidates` of a project file, where the total station could stand for `plan --suggest`
// (docs/format.md, "Project file"; docs/method.md Eq. M56): a ring, a grid and named positions,
// in metres of the marker frame, with the keep-out footprint and the visibility rule (the
// minimum sight, the faces' normals and the largest incidence angle).
#include "project_reader.hpp"

namespace leverarm::io::detail {
namespace {

// The centroid of the markers and of the targets with approximate coordinates: a ring's default
// centre.
Eigen::Vector3d centroid_of(Survey const& survey) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  int count = 0;
  for (Marker const& m : survey.markers) centroid += m.xyz_m, ++count;
  for (Target const& t : survey.targets) {
    if (t.approx_m) centroid += *t.approx_m, ++count;
  }
  if (count > 0) centroid /= count;
  return centroid;
}

// Reads the ring, the grid and the named positions, keeping the ring's and the grid's out of the
// vehicle's footprint.
class PositionReader {
 public:
  explicit PositionReader(Reader const& r) : r_(r) {}

  // A candidate's coordinate, held to the range of every coordinate (limits.hpp), so that a grid
  // of [-1e300, 1e300] is refused before its positions are counted.
  double coordinate(yaml::Node const& n, std::string const& what) const {
    double const v = r_.number(n, what);
    if (std::abs(v) > limits::kMaxCoordinate_m)
      r_.fail(n,
              fmt::format("{}: a coordinate beyond 10 000 km is not a local survey's; are the units metres?",
                          what));
    return v;
  }

  // `key: [from, to]` in metres, from < to.
  std::pair<double, double> interval(yaml::Node const& map, char const* key, char const* what) const {
    yaml::Node const& g = map[key];
    if (!g || !g.IsSequence() || g.size() != 2 ||
        coordinate(g[0], fmt::format("{} {}", what, key)) >=
            coordinate(g[1], fmt::format("{} {}", what, key)))
      r_.fail(g ? g : map, fmt::format("{}: `{}: [from, to]` in metres, with from < to", what, key));
    return std::pair{r_.number(g[0], key), r_.number(g[1], key)};
  }

  // A length in metres from `low` to `high`.
  double length(yaml::Node const& n, std::string const& what, double low, double high) const {
    double const v = r_.number(n, what);
    if (!(v >= low && v <= high))
      r_.fail(n,
              fmt::format("{}: {} m is outside {:g} to {:g} m", what, printable(n.Scalar(), 40), low, high));
    return v;
  }

  // `keep_out: {x: [from, to], y: [from, to]}`: the vehicle's footprint.
  void read_keep_out(yaml::Node const& k) {
    r_.require_map(k, "candidates keep_out");
    r_.check_keys(k, {"x", "y"}, "candidates keep_out");
    auto const [x0, x1] = interval(k, "x", "candidates keep_out");
    auto const [y0, y1] = interval(k, "y", "candidates keep_out");
    keep_out_ = std::array<double, 4>{x0, x1, y0, y1};
  }

  [[nodiscard]] bool has_keep_out() const { return keep_out_.has_value(); }

  // `ring: {radius, count, centre, z}`: `count` positions R01… evenly round the centre.
  void read_ring(yaml::Node const& ring, Eigen::Vector3d const& centroid, std::vector<Candidate>& out) const {
    r_.require_map(ring, "candidates ring");
    r_.check_keys(ring, {"radius", "count", "centre", "z"}, "candidates ring");
    if (!ring["radius"]) r_.fail(ring, "candidates ring: `radius` (m) is missing: how far from the centre");
    double const radius = length(ring["radius"], "candidates ring radius", 0.5, 1000.0);
    double count_value = 12;
    if (auto const& n = ring["count"]; n) count_value = r_.number(n, "candidates ring count");
    if (count_value < 3 || count_value > 360 || count_value != std::floor(count_value))
      r_.fail(ring["count"], "candidates ring count: a whole number from 3 to 360");
    Eigen::Vector2d centre = centroid.head<2>();
    if (auto const& ce = ring["centre"]; ce) {
      if (!ce.IsSequence() || ce.size() != 2)
        r_.fail(ce, "candidates ring centre: expected [x, y] in metres");
      centre = {coordinate(ce[0], "candidates ring centre x"), coordinate(ce[1], "candidates ring centre y")};
    }
    if (!ring["z"])
      r_.fail(ring, "candidates ring: `z` (m, marker frame) is missing: the instrument's height");
    double const z = coordinate(ring["z"], "candidates ring z");
    auto const n = static_cast<int>(count_value);
    for (int k = 0; k < n; ++k) {
      double const a = 2.0 * kPi * k / n;
      double const x = centre.x() + radius * std::cos(a), y = centre.y() + radius * std::sin(a);
      if (outside(x, y))
        out.push_back({fmt::format("R{:02d}", k + 1), {x, y, z}, std::nullopt, r_.where(ring)});
    }
  }

  // `grid: {x: [from, to], y: [from, to], spacing, z}`: positions G001… line by line.
  void read_grid(yaml::Node const& grid, std::vector<Candidate>& out) const {
    r_.require_map(grid, "candidates grid");
    r_.check_keys(grid, {"x", "y", "spacing", "z"}, "candidates grid");
    auto range = [&](char const* key) { return interval(grid, key, "candidates grid"); };
    auto const [x0, x1] = range("x");
    auto const [y0, y1] = range("y");
    if (!grid["spacing"]) r_.fail(grid, "candidates grid: `spacing` (m) is missing");
    double const step = length(grid["spacing"], "candidates grid spacing", 0.1, 1000.0);
    if (!grid["z"])
      r_.fail(grid, "candidates grid: `z` (m, marker frame) is missing: the instrument's height");
    double const z = coordinate(grid["z"], "candidates grid z");
    double const columns = std::floor((x1 - x0) / step) + 1, lines = std::floor((y1 - y0) / step) + 1;
    if (columns * lines > 2500)
      r_.fail(grid, fmt::format("candidates grid: {:.0f} positions; at most 2500 (a larger spacing)",
                                columns * lines));
    int k = 0;
    for (int j = 0; j < static_cast<int>(lines); ++j) {
      for (int i = 0; i < static_cast<int>(columns); ++i) {
        ++k;  // a position's name stays the same whatever the keep-out removes
        if (outside(x0 + i * step, y0 + j * step))
          out.push_back(
              {fmt::format("G{:03d}", k), {x0 + i * step, y0 + j * step, z}, std::nullopt, r_.where(grid)});
      }
    }
  }

  // `at: {NAME: [x, y, z]}` or `{NAME: {xyz: [x, y, z], sees: [POINT, ...]}}`.
  void read_at(yaml::Node const& at, std::vector<Candidate>& out) const {
    r_.require_map(at, "candidates at");
    // As many as a grid may hold: each is planned as a survey of its own.
    if (at.entries().size() > 2500)
      r_.fail(at, fmt::format("candidates at: {} positions; at most 2500", at.entries().size()));
    for (auto const& item : at.entries()) {
      Candidate one;
      one.name = r_.name(item.first, "candidate");
      one.where = r_.where(item.first);
      std::string const what = "candidate " + one.name;
      if (item.second.IsMap()) {
        r_.check_keys(item.second, {"xyz", "sees"}, what);
        if (!item.second["xyz"]) r_.fail(item.second, what + ": `xyz: [x, y, z]` (m) is missing");
        one.xyz_m = r_.vec3(item.second["xyz"], what + " xyz");
        if (auto const& sees = item.second["sees"]; sees) one.sees = read_sees(sees, what);
      } else {
        one.xyz_m = r_.vec3(item.second, what);
      }
      out.push_back(one);
    }
  }

 private:
  [[nodiscard]] bool outside(double x, double y) const {
    return !keep_out_ || x < (*keep_out_)[0] || x > (*keep_out_)[1] || y < (*keep_out_)[2] ||
           y > (*keep_out_)[3];
  }

  [[nodiscard]] std::vector<std::string> read_sees(yaml::Node const& sees, std::string const& what) const {
    if (!sees.IsSequence()) r_.fail(sees, what + " sees: expected a list of marker and target names");
    std::vector<std::string> names;
    for (std::size_t k = 0; k < sees.size(); ++k) names.push_back(r_.name(sees[k], what + " sees"));
    return names;
  }

  Reader const& r_;
  std::optional<std::array<double, 4>> keep_out_;  // x from, x to, y from, y to
};

// `normals: {POINT: [nx, ny, nz]}`: a face's outward normal in the marker frame, made a unit vector.
std::vector<Candidates::Normal> read_normals(Reader const& r, yaml::Node const& n) {
  r.require_map(n, "candidates normals");
  std::vector<Candidates::Normal> normals;
  for (auto const& item : n.entries()) {
    std::string const point = r.name(item.first, "normal");
    Eigen::Vector3d const v = r.vec3(item.second, "normal of " + point);
    if (v.norm() == 0.0) r.fail(item.second, "normal of " + point + ": a zero vector has no direction");
    normals.push_back({point, v.normalized(), r.where(item.first)});
  }
  return normals;
}

// `max_incidence` in the file's angle unit, from 1° to 90°.
double read_max_incidence(Reader const& r, yaml::Node const& a, AngleUnit unit) {
  double const deg_per_unit = from_rad(to_rad(1.0, unit), AngleUnit::deg);
  return to_rad(r.in_range(a, "candidates max_incidence", limits::Range{1.0, 90.0}, std::string(name(unit)),
                           deg_per_unit),
                unit);
}

}  // namespace

Candidates read_candidates(Reader const& r, yaml::Node const& node, Survey const& survey) {
  r.require_map(node, "candidates");
  r.check_keys(node, {"ring", "grid", "at", "keep_out", "min_sight", "normals", "max_incidence"},
               "candidates");
  Candidates c;
  c.where = r.where(node);
  PositionReader positions(r);
  if (auto const& k = node["keep_out"]; k) positions.read_keep_out(k);
  if (auto const& ring = node["ring"]; ring) positions.read_ring(ring, centroid_of(survey), c.positions);
  if (auto const& grid = node["grid"]; grid) positions.read_grid(grid, c.positions);
  if (auto const& at = node["at"]; at) positions.read_at(at, c.positions);
  if (c.positions.empty())
    r.fail(node, positions.has_keep_out()
                     ? "candidates: every ring and grid position lies inside keep_out"
                     : "candidates: no position; give a `ring`, a `grid` or named positions under `at`");
  if (auto const& m = node["min_sight"]; m)
    c.min_sight_m = positions.length(m, "candidates min_sight", 0.0, 1000.0);
  if (auto const& n = node["normals"]; n) c.normals = read_normals(r, n);
  if (auto const& a = node["max_incidence"]; a)
    c.max_incidence_rad = read_max_incidence(r, a, survey.angle_unit);
  return c;
}

}  // namespace leverarm::io::detail
