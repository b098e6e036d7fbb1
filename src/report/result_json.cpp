#include "leverarm/report/result_json.hpp"

#include <rapidjson/prettywriter.h>
#include <rapidjson/stringbuffer.h>
#include <rapidjson/writer.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "leverarm/core/error.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/version.hpp"

namespace leverarm::report {

namespace {

// A thin layer over RapidJSON's PrettyWriter: keys, numbers (non-finite as null), optionals,
// vectors and matrices, all written in order as they come.
// RapidJSON's output stream concept over a std::string: the text is built once, in the string
// that is returned (a StringBuffer and a copy of it took twice the memory: 48 MB of JSON at
// 500 stations, docs/performance.md). With a sink, the text goes to it in pieces of about
// kPiece bytes as it is formed, and only one piece is ever held.
class StringOut {
 public:
  using Ch = char;
  explicit StringOut(TextSink const* sink) : sink_(sink) {}
  void Put(char c) {
    Reserve(1);
    PutUnsafe(c);
  }
  // Called for every few characters: the common case is one comparison, inlined.
  void Reserve(std::size_t count) {
    if (size_ + count > limit_) [[unlikely]]
      make_room(count);
  }
  void PutUnsafe(char c) { text_[size_++] = c; }
  void append(std::string_view s) {
    Reserve(s.size());
    std::copy(s.begin(), s.end(), text_.begin() + static_cast<std::ptrdiff_t>(size_));
    size_ += s.size();
  }
  void Flush() {}
  std::string take() && {
    if (sink_) {
      hand_over();
      return {};
    }
    text_.resize(size_);
    return std::move(text_);
  }

 private:
  static constexpr std::size_t kPiece = std::size_t{1} << 16;
  void hand_over() {
    if (size_ > 0) (*sink_)(std::string_view(text_.data(), size_));
    size_ = 0;
  }
  [[gnu::noinline]] void make_room(std::size_t count) {
    if (sink_ && size_ + count > kPiece) hand_over();
    if (size_ + count > text_.size()) text_.resize(std::max(2 * text_.size(), size_ + count + 4096));
    // With a sink, a piece is handed over when full (a larger reservation grows it once).
    limit_ = sink_ ? std::max(kPiece, size_ + count) : text_.size();
    limit_ = std::min(limit_, text_.size());
  }
  TextSink const* sink_;
  std::string text_;  // its size is the capacity; size_ chars are written
  std::size_t size_ = 0;
  std::size_t limit_ = 0;  // Reserve needs make_room beyond this
};
// Found by argument-dependent lookup from RapidJSON's writer, before its generic (one Put per
// character) versions: a number's or key's characters are reserved once, then stored.
void PutReserve(StringOut& out, std::size_t count) { out.Reserve(count); }
void PutUnsafe(StringOut& out, char c) { out.PutUnsafe(c); }

// A JSON string as RapidJSON writes it (quoted, escaped): names and labels, whose few distinct
// values recur in thousands of rows, are formed once.
std::string quoted(std::string_view s) {
  rapidjson::StringBuffer buffer;
  rapidjson::Writer<rapidjson::StringBuffer> writer(buffer);
  writer.String(s.data(), static_cast<rapidjson::SizeType>(s.size()));
  return {buffer.GetString(), buffer.GetSize()};
}

// An object of scalar members (and single-line arrays of integers) formed as text, in the
// layout PrettyWriter gives it (a member a line, indented two spaces a level), with RapidJSON's
// own number and string spellings, and placed by Json::end_flat. The writer's bookkeeping of
// every character cost more than the numbers: the residual rows, thousands of these, are most
// of a large survey's JSON (docs/performance.md).
class FlatObject {
 public:
  void start(int depth) {
    text_.assign(1, '{');
    if (depth != depth_) {  // what goes before a key: a line break and the indentation
      depth_ = depth;
      next_key_ = ",\n" + std::string(2 * static_cast<std::size_t>(depth), ' ') + '"';
    }
    members_ = 0;
  }
  // Keys are this file's own literals, plain names that need no escape.
  FlatObject& key(std::string_view k) {
    text_.append(next_key_, members_++ == 0 ? 1 : 0);  // the first has no comma
    text_ += k;
    text_ += "\": ";
    return *this;
  }
  void number(double v) {
    if (!std::isfinite(v)) return null();
    char buffer[32];
    text_.append(buffer, rapidjson::internal::dtoa(v, buffer));
  }
  void integer(std::int64_t v) {
    char buffer[32];
    text_.append(buffer, rapidjson::internal::i64toa(v, buffer));
  }
  void boolean(bool v) { text_ += v ? "true" : "false"; }
  void null() { text_ += "null"; }
  void optional(std::optional<double> const& v) { v ? number(*v) : null(); }
  // `s` as a JSON string. RapidJSON escapes only '"', '\\' and control characters (UTF-8 passes
  // through): a string without them it writes as it is.
  void string(std::string_view s) {
    bool const plain = std::none_of(s.begin(), s.end(), [](char c) {
      return static_cast<unsigned char>(c) < 0x20 || c == '"' || c == '\\';
    });
    if (!plain) {
      text_ += quoted(s);
      return;
    }
    text_ += '"';
    text_ += s;
    text_ += '"';
  }
  void quoted_string(std::string_view q) { text_ += q; }
  void integers(std::vector<std::size_t> const& list, std::int64_t add) {
    text_ += '[';
    for (std::size_t k = 0; k < list.size(); ++k) {
      if (k > 0) text_ += ", ";
      integer(static_cast<std::int64_t>(list[k]) + add);
    }
    text_ += ']';
  }
  std::string_view finish() {
    if (members_ > 0) {
      text_ += '\n';
      text_.append(2 * static_cast<std::size_t>(depth_ - 1), ' ');
    }
    text_ += '}';
    return text_;
  }

