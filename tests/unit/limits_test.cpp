// The size limits (core/limits.hpp, solve::kMaxReducedBytes): a survey beyond the observation limit,
// a reduced system beyond the memory limit, and a clique of stations sharing one target are refused
// by counting, before any numerics.
#include "leverarm/core/limits.hpp"

#include <gtest/gtest.h>

#include <string>

#include "leverarm/io/read_project.hpp"
#include "leverarm/model/network.hpp"
#include "leverarm/report/findings.hpp"
#include "leverarm/solve_survey.hpp"
#include "solve/normal_equations.hpp"
#include "support/base_project.hpp"
#include "support/synthetic_network.hpp"

namespace leverarm {
namespace {

using test::kBase;

TEST(Hardening, AReducedSystemBeyondTheMemoryLimitIsRefusedBeforeNumerics) {
  // 1 500 stations that all share points: a dense reduced system of order 6 000, 1.4 GB at its
  // peak.
  test::NetworkSize size;
  size.stations = 1500;
  size.fixed = 200;
  size.unknown = 100;
  size.k = 4;
  size.m = 20;
  size.side_m = 100.0;
  Result const r = solve_survey(test::make_synthetic_network(size));
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::too_large);
  ASSERT_FALSE(r.problems.empty());
  EXPECT_EQ(r.problems[0].kind, FindingKind::too_large);
  EXPECT_NE(r.problems[0].message.find("reduced system of 6000 unknowns"), std::string::npos)
      << r.problems[0].message;
  EXPECT_NE(r.problems[0].message.find("more than leverarm's limit of 1 GB"), std::string::npos);
}

// 5 000 stations sharing one target: the target's elimination couples every
// station to every other, 12.5 million couplings. The count of one clique already exceeds the
// limit, so the refusal comes before the couplings are stored or ordered (storing them takes
// seconds and 1.5 GB, or ends in bad_alloc).
TEST(Hardening, StationsAllSharingOneTargetAreRefusedByCountingTheClique) {
  test::NetworkSize size;
  size.stations = 5000;
  size.fixed = 12;
  size.unknown = 1;
  size.k = 4;
  size.m = 1;
  size.side_m = 30.0;
  model::Network const net = model::Network::from_survey(test::make_synthetic_network(size));
  solve::Elimination const e = solve::Elimination::of(net);
  EXPECT_EQ(e.reduced_dim, 20000u);
  // The refusal's pattern: dense, nothing ordered, and over the limit.
  EXPECT_FALSE(e.pattern->sparse);
  EXPECT_TRUE(e.pattern->position.empty());
  EXPECT_EQ(e.pattern->sparse_flops, 0.0);  // never ordered
  EXPECT_GT(solve::reduced_bytes(*e.pattern), solve::kMaxReducedBytes);
  Result const r = solve_survey(test::make_synthetic_network(size));
  EXPECT_EQ(r.exit_code(), 3);
  EXPECT_EQ(r.adjustment.summary.termination, solve::Termination::too_large);
}

// A survey beyond limits::kMaxObservations is refused where the count passes it, before the
// model is built (10 000 stations of 13 pointings, 390 000 observations, would take seconds and
// 640 MB to model).
TEST(Hardening, ASurveyBeyondTheObservationLimitIsRefusedAtTheRowThatPassesIt) {
  Survey s = io::parse_project(kBase, "big.yaml");
  Pointing const row = s.stations[0].pointings[0];  // three values
  // 3 values per row, plus the tilt's 2 and marker B's 3: the row that passes the limit.
  std::size_t const rows = (limits::kMaxObservations - 5) / 3 + 1;
  s.stations[0].pointings.assign(rows, row);
  s.stations[0].pointings.back().where.line = 99;
  try {
    (void)model::Network::from_survey(s);
    ADD_FAILURE() << "accepted " << rows << " rows";
  } catch (InputError const& e) {
    EXPECT_EQ(e.where().line, 99);
    EXPECT_NE(e.message().find("more than 200000 observations"), std::string::npos) << e.message();
  }
  s.stations[0].pointings.pop_back();  // at the limit exactly: accepted
  EXPECT_NO_THROW((void)model::Network::from_survey(s));
}

}  // namespace
}  // namespace leverarm
