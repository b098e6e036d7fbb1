#pragma once
// A small valid project file, for tests that edit one of its lines and read it back.
#include <string>

namespace leverarm::test {

// Lines 1–20; the tests that use it edit one of them.
inline std::string const kBase = R"(format: leverarm/1
angle_unit: deg
instrument: {distance_mm: 1, direction_arcsec: 1, zenith_arcsec: 1}
markers:
  A: [0, 0, 0]
  B: {xyz: [1, 0, 0], sigma_mm: 0.5}
  C: [0, 1, 0]
targets:
  R: ~
stations:
  - name: S1
    approx: [0, -10, -1]
    observations:
      - [A, 10.0, 0.0, 95.0]
      - [B, 10.05, 5.7, 95.0]
      - {target: R, distance: 10.2, direction: 3.0, zenith: 80.0, prism_constant_mm: -17.5}
      - [C, 11.0, 0.1, 95.0]
tilt: {roll: 0.1, pitch: -0.2, sigma: 0.01}
imu: {rpy: [0, 0, 180]}
options: {alpha: 0.001, power: 0.8}
)";

}  // namespace leverarm::test