 private:
  std::string text_;
  std::string next_key_;
  int depth_ = -1;
  int members_ = 0;
};

class Json {
 public:
  explicit Json(TextSink const* sink = nullptr) : out_(sink), writer_(out_) {
    writer_.SetIndent(' ', 2);
    writer_.SetFormatOptions(rapidjson::kFormatSingleLineArray);
  }
  Json& key(std::string_view k) {
    writer_.Key(k.data(), static_cast<rapidjson::SizeType>(k.size()));
    return *this;
  }
  void number(double v) {
    if (std::isfinite(v)) {
      writer_.Double(v);
    } else {
      writer_.Null();
    }
  }
  void integer(std::int64_t v) { writer_.Int64(v); }
  void unsigned_integer(std::uint64_t v) { writer_.Uint64(v); }
  void boolean(bool v) { writer_.Bool(v); }
  void null() { writer_.Null(); }
  void string(std::string_view s) { writer_.String(s.data(), static_cast<rapidjson::SizeType>(s.size())); }
  void optional(std::optional<double> const& v) { v ? number(*v) : null(); }
  void vec(Eigen::Vector3d const& v) {
    writer_.StartArray();
    for (int k = 0; k < 3; ++k) number(v[k]);
    writer_.EndArray();
  }
  void mat(Eigen::Matrix3d const& m) {
    writer_.StartArray();
    for (int r = 0; r < 3; ++r) vec(m.row(r).transpose());
    writer_.EndArray();
  }
  void begin_object() {
    writer_.StartObject();
    ++depth_;
  }
  void end_object() {
    writer_.EndObject();
    --depth_;
  }
  void begin_array() {
    writer_.StartArray();
    ++depth_;
  }
  void end_array() {
    writer_.EndArray();
    --depth_;
  }
  // A flat object at the current place: its members go to the returned builder, and end_flat
  // writes it. RawValue of nothing writes the separator and indentation before a value and
  // counts the value; the object's text follows it unchanged.
  FlatObject& begin_flat() {
    flat_.start(depth_ + 1);
    return flat_;
  }
  void end_flat() {
    writer_.RawValue("", 0, rapidjson::kObjectType);
    out_.append(flat_.finish());
  }
  std::string text() && {
    out_.Put('\n');
    return std::move(out_).take();
  }

