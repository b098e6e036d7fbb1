#include "leverarm/report/export.hpp"

#include <fmt/format.h>
#include <rapidjson/prettywriter.h>
#include <rapidjson/stringbuffer.h>

#include <algorithm>
#include <cmath>

#include "leverarm/core/error.hpp"
#include "leverarm/core/frames.hpp"
#include "leverarm/core/text.hpp"
#include "leverarm/report/gama_xml.hpp"

namespace leverarm::report {

char const* name(ExportTarget target) {
  switch (target) {
    case ExportTarget::novatel:
      return "novatel";
    case ExportTarget::ros_tf:
      return "ros-tf";
    case ExportTarget::ros_urdf:
      return "ros-urdf";
    case ExportTarget::ublox:
      return "ublox";
    case ExportTarget::septentrio:
      return "septentrio";
    case ExportTarget::sbg:
      return "sbg";
    case ExportTarget::vectornav:
      return "vectornav";
    case ExportTarget::applanix:
      return "applanix";
    case ExportTarget::imar:
      return "imar";
    case ExportTarget::microstrain:
      return "microstrain";
    case ExportTarget::gama_xml:
      return "gama-xml";
    case ExportTarget::csv:
      return "csv";
    case ExportTarget::json:
      return "json";
  }
  return "?";
}

std::optional<ExportTarget> parse_export_target(std::string_view text) {
  for (ExportTarget t : kExportTargets)
    if (text == name(t)) return t;
  return std::nullopt;
}

namespace {

constexpr double kCmPerM = 100.0;

/// The axes a target writes in. IMU: the project's IMU frame as it is (FRD or FLU axes, as the
/// project's `frame`); FRD and FLU: that frame with its axes changed to the convention;
/// vehicle_frd: the vehicle frame (imu.vehicle_rpy; the IMU frame without it) in FRD axes.
enum class Axes { imu, frd, flu, vehicle_frd };

/// One sensor's lever arm, as a target writes it.
struct Arm {
  SensorResult const* sensor = nullptr;
  Eigen::Vector3d l_m = Eigen::Vector3d::Zero();  ///< IMU origin → the target's reference point
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();
  [[nodiscard]] Eigen::Vector3d sd_m() const { return cov_m2.diagonal().cwiseSqrt(); }
};

Eigen::Matrix3d axes_R_imu(Axes axes, MarkerFrame frame,
                           std::optional<Eigen::Vector3d> const& vehicle_rpy_rad) {
  switch (axes) {
    case Axes::vehicle_frd:
      // vehicle_R_imu = imu_R_vehicleᵀ, the vehicle axes taking the project's convention.
      return frd_R(frame) * (vehicle_rpy_rad
                                 ? Eigen::Matrix3d(rotation_from_rpy(*vehicle_rpy_rad).transpose())
                                 : Eigen::Matrix3d::Identity());
    case Axes::imu:
      return Eigen::Matrix3d::Identity();
    case Axes::frd:
      return frd_R(frame);
    case Axes::flu:
      return frd_R(MarkerFrame::FLU) * frd_R(frame);  // FRD → FLU is the same axis change
  }
  return Eigen::Matrix3d::Identity();
}

class Writer {
 public:
  Writer(Result const& result, ExportTarget target) : result_(result), target_(target) {}

