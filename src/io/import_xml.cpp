// LandXML 1.2 survey observations and Trimble JobXML (docs/import.md, "`landxml`: LandXML 1.2"
// and "`jobxml`: Trimble JobXML"), read with tinyxml2, which keeps each element's line for
// messages.
#include <fmt/format.h>
#include <tinyxml2.h>

#include <cmath>
#include <functional>
#include <map>
#include <optional>

#include "import_tools.hpp"
#include "leverarm/core/angle.hpp"
#include "leverarm/core/error.hpp"
#include "leverarm/core/limits.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/io/import_raw.hpp"

namespace leverarm::io {
namespace {

using tinyxml2::XMLElement;

using detail::kFoot_m;
constexpr double kUsSurveyFoot_m = 1200.0 / 3937.0;

std::string local_name(XMLElement const* e) {
  std::string n = e->Name();
  auto const colon = n.find(':');
  return colon == std::string::npos ? n : n.substr(colon + 1);  // namespace prefixes (hexml:, landxml:)
}

XMLElement const* child(XMLElement const* e, std::string const& name) {
  for (XMLElement const* c = e->FirstChildElement(); c != nullptr; c = c->NextSiblingElement())
    if (local_name(c) == name) return c;
  return nullptr;
}

// Every element named `name` under `root`, in document order.
void each(XMLElement const* root, std::string const& name, std::function<void(XMLElement const*)> const& f) {
  for (XMLElement const* c = root->FirstChildElement(); c != nullptr; c = c->NextSiblingElement()) {
    if (local_name(c) == name) f(c);
    each(c, name, f);
  }
}

class XmlReader {
 public:
  XmlReader(std::string source, RawImport& out) : source_(std::move(source)), out_(out) {}

  tinyxml2::XMLDocument& parse(std::string const& text) {
    if (doc_.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
      throw InputError({source_, doc_.ErrorLineNum(), 0},
                       fmt::format("not well-formed XML: {}", printable(doc_.ErrorStr(), 80)));
    return doc_;
  }

  [[noreturn]] void fail(XMLElement const* e, std::string const& message) const {
    throw InputError({source_, e->GetLineNum(), 0}, message);
  }

  std::optional<double> number(XMLElement const* e, char const* attribute) const {
    char const* text = e->Attribute(attribute);
    if (text == nullptr) return std::nullopt;
    return parse_number(e, text, attribute);
  }

  std::optional<double> child_number(XMLElement const* e, std::string const& name) const {
    XMLElement const* c = child(e, name);
    if (c == nullptr || c->GetText() == nullptr) return std::nullopt;
    return parse_number(c, c->GetText(), name);
  }

  // The whole text, blanks around it aside, is one decimal number: "12 34" and "5.43.21" are
  // refused, not read by their first number.
  double parse_number(XMLElement const* e, std::string const& text, std::string const& what) const {
    std::size_t const first = text.find_first_not_of(" \t\r\n");
    std::size_t const last = text.find_last_not_of(" \t\r\n");
    std::string const t = first == std::string::npos ? std::string() : text.substr(first, last - first + 1);
    auto const v = detail::decimal_number(t);
    if (!v) fail(e, fmt::format("{}: '{}' is not a number", what, printable(text, 30)));
    return *v;
  }

  std::string name_of(XMLElement const* e, std::string const& value, std::string const& what) const {
    if (value.empty()) fail(e, what + " is empty");
    if (control_character(value, false) || invalid_utf8(value))
      fail(e, what + " holds a control character or invalid UTF-8");
    return value;
  }

  void note(std::string n) { out_.notes.push_back(std::move(n)); }
  [[nodiscard]] std::string const& source() const { return source_; }

 private:
  FileName source_;  // one name for every location in the file
  RawImport& out_;
  tinyxml2::XMLDocument doc_;
};

// LandXML's "decimal dd.mm.ss": 45.302512 is 45° 30′ 25.12″, read from the digits themselves.
double dms_rad(XmlReader const& r, XMLElement const* e, std::string const& text, std::string const& what) {
  std::string t = text;
  bool const negative = !t.empty() && t[0] == '-';
  if (negative || (!t.empty() && t[0] == '+')) t.erase(0, 1);
  auto const dot = t.find('.');
  std::string const deg = t.substr(0, dot);
  std::string frac = dot == std::string::npos ? "" : t.substr(dot + 1);
  frac.resize(std::max<std::size_t>(frac.size(), 4), '0');
  if (deg.empty() || deg.find_first_not_of("0123456789") != std::string::npos ||
      frac.find_first_not_of("0123456789") != std::string::npos)
    r.fail(e, fmt::format("{}: '{}' is not dd.mmss", what, printable(text, 30)));
  double const minutes = std::stod(frac.substr(0, 2));
  double const seconds = std::stod(frac.substr(2, 2) + "." + frac.substr(4) + "0");
  if (minutes >= 60.0 || seconds >= 60.0)
    r.fail(e,
           fmt::format("{}: '{}' is not dd.mmss (minutes and seconds below 60)", what, printable(text, 30)));
  double const value = std::stod(deg) + minutes / 60.0 + seconds / 3600.0;
  return to_rad(negative ? -value : value, AngleUnit::deg);
}

// LandXML 1.2: the file's Units, then each InstrumentSetup a set-up and each RawObservation a
// pointing of its set-up.
class LandXmlReader {
 public:
  LandXmlReader(XmlReader& r, RawImport& out) : r_(r), out_(out) {}

