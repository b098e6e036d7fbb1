#pragma once
/// @file
/// Where to set up the total station (`leverarm plan FILE --suggest`, docs/method.md Eq. M56):
/// every candidate position of the file's `candidates` is planned as a set-up that measures every
/// point it can see (one face), and ranked by the predicted worst lever-arm sd, then the worst
/// effect of an undetected blunder. For the best one, what a second station, a second face and
/// one more marker would gain. Each figure is `plan_survey` of that survey: nothing is estimated
/// that `leverarm plan` would not print for the same stations.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "leverarm/solve_survey.hpp"

namespace leverarm {

/// A set-up's (or a set of set-ups') predicted quality, from its plan.
struct PlannedQuality {
  bool usable = false;      ///< every unknown determined
  std::string problem;      ///< why not, in words (the plan's first problem)
  double worst_sd_m = 0.0;  ///< the largest a priori sd of any lever arm on any axis
  std::string worst_sensor;
  int worst_axis = 0;               ///< 0 x, 1 y, 2 z (IMU axes)
  double worst_mdb_effect_m = 0.0;  ///< the largest |mdb_effect| of any lever arm
  int uncontrolled = 0;             ///< observations whose blunder no test would see, that move a sensor
};

struct CandidateResult {
  std::string name;
  Eigen::Vector3d xyz_m = Eigen::Vector3d::Zero();
  std::vector<std::string> markers_seen, targets_seen;
  PlannedQuality quality;
};

/// One change to the best set-up and what it would give.
struct Gain {
  std::string change;  ///< "second station", "second face", "one more marker"
  std::string what;    ///< the candidate or marker it names (empty for the second face)
  PlannedQuality after;
};

struct Suggestion {
  std::vector<CandidateResult> candidates;      ///< in the file's order
  std::vector<std::size_t> ranking;             ///< usable candidates, best first
  std::optional<PlannedQuality> file_stations;  ///< the file's own stations, planned, when it has any
  std::vector<Gain> gains;                      ///< for the best candidate
  /// The survey of the best candidate alone (its set-up measuring every point it sees).
  std::optional<Survey> best_survey;
};

/// The set-up of candidate `c` of the survey: every point it sees, one face (two with face_two).
[[nodiscard]] Setup candidate_setup(Survey const& survey, Candidate const& c, bool face_two = false);

/// The quality figures of a plan (worst sd, worst mdb_effect, uncontrolled).
[[nodiscard]] PlannedQuality quality_of(Result const& plan);

/// The points candidate `c` of `survey.candidates` can see (Eq. M56): its explicit list, or every
/// point at least min_sight away whose face normal, if given, is within max_incidence of the sight.
[[nodiscard]] std::vector<std::string> visible_points(Survey const& survey, Candidate const& c);

/// Throws InputError when the survey has no candidates, no instrument accuracy, or a target
/// without planned coordinates.
[[nodiscard]] Suggestion suggest_stations(Survey const& survey);

}  // namespace leverarm