  /// The sensors of `type` (every sensor if nullopt), in file order, in `axes`, ending at `point`.
  std::vector<Arm> arms(std::optional<SensorType> type, Axes axes, ReferencePoint point) {
    std::vector<Arm> out;
    Eigen::Matrix3d const R = axes_R_imu(axes, result_.survey.frame, result_.survey.imu.vehicle_rpy_rad);
    if (axes == Axes::vehicle_frd && !result_.survey.imu.vehicle_rpy_rad && !vehicle_warned_) {
      vehicle_warned_ = true;
      warnings_.push_back(
          fmt::format("{} wants the vehicle frame (x forward, y right, z down); without "
                      "imu.vehicle_rpy the IMU's axes were taken as the vehicle's",
                      name(target_)));
    }
    for (SensorResult const& s : result_.sensors) {
      if (type && s.type != *type) continue;
      Arm a;
      a.sensor = &s;
      Eigen::Vector3d l = s.lever_arm_imu_m;
      if (point == ReferencePoint::phase_centre && s.type == SensorType::gnss) {
        if (s.apc_lever_arm_imu_m) {
          l = *s.apc_lever_arm_imu_m;
        } else {
          warnings_.push_back(fmt::format(
              "{}: {} wants the antenna phase centre, but {} has no `antenna` (docs/exports.md): wrote its "
              "reference point; add sensors.{}.antenna with the ANTEX type or pco_mm",
              printable(s.name, 40), name(target_), printable(s.name, 40), printable(s.name, 40)));
        }
      }
      a.l_m = R * l;
      a.cov_m2 = R * (s.cov_apriori_imu * result_.variance_factor()) * R.transpose();
      out.push_back(a);
    }
    return out;
  }

  /// The gnss sensors, at least one (else Error), at most `most` (the rest are warned about).
  std::vector<Arm> antennas(Axes axes, ReferencePoint point, std::size_t most) {
    std::vector<Arm> a = arms(SensorType::gnss, axes, point);
    if (a.empty())
      throw Error(
          fmt::format("{} export: the project has no `type: gnss` sensor; give the antenna's sensor "
                      "`type: gnss` (FORMAT.md, sensors)",
                      name(target_)));
    if (a.size() > most) {
      for (std::size_t k = most; k < a.size(); ++k)
        warnings_.push_back(
            fmt::format("{} takes {} GNSS antenna{} (the first `type: gnss` sensor{} in file "
                        "order): {} is not written",
                        name(target_), most, most == 1 ? "" : "s", most == 1 ? "" : "s",
                        printable(a[k].sensor->name, 40)));
      a.resize(most);
    }
    return a;
  }

  void warn(std::string w) { warnings_.push_back(std::move(w)); }
  [[nodiscard]] std::vector<std::string> const& warnings() const { return warnings_; }
  [[nodiscard]] Result const& result() const { return result_; }