  // Units/Metric or Units/Imperial: the linear and the angular unit (metres and decimal degrees
  // without).
  void read_units(XMLElement const* root) {
    XMLElement const* unit_element = root;
    if (XMLElement const* units = child(root, "Units")) {
      XMLElement const* m = child(units, "Metric");
      if (m == nullptr) m = child(units, "Imperial");
      if (m != nullptr) {
        unit_element = m;
        if (char const* a = m->Attribute("angularUnit")) angular_ = a;
        if (char const* l = m->Attribute("linearUnit")) linear_ = l;
      }
    }
    if (linear_ == "meter") {
      metres_per_unit_ = 1.0;
    } else if (linear_ == "millimeter") {
      metres_per_unit_ = 1e-3;
    } else if (linear_ == "foot" || linear_ == "internationalFoot") {
      metres_per_unit_ = kFoot_m;
    } else if (linear_ == "USSurveyFoot") {
      metres_per_unit_ = kUsSurveyFoot_m;
    } else {
      r_.fail(unit_element, fmt::format("linearUnit '{}' is not meter, millimeter, foot or USSurveyFoot",
                                        printable(linear_, 30)));
    }
    if (angular_ == "radians" || angular_ == "grads" || angular_ == "decimal degrees") {
      angle_unit_ = angular_ == "radians" ? AngleUnit::rad
                    : angular_ == "grads" ? AngleUnit::gon
                                          : AngleUnit::deg;
    } else if (angular_ != "decimal dd.mm.ss") {
      r_.fail(unit_element,
              fmt::format("angularUnit '{}' is not radians, grads, decimal degrees or decimal dd.mm.ss",
                          printable(angular_, 30)));
    }
  }

  void read_setups(XMLElement const* survey) {
    each(survey, "InstrumentSetup", [&](XMLElement const* e) { read_setup(e); });
  }

  void read_observations(XMLElement const* survey) {
    each(survey, "RawObservation", [&](XMLElement const* e) { read_observation(e); });
  }

  // What was read as the file says, and what was left out or not applied.
  void note_reading() const {
    std::string const& source_name = r_.source();
    r_.note(fmt::format(
        "{}: angles in {}, lengths in {} as the file's Units say; directions and zenith angles as "
        "read, both faces kept",
        source_name, angular_, linear_));
    r_.note(
        fmt::format("{}: LandXML 1.2 does not say whether its slope distances include the prism constant and "
                    "the atmospheric ppm: imported as stored. If the instrument did not apply them, give the "
                    "rows prism_constant_mm",
                    source_name));
    if (deleted_ > 0)
      r_.note(
          fmt::format("{}: {} observations marked status=\"deleted\" were left out", source_name, deleted_));
    if (with_target_height_ > 0)
      r_.note(fmt::format(
          "{}: {} observations have a targetHeight, not applied: leverarm measures to the prism itself",
          source_name, with_target_height_));
    if (named_by_desc_ > 0)
      r_.note(
          fmt::format("{}: {} {} only in TargetPoint desc (as TOPS writes it): read as the point's name",
                      source_name, named_by_desc_,
                      named_by_desc_ == 1 ? "observation names its point" : "observations name their point"));
  }

 private:
  double angle(XMLElement const* e, std::string const& text, std::string const& what) const {
    if (angle_unit_) return to_rad(r_.parse_number(e, text, what), *angle_unit_);
    return dms_rad(r_, e, text, what);
  }

