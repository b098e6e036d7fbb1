// Solves a project file through the installed library and prints each sensor's lever arm.
#include <cstdio>
#include <exception>

#include "leverarm/io/read_project.hpp"
#include "leverarm/solve_survey.hpp"
#include "leverarm/version.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer PROJECT.yaml\n");
    return 2;
  }
  try {
    leverarm::Result const result = leverarm::solve_survey(leverarm::io::read_project(argv[1]));
    for (leverarm::SensorResult const& s : result.sensors)
      std::printf("%s %.4f %.4f %.4f\n", s.name.c_str(), s.lever_arm_imu_m.x(), s.lever_arm_imu_m.y(),
                  s.lever_arm_imu_m.z());
    return result.exit_code();
  } catch (std::exception const& e) {
    std::fprintf(stderr, "consumer: %s\n", e.what());
    return 2;
  }
}
