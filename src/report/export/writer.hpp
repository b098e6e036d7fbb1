#pragma once
/// @file
/// What every export target shares (private to leverarm::report): the `Writer` that turns a
/// sensor's lever arm into a target's axes and reference point and collects the notes and
/// warnings, the number formats of the vendors' syntax, and one function per target, each in its
/// own file beside this one. The syntax of each target is from ../shared/reference/FORMATS.md §4
/// and docs/exports.md, "The targets"; the axes are docs/method.md M57-M61.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "leverarm/core/angle.hpp"
#include "leverarm/report/export.hpp"

namespace leverarm::report::detail {

inline constexpr double kCmPerM = 100.0;
inline constexpr double kMmPerM = 1000.0;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr std::size_t kNameChars = 40;  // a name's length in a message (FORMAT.md "Text and names")

/// The axes a target writes in (docs/method.md M59).
enum class Axes {
  imu,          ///< the IMU's own axes: the project's IMU frame
  imu_rep103,   ///< the IMU frame in REP-103 axes, F · frd_R(frame) (ROS)
  vehicle_frd,  ///< the vehicle frame (M57): x forward, y right, z down
  vehicle_flu,  ///< the vehicle frame: x forward, y left, z up (u-blox's installation frame)
};

/// One sensor's lever arm, as a target writes it.
struct Arm {
  SensorResult const* sensor = nullptr;
  Eigen::Vector3d l_m = Eigen::Vector3d::Zero();     ///< IMU origin → the target's point, its axes
  Eigen::Matrix3d cov_m2 = Eigen::Matrix3d::Zero();  ///< a posteriori, the same axes
  Eigen::Vector3d sd_m = Eigen::Vector3d::Zero();    ///< √diag(cov), raised to the sd floor
};

/// "x y z" to 4 decimals (0.1 mm), `sep` between.
[[nodiscard]] std::string xyz(Eigen::Vector3d const& v, char const* sep = " ");
/// Standard deviations at the same 4 decimals, rounded up (rounded_up_sd).
[[nodiscard]] Eigen::Vector3d rounded_up_sd(Eigen::Vector3d const& sd_m);
[[nodiscard]] std::string sd_xyz(Eigen::Vector3d const& sd_m, char const* sep = " ");
/// An angle in degrees to 0.001°, a half turn +180.
[[nodiscard]] std::string deg3(double rad);
/// An angle in radians to 1e-6, a half turn +π.
[[nodiscard]] std::string rad6(double rad);

/// One export's state: the result, the target, its options, which sensors were written, and the
/// notes and warnings said so far.
class Writer {
 public:
  Writer(Result const& result, ExportTarget target, ExportOptions const& options)
      : result_(result), target_(target), options_(options), written_(result.sensors.size(), false) {}

  /// Target axes ← IMU axes (M59).
  [[nodiscard]] Eigen::Matrix3d R(Axes axes) const;
  /// The vehicle frame in FRD axes ← the IMU's (M57, M59): the IMU's mounting in the vehicle.
  [[nodiscard]] Eigen::Matrix3d vehicle_frd_R_imu() const;
  /// `s` in `axes`, ending at `point`; counts it as written.
  Arm arm(SensorResult const& s, Axes axes, ReferencePoint point);
  /// The sensors of `type`, in file order.
  [[nodiscard]] std::vector<SensorResult const*> of_type(SensorType type) const;
  /// The first `most` gnss sensors; Error when there is none.
  [[nodiscard]] std::vector<SensorResult const*> antennas(std::size_t most) const;
  /// The first sensor of `type`, if any.
  [[nodiscard]] SensorResult const* first(SensorType type) const;
  /// The vehicle frame this export used (M57), said once.
  void vehicle_note();
  /// What the written sds are and what they leave out (docs/exports.md, "Uncertainty").
  void sd_note();
  /// A warning for every sensor not written, with the target's reason for its type
  /// (docs/exports.md): a gnss sensor beyond those taken, an odometer, a lidar or camera
  /// (`lidar_camera`, or `other` when empty) and any other sensor.
  void unwritten(std::string const& gnss, std::string const& odometer, std::string const& other,
                 std::string const& lidar_camera = {});

  void note(std::string n) { notes_.push_back(std::move(n)); }
  void warn(std::string w) { warnings_.push_back(std::move(w)); }
  [[nodiscard]] std::vector<std::string> const& notes() const { return notes_; }
  [[nodiscard]] std::vector<std::string> const& warnings() const { return warnings_; }
  [[nodiscard]] Result const& result() const { return result_; }
  [[nodiscard]] ExportOptions const& options() const { return options_; }
  [[nodiscard]] ExportTarget target() const { return target_; }

 private:
  Result const& result_;
  ExportTarget target_;
  ExportOptions options_;
  std::vector<bool> written_;
  std::vector<std::string> notes_;
  std::vector<std::string> warnings_;
  bool vehicle_noted_ = false;
};

/// The reason a third antenna (or more) is left out.
[[nodiscard]] std::string antennas_taken(ExportTarget target, std::size_t most);

/// The covariance of B − A for two sensors' points (their correlation included), in `R_axes_imu`'s
/// axes.
[[nodiscard]] Eigen::Matrix3d difference_cov_m2(Result const& r, Arm const& a, Arm const& b,
                                                Eigen::Matrix3d const& R_axes_imu);

// The targets, one file each (their syntax: docs/exports.md, the target's section).
[[nodiscard]] std::string novatel(Writer& w);      // novatel.cpp
[[nodiscard]] std::string ros_tf(Writer& w);       // ros.cpp
[[nodiscard]] std::string ros_urdf(Writer& w);     // ros.cpp
[[nodiscard]] std::string ublox(Writer& w);        // ublox.cpp
[[nodiscard]] std::string septentrio(Writer& w);   // septentrio.cpp
[[nodiscard]] std::string sbg(Writer& w);          // sbg.cpp
[[nodiscard]] std::string vectornav(Writer& w);    // vectornav.cpp
[[nodiscard]] std::string applanix(Writer& w);     // applanix.cpp
[[nodiscard]] std::string imar(Writer& w);         // imar.cpp
[[nodiscard]] std::string microstrain(Writer& w);  // microstrain.cpp
[[nodiscard]] std::string csv(Writer& w);          // own_formats.cpp
[[nodiscard]] std::string json(Writer& w);         // own_formats.cpp

}  // namespace leverarm::report::detail
