// Writes a synthetic network (tests/support/synthetic_network.hpp) as a project file, for
// whole-process timings of `leverarm solve` (docs/performance.md):
//   make_network S F U k m L [seed [sight]] > network.yaml   (sight: m, 0 = the whole square)
#include <cstdlib>
#include <iostream>

#include "leverarm/io/write_project.hpp"
#include "support/synthetic_network.hpp"

int main(int argc, char** argv) {
  if (argc < 7) {
    std::cerr << "usage: make_network S F U k m L [seed [sight]]\n";
    return 2;
  }
  leverarm::test::NetworkSize size;
  size.stations = std::atoi(argv[1]);
  size.fixed = std::atoi(argv[2]);
  size.unknown = std::atoi(argv[3]);
  size.k = std::atoi(argv[4]);
  size.m = std::atoi(argv[5]);
  size.side_m = std::atof(argv[6]);
  if (argc > 7) size.seed = static_cast<std::uint32_t>(std::atoi(argv[7]));
  if (argc > 8) size.sight_m = std::atof(argv[8]);
  std::cout << leverarm::io::write_project(leverarm::test::make_synthetic_network(size),
                                           leverarm::AngleUnit::gon);
  return 0;
}
