/// @file
/// The `csv` and `json` exports, this project's own: every sensor's lever arm in the IMU frame,
/// exact (no rounding, no floor), with its covariance. Columns and keys: docs/exports.md
/// "`gama-xml`, `csv`, `json`".

#include <fmt/format.h>
#include <rapidjson/prettywriter.h>
#include <rapidjson/stringbuffer.h>

#include "writer.hpp"

namespace leverarm::report::detail {

std::string csv(Writer& w) {
  std::string out =
      "name,type,x_m,y_m,z_m,sd_x_m,sd_y_m,sd_z_m,cov_xx_m2,cov_xy_m2,cov_xz_m2,cov_yy_m2,cov_yz_m2,cov_zz_"
      "m2,prism_x_m,prism_y_m,prism_z_m,apc_x_m,apc_y_m,apc_z_m\n";
  for (SensorResult const& s : w.result().sensors) {
    Arm const a = w.arm(s, Axes::imu, ReferencePoint::reference);
    std::string name = s.name;
    if (name.find_first_of(",\"\n") != std::string::npos) {  // RFC 4180 quoting
      std::string quoted = "\"";
      for (char c : name) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
      name = quoted + "\"";
    }
    Eigen::Vector3d const sd = a.cov_m2.diagonal().cwiseSqrt();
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
  auto mat = [&](Eigen::Matrix3d const& m) {
    j.StartArray();
    for (int r = 0; r < 3; ++r) vec(m.row(r).transpose());
    j.EndArray();
  };
  Result const& r = w.result();
  j.StartObject();
  j.Key("format");
  j.String("leverarm-export/1");
  j.Key("axes");
  j.String(std::string(name(r.survey.frame)).c_str());
  j.Key("vehicle");
  j.StartObject();
  j.Key("source");
  j.String(r.survey.imu.vehicle_rpy_rad ? "imu.vehicle_rpy" : "marker frame");
  j.Key("imu_R_vehicle");
  mat(r.imu_R_vehicle);
  j.EndObject();
  j.Key("sensors");
  j.StartArray();
  for (SensorResult const& s : r.sensors) {
    Arm const a = w.arm(s, Axes::imu, ReferencePoint::reference);
    j.StartObject();
    j.Key("name");
    j.String(s.name.c_str(), static_cast<rapidjson::SizeType>(s.name.size()));
    j.Key("type");
    j.String(leverarm::name(s.type));
    j.Key("lever_arm");
    vec(a.l_m);
    j.Key("sd");
    vec(a.cov_m2.diagonal().cwiseSqrt());
    j.Key("cov");
    mat(a.cov_m2);
    j.Key("lever_arm_prism");
    vec(s.prism_lever_arm_imu_m);
    j.Key("lever_arm_apc");
    s.apc_lever_arm_imu_m ? vec(*s.apc_lever_arm_imu_m) : static_cast<void>(j.Null());
    j.Key("lever_arm_vehicle");
    vec(r.imu_R_vehicle.transpose() * s.lever_arm_imu_m);
    j.EndObject();
  }
  j.EndArray();
  j.EndObject();
  return std::string(buffer.GetString()) + "\n";
}

}  // namespace leverarm::report::detail