  void read_setup(XMLElement const* e) {
    char const* id = e->Attribute("id");
    char const* name = e->Attribute("stationName");
    if (id == nullptr) r_.fail(e, "InstrumentSetup without its required `id`");
    Setup s;
    s.name = r_.name_of(e, name != nullptr ? name : id, "InstrumentSetup stationName");
    s.where = {r_.source(), e->GetLineNum(), 0};
    if (auto h = r_.number(e, "instrumentHeight"); h && *h != 0.0)
      r_.note(fmt::format(
          "{}:{}: instrument height {:g} m not used: the station is free (its position is estimated)",
          r_.source(), e->GetLineNum(), *h));
    if (!setup_of_.emplace(id, out_.setups.size()).second)
      r_.fail(e, fmt::format("InstrumentSetup id '{}' appears twice", printable(id, 30)));
    out_.setups.push_back(s);
  }

  // An observation's set-up: its own setupID, or the ObservationGroup's, or the InstrumentSetup
  // it sits in.
  std::size_t setup_of(XMLElement const* e) const {
    std::string setup;
    for (XMLElement const* p = e; p != nullptr && setup.empty();
         p = p->Parent() ? p->Parent()->ToElement() : nullptr) {
      if (char const* sid = p->Attribute("setupID"))
        setup = sid;
      else if (local_name(p) == "InstrumentSetup" && p->Attribute("id"))
        setup = p->Attribute("id");
    }
    auto const it = setup_of_.find(setup);
    if (it == setup_of_.end())
      r_.fail(e, setup.empty() ? "RawObservation without a setupID or an enclosing InstrumentSetup"
                               : fmt::format("RawObservation: setupID '{}' is no InstrumentSetup's id",
                                             printable(setup, 30)));
    return it->second;
  }

  // The observed point's name: TargetPoint's name or pntRef, or (as TOPS writes it) its desc.
  std::string target_of(XMLElement const* e) {
    XMLElement const* target = child(e, "TargetPoint");
    char const* tname =
        target ? (target->Attribute("name") ? target->Attribute("name") : target->Attribute("pntRef"))
               : nullptr;
    if (tname == nullptr && target != nullptr && target->Attribute("desc") != nullptr) {
      tname = target->Attribute("desc");
      ++named_by_desc_;
    }
    if (tname == nullptr)
      r_.fail(e, "RawObservation without <TargetPoint name=...>, pntRef or desc: which point was observed?");
    return r_.name_of(target, tname, "TargetPoint name");
  }

  void read_observation(XMLElement const* e) {
    if (char const* status = e->Attribute("status"); status != nullptr && std::string(status) == "deleted") {
      ++deleted_;
      return;
    }
    std::size_t const setup = setup_of(e);
    Pointing p;
    p.where = {r_.source(), e->GetLineNum(), 0};
    p.target = target_of(e);
    if (char const* h = e->Attribute("horizAngle")) p.direction_rad = angle(e, h, "horizAngle");
    if (char const* z = e->Attribute("zenithAngle")) p.zenith_rad = angle(e, z, "zenithAngle");
    if (auto d = r_.number(e, "slopeDistance")) {
      p.distance_m = *d * metres_per_unit_;
    } else if (auto hd = r_.number(e, "horizDistance")) {
      p.hdist_m = *hd * metres_per_unit_;
    }
    if (auto th = r_.number(e, "targetHeight"); th && *th != 0.0) ++with_target_height_;
    if (p.measured_anything()) out_.setups[setup].pointings.push_back(p);
  }

  XmlReader& r_;
  RawImport& out_;
  std::string angular_ = "decimal degrees", linear_ = "meter";
  double metres_per_unit_ = 1.0;
  std::optional<AngleUnit> angle_unit_;          // empty: decimal dd.mm.ss
  std::map<std::string, std::size_t> setup_of_;  // InstrumentSetup id → set-up
  int deleted_ = 0, with_target_height_ = 0, named_by_desc_ = 0;
};

// Trimble JobXML: the FieldBook's target, atmosphere and station records by ID, then each
// PointRecord with a Circle a pointing of its station, the raw EDM distance corrected as the
// file says. Angles are always decimal degrees and distances metres.
class JobXmlReader {
 public:
  JobXmlReader(XmlReader& r, RawImport& out) : r_(r), out_(out) {}

