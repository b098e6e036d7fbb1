/// @file
/// The `ros-tf` and `ros-urdf` exports: every sensor as a static TF frame under imu_link, in the IMU
/// frame's REP-103 axes (tf2_ros static_transform_publisher commands, or URDF links and fixed
/// joints). Syntax: ../shared/reference/FORMATS.md §4.8, docs/exports.md "`ros-tf`, `ros-urdf`".

#include <fmt/format.h>

#include "leverarm/core/error.hpp"
#include "leverarm/core/text.hpp"
#include "writer.hpp"

namespace leverarm::report::detail {

namespace {

// A TF frame or URDF link name: letters, digits and underscores.
std::string frame_id(std::string const& name) {
  std::string out;
  for (char c : name) {
    bool const ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    out += ok ? c : '_';
  }
  return out.empty() ? "sensor" : out;
}

// Every sensor's TF frame (child) name, `NAME_link`; Error when two sensors' names make one frame,
// or one makes the parent's (`imu_link`): a TF tree holds each frame once.
std::vector<std::string> frame_ids(Result const& r, ExportTarget target) {
  std::vector<std::string> ids;
  for (SensorResult const& s : r.sensors) {
    std::string const id = frame_id(s.name) + "_link";
    if (id == "imu_link")
      throw Error(
          fmt::format("{} export: sensor '{}' would be the frame imu_link, which is the IMU's (the parent); "
                      "rename the sensor",
                      name(target), printable(s.name, kNameChars)));
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (ids[k] == id)
        throw Error(fmt::format(
            "{} export: sensors '{}' and '{}' both become the frame {} (a frame name keeps letters, digits "
            "and _); rename one of them",
            name(target), printable(r.sensors[k].name, kNameChars), printable(s.name, kNameChars), id));
    }
    ids.push_back(id);
  }
  return ids;
}

}  // namespace

std::string ros_tf(Writer& w) {
  std::string out;
  std::vector<std::string> const ids = frame_ids(w.result(), w.target());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    Arm const a = w.arm(w.result().sensors[k], Axes::imu_rep103, ReferencePoint::reference);
    out += fmt::format(
        "ros2 run tf2_ros static_transform_publisher --x {:.4f} --y {:.4f} --z {:.4f} --roll 0 --pitch 0 "
        "--yaw 0 --frame-id imu_link --child-frame-id {}\n",
        a.l_m.x(), a.l_m.y(), a.l_m.z(), ids[k]);
  }
  return out;
}

std::string ros_urdf(Writer& w) {
  std::string out = "<!-- leverarm: lever arms in REP-103 axes (x forward, y left, z up), metres -->\n";
  (void)frame_ids(w.result(), w.target());  // one link per sensor
  for (SensorResult const& s : w.result().sensors) {
    Arm const a = w.arm(s, Axes::imu_rep103, ReferencePoint::reference);
    std::string const id = frame_id(s.name);
    out += fmt::format(
        "<link name=\"{0}_link\"/>\n<joint name=\"imu_to_{0}\" type=\"fixed\">\n  <parent "
        "link=\"imu_link\"/>\n  <child link=\"{0}_link\"/>\n  <origin xyz=\"{1}\" rpy=\"0 0 "
        "0\"/>\n</joint>\n",
        id, xyz(a.l_m));
  }
  return out;
}

}  // namespace leverarm::report::detail