 private:
  Result const& result_;
  ExportTarget target_;
  std::vector<std::string> warnings_;
  bool vehicle_warned_ = false;
};

std::string xyz(Eigen::Vector3d const& v, char const* sep = " ") {
  return fmt::format("{:.4f}{}{:.4f}{}{:.4f}", v.x(), sep, v.y(), sep, v.z());
}

// Standard deviations at the same 4 decimals, rounded up: a 0.03 mm sd printed as 0.0000 would
// tell the INS the lever arm is exact. Within 1e-10 m of a step a value stays at it (rounding
// noise in the product below must not add a step).
std::string sd_xyz(Eigen::Vector3d const& sd_m, char const* sep = " ") {
  constexpr double kSteps = 1e4;  // per metre: the 4 decimals
  return xyz(((sd_m.array() * kSteps - 1e-6).ceil().max(0.0) / kSteps).matrix(), sep);
}

// A TF frame or URDF link name: letters, digits and underscores.
std::string frame_id(std::string const& name) {
  std::string out;
  for (char c : name) {
    bool const ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out += ok ? c : '_';
  }
  return out.empty() ? "sensor" : out;
}

// NMEA-style checksum: XOR of the characters between '$' and '*'.
std::string with_checksum(std::string const& body) {
  unsigned char sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  return fmt::format("${}*{:02X}", body, sum);
}

std::string novatel(Writer& w) {
  std::string out;
  std::vector<Arm> const a = w.antennas(Axes::imu, ReferencePoint::phase_centre, 2);
  for (std::size_t k = 0; k < a.size(); ++k)
    out += fmt::format("SETINSTRANSLATION ANT{} {} {} IMUBODY\n", k + 1, xyz(a[k].l_m), sd_xyz(a[k].sd_m()));
  return out;
}

std::string ros_tf(Writer& w) {
  std::string out;
  for (Arm const& a : w.arms(std::nullopt, Axes::flu, ReferencePoint::reference)) {
    out += fmt::format(
        "ros2 run tf2_ros static_transform_publisher --x {:.4f} --y {:.4f} --z {:.4f} --roll 0 --pitch 0 "
        "--yaw 0 --frame-id imu_link --child-frame-id {}_link\n",
        a.l_m.x(), a.l_m.y(), a.l_m.z(), frame_id(a.sensor->name));
  }
  return out;
}

std::string ros_urdf(Writer& w) {
  std::string out = "<!-- leverarm: lever arms in REP-103 axes (x forward, y left, z up), metres -->\n";
  for (Arm const& a : w.arms(std::nullopt, Axes::flu, ReferencePoint::reference)) {
    std::string const id = frame_id(a.sensor->name);
    out += fmt::format(
        "<link name=\"{0}_link\"/>\n<joint name=\"imu_to_{0}\" type=\"fixed\">\n  <parent "
        "link=\"imu_link\"/>\n"
        "  <child link=\"{0}_link\"/>\n  <origin xyz=\"{1}\" rpy=\"0 0 0\"/>\n</joint>\n",
        id, xyz(a.l_m));
  }
  return out;
}

std::string ublox(Writer& w) {
  std::string out;
  auto keys = [&](Arm const& a, char const* prefix) {
    char const* axes[] = {"X", "Y", "Z"};
    Eigen::Vector3d moved_m;
    for (int k = 0; k < 3; ++k) {
      double const cm = a.l_m[k] * kCmPerM;
      out += fmt::format("{}_{} {:.0f}\n", prefix, axes[k], std::round(cm));
      moved_m[k] = std::abs(std::round(cm) - cm) / kCmPerM;
    }
    Eigen::Vector3d const sd = a.sd_m();
    if ((moved_m.array() > sd.array()).any())
      w.warn(fmt::format(
          "{}: rounding to whole centimetres (u-blox takes no finer) moves it by {:.1f} / {:.1f} / "
          "{:.1f} mm, more than its standard deviation {:.1f} / {:.1f} / {:.1f} mm",
          printable(a.sensor->name, 40), moved_m.x() * 1e3, moved_m.y() * 1e3, moved_m.z() * 1e3,
          sd.x() * 1e3, sd.y() * 1e3, sd.z() * 1e3));
  };
  std::vector<Arm> const a = w.antennas(Axes::flu, ReferencePoint::phase_centre, 1);
  keys(a[0], "CFG-SFIMU-IMU2ANT_LA");
  std::vector<Arm> const odo = w.arms(SensorType::odometer, Axes::flu, ReferencePoint::reference);
  if (!odo.empty()) keys(odo[0], "CFG-SFODO-IMU2VRP_LA");
  return out;
}

std::string septentrio(Writer& w) {
  std::vector<Arm> const a = w.antennas(Axes::vehicle_frd, ReferencePoint::reference, 1);
  return fmt::format("sial, {}\n", xyz(a[0].l_m, ", "));
}

std::string sbg(Writer& w) {
  std::vector<Arm> const a = w.antennas(Axes::vehicle_frd, ReferencePoint::phase_centre, 2);
  std::string out = "gnss:\n";
  char const* which[] = {"primary", "secondary"};
  for (std::size_t k = 0; k < a.size(); ++k) {
    char const* axes[] = {"X", "Y", "Z"};
    for (int c = 0; c < 3; ++c)
      out += fmt::format("  {}LeverArm{}: {:.4f}\n", which[k], axes[c], a[k].l_m[c]);
  }
  out += "  primaryLeverPrecise: true\n";
  return out;
}

std::string vectornav(Writer& w) {
  std::vector<Arm> const a = w.antennas(Axes::frd, ReferencePoint::phase_centre, 2);
  std::string out = with_checksum(fmt::format("VNWRG,57,{}", xyz(a[0].l_m, ","))) + "\n";
  if (a.size() == 2) {
    // VN-300 register 93: antenna B relative to A, with its uncertainty (the difference's sd,
    // correlations of the two points included).
    Result const& r = w.result();
    Eigen::Matrix3d const R = axes_R_imu(Axes::frd, r.survey.frame, std::nullopt) * r.imu_R_marker;
    auto const pa = r.network.points()[a[0].sensor->point].parameter_block;
    auto const pb = r.network.points()[a[1].sensor->point].parameter_block;
    Eigen::Matrix3d cov = a[0].cov_m2 + a[1].cov_m2;
    if (pa && pb) {
      Eigen::Matrix3d const cross =
          R * r.adjustment.covariance->block(*pa, *pb) * R.transpose() * r.variance_factor();
      cov -= cross + cross.transpose();
    }
    Eigen::Vector3d const baseline = a[1].l_m - a[0].l_m;
    out += with_checksum(fmt::format("VNWRG,93,{},{}", xyz(baseline, ","),
                                     sd_xyz(cov.diagonal().cwiseMax(0.0).cwiseSqrt(), ","))) +
           "\n";
  }
  return out;
}

std::string applanix(Writer& w) {
  std::string out = "# POSView lever arms, vehicle frame (x forward, y right, z down), metres\n";
  std::vector<Arm> const a = w.antennas(Axes::vehicle_frd, ReferencePoint::phase_centre, 2);
  char const* field[] = {"Reference to Primary GNSS lever arm", "Reference to Aux 1 GNSS lever arm"};
  for (std::size_t k = 0; k < a.size(); ++k)
    out +=
        fmt::format("{}: X {:.4f} Y {:.4f} Z {:.4f}\n", field[k], a[k].l_m.x(), a[k].l_m.y(), a[k].l_m.z());
  std::vector<Arm> const dmi = w.arms(SensorType::odometer, Axes::vehicle_frd, ReferencePoint::reference);
  if (!dmi.empty())
    out += fmt::format("Reference to DMI lever arm: X {:.4f} Y {:.4f} Z {:.4f}\n", dmi[0].l_m.x(),
                       dmi[0].l_m.y(), dmi[0].l_m.z());
  return out;
}

std::string imar(Writer& w) {
  std::string out;
  std::vector<Arm> const a = w.antennas(Axes::frd, ReferencePoint::phase_centre, 2);
  char const* antenna[] = {"0 (PRIMARY_INTERN)", "1 (SECONDARY_INTERN)"};
  for (std::size_t k = 0; k < a.size(); ++k)
    out += fmt::format("PARGNSS_ANTOFFSET antenna {} offset [{}] stdDev [{}]\n", antenna[k],
                       xyz(a[k].l_m, ", "), sd_xyz(a[k].sd_m(), ", "));
  return out;
}

std::string microstrain(Writer& w) {
  std::string out = "# microstrain_inertial_driver parameters, vehicle frame (x forward, y right, z down)\n";
  std::vector<Arm> const a = w.antennas(Axes::vehicle_frd, ReferencePoint::phase_centre, 2);
  for (std::size_t k = 0; k < a.size(); ++k)
    out += fmt::format("gnss{}_antenna_offset: [{}]\n", k + 1, xyz(a[k].l_m, ", "));
  return out;
}

std::string csv(Writer& w) {
  std::string out =
      "name,type,x_m,y_m,z_m,sd_x_m,sd_y_m,sd_z_m,cov_xx_m2,cov_xy_m2,cov_xz_m2,cov_yy_m2,cov_yz_m2,cov_zz_"
      "m2,"
      "prism_x_m,prism_y_m,prism_z_m,apc_x_m,apc_y_m,apc_z_m\n";
  for (Arm const& a : w.arms(std::nullopt, Axes::imu, ReferencePoint::reference)) {
    SensorResult const& s = *a.sensor;
    std::string name = s.name;
    if (name.find_first_of(",\"\n") != std::string::npos) {  // RFC 4180 quoting
      std::string quoted = "\"";
      for (char c : name) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
      name = quoted + "\"";
    }
    Eigen::Vector3d const sd = a.sd_m();
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", name, leverarm::name(s.type),
                       a.l_m.x(), a.l_m.y(), a.l_m.z(), sd.x(), sd.y(), sd.z(), a.cov_m2(0, 0),
                       a.cov_m2(0, 1), a.cov_m2(0, 2), a.cov_m2(1, 1), a.cov_m2(1, 2), a.cov_m2(2, 2),
                       s.prism_lever_arm_imu_m.x(), s.prism_lever_arm_imu_m.y(), s.prism_lever_arm_imu_m.z());
    if (s.apc_lever_arm_imu_m) {
      out += fmt::format(",{},{},{}\n", s.apc_lever_arm_imu_m->x(), s.apc_lever_arm_imu_m->y(),
                         s.apc_lever_arm_imu_m->z());
    } else {
      out += ",,,\n";
    }
  }
  return out;
}

std::string json(Writer& w) {
  rapidjson::StringBuffer buffer;
  rapidjson::PrettyWriter<rapidjson::StringBuffer> j(buffer);
  j.SetIndent(' ', 2);
  j.SetFormatOptions(rapidjson::kFormatSingleLineArray);
  auto vec = [&](Eigen::Vector3d const& v) {
    j.StartArray();
    for (int k = 0; k < 3; ++k) j.Double(v[k]);
    j.EndArray();
  };
  j.StartObject();
  j.Key("format");
  j.String("leverarm-export/1");
  j.Key("axes");
  j.String(std::string(name(w.result().survey.frame)).c_str());
  j.Key("sensors");
  j.StartArray();
  for (Arm const& a : w.arms(std::nullopt, Axes::imu, ReferencePoint::reference)) {
    SensorResult const& s = *a.sensor;
    j.StartObject();
    j.Key("name");
    j.String(s.name.c_str(), static_cast<rapidjson::SizeType>(s.name.size()));
    j.Key("type");
    j.String(leverarm::name(s.type));
    j.Key("lever_arm");
    vec(a.l_m);
    j.Key("sd");
    vec(a.sd_m());
    j.Key("cov");
    j.StartArray();
    for (int r = 0; r < 3; ++r) vec(a.cov_m2.row(r).transpose());
    j.EndArray();
    j.Key("lever_arm_prism");
    vec(s.prism_lever_arm_imu_m);
    j.Key("lever_arm_apc");
    s.apc_lever_arm_imu_m ? vec(*s.apc_lever_arm_imu_m) : static_cast<void>(j.Null());
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  return std::string(buffer.GetString()) + "\n";
}

}  // namespace

Exported export_lever_arms(Result const& result, ExportTarget target) {
  LEVERARM_ASSERT(result.usable(), "an export needs a usable result");
  Writer w(result, target);
  Exported out;
  switch (target) {
    case ExportTarget::novatel:
      out.text = novatel(w);
      break;
    case ExportTarget::ros_tf:
      out.text = ros_tf(w);
      break;
    case ExportTarget::ros_urdf:
      out.text = ros_urdf(w);
      break;
    case ExportTarget::ublox:
      out.text = ublox(w);
      break;
    case ExportTarget::septentrio:
      out.text = septentrio(w);
      break;
    case ExportTarget::sbg:
      out.text = sbg(w);
      break;
    case ExportTarget::vectornav:
      out.text = vectornav(w);
      break;
    case ExportTarget::applanix:
      out.text = applanix(w);
      break;
    case ExportTarget::imar:
      out.text = imar(w);
      break;
    case ExportTarget::microstrain:
      out.text = microstrain(w);
      break;
    case ExportTarget::gama_xml:
      out.text = gama_local_xml(result);
      break;
    case ExportTarget::csv:
      out.text = csv(w);
      break;
    case ExportTarget::json:
      out.text = json(w);
      break;
  }
  out.warnings = w.warnings();
  return out;
}

}  // namespace leverarm::report