  void index_records(XMLElement const* book) {
    for (XMLElement const* e = book->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      std::string const kind = local_name(e);
      if (kind == "TargetRecord") targets_[id_of(e)] = e;
      if (kind == "AtmosphereRecord") atmospheres_[id_of(e)] = e;
      if (kind == "StationRecord") {
        Setup s;
        s.name = r_.name_of(e, text_of(e, "StationName"), "StationRecord StationName");
        s.where = {r_.source(), e->GetLineNum(), 0};
        std::string const id = id_of(e);
        setup_of_[id] = out_.setups.size();
        atmosphere_of_station_[id] = text_of(e, "AtmosphereID");
        out_.setups.push_back(s);
      }
    }
  }

  void read_point_records(XMLElement const* book) {
    for (XMLElement const* e = book->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
      if (local_name(e) == "PointRecord") read_point_record(e);
    }
  }

  // The corrections applied, and what was unknown or left out.
  void note_reading() const {
    std::string const& source_name = r_.source();
    auto list = [](std::map<double, int> const& m, double scale, char const* unit) {
      std::string s;
      for (auto const& [v, n] : m)
        s += fmt::format("{}{:g} {} ({}×)", s.empty() ? "" : ", ", v * scale, unit, n);
      return s;
    };
    if (!constants_.empty() || !ppms_.empty())
      r_.note(fmt::format(
          "{}: raw EDM distances corrected as the file says: + prism constant {}; + atmospheric {}",
          source_name, constants_.empty() ? std::string("none recorded") : list(constants_, 1e3, "mm"),
          ppms_.empty() ? std::string("none recorded") : list(ppms_, 1.0, "ppm")));
    if (no_target_ > 0)
      r_.note(fmt::format(
          "{}: {} distance{} with no target record's prism constant: the constant is unknown, taken "
          "as 0 (the distance may be off by a whole prism constant; give prism_constant_mm)",
          source_name, no_target_, no_target_ == 1 ? "" : "s"));
    if (no_atmosphere_ > 0)
      r_.note(fmt::format(
          "{}: {} distance{} with no atmosphere record: no ppm applied, and whether one was due is "
          "unknown (at lever-arm ranges at most ~0.1 mm)",
          source_name, no_atmosphere_, no_atmosphere_ == 1 ? "" : "s"));
    if (ppm_flag_missing_ > 0)
      r_.note(
          fmt::format("{}: {} distances' atmosphere records do not say ApplyPPMToRawDistances: their PPM was "
                      "applied, as Trimble's own XSLT does",
                      source_name, ppm_flag_missing_));
    if (deleted_ > 0)
      r_.note(fmt::format("{}: {} deleted point records were left out", source_name, deleted_));
    if (means_ > 0)
      r_.note(
          fmt::format("{}: {} mean-turned-angle records (computed means of rounds) were left out: their raw "
                      "pointings are imported",
                      source_name, means_));
  }

 private:
  std::string id_of(XMLElement const* e) const {
    char const* id = e->Attribute("ID");
    if (id == nullptr) r_.fail(e, fmt::format("{} without its ID", local_name(e)));
    return std::string(id);
  }

  static std::string text_of(XMLElement const* e, std::string const& name) {
    XMLElement const* c = child(e, name);
    return c && c->GetText() ? c->GetText() : "";
  }

  void read_point_record(XMLElement const* e) {
    if (text_of(e, "Deleted") == "true") {
      ++deleted_;
      return;
    }
    if (text_of(e, "Classification") == "MTA" || text_of(e, "Method") == "MeanTurnedAngle") {
      ++means_;  // computed means of rounds: the raw pointings are imported instead
      return;
    }
    XMLElement const* circle = child(e, "Circle");
    if (circle == nullptr) return;  // a keyed-in or computed point, not an observation
    std::string const station = text_of(e, "StationID");
    auto const st = setup_of_.find(station);
    if (st == setup_of_.end())
      r_.fail(e, fmt::format("PointRecord: StationID '{}' is no StationRecord's ID", printable(station, 30)));
    Pointing p;
    p.where = {r_.source(), e->GetLineNum(), 0};
    p.target = r_.name_of(e, text_of(e, "Name"), "PointRecord Name");
    if (auto h = r_.child_number(circle, "HorizontalCircle")) p.direction_rad = to_rad(*h, AngleUnit::deg);
    if (auto v = r_.child_number(circle, "VerticalCircle")) p.zenith_rad = to_rad(*v, AngleUnit::deg);
    if (auto edm = r_.child_number(circle, "EDMDistance")) p.distance_m = corrected(e, station, *edm);
    if (p.measured_anything()) out_.setups[st->second].pointings.push_back(p);
  }