 private:
  StringOut out_;
  rapidjson::PrettyWriter<StringOut> writer_;
  int depth_ = 0;  // open objects and arrays
  FlatObject flat_;
};

void ellipse(Json& j, stats::Ellipse2D const& e, AngleUnit unit) {
  j.begin_object();
  j.key("semi_major").number(e.semi_major_m);
  j.key("semi_minor").number(e.semi_minor_m);
  j.key("angle").number(from_rad(e.angle_rad, unit));
  j.end_object();
}

void strings(Json& j, std::vector<std::string> const& list) {
  j.begin_array();
  for (auto const& s : list) j.string(s);
  j.end_array();
}

// FORMAT.md's `findings`: each {kind, message, ...} with what it concerns and its numbers.
void findings(Json& j, std::vector<Finding> const& list, model::Network const& net, AngleUnit unit) {
  j.key("findings").begin_array();
  for (Finding const& f : list) {
    j.begin_object();
    j.key("kind").string(name(f.kind));
    j.key("message").string(describe(f, net, unit));
    switch (f.subject) {
      case Finding::Subject::station:
        j.key("station").string(net.stations()[f.index].name);
        break;
      case Finding::Subject::point:
        j.key("point").string(net.points()[f.index].name);
        break;
      case Finding::Subject::tilt:
        j.key("tilt").boolean(true);
        break;
      case Finding::Subject::more_stations:
        j.key("more_stations").integer(static_cast<std::int64_t>(f.index));
        break;
      case Finding::Subject::more_points:
        j.key("more_points").integer(static_cast<std::int64_t>(f.index));
        break;
      case Finding::Subject::none:
        break;
    }
    if (!f.group.empty()) j.key("group").string(f.group);
    if (!f.components.empty()) {
      bool const tilt = f.subject == Finding::Subject::tilt;
      j.key("components").begin_array();
      for (int c : f.components)
        j.string(tilt ? (c == 0 ? "roll" : "pitch") : c == 3 ? "orientation" : std::string(1, "xyz"[c]));
      j.end_array();
    }
    if (!f.observations.empty()) {
      j.key("observations").begin_array();
      for (std::size_t i : f.observations) j.integer(static_cast<std::int64_t>(i + 1));
      j.end_array();
    }
    for (auto const& [key, value] : f.values) j.key(key).number(value);
    j.end_object();
  }
  j.end_array();
}

}  // namespace

namespace {
std::string to_json(Result const& result, SimulationResult const* sim, Suggestion const* suggestion = nullptr,
                    TextSink const* sink = nullptr, std::function<void()> const* await_components = nullptr);

void quality(Json& j, PlannedQuality const& q) {
  j.begin_object();
  j.key("usable").boolean(q.usable);
  if (!q.usable) {
    j.key("problem").string(q.problem);
  } else {
    j.key("worst_sd").number(q.worst_sd_m);
    j.key("worst_sensor").string(q.worst_sensor);
    j.key("worst_axis").string(std::string(1, "xyz"[q.worst_axis]));
    j.key("worst_mdb_effect").number(q.worst_mdb_effect_m);
    j.key("uncontrolled").integer(q.uncontrolled);
  }
  j.end_object();
}

void suggestion_json(Json& j, Suggestion const& s) {
  j.key("suggest").begin_object();
  j.key("candidates").begin_array();
  for (CandidateResult const& c : s.candidates) {
    j.begin_object();
    j.key("name").string(c.name);
    j.key("xyz").vec(c.xyz_m);
    j.key("markers_seen");
    strings(j, c.markers_seen);
    j.key("targets_seen");
    strings(j, c.targets_seen);
    j.key("plan");
    quality(j, c.quality);
    j.end_object();
  }
  j.end_array();
  j.key("ranking").begin_array();
  for (std::size_t k : s.ranking) j.string(s.candidates[k].name);
  j.end_array();
  if (s.file_stations) {
    j.key("file_stations");
    quality(j, *s.file_stations);
  }
  j.key("gains").begin_array();
  for (Gain const& g : s.gains) {
    j.begin_object();
    j.key("change").string(g.change);
    j.key("what").string(g.what);
    j.key("plan");
    quality(j, g.after);
    j.end_object();
  }
  j.end_array();
  j.end_object();
}
}  // namespace

std::string result_to_json(Result const& result) { return to_json(result, nullptr); }

std::string simulation_to_json(SimulationResult const& simulation) {
  return to_json(simulation.truth, &simulation);
}

void write_result_json(Result const& result, Suggestion const* suggestion, TextSink const& sink,
                       std::function<void()> const& await_components) {
  (void)to_json(result, nullptr, suggestion, &sink, await_components ? &await_components : nullptr);
}

namespace {

std::string to_json(Result const& result, SimulationResult const* sim, Suggestion const* suggestion,
                    TextSink const* sink, std::function<void()> const* await_components) {
  Survey const& survey = result.survey;
  model::Network const& net = result.network;
  solve::Adjustment const& adj = result.adjustment;
  AngleUnit const unit = survey.angle_unit;
  double const vf = result.variance_factor();
  bool const usable = result.usable();

  Json j(sink);
  j.begin_object();
  j.key("format").string("leverarm-result/1");
  j.key("program").begin_object();
  j.key("name").string("leverarm");
  j.key("version").string(kVersion);
  j.end_object();
  j.key("input").string(printable(survey.source, 0));  // a path need not be UTF-8
  j.key("angle_unit").string(name(unit));
  j.key("frame").string(name(survey.frame));
  j.key("mode").string(sim ? "simulate" : result.planned ? "plan" : "solve");
  if (sim) {
    j.key("trials").integer(sim->trials);
    j.key("trials_usable").integer(sim->usable);
    j.key("seed").unsigned_integer(sim->seed);  // up to 2^64 − 1, not wrapped to a negative
    j.key("sigma0_quantiles").begin_object();
    j.key("5").number(sim->sigma0_q05);
    j.key("50").number(sim->sigma0_q50);
    j.key("95").number(sim->sigma0_q95);
    j.end_object();
    j.key("sigma0_histogram").begin_object();
    j.key("edges").begin_array();
    for (double e : sim->sigma0_histogram.edges) j.number(e);
    j.end_array();
    j.key("counts").begin_array();
    for (int c : sim->sigma0_histogram.counts) j.integer(c);
    j.end_array();
    j.key("expected").begin_array();
    for (double e : sim->sigma0_histogram.expected) j.number(e);
    j.end_array();
    j.end_object();
    if (sim->blunder) {
      BlunderSimulation const& b = *sim->blunder;
      j.key("blunder").begin_object();
      j.key("size_mdb").number(b.size_mdb);
      j.key("trials").integer(b.trials);
      j.key("detected").number(b.detected);
      j.key("identified").number(b.identified);
      j.key("planned_power").number(b.planned_power);
      j.key("by_kind").begin_array();
      for (auto const& [kind, count, found] : b.by_kind) {
        j.begin_object();
        j.key("kind").string(kind);
        j.key("trials").integer(count);
        j.key("detected").integer(found);
        j.end_object();
      }
      j.end_array();
      j.end_object();
    }
  }
  j.key("converged").boolean(usable);
  j.key("termination").string(solve::name(adj.summary.termination));
  j.key("message").string(adj.summary.message);
  j.key("iterations").integer(static_cast<std::int64_t>(adj.summary.iterations.size()));
  j.key("observations").integer(adj.active);
  j.key("observations_total").integer(static_cast<std::int64_t>(net.observations().size()));
  j.key("unknowns").integer(static_cast<std::int64_t>(net.parameter_count()));
  j.key("dof").integer(adj.dof);
  j.key("sigma0").optional(result.sigma0);
  j.key("global_test").begin_object();
  j.key("statistic").number(result.global.statistic);
  j.key("lower").number(result.global.lower);
  j.key("upper").number(result.global.upper);
  j.key("passed").boolean(result.global.passed);
  j.key("applicable").boolean(result.global.applicable);
  j.key("alpha").number(result.global.alpha);
  j.end_object();
  {
    Options const& o = survey.options;
    j.key("tests").begin_object();
    j.key("alpha").number(o.alpha);
    j.key("power").number(o.power);
    j.key("w_critical").number(stats::w_critical(o.alpha));
    j.key("tau_critical").optional(stats::tau_critical(o.alpha, adj.dof));
    j.key("delta0").number(stats::noncentrality(o.alpha, o.power));
    j.end_object();
  }
  j.key("estimator").string(name(survey.options.estimator));
  if (!usable) {
    j.key("undetermined");
    strings(j, undetermined_lines(adj.summary.undetermined_sets, net));
    j.key("problems");
    strings(j, describe(result.problems, net, unit));
    findings(j, result.problems, net, unit);
    j.end_object();
    return std::move(j).text();
  }

  j.key("points").begin_object();
  for (std::size_t p = 0; p < net.points().size(); ++p) {
    auto const& point = net.points()[p];
    if (!point.parameter) continue;
    Eigen::Matrix3d const q = adj.Q(*point.parameter, 3);
    Eigen::Vector3d const sd_apriori = q.diagonal().cwiseSqrt();
    j.key(point.name).begin_object();
    j.key("xyz").vec(net.point_position(adj.x, p));
    j.key("sd").vec(sd_apriori * std::sqrt(vf));
    j.key("sd_apriori").vec(sd_apriori);
    j.key("cov").mat(q * vf);
    j.key("role").string(point.role == model::Point::Role::target ? "target" : "marker");
    j.end_object();
  }
  j.end_object();

  j.key("stations").begin_object();
  for (std::size_t s = 0; s < net.stations().size(); ++s) {
    Eigen::Matrix4d const q = adj.Q(net.stations()[s].parameter, 4);
    j.key(net.stations()[s].name).begin_object();
    j.key("xyz").vec(net.station_position(adj.x, s));
    j.key("sd").vec(q.diagonal().head<3>().cwiseSqrt() * std::sqrt(vf));
    j.key("orientation").number(from_rad(wrap_two_pi(net.orientation(adj.x, s)), unit));  // [0, full circle)
    j.key("orientation_sd").number(from_rad(std::sqrt(q(3, 3) * vf), unit));
    j.end_object();
  }
  j.end_object();

  if (auto const t = net.tilt_parameter()) {
    Eigen::Vector2d rp = net.tilt(adj.x);
    rp[1] *= pitch_sign(survey.frame, survey.tilt.convention);  // in the file's convention
    Eigen::Matrix2d const q = adj.Q(*t, 2);
    j.key("tilt").begin_object();
    j.key("convention").string(name(survey.tilt.convention));
    j.key("roll").number(from_rad(rp[0], unit));
    j.key("pitch").number(from_rad(rp[1], unit));
    j.key("roll_sd").number(from_rad(std::sqrt(q(0, 0) * vf), unit));
    j.key("pitch_sd").number(from_rad(std::sqrt(q(1, 1) * vf), unit));
    j.key("mode").string(survey.tilt.mode == Tilt::Mode::free ? "free" : "observed");
    j.end_object();
  }

  // The fields that name an observation; the caller closes the object.
  // Names and kinds recur in every row: quoted once.
  std::vector<std::string> point_names, station_names, kind_names;
  for (auto const& p : net.points()) point_names.push_back(quoted(p.name));
  for (auto const& st : net.stations()) station_names.push_back(quoted(st.name));
  for (std::size_t k = 0; k < model::kObservationKindCount; ++k)
    kind_names.push_back(quoted(model::name(static_cast<model::ObservationKind>(k))));
  auto observation_ref = [&](std::size_t i) -> FlatObject& {
    auto const& o = net.observations()[i];
    FlatObject& f = j.begin_flat();
    f.key("index").integer(static_cast<std::int64_t>(i + 1));  // as the reports number it
    f.key("kind").quoted_string(kind_names[static_cast<std::size_t>(o.kind)]);
    // FORMAT.md: rows that are not station observations have a null target and say what they
    // are: a marker coordinate its `point` (and `axis`, in the residual rows), a tilt its `axis`.
    f.key("target");
    o.polar() ? f.quoted_string(point_names[o.point]) : f.null();
    if (o.kind == model::ObservationKind::coordinate) f.key("point").quoted_string(point_names[o.point]);
    f.key("line").integer(o.where.line);
    f.key("station");
    o.polar() ? f.quoted_string(station_names[o.station]) : f.null();
    return f;
  };

  j.key("sensors").begin_object();
  for (SensorResult const& s : result.sensors) {
    j.key(s.name).begin_object();
    j.key("point").string(net.points()[s.point].name);
    j.key("type").string(name(s.type));
    j.key("lever_arm").vec(s.lever_arm_imu_m);
    j.key("lever_arm_prism").vec(s.prism_lever_arm_imu_m);
    if (s.apc_lever_arm_imu_m) j.key("lever_arm_apc").vec(*s.apc_lever_arm_imu_m);
    j.key("sd").vec(s.cov_apriori_imu.diagonal().cwiseSqrt() * std::sqrt(vf));
    j.key("sd_apriori").vec(s.cov_apriori_imu.diagonal().cwiseSqrt());
    j.key("cov").mat(s.cov_apriori_imu * vf);
    j.key("mdb_effect").vec(s.mdb_effect_imu_m);
    if (sim) {
      for (SensorSimulation const& m : sim->sensors) {
        if (m.name != s.name) continue;
        j.key("coverage_95").number(m.coverage);
        j.key("bias").vec(m.bias_imu_m);
        j.key("sd_empirical").vec(m.sd_empirical_imu_m);
      }
    }
    j.key("mdb_effect_observation");
    if (s.mdb_effect_observation) {
      observation_ref(*s.mdb_effect_observation);
      j.end_flat();
    } else {
      j.null();
    }
    j.key("uncontrolled_observations").begin_array();
    for (std::size_t i : s.uncontrolled_observations) {
      observation_ref(i);
      j.end_flat();
    }
    j.end_array();
    j.key("ellipsoid").begin_object();
    j.key("level").number(s.region.level);
    j.key("basis").string(s.region.posterior ? "a posteriori, F(3, dof)" : "a priori, chi-square(3)");
    j.key("scale").number(s.region.scale);
    j.key("semi_axes").vec(s.region.semi_axes_m);
    j.key("axes").mat(s.region.axes.transpose());
    j.end_object();
    j.key("ellipses_1sigma").begin_object();
    j.key("plan_xy");
    ellipse(j, s.region.plan, unit);
    j.key("side_xz");
    ellipse(j, s.region.side, unit);
    j.end_object();
    j.end_object();
  }
  j.end_object();
  j.key("imu").begin_object();
  j.key("origin").vec(survey.imu.origin_m);
  j.key("rpy").vec(survey.imu.rpy_rad.unaryExpr([&](double a) { return from_rad(a, unit); }));
  j.end_object();

  j.key("residuals").begin_array();
  for (std::size_t i = 0; i < net.observations().size(); ++i) {
    auto const& o = net.observations()[i];
    auto const& t = result.tests[i];
    auto const ii = static_cast<Eigen::Index>(i);
    double const to_file = o.angular() ? from_rad(1.0, unit) : 1.0;
    double const sign = o.as_read_sign();
    FlatObject& f = observation_ref(i);
    if (!result.planned) {  // a plan's residuals carry redundancy and MDB only (FORMAT.md)
      f.key("observed").number(o.as_read * to_file);
      f.key("residual").number(sign * adj.residual[ii] * to_file);
    }
    f.key("sigma").number(adj.sigma[ii] * to_file);
    f.key("redundancy").number(t.redundancy);
    if (!result.planned) {
      f.key("w").optional(t.w ? std::optional(sign * *t.w) : std::nullopt);
      f.key("tau").optional(t.tau ? std::optional(sign * *t.tau) : std::nullopt);
    }
    f.key("mdb").optional(t.mdb ? std::optional(*t.mdb * to_file) : std::nullopt);
    if (!result.planned) f.key("outlier").boolean(t.outlier);
    f.key("control").string(stats::name(t.control));
    f.key("removed").boolean(adj.factor[ii] <= 0.0);
    f.key("weight_factor").number(adj.factor[ii]);
    f.key("face").integer(o.face_two ? 2 : 1);
    if (o.kind == model::ObservationKind::coordinate || o.vertical)
      f.key("axis").string(std::string(1, "xyz"[o.axis]));
    if (o.vertical) f.key("vertical").boolean(true);
    if (o.kind == model::ObservationKind::tilt) f.key("axis").string(o.axis == 0 ? "roll" : "pitch");
    j.end_flat();
  }
  j.end_array();

  j.key("snooping").begin_array();
  for (SnoopingStep const& step : result.snooping) {
    FlatObject& f = observation_ref(step.observation);
    f.key("w").number(step.w * net.observations()[step.observation].as_read_sign());
    f.key("critical").number(step.critical);
    j.end_flat();
  }
  j.end_array();
  j.key("set_aside").begin_array();
  for (SetAsideRow const& row : result.set_aside) {
    auto const& o = net.observations()[row.observation];
    double const to_file = o.angular() ? from_rad(1.0, unit) : 1.0;
    FlatObject& f = observation_ref(row.observation);
    f.key("w").number(row.w * o.as_read_sign());
    f.key("estimate").number(row.estimate * o.as_read_sign() * to_file);
    f.key("estimate_sd").number(row.estimate_sd * to_file);
    f.key("critical").number(row.critical);
    j.end_flat();
  }
  j.end_array();
  j.key("suspects").begin_array();
  for (stats::Suspect const& s : result.suspects) {
    auto const& o = net.observations()[s.observation];
    double const to_file = o.angular() ? from_rad(1.0, unit) : 1.0;
    FlatObject& f = observation_ref(s.observation);
    f.key("w").number(s.w * o.as_read_sign());
    f.key("estimate").number(s.estimate * o.as_read_sign() * to_file);
    f.key("estimate_sd").number(s.estimate_sd * to_file);
    f.key("removed").boolean(s.removed);
    f.key("confounded_with").integers(s.confounded_with, 1);
    j.end_flat();
  }
  j.end_array();
  if (result.robust.used) {
    j.key("robust").begin_object();
    j.key("k").number(result.robust.k);
    j.key("iterations").integer(result.robust.iterations);
    j.key("converged").boolean(result.robust.converged);
    j.key("message").string(result.robust.message);
    j.key("scales").begin_object();
    for (auto const& [group, s] : result.robust.scales) j.key(group).number(s);
    j.end_object();
    j.end_object();
  }
  if (await_components) (*await_components)();  // what follows needs the components and the findings
  j.key("variance_components").begin_array();
  for (auto const& c : result.variance_components) {
    j.begin_object();
    j.key("group").string(c.group);
    j.key("redundancy").number(c.redundancy);
    j.key("factor").optional(c.factor);
    j.key("factor_sd").optional(c.factor_sd);
    j.key("realistic").boolean(c.realistic);
    j.key("verdict").string(verdict(c));
    j.end_object();
  }
  j.end_array();
  j.key("warnings");
  strings(j, describe(result.findings, net, unit));
  findings(j, result.findings, net, unit);
  if (suggestion) suggestion_json(j, *suggestion);
  j.end_object();
  return std::move(j).text();
}

}  // namespace

}  // namespace leverarm::report
