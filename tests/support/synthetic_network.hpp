#pragma once
// Large synthetic networks for benchmarks and scaling tests: S stations, F fixed and U
// unknown points in a square of side L metres with heights 0–10 m; each station observes k random
// fixed and m random unknown points with direction, slant distance and zenith angle, drawn with
// 3 mm and 3″ noise; approximate coordinates of stations and unknown points up to 5 cm off.
// With a sight radius, a station observes only points within that horizontal distance (a
// network of local visibility, whose reduced system is sparse: Eq. M18d).
#include <cstdint>

#include "leverarm/core/survey.hpp"

namespace leverarm::test {

struct NetworkSize {
  int stations = 50;     // S
  int fixed = 200;       // F
  int unknown = 10;      // U
  int k = 40;            // fixed points per station
  int m = 10;            // unknown points per station
  double side_m = 60.0;  // L
  std::uint32_t seed = 7;
  double sight_m = 0.0;  // 0: any point of the square
};

[[nodiscard]] Survey make_synthetic_network(NetworkSize const& size);

}  // namespace leverarm::test