  // Raw EDM: + PrismConstant (absolute, m) of the target record, + PPM of the station's
  // atmosphere record where the file says to apply it (Trimble's XSLT CorrectedSlopeDistance).
  double corrected(XMLElement const* e, std::string const& station, double edm) {
    double constant = 0.0, ppm = 0.0;
    std::string const target = text_of(e, "TargetID");
    bool known_constant = false, known_ppm = false;
    if (auto t = targets_.find(target); t != targets_.end()) {
      auto const c = r_.child_number(t->second, "PrismConstant");
      constant = c.value_or(0.0);
      known_constant = c.has_value();
    } else if (!target.empty()) {
      r_.fail(e, fmt::format("PointRecord: TargetID '{}' is no TargetRecord's ID", printable(target, 30)));
    }
    if (auto a = atmospheres_.find(atmosphere_of_station_[station]); a != atmospheres_.end()) {
      std::string const apply = text_of(a->second, "ApplyPPMToRawDistances");
      auto const v = r_.child_number(a->second, "PPM");
      ppm = v.value_or(0.0);
      if (std::abs(ppm) > limits::kDistancePpm.high)  // ±1000 ppm: 1 mm a metre, no atmosphere's
        r_.fail(a->second, fmt::format("AtmosphereRecord PPM {:g} is outside ±1000 ppm", ppm));
      known_ppm = v.has_value() || apply == "false";
      if (apply.empty() && v) ++ppm_flag_missing_;
      if (apply == "false") ppm = 0.0;
    }
    // What the file does not say is not a correction of 0: it is counted apart.
    if (known_constant) {
      ++constants_[constant];
    } else {
      ++no_target_;
    }
    if (known_ppm) {
      ++ppms_[ppm];
    } else {
      ++no_atmosphere_;
    }
    return edm + constant + ppm * 1e-6 * edm;
  }

  XmlReader& r_;
  RawImport& out_;
  std::map<std::string, XMLElement const*> targets_, atmospheres_;  // records by ID
  std::map<std::string, std::size_t> setup_of_;                     // StationRecord ID → set-up
  std::map<std::string, std::string> atmosphere_of_station_;        // StationRecord ID → AtmosphereID
  std::map<double, int> constants_, ppms_;  // corrections applied → how many distances
  int deleted_ = 0, means_ = 0, ppm_flag_missing_ = 0, no_target_ = 0, no_atmosphere_ = 0;
};

}  // namespace

RawImport import_landxml(std::string const& text, std::string const& source_name) {
  RawImport out;
  XmlReader r(source_name, out);
  XMLElement const* root = r.parse(text).RootElement();
  if (root == nullptr || local_name(root) != "LandXML")
    throw InputError({source_name, root ? root->GetLineNum() : 1, 0},
                     "not a LandXML file: the root element is not <LandXML>");
  LandXmlReader land(r, out);
  land.read_units(root);
  XMLElement const* survey = child(root, "Survey");
  if (survey == nullptr)
    throw InputError({source_name, root->GetLineNum(), 0}, "no <Survey> element: nothing observed");
  land.read_setups(survey);
  land.read_observations(survey);
  detail::drop_empty_setups(out);
  if (out.setups.empty())
    throw InputError({source_name, survey->GetLineNum(), 0}, "no RawObservation with a measurement");
  land.note_reading();
  return out;
}

RawImport import_jobxml(std::string const& text, std::string const& source_name) {
  RawImport out;
  XmlReader r(source_name, out);
  XMLElement const* root = r.parse(text).RootElement();
  if (root == nullptr || local_name(root) != "JOBFile")
    throw InputError({source_name, root ? root->GetLineNum() : 1, 0},
                     "not a Trimble JobXML file: the root element is not <JOBFile>");
  XMLElement const* book = child(root, "FieldBook");
  if (book == nullptr)
    throw InputError({source_name, root->GetLineNum(), 0}, "no <FieldBook>: nothing observed");
  JobXmlReader job(r, out);
  job.index_records(book);
  job.read_point_records(book);
  detail::drop_empty_setups(out);
  if (out.setups.empty())
    throw InputError({source_name, book->GetLineNum(), 0}, "no PointRecord with a Circle observation");
  job.note_reading();
  return out;
}

}  // namespace leverarm::io
